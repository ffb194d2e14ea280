//! The detector file a calibration writes: every section from what it found and applied.

use nalgebra::SVector;
use observer_core::{SampleLimits, StartupOptions};
use robots::model::inertial::InertialParameters;

use super::CalibrationInputs;
use crate::settings::{
    CalibrationSection, DetectorFile, FilterSection, IdentificationOptions, LogFormat,
};
use crate::workflow::Calibrated;

/// What the calibration applies beyond its fit.
pub(super) struct Applied {
    /// The logs' sample period, s.
    pub dt: f64,
    /// A centre of mass was moved onto its link: the model is written even if nothing fit it.
    pub recentred: bool,
    /// The torque channel's delay the logs were realigned by, s.
    pub delay: Option<f64>,
    /// Its low-pass time constant, s.
    pub lowpass: Option<f64>,
    /// The limits raised to cover the logs, where they were.
    pub limits: Option<SampleLimits<f64, 6>>,
    /// The start-of-motion correction.
    pub startup: Option<StartupOptions<f64, 6>>,
}

/// A value that a TOML file can hold: a margin without a peak (infinite) is written as 1e9.
fn finite(v: SVector<f64, 6>) -> SVector<f64, 6> {
    v.map(|x| if x.is_finite() && x < 1e9 { x } else { 1e9 })
}

/// The margins as the file and the report give them.
pub(super) fn margins(cal: &Calibrated<6>) -> [SVector<f64, 6>; 4] {
    let m = cal.calibration.margins();
    [m.lpob.rest, m.lpob.moving, m.impact.rest, m.impact.moving].map(finite)
}

/// The file of the calibration `cal` of `inputs` with `options`.
pub(super) fn detector_file(
    inputs: &CalibrationInputs,
    options: &IdentificationOptions,
    cal: &Calibrated<6>,
    applied: &Applied,
) -> DetectorFile {
    let [lpob_rest, lpob_moving, impact_rest, impact_moving] = margins(cal);
    let mut section = inputs.input.clone();
    if let Some(d) = applied.delay {
        section.torque_delay = Some(section.torque_delay.unwrap_or(0.0) + d);
    }
    if let Some(t) = applied.lowpass {
        section.torque_lowpass = Some(t);
    }
    if let Some(k) = cal.torque_gain {
        // On top of a gain the logs were already read with.
        let before = section.torque_gain.unwrap_or(SVector::repeat(1.0));
        section.torque_gain = Some(before.component_mul(&k));
    }
    let input = (section.format != LogFormat::Csv
        || section.resample.is_some()
        || section.torque_gain.is_some()
        || section.torque_delay.is_some()
        || section.torque_lowpass.is_some()
        || section.angle_unit.is_some()
        || section.q_sign.is_some()
        || section.q_offset.is_some())
    .then_some(section);
    DetectorFile {
        robot: inputs.robot.clone(),
        dt: applied.dt,
        filters: FilterSection::default(),
        friction: cal.friction,
        // The corrected model, or the recentred one where nothing corrected it.
        model: (cal.inertial.is_some() || applied.recentred)
            .then(|| InertialParameters::of_chain(&cal.model)),
        payload: None,
        ripple: cal.ripple,
        model_spread: cal.spread,
        supervisor: cal.calibration.supervisor_options(),
        startup: applied.startup,
        input,
        limits: applied.limits.map(|l| l.joint_limits()),
        stuck: Some(cal.stuck),
        calibration: Some(CalibrationSection {
            logs: (inputs.logs.iter())
                .map(|l| l.path.display().to_string())
                .collect(),
            lpob_margin_rest: lpob_rest,
            lpob_margin_moving: lpob_moving,
            impact_margin_rest: impact_rest,
            impact_margin_moving: impact_moving,
            options: Some(options.clone()),
            filters: Some(FilterSection::default()),
        }),
    }
}
