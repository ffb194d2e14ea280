//! Single-input single-output state-space realizations, continuous and discrete.

use nalgebra::{Complex, SMatrix, SVector};

use crate::matrix_exp;
use crate::polynomial;
use crate::scalar::Scalar;

/// A continuous SISO system ẋ = A x + B u, y = C x + D u of order `N`.
///
/// [`TransferFunction::companion_state_space`](crate::TransferFunction::companion_state_space)
/// builds the controller canonical form that `scipy.signal.tf2ss` returns, so matrices compare
/// element-wise with scipy; [`TransferFunction::state_space`](crate::TransferFunction::state_space)
/// is that form up to two poles and a cascade of sections from three.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousStateSpace<T: Scalar, const N: usize> {
    /// State matrix.
    pub a: SMatrix<T, N, N>,
    /// Input column.
    pub b: SVector<T, N>,
    /// Output row.
    pub c: SMatrix<T, 1, N>,
    /// Direct feedthrough.
    pub d: T,
}

impl<T: Scalar, const N: usize> ContinuousStateSpace<T, N> {
    /// The impulse response h(t) = C e^{At} B for t > 0 (the Dirac part D·δ(t) is left out).
    pub fn impulse_response(&self, t: T) -> T {
        (self.c * matrix_exp::expm(&(self.a * t)) * self.b)[0]
    }

    /// The step response C·t·φ₁(At)·B + D, valid for a singular A as well.
    pub fn step_response(&self, t: T) -> T {
        (self.c * matrix_exp::phi(&(self.a * t)).phi1 * self.b)[0] * t + self.d
    }

    /// H(jω) = C (jωI − A)⁻¹ B + D, through the characteristic polynomial of A.
    pub fn frequency_response(&self, omega: T) -> Complex<T> {
        let (lead, num, den) = ss_to_tf(&self.a, &self.b, &self.c, self.d);
        let s = Complex::new(T::zero(), omega);
        polynomial::eval_with_lead(lead, &num, s) / polynomial::eval_with_lead(T::one(), &den, s)
    }
}

/// How many samples [`DiscreteStateSpace::impulse_tail_peak`] follows at most (a filter at
/// 1 kHz with a pole at 0.05 Hz has decayed to 4 % by then).
pub const TAIL_SAMPLES: usize = 100_000;

/// A discrete SISO system `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]` at sample period `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteStateSpace<T: Scalar, const N: usize> {
    /// State matrix.
    pub a: SMatrix<T, N, N>,
    /// Input column.
    pub b: SVector<T, N>,
    /// Output row.
    pub c: SMatrix<T, 1, N>,
    /// Direct feedthrough.
    pub d: T,
    /// Sample period in seconds.
    pub dt: T,
    /// How the discrete state ξ relates to the continuous state x at a sample:
    /// ξ = `state_map`·x − `input_map`·u. Identity and zero for the zero-order hold; the
    /// first-order hold's state is shifted by its input (ξ = x − dt·φ₂(A dt)B·u) and Tustin's is
    /// (I − A dt/2)x − (dt/2)B·u. Used to start a filter from a known continuous state.
    pub state_map: SMatrix<T, N, N>,
    /// See [`state_map`](Self::state_map).
    pub input_map: SVector<T, N>,
}

/// A discrete transfer function in descending powers of z, `den` monic:
/// `H(z) = (num_lead·z^N + num[0]·z^(N-1) + … + num[N-1]) / (z^N + den[0]·z^(N-1) + … + den[N-1])`.
///
/// This is the layout of scipy's `cont2discrete` `num_z`, `den_z` with `den_z[0] = 1` dropped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteTransferFunction<T: Scalar, const N: usize> {
    /// Coefficient of z^N in the numerator (the direct feedthrough).
    pub num_lead: T,
    /// The other numerator coefficients.
    pub num: [T; N],
    /// Denominator coefficients after the leading 1.
    pub den: [T; N],
}

impl<T: Scalar, const N: usize> DiscreteStateSpace<T, N> {
    /// The transfer function (characteristic polynomials of A and A − BC, as scipy's `ss2tf`).
    pub fn transfer_function(&self) -> DiscreteTransferFunction<T, N> {
        let (num_lead, num, den) = ss_to_tf(&self.a, &self.b, &self.c, self.d);
        DiscreteTransferFunction { num_lead, num, den }
    }

    /// H(e^{jωdt}) = C (zI − A)⁻¹ B + D at z = e^{jωdt}, from the state space itself: the
    /// characteristic polynomials of a high-order filter at a short period have clustered roots
    /// near z = 1 and lose digits, the resolvent does not. NaN when z is a pole.
    pub fn frequency_response(&self, omega: T) -> Complex<T> {
        let z = Complex::new((omega * self.dt).cos(), (omega * self.dt).sin());
        resolvent(&self.a, &self.b, &self.c, self.d, z).unwrap_or_else(|| {
            let nan = T::zero() / T::zero();
            Complex::new(nan, nan)
        })
    }

    /// The state after a long constant input u: x = (I − A)⁻¹ B u, as a gain vector (u = 1).
    /// `None` when I − A is singular (a pole at z = 1, such as an integrator).
    pub fn steady_state_gain(&self) -> Option<SVector<T, N>> {
        let m = SMatrix::<T, N, N>::identity() - self.a;
        let g = m.try_inverse()? * self.b;
        g.iter().all(|v| v.is_finite()).then_some(g)
    }

    /// The largest |h\[m\]| of the impulse response after the sample of the pulse itself,
    /// m ≥ 1 (h\[m\] = C A^(m−1) B): how much a one-sample error in the input can move the
    /// output at any later sample. The response is followed until its state has decayed
    /// below 1e-12 of the peak, or for at most [`TAIL_SAMPLES`] samples; NaN for a design
    /// with a non-finite entry.
    pub fn impulse_tail_peak(&self) -> T {
        let mut x = self.b;
        let mut peak = T::zero();
        let c_size = self.c.iter().fold(T::zero(), |s, v| s + v.abs());
        for m in 0..TAIL_SAMPLES {
            let h = (self.c * x)[0];
            if !h.is_finite() {
                return T::zero() / T::zero();
            }
            peak = peak.max(h.abs());
            let size = x.iter().fold(T::zero(), |s, v| s + v.abs()) * c_size;
            if m > 4 * N && size <= T::of_f64(1e-12) * peak {
                break;
            }
            x = self.a * x;
        }
        peak
    }

    /// Converts the matrices to another scalar type (e.g. designed in f64, run in f32).
    pub fn cast<U: Scalar>(&self) -> DiscreteStateSpace<U, N> {
        let f = |v: T| U::of_f64(v.as_f64());
        DiscreteStateSpace {
            a: self.a.map(f),
            b: self.b.map(f),
            c: self.c.map(f),
            d: f(self.d),
            dt: f(self.dt),
            state_map: self.state_map.map(f),
            input_map: self.input_map.map(f),
        }
    }
}

/// Characteristic polynomial of `a` in descending powers without the leading 1
/// (Faddeev–LeVerrier: exact in exact arithmetic, well behaved for the small orders filters have).
pub fn characteristic_polynomial<T: Scalar, const N: usize>(a: &SMatrix<T, N, N>) -> [T; N] {
    let mut out = [T::zero(); N];
    let id = SMatrix::<T, N, N>::identity();
    let mut m = SMatrix::<T, N, N>::zeros();
    let mut c_prev = T::one();
    for k in 1..=N {
        m = a * m + id * c_prev;
        let am = a * m;
        let ck = -am.trace() / T::of_f64(k as f64);
        out[k - 1] = ck;
        c_prev = ck;
    }
    out
}

/// (num_lead, num, den) of C (zI − A)⁻¹ B + D: num = det(zI − A + BC) + (D − 1)·det(zI − A).
fn ss_to_tf<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    b: &SVector<T, N>,
    c: &SMatrix<T, 1, N>,
    d: T,
) -> (T, [T; N], [T; N]) {
    let den = characteristic_polynomial(a);
    let p = characteristic_polynomial(&(a - b * c));
    let mut num = [T::zero(); N];
    for i in 0..N {
        num[i] = p[i] + (d - T::one()) * den[i];
    }
    (d, num, den)
}

/// C (sI − A)⁻¹ B + D at a complex point; `None` when s is an eigenvalue of A.
pub(crate) fn resolvent<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    b: &SVector<T, N>,
    c: &SMatrix<T, 1, N>,
    d: T,
    s: Complex<T>,
) -> Option<Complex<T>> {
    let mut m = SMatrix::<Complex<T>, N, N>::from_fn(|i, j| {
        let v = Complex::new(-a[(i, j)], T::zero());
        if i == j {
            v + s
        } else {
            v
        }
    });
    let mut x = SVector::<Complex<T>, N>::from_fn(|i, _| Complex::new(b[i], T::zero()));
    if !solve_in_place(&mut m, &mut x) {
        return None;
    }
    let mut y = Complex::new(d, T::zero());
    for i in 0..N {
        y += x[i] * c[(0, i)];
    }
    Some(y)
}

/// Solves m·x = rhs in place by Gaussian elimination with partial pivoting (no allocation, no
/// const-generic bounds beyond N); false when m is singular.
fn solve_in_place<T: Scalar, const N: usize>(
    m: &mut SMatrix<Complex<T>, N, N>,
    rhs: &mut SVector<Complex<T>, N>,
) -> bool {
    // |re| + |im|: a pivot size without the square root.
    let size = |c: Complex<T>| c.re.abs() + c.im.abs();
    for col in 0..N {
        let mut pivot = col;
        for r in col + 1..N {
            if size(m[(r, col)]) > size(m[(pivot, col)]) {
                pivot = r;
            }
        }
        let p = m[(pivot, col)];
        if size(p) == T::zero() || !size(p).is_finite() {
            return false;
        }
        if pivot != col {
            m.swap_rows(pivot, col);
            rhs.swap_rows(pivot, col);
        }
        for r in col + 1..N {
            let f = m[(r, col)] / p;
            for c in col..N {
                let v = m[(col, c)];
                m[(r, c)] -= f * v;
            }
            let v = rhs[col];
            rhs[r] -= f * v;
        }
    }
    for col in (0..N).rev() {
        let mut acc = rhs[col];
        for c in col + 1..N {
            acc -= m[(col, c)] * rhs[c];
        }
        rhs[col] = acc / m[(col, col)];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn characteristic_polynomial_of_companion() {
        // Companion matrix of s^3 + 6 s^2 + 11 s + 6 returns those coefficients (exact integers).
        let a = Matrix3::new(-6.0, -11.0, -6.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        assert_eq!(characteristic_polynomial(&a), [6.0, 11.0, 6.0]);
    }
}
