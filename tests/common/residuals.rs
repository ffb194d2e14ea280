//! What the observer tests share: the UR5 model, the observer options at 1 kHz, and the
//! reference f * τ_ext of a filter over a simulated run.
#![allow(dead_code)]

use nalgebra::SVector;
use observer_core::{ChannelFilter, Discretization, FilterBank, ObserverOptions, TransferFunction};
use robots::{model::builtin, ChainDynamics};

use crate::sim::DT;

pub type V6 = SVector<f64, 6>;

pub fn options() -> ObserverOptions<f64, 6> {
    ObserverOptions::new(DT)
}

pub fn dynamics() -> ChainDynamics<f64, 6> {
    ChainDynamics::new(builtin::UR5)
}

/// Runs a filter bank of `f` (FOH) over the true external torque: the reference f * τ_ext.
pub fn filtered_truth<const O: usize>(
    f: &impl TransferFunction<f64, O>,
    samples: &[robots::simulation::Simulated<6>],
) -> Vec<V6> {
    let d = f
        .state_space()
        .discretize(DT, Discretization::FirstOrderHold)
        .unwrap();
    let mut bank = FilterBank::<f64, O, 6>::new(d);
    samples.iter().map(|s| bank.step(&s.tau_ext)).collect()
}
