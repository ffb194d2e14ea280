//! The start-of-motion correction Δτ = a·W + b·G (paper Eq. 34).
//!
//! When the arm leaves standstill, servo lag and breakaway effects that the rigid-body model
//! does not contain give a short residual burst that can look like a collision. The paper
//! corrects τ_cf by Δτ = a·W + b·G with a, b > 0 only while the arm starts moving.
//!
//! Reading used here (the paper defines W only as "related to the joint motor and servo
//! driver" and G as "the robot inertia parameter"): per joint, W_i is a torque of the drive
//! (N·m, e.g. its breakaway torque), G_i an inertia (kg·m², e.g. M_ii at the working pose), a is
//! dimensionless and b an acceleration (rad/s², the acceleration the servo demands at onset), so
//! Δτ_i is the torque the drive and inertia can produce at start-up. The correction shrinks the
//! residual toward zero by Δτ_i during a window after the arm leaves rest:
//! τ_cf,i ← sgn(τ_cf,i)·max(|τ_cf,i| − Δτ_i, 0). A collision larger than N_i + Δτ_i is still seen.

mod fit;

pub use fit::{StartupFit, StartupFitter, MIN_REST};

use nalgebra::SVector;

use crate::scalar::Scalar;
use crate::validate::{non_negative, non_negative_vector, positive, ConfigError};

/// Settings of [`StartupCorrection`]; all per-joint vectors are N long.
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
pub struct StartupOptions<T: Scalar, const N: usize> {
    /// Adjustment factor a of the drive term (dimensionless, ≥ 0).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub a: SVector<T, N>,
    /// Adjustment factor b of the inertia term (rad/s², ≥ 0).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub b: SVector<T, N>,
    /// W: drive torque of each joint, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub w: SVector<T, N>,
    /// G: inertia of each joint, kg·m².
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub g: SVector<T, N>,
    /// How long the correction stays active after the arm leaves rest, s.
    pub window: T,
    /// The arm is at rest while every |q̇_i| is below this, rad/s.
    pub standstill_speed: T,
}

impl<T: Scalar, const N: usize> StartupOptions<T, N> {
    /// Checks every field is finite, the per-joint factors and the window ≥ 0, the standstill
    /// speed > 0.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        non_negative_vector("startup.a", &self.a)?;
        non_negative_vector("startup.b", &self.b)?;
        non_negative_vector("startup.w", &self.w)?;
        non_negative_vector("startup.g", &self.g)?;
        non_negative("startup.window", self.window)?;
        positive("startup.standstill_speed", self.standstill_speed)
    }
}

/// Tracks standstill and motion onset and produces Δτ (zero outside the onset window).
#[derive(Clone, Copy, Debug)]
pub struct StartupCorrection<T: Scalar, const N: usize> {
    options: StartupOptions<T, N>,
    delta: SVector<T, N>,
    at_rest: bool,
    since_onset: T,
    active: bool,
}

impl<T: Scalar, const N: usize> StartupCorrection<T, N> {
    /// A corrector that considers the arm at rest until it sees motion.
    pub fn new(options: StartupOptions<T, N>) -> Self {
        let delta = options.a.component_mul(&options.w) + options.b.component_mul(&options.g);
        Self {
            options,
            delta,
            at_rest: true,
            since_onset: T::zero(),
            active: false,
        }
    }

    /// Advances by one sample of period `dt` with joint velocities `qd`; returns Δτ for this
    /// sample (Eq. 34), zero when the arm is not leaving standstill.
    pub fn step(&mut self, dt: T, qd: &SVector<T, N>) -> SVector<T, N> {
        let resting = qd.iter().all(|v| v.abs() < self.options.standstill_speed);
        if self.at_rest && !resting {
            self.active = true;
            self.since_onset = T::zero();
        }
        self.at_rest = resting;
        if self.active {
            self.since_onset += dt;
            if self.since_onset > self.options.window {
                self.active = false;
            }
        }
        if self.active {
            self.delta
        } else {
            SVector::zeros()
        }
    }

    /// Back to rest, window closed.
    pub fn reset(&mut self) {
        *self = Self::new(self.options);
    }

    /// Is the onset window open?
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// τ_cf corrected by Δτ: each component shrunk toward zero by Δτ_i (never past zero). A
    /// NaN stays NaN (a fold with `max` would turn it into 0 and hide it).
    pub fn correct(residual: &SVector<T, N>, delta: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let r = residual[i];
            if !r.is_finite() {
                return r;
            }
            let shrunk = r.abs() - delta[i];
            let m = if shrunk > T::zero() {
                shrunk
            } else {
                T::zero()
            };
            if r < T::zero() {
                -m
            } else {
                m
            }
        })
    }
}
