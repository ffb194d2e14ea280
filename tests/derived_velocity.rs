//! Logs without q̇ (issue 37, finding 3): the reader fits each velocity as the least-squares
//! slope of q over ±10 ms (`tauwatch::log::SLOPE_HALF_WIDTH`), and a detector calibrated with
//! the logged velocities finds on the same logs read without them what it finds with them,
//! never a whole-log event. With central differences the friction session's `test_02` was one
//! collision from 0.05 s to its end.

mod common;

use common::cli::{calibrate_friction_session, episodes, run, s, session};
use tauwatch::log::read_log_with;
use tauwatch::settings::InputSection;

/// `[input]` naming t, q and τ only: velocities come from the positions.
const WITHOUT_QD: &str =
    "\n[input]\nformat = \"custom\"\ntime = \"t\"\nq = \"q{j}\"\ntau = \"tau{j}\"\n";

/// Every test log of the friction session gives, read without its q̇, the episodes it gives
/// with it: the same count and kinds, each detected within 10 ms of its twin, none longer
/// than 1.5 s (the longest labelled push is 1.2 s).
#[test]
fn a_log_without_velocities_gives_the_episodes_of_the_log_with_them() {
    let tmp = tempfile::tempdir().unwrap();
    let detector = calibrate_friction_session(tmp.path());
    let without = tmp.path().join("without_qd.toml");
    let text = std::fs::read_to_string(&detector).unwrap();
    std::fs::write(&without, text + WITHOUT_QD).unwrap();
    for name in ["test_00", "test_01", "test_02", "test_03"] {
        let log = session("friction").join(format!("{name}.csv.gz"));
        let of = |config: &std::path::Path| {
            let (code, out, err) = run(&["observe", "--config", s(config), "--json", s(&log)]);
            assert_eq!(code, 0, "{name}: {err}");
            episodes(&out)
        };
        let (with, derived) = (of(&detector), of(&without));
        assert_eq!(
            with.len(),
            derived.len(),
            "{name}: {with:?} against {derived:?}"
        );
        for ((_, a), (_, b)) in with.iter().zip(&derived) {
            assert_eq!(a.kind, b.kind, "{name}: {a:?} against {b:?}");
            assert!(
                (a.t_detect - b.t_detect).abs() <= 0.010,
                "{name}: {a:?} against {b:?}"
            );
            let length = b.t_end.unwrap() - b.t_start;
            assert!(length < 1.5, "{name}: an episode of {length} s: {b:?}");
        }
    }
}

/// The fitted velocity against the true one on a log written for it: 1 kHz, q_j = sin(ω t +
/// j) with ω = 2π·0.25 rad/s (1.6 rad/s at most), positions with uniform noise of σ = 1e-5 rad,
/// a 0.2 s gap at 2 s (two segments). Away from the segments' ends the fit's RMS error is
/// under 6e-4 rad/s, where the central difference's noise is σ/(√2·dt) = 7.1e-3 (its expected
/// value; measured here too), and within 10 ms of an end, where the quadratic takes over,
/// under 3e-3; so no sample's velocity is off by more than 1.5e-2 (the old one-sided
/// difference's noise at the ends was σ·√2/dt = 1.4e-2).
#[test]
fn the_fitted_velocity_follows_the_true_one() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("sine.csv");
    let w = 2.0 * std::f64::consts::PI * 0.25;
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        // Uniform on ±√3·σ: standard deviation σ = 1e-5.
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * 3f64.sqrt() * 1e-5
    };
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6,tau1,tau2,tau3,tau4,tau5,tau6\n");
    let times: Vec<f64> = (0..4000)
        .map(|k| k as f64 * 1e-3)
        .filter(|t| !(2.0..2.2).contains(t))
        .collect();
    for &t in &times {
        let q: Vec<String> = (0..6)
            .map(|j| format!("{}", (w * t + j as f64).sin() + noise()))
            .collect();
        text.push_str(&format!("{t},{},0,0,0,0,0,0\n", q.join(",")));
    }
    std::fs::write(&path, text).unwrap();
    let input: InputSection = toml::from_str(&WITHOUT_QD.replace("\n[input]\n", "")).unwrap();
    let fitted = read_log_with::<6>(&path, &input.column_map().unwrap()).unwrap();
    assert_eq!(fitted.len(), times.len());
    let near_end = |t: f64| t < 0.01 || (1.99..2.21).contains(&t) || t > 3.989;
    let (mut inner, mut ends, mut central) = ((0.0, 0), (0.0, 0), (0.0, 0));
    for (k, smp) in fitted.iter().enumerate() {
        for j in 0..6 {
            let truth = w * (w * smp.t + j as f64).cos();
            let e = smp.qd[j] - truth;
            assert!(e.abs() < 1.5e-2, "q{} at {} s: {e}", j + 1, smp.t);
            let acc = if near_end(smp.t) {
                &mut ends
            } else {
                &mut inner
            };
            acc.0 += e * e;
            acc.1 += 1;
            if k > 0 && k + 1 < fitted.len() && !near_end(smp.t) {
                let d = (fitted[k + 1].q[j] - fitted[k - 1].q[j]) / 2e-3 - truth;
                central.0 += d * d;
                central.1 += 1;
            }
        }
    }
    let rms = |(s, n): (f64, usize)| (s / n as f64).sqrt();
    let (inner, ends, central) = (rms(inner), rms(ends), rms(central));
    assert!(inner < 6e-4, "inner RMS {inner}");
    assert!(ends < 3e-3, "RMS within 10 ms of an end {ends}");
    assert!(
        (central - 7.07e-3).abs() < 0.1 * 7.07e-3,
        "the central difference's RMS {central}: the noise is not what the test meant"
    );
}
