//! A joint that creeps is sliding, not stuck (issue 16: heavy friction). In a point-to-point
//! move a joint with a small share of the motion crawls at a few mrad/s for seconds; its
//! friction is then kinetic, with the sign of its motion, and the friction compensation has it
//! (above the sign scale ε). Judged against its *rest* threshold, which covers any static
//! friction up to breakaway, such a joint is blinded: a 250 N impact on link 3 while joint 3
//! crawled at 6–9 mrad/s was named link 2, because joint 3's residual stayed under its rest
//! threshold (the reallike `heavy_friction_100hz` arm showed it). The standstill speed is
//! therefore ε itself: slower, the compensation gives under 76 % of F_c and the joint may stick;
//! faster, it slides and its moving threshold applies.
//!
//! The plant is the mismatched UR5 of `common::mismatched` with heavy friction (Coulomb 6–8 N·m
//! on joints 1–2, 1 N·m on the creeping joint 3, which a PD controller without friction
//! feed-forward could not make crawl against more), its sign smoothed over the compensation's own ε; the observer knows the
//! friction to ±10 %.

mod common;

use common::arm::{force, motion, DT};
use common::mismatched::{friction_known_to_10_percent, labelled_pushes};
use common::mismatched::{joint_friction, plant_model, simulate_with, truth_event};
use common::scoring::Score;
use observer_core::{Calibration, CalibrationOptions, EpisodeKind, JointStateOptions};
use robots::model::builtin;
use robots::simulation::{ExternalForce, ForceProfile, PointToPoint, Simulated};
use tauwatch::log::Sample;
use tauwatch::workflow::{
    fit_detector, replay, replay_into, CalibrationSetup, FRICTION_SIGN_SCALE,
};

const COULOMB: [f64; 6] = [8.0, 6.0, 1.0, 1.5, 1.5, 1.5];
const VISCOUS: [f64; 6] = [10.0, 10.0, 2.0, 2.0, 2.0, 2.0];

const A: [f64; 6] = [0.0, -1.2, 1.4, -0.5, 1.2, 0.0];
const B: [f64; 6] = [0.6, -0.8, 1.0, -1.0, 1.5, 0.4];
const C: [f64; 6] = [-0.4, -1.0, 1.6, -0.7, 0.9, -0.3];

fn simulate(
    trajectory: PointToPoint<6>,
    forces: &[ExternalForce],
    seconds: f64,
    seed: u64,
) -> (Vec<Sample<6>>, Vec<Simulated<6>>) {
    let mut plant_friction = joint_friction(COULOMB, VISCOUS);
    plant_friction.epsilon = nalgebra::SVector::repeat(FRICTION_SIGN_SCALE);
    simulate_with(
        plant_model(),
        plant_friction,
        trajectory,
        forces,
        seconds,
        seed,
    )
}

fn setup() -> CalibrationSetup<6> {
    CalibrationSetup::new(
        builtin::UR5,
        friction_known_to_10_percent(COULOMB, VISCOUS),
        DT,
    )
}

/// Calibrated as a user would: a collision-free log and one with two labelled pushes, ordinary
/// moves (no creeping joint in either).
fn calibrated(
    states: JointStateOptions<f64>,
    envelope: bool,
) -> (CalibrationSetup<6>, Calibration<f64, 6>) {
    let (free, _) = simulate(motion(A, B, 0.5, 2.5), &[], 3.5, 1);
    let (forces, labels) = labelled_pushes(40.0);
    let (push_log, _) = simulate(motion(B, C, 0.5, 3.0), &forces, 5.0, 2);
    let options = CalibrationOptions {
        joint_states: states,
        envelope,
        ..CalibrationOptions::default()
    };
    let s = setup();
    let cal = fit_detector(&s, &[(&free, &[]), (&push_log, &labels)], options).unwrap();
    (s.with_model(cal.model), cal.calibration)
}

/// The test move: joints 1, 2, 4, 5 and 6 move as usual over 3 s, joint 3 by 15 mrad only
/// (quintic: 9.4 mrad/s at mid-move as planned; the PD controller against joint 3's friction
/// lags, so the joint crawls at 5–9.6 mrad/s from 1.0 s to 1.5 s into the move).
const MOVE_START: f64 = 0.5;
const MOVE: f64 = 3.0;
const JOINT3_STEP: f64 = 0.015;
/// The impact: 250 N for 15 ms on link 3, 1.3 s into the move (joint 3 at 9 mrad/s).
const IMPACT: f64 = MOVE_START + 1.3;

fn creeping_run() -> (Vec<Sample<6>>, Vec<Simulated<6>>) {
    let mut to = B;
    to[2] = A[2] + JOINT3_STEP;
    let impact = force(
        3,
        0.25,
        [0.0, 0.3, -1.0],
        ForceProfile::HalfSine {
            start: IMPACT,
            duration: 0.015,
            peak: 250.0,
        },
    );
    simulate(motion(A, to, MOVE_START, MOVE), &[impact], 4.0, 31)
}

/// Property: an impact on link 3 while joint 3 creeps between ε and 2ε (the old standstill
/// speed) is found, as a collision, on link 3, with no false alarm and within 10 ms; and joint 3
/// is judged against its moving threshold there (without the envelope, the threshold in force at
/// the impact is N1 moving exactly). The joint speeds come from the simulation's truth (asserted,
/// so the test stays about a creeping joint); the event's truth is the simulated external torque.
#[test]
fn an_impact_on_a_creeping_joint_is_named_by_its_link() {
    let (log, sim) = creeping_run();
    let at_impact = sim
        .iter()
        .find(|s| s.t >= IMPACT - 0.005)
        .expect("the run covers the impact");
    let creep = at_impact.qd[2].abs();
    assert!(
        creep.is_finite() && creep > FRICTION_SIGN_SCALE && creep < 2.0 * FRICTION_SIGN_SCALE,
        "joint 3 at {creep} rad/s at the impact"
    );
    let defaults = JointStateOptions::default();
    assert_eq!(defaults.standstill_speed, FRICTION_SIGN_SCALE);
    let (s, c) = calibrated(defaults, true);
    let mut m = s.monitor(c.supervisor_options()).unwrap();
    let r = replay(&mut m, &log).unwrap();
    assert!(r.faults.is_empty());
    for e in &r.episodes {
        println!("{e}");
    }
    let truth = [truth_event(
        EpisodeKind::Collision,
        3,
        IMPACT,
        IMPACT + 0.015,
        &sim,
    )];
    let mut score = Score::default();
    score.add("creeping", &truth, &r.episodes);
    for p in &score.problems {
        println!("  {p}");
    }
    assert_eq!(score.found, 1);
    assert_eq!(score.false_alarms, 0);
    assert_eq!((score.kind_right, score.link_right), (1, 1));
    let delay = score.max_delay_ms();
    assert!(delay.is_finite() && delay <= 10.0, "delay {delay} ms");

    // Which threshold joint 3 meets: without the envelope the one in force is N1 of its state.
    let in_force = |states: JointStateOptions<f64>| {
        let (s, c) = calibrated(states, false);
        let mut m = s.monitor(c.supervisor_options()).unwrap();
        let mut at = f64::NAN;
        replay_into(&mut m, &log, |x, o| {
            if at.is_nan() && x.t >= IMPACT {
                at = o.lpob_thresholds[2];
            }
        })
        .unwrap();
        (at, c.lpob.rest[2], c.lpob.moving[2])
    };
    let (now, rest, moving) = in_force(defaults);
    println!(
        "joint 3 at {creep:.4} rad/s: N1 in force {now:.3} (rest {rest:.3}, moving {moving:.3})"
    );
    assert!(
        now.is_finite() && (now - moving).abs() <= 1e-12,
        "N1 in force {now}, moving {moving}"
    );
    let old = JointStateOptions {
        standstill_speed: 2.0 * FRICTION_SIGN_SCALE,
        ..defaults
    };
    let (before, rest, _) = in_force(old);
    println!("standstill 2ε: N1 in force {before:.3}");
    assert!(
        before.is_finite() && (before - rest).abs() <= 1e-12,
        "2ε: N1 in force {before}, rest {rest}"
    );
}
