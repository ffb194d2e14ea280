//! The scalar type every numerical type of tauwatch is generic over.

use crate::sincos;

/// The scalar every numerical type of tauwatch is generic over: `f64` on a PC, `f32` on a
/// controller without double-precision hardware.
pub trait Scalar: nalgebra::RealField + Copy {
    /// The nearest value of this type.
    fn of_f64(v: f64) -> Self;
    /// Widens (or keeps) to `f64`, for error messages and reports.
    fn as_f64(self) -> f64;
    /// (sin, cos) of each angle, for the kinematics of every sample: inline for `f64`
    /// ([`sincos`], within 2 ulp of the C library), the library's for `f32`.
    #[inline]
    fn sin_cos_many<const N: usize>(x: &[Self; N]) -> [(Self, Self); N] {
        core::array::from_fn(|i| x[i].sin_cos())
    }
}

impl Scalar for f64 {
    #[inline]
    fn of_f64(v: f64) -> Self {
        v
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self
    }
    #[inline]
    fn sin_cos_many<const N: usize>(x: &[Self; N]) -> [(Self, Self); N] {
        sincos::sin_cos_many(x)
    }
}

impl Scalar for f32 {
    #[inline]
    fn of_f64(v: f64) -> Self {
        v as f32
    }
    #[inline]
    fn as_f64(self) -> f64 {
        f64::from(self)
    }
}
