//! What the logs leave unknown of the gravity torque G(q), pose by pose.
//!
//! G(q) is linear in each body's mass m_b and first moment h_b = m_b·c_b (in the body's frame,
//! about its origin): with p_b and R_b the body frame's origin and rotation, and S_i = (s_a, s_l)
//! joint i's motion subspace at the world origin,
//!
//! G_i(q) = −Σ_{b≥i} [ s_a·((m_b p_b + R_b h_b) × g) + m_b s_l·g ],
//!
//! so ∂G_i/∂m_b = −(p_b·w_i + s_l·g) and ∂G_i/∂h_b = −R_bᵀ w_i, with w_i = g × s_a. A fit of
//! the inertial parameters leaves them a posterior covariance Σ; G_i's standard deviation at q
//! is then √(y_i(q)ᵀ Σ y_i(q)), y_i the row of the regressor above. The logs pin it down at the
//! poses they visited and leave the prior's width where they did not: a threshold that grows
//! with it holds at poses no calibration motion reached.
//!
//! A torque channel whose gain κ_j was identified (a wrong current constant) adds one more
//! parameter per joint, its relative error ε_j = δκ_j/κ_j: the residual at rest moves by
//! ε_j·G_j(q) against the masses' ∂G·δθ, so its row is −G_j(q). The logs fix the gain only
//! together with the masses (a scale error of both is invisible: ε = s, δθ = s·θ gives zero
//! at every pose), and only the poses they visited tell the two apart; elsewhere the trade
//! between them is what the threshold must cover.

use nalgebra::{DMatrix, SVector};

use crate::dynamics::data::ChainData;
use crate::dynamics::rest_torque_spread::{
    gravity_of, gravity_regressor, RestTorqueSpread, SpreadDirection, GRAVITY_PARAMETERS,
    SPREAD_RANK,
};
use crate::model::chain::SerialChain;

/// Poses [`spread_poses`] draws.
pub const SPREAD_POSES: usize = 300;

/// [`SPREAD_POSES`] poses drawn uniformly over every joint's whole turn (−π…π), always the same
/// ones (a fixed seed): where [`RestTorqueSpread::from_covariance`] keeps the directions that
/// matter most, and where `calibrate` reports how far the spread grows away from the logs.
pub fn spread_poses<const N: usize>() -> impl Iterator<Item = SVector<f64, N>> {
    let mut seed = 0x5eed_u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..SPREAD_POSES).map(move |_| {
        SVector::<f64, N>::from_fn(|_, _| (2.0 * uniform() - 1.0) * core::f64::consts::PI)
    })
}

impl<const N: usize> RestTorqueSpread<f64, N> {
    /// The directions of `covariance` ((4N + N)², or (4N + 2N)² with the gains' relative
    /// errors last; ordered as
    /// [`InertialCorrection::rest_covariance`](crate::identify::inertial::InertialCorrection::rest_covariance))
    /// that move the torque most over poses spread across every joint's turn: the right
    /// singular vectors of Y·L over sampled poses (Y the stacked regressor, Σ = L Lᵀ), which
    /// give the best rank-`SPREAD_RANK` match of the torques' covariance there. `None` for a
    /// covariance of another size or not finite.
    pub fn from_covariance(model: &SerialChain<f64, N>, covariance: &DMatrix<f64>) -> Option<Self> {
        let without_gain = (GRAVITY_PARAMETERS + 1) * N;
        let p = covariance.nrows();
        if !(p == without_gain || p == without_gain + N)
            || covariance.ncols() != p
            || covariance.iter().any(|x| !x.is_finite())
        {
            return None;
        }
        let eig = covariance.clone().symmetric_eigen();
        let l = DMatrix::from_fn(p, p, |r, c| {
            eig.eigenvectors[(r, c)] * eig.eigenvalues[c].max(0.0).sqrt()
        });
        let mut data = ChainData::new();
        let mut y = DMatrix::zeros(SPREAD_POSES * N, p);
        for (s, q) in spread_poses::<N>().enumerate() {
            let reg = gravity_regressor(model, &mut data, &q);
            let g = gravity_of(model, &reg);
            for i in 0..N {
                let r = s * N + i;
                for b in 0..N {
                    for k in 0..GRAVITY_PARAMETERS {
                        y[(r, b * GRAVITY_PARAMETERS + k)] = reg[i][b][k];
                    }
                }
                y[(r, GRAVITY_PARAMETERS * N + i)] = 1.0;
                if p > without_gain {
                    y[(r, without_gain + i)] = -g[i];
                }
            }
        }
        let svd = (&y * &l).svd(false, true);
        let vt = svd.v_t?;
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
        let mut directions = [SpreadDirection::zero(); SPREAD_RANK];
        for (d, &k) in directions.iter_mut().zip(&order) {
            let v = &l * vt.row(k).transpose();
            for b in 0..N {
                let at = |j: usize| v[b * GRAVITY_PARAMETERS + j];
                (d.mass[b], d.moment_x[b], d.moment_y[b], d.moment_z[b]) =
                    (at(0), at(1), at(2), at(3));
                d.offset[b] = v[GRAVITY_PARAMETERS * N + b];
                if p > without_gain {
                    d.gain[b] = v[without_gain + b];
                }
            }
        }
        Some(Self { directions })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::observer_terms::gravity;
    use crate::dynamics::rest_torque_spread::SPREAD_POSE_STEP;
    use crate::model::builtin;
    use nalgebra::Vector3;

    /// G is linear in (m_b, h_b): the regressor times a change of one body's mass and first
    /// moment is exactly the change of G between the two models (to 1e-12 N·m, rounding), at
    /// three poses of the UR5, for every body.
    #[test]
    fn regressor_times_a_change_is_the_change_of_gravity() {
        let base = builtin::UR5;
        let mut data = ChainData::new();
        let poses = [
            SVector::<f64, 6>::from([0.3, -1.1, 0.7, -0.4, 1.2, -0.5]),
            SVector::<f64, 6>::from([-1.0, -2.0, 1.6, -2.1, -0.3, 0.9]),
            SVector::<f64, 6>::zeros(),
        ];
        for q in &poses {
            let y = gravity_regressor(&base, &mut data, q);
            let g0 = gravity(&base, &mut data, q);
            for b in 0..6 {
                let (dm, dh) = (0.37, Vector3::new(0.021, -0.013, 0.034));
                let mut changed = base;
                let j = &mut changed.joints[b];
                let h = j.com * j.mass + dh;
                j.mass += dm;
                j.com = h / j.mass;
                let g1 = gravity(&changed, &mut data, q);
                for i in 0..6 {
                    let [ym, yx, yy, yz] = y[i][b];
                    let predicted = ym * dm + yx * dh[0] + yy * dh[1] + yz * dh[2];
                    let err = (g1[i] - g0[i] - predicted).abs();
                    assert!(err < 1e-12, "joint {i} body {b}: error {err}");
                }
            }
        }
    }
    /// A covariance of rank 5 (< SPREAD_RANK) is represented exactly: σ from the directions
    /// equals √(yᵀΣy) with the full regressor row and offset unit, to 1e-9 relative, at poses
    /// other than the sampled ones; and a covariance of the wrong size is refused.
    #[test]
    fn directions_reproduce_a_low_rank_covariance() {
        let model = builtin::UR5;
        let p = 5 * 6;
        let a = DMatrix::from_fn(p, 5, |r, c| ((r * 7 + c * 3) % 11) as f64 * 0.01 - 0.04);
        let cov = &a * a.transpose();
        let spread = RestTorqueSpread::from_covariance(&model, &cov).unwrap();
        assert!(RestTorqueSpread::from_covariance(&model, &DMatrix::zeros(4, 4)).is_none());
        let mut data = ChainData::new();
        for q in [
            SVector::<f64, 6>::from([0.1, -0.7, 1.3, 0.2, -1.9, 0.4]),
            SVector::<f64, 6>::from([2.0, -2.5, -0.6, 1.1, 0.3, -2.2]),
        ] {
            let y = gravity_regressor(&model, &mut data, &q);
            let sigma = spread.sigma(&model, &mut data, &q);
            for i in 0..6 {
                let v = nalgebra::DVector::from_fn(p, |c, _| {
                    if c < 24 {
                        y[i][c / 4][c % 4]
                    } else if c - 24 == i {
                        1.0
                    } else {
                        0.0
                    }
                });
                let full = (v.transpose() * &cov * &v)[0].sqrt();
                assert!(
                    sigma[i].is_finite() && (sigma[i] - full).abs() <= 1e-9 * full.max(1e-3),
                    "joint {i}: {} vs {full}",
                    sigma[i]
                );
            }
        }
    }

    /// With the gains' relative errors (a (4N + 2N)² covariance), σ from the directions is
    /// √(yᵀΣy) with the gain's row −G_i(q) (G from `observer_terms::gravity`), to 1e-9
    /// relative; and the one change no log can see, every mass, first moment and gain scaled
    /// by the same s (ε = s, δθ = s·θ), moves no joint's rest torque: σ below 1e-6 N·m (the
    /// eigen-decomposition's rounding, 3e-8 measured) at two poses, where the masses' part of
    /// it alone moves the shoulder and the elbow by more than 1e-3 N·m (0.006–2.3 measured at
    /// s = 5 %).
    #[test]
    fn a_common_scale_of_masses_and_gains_is_invisible() {
        let model = builtin::UR5;
        let p = 6 * 6;
        let a = DMatrix::from_fn(p, 5, |r, c| ((r * 7 + c * 3) % 11) as f64 * 0.01 - 0.04);
        let cov = &a * a.transpose();
        let spread = RestTorqueSpread::from_covariance(&model, &cov).unwrap();
        let s = 0.05;
        let mut v = nalgebra::DVector::zeros(p);
        for (b, j) in model.joints.iter().enumerate() {
            let h = j.com * j.mass;
            (v[4 * b], v[4 * b + 1], v[4 * b + 2], v[4 * b + 3]) =
                (s * j.mass, s * h[0], s * h[1], s * h[2]);
            v[30 + b] = s;
        }
        let scale = RestTorqueSpread::from_covariance(&model, &(&v * v.transpose())).unwrap();
        let mut masses_only = v.clone();
        masses_only.rows_mut(30, 6).fill(0.0);
        let masses =
            RestTorqueSpread::from_covariance(&model, &(&masses_only * masses_only.transpose()))
                .unwrap();
        let mut data = ChainData::new();
        for q in [
            SVector::<f64, 6>::from([0.1, -0.7, 1.3, 0.2, -1.9, 0.4]),
            SVector::<f64, 6>::from([2.0, -2.5, -0.6, 1.1, 0.3, -2.2]),
        ] {
            let y = gravity_regressor(&model, &mut data, &q);
            let g = gravity(&model, &mut data, &q);
            let sigma = spread.sigma(&model, &mut data, &q);
            for i in 0..6 {
                let row = nalgebra::DVector::from_fn(p, |c, _| match c {
                    c if c < 24 => y[i][c / 4][c % 4],
                    c if c - 24 == i => 1.0,
                    c if c >= 30 && c - 30 == i => -g[i],
                    _ => 0.0,
                });
                let full = (row.transpose() * &cov * &row)[0].sqrt();
                assert!(
                    sigma[i].is_finite() && (sigma[i] - full).abs() <= 1e-9 * full.max(1e-3),
                    "joint {i}: {} vs {full}",
                    sigma[i]
                );
            }
            let invisible = scale.sigma(&model, &mut data, &q);
            let seen = masses.sigma(&model, &mut data, &q);
            for i in 0..6 {
                assert!(
                    invisible[i].is_finite() && invisible[i] < 1e-6,
                    "joint {i}: {}",
                    invisible[i]
                );
            }
            for i in [1, 2] {
                assert!(
                    seen[i] > 1e-3,
                    "joint {i}: the masses alone move it ({})",
                    seen[i]
                );
            }
        }
    }

    /// `ChainDynamics::rest_torque_spread` is σ at the pose, and keeps it while no joint has
    /// moved more than `SPREAD_POSE_STEP` since (exactly the cached value), then takes it anew.
    #[test]
    fn dynamics_report_the_spread_and_reuse_it_within_a_pose_step() {
        use crate::dynamics::chain_dynamics::ChainDynamics;
        use observer_core::ObserverDynamics;
        let model = builtin::UR5;
        let a = DMatrix::from_fn(30, 3, |r, c| ((r * 5 + c) % 7) as f64 * 0.02 - 0.05);
        let spread = RestTorqueSpread::from_covariance(&model, &(&a * a.transpose())).unwrap();
        let mut dynamics = ChainDynamics::new(model).with_rest_spread(spread);
        assert_eq!(
            ChainDynamics::new(model).rest_torque_spread(&SVector::<f64, 6>::zeros()),
            SVector::<f64, 6>::zeros()
        );
        let mut data = ChainData::new();
        let q = SVector::<f64, 6>::from([0.3, -1.2, 0.9, -0.5, 1.1, 0.2]);
        let first = dynamics.rest_torque_spread(&q);
        assert_eq!(first, spread.sigma(&model, &mut data, &q));
        assert!(first.iter().all(|x| x.is_finite()) && first.norm() > 0.0);
        let near = q + SVector::repeat(0.5 * SPREAD_POSE_STEP);
        assert_eq!(dynamics.rest_torque_spread(&near), first);
        let far = q + SVector::repeat(2.0 * SPREAD_POSE_STEP);
        assert_eq!(
            dynamics.rest_torque_spread(&far),
            spread.sigma(&model, &mut data, &far)
        );
    }
}
