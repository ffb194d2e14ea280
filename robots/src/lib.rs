//! # robots
//!
//! Compile-time-sized serial arm models for tauwatch: [`SerialChain<T, N>`](SerialChain) (an
//! immutable model) with its [`ChainData`] workspace, O(N) recursive algorithms (RNEA, the fused
//! observer terms P = M(q)q̇, Cᵀ(q,q̇)q̇, G(q), CRBA, forward dynamics, Jacobians), URDF loading
//! at run time and at compile time, built-in arms, and joint friction models (Eq. 35, 36).
//!
//! # Renames
//! `chain_spec` is [`urdf`] (the reader), with [`JointKind`] in [`chain`];
//! `simulation::Sample` is [`simulation::Simulated`], the library's [`observer_core::Sample`]
//! with the true external torque; `measurement::Measured` holds a `Sample` and the currents.

pub mod builtin;
pub mod chain;
pub mod chain_dynamics;
pub mod com_plausibility;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod dh;
pub mod forward_dynamics;
pub mod friction;
pub mod friction_id;
pub mod gravity_spread;
pub mod inertial;
pub mod inertial_id;
pub mod kinematics;
pub mod lanes;
pub mod measurement;
pub mod observer_terms;
pub mod ripple;
pub mod rnea;
pub mod sensor_response;
pub mod simulation;
pub mod torque_fit;
pub mod torque_gain;
pub mod urdf;

pub use chain::{Joint, JointKind, SerialChain};
pub use chain_dynamics::ChainDynamics;
pub use data::ChainData;
pub use forward_dynamics::{forward_dynamics, SingularMassMatrix};
/// The dynamics traits [`ChainDynamics`] implements, so that a user of this crate alone can call
/// `dynamics.mass_matrix(&q)` without naming observer-core.
pub use observer_core::{
    CoriolisTranspose, Gravity, Inertia, JointFriction, ObserverDynamics, ObserverTerms, Scalar,
};
pub use urdf::UrdfError;
