//! The friction columns of the fit (paper Sect. 4.2, identified from ordinary motion instead of
//! the sweeps of Eq. 40): per joint a Coulomb level, a viscous coefficient and a constant offset,
//! and, where the logs show one, a Stribeck excess or a broader turn from one direction to the
//! other (a sign scale).
//!
//! The Stribeck excess F_s·e^{−|q̇|/q̇_s}·sgn(q̇) (Eq. 36's λ₃e^{−λ₄|q̇|}, σ = 1) is linear in F_s
//! but not in q̇_s, so each joint gets one column per candidate velocity of
//! [`STRIBECK_VELOCITIES`]. The solve keeps, per joint, the candidate that explains the most, and
//! only if its level is positive (a static excess; a negative one would be a friction that
//! grows with speed faster than viscous, which the logs' noise or an unmodelled term fakes), at
//! most [`STRIBECK_MAX_RATIO`] times the joint's fitted Coulomb level, and at least
//! [`STRIBECK_EVIDENCE`] posterior standard deviations. A joint without that evidence
//! keeps Coulomb + viscous: the excess lives below a few tenths of a rad/s, where an arm in
//! ordinary motion spends little time, and a level fitted to noise there would move the
//! compensation at every reversal.
//!
//! The Coulomb level's sign scale ε (tanh(q̇/ε) for sgn q̇) is not linear either, so a joint
//! whose given compensation has no Coulomb level also gets one Coulomb column per scale of
//! [`SIGN_SCALES`]. A candidate takes the place of the joint's own Coulomb column, not a place
//! beside it (two Coulomb levels over two scales would be a friction the compensation cannot
//! run), and the excess and the scale exclude each other on a joint: the logs choose the one
//! that explains them (see [`SIGN_SCALE_EVIDENCE`]).

use nalgebra::SVector;
use observer_core::JointFriction as _;

use crate::model::friction::{SmoothStribeck, StribeckParams};

/// Prior standard deviation of a friction coefficient (Coulomb, N·m; viscous, N·m·s/rad):
/// wide, so the logs decide (real arms have 5–13 N·m of Coulomb friction).
pub const FRICTION_PRIOR: f64 = 20.0;

/// Prior standard deviation of a joint's constant torque offset, N·m (a current sensor's
/// bias, an asymmetric friction's mean: a few N·m on a real arm).
pub const OFFSET_PRIOR: f64 = 2.0;

/// Prior standard deviation of a Stribeck excess F_s, N·m: wide (a real drive's breakaway
/// exceeds its Coulomb level by up to its size, 5–10 N·m), so the logs decide.
pub const STRIBECK_PRIOR: f64 = 10.0;

/// The candidate Stribeck velocities q̇_s, rad/s: a factor of about 2.2 apart, from twice the
/// standstill speed (below it no row is used) to where a drive's excess has long decayed.
pub const STRIBECK_VELOCITIES: [f64; 4] = [0.02, 0.045, 0.1, 0.22];

/// A joint's Stribeck excess is kept when its level is at least this many of its posterior
/// standard deviations (else it is noise the fit followed, and the joint gets none).
pub const STRIBECK_EVIDENCE: f64 = 5.0;

/// A joint's Stribeck excess is kept only up to this multiple of its Coulomb level (a drive's
/// static friction is at most about four times its sliding friction): an excess on a joint
/// with little or no Coulomb friction is not one, but a model error at low speed (a wrong
/// torque constant leaves one) that the candidate happens to follow.
pub const STRIBECK_MAX_RATIO: f64 = 3.0;

/// The candidate sign scales ε of a joint's Coulomb friction, rad/s, beside the
/// compensation's own (the program's 0.005): how broad a drive's friction turns from one
/// direction to the other. A harmonic drive's friction does not jump at q̇ = 0: below a few
/// hundredths of a rad/s it is pre-sliding, an elastic torque that grows with the motion, and
/// a compensation that jumps to the full Coulomb level at 0.01 rad/s reads the difference as
/// external torque at every start and stop. On a simulated M0609 whose joints turn over
/// 0.02 rad/s, the 0.005 compensation left 3.6 N·m at each motion's onset, N1 of the shoulder
/// 7.2 N·m, and two 3.9 N·m pushes unseen; fitted at 0.02, N1 was 0.75 N·m and every push
/// found. A factor of 2 apart, up to 8 × the compensation's scale.
pub const SIGN_SCALES: [f64; 3] = [0.01, 0.02, 0.04];

/// A broader sign scale replaces the compensation's where it lowers the fit's residual sum of
/// squares by at least this many standard deviations squared, σ² per independent row. Fewer
/// than [`STRIBECK_EVIDENCE`]: a Stribeck excess adds a parameter that can follow noise at
/// low speed, a sign scale only swaps one Coulomb column for another. On the simulated M0609
/// whose joints all turn over 0.02 rad/s (torque channel), 0.02 lowered it by 3.7–4.2 σ on
/// the wrists (5σ would have kept them at 0.005) and by 10–11 σ on joints 1–3; on the
/// reallike logs of MuJoCo's stiff Coulomb friction no broader scale lowered it by more than
/// 0.001 (N·m)², and on `heavy_friction_100hz` each raised it by at least 10.7.
pub const SIGN_SCALE_EVIDENCE: f64 = 3.0;

/// Coulomb, viscous, offset: the columns every joint has.
pub(super) const LINEAR_COLUMNS: usize = 3;

/// The first sign-scale candidate's column of a joint.
pub(super) const FIRST_SIGN_SCALE: usize = LINEAR_COLUMNS + STRIBECK_VELOCITIES.len();

/// Friction columns per joint: the linear ones, one per Stribeck candidate, then one per
/// sign-scale candidate (a Coulomb level smoothed over that scale instead).
pub(super) const PER_JOINT: usize = FIRST_SIGN_SCALE + SIGN_SCALES.len();

/// The change of one joint's friction compensation that a fit asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionDelta {
    /// Of the Coulomb level F_c, N·m.
    pub coulomb: f64,
    /// Of the viscous coefficient F_v, N·m·s/rad.
    pub viscous: f64,
    /// Of the constant offset F_o, N·m.
    pub offset: f64,
    /// The Stribeck excess the logs show, if they show one.
    pub stribeck: Option<StribeckExcess>,
    /// The sign scale ε the logs show for this joint's Coulomb friction (one of
    /// [`SIGN_SCALES`]), where it is broader than the compensation's: `coulomb` is then the
    /// level smoothed over it.
    pub sign_scale: Option<f64>,
    /// The joint moved one way only in the logs (less than
    /// [`MIN_DIRECTION_TIME`](crate::identify::inertial::MIN_DIRECTION_TIME) the other way): its friction is taken
    /// as symmetric, the offset not fitted (0) and the Coulomb level the one direction's.
    pub one_way: bool,
}

/// A Stribeck excess F_s·e^{−|q̇|/q̇_s}·sgn(q̇) (Eq. 36, σ = 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StribeckExcess {
    /// F_s, N·m (> 0).
    pub level: f64,
    /// q̇_s, rad/s: one of [`STRIBECK_VELOCITIES`].
    pub velocity: f64,
    /// The level in its posterior standard deviations (≥ [`STRIBECK_EVIDENCE`]).
    pub evidence: f64,
}

/// The prior scale of friction column `kind` of a joint (see [`PER_JOINT`]).
pub(super) fn scale(kind: usize) -> f64 {
    match kind {
        2 => OFFSET_PRIOR,
        k if is_stribeck(k) => STRIBECK_PRIOR,
        _ => FRICTION_PRIOR,
    }
}

/// The compensation's torque for a unit coefficient of column `kind` at velocity `qd`, with
/// the sign smoothed as [`SmoothStribeck`] smooths it (scale `epsilon`): the column is then
/// exactly what the identified compensation will subtract.
pub(crate) fn unit(kind: usize, qd: f64, epsilon: f64) -> f64 {
    let mut joints = [StribeckParams::zero(); 1];
    match kind {
        0 => joints[0].coulomb = 1.0,
        1 => return qd,
        2 => return 1.0,
        k if is_stribeck(k) => {
            joints[0].stribeck = 1.0;
            joints[0].stribeck_velocity = STRIBECK_VELOCITIES[kind - LINEAR_COLUMNS];
        }
        _ => {
            joints[0].coulomb = 1.0;
            let scale = SIGN_SCALES[kind - FIRST_SIGN_SCALE];
            return SmoothStribeck::<f64, 1>::none(scale)
                .with_joints(joints)
                .friction(&SVector::<f64, 1>::new(qd))[0];
        }
    }
    SmoothStribeck::<f64, 1>::none(epsilon)
        .with_joints(joints)
        .friction(&SVector::<f64, 1>::new(qd))[0]
}

/// Whether column `kind` of a joint is a Stribeck candidate.
pub(super) fn is_stribeck(kind: usize) -> bool {
    (LINEAR_COLUMNS..FIRST_SIGN_SCALE).contains(&kind)
}

/// The sign scale of column `kind` of a joint, if it is a sign-scale candidate.
pub(super) fn sign_scale(kind: usize) -> Option<f64> {
    kind.checked_sub(FIRST_SIGN_SCALE)
        .and_then(|c| SIGN_SCALES.get(c).copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sign-scale column is a unit Coulomb level smoothed over its own scale, whatever the
    /// compensation's: tanh(q̇/ε_c) to 1e-15, and no column is both a Stribeck and a sign-scale
    /// candidate.
    #[test]
    fn a_sign_scale_column_is_a_coulomb_level_over_its_scale() {
        for (c, scale) in SIGN_SCALES.iter().enumerate() {
            let kind = FIRST_SIGN_SCALE + c;
            assert_eq!(sign_scale(kind), Some(*scale));
            assert!(!is_stribeck(kind));
            for qd in [-0.5, -0.03, 0.0, 0.01, 0.2, 1.5] {
                let got = unit(kind, qd, 0.005);
                let want = (qd / scale).tanh();
                assert!(
                    got.is_finite() && (got - want).abs() < 1e-15,
                    "{qd} {scale}"
                );
            }
        }
        assert!((0..FIRST_SIGN_SCALE).all(|k| sign_scale(k).is_none()));
        assert_eq!(sign_scale(PER_JOINT), None);
    }

    /// The Stribeck unit is Eq. 36's e^{−|q̇|/q̇_s} times the compensation's smoothed sign, to
    /// 1e-15 against the closed form tanh(q̇/ε)·e^{−|q̇|/q̇_s}.
    #[test]
    fn the_stribeck_unit_is_the_compensations_excess() {
        let eps = 0.02;
        for (c, vs) in STRIBECK_VELOCITIES.iter().enumerate() {
            for qd in [-0.5, -0.03, 0.0, 0.01, 0.2, 1.5] {
                let got = unit(LINEAR_COLUMNS + c, qd, eps);
                let want = (qd / eps).tanh() * (-(qd / vs).abs()).exp();
                assert!(got.is_finite() && (got - want).abs() < 1e-15, "{qd} {vs}");
            }
        }
    }
}
