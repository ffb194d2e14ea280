//! Where the quantities are in a log: the layouts of the known loggers and any other through
//! column-name patterns.

use nalgebra::SVector;
use observer_core::MotorModel;

/// The unit of a log's joint angles (q) and angular velocities (q̇).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    /// rad and rad/s (SI, the default).
    #[default]
    Rad,
    /// Degrees and degrees per second (many controllers' own logs).
    Deg,
}

impl AngleUnit {
    /// rad per unit.
    pub fn to_rad(self) -> f64 {
        match self {
            AngleUnit::Rad => 1.0,
            AngleUnit::Deg => core::f64::consts::PI / 180.0,
        }
    }
}

/// What the effort columns of an `N`-joint log hold.
#[derive(Clone, Debug, PartialEq)]
pub enum Effort<const N: usize> {
    /// Joint torques, N·m.
    Torque(String),
    /// Motor currents, A, turned into joint torques by the motor model.
    Current {
        /// Column-name pattern.
        pattern: String,
        /// τ = n_har · K_dri · i_m.
        motor: MotorModel<f64, N>,
    },
}

/// Where the quantities are in a log of an `N`-joint arm.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnMap<const N: usize> {
    /// Field delimiter.
    pub delimiter: u8,
    /// Fields are separated by runs of blanks (spaces, tabs), not by `delimiter`.
    pub blank_separated: bool,
    /// The first line names the columns; without a header, the columns are named by their
    /// 1-based numbers ("1", "2", …) and the first line is data.
    pub header: bool,
    /// The time column.
    pub time: String,
    /// Multiplies the time column to give seconds (1 for s, 1e-3 for ms).
    pub time_scale: f64,
    /// Position column pattern (`{j}` 1-based, `{i}` 0-based joint index).
    pub q: String,
    /// Velocity column pattern; `None`: q̇ is derived from q.
    pub qd: Option<String>,
    /// Torque or current columns.
    pub effort: Effort<N>,
    /// Largest deviation of a time step from a whole number of periods, relative to the period.
    pub dt_tolerance: f64,
    /// Reject columns the layout does not name (the sessions' fixed layout); loggers that
    /// record more than the arm's state (RTDE) are read leniently.
    pub strict: bool,
    /// Resample onto this period, s, instead of rejecting irregular time stamps: each sample
    /// of the output is the linear interpolation of q, q̇ and τ between the two logged samples
    /// around it (a gap longer than `MAX_GAP_PERIODS` output periods ends a segment, since
    /// nothing can be interpolated across it).
    pub resample: Option<f64>,
    /// Rows held to put rows written out of time order back in place (a logger that writes
    /// some rows up to this many rows early is repaired; one further off is an error).
    pub reorder_window: usize,
    /// Multiplies each joint's torque (after the motor model for currents): the correction of
    /// a wrong or sign-flipped constant that `calibrate --identify-torque-gain` finds.
    pub torque_gain: SVector<f64, N>,
    /// The torque channel's delay after the state, s: the torque logged at t + delay goes with
    /// the state at t (a late torque sensor; `check` finds it).
    pub torque_delay: f64,
    /// The torque channel's first-order low-pass time constant, s (a torque sensor's
    /// smoothing, 0: none): the monitor passes the model's side through the same low-pass.
    pub torque_lowpass: f64,
    /// The unit of q and q̇.
    pub angle_unit: AngleUnit,
    /// Per joint, ±1: the log's joint direction against the model's (applied to q and q̇).
    pub q_sign: SVector<f64, N>,
    /// Per joint, the model's q at the log's zero, rad: q = sign·unit·q_log + offset.
    pub q_offset: SVector<f64, N>,
    /// How a ROS 2 bag (an MCAP file, recognised by its first bytes) is read: the topic, the
    /// time source and the arm's joint names. The effort, units and gains above apply too.
    pub bag: BagLayout,
}

/// Where a ROS 2 bag's samples are: `sensor_msgs/msg/JointState` on one topic.
#[derive(Clone, Debug, PartialEq)]
pub struct BagLayout {
    /// The topic (`/joint_states`).
    pub topic: String,
    /// Each sample's time.
    pub time: BagTime,
    /// The arm's joint names, in the model's order (its URDF's): a message's joints are
    /// matched to them by name, whatever their order in the message. Set from the arm.
    pub joints: Vec<String>,
    /// The topic or the time was given (`--topic`, `--time`, `[input] topic`, `bag_time`):
    /// a log that is not a bag is then refused, not read as if they applied.
    pub given: bool,
}

impl Default for BagLayout {
    fn default() -> Self {
        Self {
            topic: DEFAULT_TOPIC.into(),
            time: BagTime::Header,
            joints: Vec::new(),
            given: false,
        }
    }
}

/// The topic a bag is read from unless another is given.
pub const DEFAULT_TOPIC: &str = "/joint_states";

/// Which clock a bag's samples are on.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum BagTime {
    /// The message's `header.stamp` (when the driver sampled the state).
    Header,
    /// The bag's log time (when the recorder received the message).
    Log,
}

/// The longest gap between logged samples that is filled by interpolation (on the grid, or
/// by resampling), in periods; a longer one ends a segment.
pub const MAX_GAP_PERIODS: f64 = 10.0;

/// Rows held by default to sort rows written out of order: 1 s at 1 kHz.
pub const REORDER_WINDOW: usize = 1024;

impl<const N: usize> ColumnMap<N> {
    /// The sessions' layout: `t,q1..,qd1..,tau1..`.
    pub fn csv() -> Self {
        Self {
            delimiter: b',',
            blank_separated: false,
            header: true,
            time: "t".into(),
            time_scale: 1.0,
            q: "q{j}".into(),
            qd: Some("qd{j}".into()),
            effort: Effort::Torque("tau{j}".into()),
            dt_tolerance: 0.01,
            strict: true,
            resample: None,
            reorder_window: REORDER_WINDOW,
            bag: BagLayout::default(),
            torque_gain: SVector::repeat(1.0),
            torque_delay: 0.0,
            torque_lowpass: 0.0,
            angle_unit: AngleUnit::Rad,
            q_sign: SVector::repeat(1.0),
            q_offset: SVector::zeros(),
        }
    }

    /// The UR RTDE recorder's layout, with the motor model turning currents into torques.
    pub fn rtde(motor: MotorModel<f64, N>) -> Self {
        Self {
            delimiter: b' ',
            blank_separated: false,
            header: true,
            time: "timestamp".into(),
            time_scale: 1.0,
            q: "actual_q_{i}".into(),
            qd: Some("actual_qd_{i}".into()),
            effort: Effort::Current {
                pattern: "actual_current_{i}".into(),
                motor,
            },
            dt_tolerance: 0.05,
            strict: false,
            resample: None,
            reorder_window: REORDER_WINDOW,
            bag: BagLayout::default(),
            torque_gain: SVector::repeat(1.0),
            torque_delay: 0.0,
            torque_lowpass: 0.0,
            angle_unit: AngleUnit::Rad,
            q_sign: SVector::repeat(1.0),
            q_offset: SVector::zeros(),
        }
    }
}

/// The column of `joint` (0-based) for a pattern: `{j}` is the 1-based joint, `{i}` the
/// 0-based one, and `{j+K}` / `{i+K}` add K (columns by number in a log without a header:
/// `q = "{j+1}"` puts q1 in column 2).
pub(super) fn column_name(pattern: &str, joint: usize) -> String {
    let mut out = String::with_capacity(pattern.len());
    let mut rest = pattern;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        let Some(close) = after.find('}') else {
            out.push_str(&rest[open..]);
            return out;
        };
        let inner = &after[..close];
        let (var, add) = match inner.split_once('+') {
            Some((v, k)) => (v.trim(), k.trim().parse::<usize>().ok()),
            None => (inner.trim(), Some(0)),
        };
        match (var, add) {
            ("j", Some(k)) => out.push_str(&(joint + 1 + k).to_string()),
            ("i", Some(k)) => out.push_str(&(joint + k).to_string()),
            _ => {
                out.push('{');
                out.push_str(inner);
                out.push('}');
            }
        }
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    out
}
