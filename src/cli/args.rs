//! Arguments several commands share: the arm and the log layout.

use std::path::PathBuf;

use clap::Args;
use observer_core::MotorModel;
use robots::SerialChain;
use tauwatch::log::BagTime;
use tauwatch::log::ColumnMap;
use tauwatch::settings::{Arm, BuiltinArm, EffortKind, InputSection, LogFormat};

use super::error::{CliError, CliResult};

/// `--robot` or `--urdf`.
#[derive(Args, Clone, Debug)]
pub struct RobotArgs {
    /// A built-in arm.
    #[arg(long, value_enum, conflicts_with = "urdf")]
    pub robot: Option<BuiltinArm>,
    /// A URDF file of a 6-joint serial arm.
    #[arg(long, value_name = "FILE")]
    pub urdf: Option<PathBuf>,
}

impl RobotArgs {
    pub fn given(&self) -> bool {
        self.robot.is_some() || self.urdf.is_some()
    }

    /// The model; `None` when neither flag is given.
    pub fn model(&self) -> CliResult<Option<SerialChain<f64, 6>>> {
        Ok(self.arm()?.map(|a| a.model))
    }

    /// The arm of the flags; `None` when neither is given.
    pub fn arm(&self) -> CliResult<Option<Arm>> {
        if let Some(r) = self.robot {
            return Ok(Some(Arm::builtin(r)));
        }
        self.urdf
            .as_deref()
            .map(|p| tauwatch::detector::urdf_arm(p).map_err(CliError::from))
            .transpose()
    }
}

/// How to read the logs.
#[derive(Args, Clone, Debug)]
pub struct InputArgs {
    /// Log layout (a config's [input] section can also give a custom column mapping).
    #[arg(long, value_enum)]
    pub format: Option<LogFormat>,
    /// Gear ratios n_har of joints 1..6, comma separated (logs of motor currents).
    #[arg(long, value_delimiter = ',')]
    pub gear_ratio: Option<Vec<f64>>,
    /// Torque constants K_dri of joints 1..6 in N·m/A, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub torque_constant: Option<Vec<f64>>,
    /// Resample logs with irregular time stamps onto this period, s (linear interpolation of
    /// q, q̇ and τ; without it an irregular log is rejected).
    #[arg(long, value_name = "SECONDS")]
    pub resample: Option<f64>,
    /// The unit of q and q̇ in the logs: rad (default) or deg.
    #[arg(long, value_name = "rad|deg", value_parser = parse_angle_unit)]
    pub angle_unit: Option<tauwatch::log::AngleUnit>,
    /// Per joint, 1 or -1: the log's joint direction against the model's, comma separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q_sign: Option<Vec<f64>>,
    /// Per joint, rad: the model's q at the log's zero (q = sign·unit·q_log + offset).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q_offset: Option<Vec<f64>>,
    /// What the logged effort is: torque (N·m) or current (motor currents, A: give
    /// --gear-ratio and --torque-constant). Universal Robots' ROS 2 driver publishes currents
    /// in JointState's effort unless it is set to convert them.
    #[arg(long, value_enum)]
    pub effort: Option<EffortKind>,
    /// A ROS 2 bag's topic of sensor_msgs/msg/JointState (default /joint_states).
    #[arg(long, value_name = "TOPIC")]
    pub topic: Option<String>,
    /// A ROS 2 bag's clock: the message's header stamp (default) or the recorder's log time.
    #[arg(long, value_enum, value_name = "header|log")]
    pub time: Option<BagTime>,
}

fn parse_angle_unit(s: &str) -> Result<tauwatch::log::AngleUnit, String> {
    match s {
        "rad" => Ok(tauwatch::log::AngleUnit::Rad),
        "deg" => Ok(tauwatch::log::AngleUnit::Deg),
        _ => Err(format!("`{s}`: expected rad or deg")),
    }
}

impl InputArgs {
    /// The input section: the flags over `base` (a config's section), over the CSV default.
    pub fn section(&self, base: Option<&InputSection>) -> InputSection {
        let mut s = base.cloned().unwrap_or_else(InputSection::csv);
        if let Some(f) = self.format {
            s.format = f;
        }
        let six = |v: &Option<Vec<f64>>| {
            v.as_ref()
                .filter(|v| v.len() == 6)
                .map(|v| nalgebra::SVector::<f64, 6>::from_column_slice(v))
        };
        // A flag replaces its half of the base's motor model; the other half stays.
        let (gear, constant) = (six(&self.gear_ratio), six(&self.torque_constant));
        if gear.is_some() || constant.is_some() {
            let base = s.motor;
            match (
                gear.or(base.map(|m| m.gear_ratio)),
                constant.or(base.map(|m| m.torque_constant)),
            ) {
                (Some(g), Some(k)) => s.motor = Some(MotorModel::new(g, k)),
                // One half alone: the error names what is missing when the map is built.
                _ => s.motor = None,
            }
        }
        if self.resample.is_some() {
            s.resample = self.resample;
        }
        if self.angle_unit.is_some() {
            s.angle_unit = self.angle_unit;
        }
        if let Some(v) = six(&self.q_sign) {
            s.q_sign = Some(v);
        }
        if let Some(v) = six(&self.q_offset) {
            s.q_offset = Some(v);
        }
        if self.effort.is_some() {
            s.effort = self.effort;
        }
        if self.topic.is_some() {
            s.topic.clone_from(&self.topic);
        }
        if self.time.is_some() {
            s.bag_time = self.time;
        }
        s
    }

    pub fn column_map(&self, base: Option<&InputSection>) -> CliResult<ColumnMap<6>> {
        for (name, v) in [("--q-sign", &self.q_sign), ("--q-offset", &self.q_offset)] {
            if let Some(v) = v {
                if v.len() != 6 {
                    return Err(CliError(format!(
                        "{name}: expected 6 numbers separated by commas, got {v:?}"
                    )));
                }
            }
        }
        for (name, v) in [
            ("--gear-ratio", &self.gear_ratio),
            ("--torque-constant", &self.torque_constant),
        ] {
            if let Some(v) = v {
                if v.len() != 6 || v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                    return Err(CliError(format!(
                        "{name}: expected 6 positive numbers separated by commas, got {v:?}"
                    )));
                }
            }
        }
        let section = self.section(base);
        // A flag that cannot apply is an error, not ignored: the motor model converts currents.
        let currents = section.format == LogFormat::Rtde
            || (section.format == LogFormat::Custom && section.current.is_some())
            || section.effort == Some(EffortKind::Current);
        for (name, v) in [
            ("--gear-ratio", &self.gear_ratio),
            ("--torque-constant", &self.torque_constant),
        ] {
            if v.is_some() && !currents {
                return Err(CliError(format!(
                    "{name}: applies to logs of motor currents (--effort current, --format rtde, or a custom layout with `current`); these logs have torques"
                )));
            }
        }
        section
            .column_map()
            .map_err(|e| CliError(format!("input: {e}")))
    }
}
