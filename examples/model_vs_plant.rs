//! Rehearses a URDF that is not the arm: simulates an arm from one URDF (the plant) under the
//! scenarios' noise, calibrates on seven collision-free moves with another URDF as the model
//! (after `calibrate`'s own recentring of centres of mass their links cannot carry, unless
//! `AS_IS` is set), then replays two moves at the calibration's speed and twice it, without
//! a force, with a 40 N push and with a 250 N impact, and prints what the monitor found.
//!
//! `cargo run --release --example model_vs_plant -- MODEL.urdf PLANT.urdf`
#[path = "../tests/common/free_motion.rs"]
#[allow(dead_code)]
mod free_motion;

use free_motion::{TEST_MOVES, TOUR};
use nalgebra::SVector;
use robots::model::urdf::read_urdf_file;
use robots::simulation::PointToPoint;
use robots::SerialChain;
use tauwatch::scenarios::{simulate, Force, Noise, SimSettings};
use tauwatch::workflow::{fit_detector, no_friction, replay, CalibrationSetup};

fn chain(path: &str) -> SerialChain<f64, 6> {
    let spec = read_urdf_file(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    SerialChain::from_spec(&spec).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model, plant] = args.as_slice() else {
        panic!("usage: model_vs_plant MODEL.urdf PLANT.urdf");
    };
    let (urdf, plant) = (chain(model), chain(plant));
    let (model, doubts) = robots::identify::com_plausibility::recentred(&urdf);
    let model = if std::env::var("AS_IS").is_ok() {
        urdf
    } else {
        model
    };
    for d in &doubts {
        println!(
            "body {}: centre of mass {:.3} m from its link (at most {:.3})",
            d.body, d.distance, d.limit
        );
    }
    let settings = SimSettings::default();
    let mut rng = Noise::new(5);
    let run = |from: [f64; 6], to: [f64; 6], duration: f64, forces: &[Force], rng: &mut Noise| {
        let motion = PointToPoint {
            from: SVector::from(from),
            to: SVector::from(to),
            start: 0.5,
            duration,
        };
        // The arm's own controller knows the arm: the plant's model drives it.
        simulate(
            &plant,
            &plant,
            motion,
            forces,
            duration + 1.5,
            &settings,
            rng,
        )
        .unwrap()
        .log
    };
    let calib: Vec<_> = TOUR
        .windows(2)
        .map(|w| run(w[0], w[1], 2.5, &[], &mut rng))
        .collect();
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(model, no_friction(), 1e-3).identifying_friction();
    let cal = fit_detector(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    if let Some(g) = &cal.inertial {
        println!(
            "model correction: residual RMS {:.3} -> {:.3} N·m, prior ±{:.0} %, bodies held at the URDF's {:?}",
            g.rms_before, g.rms_after, 100.0 * robots::identify::inertial::PRIOR_SCALE * g.prior_widening, g.kept_urdf
        );
    }
    let c = &cal.calibration;
    println!(
        "N1 rest {:.3?}\nN1 moving {:.3?}",
        c.lpob.rest.as_slice(),
        c.lpob.moving.as_slice()
    );
    let setup = setup.with_friction(cal.friction);
    let (mut found, mut forces_total, mut false_alarms) = (0, 0, 0);
    for (k, (from, to)) in TEST_MOVES.iter().enumerate() {
        let cases = [
            (2.5, vec![]),
            (1.25, vec![]),
            (
                2.5,
                vec![Force::push(2 + k, 1.0, 1.2, 40.0, 0.1, [0.0, 0.0, -1.0])],
            ),
            (
                2.5,
                vec![Force::impact(
                    3 + k,
                    1.5,
                    0.015,
                    250.0,
                    0.1,
                    [1.0, 0.0, 0.0],
                )],
            ),
        ];
        for (duration, forces) in cases {
            let log = run(*from, *to, duration, &forces, &mut rng);
            let spread = cal
                .spread
                .filter(|_| c.lpob_envelope.spread.iter().any(|u| *u > 0.0));
            let mut m = setup
                .with_model(cal.model)
                .with_spread(spread)
                .monitor(c.supervisor_options())
                .unwrap();
            let episodes = replay(&mut m, &log).unwrap().episodes;
            forces_total += forces.len();
            if forces.is_empty() {
                false_alarms += episodes.len();
            } else if !episodes.is_empty() {
                found += 1;
            }
            println!(
                "move {} in {duration} s, {} force(s): {} episode(s)",
                k + 1,
                forces.len(),
                episodes.len()
            );
            for e in &episodes {
                println!("  {e}");
            }
        }
    }
    println!("found {found}/{forces_total}; episodes without a force: {false_alarms}");
}
