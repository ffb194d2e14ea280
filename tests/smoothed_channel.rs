//! A torque channel smoothed by its sensor (a first-order low-pass): the monitor's matching
//! low-pass on the model side removes the lag's residual, and a channel restarted mid-motion
//! has no transient. Expected values come from the simulator's ground truth τ_ext = Jᵀ F
//! through the same sensor (split from `observer.rs`).

#[path = "common/finite.rs"]
mod finite;
use finite::{amax, nan_max};
#[path = "common/residuals.rs"]
mod residuals;
#[path = "common/sim.rs"]
mod sim;

use filters::LowPass1;
use observer_core::{NoFriction, ObserverDynamics, ObserverOptions, ObserverStart};
use residuals::{dynamics, filtered_truth, options, V6};
use sim::{force, impact, max_abs, push, run, DT};

/// `xs` through a torque sensor's first-order low-pass of time constant `t_sensor` (s), the
/// exact discretization of the held 1 kHz torque, started at its steady state for `xs[0]`.
fn sensor_smoothed(xs: &[V6], t_sensor: f64) -> Vec<V6> {
    let a = (-DT / t_sensor).exp();
    let mut y = xs[0];
    xs.iter()
        .map(|x| {
            y = y * a + x * (1.0 - a);
            y
        })
        .collect()
}

/// Issue 16, item 6: a smoothed torque channel (T = 20 ms, the low-pass running since the
/// log began) and an observer that restarts mid-motion (t = 1.5 s, |q̇| up to 0.3 rad/s, as
/// after a gap). The logged torque's low-pass has its whole history; the model's side must
/// too, so the sensor's low-pass is on the model's terms before the convolutions that begin at
/// the restart. What is left is the low-pass's unknown history: it starts at the terms' steady
/// state, so the momentum's low-pass starts without the lagged dynamic torque the logged
/// torque still holds, e₀ = |L·τ(t₀) − (G − Cᵀq̇)(t₀)|, a mismatch decaying with T through f,
/// at most e₀. Measured over the next 0.5 s: 0.49 N·m for e₀ = 0.92; with the low-pass after
/// the convolutions, started with them, 20.8 N·m, the model torque's whole rise through the
/// lag (on the reallike `sensor_delay` session at a gap, a false contact after the warm-up).
#[test]
fn a_smoothed_channel_restarted_mid_motion_has_no_transient() {
    let samples = run(&[], 2.0);
    let t_sensor = 0.02;
    let logged = sensor_smoothed(&samples.iter().map(|s| s.tau).collect::<Vec<_>>(), t_sensor);
    let k0 = 1500;
    assert!(
        amax(&samples[k0].qd) > 0.1,
        "the arm must be moving at the restart"
    );
    let moving = ObserverOptions {
        start: ObserverStart::Moving,
        ..options()
    };
    let mut m = filters::paper::paper_residuals(dynamics(), NoFriction, moving)
        .unwrap()
        .with_torque_lowpass(t_sensor)
        .unwrap();
    let worst = max_abs(
        samples[k0..]
            .iter()
            .zip(&logged[k0..])
            .map(|(s, tau)| amax(&m.step(&s.q, &s.qd, tau).lpob)),
    );
    // What the low-pass's history held beyond what a steady state at t₀ gives: the logged
    // torque less the model's static terms (the lagged Ṗ the momentum's low-pass starts
    // without).
    let terms = dynamics().observer_terms(&samples[k0].q, &samples[k0].qd);
    let lag = amax(&(logged[k0] - terms.gravity + terms.coriolis_transpose));
    println!(
        "smoothed channel restarted mid-motion: largest |r| {worst:.2} N·m, the lag's e₀ {lag:.2}"
    );
    assert!(lag > 0.1, "the torque changes at the restart: {lag}");
    assert!(worst.is_finite() && worst <= lag, "{worst} vs {lag}");
}

/// Issue 16: a torque channel logged through a first-order low-pass (a joint-torque sensor,
/// T = 15 ms, the exact discretization of the 1 kHz held torque). With
/// `with_torque_lowpass(T)` the model's side passes through the same low-pass and the LPOB
/// residual tracks L·(f * τ_ext) (the reference: the FOH filter bank on the simulator's τ_ext,
/// then the same low-pass) within 1 % of its peak, the tolerance of the unsmoothed case above;
/// without it the residual carries the model torque's change over the lag, ≥ 10× that error.
#[test]
fn a_smoothed_torque_channel_is_matched_by_smoothing_the_model() {
    let samples = run(
        &[
            force(3, push(0.8, 1.0, 40.0), true),
            force(3, impact(2.3, 0.02, 150.0), true),
        ],
        3.0,
    );
    let t_sensor = 0.015;
    let f = LowPass1::<f64>::from_cutoff_hz(19.5, DT).unwrap();
    let truth = sensor_smoothed(&filtered_truth(&f, &samples), t_sensor);
    let logged = sensor_smoothed(&samples.iter().map(|s| s.tau).collect::<Vec<_>>(), t_sensor);
    let run_with_lowpass = |time_constant: f64| -> (f64, f64) {
        let mut m = filters::paper::paper_residuals(dynamics(), NoFriction, options())
            .unwrap()
            .with_torque_lowpass(time_constant)
            .unwrap();
        let (mut err, mut peak) = (0.0f64, 0.0f64);
        for ((s, tau), want) in samples.iter().zip(&logged).zip(&truth) {
            let out = m.step(&s.q, &s.qd, tau);
            err = nan_max(err, amax(&(out.lpob - want)));
            peak = nan_max(peak, amax(want));
        }
        (err, peak)
    };
    let (with, peak) = run_with_lowpass(t_sensor);
    let (without, _) = run_with_lowpass(0.0);
    println!("smoothed channel: error {with:.3e} N·m with the low-pass, {without:.3} without; peak {peak:.2}");
    assert!(with < 0.01 * peak, "{with} vs peak {peak}");
    assert!(without > 10.0 * with, "{without} vs {with}");
    // A time constant outside [0, 1] s, or not finite, is refused.
    for bad in [-0.01, 2.0, f64::NAN] {
        assert!(
            filters::paper::paper_residuals(dynamics(), NoFriction, options())
                .unwrap()
                .with_torque_lowpass(bad)
                .is_err()
        );
    }
}
