//! Input admission: what a sample must satisfy before it reaches the observers (the arm's
//! limits, a plausible step, a channel that still changes), and the faults said of it.

pub(crate) mod admission;
mod fault;
mod limits;
mod stuck;

pub use fault::{FaultReason, SampleFault, Signal};
pub use limits::{JointLimits, SampleLimits, JOINT_LIMIT_FACTOR};
pub use stuck::{
    RepeatTracker, StuckChannels, StuckLimits, PREDICTED_UP_TO, REPAIR_FROM, STUCK_ALLOWANCE,
    STUCK_FACTOR,
};
