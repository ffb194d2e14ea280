//! A property of the whole chain, reader and monitor (issue 17): one fault a logger or a
//! sensor can write, injected at a random time into a test log of the vendored
//! `noise_mismatch` session (measurement noise, masses and centres of mass off the URDF),
//! calibrated from that session's calibration logs as a user would,
//! - never removes a detection of the clean log whose detection time is more than 50 ms from
//!   the fault (it is still there, same kind, detected within 20 ms of where it was), and
//! - never adds a reaction: every episode of the faulted log (each one pauses or stops the
//!   arm) is one of the clean log's, detected within 50 ms of it.
//!
//! The faults: a row of `nan`; one cell `inf` or `-inf`; a spike, one cell far beyond what
//! any arm can log (1e6), or a torque or velocity inside the absolute limits but beyond the
//! UR5's own (`tau2 = 1e4` on a joint rated 150 N·m, 40 rad/s on one rated 3.15); an encoder glitch, one position 0.05–1 rad off for one row; a stuck channel (one cell repeating its value for up to 50 rows while
//! the arm is at rest or moving); a gap of 2–400 rows; a row written twice; a row written up
//! to 60 rows early. The clean log is the same text without the fault, so any difference is
//! the fault's.

mod common;

use std::path::Path;
use std::sync::OnceLock;

use common::session_run::log_path;
use observer_core::{CalibrationOptions, Episode};
use proptest::prelude::*;
use robots::model::builtin;
use tauwatch::log::{read_labels, read_log, Sample};
use tauwatch::settings::BuiltinArm;
use tauwatch::workflow::{fit_detector, no_friction, replay, Calibrated, CalibrationSetup, Replay};

const HEADER: &str = "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6";
const LOGS: [&str; 4] = ["test_00", "test_01", "test_02", "test_03"];

struct Fixture {
    setup: CalibrationSetup<6>,
    calibrated: Calibrated<6>,
    /// Per test log, its rows as text (the cells as read, so the clean text reads back the
    /// same samples) and the episodes of the clean text.
    logs: Vec<(Vec<String>, Vec<Episode<f64, 6>>)>,
}

fn line(s: &Sample<6>) -> String {
    let mut row = vec![format!("{}", s.t)];
    for v in [&s.q, &s.qd, &s.tau] {
        row.extend(v.iter().map(|x| format!("{x}")));
    }
    row.join(",")
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/sessions/noise_mismatch");
        let free = read_log::<6>(&log_path(&dir, "calib_free")).unwrap();
        let push = read_log::<6>(&log_path(&dir, "calib_push")).unwrap();
        let labels = read_labels(&dir.join("calib_push.labels.csv")).unwrap();
        // The arm's limits, as `calibrate --robot ur5` and `observe` take them.
        let setup = CalibrationSetup::new(builtin::UR5, no_friction(), 1e-3)
            .with_limits(BuiltinArm::Ur5.limits());
        let calibrated = fit_detector(
            &setup,
            &[(&free, &[]), (&push, &labels)],
            CalibrationOptions::default(),
        )
        .unwrap();
        // The stuck-channel limits the calibration found, as `observe` runs them.
        let setup = setup.with_limits(setup.limits.with_stuck(calibrated.stuck));
        let mut fx = Fixture {
            setup,
            calibrated,
            logs: Vec::new(),
        };
        for name in LOGS {
            let rows: Vec<String> = read_log::<6>(&log_path(&dir, name))
                .unwrap()
                .iter()
                .map(line)
                .collect();
            let episodes = episodes_of(&fx, &rows).expect("the clean log reads");
            fx.logs.push((rows, episodes));
        }
        fx
    })
}

/// The replay of a log written as `rows`, read by the reader as `observe` reads it.
fn replay_of(fx: &Fixture, rows: &[String]) -> Result<Replay<6>, String> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    std::fs::write(&path, format!("{HEADER}\n{}\n", rows.join("\n"))).unwrap();
    let log = read_log::<6>(&path).map_err(|e| e.to_string())?;
    let mut m = fx
        .setup
        .with_model(fx.calibrated.model)
        .with_friction(fx.calibrated.friction)
        .monitor(fx.calibrated.calibration.supervisor_options())
        .unwrap();
    replay(&mut m, &log).map_err(|e| e.to_string())
}

/// The episodes of a log written as `rows`.
fn episodes_of(fx: &Fixture, rows: &[String]) -> Result<Vec<Episode<f64, 6>>, String> {
    Ok(replay_of(fx, rows)?.episodes)
}

/// One fault, at row `at` of the log.
#[derive(Clone, Debug)]
enum Fault {
    NanRow,
    Infinite { column: usize, negative: bool },
    Spike { column: usize, within_default: bool },
    Glitch { joint: usize, offset: f64 },
    Stuck { column: usize, rows: usize },
    Gap { rows: usize },
    Duplicate,
    Early { rows: usize },
}

/// Every fault but a stuck channel.
fn fault() -> impl Strategy<Value = Fault> {
    prop_oneof![
        Just(Fault::NanRow),
        (1usize..19, any::<bool>())
            .prop_map(|(column, negative)| Fault::Infinite { column, negative }),
        (1usize..19, any::<bool>()).prop_map(|(column, within_default)| Fault::Spike {
            column,
            within_default
        }),
        (1usize..7, 0.05f64..1.0, any::<bool>()).prop_map(|(joint, offset, negative)| {
            Fault::Glitch {
                joint,
                offset: if negative { -offset } else { offset },
            }
        }),
        (2usize..400).prop_map(|rows| Fault::Gap { rows }),
        Just(Fault::Duplicate),
        (1usize..60).prop_map(|rows| Fault::Early { rows }),
    ]
}

/// A stuck channel: one cell repeating its value for 2–50 rows.
fn stuck() -> impl Strategy<Value = Fault> {
    (1usize..19, 2usize..50).prop_map(|(column, rows)| Fault::Stuck { column, rows })
}

/// The rows with the fault at row `at`, and the time span the fault covers (s).
fn inject(rows: &[String], fault: &Fault, at: usize) -> (Vec<String>, (f64, f64)) {
    let t = |k: usize| k as f64 * 1e-3;
    let mut out: Vec<String> = rows.to_vec();
    let set = |row: &str, column: usize, value: &str| {
        let mut cells: Vec<&str> = row.split(',').collect();
        cells[column] = value;
        cells.join(",")
    };
    let span = match *fault {
        Fault::NanRow => {
            let cells: Vec<String> = rows[at].split(',').map(String::from).collect();
            out[at] = std::iter::once(cells[0].clone())
                .chain((1..cells.len()).map(|_| "nan".to_string()))
                .collect::<Vec<_>>()
                .join(",");
            (t(at), t(at))
        }
        Fault::Infinite { column, negative } => {
            out[at] = set(&rows[at], column, if negative { "-inf" } else { "inf" });
            (t(at), t(at))
        }
        Fault::Spike {
            column,
            within_default,
        } => {
            // Beyond any arm: 1e6 rad, rad/s or N·m; or a velocity or torque only the arm's
            // own limits refuse (positions have no such limit: a glitch is the step check's).
            let value = match (within_default, column) {
                (true, 7..=12) => "40",
                (true, 13..) => "1e4",
                _ => "1e6",
            };
            out[at] = set(&rows[at], column, value);
            (t(at), t(at))
        }
        Fault::Glitch { joint, offset } => {
            let q: f64 = rows[at].split(',').nth(joint).unwrap().parse().unwrap();
            out[at] = set(&rows[at], joint, &format!("{}", q + offset));
            (t(at), t(at))
        }
        Fault::Stuck { column, rows: n } => {
            let held = rows[at].split(',').nth(column).unwrap().to_string();
            let end = (at + n).min(rows.len());
            for (k, row) in out.iter_mut().enumerate().take(end).skip(at + 1) {
                *row = set(&rows[k], column, &held);
            }
            (t(at), t(end))
        }
        Fault::Gap { rows: n } => {
            let end = (at + n).min(rows.len() - 1);
            out.drain(at..end);
            (t(at), t(end))
        }
        Fault::Duplicate => {
            out.insert(at + 1, rows[at].clone());
            (t(at), t(at))
        }
        Fault::Early { rows: n } => {
            let row = out.remove(at);
            out.insert(at - n, row);
            (t(at - n), t(at))
        }
    };
    (out, span)
}

/// Two episodes of one event: their intervals overlap (after a gap, an event still in
/// progress is detected again when the observers have restarted, as it should be).
fn same_event(a: &Episode<f64, 6>, b: &Episode<f64, 6>) -> bool {
    let end = |e: &Episode<f64, 6>| e.t_end.unwrap_or(f64::INFINITY);
    a.t_start <= end(b) && b.t_start <= end(a)
}

fn distance(t: f64, (a, b): (f64, f64)) -> f64 {
    if t < a {
        a - t
    } else if t > b {
        t - b
    } else {
        0.0
    }
}

/// Checks the property for one fault in one log (`position` in [0, 1) over the log).
fn check(log: usize, fault: &Fault, position: f64) -> Result<(), TestCaseError> {
    let fx = fixture();
    let (rows, clean) = &fx.logs[log];
    // Anywhere after the first 100 rows and before the last 500.
    let at = 100 + (position * (rows.len() - 600) as f64) as usize;
    let (faulted, span) = inject(rows, fault, at);
    let got = episodes_of(fx, &faulted);
    prop_assert!(
        got.is_ok(),
        "{}: {fault:?} at {at}: {:?}",
        LOGS[log],
        got.err()
    );
    let got = got.unwrap();
    for e in clean {
        if distance(e.t_detect, span) <= 0.05 {
            continue;
        }
        prop_assert!(
            got.iter()
                .any(|g| g.kind == e.kind && same_event(g, e) && g.t_detect <= e.t_detect + 0.02),
            "{}: {fault:?} over {span:?} removed {e}; left {:?}",
            LOGS[log],
            got.iter().map(|g| g.to_string()).collect::<Vec<_>>()
        );
    }
    for g in &got {
        prop_assert!(
            clean
                .iter()
                .any(|e| same_event(g, e) || (g.t_detect - e.t_detect).abs() <= 0.05),
            "{}: {fault:?} over {span:?} added {g}; the clean log has {:?}",
            LOGS[log],
            clean.iter().map(|e| e.to_string()).collect::<Vec<_>>()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_fault_never_removes_a_distant_detection_nor_adds_a_reaction(
        log in 0usize..LOGS.len(),
        fault in fault(),
        position in 0.0f64..1.0,
    ) {
        check(log, &fault, position)?;
    }

    /// A channel frozen while the arm accelerates looks, to the observer, like the external
    /// torque that would stop the joint (a frozen q̇ takes M·q̈ out of Ṗ at once). The monitor
    /// predicts a position or velocity that repeats and stops the observers once a
    /// run passes the calibrated limit (`observer_core::StuckLimits`). Before that (without
    /// either), 21 % of placements of q̇1 frozen 10 rows failed, 49 % of q̇2 frozen 40 rows,
    /// 14 % of q2, 20 % of τ2 and 7 % of τ3 (100 placements each); with it, three runs of 2000 cases
    /// each passed, and so did this file's other property (`cases: 2000` for a run).
    #[test]
    fn a_stuck_channel_never_removes_a_distant_detection_nor_adds_a_reaction(
        log in 0usize..LOGS.len(),
        fault in stuck(),
        position in 0.0f64..1.0,
    ) {
        check(log, &fault, position)?;
    }
}

/// The clean logs detect what the session's truth holds (so the property is about real
/// detections): test_00 a contact and a collision, test_01 a collision, test_02 a contact,
/// test_03 nothing.
#[test]
fn the_clean_logs_detect_their_events() {
    let fx = fixture();
    let counts: Vec<usize> = fx.logs.iter().map(|(_, e)| e.len()).collect();
    assert_eq!(counts, [2, 1, 1, 0]);
}

/// A velocity frozen for longer than its calibrated limit, while the arm moves, is reported as
/// stuck from the first row past the limit to the last frozen row (the observers stop, `bridged`
/// false), and every other row is admitted. The limit comes from the session's calibration logs
/// (2 × their longest run + 2, a handful of rows for this noisy channel).
#[test]
fn a_velocity_frozen_past_its_limit_is_reported_as_stuck() {
    let fx = fixture();
    let limit = fx.calibrated.stuck.velocity[1] as usize;
    assert!(
        (3..=16).contains(&limit),
        "q̇2's limit {limit}: the noisy fixture repeats a value for a few rows at most"
    );
    let (rows, _) = &fx.logs[1];
    // 3.0 s into test_01: joint 2 moves at 0.5 rad/s and accelerates (its collision is at
    // 4.58 s).
    let at = 3000;
    let (faulted, _) = inject(
        rows,
        &Fault::Stuck {
            column: 8,
            rows: 40,
        },
        at,
    );
    let r = replay_of(fx, &faulted).unwrap();
    let rows_faulted: Vec<usize> = r.faults.iter().map(|(k, _)| *k).collect();
    // Rows at+1 … at+39 repeat row at's value: runs 1 … 39; those over the limit are stuck.
    let expected: Vec<usize> = (at + 1 + limit..at + 40).collect();
    assert_eq!(rows_faulted, expected);
    for (_, f) in &r.faults {
        assert_eq!(
            (f.signal, f.joint, f.reason, f.bridged),
            (
                observer_core::Signal::Velocity,
                2,
                observer_core::FaultReason::Stuck,
                false
            )
        );
    }
}

/// The case CI's random placements found (issue 16): q₁ frozen 10 rows while the arm moves
/// stops the observers at 2.969 s; they restart mid-motion at the next row, 27 ms before a
/// contact begins. The contact is still detected when it was on the clean log (3.025 s): the
/// restart leaves the envelope's held dynamic torque the motion's own. When the −f·P(t₀) start
/// term sat in the G + F bank, D restarted at f(0⁺)·|P| and, with N1's dynamic slope floored,
/// held the contact back to 3.079 s (54 ms late).
#[test]
fn a_contact_just_after_a_restart_mid_motion_is_not_held_back() {
    let fault = Fault::Stuck {
        column: 1,
        rows: 10,
    };
    let fx = fixture();
    let (rows, clean) = &fx.logs[2];
    let (faulted, _) = inject(rows, &fault, 2960);
    let got = replay_of(fx, &faulted).unwrap();
    assert!(
        got.faults.iter().any(|(_, f)| !f.bridged),
        "the stuck channel stops the observers"
    );
    assert_eq!(got.episodes.len(), 1, "{:?}", got.episodes);
    let (clean, got) = (&clean[0], &got.episodes[0]);
    println!("clean {clean}\nafter the restart {got}");
    assert_eq!((got.kind, got.link), (clean.kind, clean.link));
    assert!((got.t_detect - clean.t_detect).abs() <= 2e-3);
}
