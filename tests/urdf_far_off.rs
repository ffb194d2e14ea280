//! Issue 16, item 1: a URDF far from the arm, and a prior chosen from the data. A simulated UR5
//! whose upper arm, forearm and first wrist are 50–70 % heavier than its URDF is calibrated on
//! seven slow collision-free moves with the URDF as the model. The fit's prior on the inertial
//! parameters is chosen among 10, 20, 50 and 100 % of each parameter's scale by blocked
//! cross-validation (`robots::identify::inertial::PRIOR_WIDENINGS`): each of five folds of 1 s blocks
//! is predicted by the fit on the others, with the bodies made physical as the model will carry
//! them, and the narrowest prior within one standard error of the best is kept.
//!
//! A prior chosen by its evidence (MacKay's marginal likelihood over the same widenings) was
//! tried before and rejected: on the paper scenarios' single-motion calibrations, whose model
//! errors are correlated in time, it widened the prior and the scenarios found 4 of their 5
//! events. So did this cross-validation while it predicted with the fit's raw solution: at
//! 100 % the wrist bodies' fits were not physical, the model kept their URDF values while the
//! other bodies had been fitted around the unphysical ones, and the test motions' residual rose
//! to 8 N·m. Predicting with the physical model (bodies held at the URDF's are refitted
//! without) keeps 10 % there, and the scenarios unchanged (`tests/cli_outputs.rs`).

mod common;

use common::free_motion::{episodes, tour, twice_as_fast};
use common::session_run::DT;
use robots::model::builtin;
use tauwatch::scenarios::Noise;
use tauwatch::workflow::{fit_detector, no_friction, CalibrationSetup};

/// The moving residual RMS falls from 7.3 N·m to at most 0.1 (measured 0.064; the torque noise
/// through the LPOB is about 0.06), the moving N1 stays at most 1.1 N·m on every joint
/// (measured 0.21–1.05), and two moves twice as fast as the calibration's raise no episode.
/// Individual masses are not all identifiable from gravity and motion (bodies 2–4 trade: the
/// fit gives 11.1, 5.2, 1.8 kg for 13.4, 3.4, 2.1), so the test is on what the detector sees.
#[test]
fn a_urdf_far_from_the_arm_is_corrected_where_the_logs_see_it() {
    let ur5 = builtin::UR5;
    let mut plant = ur5;
    for (i, k) in [(1usize, 1.6), (2, 1.5), (3, 1.7)] {
        plant.joints[i].mass *= k;
        plant.joints[i].inertia *= k;
    }
    let mut rng = Noise::new(3);
    let calib = tour(&plant, 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(ur5, no_friction(), DT);
    let cal = fit_detector(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let fit = cal.inertial.as_ref().unwrap();
    let masses: Vec<f64> = cal.model.joints.iter().map(|j| j.mass).collect();
    let n1 = cal.calibration.lpob.moving;
    println!(
        "moving RMS {:.3} -> {:.3} N·m; prior widened {}; masses {masses:.2?}; N1 moving {:.3?}",
        fit.rms_before,
        fit.rms_after,
        fit.prior_widening,
        n1.as_slice()
    );
    assert!(
        fit.rms_before > 5.0,
        "the URDF is far off: {}",
        fit.rms_before
    );
    corrected_and_quiet(&plant, &setup, &cal, &mut rng);
    assert!(fit.prior_widening >= 2.0, "{}", fit.prior_widening);
}

/// On an arm within 5 % of its URDF (masses ±5 %, centres of mass moved by 1–2 cm:
/// `common::mismatched`), the same moves keep the narrow prior: widening it predicts the
/// held-out blocks no better.
#[test]
fn a_urdf_close_to_the_arm_keeps_the_narrow_prior() {
    let mut rng = Noise::new(4);
    let calib = tour(&common::mismatched::plant_model(), 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), DT);
    let cal = fit_detector(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let fit = cal.inertial.as_ref().unwrap();
    println!(
        "moving RMS {:.3} -> {:.3} N·m; prior widened {}",
        fit.rms_before, fit.rms_after, fit.prior_widening
    );
    assert_eq!(fit.prior_widening, 1.0);
}

/// A body far lighter than its URDF (the first wrist at 20 % of its mass): a fit that asks
/// for less than half the URDF's mass is not kept, the body stays at the URDF's and the others
/// are refitted without its columns. The calibration completes, says the body was kept and
/// that the logs did not excite it (every ratio 1), and its model is the URDF's.
#[test]
fn a_body_the_fit_cannot_make_physical_is_held_at_the_urdf() {
    let ur5 = builtin::UR5;
    let mut plant = ur5;
    plant.joints[3].mass *= 0.2;
    plant.joints[3].inertia *= 0.2;
    let mut rng = Noise::new(6);
    let calib = tour(&plant, 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(ur5, no_friction(), DT);
    let cal = fit_detector(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let fit = cal.inertial.as_ref().unwrap();
    println!(
        "prior widened {}; kept {:?}; dm {:.3?}; RMS {:.3} -> {:.3} N·m",
        fit.prior_widening, fit.kept_urdf, fit.delta_mass, fit.rms_before, fit.rms_after
    );
    assert!(fit.kept_urdf[3]);
    assert_eq!(cal.model.joints[3], ur5.joints[3]);
    let e = fit.excitation.as_ref().expect("the excitation is reported");
    let b = &e.bodies[3];
    assert!(std::iter::once(b.mass)
        .chain(b.first_moment)
        .chain(b.inertia)
        .all(|r| r == 1.0));
}

/// A URDF whose forearm and wrist bodies (3–6) have their inertial origins in another frame
/// (each 0.8 m along its z axis from where it is, as a CAD assembly frame would put them: their
/// links cannot carry them), as the model of an arm within 5 % of the true UR5
/// (`common::mismatched`). Corrected from that URDF as it is, the fit cannot move those bodies
/// back under any prior it may choose: it holds two of them at the URDF's (their corrections
/// are not physical) and leaves 6.2 N·m. `calibrate` first moves every centre its link cannot
/// carry to the link's midpoint (`robots::identify::com_plausibility`); from there the same fit leaves
/// the moving residual at most 0.1 N·m (measured 0.047; the torque noise through the LPOB is
/// about 0.06), N1 at most 1.1 N·m (0.19–0.69), and moves twice as fast raise no episode. The
/// URDF as it is must leave over 1 N·m, so the test bites.
#[test]
fn inertial_origins_in_another_frame_are_recentred_before_the_fit() {
    let ur5 = builtin::UR5;
    let mut wrong = ur5;
    for j in wrong.joints.iter_mut().skip(2) {
        j.com += nalgebra::Vector3::new(0.0, 0.0, 0.8);
    }
    let plant = common::mismatched::plant_model();
    let mut rng = Noise::new(8);
    let calib = tour(&plant, 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let fit_from = |model| {
        let setup = CalibrationSetup::new(model, no_friction(), DT);
        let cal =
            fit_detector(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
        (setup, cal)
    };
    // The URDF as it is: its fit alone (a whole calibration refuses it, its residual beyond
    // the level over half a log: the model does not fit, or the log holds forces).
    let as_is = tauwatch::workflow::fit_inertial(
        &CalibrationSetup::new(wrong, no_friction(), DT),
        &logs,
        observer_core::CalibrationOptions::default().joint_states,
    )
    .unwrap()
    .unwrap();
    let (recentred, doubts) = robots::identify::com_plausibility::recentred(&wrong);
    let (setup, cal) = fit_from(recentred);
    let (a, b) = (&as_is, cal.inertial.as_ref().unwrap());
    let n1 = cal.calibration.lpob.moving;
    println!(
        "kept {:?} {:?}; dm {:.3?}; recentred bodies {:?}; moving RMS as is {:.3} -> {:.3} N·m (prior widened {}), recentred {:.3} -> {:.3} (widened {}); N1 moving {:.3?}",
        a.kept_urdf, b.kept_urdf, b.delta_mass,
        doubts.iter().map(|d| d.body).collect::<Vec<_>>(),
        a.rms_before, a.rms_after, a.prior_widening, b.rms_before, b.rms_after, b.prior_widening,
        n1.as_slice()
    );
    assert!(
        a.rms_after.is_finite() && a.rms_after > 1.0,
        "{}",
        a.rms_after
    );
    corrected_and_quiet(&plant, &setup, &cal, &mut rng);
}

/// The correction left the moving residual at most 0.1 N·m, N1 moving at most 1.1 N·m on
/// every joint, and two moves twice as fast as the calibration's raise no episode.
fn corrected_and_quiet(
    plant: &robots::SerialChain<f64, 6>,
    setup: &CalibrationSetup<6>,
    cal: &tauwatch::workflow::Calibrated<6>,
    rng: &mut Noise,
) {
    let fit = cal.inertial.as_ref().unwrap();
    assert!(
        fit.rms_after.is_finite() && fit.rms_after <= 0.1,
        "{}",
        fit.rms_after
    );
    let n1 = cal.calibration.lpob.moving;
    assert!(n1.iter().all(|v| v.is_finite() && *v <= 1.1), "{n1}");
    let count: usize = twice_as_fast(plant, rng)
        .iter()
        .map(|test| episodes(setup, cal, test).len())
        .sum();
    assert_eq!(count, 0, "no false alarm at twice the speed");
}

/// `check` names a body whose centre of mass its link cannot carry, with the distance, the
/// limit and where the fit starts it: the UR5's URDF with the forearm's inertial origin moved
/// from 0.25 to 1.05 m along its axis is 0.658 m from the segment to the wrist (the forearm's
/// 0.392 m; at most 0.2 + 0.196 m), and starts at the midpoint (0, 0, 0.196). The URDF as
/// published gets no such sentence.
#[test]
fn check_names_a_centre_of_mass_outside_its_link() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("robots/urdf/ur5_robot.urdf")).unwrap();
    let forearm = r#"<origin rpy="0 0 0" xyz="0.0 0.0 0.25"/>"#;
    assert_eq!(text.matches(forearm).count(), 1);
    let dir = tempfile::tempdir().unwrap();
    let moved = dir.path().join("moved.urdf");
    std::fs::write(
        &moved,
        text.replace(forearm, r#"<origin rpy="0 0 0" xyz="0.0 0.0 1.05"/>"#),
    )
    .unwrap();
    let log = root.join("tests/fixtures/sessions/clean/calib_free.csv.gz");
    let urdf = root.join("robots/urdf/ur5_robot.urdf");
    for (path, expected) in [(&moved, true), (&urdf, false)] {
        let (code, out, err) = common::cli::run(&[
            "check",
            "--urdf",
            &path.display().to_string(),
            "--free",
            &log.display().to_string(),
        ]);
        assert_eq!(code, 0, "{err}");
        let lines: Vec<&str> = out
            .lines()
            .filter(|l| l.contains("the URDF puts its centre of mass"))
            .collect();
        if expected {
            assert_eq!(lines.len(), 1, "{out}");
            assert!(
                lines[0].contains("body 3: the URDF puts its centre of mass 0.658 m")
                    && lines[0].contains("at most 0.396 m")
                    && lines[0].contains("midpoint (0.000, 0.000, 0.196) m"),
                "{}",
                lines[0]
            );
        } else {
            assert!(lines.is_empty(), "{lines:?}");
        }
    }
}
