//! Collision detection with per-joint thresholds and direction (paper Eq. 32–33).

use nalgebra::SVector;

use crate::isolation::isolate;
use crate::scalar::Scalar;

/// The outcome of comparing one residual sample with the thresholds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Detection<const N: usize> {
    /// |τ_cf,i| > N_i.
    pub exceeded: [bool; N],
    /// Eq. 33: the sign of τ_cf,i where it exceeds N_i, else 0 — the direction of the external
    /// torque on joint i (the observer's residual has the sign of τ_ext).
    pub direction: [i8; N],
    /// The collided link, 1-based (Eq. 32 scan from the tip), `None` if nothing exceeds.
    pub link: Option<usize>,
}

impl<const N: usize> Detection<N> {
    /// Does any joint exceed its threshold?
    pub fn any(&self) -> bool {
        self.link.is_some()
    }
}

/// Compares `residual` with `thresholds` (N_i > 0). NaN residuals never exceed.
#[inline]
pub fn detect<T: Scalar, const N: usize>(
    residual: &SVector<T, N>,
    thresholds: &SVector<T, N>,
) -> Detection<N> {
    let mut exceeded = [false; N];
    let mut direction = [0i8; N];
    for i in 0..N {
        if residual[i].abs() > thresholds[i] {
            exceeded[i] = true;
            direction[i] = if residual[i] > T::zero() { 1 } else { -1 };
        }
    }
    Detection {
        exceeded,
        direction,
        link: isolate(&exceeded),
    }
}
