//! N1 grown by the model's rest-torque spread (`robots::identify::gravity_spread`,
//! `CalibrationOptions::envelope_spread`) holds at poses the calibration logs never reached.
//!
//! Data: `tests/fixtures/reallike_current_gains` (the reallike `current_gains` session: a UR5
//! whose logged torque is the motor current times a wrong constant, joint 3's sign flipped).
//! Its 20 s `calib_free` keeps the elbow (q3) within −1.33…−0.88 rad; `test_02`, `test_04`,
//! `test_06` and `test_07` start and work with q3 at +0.6…+1.85 rad, where the model fitted
//! on that log is 0.58–0.68 N·m off on joint 3 at rest, against a rest N1 of 0.32.

mod common;

use std::path::PathBuf;

use common::scoring::{read_truth, Score};
use common::session_run::log_path;
use observer_core::CalibrationOptions;
use robots::model::builtin;
use tauwatch::log::{read_log, ChannelCorrection};
use tauwatch::workflow::{fit_detector, no_friction, replay, CalibrationSetup, SpreadSigmas};

const TESTS: [&str; 4] = ["test_02", "test_04", "test_06", "test_07"];

/// Calibrates from `calib_free` alone (friction and torque gains identified, as `calibrate
/// --identify-torque-gain` does) with `u` standard deviations of spread, and scores the tests.
fn run(u: SpreadSigmas) -> (Score, [f64; 6]) {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/reallike_current_gains");
    let free = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), free[1].t - free[0].t)
        .with_limits(tauwatch::settings::BuiltinArm::Ur5.limits())
        .identifying_friction()
        .identifying_torque_gain()
        .with_spread_sigmas(u);
    let cal = fit_detector(&setup, &[(&free, &[])], CalibrationOptions::default()).unwrap();
    let spread = cal.spread.expect("an inertial fit leaves a spread");
    let monitored = setup
        .with_model(cal.model)
        .with_friction(cal.friction)
        .with_spread(Some(spread));
    let mut score = Score::default();
    for name in TESTS {
        let mut log = read_log::<6>(&log_path(&dir, name)).unwrap();
        if let Some(k) = &cal.torque_gain {
            log = ChannelCorrection::torque_gain(k).values_of(&log);
        }
        let mut m = monitored
            .monitor(cal.calibration.supervisor_options())
            .unwrap();
        let r = replay(&mut m, &log).unwrap();
        score.add(
            name,
            &read_truth(&dir.join(format!("{name}.json"))),
            &r.episodes,
        );
    }
    let slopes = core::array::from_fn(|i| cal.calibration.lpob_envelope.spread[i]);
    (score, slopes)
}

/// `Auto` grows N1 by 4 σ (`SPREAD_SIGMAS`) on joints 2 and 3 only, where 4 σ away from the
/// log's poses exceed the joint's smallest N1 (1.06 against 0.66 N·m and 0.76 against 0.32 in
/// `calibrate`'s report), and every event of the four logs is then found with the right kind
/// and link and none is a false alarm; without it, the same calibration raises false contacts
/// on joint 3 at those poses (measured: 4, one of which swallows a contact), so the spread is
/// what holds there.
#[test]
fn thresholds_hold_at_poses_the_calibration_never_reached() {
    let (with, slopes) = run(SpreadSigmas::Auto);
    println!(
        "with spread: {}",
        with.row("current_gains, 20 s calib_free")
    );
    for p in &with.problems {
        println!("  {p}");
    }
    let u = observer_core::thresholds::SPREAD_SIGMAS;
    assert_eq!(slopes, [0.0, u, u, 0.0, 0.0, 0.0]);
    assert_eq!(
        (with.found, with.false_alarms),
        (with.events, 0),
        "{:?}",
        with.problems
    );
    assert_eq!((with.kind_right, with.link_right), (with.found, with.found));
    let (without, slopes) = run(SpreadSigmas::Fixed(0.0));
    println!("without: {}", without.row("current_gains, 20 s calib_free"));
    assert_eq!(slopes, [0.0; 6]);
    assert!(without.false_alarms >= 2, "{:?}", without.problems);
}

/// `calibrate`'s coverage report: on `current_gains`' 20 s `calib_free`, joint 3's rest
/// torque is known to under 0.02 N·m (1σ) at the log's own poses, and to no better than 0.1 N·m
/// at 90 % of the poses across the joints' turns (measured 0.01 and 0.16–0.19 at the test
/// logs' poses): the log does not cover the work space, which the report says.
#[test]
fn the_coverage_report_tells_the_logs_poses_from_the_rest() {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/reallike_current_gains");
    let free = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), free[1].t - free[0].t)
        .identifying_friction()
        .identifying_torque_gain()
        .with_spread_sigmas(SpreadSigmas::Fixed(0.0));
    let cal = fit_detector(&setup, &[(&free, &[])], CalibrationOptions::default()).unwrap();
    let spread = cal.spread.unwrap();
    let c = tauwatch::workflow::spread_coverage(&spread, &cal.model, &[&free]);
    println!("{c:?}");
    assert!(c
        .at_logs
        .iter()
        .chain(&c.elsewhere)
        .all(|x| x.is_finite() && *x >= 0.0));
    assert!(c.at_logs[2] < 0.02, "{c:?}");
    assert!(c.elsewhere[2] > 0.1, "{c:?}");
    let matters = tauwatch::workflow::spread_matters(&c, &cal.calibration, 4.0);
    assert!(matters[2], "{matters:?}");
    assert!(!matters[0], "joint 1 carries no gravity: {matters:?}");
    // The gains were identified here, and they are known no better than the masses that set
    // their scale: the directions carry their relative errors (1σ measured 0.5–1.0 % per
    // joint; a gain fitted against a URDF a few % off is biased by that much, which no
    // posterior carries: from this session's cut `calib_push` the elbow's came out 5 % off).
    let sd: Vec<f64> = (0..6)
        .map(|j| {
            spread
                .directions
                .iter()
                .map(|d| d.gain[j].powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    println!("gains' relative 1σ {sd:?}");
    assert!(cal.torque_gain.is_some());
    assert!(sd.iter().all(|x| x.is_finite()), "{sd:?}");
    assert!(sd[2] > 1e-5 && sd[2] < 0.05, "{sd:?}");
}

/// A contact's isolation compares with N1 without the spread, detection with it. Constant N1
/// 0.5 N·m, the envelope's A 0.5, and 4 σ of a spread σ = 0.5 N·m on joints 2 and 3: detection's
/// N1 there is 2.5, isolation's 0.5. A step contact of 3.0 N·m on joint 2 and 1.5 on joint 3
/// (below detection's N1 on joint 3, above isolation's) is detected through joint 2 and isolated
/// to link 3, the most distal joint that carries it (with detection's N1, link 2); the same
/// residuals without the spread are link 3 too. Where the spread has no joint, N1 is unchanged.
#[test]
fn a_contact_is_isolated_against_n1_without_the_spread() {
    use nalgebra::SVector;
    use observer_core::{EventKind, Motion, Supervisor, SupervisorOptions};
    type V6 = SVector<f64, 6>;
    let contact = |spread: f64| {
        let mut o = SupervisorOptions::new(V6::repeat(0.5), V6::repeat(5.0));
        o.lpob_envelope.rest = V6::repeat(0.5);
        o.lpob_envelope.moving = V6::repeat(0.5);
        o.lpob_envelope.spread = V6::from([0.0, spread, spread, 0.0, 0.0, 0.0]);
        o.lpob_envelope.gravity = V6::repeat(1e-6);
        let mut sup = Supervisor::new(o).unwrap();
        let (zero, sigma) = (V6::zeros(), V6::from([0.0, 0.5, 0.5, 0.0, 0.0, 0.0]));
        let m = Motion {
            qd: &zero,
            dynamic: &zero,
            model: &zero,
            gravity: &zero,
            spread: &sigma,
        };
        let mut start = None;
        let mut n1 = V6::zeros();
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let lpob = if t >= 1.0 {
                V6::from([0.0, 3.0, 1.5, 0.0, 0.0, 0.0])
            } else {
                zero
            };
            let out = sup.step(t, &m, &lpob, &lpob, &zero);
            n1 = sup.lpob_thresholds();
            if let Some(e) = out.event.filter(|e| e.kind == EventKind::ContactPause) {
                start = start.or(Some(e.link));
            }
        }
        (start.flatten(), n1)
    };
    let (link, n1) = contact(observer_core::thresholds::SPREAD_SIGMAS);
    assert!(
        (n1[2] - 2.5).abs() < 1e-6 && (n1[0] - 0.5).abs() < 1e-6,
        "{n1:?}"
    );
    assert_eq!(link, Some(3));
    let (link, n1) = contact(0.0);
    assert!((n1[2] - 0.5).abs() < 1e-6, "{n1:?}");
    assert_eq!(link, Some(3));
}
