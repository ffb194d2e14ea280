//! Joint logs as the sessions and most loggers write them: a CSV with a header
//! `t,q1..qN,qd1..qdN,tau1..tauN` (SI units), plain or gzip-compressed (`.gz`).
//!
//! Every error names the file, the line and the column, and what was expected.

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
    /// Measured joint (motor) torques, N·m.
    pub tau: SVector<f64, N>,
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
    #[error("{file}: line 1: missing column `{column}` (expected a header t,q1..q{n},qd1..qd{n},tau1..tau{n})")]
    MissingColumn {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
        /// The arm's DOF.
        n: usize,
    },
    /// A column appears twice in the header.
    #[error("{file}: line 1: column `{column}` appears twice")]
    DuplicateColumn {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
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
    /// A row has the wrong number of cells or is malformed.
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
    /// The log has no samples.
    #[error("{file}: no samples")]
    Empty {
        /// The file.
        file: PathBuf,
    },
}

fn open(path: &Path) -> Result<Box<dyn Read>, LogError> {
    let f = File::open(path).map_err(|source| LogError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    let r = BufReader::new(f);
    if path.extension().is_some_and(|e| e == "gz") {
        Ok(Box::new(flate2::read::GzDecoder::new(r)))
    } else {
        Ok(Box::new(r))
    }
}

/// Reads a whole `t,q..,qd..,tau..` log of an `N`-joint arm.
///
/// # Errors
/// [`LogError`] naming the file, line and column.
pub fn read_log<const N: usize>(path: &Path) -> Result<Vec<Sample<N>>, LogError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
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
    let find = |name: &str| -> Result<usize, LogError> {
        let mut hits = header.iter().enumerate().filter(|(_, h)| *h == name);
        let first = hits.next().ok_or_else(|| LogError::MissingColumn {
            file: file(),
            column: name.to_string(),
            n: N,
        })?;
        if hits.next().is_some() {
            return Err(LogError::DuplicateColumn {
                file: file(),
                column: name.to_string(),
            });
        }
        Ok(first.0)
    };
    let t_col = find("t")?;
    let mut cols = [[0usize; N]; 3];
    for (k, prefix) in ["q", "qd", "tau"].iter().enumerate() {
        for i in 0..N {
            cols[k][i] = find(&format!("{prefix}{}", i + 1))?;
        }
    }
    let mut out = Vec::new();
    let mut record = csv::StringRecord::new();
    let mut previous = f64::NEG_INFINITY;
    loop {
        let more = rdr
            .read_record(&mut record)
            .map_err(|e| LogError::Malformed {
                file: file(),
                line: e.position().map_or(0, |p| p.line()),
                message: e.to_string(),
            })?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, |p| p.line());
        let cell = |c: usize| -> Result<f64, LogError> {
            let text = record.get(c).unwrap_or("");
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(LogError::BadValue {
                    file: file(),
                    line,
                    column: header.get(c).unwrap_or("?").to_string(),
                    value: text.to_string(),
                }),
            }
        };
        let t = cell(t_col)?;
        if !(t > previous) {
            return Err(LogError::NonMonotonic {
                file: file(),
                line,
                t,
                previous,
            });
        }
        previous = t;
        let mut v = [SVector::<f64, N>::zeros(); 3];
        for k in 0..3 {
            for i in 0..N {
                v[k][i] = cell(cols[k][i])?;
            }
        }
        out.push(Sample {
            t,
            q: v[0],
            qd: v[1],
            tau: v[2],
        });
    }
    if out.is_empty() {
        return Err(LogError::Empty { file: file() });
    }
    Ok(out)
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
                n: 0,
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
        out.push(Label {
            kind: rec.get(ck).unwrap_or("").to_string(),
            link: link as usize,
            t_start: num(cs)?,
            t_end: num(ce)?,
        });
    }
    Ok(out)
}
