//! Friction: the compensation model for identified coefficients, and the identification of one
//! joint from its sweep log (Eq. 40, then the linear fit).

use robots::identify::friction::{
    identify_coulomb_viscous, CoulombViscousFit, SweepError, SweepOptions,
};
use robots::model::friction::{SmoothStribeck, StribeckParams};

use crate::log::Sample;

/// Velocity scale of the friction compensation's smoothed sign, rad/s: the compensation reaches
/// 76 % of F_c at 5e-3 rad/s, ten times the velocity noise of the logs, so a joint at rest is
/// not compensated by its noise (at rest the friction is static and unknown, which the rest
/// thresholds absorb).
pub const FRICTION_SIGN_SCALE: f64 = 5e-3;

/// The compensation model for identified Coulomb + viscous coefficients.
pub fn friction_model<const N: usize>(
    coulomb: &[f64; N],
    viscous: &[f64; N],
) -> SmoothStribeck<f64, N> {
    let mut joints = [StribeckParams::zero(); N];
    for i in 0..N {
        joints[i].coulomb = coulomb[i];
        joints[i].viscous = viscous[i];
    }
    SmoothStribeck {
        joints,
        epsilon: nalgebra::SVector::repeat(FRICTION_SIGN_SCALE),
    }
}

/// No friction compensation.
pub fn no_friction<const N: usize>() -> SmoothStribeck<f64, N> {
    friction_model(&[0.0; N], &[0.0; N])
}

/// Identifies joint `joint` (0-based) from its sweep log (Eq. 40, then the linear fit).
///
/// # Errors
/// [`SweepError`] when too few constant-velocity levels are found.
pub fn identify_joint<const N: usize>(
    log: &[Sample<N>],
    joint: usize,
    dt: f64,
) -> Result<CoulombViscousFit, SweepError> {
    let q: Vec<f64> = log.iter().map(|s| s.q[joint]).collect();
    let qd: Vec<f64> = log.iter().map(|s| s.qd[joint]).collect();
    let tau: Vec<f64> = log.iter().map(|s| s.tau[joint]).collect();
    identify_coulomb_viscous(&q, &qd, &tau, dt, &SweepOptions::default())
}
