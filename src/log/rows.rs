//! The row reader: the header resolved against the layout, then rows of parsed, checked cells.

use std::io::Read;
use std::path::{Path, PathBuf};

use nalgebra::SVector;

use super::bag::{BagRows, MCAP_MAGIC};
use super::error::LogError;
use super::layout::{column_name, ColumnMap, Effort};
use super::raw::Raw;
use super::source::{line_at, open, open_blank_separated, written_number, LineBound};

/// The rows of a log as they are written: header resolved once, every cell parsed and checked,
/// currents turned into torques; or a ROS 2 bag's joint-state messages as rows.
pub(super) struct Rows<const N: usize> {
    pub(super) file: PathBuf,
    source: Source<N>,
}

// One per open log, never copied: the text reader's size is no cost.
#[allow(clippy::large_enum_variant)]
enum Source<const N: usize> {
    Text {
        rdr: simd_csv::ZeroCopyReader<Box<dyn Read + Send>>,
        layout: RowLayout<N>,
        /// A log without a header: its first line, parsed, returned first.
        first: Option<Raw<N>>,
    },
    Bag(BagRows<N>),
}

/// Where each quantity is in a row and how it is scaled.
struct RowLayout<const N: usize> {
    file: PathBuf,
    header: Vec<String>,
    time_col: usize,
    time_scale: f64,
    cols: [[usize; N]; 3],
    has_qd: bool,
    /// The arm's channel correction with the file's units folded in.
    correction: super::ChannelCorrection<N>,
}

impl<const N: usize> Rows<N> {
    /// Opens `path` with the column layout `map`.
    ///
    /// # Errors
    /// [`LogError`] for an unreadable file, a header without the needed columns, duplicate
    /// columns, columns for more joints than the arm has, or a bad motor model.
    pub(super) fn open(path: &Path, map: &ColumnMap<N>) -> Result<Self, LogError> {
        let file = path.to_path_buf();
        if let Some(period) = map.resample {
            if !(period.is_finite() && period > 0.0) {
                return Err(LogError::ResamplePeriod { file, period });
            }
        }
        let mut source = open(path)?;
        let mut magic = [0u8; 8];
        let mut got = 0;
        while got < magic.len() {
            match source.read(&mut magic[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(source) => return Err(LogError::Io { file, source }),
            }
        }
        if magic[..got] == *MCAP_MAGIC {
            // The reader wants the whole file, magic included.
            let source: Box<dyn Read + Send> = Box::new(std::io::Cursor::new(magic).chain(source));
            let bag = BagRows::open(path, source, map)?;
            return Ok(Self {
                file,
                source: Source::Bag(bag),
            });
        }
        drop(source);
        if map.bag.given {
            return Err(LogError::BagOnly { file });
        }
        let (source, delimiter) = if map.blank_separated {
            (open_blank_separated(path)?, b',')
        } else {
            (open(path)?, map.delimiter)
        };
        let source: Box<dyn Read + Send> = Box::new(LineBound::new(source));
        let mut rdr = simd_csv::ZeroCopyReaderBuilder::new()
            .has_headers(true)
            .delimiter(delimiter)
            .buffer_capacity(1 << 16)
            .flexible(false)
            .from_reader(source);
        let raw_header = rdr.byte_headers().map_err(|e| LogError::Malformed {
            file: file.clone(),
            line: 1,
            message: e.to_string(),
        })?;
        // Without a header the first line is data: its cells are kept to parse as the first
        // row, and the columns are named by number.
        let first_line: Option<Vec<Vec<u8>>> =
            (!map.header).then(|| raw_header.iter().map(|c| c.to_vec()).collect());
        let numbered: Vec<Vec<u8>> = (1..=raw_header.len())
            .map(|c| c.to_string().into_bytes())
            .collect();
        let names: Vec<&[u8]> = if map.header {
            raw_header.iter().collect()
        } else {
            numbered.iter().map(Vec::as_slice).collect()
        };
        let mut header = Vec::with_capacity(names.len());
        let count = names.len();
        for (c, h) in names.into_iter().enumerate() {
            let name = std::str::from_utf8(h.trim_ascii()).map_err(|_| LogError::Malformed {
                file: file.clone(),
                line: 1,
                message: format!("column {} of the header is not UTF-8 text", c + 1),
            })?;
            // A quoted name is its text (`"q1"` is q1, `""` inside one is a quote).
            let name = match name.strip_prefix('"').and_then(|n| n.strip_suffix('"')) {
                Some(inner) => inner.replace("\"\"", "\""),
                None => name.to_string(),
            };
            if map.header && count == 1 && name.as_bytes().contains(&delimiter) {
                return Err(LogError::Malformed {
                    file: file.clone(),
                    line: 1,
                    message: format!(
                        "the header is one column `{}`: its names are quoted together; quote each name apart, or none",
                        super::clip(&name)
                    ),
                });
            }
            header.push(name);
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
        let (effort_pattern, effort_gain) = match &map.effort {
            Effort::Torque(p) => (p.clone(), SVector::repeat(1.0)),
            Effort::Current { pattern, motor } => {
                if let Err(e) = motor.validate() {
                    return Err(LogError::MotorModel {
                        file,
                        message: e.to_string(),
                    });
                }
                (pattern.clone(), motor.torque_per_amp())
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
            // A column for joint N+1 means the log is of a bigger arm (columns named by
            // number say nothing of it).
            let extra = column_name(p, N);
            if map.header && header.contains(&extra) {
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
        let layout = RowLayout {
            time_col,
            file: file.clone(),
            header,
            time_scale: map.time_scale,
            cols,
            has_qd: map.qd.is_some(),
            correction: crate::log::ChannelCorrection::of(map)
                .encoded(map.angle_unit.to_rad(), &effort_gain),
        };
        let first = match first_line {
            Some(cells) => Some(layout.parse(|c| cells.get(c).map(Vec::as_slice), 0)?),
            None => None,
        };
        Ok(Self {
            file,
            source: Source::Text { rdr, layout, first },
        })
    }

    /// Why the log ended before its end, if it did (a bag cut short).
    pub(super) fn truncated(&self) -> Option<&String> {
        match &self.source {
            Source::Bag(b) => b.truncated.as_ref(),
            Source::Text { .. } => None,
        }
    }

    /// The line an error at `offset` names: of a text log, its line; of a bag, the number of
    /// the message on the topic (a bag has no lines).
    pub(super) fn line(&self, offset: u64) -> u64 {
        match self.source {
            Source::Bag(_) => offset,
            Source::Text { .. } => line_at(&self.file, offset),
        }
    }

    /// The next row, `None` at the end of the file.
    pub(super) fn next_row(&mut self) -> Result<Option<Raw<N>>, LogError> {
        let (rdr, layout, first) = match &mut self.source {
            Source::Bag(b) => return b.next_row(),
            Source::Text { rdr, layout, first } => (rdr, layout, first),
        };
        if let Some(r) = first.take() {
            return Ok(Some(r));
        }
        let offset = rdr.position();
        let record = match rdr.read_byte_record() {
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
        layout.parse(|c| record.unquote(c), offset).map(Some)
    }
}

impl<const N: usize> RowLayout<N> {
    /// One row from its cells (`cell(c)` the bytes of column c).
    fn parse<'a>(
        &self,
        cell_bytes: impl Fn(usize) -> Option<&'a [u8]>,
        offset: u64,
    ) -> Result<Raw<N>, LogError> {
        // Zero-copy records (SIMD field splitting) and fast-float2: no UTF-8 validation and a
        // correctly rounded parse at a fraction of `str::parse`'s cost (parsing is most of a
        // replay's time).
        let mut bad: Option<usize> = None;
        // A data cell may hold a non-finite number (`nan`, `inf`): the sample goes on to the
        // monitor, which rejects, bridges and reports it. A cell that is no number at all is
        // an error naming the line and column, and so is a time that is not finite.
        let mut cell = |c: usize| -> f64 {
            match written_number(cell_bytes(c).unwrap_or(b"")) {
                Some(v) => v,
                None => {
                    bad.get_or_insert(c);
                    0.0
                }
            }
        };
        let t = cell(self.time_col) * self.time_scale;
        let t_bad = !t.is_finite();
        let mut v = [SVector::<f64, N>::zeros(); 3];
        for k in 0..3 {
            if k == 1 && !self.has_qd {
                continue;
            }
            for i in 0..N {
                v[k][i] = cell(self.cols[k][i]);
            }
        }
        if t_bad {
            bad = Some(bad.map_or(self.time_col, |c| c.min(self.time_col)));
        }
        if let Some(c) = bad {
            let value = String::from_utf8_lossy(cell_bytes(c).unwrap_or(b"")).into_owned();
            return Err(LogError::BadValue {
                file: self.file.clone(),
                line: line_at(&self.file, offset),
                column: self.header.get(c).map_or("?", String::as_str).to_string(),
                value,
            });
        }
        Ok(Raw {
            t,
            q: self.correction.q(&v[0]),
            qd: self.has_qd.then(|| self.correction.qd(&v[1])),
            tau: self.correction.tau(&v[2]),
            offset,
            segment_start: false,
            early: false,
        })
    }
}
