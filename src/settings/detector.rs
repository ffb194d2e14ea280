//! `detector.toml`: everything `tauwatch observe` needs, on the library's own types.

use std::path::Path;

use nalgebra::SVector;
use observer_core::{StartupOptions, SupervisorOptions};
use robots::model::friction::SmoothStribeck;
use robots::model::inertial::InertialParameters;
use robots::SerialChain;
use serde::{Deserialize, Serialize};

use super::{read_toml, InputSection, RobotSection, SettingsError};

/// `[filters]`, Hz.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterSection {
    /// LPOB cut-off.
    pub lpob_hz: f64,
    /// BPOB lower edge.
    pub bpob_low_hz: f64,
    /// BPOB upper edge.
    pub bpob_high_hz: f64,
    /// Corner of the impact band's extra high-pass.
    pub impact_band_hz: f64,
}

impl Default for FilterSection {
    /// The paper's filters (Sect. 5.2–5.3) and the impact band's 10 Hz.
    fn default() -> Self {
        Self {
            lpob_hz: filters::paper::LPOB_CUTOFF_HZ,
            bpob_low_hz: filters::paper::BPOB_LOW_HZ,
            bpob_high_hz: filters::paper::BPOB_HIGH_HZ,
            impact_band_hz: observer_core::IMPACT_BAND_HZ,
        }
    }
}

/// `[calibration]`: the margins left on the calibration data (read back for information only).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSection {
    /// The logs calibrated on.
    #[serde(default)]
    pub logs: Vec<String>,
    /// N1 ÷ collision-free LPOB peak, at rest.
    #[serde(with = "observer_core::serde_array::vector")]
    pub lpob_margin_rest: SVector<f64, 6>,
    /// N1 ÷ collision-free LPOB peak, moving.
    #[serde(with = "observer_core::serde_array::vector")]
    pub lpob_margin_moving: SVector<f64, 6>,
    /// N2 ÷ collision-free and push impact-band peak, at rest.
    #[serde(with = "observer_core::serde_array::vector")]
    pub impact_margin_rest: SVector<f64, 6>,
    /// N2 ÷ collision-free and push impact-band peak, moving.
    #[serde(with = "observer_core::serde_array::vector")]
    pub impact_margin_moving: SVector<f64, 6>,
    /// The choices the calibration ran with (`tauwatch calibrate`'s switches).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub options: Option<super::IdentificationOptions>,
    /// The filters the thresholds were calibrated with (absent: the paper's, which every
    /// calibration used before this key was written).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filters: Option<FilterSection>,
}

/// `detector.toml`: each section is a library type, so a new option of the supervisor, the
/// friction model or the start-up correction is in the file as soon as it is in the type.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorFile {
    /// Sample period, s.
    pub dt: f64,
    /// The arm.
    pub robot: RobotSection,
    /// Filters.
    pub filters: FilterSection,
    /// Friction compensation.
    pub friction: SmoothStribeck<f64, 6>,
    /// Corrected inertial parameters (absent: the URDF's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<InertialParameters<f64, 6>>,
    /// A tool on the last body that the model (and the calibration) did not have: added to
    /// the last body after `[model]` (a tool change needs no recalibration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<robots::model::inertial::Payload<f64>>,
    /// The drives' torque ripple at once and twice per motor revolution, added to the model
    /// (`robots::model::ripple`; `calibrate --ripple-gear-ratio` identifies it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ripple: Option<robots::model::ripple::TorqueRipple<6>>,
    /// What the calibration left unknown of the model's torque at rest, G(q) + the friction
    /// offsets, as directions of its posterior covariance (`robots::identify::gravity_spread`): N1 grows
    /// with it at poses the calibration logs did not visit (absent: it does not).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_spread: Option<robots::dynamics::rest_torque_spread::RestTorqueSpread<f64, 6>>,
    /// Thresholds, distinction, episodes, joint states, isolation and reactions.
    pub supervisor: SupervisorOptions<f64, 6>,
    /// Eq. 34, if enabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub startup: Option<StartupOptions<f64, 6>>,
    /// Log layout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<InputSection>,
    /// The joints' velocity and torque limits beyond which a sample is a fault
    /// (`observer_core::JointLimits`), where the calibration logs went beyond the arm's
    /// description's (absent: the description's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<observer_core::JointLimits<f64, 6>>,
    /// The stuck-channel limits (`observer_core::StuckLimits`; absent: no check).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stuck: Option<observer_core::StuckLimits<6>>,
    /// Margins on the calibration logs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<CalibrationSection>,
}

impl DetectorFile {
    /// Reads a detector file and validates every section once, here: the robot, the period,
    /// the filters, the friction model, the inertial parameters, the supervisor, the start-up
    /// correction and the input layout.
    ///
    /// # Errors
    /// [`SettingsError`] naming the file, the key and the value.
    pub fn read(path: &Path) -> Result<Self, SettingsError> {
        Self::resolved(read_toml(path)?, path)
    }

    /// As [`DetectorFile::read`], from the file's text; `path` names it in errors, and a
    /// relative URDF path is taken relative to its folder.
    ///
    /// # Errors
    /// [`SettingsError`] naming `path`, the key and the value.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, SettingsError> {
        let d = toml::from_str(text).map_err(|e| SettingsError::Parse {
            file: path.to_path_buf(),
            message: super::parse_message(text, &e),
        })?;
        Self::resolved(d, path)
    }

    fn resolved(mut d: Self, path: &Path) -> Result<Self, SettingsError> {
        if let Some(u) = &d.robot.urdf {
            if u.is_relative() {
                let base = path.parent().unwrap_or(Path::new("."));
                d.robot.urdf = Some(base.join(u));
            }
        }
        d.validate(path)?;
        Ok(d)
    }

    /// Checks every section (what [`DetectorFile::read`] runs); `path` names the file in errors.
    ///
    /// # Errors
    /// [`SettingsError`] naming the file, the key and the value.
    pub fn validate(&self, path: &Path) -> Result<(), SettingsError> {
        let invalid = |key: &str, message: String| SettingsError::Invalid {
            file: path.into(),
            key: key.into(),
            message,
        };
        let config = |section: &'static str| {
            move |source: observer_core::ConfigError| SettingsError::Config {
                file: path.into(),
                section,
                source,
            }
        };
        if self.robot.builtin.is_some() == self.robot.urdf.is_some() {
            return Err(invalid(
                "robot",
                "give exactly one of builtin = \"ur5|ur10|puma560\" and urdf = \"FILE\"".into(),
            ));
        }
        if let Some(id) = &self.robot.identity {
            if !id.is_well_formed() {
                return Err(invalid(
                    "robot.identity.fingerprint",
                    format!(
                        "{:?}: expected 16 hex digits (what calibrate writes)",
                        crate::log::clip(&id.fingerprint)
                    ),
                ));
            }
        }
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return Err(invalid(
                "dt",
                format!("{}: expected a period > 0 s", self.dt),
            ));
        }
        let f = &self.filters;
        for (key, v) in [
            ("filters.lpob_hz", f.lpob_hz),
            ("filters.bpob_low_hz", f.bpob_low_hz),
            ("filters.bpob_high_hz", f.bpob_high_hz),
            ("filters.impact_band_hz", f.impact_band_hz),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(invalid(key, format!("{v}: expected a frequency > 0 Hz")));
            }
        }
        if let Some(c) = &self.calibration {
            // The thresholds fit the filters they were calibrated with, and no other: a
            // filter edited by hand would leave N1 and N2 where another filter's residual
            // peaked, too high or too low without a word.
            let used = c.filters.unwrap_or_default();
            for (key, now, then) in [
                ("filters.lpob_hz", f.lpob_hz, used.lpob_hz),
                ("filters.bpob_low_hz", f.bpob_low_hz, used.bpob_low_hz),
                ("filters.bpob_high_hz", f.bpob_high_hz, used.bpob_high_hz),
                (
                    "filters.impact_band_hz",
                    f.impact_band_hz,
                    used.impact_band_hz,
                ),
            ] {
                if now != then {
                    return Err(invalid(
                        key,
                        format!(
                            "{now} Hz, but the thresholds were calibrated with {then} Hz: they fit that filter only; restore {then}, or calibrate again"
                        ),
                    ));
                }
            }
        }
        if !(f.bpob_low_hz < f.bpob_high_hz) {
            return Err(invalid(
                "filters.bpob_low_hz",
                format!(
                    "{}: expected below bpob_high_hz = {}",
                    f.bpob_low_hz, f.bpob_high_hz
                ),
            ));
        }
        self.friction.validate().map_err(config("friction"))?;
        if let Some(r) = &self.ripple {
            r.validate().map_err(config("ripple"))?;
        }
        if let Some(s) = &self.model_spread {
            s.validate().map_err(config("model_spread"))?;
        }
        // A slope on the spread without the spread itself would be ignored in silence.
        let slope = self.supervisor.lpob_envelope.spread;
        if self.model_spread.is_none() && slope.iter().any(|u| *u != 0.0) {
            return Err(invalid(
                "supervisor.lpob_envelope.spread",
                format!(
                    "{}: expected 0 on every joint without a [model_spread] section (N1 grows with a spread the file does not give)",
                    slope.max()
                ),
            ));
        }
        if let Some(p) = &self.payload {
            p.validate().map_err(config("payload"))?;
        }
        if let Some(m) = &self.model {
            m.validate().map_err(config("model"))?;
        }
        self.supervisor.validate().map_err(config("supervisor"))?;
        if let Some(s) = &self.startup {
            s.validate().map_err(config("startup"))?;
        }
        if let Some(i) = &self.input {
            i.column_map()
                .map_err(|m| invalid("input", m))
                .map(|_| ())?;
        }
        if let Some(l) = &self.limits {
            l.validate().map_err(config("limits"))?;
        }
        if let Some(s) = &self.stuck {
            s.validate().map_err(config("stuck"))?;
        }
        Ok(())
    }

    /// Applies the `[model]` correction to the URDF's model, then adds the `[payload]`.
    pub fn apply_model(&self, base: &SerialChain<f64, 6>) -> SerialChain<f64, 6> {
        let corrected = match &self.model {
            Some(c) => c.apply_to(base),
            None => *base,
        };
        match &self.payload {
            Some(p) => p.attach_to(&corrected),
            None => corrected,
        }
    }

    /// The file's text, a comment per key ([`super::docs`]).
    ///
    /// # Errors
    /// What `toml_edit` reports for a value TOML cannot hold.
    pub fn to_toml(&self) -> Result<String, toml_edit::ser::Error> {
        super::docs::commented(
            self,
            "tauwatch detector settings, written by `tauwatch calibrate`.\n\
             Read by `tauwatch observe --config`; every key is required unless marked optional.\n\
             Per-joint arrays list joints 1..6.",
            super::docs::DETECTOR_FILE,
        )
    }
}
