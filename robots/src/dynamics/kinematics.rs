//! Forward kinematics: link frames, joint motion subspaces, centres of mass, velocities, and
//! the geometric Jacobian of a point on a link (for τ_c = Jᵀ F_c, Eq. 27).

use nalgebra::{
    Isometry3, Matrix3, Rotation3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3,
};
use observer_core::Scalar;

use crate::dynamics::data::ChainData;
use crate::model::chain::JointKind;
use crate::model::chain::SerialChain;

/// Rotation by `q` about the unit `axis` (Rodrigues, `R = cI + s[a]× + (1−c)aaᵀ`, written out
/// element by element: a third of the work of the matrix form on the hot path).
#[inline]
pub fn axis_rotation<T: Scalar>(axis: &Vector3<T>, q: T) -> Matrix3<T> {
    let (s, c) = q.sin_cos();
    rodrigues(axis, s, c)
}

/// Rot(axis, q) from s = sin q and c = cos q.
#[inline]
fn rodrigues<T: Scalar>(axis: &Vector3<T>, s: T, c: T) -> Matrix3<T> {
    let t = T::one() - c;
    let (x, y, z) = (axis[0], axis[1], axis[2]);
    let (tx, ty, tz) = (t * x, t * y, t * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    Matrix3::new(
        c + tx * x,
        tx * y - sz,
        tx * z + sy,
        tx * y + sz,
        c + ty * y,
        ty * z - sx,
        tx * z - sy,
        ty * z + sx,
        c + tz * z,
    )
}

/// `r · Rot(axis, q)` from s = sin q and c = cos q. Joints about a coordinate axis (all of the
/// UR arms', and any DH chain's) take a sparse product, as Pinocchio's RX/RY/RZ joint models
/// do; other axes use Rodrigues. The test is on the model, not on the data, so it branches the
/// same way at every sample.
#[inline]
fn rotate_about_axis<T: Scalar>(r: &Matrix3<T>, axis: &Vector3<T>, s: T, c: T) -> Matrix3<T> {
    let (o, z) = (T::one(), T::zero());
    // The sine of the angle about +e_k (−s for an axis along −e_k).
    let coordinate = |k: usize| -> Option<T> {
        let others_zero = (0..3).all(|i| i == k || axis[i] == z);
        if others_zero && axis[k] == o {
            Some(s)
        } else if others_zero && axis[k] == -o {
            Some(-s)
        } else {
            None
        }
    };
    let cols = |a: usize, b: usize, s: T| {
        // Rotation in the (a, b) plane: columns a, b mix, the third is kept.
        let mut out = *r;
        let (ca, cb) = (r.column(a).into_owned(), r.column(b).into_owned());
        out.set_column(a, &(ca * c + cb * s));
        out.set_column(b, &(cb * c - ca * s));
        out
    };
    if let Some(s) = coordinate(2) {
        cols(0, 1, s)
    } else if let Some(s) = coordinate(1) {
        cols(2, 0, s)
    } else if let Some(s) = coordinate(0) {
        cols(1, 2, s)
    } else {
        r * rodrigues(axis, s, c)
    }
}

/// Fills link frames, motion subspaces Sᵢ and centres of mass for configuration `q`.
pub fn forward_kinematics<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
) {
    // Every sine and cosine first (inline for f64): they do not depend on the chain, so they
    // overlap with it.
    let sc = T::sin_cos_many::<N>(&core::array::from_fn(|i| q[i]));
    let mut r_parent = Matrix3::identity();
    let mut p_parent = Vector3::zeros();
    for i in 0..N {
        let j = &model.joints[i];
        // Many placements are unrotated (exactly, from rpy = 0): skip that product.
        let r_joint = if j.rotation == Matrix3::identity() {
            r_parent
        } else {
            r_parent * j.rotation
        };
        let p_joint = p_parent + r_parent * j.translation;
        let a = r_joint * j.axis;
        let (r, p) = match j.kind {
            JointKind::Revolute => {
                data.s_angular[i] = a;
                data.s_linear[i] = p_joint.cross(&a);
                (
                    rotate_about_axis(&r_joint, &j.axis, sc[i].0, sc[i].1),
                    p_joint,
                )
            }
            JointKind::Prismatic => {
                data.s_angular[i] = Vector3::zeros();
                data.s_linear[i] = a;
                (r_joint, p_joint + a * q[i])
            }
        };
        data.rotation[i] = r;
        data.position[i] = p;
        data.com[i] = p + r * j.com;
        r_parent = r;
        p_parent = p;
    }
}

/// After [`forward_kinematics`]: the body velocities (ω, v at the world origin) for `qd`.
pub fn velocities<T: Scalar, const N: usize>(data: &mut ChainData<T, N>, qd: &SVector<T, N>) {
    let mut w = Vector3::zeros();
    let mut v = Vector3::zeros();
    for i in 0..N {
        w += data.s_angular[i] * qd[i];
        v += data.s_linear[i] * qd[i];
        data.omega[i] = w;
        data.velocity[i] = v;
    }
}

/// After [`forward_kinematics`]: the pose of link `link`'s frame (1..=N) in the base frame.
///
/// # Panics
/// If `link` is not in 1..=N.
pub fn link_pose<T: Scalar, const N: usize>(data: &ChainData<T, N>, link: usize) -> Isometry3<T> {
    let r = Rotation3::from_matrix_unchecked(data.rotation[link - 1]);
    Isometry3::from_parts(
        Translation3::from(data.position[link - 1]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// After [`forward_kinematics`]: the world position of a point given in link `link`'s frame
/// (links numbered 1..=N as in the paper).
///
/// # Panics
/// If `link` is not in 1..=N (a programming error, not a data error).
pub fn point_position<T: Scalar, const N: usize>(
    data: &ChainData<T, N>,
    link: usize,
    point: &Vector3<T>,
) -> Vector3<T> {
    data.position[link - 1] + data.rotation[link - 1] * point
}

/// After [`forward_kinematics`]: the 6×N geometric Jacobian of a point fixed to link `link`
/// (1..=N), rows (linear velocity of the point; angular velocity of the link) in the world
/// frame — Pinocchio's LOCAL_WORLD_ALIGNED convention. Columns of joints beyond `link` are zero.
///
/// # Panics
/// If `link` is not in 1..=N.
pub fn point_jacobian<T: Scalar, const N: usize>(
    data: &ChainData<T, N>,
    link: usize,
    point: &Vector3<T>,
) -> SMatrix<T, 6, N> {
    let p = point_position(data, link, point);
    let mut jac = SMatrix::<T, 6, N>::zeros();
    for j in 0..link {
        let lin = data.s_linear[j] + data.s_angular[j].cross(&p);
        jac.fixed_view_mut::<3, 1>(0, j).copy_from(&lin);
        jac.fixed_view_mut::<3, 1>(3, j)
            .copy_from(&data.s_angular[j]);
    }
    jac
}
