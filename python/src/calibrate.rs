//! `tauwatch.calibrate`: the library's calibration operation with typed keyword arguments,
//! and its report as objects.

use std::path::PathBuf;

use pyo3::prelude::*;
use tauwatch::settings::{Arm, BuiltinArm, IdentificationOptions, InputSection, RobotSection};
use tauwatch::workflow::{self, CalibrationInputs, MAX_CALIBRATION_SAMPLES};

use crate::detector::Detector;
use crate::error::error;
use crate::report::{CalibrationReport, Finding};

/// The arm of `urdf` or `robot`, and how the written file names it.
fn arm(urdf: Option<&PathBuf>, robot: Option<&str>) -> PyResult<(Arm, RobotSection)> {
    let builtin = robot
        .map(|r| {
            [BuiltinArm::Ur5, BuiltinArm::Ur10, BuiltinArm::Puma560]
                .into_iter()
                .find(|b| b.name() == r)
                .ok_or_else(|| error(format!("robot: `{r}`: expected ur5, ur10 or puma560")))
        })
        .transpose()?;
    let arm = match (builtin, urdf) {
        (Some(_), Some(_)) => return Err(error("give robot or urdf, not both")),
        (Some(b), None) => Arm::builtin(b),
        (None, Some(p)) => tauwatch::detector::urdf_arm(p).map_err(error)?,
        (None, None) => {
            return Err(error(
                "calibrate needs --robot ur5|ur10|puma560 or --urdf FILE",
            ))
        }
    };
    let robot = RobotSection {
        builtin,
        urdf: urdf.map(|u| std::fs::canonicalize(u).unwrap_or_else(|_| u.clone())),
        identity: Some(arm.identity()),
    };
    Ok((arm, robot))
}

/// Calibrates a detector, as `tauwatch calibrate` does, and returns it; its `report` holds
/// what the calibration found.
#[pyfunction]
#[pyo3(signature = (
    free, push = Vec::new(), labels = Vec::new(), *, urdf = None, robot = None, friction = None,
    input = None, startup = false, identify_torque_gain = false, identify_torque_delay = false,
    identify_payload = false, identify_armature = false, ripple_gear_ratio = None,
    spread_sigmas = None, max_samples = MAX_CALIBRATION_SAMPLES
))]
pub fn calibrate(
    py: Python<'_>,
    free: Vec<PathBuf>,
    push: Vec<PathBuf>,
    labels: Vec<PathBuf>,
    urdf: Option<PathBuf>,
    robot: Option<String>,
    friction: Option<PathBuf>,
    input: Option<PathBuf>,
    startup: bool,
    identify_torque_gain: bool,
    identify_torque_delay: bool,
    identify_payload: bool,
    identify_armature: bool,
    ripple_gear_ratio: Option<Vec<f64>>,
    spread_sigmas: Option<Bound<'_, PyAny>>,
    max_samples: usize,
) -> PyResult<Detector> {
    let spread = match spread_sigmas {
        None => tauwatch::settings::SpreadSigmas::Auto,
        Some(v) => tauwatch::settings::spread_sigmas(&v.str()?.to_string_lossy()).map_err(error)?,
    };
    let options = IdentificationOptions {
        startup,
        identify_torque_gain,
        identify_torque_delay,
        identify_payload,
        identify_armature,
        ripple_gear_ratio,
        spread_sigmas: spread,
    };
    let (arm, section) = arm(urdf.as_ref(), robot.as_deref())?;
    let layout = match &input {
        Some(p) => tauwatch::settings::read_input_file(p).map_err(error)?,
        None => InputSection::csv(),
    };
    let outcome = py
        .detach(|| {
            let inputs = CalibrationInputs::read(
                arm,
                section,
                layout,
                &free,
                &push,
                &labels,
                friction.as_deref(),
                max_samples,
            )?;
            workflow::calibrate(&inputs, &options)
        })
        .map_err(error)?;
    let text = outcome.file.to_toml().map_err(error)?;
    let mut detector = Detector::from_toml_str(&text, None)?;
    let findings = (outcome.report.findings.iter())
        .map(|f| {
            let json = serde_json::to_string(f).map_err(error)?;
            Py::new(
                py,
                Finding {
                    kind: f.kind(),
                    applied: f.applied(),
                    text: f.to_string(),
                    json,
                },
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    let report = CalibrationReport {
        findings,
        text: outcome.report.to_string(),
    };
    detector.report = Some(Py::new(py, report)?);
    Ok(detector)
}
