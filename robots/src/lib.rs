//! # robots
//!
//! Compile-time-sized serial arm models for tauwatch, laid out by responsibility as Pinocchio
//! keeps them apart:
//!
//! - [`model`]: [`SerialChain<T, N>`](SerialChain), the immutable model, read from a URDF at run
//!   time or at compile time ([`model::urdf`], [`model::builtin`]) or from DH parameters, its
//!   inertial parameters, and the drives' friction (Eq. 35, 36) and torque ripple;
//! - [`dynamics`]: O(N) recursive algorithms over the model and its [`ChainData`] workspace
//!   (RNEA, the fused observer terms P = M(q)q̇, Cᵀ(q,q̇)q̇, G(q), CRBA, forward dynamics,
//!   Jacobians), one a file;
//! - [`identify`]: what logs tell of the model (inertial correction, friction from sweeps, the
//!   torque channel's gain and response, the rest torque's spread);
//! - [`simulation`]: a simulated arm with its controller, forces and measurement.
//!
//! # Renames
//! The flat modules moved into those four: `robots::model::chain` is [`model::chain`],
//! `robots::dynamics::rnea` is [`dynamics::rnea`], `robots::identify::inertial` is [`identify::inertial`],
//! `robots::identify::friction` is [`identify::friction`], `robots::simulation::measurement` is
//! [`simulation::measurement`], and so on; the types re-exported here keep their paths.
//! `chain_spec` is [`model::urdf`] (the reader), with [`JointKind`] in [`model::joint_kind`];
//! `simulation::Sample` is [`simulation::Simulated`], the library's [`observer_core::Sample`]
//! with the true external torque; `measurement::Measured` holds a `Sample` and the currents.

pub mod dynamics;
pub mod identify;
pub mod model;
pub mod simulation;

pub use dynamics::chain_dynamics::ChainDynamics;
pub use dynamics::data::ChainData;
pub use dynamics::forward_dynamics::{forward_dynamics, SingularMassMatrix};
pub use model::chain::{Joint, JointKind, SerialChain};
pub use model::urdf::UrdfError;
/// The dynamics traits [`ChainDynamics`] implements, so that a user of this crate alone can call
/// `dynamics.mass_matrix(&q)` without naming observer-core.
pub use observer_core::{
    CoriolisTranspose, Gravity, Inertia, JointFriction, ObserverDynamics, ObserverTerms, Scalar,
};
