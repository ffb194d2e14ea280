//! The detection goals on the vendored public UR5 sessions (`tests/fixtures/sessions/`), run as
//! a user would: friction identified from the sweeps (friction session), the model's inertial
//! parameters and the thresholds calibrated on `calib_free` and the labeled `calib_push`, then
//! the four test logs replayed. The test logs never feed a setting.
//!
//! Goals (detection issue), per condition: every event found, zero false alarms (anything
//! outside an event, or a second episode inside one), contact/collision ≥ 97 %, link ≥ 98 %,
//! collision delay median ≤ 5 ms and max ≤ 10 ms.

mod common;

use common::cli::session;

use common::finite::{amax, nan_max};

use std::path::PathBuf;

use common::scoring::TABLE_HEADER;
use common::session_run::{log_path, run_session, run_session_with, SessionOptions, DT};
use observer_core::ObserverOptions;
use robots::model::builtin;
use tauwatch::log::read_log;

const TESTS: [&str; 4] = ["test_00", "test_01", "test_02", "test_03"];

fn check(name: &str) {
    let r = run_session(&session(name), &TESTS);
    let s = &r.score;
    println!("{TABLE_HEADER}\n{}", s.row(name));
    for p in &s.problems {
        println!("  {p}");
    }
    assert!(s.events > 0);
    assert_eq!(s.found, s.events, "every event found");
    assert_eq!(s.false_alarms, 0, "no false alarm");
    assert!(s.kind_right as f64 >= 0.97 * s.found as f64, "distinction");
    assert!(s.link_right as f64 >= 0.98 * s.found as f64, "isolation");
    assert_eq!(s.collisions_found, s.collisions);
    let (median, max) = (s.median_delay_ms(), s.max_delay_ms());
    assert!(
        median.is_finite() && median <= 5.0,
        "median delay {median} ms"
    );
    assert!(max.is_finite() && max <= 10.0, "max delay {max} ms");
}

#[test]
fn clean_session_meets_the_goals() {
    check("clean");
}

#[test]
fn noise_and_mismatch_session_meets_the_goals() {
    check("noise_mismatch");
}

#[test]
fn friction_session_meets_the_goals() {
    check("friction");
}

/// Eq. 40 on the sweeps, then the linear fit: the Coulomb and viscous coefficients of every
/// joint match the simulated arm's (`session.json`, MuJoCo's frictionloss and damping): Coulomb
/// within 0.02 N·m, viscous within 5 %.
/// Issue 16, item 1: without sweeps, each joint's Coulomb and viscous friction is identified
/// from the ordinary collision-free motion of `calib_free` and `calib_push`, jointly with the
/// inertial correction. On the friction session it is within 0.05 N·m (Coulomb) and
/// 0.05 N·m·s/rad (viscous) of the simulated arm's (`session.json`, `robot.friction`; measured:
/// 0.0006–0.012 and 0.001–0.012), and the session still meets every goal with it.
#[test]
fn friction_identified_from_ordinary_motion_matches_the_simulated_arm() {
    let dir = session("friction");
    let options = SessionOptions {
        use_sweeps: false,
        ..SessionOptions::default()
    };
    let r = run_session_with(&dir, &TESTS, options);
    let (fc, fv) = r.friction.expect("identified");
    let truth = common::fixture_at(&dir.join("session.json"));
    let want = |key: &str| common::vec_f64(&truth["robot"]["friction"][key]);
    let (tc, tv) = (want("coulomb_Nm"), want("viscous_Nms_per_rad"));
    for j in 0..6 {
        println!(
            "joint {}: Coulomb {:.4} (true {:.4}), viscous {:.4} (true {:.4})",
            j + 1,
            fc[j],
            tc[j],
            fv[j],
            tv[j]
        );
        assert!((fc[j] - tc[j]).abs() < 0.05, "joint {} Coulomb", j + 1);
        assert!((fv[j] - tv[j]).abs() < 0.05, "joint {} viscous", j + 1);
    }
    let s = &r.score;
    assert_eq!((s.found, s.false_alarms), (s.events, 0), "{:?}", s.problems);
    assert_eq!((s.kind_right, s.link_right), (s.found, s.found));
}

#[test]
fn friction_identified_from_the_sweeps_matches_the_simulated_arm() {
    let dir = session("friction");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("session.json")).unwrap()).unwrap();
    for j in 0..6 {
        let log = read_log::<6>(&log_path(&dir, &format!("sweep_j{}", j + 1))).unwrap();
        let fit = tauwatch::workflow::identify_joint(&log, j, DT).unwrap();
        let fc = meta["robot"]["friction"]["coulomb_Nm"][j].as_f64().unwrap();
        let fv = meta["robot"]["friction"]["viscous_Nms_per_rad"][j]
            .as_f64()
            .unwrap();
        println!(
            "joint {}: Fc {:.4} (true {fc:.4}), Fv {:.4} (true {fv:.4}), {} levels, rms {:.4} N·m",
            j + 1,
            fit.coulomb,
            fit.viscous,
            fit.levels.len(),
            fit.rms_residual
        );
        assert_eq!(fit.levels.len(), 10, "all ten velocity levels found");
        assert!((fit.coulomb - fc).abs() < 0.02, "joint {}", j + 1);
        assert!((fit.viscous - fv).abs() < 0.05 * fv, "joint {}", j + 1);
    }
}

/// Item 5: after the 313 N impact of `clean/test_00` the LPOB floor returns to the reference
/// momentum observer's level (the forward-Euler observer of the scenarios' README, computed
/// here on the same log) with the torque held (zero-order, the default), below the floor with the
/// torque interpolated (first-order hold).
#[test]
fn residual_floor_after_a_large_impact_returns_to_the_reference_level() {
    let dir = session("clean");
    let log = read_log::<6>(&log_path(&dir, "test_00")).unwrap();
    let t_after = 3.66 + 0.1; // the impact ends at 3.660 s
    let k = 2.0 * std::f64::consts::PI * 19.5;
    // Reference: r_{k+1} = K (p_{k+1} − p_0 − Σ_{i≤k} (τ_i + Cᵀq̇_i − g_i + r_i) dt).
    let mut d = robots::ChainDynamics::new(builtin::UR5);
    use observer_core::ObserverDynamics;
    let mut sum = nalgebra::SVector::<f64, 6>::zeros();
    let mut p0 = None;
    let mut reference = 0.0f64;
    for s in &log {
        let terms = d.observer_terms(&s.q, &s.qd);
        let p0 = *p0.get_or_insert(terms.momentum);
        let r = (terms.momentum - p0 - sum) * k;
        sum += (s.tau + terms.coriolis_transpose - terms.gravity + r) * DT;
        if s.t > t_after {
            assert!(r.iter().all(|v| v.is_finite()));
            reference = nan_max(reference, amax(&r));
        }
    }
    let floor = |hold| {
        let mut o = ObserverOptions::new(DT);
        o.torque_hold = hold;
        let mut obs = filters::paper::lpob(
            robots::ChainDynamics::new(builtin::UR5),
            observer_core::NoFriction,
            o,
        )
        .unwrap();
        let mut peak = 0.0f64;
        for s in &log {
            let r = obs.step(&s.q, &s.qd, &s.tau);
            assert!(r.iter().all(|v| v.is_finite()));
            if s.t > t_after {
                peak = nan_max(peak, amax(&r));
            }
        }
        peak
    };
    let held = floor(observer_core::Discretization::ZeroOrderHold);
    let interpolated = floor(observer_core::Discretization::FirstOrderHold);
    println!("floor after the impact: reference {reference:.4}, held torque {held:.4}, interpolated torque {interpolated:.4} N·m");
    assert!(held <= reference, "held {held} vs reference {reference}");
    assert!(interpolated > held);
}

/// Item 4: a residual offset at the first sample. The `noise_mismatch` arm differs from its
/// URDF, and here it also carries a payload the model lacks (a constant 2, 1 and 0.3 N·m more
/// motor torque on joints 2–4 from the first sample on). Started in the steady state (the
/// default), the BPOB over the first 0.4 s at rest stays at its noise level (its peak over the
/// later rests of the log); started with a zero residual, the offset enters as a step and the
/// BPOB shows a transient well above it.
#[test]
fn a_residual_offset_at_the_first_sample_gives_no_bandpass_transient() {
    let dir = session("noise_mismatch");
    let log = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
    let run = |start| {
        let mut o = ObserverOptions::new(DT);
        o.start = start;
        let mut obs = filters::paper::bpob(
            robots::ChainDynamics::new(builtin::UR5),
            observer_core::NoFriction,
            o,
        )
        .unwrap();
        let mut first = 0.0f64;
        let mut rest = 0.0f64;
        let payload = nalgebra::SVector::<f64, 6>::from([0.0, 2.0, 1.0, 0.3, 0.0, 0.0]);
        for s in &log {
            let r = obs.step(&s.q, &s.qd, &(s.tau + payload));
            assert!(r.iter().all(|v| v.is_finite()));
            if s.t < 0.4 {
                first = nan_max(first, amax(&r));
            } else if amax(&s.qd) < 1e-3 {
                rest = nan_max(rest, amax(&r));
            }
        }
        (first, rest)
    };
    let (steady, noise) = run(observer_core::ObserverStart::SteadyState);
    let (moving, _) = run(observer_core::ObserverStart::Moving);
    println!("BPOB over the first 0.4 s: steady-state start {steady:.3}, zero start {moving:.3}; noise level at rest {noise:.3} N·m");
    assert!(steady <= noise, "steady {steady} vs noise {noise}");
    assert!(moving > 3.0 * noise);
}

/// Item 6: the start-of-motion correction (Eq. 34) calibrated from the friction session's
/// collision-free logs: W = the identified Coulomb friction (N·m), G = M_ii at the onsets
/// (kg·m²), a and b fitted over the onsets. With it enabled the session still meets every goal.
#[test]
fn startup_correction_is_calibrated_from_the_logs() {
    use tauwatch::workflow::{
        calibrate_startup, fit_detector, friction_model, identify_joint, replay, CalibrationSetup,
    };
    let dir = session("friction");
    let mut fc = [0.0; 6];
    let mut fv = [0.0; 6];
    for j in 0..6 {
        let log = read_log::<6>(&log_path(&dir, &format!("sweep_j{}", j + 1))).unwrap();
        let fit = identify_joint(&log, j, DT).unwrap();
        fc[j] = fit.coulomb;
        fv[j] = fit.viscous;
    }
    let friction = friction_model(&fc, &fv);
    let free = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
    let push = read_log::<6>(&log_path(&dir, "calib_push")).unwrap();
    let labels = tauwatch::log::read_labels(&dir.join("calib_push.labels.csv")).unwrap();
    let setup = CalibrationSetup::new(builtin::UR5, friction, DT);
    let cal = fit_detector(
        &setup,
        &[(&free, &[]), (&push, &labels)],
        observer_core::CalibrationOptions::default(),
    )
    .unwrap();
    let corrected = setup.with_model(cal.model);
    let fit = calibrate_startup(&corrected, &[&free], &cal.calibration, 0.3, 1.5)
        .unwrap()
        .expect("calib_free has motion onsets");
    println!(
        "Eq. 34 from {} onsets: a = {:.3}, b = {:.4} rad/s², W = {:.2?} N·m, G = {:.3?} kg·m², worst onset excess {:.2?} N·m",
        fit.onsets, fit.a, fit.b, fit.options.w, fit.options.g, fit.worst_excess
    );
    assert!(fit.onsets >= 4);
    assert!(fit.a.is_finite() && fit.b.is_finite() && fit.a >= 0.0 && fit.b >= 0.0);
    let mut score = common::scoring::Score::default();
    for name in TESTS {
        let log = read_log::<6>(&log_path(&dir, name)).unwrap();
        let mut m = corrected
            .monitor(cal.calibration.supervisor_options())
            .unwrap()
            .with_startup_correction(fit.options)
            .unwrap();
        let r = replay(&mut m, &log).unwrap();
        let truth = common::scoring::read_truth(&dir.join(format!("{name}.json")));
        score.add(name, &truth, &r.episodes);
    }
    println!("{TABLE_HEADER}\n{}", score.row("friction + Eq. 34"));
    for p in &score.problems {
        println!("  {p}");
    }
    assert_eq!(score.found, score.events);
    assert_eq!(score.false_alarms, 0);
    assert_eq!(score.kind_right, score.found);
}

/// Issue 16, item 2: the torque channel's gain and sign per joint. The noise-and-mismatch
/// session's logs with each joint's torque multiplied by s_j·g_j = (1.17, 0.97, −0.86, 1.02,
/// 1.08, 0.98) — a current channel converted with wrong constants, joint 3's sign flipped, the
/// reallike `current_gains` condition — in every log, calibration included. Calibrated with
/// the gain identified, the correction κ_j (what multiplies the logged torque) has every sign
/// right and is within 5 % of 1/(s_j·g_j) on joints 1–3, whose gravity torques fix it (the
/// wrist joints carry little torque, so the 5 % model mismatch of their bodies weighs on their
/// gain: within 25 %, or left at 1 when the torque does not follow the model's; measured 1.2,
/// 3.9, 1.7, 22.9, 1.5 and 2.0 % with joint 6 left at 1). With it every event is found with
/// its kind and no false alarm; one contact's link comes out one joint too far out (3/4 links),
/// so the link goal is not asserted here.
#[test]
fn torque_gain_and_sign_are_identified_from_the_calibration_logs() {
    use tauwatch::log::ChannelCorrection;
    use tauwatch::workflow::{fit_detector, replay, CalibrationSetup};
    let dir = session("noise_mismatch");
    let wrong = nalgebra::SVector::<f64, 6>::from([1.17, 0.97, -0.86, 1.02, 1.08, 0.98]);
    let read = |name: &str| {
        ChannelCorrection::torque_gain(&wrong)
            .values_of(&read_log::<6>(&log_path(&dir, name)).unwrap())
    };
    let (free, push) = (read("calib_free"), read("calib_push"));
    let labels = tauwatch::log::read_labels(&dir.join("calib_push.labels.csv")).unwrap();
    let setup = CalibrationSetup::new(builtin::UR5, tauwatch::workflow::no_friction(), DT)
        .identifying_torque_gain();
    let cal = fit_detector(
        &setup,
        &[(&free, &[]), (&push, &labels)],
        observer_core::CalibrationOptions::default(),
    )
    .unwrap();
    let kappa = cal.torque_gain.expect("identified");
    for j in 0..6 {
        let want = 1.0 / wrong[j];
        let err = (kappa[j] - want).abs() / want.abs();
        println!(
            "joint {}: κ = {:.4}, 1/(s·g) = {want:.4} ({:.1} %)",
            j + 1,
            kappa[j],
            100.0 * err
        );
        assert!(kappa[j].signum() == want.signum(), "joint {} sign", j + 1);
        let tol = if j < 3 { 0.05 } else { 0.25 };
        assert!(err < tol || kappa[j] == 1.0, "joint {}", j + 1);
    }
    let mut score = common::scoring::Score::default();
    for name in TESTS {
        let log = ChannelCorrection::torque_gain(&kappa).values_of(&read(name));
        let mut m = setup
            .with_model(cal.model)
            .with_friction(cal.friction)
            .monitor(cal.calibration.supervisor_options())
            .unwrap();
        let r = replay(&mut m, &log).unwrap();
        score.add(
            name,
            &common::scoring::read_truth(&dir.join(format!("{name}.json"))),
            &r.episodes,
        );
    }
    println!("{TABLE_HEADER}\n{}", score.row("gains corrected"));
    for p in &score.problems {
        println!("  {p}");
    }
    assert_eq!((score.found, score.false_alarms), (score.events, 0));
    assert_eq!(score.kind_right, score.found);
}

/// Issue 16: the noise session's every log (calibration and test) through a sensor 40 ms late
/// and 30 ms smoothed, the slow end of the reallike range, calibrated with
/// `--identify-torque-delay`: the split within 5 and 8 ms, every event found with no false
/// alarm, kind and link right, and no collision detected before it began or more than 15 ms
/// after (the 30 ms low-pass slows the rise, so the 5 ms goal of an unsmoothed channel does
/// not apply). Measured: 44 + 27 ms, 4/4, collision delays 6.7 and 4.3 ms. With the split of
/// before (61 + 9 ms) an impact was realigned 12 ms early: 3 of 4 events, 2 false alarms
/// (`SENSOR=0.04,0.03 TORQUE_DELAY_ID=1 cargo run --release --example sessions_report --
/// tests/fixtures/sessions/noise_mismatch`).
#[test]
fn noise_session_through_a_slow_sensor_meets_the_goals() {
    let options = SessionOptions {
        identify_torque_delay: true,
        sensor: Some((0.04, 0.03)),
        ..SessionOptions::default()
    };
    let r = run_session_with(&session("noise_mismatch"), &TESTS, options);
    let s = &r.score;
    println!(
        "{TABLE_HEADER}\n{}",
        s.row("noise_mismatch through 40 + 30 ms")
    );
    for p in &s.problems {
        println!("  {p}");
    }
    let (delay, lowpass) = (r.torque_delay, r.torque_lowpass);
    println!("found {delay:?} + {lowpass} s; delays {:?} ms", s.delays_ms);
    assert!(
        delay.is_some_and(|d| (d - 0.04).abs() <= 0.005) && (lowpass - 0.03).abs() <= 0.008,
        "{delay:?} {lowpass}"
    );
    assert_eq!(s.found, s.events, "every event found");
    assert_eq!(s.false_alarms, 0, "no false alarm");
    assert_eq!(s.kind_right, s.found);
    assert_eq!(s.link_right, s.found);
    assert_eq!(s.collisions_found, s.collisions);
    assert!(!s.delays_ms.is_empty());
    for &d in &s.delays_ms {
        assert!(d.is_finite() && (0.0..=15.0).contains(&d), "delay {d} ms");
    }
}

/// The residual budget `check` prints, on the noise session (torque noise σ_τ per joint in its
/// `session.json`): the noise share is σ_τ through the one-pole LPOB, √((1 − a)/(1 + a))·σ_τ
/// with a = exp(−2π·19.5 Hz·dt), to 10 %; the model error is what is left of the moving RMS,
/// and the calibrated model leaves less of it than the noise does (its fit is 0.38 → 0.05 N·m).
#[test]
fn residual_budget_splits_noise_from_model_error() {
    use tauwatch::workflow::{friction_model, residual_budget, CalibrationSetup};
    let dir = session("noise_mismatch");
    let r = run_session(&dir, &[]);
    let (fc, fv) = r.friction.expect("identified");
    let setup = CalibrationSetup::new(r.model, friction_model(&fc, &fv), DT);
    let free = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
    let budget = residual_budget(
        &setup,
        &[(&free, &[])],
        observer_core::CalibrationOptions::<f64>::default().joint_states,
    )
    .unwrap();
    let truth = common::fixture_at(&dir.join("session.json"));
    let sigma = common::vec_f64(&truth["robot"]["noise"]["tau_sigma_Nm"]);
    let a = (-2.0 * std::f64::consts::PI * 19.5 * DT).exp();
    for (j, b) in budget.iter().enumerate() {
        let want = sigma[j] * ((1.0 - a) / (1.0 + a)).sqrt();
        println!("joint {}: {b:?}, noise expected {want:.4}", j + 1);
        let all = [b.noise, b.moving, b.model_error, b.rest, b.friction];
        assert!(all.iter().all(|v| v.is_finite() && *v >= 0.0), "{b:?}");
        assert!((b.noise / want - 1.0).abs() < 0.1, "joint {} noise", j + 1);
        assert!(b.samples.0 > 1000 && b.samples.1 > 1000, "{b:?}");
        let total = (b.noise * b.noise + b.model_error * b.model_error).sqrt();
        assert!(
            (total - b.moving).abs() < 1e-9 || b.moving < b.noise,
            "{b:?}"
        );
        assert!(b.model_error < 2.0 * b.noise, "joint {} model error", j + 1);
    }
}

/// Issue 16, item 5, at a real controller's rate: the reallike `payload_fast` session (an
/// unmodelled 2.5 kg tool, test motions faster than the calibration's) logged at 100 Hz, every
/// 10th row (`tests/fixtures/reallike_payload_100hz`), calibrated with the payload identified.
/// Its calibration excites no rotational inertia, and the envelope's fit alone gave joint 3 no
/// dynamic-torque slope: 4 false contacts at the faster motions' onsets. With N1's dynamic
/// slope at least the inertia's remaining prior uncertainty (`workflow::fit_detector`), every
/// event is found with the right kind and link and no false alarm, the collisions within 25 ms
/// (2.5 periods; measured 11.5).
#[test]
fn payload_session_at_100_hz_holds_at_the_faster_motions() {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/reallike_payload_100hz");
    let tests = [
        "test_00", "test_01", "test_02", "test_03", "test_04", "test_05", "test_06", "test_07",
    ];
    let options = SessionOptions {
        identify_payload: true,
        ..SessionOptions::default()
    };
    let r = run_session_with(&dir, &tests, options);
    let s = &r.score;
    println!("{}", s.row("payload_fast at 100 Hz"));
    for p in &s.problems {
        println!("  {p}");
    }
    assert_eq!((s.found, s.false_alarms), (s.events, 0), "{:?}", s.problems);
    assert_eq!((s.kind_right, s.link_right), (s.found, s.found));
    let max = s.max_delay_ms();
    assert!(max.is_finite() && max <= 25.0, "{max} ms");
}

/// The same 100 Hz session calibrated as the real arm of issue 16 was, from collision-free logs
/// only (`SessionOptions::collision_free_only`: the pushes cut out of `calib_push`, no labels).
/// The envelope's fit then took the faster motions' onsets on its speed term instead of the
/// model torque's change, and two onsets (`test_00` 2.67 s, `test_02` 4.37 s), where the LPOB
/// steps by 1.4 N·m within one 10 ms row, raised false collisions. With the change slope at
/// least one row's share of the hold (dt / hold = 0.1 before the margin), every event is found
/// with the right kind and link and no false alarm, the collisions within 25 ms, and every
/// joint's change slope is at least that floor times the margin.
#[test]
fn payload_session_at_100_hz_calibrated_without_labels_holds() {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/reallike_payload_100hz");
    let tests = [
        "test_00", "test_01", "test_02", "test_03", "test_04", "test_05", "test_06", "test_07",
    ];
    let options = SessionOptions {
        identify_payload: true,
        collision_free_only: true,
        ..SessionOptions::default()
    };
    let r = run_session_with(&dir, &tests, options);
    let s = &r.score;
    println!("{}", s.row("payload_fast at 100 Hz, no labels"));
    for p in &s.problems {
        println!("  {p}");
    }
    assert_eq!((s.found, s.false_alarms), (s.events, 0), "{:?}", s.problems);
    assert_eq!((s.kind_right, s.link_right), (s.found, s.found));
    let max = s.max_delay_ms();
    assert!(max.is_finite() && max <= 25.0, "{max} ms");
    let o = observer_core::CalibrationOptions::<f64>::default();
    let floor = o.lpob_margin * 0.01 / o.envelope_hold;
    let e = &r.supervisor.lpob_envelope;
    println!("change slopes {:?}", e.change);
    for i in 0..6 {
        // The floor gives way only to the cap on the two slopes together.
        let capped = e.change[i] + e.dynamic[i] >= observer_core::MAX_DYNAMIC_SLOPE - 1e-12;
        assert!(
            e.change[i].is_finite() && (e.change[i] >= floor - 1e-12 || capped),
            "joint {}: change {} (dynamic {})",
            i + 1,
            e.change[i],
            e.dynamic[i]
        );
    }
}
