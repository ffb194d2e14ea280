//! The matrix exponential and its companions φ₁, φ₂, by scaling and squaring of a Taylor series.
//!
//! φ₀(X) = e^X, φ₁(X) = Σ Xʲ/(j+1)!, φ₂(X) = Σ Xʲ/(j+2)!. With X = A·dt they give every hold
//! discretization exactly: the zero-order hold input matrix is dt·φ₁(A dt)·B and the first-order
//! hold needs dt·φ₂(A dt)·B (the blocks of scipy's augmented-matrix `expm`). Computing them
//! together needs no `N + m` sized augmented matrix, which stable Rust could not size generically.

use nalgebra::SMatrix;

use crate::scalar::Scalar;

/// φ₀, φ₁ and φ₂ of one matrix, computed together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phi<T: Scalar, const N: usize> {
    /// e^X.
    pub exp: SMatrix<T, N, N>,
    /// φ₁(X) = Σ Xʲ/(j+1)! (equals X⁻¹(e^X − I) when X is invertible).
    pub phi1: SMatrix<T, N, N>,
    /// φ₂(X) = Σ Xʲ/(j+2)! (equals X⁻²(e^X − I − X) when X is invertible).
    pub phi2: SMatrix<T, N, N>,
}

/// Terms of the Taylor series after scaling ‖X‖₁ ≤ ½: the remainder is below 0.5¹⁸/18! ≈ 6e-22.
const TAYLOR_TERMS: usize = 18;

/// Computes e^X, φ₁(X), φ₂(X).
///
/// X is scaled by 2⁻ˢ until its 1-norm is at most ½, the three series are summed, and the
/// doubling identities e^{2Y} = (e^Y)², φ₁(2Y) = ½(e^Y + I)φ₁(Y), φ₂(2Y) = ¼(e^Y φ₂(Y) + φ₁(Y) + φ₂(Y))
/// undo the scaling. A non-finite X gives non-finite results (never a panic or an endless loop).
pub fn phi<T: Scalar, const N: usize>(x: &SMatrix<T, N, N>) -> Phi<T, N> {
    // Companion matrices of high-order filters have entries spread over many decades; balancing
    // (a diagonal similarity D⁻¹XD, exact in floating point with powers of two) shrinks the norm,
    // hence the number of squarings and the rounding they amplify. φₖ(X) = D φₖ(D⁻¹XD) D⁻¹.
    let (balanced, d) = balance(x);
    let p = phi_unbalanced(&balanced);
    let undo = |m: SMatrix<T, N, N>| SMatrix::<T, N, N>::from_fn(|i, j| m[(i, j)] * d[i] / d[j]);
    Phi {
        exp: undo(p.exp),
        phi1: undo(p.phi1),
        phi2: undo(p.phi2),
    }
}

/// Parlett–Reinsch balancing with powers of two: returns D⁻¹XD and the diagonal of D.
fn balance<T: Scalar, const N: usize>(x: &SMatrix<T, N, N>) -> (SMatrix<T, N, N>, [T; N]) {
    let mut b = *x;
    let mut d = [T::one(); N];
    let two = T::of_f64(2.0);
    if b.iter().any(|v| !v.is_finite()) {
        return (b, d);
    }
    // Each pass either changes a scale by a factor of at least two or ends the loop; 64 passes
    // bound the work for any finite input.
    for _ in 0..64 {
        let mut converged = true;
        for i in 0..N {
            let mut c = T::zero();
            let mut r = T::zero();
            for j in 0..N {
                if j != i {
                    c += b[(j, i)].abs();
                    r += b[(i, j)].abs();
                }
            }
            if c == T::zero() || r == T::zero() {
                continue;
            }
            let total = c + r;
            let mut f = T::one();
            let (mut cc, mut rr) = (c, r);
            while cc < rr / two {
                cc *= two;
                rr /= two;
                f *= two;
            }
            while cc >= rr * two {
                cc /= two;
                rr *= two;
                f /= two;
            }
            if cc + rr < T::of_f64(0.95) * total {
                converged = false;
                d[i] *= f;
                for j in 0..N {
                    b[(j, i)] *= f;
                    b[(i, j)] /= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    (b, d)
}

fn phi_unbalanced<T: Scalar, const N: usize>(x: &SMatrix<T, N, N>) -> Phi<T, N> {
    let norm = one_norm(x);
    let half = T::of_f64(0.5);
    let mut squarings = 0u32;
    let mut scale = T::one();
    // At most 1100 halvings reach any finite f64 norm; a NaN norm stops at once.
    while norm * scale > half && squarings < 1100 {
        scale *= half;
        squarings += 1;
    }
    let y = x * scale;
    let id = SMatrix::<T, N, N>::identity();
    let mut term = id;
    let mut exp = id;
    let mut phi1 = id;
    let mut phi2 = id * half;
    for j in 1..=TAYLOR_TERMS {
        let jf = T::of_f64(j as f64);
        term = term * y / jf;
        exp += term;
        phi1 += term / (jf + T::one());
        phi2 += term / ((jf + T::one()) * (jf + T::of_f64(2.0)));
    }
    let quarter = T::of_f64(0.25);
    for _ in 0..squarings {
        let next_phi2 = (exp * phi2 + phi1 + phi2) * quarter;
        let next_phi1 = (exp + id) * phi1 * half;
        exp = exp * exp;
        phi1 = next_phi1;
        phi2 = next_phi2;
    }
    Phi { exp, phi1, phi2 }
}

/// The matrix exponential e^X.
pub fn expm<T: Scalar, const N: usize>(x: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    phi(x).exp
}

fn one_norm<T: Scalar, const N: usize>(x: &SMatrix<T, N, N>) -> T {
    let mut best = T::zero();
    for col in x.column_iter() {
        let s = col.iter().fold(T::zero(), |acc, v| acc + v.abs());
        if !(s <= best) {
            best = s;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    /// Scalar closed forms: e^x, (e^x − 1)/x, (e^x − 1 − x)/x², relative 1e-12 (each of the
    /// s squarings can double the relative rounding error: 2⁹·ε ≈ 6e-14 for |x| = 200).
    #[test]
    fn scalar_closed_forms() {
        for &x in &[-200.0_f64, -30.0, -1.5, -0.01, 0.3, 2.0, 10.0] {
            let p = phi(&SMatrix::<f64, 1, 1>::new(x));
            let e = x.exp();
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(rel(p.exp[0], e) < 1e-12, "exp({x}): {}", rel(p.exp[0], e));
            assert!(rel(p.phi1[0], (e - 1.0) / x) < 1e-12, "phi1({x})");
            // The closed form of φ₂ cancels badly for small |x|; its series is the reference there.
            let phi2_ref = if x.abs() < 0.02 {
                [2.0, 6.0, 24.0, 120.0, 720.0, 5040.0]
                    .iter()
                    .enumerate()
                    .map(|(j, f)| x.powi(j as i32) / f)
                    .sum()
            } else {
                (e - 1.0 - x) / (x * x)
            };
            assert!(rel(p.phi2[0], phi2_ref) < 1e-11, "phi2({x})");
        }
    }

    /// A rotation generator: e^{[[0, -w], [w, 0]]} = [[cos w, -sin w], [sin w, cos w]], abs 1e-13.
    #[test]
    fn rotation_generator() {
        let w = 7.3_f64;
        let e = expm(&Matrix2::new(0.0, -w, w, 0.0));
        let r = Matrix2::new(w.cos(), -w.sin(), w.sin(), w.cos());
        assert!((e - r).abs().max() < 1e-13);
    }

    #[test]
    fn non_finite_input_terminates() {
        let p = phi(&Matrix2::new(f64::NAN, 0.0, 0.0, 1.0));
        assert!(!p.exp[0].is_finite());
        let p = phi(&Matrix2::new(f64::INFINITY, 0.0, 0.0, 1.0));
        assert!(!p.exp.iter().all(|v| v.is_finite()));
    }
}
