//! Rows on the sample grid: the period is the median step of the first rows; a row off the
//! grid (a step that is not a whole number of periods within the tolerance) is dropped; a
//! short gap (at most [`MAX_GAP_PERIODS`] periods) is filled by linear interpolation; a longer
//! one ends a segment, after which the observers restart. Logs with more than 10 % of their
//! rows off the grid are irregular, not faulty: an error says to resample them.

use std::collections::VecDeque;

use super::error::LogError;
use super::layout::MAX_GAP_PERIODS;
use super::ordered::Ordered;
use super::raw::Raw;
use super::repairs::{Gap, Repairs};
use super::rows::Rows;

/// Off-grid rows tolerated before the share test applies (a few in a short log).
const OFF_GRID_ALLOWANCE: u64 = 8;
/// Largest share of off-grid rows of a log that is still on a grid.
const OFF_GRID_SHARE: f64 = 0.1;

/// The adapter's state.
pub(super) struct Timeline<const N: usize> {
    /// Check the grid (off when the log is resampled: the resampler takes any time stamps).
    on_grid: bool,
    tolerance: f64,
    pub(super) dt: Option<f64>,
    last: Option<Raw<N>>,
    pending: VecDeque<Raw<N>>,
    rows_seen: u64,
}

impl<const N: usize> Timeline<N> {
    pub(super) fn new(on_grid: bool, tolerance: f64) -> Self {
        Self {
            on_grid,
            tolerance,
            dt: None,
            last: None,
            pending: VecDeque::new(),
            rows_seen: 0,
        }
    }

    /// The next row on the grid, `None` at the end.
    pub(super) fn next(
        &mut self,
        ordered: &mut Ordered<N>,
        rows: &mut Rows<N>,
        repairs: &mut Repairs,
    ) -> Result<Option<Raw<N>>, LogError> {
        if let Some(r) = self.pending.pop_front() {
            self.last = Some(r);
            return Ok(Some(r));
        }
        loop {
            let Some(mut r) = ordered.next(rows, repairs)? else {
                return Ok(None);
            };
            self.rows_seen += 1;
            let Some(last) = self.last else {
                self.dt = ordered.first_median_step.filter(|s| *s > 0.0);
                self.last = Some(r);
                return Ok(Some(r));
            };
            let step = r.t - last.t;
            let Some(dt) = self.dt.filter(|_| self.on_grid) else {
                self.last = Some(r);
                return Ok(Some(r));
            };
            let n = (step / dt).round();
            if n < 1.0 || (step - n * dt).abs() > self.tolerance * dt {
                repairs.off_grid += 1;
                if repairs.off_grid > OFF_GRID_ALLOWANCE
                    && repairs.off_grid as f64 > OFF_GRID_SHARE * self.rows_seen as f64
                {
                    return Err(LogError::IrregularTime {
                        file: rows.file.clone(),
                        line: rows.line(r.offset),
                        step,
                        dt,
                        tolerance: self.tolerance,
                    });
                }
                continue;
            }
            if n == 1.0 {
                self.last = Some(r);
                return Ok(Some(r));
            }
            let missing = n as u64 - 1;
            let filled = missing as f64 <= MAX_GAP_PERIODS;
            repairs.add_gap(Gap {
                t_before: last.t,
                t_after: r.t,
                missing,
                filled,
            });
            if filled {
                repairs.filled += missing;
                for k in 1..=missing {
                    let w = k as f64 / n;
                    let lerp = |a: &nalgebra::SVector<f64, N>, b: &nalgebra::SVector<f64, N>| {
                        a + (b - a) * w
                    };
                    self.pending.push_back(Raw {
                        t: last.t + k as f64 * dt,
                        q: lerp(&last.q, &r.q),
                        qd: last.qd.zip(r.qd).map(|(a, b)| lerp(&a, &b)),
                        tau: lerp(&last.tau, &r.tau),
                        offset: r.offset,
                        segment_start: false,
                        early: false,
                    });
                }
                self.pending.push_back(r);
                let first = self.pending.pop_front();
                self.last = first;
                return Ok(first);
            }
            r.segment_start = true;
            self.last = Some(r);
            return Ok(Some(r));
        }
    }
}
