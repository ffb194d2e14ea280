//! Joint logs: read as a stream (memory flat in the log length), from plain or gzip-compressed
//! (`.gz`) files, in any column layout.
//!
//! * `csv` (the sessions'): comma separated, `t,q1..qN,qd1..qdN,tau1..tauN`, SI units;
//! * `rtde` (the Universal Robots RTDE recorder): space separated, `timestamp`,
//!   `actual_q_0..`, `actual_qd_0..`, `actual_current_0..` (motor currents, A, turned into joint
//!   torques by the motor model τ = n_har·K_dri·i_m);
//! * any other logger through a [`ColumnMap`]: the time column, and column-name patterns for
//!   q, q̇ (optional) and τ or current, with `{j}` for the 1-based and `{i}` for the 0-based
//!   joint index.
//!
//! A log without q̇ gets it by central differences, q̇_k = (q_{k+1} − q_{k−1})/(2·dt) (one sample
//! of look-ahead; the first and last samples use one-sided differences). That costs noise: a
//! position noise σ_q becomes σ_q/(√2·dt) of velocity noise — 7e-3 rad/s for σ_q = 1e-5 rad at
//! 1 kHz, 35× the velocity noise of the UR5 sessions — and the observer's f(0⁺)·P term passes it
//! at gain K, so thresholds calibrated on such logs come out higher.
//!
//! The sample period is read from the time column and must stay constant: every step within
//! `dt_tolerance` (relative) of the first one. Every error names the file, the line, the column
//! and what was expected.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use nalgebra::SVector;

/// One logged sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time, s.
    pub t: f64,
    /// Joint positions, rad.
    pub q: SVector<f64, N>,
    /// Joint velocities, rad/s.
    pub qd: SVector<f64, N>,
    /// Joint (motor) torques, N·m.
    pub tau: SVector<f64, N>,
}

impl<const N: usize> observer_core::JointSample<f64, N> for Sample<N> {
    fn q(&self) -> &SVector<f64, N> {
        &self.q
    }
    fn qd(&self) -> &SVector<f64, N> {
        &self.qd
    }
    fn tau(&self) -> &SVector<f64, N> {
        &self.tau
    }
}

/// What the effort columns hold.
#[derive(Clone, Debug, PartialEq)]
pub enum Effort {
    /// Joint torques, N·m.
    Torque(String),
    /// Motor currents, A: τ = gear_ratio · torque_constant · i.
    Current {
        /// Column-name pattern.
        pattern: String,
        /// n_har per joint.
        gear_ratio: Vec<f64>,
        /// K_dri per joint, N·m/A.
        torque_constant: Vec<f64>,
    },
}

/// Where the quantities are in a log.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnMap {
    /// Field delimiter.
    pub delimiter: u8,
    /// The time column.
    pub time: String,
    /// Multiplies the time column to give seconds (1 for s, 1e-3 for ms).
    pub time_scale: f64,
    /// Position column pattern (`{j}` 1-based, `{i}` 0-based joint index).
    pub q: String,
    /// Velocity column pattern; `None`: q̇ is derived from q.
    pub qd: Option<String>,
    /// Torque or current columns.
    pub effort: Effort,
    /// Largest relative deviation of a time step from the first one.
    pub dt_tolerance: f64,
    /// Reject columns the layout does not name (the sessions' fixed layout); loggers that
    /// record more than the arm's state (RTDE) are read leniently.
    pub strict: bool,
    /// Resample onto this period, s, instead of rejecting irregular time stamps: each sample
    /// of the output is the linear interpolation of q, q̇ and τ between the two logged samples
    /// around it (time stamps must still increase; a gap longer than `MAX_GAP_PERIODS` output
    /// periods is an error, since nothing can be interpolated across it).
    pub resample: Option<f64>,
}

/// The longest gap between logged samples that resampling interpolates across, in output
/// periods.
pub const MAX_GAP_PERIODS: f64 = 10.0;

impl ColumnMap {
    /// The sessions' layout: `t,q1..,qd1..,tau1..`.
    pub fn csv() -> Self {
        Self {
            delimiter: b',',
            time: "t".into(),
            time_scale: 1.0,
            q: "q{j}".into(),
            qd: Some("qd{j}".into()),
            effort: Effort::Torque("tau{j}".into()),
            dt_tolerance: 0.01,
            strict: true,
            resample: None,
        }
    }

    /// The UR RTDE recorder's layout, with the motor model turning currents into torques.
    pub fn rtde(gear_ratio: Vec<f64>, torque_constant: Vec<f64>) -> Self {
        Self {
            delimiter: b' ',
            time: "timestamp".into(),
            time_scale: 1.0,
            q: "actual_q_{i}".into(),
            qd: Some("actual_qd_{i}".into()),
            effort: Effort::Current {
                pattern: "actual_current_{i}".into(),
                gear_ratio,
                torque_constant,
            },
            dt_tolerance: 0.05,
            strict: false,
            resample: None,
        }
    }
}

fn column_name(pattern: &str, joint: usize) -> String {
    pattern
        .replace("{j}", &(joint + 1).to_string())
        .replace("{i}", &joint.to_string())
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
    /// A column the log needs is not in the header.
    #[error("{file}: line 1: missing column `{column}` (header has: {header})")]
    MissingColumn {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
        /// The header's columns.
        header: String,
    },
    /// A column the layout does not name.
    #[error("{file}: line 1: unknown column `{column}` (expected {expected}; another layout needs an [input] section in the settings)")]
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
    /// A cell is not a finite number.
    #[error("{file}: line {line}: column `{column}`: `{value}` is not a finite number")]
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
    /// Time stamps do not increase.
    #[error("{file}: line {line}: time {t} s does not increase (previous {previous} s)")]
    NonMonotonic {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: u64,
        /// This time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
    /// The sample period changes.
    #[error("{file}: line {line}: time step {step} s differs from the log's period {dt} s by more than {tolerance}× (expected a constant sample rate; resample the log)")]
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
    /// A gap in the time stamps too long to resample across.
    #[error("{file}: line {line}: {gap} s without a sample, more than {max} s (10 resampling periods): cannot interpolate across it")]
    ResampleGap {
        /// The file.
        file: PathBuf,
        /// 1-based line of the sample after the gap.
        line: u64,
        /// The gap.
        gap: f64,
        /// The longest gap interpolated.
        max: f64,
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
    #[error("{file}: {found} samples; a log needs at least {needed}")]
    TooShort {
        /// The file.
        file: PathBuf,
        /// Samples found.
        found: usize,
        /// Samples needed.
        needed: usize,
    },
    /// The motor model does not match the arm.
    #[error("{file}: the motor model has {found} gear ratios or torque constants; the arm has {dof} joints")]
    MotorModel {
        /// The file.
        file: PathBuf,
        /// Entries given.
        found: usize,
        /// The arm's DOF.
        dof: usize,
    },
}

fn open(path: &Path) -> Result<Box<dyn Read + Send>, LogError> {
    let f = File::open(path).map_err(|source| LogError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    let r = BufReader::with_capacity(1 << 16, f);
    if path.extension().is_some_and(|e| e == "gz") {
        Ok(Box::new(flate2::read::MultiGzDecoder::new(r)))
    } else {
        Ok(Box::new(r))
    }
}

/// A cell's number, NaN for anything but a number (blanks around it are allowed).
#[inline(always)]
fn number(text: &[u8]) -> f64 {
    match fast_float2::parse::<f64, _>(text) {
        Ok(v) => v,
        // Blanks around the number: only such a cell pays for the trim.
        Err(_) => number_trimmed(text),
    }
}

#[cold]
fn number_trimmed(text: &[u8]) -> f64 {
    let trimmed = text.trim_ascii();
    if trimmed.len() == text.len() {
        return f64::NAN;
    }
    fast_float2::parse::<f64, _>(trimmed).unwrap_or(f64::NAN)
}

/// The 1-based line of the row the reader found when it started at byte `offset` of the
/// (decompressed) stream: the lines before `offset`, then the blank lines the reader skipped.
/// Only errors need a line, so the file is read again here rather than lines being counted on
/// every row; 0 if the file can no longer be read.
fn line_at(path: &Path, offset: u64) -> u64 {
    let Ok(mut r) = open(path) else {
        return 0;
    };
    // In blocks, not byte by byte: an error near the end of a long log reads it all again.
    let mut buf = vec![0u8; 1 << 16];
    let (mut at, mut newlines) = (0u64, 0u64);
    loop {
        let n = match r.read(&mut buf) {
            Ok(0) => return newlines + 1,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(_) => return newlines + 1,
        };
        for &b in &buf[..n] {
            if at >= offset && b != b'\n' && b != b'\r' {
                return newlines + 1;
            }
            newlines += u64::from(b == b'\n');
            at += 1;
        }
    }
}

/// The raw row values the reader extracts: t, q, q̇ (if logged), effort.
#[derive(Clone, Copy)]
struct Raw<const N: usize> {
    t: f64,
    q: SVector<f64, N>,
    qd: Option<SVector<f64, N>>,
    tau: SVector<f64, N>,
    /// Byte offset (in the decompressed stream) where the reader started looking for this row:
    /// its line is worked out only when an error needs it ([`LogReader::line_at`]).
    offset: u64,
}

/// A streaming reader of an `N`-joint log: an iterator of samples that stops at the first
/// error (returned as the last item).
pub struct LogReader<const N: usize> {
    file: PathBuf,
    rdr: simd_csv::ZeroCopyReader<Box<dyn Read + Send>>,
    header: Vec<String>,
    time_col: usize,
    time_scale: f64,
    cols: [[usize; N]; 3],
    has_qd: bool,
    torque_gain: SVector<f64, N>,
    dt_tolerance: f64,
    dt: Option<f64>,
    /// Look-ahead for derived velocities: the previous and the current raw rows.
    prev: Option<Raw<N>>,
    cur: Option<Raw<N>>,
    done: bool,
    count: usize,
    /// Resampling: the output period, the logged samples around the next output time (with
    /// the offset of the later one) and the index of the next output sample.
    resample: Option<f64>,
    bracket: Option<(Sample<N>, Sample<N>, u64)>,
    grid_t0: f64,
    grid_k: u64,
}

impl<const N: usize> LogReader<N> {
    /// Opens `path` with the column layout `map`.
    ///
    /// # Errors
    /// [`LogError`] for an unreadable file, a header without the needed columns, duplicate
    /// columns, columns for more joints than the arm has, or a bad motor model.
    pub fn open(path: &Path, map: &ColumnMap) -> Result<Self, LogError> {
        let file = path.to_path_buf();
        if let Some(period) = map.resample {
            if !(period.is_finite() && period > 0.0) {
                return Err(LogError::ResamplePeriod { file, period });
            }
        }
        let mut rdr = simd_csv::ZeroCopyReaderBuilder::new()
            .has_headers(true)
            .delimiter(map.delimiter)
            .buffer_capacity(1 << 16)
            .flexible(false)
            .from_reader(open(path)?);
        let raw_header = rdr.byte_headers().map_err(|e| LogError::Malformed {
            file: file.clone(),
            line: 1,
            message: e.to_string(),
        })?;
        let mut header = Vec::with_capacity(raw_header.len());
        for (c, h) in raw_header.iter().enumerate() {
            let name = std::str::from_utf8(h.trim_ascii()).map_err(|_| LogError::Malformed {
                file: file.clone(),
                line: 1,
                message: format!("column {} of the header is not UTF-8 text", c + 1),
            })?;
            header.push(name.to_string());
        }
        let mut seen = std::collections::HashSet::new();
        for h in header.iter() {
            if !h.is_empty() && !seen.insert(h.as_str()) {
                return Err(LogError::DuplicateColumn {
                    file,
                    column: h.to_string(),
                });
            }
        }
        let find = |name: &str| -> Result<usize, LogError> {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| LogError::MissingColumn {
                    file: path.to_path_buf(),
                    column: name.to_string(),
                    header: header.join(","),
                })
        };
        let (effort_pattern, torque_gain) = match &map.effort {
            Effort::Torque(p) => (p.clone(), SVector::repeat(1.0)),
            Effort::Current {
                pattern,
                gear_ratio,
                torque_constant,
            } => {
                if gear_ratio.len() != N || torque_constant.len() != N {
                    return Err(LogError::MotorModel {
                        file,
                        found: gear_ratio.len().min(torque_constant.len()),
                        dof: N,
                    });
                }
                (
                    pattern.clone(),
                    SVector::from_fn(|i, _| gear_ratio[i] * torque_constant[i]),
                )
            }
        };
        let patterns = [
            map.q.clone(),
            map.qd.clone().unwrap_or_default(),
            effort_pattern,
        ];
        let mut cols = [[0usize; N]; 3];
        for (k, p) in patterns.iter().enumerate() {
            if k == 1 && map.qd.is_none() {
                continue;
            }
            for i in 0..N {
                cols[k][i] = find(&column_name(p, i))?;
            }
            // A column for joint N+1 means the log is of a bigger arm.
            let extra = column_name(p, N);
            if header.contains(&extra) {
                return Err(LogError::ExtraJoint {
                    file,
                    column: extra,
                    joint: N + 1,
                    dof: N,
                });
            }
        }
        let time_col = find(&map.time)?;
        if map.strict {
            let mut used: Vec<usize> = vec![time_col];
            for (k, row) in cols.iter().enumerate() {
                if k == 1 && map.qd.is_none() {
                    continue;
                }
                used.extend(row.iter());
            }
            if let Some((_, h)) = header.iter().enumerate().find(|(c, _)| !used.contains(c)) {
                let expected = std::iter::once(map.time.clone())
                    .chain(
                        patterns
                            .iter()
                            .enumerate()
                            .filter(|(k, _)| *k != 1 || map.qd.is_some())
                            .map(|(_, p)| {
                                format!("{}..{}", column_name(p, 0), column_name(p, N - 1))
                            }),
                    )
                    .collect::<Vec<_>>()
                    .join(",");
                return Err(LogError::UnknownColumn {
                    file,
                    column: h.to_string(),
                    expected,
                });
            }
        }
        Ok(Self {
            time_col,
            file,
            rdr,
            header,
            time_scale: map.time_scale,
            cols,
            has_qd: map.qd.is_some(),
            torque_gain,
            dt_tolerance: if map.resample.is_some() {
                f64::INFINITY
            } else {
                map.dt_tolerance
            },
            dt: None,
            resample: map.resample,
            bracket: None,
            grid_t0: 0.0,
            grid_k: 0,
            prev: None,
            cur: None,
            done: false,
            count: 0,
        })
    }

    /// The sample period, once two samples have been read (the resampling period when
    /// resampling).
    pub fn dt(&self) -> Option<f64> {
        match self.resample {
            Some(p) if self.count > 0 => Some(p),
            _ => self.dt,
        }
    }

    /// Samples returned so far.
    pub fn samples_read(&self) -> usize {
        self.count
    }

    fn read_raw(&mut self) -> Result<Option<Raw<N>>, LogError> {
        let offset = self.rdr.position();
        let record = match self.rdr.read_byte_record() {
            Ok(Some(r)) => r,
            Ok(None) => return Ok(None),
            Err(e) => {
                let message = match e.kind() {
                    simd_csv::ErrorKind::UnequalLengths {
                        expected_len, len, ..
                    } => format!(
                        "{len} fields, expected {expected_len} (a truncated or malformed line)"
                    ),
                    _ => e.to_string(),
                };
                return Err(LogError::Malformed {
                    file: self.file.clone(),
                    line: line_at(&self.file, offset),
                    message,
                });
            }
        };
        // Zero-copy records (SIMD field splitting) and fast-float2: no UTF-8 validation and a
        // correctly rounded parse at a fraction of `str::parse`'s cost (parsing is most of a
        // replay's time).
        let mut bad: Option<usize> = None;
        let mut cell = |c: usize| -> f64 {
            let v = number(record.unquote(c).unwrap_or(b""));
            if v.is_finite() {
                v
            } else {
                bad.get_or_insert(c);
                0.0
            }
        };
        let t = cell(self.time_col) * self.time_scale;
        let mut v = [SVector::<f64, N>::zeros(); 3];
        for k in 0..3 {
            if k == 1 && !self.has_qd {
                continue;
            }
            for i in 0..N {
                v[k][i] = cell(self.cols[k][i]);
            }
        }
        if let Some(c) = bad {
            let value = String::from_utf8_lossy(record.unquote(c).unwrap_or(b"")).into_owned();
            return Err(LogError::BadValue {
                file: self.file.clone(),
                line: line_at(&self.file, offset),
                column: self.header.get(c).map_or("?", String::as_str).to_string(),
                value,
            });
        }
        Ok(Some(Raw {
            t,
            q: v[0],
            qd: self.has_qd.then_some(v[1]),
            tau: v[2].component_mul(&self.torque_gain),
            offset,
        }))
    }

    fn check_time(&mut self, prev: &Raw<N>, next: &Raw<N>) -> Result<(), LogError> {
        let step = next.t - prev.t;
        if !(step > 0.0) {
            return Err(LogError::NonMonotonic {
                file: self.file.clone(),
                line: line_at(&self.file, next.offset),
                t: next.t,
                previous: prev.t,
            });
        }
        match self.dt {
            None => self.dt = Some(step),
            Some(dt) => {
                if (step - dt).abs() > self.dt_tolerance * dt {
                    return Err(LogError::IrregularTime {
                        file: self.file.clone(),
                        line: line_at(&self.file, next.offset),
                        step,
                        dt,
                        tolerance: self.dt_tolerance,
                    });
                }
            }
        }
        Ok(())
    }

    /// The next output sample on the resampling grid t0 + k·period.
    fn next_resampled(&mut self, period: f64) -> Result<Option<Sample<N>>, LogError> {
        if self.bracket.is_none() {
            let Some(a) = self.next_sample()? else {
                return Ok(None);
            };
            let offset = self.prev.map_or(0, |r| r.offset);
            self.grid_t0 = a.t;
            self.bracket = Some((a, a, offset));
        }
        let t = self.grid_t0 + self.grid_k as f64 * period;
        loop {
            let Some((a, b, _)) = self.bracket else {
                return Ok(None);
            };
            if t <= b.t {
                let w = if b.t > a.t {
                    (t - a.t) / (b.t - a.t)
                } else {
                    0.0
                };
                let lerp = |x: &SVector<f64, N>, y: &SVector<f64, N>| x + (y - x) * w;
                self.grid_k += 1;
                return Ok(Some(Sample {
                    t,
                    q: lerp(&a.q, &b.q),
                    qd: lerp(&a.qd, &b.qd),
                    tau: lerp(&a.tau, &b.tau),
                }));
            }
            match self.next_sample()? {
                Some(c) => {
                    let offset = self.prev.map_or(0, |r| r.offset);
                    let max = MAX_GAP_PERIODS * period;
                    if c.t - b.t > max {
                        return Err(LogError::ResampleGap {
                            file: self.file.clone(),
                            line: line_at(&self.file, offset),
                            gap: c.t - b.t,
                            max,
                        });
                    }
                    self.bracket = Some((b, c, offset));
                }
                None => {
                    self.bracket = None;
                    return Ok(None);
                }
            }
        }
    }

    fn next_sample(&mut self) -> Result<Option<Sample<N>>, LogError> {
        if self.cur.is_none() && self.prev.is_none() {
            // First call: fill the look-ahead.
            self.cur = self.read_raw()?;
        }
        let Some(cur) = self.cur else {
            return Ok(None);
        };
        let next = self.read_raw()?;
        if let Some(n) = &next {
            self.check_time(&cur, n)?;
        }
        let qd = match cur.qd {
            Some(qd) => qd,
            None => match (&self.prev, &next) {
                (Some(p), Some(n)) => (n.q - p.q) / (n.t - p.t),
                (None, Some(n)) => (n.q - cur.q) / (n.t - cur.t),
                (Some(p), None) => (cur.q - p.q) / (cur.t - p.t),
                (None, None) => SVector::zeros(),
            },
        };
        self.prev = Some(cur);
        self.cur = next;
        Ok(Some(Sample {
            t: cur.t,
            q: cur.q,
            qd,
            tau: cur.tau,
        }))
    }
}

impl<const N: usize> Iterator for LogReader<N> {
    type Item = Result<Sample<N>, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let next = match self.resample {
            Some(p) => self.next_resampled(p),
            None => self.next_sample(),
        };
        match next {
            Ok(Some(s)) => {
                self.count += 1;
                Some(Ok(s))
            }
            Ok(None) => {
                self.done = true;
                (self.count < 2).then(|| {
                    Err(LogError::TooShort {
                        file: self.file.clone(),
                        found: self.count,
                        needed: 2,
                    })
                })
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

/// Reads a whole `t,q..,qd..,tau..` log of an `N`-joint arm (for tests and small logs; the
/// command-line tools stream with [`LogReader`]).
///
/// # Errors
/// [`LogError`] naming the file, line and column.
pub fn read_log<const N: usize>(path: &Path) -> Result<Vec<Sample<N>>, LogError> {
    read_log_with(path, &ColumnMap::csv())
}

/// As [`read_log`] with another column layout.
///
/// # Errors
/// [`LogError`] naming the file, line and column.
pub fn read_log_with<const N: usize>(
    path: &Path,
    map: &ColumnMap,
) -> Result<Vec<Sample<N>>, LogError> {
    LogReader::<N>::open(path, map)?.collect()
}

/// One labeled intentional push (`push,kind,link,t_start,t_end`).
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// `contact` or `collision`.
    pub kind: String,
    /// The pushed link, 1-based.
    pub link: usize,
    /// When the force starts, s.
    pub t_start: f64,
    /// When it ends, s.
    pub t_end: f64,
}

/// Reads a labels file `push,kind,link,t_start,t_end`.
///
/// # Errors
/// [`LogError`] naming the file, line and column.
pub fn read_labels(path: &Path) -> Result<Vec<Label>, LogError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(open(path)?);
    let file = || path.to_path_buf();
    let header = rdr
        .headers()
        .map_err(|e| LogError::Malformed {
            file: file(),
            line: 1,
            message: e.to_string(),
        })?
        .clone();
    let find = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| LogError::MissingColumn {
                file: file(),
                column: name.to_string(),
                header: header.iter().collect::<Vec<_>>().join(","),
            })
    };
    let (ck, cl, cs, ce) = (
        find("kind")?,
        find("link")?,
        find("t_start")?,
        find("t_end")?,
    );
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| LogError::Malformed {
            file: file(),
            line: e.position().map_or(0, |p| p.line()),
            message: e.to_string(),
        })?;
        let line = rec.position().map_or(0, |p| p.line());
        let num = |c: usize| -> Result<f64, LogError> {
            let text = rec.get(c).unwrap_or("");
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| LogError::BadValue {
                    file: file(),
                    line,
                    column: header.get(c).unwrap_or("?").to_string(),
                    value: text.to_string(),
                })
        };
        let link = num(cl)?;
        if !(link >= 1.0) || link.fract() != 0.0 {
            return Err(LogError::BadValue {
                file: file(),
                line,
                column: "link".into(),
                value: rec.get(cl).unwrap_or("").to_string(),
            });
        }
        let (t_start, t_end) = (num(cs)?, num(ce)?);
        if !(t_end > t_start) {
            return Err(LogError::BadValue {
                file: file(),
                line,
                column: "t_end".into(),
                value: format!("{t_end} (not after t_start = {t_start})"),
            });
        }
        out.push(Label {
            kind: rec.get(ck).unwrap_or("").to_string(),
            link: link as usize,
            t_start,
            t_end,
        });
    }
    Ok(out)
}
