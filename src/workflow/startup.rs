//! The start-of-motion correction of Eq. 34, calibrated from collision-free logs through
//! [`StartupFitter`] (which says how).

use observer_core::{Calibration, StartupFit, StartupFitter};
use robots::ChainDynamics;

use super::{CalibrationSetup, WorkflowError};
use crate::log::Sample;

/// Calibrates Eq. 34, Δτ_i = a·W_i + b·G_i, from the motion onsets of collision-free logs, with
/// W_i the identified Coulomb friction, the moving thresholds of `calibration`, an onset
/// `window` (s) and a `margin`. `None` when the logs have no onset.
///
/// # Errors
/// [`WorkflowError`] for an invalid period.
pub fn calibrate_startup<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[&[Sample<N>]],
    calibration: &Calibration<f64, N>,
    window: f64,
    margin: f64,
) -> Result<Option<StartupFit<f64, N>>, WorkflowError> {
    let w = nalgebra::SVector::<f64, N>::from_fn(|i, _| setup.friction.joints[i].coulomb.abs());
    let mut fitter = StartupFitter::new(
        w,
        calibration.lpob.moving,
        calibration.joint_states.standstill_speed,
        window,
    );
    let mut dynamics = ChainDynamics::new(setup.model);
    for log in logs {
        let mut m = setup.residuals()?;
        fitter.start_log();
        m.step_block(log, |s, out| {
            // A rejected sample says nothing of a motion onset.
            if out.fault.is_none() {
                fitter.observe(&mut dynamics, s.t, &s.q, &s.qd, &out.lpob)
            }
        });
    }
    Ok(fitter.finish(margin))
}
