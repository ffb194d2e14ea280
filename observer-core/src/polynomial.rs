//! Evaluation of real polynomials, in the coefficient layout the transfer functions use.

use nalgebra::Complex;

use crate::scalar::Scalar;

/// Evaluates `lead·x^N + c[0]·x^(N-1) + … + c[N-1]` at a complex point (Horner's rule).
pub fn eval_with_lead<T: Scalar, const N: usize>(lead: T, c: &[T; N], x: Complex<T>) -> Complex<T> {
    let mut acc = Complex::new(lead, T::zero());
    for &ci in c {
        acc = acc * x + Complex::new(ci, T::zero());
    }
    acc
}

/// Evaluates `c[0]·x^(N-1) + … + c[N-1]` at a complex point (Horner's rule).
pub fn eval<T: Scalar, const N: usize>(c: &[T; N], x: Complex<T>) -> Complex<T> {
    let mut acc = Complex::new(T::zero(), T::zero());
    for &ci in c {
        acc = acc * x + Complex::new(ci, T::zero());
    }
    acc
}

/// Routh–Hurwitz test: are all roots of `x^N + a[0]·x^(N-1) + … + a[N-1]` in the open left
/// half-plane? Works in place on two rows of the Routh array, so it needs no `N + 1` sized storage.
pub fn is_hurwitz<T: Scalar, const N: usize>(a: &[T; N]) -> bool {
    if N == 0 {
        return true;
    }
    if a.iter().any(|c| !c.is_finite() || *c <= T::zero()) {
        return false;
    }
    // Row r0 holds the coefficients of s^N, s^(N-2), ...; row r1 those of s^(N-1), s^(N-3), ...
    let mut r0 = [T::zero(); N];
    let mut r1 = [T::zero(); N];
    let coeff = |k: usize| if k == 0 { T::one() } else { a[k - 1] };
    let mut k = 0;
    while 2 * k <= N {
        r0[k] = coeff(2 * k);
        k += 1;
    }
    let mut k = 0;
    while 2 * k < N {
        r1[k] = coeff(2 * k + 1);
        k += 1;
    }
    // N rows after the first: the first column must stay positive.
    for _ in 0..N {
        let pivot = r1[0];
        if pivot <= T::zero() {
            return false;
        }
        let mut next = [T::zero(); N];
        for j in 0..N - 1 {
            next[j] = r0[j + 1] - r0[0] * r1[j + 1] / pivot;
        }
        // An all-zero row (roots on the imaginary axis) makes the next pivot zero: rejected.
        r0 = r1;
        r1 = next;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hurwitz_known_polynomials() {
        // (s+1)(s+2)(s+3) = s^3 + 6 s^2 + 11 s + 6: stable.
        assert!(is_hurwitz(&[6.0, 11.0, 6.0]));
        // s^3 + s^2 + s + 6: Routh gives 1 - 6 < 0, unstable.
        assert!(!is_hurwitz(&[1.0, 1.0, 6.0]));
        // s^2 + 1: roots on the imaginary axis.
        assert!(!is_hurwitz(&[0.0, 1.0]));
        // s + 3 stable, s - 3 not.
        assert!(is_hurwitz(&[3.0]));
        assert!(!is_hurwitz(&[-3.0]));
        // (s^2 + s + 1)(s^2 + 2 s + 5) = s^4 + 3 s^3 + 8 s^2 + 7 s + 5
        assert!(is_hurwitz(&[3.0, 8.0, 7.0, 5.0]));
        // (s+1)(s^2+1) = s^3 + s^2 + s + 1: a zero row in the Routh table.
        assert!(!is_hurwitz(&[1.0, 1.0, 1.0]));
    }
}
