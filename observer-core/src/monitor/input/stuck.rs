//! A channel that stopped changing (issue 17): a frozen encoder, drive or bus value.
//!
//! A stuck velocity is the most harmful input fault: while the arm accelerates, the frozen q̇
//! takes M·q̈ out of the momentum's change at once, and the observers read that as the external
//! torque that would stop the joint. No limit catches it (the value is plausible) and neither
//! does the position step check (q moves by what the frozen velocity roughly says, row after
//! row). What gives it away is that it repeats *bit for bit*: a measured value carries noise and
//! quantization, and repeats in a row only as often as the logger's resolution allows. How
//! often that is depends on the arm and the logger, so the limit is calibrated per channel
//! ([`StuckLimits::from_longest`]) from the longest run of repeats the calibration logs show.
//!
//! A run within the limit may still be a frozen channel, and one frozen velocity row during a
//! strong acceleration already opens a false contact: the observer passes the momentum with
//! the filter's gain f(0) (122 /s for the LPOB), so a sample's M·q̈·dt error at 2 rad/s² on the
//! UR5's shoulder reads as 0.7 N·m. So a position or velocity that repeats (from its
//! [`REPAIR_FROM`]th repeat in a row) is replaced by its prediction ([`StuckChannels`]): the
//! position by the last one moved by the velocities (trapezoid rule), the velocity by the last
//! one moved by its recent trend. For a value that truly repeated (noise and quantization) the
//! two differ by about the channel's noise; for a frozen one the prediction is far better. Only
//! channels whose calibrated limit is at most [`PREDICTED_UP_TO`] are predicted: where a
//! calibration shows long runs, repeats are real. A
//! torque is not predicted: its trend is as noisy as the value, and a frozen torque errs by the
//! torque's change alone, not by a force.

use nalgebra::SVector;

use super::fault::{FaultReason, SampleFault, Signal};
use crate::scalar::Scalar;
use crate::validate::ConfigError;

/// Per input channel (q, q̇, τ of each joint), a number of consecutive samples that repeat the
/// previous value bit for bit. As [`SampleLimits::stuck`](super::SampleLimits::stuck) it is the
/// most a channel may show: one more repeat in a row is a stuck channel. As
/// [`RepeatTracker::longest`] it is what a log showed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct StuckLimits<const N: usize> {
    /// Joint positions q.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    pub position: [u32; N],
    /// Joint velocities q̇.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    pub velocity: [u32; N],
    /// Motor torques τ (or currents).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    pub torque: [u32; N],
}

impl<const N: usize> Default for StuckLimits<N> {
    /// No check: a channel may repeat for ever (what a monitor without calibrated limits does,
    /// since a noiseless or coarsely quantized channel repeats for seconds at rest).
    fn default() -> Self {
        Self::OFF
    }
}

/// How many more repeats in a row than the calibration showed a channel may show, as a
/// factor and a constant: runs of a noisy, quantized value are geometric, so a log 100 times
/// longer than the calibration shows a longest run only a few rows longer; twice the longest
/// plus two leaves room for that without letting a frozen channel run long.
pub const STUCK_FACTOR: u32 = 2;
/// See [`STUCK_FACTOR`].
pub const STUCK_ALLOWANCE: u32 = 2;

impl<const N: usize> StuckLimits<N> {
    /// No check on any channel.
    pub const OFF: Self = Self {
        position: [u32::MAX; N],
        velocity: [u32::MAX; N],
        torque: [u32::MAX; N],
    };

    /// The limits for logs like those whose longest runs are `longest`:
    /// [`STUCK_FACTOR`] × the run + [`STUCK_ALLOWANCE`] per channel.
    pub fn from_longest(longest: &Self) -> Self {
        let of = |r: &[u32; N]| {
            r.map(|r| {
                r.saturating_mul(STUCK_FACTOR)
                    .saturating_add(STUCK_ALLOWANCE)
            })
        };
        Self {
            position: of(&longest.position),
            velocity: of(&longest.velocity),
            torque: of(&longest.torque),
        }
    }

    /// Whether any channel is checked.
    pub fn is_off(&self) -> bool {
        *self == Self::OFF
    }

    /// Checks every limit is ≥ 1 (a channel with no repeat allowed would fail on any quantized
    /// value at rest).
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the first limit that is 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("stuck.position", &self.position),
            ("stuck.velocity", &self.velocity),
            ("stuck.torque", &self.torque),
        ] {
            if v.contains(&0) {
                return Err(ConfigError::OutOfRange {
                    field,
                    value: 0.0,
                    expected: "a number of repeated samples ≥ 1",
                });
            }
        }
        Ok(())
    }

    fn channels(&self) -> [&[u32; N]; 3] {
        [&self.position, &self.velocity, &self.torque]
    }
}

/// The runs of bit-identical values of each input channel, sample by sample: the monitor's
/// stuck-channel check, and a calibration's count of what its logs show. Allocation-free.
#[derive(Clone, Copy, Debug)]
pub struct RepeatTracker<T: Scalar, const N: usize> {
    last: [SVector<T, N>; 3],
    /// The current run of each channel (q, q̇, τ).
    pub(crate) run: [[u32; N]; 3],
    longest: [[u32; N]; 3],
    has_last: bool,
}

impl<T: Scalar, const N: usize> Default for RepeatTracker<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Scalar, const N: usize> RepeatTracker<T, N> {
    /// No sample seen.
    pub fn new() -> Self {
        Self {
            last: [SVector::zeros(); 3],
            run: [[0; N]; 3],
            longest: [[0; N]; 3],
            has_last: false,
        }
    }

    /// Starts a new log: the next sample repeats nothing (the longest runs are kept).
    pub fn restart(&mut self) {
        self.run = [[0; N]; 3];
        self.has_last = false;
    }

    /// One raw input sample. A NaN never repeats (it is not equal to itself).
    #[inline(always)]
    pub fn observe(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>, tau: &SVector<T, N>) {
        let same = u32::from(self.has_last);
        for (c, v) in [q, qd, tau].into_iter().enumerate() {
            for i in 0..N {
                // Branch-free: the run grows on an exact repeat and drops to 0 otherwise.
                let r =
                    self.run[c][i].saturating_add(1) * (same & u32::from(v[i] == self.last[c][i]));
                self.run[c][i] = r;
                self.longest[c][i] = self.longest[c][i].max(r);
            }
            self.last[c] = *v;
        }
        self.has_last = true;
    }

    /// The first channel whose current run is longer than its limit, as a fault (bridged
    /// `false`: the observers stop until it changes), if any.
    #[inline(always)]
    pub fn stuck(&self, limits: &StuckLimits<N>) -> Option<SampleFault> {
        let mut over = false;
        for (c, l) in limits.channels().into_iter().enumerate() {
            for i in 0..N {
                over |= self.run[c][i] > l[i];
            }
        }
        if !over {
            return None;
        }
        let signals = [Signal::Position, Signal::Velocity, Signal::Torque];
        for (c, l) in limits.channels().into_iter().enumerate() {
            for i in 0..N {
                if self.run[c][i] > l[i] {
                    return Some(SampleFault {
                        signal: signals[c],
                        joint: i + 1,
                        value: self.last[c][i].as_f64(),
                        bridged: false,
                        reason: FaultReason::Stuck,
                    });
                }
            }
        }
        None
    }

    /// The longest run of repeats each channel showed so far.
    pub fn longest(&self) -> StuckLimits<N> {
        StuckLimits {
            position: self.longest[0],
            velocity: self.longest[1],
            torque: self.longest[2],
        }
    }
}

/// The largest stuck limit of a channel whose repeats are predicted. A channel that repeats for
/// longer in its calibration logs is noiseless or coarse against its changes (a quantized
/// velocity at a cruise, a position at rest): its repeats are real, and a prediction that
/// carries the last trend on would be the error.
pub const PREDICTED_UP_TO: u32 = 16;

/// The repeat in a row from which a position or velocity is replaced by its prediction: the
/// first, since one frozen sample already moves the residual by f(0)·M·q̈·dt (see the
/// [module](self) docs), and a true repeat is where the prediction and the value agree.
pub const REPAIR_FROM: u32 = 1;

/// Weight of the newest change in a velocity's trend (an exponential mean over ≈ 5 samples:
/// long enough to average the noise of a difference down by 3×, short enough to follow an
/// acceleration profile).
const TREND_WEIGHT: f64 = 0.2;

/// The monitor's stuck-channel state: the runs of repeats, and per joint the last admitted
/// velocity, the velocity's trend and the position's travel since its run began, to predict a
/// value that repeats (see the [module](self) docs). Allocation-free.
#[derive(Clone, Copy, Debug)]
pub struct StuckChannels<T: Scalar, const N: usize> {
    runs: RepeatTracker<T, N>,
    /// The velocities of the last sample, as predicted where they repeated.
    qd: SVector<T, N>,
    /// The change of each velocity per sample, averaged; held while the velocity repeats.
    trend: SVector<T, N>,
    /// How far each repeating position has moved since its run began, by the velocities.
    travel: SVector<T, N>,
    has_last: bool,
}

impl<T: Scalar, const N: usize> Default for StuckChannels<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Scalar, const N: usize> StuckChannels<T, N> {
    /// No sample seen.
    pub fn new() -> Self {
        Self {
            runs: RepeatTracker::new(),
            qd: SVector::zeros(),
            trend: SVector::zeros(),
            travel: SVector::zeros(),
            has_last: false,
        }
    }

    /// After a gap or a reset: nothing is predicted from before it.
    pub fn restart(&mut self) {
        self.runs.restart();
        self.trend = SVector::zeros();
        self.travel = SVector::zeros();
        self.has_last = false;
    }

    /// One raw input sample, `dt` s after the last: counts its repeats and returns the
    /// position and velocity the observers should take instead, if a value of either repeated
    /// for the [`REPAIR_FROM`]th time or more, up to its limit in `limits`, on a channel whose
    /// limit is at most [`PREDICTED_UP_TO`] (`None`: the sample as it is). Past the limit the
    /// value is a stuck fault, not a prediction. A sample that is not `plausible` (the monitor's
    /// limits reject it) counts in the runs only. A repeating value
    /// is the one its run began with, so the prediction is that value moved along: the velocity
    /// by its trend per sample, the position by the velocities' trapezoid.
    #[inline(always)]
    pub fn observe(
        &mut self,
        limits: &StuckLimits<N>,
        dt: T,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
        plausible: bool,
    ) -> Option<(SVector<T, N>, SVector<T, N>)> {
        self.runs.observe(q, qd, tau);
        if !plausible {
            // Rejected and bridged by the monitor: nothing to predict from it, and its value
            // (a spike of 1e6) must not become the trend.
            return None;
        }
        if !self.has_last {
            self.qd = *qd;
            self.has_last = true;
            return None;
        }
        let (w, half) = (T::of_f64(TREND_WEIGHT), dt * T::of_f64(0.5));
        let run = &self.runs.run;
        // `best`: each velocity as predicted from the first repeat on (the travel needs it
        // from there), taken by the observers only from the REPAIR_FROM-th.
        let (mut q1, mut qd1, mut best) = (*q, *qd, *qd);
        let mut repaired = false;
        for i in 0..N {
            let r = run[1][i];
            if r == 0 {
                let change = qd[i] - self.qd[i] - self.trend[i];
                if change.is_finite() {
                    self.trend[i] += w * change;
                }
            } else {
                best[i] = qd[i] + T::of_f64(f64::from(r)) * self.trend[i];
                let l = limits.velocity[i];
                if r >= REPAIR_FROM && r <= l && l <= PREDICTED_UP_TO {
                    qd1[i] = best[i];
                    repaired = true;
                }
            }
        }
        for i in 0..N {
            if run[0][i] == 0 {
                self.travel[i] = T::zero();
            } else {
                self.travel[i] += half * (best[i] + self.qd[i]);
                let (r, l) = (run[0][i], limits.position[i]);
                if r >= REPAIR_FROM && r <= l && l <= PREDICTED_UP_TO && self.travel[i].is_finite()
                {
                    q1[i] = q[i] + self.travel[i];
                    repaired = true;
                }
            }
        }
        self.qd = best;
        repaired.then_some((q1, qd1))
    }

    /// The first channel whose run of repeats is longer than its limit, as a fault.
    #[inline(always)]
    pub fn stuck(&self, limits: &StuckLimits<N>) -> Option<SampleFault> {
        self.runs.stuck(limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type V = SVector<f64, 2>;

    /// A spike the limits reject feeds no trend: after it, a frozen velocity is still predicted
    /// by the acceleration's trend, not moved by 0.2 × 1e6 rad/s. The change across the spike
    /// spans two samples and enters the mean as one, so the trend is 1.2 × a·dt: the prediction
    /// is within 0.25 × a·dt (5e-4 rad/s) of the truth.
    #[test]
    fn a_rejected_spike_feeds_no_prediction() {
        let (dt, a) = (1e-3, 2.0);
        let limits = StuckLimits {
            position: [8; 2],
            velocity: [8; 2],
            torque: [8; 2],
        };
        let mut s = StuckChannels::<f64, 2>::new();
        let z = V::zeros();
        let qd = |k: usize| V::new(a * k as f64 * dt, 1.0 + k as f64 * 1e-3);
        let q = |k: usize| V::new(k as f64, k as f64);
        for k in 0..200 {
            s.observe(&limits, dt, &q(k), &qd(k), &z, true);
        }
        assert_eq!(
            s.observe(&limits, dt, &q(200), &V::new(1e6, 1e6), &z, false),
            None
        );
        s.observe(&limits, dt, &q(201), &qd(201), &z, true);
        let (_, qd1) = s
            .observe(&limits, dt, &q(202), &qd(201), &z, true)
            .expect("the repeat after the spike is predicted");
        let err = (qd1[0] - qd(202)[0]).abs();
        assert!(err <= 0.25 * a * dt, "{} vs {}", qd1[0], qd(202)[0]);
    }

    #[test]
    fn a_run_counts_exact_repeats_and_a_nan_never_repeats() {
        let mut r = RepeatTracker::<f64, 2>::new();
        let z = V::zeros();
        for x in [1.0, 1.0, 1.0, 2.0, 2.0, f64::NAN, f64::NAN] {
            r.observe(&V::new(x, 0.5), &z, &z);
        }
        // 1.0 repeated twice; the constant second joint repeated 6 times.
        assert_eq!(r.longest().position, [2, 6]);
        let limits = StuckLimits {
            position: [3, 5],
            velocity: [u32::MAX; 2],
            torque: [u32::MAX; 2],
        };
        let f = r.stuck(&limits).expect("joint 2's run of 6 is over 5");
        assert_eq!((f.signal, f.joint, f.value), (Signal::Position, 2, 0.5));
        assert_eq!(f.reason, FaultReason::Stuck);
        r.restart();
        r.observe(&V::new(1.0, 0.5), &z, &z);
        assert!(r.stuck(&limits).is_none(), "a new log starts its runs at 0");
    }

    /// A velocity frozen during a constant acceleration is predicted from its trend, and the
    /// position frozen with it from the predicted velocities: exact for a constant
    /// acceleration (up to rounding, 1e-12), where the frozen value is off by a·k·dt.
    #[test]
    fn a_frozen_velocity_and_position_are_predicted_along_the_motion() {
        let (dt, a) = (1e-3, 2.0);
        let mut s = StuckChannels::<f64, 2>::new();
        let limits = StuckLimits {
            position: [12; 2],
            velocity: [12; 2],
            torque: [12; 2],
        };
        let z = V::zeros();
        let truth = |k: usize| {
            let t = k as f64 * dt;
            (V::new(0.5 * a * t * t, 0.0), V::new(a * t, 0.0))
        };
        // Joint 2 is at rest (a true repeat) throughout.
        for k in 0..200 {
            let (q, qd) = truth(k);
            if let Some((q1, qd1)) = s.observe(&limits, dt, &q, &qd, &z, true) {
                assert_eq!(
                    (q1, qd1),
                    (q, qd),
                    "sample {k}: only a resting joint repeats"
                );
            }
        }
        // Joint 1 frozen at sample 199 for 10 samples (within the limit of 12).
        let (q0, qd0) = truth(199);
        for k in 200..210 {
            let (q, qd) = truth(k);
            let got = s.observe(&limits, dt, &q0, &qd0, &z, true);
            if k - 199 >= REPAIR_FROM as usize {
                let (q1, qd1) = got.expect("repaired from the first repeat");
                assert!(
                    (qd1[0] - qd[0]).abs() <= 1e-9,
                    "{k}: {} vs {}",
                    qd1[0],
                    qd[0]
                );
                assert!((q1[0] - q[0]).abs() <= 1e-9, "{k}: {} vs {}", q1[0], q[0]);
                assert_eq!((q1[1], qd1[1]), (0.0, 0.0), "a true repeat at rest stays");
            }
        }
        // A channel that repeats for long in its calibration is taken as it is.
        let coarse = StuckLimits {
            velocity: [PREDICTED_UP_TO + 1; 2],
            position: [PREDICTED_UP_TO + 1; 2],
            ..limits
        };
        assert_eq!(s.observe(&coarse, dt, &q0, &qd0, &z, true), None);
    }

    #[test]
    fn calibrated_limits_leave_room_and_reject_zero() {
        let l = StuckLimits::<2>::from_longest(&StuckLimits {
            position: [0, 3],
            velocity: [1, u32::MAX],
            torque: [2, 2],
        });
        assert_eq!(l.position, [2, 8]);
        assert_eq!(l.velocity, [4, u32::MAX]);
        assert!(l.validate().is_ok());
        let mut bad = l;
        bad.torque[1] = 0;
        assert!(bad.validate().is_err());
        assert!(StuckLimits::<2>::default().is_off());
    }
}
