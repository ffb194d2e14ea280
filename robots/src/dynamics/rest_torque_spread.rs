//! The uncertainty of the gravity torque G(q) pose by pose, as a model term: a posterior
//! covariance kept as directions, and the standard deviation σ(q) it gives at each pose.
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
//! with it holds at poses no calibration motion reached. The fit that gives Σ is
//! the identification's (`identify::gravity_spread`).

use nalgebra::{SVector, Vector3};
use observer_core::{ConfigError, Scalar};

use crate::dynamics::data::ChainData;
use crate::dynamics::kinematics::forward_kinematics;
use crate::model::chain::SerialChain;

/// Parameters per body in the gravity regressor: m, h_x, h_y, h_z.
pub const GRAVITY_PARAMETERS: usize = 4;

/// The gravity regressor at the kinematics `data` holds (after [`forward_kinematics`]): entry
/// `[i][b]` is ∂G_i/∂(m_b, h_b) (zero for b < i).
pub fn gravity_regressor_at<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &ChainData<T, N>,
) -> [[[T; GRAVITY_PARAMETERS]; N]; N] {
    let g = model.gravity;
    core::array::from_fn(|i| {
        let w: Vector3<T> = g.cross(&data.s_angular[i]);
        let sg = data.s_linear[i].dot(&g);
        core::array::from_fn(|b| {
            if b < i {
                return [T::zero(); GRAVITY_PARAMETERS];
            }
            let h = data.rotation[b].transpose() * w;
            [-(data.position[b].dot(&w) + sg), -h[0], -h[1], -h[2]]
        })
    })
}

/// The gravity regressor at q (see [`gravity_regressor_at`]).
pub fn gravity_regressor<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
) -> [[[T; GRAVITY_PARAMETERS]; N]; N] {
    forward_kinematics(model, data, q);
    gravity_regressor_at(model, data)
}

/// Directions kept of the rest torque's uncertainty ([`RestTorqueSpread`]): a 6-joint arm's
/// gravity has about ten identifiable combinations of its bodies' parameters and each joint
/// one offset, of which the UR5's top twelve carry all but 1 % of the spread.
pub const SPREAD_RANK: usize = 12;

/// The rest torque's uncertainty is taken anew once a joint has moved this far since, rad: G
/// and its uncertainty are sums of sines and cosines of q, which change by under 1 % of
/// their amplitude over it.
pub const SPREAD_POSE_STEP: f64 = 0.01;

/// One direction of the rest torque's uncertainty: a change of every body's mass and first
/// moment and of every joint's friction offset; the torque it gives at q is one term of σ(q).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>"
    ))
)]
pub struct SpreadDirection<T: Scalar, const N: usize> {
    /// δm per body, kg.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub mass: SVector<T, N>,
    /// δh_x per body (its frame), kg·m.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub moment_x: SVector<T, N>,
    /// δh_y per body, kg·m.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub moment_y: SVector<T, N>,
    /// δh_z per body, kg·m.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub moment_z: SVector<T, N>,
    /// δF_o per joint, N·m.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub offset: SVector<T, N>,
    /// ε_j = δκ_j/κ_j per joint: the relative error of the torque channel's identified gain
    /// (zero where none was identified; absent in a file: zero).
    #[cfg_attr(
        feature = "serde",
        serde(
            with = "observer_core::serde_array::vector",
            default = "SVector::zeros"
        )
    )]
    pub gain: SVector<T, N>,
}

impl<T: Scalar, const N: usize> SpreadDirection<T, N> {
    /// No change.
    pub fn zero() -> Self {
        Self {
            mass: SVector::zeros(),
            moment_x: SVector::zeros(),
            moment_y: SVector::zeros(),
            moment_z: SVector::zeros(),
            offset: SVector::zeros(),
            gain: SVector::zeros(),
        }
    }
}

/// What a calibration left unknown of the torque at rest, G(q) + F_o: its posterior
/// covariance Σ as `SPREAD_RANK` directions v_k (Σ ≈ Σ_k v_k v_kᵀ where it acts on torques),
/// so that joint i's standard deviation at q is σ_i(q) = √(Σ_k (y_i(q)·v_k)²), y_i the
/// regressor of the module documentation and the joint's offset. Small at the poses the
/// calibration logs visited, the prior's width where they did not.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>"
    ))
)]
pub struct RestTorqueSpread<T: Scalar, const N: usize> {
    /// The directions, largest first (unused ones zero).
    pub directions: [SpreadDirection<T, N>; SPREAD_RANK],
}

/// The model's own gravity torque from its regressor: G is linear in (m_b, h_b), so
/// G_i(q) = Σ_b y_ib·(m_b, m_b·c_b).
pub(crate) fn gravity_of<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    y: &[[[T; GRAVITY_PARAMETERS]; N]; N],
) -> [T; N] {
    core::array::from_fn(|i| {
        let mut g = T::zero();
        for (b, yb) in y[i].iter().enumerate().skip(i) {
            let body = &model.joints[b];
            let h = body.com * body.mass;
            g += yb[0] * body.mass + yb[1] * h[0] + yb[2] * h[1] + yb[3] * h[2];
        }
        g
    })
}

impl<T: Scalar, const N: usize> RestTorqueSpread<T, N> {
    /// σ(q) at the kinematics `data` holds (after [`forward_kinematics`]), N·m per joint.
    pub fn sigma_at(&self, model: &SerialChain<T, N>, data: &ChainData<T, N>) -> SVector<T, N> {
        let y = gravity_regressor_at(model, data);
        let g = gravity_of(model, &y);
        SVector::from_fn(|i, _| {
            let mut sum = T::zero();
            for d in &self.directions {
                let mut t = d.offset[i] - g[i] * d.gain[i];
                for (b, yb) in y[i].iter().enumerate().skip(i) {
                    t += yb[0] * d.mass[b]
                        + yb[1] * d.moment_x[b]
                        + yb[2] * d.moment_y[b]
                        + yb[3] * d.moment_z[b];
                }
                sum += t * t;
            }
            sum.sqrt()
        })
    }

    /// σ(q), N·m per joint.
    pub fn sigma(
        &self,
        model: &SerialChain<T, N>,
        data: &mut ChainData<T, N>,
        q: &SVector<T, N>,
    ) -> SVector<T, N> {
        forward_kinematics(model, data, q);
        self.sigma_at(model, data)
    }

    /// Checks every entry is finite.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming `model_spread.directions`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for d in &self.directions {
            for v in [
                &d.mass,
                &d.moment_x,
                &d.moment_y,
                &d.moment_z,
                &d.offset,
                &d.gain,
            ] {
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(ConfigError::OutOfRange {
                        field: "model_spread.directions",
                        value: x.as_f64(),
                        expected: "finite numbers",
                    });
                }
            }
        }
        Ok(())
    }
}
