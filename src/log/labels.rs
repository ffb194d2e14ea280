//! The labels of a calibration log: which intervals hold an intentional push.

use std::path::Path;

use super::error::LogError;
use super::source::open;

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
            return Err(LogError::OutOfRange {
                file: file(),
                line,
                column: "link".into(),
                value: rec.get(cl).unwrap_or("").to_string(),
                expected: "a link's number, 1 for the first".into(),
            });
        }
        let (t_start, t_end) = (num(cs)?, num(ce)?);
        if !(t_end > t_start) {
            return Err(LogError::OutOfRange {
                file: file(),
                line,
                column: "t_end".into(),
                value: rec.get(ce).unwrap_or("").to_string(),
                expected: format!("a time after t_start = {t_start} s"),
            });
        }
        let kind = rec.get(ck).unwrap_or("");
        if kind != "contact" && kind != "collision" {
            return Err(LogError::OutOfRange {
                file: file(),
                line,
                column: "kind".into(),
                value: kind.to_string(),
                expected: "contact or collision".into(),
            });
        }
        out.push(Label {
            kind: rec.get(ck).unwrap_or("").to_string(),
            link: link as usize,
            t_start,
            t_end,
        });
    }
    if out.is_empty() {
        return Err(LogError::Malformed {
            file: file(),
            line: 1,
            message: "no labels: a log with pushes needs at least one labelled push (a log without any is a --free log)".into(),
        });
    }
    Ok(out)
}

/// Checks a log's labels against the log: each names a link of the arm (1…`joints`) and
/// overlaps the log's time span. Otherwise a push would be taken as collision-free data (its
/// force raising N1) or a label would name a link the arm does not have.
///
/// # Errors
/// [`LogError::OutOfRange`] naming the labels file, the label's number (1-based, as its line
/// less the header) and what is wrong.
pub fn check_labels(
    path: &Path,
    labels: &[Label],
    span: (f64, f64),
    joints: usize,
) -> Result<(), LogError> {
    for (k, l) in labels.iter().enumerate() {
        let line = k as u64 + 2;
        if l.link > joints {
            return Err(LogError::OutOfRange {
                file: path.to_path_buf(),
                line,
                column: "link".into(),
                value: l.link.to_string(),
                expected: format!("a link of the arm, 1…{joints}"),
            });
        }
        if !(l.t_end > span.0 && l.t_start < span.1) {
            return Err(LogError::OutOfRange {
                file: path.to_path_buf(),
                line,
                column: "t_start".into(),
                value: format!("{}…{} s", l.t_start, l.t_end),
                expected: format!("a push within its log, which spans {}…{} s", span.0, span.1),
            });
        }
    }
    Ok(())
}
