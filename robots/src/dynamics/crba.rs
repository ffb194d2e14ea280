//! The joint-space inertia matrix M(q) by the composite-rigid-body algorithm.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use observer_core::Scalar;

use crate::dynamics::data::ChainData;
use crate::dynamics::kinematics::forward_kinematics;
use crate::model::chain::SerialChain;

/// M(q), also left in `data.mass_matrix`. Composite inertias of the subtrees are accumulated
/// at the world origin as (mass m, first moment h = m·c, rotational inertia about the origin
/// Ī = I_c + m(|c|²𝟙 − c cᵀ)); then M_ij = Sᵢᵀ (I^c_j S_j) for i ≤ j.
pub fn crba<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    forward_kinematics(model, data, q);
    let mut m = T::zero();
    let mut h = Vector3::zeros();
    let mut inertia = Matrix3::zeros();
    let mut out = SMatrix::<T, N, N>::zeros();
    for j in (0..N).rev() {
        let body = &model.joints[j];
        let c = data.com[j];
        let r = data.rotation[j];
        m += body.mass;
        h += c * body.mass;
        inertia += r * body.inertia * r.transpose()
            + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * body.mass;
        let (sa, sl) = (data.s_angular[j], data.s_linear[j]);
        // F = I^c S: moment Ī s_ang + h × s_lin, force m s_lin + s_ang × h.
        let fn_ = inertia * sa + h.cross(&sl);
        let ff = sl * m + sa.cross(&h);
        for i in 0..=j {
            let v = data.s_angular[i].dot(&fn_) + data.s_linear[i].dot(&ff);
            out[(i, j)] = v;
            out[(j, i)] = v;
        }
    }
    for (i, j) in model.joints.iter().enumerate() {
        out[(i, i)] += j.armature;
    }
    data.mass_matrix = out;
    out
}
