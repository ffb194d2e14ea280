//! Issue 10, item 2: the properties the design functions must have, whatever their parameters
//! (proptest over the cut-offs), from the definitions of the designs:
//! * Butterworth: |F(jωc)| = 1/√2 at every order (maximally flat, −3 dB at ωc), 1e-12;
//! * Chebyshev I: 10^(−rp/20) ≤ |F(jω)| ≤ 1 on [0, ωc], = 10^(−rp/20) at ωc, below it after
//!   (the definition of the ripple band), 1e-12;
//! * a design equals the product of its sections (the Butterworth factorization into
//!   s² + 2 sin((2k−1)π/(2n)) ωc s + ωc², and a design used as a factor), 1e-12;
//! * the band-pass equals the low-pass prototype under p = (s² + w1·w2)/((w2 − w1)·s), 1e-11.

use nalgebra::Complex;
use observer_core::{polynomial, transfer_function, TransferFunction};
use proptest::prelude::*;

transfer_function! {
    Butter1 { wc } = butterworth(1, wc);
    Butter2 { wc } = butterworth(2, wc);
    Butter3 { wc } = butterworth(3, wc);
    Butter4 { wc } = butterworth(4, wc);
    Butter5 { wc } = butterworth(5, wc);
    Butter6 { wc } = butterworth(6, wc);
    Butter7 { wc } = butterworth(7, wc);
    Butter8 { wc } = butterworth(8, wc);
    Butter9 { wc } = butterworth(9, wc);
    Butter10 { wc } = butterworth(10, wc);
    Cheby3R05 { wc } = chebyshev1(3, 0.5, wc);
    Cheby4R1 { wc } = chebyshev1(4, 1, wc);
    Cheby7R3 { wc } = chebyshev1(7, 3, wc);
    Cheby10R01 { wc } = chebyshev1(10, 0.1, wc);

    /// 2 sin(π/8) = √(2 − √2), 2 sin(3π/8) = √(2 + √2).
    Butter4Sections { wc } = wc^4
        / ((s^2 + sqrt(2 - sqrt(2)) * wc * s + wc^2) * (s^2 + sqrt(2 + sqrt(2)) * wc * s + wc^2));
    /// The real pole and 2 sin(π/10), 2 sin(3π/10) = (√5 ∓ 1)/2.
    Butter5Sections { wc } = wc^5
        / ((s + wc) * (s^2 + (sqrt(5) - 1) / 2 * wc * s + wc^2)
           * (s^2 + (sqrt(5) + 1) / 2 * wc * s + wc^2));
    /// A design as a factor, as the issue writes it.
    ButterTimesHighPass { wc, k } = butterworth(2, wc) * s / (s + k);
    BesselSquared { wc } = bessel(3, wc) * bessel(3, wc);
    Bessel3 { wc } = bessel(3, wc);
    #[biproper]
    HighPass { k } = s / (s + k);

    ButterBp1 { w1, w2 } = butterworth_bandpass(1, w1, w2);
    ButterBp3 { w1, w2 } = butterworth_bandpass(3, w1, w2);
    ButterBp5 { w1, w2 } = butterworth_bandpass(5, w1, w2);
}

/// F at a complex point from its coefficients.
fn at<const N: usize>(f: &impl TransferFunction<f64, N>, x: Complex<f64>) -> Complex<f64> {
    polynomial::eval(&f.numerator(), x) / polynomial::eval_with_lead(1.0, &f.denominator(), x)
        + f.feedthrough()
}

fn rel(a: Complex<f64>, b: Complex<f64>) -> f64 {
    if !(a.re.is_finite() && a.im.is_finite() && b.norm() > 0.0) {
        return f64::INFINITY;
    }
    (a - b).norm() / b.norm()
}

fn check_chebyshev<const N: usize>(f: &impl TransferFunction<f64, N>, wc: f64, rp: f64) {
    let floor = 10f64.powf(-rp / 20.0);
    for i in 0..=400 {
        let w = wc * i as f64 / 400.0;
        let g = f.frequency_response(w).norm();
        assert!(
            g >= floor * (1.0 - 1e-12) && g <= 1.0 + 1e-12,
            "|F(j{w})| = {g} outside [{floor}, 1]"
        );
    }
    let edge = f.frequency_response(wc).norm();
    assert!(
        (edge - floor).abs() <= 1e-12,
        "|F(jωc)| = {edge}, want {floor}"
    );
    for i in 1..=100 {
        let w = wc * (1.0 + i as f64 / 10.0);
        assert!(f.frequency_response(w).norm() < floor);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn butterworth_is_minus_3_db_at_the_cut_off(wc in 1.0f64..1e4) {
        let half = 0.5f64.sqrt();
        let gains = [
            Butter1::new(wc).frequency_response(wc).norm(),
            Butter2::new(wc).frequency_response(wc).norm(),
            Butter3::new(wc).frequency_response(wc).norm(),
            Butter4::new(wc).frequency_response(wc).norm(),
            Butter5::new(wc).frequency_response(wc).norm(),
            Butter6::new(wc).frequency_response(wc).norm(),
            Butter7::new(wc).frequency_response(wc).norm(),
            Butter8::new(wc).frequency_response(wc).norm(),
            Butter9::new(wc).frequency_response(wc).norm(),
            Butter10::new(wc).frequency_response(wc).norm(),
        ];
        for (n, g) in gains.iter().enumerate() {
            prop_assert!((g - half).abs() <= 1e-12, "order {}: |F(jωc)| = {g}", n + 1);
        }
    }

    #[test]
    fn chebyshev_stays_in_its_ripple_band(wc in 1.0f64..1e4) {
        check_chebyshev(&Cheby3R05::new(wc), wc, 0.5);
        check_chebyshev(&Cheby4R1::new(wc), wc, 1.0);
        check_chebyshev(&Cheby7R3::new(wc), wc, 3.0);
        check_chebyshev(&Cheby10R01::new(wc), wc, 0.1);
    }

    #[test]
    fn designs_equal_the_products_of_their_sections(
        wc in 1.0f64..1e4, k in 1.0f64..1e3, x in -3.0f64..3.0,
    ) {
        let w = wc * 10f64.powf(x / 1.5);
        let e4 = rel(Butter4::new(wc).frequency_response(w), Butter4Sections::new(wc).frequency_response(w));
        prop_assert!(e4 <= 1e-12, "butterworth(4) vs sections: {e4:e}");
        let e5 = rel(Butter5::new(wc).frequency_response(w), Butter5Sections::new(wc).frequency_response(w));
        prop_assert!(e5 <= 1e-12, "butterworth(5) vs sections: {e5:e}");
        let want = Butter2::new(wc).frequency_response(w) * HighPass::new(k).frequency_response(w);
        let e = rel(ButterTimesHighPass::new(wc, k).frequency_response(w), want);
        prop_assert!(e <= 1e-12, "butterworth(2, wc) * s/(s + k): {e:e}");
        let b3 = Bessel3::new(wc).frequency_response(w);
        let e = rel(BesselSquared::new(wc).frequency_response(w), b3 * b3);
        prop_assert!(e <= 1e-12, "bessel(3)²: {e:e}");
    }

    #[test]
    fn bandpass_is_the_prototype_under_the_bandpass_substitution(
        f1 in 0.5f64..20.0, ratio in 1.2f64..10.0, x in -2.0f64..2.0,
    ) {
        let w1 = 2.0 * std::f64::consts::PI * f1;
        let w2 = w1 * ratio;
        let w0 = (w1 * w2).sqrt();
        let w = w0 * 10f64.powf(x);
        let s = Complex::new(0.0, w);
        let p = (s * s + w1 * w2) / (s * (w2 - w1));
        let cases = [
            (ButterBp1::new(w1, w2).frequency_response(w), at(&Butter1::new(1.0), p)),
            (ButterBp3::new(w1, w2).frequency_response(w), at(&Butter3::new(1.0), p)),
            (ButterBp5::new(w1, w2).frequency_response(w), at(&Butter5::new(1.0), p)),
        ];
        for (n, (bp, lp)) in cases.iter().enumerate() {
            let e = rel(*bp, *lp);
            prop_assert!(e <= 1e-11, "band-pass {}: {e:e}", 2 * n + 1);
        }
    }
}
