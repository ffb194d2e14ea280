//! The thresholds as one component: the schedule of N1 and N2 per joint and joint state
//! ([`schedule`]), N1's envelope over the arm's state ([`envelope`]), and the tracker of the
//! motion it scales with ([`motion`]). The supervisor reads the levels they give.

pub mod envelope;
pub mod motion;
pub mod schedule;

pub use envelope::{MotionFeatures, ThresholdEnvelope, MAX_DYNAMIC_SLOPE, SPREAD_SIGMAS};
pub use motion::{ContactGate, Motion, MotionTracker};
pub use schedule::{JointStateOptions, JointStates, JointThresholds};
