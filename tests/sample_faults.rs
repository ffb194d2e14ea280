//! Inputs that must not blind the monitor: non-finite and absurd samples are rejected,
//! reported and bridged; the monitor keeps detecting and never turns a NaN into a number; a long
//! outage restarts the observers; `reset`; and `step_block` gives the outputs of `step`.

mod common;

use common::arm::{impact_run, monitor, V6};
use common::finite::amax;
use observer_core::{EpisodeKind, Sample, Signal};

/// Item 8: NaN in q, +∞ in τ, NaN in q̇ and a 1e9 N·m spike, one sample each, before an impact:
/// each is rejected and reported (bridged by the last valid sample), every output stays finite,
/// nothing is detected before the impact, the impact is a collision within 10 ms, and the
/// episodes' JSON parses with no NaN or infinity in it.
#[test]
fn bad_samples_are_rejected_and_the_monitor_keeps_detecting() {
    let run = impact_run();
    let mut m = monitor();
    let mut faults = Vec::new();
    let mut episodes = Vec::new();
    for (k, s) in run.iter().enumerate() {
        let (mut q, mut qd, mut tau) = (s.q, s.qd, s.tau);
        match k {
            1000 => q[1] = f64::NAN,
            1200 => tau[2] = f64::INFINITY,
            1400 => qd[0] = f64::NAN,
            1500 => tau[4] = 1e9,
            _ => {}
        }
        let out = m.step(&q, &qd, &tau);
        assert!(
            amax(&out.lpob).is_finite()
                && amax(&out.bpob).is_finite()
                && amax(&out.impact).is_finite(),
            "sample {k}"
        );
        if let Some(f) = out.fault {
            faults.push((k, f));
        }
        episodes.extend(out.closed);
    }
    episodes.extend(m.finish());
    let at: Vec<(usize, Signal, usize, bool)> = faults
        .iter()
        .map(|(k, f)| (*k, f.signal, f.joint, f.bridged))
        .collect();
    assert_eq!(
        at,
        [
            (1000, Signal::Position, 2, true),
            (1200, Signal::Torque, 3, true),
            (1400, Signal::Velocity, 1, true),
            (1500, Signal::Torque, 5, true)
        ]
    );
    assert_eq!(episodes.len(), 1, "{episodes:?}");
    assert_eq!(episodes[0].kind, EpisodeKind::Collision);
    assert!(episodes[0].t_detect >= 2.6 && episodes[0].t_detect <= 2.61);
    let json = serde_json::to_string(&episodes[0]).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"));
    let back: observer_core::Episode<f64, 6> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, episodes[0], "an episode survives JSON unchanged");
}

/// A 50 ms outage (all NaN): the first five samples are bridged, then the observers stop and
/// restart at the next valid sample; no false alarm follows the restart and the later impact is
/// still detected. `reset` returns the monitor to its constructed state (same outputs again).
#[test]
fn a_long_outage_restarts_the_observers_and_reset_starts_over() {
    let run = impact_run();
    let mut m = monitor();
    let mut bridged = 0;
    let mut stopped = 0;
    let mut episodes = Vec::new();
    let nan = V6::repeat(f64::NAN);
    for (k, s) in run.iter().enumerate() {
        let out = if (1500..1550).contains(&k) {
            m.step(&nan, &nan, &nan)
        } else {
            m.step(&s.q, &s.qd, &s.tau)
        };
        assert!(amax(&out.lpob).is_finite());
        match out.fault {
            Some(f) if f.bridged => bridged += 1,
            Some(_) => stopped += 1,
            None => {}
        }
        episodes.extend(out.closed);
    }
    episodes.extend(m.finish());
    assert_eq!((bridged, stopped), (5, 45));
    assert_eq!(episodes.len(), 1, "{episodes:?}");
    assert_eq!(episodes[0].kind, EpisodeKind::Collision);

    m.reset();
    let mut fresh = monitor();
    for s in run.iter().take(800) {
        let a = m.step(&s.q, &s.qd, &s.tau);
        let b = fresh.step(&s.q, &s.qd, &s.tau);
        assert_eq!(a.lpob, b.lpob);
        assert_eq!(a.impact, b.impact);
    }
}

/// `step_block` (the dynamics of four samples at once, in SIMD lanes) gives the outputs of `step`
/// one by one, compared with `==` field by field (events and episodes included), on the impact
/// run with single bad samples and a 50 ms outage, cut into blocks of irregular lengths (so
/// that bridged, stopped and restarted samples fall inside a batch of four and in the
/// remainders). The sink sees the sample of each output, and `try_step_block` stops at the sink's
/// first error.
#[test]
fn step_block_equals_step_one_by_one() {
    let run = impact_run();
    let nan = V6::repeat(f64::NAN);
    let samples: Vec<Sample<f64, 6>> = run
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let (mut q, mut qd, mut tau) = (s.q, s.qd, s.tau);
            match k {
                1001 => q[1] = f64::NAN,
                1202 => tau[2] = f64::INFINITY,
                1403 => qd[0] = f64::NAN,
                1500 => tau[4] = 1e9,
                1700..=1749 => (q, qd, tau) = (nan, nan, nan),
                _ => {}
            }
            Sample::new(s.t, q, qd, tau)
        })
        .collect();
    let mut one = monitor();
    let expected: Vec<_> = samples
        .iter()
        .map(|s| one.step(&s.q, &s.qd, &s.tau))
        .collect();
    assert!(expected.iter().any(|o| o.closed.is_some()));
    assert!(expected.iter().any(|o| o.fault.is_some_and(|f| !f.bridged)));

    let mut m = monitor();
    let mut got = Vec::new();
    let mut at = 0;
    for len in [1usize, 2, 3, 4, 5, 7, 64, 1023, 4, 9].iter().cycle() {
        if at >= samples.len() {
            break;
        }
        let end = (at + len).min(samples.len());
        m.step_block(&samples[at..end], |s, o| {
            assert!(
                std::ptr::eq(s, &samples[got.len()]),
                "the sample of this output"
            );
            got.push(*o);
        });
        at = end;
    }
    assert_eq!(got.len(), expected.len());
    for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
        // A fault's value may be NaN: compare it bit for bit, the rest with `==`.
        let fault = |o: &observer_core::MonitorOutput<f64, 6>| {
            o.fault
                .map(|f| (f.signal, f.joint, f.bridged, f.value.to_bits()))
        };
        let same = a.t == b.t
            && a.lpob_thresholds == b.lpob_thresholds
            && a.lpob == b.lpob
            && a.bpob == b.bpob
            && a.impact == b.impact
            && a.priority == b.priority
            && a.event == b.event
            && a.closed == b.closed
            && fault(a) == fault(b);
        assert!(same, "sample {k}: {a:?} != {b:?}");
    }
    assert_eq!(m.finish(), one.finish());

    let mut m = monitor();
    let mut seen = 0;
    let r = m.try_step_block(&samples[..100], |_, _| {
        seen += 1;
        if seen == 10 {
            Err("full disk")
        } else {
            Ok(())
        }
    });
    assert_eq!((r, seen), (Err("full disk"), 10));
}

/// A calibration log with a logger's bad samples (`nan` torques, a 20-sample run of them)
/// calibrates as the same log without them, bridged as the monitor bridges them (issue 17):
/// every threshold finite and within 5 % of the clean log's (the clean session's calib_free:
/// no noise, so the bridged samples' hold is all that differs).
#[test]
fn bad_samples_in_a_calibration_log_are_bridged() {
    use tauwatch::workflow::{fit_detector, no_friction, CalibrationSetup};
    let dir = common::cli::session("clean");
    let clean = tauwatch::log::read_log::<6>(&dir.join("calib_free.csv.gz")).unwrap();
    let mut bad = clean.clone();
    for k in [3000, 7000].into_iter().chain(12_000..12_020) {
        bad[k].tau[1] = f64::NAN;
    }
    let setup = CalibrationSetup::new(robots::model::builtin::UR5, no_friction(), 1e-3);
    let options = observer_core::CalibrationOptions::default();
    let a = fit_detector(&setup, &[(&clean, &[])], options)
        .unwrap()
        .calibration;
    let b = fit_detector(&setup, &[(&bad, &[])], options)
        .unwrap()
        .calibration;
    for (x, y) in [
        (a.lpob.rest, b.lpob.rest),
        (a.lpob.moving, b.lpob.moving),
        (a.impact.rest, b.impact.rest),
    ] {
        for j in 0..6 {
            assert!(
                y[j].is_finite() && (y[j] / x[j] - 1.0).abs() < 0.05,
                "joint {}: {} vs {}",
                j + 1,
                y[j],
                x[j]
            );
        }
    }
}
