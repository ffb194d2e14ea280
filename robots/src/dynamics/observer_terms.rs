//! The fused O(N) evaluation of what the observer needs per sample: P = M(q)q̇, Cᵀ(q,q̇)q̇ and
//! G(q), from one kinematics pass and one backward pass, without forming M or C.
//!
//! With spatial quantities at the world origin, body b's momentum is h_b = (I_b ω_b + c_b × l_b,
//! l_b), l_b = m_b (v_b + ω_b × c_b); H_i = Σ_{b≥i} h_b is the momentum of the subtree of joint i.
//! Then
//!
//! * Pᵢ = Sᵢᵀ Hᵢ (each joint's share of the generalized momentum, Eq. 5);
//! * (Cᵀq̇)ᵢ = ∂T/∂qᵢ = −Sᵢᵀ (Vᵢ ×* Hᵢ): moving qᵢ displaces the subtree by the screw Sᵢ, which
//!   changes T only through the relative velocity of the subtree and its parent;
//! * Gᵢ = −Sᵢᵀ Σ_{b≥i} (c_b × m_b g, m_b g).
//!
//! Checked against Pinocchio 4.1 (`tests/dynamics_reference.rs`) and against finite
//! differences of T (`tests/dynamics_properties.rs`).

use nalgebra::{SVector, Vector3};
use observer_core::{ObserverTerms, Scalar};

use crate::dynamics::data::ChainData;
use crate::dynamics::kinematics::{forward_kinematics, velocities};
use crate::model::chain::SerialChain;

/// P, Cᵀq̇ and G at (q, q̇) in one pass.
pub fn observer_terms<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> ObserverTerms<T, N> {
    forward_kinematics(model, data, q);
    velocities(data, qd);
    body_momenta(model, data);
    let mut momentum = SVector::<T, N>::zeros();
    let mut coriolis_transpose = SVector::<T, N>::zeros();
    let mut gravity = SVector::<T, N>::zeros();
    let mut hn = Vector3::zeros();
    let mut hf = Vector3::zeros();
    let mut gn = Vector3::zeros();
    let mut gf = Vector3::zeros();
    for i in (0..N).rev() {
        hn += data.acc_n[i];
        hf += data.acc_f[i];
        let fg = model.gravity * model.joints[i].mass;
        gn += data.com[i].cross(&fg);
        gf += fg;
        let (sa, sl) = (data.s_angular[i], data.s_linear[i]);
        momentum[i] = sa.dot(&hn) + sl.dot(&hf) + model.joints[i].armature * qd[i];
        let (w, v) = (data.omega[i], data.velocity[i]);
        // V ×* H = (ω × n + v × f, ω × f)
        let xn = w.cross(&hn) + v.cross(&hf);
        let xf = w.cross(&hf);
        coriolis_transpose[i] = -(sa.dot(&xn) + sl.dot(&xf));
        gravity[i] = -(sa.dot(&gn) + sl.dot(&gf));
    }
    ObserverTerms {
        momentum,
        coriolis_transpose,
        gravity,
    }
}

/// G(q) alone.
pub fn gravity<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
) -> SVector<T, N> {
    forward_kinematics(model, data, q);
    let mut out = SVector::<T, N>::zeros();
    let mut gn = Vector3::zeros();
    let mut gf = Vector3::zeros();
    for i in (0..N).rev() {
        let fg = model.gravity * model.joints[i].mass;
        gn += data.com[i].cross(&fg);
        gf += fg;
        out[i] = -(data.s_angular[i].dot(&gn) + data.s_linear[i].dot(&gf));
    }
    out
}

/// Subtree momenta into `acc_n`/`acc_f` (after kinematics and velocities).
fn body_momenta<T: Scalar, const N: usize>(model: &SerialChain<T, N>, data: &mut ChainData<T, N>) {
    for b in 0..N {
        let j = &model.joints[b];
        let c = data.com[b];
        let w = data.omega[b];
        let r = data.rotation[b];
        let l = (data.velocity[b] + w.cross(&c)) * j.mass;
        data.acc_n[b] = r * (j.inertia * (r.transpose() * w)) + c.cross(&l);
        data.acc_f[b] = l;
    }
}

/// P = M(q)q̇ alone, O(N) (the fused pass; G costs a few cross products more).
pub fn momentum<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SVector<T, N> {
    observer_terms(model, data, q, qd).momentum
}

/// Cᵀ(q,q̇)q̇ alone, O(N) (the fused pass).
pub fn coriolis_transpose<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SVector<T, N> {
    observer_terms(model, data, q, qd).coriolis_transpose
}
