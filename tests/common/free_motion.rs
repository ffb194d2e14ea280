//! Collision-free logs of a simulated arm under the UR5's controller, with the scenarios'
//! measurement noise (`SimSettings::default`): the calibration motions a user records.

use nalgebra::SVector;
use observer_core::Episode;
use robots::model::builtin;
use robots::simulation::PointToPoint;
use robots::SerialChain;
use tauwatch::log::Sample;
use tauwatch::scenarios::{simulate, Noise, SimSettings};
use tauwatch::workflow::{replay, Calibrated, CalibrationSetup};

/// Eight poses whose seven moves between them sweep every joint (a calibration tour).
pub const TOUR: [[f64; 6]; 8] = [
    [0.0, -1.2, 1.4, -0.5, 1.2, 0.0],
    [0.8, -0.6, 0.8, -0.9, 1.6, 0.8],
    [-0.3, -1.5, 1.9, -1.6, 0.6, -0.6],
    [0.5, -0.9, 1.1, -0.2, 1.9, 0.4],
    [-0.7, -1.3, 1.5, -1.1, 0.9, 1.2],
    [0.2, -0.7, 0.7, -1.8, 1.4, -1.0],
    [0.9, -1.1, 1.8, -0.4, 0.5, 0.3],
    [-0.1, -1.6, 1.2, -1.3, 1.7, -0.4],
];

/// Two moves between other poses, for test motions.
pub const TEST_MOVES: [([f64; 6], [f64; 6]); 2] = [
    (
        [0.4, -1.0, 1.2, -0.7, 1.4, 0.2],
        [-0.4, -1.4, 1.6, -0.4, 1.0, -0.5],
    ),
    (
        [-0.6, -0.8, 0.9, -1.2, 1.7, 0.6],
        [0.3, -1.3, 1.7, -0.6, 0.9, -0.2],
    ),
];

/// A collision-free log of `plant` moving between two poses in `duration` s (from 0.5 s on),
/// `seconds` long, under the controller designed for the UR5's URDF.
pub fn collision_free(
    plant: &SerialChain<f64, 6>,
    (from, to): ([f64; 6], [f64; 6]),
    duration: f64,
    seconds: f64,
    rng: &mut Noise,
) -> Vec<Sample<6>> {
    let motion = PointToPoint {
        from: SVector::from(from),
        to: SVector::from(to),
        start: 0.5,
        duration,
    };
    simulate(
        &builtin::UR5,
        plant,
        motion,
        &[],
        seconds,
        &SimSettings::default(),
        rng,
    )
    .unwrap()
    .log
}

/// The tour's seven moves, `duration` s each, as seven logs.
pub fn tour(plant: &SerialChain<f64, 6>, duration: f64, rng: &mut Noise) -> Vec<Vec<Sample<6>>> {
    TOUR.windows(2)
        .map(|w| collision_free(plant, (w[0], w[1]), duration, duration + 1.0, rng))
        .collect()
}

/// The two test moves at twice the tour's speed (1.25 s each, 2.5 s logs), with no force: any
/// episode on them is a false alarm.
pub fn twice_as_fast(plant: &SerialChain<f64, 6>, rng: &mut Noise) -> Vec<Vec<Sample<6>>> {
    TEST_MOVES
        .iter()
        .map(|poses| collision_free(plant, *poses, 1.25, 2.5, rng))
        .collect()
}

/// The episodes of `log` replayed through the monitor of `setup` with a calibration's model
/// and thresholds, each printed.
pub fn episodes(
    setup: &CalibrationSetup<6>,
    cal: &Calibrated<6>,
    log: &[Sample<6>],
) -> Vec<Episode<f64, 6>> {
    let mut m = setup
        .with_model(cal.model)
        .monitor(cal.calibration.supervisor_options())
        .unwrap();
    let e = replay(&mut m, log).unwrap().episodes;
    for x in &e {
        println!("  episode: {x}");
    }
    e
}

/// Writes `log` as the scenarios' CSV (`t,q1..q6,qd1..qd6,tau1..tau6`), every value in full
/// precision.
pub fn write_csv(path: &std::path::Path, log: &[Sample<6>]) {
    let mut text =
        String::from("t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6\n");
    for s in log {
        let cells: Vec<String> = std::iter::once(s.t)
            .chain(s.q.iter().copied())
            .chain(s.qd.iter().copied())
            .chain(s.tau.iter().copied())
            .map(|v| format!("{v:e}"))
            .collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}
