//! A model and its workspace together, implementing the observer-core dynamics traits.

use core::any::Any;

use nalgebra::{SMatrix, SVector};
use observer_core::{
    CoriolisTranspose, Gravity, Inertia, ObserverDynamics, ObserverTerms, Scalar, TERMS_BATCH,
};

use crate::dynamics::data::ChainData;
use crate::dynamics::lanes::{self, JointStructure, LaneData};
use crate::dynamics::rest_torque_spread::{RestTorqueSpread, SPREAD_POSE_STEP};
use crate::dynamics::{crba, observer_terms};
use crate::model::chain::SerialChain;

/// The pose the rest torque's spread was last taken at, and its value there.
type TakenSpread<T, const N: usize> = (SVector<T, N>, SVector<T, N>);

/// A [`SerialChain`] with its [`ChainData`]: what an observer is generic over.
///
/// The model is kept by value (it is `Copy` and a few hundred numbers) and never changed; the
/// workspace is built once here, so every trait call is allocation-free.
#[derive(Clone, Copy, Debug)]
pub struct ChainDynamics<T: Scalar, const N: usize> {
    model: SerialChain<T, N>,
    data: ChainData<T, N>,
    structure: JointStructure<N>,
    lanes: LaneData<N>,
    /// The rest torque's spread, with the pose it was last taken at and its value there.
    spread: Option<(RestTorqueSpread<T, N>, Option<TakenSpread<T, N>>)>,
}

impl<T: Scalar, const N: usize> ChainDynamics<T, N> {
    /// Wraps a model with a fresh workspace.
    pub fn new(model: SerialChain<T, N>) -> Self {
        Self {
            structure: JointStructure::of(&model),
            lanes: LaneData::new(),
            model,
            data: ChainData::new(),
            spread: None,
        }
    }

    /// With what a calibration left unknown of the torque at rest, which
    /// [`ObserverDynamics::rest_torque_spread`] then reports.
    pub fn with_rest_spread(mut self, spread: RestTorqueSpread<T, N>) -> Self {
        self.spread = Some((spread, None));
        self
    }

    /// The model.
    pub fn model(&self) -> &SerialChain<T, N> {
        &self.model
    }

    /// The workspace, as the last call left it (link frames, velocities, …).
    pub fn data(&self) -> &ChainData<T, N> {
        &self.data
    }

    /// Model and workspace, for calling the free algorithms directly.
    pub fn split_mut(&mut self) -> (&SerialChain<T, N>, &mut ChainData<T, N>) {
        (&self.model, &mut self.data)
    }

    /// Inverse dynamics τ = M(q)q̈ + C(q,q̇)q̇ + G(q) (RNEA).
    pub fn rnea(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
    ) -> SVector<T, N> {
        crate::dynamics::rnea::rnea(&self.model, &mut self.data, q, qd, qdd)
    }

    /// C(q,q̇)q̇ + G(q): the torque at zero acceleration (Pinocchio's `nonLinearEffects`).
    pub fn nonlinear_effects(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        crate::dynamics::rnea::nonlinear_effects(&self.model, &mut self.data, q, qd)
    }

    /// The Christoffel Coriolis matrix C(q, q̇) (Ṁ = C + Cᵀ).
    pub fn coriolis_matrix(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SMatrix<T, N, N> {
        crate::dynamics::coriolis::coriolis_matrix(&self.model, &mut self.data, q, qd)
    }

    /// C(q,q̇)·q̇, the Coriolis and centrifugal torque.
    pub fn coriolis_times_velocity(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SVector<T, N> {
        self.nonlinear_effects(q, qd) - observer_terms::gravity(&self.model, &mut self.data, q)
    }

    /// Forward dynamics q̈ = M⁻¹(τ − C q̇ − G).
    ///
    /// # Errors
    /// [`crate::dynamics::forward_dynamics::SingularMassMatrix`] if M(q) is not positive definite.
    pub fn forward_dynamics(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> Result<SVector<T, N>, crate::dynamics::forward_dynamics::SingularMassMatrix> {
        crate::dynamics::forward_dynamics::forward_dynamics(&self.model, &mut self.data, q, qd, tau)
    }
}

impl<T: Scalar, const N: usize> Inertia<T, N> for ChainDynamics<T, N> {
    fn mass_matrix(&mut self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        crba::crba(&self.model, &mut self.data, q)
    }

    fn momentum(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        observer_terms::momentum(&self.model, &mut self.data, q, qd)
    }
}

impl<T: Scalar, const N: usize> CoriolisTranspose<T, N> for ChainDynamics<T, N> {
    fn coriolis_transpose_times_velocity(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SVector<T, N> {
        observer_terms::coriolis_transpose(&self.model, &mut self.data, q, qd)
    }
}

impl<T: Scalar, const N: usize> Gravity<T, N> for ChainDynamics<T, N> {
    fn gravity(&mut self, q: &SVector<T, N>) -> SVector<T, N> {
        observer_terms::gravity(&self.model, &mut self.data, q)
    }
}

impl<T: Scalar, const N: usize> ObserverDynamics<T, N> for ChainDynamics<T, N> {
    fn observer_terms(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>) -> ObserverTerms<T, N> {
        observer_terms::observer_terms(&self.model, &mut self.data, q, qd)
    }

    /// In `f64`, the samples side by side in SIMD lanes ([`lanes::observer_terms_x4`], equal to
    /// one at a time); other scalars one by one. The workspace is left as it was.
    fn observer_terms_batch(
        &mut self,
        q: &[SVector<T, N>; TERMS_BATCH],
        qd: &[SVector<T, N>; TERMS_BATCH],
    ) -> [ObserverTerms<T, N>; TERMS_BATCH] {
        let model: &dyn Any = &self.model;
        let (q64, qd64): (&dyn Any, &dyn Any) = (q, qd);
        if let (Some(model), Some(q), Some(qd)) = (
            model.downcast_ref::<SerialChain<f64, N>>(),
            q64.downcast_ref::<[SVector<f64, N>; TERMS_BATCH]>(),
            qd64.downcast_ref::<[SVector<f64, N>; TERMS_BATCH]>(),
        ) {
            let out = lanes::observer_terms_x4(model, &self.structure, &mut self.lanes, q, qd);
            let out: &dyn Any = &out;
            if let Some(out) = out.downcast_ref::<[ObserverTerms<T, N>; TERMS_BATCH]>() {
                return *out;
            }
        }
        core::array::from_fn(|k| self.observer_terms(&q[k], &qd[k]))
    }

    /// σ(q) of the spread given [`with_rest_spread`](Self::with_rest_spread) (zero without),
    /// taken anew once a joint has moved [`SPREAD_POSE_STEP`] since it last was: a kinematics
    /// pass and the regressor's products with the directions cost about as much as the
    /// observer terms, and a step at 1 kHz moves a joint by 1 mrad per rad/s.
    fn rest_torque_spread(&mut self, q: &SVector<T, N>) -> SVector<T, N> {
        let Some((spread, last)) = self.spread.as_mut() else {
            return SVector::zeros();
        };
        if let Some((at, sigma)) = last {
            let step = T::of_f64(SPREAD_POSE_STEP);
            if q.iter()
                .zip(at.iter())
                .all(|(a, b)| (*a - *b).abs() <= step)
            {
                return *sigma;
            }
        }
        let sigma = spread.sigma(&self.model, &mut self.data, q);
        *last = Some((*q, sigma));
        sigma
    }
}
