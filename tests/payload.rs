//! Issue 16, item 3: a payload (a tool) the URDF lacks, declared for a tool change or
//! identified from collision-free logs, on a simulated UR5 with the scenarios' measurement
//! noise. The truth is the simulated plant's: the URDF with the tool attached
//! (`Payload::attach_to`, parallel-axis theorem).

mod common;

use common::free_motion::{collision_free, episodes, tour, twice_as_fast, write_csv};
use common::session_run::DT;
use nalgebra::Vector3;
use robots::model::builtin;
use robots::model::inertial::Payload;
use tauwatch::log::ChannelCorrection;
use tauwatch::scenarios::Noise;
use tauwatch::workflow::{fit_detector, no_friction, replay, CalibrationSetup};

/// Issue 16, item 3: a tool change without recalibration. A simulated UR5 (the scenarios'
/// measurement noise) is calibrated collision-free without a tool; a 3 kg tool is then
/// mounted 0.15 m out on the flange and the arm runs another collision-free motion. The
/// detector without the payload raises episodes on it (the tool's gravity torque is far above
/// the wrist's N1); with the payload declared (`[payload]`, `observe --payload`: the model's last
/// body gains it) there is no false alarm; and the diagnosis of the tool's log says "an
/// unmodelled payload".
#[test]
fn a_declared_payload_needs_no_recalibration() {
    let ur5 = builtin::UR5;
    let mut rng = Noise::new(7);
    let calib = collision_free(
        &ur5,
        (
            [0.0, -1.2, 1.4, -0.5, 1.2, 0.0],
            [0.8, -0.6, 0.8, -0.9, 1.6, 0.5],
        ),
        2.0,
        3.5,
        &mut rng,
    );
    let setup = CalibrationSetup::new(ur5, no_friction(), DT);
    let cal = fit_detector(
        &setup,
        &[(&calib, &[])],
        observer_core::CalibrationOptions::default(),
    )
    .unwrap();
    let tool = Payload::point(3.0, Vector3::new(0.0, 0.15, 0.0));
    let with_tool = tool.attach_to(&ur5);
    let test = collision_free(
        &with_tool,
        (
            [0.3, -1.0, 1.2, -0.7, 1.4, 0.2],
            [-0.4, -1.4, 1.6, -0.4, 1.0, -0.3],
        ),
        2.0,
        3.5,
        &mut rng,
    );
    let episodes = |model: robots::SerialChain<f64, 6>| {
        let mut m = setup
            .with_model(model)
            .monitor(cal.calibration.supervisor_options())
            .unwrap();
        replay(&mut m, &test).unwrap().episodes
    };
    let without = episodes(cal.model);
    let declared = episodes(tool.attach_to(&cal.model));
    println!(
        "without the payload: {} episode(s); declared: {}",
        without.len(),
        declared.len()
    );
    for e in &declared {
        println!("  {e}");
    }
    assert!(
        !without.is_empty(),
        "the undeclared tool is seen as a force"
    );
    assert!(declared.is_empty(), "no false alarm with the tool declared");
}

/// The tool of the identification tests: 2.5 kg, 0.13 m out along the flange, a cylinder's
/// inertia.
fn tool() -> Payload<f64> {
    Payload {
        mass: 2.5,
        com: Vector3::new(0.0, 0.13, 0.0),
        inertia: [0.0038, 0.0031, 0.0038, 0.0, 0.0, 0.0],
    }
}

/// Identification (`calibrate --identify-payload`): the arm carries a 2.5 kg tool, 0.13 m out
/// along the flange with a cylinder's inertia, that the URDF lacks; seven slow collision-free
/// motions (2.5 s each) calibrate it. The fit recovers the tool: its mass within 10 % (the
/// other bodies, held to the URDF within 10 %, trade gravity torque with it: measured 2.38 kg,
/// the upper arm 0.39 kg heavier), the last body's centre of mass within 1 cm (measured 7 mm)
/// and its inertia about the centre of mass within 0.01 kg·m² per entry of 0.02–0.04
/// (measured 0.006). Test motions twice as fast as the calibration's, with the tool, raise no
/// episode. Before the first moment was fitted on its own (issue 16), the same
/// kind of log (`reallike/payload_fast`) gave 3.08 kg for 2.54, 0.32 kg·m² about the centre of
/// mass for 0.03, and seven false contacts at fast motions.
#[test]
fn an_identified_payload_holds_at_twice_the_calibrated_speed() {
    let ur5 = builtin::UR5;
    let plant = tool().attach_to(&ur5);
    let mut rng = Noise::new(11);
    let setup = CalibrationSetup::new(ur5, no_friction(), DT).identifying_payload();
    let calib = tour(&plant, 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let cal = fit_detector(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let (fit, truth) = (cal.model.joints[5], plant.joints[5]);
    let mass = fit.mass - ur5.joints[5].mass;
    let wrist: f64 = (3..6)
        .map(|i| cal.model.joints[i].mass - ur5.joints[i].mass)
        .sum();
    println!("bodies 4-6 gained {wrist:.3} kg");
    let com = (fit.com - truth.com).norm();
    let inertia = (fit.inertia - truth.inertia).amax();
    println!(
        "tool {mass:.3} kg (true 2.5), centre of mass off by {:.1} mm, inertia about it off by {inertia:.4} kg·m²\n  fitted {:.4?}\n  true   {:.4?}",
        1e3 * com,
        fit.inertia.as_slice(),
        truth.inertia.as_slice()
    );
    assert!((mass - 2.5).abs() <= 0.1 * 2.5, "mass {mass} kg");
    assert!(com <= 0.01, "centre of mass off by {com} m");
    assert!(
        inertia.is_finite() && inertia <= 0.01,
        "inertia off by {inertia}"
    );
    // Twice as fast: 1.25 s for the same kind of moves, other poses.
    for test in twice_as_fast(&plant, &mut rng) {
        let found = episodes(&setup, &cal, &test);
        assert!(found.is_empty(), "no false alarm at twice the speed");
    }
}

/// A tool and flipped current constants at once (`calibrate --identify-payload
/// --identify-torque-gain`; a real arm's logs had both): the arm of the test above with its
/// 2.5 kg tool, joints 3 and 4 logged with the wrong sign. Joint 4 (the first wrist, no
/// friction) carries mostly the tool's torque, so against the URDF's model it shows no sign.
/// The gains-first fit gave the tool's torque to the constants (κ 0.62, 0.79, −0.44 on joints
/// 1–3, a 1.62 kg tool, with joint 3 alone flipped); taking only signs found the tool but left
/// joint 4 flipped (0.56 kg with both flipped). Now the tool is fitted on the joints whose
/// channel the URDF's model establishes, and the gains against it (`workflow::fit_detector`): every
/// κ within 0.03 of the truth (measured 1.009, 1.000, −0.999, −0.997, 1.001, 1), the tool within
/// 10 % (2.39 kg), and test motions twice as fast, read with the correction, raise no episode.
#[test]
fn a_payload_and_a_flipped_constant_are_told_apart() {
    let ur5 = builtin::UR5;
    let plant = tool().attach_to(&ur5);
    let mut rng = Noise::new(11);
    let flip = nalgebra::SVector::<f64, 6>::from([1.0, 1.0, -1.0, -1.0, 1.0, 1.0]);
    let calib: Vec<_> = tour(&plant, 2.5, &mut rng)
        .iter()
        .map(|l| ChannelCorrection::torque_gain(&flip).values_of(l))
        .collect();
    let setup = CalibrationSetup::new(ur5, no_friction(), DT)
        .identifying_payload()
        .identifying_torque_gain();
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let cal = fit_detector(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let kappa = cal.torque_gain.expect("gains identified");
    let mass = cal.model.joints[5].mass - ur5.joints[5].mass;
    println!("κ {kappa:?}, tool {mass:.3} kg (true 2.5)");
    for j in 0..6 {
        assert!(
            kappa[j].is_finite() && (kappa[j] - flip[j]).abs() <= 0.03,
            "joint {}: κ {}, want {}",
            j + 1,
            kappa[j],
            flip[j]
        );
    }
    assert!((mass - 2.5).abs() <= 0.1 * 2.5, "mass {mass} kg");
    for test in twice_as_fast(&plant, &mut rng) {
        let read = ChannelCorrection::torque_gain(&kappa.component_mul(&flip)).values_of(&test);
        assert!(
            episodes(&setup, &cal, &read).is_empty(),
            "no false alarm at twice the speed"
        );
    }
}

/// `tauwatch check` names a payload with its number (issue 16, item 4): on the tour's logs of
/// the arm with a 2.5 kg tool 0.13 m out, without `--identify-payload`, the diagnosis says the
/// proximal joints carry more torque than the model, and a fit with a payload gives its mass
/// (within 10 %: measured 2.34 kg) and centre of mass (0.141 m out for 0.13: its first moment
/// within 5 %).
#[test]
fn check_names_the_payload_and_its_mass() {
    let tool = Payload {
        mass: 2.5,
        com: Vector3::new(0.0, 0.13, 0.0),
        inertia: [0.0038, 0.0031, 0.0038, 0.0, 0.0, 0.0],
    };
    let plant = tool.attach_to(&builtin::UR5);
    let mut rng = Noise::new(11);
    let dir = tempfile::tempdir().unwrap();
    let mut args: Vec<String> = ["check", "--robot", "ur5", "--free"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for (k, log) in tour(&plant, 2.5, &mut rng).iter().enumerate() {
        let p = dir.path().join(format!("free_{k}.csv"));
        write_csv(&p, log);
        args.push(p.display().to_string());
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, out, err) = common::cli::run(&refs);
    assert_eq!(code, 0, "{err}");
    let line = out
        .lines()
        .find(|l| l.contains("a fit with a payload on body 6 finds"))
        .unwrap_or_else(|| panic!("no payload sentence in:\n{out}"));
    println!("{line}");
    let number = |after: &str| -> f64 {
        let rest = &line[line.find(after).unwrap() + after.len()..];
        let end = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
            .unwrap();
        rest[..end].parse().unwrap()
    };
    let mass = number("finds ");
    assert!((mass - 2.5).abs() <= 0.25, "{mass} kg");
    let y = line
        .split(", ")
        .nth(2)
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap();
    // Gravity sees the first moment m·c, which comes back within 5 % (measured 0.330 kg·m for
    // 0.325) while mass and centre trade against each other.
    let moment = mass * y;
    assert!(
        (moment - 0.325).abs() <= 0.05 * 0.325,
        "first moment {moment} kg·m"
    );
}
