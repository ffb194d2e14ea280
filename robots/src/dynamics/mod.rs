//! The model's dynamics, one algorithm a file as in Pinocchio's `algorithm/`: the recursive
//! Newton–Euler pass (RNEA), the composite-rigid-body mass matrix (CRBA), Cᵀq̇, forward
//! kinematics and Jacobians, the fused observer terms (P = M q̇, Cᵀq̇, G) one sample or four
//! lanes at a time, forward dynamics, and their workspace ([`ChainData`](data::ChainData)).

pub mod chain_dynamics;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod forward_dynamics;
pub mod kinematics;
pub mod lanes;
pub mod observer_terms;
pub mod rest_torque_spread;
pub mod rnea;
