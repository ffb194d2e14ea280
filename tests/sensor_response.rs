//! Issue 16: the delay and low-pass of a late, smoothed torque channel are fitted together.
//! The logged torque is the model's torque (a sum of sines, 0.3–4 Hz, as arm motions are)
//! through a first-order low-pass of T and a pure delay of d, plus noise; the fit starts
//! from the single lag a cross-correlation finds (≈ d + T) and must recover d to one sample
//! and T to 2 ms, also after a non-finite sample. Expected values: the d and T the data
//! were made with.

use nalgebra::SVector;
use robots::identify::sensor_response::SensorFit;

type V2 = SVector<f64, 2>;

/// Σ a·sin(2π f t + φ) over `parts` (a, f Hz, φ), 20 000 samples of `dt`.
fn sines(parts: [&[(f64, f64, f64)]; 2], dt: f64) -> Vec<V2> {
    let at = |p: &[(f64, f64, f64)], t: f64| -> f64 {
        p.iter()
            .map(|(a, f, phi)| a * (2.0 * std::f64::consts::PI * f * t + phi).sin())
            .sum()
    };
    (0..20_000)
        .map(|k| {
            let t = k as f64 * dt;
            V2::new(at(parts[0], t), at(parts[1], t))
        })
        .collect()
}

/// `x` through a first-order low-pass of `time_constant` (exact for a held input; at rest
/// before the first sample).
fn lowpassed(x: &[V2], time_constant: f64, dt: f64) -> Vec<V2> {
    let a = (-dt / time_constant).exp();
    let mut y = x[0];
    x.iter()
        .map(|m| {
            y = y * a + m * (1.0 - a);
            y
        })
        .collect()
}

/// Deterministic noise: 1 % of the signal.
fn noise(k: usize) -> f64 {
    0.03 * ((k as f64 * 12.9898).sin() * 43_758.545).fract()
}

fn made(d_samples: usize, t_sensor: f64, dt: f64) -> SensorFit<2> {
    let model = sines(
        [
            &[(3.0, 0.3, 0.0), (1.0, 2.1, 0.0)],
            &[(2.0, 0.7, 1.0), (0.5, 4.0, std::f64::consts::FRAC_PI_2)],
        ],
        dt,
    );
    let smoothed = lowpassed(&model, t_sensor, dt);
    let mut fit = SensorFit::<2>::new();
    fit.start_log();
    for k in 0..model.len() {
        let logged = smoothed[k.saturating_sub(d_samples)];
        fit.add(
            &model[k],
            &(logged + V2::repeat(noise(k))),
            &[k >= d_samples; 2],
        );
    }
    fit
}

#[test]
fn delay_and_lowpass_are_recovered() {
    for (d, t_sensor, dt) in [(61usize, 0.0117, 1e-3), (40, 0.03, 1e-3), (6, 0.02, 1e-2)] {
        let fit = made(d, t_sensor, dt);
        let start = d as f64 * dt + t_sensor;
        let r = fit.fit(dt, &[0, 1], start, 0.2, 0.05).expect("a fit");
        assert!(
            (r.delay - d as f64 * dt).abs() <= 1.01 * dt,
            "d {d}, T {t_sensor}: delay {}",
            r.delay
        );
        assert!(
            (r.time_constant - t_sensor).abs() <= 0.002f64.max(dt),
            "d {d}, T {t_sensor}: time constant {}",
            r.time_constant
        );
        assert!(r.ratio.is_finite() && r.ratio < 0.2, "{r:?}");
    }
    // A non-finite sample is held and left out: the same fit.
    let mut fit = made(61, 0.0117, 1e-3);
    fit.add(
        &V2::repeat(f64::NAN),
        &V2::repeat(f64::INFINITY),
        &[true; 2],
    );
    let r = fit.fit(1e-3, &[0, 1], 0.0727, 0.2, 0.05).expect("a fit");
    assert!(
        (r.delay - 0.061).abs() <= 1.01e-3 && (r.time_constant - 0.0117).abs() <= 0.002,
        "{r:?}"
    );
    // No joints, or no samples: no fit.
    assert!(made(10, 0.01, 1e-3)
        .fit(1e-3, &[], 0.0, 0.2, 0.05)
        .is_none());
    assert!(SensorFit::<2>::new()
        .fit(1e-3, &[0], 0.0, 0.2, 0.05)
        .is_none());
}

/// A joint whose logged torque is its model's 0.4 s later (beyond the 0.2 s searched) fits
/// better and better up to the longest lag: it says nothing of the delay, and the fit of the
/// other joint (61 ms through 11.7 ms) must come out as without it, to one sample and 2 ms.
#[test]
fn a_joint_late_beyond_the_range_does_not_pull_the_fit() {
    let dt = 1e-3;
    let model = sines(
        [&[(3.0, 0.3, 0.0), (1.0, 2.1, 0.0)], &[(2.0, 0.2, 1.0)]],
        dt,
    );
    let smoothed = lowpassed(&model, 0.0117, dt);
    let mut fit = SensorFit::<2>::new();
    fit.start_log();
    for k in 0..model.len() {
        let logged = V2::new(
            smoothed[k.saturating_sub(61)][0] + noise(k),
            model[k.saturating_sub(400)][1] + noise(k + 7),
        );
        fit.add(&model[k], &logged, &[k >= 400; 2]);
    }
    let r = fit.fit(dt, &[0, 1], 0.0727, 0.2, 0.05).expect("a fit");
    assert!(
        (r.delay - 0.061).abs() <= 1.01e-3 && (r.time_constant - 0.0117).abs() <= 0.002,
        "{r:?}"
    );
}
