//! The arm's motion as the thresholds see it: each sample's raw state ([`Motion`]) held and
//! filtered into the features N1's envelope scales with ([`MotionFeatures`]), with the gate
//! that keeps a contact's own effect out of them ([`ContactGate`]).

use nalgebra::SVector;

use super::envelope::{MotionFeatures, CONTACT_WINDOW, MOTORS_FOLLOW};
use crate::elapsed::reached;
use crate::scalar::Scalar;

/// One sample's raw state for the thresholds: velocities, the model's filtered dynamic torque
/// and its gravity torque.
#[derive(Clone, Copy, Debug)]
pub struct Motion<'a, T: Scalar, const N: usize> {
    /// q̇, rad/s.
    pub qd: &'a SVector<T, N>,
    /// f * (Mq̈ + Cq̇), N·m ([`ResidualFilter::dynamic_torque`](crate::ResidualFilter::dynamic_torque)).
    pub dynamic: &'a SVector<T, N>,
    /// τ̂_f = f * (Mq̈ + Cq̇ + G + F), N·m ([`ResidualFilter::model_torque`](crate::ResidualFilter::model_torque)).
    pub model: &'a SVector<T, N>,
    /// G(q), N·m.
    pub gravity: &'a SVector<T, N>,
    /// σ(q), the rest torque's spread ([`ObserverDynamics::rest_torque_spread`](crate::ObserverDynamics::rest_torque_spread)), N·m.
    pub spread: &'a SVector<T, N>,
}

/// A run-time sample's LPOB residual and the constant N1 (the peak rule's, without the
/// envelope) it is held against, for [`MotionTracker::step`].
#[derive(Clone, Copy, Debug)]
pub struct ContactGate<'a, T: Scalar, const N: usize> {
    /// r, N·m.
    pub residual: &'a SVector<T, N>,
    /// N1 per joint, N·m.
    pub threshold: &'a SVector<T, N>,
}

/// Turns each sample's [`Motion`] into [`MotionFeatures`] (the hold of the dynamic torque);
/// allocation-free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionTracker<T: Scalar, const N: usize> {
    hold: T,
    features: MotionFeatures<T, N>,
    /// LP_hold(τ̂).
    model_lowpass: SVector<T, N>,
    /// LP_hold(τ̂ − r).
    motor_lowpass: SVector<T, N>,
    /// LP_window(τ̂) and LP_window(τ̂ − r), [`CONTACT_WINDOW`].
    fast_model: SVector<T, N>,
    fast_motor: SVector<T, N>,
    /// Per joint: the residual is a contact's (it rose as the motors did not).
    contact: [bool; N],
    last_t: Option<T>,
    /// The last step's period and its decay factors over `hold` and [`CONTACT_WINDOW`] (the
    /// period rarely changes).
    decay: (T, T, T),
    /// After the observers restarted, until this time the low-pass follows τ̂ (no change).
    settling_until: Option<T>,
}

impl<T: Scalar, const N: usize> MotionTracker<T, N> {
    /// A tracker whose held dynamic torque decays with time constant `hold` (s).
    pub fn new(hold: T) -> Self {
        Self {
            hold,
            features: MotionFeatures::zero(),
            model_lowpass: SVector::zeros(),
            motor_lowpass: SVector::zeros(),
            fast_model: SVector::zeros(),
            fast_motor: SVector::zeros(),
            contact: [false; N],
            last_t: None,
            decay: (T::zero(), T::one(), T::one()),
            settling_until: None,
        }
    }

    /// The observers restarted mid-motion: their convolutions begin anew, so τ̂ = f * (model
    /// torque) rises from 0 to the model's torque within a few of the filter's time constants.
    /// That rise is the filter's start, not a change of the torque, and would read as up to the
    /// whole model torque in Δ, held for the hold time and lifting N1 just after the warm-up
    /// (up to 80× the uninterrupted N1 on a simulated gap, `tests/logger_faults.rs`). Until `until`
    /// (the supervisor's re-armed warm-up) the low-pass follows τ̂, so Δ counts the changes
    /// after the filters settled. The held dynamic torque needs nothing: the start term
    /// is the motion's own ([`ResidualFilter::start`](crate::ResidualFilter::start)).
    pub fn restarted(&mut self, until: T) {
        self.settling_until = Some(until);
    }

    /// The sample at time `t`. `gate`, at run time, is the sample's LPOB residual and the
    /// constant N1 it is held against: where the residual rose quickly in a way the motors'
    /// torque did not, the motors' reading caps the features (the module documentation, *A
    /// collision does not lift them*). A calibration passes `None`: its logs are collision-free
    /// by construction and its features the model's alone. A non-finite dynamic or model
    /// torque leaves its feature as it was; a non-finite speed or gravity gives a non-finite
    /// feature (and threshold, which no residual exceeds).
    #[inline]
    pub fn step(
        &mut self,
        t: T,
        m: &Motion<'_, T, N>,
        gate: Option<&ContactGate<'_, T, N>>,
    ) -> &MotionFeatures<T, N> {
        let first = self.last_t.is_none();
        let (decay, fast) = match self.last_t {
            Some(last) if self.hold > T::zero() => {
                let dt = (t - last).max(T::zero());
                // The clock's steps differ in their last bits: two `exp` per change of period.
                if (dt - self.decay.0).abs() > self.decay.0 * T::of_f64(1e-6) {
                    self.decay = (
                        dt,
                        (-dt / self.hold).exp(),
                        (-dt / T::of_f64(CONTACT_WINDOW)).exp(),
                    );
                }
                (self.decay.1, self.decay.2)
            }
            _ => (T::zero(), T::zero()),
        };
        self.last_t = Some(t);
        let settling = match self.settling_until {
            Some(until) if !reached(t, until) => true,
            Some(_) => {
                self.settling_until = None;
                false
            }
            None => false,
        };
        // The low-passes start at the first torque: a log begins at rest, no change.
        let restart = first || settling;
        let f = &mut self.features;
        for i in 0..N {
            // |NaN| stays NaN in speed and gravity (a NaN threshold is never exceeded; the
            // monitor checks its inputs first), and never replaces the held value.
            f.speed[i] = m.qd[i].abs();
            f.gravity[i] = m.gravity[i].abs();
            f.spread[i] = m.spread[i].abs();
            let tau = m.model[i];
            let residual = gate.map(|g| (g.residual[i], g.threshold[i]));
            let motor = residual.map(|(r, _)| tau - r);
            // The last CONTACT_WINDOW's rise of τ̂ and of the motors' τ = τ̂ − r, against
            // their low-passes before this sample.
            let mut contact = false;
            if let Some((motor, (r, n1))) = motor.zip(residual) {
                if tau.is_finite() && motor.is_finite() && r.is_finite() {
                    let (model_rise, motor_rise) = if restart {
                        (T::zero(), T::zero())
                    } else {
                        (tau - self.fast_model[i], motor - self.fast_motor[i])
                    };
                    let residual_rise = model_rise - motor_rise;
                    // Once risen so, the residual stays a contact's while it stays above half
                    // of N1.
                    let half = T::of_f64(0.5) * n1;
                    let rose = residual_rise.abs() >= half
                        && motor_rise * model_rise
                            < T::of_f64(MOTORS_FOLLOW) * model_rise * model_rise;
                    self.contact[i] = !restart && (rose || (self.contact[i] && r.abs() >= half));
                    contact = self.contact[i];
                    for (lp, x) in [
                        (&mut self.fast_model[i], tau),
                        (&mut self.fast_motor[i], motor),
                    ] {
                        *lp = if restart { x } else { x + (*lp - x) * fast };
                    }
                }
            }
            let reading = |model: T, motors: Option<T>| match motors {
                Some(motors) if contact && motors.is_finite() => model.min(motors),
                _ => model,
            };
            let d = reading(
                m.dynamic[i].abs(),
                residual.map(|(r, _)| (m.dynamic[i] - r).abs()),
            );
            let held = f.dynamic[i] * decay;
            f.dynamic[i] = if d > held { d } else { held };
            let mut change = None;
            if tau.is_finite() {
                // Through a contact the low-pass takes the motors' torque: τ̂ carries the
                // contact's, which the change after it must not remember.
                let x = match motor {
                    Some(motor) if contact && motor.is_finite() => motor,
                    _ => tau,
                };
                let lp = &mut self.model_lowpass[i];
                *lp = if restart { x } else { x + (*lp - x) * decay };
                change = Some((tau - *lp).abs());
            }
            let mut motor_change = None;
            if let Some(x) = motor.filter(|x| x.is_finite()) {
                let lp = &mut self.motor_lowpass[i];
                *lp = if restart { x } else { x + (*lp - x) * decay };
                motor_change = Some((x - *lp).abs());
            }
            if let Some(model) = change {
                let c = reading(model, motor_change);
                let held = f.change[i] * decay;
                f.change[i] = if c > held { c } else { held };
            }
        }
        &self.features
    }

    /// The features of the last sample.
    pub fn features(&self) -> &MotionFeatures<T, N> {
        &self.features
    }

    /// Forgets the past (a new log, a restart).
    pub fn reset(&mut self) {
        *self = Self::new(self.hold);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    type V1 = SVector<f64, 1>;

    /// The held dynamic torque decays as exp(−t/hold) once the torque is gone, and the change
    /// of a model-torque step is the step, then decays the same way (a first-order high-pass).
    #[test]
    fn the_hold_and_the_change_decay_with_their_time_constant() {
        let hold = 0.1;
        let mut tr = MotionTracker::<f64, 1>::new(hold);
        let (qd, g) = (V1::new(0.5), V1::new(-3.0));
        let dt = 1e-3;
        let mut last = MotionFeatures::zero();
        for k in 0..=300 {
            let t = k as f64 * dt;
            // 10 N·m of dynamic torque until 0.1 s; the model torque steps by 4 N·m at 0.1 s.
            let d = V1::new(if t < 0.1 { 10.0 } else { 0.0 });
            let m = V1::new(if t < 0.1 { 1.0 } else { 5.0 });
            last = *tr.step(
                t,
                &Motion {
                    qd: &qd,
                    dynamic: &d,
                    model: &m,
                    gravity: &g,
                    spread: &V1::zeros(),
                },
                None,
            );
            if k == 100 {
                assert!((last.change[0] - 4.0 * (-dt / hold).exp()).abs() < 1e-12);
            }
        }
        // 0.2 s after the last 10 N·m sample (t = 0.099 s): 10·exp(−0.201/0.1).
        let expected = 10.0 * (-0.201f64 / hold).exp();
        assert!((last.dynamic[0] - expected).abs() < 1e-9, "{:?}", last);
        assert!((last.change[0] - 4.0 * (-0.201f64 / hold).exp()).abs() < 1e-9);
        assert_eq!((last.speed[0], last.gravity[0]), (0.5, 3.0));
    }

    /// Where the model torque turns back, τ̂ − LP_hold(τ̂) passes through zero; the change
    /// feature does not follow it down. Property, on 10 N·m at 2 Hz for 1 s: at every sample
    /// it is at least |τ̂ − LP_hold(τ̂)| (the low-pass computed here, exact to 1e-12) and at
    /// least the last sample's value × exp(−dt/hold), and it equals the larger of the two.
    #[test]
    fn the_change_is_held_through_its_zero_crossings() {
        let hold = 0.1;
        let mut tr = MotionTracker::<f64, 1>::new(hold);
        let (qd, g, d) = (V1::new(0.0), V1::new(0.0), V1::new(0.0));
        let dt = 1e-3;
        let a = (-dt / hold).exp();
        let (mut lp, mut last) = (0.0f64, 0.0f64);
        let mut dipped = 0;
        for k in 0..=1000 {
            let t = k as f64 * dt;
            let tau = 10.0 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
            let m = V1::new(tau);
            let f = *tr.step(
                t,
                &Motion {
                    qd: &qd,
                    dynamic: &d,
                    model: &m,
                    gravity: &g,
                    spread: &V1::zeros(),
                },
                None,
            );
            lp = if k == 0 { tau } else { tau + (lp - tau) * a };
            let raw = (tau - lp).abs();
            let c = f.change[0];
            assert!(c.is_finite());
            assert!(
                (c - raw.max(last * a)).abs() < 1e-12,
                "t {t}: {c} vs {raw}, {last}"
            );
            if raw < 0.5 * c {
                dipped += 1;
            }
            last = c;
        }
        // The raw change did pass near zero, so the hold was exercised.
        assert!(dipped > 10, "{dipped}");
    }

    /// An impact (its torque x in d, τ̂ and r alike: it accelerates the arm) and a push (x in
    /// r alone: the controller holds the motion) lift neither feature, at any sample during or
    /// after them, by more than the model's error ε in r, max |ε| = 0.5 N·m here, while the
    /// model's readings alone take the impact's 20 N·m (the same test fails without the gate).
    /// Synthetic 1 kHz signals: d₀ = 5 sin 2πt, τ̂₀ = d₀ + 3, r = ε + contact, ε = 0.1·d₀,
    /// the constant N1 2 N·m.
    #[test]
    fn a_contact_lifts_neither_feature_beyond_the_models_error() {
        let hold = 0.1;
        let run = |impact: bool, push: bool| {
            let mut tr = MotionTracker::<f64, 1>::new(hold);
            let (qd, g) = (V1::new(0.3), V1::new(3.0));
            let mut out = Vec::new();
            for k in 0..=1000 {
                let t = k as f64 * 1e-3;
                let d0 = 5.0 * (2.0 * std::f64::consts::PI * t).sin();
                let x_impact = if impact && (0.5..0.52).contains(&t) {
                    20.0
                } else {
                    0.0
                };
                let x_push = if push && (0.3..0.8).contains(&t) {
                    20.0
                } else {
                    0.0
                };
                let d = V1::new(d0 + x_impact);
                let m = V1::new(d0 + 3.0 + x_impact);
                let r = V1::new(0.1 * d0 + x_impact + x_push);
                let f = *tr.step(
                    t,
                    &Motion {
                        qd: &qd,
                        dynamic: &d,
                        model: &m,
                        gravity: &g,
                        spread: &V1::zeros(),
                    },
                    Some(&ContactGate {
                        residual: &r,
                        threshold: &V1::new(2.0),
                    }),
                );
                out.push(f);
            }
            out
        };
        let free = run(false, false);
        for (impact, push) in [(true, false), (false, true)] {
            let hit = run(impact, push);
            for (k, (a, b)) in free.iter().zip(&hit).enumerate() {
                for (x, y) in [(a.dynamic[0], b.dynamic[0]), (a.change[0], b.change[0])] {
                    assert!(x.is_finite() && y.is_finite());
                    assert!(
                        y <= x + 0.5 + 1e-12,
                        "sample {k}: {y} against {x} free of contact"
                    );
                }
            }
        }
    }
}
