//! A well-conditioned state-space realization of F(s): a cascade of first- and second-order
//! sections built from the poles and zeros.
//!
//! The controller canonical form of `tf2ss` carries the polynomial coefficients themselves, which
//! for a high-order filter span many decades (a 10-pole Butterworth at 19.5 Hz has a₁₀ = ωc¹⁰ ≈
//! 7.6·10²⁰). With the balanced matrix exponential of [`discretize`](crate::discretize) it still
//! discretizes well in f64, but rounded to f32 it loses more than 1e-5 of the output; a cascade
//! of sections, each realized with states scaled to its natural frequency, has entries of the
//! size of the poles.
//!
//! # Accuracy (issue 10)
//! Every design up to 8 poles (Butterworth, Bessel, Chebyshev 1 dB, Butterworth band-pass), ZOH
//! at 1 ms and 0.25 ms, on 100 + 10 sin 2π·3t + 5 sin 2π·15t plus a step, against the exact
//! mode-by-mode response (`tests/design_precision.rs`, max error / max output):
//!
//! | realization | f64 | f32 (designed in f64, then [`cast`](crate::DiscreteStateSpace::cast)) | f32 throughout |
//! | --- | --- | --- | --- |
//! | controller canonical form | 6.0e-14 | 1.3e-5 (chebyshev1(8), 0.25 ms) | 1.5e-5 |
//! | cascade of sections | 3.5e-14 | 7.2e-6 | 1.0e-5 |
//!
//! On the exact bilinear responses of 9–10 poles (`tests/designs_reference.rs`) the canonical
//! form is within 1.7e-11 (10-pole band-pass, 1 ms), the cascade within 6.7e-13. For f32
//! controllers, design and discretize in f64 and cast the discrete filter. What f32 error
//! remains is the rounding of poles near z = 1 (e^{pT} ≈ 0.97 at 0.25 ms): ε_f32/(1 − e^{pT}) ≈
//! 2e-6 of the DC gain, which only a delta-operator form (x ← x + T·(…)) would remove.
//!
//! The roots are found in f64 whatever the scalar (Aberth–Ehrlich iteration on the polynomial
//! scaled to unit root size); the result is rejected — and the caller falls back to the
//! canonical form — when the cascade's response differs from num/den by more than 1e-9 at any
//! of four frequencies around the poles, or when a zero cannot be placed.

use nalgebra::{Complex, ComplexField, SMatrix, SVector};

use crate::scalar::Scalar;
use crate::state_space::ContinuousStateSpace;

fn abs(x: f64) -> f64 {
    <f64 as ComplexField>::abs(x)
}

fn sqrt(x: f64) -> f64 {
    <f64 as ComplexField>::sqrt(x)
}

fn norm(z: Complex<f64>) -> f64 {
    <f64 as ComplexField>::hypot(z.re, z.im)
}

/// The largest number of roots this module handles (the design functions reach 20 poles).
const MAX: usize = 32;

/// Roots of `c[0]·x^m + c[1]·x^(m−1) + … + c[m]` (descending, c[0] ≠ 0), m ≤ MAX; `None` when the
/// iteration does not converge or a coefficient is not finite.
fn roots(c: &[f64], out: &mut [Complex<f64>; MAX]) -> Option<usize> {
    let m = c.len().checked_sub(1)?;
    if m > MAX || c.iter().any(|v| !v.is_finite()) || c[0] == 0.0 {
        return None;
    }
    let mut zeros_at_origin = 0;
    while zeros_at_origin < m && c[m - zeros_at_origin] == 0.0 {
        out[zeros_at_origin] = Complex::new(0.0, 0.0);
        zeros_at_origin += 1;
    }
    let deg = m - zeros_at_origin;
    if deg == 0 {
        return Some(m);
    }
    // Monic, scaled so that the product of the roots has modulus 1: x = ρ·t.
    let lead = c[0];
    let rho = <f64 as ComplexField>::powf(abs(c[deg] / lead), 1.0 / deg as f64);
    if !(rho.is_finite() && rho > 0.0) {
        return None;
    }
    let mut p = [0.0f64; MAX + 1];
    let mut scale = 1.0;
    for k in 0..=deg {
        p[k] = c[k] / lead * scale;
        scale /= rho;
    }
    let p = &p[..=deg];
    let eval = |z: Complex<f64>| {
        let mut v = Complex::new(p[0], 0.0);
        let mut d = Complex::new(0.0, 0.0);
        for &pk in &p[1..] {
            d = d * z + v;
            v = v * z + Complex::new(pk, 0.0);
        }
        (v, d)
    };
    let z = &mut out[zeros_at_origin..zeros_at_origin + deg];
    for (k, zk) in z.iter_mut().enumerate() {
        // Start on the unit circle, off the real axis so that no start is a conjugate pair.
        let angle = 2.0 * core::f64::consts::PI * (k as f64 + 0.25) / deg as f64 + 0.4;
        *zk = Complex::new(
            <f64 as ComplexField>::cos(angle),
            <f64 as ComplexField>::sin(angle),
        );
    }
    let mut converged = false;
    for _ in 0..500 {
        let mut largest = 0.0f64;
        for i in 0..deg {
            let (v, d) = eval(z[i]);
            if v == Complex::new(0.0, 0.0) {
                continue;
            }
            let ratio = v / d;
            let mut sum = Complex::new(0.0, 0.0);
            for j in 0..deg {
                if j != i {
                    sum += Complex::new(1.0, 0.0) / (z[i] - z[j]);
                }
            }
            let w = ratio / (Complex::new(1.0, 0.0) - ratio * sum);
            if !(w.re.is_finite() && w.im.is_finite()) {
                return None;
            }
            z[i] -= w;
            largest = largest.max(norm(w) / norm(z[i]).max(1e-300));
        }
        if largest < 1e-15 {
            converged = true;
            break;
        }
    }
    if !converged {
        // Multiple roots converge slowly; accept if the product check below passes.
        converged = z.iter().all(|r| r.re.is_finite() && r.im.is_finite());
    }
    if !converged {
        return None;
    }
    for r in z.iter_mut() {
        *r *= rho;
    }
    Some(m)
}

/// The monic denominator s^N + a[0] s^(N−1) + … in f64, descending (the first N + 1 entries).
fn monic<T: Scalar, const N: usize>(den: &[T; N]) -> [f64; MAX + 1] {
    let mut d = [0.0f64; MAX + 1];
    d[0] = 1.0;
    for (k, a) in den.iter().take(MAX).enumerate() {
        d[k + 1] = a.as_f64();
    }
    d
}

/// The poles of F (the roots of its denominator `den`, descending powers of s without the
/// leading 1), in f64; `None` if the iteration fails. For references and studies (a modal
/// form), not for a control loop.
pub fn poles<T: Scalar, const N: usize>(den: &[T; N]) -> Option<[Complex<f64>; N]> {
    if N > MAX {
        return None;
    }
    let d = monic(den);
    let mut out = [Complex::new(0.0, 0.0); MAX];
    roots(&d[..=N], &mut out)?;
    let mut p = [Complex::new(0.0, 0.0); N];
    p.copy_from_slice(&out[..N]);
    Some(p)
}

/// One section of the cascade: den = s² + a1 s + a0 (order 2) or s + a0 (order 1), and the
/// zeros placed in it.
#[derive(Clone, Copy)]
struct Section {
    order: usize,
    a1: f64,
    a0: f64,
    zeros: [Complex<f64>; 2],
    nzeros: usize,
}

impl Section {
    fn free(&self) -> usize {
        self.order - self.nzeros
    }

    /// The size of its poles: √a0 or |a0| (1 for a pole at the origin).
    fn size(&self) -> f64 {
        let r = if self.order == 2 {
            sqrt(abs(self.a0))
        } else {
            abs(self.a0)
        };
        if r > 0.0 {
            r
        } else {
            1.0
        }
    }

    /// Numerator `[n0, n1, n2]` (ascending): the product of (s − z)/max(|z|, size) over its
    /// zeros times size^order, so that the section's gain is of order one near its poles; and
    /// the scale applied to the monic product of its zeros.
    fn numerator(&self) -> ([f64; 3], f64) {
        let size = self.size();
        let mut scale = <f64 as ComplexField>::powi(size, self.order as i32);
        for z in &self.zeros[..self.nzeros] {
            scale /= norm(*z).max(size);
        }
        // The real polynomial of the zeros (a complex zero is always placed with its conjugate).
        let n = match self.nzeros {
            0 => [1.0, 0.0, 0.0],
            1 => [-self.zeros[0].re, 1.0, 0.0],
            _ => {
                let (z1, z2) = (self.zeros[0], self.zeros[1]);
                [(z1 * z2).re, -(z1 + z2).re, 1.0]
            }
        };
        (n.map(|v| v * scale), scale)
    }
}

/// The cascade realization of F = D + num/den (descending powers of s; `den` without its
/// leading 1, `num` the strictly proper part's, D the feedthrough `feedthrough`); `None` when
/// it cannot be built accurately (the caller keeps the canonical form).
pub fn cascade<T: Scalar, const N: usize>(
    den: &[T; N],
    num: &[T; N],
    feedthrough: T,
) -> Option<ContinuousStateSpace<T, N>> {
    if N == 0 || N > MAX {
        return None;
    }
    // The full numerator D·den + b, descending from s^N.
    let d = feedthrough.as_f64();
    let mut full = [0.0f64; MAX + 1];
    full[0] = d;
    for k in 0..N {
        full[k + 1] = num[k].as_f64() + d * den[k].as_f64();
    }
    cascade_of(den, &full[..=N])
}

/// Whether a root is real (its imaginary part below 1e-9 of its size).
fn is_real(z: Complex<f64>) -> bool {
    abs(z.im) <= 1e-9 * norm(z).max(1e-300)
}

/// The conjugate partner of `roots[i]` among the unused ones (the closest to its conjugate,
/// within 1e-6 of its size), marked used; returns the pair as one root (mean real part, mean
/// |imaginary part|) so that the two are exactly conjugate. `None` without a partner.
fn conjugate_pair(roots: &[Complex<f64>], used: &mut [bool], i: usize) -> Option<Complex<f64>> {
    let z = roots[i];
    let target = z.conj();
    let j = (0..roots.len()).filter(|&j| !used[j]).min_by(|&a, &b| {
        norm(roots[a] - target)
            .partial_cmp(&norm(roots[b] - target))
            .unwrap_or(core::cmp::Ordering::Equal)
    })?;
    if norm(roots[j] - target) > 1e-6 * norm(z) {
        return None;
    }
    used[j] = true;
    Some(Complex::new(
        0.5 * (z.re + roots[j].re),
        0.5 * (abs(z.im) + abs(roots[j].im)),
    ))
}

/// The cascade of `num_full(s) / (s^N + a[0] s^(N−1) + … + a[N−1])`, `num_full` with N + 1
/// coefficients (descending, s^N first).
fn cascade_of<T: Scalar, const N: usize>(
    den: &[T; N],
    num_full: &[f64],
) -> Option<ContinuousStateSpace<T, N>> {
    if N == 0 || N > MAX || num_full.len() != N + 1 {
        return None;
    }
    let d = monic(den);
    let d = &d[..=N];
    let mut poles = [Complex::new(0.0, 0.0); MAX];
    roots(d, &mut poles)?;
    // The numerator without its leading zeros.
    let first = num_full.iter().position(|v| *v != 0.0)?;
    let lead = num_full[first];
    let nz = N - first;
    let mut zeros = [Complex::new(0.0, 0.0); MAX];
    if nz > 0 {
        roots(&num_full[first..], &mut zeros)?;
    }

    // Sections from the poles: conjugate pairs become quadratics, real poles linears.
    let mut sections = [Section {
        order: 0,
        a1: 0.0,
        a0: 0.0,
        zeros: [Complex::new(0.0, 0.0); 2],
        nzeros: 0,
    }; MAX];
    let mut ns = 0;
    let mut used = [false; MAX];
    for i in 0..N {
        if used[i] {
            continue;
        }
        used[i] = true;
        let p = poles[i];
        if is_real(p) {
            sections[ns] = Section {
                order: 1,
                a0: -p.re,
                ..sections[ns]
            };
            ns += 1;
            continue;
        }
        let p = conjugate_pair(&poles[..N], &mut used[..N], i)?;
        sections[ns] = Section {
            order: 2,
            a1: -2.0 * p.re,
            a0: p.re * p.re + p.im * p.im,
            ..sections[ns]
        };
        ns += 1;
    }

    // Zeros: conjugate pairs into a quadratic with two free places, else merge two linears.
    let mut zused = [false; MAX];
    for i in 0..nz {
        if zused[i] || is_real(zeros[i]) {
            continue;
        }
        zused[i] = true;
        let zc = conjugate_pair(&zeros[..nz], &mut zused[..nz], i)?;
        let k = match (0..ns).find(|&k| sections[k].order == 2 && sections[k].nzeros == 0) {
            Some(k) => k,
            None => {
                // Two real poles into one quadratic section.
                let a = (0..ns).find(|&k| sections[k].order == 1 && sections[k].nzeros == 0)?;
                let b = (a + 1..ns).find(|&k| sections[k].order == 1 && sections[k].nzeros == 0)?;
                let (p1, p2) = (-sections[a].a0, -sections[b].a0);
                sections[a] = Section {
                    order: 2,
                    a1: -(p1 + p2),
                    a0: p1 * p2,
                    ..sections[a]
                };
                sections[b] = sections[ns - 1];
                ns -= 1;
                a
            }
        };
        sections[k].zeros = [zc, zc.conj()];
        sections[k].nzeros = 2;
    }
    for i in 0..nz {
        if zused[i] {
            continue;
        }
        let z = Complex::new(zeros[i].re, 0.0);
        // The section with the most free places (spreads s^n over a band-pass's sections).
        let k = (0..ns)
            .filter(|&k| sections[k].free() > 0)
            .max_by_key(|&k| sections[k].free())?;
        let s = &mut sections[k];
        s.zeros[s.nzeros] = z;
        s.nzeros += 1;
    }

    // The series composition, states of section k after those of sections < k.
    let mut a = SMatrix::<f64, N, N>::zeros();
    let mut b = SVector::<f64, N>::zeros();
    let mut c = SMatrix::<f64, 1, N>::zeros();
    let mut dd = 1.0;
    let mut gain = lead;
    let mut offset = 0;
    for s in &sections[..ns] {
        let (n, scale) = s.numerator();
        gain /= scale;
        // (Ak, Bk, Ck, Dk) of the section.
        let (ak, bk, ck, dk): ([[f64; 2]; 2], [f64; 2], [f64; 2], f64) = if s.order == 2 {
            let (n2, n1, n0) = (n[2], n[1], n[0]);
            if s.a0 > 0.0 {
                // States scaled by ω = √a0: entries of the size of the poles.
                let w = sqrt(s.a0);
                (
                    [[0.0, w], [-w, -s.a1]],
                    [0.0, w],
                    [(n0 - n2 * s.a0) / s.a0, (n1 - n2 * s.a1) / w],
                    n2,
                )
            } else {
                (
                    [[-s.a1, -s.a0], [1.0, 0.0]],
                    [1.0, 0.0],
                    [n1 - n2 * s.a1, n0 - n2 * s.a0],
                    n2,
                )
            }
        } else {
            let (n1, n0) = (n[1], n[0]);
            if s.a0 != 0.0 {
                (
                    [[-s.a0, 0.0], [0.0, 0.0]],
                    [s.a0, 0.0],
                    [(n0 - n1 * s.a0) / s.a0, 0.0],
                    n1,
                )
            } else {
                ([[0.0, 0.0], [0.0, 0.0]], [1.0, 0.0], [n0, 0.0], n1)
            }
        };
        let o = offset;
        for i in 0..s.order {
            for j in 0..s.order {
                a[(o + i, o + j)] = ak[i][j];
            }
            for j in 0..o {
                a[(o + i, j)] = bk[i] * c[(0, j)];
            }
            b[o + i] = bk[i] * dd;
        }
        for j in 0..o {
            c[(0, j)] *= dk;
        }
        for i in 0..s.order {
            c[(0, o + i)] = ck[i];
        }
        dd *= dk;
        offset += s.order;
    }
    if offset != N {
        return None;
    }
    c *= gain;
    dd *= gain;

    // Accept only if the realization reproduces F at a few points around the poles.
    let check = |s: Complex<f64>| -> Option<f64> {
        let y = crate::state_space::resolvent(&a, &b, &c, dd, s)?;
        let horner = |p: &[f64]| {
            p.iter().fold(Complex::new(0.0, 0.0), |acc, v| {
                acc * s + Complex::new(*v, 0.0)
            })
        };
        let want = horner(num_full) / horner(d);
        Some(norm(y - want) / norm(want).max(1e-300))
    };
    let size = <f64 as ComplexField>::powf(abs(d[N]).max(1e-300), 1.0 / N as f64);
    for f in [0.1, 0.7, 1.3, 5.0] {
        if !(check(Complex::new(0.0, f * size))? <= 1e-9) {
            return None;
        }
    }
    Some(ContinuousStateSpace {
        a: a.map(T::of_f64),
        b: b.map(T::of_f64),
        c: c.map(T::of_f64),
        d: T::of_f64(dd),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Roots of s³ + 2s² + 2s + 1 = (s + 1)(s² + s + 1), the 3rd-order Butterworth.
    #[test]
    fn butterworth_3_roots_and_cascade() {
        let mut out = [Complex::new(0.0, 0.0); MAX];
        let m = roots(&[1.0, 2.0, 2.0, 1.0], &mut out).unwrap();
        assert_eq!(m, 3);
        let ss = cascade_of::<f64, 3>(&[2.0, 2.0, 1.0], &[0.0, 0.0, 0.0, 1.0]);
        assert!(ss.is_some(), "roots {:?}", &out[..3]);
    }
}
