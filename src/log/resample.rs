//! Resampling onto a fixed period: each output sample on the grid t0 + k·period is the linear
//! interpolation of q, q̇ and τ between the two logged samples around it. Nothing is
//! interpolated across a gap longer than [`MAX_GAP_PERIODS`] periods: it ends a segment, and
//! the grid resumes at its first point after the gap.

use nalgebra::SVector;

use super::error::LogError;
use super::layout::MAX_GAP_PERIODS;
use super::repairs::Gap;
use super::Sample;

/// The adapter's state: the logged samples around the next output time (with the byte offset
/// of the later one) and the grid.
pub(super) struct Resampler<const N: usize> {
    pub(super) period: f64,
    bracket: Option<(Sample<N>, Sample<N>, u64)>,
    grid_t0: f64,
    grid_k: u64,
    /// A gap that ended a segment at the last call, for the reader's record.
    pub(super) gap: Option<Gap>,
}

impl<const N: usize> Resampler<N> {
    pub(super) fn new(period: f64) -> Self {
        Self {
            period,
            bracket: None,
            grid_t0: 0.0,
            grid_k: 0,
            gap: None,
        }
    }

    /// The next output sample, drawing logged samples (with their offsets) from `source`.
    pub(super) fn next(
        &mut self,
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
        let mut t = self.grid_t0 + self.grid_k as f64 * period;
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
                    if c.t - b.t > MAX_GAP_PERIODS * period {
                        // A new segment from c, on the same grid.
                        self.gap = Some(Gap {
                            t_before: b.t,
                            t_after: c.t,
                            missing: ((c.t - b.t) / period).round() as u64 - 1,
                            filled: false,
                        });
                        self.grid_k = ((c.t - self.grid_t0) / period).ceil() as u64;
                        t = self.grid_t0 + self.grid_k as f64 * period;
                        self.bracket = Some((c, c, offset));
                        continue;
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
