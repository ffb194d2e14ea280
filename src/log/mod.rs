//! Joint logs: read as a stream (memory flat in the log length), from plain or gzip-compressed
//! (`.gz`) files, in any column layout.
//!
//! * `csv` (the sessions'): comma separated, `t,q1..qN,qd1..qdN,tau1..tauN`, SI units;
//! * `rtde` (the Universal Robots RTDE recorder): space separated, `timestamp`,
//!   `actual_q_0..`, `actual_qd_0..`, `actual_current_0..` (motor currents, A, turned into joint
//!   torques by the motor model τ = n_har·K_dri·i_m);
//! * any other logger through a [`ColumnMap`]: the time column, and column-name patterns for
//!   q, q̇ (optional) and τ or current, with `{j}` for the 1-based and `{i}` for the 0-based
//!   joint index.
//!
//! A log without q̇ gets it as the least-squares slope of q over ±10 ms
//! ([`SLOPE_HALF_WIDTH`]; one-sided at a segment's ends). A central difference would turn a
//! position noise σ_q into σ_q/(√2·dt) of velocity noise (7e-3 rad/s for σ_q = 1e-5 rad at
//! 1 kHz), which the observer's f(0⁺)·P term passes at gain K: several N·m on a shoulder, and
//! the whole log one event. The slope's noise is 20 times less at 1 kHz; the price is 10 ms of
//! look-ahead (a sample is given once the row 10 ms after it is read).
//!
//! Logs as real loggers write them: rows written out of time order (within a window) are put
//! back, repeated rows dropped, rows off the sample grid dropped, short gaps filled by
//! interpolation, and a longer gap ends a segment (the observers restart after it); each repair
//! is counted in [`Repairs`]. The sample period is the median step of the first rows; every
//! step must be a whole number of periods within `dt_tolerance` (relative), and a log with more
//! than 10 % of its rows off the grid is an error (resample it). Every error names the file,
//! the line, the column and what was expected.

mod bag;
mod correction;
mod error;
mod labels;
mod layout;
mod ordered;
mod raw;
mod read_ahead;
mod reader;
mod repairs;
mod resample;
mod rows;
mod source;
mod timeline;
mod velocity;

pub use bag::joint_state::{self, JointState};
pub use bag::{JOINT_STATE, MCAP_MAGIC};
pub use correction::{ChannelCorrection, TorqueDelay};
pub use error::{clip, LogError, ECHO_LIMIT};
pub use labels::{check_labels, read_labels, Label};
pub use layout::{
    AngleUnit, BagLayout, BagTime, ColumnMap, Effort, DEFAULT_TOPIC, MAX_GAP_PERIODS,
    REORDER_WINDOW,
};
pub use read_ahead::{ReadAhead, READ_AHEAD_BLOCK};
pub use reader::{read_log, read_log_with, LogReader};
pub use repairs::{Gap, Repairs, MAX_GAPS_KEPT};
pub use source::{MAX_HEADER_BYTES, MAX_LINE_BYTES};
pub use velocity::SLOPE_HALF_WIDTH;

/// One logged sample: the library's sample type, in f64.
pub type Sample<const N: usize> = observer_core::Sample<f64, N>;
