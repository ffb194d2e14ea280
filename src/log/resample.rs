//! Resampling onto a fixed period: each output sample on the grid t0 + k·period is the linear
//! interpolation of q, q̇ and τ between the two logged samples around it. A gap longer than
//! [`MAX_GAP_PERIODS`] periods is an error: nothing can be interpolated across it.

use nalgebra::SVector;

use super::error::LogError;
use super::layout::MAX_GAP_PERIODS;
use super::source::line_at;
use super::Sample;
use std::path::Path;

/// The adapter's state: the logged samples around the next output time (with the byte offset
/// of the later one) and the grid.
pub(super) struct Resampler<const N: usize> {
    pub(super) period: f64,
    bracket: Option<(Sample<N>, Sample<N>, u64)>,
    grid_t0: f64,
    grid_k: u64,
}

impl<const N: usize> Resampler<N> {
    pub(super) fn new(period: f64) -> Self {
        Self {
            period,
            bracket: None,
            grid_t0: 0.0,
            grid_k: 0,
        }
    }

    /// The next output sample, drawing logged samples (with their offsets) from `source`.
    pub(super) fn next(
        &mut self,
        file: &Path,
        mut source: impl FnMut() -> Result<Option<(Sample<N>, u64)>, LogError>,
    ) -> Result<Option<Sample<N>>, LogError> {
        let period = self.period;
        if self.bracket.is_none() {
            let Some((a, offset)) = source()? else {
                return Ok(None);
            };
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
            match source()? {
                Some((c, offset)) => {
                    let max = MAX_GAP_PERIODS * period;
                    if c.t - b.t > max {
                        return Err(LogError::ResampleGap {
                            file: file.to_path_buf(),
                            line: line_at(file, offset),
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
}
