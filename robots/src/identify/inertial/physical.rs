//! The physical rotational inertia nearest a fitted one, for a body whose fit is not
//! physical.

use nalgebra::{Matrix3, Vector3};

/// The physical rotational inertia nearest `icom`: in its principal axes, the body's second
/// moments of mass d_a = (I_b + I_c − I_a)/2 must be ≥ 0 (which is positive definiteness and the
/// triangle inequality at once); each is clipped to at least 1e-3 of their sum and the moments
/// rebuilt, I_a = d_b + d_c. An inertia with no positive second moment gives zero.
pub(super) fn nearest_physical(icom: &Matrix3<f64>) -> Matrix3<f64> {
    let sym = (icom + icom.transpose()) * 0.5;
    let e = sym.symmetric_eigen();
    let l = e.eigenvalues;
    let second = |a: usize| 0.5 * (l[(a + 1) % 3] + l[(a + 2) % 3] - l[a]);
    let mut d = [second(0), second(1), second(2)];
    let total: f64 = d.iter().filter(|v| **v > 0.0).sum();
    if !(total.is_finite() && total > 0.0) {
        return Matrix3::zeros();
    }
    for v in d.iter_mut() {
        *v = v.max(1e-3 * total);
    }
    let moments = Vector3::new(d[1] + d[2], d[2] + d[0], d[0] + d[1]);
    e.eigenvectors * Matrix3::from_diagonal(&moments) * e.eigenvectors.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::inertial::BodyInertia;

    /// The principal moments of a physical inertia obey the triangle inequality and are
    /// positive (`BodyInertia::validate`, the test `detector.toml`'s `[model]` is read with).
    fn physical(i: &Matrix3<f64>) -> bool {
        BodyInertia::new(1.0, Vector3::zeros(), i)
            .validate(1)
            .is_ok()
    }

    /// A fit with a negative moment and large products (the shape of a poorly excited wrist
    /// fit) comes back physical, with the principal axes kept; a comfortably physical one comes
    /// back unchanged to 1e-12 (every second moment above the 1e-3 floor).
    #[test]
    fn a_non_physical_fit_is_projected_and_a_physical_one_kept() {
        let bad = Matrix3::new(
            0.001, 0.0026, 0.0065, 0.0026, 0.0149, 0.0035, 0.0065, 0.0035, 0.018,
        );
        assert!(!physical(&bad));
        let p = nearest_physical(&bad);
        assert!(physical(&p), "{p}");
        let (eb, ep) = (bad.symmetric_eigen(), p.symmetric_eigen());
        for k in 0..3 {
            // Each of the fit's principal axes is still one of the projection's.
            let v = eb.eigenvectors.column(k);
            let pv = p * v;
            assert!((pv - v * v.dot(&pv)).norm() <= 1e-12, "axis {k}");
        }
        assert!(ep.eigenvalues.iter().all(|l| l.is_finite() && *l > 0.0));
        let good = Matrix3::new(0.024, 0.001, 0.0, 0.001, 0.020, 0.0, 0.0, 0.0, 0.041);
        assert!(physical(&good));
        assert!((nearest_physical(&good) - good).amax() <= 1e-12);
    }

    /// An inertia with no positive second moment (negative definite) gives zero, which the
    /// caller's check then refuses.
    #[test]
    fn no_positive_second_moment_gives_zero() {
        let p = nearest_physical(&(-Matrix3::identity()));
        assert_eq!(p, Matrix3::zeros());
    }
}
