//! Thresholds that hold beyond the calibrated motions (issue 16, item 5): a simulated UR5 unlike
//! its model (`common::mismatched`) carrying an unmodelled 2.5 kg tool, calibrated on slow
//! motions, then run on motions twice as fast (durations halved: four times the accelerations). The thresholds of the peak rule are
//! exceeded there by the model's error alone; the envelope in the arm's state
//! (`observer_core::thresholds`, fitted by the calibration) grows with the motion and is not,
//! while the same push and impact are still found, as fast.

mod common;

use common::arm::{force, motion, DT};
use common::mismatched::{friction_known_to_10_percent, labelled_pushes};
use common::mismatched::{plant_model, simulate_plant, truth_event, COULOMB, VISCOUS};
use common::scoring::Score;
use nalgebra::Vector3;
use observer_core::{Calibration, CalibrationOptions, EpisodeKind};
use robots::model::builtin;
use robots::model::inertial::Payload;
use robots::simulation::{ExternalForce, ForceProfile};
use robots::simulation::{PointToPoint, Simulated};
use tauwatch::log::Sample;
use tauwatch::workflow::{fit_detector, replay, CalibrationSetup};

const A: [f64; 6] = [0.0, -1.2, 1.4, -0.5, 1.2, 0.0];
const B: [f64; 6] = [0.6, -0.8, 1.0, -1.0, 1.5, 0.4];
const C: [f64; 6] = [-0.4, -1.0, 1.6, -0.7, 0.9, -0.3];

/// The simulated arm: the mismatched UR5 with a 2.5 kg tool 0.1 m out along the flange axis.
fn simulate(
    trajectory: PointToPoint<6>,
    forces: &[ExternalForce],
    seconds: f64,
    seed: u64,
) -> (Vec<Sample<6>>, Vec<Simulated<6>>) {
    let tool = Payload::point(2.5, Vector3::new(0.0, 0.0, 0.1));
    simulate_plant(
        tool.attach_to(&plant_model()),
        trajectory,
        forces,
        seconds,
        seed,
    )
}

/// The observer's setup: the URDF, and friction known to ±10 % (an identification's error).
fn setup() -> CalibrationSetup<6> {
    CalibrationSetup::new(
        builtin::UR5,
        friction_known_to_10_percent(COULOMB, VISCOUS),
        DT,
    )
}

/// Calibration on slow motions (2.5 s and 3 s moves): a collision-free run and a run with two
/// labelled pushes.
fn calibrated(envelope: bool) -> (CalibrationSetup<6>, Calibration<f64, 6>) {
    let (free, _) = simulate(motion(A, B, 0.5, 2.5), &[], 3.5, 1);
    let (forces, labels) = labelled_pushes(30.0);
    let (push_log, _) = simulate(motion(B, C, 0.5, 3.0), &forces, 5.0, 2);
    let options = CalibrationOptions {
        envelope,
        ..CalibrationOptions::default()
    };
    let s = setup();
    let cal = fit_detector(&s, &[(&free, &[]), (&push_log, &labels)], options).unwrap();
    (s.with_model(cal.model), cal.calibration)
}

/// Episodes of one log.
fn episodes(
    s: &CalibrationSetup<6>,
    c: &Calibration<f64, 6>,
    log: &[Sample<6>],
) -> Vec<observer_core::Episode<f64, 6>> {
    let mut m = s.monitor(c.supervisor_options()).unwrap();
    let r = replay(&mut m, log).unwrap();
    assert!(r.faults.is_empty());
    r.episodes
}

/// Three collision-free motions twice as fast as the calibrated ones (1.25–1.5 s moves): the
/// envelope raises no false alarm on them. Expected values: the count of episodes on logs
/// without any force is the count of false alarms. The peak rule's count is printed, not
/// asserted: it was above 0 while the fit's first-moment columns carried inertia with them, and is
/// 0 since each parameter is a column of its own (the corrected model leaves too little error
/// here for either rule to cross); on the URDF's model, uncorrected, both rules raise one.
#[test]
fn no_false_alarm_on_motions_twice_as_fast_as_calibrated() {
    let fast = [
        simulate(motion(C, A, 0.5, 1.5), &[], 2.5, 11).0,
        simulate(motion(A, C, 0.5, 1.25), &[], 2.2, 12).0,
        simulate(motion(B, A, 0.5, 1.25), &[], 2.2, 13).0,
    ];
    let (s, peak_rule) = calibrated(false);
    let (s_env, env) = calibrated(true);
    let count = |s: &CalibrationSetup<6>, c: &Calibration<f64, 6>| -> usize {
        fast.iter().map(|log| episodes(s, c, log).len()).sum()
    };
    let (without, with) = (count(&s, &peak_rule), count(&s_env, &env));
    println!("false alarms on the fast motions: peak rule {without}, envelope {with}");
    println!("envelope: {:?}", env.lpob_envelope);
    assert_eq!(with, 0, "the envelope raised false alarms");
    // The envelope is no looser than the peak rule where the arm rests: its constants are at
    // most the peak rule's (the envelope covers the same samples with fewer N·m at rest).
    for i in 0..6 {
        assert!(
            env.lpob.rest[i] <= peak_rule.lpob.rest[i] + 1e-9,
            "joint {}",
            i + 1
        );
    }
}

/// On a fast motion, a 40 N push on link 3 and a 200 N, 15 ms impact on link 2 (its own
/// dynamic torque lifts the envelope by at most half its residual): both found, right kind
/// and link, no false alarm, the impact within 10 ms.
#[test]
fn the_envelope_still_finds_a_push_and_an_impact_on_a_fast_motion() {
    let forces = [
        force(
            3,
            0.25,
            [0.0, 0.3, -1.0],
            ForceProfile::RaisedCosine {
                start: 0.55,
                duration: 1.0,
                peak: 40.0,
            },
        ),
        force(
            2,
            0.2,
            [0.2, -1.0, 0.1],
            ForceProfile::HalfSine {
                start: 1.85,
                duration: 0.015,
                peak: 200.0,
            },
        ),
    ];
    let (log, sim) = simulate(motion(C, A, 0.5, 1.5), &forces, 2.5, 21);
    let (s, c) = calibrated(true);
    let eps = episodes(&s, &c, &log);
    for e in &eps {
        println!("{e}");
    }
    let truth = [
        truth_event(EpisodeKind::Contact, 3, 0.55, 1.55, &sim),
        truth_event(EpisodeKind::Collision, 2, 1.85, 1.865, &sim),
    ];
    let mut score = Score::default();
    score.add("fast", &truth, &eps);
    for p in &score.problems {
        println!("  {p}");
    }
    assert_eq!(score.found, 2);
    assert_eq!(score.false_alarms, 0);
    assert_eq!(score.kind_right, 2);
    assert_eq!(score.link_right, 2);
    let delay = score.max_delay_ms();
    assert!(delay.is_finite() && delay <= 10.0, "delay {delay} ms");
}
