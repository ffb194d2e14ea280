//! Issue 10, items 1–2: the design functions of `transfer_function!` against scipy.signal 1.17.1
//! (`tests/fixtures/scipy_designs.json`, made by `tests/fixtures/scipy/designs.py`; see the
//! fixtures README): `butter`, `bessel(norm='phase')`, `cheby1` and the Butterworth band-pass,
//! analog=True, of orders 1..10 (band-pass 2..10 poles).
//!
//! Checked per design, with the measured worst case printed:
//! * analog coefficients (b, a) in scipy's layout, normwise relative ≤ 1e-12;
//! * F(jω) at 25 frequencies from 0.02 ωc to 50 ωc against scipy's `freqs_zpk`, pointwise
//!   relative ≤ 1e-12 — or, where larger, the bound 8ε·κ(ω) that rounding the coefficients to
//!   f64 alone allows (κ = Σ|a_k||ω|^k / |a(jω)|, numerator and denominator): for the narrow
//!   band-pass κ reaches 1e4 and scipy's own `freqs(b, a)` differs from its `freqs_zpk` by
//!   1.6e-12;
//! * the ḟ counterpart equals s·F(s) − f(0⁺) on the imaginary axis, to the same tolerance;
//! * the discrete responses at dt = 1 ms and 0.25 ms: bilinear against the exact
//!   F(j(2/T)tan(ωT/2)) (`EXACT_TOL`); ZOH, FOH and bilinear against scipy's `cont2discrete` of
//!   a cascade of its `zpk2sos` sections (`CASCADE_TOL`: measured worst 6.7e-6, Chebyshev 10 at
//!   0.25 ms; it is scipy's side that drifts — on bilinear, where the exact response is known,
//!   ours is within 1.5e-12 of it while scipy's cascade is 3.8e-6 away). The filters are
//!   discretized from `TransferFunction::state_space`, the cascade realization from 3 poles up
//!   (the controller canonical form is compared in
//!   `canonical_and_cascade_on_the_exact_bilinear_response` below).

mod common;

use std::collections::BTreeMap;
use std::sync::OnceLock;

use common::{fixture, rel_err, vec_f64};
use nalgebra::Complex;
use observer_core::filter::scipy_tf;
use observer_core::{transfer_function, ConvolutionFilter, Discretization, TransferFunction};

transfer_function! {
    Butter1 { wc } = butterworth(1, wc);
    Bessel1 { wc } = bessel(1, wc);
    Cheby1R05 { wc } = chebyshev1(1, 0.5, wc);
    Butter2 { wc } = butterworth(2, wc);
    Bessel2 { wc } = bessel(2, wc);
    Cheby2R05 { wc } = chebyshev1(2, 0.5, wc);
    Butter3 { wc } = butterworth(3, wc);
    Bessel3 { wc } = bessel(3, wc);
    Cheby3R05 { wc } = chebyshev1(3, 0.5, wc);
    Butter4 { wc } = butterworth(4, wc);
    Bessel4 { wc } = bessel(4, wc);
    Cheby4R05 { wc } = chebyshev1(4, 0.5, wc);
    Butter5 { wc } = butterworth(5, wc);
    Bessel5 { wc } = bessel(5, wc);
    Cheby5R05 { wc } = chebyshev1(5, 0.5, wc);
    Butter6 { wc } = butterworth(6, wc);
    Bessel6 { wc } = bessel(6, wc);
    Cheby6R05 { wc } = chebyshev1(6, 0.5, wc);
    Butter7 { wc } = butterworth(7, wc);
    Bessel7 { wc } = bessel(7, wc);
    Cheby7R05 { wc } = chebyshev1(7, 0.5, wc);
    Butter8 { wc } = butterworth(8, wc);
    Bessel8 { wc } = bessel(8, wc);
    Cheby8R05 { wc } = chebyshev1(8, 0.5, wc);
    Butter9 { wc } = butterworth(9, wc);
    Bessel9 { wc } = bessel(9, wc);
    Cheby9R05 { wc } = chebyshev1(9, 0.5, wc);
    Butter10 { wc } = butterworth(10, wc);
    Bessel10 { wc } = bessel(10, wc);
    Cheby10R05 { wc } = chebyshev1(10, 0.5, wc);
    Cheby2R1 { wc } = chebyshev1(2, 1, wc);
    Cheby2R3 { wc } = chebyshev1(2, 3, wc);
    Cheby5R1 { wc } = chebyshev1(5, 1, wc);
    Cheby5R3 { wc } = chebyshev1(5, 3, wc);
    Cheby8R1 { wc } = chebyshev1(8, 1, wc);
    Cheby8R3 { wc } = chebyshev1(8, 3, wc);
    ButterBp1 { w1, w2 } = butterworth_bandpass(1, w1, w2);
    ButterBp2 { w1, w2 } = butterworth_bandpass(2, w1, w2);
    ButterBp3 { w1, w2 } = butterworth_bandpass(3, w1, w2);
    ButterBp4 { w1, w2 } = butterworth_bandpass(4, w1, w2);
    ButterBp5 { w1, w2 } = butterworth_bandpass(5, w1, w2);
}

const ANALOG_TOL: f64 = 1e-12;
const EXACT_TOL: f64 = 1e-11;
const CASCADE_TOL: f64 = 1e-4;

fn designs() -> &'static serde_json::Value {
    static DATA: OnceLock<serde_json::Value> = OnceLock::new();
    DATA.get_or_init(|| fixture("scipy_designs.json"))
}

fn complex_at(r: &serde_json::Value, i: usize) -> Complex<f64> {
    Complex::new(
        r["h_re"][i].as_f64().unwrap(),
        r["h_im"][i].as_f64().unwrap(),
    )
}

/// |got − want| / |want|, infinite on a non-finite value.
fn pointwise(got: Complex<f64>, want: Complex<f64>) -> f64 {
    if !(got.re.is_finite() && got.im.is_finite() && want.norm() > 0.0) {
        return f64::INFINITY;
    }
    (got - want).norm() / want.norm()
}

#[derive(Default)]
struct Worst {
    coefficients: f64,
    analog: f64,
    derivative: f64,
    discrete: BTreeMap<String, (f64, String)>,
}

impl Worst {
    fn record(&mut self, what: String, e: f64, design: &str) {
        let slot = self.discrete.entry(what).or_default();
        if e >= slot.0 {
            *slot = (e, design.to_string());
        }
    }
}

/// Σ|c_k||ω|^k / |c(jω)| for c descending: how much rounding the coefficients can move c(jω).
fn condition(c: &[f64], w: f64) -> f64 {
    let mut sum = 0.0;
    let mut val = Complex::new(0.0, 0.0);
    for &ck in c {
        sum = sum * w.abs() + ck.abs();
        val = val * Complex::new(0.0, w) + ck;
    }
    sum / val.norm()
}

fn check<const N: usize, F: ConvolutionFilter<f64, N>>(f: &F, key: &str, worst: &mut Worst) {
    let r = &designs()["designs"][key];
    assert!(r.is_object(), "{key}: not in the fixture");
    let (b, a) = scipy_tf(f);
    let e = rel_err(&b, &vec_f64(&r["b"]), 0.0).max(rel_err(&a, &vec_f64(&r["a"]), 0.0));
    assert!(e <= ANALOG_TOL, "{key}: coefficients rel err {e:e}");
    worst.coefficients = worst.coefficients.max(e);

    let fd = f.derivative();
    let f0 = f.initial_value();
    for (i, w) in vec_f64(&r["w"]).into_iter().enumerate() {
        let tol = ANALOG_TOL.max(8.0 * f64::EPSILON * (condition(&a, w) + condition(&b, w)));
        let got = f.frequency_response(w);
        let e = pointwise(got, complex_at(r, i));
        assert!(e <= tol, "{key}: F(j{w}) rel err {e:e} (tolerance {tol:e})");
        worst.analog = worst.analog.max(e);
        // L{ḟ} = s·F − f(0⁺) (Eq. 10), against the scipy response.
        let want = Complex::new(0.0, w) * complex_at(r, i) - f0;
        let e = pointwise(fd.frequency_response(w), want);
        assert!(
            e <= tol,
            "{key}: derivative at j{w} rel err {e:e} (tolerance {tol:e})"
        );
        worst.derivative = worst.derivative.max(e);
    }

    let ss = f.state_space();
    for (dkey, d) in r["discrete"].as_object().unwrap() {
        let method = match d["method"].as_str().unwrap() {
            "zoh" => Discretization::ZeroOrderHold,
            "bilinear" => Discretization::Bilinear,
            "foh" => Discretization::FirstOrderHold,
            m => panic!("unknown method {m}"),
        };
        let disc = ss.discretize(d["dt"].as_f64().unwrap(), method).unwrap();
        let mut e_cascade = 0.0f64;
        let mut e_exact = 0.0f64;
        for (i, w) in vec_f64(&d["w"]).into_iter().enumerate() {
            let got = disc.frequency_response(w);
            let p = pointwise(got, complex_at(d, i));
            e_cascade = if p.is_nan() {
                f64::INFINITY
            } else {
                e_cascade.max(p)
            };
            if d.get("hx_re").is_some() {
                let want = Complex::new(
                    d["hx_re"][i].as_f64().unwrap(),
                    d["hx_im"][i].as_f64().unwrap(),
                );
                let p = pointwise(got, want);
                e_exact = if p.is_nan() {
                    f64::INFINITY
                } else {
                    e_exact.max(p)
                };
            }
        }
        assert!(
            e_cascade <= CASCADE_TOL,
            "{key} {dkey}: vs scipy's cascade rel err {e_cascade:e}"
        );
        worst.record(format!("{dkey} vs scipy cascade"), e_cascade, key);
        if d.get("hx_re").is_some() {
            assert!(
                e_exact <= EXACT_TOL,
                "{key} {dkey}: vs exact rel err {e_exact:e}"
            );
            worst.record(format!("{dkey} vs exact"), e_exact, key);
        }
    }
}

/// Every design of the fixture, with the worst errors printed
/// (`cargo test --test designs_reference -- --nocapture`).
#[test]
fn designs_match_scipy() {
    let h = &designs()["header"];
    let wc = h["wc"].as_f64().unwrap();
    let band = vec_f64(&h["band"]);
    let narrow = vec_f64(&h["narrow"]);
    let mut worst = Worst::default();
    {
        check(&Butter1::new(wc), "butter1", &mut worst);
        check(&Bessel1::new(wc), "bessel1", &mut worst);
        check(&Cheby1R05::new(wc), "cheby1_1_0.5", &mut worst);
        check(&Butter2::new(wc), "butter2", &mut worst);
        check(&Bessel2::new(wc), "bessel2", &mut worst);
        check(&Cheby2R05::new(wc), "cheby1_2_0.5", &mut worst);
        check(&Butter3::new(wc), "butter3", &mut worst);
        check(&Bessel3::new(wc), "bessel3", &mut worst);
        check(&Cheby3R05::new(wc), "cheby1_3_0.5", &mut worst);
        check(&Butter4::new(wc), "butter4", &mut worst);
        check(&Bessel4::new(wc), "bessel4", &mut worst);
        check(&Cheby4R05::new(wc), "cheby1_4_0.5", &mut worst);
        check(&Butter5::new(wc), "butter5", &mut worst);
        check(&Bessel5::new(wc), "bessel5", &mut worst);
        check(&Cheby5R05::new(wc), "cheby1_5_0.5", &mut worst);
        check(&Butter6::new(wc), "butter6", &mut worst);
        check(&Bessel6::new(wc), "bessel6", &mut worst);
        check(&Cheby6R05::new(wc), "cheby1_6_0.5", &mut worst);
        check(&Butter7::new(wc), "butter7", &mut worst);
        check(&Bessel7::new(wc), "bessel7", &mut worst);
        check(&Cheby7R05::new(wc), "cheby1_7_0.5", &mut worst);
        check(&Butter8::new(wc), "butter8", &mut worst);
        check(&Bessel8::new(wc), "bessel8", &mut worst);
        check(&Cheby8R05::new(wc), "cheby1_8_0.5", &mut worst);
        check(&Butter9::new(wc), "butter9", &mut worst);
        check(&Bessel9::new(wc), "bessel9", &mut worst);
        check(&Cheby9R05::new(wc), "cheby1_9_0.5", &mut worst);
        check(&Butter10::new(wc), "butter10", &mut worst);
        check(&Bessel10::new(wc), "bessel10", &mut worst);
        check(&Cheby10R05::new(wc), "cheby1_10_0.5", &mut worst);
        check(&Cheby2R1::new(wc), "cheby1_2_1", &mut worst);
        check(&Cheby2R3::new(wc), "cheby1_2_3", &mut worst);
        check(&Cheby5R1::new(wc), "cheby1_5_1", &mut worst);
        check(&Cheby5R3::new(wc), "cheby1_5_3", &mut worst);
        check(&Cheby8R1::new(wc), "cheby1_8_1", &mut worst);
        check(&Cheby8R3::new(wc), "cheby1_8_3", &mut worst);
        check(&ButterBp1::new(band[0], band[1]), "butter_bp1", &mut worst);
        check(&ButterBp2::new(band[0], band[1]), "butter_bp2", &mut worst);
        check(&ButterBp3::new(band[0], band[1]), "butter_bp3", &mut worst);
        check(&ButterBp4::new(band[0], band[1]), "butter_bp4", &mut worst);
        check(&ButterBp5::new(band[0], band[1]), "butter_bp5", &mut worst);
        check(
            &ButterBp2::new(narrow[0], narrow[1]),
            "butter_bp_narrow2",
            &mut worst,
        );
        check(
            &ButterBp4::new(narrow[0], narrow[1]),
            "butter_bp_narrow4",
            &mut worst,
        );
    }
    println!(
        "worst relative errors: coefficients {:.1e}, F(jω) {:.1e}, ḟ counterpart {:.1e}",
        worst.coefficients, worst.analog, worst.derivative
    );
    for (k, (e, design)) in &worst.discrete {
        println!("  {k}: {e:.1e} ({design})");
    }
}

/// The canonical form and the cascade on the exact bilinear responses of the highest orders:
/// printed (`-- --nocapture`); measured worst 1.7e-11 for the canonical form (the 10-pole
/// band-pass at 1 ms) and 6.7e-13 for the cascade, asserted at 1e-10 and `EXACT_TOL`.
#[test]
fn canonical_and_cascade_on_the_exact_bilinear_response() {
    fn err<const N: usize>(
        ss: observer_core::ContinuousStateSpace<f64, N>,
        d: &serde_json::Value,
    ) -> f64 {
        let disc = ss
            .discretize(d["dt"].as_f64().unwrap(), Discretization::Bilinear)
            .unwrap();
        let mut e = 0.0f64;
        for (i, w) in vec_f64(&d["w"]).into_iter().enumerate() {
            let want = Complex::new(
                d["hx_re"][i].as_f64().unwrap(),
                d["hx_im"][i].as_f64().unwrap(),
            );
            let p = pointwise(disc.frequency_response(w), want);
            e = if p.is_nan() { f64::INFINITY } else { e.max(p) };
        }
        e
    }
    fn both<const N: usize, F: TransferFunction<f64, N>>(f: F, key: &str) {
        for dkey in ["bilinear@0.001", "bilinear@0.00025"] {
            let d = &designs()["designs"][key]["discrete"][dkey];
            let (c, s) = (err(f.companion_state_space(), d), err(f.state_space(), d));
            println!("{key} {dkey}: canonical {c:.1e}, cascade {s:.1e}");
            assert!(c <= 1e-10 && s <= EXACT_TOL, "{key} {dkey}: {c:e} {s:e}");
        }
    }
    let wc = designs()["header"]["wc"].as_f64().unwrap();
    both(Butter9::new(wc), "butter9");
    both(Butter10::new(wc), "butter10");
    both(Bessel10::new(wc), "bessel10");
    both(Cheby10R05::new(wc), "cheby1_10_0.5");
    let band = vec_f64(&designs()["header"]["band"]);
    both(ButterBp5::new(band[0], band[1]), "butter_bp5");
}
