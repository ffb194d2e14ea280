//! Which parameter directions the logs excite (issue 16, item 1): a fit corrects a parameter
//! only as far as the logs outweigh its prior, so a user must know which ones the calibration
//! motions determined and which stayed at the URDF's values — the latter the next motion may
//! excite differently (a faster one, a new pose), where the model's error then shows.
//!
//! In the fit's scaled units the prior has standard deviation σ_p on every parameter and the
//! logs the information A/σ², A the normal matrix of the filtered regressor and σ² the
//! residual variance per independent sample. The posterior covariance is σ²·(A + λI)⁻¹ with
//! λ = σ²/σ_p², so the posterior-to-prior ratio of parameter k is
//! ρ_k = √(λ·[(A + λI)⁻¹]_kk): ≈ 1 where the logs say nothing (the prior decides), ≪ 1 where
//! they determine it. A direction of parameter space is determined when A's eigenvalue along
//! it exceeds λ (the logs weigh more than the prior there).

use nalgebra::DMatrix;

use super::normal::{Normal, Solution};

use super::PER_BODY;

/// One body's posterior ÷ prior standard deviations, per basis coordinate: a point mass at the
/// body's origin, one 1 m along each axis of its frame (the first moment), and the six
/// rotational-inertia units xx, yy, zz, xy, xz, yz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyExcitation {
    /// The mass coordinate.
    pub mass: f64,
    /// The first-moment coordinates x, y, z.
    pub first_moment: [f64; 3],
    /// The rotational-inertia coordinates xx, yy, zz, xy, xz, yz.
    pub inertia: [f64; 6],
}

impl BodyExcitation {
    /// The smallest ratio of the body's coordinates: how well its best-seen one is known.
    pub fn best(&self) -> f64 {
        core::iter::once(self.mass)
            .chain(self.first_moment)
            .chain(self.inertia)
            .fold(f64::INFINITY, f64::min)
    }
}

/// What the logs determine of the fit's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excitation<const N: usize> {
    /// Per body, posterior ÷ prior standard deviation of each coordinate.
    pub bodies: [BodyExcitation; N],
    /// Directions the logs determine better than the prior, of all the fit's directions
    /// (bodies, and friction where it is identified).
    pub determined: (usize, usize),
}

/// The excitation of the fit `solution` of `normal` (its first `N·PER_BODY` columns the
/// bodies') under the ridge weights `ridge` (the prior's precision of each column, in the
/// data's units). A column the solution left out (a body held at the URDF's) is not excited.
pub(super) fn excitation<const N: usize>(
    normal: &Normal,
    ridge: &[f64],
    solution: &Solution,
) -> Option<Excitation<N>> {
    let active = &solution.active;
    let ratio = |k: usize| match active.binary_search(&k) {
        Ok(_) => (ridge[k] * solution.inverse_diagonal(k))
            .max(0.0)
            .sqrt()
            .min(1.0),
        Err(_) => 1.0,
    };
    let bodies = core::array::from_fn(|i| {
        let at = |k: usize| ratio(i * PER_BODY + k);
        BodyExcitation {
            mass: at(0),
            first_moment: core::array::from_fn(|k| at(1 + k)),
            inertia: core::array::from_fn(|k| at(4 + k)),
        }
    });
    // Determined: a direction whose data precision exceeds the prior's, in the coordinates
    // where the prior is white (Λ^{-1/2} A Λ^{-1/2}, eigenvalue > 1).
    let p = active.len();
    let a = normal.reduced(active);
    let white = DMatrix::from_fn(p, p, |r, c| {
        a[(r, c)] / (ridge[active[r]] * ridge[active[c]]).sqrt()
    });
    let eigen = white.symmetric_eigen();
    let determined = eigen.eigenvalues.iter().filter(|e| **e > 1.0).count();
    Some(Excitation {
        bodies,
        determined: (determined, p),
    })
}
