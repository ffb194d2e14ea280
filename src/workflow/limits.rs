//! An arm's rated joint limits against what its collision-free logs show it doing.
//!
//! The monitor rejects a sample beyond [`SampleLimits`] as a fault, and those limits come from
//! the arm's description (a URDF's `<limit velocity effort>`, × `JOINT_LIMIT_FACTOR`). A
//! description's limits can be placeholders: the M0609's ROS 1 URDF gives every joint 30 N·m
//! and 1.571 rad/s, while its shoulder carries 85 N·m in free motion. A collision on top
//! of that was rejected sample by sample as a torque fault, the observers stopped, and the
//! 260 N impact went unseen. What an arm did in ordinary motion is its own, whatever the
//! description says, so the limits are raised to cover it ([`SampleLimits::covering`]).

use nalgebra::SVector;
use observer_core::{SampleLimits, Signal, JOINT_LIMIT_FACTOR};

use crate::log::Sample;

/// A joint limit the logs went beyond.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RaisedLimit {
    /// 1-based.
    pub joint: usize,
    /// [`Signal::Velocity`] or [`Signal::Torque`].
    pub signal: Signal,
    /// The largest |q̇| (rad/s) or |τ| (N·m) of the logs.
    pub peak: f64,
    /// The limit before, and the one now.
    pub before: f64,
    /// `JOINT_LIMIT_FACTOR` × `peak`.
    pub after: f64,
}

impl RaisedLimit {
    /// The plain sentence `check` and `calibrate` print.
    pub fn sentence(&self) -> String {
        let (what, unit, key) = match self.signal {
            Signal::Velocity => ("speed", "rad/s", "velocity"),
            _ => ("torque", "N·m", "effort"),
        };
        format!(
            "joint {}: the logs reach a {what} of {:.3} {unit}, above the arm's rated {:.3} {unit} (the description's <limit {key}>): that is not this arm's rating; a sample is now a fault beyond {JOINT_LIMIT_FACTOR} × {:.3} = {:.3} {unit}, not {:.3} {unit} (calibrate writes it as [limits])",
            self.joint,
            self.peak,
            self.before / JOINT_LIMIT_FACTOR,
            self.peak,
            self.after,
            self.before
        )
    }
}

/// What [`covering_logs`] found of the description's limits.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct LimitFindings {
    /// Every joint rated alike (velocity rad/s, torque N·m) and the logs beyond it: the
    /// limits were placeholders and are dropped for the defaults.
    pub placeholder: Option<(f64, f64)>,
    /// The limits the logs went beyond, raised.
    pub raised: Vec<RaisedLimit>,
}

impl LimitFindings {
    /// Whether the description's limits stand as they are.
    pub fn is_empty(&self) -> bool {
        self.placeholder.is_none() && self.raised.is_empty()
    }

    /// The plain sentences `check` and `calibrate` print.
    pub fn sentences(&self) -> Vec<String> {
        let mut out: Vec<String> = self.placeholder.iter().map(|(v, t)| format!(
            "the description rates every joint alike ({v:.3} rad/s, {t:.3} N·m) and the logs go beyond it: these are placeholders, not this arm's ratings, so a sample is a fault only beyond the defaults ({:.0} rad/s, {:.0} N·m; calibrate writes them as [limits])",
            SampleLimits::<f64, 1>::default().max_velocity[0],
            SampleLimits::<f64, 1>::default().max_torque[0],
        )).collect();
        out.extend(self.raised.iter().map(RaisedLimit::sentence));
        out
    }
}

/// `limits` raised to cover the largest |q̇| and |τ| of `logs` (collision-free, as the
/// monitor reads them; `torque_gain` multiplies τ first where the calibration identified one),
/// and what was found of them.
pub fn covering_logs<const N: usize>(
    limits: &SampleLimits<f64, N>,
    logs: &[&[Sample<N>]],
    torque_gain: Option<&SVector<f64, N>>,
) -> (SampleLimits<f64, N>, LimitFindings) {
    let (mut qd, mut tau) = (SVector::<f64, N>::zeros(), SVector::<f64, N>::zeros());
    for s in logs.iter().flat_map(|l| l.iter()) {
        for i in 0..N {
            let k = torque_gain.map_or(1.0, |g| g[i].abs());
            // NaN never wins a comparison: a non-finite value is a fault, not a peak.
            if s.qd[i].abs() > qd[i] && s.qd[i].is_finite() {
                qd[i] = s.qd[i].abs();
            }
            let t = (s.tau[i] * k).abs();
            if t > tau[i] && t.is_finite() {
                tau[i] = t;
            }
        }
    }
    let mut limits = *limits;
    let mut placeholder = None;
    let defaults = SampleLimits::<f64, N>::default();
    let same =
        |v: &SVector<f64, N>, d: &SVector<f64, N>| N > 1 && v.iter().all(|x| *x == v[0]) && v != d;
    let exceeded = (0..N).any(|i| {
        JOINT_LIMIT_FACTOR * qd[i] > limits.max_velocity[i]
            || JOINT_LIMIT_FACTOR * tau[i] > limits.max_torque[i]
    });
    if exceeded
        && same(&limits.max_velocity, &defaults.max_velocity)
        && same(&limits.max_torque, &defaults.max_torque)
    {
        // Every joint rated alike, and the arm beyond that rating: the description's limits
        // are placeholders, not one of them a rating (a shoulder and a wrist are never
        // alike); the speeds too, which the logs may not have reached.
        placeholder = Some((
            limits.max_velocity[0] / JOINT_LIMIT_FACTOR,
            limits.max_torque[0] / JOINT_LIMIT_FACTOR,
        ));
        limits.max_velocity = defaults.max_velocity;
        limits.max_torque = defaults.max_torque;
    }
    let raised = limits.covering(&qd, &tau);
    let mut said = Vec::new();
    for (signal, peak, before, after) in [
        (
            Signal::Velocity,
            &qd,
            &limits.max_velocity,
            &raised.max_velocity,
        ),
        (Signal::Torque, &tau, &limits.max_torque, &raised.max_torque),
    ] {
        for i in 0..N {
            if after[i] > before[i] {
                said.push(RaisedLimit {
                    joint: i + 1,
                    signal,
                    peak: peak[i],
                    before: before[i],
                    after: after[i],
                });
            }
        }
    }
    (
        raised,
        LimitFindings {
            placeholder,
            raised: said,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(qd: f64, tau: f64) -> Sample<2> {
        Sample::new(
            0.0,
            SVector::zeros(),
            SVector::from([qd, 0.1]),
            SVector::from([tau, 1.0]),
        )
    }

    /// A joint whose logs reach 85 N·m against a rated 30 (limit 90) gets 3 × 85 = 255; the
    /// other joint, well inside its limits, keeps them; a gain of 1.3 scales the torque peak
    /// first; a NaN is no peak.
    #[test]
    fn limits_rise_to_three_times_what_the_logs_reached_and_never_fall() {
        let limits = SampleLimits::<f64, 2>::from_joint_limits([Some(1.571); 2], [Some(30.0); 2]);
        let log = [
            sample(0.5, 85.0),
            sample(f64::NAN, -20.0),
            sample(-0.2, f64::NAN),
        ];
        let limits = SampleLimits {
            max_torque: SVector::from([90.0, 150.0]),
            ..limits
        };
        let (raised, found) = covering_logs(&limits, &[&log], None);
        assert!((raised.max_torque[0] - 255.0).abs() < 1e-12, "{raised:?}");
        assert_eq!(raised.max_torque[1], limits.max_torque[1]);
        assert_eq!(raised.max_velocity, limits.max_velocity);
        assert_eq!(found.placeholder, None);
        let said = found.raised;
        assert_eq!(said.len(), 1);
        assert_eq!((said[0].joint, said[0].signal), (1, Signal::Torque));
        assert!(said[0]
            .sentence()
            .contains("85.000 N·m, above the arm's rated 30.000 N·m"));
        let (raised, _) = covering_logs(&limits, &[&log], Some(&SVector::from([1.3, 1.0])));
        assert!((raised.max_torque[0] - 3.0 * 85.0 * 1.3).abs() < 1e-9);
    }

    /// Every joint rated 30 N·m and 1.571 rad/s (the M0609's ROS 1 URDF), one joint at 85:
    /// placeholders, dropped for the defaults on every joint and both signals; rated alike
    /// but never exceeded (the UR5's 3.15 rad/s on every joint), they stand.
    #[test]
    fn limits_rated_alike_and_exceeded_are_placeholders() {
        let limits = SampleLimits::<f64, 2>::from_joint_limits([Some(1.571); 2], [Some(30.0); 2]);
        let (raised, found) = covering_logs(&limits, &[&[sample(0.5, 85.0)][..]], None);
        assert_eq!(
            raised.max_velocity,
            SampleLimits::<f64, 2>::default().max_velocity
        );
        assert_eq!(
            raised.max_torque,
            SampleLimits::<f64, 2>::default().max_torque
        );
        assert_eq!(found.placeholder, Some((1.571, 30.0)));
        assert!(found.sentences()[0].contains("placeholders"));
        let (kept, found) = covering_logs(&limits, &[&[sample(0.5, 20.0)][..]], None);
        assert_eq!((kept, found.is_empty()), (limits, true));
    }
}
