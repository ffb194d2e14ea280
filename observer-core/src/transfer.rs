//! Rational transfer functions F(s) and the ḟ counterpart the observers need (Eq. 10, 20, 25).

use nalgebra::{Complex, SMatrix, SVector};

use crate::polynomial;
use crate::scalar::Scalar;
use crate::state_space::ContinuousStateSpace;

/// A proper rational transfer function of order `N`:
///
/// `F(s) = D + (b[0]·s^(N-1) + … + b[N-1]) / (s^N + a[0]·s^(N-1) + … + a[N-1])`,
///
/// with `a` = [`denominator`](Self::denominator), `b` = [`numerator`](Self::numerator) and
/// D = [`feedthrough`](Self::feedthrough). Types declared with
/// [`transfer_function!`](crate::transfer_function) implement it; the order is a const generic,
/// so a filter of the wrong order for a bank or an observer is a compile error.
pub trait TransferFunction<T: Scalar, const N: usize> {
    /// Denominator coefficients after the leading 1 (monic), descending powers of s.
    fn denominator(&self) -> [T; N];

    /// Numerator of the strictly proper part, descending powers of s, from s^(N-1).
    fn numerator(&self) -> [T; N];

    /// The direct feedthrough D = lim_{s→∞} F(s); zero for a strictly proper F.
    fn feedthrough(&self) -> T {
        T::zero()
    }

    /// f(0⁺) = lim_{s→∞} s·(F(s) − D): the initial value of the impulse response, the `f(0)` of
    /// Eq. 10 and 30. Zero when the relative degree is two or more.
    fn initial_value(&self) -> T {
        if N == 0 {
            T::zero()
        } else {
            self.numerator()[0]
        }
    }

    /// The realization filters are discretized from: for N ≤ 2 the controller canonical form
    /// ([`companion_state_space`](Self::companion_state_space), scipy's `tf2ss`); from N = 3 a
    /// cascade of first- and second-order sections built from the poles and zeros
    /// ([`realization`](crate::realization)), whose entries are of the size of the poles, where
    /// the canonical form carries the polynomial coefficients (up to ωc¹⁰ for ten poles): in f32
    /// it keeps every design up to 8 poles within 1e-5, the canonical form does not. The
    /// canonical form is kept if the cascade cannot be built to 1e-9.
    fn state_space(&self) -> ContinuousStateSpace<T, N> {
        if N <= 2 {
            return self.companion_state_space();
        }
        crate::realization::cascade(&self.denominator(), &self.numerator(), self.feedthrough())
            .unwrap_or_else(|| self.companion_state_space())
    }

    /// The controller canonical form of `scipy.signal.tf2ss`:
    /// A = [[−a₀, −a₁, …, −a_{N−1}], [1, 0, …], …, [0, …, 1, 0]], B = e₁, C = b, D.
    fn companion_state_space(&self) -> ContinuousStateSpace<T, N> {
        let den = self.denominator();
        let num = self.numerator();
        let mut a = SMatrix::<T, N, N>::zeros();
        for j in 0..N {
            a[(0, j)] = -den[j];
        }
        for i in 1..N {
            a[(i, i - 1)] = T::one();
        }
        let mut b = SVector::<T, N>::zeros();
        if N > 0 {
            b[0] = T::one();
        }
        ContinuousStateSpace {
            a,
            b,
            c: SMatrix::<T, 1, N>::from_row_slice(&num),
            d: self.feedthrough(),
        }
    }

    /// The observer canonical form, the transpose (dual) of
    /// [`companion_state_space`](Self::companion_state_space):
    /// the same transfer function by a different realization.
    fn observable_state_space(&self) -> ContinuousStateSpace<T, N> {
        let c = self.companion_state_space();
        ContinuousStateSpace {
            a: c.a.transpose(),
            b: c.c.transpose(),
            c: c.b.transpose(),
            d: c.d,
        }
    }

    /// F(jω), evaluated on the polynomials.
    fn frequency_response(&self, omega: T) -> Complex<T> {
        let s = Complex::new(T::zero(), omega);
        polynomial::eval(&self.numerator(), s)
            / polynomial::eval_with_lead(T::one(), &self.denominator(), s)
            + Complex::new(self.feedthrough(), T::zero())
    }

    /// F(0); infinite or NaN for a pole at s = 0.
    fn dc_gain(&self) -> T {
        if N == 0 {
            return self.feedthrough();
        }
        self.numerator()[N - 1] / self.denominator()[N - 1] + self.feedthrough()
    }

    /// All poles in the open left half-plane (Routh–Hurwitz on the denominator).
    fn is_stable(&self) -> bool {
        polynomial::is_hurwitz(&self.denominator())
    }
}

/// A strictly proper filter usable in a convolution-filtering observer: it knows its ḟ
/// counterpart, the transfer function of the time derivative of its impulse response,
///
/// L{ḟ}(s) = s·F(s) − f(0⁺)   (Eq. 10; Eq. 20 for the low-pass, Eq. 25 for the band-pass),
///
/// produced symbolically by [`transfer_function!`](crate::transfer_function). It has the same
/// denominator, so the same order.
pub trait ConvolutionFilter<T: Scalar, const N: usize>: TransferFunction<T, N> {
    /// The type of the ḟ counterpart.
    type Derivative: TransferFunction<T, N>;

    /// The ḟ counterpart with this filter's parameters.
    fn derivative(&self) -> Self::Derivative;
}
