//! The friction columns of the fit (paper Sect. 4.2, identified from ordinary motion instead of
//! the sweeps of Eq. 40): per joint a Coulomb level, a viscous coefficient and a constant offset,
//! and a Stribeck excess where the logs show one.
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

use nalgebra::SVector;
use observer_core::JointFriction as _;

use crate::friction::{SmoothStribeck, StribeckParams};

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

/// Coulomb, viscous, offset: the columns every joint has.
pub(super) const LINEAR_COLUMNS: usize = 3;

/// Friction columns per joint: the linear ones, then one per Stribeck candidate.
pub(super) const PER_JOINT: usize = LINEAR_COLUMNS + STRIBECK_VELOCITIES.len();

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
    /// The joint moved one way only in the logs (less than
    /// [`MIN_DIRECTION_TIME`](super::MIN_DIRECTION_TIME) the other way): its friction is taken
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
        0 | 1 => FRICTION_PRIOR,
        2 => OFFSET_PRIOR,
        _ => STRIBECK_PRIOR,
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
        _ => {
            joints[0].stribeck = 1.0;
            joints[0].stribeck_velocity = STRIBECK_VELOCITIES[kind - LINEAR_COLUMNS];
        }
    }
    SmoothStribeck { joints, epsilon }.friction(&SVector::<f64, 1>::new(qd))[0]
}

/// Whether column `kind` of a joint is a Stribeck candidate.
pub(super) fn is_stribeck(kind: usize) -> bool {
    kind >= LINEAR_COLUMNS
}

#[cfg(test)]
mod tests {
    use super::*;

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
