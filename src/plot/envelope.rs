//! The traces of a replay as a min/max envelope over time bins whose width doubles whenever
//! there are more than [`MAX_BINS`]: a plot of an hour-long log takes as little memory as one
//! of a minute.

/// Most bins kept per trace.
pub const MAX_BINS: usize = 4096;

pub(super) const SERIES: usize = 4; // LPOB, impact band, N1, true external torque (NaN: unknown)
pub(super) const N: usize = 6;

#[derive(Clone, Copy, Debug)]
pub(super) struct Bin {
    pub(super) t: f64,
    pub(super) lo: [[f64; N]; SERIES],
    pub(super) hi: [[f64; N]; SERIES],
    count: usize,
}

/// A streaming min/max envelope of the residual traces.
#[derive(Debug)]
pub struct Envelope {
    pub(super) bins: Vec<Bin>,
    width: usize,
}

impl Default for Envelope {
    fn default() -> Self {
        Self::new()
    }
}

impl Envelope {
    /// Empty.
    pub fn new() -> Self {
        Self {
            bins: Vec::with_capacity(MAX_BINS + 1),
            width: 1,
        }
    }

    /// One sample: time, LPOB, impact band, the N1 in force.
    pub fn push(&mut self, t: f64, lpob: &[f64; N], impact: &[f64; N], n1: &[f64; N]) {
        self.push_with_truth(t, lpob, impact, n1, &[f64::NAN; N]);
    }

    /// One sample with the true external torque (simulations).
    pub fn push_with_truth(
        &mut self,
        t: f64,
        lpob: &[f64; N],
        impact: &[f64; N],
        n1: &[f64; N],
        truth: &[f64; N],
    ) {
        let v = [*lpob, *impact, *n1, *truth];
        match self.bins.last_mut() {
            Some(b) if b.count < self.width => {
                for s in 0..SERIES {
                    for j in 0..N {
                        // NaN-aware: a NaN bin stays NaN only until a number arrives.
                        b.lo[s][j] = if b.lo[s][j].is_nan() {
                            v[s][j]
                        } else {
                            b.lo[s][j].min(v[s][j])
                        };
                        b.hi[s][j] = if b.hi[s][j].is_nan() {
                            v[s][j]
                        } else {
                            b.hi[s][j].max(v[s][j])
                        };
                    }
                }
                b.count += 1;
            }
            _ => self.bins.push(Bin {
                t,
                lo: v,
                hi: v,
                count: 1,
            }),
        }
        if self.bins.len() > MAX_BINS {
            let merged: Vec<Bin> = self
                .bins
                .chunks(2)
                .map(|c| {
                    let mut b = c[0];
                    if let Some(o) = c.get(1) {
                        for s in 0..SERIES {
                            for j in 0..N {
                                b.lo[s][j] = b.lo[s][j].min(o.lo[s][j]);
                                b.hi[s][j] = b.hi[s][j].max(o.hi[s][j]);
                            }
                        }
                        b.count += o.count;
                    }
                    b
                })
                .collect();
            self.bins = merged;
            self.width *= 2;
        }
    }

    pub(super) fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }
}
