//! The cascade realization behind `TransferFunction::state_space` (issue 10, item 3) realizes
//! F itself, whatever its poles and zeros: real, complex, repeated, at the origin, zeros in the
//! right half-plane, a feedthrough. Property: C(jωI − A)⁻¹B + D equals F(jω) from the
//! coefficients, relative 1e-8, at 7 frequencies around the poles (proptest over the
//! parameters; relative to max(|F|, 1e-6 of the peak) where a zero sits on the axis). Where the cascade cannot be built the canonical form is kept, so the property
//! holds either way; `cascade_is_used` checks that the designs do get the cascade.

use nalgebra::{Complex, DMatrix, DVector};
use observer_core::{transfer_function, ContinuousStateSpace, TransferFunction};
use proptest::prelude::*;

transfer_function! {
    /// Three real poles, no zero.
    RealPoles { a, b, c } = a * b * c / ((s + a) * (s + b) * (s + c));
    /// A triple pole (Aberth converges slowly on it).
    TriplePole { k } = k^3 / (s + k)^3;
    /// A resonance times a lag, with a zero in the right half-plane.
    Resonant { w, z, k, r } = w^2 * k * (r - s) / (r * (s^2 + 2 * z * w * s + w^2) * (s + k));
    /// Complex zeros (a notch) over four poles.
    Notch { w, k } = (s^2 + w^2) * k^2 / ((s^2 + w / 2 * s + w^2) * (s + k)^2);
    /// A band-pass: zeros at the origin.
    Band { a, b, c } = a * b * s^2 / ((s + a) * (s + b) * (s + c) * (s + a + b));
    /// Biproper: a feedthrough.
    #[biproper]
    Lead { a, b, c } = (s + a) * (s + b) * (s + c) / ((s + 2 * a) * (s + 3 * b) * (s + c / 2));
}

fn response<const N: usize>(ss: &ContinuousStateSpace<f64, N>, w: f64) -> Complex<f64> {
    let m = DMatrix::<Complex<f64>>::from_fn(N, N, |i, j| {
        let v = Complex::new(-ss.a[(i, j)], 0.0);
        if i == j {
            v + Complex::new(0.0, w)
        } else {
            v
        }
    });
    let b = DVector::<Complex<f64>>::from_fn(N, |i, _| Complex::new(ss.b[i], 0.0));
    let x = m.lu().solve(&b).expect("regular at jω");
    let mut y = Complex::new(ss.d, 0.0);
    for i in 0..N {
        y += x[i] * ss.c[(0, i)];
    }
    y
}

fn check<const N: usize>(
    f: &impl TransferFunction<f64, N>,
    scale: f64,
) -> Result<(), TestCaseError> {
    let ss = f.state_space();
    let grid: Vec<f64> = [-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0]
        .iter()
        .map(|x| scale * 10f64.powf(*x))
        .collect();
    let peak = grid
        .iter()
        .map(|&w| f.frequency_response(w).norm())
        .fold(0.0, f64::max);
    for &w in &grid {
        let want = f.frequency_response(w);
        let got = response(&ss, w);
        // Relative, with a floor of 1e-6 of the peak where F has a zero on the axis (the notch).
        let e = (got - want).norm() / want.norm().max(1e-6 * peak);
        prop_assert!(
            e.is_finite() && e <= 1e-8,
            "ω = {w}: {got} vs {want} ({e:e})"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn the_realization_is_f(
        a in 1.0f64..500.0, b in 1.0f64..500.0, c in 1.0f64..500.0,
        z in 0.05f64..0.9, r in 1.0f64..300.0,
    ) {
        check(&RealPoles::new(a, b, c), a)?;
        check(&TriplePole::new(a), a)?;
        check(&Resonant::new(a, z, b, r), a)?;
        check(&Notch::new(a, b), a)?;
        check(&Band::new(a, b, c), a)?;
        check(&Lead::new(a, b, c), a)?;
    }
}

transfer_function! {
    Butter6 { wc } = butterworth(6, wc);
}

/// A 6-pole Butterworth is realized as a cascade: A is block lower-triangular with 2×2
/// diagonal blocks (the canonical form has a full first row).
#[test]
fn cascade_is_used() {
    let ss = Butter6::new(122.5).state_space();
    for i in 0..6 {
        for j in 0..6 {
            if j > i + 1 || (j == i + 1 && i % 2 == 1) {
                assert_eq!(ss.a[(i, j)], 0.0, "A[{i}][{j}]");
            }
        }
    }
    let canonical = Butter6::new(122.5).companion_state_space();
    assert!(canonical.a[(0, 5)] != 0.0);
}
