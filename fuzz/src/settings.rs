//! The settings parsers on any bytes: the first byte picks `detector.toml`, a friction file or
//! a labels file. Checked: no panic; a detector file that reads is one the program can build
//! its monitor from (the settings were validated where they were parsed), and that monitor
//! gives finite residuals on a finite log; a friction file that reads gives a friction model
//! with finite torques; labels that read have finite, ordered intervals, on links 1..=6 once checked against the
//! arm (`check_labels`).

use nalgebra::SVector;
use tauwatch::filters::{BandPass2, LowPass1};
use tauwatch::log::{check_labels, read_labels, Sample};
use tauwatch::observer_core::{CollisionMonitor, JointFriction, ObserverOptions};
use tauwatch::robots::model::ripple::RippleDynamics;
use tauwatch::robots::ChainDynamics;
use tauwatch::settings::{DetectorFile, FrictionFile};
use tauwatch::workflow::replay_into;

type V6 = SVector<f64, 6>;

/// Runs the checks on one input.
pub fn check(data: &[u8]) {
    let Some((&selector, body)) = data.split_first() else {
        return;
    };
    match selector % 3 {
        0 => detector(body),
        1 => friction(body),
        _ => labels(body),
    }
}

fn detector(body: &[u8]) {
    let path = crate::scratch::file_with("detector.toml", body);
    let Ok(file) = DetectorFile::read(&path) else {
        return;
    };
    // Only built-in arms: a fuzzed `urdf = "…"` would name any file on the machine.
    let Some(arm) = file.robot.builtin else {
        return;
    };
    if let Some(input) = &file.input {
        let _ = input.column_map();
    }
    let model = file.apply_model(&arm.model());
    let dt = file.dt;
    let lpob = LowPass1::from_cutoff_hz(file.filters.lpob_hz, dt)
        .expect("a validated file's low-pass discretizes");
    let bpob = BandPass2::from_band_hz(file.filters.bpob_low_hz, file.filters.bpob_high_hz, dt)
        .expect("a validated file's band-pass discretizes");
    let monitor = CollisionMonitor::new(
        RippleDynamics::new(ChainDynamics::new(model), file.ripple),
        file.friction,
        lpob,
        bpob,
        ObserverOptions::new(dt),
        file.supervisor,
    )
    .expect("a validated file builds its monitor")
    .with_impact_band_hz(file.filters.impact_band_hz)
    .expect("a validated file's impact band is valid");
    let mut monitor = match file.startup {
        Some(o) => monitor
            .with_startup_correction(o)
            .expect("a validated file's start-up correction is valid"),
        None => monitor,
    };
    // A second of a slow sine on every joint.
    let log: Vec<Sample<6>> = (0..(1.0 / dt).min(2000.0) as usize)
        .map(|k| {
            let t = k as f64 * dt;
            Sample {
                t,
                q: V6::repeat(0.3 * (2.0 * t).sin()),
                qd: V6::repeat(0.6 * (2.0 * t).cos()),
                tau: V6::repeat(1.0),
            }
        })
        .collect();
    let _ = replay_into(&mut monitor, &log, |s, out| {
        assert!(
            out.lpob
                .iter()
                .chain(out.bpob.iter())
                .all(|x| x.is_finite()),
            "a validated file gives a non-finite residual at t = {}",
            s.t
        );
    });
}

fn friction(body: &[u8]) {
    let path = crate::scratch::file_with("friction.toml", body);
    let Ok(file) = FrictionFile::read(&path) else {
        return;
    };
    let model = file.model(1e-3);
    for v in [-2.0, -1e-4, 0.0, 1e-4, 2.0] {
        let tau = model.friction(&V6::repeat(v));
        assert!(
            tau.iter().all(|x| x.is_finite()),
            "a validated friction file gives {tau:?} at {v} rad/s"
        );
    }
}

fn labels(body: &[u8]) {
    let path = crate::scratch::file_with("labels.csv", body);
    let Ok(labels) = read_labels(&path) else {
        return;
    };
    for l in &labels {
        assert!(
            l.t_start.is_finite() && l.t_end.is_finite() && l.t_start <= l.t_end,
            "{l:?}"
        );
        assert!(l.link >= 1, "{l:?}");
    }
    // The arm's size and the log's span are known only with the log: `check_labels` (what
    // calibrate runs next) refuses a link the arm lacks.
    if check_labels(&path, &labels, (0.0, 1e9), 6).is_ok() {
        for l in &labels {
            assert!((1..=6).contains(&l.link), "{l:?} passed check_labels");
        }
    }
}
