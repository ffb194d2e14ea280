//! Issue 16, item 1: a constant offset in a joint's torque channel (a current sensor's bias),
//! identified with the friction from ordinary collision-free motion. A simulated UR5 is logged
//! with known offsets added to its torque; the truth is those offsets, and the same logs
//! without them.

mod common;

use common::free_motion::tour;
use common::session_run::DT;
use observer_core::Calibration;
use robots::model::builtin;
use robots::model::friction::SmoothStribeck;
use tauwatch::log::Sample;
use tauwatch::scenarios::Noise;
use tauwatch::workflow::{fit_detector, no_friction, CalibrationSetup};

/// The offsets added to the logged torque, N·m.
const OFFSET: [f64; 6] = [1.2, -0.8, 0.6, 0.4, -0.3, 0.25];

/// The tour's logs with `offset` added to the torque, calibrated with or without the friction
/// (and offset) identification.
fn calibrated(offset: [f64; 6], identify: bool) -> (SmoothStribeck<f64, 6>, Calibration<f64, 6>) {
    let ur5 = builtin::UR5;
    let mut rng = Noise::new(9);
    let logs: Vec<Vec<Sample<6>>> = tour(&ur5, 2.5, &mut rng)
        .into_iter()
        .map(|log| {
            log.into_iter()
                .map(|s| Sample {
                    tau: s.tau + nalgebra::SVector::from(offset),
                    ..s
                })
                .collect()
        })
        .collect();
    let refs: Vec<_> = logs.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let mut setup = CalibrationSetup::new(ur5, no_friction(), DT);
    if identify {
        setup = setup.identifying_friction();
    }
    let cal = fit_detector(&setup, &refs, observer_core::CalibrationOptions::default()).unwrap();
    (cal.friction, cal.calibration)
}

/// Seven slow moves, both directions on every joint. Each offset comes back within 0.15 N·m
/// (measured within 0.05, but joint 2's −0.90 for −0.8: the same fit on the logs without
/// offsets gives it −0.10). The thresholds at rest, where an offset is all the residual
/// carries, are those of the same logs without offsets to 5 % (measured equal to 1e-3),
/// while without the identification they must cover the offsets (measured 2.99, 1.08, 0.78,
/// 0.96, 0.83, 0.71 N·m for 0.63, 0.69, 0.38, 0.21, 0.18, 0.21).
#[test]
fn a_torque_offset_is_identified_with_the_friction() {
    let (friction, with) = calibrated(OFFSET, true);
    let (_, clean) = calibrated([0.0; 6], true);
    let (_, without) = calibrated(OFFSET, false);
    let found: Vec<f64> = friction.joints.iter().map(|j| j.offset).collect();
    let (a, b, c) = (with.lpob.rest, clean.lpob.rest, without.lpob.rest);
    println!(
        "offsets found {found:.3?} for {OFFSET:?}\nN1 at rest {:.3?}\n  without offsets {:.3?}\n  not identified {:.3?}",
        a.as_slice(),
        b.as_slice(),
        c.as_slice()
    );
    for j in 0..6 {
        assert!(
            (found[j] - OFFSET[j]).abs() <= 0.15,
            "joint {}: {} N·m for {}",
            j + 1,
            found[j],
            OFFSET[j]
        );
        assert!(
            a[j].is_finite() && (a[j] - b[j]).abs() <= 0.05 * b[j],
            "joint {}: N1 at rest {} for {} without offsets",
            j + 1,
            a[j],
            b[j]
        );
        assert!(c[j] > a[j], "joint {}: {} not identified", j + 1, c[j]);
    }
}
