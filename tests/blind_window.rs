//! No blind window after a fault (issue 37, finding 1): a rejected sample, a burst of them, a
//! saturated torque reading, an encoder glitch or a logger gap before an external torque far
//! above N1 never keeps the monitor from opening an episode on it within the filter's delay,
//! and the same faults without the torque open none.
//!
//! The plant is the simulated UR5 under PD control (`robots::simulation`, 1 kHz, 10 RK4
//! substeps) with ±0.1 N·m of uniform noise on every torque reading. The external torque is
//! added to the logged motor torque as its opposite (τ_m − τ_ext): the arm moves exactly as
//! without it, as under a controller stiff enough to reject it, and the residual of the exact
//! model is then f * τ_ext plus the noise's, which sets what must be found: a rectangular
//! torque of 10–60 × N1 on one joint for 20–60 ms. N1 = N2 = 1 N·m
//! (`common::arm::monitor`). The deadline is 10 ms after the first logged row that carries
//! the torque: the LPOB's first-order response K/(s + K), K = 2π·19.5 rad/s, reaches 3·N1
//! from a 10·N1 step in −ln(0.7)/K = 2.9 ms; 10 ms leaves room for the impact band's
//! decision and a restart at the torque's first row.
//!
//! The case count is 64 here; `PROPTEST_CASES=10000 cargo test --release --test blind_window`
//! runs the raised count the issue asks for.

mod common;

use std::sync::OnceLock;

use common::arm::{gains, monitor, motion, DT};
use nalgebra::SVector;
use observer_core::{NoFriction, Sample, SampleLimits};
use proptest::prelude::*;
use robots::model::builtin;
use robots::simulation::Simulator;

type V6 = SVector<f64, 6>;

/// The UR5's rated torques, N·m: the monitor's torque limits are three times these
/// (`SampleLimits::from_joint_limits`, as `--robot ur5` sets them).
const RATED: [f64; 6] = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0];

/// The clean run: 3.3 s of a point-to-point motion (0.2–3.2 s), torque noise ±0.1 N·m.
fn clean_run() -> &'static [Sample<f64, 6>] {
    static RUN: OnceLock<Vec<Sample<f64, 6>>> = OnceLock::new();
    RUN.get_or_init(|| {
        let mut sim = Simulator::new(
            builtin::UR5,
            NoFriction,
            gains(),
            motion(
                [0.0, -1.2, 1.4, -0.5, 1.2, 0.0],
                [0.8, -0.6, 0.8, -0.9, 1.6, 0.5],
                0.2,
                3.0,
            ),
            DT,
            10,
        )
        .unwrap();
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut noise = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 0.2 - 0.1
        };
        sim.run(3.3)
            .unwrap()
            .into_iter()
            .map(|s| {
                let mut s = s.sample;
                s.tau += V6::from_fn(|_, _| noise());
                s
            })
            .collect()
    })
}

/// A fault a logger or a sensor can write, at a row before the torque (or at its first row).
#[derive(Clone, Copy, Debug)]
enum Fault {
    /// Every cell of the row NaN.
    NanRow,
    /// One torque cell at `factor` × its limit (a channel driven past its rating).
    Saturated { joint: usize, factor: f64 },
    /// One position off by `by` rad for one row (an encoder glitch).
    Glitch { joint: usize, by: f64 },
    /// One velocity at 60 rad/s (beyond the default 50).
    Velocity { joint: usize },
    /// `rows` NaN rows in a row (more than `max_bridged` stop the observers).
    Burst { rows: usize },
    /// `rows` rows missing (the logger stalled): a gap, and a restart after it.
    Gap { rows: usize },
}

fn fault() -> impl Strategy<Value = Fault> {
    prop_oneof![
        Just(Fault::NanRow),
        (0..6usize, 1.01..1e3f64).prop_map(|(joint, factor)| Fault::Saturated { joint, factor }),
        (0..6usize, 0.05..1.0f64, any::<bool>()).prop_map(|(joint, by, neg)| Fault::Glitch {
            joint,
            by: if neg { -by } else { by }
        }),
        (0..6usize).prop_map(|joint| Fault::Velocity { joint }),
        (2..12usize).prop_map(|rows| Fault::Burst { rows }),
        (1..400usize).prop_map(|rows| Fault::Gap { rows }),
    ]
}

/// The torque: from row `start` for `rows` rows, `size` N·m on `joint`.
#[derive(Clone, Copy, Debug)]
struct Torque {
    start: usize,
    rows: usize,
    joint: usize,
    size: f64,
}

fn torque() -> impl Strategy<Value = Torque> {
    (
        400..3100usize,
        20..60usize,
        0..6usize,
        10.0..60.0f64,
        any::<bool>(),
    )
        .prop_map(|(start, rows, joint, size, neg)| Torque {
            start,
            rows,
            joint,
            size: if neg { -size } else { size },
        })
}

/// The run with the torque (if any) and the faults, each `(rows before the torque's start,
/// fault)`; returns the rows and the time of the first row that carries the torque.
fn faulted(
    torque: &Torque,
    with_torque: bool,
    faults: &[(usize, Fault)],
) -> (Vec<Sample<f64, 6>>, f64) {
    let limits: SampleLimits<f64, 6> = limits();
    let mut rows: Vec<Option<Sample<f64, 6>>> = clean_run().iter().copied().map(Some).collect();
    if with_torque {
        for s in rows[torque.start..torque.start + torque.rows]
            .iter_mut()
            .flatten()
        {
            s.tau[torque.joint] -= torque.size;
        }
    }
    for &(before, f) in faults {
        let k = torque.start - before;
        let nan = V6::repeat(f64::NAN);
        match f {
            Fault::NanRow => {
                if let Some(s) = rows[k].as_mut() {
                    (s.q, s.qd, s.tau) = (nan, nan, nan);
                }
            }
            Fault::Saturated { joint, factor } => {
                if let Some(s) = rows[k].as_mut() {
                    s.tau[joint] = factor * limits.max_torque[joint];
                }
            }
            Fault::Glitch { joint, by } => {
                if let Some(s) = rows[k].as_mut() {
                    s.q[joint] += by;
                }
            }
            Fault::Velocity { joint } => {
                if let Some(s) = rows[k].as_mut() {
                    s.qd[joint] = 60.0;
                }
            }
            Fault::Burst { rows: n } => {
                for s in rows[k..(k + n).min(torque.start + 1)].iter_mut().flatten() {
                    (s.q, s.qd, s.tau) = (nan, nan, nan);
                }
            }
            Fault::Gap { rows: n } => {
                // The gap ends at the torque's first row at the latest.
                for s in &mut rows[k.saturating_sub(n.saturating_sub(before + 1))..=k] {
                    *s = None;
                }
            }
        }
    }
    let first = rows[torque.start..]
        .iter()
        .flatten()
        .next()
        .map_or(f64::INFINITY, |s| s.t);
    (rows.into_iter().flatten().collect(), first)
}

fn limits() -> SampleLimits<f64, 6> {
    SampleLimits::from_joint_limits([None; 6], RATED.map(Some))
}

/// The detection times of every episode the monitor opens on `rows`.
fn detections(rows: &[Sample<f64, 6>]) -> Vec<f64> {
    let mut m = monitor().with_sample_limits(limits()).unwrap();
    let mut found = Vec::new();
    m.step_block(rows, |_, o| {
        if let Some(e) = &o.event {
            found.push(e.t_detect);
        }
    });
    found
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(64),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// An external torque of 10–60 × N1 held for 20–60 ms opens an episode within 10 ms of
    /// its first logged row, whatever 1–6 faults came in the 100 rows before it (the last at
    /// its first row at the latest); and without the torque the faults open none.
    #[test]
    fn a_force_far_above_n1_is_found_whatever_faults_precede_it(
        torque in torque(),
        faults in prop::collection::vec((0..100usize, fault()), 1..6),
    ) {
        let (rows, first) = faulted(&torque, true, &faults);
        let found = detections(&rows);
        let t0 = torque.start as f64 * DT;
        prop_assert!(
            found.iter().any(|&t| t >= t0 - 1e-9 && t <= first + 0.010 + 1e-9),
            "no episode within 10 ms of {first:.3} s (torque from {t0:.3} s): detections {found:?}"
        );
        let (rows, _) = faulted(&torque, false, &faults);
        let found = detections(&rows);
        prop_assert!(found.is_empty(), "the faults alone opened episodes at {found:?}");
    }
}

/// The clean run itself opens no episode, and with the torque alone one within 10 ms: the
/// property's baseline.
#[test]
fn the_clean_run_is_quiet_and_the_torque_alone_is_found() {
    assert!(detections(clean_run()).is_empty());
    let t = Torque {
        start: 1500,
        rows: 20,
        joint: 4,
        size: 10.0,
    };
    let (rows, first) = faulted(&t, true, &[]);
    let found = detections(&rows);
    assert!(
        found.iter().any(|&d| d >= first && d <= first + 0.010),
        "{found:?}"
    );
}

/// The reproduction on the vendored friction session, through the command line as
/// its README runs it: `test_02`'s 100 N·m collision at 5.066 s is still a collision, with a
/// stop, within 2 ms of where the clean log has it (within 2 ms of the first row after the
/// gap for the gap), when one torque cell of joint 2 reads 460 N·m (just over the UR5's
/// 3 × 150 N·m limit) or 1e4 at its first row, 460 N·m 5 ms or 26 ms before it, NaN at its
/// first row, or 12 rows from its first are missing. Today's code reported none of them, or
/// a 21 ms contact 24 ms late for the 26 ms case.
#[test]
fn the_friction_sessions_impact_survives_a_saturated_row_or_a_gap() {
    use common::cli::{calibrate_friction_session, csv_rows, episodes, run, s, session};
    use observer_core::{EpisodeKind, Reaction};
    let tmp = tempfile::tempdir().unwrap();
    let detector = calibrate_friction_session(tmp.path());
    let text = tauwatch::log::read_log::<6>(&session("friction").join("test_02.csv.gz")).unwrap();
    let header = "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6";
    let lines = csv_rows(&text);
    let at = |t: f64| {
        text.iter()
            .position(|smp| (smp.t - t).abs() < 1e-6)
            .unwrap()
    };
    let with_tau2 = |t: f64, v: &str| {
        let mut l = lines.clone();
        let k = at(t);
        let mut cells: Vec<&str> = l[k].split(',').collect();
        cells[14] = v;
        l[k] = cells.join(",");
        l
    };
    let impact = at(5.066);
    let gap: Vec<String> = lines[..impact]
        .iter()
        .chain(&lines[impact + 12..])
        .cloned()
        .collect();
    let cases: [(&str, Vec<String>, f64); 7] = [
        ("clean", lines.clone(), 5.066),
        ("460 at the impact", with_tau2(5.066, "460"), 5.066),
        ("1e4 at the impact", with_tau2(5.066, "10000"), 5.066),
        ("460 5 ms before", with_tau2(5.061, "460"), 5.066),
        ("460 26 ms before", with_tau2(5.040, "460"), 5.066),
        ("nan at the impact", with_tau2(5.066, "nan"), 5.066),
        ("12 rows missing", gap, 5.078),
    ];
    for (name, rows, from) in cases {
        let log = tmp.path().join("test_02.csv");
        std::fs::write(&log, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
        let (code, out, err) = run(&["observe", "--config", s(&detector), "--json", s(&log)]);
        assert_eq!(code, 0, "{name}: {err}");
        let found = episodes(&out);
        let hit = found.iter().find(|(_, e)| {
            e.kind == EpisodeKind::Collision && e.t_detect >= 5.06 && e.t_detect <= from + 0.002
        });
        let hit = hit.unwrap_or_else(|| panic!("{name}: no collision at the impact: {found:?}"));
        assert!(
            hit.1.actions().any(|a| a.reaction == Reaction::Stop),
            "{name}: no stop: {hit:?}"
        );
    }
}
