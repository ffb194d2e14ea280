//! Properties a–f of issue 2 (proptest over filter parameters and sample periods) and the
//! filter-bank behaviour. Expected values come from the paper's closed forms (Eq. 17, 19, 20,
//! 22–25) and from elementary control theory; each assertion states its tolerance.

#[path = "common/finite.rs"]
mod finite;
use finite::amax;

use filters::{BandPass2, ButterworthLowPass2, CutoffError, HighPass1, LowPass1};
use nalgebra::SVector;
use observer_core::{
    transfer_function, ChannelFilter, ConvolutionFilter, DiscreteStateSpace, Discretization,
    DiscretizeError, FilterBank, Series, TransferFunction,
};
use proptest::prelude::*;

transfer_function! {
    /// Eq. 23 written directly, to compare with the product form of Eq. 21.
    BandPassEq23 { k1, k2 } = k1 * s / (s^2 + (k1 + k2) * s + k1 * k2);
}

const ZOH: Discretization<f64> = Discretization::ZeroOrderHold;
const TUSTIN: Discretization<f64> = Discretization::Tustin { prewarp_hz: None };

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1e-300)
}

/// Output of a bank of order N started with x = B (the state a unit impulse leaves at t = 0⁺),
/// zero input afterwards: C A_d^n B, which for ZOH (A_d = e^{A dt}) is h(n·dt) exactly.
fn sampled_impulse<const N: usize>(
    d: DiscreteStateSpace<f64, N>,
    b_continuous: SVector<f64, N>,
    n: usize,
) -> Vec<f64> {
    let mut x = b_continuous;
    (0..n)
        .map(|_| {
            let y = (d.c * x)[0];
            x = d.a * x;
            y
        })
        .collect()
}

fn run<const N: usize>(d: DiscreteStateSpace<f64, N>, u: &[f64]) -> Vec<f64> {
    let mut bank = FilterBank::<f64, N, 1>::new(d);
    u.iter()
        .map(|&x| bank.step(&SVector::<f64, 1>::new(x))[0])
        .collect()
}

fn test_signal(n: usize, dt: f64) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            0.5 * (2.0 * std::f64::consts::PI * 1.3 * t).sin()
                + 0.3 * (2.0 * std::f64::consts::PI * 7.0 * t + 0.4).sin()
                + if t >= 0.05 { 1.0 } else { 0.0 }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// a. ZOH impulse and step responses equal Eq. 17 and the step response of Eq. 16 at the
    /// sample instants; relative 1e-9.
    #[test]
    fn lowpass_impulse_and_step_are_exact(k in 1.0f64..600.0, dt in 1e-4f64..4e-3) {
        let f = LowPass1::new(k);
        let ss = f.state_space();
        let d = ss.discretize(dt, ZOH).unwrap();
        for (n, y) in sampled_impulse(d, ss.b, 200).into_iter().enumerate() {
            let t = n as f64 * dt;
            prop_assert!(rel(y, k * (-k * t).exp(), k) < 1e-9); // Eq. 17
        }
        let step = run(d, &[1.0; 200]);
        for (n, y) in step.into_iter().enumerate() {
            // y[n] is the response at t = n dt to a step applied at t = 0 (strictly proper: y[0] = 0).
            let t = n as f64 * dt;
            prop_assert!(rel(y, 1.0 - (-k * t).exp(), 1.0) < 1e-9);
        }
    }

    /// a. The band-pass: ZOH impulse response equals Eq. 22, its step response equals
    /// K1/(K2−K1)(e^{−K1 t} − e^{−K2 t}); relative 1e-9 of the peak.
    #[test]
    fn bandpass_impulse_and_step_are_exact(k1 in 50.0f64..400.0, ratio in 0.05f64..0.8, dt in 1e-4f64..4e-3) {
        let k2 = k1 * ratio;
        let f = BandPass2::new(k1, k2);
        let ss = f.state_space();
        let d = ss.discretize(dt, ZOH).unwrap();
        for (n, y) in sampled_impulse(d, ss.b, 300).into_iter().enumerate() {
            let t = n as f64 * dt;
            let eq22 = -k1 * k1 / (k2 - k1) * (-k1 * t).exp() + k1 * k2 / (k2 - k1) * (-k2 * t).exp();
            prop_assert!(rel(y, eq22, k1) < 1e-9, "n={} y={} eq22={}", n, y, eq22);
        }
        for (n, y) in run(d, &[1.0; 300]).into_iter().enumerate() {
            let t = n as f64 * dt;
            let s = k1 / (k2 - k1) * ((-k1 * t).exp() - (-k2 * t).exp());
            prop_assert!(rel(y, s, 1.0) < 1e-9);
        }
    }

    /// b. The generated ḟ counterparts equal Eq. 20 and Eq. 25 coefficient by coefficient, their
    /// impulse responses equal Eq. 19 and Eq. 24 and the central difference of f's impulse
    /// response (step 1e-6 s; relative 1e-5 of the peak, the difference's truncation error).
    #[test]
    fn derivative_counterparts_match_closed_forms(k1 in 20.0f64..400.0, ratio in 0.05f64..0.8) {
        let k2 = k1 * ratio;
        let lp = LowPass1::new(k1).derivative();
        prop_assert!(rel(lp.numerator()[0], -k1 * k1, k1 * k1) < 1e-14); // Eq. 20
        prop_assert!(rel(lp.denominator()[0], k1, k1) < 1e-14);
        let bp = BandPass2::new(k1, k2).derivative();
        let [n1, n0] = bp.numerator();
        let [d1, d0] = bp.denominator();
        prop_assert!(rel(n1, -(k1 * k1 + k1 * k2), k1 * k1) < 1e-14); // Eq. 25
        prop_assert!(rel(n0, -k1 * k1 * k2, k1 * k1 * k2) < 1e-14);
        prop_assert!(rel(d1, k1 + k2, k1) < 1e-14 && rel(d0, k1 * k2, k1 * k2) < 1e-14);
        prop_assert!(rel(BandPass2::new(k1, k2).initial_value(), k1, k1) < 1e-14);

        let f_ss = BandPass2::new(k1, k2).state_space();
        let g_ss = bp.state_space();
        let l_ss = LowPass1::new(k1).state_space();
        let lg_ss = lp.state_space();
        let h = 1e-6;
        for i in 1..40 {
            let t = i as f64 * 2e-3;
            let eq24 = -k1.powi(3) / (k1 - k2) * (-k1 * t).exp() + k1 * k2 * k2 / (k1 - k2) * (-k2 * t).exp();
            let g = g_ss.impulse_response(t);
            prop_assert!(rel(g, eq24, k1 * k1) < 1e-9, "Eq. 24 at t={}: {} vs {}", t, g, eq24);
            let fd = (f_ss.impulse_response(t + h) - f_ss.impulse_response(t - h)) / (2.0 * h);
            prop_assert!(rel(g, fd, k1 * k1) < 1e-5);
            let eq19 = -k1 * k1 * (-k1 * t).exp();
            prop_assert!(rel(lg_ss.impulse_response(t), eq19, k1 * k1) < 1e-9);
            let fd = (l_ss.impulse_response(t + h) - l_ss.impulse_response(t - h)) / (2.0 * h);
            prop_assert!(rel(lg_ss.impulse_response(t), fd, k1 * k1) < 1e-5);
        }
    }

    /// c. LowPass1(K1) · HighPass1(K2) ≡ BandPass2(K1, K2) ≡ Eq. 23, sample by sample, under
    /// Tustin (a substitution, so exact for series); relative 1e-9 of the output peak.
    #[test]
    fn series_composition_equals_bandpass(k1 in 50.0f64..400.0, ratio in 0.05f64..0.8, dt in 2e-4f64..4e-3) {
        let k2 = k1 * ratio;
        let lp = LowPass1::new(k1).state_space().discretize(dt, TUSTIN).unwrap();
        let hp = HighPass1::new(k2).state_space().discretize(dt, TUSTIN).unwrap();
        let bp = BandPass2::new(k1, k2).state_space().discretize(dt, TUSTIN).unwrap();
        let eq23 = BandPassEq23::new(k1, k2).state_space().discretize(dt, TUSTIN).unwrap();
        let mut series = Series::new(FilterBank::<f64, 1, 1>::new(lp), FilterBank::<f64, 1, 1>::new(hp));
        let u = test_signal(800, dt);
        let y_bp = run(bp, &u);
        let y_23 = run(eq23, &u);
        let peak = y_bp.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
        for (k, &x) in u.iter().enumerate() {
            let ys = series.step(&SVector::<f64, 1>::new(x))[0];
            prop_assert!(rel(ys, y_bp[k], peak) < 1e-9);
            prop_assert!(rel(y_23[k], y_bp[k], peak) < 1e-9);
        }
    }

    /// d. |F(jK)| = 1/√2 at a first-order section's cut-off (1e-12); Tustin prewarped at f
    /// matches the continuous response exactly at f (1e-9); unprewarped Tustin maps ω to the
    /// continuous frequency (2/dt)·tan(ω dt/2), the warping of the bilinear map (1e-9).
    #[test]
    fn frequency_response_and_warping(hz in 1.0f64..100.0, dt in 2e-4f64..2e-3, probe in 0.1f64..0.9) {
        let k = 2.0 * std::f64::consts::PI * hz;
        let f = LowPass1::new(k);
        prop_assert!((f.frequency_response(k).norm() - 0.5f64.sqrt()).abs() < 1e-12);
        prop_assert!((HighPass1::new(k).frequency_response(k).norm() - 0.5f64.sqrt()).abs() < 1e-12);
        let ss = f.state_space();
        let pre = ss.discretize(dt, Discretization::Tustin { prewarp_hz: Some(hz) }).unwrap();
        prop_assert!((pre.frequency_response(k) - f.frequency_response(k)).norm() < 1e-9);
        let plain = ss.discretize(dt, TUSTIN).unwrap();
        let w = probe * std::f64::consts::PI / dt;
        let warped = 2.0 / dt * (w * dt / 2.0).tan();
        prop_assert!((plain.frequency_response(w) - f.frequency_response(warped)).norm() < 1e-9);
    }

    /// e. Controllable and observable canonical realizations give the same output sequence
    /// under every discretization; relative 1e-9 of the peak.
    #[test]
    fn realizations_agree(w in 20.0f64..300.0, dt in 2e-4f64..4e-3, m in 0usize..3) {
        let method = [ZOH, TUSTIN, Discretization::FirstOrderHold][m];
        let f = ButterworthLowPass2::new(w);
        let a = f.state_space().discretize(dt, method).unwrap();
        let b = f.observable_state_space().discretize(dt, method).unwrap();
        let u = test_signal(600, dt);
        let (ya, yb) = (run(a, &u), run(b, &u));
        let peak = ya.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
        for k in 0..u.len() {
            prop_assert!(rel(ya[k], yb[k], peak) < 1e-9);
        }
    }
}

/// Direct convolution with the sampled impulse response, rectangle rule: Σⱼ dt·h(j dt)·u[k−j].
fn direct_convolution(h: impl Fn(f64) -> f64, u: &[f64], dt: f64) -> Vec<f64> {
    let hs: Vec<f64> = (0..u.len()).map(|j| h(j as f64 * dt)).collect();
    (0..u.len())
        .map(|k| (0..=k).map(|j| dt * hs[j] * u[k - j]).sum())
        .collect()
}

/// f. The recursive FOH filter and the direct convolution converge to each other as dt → 0.
/// The difference at t = 0.4 s is measured at dt = 4, 2, 1, 0.5 ms; the observed order is
/// log₂ of successive ratios. The rectangle rule is first order, so the order must be ≈ 1
/// (asserted in [0.85, 1.15]) and the difference must shrink at every halving.
#[test]
fn recursive_filter_converges_to_direct_convolution() {
    let (k1, k2) = (
        2.0 * std::f64::consts::PI * 19.5,
        2.0 * std::f64::consts::PI * 4.6,
    );
    let f = BandPass2::new(k1, k2);
    let ss = f.state_space();
    let u_of = |t: f64| {
        (2.0 * std::f64::consts::PI * 3.0 * t).sin()
            + 0.5 * (2.0 * std::f64::consts::PI * 11.0 * t).cos()
    };
    let mut errs = Vec::new();
    for dt in [4e-3f64, 2e-3, 1e-3, 5e-4] {
        let n = (0.4 / dt).round() as usize + 1;
        let u: Vec<f64> = (0..n).map(|k| u_of(k as f64 * dt)).collect();
        let rec = run(
            ss.discretize(dt, Discretization::FirstOrderHold).unwrap(),
            &u,
        );
        let conv = direct_convolution(|t| ss.impulse_response(t), &u, dt);
        errs.push((rec[n - 1] - conv[n - 1]).abs());
    }
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("differences {errs:?}, observed orders {orders:.3?}");
    for o in &orders {
        assert!((0.85..=1.15).contains(o), "observed order {o}");
    }
}

/// A bank reset to the steady state of a constant input keeps giving DC-gain × input, with no
/// start transient: LowPass1 passes 3.0 unchanged, BandPass2 gives 0; absolute 1e-12.
#[test]
fn reset_to_steady_state_has_no_transient() {
    let dt = 1e-3;
    let lp = LowPass1::<f64>::from_cutoff_hz(19.5, dt).unwrap();
    let bp = BandPass2::<f64>::from_band_hz(4.6, 19.5, dt).unwrap();
    let u = SVector::<f64, 6>::from_fn(|i, _| 3.0 - i as f64);
    for method in [ZOH, TUSTIN, Discretization::FirstOrderHold] {
        let mut a = FilterBank::<f64, 1, 6>::new(lp.state_space().discretize(dt, method).unwrap());
        let mut b = FilterBank::<f64, 2, 6>::new(bp.state_space().discretize(dt, method).unwrap());
        a.reset_to_steady_state(&u).unwrap();
        b.reset_to_steady_state(&u).unwrap();
        for _ in 0..100 {
            assert!(amax(&(a.step(&u) - u)) < 1e-12);
            assert!(amax(&b.step(&u)) < 1e-12);
        }
    }
    // A series resets both sections: LowPass1 · LowPass1 passes the constant through.
    let d = lp.state_space().discretize(dt, ZOH).unwrap();
    let mut s = Series::new(
        FilterBank::<f64, 1, 6>::new(d),
        FilterBank::<f64, 1, 6>::new(d),
    );
    s.reset_to_steady_state(&u).unwrap();
    assert!(amax(&(s.step(&u) - u)) < 1e-12);
}

transfer_function! {
    /// An integrator with a lag: a pole at s = 0, so no steady state for a constant input.
    LaggedIntegrator { k } = k / (s * (s + k));
}

#[test]
fn integrator_has_no_steady_state() {
    let d = LaggedIntegrator::new(10.0)
        .state_space()
        .discretize(1e-3, ZOH)
        .unwrap();
    let mut bank = FilterBank::<f64, 2, 1>::new(d);
    assert!(bank
        .reset_to_steady_state(&SVector::<f64, 1>::new(1.0))
        .is_err());
    assert!(!LaggedIntegrator::new(10.0).is_stable());
    assert!(LowPass1::new(10.0).is_stable());
    assert!(!LowPass1::new(-10.0).is_stable());
}

/// Bad cut-offs and periods are errors naming the value, never a silently unstable filter.
#[test]
fn cutoff_validation() {
    assert!(matches!(
        LowPass1::<f64>::from_cutoff_hz(500.0, 1e-3),
        Err(CutoffError::AboveNyquist { hz, .. }) if hz == 500.0
    ));
    assert!(matches!(
        LowPass1::<f64>::from_cutoff_hz(-1.0, 1e-3),
        Err(CutoffError::NotPositive { .. })
    ));
    assert!(matches!(
        LowPass1::<f64>::from_cutoff_hz(f64::NAN, 1e-3),
        Err(CutoffError::NotPositive { .. })
    ));
    assert!(matches!(
        LowPass1::<f64>::from_cutoff_hz(10.0, 0.0),
        Err(CutoffError::InvalidPeriod { .. })
    ));
    assert!(matches!(
        BandPass2::<f64>::from_band_hz(19.5, 4.6, 1e-3),
        Err(CutoffError::EmptyBand { .. })
    ));
    assert!(matches!(
        BandPass2::<f64>::from_band_hz(4.6, 600.0, 1e-3),
        Err(CutoffError::AboveNyquist { name: "high", .. })
    ));
    let msg = LowPass1::<f64>::from_cutoff_hz(500.0, 1e-3)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("500") && msg.contains("Nyquist"), "{msg}");
    let ss = LowPass1::new(10.0).state_space();
    assert!(matches!(
        ss.discretize(-1e-3, ZOH),
        Err(DiscretizeError::InvalidPeriod { .. })
    ));
    assert!(matches!(
        ss.discretize(f64::NAN, ZOH),
        Err(DiscretizeError::InvalidPeriod { .. })
    ));
    assert!(matches!(
        ss.discretize(
            1e-3,
            Discretization::Tustin {
                prewarp_hz: Some(500.0)
            }
        ),
        Err(DiscretizeError::InvalidPrewarp { .. })
    ));
    assert!(matches!(
        LowPass1::new(f64::INFINITY)
            .state_space()
            .discretize(1e-3, ZOH),
        Err(DiscretizeError::NotFinite)
    ));
}

/// f32 runs the same filters: the BPOB filter in f32 follows the f64 one within 1e-5 of the peak.
#[test]
fn f32_matches_f64() {
    let dt = 1e-3;
    let f64_d = BandPass2::<f64>::from_band_hz(4.6, 19.5, dt)
        .unwrap()
        .state_space()
        .discretize(dt, Discretization::FirstOrderHold)
        .unwrap();
    let f32_d = BandPass2::<f32>::from_band_hz(4.6, 19.5, dt)
        .unwrap()
        .state_space()
        .discretize(dt as f32, Discretization::FirstOrderHold)
        .unwrap();
    let u = test_signal(2000, dt);
    let y64 = run(f64_d, &u);
    let mut bank = FilterBank::<f32, 2, 1>::new(f32_d);
    let peak = y64.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, &x) in u.iter().enumerate() {
        let y = bank.step(&SVector::<f32, 1>::new(x as f32))[0] as f64;
        assert!((y - y64[k]).abs() < 1e-5 * peak, "k={k}: {y} vs {}", y64[k]);
    }
}
