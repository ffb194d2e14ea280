//! Property g of issue 2: the filters and their discretizations against scipy.signal 1.17.1
//! (`tests/fixtures/filters.json`, see its README): continuous coefficients and state space,
//! discrete (A, B, C, D), discrete transfer functions, and filtered outputs sample by sample.
//! The first-order hold is checked against `y_cont`, scipy's `lsim` (the continuous response to
//! the linearly interpolated input), which FOH reproduces exactly at the samples.
//! Tolerance: normwise relative error ≤ 1e-9 everywhere (the reference's own forms agree to 4e-11).

mod common;

use common::{fixture, mat_f64, rel_err, vec_f64};
use filters::{BandPass2, ButterworthBandPass4, ButterworthLowPass2, LowPass1};
use nalgebra::SVector;
use observer_core::{
    transfer_function, ChannelFilter, ContinuousStateSpace, ConvolutionFilter, Discretization,
    FilterBank, TransferFunction,
};

transfer_function! {
    /// scipy's `butter(4, [w1, w2], 'bandpass', analog=True)`: the 4th-order prototype
    /// (p² + 2cos(π/8) p + 1)(p² + 2cos(3π/8) p + 1), 2cos(π/8) = √(2+√2), under
    /// p = (s² + w1 w2)/((w2 − w1) s).
    ButterworthBandPass8 { w1, w2 } = (w2 - w1)^4 * s^4 /
        (((s^2 + w1 * w2)^2 + sqrt(2 + sqrt(2)) * (w2 - w1) * s * (s^2 + w1 * w2) + (w2 - w1)^2 * s^2)
       * ((s^2 + w1 * w2)^2 + sqrt(2 - sqrt(2)) * (w2 - w1) * s * (s^2 + w1 * w2) + (w2 - w1)^2 * s^2));
}

const TOL: f64 = 1e-9;

/// Continuous num_s (descending, padded to N+1) of a strictly proper F.
fn num_s<const N: usize>(f: &impl TransferFunction<f64, N>) -> Vec<f64> {
    let mut v = vec![0.0];
    v.extend(f.numerator());
    v
}

fn den_s<const N: usize>(f: &impl TransferFunction<f64, N>) -> Vec<f64> {
    let mut v = vec![1.0];
    v.extend(f.denominator());
    v
}

fn flat<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Vec<f64> {
    // Row-major, as the fixture stores matrices.
    (0..R)
        .flat_map(|i| (0..C).map(move |j| m[(i, j)]))
        .collect()
}

fn check_filter<const N: usize>(name: &str, f: &impl TransferFunction<f64, N>, check_tf: bool) {
    let data = fixture("filters.json");
    let reff = &data["filters"][name];
    let inputs = &data["inputs"];
    // Continuous coefficients; scipy strips leading zeros of num_s.
    let mut want_num = vec_f64(&reff["num_s"]);
    while want_num.len() < N + 1 {
        want_num.insert(0, 0.0);
    }
    let e = rel_err(&num_s(f), &want_num, 0.0);
    assert!(e <= TOL, "{name}: num_s rel err {e:e}");
    let e = rel_err(&den_s(f), &vec_f64(&reff["den_s"]), 0.0);
    assert!(e <= TOL, "{name}: den_s rel err {e:e}");

    // scipy's tf2ss is the controller canonical form.
    let ss: ContinuousStateSpace<f64, N> = f.companion_state_space();
    let css = &reff["continuous_ss"];
    let flat_ref = |k: &str, j: &serde_json::Value| -> Vec<f64> {
        mat_f64(&j[k]).into_iter().flatten().collect()
    };
    assert!(
        rel_err(&flat(&ss.a), &flat_ref("A", css), 0.0) <= TOL,
        "{name}: A"
    );
    assert!(
        rel_err(&flat(&ss.b), &flat_ref("B", css), 0.0) <= TOL,
        "{name}: B"
    );
    assert!(
        rel_err(&flat(&ss.c), &flat_ref("C", css), 0.0) <= TOL,
        "{name}: C"
    );

    for (key, disc) in reff["discrete"].as_object().unwrap() {
        let dt = disc["dt"].as_f64().unwrap();
        let method = match disc["method"].as_str().unwrap() {
            "zoh" => Discretization::ZeroOrderHold,
            "bilinear" => Discretization::Tustin { prewarp_hz: None },
            m => panic!("unknown method {m}"),
        };
        let d = ss.discretize(dt, method).unwrap();
        let a_ref = flat_ref("A", disc);
        let e = rel_err(&flat(&d.a), &a_ref, 0.0);
        assert!(e <= TOL, "{name} {key}: A rel err {e:e}");
        let e = rel_err(&flat(&d.b), &flat_ref("B", disc), 0.0);
        assert!(e <= TOL, "{name} {key}: B rel err {e:e}");
        let e = rel_err(&flat(&d.c), &flat_ref("C", disc), 0.0);
        assert!(e <= TOL, "{name} {key}: C rel err {e:e}");
        let d_ref = flat_ref("D", disc)[0];
        // D is zero for ZOH: compare absolutely against the size of C·B.
        assert!(
            (d.d - d_ref).abs() <= TOL * (d_ref.abs() + (d.c * d.b)[0].abs()),
            "{name} {key}: D"
        );

        if check_tf {
            let tf = d.transfer_function();
            let mut num = vec![tf.num_lead];
            num.extend(tf.num);
            let mut den = vec![1.0];
            den.extend(tf.den);
            let e = rel_err(&num, &vec_f64(&disc["num_z"]), 0.0);
            println!("{name} {key}: num_z {e:.1e}");
            assert!(e <= TOL, "{name} {key}: num_z rel err {e:e}");
            let e = rel_err(&den, &vec_f64(&disc["den_z"]), 0.0);
            println!("{name} {key}: den_z {e:.1e}");
            assert!(e <= TOL, "{name} {key}: den_z rel err {e:e}");
        }

        let u = vec_f64(&inputs[format!("{dt}").as_str()]);
        let mut bank = FilterBank::<f64, N, 1>::new(d);
        let y: Vec<f64> = u
            .iter()
            .map(|&x| bank.step(&SVector::<f64, 1>::new(x))[0])
            .collect();
        let e = rel_err(&y, &vec_f64(&disc["y"]), 0.0);
        println!(
            "{name} {key}: A {:.1e}, output {e:.1e}",
            rel_err(&flat(&d.a), &a_ref, 0.0)
        );
        assert!(e <= TOL, "{name} {key}: output rel err {e:e}");
    }
}

/// FOH against `y_cont` (scipy.signal.lsim of the interpolated input), relative 1e-9.
fn check_foh<const N: usize>(name: &str, f: &impl TransferFunction<f64, N>) {
    let data = fixture("filters.json");
    for (dt_key, y_cont) in data["filters"][name]["y_cont"].as_object().unwrap() {
        let dt: f64 = dt_key.parse().unwrap();
        let d = f
            .state_space()
            .discretize(dt, Discretization::FirstOrderHold)
            .unwrap();
        let u = vec_f64(&data["inputs"][dt_key.as_str()]);
        let mut bank = FilterBank::<f64, N, 1>::new(d);
        // lsim starts from continuous state 0 with the input ramping from u[0]: the FOH state is
        // shifted by the first input (ξ = x − dt·φ₂B·u).
        bank.set_continuous_state(&nalgebra::SMatrix::zeros(), &SVector::<f64, 1>::new(u[0]));
        let y: Vec<f64> = u
            .iter()
            .map(|&x| bank.step(&SVector::<f64, 1>::new(x))[0])
            .collect();
        let e = rel_err(&y, &vec_f64(y_cont), 0.0);
        println!("{name} foh@{dt_key} vs lsim: {e:.2e}");
        assert!(e <= TOL, "{name} foh@{dt_key}: rel err {e:e}");
    }
}

fn k_values() -> (f64, f64, f64) {
    let h = &fixture("filters.json")["header"];
    (
        h["K"].as_f64().unwrap(),
        h["K1"].as_f64().unwrap(),
        h["K2"].as_f64().unwrap(),
    )
}

#[test]
fn f1_lowpass_eq_16() {
    let (k, _, _) = k_values();
    check_filter("f1", &LowPass1::new(k), true);
    check_foh("f1", &LowPass1::new(k));
}

#[test]
fn f2_lowpass_derivative_eq_20() {
    let (k, _, _) = k_values();
    check_filter("f2", &LowPass1::new(k).derivative(), true);
    check_foh("f2", &LowPass1::new(k).derivative());
}

#[test]
fn f3_bandpass_eq_23() {
    let (_, k1, k2) = k_values();
    check_filter("f3", &BandPass2::new(k1, k2), true);
    check_foh("f3", &BandPass2::new(k1, k2));
}

#[test]
fn f4_bandpass_derivative_eq_25() {
    let (_, k1, k2) = k_values();
    check_filter("f4", &BandPass2::new(k1, k2).derivative(), true);
    check_foh("f4", &BandPass2::new(k1, k2).derivative());
}

#[test]
fn butterworth_lowpass_2() {
    let f = ButterworthLowPass2::<f64>::from_cutoff_hz(19.5, 0.004).unwrap();
    check_filter("butter_lp2", &f, true);
    check_foh("butter_lp2", &f);
}

#[test]
fn butterworth_bandpass_4_poles() {
    let f = ButterworthBandPass4::<f64>::from_band_hz(4.6, 19.5, 0.004).unwrap();
    check_filter("butter_bp_N2_order4", &f, true);
    check_foh("butter_bp_N2_order4", &f);
}

/// The 8-pole band-pass: its direct-form z coefficients are ill-conditioned (the reference
/// flags lfilter on them as off by 2e-4), so as the README advises only the state space and the
/// outputs are compared.
#[test]
fn butterworth_bandpass_8_poles_state_space() {
    let w = |hz: f64| 2.0 * std::f64::consts::PI * hz;
    let f = ButterworthBandPass8::new(w(4.6), w(19.5));
    check_filter("butter_bp_N4_order8", &f, false);
    check_foh("butter_bp_N4_order8", &f);
}

/// The scipy-speaking API (the filter-design issue, item 4) against the same fixtures:
/// `scipy_tf` gives scipy's continuous (b, a) layout, `Discretization::Bilinear` is scipy's
/// 'bilinear', `scipy_tf_discrete` gives `cont2discrete`'s (num_z, den_z), and
/// `Filter::filter`/`process_slice` reproduce the reference outputs (scipy's `lfilter`
/// semantics: zero initial state) — all to 1e-9 relative.
#[test]
fn scipy_layout_and_single_channel_filter() {
    use observer_core::filter::{scipy_tf, scipy_tf_discrete, Filter};
    let (_, k1, k2) = k_values();
    let f = BandPass2::new(k1, k2);
    let data = fixture("filters.json");
    let reff = &data["filters"]["f3"];
    let (b, a) = scipy_tf(&f);
    assert!(rel_err(&b, &vec_f64(&reff["num_s"]), 0.0) <= TOL);
    assert!(rel_err(&a, &vec_f64(&reff["den_s"]), 0.0) <= TOL);
    for (key, disc) in reff["discrete"].as_object().unwrap() {
        let dt = disc["dt"].as_f64().unwrap();
        let method = match disc["method"].as_str().unwrap() {
            "zoh" => Discretization::ZeroOrderHold,
            _ => Discretization::Bilinear,
        };
        let d = f.state_space().discretize(dt, method).unwrap();
        if method == Discretization::Bilinear {
            let t = f
                .state_space()
                .discretize(dt, Discretization::Tustin { prewarp_hz: None })
                .unwrap();
            assert_eq!(d, t, "Bilinear is Tustin without prewarping");
        }
        let (num, den) = scipy_tf_discrete(&d);
        assert!(
            rel_err(&num, &vec_f64(&disc["num_z"]), 0.0) <= TOL,
            "{key}: num_z"
        );
        assert!(
            rel_err(&den, &vec_f64(&disc["den_z"]), 0.0) <= TOL,
            "{key}: den_z"
        );
        let u = vec_f64(&data["inputs"][format!("{dt}").as_str()]);
        let y = Filter::new(d).filter(&u);
        assert!(
            rel_err(&y, &vec_f64(&disc["y"]), 0.0) <= TOL,
            "{key}: lfilter output"
        );
        let mut out = vec![0.0; u.len()];
        let mut g = Filter::design(&f, dt, method).unwrap();
        assert_eq!(g.process_slice(&u, &mut out), u.len());
        assert_eq!(out, y);
    }
}
