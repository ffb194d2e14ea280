//! The observer terms P, Cᵀq̇ and G of several samples at once, one sample per SIMD lane.
//!
//! The terms of a sample depend on its (q, q̇) alone, so a log replay can evaluate them for a
//! block of samples before running the (sequential) filters and supervisor over it. This is
//! the algorithm of [`crate::dynamics::observer_terms`] — the same operations in the same order on every
//! lane — written on arrays of `W` lanes, which the compiler turns into vector instructions:
//! each lane is equal to what [`crate::dynamics::observer_terms::observer_terms`] returns for that
//! sample (`lanes_equal_one_sample_at_a_time`). On x86-64 with AVX2 (detected at run time)
//! four f64 lanes fill a 256-bit register; elsewhere the same code runs on 128-bit SSE2 or
//! scalar registers.

use nalgebra::{Matrix3, SVector, Vector3};
use observer_core::sincos::{sin_cos_many, sin_cos_reduced, REDUCTION_LIMIT};
use observer_core::{ObserverTerms, Scalar};

use crate::model::chain::JointKind;
use crate::model::chain::SerialChain;

/// Samples per call of [`observer_terms_x4`].
pub const LANES: usize = observer_core::TERMS_BATCH;

/// How each joint's rotation is applied, read off the model once (the scalar kinematics tests
/// the same on every sample).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JointStructure<const N: usize> {
    /// The placement rotation is exactly the identity (its product is skipped).
    identity_placement: [bool; N],
    /// The axis is ±e_k: `Some((k, +1 or −1))`, and the rotation mixes two columns.
    coordinate_axis: [Option<(usize, bool)>; N],
}

impl<const N: usize> JointStructure<N> {
    /// Reads the structure of `model`'s joints.
    pub fn of<T: Scalar>(model: &SerialChain<T, N>) -> Self {
        Self {
            identity_placement: core::array::from_fn(|i| {
                model.joints[i].rotation == Matrix3::<T>::identity()
            }),
            coordinate_axis: core::array::from_fn(|i| coordinate_axis(&model.joints[i].axis)),
        }
    }
}

/// `Some((k, positive))` when `axis` is exactly +e_k or −e_k (the tests of
/// `kinematics::rotate_about_axis`, in its order z, y, x).
fn coordinate_axis<T: Scalar>(axis: &Vector3<T>) -> Option<(usize, bool)> {
    let (o, z) = (T::one(), T::zero());
    [2, 1, 0].into_iter().find_map(|k| {
        let others_zero = (0..3).all(|i| i == k || axis[i] == z);
        if others_zero && axis[k] == o {
            Some((k, true))
        } else if others_zero && axis[k] == -o {
            Some((k, false))
        } else {
            None
        }
    })
}

type Lane<const W: usize> = [f64; W];

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug)]
struct V<const W: usize>([Lane<W>; 3]);

/// A 3×3 matrix of lanes, column-major as nalgebra's (`.0[col][row]`).
#[derive(Clone, Copy)]
struct M<const W: usize>([[Lane<W>; 3]; 3]);

// Plain loops over the lanes, not `array::from_fn`: a call left out of line would run outside
// the AVX2 build.
#[inline(always)]
fn splat<const W: usize>(x: f64) -> Lane<W> {
    [x; W]
}

#[inline(always)]
fn add<const W: usize>(mut a: Lane<W>, b: Lane<W>) -> Lane<W> {
    for l in 0..W {
        a[l] += b[l];
    }
    a
}

#[inline(always)]
fn sub<const W: usize>(mut a: Lane<W>, b: Lane<W>) -> Lane<W> {
    for l in 0..W {
        a[l] -= b[l];
    }
    a
}

#[inline(always)]
fn mul<const W: usize>(mut a: Lane<W>, b: Lane<W>) -> Lane<W> {
    for l in 0..W {
        a[l] *= b[l];
    }
    a
}

#[inline(always)]
fn neg<const W: usize>(mut a: Lane<W>) -> Lane<W> {
    for l in 0..W {
        a[l] = -a[l];
    }
    a
}

impl<const W: usize> V<W> {
    #[inline(always)]
    fn zero() -> Self {
        V([splat(0.0); 3])
    }

    #[inline(always)]
    fn splat(v: &Vector3<f64>) -> Self {
        V([splat(v[0]), splat(v[1]), splat(v[2])])
    }

    #[inline(always)]
    fn add(self, b: Self) -> Self {
        V([
            add(self.0[0], b.0[0]),
            add(self.0[1], b.0[1]),
            add(self.0[2], b.0[2]),
        ])
    }

    #[inline(always)]
    fn scale(self, s: Lane<W>) -> Self {
        V([mul(self.0[0], s), mul(self.0[1], s), mul(self.0[2], s)])
    }

    /// nalgebra's `cross`: (a_y b_z − a_z b_y, a_z b_x − a_x b_z, a_x b_y − a_y b_x).
    #[inline(always)]
    fn cross(self, b: Self) -> Self {
        let [ax, ay, az] = self.0;
        let [bx, by, bz] = b.0;
        V([
            sub(mul(ay, bz), mul(az, by)),
            sub(mul(az, bx), mul(ax, bz)),
            sub(mul(ax, by), mul(ay, bx)),
        ])
    }

    /// nalgebra's `dot`: (a_x b_x + a_y b_y) + a_z b_z.
    #[inline(always)]
    fn dot(self, b: Self) -> Lane<W> {
        add(
            add(mul(self.0[0], b.0[0]), mul(self.0[1], b.0[1])),
            mul(self.0[2], b.0[2]),
        )
    }
}

impl<const W: usize> M<W> {
    #[inline(always)]
    fn column(&self, c: usize) -> V<W> {
        V(self.0[c])
    }

    /// nalgebra's product with a vector: Σ_k col_k · x_k, summed in k order.
    #[inline(always)]
    fn mul_v(&self, x: V<W>) -> V<W> {
        self.column(0)
            .scale(x.0[0])
            .add(self.column(1).scale(x.0[1]))
            .add(self.column(2).scale(x.0[2]))
    }

    /// `self * m` for a constant matrix (column c of the product is `self * m.column(c)`).
    #[inline(always)]
    fn mul_const(&self, m: &Matrix3<f64>) -> Self {
        let m = M::<W>::splat(m);
        M([
            self.mul_v(m.column(0)).0,
            self.mul_v(m.column(1)).0,
            self.mul_v(m.column(2)).0,
        ])
    }

    /// `selfᵀ x`: component i is column i · x.
    #[inline(always)]
    fn tr_mul_v(&self, x: V<W>) -> V<W> {
        V([
            self.column(0).dot(x),
            self.column(1).dot(x),
            self.column(2).dot(x),
        ])
    }

    /// A constant matrix on every lane.
    #[inline(always)]
    fn splat(m: &Matrix3<f64>) -> Self {
        let col = |c: usize| V::<W>::splat(&Vector3::new(m[(0, c)], m[(1, c)], m[(2, c)])).0;
        M([col(0), col(1), col(2)])
    }
}

/// A constant matrix times a lane vector, in nalgebra's order.
#[inline(always)]
fn const_mul_v<const W: usize>(m: &Matrix3<f64>, x: V<W>) -> V<W> {
    M::<W>::splat(m).mul_v(x)
}

/// Rot(axis, q) from lanes of sin q and cos q (`kinematics::rodrigues`).
#[inline(always)]
fn rodrigues<const W: usize>(axis: &Vector3<f64>, s: Lane<W>, c: Lane<W>) -> M<W> {
    let t = sub(splat(1.0), c);
    let (x, y, z) = (splat(axis[0]), splat(axis[1]), splat(axis[2]));
    let (tx, ty, tz) = (mul(t, x), mul(t, y), mul(t, z));
    let (sx, sy, sz) = (mul(s, x), mul(s, y), mul(s, z));
    // Matrix3::new takes rows; stored by columns.
    M([
        [add(c, mul(tx, x)), add(mul(tx, y), sz), sub(mul(tx, z), sy)],
        [sub(mul(tx, y), sz), add(c, mul(ty, y)), add(mul(ty, z), sx)],
        [add(mul(tx, z), sy), sub(mul(ty, z), sx), add(c, mul(tz, z))],
    ])
}

/// `r · Rot(axis, q)` (`kinematics::rotate_about_axis`).
#[inline(always)]
fn rotate<const W: usize>(
    r: &M<W>,
    axis: &Vector3<f64>,
    coordinate: Option<(usize, bool)>,
    s: Lane<W>,
    c: Lane<W>,
) -> M<W> {
    let cols = |a: usize, b: usize, s: Lane<W>| {
        let mut out = *r;
        let (ca, cb) = (r.column(a), r.column(b));
        out.0[a] = ca.scale(c).add(cb.scale(s)).0;
        for i in 0..3 {
            out.0[b][i] = sub(mul(cb.0[i], c), mul(ca.0[i], s));
        }
        out
    };
    match coordinate {
        Some((k, positive)) => {
            let s = if positive { s } else { neg(s) };
            match k {
                2 => cols(0, 1, s),
                1 => cols(2, 0, s),
                _ => cols(1, 2, s),
            }
        }
        None => {
            let rot = rodrigues(axis, s, c);
            M([
                r.mul_v(rot.column(0)).0,
                r.mul_v(rot.column(1)).0,
                r.mul_v(rot.column(2)).0,
            ])
        }
    }
}

/// What the backward pass needs of body i (world frame, as in [`crate::dynamics::data::ChainData`]).
#[derive(Clone, Copy, Debug)]
struct Body<const W: usize> {
    s_ang: V<W>,
    s_lin: V<W>,
    com: V<W>,
    omega: V<W>,
    vel: V<W>,
    /// The body's own momentum: moment about the world origin, linear.
    n: V<W>,
    f: V<W>,
}

/// The workspace of [`observer_terms_x4`], created once (a few KB that a call would otherwise
/// zero each time).
#[derive(Clone, Copy, Debug)]
pub struct LaneData<const N: usize, const W: usize = LANES> {
    sin: [Lane<W>; N],
    cos: [Lane<W>; N],
    bodies: [Body<W>; N],
}

impl<const N: usize, const W: usize> LaneData<N, W> {
    /// A zeroed workspace.
    pub fn new() -> Self {
        Self {
            sin: [splat(0.0); N],
            cos: [splat(0.0); N],
            bodies: [Body {
                s_ang: V::zero(),
                s_lin: V::zero(),
                com: V::zero(),
                omega: V::zero(),
                vel: V::zero(),
                n: V::zero(),
                f: V::zero(),
            }; N],
        }
    }
}

impl<const N: usize, const W: usize> Default for LaneData<N, W> {
    fn default() -> Self {
        Self::new()
    }
}

/// P, Cᵀq̇ and G for `W` samples at once; lane l is
/// [`observer_terms`](crate::dynamics::observer_terms::observer_terms) of sample l.
#[inline(always)]
fn terms<const N: usize, const W: usize>(
    model: &SerialChain<f64, N>,
    structure: &JointStructure<N>,
    data: &mut LaneData<N, W>,
    q: &[SVector<f64, N>; W],
    qd: &[SVector<f64, N>; W],
) -> [ObserverTerms<f64, N>; W] {
    let mut in_range = true;
    for l in 0..W {
        for i in 0..N {
            in_range &= q[l][i].abs() <= REDUCTION_LIMIT;
        }
    }
    let LaneData { sin, cos, bodies } = data;
    if in_range {
        for i in 0..N {
            for l in 0..W {
                (sin[i][l], cos[i][l]) = sin_cos_reduced(q[l][i]);
            }
        }
    } else {
        // As the scalar kinematics: the library for every joint of such a sample.
        for l in 0..W {
            let sc = sin_cos_many::<N>(&q[l].into());
            for i in 0..N {
                (sin[i][l], cos[i][l]) = sc[i];
            }
        }
    }
    let qi = |i: usize| {
        let mut x = splat::<W>(0.0);
        for l in 0..W {
            x[l] = q[l][i];
        }
        x
    };
    let qdi = |i: usize| {
        let mut x = splat::<W>(0.0);
        for l in 0..W {
            x[l] = qd[l][i];
        }
        x
    };

    // Forward: frames, motion subspaces, centres of mass, velocities, body momenta.
    let one = splat::<W>(1.0);
    let zero = splat::<W>(0.0);
    let mut r_parent = M::<W>([[one, zero, zero], [zero, one, zero], [zero, zero, one]]);
    let mut p_parent = V::<W>::zero();
    let mut w = V::<W>::zero();
    let mut v = V::<W>::zero();
    for (i, body) in bodies.iter_mut().enumerate() {
        let j = &model.joints[i];
        let r_joint = if structure.identity_placement[i] {
            r_parent
        } else {
            r_parent.mul_const(&j.rotation)
        };
        let p_joint = p_parent.add(r_parent.mul_v(V::splat(&j.translation)));
        let a = r_joint.mul_v(V::splat(&j.axis));
        let (s_ang, s_lin, r, p) = match j.kind {
            JointKind::Revolute => (
                a,
                p_joint.cross(a),
                rotate(
                    &r_joint,
                    &j.axis,
                    structure.coordinate_axis[i],
                    sin[i],
                    cos[i],
                ),
                p_joint,
            ),
            JointKind::Prismatic => (V::zero(), a, r_joint, p_joint.add(a.scale(qi(i)))),
        };
        let com = p.add(r.mul_v(V::splat(&j.com)));
        // velocities
        w = w.add(s_ang.scale(qdi(i)));
        v = v.add(s_lin.scale(qdi(i)));
        // body momenta
        let l = v.add(w.cross(com)).scale(splat(j.mass));
        let n = r
            .mul_v(const_mul_v(&j.inertia, r.tr_mul_v(w)))
            .add(com.cross(l));
        r_parent = r;
        p_parent = p;
        *body = Body {
            s_ang,
            s_lin,
            com,
            omega: w,
            vel: v,
            n,
            f: l,
        };
    }

    // Backward: subtree momenta and gravity wrenches, and the three terms.
    let mut momentum = [zero; N];
    let mut coriolis_transpose = [zero; N];
    let mut gravity = [zero; N];
    let mut hn = V::<W>::zero();
    let mut hf = V::<W>::zero();
    let mut gn = V::<W>::zero();
    let mut gf = Vector3::<f64>::zeros();
    for i in (0..N).rev() {
        let b = &bodies[i];
        hn = hn.add(b.n);
        hf = hf.add(b.f);
        let fg = model.gravity * model.joints[i].mass;
        gn = gn.add(b.com.cross(V::splat(&fg)));
        gf += fg;
        let (sa, sl) = (b.s_ang, b.s_lin);
        momentum[i] = add(sa.dot(hn), sl.dot(hf));
        let (w, v) = (b.omega, b.vel);
        let xn = w.cross(hn).add(v.cross(hf));
        let xf = w.cross(hf);
        coriolis_transpose[i] = neg(add(sa.dot(xn), sl.dot(xf)));
        gravity[i] = neg(add(sa.dot(gn), sl.dot(V::splat(&gf))));
    }
    let mut out = [ObserverTerms {
        momentum: SVector::zeros(),
        coriolis_transpose: SVector::zeros(),
        gravity: SVector::zeros(),
    }; W];
    for l in 0..W {
        for i in 0..N {
            out[l].momentum[i] = momentum[i][l] + model.joints[i].armature * qd[l][i];
            out[l].coriolis_transpose[i] = coriolis_transpose[i][l];
            out[l].gravity[i] = gravity[i][l];
        }
    }
    out
}

/// P, Cᵀq̇ and G of [`LANES`] samples; entry l equals
/// [`observer_terms`](crate::dynamics::observer_terms::observer_terms) of sample l exactly. Compiled for
/// AVX2 as well as for the portable target; the version is chosen at run time.
#[multiversion::multiversion(targets("x86_64+avx2"))]
pub fn observer_terms_x4<const N: usize>(
    model: &SerialChain<f64, N>,
    structure: &JointStructure<N>,
    data: &mut LaneData<N>,
    q: &[SVector<f64, N>; LANES],
    qd: &[SVector<f64, N>; LANES],
) -> [ObserverTerms<f64, N>; LANES] {
    terms(model, structure, data, q, qd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::data::ChainData;
    use crate::model::builtin;

    /// Every lane equals the one-sample algorithm (`==` on every term, so a NaN fails), on the
    /// built-in arms and an arm with every kind of joint, at pseudo-random states, with one lane
    /// beyond the inline sine's range now and then.
    #[test]
    fn lanes_equal_one_sample_at_a_time() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        // A UR5 with a tilted axis on joint 3 (Rodrigues), joint 5 prismatic and joint 6
        // about −z.
        let mut odd = builtin::UR5;
        odd.joints[2].axis = Vector3::new(0.3, -0.8, 0.52).normalize();
        odd.joints[4].kind = JointKind::Prismatic;
        odd.joints[5].axis = -Vector3::z();
        // And rotor inertias, which add to the momentum of their own joint.
        for (i, j) in odd.joints.iter_mut().enumerate() {
            j.armature = 0.1 * (i + 1) as f64;
        }
        for model in [builtin::UR5, builtin::UR10, builtin::puma560(), odd] {
            let structure = JointStructure::of(&model);
            let mut lanes_data = LaneData::new();
            let mut data = ChainData::new();
            for round in 0..200 {
                let q: [SVector<f64, 6>; LANES] =
                    core::array::from_fn(|_| SVector::from_fn(|_, _| 4.0 * rnd()));
                let mut q = q;
                if round % 50 == 7 {
                    q[2][3] = 3.0e6;
                }
                let qd: [SVector<f64, 6>; LANES] =
                    core::array::from_fn(|_| SVector::from_fn(|_, _| 3.0 * rnd()));
                let lanes = observer_terms_x4(&model, &structure, &mut lanes_data, &q, &qd);
                // The portable build, whichever version the dispatch picks on this machine.
                let portable = terms(&model, &structure, &mut lanes_data, &q, &qd);
                for l in 0..LANES {
                    assert!(portable[l] == lanes[l], "portable, lane {l}");
                    let one = crate::dynamics::observer_terms::observer_terms(
                        &model, &mut data, &q[l], &qd[l],
                    );
                    assert!(lanes[l].momentum == one.momentum, "P, lane {l}");
                    assert!(
                        lanes[l].coriolis_transpose == one.coriolis_transpose,
                        "Cᵀq̇, lane {l}"
                    );
                    assert!(lanes[l].gravity == one.gravity, "G, lane {l}");
                }
            }
        }
    }
}
