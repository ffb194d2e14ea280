//! The Christoffel-consistent Coriolis matrix C(q, q̇), with Ṁ = C + Cᵀ (Eq. 2).
//!
//! The observer itself needs only Cᵀq̇ ([`crate::dynamics::observer_terms`]); the full matrix is for
//! analysis, controllers and the identity tests. Factorization of Echeandia & Wensing,
//! "Numerical methods to compute the Coriolis matrix and Christoffel symbols for rigid-body
//! systems" (J. Comput. Nonlinear Dyn., 2021), in world-frame spatial vectors at the origin:
//!
//! C = Σ_b J_bᵀ (I_b J̇_b + B_b J_b),  B_b = ½[(V_b×*) I_b − I_b (V_b×) + (I_b V_b)×̄*],
//!
//! where J_b has the columns Sᵢ of the joints supporting body b, J̇_b the columns Ṡᵢ = Vᵢ × Sᵢ,
//! and (h ×̄*) v := v ×* h. O(N³) with 6×6 products: not for the control loop.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use observer_core::Scalar;

use crate::dynamics::data::ChainData;
use crate::dynamics::kinematics::{forward_kinematics, velocities};
use crate::model::chain::SerialChain;

type M6<T> = SMatrix<T, 6, 6>;
type V6<T> = SVector<T, 6>;

fn skew<T: Scalar>(v: &Vector3<T>) -> Matrix3<T> {
    v.cross_matrix()
}

fn blocks<T: Scalar>(a: Matrix3<T>, b: Matrix3<T>, c: Matrix3<T>, d: Matrix3<T>) -> M6<T> {
    let mut m = M6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&d);
    m
}

/// Motion cross product (ω, v)× as a 6×6 matrix, ordering (angular; linear).
fn crm<T: Scalar>(w: &Vector3<T>, v: &Vector3<T>) -> M6<T> {
    blocks(skew(w), Matrix3::zeros(), skew(v), skew(w))
}

/// C(q, q̇).
pub fn coriolis_matrix<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    forward_kinematics(model, data, q);
    velocities(data, qd);
    let half = T::of_f64(0.5);
    let s = |i: usize| -> V6<T> {
        let mut v = V6::zeros();
        v.fixed_rows_mut::<3>(0).copy_from(&data.s_angular[i]);
        v.fixed_rows_mut::<3>(3).copy_from(&data.s_linear[i]);
        v
    };
    let sv: [V6<T>; N] = core::array::from_fn(s);
    let sdot: [V6<T>; N] = core::array::from_fn(|i| crm(&data.omega[i], &data.velocity[i]) * sv[i]);
    let mut out = SMatrix::<T, N, N>::zeros();
    for b in 0..N {
        let j = &model.joints[b];
        let (c, r, m) = (data.com[b], data.rotation[b], j.mass);
        let cx = skew(&c);
        let ic = r * j.inertia * r.transpose();
        // Spatial inertia at the origin: [[Ic − m[c][c], m[c]], [−m[c], m·1]].
        let inertia = blocks(ic - cx * cx * m, cx * m, -cx * m, Matrix3::identity() * m);
        let (w, v) = (data.omega[b], data.velocity[b]);
        let x = crm(&w, &v);
        let xf = -x.transpose();
        let mut vb = V6::zeros();
        vb.fixed_rows_mut::<3>(0).copy_from(&w);
        vb.fixed_rows_mut::<3>(3).copy_from(&v);
        let h = inertia * vb;
        let (hn, hf) = (
            h.fixed_rows::<3>(0).into_owned(),
            h.fixed_rows::<3>(3).into_owned(),
        );
        // (h ×̄*) V = V ×* h = (ω × n + v × f, ω × f) = [[−[n], −[f]], [−[f], 0]] V.
        let hbar = blocks(-skew(&hn), -skew(&hf), -skew(&hf), Matrix3::zeros());
        let bb = (xf * inertia - inertia * x + hbar) * half;
        for col in 0..=b {
            let wv = inertia * sdot[col] + bb * sv[col];
            for row in 0..=b {
                out[(row, col)] += sv[row].dot(&wv);
            }
        }
    }
    out
}
