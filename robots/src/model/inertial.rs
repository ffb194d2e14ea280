//! The inertial parameters of an arm's bodies apart from its kinematics: what a model
//! correction changes (`tauwatch calibrate` writes them as `[model]` of `detector.toml`) and
//! what is checked before a model is used.

use nalgebra::{Matrix3, Vector3};
use observer_core::{ConfigError, Scalar};

use crate::model::chain::SerialChain;

/// One body's mass, centre of mass and rotational inertia.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct BodyInertia<T: Scalar> {
    /// kg.
    pub mass: T,
    /// Centre of mass in the body's frame, m.
    pub com: Vector3<T>,
    /// Rotational inertia about the centre of mass, body-frame axes, kg·m²:
    /// xx, yy, zz, xy, xz, yz (the URDF's order).
    pub inertia: [T; 6],
}

impl<T: Scalar> Default for BodyInertia<T> {
    fn default() -> Self {
        Self {
            mass: T::zero(),
            com: Vector3::zeros(),
            inertia: [T::zero(); 6],
        }
    }
}

/// Largest credible distance of a body's centre of mass from its joint frame, m: farther than
/// any industrial arm's link, near enough that a unit slip (mm for m) is caught.
pub const MAX_COM_DISTANCE: f64 = 10.0;

/// How far the largest principal moment may exceed the sum of the other two, relative: the
/// UR5 sessions' corrected wrist body exceeds it by 0.1 %.
pub const TRIANGLE_SLACK: f64 = 0.05;

impl<T: Scalar> BodyInertia<T> {
    /// A body from its mass, centre of mass and inertia matrix about the centre of mass.
    pub fn new(mass: T, com: Vector3<T>, m: &Matrix3<T>) -> Self {
        Self {
            mass,
            com,
            inertia: [
                m[(0, 0)],
                m[(1, 1)],
                m[(2, 2)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 2)],
            ],
        }
    }

    /// The inertia as a symmetric matrix.
    pub fn inertia_matrix(&self) -> Matrix3<T> {
        let [xx, yy, zz, xy, xz, yz] = self.inertia;
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }

    /// Checks body `joint` (1-based) is physical: mass finite and > 0, the centre of mass
    /// finite and within [`MAX_COM_DISTANCE`], the inertia finite and positive definite with
    /// principal moments obeying the triangle inequality to within [`TRIANGLE_SLACK`] (a rigid
    /// body's obey it exactly; a least-squares correction of a body the logs barely excite
    /// can overshoot it slightly without harm, while a matrix far outside it cannot be any mass
    /// distribution and says the file is wrong).
    ///
    /// # Errors
    /// [`ConfigError::JointOutOfRange`] naming the parameter, the body and the value.
    pub fn validate(&self, joint: usize) -> Result<(), ConfigError> {
        let bad = |field: &'static str, value: f64, expected: &'static str| {
            Err(ConfigError::JointOutOfRange {
                field,
                joint,
                value,
                expected,
            })
        };
        if !(self.mass.is_finite() && self.mass > T::zero()) {
            return bad("mass", self.mass.as_f64(), "a finite mass > 0 (kg)");
        }
        let d = self.com.norm();
        if !(d.is_finite() && d.as_f64() <= MAX_COM_DISTANCE) {
            return bad(
                "com",
                d.as_f64(),
                "a centre of mass within 10 m of the joint frame (distance shown, m)",
            );
        }
        if let Some(x) = self.inertia.iter().find(|x| !x.is_finite()) {
            return bad("inertia", x.as_f64(), "finite entries (kg·m²)");
        }
        let eig = self.inertia_matrix().symmetric_eigenvalues();
        let min = eig.min();
        if !(min > T::zero()) {
            return bad(
                "inertia",
                min.as_f64(),
                "a positive definite inertia (smallest principal moment shown, kg·m²)",
            );
        }
        for i in 0..3 {
            let others = eig[(i + 1) % 3] + eig[(i + 2) % 3];
            if eig[i] > others * T::of_f64(1.0 + TRIANGLE_SLACK) {
                return bad(
                    "inertia",
                    eig[i].as_f64(),
                    "principal moments obeying the triangle inequality (the largest shown, kg·m²)",
                );
            }
        }
        Ok(())
    }
}

/// The inertial parameters of every body of an `N`-joint arm, base to tip.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct InertialParameters<T: Scalar, const N: usize> {
    /// Body i (0-based) is moved by joint i + 1.
    #[cfg_attr(
        feature = "serde",
        serde(
            with = "observer_core::serde_array",
            bound(
                serialize = "T: serde::Serialize",
                deserialize = "T: serde::Deserialize<'de>"
            )
        )
    )]
    pub bodies: [BodyInertia<T>; N],
    /// Each joint's rotor inertia, kg·m² ([`crate::model::chain::Joint::armature`]); none if absent.
    #[cfg_attr(
        feature = "serde",
        serde(
            default = "zeros",
            skip_serializing_if = "all_zero",
            with = "observer_core::serde_array",
            bound(
                serialize = "T: serde::Serialize",
                deserialize = "T: serde::Deserialize<'de> + Default"
            )
        )
    )]
    pub armature: [T; N],
}

#[cfg(feature = "serde")]
fn zeros<T: Scalar, const N: usize>() -> [T; N] {
    [T::zero(); N]
}

#[cfg(feature = "serde")]
fn all_zero<T: Scalar, const N: usize>(a: &[T; N]) -> bool {
    a.iter().all(|v| *v == T::zero())
}

impl<T: Scalar, const N: usize> InertialParameters<T, N> {
    /// The parameters of a model.
    pub fn of_chain(chain: &SerialChain<T, N>) -> Self {
        Self {
            bodies: core::array::from_fn(|i| {
                let j = &chain.joints[i];
                BodyInertia::new(j.mass, j.com, &j.inertia)
            }),
            armature: chain.joints.map(|j| j.armature),
        }
    }

    /// `chain` with these inertial parameters (its kinematics kept).
    pub fn apply_to(&self, chain: &SerialChain<T, N>) -> SerialChain<T, N> {
        let mut m = *chain;
        for ((j, b), a) in m.joints.iter_mut().zip(&self.bodies).zip(&self.armature) {
            j.mass = b.mass;
            j.com = b.com;
            j.inertia = b.inertia_matrix();
            j.armature = *a;
        }
        m
    }

    /// Checks every body ([`BodyInertia::validate`]) and that each armature is finite and
    /// ≥ 0.
    ///
    /// # Errors
    /// The first body's error; [`ConfigError::OutOfRange`] naming `model.armature`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (i, b) in self.bodies.iter().enumerate() {
            b.validate(i + 1)?;
        }
        if let Some(a) = self
            .armature
            .iter()
            .find(|a| !(a.is_finite() && **a >= T::zero()))
        {
            return Err(ConfigError::OutOfRange {
                field: "model.armature",
                value: a.as_f64(),
                expected: "a finite rotor inertia ≥ 0 per joint (kg·m²)",
            });
        }
        Ok(())
    }
}

/// A tool or load rigidly attached to the last body (a tool change): its mass, its centre of
/// mass in the last body's frame, and its inertia about that centre (zero for a point mass).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Payload<T: Scalar> {
    /// kg (≥ 0).
    pub mass: T,
    /// Centre of mass in the last body's frame, m.
    pub com: Vector3<T>,
    /// Rotational inertia about the centre of mass, kg·m²: xx, yy, zz, xy, xz, yz.
    #[cfg_attr(feature = "serde", serde(default))]
    pub inertia: [T; 6],
}

impl<T: Scalar> Payload<T> {
    /// A point mass at `com`.
    pub fn point(mass: T, com: Vector3<T>) -> Self {
        Self {
            mass,
            com,
            inertia: [T::zero(); 6],
        }
    }

    /// Checks the mass is finite and ≥ 0, the centre of mass within [`MAX_COM_DISTANCE`], and
    /// the inertia finite and positive semi-definite.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming `payload.mass`, `payload.com` or `payload.inertia`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |field: &'static str, value: f64, expected: &'static str| {
            Err(ConfigError::OutOfRange {
                field,
                value,
                expected,
            })
        };
        if !(self.mass.is_finite() && self.mass >= T::zero()) {
            return bad("payload.mass", self.mass.as_f64(), "a finite mass ≥ 0 (kg)");
        }
        let d = self.com.norm();
        if !(d.is_finite() && d.as_f64() <= MAX_COM_DISTANCE) {
            return bad(
                "payload.com",
                d.as_f64(),
                "a centre of mass within 10 m (m)",
            );
        }
        let m = BodyInertia::new(self.mass, self.com, &Matrix3::zeros());
        let i = BodyInertia {
            inertia: self.inertia,
            ..m
        }
        .inertia_matrix();
        if let Some(x) = self.inertia.iter().find(|x| !x.is_finite()) {
            return bad("payload.inertia", x.as_f64(), "finite entries (kg·m²)");
        }
        let min = i.symmetric_eigenvalues().min();
        if min < -T::of_f64(1e-12) {
            return bad(
                "payload.inertia",
                min.as_f64(),
                "a positive semi-definite inertia (smallest principal moment shown, kg·m²)",
            );
        }
        Ok(())
    }

    /// `chain` with the payload rigidly added to its last body: the combined mass, centre of
    /// mass, and inertia about it (parallel-axis theorem).
    pub fn attach_to<const N: usize>(&self, chain: &SerialChain<T, N>) -> SerialChain<T, N> {
        let mut c = *chain;
        let Some(b) = c.joints.last_mut() else {
            return c;
        };
        let (m1, mp) = (b.mass, self.mass);
        let m = m1 + mp;
        if !(m > T::zero()) {
            return c;
        }
        let com = (b.com * m1 + self.com * mp) / m;
        let shift = |mass: T, r: Vector3<T>| {
            (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * mass
        };
        let ip = BodyInertia {
            mass: mp,
            com: self.com,
            inertia: self.inertia,
        }
        .inertia_matrix();
        b.inertia = b.inertia + shift(m1, b.com - com) + ip + shift(mp, self.com - com);
        b.mass = m;
        b.com = com;
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::builtin;

    /// Attaching a point payload keeps the body's mass moments: m·c and the inertia about the
    /// frame's origin add exactly (1e-12), and a zero payload changes nothing.
    #[test]
    fn a_payload_adds_its_moments() {
        let ur5 = builtin::UR5;
        let p = Payload::point(2.5, Vector3::new(0.0, 0.13, 0.01));
        assert_eq!(p.validate(), Ok(()));
        let with = p.attach_to(&ur5);
        let (a, b) = (&ur5.joints[5], &with.joints[5]);
        assert!((b.mass - a.mass - 2.5).abs() < 1e-12);
        assert!((b.com * b.mass - (a.com * a.mass + p.com * 2.5)).norm() < 1e-12);
        let about_origin = |m: f64, c: Vector3<f64>, i: Matrix3<f64>| {
            i + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m
        };
        let want =
            about_origin(a.mass, a.com, a.inertia) + about_origin(2.5, p.com, Matrix3::zeros());
        assert!((about_origin(b.mass, b.com, b.inertia) - want).norm() < 1e-12);
        assert_eq!(Payload::point(0.0, Vector3::zeros()).attach_to(&ur5), ur5);
        assert!(Payload::point(-1.0, Vector3::zeros()).validate().is_err());
    }

    /// The UR5's own parameters pass, and a round trip through the chain is exact.
    #[test]
    fn ur5_round_trips_and_validates() {
        let ur5 = builtin::UR5;
        let p = InertialParameters::of_chain(&ur5);
        assert_eq!(p.apply_to(&ur5), ur5);
        assert_eq!(p.validate(), Ok(()));
    }

    /// Each unphysical body is refused, naming the parameter and the body.
    #[test]
    fn unphysical_bodies_are_refused() {
        let base = InertialParameters::of_chain(&builtin::UR5);
        type Break = fn(&mut BodyInertia<f64>);
        let cases: [(&str, Break); 6] = [
            ("mass", |b| b.mass = 0.0),
            ("mass", |b| b.mass = f64::NAN),
            ("com", |b| b.com.x = 1e6),
            ("inertia", |b| b.inertia[0] = -1.0),
            ("inertia", |b| b.inertia[3] = f64::INFINITY),
            ("inertia", |b| b.inertia = [1.0, 0.1, 0.1, 0.0, 0.0, 0.0]),
        ];
        for (field, break_it) in cases {
            let mut p = base;
            break_it(&mut p.bodies[2]);
            match p.validate() {
                Err(ConfigError::JointOutOfRange {
                    field: f, joint, ..
                }) => {
                    assert_eq!((f, joint), (field, 3));
                }
                other => panic!("{field}: expected an error on body 3, got {other:?}"),
            }
        }
    }
}
