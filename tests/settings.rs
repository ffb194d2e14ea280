//! The settings files as views of the library's types: every key written has a doc, what is
//! written reads back equal, and each bad value is refused where the file is read, naming the
//! file, the key and the value (the settings cases of the "no silent wrong answer" list).

use std::path::{Path, PathBuf};

use nalgebra::SVector;
use observer_core::{CollisionReaction, StartupOptions, SupervisorOptions};
use robots::model::friction::SmoothStribeck;
use robots::model::inertial::InertialParameters;
use tauwatch::settings::{
    docs, BuiltinArm, CalibrationSection, DetectorFile, FilterSection, FrictionFile,
    FrictionModelKind, InputSection, JointFrictionFit, LogFormat, RobotSection,
};

/// A detector with every optional section present, so every key is written.
fn full_detector() -> DetectorFile {
    let ur5 = BuiltinArm::Ur5.model();
    let mut friction = SmoothStribeck::none(5e-3);
    friction.joints[1].coulomb = 1.5;
    friction.joints[1].viscous = 1.2;
    friction.joints[1].stribeck = 0.3;
    friction.joints[1].stribeck_velocity = 0.05;
    friction.joints[1].offset = 0.4;
    let mut supervisor = SupervisorOptions::new(
        SVector::repeat(2.0),
        SVector::from([0.7, 0.8, 0.9, 1.0, 1.1, 1.2]),
    );
    supervisor.reaction = CollisionReaction::Retreat;
    let mut input = InputSection::csv();
    input.format = LogFormat::Custom;
    input.delimiter = Some("space".into());
    input.header = Some(true);
    input.time = Some("time".into());
    input.time_scale = Some(1e-3);
    input.q = Some("q_{i}".into());
    input.qd = Some("qd_{i}".into());
    input.current = Some("i_{i}".into());
    input.motor = Some(observer_core::MotorModel::new(
        SVector::repeat(101.0),
        SVector::repeat(0.125),
    ));
    input.dt_tolerance = Some(0.05);
    input.resample = Some(1e-3);
    input.reorder_window = Some(2048);
    input.torque_delay = Some(0.062);
    input.torque_lowpass = Some(0.008);
    input.angle_unit = Some(tauwatch::log::AngleUnit::Deg);
    input.q_sign = Some(SVector::from([1.0, -1.0, 1.0, 1.0, 1.0, 1.0]));
    input.q_offset = Some(SVector::from([0.0, 0.1, 0.0, 0.0, 0.0, 0.0]));
    input.torque_gain = Some(SVector::from([1.0, 1.0, -0.9, 1.0, 1.1, 1.0]));
    input.effort = Some(tauwatch::settings::EffortKind::Current);
    input.topic = Some("/arm/joint_states".into());
    input.bag_time = Some(tauwatch::log::BagTime::Log);
    DetectorFile {
        dt: 1e-3,
        robot: RobotSection {
            builtin: Some(BuiltinArm::Ur5),
            urdf: None,
            identity: Some(tauwatch::settings::ArmIdentity::of("ur5", &ur5)),
        },
        filters: FilterSection::default(),
        friction,
        model: Some(InertialParameters {
            armature: [0.4, 0.4, 0.2, 0.1, 0.1, 0.1],
            ..InertialParameters::of_chain(&ur5)
        }),
        payload: Some(robots::model::inertial::Payload {
            mass: 2.5,
            com: nalgebra::Vector3::new(0.0, 0.13, 0.0),
            inertia: [0.004, 0.003, 0.004, 0.0, 0.0, 0.0],
        }),
        ripple: Some(robots::model::ripple::TorqueRipple {
            sin1: SVector::repeat(0.2),
            ..robots::model::ripple::TorqueRipple::zero(SVector::from([
                120.0, 120.0, 100.0, 80.0, 80.0, 80.0,
            ]))
        }),
        model_spread: Some(robots::dynamics::rest_torque_spread::RestTorqueSpread {
            directions: core::array::from_fn(|k| {
                robots::dynamics::rest_torque_spread::SpreadDirection {
                    mass: SVector::repeat(0.01 * k as f64),
                    offset: SVector::repeat(0.02),
                    ..robots::dynamics::rest_torque_spread::SpreadDirection::zero()
                }
            }),
        }),
        supervisor,
        startup: Some(StartupOptions {
            a: SVector::repeat(0.3),
            b: SVector::repeat(1.5),
            w: SVector::repeat(2.0),
            g: SVector::repeat(0.5),
            window: 0.3,
            standstill_speed: 0.01,
        }),
        input: Some(input),
        limits: Some(observer_core::JointLimits {
            max_velocity: SVector::from([9.45, 9.45, 9.45, 9.6, 9.6, 9.6]),
            max_torque: SVector::from([450.0, 198.4, 450.0, 84.0, 84.0, 84.0]),
        }),
        stuck: Some(observer_core::StuckLimits {
            position: [6; 6],
            velocity: [7, 8, 8, 8, 8, 8],
            torque: [4, 4, 4, 4, 4, 5],
        }),
        calibration: Some(CalibrationSection {
            logs: vec!["calib_free.csv.gz".into()],
            lpob_margin_rest: SVector::repeat(2.0),
            lpob_margin_moving: SVector::repeat(2.0),
            impact_margin_rest: SVector::repeat(2.0),
            impact_margin_moving: SVector::repeat(3.0),
            options: Some(tauwatch::settings::IdentificationOptions {
                identify_torque_gain: true,
                ripple_gear_ratio: Some(vec![101.0, 101.0, 101.0, 81.0, 81.0, -81.0]),
                spread_sigmas: tauwatch::settings::SpreadSigmas::Fixed(2.5),
                ..Default::default()
            }),
            filters: Some(tauwatch::settings::FilterSection::default()),
        }),
    }
}

fn full_friction() -> FrictionFile {
    FrictionFile {
        joint: vec![
            JointFrictionFit {
                joint: 1,
                logs: vec!["sweep_j1".into()],
                model: FrictionModelKind::CoulombViscous,
                coulomb: 2.6,
                viscous: 2.7,
                rms_linear: 0.003,
                stribeck: None,
                rms_stribeck: None,
                levels: 10,
            },
            JointFrictionFit {
                joint: 2,
                logs: vec!["sweep_j2".into()],
                model: FrictionModelKind::Stribeck,
                coulomb: 1.5,
                viscous: 1.2,
                rms_linear: 0.01,
                stribeck: Some([1.5, 1.2, 0.02, 21.7].into()),
                rms_stribeck: Some(0.0096),
                levels: 10,
            },
        ],
    }
}

/// Every key a full file writes has its doc line, and every doc line names a key that exists:
/// adding an option to a library type without documenting it fails here.
#[test]
fn every_key_has_one_doc_and_every_doc_a_key() {
    for (name, keys, missing, table) in [
        (
            "detector.toml",
            docs::keys(&full_detector()).unwrap(),
            docs::undocumented(&full_detector(), docs::DETECTOR_FILE).unwrap(),
            docs::DETECTOR_FILE,
        ),
        (
            "friction.toml",
            docs::keys(&full_friction()).unwrap(),
            docs::undocumented(&full_friction(), docs::FRICTION_FILE).unwrap(),
            docs::FRICTION_FILE,
        ),
    ] {
        assert!(
            missing.is_empty(),
            "{name}: keys without a doc: {missing:?}"
        );
        // `robot.urdf` and `input.tau` are the alternatives of `robot.builtin` and `input.current`:
        // documented, not written here.
        let stale: Vec<_> = table
            .iter()
            .map(|(k, _)| *k)
            .filter(|k| !keys.iter().any(|w| w == k) && !["robot.urdf", "input.tau"].contains(k))
            .collect();
        assert!(
            stale.is_empty(),
            "{name}: docs for keys that do not exist: {stale:?}"
        );
        let mut seen = std::collections::BTreeSet::new();
        for (k, _) in table {
            assert!(seen.insert(*k), "{name}: `{k}` documented twice");
        }
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// What is written reads back equal, bit for bit (TOML floats round-trip).
#[test]
fn written_files_read_back_equal() {
    let tmp = tempfile::tempdir().unwrap();
    let d = full_detector();
    let p = write(tmp.path(), "d.toml", &d.to_toml().unwrap());
    assert_eq!(DetectorFile::read(&p).unwrap(), d);
    let f = full_friction();
    let p = write(tmp.path(), "f.toml", &f.to_toml().unwrap());
    assert_eq!(FrictionFile::read(&p).unwrap(), f);
    // The Stribeck joint compensates with Eq. 36 as Eq. 35: q̇_s = 1/λ4.
    let m = f.model(5e-3);
    assert_eq!(m.joints[1].stribeck_velocity, 1.0 / 21.7);
    assert_eq!(m.joints[0].coulomb, 2.6);
    assert_eq!(m.joints[2], robots::model::friction::StribeckParams::zero());
}

/// The friction's sign scale ε is per joint: a file written with one ε per joint reads back
/// as written, and the one number of a file written before (or by hand) is every joint's.
#[test]
fn the_sign_scale_reads_per_joint_or_as_one_number() {
    let tmp = tempfile::tempdir().unwrap();
    let mut d = full_detector();
    d.friction.epsilon = nalgebra::SVector::from([0.02, 0.02, 0.02, 0.005, 0.005, 0.005]);
    let text = d.to_toml().unwrap();
    assert!(
        text.contains("epsilon = [0.02, 0.02, 0.02, 0.005, 0.005, 0.005]"),
        "{text}"
    );
    let p = write(tmp.path(), "per_joint.toml", &text);
    assert_eq!(DetectorFile::read(&p).unwrap(), d);
    let one = full_detector().to_toml().unwrap();
    assert!(one.contains("epsilon = 0.005 "), "{one}");
    let p = write(
        tmp.path(),
        "one.toml",
        &one.replace("epsilon = 0.005", "epsilon = 0.01"),
    );
    let back = DetectorFile::read(&p).unwrap();
    assert_eq!(
        back.friction.epsilon,
        nalgebra::SVector::<f64, 6>::repeat(0.01)
    );
}

/// Each edit of a good file, and the words its one-line error must contain (file, key, value).
#[test]
fn bad_detector_values_are_refused_naming_file_key_and_value() {
    let tmp = tempfile::tempdir().unwrap();
    let good = full_detector().to_toml().unwrap();
    let cases: &[(&str, &str, &str, &[&str])] = &[
        (
            "epsilon = 0.005",
            "epsilon = 0.0",
            "zero_eps",
            &["[friction]", "epsilon", "0"],
        ),
        (
            "epsilon = 0.005",
            "epsilon = nan",
            "nan_eps",
            &["[friction]", "epsilon", "NaN"],
        ),
        (
            "epsilon = 0.005",
            "epsilon = [0.005, 0.0, 0.005, 0.005, 0.005, 0.005]",
            "zero_joint_eps",
            &["[friction]", "epsilon[2]", "0"],
        ),
        (
            "epsilon = 0.005",
            "epsilon = [0.005, 0.02]",
            "short_eps",
            &["epsilon", "invalid length 2"],
        ),
        (
            "epsilon = 0.005",
            "epsilon = \"broad\"",
            "text_eps",
            &["epsilon", "a number or an array of 6 numbers"],
        ),
        (
            "coulomb = 1.5",
            "coulomb = nan",
            "nan_coulomb",
            &["coulomb[2]", "NaN"],
        ),
        (
            "offset = 0.4",
            "offset = nan",
            "nan_offset",
            &["[friction]", "offset[2]", "NaN"],
        ),
        (
            "viscous = 1.2",
            "viscous = -1.2",
            "neg_viscous",
            &["viscous[2]", "-1.2"],
        ),
        (
            "stribeck_velocity = 0.05",
            "stribeck_velocity = 0.0",
            "zero_qs",
            &["stribeck_velocity[2]"],
        ),
        (
            "mass = 3.7",
            "mass = nan",
            "nan_mass",
            &["[model]", "mass[1]", "NaN"],
        ),
        (
            "mass = 3.7",
            "mass = -3.7",
            "neg_mass",
            &["[model]", "mass[1]", "-3.7"],
        ),
        (
            "reaction = \"retreat\"",
            "reaction = \"dance\"",
            "bad_reaction",
            &["dance", "stop"],
        ),
        (
            "impact_ratio = 0.25",
            "impact_ratio = 20.0",
            "ratio",
            &["[supervisor]", "impact_ratio", "20"],
        ),
        (
            "window = 0.03",
            "window = -0.03",
            "iso_window",
            &["isolation.window", "-0.03"],
        ),
        (
            "standstill_speed = 0.005",
            "standstill_speed = 0.0",
            "standstill",
            &["joint_states.standstill_speed"],
        ),
        (
            "rest = [2.0, 2.0,",
            "rest = [0.0, 2.0,",
            "zero_n1",
            &["lpob_thresholds.rest[1]", "0"],
        ),
        (
            "moving = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0]",
            "moving = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 9.0]",
            "long_n1",
            &["invalid length 7"],
        ),
        (
            "moving = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0]",
            "moving = [2.0, 2.0]",
            "short_n1",
            &["invalid length 2"],
        ),
        (
            "gear_ratio = [101.0, 101.0, 101.0, 101.0, 101.0, 101.0]",
            "gear_ratio = [101.0]",
            "short_gear",
            &["invalid length 1"],
        ),
        (
            "torque_constant = [0.125,",
            "torque_constant = [0.0,",
            "zero_kt",
            &["torque_constant", "0"],
        ),
        (
            "builtin = \"ur5\"",
            "builtin = \"ur6\"",
            "bad_arm",
            &["ur6", "ur5"],
        ),
        ("dt = 0.001", "dt = 0.0", "zero_dt", &["dt", "0"]),
        (
            "velocity = [7, 8,",
            "velocity = [0, 8,",
            "zero_stuck",
            &["[stuck]", "stuck.velocity", "0"],
        ),
        (
            "torque = [4, 4, 4, 4, 4, 5]",
            "torque = [4, 4]",
            "short_stuck",
            &["invalid length 2"],
        ),
        (
            "torque = [4, 4, 4, 4, 4, 5]",
            "torque = [4, 4, 4, 4, 4, -5]",
            "negative_stuck",
            &["-5"],
        ),
        (
            "bpob_low_hz = 4.6",
            "bpob_low_hz = 40.0",
            "band",
            &["bpob_low_hz", "40"],
        ),
        (
            "format = \"custom\"",
            "format = \"excel\"",
            "format",
            &["excel", "custom"],
        ),
        // The logger and torque-channel keys of issue 16.
        (
            "torque_gain = [1.0,",
            "torque_gain = [0.0,",
            "zero_gain",
            &["torque_gain[1]", "0"],
        ),
        (
            "q_sign = [1.0,",
            "q_sign = [2.0,",
            "two_sign",
            &["q_sign[1]", "2"],
        ),
        (
            "reorder_window = 2048",
            "reorder_window = 0",
            "no_window",
            &["reorder_window", "0"],
        ),
        (
            "torque_delay = 0.062",
            "torque_delay = -0.062",
            "negative_delay",
            &["torque_delay", "-0.062"],
        ),
        (
            "torque_lowpass = 0.008",
            "torque_lowpass = 1.5",
            "slow_sensor",
            &["torque_lowpass", "1.5", "[0, 1] s"],
        ),
        (
            "angle_unit = \"deg\"",
            "angle_unit = \"grad\"",
            "grad",
            &["grad", "deg"],
        ),
        (
            "mass = 2.5",
            "mass = -2.5",
            "negative_payload",
            &["payload.mass", "-2.5"],
        ),
    ];
    for (from, to, name, needles) in cases {
        assert!(
            good.contains(from),
            "{name}: `{from}` not in the file:\n{good}"
        );
        let p = write(
            tmp.path(),
            &format!("{name}.toml"),
            &good.replacen(from, to, 1),
        );
        let e = match DetectorFile::read(&p) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{name}: `{to}` was accepted"),
        };
        assert_eq!(e.lines().count(), 1, "{name}: one line: {e}");
        for n in needles.iter().chain(&[format!("{name}.toml").as_str()]) {
            assert!(e.contains(n), "{name}: `{n}` not in: {e}");
        }
    }
}

/// A centre of mass a million metres away and an inertia that is no body are refused.
#[test]
fn unphysical_models_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, edit, needle) in [
        (
            "far_com",
            (|d: &mut DetectorFile| {
                if let Some(m) = d.model.as_mut() {
                    m.bodies[3].com.x = 1e6;
                }
            }) as fn(&mut DetectorFile),
            "com[4]",
        ),
        (
            "flat_inertia",
            |d| {
                if let Some(m) = d.model.as_mut() {
                    m.bodies[0].inertia = [1.0, 0.1, 0.1, 0.0, 0.0, 0.0];
                }
            },
            "inertia[1]",
        ),
        (
            "neg_armature",
            |d| {
                if let Some(m) = d.model.as_mut() {
                    m.armature[2] = -0.1;
                }
            },
            "armature",
        ),
        (
            "nan_armature",
            |d| {
                if let Some(m) = d.model.as_mut() {
                    m.armature[0] = f64::NAN;
                }
            },
            "armature",
        ),
    ] {
        let mut d = full_detector();
        edit(&mut d);
        let p = write(tmp.path(), &format!("{name}.toml"), &d.to_toml().unwrap());
        let e = DetectorFile::read(&p).unwrap_err().to_string();
        assert!(e.contains(needle) && e.contains("[model]"), "{name}: {e}");
    }
}

/// friction.toml: a joint twice, a negative Coulomb level, a Stribeck model without λ, and
/// λ4 ≤ 0 (once silently replaced by 1 rad/s) are refused naming the joint.
#[test]
fn bad_friction_files_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let good = full_friction().to_toml().unwrap();
    let cases: &[(&str, String, &[&str])] = &[
        (
            "twice",
            good.replacen("joint = 2", "joint = 1", 1),
            &["joint 1", "twice"],
        ),
        (
            "negative",
            good.replacen("coulomb = 2.6", "coulomb = -20.0", 1),
            &["joint 1", "coulomb", "-20"],
        ),
        (
            "seven",
            good.replacen("joint = 2", "joint = 7", 1),
            &["joint 7", "1..=6"],
        ),
        (
            "lambda4",
            good.replacen("21.7]", "-21.7]", 1),
            &["joint 2", "stribeck_velocity"],
        ),
        (
            "no_lambda",
            good.replacen("model = \"coulomb_viscous\"", "model = \"stribeck\"", 1),
            &["joint 1", "λ1"],
        ),
        (
            "long_lambda",
            good.replacen("21.7]", "21.7, 5.0]", 1),
            &["invalid length 5"],
        ),
    ];
    for (name, text, needles) in cases {
        assert_ne!(*text, good, "{name}: the edit changed nothing");
        let p = write(tmp.path(), &format!("{name}.toml"), text);
        let e = match FrictionFile::read(&p) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{name}: accepted:\n{text}"),
        };
        for n in *needles {
            assert!(e.contains(n), "{name}: `{n}` not in: {e}");
        }
    }
}

/// A spread slope without `[model_spread]` would be ignored in silence, and a direction that is
/// not finite would give a NaN N1: both are refused, naming the key.
#[test]
fn a_spread_slope_needs_its_spread_and_the_spread_is_finite() {
    let tmp = tempfile::tempdir().unwrap();
    let mut d = full_detector();
    d.model_spread = None;
    d.supervisor.lpob_envelope.spread = SVector::repeat(4.0);
    let p = write(tmp.path(), "slope.toml", &d.to_toml().unwrap());
    let e = DetectorFile::read(&p).unwrap_err().to_string();
    assert!(
        e.contains("supervisor.lpob_envelope.spread") && e.contains('4'),
        "{e}"
    );
    let mut d = full_detector();
    if let Some(s) = d.model_spread.as_mut() {
        s.directions[0].offset[2] = f64::NAN;
    }
    let p = write(tmp.path(), "nan.toml", &d.to_toml().unwrap());
    let e = DetectorFile::read(&p).unwrap_err().to_string();
    assert!(e.contains("model_spread"), "{e}");
}
