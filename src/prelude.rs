//! What a first program needs, in one import: the arm models, the paper's monitor and its
//! options, the episode and event types, and nalgebra (the version the library is built with, so
//! a user's vectors are the library's without a second dependency).
//!
//! Renames in the root package, for code written against earlier versions: `replay` is
//! [`crate::workflow`] (`ReplayError` → `WorkflowError`, `build_monitor` →
//! `CalibrationSetup::monitor`, `each_output` → the monitor's `step_block`); `Monitor6` and
//! `ArmMonitor` are [`Monitor<6>`](Monitor); `workflow::calibrate` over in-memory logs is
//! `workflow::fit_detector` (the name `workflow::calibrate` is the whole calibration operation
//! now); `log::LogFaults` is [`crate::log::Repairs`] and `LogReader::faults` is `repairs`;
//! `Event`'s `start_time` and `detection_time` are `t_start` and `t_detect`, as `Episode`'s;
//! and the residual CSV of `simulate` has `observe`'s columns (`n1`, `priority`) before
//! `tau_ext`.
//!
//! ```
//! use tauwatch::prelude::*;
//!
//! let mut monitor: Monitor<6> = paper_monitor(
//!     // The arm model with its drives' torque ripple, here none.
//!     RippleDynamics::new(ChainDynamics::new(builtin::UR5), None),
//!     SmoothStribeck::none(5e-3),
//!     ObserverOptions::new(1e-3),
//!     SupervisorOptions::new(SVector::repeat(5.0), SVector::repeat(1.0)),
//! )
//! .unwrap();
//! // An arm at rest whose motors carry its weight: no external torque.
//! use observer_core::ObserverDynamics;
//! let q = SVector::zeros();
//! let weight = ChainDynamics::new(builtin::UR5).observer_terms(&q, &q).gravity;
//! let out = monitor.step(&q, &q, &weight);
//! assert!(out.event.is_none());
//! ```

pub use crate::workflow::replay;
pub use filters::paper::{paper_monitor, PaperMonitor};
pub use nalgebra;
pub use nalgebra::{SVector, Vector3};
pub use observer_core::{
    CollisionReaction, Episode, EpisodeKind, Event, EventKind, JointThresholds, MonitorOutput,
    NoFriction, ObserverOptions, Sample, SampleFault, StartupOptions, SupervisorOptions,
};
pub use robots::model::friction::{SmoothStribeck, StribeckParams};
pub use robots::model::ripple::{RippleDynamics, TorqueRipple};
pub use robots::{model::builtin, ChainDynamics, SerialChain};

/// The paper's monitor (LPOB + BPOB + supervisor) of an `N`-joint arm in f64 (the chain with
/// its drives' torque ripple, if any) with a smoothed Stribeck friction model: what
/// `tauwatch calibrate` and a [`Session`](crate::detector::Session) build. Its one name in
/// the program (the generic type is `observer_core::CollisionMonitor`).
pub use crate::workflow::Monitor;
