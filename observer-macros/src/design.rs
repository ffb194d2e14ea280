//! Analog filter designs evaluated at compile time: the normalized low-pass prototypes of
//! Butterworth, Bessel (phase-normalized) and Chebyshev type I, as the coefficients of their
//! monic denominators, the same prototypes scipy.signal builds in `buttap`, `besselap(norm =
//! 'phase')` and `cheb1ap`.
//!
//! Every prototype is known in closed form, so no root finding is needed:
//! * Butterworth: a_k = ∏_{μ=1..k} cos((μ−1)γ) / sin(μγ), γ = π/(2n) (the classic product
//!   formula; all terms positive, so no cancellation);
//! * Bessel: the reverse Bessel polynomial θ_n(s) = Σ a_k s^k, a_k = (2n−k)! / (2^(n−k) k! (n−k)!)
//!   (exact integers), with s scaled by a_0^(1/n) so that the constant term is 1 — scipy's
//!   `norm='phase'` (the phase asymptotes meet at ω = 1);
//! * Chebyshev I: poles −sinh(μ + jθ_m), μ = asinh(1/ε)/n, ε = √(10^(rp/10) − 1),
//!   θ_m = π m/(2n) for m = −n+1, −n+3, …, n−1, multiplied as real quadratics (positive
//!   coefficients, no cancellation); the gain is ∏(−p), divided by √(1 + ε²) for even n.

/// The largest order the design functions accept.
pub const MAX_ORDER: usize = 10;

/// A prototype with cut-off 1 rad/s: F(p) = gain / Σ den[k] p^k, den ascending, den[n] = 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Prototype {
    pub gain: f64,
    pub den: Vec<f64>,
}

/// Butterworth prototype of order n (|F(j)| = 1/√2).
pub fn butterworth(n: usize) -> Prototype {
    let gamma = std::f64::consts::PI / (2.0 * n as f64);
    let mut den = vec![1.0; n + 1];
    // a_k = a_{k−1} · cos((k−1)γ) / sin(kγ); symmetric, a_k = a_{n−k}: use the smaller index.
    let mut a = 1.0;
    let mut half = vec![1.0; n + 1];
    for k in 1..=n {
        a *= ((k - 1) as f64 * gamma).cos() / (k as f64 * gamma).sin();
        half[k] = a;
    }
    for k in 0..=n {
        den[k] = half[k.min(n - k)];
    }
    Prototype { gain: 1.0, den }
}

/// Bessel prototype of order n, phase-normalized (scipy `besselap(n, norm='phase')`).
pub fn bessel(n: usize) -> Prototype {
    // a_k of the reverse Bessel polynomial, exact in f64 for n ≤ 10 (a_0 = 20!/(10!·2^10) < 2^53).
    let fact = |m: usize| (1..=m).fold(1u128, |acc, i| acc * i as u128);
    let a: Vec<f64> = (0..=n)
        .map(|k| (fact(2 * n - k) / (fact(k) * fact(n - k) * (1u128 << (n - k)))) as f64)
        .collect();
    // θ_n(α p)/a_0 with α = a_0^(1/n): coefficient a_k α^k / a_0 = a_k · a_0^(k/n − 1).
    let ln_a0 = a[0].ln();
    let den = (0..=n)
        .map(|k| {
            if k == 0 || k == n {
                1.0
            } else {
                a[k] * (ln_a0 * (k as f64 / n as f64 - 1.0)).exp()
            }
        })
        .collect();
    Prototype { gain: 1.0, den }
}

/// Chebyshev type I prototype of order n with passband ripple `rp_db` (scipy `cheb1ap`): the
/// ripple band ends at 1 rad/s.
pub fn chebyshev1(n: usize, rp_db: f64) -> Prototype {
    let eps = (10f64.powf(0.1 * rp_db) - 1.0).sqrt();
    let mu = (1.0 / eps).asinh() / n as f64;
    let mut den = vec![1.0];
    let mut gain = 1.0;
    let mul = |den: &[f64], f: &[f64]| {
        let mut out = vec![0.0; den.len() + f.len() - 1];
        for (i, a) in den.iter().enumerate() {
            for (j, b) in f.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        out
    };
    // Poles −sinh(μ + jθ) = −sinh μ cos θ − j cosh μ sin θ; the pairs ±θ are conjugate.
    for i in 0..n / 2 {
        let m = (n - 1 - 2 * i) as f64;
        let theta = std::f64::consts::PI * m / (2.0 * n as f64);
        let sigma = mu.sinh() * theta.cos();
        let omega = mu.cosh() * theta.sin();
        let r2 = sigma * sigma + omega * omega;
        den = mul(&den, &[r2, 2.0 * sigma, 1.0]);
        gain *= r2;
    }
    if n % 2 == 1 {
        let sigma = mu.sinh();
        den = mul(&den, &[sigma, 1.0]);
        gain *= sigma;
    } else {
        gain /= (1.0 + eps * eps).sqrt();
    }
    Prototype { gain, den }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-13 * b.abs().max(1.0)
    }

    /// Textbook values: s² + √2 s + 1, s³ + 2s² + 2s + 1 (Butterworth); 3/(s² + 3s + 3) scaled
    /// by √3 (Bessel 2, phase: s² + √3 s + 1).
    #[test]
    fn low_orders_match_the_textbook() {
        let b2 = butterworth(2);
        assert!(close(b2.den[1], 2f64.sqrt()) && close(b2.den[0], 1.0));
        let b3 = butterworth(3);
        assert!(b3
            .den
            .iter()
            .zip([1.0, 2.0, 2.0, 1.0])
            .all(|(a, b)| close(*a, b)));
        let be2 = bessel(2);
        assert!(close(be2.den[1], 3f64.sqrt()) && close(be2.den[0], 1.0));
        // Chebyshev n = 1: F = 1/ε / (s + 1/ε).
        let c1 = chebyshev1(1, 1.0);
        let eps = (10f64.powf(0.1) - 1.0).sqrt();
        assert!(close(c1.den[0], 1.0 / eps) && close(c1.gain, 1.0 / eps));
    }
}
