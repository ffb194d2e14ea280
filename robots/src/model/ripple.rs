//! Torque ripple at harmonics of the motor revolution (issue 16, item 7).
//!
//! A geared drive's torque carries a ripple that repeats with the motor's angle θ_j = n_j·q_j
//! (n_j the gear ratio): cogging, and the current sensing's offsets and gains, at once and twice
//! per motor revolution. It is a position-dependent torque the rigid-body model lacks, so it
//! enters the observer as gravity does (H = G + R(q) + F − Cᵀq̇):
//!
//! R_j(q) = Σ_{h=1,2} s_jh·sin(h·n_j·q_j) + c_jh·cos(h·n_j·q_j).
//!
//! [`RippleDynamics`] adds it to any model's G; the coefficients are identified from
//! collision-free motion with the inertial fit (`inertial_id::InertialFit::with_ripple`): four
//! columns per joint, the observer's response to each unit harmonic.

use nalgebra::{SMatrix, SVector};
use observer_core::{
    ConfigError, CoriolisTranspose, Gravity, Inertia, ObserverDynamics, ObserverTerms, TERMS_BATCH,
};

/// The harmonics of the motor revolution modelled: once and twice per revolution.
pub const RIPPLE_HARMONICS: usize = 2;

/// A per-joint torque ripple at the first two harmonics of the motor angle, N·m.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct TorqueRipple<const N: usize> {
    /// n_j: motor revolutions per joint revolution.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub gear_ratio: SVector<f64, N>,
    /// s_j1, N·m (sin of the motor angle).
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub sin1: SVector<f64, N>,
    /// c_j1, N·m.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub cos1: SVector<f64, N>,
    /// s_j2, N·m (twice per motor revolution).
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub sin2: SVector<f64, N>,
    /// c_j2, N·m.
    #[cfg_attr(feature = "serde", serde(with = "observer_core::serde_array::vector"))]
    pub cos2: SVector<f64, N>,
}

impl<const N: usize> TorqueRipple<N> {
    /// No ripple, on these gears.
    pub fn zero(gear_ratio: SVector<f64, N>) -> Self {
        Self {
            gear_ratio,
            sin1: SVector::zeros(),
            cos1: SVector::zeros(),
            sin2: SVector::zeros(),
            cos2: SVector::zeros(),
        }
    }

    /// The unit harmonics of joint j at q_j: sin θ, cos θ, sin 2θ, cos 2θ with θ = n_j·q_j.
    #[inline]
    pub fn harmonics(&self, j: usize, q: f64) -> [f64; 2 * RIPPLE_HARMONICS] {
        let (s, c) = observer_core::sincos::sin_cos_reduced(self.gear_ratio[j] * q);
        [s, c, 2.0 * s * c, c * c - s * s]
    }

    /// R(q), N·m.
    #[inline]
    pub fn torque(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|j, _| {
            let [s1, c1, s2, c2] = self.harmonics(j, q[j]);
            self.sin1[j] * s1 + self.cos1[j] * c1 + self.sin2[j] * s2 + self.cos2[j] * c2
        })
    }

    /// The amplitude of each joint's ripple, N·m: √(s1² + c1²) + √(s2² + c2²) (its peak at most).
    pub fn amplitude(&self) -> SVector<f64, N> {
        SVector::from_fn(|j, _| self.sin1[j].hypot(self.cos1[j]) + self.sin2[j].hypot(self.cos2[j]))
    }

    /// Checks every value is finite and the gears non-zero.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("ripple.sin1", &self.sin1),
            ("ripple.cos1", &self.cos1),
            ("ripple.sin2", &self.sin2),
            ("ripple.cos2", &self.cos2),
        ] {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(ConfigError::OutOfRange {
                    field,
                    value: *x,
                    expected: "a finite torque (N·m)",
                });
            }
        }
        if let Some(x) = self
            .gear_ratio
            .iter()
            .find(|x| !(x.is_finite() && **x != 0.0))
        {
            return Err(ConfigError::OutOfRange {
                field: "ripple.gear_ratio",
                value: *x,
                expected: "a finite, non-zero gear ratio",
            });
        }
        Ok(())
    }
}

/// A model with the drives' torque ripple added to its gravity torque (see the module
/// documentation); without a ripple it is the model itself.
#[derive(Clone, Copy, Debug)]
pub struct RippleDynamics<D, const N: usize> {
    /// The rigid-body model.
    pub inner: D,
    /// The ripple, if any.
    pub ripple: Option<TorqueRipple<N>>,
}

impl<D, const N: usize> RippleDynamics<D, N> {
    /// `inner` with `ripple` added.
    pub fn new(inner: D, ripple: Option<TorqueRipple<N>>) -> Self {
        Self { inner, ripple }
    }
}

impl<D: Inertia<f64, N>, const N: usize> Inertia<f64, N> for RippleDynamics<D, N> {
    fn mass_matrix(&mut self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.inner.mass_matrix(q)
    }

    fn momentum(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.inner.momentum(q, qd)
    }
}

impl<D: CoriolisTranspose<f64, N>, const N: usize> CoriolisTranspose<f64, N>
    for RippleDynamics<D, N>
{
    fn coriolis_transpose_times_velocity(
        &mut self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.inner.coriolis_transpose_times_velocity(q, qd)
    }
}

impl<D: Gravity<f64, N>, const N: usize> Gravity<f64, N> for RippleDynamics<D, N> {
    fn gravity(&mut self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let g = self.inner.gravity(q);
        match &self.ripple {
            Some(r) => g + r.torque(q),
            None => g,
        }
    }
}

impl<D: ObserverDynamics<f64, N>, const N: usize> ObserverDynamics<f64, N>
    for RippleDynamics<D, N>
{
    fn observer_terms(
        &mut self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> ObserverTerms<f64, N> {
        let mut t = self.inner.observer_terms(q, qd);
        if let Some(r) = &self.ripple {
            t.gravity += r.torque(q);
        }
        t
    }

    fn observer_terms_batch(
        &mut self,
        q: &[SVector<f64, N>; TERMS_BATCH],
        qd: &[SVector<f64, N>; TERMS_BATCH],
    ) -> [ObserverTerms<f64, N>; TERMS_BATCH] {
        let mut t = self.inner.observer_terms_batch(q, qd);
        if let Some(r) = &self.ripple {
            for (terms, q) in t.iter_mut().zip(q) {
                terms.gravity += r.torque(q);
            }
        }
        t
    }

    fn rest_torque_spread(&mut self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.inner.rest_torque_spread(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// R at known angles: with n = 100 and q = π/200 the motor is a quarter turn on (θ = π/2):
    /// sin θ = 1, cos θ = 0, sin 2θ = 0, cos 2θ = −1.
    #[test]
    fn the_ripple_is_its_harmonics_of_the_motor_angle() {
        let mut r = TorqueRipple::<1>::zero(SVector::from([100.0]));
        r.sin1[0] = 0.3;
        r.cos1[0] = 0.2;
        r.sin2[0] = 0.1;
        r.cos2[0] = 0.05;
        let q = SVector::from([core::f64::consts::PI / 200.0]);
        let t = r.torque(&q)[0];
        assert!((t - (0.3 - 0.05)).abs() < 1e-12, "{t}");
        assert!((r.amplitude()[0] - (0.13f64.sqrt() + 0.0125f64.sqrt())).abs() < 1e-12);
    }
}
