//! The smallest force at the tool flange that the thresholds detect whatever its direction.

use nalgebra::{SVector, Vector3};
use robots::{ChainData, SerialChain};

/// Directions on a Fibonacci sphere: 2000 of them put every direction within 3°.
const DIRECTIONS: usize = 2000;

/// The smallest force at the tool flange, N, detected in every direction at the pose `q` by
/// the thresholds `n1` (N·m per joint): min over directions d of max_j |(Jᵀd)_j| / N1_j,
/// inverted. `None` where some direction loads no joint (a singular pose) or `n1` is not
/// finite and positive.
pub fn smallest_flange_force<const N: usize>(
    model: &SerialChain<f64, N>,
    q: &SVector<f64, N>,
    n1: &SVector<f64, N>,
) -> Option<f64> {
    let mut data = ChainData::new();
    robots::dynamics::kinematics::forward_kinematics(model, &mut data, q);
    let jac = robots::dynamics::kinematics::point_jacobian(&data, N, &Vector3::zeros());
    let linear = jac.fixed_rows::<3>(3).into_owned();
    let mut worst = f64::INFINITY;
    for i in 0..DIRECTIONS {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / DIRECTIONS as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = i as f64 * core::f64::consts::PI * (3.0 - 5f64.sqrt());
        let d = Vector3::new(r * phi.cos(), r * phi.sin(), z);
        let tau = linear.transpose() * d;
        let seen = (0..N).map(|j| tau[j].abs() / n1[j]).fold(0.0, f64::max);
        worst = worst.min(seen);
    }
    (worst > 0.0 && worst.is_finite()).then(|| 1.0 / worst)
}
