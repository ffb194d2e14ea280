//! `[robot]`: which arm model the settings belong to.

use std::path::PathBuf;

use robots::{builtin, SerialChain};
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

    /// The arm's model.
    pub fn model(self) -> SerialChain<f64, 6> {
        match self {
            BuiltinArm::Ur5 => builtin::UR5,
            BuiltinArm::Ur10 => builtin::UR10,
            BuiltinArm::Puma560 => builtin::puma560(),
        }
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
}
