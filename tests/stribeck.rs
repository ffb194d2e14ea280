//! Issue 16, item 1: the Stribeck excess of real drives (paper Eq. 35–36), identified from
//! ordinary collision-free motion jointly with the inertial correction and Coulomb + viscous
//! friction, where the logs show it. The plant is a simulated UR5 unlike its model
//! (`common::mismatched`) whose joints 1 and 2 carry an excess over their Coulomb level at low
//! speed: joint 1 of Eq. 36's exponential form at one of the candidate velocities, joint 2 of the
//! Gaussian form (σ = 2, Armstrong's) at a velocity between candidates, so the fitted form is
//! not the plant's. The truth is the plant's friction. Also how broadly the friction turns
//! from one direction to the other (its sign scale ε), identified alongside.

mod common;

use common::arm::{motion, DT};
use common::cli::{episodes, run, s};
use common::free_motion::{write_csv, TEST_MOVES, TOUR};
use common::mismatched::{
    assert_push_and_impact_found, plant_friction, plant_model, push_and_impact, simulate_with,
};
use observer_core::CalibrationOptions;
use robots::identify::inertial::StribeckExcess;
use robots::model::builtin;
use robots::model::friction::SmoothStribeck;
use tauwatch::log::Sample;
use tauwatch::workflow::{
    calibrate_thresholds, fit_detector, no_friction, replay, Calibrated, CalibrationSetup,
    FRICTION_SIGN_SCALE,
};

/// The plant's friction: `common::mismatched`'s Coulomb + viscous (its sign smoothed as the
/// compensation smooths it), with joint 1's excess
/// 2.0 N·m·e^{−|q̇|/0.1} and joint 2's 2.0 N·m·e^{−(q̇/0.07)²}.
fn stribeck_plant() -> SmoothStribeck<f64, 6> {
    let mut f = plant_friction();
    f.joints[0].stribeck = 2.0;
    f.joints[0].stribeck_velocity = 0.1;
    f.joints[0].shape = 1.0;
    f.joints[1].stribeck = 2.0;
    f.joints[1].stribeck_velocity = 0.07;
    f.joints[1].shape = 2.0;
    // The compensation's sign smoothing: `plant_friction`'s 0.02 rad/s would leave, below
    // 0.05 rad/s, a friction lower than the compensation's that the fit would have to explain.
    f.epsilon = nalgebra::SVector::repeat(FRICTION_SIGN_SCALE);
    f
}

/// The tour's seven moves (2.5 s each) on the plant with `friction`, calibrated with the
/// friction identified from them (the setup starts from none, as `calibrate` without
/// `--friction` does).
fn calibrated(
    friction: SmoothStribeck<f64, 6>,
) -> (CalibrationSetup<6>, Calibrated<6>, Vec<Vec<Sample<6>>>) {
    let logs: Vec<Vec<Sample<6>>> = TOUR
        .windows(2)
        .enumerate()
        .map(|(k, w)| {
            let m = motion(w[0], w[1], 0.5, 2.5);
            simulate_with(plant_model(), friction, m, &[], 3.5, 10 + k as u64).0
        })
        .collect();
    let refs: Vec<_> = logs.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), DT).identifying_friction();
    let cal = fit_detector(&setup, &refs, CalibrationOptions::default()).unwrap();
    let run = setup.with_model(cal.model).with_friction(cal.friction);
    (run, cal, logs)
}

/// Each joint's Stribeck excess the calibration found.
fn excesses(cal: &Calibrated<6>) -> [Option<StribeckExcess>; 6] {
    let delta = cal.inertial.as_ref().and_then(|g| g.friction_delta);
    delta.expect("friction identified").map(|d| d.stribeck)
}

/// The excess of joint `j`'s friction at speed `v` > 0: its friction less Coulomb + viscous +
/// offset, without the sign smoothing.
fn excess(f: &SmoothStribeck<f64, 6>, j: usize, v: f64) -> f64 {
    let p = f.joints[j];
    if p.stribeck == 0.0 {
        return 0.0;
    }
    p.stribeck * (-(v / p.stribeck_velocity).abs().powf(p.shape)).exp()
}

/// Joints 1 and 2 get an excess, and no other joint does. Over the speeds the calibration
/// logs visit (every sample of the joint moving faster than 0.01 rad/s), the identified
/// friction's odd part (Coulomb, viscous, excess; the offset is the mean of the two
/// directions, which the gravity of joint 2 trades with) is within an RMS of 0.1 N·m of the
/// plant's, less than half what the best Coulomb + viscous line through the plant's friction
/// at those same speeds leaves.
#[test]
fn a_stribeck_excess_is_identified_where_the_logs_show_it() {
    let truth = stribeck_plant();
    let (_, cal, logs) = calibrated(truth);
    for (j, e) in excesses(&cal).iter().enumerate() {
        println!("joint {}: {e:?}", j + 1);
        assert_eq!(e.is_some(), j < 2, "joint {}", j + 1);
    }
    let found = cal.friction;
    // `detector.toml`'s `[friction]` carries the excess as it is.
    let text = toml::to_string(&found).unwrap();
    let back: SmoothStribeck<f64, 6> = toml::from_str(&text).unwrap();
    assert_eq!(back, found, "{text}");
    assert!(back.validate().is_ok());
    for j in 0..2 {
        let speeds: Vec<f64> = logs
            .iter()
            .flatten()
            .map(|s| s.qd[j].abs())
            .filter(|v| *v > 0.01)
            .collect();
        let odd = |f: &SmoothStribeck<f64, 6>, v: f64| {
            let p = f.joints[j];
            p.coulomb + p.viscous * v + excess(f, j, v)
        };
        let want: Vec<f64> = speeds.iter().map(|v| odd(&truth, *v)).collect();
        let rms = |got: &dyn Fn(f64) -> f64| {
            let sum: f64 = speeds
                .iter()
                .zip(&want)
                .map(|(v, w)| (got(*v) - w).powi(2))
                .sum();
            (sum / speeds.len() as f64).sqrt()
        };
        let (c, v) = line_through(&speeds, &want);
        let (identified, line) = (rms(&|s| odd(&found, s)), rms(&|s| c + v * s));
        let p = found.joints[j];
        println!(
            "joint {}: {} samples; Fc {:.3} Fv {:.3} Fo {:.3} Fs {:.3} at {:.3} rad/s; RMS {identified:.3} N·m, the best line {line:.3}",
            j + 1,
            speeds.len(),
            p.coulomb,
            p.viscous,
            p.offset,
            p.stribeck,
            p.stribeck_velocity,
        );
        assert!(
            identified.is_finite() && identified <= 0.1,
            "joint {}",
            j + 1
        );
        assert!(identified <= 0.5 * line, "joint {}", j + 1);
    }
}

/// The least-squares line c + v·s through the points (s, y).
fn line_through(s: &[f64], y: &[f64]) -> (f64, f64) {
    let n = s.len() as f64;
    let (ms, my) = (s.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (a, b) in s.iter().zip(y) {
        sxy += (a - ms) * (b - my);
        sxx += (a - ms) * (a - ms);
    }
    let v = sxy / sxx;
    (my - v * ms, v)
}

/// On the same plant without any excess, no joint gets one: the candidates do not fit the
/// noise or the model mismatch, with the plant's sign smoothed as the compensation's or over
/// 0.02 rad/s (which leaves a friction below the compensation's at low speed, fitted as a
/// negative excess of 0.2–1.4 N·m with strong evidence: no static excess, so not kept).
///
/// And the sign scale: where the plant's friction turns as sharply as the compensation's, every
/// joint keeps 0.005 rad/s; where it turns over 0.02 rad/s, joints 1–3 (Coulomb 1.2–2.0 N·m)
/// get 0.02 and no joint gets a scale the plant does not have (the wrists' 0.3–0.4 N·m may
/// keep 0.005: measured, they do). With it the moving N1 of joints 1–3 is at most half the one
/// the same coefficients give at 0.005 (measured 0.70, 0.70, 0.38 N·m against 2.40, 2.18,
/// 1.53): a sharp step reads its difference at every start and stop as external torque.
#[test]
fn no_excess_is_found_where_the_plant_has_none_and_its_sign_scale_is() {
    for epsilon in [FRICTION_SIGN_SCALE, 0.02] {
        let mut plant = plant_friction();
        plant.epsilon = nalgebra::SVector::repeat(epsilon);
        let (run, cal, logs) = calibrated(plant);
        for (j, e) in excesses(&cal).iter().enumerate() {
            println!("ε {epsilon}, joint {}: {e:?}", j + 1);
            assert!(e.is_none(), "ε {epsilon}, joint {}", j + 1);
            assert_eq!(cal.friction.joints[j].stribeck, 0.0);
        }
        let found = cal.friction.epsilon;
        println!("ε {epsilon}: identified {found:?}");
        for (j, e) in found.iter().enumerate() {
            let sharp = epsilon == FRICTION_SIGN_SCALE || j >= 3;
            if sharp {
                assert!(
                    *e == FRICTION_SIGN_SCALE || *e == epsilon,
                    "joint {}: {e}",
                    j + 1
                );
            } else {
                assert_eq!(*e, epsilon, "joint {}", j + 1);
            }
        }
        if epsilon == FRICTION_SIGN_SCALE {
            assert_eq!(
                found,
                nalgebra::SVector::<f64, 6>::repeat(FRICTION_SIGN_SCALE)
            );
            continue;
        }
        let mut step = cal.friction;
        step.epsilon = nalgebra::SVector::repeat(FRICTION_SIGN_SCALE);
        let refs: Vec<_> = logs.iter().map(|l| (l.as_slice(), &[][..])).collect();
        let sharp = calibrate_thresholds(
            &run.clone().with_friction(step),
            &refs,
            CalibrationOptions::default(),
        )
        .unwrap();
        let (broad, sharp) = (cal.calibration.lpob.moving, sharp.lpob.moving);
        println!("N1 moving at the identified scale {broad:.3?}, at 0.005 {sharp:.3?}");
        for j in 0..3 {
            assert!(
                broad[j].is_finite() && broad[j] <= 0.5 * sharp[j],
                "joint {}",
                j + 1
            );
        }
    }
}

/// With the excess compensated, the two test moves at twice the calibration's speed raise no
/// episode, and a push on link 3 and an impact on link 2 during another move are found with the
/// right kind and link, the impact within 10 ms.
#[test]
fn detection_holds_with_the_excess_compensated() {
    let truth = stribeck_plant();
    let (run, cal, _) = calibrated(truth);
    let options = cal.calibration.supervisor_options();
    for (k, (from, to)) in TEST_MOVES.iter().enumerate() {
        let (log, _) = simulate_with(
            plant_model(),
            truth,
            motion(*from, *to, 0.5, 1.25),
            &[],
            2.5,
            30 + k as u64,
        );
        let mut m = run.monitor(options).unwrap();
        let r = replay(&mut m, &log).unwrap();
        for e in &r.episodes {
            println!("free move {k}: {e}");
        }
        assert!(r.episodes.is_empty(), "free move {k}");
    }
    let (log, sim) = simulate_with(
        plant_model(),
        truth,
        motion(TOUR[2], TOUR[5], 0.5, 3.0),
        &push_and_impact(),
        4.5,
        40,
    );
    let mut m = run.monitor(options).unwrap();
    let r = replay(&mut m, &log).unwrap();
    assert_push_and_impact_found("stribeck", &sim, &r.episodes);
}

/// `calibrate` (no `--friction`) on `logs` written as CSV into `dir`: its report and the
/// `detector.toml` it wrote.
fn calibrate_cli(logs: &[Vec<Sample<6>>], dir: &std::path::Path) -> (String, std::path::PathBuf) {
    let mut args = vec![
        "calibrate".to_string(),
        "--robot".into(),
        "ur5".into(),
        "--free".into(),
    ];
    for (k, log) in logs.iter().enumerate() {
        let p = dir.join(format!("free_{k}.csv"));
        write_csv(&p, log);
        args.push(s(&p).to_string());
    }
    let detector = dir.join("detector.toml");
    args.extend(["-o".into(), s(&detector).to_string()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, out, err) = run(&refs);
    println!("{out}{err}");
    assert_eq!(code, 0, "{err}");
    (out, detector)
}

/// `observe` with `detector` runs the first test move, twice as fast as the calibration's, on
/// the plant with `friction` without an episode.
fn observe_runs_a_fast_move(friction: SmoothStribeck<f64, 6>, detector: &std::path::Path) {
    let (from, to) = TEST_MOVES[0];
    let m = motion(from, to, 0.5, 1.25);
    let (test, _) = simulate_with(plant_model(), friction, m, &[], 2.5, 50);
    let dir = detector.parent().unwrap();
    let test_path = dir.join("test.csv");
    write_csv(&test_path, &test);
    let (code, out, err) = run(&["observe", "--config", s(detector), "--json", s(&test_path)]);
    assert_eq!(code, 0, "{err}");
    assert!(episodes(&out).is_empty(), "{out}");
}

/// The command line end to end: `calibrate` on the seven moves written as CSV (no `--friction`)
/// names joints 1 and 2's excess and no other joint's, `detector.toml`'s `[friction]` carries
/// them, and `observe` with that file runs a test move twice as fast without an episode.
#[test]
fn calibrate_names_the_excess_and_observe_runs_it() {
    let truth = stribeck_plant();
    let (_, _, logs) = calibrated(truth);
    let tmp = tempfile::tempdir().unwrap();
    let (out, detector) = calibrate_cli(&logs, tmp.path());
    for j in 1..=6 {
        let line = format!("joint {j}: a Stribeck excess of");
        assert_eq!(out.contains(&line), j <= 2, "joint {j}: {out}");
    }
    let cfg = tauwatch::settings::DetectorFile::read(&detector).unwrap();
    for (j, p) in cfg.friction.joints.iter().enumerate() {
        assert_eq!(p.stribeck > 0.0, j < 2, "joint {}: {p:?}", j + 1);
    }
    observe_runs_a_fast_move(truth, &detector);
}

/// The command line on a plant whose friction turns over 0.02 rad/s (`common::mismatched`'s,
/// no excess): `calibrate` names joints 1–3 with 0.02 rad/s in a sentence, `detector.toml`
/// carries the per-joint ε, and `observe` runs a test move twice as fast without an episode.
#[test]
fn calibrate_names_a_broad_sign_scale_and_observe_runs_it() {
    let plant = plant_friction();
    let (_, _, logs) = calibrated(plant);
    let tmp = tempfile::tempdir().unwrap();
    let (out, detector) = calibrate_cli(&logs, tmp.path());
    let line = out
        .lines()
        .find(|l| l.contains("over a broader speed than the compensation's sign scale"))
        .unwrap_or_else(|| panic!("no sign-scale sentence: {out}"));
    for j in 1..=3 {
        assert!(line.contains(&format!("joint {j} (0.02 rad/s)")), "{line}");
    }
    let cfg = tauwatch::settings::DetectorFile::read(&detector).unwrap();
    for j in 0..3 {
        assert_eq!(cfg.friction.epsilon[j], 0.02, "joint {}", j + 1);
    }
    observe_runs_a_fast_move(plant, &detector);
}
