//! The torque moved earlier by a delay of whole periods: the torque logged at t + delay goes
//! with the state at t. A state whose torque was never logged (the last ones, and those just
//! before a gap, across which the k-th next sample is not k periods later) is dropped, so the
//! gap the observers restart after grows by the delay.

use std::collections::VecDeque;

use crate::log::Sample;

/// `delay` in whole periods of `dt` (0 for less than half a period, or no period).
pub(super) fn periods(delay: f64, dt: f64) -> usize {
    if delay > 0.0 && dt > 0.0 {
        (delay / dt).round() as usize
    } else {
        0
    }
}

/// States held until the torque logged `delay` after them arrives: push every sample in
/// time order, then pop what is ready. Its buffer holds at most the delay's periods + 1
/// samples, allocated once where the period is known at the start.
#[derive(Clone, Debug)]
pub struct TorqueDelay<const N: usize> {
    delay: f64,
    held: VecDeque<Sample<N>>,
}

impl<const N: usize> TorqueDelay<N> {
    /// A delay of `delay` s; `dt` is the sample period if it is known now (a log reader learns
    /// it from the first rows).
    pub fn new(delay: f64, dt: Option<f64>) -> Self {
        let k = dt.map_or(1, |dt| periods(delay, dt));
        Self {
            delay,
            held: VecDeque::with_capacity(k + 2),
        }
    }

    /// The next sample in time order.
    #[inline]
    pub fn push(&mut self, s: Sample<N>) {
        self.held.push_back(s);
    }

    /// The next state with its delayed torque, if it has arrived; `dt` is the sample period
    /// (`None`: not known yet, so nothing is ready). A delay under half a period moves
    /// nothing.
    pub fn pop(&mut self, dt: Option<f64>) -> Option<Sample<N>> {
        let dt = dt?;
        let k = periods(self.delay, dt);
        if k == 0 {
            return self.held.pop_front();
        }
        while self.held.len() > k {
            let (first, later) = (self.held[0], self.held[k]);
            self.held.pop_front();
            if (later.t - first.t - k as f64 * dt).abs() <= 0.5 * dt {
                return Some(Sample {
                    tau: later.tau,
                    ..first
                });
            }
        }
        None
    }
}
