//! Inverse dynamics by the recursive Newton–Euler algorithm, O(N):
//! τ = M(q)q̈ + C(q,q̇)q̇ + G(q) (Eq. 1 without friction).

use nalgebra::{SVector, Vector3};
use observer_core::Scalar;

use crate::dynamics::data::ChainData;
use crate::dynamics::kinematics::{forward_kinematics, velocities};
use crate::model::chain::SerialChain;

/// τ = RNEA(q, q̇, q̈). Gravity enters as a base acceleration −g; spatial quantities are taken
/// at the world origin, so Ṡᵢ = Vᵢ × Sᵢ.
pub fn rnea<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    qdd: &SVector<T, N>,
) -> SVector<T, N> {
    forward_kinematics(model, data, q);
    velocities(data, qd);
    let mut alpha = Vector3::zeros();
    let mut acc = -model.gravity;
    for b in 0..N {
        let (sa, sl) = (data.s_angular[b], data.s_linear[b]);
        let (w, v) = (data.omega[b], data.velocity[b]);
        // A_b = A_{b-1} + S q̈ + V × (S q̇), with (ω, v) × (ω₂, v₂) = (ω × ω₂, ω × v₂ + v × ω₂).
        alpha += sa * qdd[b] + w.cross(&sa) * qd[b];
        acc += sl * qdd[b] + (w.cross(&sl) + v.cross(&sa)) * qd[b];
        let j = &model.joints[b];
        let c = data.com[b];
        let r = data.rotation[b];
        let inertia_world = |x: Vector3<T>| r * (j.inertia * (r.transpose() * x));
        // I·A and I·V at the world origin.
        let fa = (acc + alpha.cross(&c)) * j.mass;
        let na = inertia_world(alpha) + c.cross(&fa);
        let l = (v + w.cross(&c)) * j.mass;
        let k = inertia_world(w) + c.cross(&l);
        // F = I·A + V ×* (I·V), with (ω, v) ×* (n, f) = (ω × n + v × f, ω × f).
        data.acc_n[b] = na + w.cross(&k) + v.cross(&l);
        data.acc_f[b] = fa + w.cross(&l);
    }
    let mut tau = SVector::<T, N>::zeros();
    let (mut n, mut f) = (Vector3::zeros(), Vector3::zeros());
    for i in (0..N).rev() {
        n += data.acc_n[i];
        f += data.acc_f[i];
        tau[i] = data.s_angular[i].dot(&n)
            + data.s_linear[i].dot(&f)
            + model.joints[i].armature * qdd[i];
    }
    tau
}

/// C(q,q̇)q̇ + G(q) = RNEA(q, q̇, 0): Pinocchio's `nonLinearEffects`.
pub fn nonlinear_effects<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SVector<T, N> {
    rnea(model, data, q, qd, &SVector::zeros())
}
