//! Issue 10, item 3: numerical accuracy of the discrete filters of every design up to 8 poles,
//! in f64 and f32, at dt = 1 ms and 0.25 ms, against an f64 modal reference, on a signal with a
//! large constant offset (100 + 10 sin 2π·3t + 5 sin 2π·15t, a step of 20 at 1 s; 3 s).
//!
//! The reference is the exact zero-order-hold response computed mode by mode from the poles
//! (x_i ← e^{p_i T} x_i + (e^{p_i T} − 1)/p_i · u, y = Σ r_i x_i, r_i the residues), which does
//! not depend on a realization. Each realization is discretized by ZOH in f64; the f32 runs use
//! that discretization rounded to f32 (design in f64, run in f32, as a controller would).
//! Error = max |y − y_ref| / max |y_ref|.
//!
//! Asserted, as measured (`cargo test --test design_precision -- --nocapture` prints the table):
//! the cascade realization stays within 1e-12 in f64 (worst 3.5e-14) and within the issue's
//! 1e-5 in f32 (worst 7.2e-6) for every design; the controller canonical form loses more than
//! 1e-5 in f32 (worst 1.3e-5, chebyshev1(8) at 0.25 ms), which is why filters of three poles
//! and more are realized as a cascade.

use nalgebra::Complex;
use observer_core::realization::poles;
use observer_core::{
    transfer_function, ContinuousStateSpace, Discretization, Filter, TransferFunction,
};

transfer_function! {
    B1 { wc } = butterworth(1, wc);
    Be1 { wc } = bessel(1, wc);
    C1 { wc } = chebyshev1(1, 1, wc);
    B2 { wc } = butterworth(2, wc);
    Be2 { wc } = bessel(2, wc);
    C2 { wc } = chebyshev1(2, 1, wc);
    B3 { wc } = butterworth(3, wc);
    Be3 { wc } = bessel(3, wc);
    C3 { wc } = chebyshev1(3, 1, wc);
    B4 { wc } = butterworth(4, wc);
    Be4 { wc } = bessel(4, wc);
    C4 { wc } = chebyshev1(4, 1, wc);
    B5 { wc } = butterworth(5, wc);
    Be5 { wc } = bessel(5, wc);
    C5 { wc } = chebyshev1(5, 1, wc);
    B6 { wc } = butterworth(6, wc);
    Be6 { wc } = bessel(6, wc);
    C6 { wc } = chebyshev1(6, 1, wc);
    B7 { wc } = butterworth(7, wc);
    Be7 { wc } = bessel(7, wc);
    C7 { wc } = chebyshev1(7, 1, wc);
    B8 { wc } = butterworth(8, wc);
    Be8 { wc } = bessel(8, wc);
    C8 { wc } = chebyshev1(8, 1, wc);
    Bp1 { w1, w2 } = butterworth_bandpass(1, w1, w2);
    Bp2 { w1, w2 } = butterworth_bandpass(2, w1, w2);
    Bp3 { w1, w2 } = butterworth_bandpass(3, w1, w2);
    Bp4 { w1, w2 } = butterworth_bandpass(4, w1, w2);
}

fn signal(dt: f64) -> Vec<f64> {
    let n = (3.0 / dt) as usize;
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            let tau = 2.0 * std::f64::consts::PI;
            100.0
                + 10.0 * (tau * 3.0 * t).sin()
                + 5.0 * (tau * 15.0 * t).sin()
                + if t >= 1.0 { 20.0 } else { 0.0 }
        })
        .collect()
}

/// The exact ZOH response, mode by mode (distinct poles).
fn modal<const N: usize>(f: &impl TransferFunction<f64, N>, dt: f64, u: &[f64]) -> Vec<f64> {
    let p = poles(&f.denominator()).expect("poles");
    let num = f.numerator();
    let r: Vec<Complex<f64>> = p
        .iter()
        .map(|&pi| {
            let mut nv = Complex::new(0.0, 0.0);
            for &c in &num {
                nv = nv * pi + c;
            }
            // den'(p) = Π_{j≠i} (p − p_j) for a monic denominator.
            let mut dv = Complex::new(1.0, 0.0);
            for &pj in &p {
                if pj != pi {
                    dv *= pi - pj;
                }
            }
            nv / dv
        })
        .collect();
    let e: Vec<Complex<f64>> = p.iter().map(|&pi| (pi * dt).exp()).collect();
    let g: Vec<Complex<f64>> = p.iter().zip(&e).map(|(&pi, &ei)| (ei - 1.0) / pi).collect();
    let mut x = vec![Complex::new(0.0, 0.0); N];
    let d = f.feedthrough();
    u.iter()
        .map(|&uk| {
            let y: Complex<f64> = x.iter().zip(&r).map(|(xi, ri)| xi * ri).sum();
            for i in 0..N {
                x[i] = e[i] * x[i] + g[i] * uk;
            }
            y.re + d * uk
        })
        .collect()
}

/// max |y − want| / max |want|; infinite when either side has a non-finite value.
fn error(y: &[f64], want: &[f64]) -> f64 {
    assert_eq!(y.len(), want.len());
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut e = 0.0f64;
    for (a, b) in y.iter().zip(want) {
        if !(a.is_finite() && b.is_finite()) {
            return f64::INFINITY;
        }
        e = e.max((a - b).abs());
    }
    e / scale
}

fn run<const N: usize>(
    ss: &ContinuousStateSpace<f64, N>,
    dt: f64,
    u: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let d = ss.discretize(dt, Discretization::ZeroOrderHold).unwrap();
    let mut f64_filter = Filter::new(d);
    let mut f32_filter = Filter::new(d.cast::<f32>());
    let y64: Vec<f64> = u.iter().map(|&x| f64_filter.process(x)).collect();
    let y32: Vec<f64> = u
        .iter()
        .map(|&x| f64::from(f32_filter.process(x as f32)))
        .collect();
    (y64, y32)
}

/// Discretized and run in f32 from the f32 filter: the path of `Filter::<f32, N>::design`.
fn run_f32<const N: usize>(ss: &ContinuousStateSpace<f32, N>, dt: f64, u: &[f64]) -> Vec<f64> {
    let d = ss
        .discretize(dt as f32, Discretization::ZeroOrderHold)
        .unwrap();
    let mut f = Filter::new(d);
    u.iter().map(|&x| f64::from(f.process(x as f32))).collect()
}

/// (design, dt, poles, canonical f64, canonical f32, cascade f64, cascade f32, canonical f32
/// throughout, cascade f32 throughout)
type Row = (String, f64, usize, f64, f64, f64, f64, f64, f64);

fn study<const N: usize>(
    f: &impl TransferFunction<f64, N>,
    f32_filter: &impl TransferFunction<f32, N>,
    name: &str,
    rows: &mut Vec<Row>,
) {
    for dt in [1e-3, 2.5e-4] {
        let u = signal(dt);
        let want = modal(f, dt, &u);
        let (c64, c32) = run(&f.companion_state_space(), dt, &u);
        let (s64, s32) = run(&f.state_space(), dt, &u);
        let c32t = run_f32(&f32_filter.companion_state_space(), dt, &u);
        let s32t = run_f32(&f32_filter.state_space(), dt, &u);
        rows.push((
            name.to_string(),
            dt,
            N,
            error(&c64, &want),
            error(&c32, &want),
            error(&s64, &want),
            error(&s32, &want),
            error(&c32t, &want),
            error(&s32t, &want),
        ));
    }
}

#[test]
fn high_order_accuracy_in_f64_and_f32() {
    let wc = 2.0 * std::f64::consts::PI * 19.5;
    let (w1, w2) = (2.0 * std::f64::consts::PI * 4.6, wc);
    let mut rows = Vec::new();
    study(
        &B1::new(wc),
        &B1::<f32>::new(wc as f32),
        "butterworth(1)",
        &mut rows,
    );
    study(
        &Be1::new(wc),
        &Be1::<f32>::new(wc as f32),
        "bessel(1)",
        &mut rows,
    );
    study(
        &C1::new(wc),
        &C1::<f32>::new(wc as f32),
        "chebyshev1(1, 1 dB)",
        &mut rows,
    );
    study(
        &B2::new(wc),
        &B2::<f32>::new(wc as f32),
        "butterworth(2)",
        &mut rows,
    );
    study(
        &Be2::new(wc),
        &Be2::<f32>::new(wc as f32),
        "bessel(2)",
        &mut rows,
    );
    study(
        &C2::new(wc),
        &C2::<f32>::new(wc as f32),
        "chebyshev1(2, 1 dB)",
        &mut rows,
    );
    study(
        &B3::new(wc),
        &B3::<f32>::new(wc as f32),
        "butterworth(3)",
        &mut rows,
    );
    study(
        &Be3::new(wc),
        &Be3::<f32>::new(wc as f32),
        "bessel(3)",
        &mut rows,
    );
    study(
        &C3::new(wc),
        &C3::<f32>::new(wc as f32),
        "chebyshev1(3, 1 dB)",
        &mut rows,
    );
    study(
        &B4::new(wc),
        &B4::<f32>::new(wc as f32),
        "butterworth(4)",
        &mut rows,
    );
    study(
        &Be4::new(wc),
        &Be4::<f32>::new(wc as f32),
        "bessel(4)",
        &mut rows,
    );
    study(
        &C4::new(wc),
        &C4::<f32>::new(wc as f32),
        "chebyshev1(4, 1 dB)",
        &mut rows,
    );
    study(
        &B5::new(wc),
        &B5::<f32>::new(wc as f32),
        "butterworth(5)",
        &mut rows,
    );
    study(
        &Be5::new(wc),
        &Be5::<f32>::new(wc as f32),
        "bessel(5)",
        &mut rows,
    );
    study(
        &C5::new(wc),
        &C5::<f32>::new(wc as f32),
        "chebyshev1(5, 1 dB)",
        &mut rows,
    );
    study(
        &B6::new(wc),
        &B6::<f32>::new(wc as f32),
        "butterworth(6)",
        &mut rows,
    );
    study(
        &Be6::new(wc),
        &Be6::<f32>::new(wc as f32),
        "bessel(6)",
        &mut rows,
    );
    study(
        &C6::new(wc),
        &C6::<f32>::new(wc as f32),
        "chebyshev1(6, 1 dB)",
        &mut rows,
    );
    study(
        &B7::new(wc),
        &B7::<f32>::new(wc as f32),
        "butterworth(7)",
        &mut rows,
    );
    study(
        &Be7::new(wc),
        &Be7::<f32>::new(wc as f32),
        "bessel(7)",
        &mut rows,
    );
    study(
        &C7::new(wc),
        &C7::<f32>::new(wc as f32),
        "chebyshev1(7, 1 dB)",
        &mut rows,
    );
    study(
        &B8::new(wc),
        &B8::<f32>::new(wc as f32),
        "butterworth(8)",
        &mut rows,
    );
    study(
        &Be8::new(wc),
        &Be8::<f32>::new(wc as f32),
        "bessel(8)",
        &mut rows,
    );
    study(
        &C8::new(wc),
        &C8::<f32>::new(wc as f32),
        "chebyshev1(8, 1 dB)",
        &mut rows,
    );
    study(
        &Bp1::new(w1, w2),
        &Bp1::<f32>::new(w1 as f32, w2 as f32),
        "butterworth_bandpass(1)",
        &mut rows,
    );
    study(
        &Bp2::new(w1, w2),
        &Bp2::<f32>::new(w1 as f32, w2 as f32),
        "butterworth_bandpass(2)",
        &mut rows,
    );
    study(
        &Bp3::new(w1, w2),
        &Bp3::<f32>::new(w1 as f32, w2 as f32),
        "butterworth_bandpass(3)",
        &mut rows,
    );
    study(
        &Bp4::new(w1, w2),
        &Bp4::<f32>::new(w1 as f32, w2 as f32),
        "butterworth_bandpass(4)",
        &mut rows,
    );
    println!("| design | dt (ms) | poles | canonical f64 | canonical f32 | cascade f64 | cascade f32 | canonical all-f32 | cascade all-f32 |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for (name, dt, n, c64, c32, s64, s32, c32t, s32t) in &rows {
        println!(
            "| {name} | {} | {n} | {c64:.1e} | {c32:.1e} | {s64:.1e} | {s32:.1e} | {c32t:.1e} | {s32t:.1e} |",
            dt * 1e3
        );
    }
    let worst = |k: fn(&Row) -> f64| rows.iter().map(k).fold(0.0, f64::max);
    println!(
        "worst: canonical f64 {:.1e}, f32 {:.1e}, all-f32 {:.1e}; cascade f64 {:.1e}, f32 {:.1e}, all-f32 {:.1e}",
        worst(|r| r.3),
        worst(|r| r.4),
        worst(|r| r.7),
        worst(|r| r.5),
        worst(|r| r.6),
        worst(|r| r.8)
    );
    for (name, dt, _, _, _, s64, s32, _, _) in &rows {
        assert!(*s64 <= 1e-12, "{name} at {dt}: cascade f64 {s64:e}");
        assert!(*s32 <= 1e-5, "{name} at {dt}: cascade f32 {s32:e}");
    }
    assert!(worst(|r| r.4) > 1e-5, "canonical f32 {:e}", worst(|r| r.4));
}
