//! Rows back in time order: a logger that writes some rows early (or twice) is repaired within
//! a bounded window of rows; a row older than everything already handed on is an error, since
//! the window could not sort it.

use std::collections::VecDeque;

use super::error::LogError;
use super::raw::Raw;
use super::repairs::Repairs;
use super::rows::Rows;

/// The adapter: up to `window` rows held, sorted by time.
pub(super) struct Ordered<const N: usize> {
    buf: VecDeque<Raw<N>>,
    window: usize,
    last_out: Option<f64>,
    eof: bool,
    /// An error of the rows, given once the rows before it have been handed on.
    error: Option<LogError>,
    /// The median step of the first window of rows, once it has been read.
    pub(super) first_median_step: Option<f64>,
}

impl<const N: usize> Ordered<N> {
    pub(super) fn new(window: usize) -> Self {
        Self {
            buf: VecDeque::with_capacity(window + 1),
            window: window.max(1),
            last_out: None,
            eof: false,
            error: None,
            first_median_step: None,
        }
    }

    /// The next row in time order, `None` at the end.
    pub(super) fn next(
        &mut self,
        rows: &mut Rows<N>,
        repairs: &mut Repairs,
    ) -> Result<Option<Raw<N>>, LogError> {
        while !self.eof && self.buf.len() <= self.window {
            let row = rows.next_row().and_then(|r| match r {
                Some(r) => self.insert(r, rows, repairs).map(|_| true),
                None => Ok(false),
            });
            match row {
                Ok(true) => {}
                Ok(false) => self.eof = true,
                Err(e) => {
                    // The rows before the error are handed on first, as without the window.
                    self.error = Some(e);
                    self.eof = true;
                }
            }
        }
        if self.first_median_step.is_none() {
            self.first_median_step = Some(self.median_step());
        }
        match self.buf.pop_front() {
            Some(r) => {
                self.last_out = Some(r.t);
                Ok(Some(r))
            }
            None => match self.error.take() {
                Some(e) => Err(e),
                None => Ok(None),
            },
        }
    }

    fn insert(&mut self, r: Raw<N>, rows: &Rows<N>, repairs: &mut Repairs) -> Result<(), LogError> {
        if let Some(last) = self.last_out {
            if r.t == last {
                repairs.duplicates += 1;
                return Ok(());
            }
            if r.t < last {
                return Err(LogError::NonMonotonic {
                    file: rows.file.clone(),
                    line: rows.line(r.offset),
                    t: r.t,
                    previous: last,
                    window: self.window,
                });
            }
        }
        match self.buf.back() {
            // Nearly every row: later than all held.
            Some(b) if r.t > b.t => self.buf.push_back(r),
            None => self.buf.push_back(r),
            Some(_) => {
                let at = self.buf.partition_point(|x| x.t < r.t);
                if self.buf.get(at).is_some_and(|x| x.t == r.t) {
                    repairs.duplicates += 1;
                } else {
                    // The rows now after it were written too early: each is counted once.
                    for x in self.buf.range_mut(at..) {
                        if !x.early {
                            x.early = true;
                            repairs.reordered += 1;
                        }
                    }
                    self.buf.insert(at, r);
                }
            }
        }
        Ok(())
    }

    /// The median of the positive steps between the rows held (0 if there are none).
    fn median_step(&self) -> f64 {
        let mut steps: Vec<f64> = self
            .buf
            .iter()
            .zip(self.buf.iter().skip(1))
            .map(|(a, b)| b.t - a.t)
            .filter(|s| *s > 0.0)
            .collect();
        if steps.is_empty() {
            return 0.0;
        }
        steps.sort_by(f64::total_cmp);
        steps[steps.len() / 2]
    }
}
