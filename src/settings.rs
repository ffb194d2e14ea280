//! The settings files of the command-line tools, read with `serde` + `toml` and written with a
//! comment per field:
//!
//! * `friction.toml` (`tauwatch identify-friction`): per joint the Eq. 40 levels' fits and the
//!   model kept;
//! * `detector.toml` (`tauwatch calibrate`): everything `tauwatch observe` needs — robot,
//!   period, filters, friction, the corrected inertial parameters, thresholds, distinction,
//!   episode, isolation, supervisor and start-up settings, the input layout, and the margins
//!   left on the calibration logs.
//!
//! Unknown fields are errors (a typo must not silently fall back to a default).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, SVector, Vector3};
use observer_core::{
    CollisionReaction, IsolationOptions, JointStateOptions, JointThresholds, StartupOptions,
    SupervisorOptions,
};
use robots::friction::{SmoothStribeck, StribeckParams};
use robots::SerialChain;
use serde::Deserialize;

use crate::log::{ColumnMap, Effort};

/// Why a settings file could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// The file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The TOML is malformed, a field is missing, unknown or of the wrong type.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// What `toml` reported (with line and column).
        message: String,
    },
    /// A value is outside its range.
    #[error("{file}: {field}: {message}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The field.
        field: String,
        /// What is wrong.
        message: String,
    },
}

fn read_toml<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, SettingsError> {
    let text = std::fs::read_to_string(path).map_err(|source| SettingsError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| SettingsError::Parse {
        file: path.to_path_buf(),
        message: e.to_string().trim_end().replace('\n', " "),
    })
}

/// One joint of `friction.toml`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointFriction {
    /// Joint, 1-based.
    pub joint: usize,
    /// `coulomb_viscous` or `stribeck`.
    pub model: String,
    /// F_c, N·m.
    pub coulomb: f64,
    /// F_v, N·m·s/rad.
    pub viscous: f64,
    /// RMS of the linear fit, N·m.
    pub rms_linear: f64,
    /// Eq. 36 λ₁..λ₄ (N·m, N·m·s/rad, N·m, s/rad), if fitted.
    #[serde(default)]
    pub stribeck: Option<[f64; 4]>,
    /// RMS of the Eq. 36 fit, N·m.
    #[serde(default)]
    pub rms_stribeck: Option<f64>,
    /// Velocity levels used.
    pub levels: usize,
}

/// `friction.toml`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionFile {
    /// Per joint.
    pub joint: Vec<JointFriction>,
}

impl FrictionFile {
    /// Reads and checks a friction file for a 6-joint arm.
    ///
    /// # Errors
    /// [`SettingsError`] naming the file and field.
    pub fn read(path: &Path) -> Result<Self, SettingsError> {
        let f: Self = read_toml(path)?;
        for j in &f.joint {
            if !(1..=6).contains(&j.joint) {
                return Err(SettingsError::Invalid {
                    file: path.into(),
                    field: "joint".into(),
                    message: format!("joint {} is not in 1..=6", j.joint),
                });
            }
            if !(j.model == "coulomb_viscous" || j.model == "stribeck" && j.stribeck.is_some()) {
                return Err(SettingsError::Invalid {
                    file: path.into(),
                    field: format!("joint {} model", j.joint),
                    message: format!(
                        "`{}`: expected coulomb_viscous, or stribeck with a stribeck = [λ1, λ2, λ3, λ4] field",
                        j.model
                    ),
                });
            }
            let vals = [j.coulomb, j.viscous]
                .into_iter()
                .chain(j.stribeck.into_iter().flatten());
            if vals.clone().any(|v| !v.is_finite()) {
                return Err(SettingsError::Invalid {
                    file: path.into(),
                    field: format!("joint {}", j.joint),
                    message: "a coefficient is not finite".into(),
                });
            }
        }
        Ok(f)
    }

    /// The compensation model, joints not in the file without friction.
    pub fn model(&self) -> FrictionSection {
        let mut s = FrictionSection::none();
        for j in &self.joint {
            let i = j.joint - 1;
            match (j.model.as_str(), j.stribeck) {
                ("stribeck", Some(l)) => {
                    s.coulomb[i] = l[0];
                    s.viscous[i] = l[1];
                    s.stribeck[i] = l[2];
                    s.stribeck_velocity[i] = if l[3] > 0.0 { 1.0 / l[3] } else { 1.0 };
                }
                _ => {
                    s.coulomb[i] = j.coulomb;
                    s.viscous[i] = j.viscous;
                }
            }
        }
        s
    }
}

/// The friction compensation of `detector.toml`: F = sgn(q̇)(F_c + F_v|q̇| + F_s e^{−|q̇|/q̇_s}),
/// sgn smoothed over `sign_scale`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSection {
    /// F_c per joint, N·m.
    pub coulomb: [f64; 6],
    /// F_v per joint, N·m·s/rad.
    pub viscous: [f64; 6],
    /// F_s per joint, N·m.
    pub stribeck: [f64; 6],
    /// q̇_s per joint, rad/s.
    pub stribeck_velocity: [f64; 6],
    /// Velocity scale of the smoothed sign, rad/s.
    pub sign_scale: f64,
}

impl FrictionSection {
    /// No friction.
    pub fn none() -> Self {
        Self {
            coulomb: [0.0; 6],
            viscous: [0.0; 6],
            stribeck: [0.0; 6],
            stribeck_velocity: [1.0; 6],
            sign_scale: crate::replay::FRICTION_SIGN_SCALE,
        }
    }

    /// The compensation model.
    pub fn model(&self) -> SmoothStribeck<f64, 6> {
        let mut joints = [StribeckParams::zero(); 6];
        for i in 0..6 {
            joints[i] = StribeckParams {
                coulomb: self.coulomb[i],
                viscous: self.viscous[i],
                stribeck: self.stribeck[i],
                stribeck_velocity: self.stribeck_velocity[i],
                shape: 1.0,
            };
        }
        SmoothStribeck {
            joints,
            epsilon: self.sign_scale,
        }
    }
}

/// `[robot]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// `ur5`, `ur10` or `puma560`.
    #[serde(default)]
    pub builtin: Option<String>,
    /// A URDF file (relative to the settings file's folder).
    #[serde(default)]
    pub urdf: Option<PathBuf>,
}

/// `[model]`: the corrected inertial parameters per body.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// kg.
    pub mass: [f64; 6],
    /// m, in each body's frame.
    pub com: [[f64; 3]; 6],
    /// kg·m² about the centre of mass: xx, yy, zz, xy, xz, yz.
    pub inertia: [[f64; 6]; 6],
}

/// `[filters]`, Hz.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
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

/// `[thresholds]`, N·m.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdSection {
    /// N1 at rest.
    pub lpob_rest: [f64; 6],
    /// N1 moving.
    pub lpob_moving: [f64; 6],
    /// N2 at rest.
    pub impact_rest: [f64; 6],
    /// N2 moving.
    pub impact_moving: [f64; 6],
}

/// `[decision]`: distinction, episodes, joint states, isolation and supervisor.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecisionSection {
    /// ρ.
    pub impact_ratio: f64,
    /// s.
    pub upgrade_window: f64,
    /// Fraction of N1.
    pub release_fraction: f64,
    /// s.
    pub release_time: f64,
    /// s.
    pub warmup: f64,
    /// rad/s.
    pub standstill_speed: f64,
    /// s.
    pub transition_hold: f64,
    /// s.
    pub isolation_window: f64,
    /// × N1.
    pub isolation_margin: f64,
    /// Fraction of the largest peak (contacts).
    pub isolation_relative: f64,
    /// Fraction of the largest peak (collisions).
    pub isolation_collision_relative: f64,
    /// N·m.
    pub isolation_min_torque: f64,
    /// s.
    pub pause_after: f64,
    /// s.
    pub resume_after: f64,
    /// `stop` or `retreat`.
    pub reaction: String,
}

/// `[startup]`: Eq. 34.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartupSection {
    /// Dimensionless.
    pub a: f64,
    /// rad/s².
    pub b: f64,
    /// N·m.
    pub w: [f64; 6],
    /// kg·m².
    pub g: [f64; 6],
    /// s.
    pub window: f64,
}

/// `[input]`: the log layout.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSection {
    /// `csv`, `rtde` or `custom`.
    pub format: String,
    /// Custom layout: delimiter (one character).
    #[serde(default)]
    pub delimiter: Option<String>,
    /// Custom: time column.
    #[serde(default)]
    pub time: Option<String>,
    /// Custom: seconds per time unit.
    #[serde(default)]
    pub time_scale: Option<f64>,
    /// Custom: position pattern (`{j}` 1-based, `{i}` 0-based).
    #[serde(default)]
    pub q: Option<String>,
    /// Custom: velocity pattern; absent: derived from q.
    #[serde(default)]
    pub qd: Option<String>,
    /// Custom: torque pattern.
    #[serde(default)]
    pub tau: Option<String>,
    /// Custom: current pattern (needs the motor model).
    #[serde(default)]
    pub current: Option<String>,
    /// n_har per joint (current logs).
    #[serde(default)]
    pub gear_ratio: Option<[f64; 6]>,
    /// K_dri per joint, N·m/A (current logs).
    #[serde(default)]
    pub torque_constant: Option<[f64; 6]>,
    /// Largest relative deviation of a time step.
    #[serde(default)]
    pub dt_tolerance: Option<f64>,
    /// Resample irregular logs onto this period, s (linear interpolation).
    #[serde(default)]
    pub resample: Option<f64>,
}

impl InputSection {
    /// The sessions' CSV layout.
    pub fn csv() -> Self {
        Self {
            format: "csv".into(),
            delimiter: None,
            time: None,
            time_scale: None,
            q: None,
            qd: None,
            tau: None,
            current: None,
            gear_ratio: None,
            torque_constant: None,
            dt_tolerance: None,
            resample: None,
        }
    }

    /// The column map.
    ///
    /// # Errors
    /// A message naming the missing or bad field.
    pub fn column_map(&self) -> Result<ColumnMap, String> {
        let motor = || -> Result<(Vec<f64>, Vec<f64>), String> {
            match (self.gear_ratio, self.torque_constant) {
                (Some(g), Some(k)) => Ok((g.to_vec(), k.to_vec())),
                _ => Err(
                    "a log of motor currents needs gear_ratio and torque_constant (6 values each)"
                        .into(),
                ),
            }
        };
        let mut map = match self.format.as_str() {
            "csv" => ColumnMap::csv(),
            "rtde" => {
                let (g, k) = motor()?;
                ColumnMap::rtde(g, k)
            }
            "custom" => {
                let need = |v: &Option<String>, name: &str| {
                    v.clone()
                        .ok_or_else(|| format!("format = \"custom\" needs `{name}`"))
                };
                let effort = match (&self.tau, &self.current) {
                    (Some(t), None) => Effort::Torque(t.clone()),
                    (None, Some(c)) => {
                        let (g, k) = motor()?;
                        Effort::Current {
                            pattern: c.clone(),
                            gear_ratio: g,
                            torque_constant: k,
                        }
                    }
                    _ => {
                        return Err(
                            "format = \"custom\" needs exactly one of `tau` and `current`".into(),
                        )
                    }
                };
                let delim = self.delimiter.clone().unwrap_or_else(|| ",".into());
                let d = match delim.as_str() {
                    "space" | " " => b' ',
                    "tab" | "\t" => b'\t',
                    s if s.len() == 1 => s.as_bytes()[0],
                    s => {
                        return Err(format!(
                            "delimiter `{s}`: expected one character, `space` or `tab`"
                        ))
                    }
                };
                ColumnMap {
                    delimiter: d,
                    time: need(&self.time, "time")?,
                    time_scale: self.time_scale.unwrap_or(1.0),
                    q: need(&self.q, "q")?,
                    qd: self.qd.clone(),
                    effort,
                    dt_tolerance: 0.01,
                    strict: false,
                    resample: None,
                }
            }
            other => return Err(format!("format `{other}`: expected csv, rtde or custom")),
        };
        if let Some(t) = self.dt_tolerance {
            if !(t > 0.0 && t < 1.0) {
                return Err(format!("dt_tolerance = {t}: expected a fraction in (0, 1)"));
            }
            map.dt_tolerance = t;
        }
        if let Some(p) = self.resample {
            if !(p.is_finite() && p > 0.0) {
                return Err(format!("resample = {p}: expected a period in s > 0"));
            }
            map.resample = Some(p);
        }
        Ok(map)
    }
}

/// `[calibration]`: the margins left on the calibration data (read back for information only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSection {
    /// The logs calibrated on.
    pub logs: Vec<String>,
    /// N1 ÷ collision-free LPOB peak, at rest.
    pub lpob_margin_rest: [f64; 6],
    /// N1 ÷ collision-free LPOB peak, moving.
    pub lpob_margin_moving: [f64; 6],
    /// N2 ÷ collision-free and push impact-band peak, at rest.
    pub impact_margin_rest: [f64; 6],
    /// N2 ÷ collision-free and push impact-band peak, moving.
    pub impact_margin_moving: [f64; 6],
}

/// `detector.toml`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorFile {
    /// The arm.
    pub robot: RobotSection,
    /// Sample period, s.
    pub dt: f64,
    /// Filters.
    pub filters: FilterSection,
    /// Friction compensation.
    pub friction: FrictionSection,
    /// Corrected inertial parameters (absent: the URDF's).
    #[serde(default)]
    pub model: Option<ModelSection>,
    /// Thresholds.
    pub thresholds: ThresholdSection,
    /// Decision settings.
    pub decision: DecisionSection,
    /// Eq. 34, if enabled.
    #[serde(default)]
    pub startup: Option<StartupSection>,
    /// Log layout.
    #[serde(default)]
    pub input: Option<InputSection>,
    /// Margins on the calibration logs.
    #[serde(default)]
    pub calibration: Option<CalibrationSection>,
}

fn arr(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

impl DetectorFile {
    /// Reads a detector file.
    ///
    /// # Errors
    /// [`SettingsError`] naming the file, line and field.
    pub fn read(path: &Path) -> Result<Self, SettingsError> {
        let mut d: Self = read_toml(path)?;
        if let Some(u) = &d.robot.urdf {
            if u.is_relative() {
                let base = path.parent().unwrap_or(Path::new("."));
                d.robot.urdf = Some(base.join(u));
            }
        }
        if d.robot.builtin.is_some() == d.robot.urdf.is_some() {
            return Err(SettingsError::Invalid {
                file: path.into(),
                field: "robot".into(),
                message: "give exactly one of builtin = \"ur5|ur10|puma560\" and urdf = \"FILE\""
                    .into(),
            });
        }
        if !(d.dt > 0.0 && d.dt.is_finite()) {
            return Err(SettingsError::Invalid {
                file: path.into(),
                field: "dt".into(),
                message: format!("{}: expected a period > 0 s", d.dt),
            });
        }
        Ok(d)
    }

    /// The supervisor options (validated when the monitor is built).
    pub fn supervisor_options(&self) -> Result<SupervisorOptions<f64, 6>, String> {
        let t = &self.thresholds;
        let d = &self.decision;
        let mut o = SupervisorOptions::scheduled(
            JointThresholds {
                rest: SVector::from(t.lpob_rest),
                moving: SVector::from(t.lpob_moving),
            },
            JointThresholds {
                rest: SVector::from(t.impact_rest),
                moving: SVector::from(t.impact_moving),
            },
        );
        o.impact_ratio = d.impact_ratio;
        o.upgrade_window = d.upgrade_window;
        o.release_fraction = d.release_fraction;
        o.release_time = d.release_time;
        o.warmup = d.warmup;
        o.joint_states = JointStateOptions {
            standstill_speed: d.standstill_speed,
            transition_hold: d.transition_hold,
        };
        o.isolation = IsolationOptions {
            window: d.isolation_window,
            margin: d.isolation_margin,
            relative: d.isolation_relative,
            collision_relative: d.isolation_collision_relative,
            min_torque: d.isolation_min_torque,
        };
        o.pause_after = d.pause_after;
        o.resume_after = d.resume_after;
        o.reaction = match d.reaction.as_str() {
            "stop" => CollisionReaction::Stop,
            "retreat" => CollisionReaction::Retreat,
            other => {
                return Err(format!(
                    "decision.reaction = `{other}`: expected stop or retreat"
                ))
            }
        };
        Ok(o)
    }

    /// The Eq. 34 options, if enabled.
    pub fn startup_options(&self) -> Option<StartupOptions<f64, 6>> {
        self.startup.map(|s| StartupOptions {
            a: SVector::repeat(s.a),
            b: SVector::repeat(s.b),
            w: SVector::from(s.w),
            g: SVector::from(s.g),
            window: s.window,
            standstill_speed: self.decision.standstill_speed,
        })
    }

    /// Applies the `[model]` correction to the URDF's model.
    pub fn apply_model(&self, base: &SerialChain<f64, 6>) -> SerialChain<f64, 6> {
        let mut m = *base;
        if let Some(c) = &self.model {
            for (i, j) in m.joints.iter_mut().enumerate() {
                j.mass = c.mass[i];
                j.com = Vector3::from(c.com[i]);
                let [xx, yy, zz, xy, xz, yz] = c.inertia[i];
                j.inertia = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
            }
        }
        m
    }

    /// The file's text, a comment per field.
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        let w = &mut s;
        let _ = writeln!(
            w,
            "# tauwatch detector settings, written by `tauwatch calibrate`."
        );
        let _ = writeln!(w, "# Read by `tauwatch observe --config`; every field is required unless marked optional.");
        let _ = writeln!(w, "# Per-joint arrays list joints 1..6.\n");
        let _ = writeln!(w, "dt = {}  # sample period of the logs, s\n", self.dt);
        let _ = writeln!(
            w,
            "[robot]  # the arm model: exactly one of builtin and urdf"
        );
        if let Some(b) = &self.robot.builtin {
            let _ = writeln!(w, "builtin = \"{b}\"  # ur5, ur10 or puma560");
        }
        if let Some(u) = &self.robot.urdf {
            let _ = writeln!(
                w,
                "urdf = {:?}  # URDF file, relative to this file's folder",
                u.display().to_string()
            );
        }
        let f = &self.filters;
        let _ = writeln!(w, "\n[filters]  # paper Sect. 5.2–5.3");
        let _ = writeln!(w, "lpob_hz = {}  # LPOB cut-off K/2π, Hz", f.lpob_hz);
        let _ = writeln!(
            w,
            "bpob_low_hz = {}  # BPOB lower edge K2/2π (human contact lies below), Hz",
            f.bpob_low_hz
        );
        let _ = writeln!(
            w,
            "bpob_high_hz = {}  # BPOB upper edge K1/2π, Hz",
            f.bpob_high_hz
        );
        let _ = writeln!(
            w,
            "impact_band_hz = {}  # corner of the impact band's extra high-pass on the BPOB, Hz",
            f.impact_band_hz
        );
        let fr = &self.friction;
        let _ = writeln!(w, "\n[friction]  # compensation F = sgn(q̇)(F_c + F_v|q̇| + F_s e^(−|q̇|/q̇_s)), identified from sweeps");
        let _ = writeln!(w, "coulomb = {}  # F_c, N·m", arr(&fr.coulomb));
        let _ = writeln!(w, "viscous = {}  # F_v, N·m·s/rad", arr(&fr.viscous));
        let _ = writeln!(
            w,
            "stribeck = {}  # F_s (Eq. 36 λ3), N·m",
            arr(&fr.stribeck)
        );
        let _ = writeln!(
            w,
            "stribeck_velocity = {}  # q̇_s (1/λ4), rad/s",
            arr(&fr.stribeck_velocity)
        );
        let _ = writeln!(
            w,
            "sign_scale = {}  # velocity over which sgn(q̇) is smoothed, rad/s",
            fr.sign_scale
        );
        if let Some(m) = &self.model {
            let _ = writeln!(w, "\n[model]  # optional: inertial parameters corrected from the collision-free logs (replace the URDF's)");
            let _ = writeln!(w, "mass = {}  # per body, kg", arr(&m.mass));
            let rows: Vec<String> = m.com.iter().map(|c| arr(c)).collect();
            let _ = writeln!(
                w,
                "com = [{}]  # centre of mass per body, in its frame, m",
                rows.join(", ")
            );
            let rows: Vec<String> = m.inertia.iter().map(|c| arr(c)).collect();
            let _ = writeln!(w, "inertia = [{}]  # about the centre of mass per body: xx, yy, zz, xy, xz, yz, kg·m²", rows.join(", "));
        }
        let t = &self.thresholds;
        let _ = writeln!(
            w,
            "\n[thresholds]  # N1 on the LPOB and N2 on the impact band, per joint state (Eq. 32)"
        );
        let _ = writeln!(
            w,
            "lpob_rest = {}  # N1 while the joint rests or just started/stopped, N·m",
            arr(&t.lpob_rest)
        );
        let _ = writeln!(
            w,
            "lpob_moving = {}  # N1 while the joint moves, N·m",
            arr(&t.lpob_moving)
        );
        let _ = writeln!(
            w,
            "impact_rest = {}  # N2 at rest, N·m",
            arr(&t.impact_rest)
        );
        let _ = writeln!(
            w,
            "impact_moving = {}  # N2 moving, N·m",
            arr(&t.impact_moving)
        );
        let d = &self.decision;
        let _ = writeln!(w, "\n[decision]  # distinction (Sect. 4.3), episodes, joint states, isolation, supervisor");
        let _ = writeln!(
            w,
            "impact_ratio = {}  # a collision needs impact band ≥ this × LPOB on the joint",
            d.impact_ratio
        );
        let _ = writeln!(w, "upgrade_window = {}  # a contact younger than this that turns into a collision is that collision, s", d.upgrade_window);
        let _ = writeln!(
            w,
            "release_fraction = {}  # an episode ends once every LPOB stays below this × N1 …",
            d.release_fraction
        );
        let _ = writeln!(w, "release_time = {}  # … for this long, s", d.release_time);
        let _ = writeln!(
            w,
            "warmup = {}  # detection armed this long after the first sample, s",
            d.warmup
        );
        let _ = writeln!(
            w,
            "standstill_speed = {}  # a joint slower than this rests, rad/s",
            d.standstill_speed
        );
        let _ = writeln!(w, "transition_hold = {}  # rest thresholds stay this long after a joint starts or stops, s", d.transition_hold);
        let _ = writeln!(
            w,
            "isolation_window = {}  # longest isolation window after a collision, s",
            d.isolation_window
        );
        let _ = writeln!(
            w,
            "isolation_margin = {}  # a joint carries the event above this × N1 …",
            d.isolation_margin
        );
        let _ = writeln!(
            w,
            "isolation_relative = {}  # … with at least this fraction of the largest peak (contacts) …",
            d.isolation_relative
        );
        let _ = writeln!(
            w,
            "isolation_collision_relative = {}  # … (collisions) …",
            d.isolation_collision_relative
        );
        let _ = writeln!(
            w,
            "isolation_min_torque = {}  # … and at least this torque, N·m",
            d.isolation_min_torque
        );
        let _ = writeln!(
            w,
            "pause_after = {}  # a contact pauses the task after this long, s",
            d.pause_after
        );
        let _ = writeln!(
            w,
            "resume_after = {}  # the task resumes this long after the contact went, s",
            d.resume_after
        );
        let _ = writeln!(
            w,
            "reaction = \"{}\"  # on a collision: stop or retreat",
            d.reaction
        );
        if let Some(st) = &self.startup {
            let _ = writeln!(w, "\n[startup]  # optional: Eq. 34, Δτ = a·W + b·G for `window` s after the arm leaves rest");
            let _ = writeln!(w, "a = {}  # dimensionless", st.a);
            let _ = writeln!(w, "b = {}  # rad/s²", st.b);
            let _ = writeln!(
                w,
                "w = {}  # W: the drives' breakaway torque (identified Coulomb friction), N·m",
                arr(&st.w)
            );
            let _ = writeln!(
                w,
                "g = {}  # G: joint inertia M_ii at the onsets, kg·m²",
                arr(&st.g)
            );
            let _ = writeln!(w, "window = {}  # s", st.window);
        }
        if let Some(i) = &self.input {
            let _ = writeln!(
                w,
                "\n[input]  # optional: the log layout (csv, rtde, custom)"
            );
            let _ = writeln!(w, "format = \"{}\"", i.format);
            let opt = |w: &mut String, k: &str, v: &Option<String>| {
                if let Some(v) = v {
                    let _ = writeln!(w, "{k} = {v:?}");
                }
            };
            opt(w, "delimiter", &i.delimiter);
            opt(w, "time", &i.time);
            opt(w, "q", &i.q);
            opt(w, "qd", &i.qd);
            opt(w, "tau", &i.tau);
            opt(w, "current", &i.current);
            if let Some(v) = i.time_scale {
                let _ = writeln!(w, "time_scale = {v}  # s per time unit");
            }
            if let Some(g) = &i.gear_ratio {
                let _ = writeln!(w, "gear_ratio = {}  # n_har", arr(g));
            }
            if let Some(k) = &i.torque_constant {
                let _ = writeln!(w, "torque_constant = {}  # K_dri, N·m/A", arr(k));
            }
            if let Some(t) = i.dt_tolerance {
                let _ = writeln!(
                    w,
                    "dt_tolerance = {t}  # largest relative deviation of a time step"
                );
            }
            if let Some(p) = i.resample {
                let _ = writeln!(
                    w,
                    "resample = {p}  # s: logs are linearly interpolated onto this period"
                );
            }
        }
        if let Some(c) = &self.calibration {
            let _ = writeln!(w, "\n[calibration]  # information: what the thresholds leave on the calibration logs (threshold ÷ largest value seen)");
            let logs: Vec<String> = c.logs.iter().map(|l| format!("{l:?}")).collect();
            let _ = writeln!(w, "logs = [{}]", logs.join(", "));
            let _ = writeln!(w, "lpob_margin_rest = {}", arr(&c.lpob_margin_rest));
            let _ = writeln!(w, "lpob_margin_moving = {}", arr(&c.lpob_margin_moving));
            let _ = writeln!(w, "impact_margin_rest = {}", arr(&c.impact_margin_rest));
            let _ = writeln!(w, "impact_margin_moving = {}", arr(&c.impact_margin_moving));
        }
        s
    }
}

/// The `[model]` section of a model.
pub fn model_section(m: &SerialChain<f64, 6>) -> ModelSection {
    ModelSection {
        mass: std::array::from_fn(|i| m.joints[i].mass),
        com: std::array::from_fn(|i| m.joints[i].com.into()),
        inertia: std::array::from_fn(|i| {
            let j = &m.joints[i].inertia;
            [
                j[(0, 0)],
                j[(1, 1)],
                j[(2, 2)],
                j[(0, 1)],
                j[(0, 2)],
                j[(1, 2)],
            ]
        }),
    }
}
