//! Why a log could not be read: every variant names the file and, where there is one, the
//! line, the column and what was expected.

use std::path::PathBuf;

/// What a log of too few samples says of its rows that repeat a time (every row stamped
/// alike: a time column in the wrong unit, `time_scale = 0`, or a bag whose stamps are 0).
fn repeated_times(duplicates: u64) -> String {
    if duplicates == 0 {
        String::new()
    } else {
        format!(
            " after {duplicates} row(s) that repeat a time were dropped (are the times all alike? check the time column, its time_scale, or a bag's --time)"
        )
    }
}

/// Text from a file as an error quotes it: at most [`ECHO_LIMIT`] characters (a 20 MB cell or
/// column name is not printed whole), with how much was cut.
pub fn clip(text: &str) -> String {
    match text.char_indices().nth(ECHO_LIMIT) {
        None => text.to_string(),
        Some((cut, _)) => format!("{}… ({} bytes in all)", &text[..cut], text.len()),
    }
}

/// Longest text an error quotes from a file, characters.
pub const ECHO_LIMIT: usize = 200;

/// The header an error shows: clipped, and said to be empty when it is.
fn header_has(header: &str) -> String {
    if header.trim().is_empty() {
        "the header is empty".into()
    } else {
        format!("header has: {}", clip(header))
    }
}

/// Why a log could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// The file could not be opened or read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A ROS 2 bag cannot be read as the arm's joint states: no such topic, another message
    /// type, a joint missing from a message, a malformed record.
    #[error("{file}: {message}")]
    Bag {
        /// The bag.
        file: PathBuf,
        /// What is wrong, naming the topic, the message and the joint.
        message: String,
    },
    /// A column the log needs is not in the header.
    #[error(
        "{file}: line 1: missing column `{}` ({})",
        clip(column),
        header_has(header)
    )]
    MissingColumn {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
        /// The header's columns.
        header: String,
    },
    /// A column the layout does not name.
    #[error("{file}: line 1: unknown column `{}` (expected {expected}; another layout needs an [input] section in the settings)", clip(column))]
    UnknownColumn {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
        /// The layout's columns.
        expected: String,
    },
    /// The file is empty.
    #[error("{file}: line 1: the file is empty (expected a header line, then one row per sample)")]
    EmptyFile {
        /// The file.
        file: PathBuf,
    },
    /// A column appears twice in the header.
    #[error("{file}: line 1: column `{column}` appears twice")]
    DuplicateColumn {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
    },
    /// A column for a joint beyond the arm's DOF: the log is of another arm.
    #[error(
        "{file}: line 1: column `{column}` is for joint {joint}, but the arm has {dof} joints"
    )]
    ExtraJoint {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
        /// Its joint, 1-based.
        joint: usize,
        /// The arm's DOF.
        dof: usize,
    },
    /// A cell is a value, but not one the column admits.
    #[error(
        "{file}: line {line}: column `{}`: `{}`: expected {expected}",
        clip(column),
        clip(value)
    )]
    OutOfRange {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: u64,
        /// The column.
        column: String,
        /// The cell's text.
        value: String,
        /// What the column admits.
        expected: String,
    },
    /// A cell is not a finite number.
    #[error(
        "{file}: line {line}: column `{}`: `{}` is not a finite number",
        clip(column),
        clip(value)
    )]
    BadValue {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: u64,
        /// The column.
        column: String,
        /// The cell's text.
        value: String,
    },
    /// A row is malformed (wrong cell count, a truncated last line, bad UTF-8).
    #[error("{file}: line {line}: {message}")]
    Malformed {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A row out of time order by more than the reorder window.
    #[error("{file}: line {line}: time {t} s does not increase (a row at {previous} s was already read; rows out of order are sorted within {window} rows)")]
    NonMonotonic {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: u64,
        /// This time.
        t: f64,
        /// The latest time already handed on.
        previous: f64,
        /// The reorder window, rows.
        window: usize,
    },
    /// The sample period changes: more than 10 % of the rows are off the grid.
    #[error("{file}: line {line}: time step {step} s differs from the log's period {dt} s by more than {tolerance}× (more than 10 % of the rows so far are off the sample grid: expected a constant sample rate; resample the log)")]
    IrregularTime {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: u64,
        /// This step.
        step: f64,
        /// The first step.
        dt: f64,
        /// The relative tolerance.
        tolerance: f64,
    },
    /// A bag's topic or time was given for a log that is not a bag.
    #[error("{file}: not a ROS 2 bag (MCAP), but a topic or a bag time was given (--topic, --time, or [input] topic/bag_time): they apply to bags only; drop them for this log")]
    BagOnly {
        /// The file.
        file: PathBuf,
    },
    /// A resampling period that is not finite and positive.
    #[error("{file}: resampling period {period} s: expected a finite value > 0")]
    ResamplePeriod {
        /// The file.
        file: PathBuf,
        /// The period given.
        period: f64,
    },
    /// The log has too few samples.
    #[error("{file}: {found} sample(s){}; a log needs at least {needed}", repeated_times(*.duplicates))]
    TooShort {
        /// The file.
        file: PathBuf,
        /// Samples found.
        found: usize,
        /// Samples needed.
        needed: usize,
        /// Rows dropped because they repeat another row's time.
        duplicates: u64,
    },
    /// The motor model that turns the log's currents into torques is invalid.
    #[error("{file}: {message}")]
    MotorModel {
        /// The file.
        file: PathBuf,
        /// What is wrong, naming the field and the joint.
        message: String,
    },
}
