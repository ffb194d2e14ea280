//! A hold: rejected samples bridged by the last valid one, and the bound of what it can have
//! left in the LPOB once a valid sample ends it (what the supervisor's warm-up after a hold
//! discounts, and no more).

use nalgebra::SVector;

use super::super::input::admission::Held;
use super::ResidualMonitor;
use crate::dynamics::{JointFriction, ObserverDynamics, ObserverTerms};
use crate::scalar::Scalar;
use crate::transfer::ConvolutionFilter;

/// How many times the bound of what a hold leaves in the LPOB the warm-up's override adds:
/// the bound extrapolates the inputs' change over the period before the hold, which noise
/// and the motion's own curvature can exceed.
pub const HOLD_MARGIN: f64 = 2.0;

/// A hold in progress: how many samples it has bridged, and per joint Σ over the LPOB's
/// inputs (P, G + F − Cᵀq̇, τ) of its path's gain after the pulse × the input's change over
/// the period before the hold, N·m.
#[derive(Clone, Copy, Debug)]
pub(super) struct Hold<T: Scalar, const N: usize> {
    pub(super) samples: u32,
    pub(super) rate: SVector<T, N>,
}

impl<T, D, Fr, L, B, const OL: usize, const OB: usize, const N: usize>
    ResidualMonitor<T, D, Fr, L, B, OL, OB, N>
where
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    L: ConvolutionFilter<T, OL>,
    B: ConvolutionFilter<T, OB>,
{
    /// A held sample went through the observers (`terms` its own): the hold begins at it,
    /// or lasts one more.
    #[inline(never)]
    pub(super) fn hold_sample(&mut self, held: &Held<T, N>, terms: &ObserverTerms<T, N>) {
        if let Some(h) = self.hold.as_mut() {
            h.samples += 1;
            return;
        }
        // How fast the inputs were changing: from the valid sample before the held one (none
        // at a segment's first sample, where the warm-up of its start is in force anyway).
        let rate = if let Some(&before) = self.input.held_before() {
            let t0 = self.dynamics.observer_terms(&before.q, &before.qd);
            let (m0, m1) = (
                self.model_input(&before.qd, &t0),
                self.model_input(&held.qd, terms),
            );
            let g = self.lpob.hold_gains();
            SVector::from_fn(|i, _| {
                g.momentum * (terms.momentum[i] - t0.momentum[i]).abs()
                    + g.model * (m1[i] - m0[i]).abs()
                    + g.torque * (held.tau[i] - before.tau[i]).abs()
            })
        } else {
            SVector::zeros()
        };
        self.hold = Some(Hold { samples: 1, rate });
    }

    /// At a fresh sample: if it ends a hold of n samples, sets
    /// [`hold_transient`](Self::hold_transient) and says so. The inputs at the m-th held
    /// sample were off by about m × their change per period before the hold, so the hold left
    /// at most Σ_m m = n(n + 1)/2 times that change through each path's gain, times
    /// [`HOLD_MARGIN`]. The change across the hold itself is not used: it holds whatever force
    /// began meanwhile, which must be seen, not discounted.
    #[inline(always)]
    pub(super) fn end_hold(&mut self) -> bool {
        match self.hold.take() {
            None => false,
            Some(h) => {
                let n = f64::from(h.samples);
                self.hold_transient = h.rate * T::of_f64(HOLD_MARGIN * n * (n + 1.0) / 2.0);
                true
            }
        }
    }

    /// What the last hold can have left in the LPOB, N·m per joint: [`HOLD_MARGIN`] × its
    /// bound (see [`crate::supervisor`]), set at the first valid sample after it.
    pub fn hold_transient(&self) -> &SVector<T, N> {
        &self.hold_transient
    }
}
