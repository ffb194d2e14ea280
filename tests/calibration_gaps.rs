//! A calibration log with a gap (issue 16, item 6: real loggers drop rows) is fitted as its
//! segments are. The monitor restarts its observers after a gap that ends a segment; the
//! identification fits run filters of their own (one observer per parameter, the friction and
//! gain columns, the torque-delay history), and those must restart there too. Before they did,
//! a 40 s collision-free calibration of the reallike `payload_fast` arm whose second log had its
//! three pushes cut out (three gaps) identified a 1.43 kg tool 0.25 m out (true: 2.54 kg,
//! 0.136 m; the residual 0.20 N·m instead of 0.07), and the detector raised 12 false alarms.
//!
//! Expected values come from the construction: one log with rows removed must give the fit
//! of the same rows as two logs, up to the rounding of a different summation order.

mod common;

use common::cli::session;
use robots::identify::inertial::InertialCorrection;
use tauwatch::log::{read_log, Sample};
use tauwatch::workflow::{fit_inertial, no_friction, CalibrationSetup};

fn calib_free() -> Vec<Sample<6>> {
    read_log::<6>(&session("noise_mismatch").join("calib_free.csv.gz")).unwrap()
}

/// The fit setup: friction, torque gain and payload identified, so that every fit filter runs.
fn setup(dt: f64) -> CalibrationSetup<6> {
    CalibrationSetup::new(robots::model::builtin::UR5, no_friction(), dt)
        .identifying_friction()
        .identifying_torque_gain()
        .identifying_payload()
}

fn fit(logs: &[&[Sample<6>]]) -> InertialCorrection<6> {
    let dt = logs[0][1].t - logs[0][0].t;
    let labelled: Vec<(&[Sample<6>], &[tauwatch::log::Label])> =
        logs.iter().map(|l| (*l, &[][..])).collect();
    let states = observer_core::CalibrationOptions::default().joint_states;
    fit_inertial(&setup(dt), &labelled, states)
        .unwrap()
        .expect("a fit")
}

fn without(log: &[Sample<6>], from: f64, to: f64) -> Vec<Sample<6>> {
    log.iter()
        .filter(|s| s.t < from || s.t >= to)
        .copied()
        .collect()
}

fn speed_at(log: &[Sample<6>], t: f64) -> f64 {
    let s = log.iter().find(|s| s.t >= t).expect("in the log");
    s.qd.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn show(name: &str, c: &InertialCorrection<6>) {
    println!(
        "{name}: rows {}, rms {:.6} -> {:.6}, widening {}, dm {:.6?}",
        c.rows, c.rms_before, c.rms_after, c.prior_widening, c.delta_mass
    );
}

/// Property: a gap from mid-motion into a rest (the monitor restarts in the steady state, as
/// at a log's start) gives exactly the fit of the two segments as two logs: the same rows and
/// prior, every corrected mass (the payload's too) within 1e-9 kg and the residual RMS within
/// 1e-9 relative (summation order).
#[test]
fn a_gap_into_a_rest_fits_as_two_logs() {
    let log = calib_free();
    let (from, to) = (12.0, 13.2);
    assert!(speed_at(&log, from) > 0.1 && speed_at(&log, to) < 1e-3);
    let with_gap = without(&log, from, to);
    let first = without(&log, from, f64::INFINITY);
    let second = without(&log, f64::NEG_INFINITY, to);
    let one = fit(&[&with_gap]);
    let two = fit(&[&first, &second]);
    show("one log with a gap", &one);
    show("two logs", &two);
    assert_eq!(one.rows, two.rows, "the same rows are fitted");
    assert_eq!(one.prior_widening, two.prior_widening);
    for (a, b) in one.delta_mass.iter().zip(&two.delta_mass) {
        assert!(
            a.is_finite() && b.is_finite() && (a - b).abs() <= 1e-9,
            "mass change {a} against {b}"
        );
    }
    let rel = (one.rms_after - two.rms_after).abs() / two.rms_after;
    assert!(
        rel.is_finite() && rel <= 1e-9,
        "residual {} against {}",
        one.rms_after,
        two.rms_after
    );
    let payload = |c: &InertialCorrection<6>| c.model.joints[5].mass;
    assert!((payload(&one) - payload(&two)).abs() <= 1e-9);
}

/// Property: a gap from motion into motion: the monitor restarts with the convolutions
/// beginning there, and a log's start assumes rest, so the rows' transients differ from two
/// logs' for the observer filter's memory; past the 50 ms in which the restart's joints count as
/// just started, the rows are the same. So the fit equals the two logs' to within 2e-4 kg per
/// mass (3e-5 kg measured) and 1 % on the residual. Before the fits restarted with the monitor
/// they carried their state across the gap: 300 rows more, and masses 0.1 kg off.
#[test]
fn a_gap_from_motion_into_motion_fits_as_two_logs() {
    let log = calib_free();
    let (from, to) = (12.0, 14.5);
    assert!(speed_at(&log, from) > 0.1 && speed_at(&log, to) > 0.1);
    let with_gap = without(&log, from, to);
    let first = without(&log, from, f64::INFINITY);
    let second = without(&log, f64::NEG_INFINITY, to);
    let one = fit(&[&with_gap]);
    let two = fit(&[&first, &second]);
    show("one log with a gap", &one);
    show("two logs", &two);
    assert_eq!(one.rows, two.rows, "the same rows are fitted");
    for (a, b) in one.delta_mass.iter().zip(&two.delta_mass) {
        assert!(
            a.is_finite() && b.is_finite() && (a - b).abs() <= 2e-4,
            "mass change {a} against {b}"
        );
    }
    let rel = (one.rms_after - two.rms_after).abs() / two.rms_after;
    assert!(
        rel.is_finite() && rel <= 0.01,
        "residual {} against {}",
        one.rms_after,
        two.rms_after
    );
}
