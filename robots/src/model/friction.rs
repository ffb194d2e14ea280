//! Joint friction models (paper Sect. 4.2): the Stribeck model (Eq. 35), the paper's simplified
//! fit (Eq. 36, made odd-symmetric), and a smooth Stribeck variant for simulation.

use nalgebra::SVector;
use observer_core::{ConfigError, JointFriction, Scalar};

/// One joint's Stribeck parameters (Eq. 35), with a constant offset:
/// F(q̇) = F_o + F_c sgn(q̇) + F_v q̇ + F_s e^{−|q̇/q̇_s|^σ} sgn(q̇).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        deny_unknown_fields,
        bound(
            serialize = "T: serde::Serialize + Scalar",
            deserialize = "T: serde::Deserialize<'de> + Scalar"
        )
    )
)]
pub struct StribeckParams<T> {
    /// Coulomb friction F_c, N·m.
    pub coulomb: T,
    /// Viscous coefficient F_v, N·m·s/rad.
    pub viscous: T,
    /// Stribeck (static excess) friction F_s, N·m.
    pub stribeck: T,
    /// Stribeck velocity q̇_s, rad/s (> 0).
    pub stribeck_velocity: T,
    /// Shape exponent σ (typically 1 or 2).
    pub shape: T,
    /// A constant torque F_o the joint's torque channel carries whatever the motion, N·m (any
    /// sign): a current sensor's bias, or the mean of a friction unequal in the two
    /// directions. 0 by default.
    #[cfg_attr(
        feature = "serde",
        serde(default = "zero", skip_serializing_if = "is_zero")
    )]
    pub offset: T,
}

#[cfg(feature = "serde")]
fn zero<T: Scalar>() -> T {
    T::zero()
}

#[cfg(feature = "serde")]
fn is_zero<T: Scalar>(v: &T) -> bool {
    *v == T::zero()
}

impl<T: Scalar> Default for StribeckParams<T> {
    /// No friction ([`StribeckParams::zero`]).
    fn default() -> Self {
        Self::zero()
    }
}

impl<T: Scalar> StribeckParams<T> {
    /// No friction on this joint.
    pub fn zero() -> Self {
        Self {
            coulomb: T::zero(),
            viscous: T::zero(),
            stribeck: T::zero(),
            stribeck_velocity: T::one(),
            shape: T::one(),
            offset: T::zero(),
        }
    }

    /// Checks the parameters of joint `joint` (1-based) describe a passive friction: F_c, F_v and
    /// F_s finite and ≥ 0 (a negative coefficient would push the joint, and every residual
    /// would carry it as a false contact), q̇_s and σ finite and > 0 (they divide and exponentiate).
    ///
    /// # Errors
    /// [`ConfigError::JointOutOfRange`] naming the coefficient, the joint and the value.
    pub fn validate(&self, joint: usize) -> Result<(), ConfigError> {
        let check = |field: &'static str, v: T, positive: bool| {
            let ok = v.is_finite()
                && if positive {
                    v > T::zero()
                } else {
                    v >= T::zero()
                };
            if ok {
                Ok(())
            } else {
                Err(ConfigError::JointOutOfRange {
                    field,
                    joint,
                    value: v.as_f64(),
                    expected: if positive {
                        "a finite value > 0"
                    } else {
                        "a finite value ≥ 0"
                    },
                })
            }
        };
        check("coulomb", self.coulomb, false)?;
        check("viscous", self.viscous, false)?;
        check("stribeck", self.stribeck, false)?;
        check("stribeck_velocity", self.stribeck_velocity, true)?;
        check("shape", self.shape, true)?;
        if self.offset.is_finite() {
            Ok(())
        } else {
            Err(ConfigError::JointOutOfRange {
                field: "offset",
                joint,
                value: self.offset.as_f64(),
                expected: "a finite torque (N·m)",
            })
        }
    }

    /// Eq. 35 with `sign` standing for sgn(q̇) (exact or smoothed).
    #[inline]
    fn eval(&self, qd: T, sign: T) -> T {
        let base = self.offset + self.coulomb * sign + self.viscous * qd;
        if self.stribeck == T::zero() {
            // Coulomb + viscous (what a linear identification gives): no exp/powf in the loop.
            return base;
        }
        let x = (qd / self.stribeck_velocity).abs();
        let decay = if self.shape == T::one() {
            (-x).exp()
        } else {
            (-x.powf(self.shape)).exp()
        };
        base + self.stribeck * decay * sign
    }
}

/// The Stribeck model of Eq. 35 per joint; sgn(0) = 0, so a joint at rest feels no friction
/// torque from the model but its offset (static friction is an inequality, not a function of q̇).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stribeck<T, const N: usize> {
    /// Parameters of each joint.
    pub joints: [StribeckParams<T>; N],
}

impl<T: Scalar, const N: usize> JointFriction<T, N> for Stribeck<T, N> {
    fn friction(&self, qd: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let v = qd[i];
            let sign = if v > T::zero() {
                T::one()
            } else if v < T::zero() {
                -T::one()
            } else {
                T::zero()
            };
            self.joints[i].eval(v, sign)
        })
    }
}

/// Stribeck friction with sgn(q̇) replaced by tanh(q̇/ε): continuous through zero velocity, so an
/// ODE integrator can step across velocity reversals (for simulation, not identification).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SmoothStribeck<T, const N: usize> {
    /// Parameters of each joint.
    #[cfg_attr(
        feature = "serde",
        serde(
            with = "observer_core::serde_array",
            bound(
                serialize = "T: serde::Serialize + Scalar",
                deserialize = "T: serde::Deserialize<'de> + Scalar"
            )
        )
    )]
    pub joints: [StribeckParams<T>; N],
    /// Velocity scale ε_i of each joint's tanh, rad/s (e.g. 1e-3): how broad the joint's
    /// friction turns from one direction to the other. A file may give one number for every
    /// joint.
    #[cfg_attr(
        feature = "serde",
        serde(with = "observer_core::serde_array::scalar_or_vector")
    )]
    pub epsilon: SVector<T, N>,
}

impl<T: Scalar, const N: usize> SmoothStribeck<T, N> {
    /// No friction on any joint, with every joint's sign smoothed over `epsilon`.
    pub fn none(epsilon: T) -> Self {
        Self {
            joints: [StribeckParams::zero(); N],
            epsilon: SVector::repeat(epsilon),
        }
    }

    /// These parameters on every joint, the sign scales kept.
    pub fn with_joints(self, joints: [StribeckParams<T>; N]) -> Self {
        Self { joints, ..self }
    }

    /// Checks every joint's parameters ([`StribeckParams::validate`]) and ε finite and > 0
    /// (ε = 0 makes q̇/ε a NaN at rest, and every residual with it).
    ///
    /// # Errors
    /// [`ConfigError`] naming the coefficient (and joint) and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (i, j) in self.joints.iter().enumerate() {
            j.validate(i + 1)?;
        }
        match self
            .epsilon
            .iter()
            .position(|e| !(e.is_finite() && *e > T::zero()))
        {
            None => Ok(()),
            Some(i) => Err(ConfigError::JointOutOfRange {
                field: "epsilon",
                joint: i + 1,
                value: self.epsilon[i].as_f64(),
                expected: "a finite velocity scale > 0 (rad/s)",
            }),
        }
    }
}

impl<T: Scalar, const N: usize> JointFriction<T, N> for SmoothStribeck<T, N> {
    fn friction(&self, qd: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let p = &self.joints[i];
            if p.coulomb == T::zero() && p.stribeck == T::zero() {
                return p.offset + p.viscous * qd[i];
            }
            p.eval(qd[i], smooth_sign(qd[i] / self.epsilon[i]))
        })
    }
}

/// tanh x, with |x| ≥ 20 answered without the library call: there 1 − tanh|x| < 2e-17, under
/// half an ulp of 1, so ±1 is the correctly rounded value (a joint moving faster than 20 ε,
/// the common case, costs no call).
#[inline]
fn smooth_sign<T: Scalar>(x: T) -> T {
    if x.abs() >= T::of_f64(20.0) {
        T::one().copysign(x)
    } else {
        x.tanh()
    }
}

/// One joint's parameters of the paper's simplified model (Eq. 36).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperFrictionParams<T> {
    /// λ₁, N·m.
    pub lambda1: T,
    /// λ₂, N·m·s/rad.
    pub lambda2: T,
    /// λ₃, N·m.
    pub lambda3: T,
    /// λ₄, s/rad.
    pub lambda4: T,
}

impl<T: Scalar> PaperFrictionParams<T> {
    /// The same law as Eq. 35 parameters (σ = 1): F_c = λ₁, F_v = λ₂, F_s = λ₃, q̇_s = 1/λ₄.
    /// Without a Stribeck term (λ₃ = 0) q̇_s is irrelevant and set to 1 rad/s; with one, a
    /// λ₄ ≤ 0 gives a q̇_s that [`StribeckParams::validate`] refuses (never a silent stand-in).
    pub fn to_stribeck(&self) -> StribeckParams<T> {
        StribeckParams {
            coulomb: self.lambda1,
            viscous: self.lambda2,
            stribeck: self.lambda3,
            stribeck_velocity: if self.lambda3 == T::zero() {
                T::one()
            } else {
                T::one() / self.lambda4
            },
            shape: T::one(),
            offset: T::zero(),
        }
    }
}

/// The paper's Eq. 36, F = λ₁ + λ₂q̇ + λ₃e^{−λ₄q̇}, fitted for q̇ > 0. Read literally it is not a
/// friction law for q̇ < 0 (it grows without bound and keeps its sign), so it is extended
/// odd-symmetrically, as the paper's own identification assumes (τ_f⁺ = −τ_f⁻, Eq. 40):
///
/// F(q̇) = sgn(q̇)·(λ₁ + λ₂|q̇| + λ₃e^{−λ₄|q̇|}), F(0) = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperFriction<T, const N: usize> {
    /// Parameters of each joint.
    pub joints: [PaperFrictionParams<T>; N],
}

impl<T: Scalar, const N: usize> JointFriction<T, N> for PaperFriction<T, N> {
    fn friction(&self, qd: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let p = &self.joints[i];
            let v = qd[i];
            if v == T::zero() {
                return T::zero();
            }
            let mag = p.lambda1 + p.lambda2 * v.abs() + p.lambda3 * (-p.lambda4 * v.abs()).exp();
            if v > T::zero() {
                mag
            } else {
                -mag
            }
        })
    }
}

impl<T: Scalar> PaperFriction<T, 6> {
    /// The paper's Table 1 on joints 2 and 3 of a 6-joint arm (other joints frictionless).
    ///
    /// The paper fits over 0–20 °/s and plots friction against velocity in °/s (Fig. 4), so
    /// λ₂ and λ₄ are read per °/s and converted to rad/s here: λ₂·180/π, λ₄·180/π.
    pub fn table1() -> Self {
        let deg = 180.0 / core::f64::consts::PI;
        let row = |l1: f64, l2: f64, l3: f64, l4: f64| PaperFrictionParams {
            lambda1: T::of_f64(l1),
            lambda2: T::of_f64(l2 * deg),
            lambda3: T::of_f64(l3),
            lambda4: T::of_f64(l4 * deg),
        };
        let zero = row(0.0, 0.0, 0.0, 0.0);
        Self {
            joints: [
                zero,
                row(7.0461, 0.1078, 3.0224, 2.2674),
                row(3.0848, 0.0715, 0.8797, 0.6312),
                zero,
                zero,
                zero,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::smooth_sign;

    /// The shortcut is the C library's tanh bit for bit, on both sides of |x| = 20 and far out,
    /// in f64 and f32; NaN stays NaN.
    #[test]
    fn smooth_sign_is_tanh() {
        for k in -40_000..=40_000 {
            let x = k as f64 * 1e-3;
            assert_eq!(smooth_sign(x).to_bits(), x.tanh().to_bits(), "x = {x}");
            let y = x as f32;
            assert_eq!(smooth_sign(y).to_bits(), y.tanh().to_bits(), "x = {y}");
        }
        for x in [1e3, -1e300, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(smooth_sign(x), x.tanh());
        }
        assert!(smooth_sign(f64::NAN).is_nan());
    }
}
