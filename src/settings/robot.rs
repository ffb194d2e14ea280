//! `[robot]`: which arm model the settings belong to.

use std::path::PathBuf;

use observer_core::SampleLimits;
use robots::model::urdf::{ChainSpec, UrdfError};
use robots::{model::builtin, SerialChain};
use serde::{Deserialize, Serialize};

/// The arms built into the program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum BuiltinArm {
    /// Universal Robots UR5.
    Ur5,
    /// Universal Robots UR10.
    Ur10,
    /// PUMA 560 (Armstrong, Khatib, Burdick 1986).
    Puma560,
}

impl BuiltinArm {
    /// `ur5`, `ur10` or `puma560`, as in the files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BuiltinArm::Ur5 => "ur5",
            BuiltinArm::Ur10 => "ur10",
            BuiltinArm::Puma560 => "puma560",
        }
    }

    /// The arm's rated payload, kg (its maker's data sheet: UR5 5 kg, UR10 10 kg; PUMA 560
    /// 2.5 kg, Unimation's).
    pub fn rated_payload(self) -> f64 {
        match self {
            BuiltinArm::Ur5 => 5.0,
            BuiltinArm::Ur10 => 10.0,
            BuiltinArm::Puma560 => 2.5,
        }
    }

    /// The arm's model.
    pub fn model(self) -> SerialChain<f64, 6> {
        match self {
            BuiltinArm::Ur5 => builtin::UR5,
            BuiltinArm::Ur10 => builtin::UR10,
            BuiltinArm::Puma560 => builtin::puma560(),
        }
    }

    /// The input limits of the arm's joints (its URDF's velocity and effort limits; the
    /// PUMA 560's table has none, so its limits are the defaults).
    pub fn limits(self) -> SampleLimits<f64, 6> {
        match self {
            BuiltinArm::Ur5 => SampleLimits::from_joint_limits(
                builtin::UR5_VELOCITY_LIMITS,
                builtin::UR5_EFFORT_LIMITS,
            ),
            BuiltinArm::Ur10 => SampleLimits::from_joint_limits(
                builtin::UR10_VELOCITY_LIMITS,
                builtin::UR10_EFFORT_LIMITS,
            ),
            BuiltinArm::Puma560 => SampleLimits::default(),
        }
    }
}

/// The joints of the built-in UR5 and UR10, as their URDFs (and Universal Robots' ROS 2
/// driver) name them.
pub const UR_JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// The arm a command runs on: its name, its model as given (before any `[model]`
/// correction) and what its input samples must satisfy.
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    /// The built-in arm's name, or the URDF's `<robot name>`.
    pub name: String,
    /// The model.
    pub model: SerialChain<f64, 6>,
    /// Three times the joints' velocity and effort limits, where the arm gives them: a
    /// logged torque beyond is a fault, bridged and reported, never a collision.
    pub limits: SampleLimits<f64, 6>,
    /// The moving joints' names, in the model's order (a ROS 2 bag's joints are matched to
    /// them by name).
    pub joint_names: Vec<String>,
}

impl Arm {
    /// What a calibration on this arm records.
    pub fn identity(&self) -> ArmIdentity {
        ArmIdentity::of(&self.name, &self.model)
    }

    /// A built-in arm.
    pub fn builtin(arm: BuiltinArm) -> Self {
        Self {
            name: arm.name().into(),
            model: arm.model(),
            limits: arm.limits(),
            joint_names: UR_JOINT_NAMES.iter().map(|n| n.to_string()).collect(),
        }
    }

    /// The arm a URDF's chain describes.
    ///
    /// # Errors
    /// [`UrdfError::DofMismatch`] unless the chain has 6 moving joints.
    pub fn from_spec(spec: &ChainSpec) -> Result<Self, UrdfError> {
        let model = SerialChain::from_spec(spec)?;
        let limit = |f: fn(&robots::model::urdf::JointSpec) -> Option<f64>| {
            core::array::from_fn(|i| f(&spec.joints[i]))
        };
        Ok(Self {
            name: spec.name.clone(),
            model,
            limits: SampleLimits::from_joint_limits(
                limit(|j| j.velocity_limit),
                limit(|j| j.effort_limit),
            ),
            joint_names: spec.joints.iter().map(|j| j.name.clone()).collect(),
        })
    }
}

/// `[robot]`: exactly one of `builtin` and `urdf`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// A built-in arm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub builtin: Option<BuiltinArm>,
    /// A URDF file (relative to the settings file's folder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
    /// The arm the settings were calibrated on (written by `calibrate`): `observe` refuses
    /// to run them on another arm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identity: Option<ArmIdentity>,
}

/// `[robot.identity]`: which arm a calibration belongs to.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmIdentity {
    /// The built-in arm's name, or the URDF's `<robot name>`.
    pub name: String,
    /// [`SerialChain::fingerprint`] of the arm's model as given (before `[model]` corrects
    /// it): 16 hex digits.
    pub fingerprint: String,
}

impl ArmIdentity {
    /// The identity of the arm `name` with the model `model`.
    pub fn of(name: &str, model: &SerialChain<f64, 6>) -> Self {
        Self {
            name: name.into(),
            fingerprint: model.fingerprint(),
        }
    }

    /// Whether `fingerprint` is 16 hex digits.
    pub fn is_well_formed(&self) -> bool {
        self.fingerprint.len() == 16 && self.fingerprint.bytes().all(|b| b.is_ascii_hexdigit())
    }
}
