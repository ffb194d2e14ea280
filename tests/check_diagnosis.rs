//! What `check` says of a session's torque channel, from the diagnosis of its calibration
//! logs (`workflow::diagnose`): a flipped or scaled joint, a late torque, a slow sensor split
//! into delay and low-pass, and the joints whose constant it cannot check. On the vendored
//! public UR5 sessions (`tests/fixtures/sessions/`), with the faults written into their logs
//! (split from `sessions.rs`).

mod common;

use common::cli::session;

use common::session_run::{log_path, through_sensor, DT};
use robots::model::builtin;
use tauwatch::log::read_log;

/// Issue 16, item 4: what `check` and `calibrate` say of the torque channel. On the
/// noise-and-mismatch session's calibration logs: as they are, no sentence of a flipped sign
/// or a delay (the 5 % mass mismatch may show as a slope on a wrist joint); with joint 3's
/// torque sign-flipped and scaled by 0.86, a sentence naming joint 3 and its slope (−0.86 within
/// 0.05); with every torque logged 50 ms late (a pure delay), a sentence naming a delay within
/// 5 ms of 50 ms.
#[test]
fn check_names_a_flipped_joint_and_a_late_torque() {
    use tauwatch::log::ChannelCorrection;
    use tauwatch::workflow::{diagnose, CalibrationSetup};
    let dir = session("noise_mismatch");
    let free = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
    let setup = CalibrationSetup::new(builtin::UR5, tauwatch::workflow::no_friction(), DT);
    let states = observer_core::CalibrationOptions::default().joint_states;
    let say = |log: &[tauwatch::log::Sample<6>]| {
        let d = diagnose(&setup, &[(log, &[])], states).unwrap();
        let s = d.sentences();
        println!("{s:#?}");
        (d, s)
    };
    let (_, clean) = say(&free);
    assert!(
        !clean
            .iter()
            .any(|l| l.contains("sign") || l.contains("lags")),
        "{clean:?}"
    );
    let flipped =
        ChannelCorrection::torque_gain(&nalgebra::SVector::from([1.0, 1.0, -0.86, 1.0, 1.0, 1.0]))
            .values_of(&free);
    let (d, s) = say(&flipped);
    assert!(
        (d.joints[2].slope + 0.86).abs() < 0.05,
        "{}",
        d.joints[2].slope
    );
    assert!(
        s.iter()
            .any(|l| l.starts_with("joint 3:") && l.contains("sign")),
        "{s:?}"
    );
    let lag = 50;
    let late: Vec<_> = free
        .iter()
        .enumerate()
        .map(|(k, smp)| tauwatch::log::Sample {
            tau: free[k.saturating_sub(lag)].tau,
            ..*smp
        })
        .collect();
    let (d, s) = say(&late);
    let found = d.torque_delay().expect("a delay");
    assert!((found - 0.05).abs() <= 0.005, "{found}");
    assert!(d.torque_lowpass().is_none(), "{:?}", d.sensor);
    assert!(s.iter().any(|l| l.contains("lags the state by")), "{s:?}");
}

/// Issue 16, no silent wrong answer: `check` says which joints' constants the logs cannot
/// check. On the clean session every joint is checked. On the friction session the last wrist
/// joint, whose torque is mostly friction, is not (measured partial correlation 0.32), and it
/// stays unchecked with its constant 1.6 × too high, as a real arm's wrist can be. Before,
/// `check` said nothing of it, and "every joint's torque follows the model's".
#[test]
fn check_names_the_joints_whose_constant_it_cannot_check() {
    use tauwatch::log::ChannelCorrection;
    use tauwatch::workflow::{diagnose, CalibrationSetup};
    let setup = CalibrationSetup::new(builtin::UR5, tauwatch::workflow::no_friction(), DT);
    let states = observer_core::CalibrationOptions::default().joint_states;
    let unchecked = |log: &[tauwatch::log::Sample<6>]| {
        let d = diagnose(&setup, &[(log, &[])], states).unwrap();
        (d.unchecked_joints(), d.unchecked_sentence())
    };
    let clean = read_log::<6>(&log_path(&session("clean"), "calib_free")).unwrap();
    let (joints, line) = unchecked(&clean);
    assert!(joints.is_empty() && line.is_none(), "{joints:?} {line:?}");
    let friction = read_log::<6>(&log_path(&session("friction"), "calib_free")).unwrap();
    for gain in [1.0, 1.6] {
        let log = ChannelCorrection::torque_gain(&nalgebra::SVector::from([
            1.0, 1.0, 1.0, 1.0, 1.0, gain,
        ]))
        .values_of(&friction);
        let (joints, line) = unchecked(&log);
        println!("gain {gain}: {joints:?}");
        assert!(
            joints
                .iter()
                .any(|&(j, p)| j == 5 && p.is_finite() && p < 0.9),
            "{joints:?}"
        );
        let line = line.expect("a sentence");
        assert!(
            line.starts_with("not checked: ") && line.contains("joint 6 (partial correlation"),
            "{line}"
        );
    }
}

/// Issue 16, item 4: a torque sensor late *and* smoothed is split into its delay and its
/// low-pass. On the noise session's calibration log passed through sensors of the reallike
/// range (exact for the held torque), `check` names the delay within 5 ms and the time
/// constant within 8 ms, and says the channel is smoothed. Measured (d + T → found): 40 + 20
/// → 43 + 18 ms, 70 + 25 → 73 + 23 ms, 100 + 10 → 98 + 13 ms. Before the split was decided by
/// the likelihood, 40 + 20 came out as 53 + 6 ms: d + T right, the split wrong.
#[test]
fn check_splits_a_slow_sensor_into_delay_and_lowpass() {
    use tauwatch::workflow::{diagnose, CalibrationSetup};
    let dir = session("noise_mismatch");
    let free = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
    let setup = CalibrationSetup::new(builtin::UR5, tauwatch::workflow::no_friction(), DT);
    let states = observer_core::CalibrationOptions::default().joint_states;
    for (d_true, t_true) in [(0.04, 0.02), (0.07, 0.025), (0.1, 0.01)] {
        let sensor = through_sensor(&free, d_true, t_true);
        let d = diagnose(&setup, &[(&sensor, &[])], states).unwrap();
        let s = d.sentences();
        let (delay, lowpass) = (d.torque_delay(), d.torque_lowpass());
        println!("{d_true} + {t_true} s: found {delay:?} + {lowpass:?}");
        assert!(
            delay.is_some_and(|x| (x - d_true).abs() <= 0.005),
            "{d_true} + {t_true}: {delay:?} {:?}",
            d.sensor
        );
        assert!(
            lowpass.is_some_and(|x| (x - t_true).abs() <= 0.008),
            "{d_true} + {t_true}: {lowpass:?} {:?}",
            d.sensor
        );
        assert!(
            s.iter().any(|l| l.contains("smoothed by a low-pass")),
            "{s:?}"
        );
    }
}
