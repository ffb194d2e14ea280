//! `[input]`: where the quantities are in a log, with the layouts the program knows by name.

use observer_core::MotorModel;
use serde::{Deserialize, Serialize};

use crate::log::{ColumnMap, Effort};

/// A log layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// `t,q1..q6,qd1..qd6,tau1..tau6` (comma separated).
    Csv,
    /// The UR RTDE recorder: space separated, timestamp, actual_q_i, actual_qd_i,
    /// actual_current_i (needs the gear ratios and torque constants).
    Rtde,
    /// Any layout, by the column patterns of `[input]` (a config file only: not a `--format`
    /// value, since the flags cannot give the patterns).
    #[value(skip)]
    Custom,
}

/// `[input]`: the log layout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSection {
    /// The layout.
    pub format: LogFormat,
    /// Custom layout: delimiter (one character, `space`, `tab`, or `blanks` for runs of
    /// spaces and tabs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delimiter: Option<String>,
    /// Custom layout: `false` when the first line is data (columns named by number: `"1"`,
    /// `"2"`, …, patterns such as `q = "{j+1}"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<bool>,
    /// Custom: time column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// Custom: seconds per time unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_scale: Option<f64>,
    /// Custom: position pattern (`{j}` 1-based, `{i}` 0-based).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<String>,
    /// Custom: velocity pattern; absent: derived from q.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd: Option<String>,
    /// Custom: torque pattern.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<String>,
    /// Custom: current pattern (needs the motor model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<String>,
    /// `[input.motor]`: the drives that turn a log's currents into torques.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<MotorModel<f64, 6>>,
    /// Largest relative deviation of a time step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_tolerance: Option<f64>,
    /// Resample irregular logs onto this period, s (linear interpolation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resample: Option<f64>,
    /// Rows held to sort rows written out of time order (1024).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reorder_window: Option<usize>,
    /// Per joint, multiplies the logged torque (the correction of a wrong or sign-flipped
    /// current constant, from `calibrate --identify-torque-gain`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "observer_core::serde_array::vector::option"
    )]
    pub torque_gain: Option<nalgebra::SVector<f64, 6>>,
    /// The torque channel's delay after the state, s (a late torque sensor).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_delay: Option<f64>,
    /// The torque channel's first-order low-pass time constant, s (a torque sensor's
    /// smoothing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_lowpass: Option<f64>,
    /// The unit of q and q̇: `rad` (default) or `deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_unit: Option<crate::log::AngleUnit>,
    /// Per joint, ±1: the log's joint direction against the model's.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "observer_core::serde_array::vector::option"
    )]
    pub q_sign: Option<nalgebra::SVector<f64, 6>>,
    /// Per joint, the model's q at the log's zero, rad.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "observer_core::serde_array::vector::option"
    )]
    pub q_offset: Option<nalgebra::SVector<f64, 6>>,
    /// What the effort values are: `torque` (N·m, default) or `current` (motor currents, A,
    /// turned into torques by `[input.motor]`), for the sessions' CSV and for ROS 2 bags.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort: Option<EffortKind>,
    /// A ROS 2 bag's topic of `sensor_msgs/msg/JointState` (`/joint_states`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub topic: Option<String>,
    /// A ROS 2 bag's clock: `header` (the message's stamp, default) or `log` (the recorder's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bag_time: Option<crate::log::BagTime>,
}

/// What a log's effort values are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum EffortKind {
    /// Joint torques, N·m.
    Torque,
    /// Motor currents, A.
    Current,
}

impl InputSection {
    /// The sessions' CSV layout.
    pub fn csv() -> Self {
        Self {
            format: LogFormat::Csv,
            delimiter: None,
            header: None,
            time: None,
            time_scale: None,
            q: None,
            qd: None,
            tau: None,
            current: None,
            motor: None,
            dt_tolerance: None,
            resample: None,
            reorder_window: None,
            torque_gain: None,
            torque_delay: None,
            torque_lowpass: None,
            angle_unit: None,
            q_sign: None,
            q_offset: None,
            effort: None,
            topic: None,
            bag_time: None,
        }
    }

    /// The column map.
    ///
    /// # Errors
    /// A message naming the missing or bad field.
    pub fn column_map(&self) -> Result<ColumnMap<6>, String> {
        let motor = || -> Result<MotorModel<f64, 6>, String> {
            let m = self.motor.ok_or(
                "a log of motor currents needs [input.motor] gear_ratio and torque_constant (6 values each)",
            )?;
            m.validate().map_err(|e| e.to_string())?;
            Ok(m)
        };
        let mut map = match self.format {
            LogFormat::Csv => ColumnMap::csv(),
            LogFormat::Rtde => ColumnMap::rtde(motor()?),
            LogFormat::Custom => {
                let need = |v: &Option<String>, name: &str| {
                    v.clone()
                        .ok_or_else(|| format!("format = \"custom\" needs `{name}`"))
                };
                let effort = match (&self.tau, &self.current) {
                    (Some(t), None) => Effort::Torque(t.clone()),
                    (None, Some(c)) => Effort::Current {
                        pattern: c.clone(),
                        motor: motor()?,
                    },
                    _ => {
                        return Err(
                            "format = \"custom\" needs exactly one of `tau` and `current`".into(),
                        )
                    }
                };
                let delim = self.delimiter.clone().unwrap_or_else(|| ",".into());
                let blank_separated = delim == "blanks";
                let d = match delim.as_str() {
                    "blanks" => b',',
                    "space" | " " => b' ',
                    "tab" | "\t" => b'\t',
                    s if s.len() == 1 => s.as_bytes()[0],
                    s => {
                        return Err(format!(
                            "delimiter `{s}`: expected one character, `space`, `tab` or `blanks`"
                        ))
                    }
                };
                let time_scale = self.time_scale.unwrap_or(1.0);
                if !(time_scale > 0.0 && time_scale.is_finite()) {
                    return Err(format!(
                        "time_scale = {}: expected seconds per unit of the time column, > 0",
                        observer_core::validate::Shown(time_scale)
                    ));
                }
                ColumnMap {
                    delimiter: d,
                    blank_separated,
                    header: self.header.unwrap_or(true),
                    time: need(&self.time, "time")?,
                    time_scale,
                    q: need(&self.q, "q")?,
                    qd: self.qd.clone(),
                    effort,
                    dt_tolerance: 0.01,
                    strict: false,
                    resample: None,
                    reorder_window: crate::log::REORDER_WINDOW,
                    torque_gain: nalgebra::SVector::repeat(1.0),
                    torque_delay: 0.0,
                    torque_lowpass: 0.0,
                    angle_unit: crate::log::AngleUnit::Rad,
                    q_sign: nalgebra::SVector::repeat(1.0),
                    q_offset: nalgebra::SVector::zeros(),
                    bag: crate::log::BagLayout::default(),
                }
            }
        };
        if let Some(t) = self.dt_tolerance {
            if !(t > 0.0 && t < 1.0) {
                return Err(format!("dt_tolerance = {t}: expected a fraction in (0, 1)"));
            }
            map.dt_tolerance = t;
        }
        if let Some(k) = self.torque_gain {
            if let Some((j, x)) = k
                .iter()
                .enumerate()
                .find(|(_, x)| !(x.is_finite() && **x != 0.0 && x.abs() <= 100.0))
            {
                return Err(format!(
                    "torque_gain[{}] = {x}: expected a finite, non-zero factor within ±100",
                    j + 1
                ));
            }
            map.torque_gain = k;
        }
        if let Some(u) = self.angle_unit {
            map.angle_unit = u;
        }
        if let Some(sg) = self.q_sign {
            if let Some((j, x)) = sg.iter().enumerate().find(|(_, x)| x.abs() != 1.0) {
                return Err(format!("q_sign[{}] = {x}: expected 1 or -1", j + 1));
            }
            map.q_sign = sg;
        }
        if let Some(o) = self.q_offset {
            if let Some((j, x)) = o
                .iter()
                .enumerate()
                .find(|(_, x)| !(x.is_finite() && x.abs() <= 100.0))
            {
                return Err(format!(
                    "q_offset[{}] = {x}: expected a finite offset within ±100 rad",
                    j + 1
                ));
            }
            map.q_offset = o;
        }
        if let Some(d) = self.torque_delay {
            if !(d.is_finite() && (0.0..=1.0).contains(&d)) {
                return Err(format!("torque_delay = {d}: expected a delay in [0, 1] s"));
            }
            map.torque_delay = d;
        }
        if let Some(t) = self.torque_lowpass {
            if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
                return Err(format!(
                    "torque_lowpass = {t}: expected a time constant in [0, 1] s"
                ));
            }
            map.torque_lowpass = t;
        }
        if let Some(w) = self.reorder_window {
            if !(1..=1 << 20).contains(&w) {
                return Err(format!("reorder_window = {w}: expected 1 to 1048576 rows"));
            }
            map.reorder_window = w;
        }
        if let Some(p) = self.resample {
            if !(p.is_finite() && p > 0.0) {
                return Err(format!("resample = {p}: expected a period in s > 0"));
            }
            map.resample = Some(p);
        }
        if self.effort == Some(EffortKind::Current) {
            if let Effort::Torque(pattern) = &map.effort {
                map.effort = Effort::Current {
                    pattern: pattern.clone(),
                    motor: motor()?,
                };
            }
        } else if self.effort == Some(EffortKind::Torque) {
            if let Effort::Current { .. } = map.effort {
                return Err(
                    "effort = \"torque\", but this layout logs motor currents (format rtde, or `current`)"
                        .into(),
                );
            }
        }
        if let Some(t) = &self.topic {
            if t.is_empty() {
                return Err("topic = \"\": expected a ROS 2 topic such as /joint_states".into());
            }
            map.bag.topic = t.clone();
            map.bag.given = true;
        }
        if let Some(b) = self.bag_time {
            map.bag.time = b;
            map.bag.given = true;
        }
        Ok(map)
    }
}
