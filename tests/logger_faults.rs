//! Logs as faulty loggers write them (issue 16, item 6): rows written out of time order,
//! repeated rows, rows off the sample grid and gaps are repaired by the reader, each repair is
//! counted, and a long gap ends a segment after which the monitor restarts and keeps detecting.
//!
//! Expected values come from the construction: the faulty log is the clean log (the vendored
//! `clean/test_02` session log, its cells printed as read) with rows moved, repeated and
//! removed, so after the repairs the reader must give back the clean rows exactly (`==`),
//! except the rows of the long gap, and the counts must equal the faults written.

mod common;

use std::path::{Path, PathBuf};

use common::arm::{impact_run, monitor};
use common::cli::session;
use filters::paper::paper_monitor;
use nalgebra::SVector;
use observer_core::{EpisodeKind, NoFriction, ObserverOptions, Sample, SupervisorOptions};
use robots::{model::builtin, ChainDynamics};

type V6 = SVector<f64, 6>;
use tauwatch::log::{read_log, ColumnMap, LogError, LogReader, MAX_GAP_PERIODS};

const HEADER: &str = "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6";

fn clean_rows(n: usize) -> Vec<Sample<f64, 6>> {
    read_log::<6>(&session("clean").join("test_02.csv.gz"))
        .unwrap()
        .into_iter()
        .take(n)
        .collect()
}

fn line(s: &Sample<f64, 6>) -> String {
    let mut row = vec![format!("{}", s.t)];
    for v in [&s.q, &s.qd, &s.tau] {
        row.extend(v.iter().map(|x| format!("{x}")));
    }
    row.join(",")
}

fn write(dir: &Path, name: &str, lines: &[String]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, format!("{HEADER}\n{}\n", lines.join("\n"))).unwrap();
    p
}

/// 4000 clean rows, then: rows 2000..2200 removed (a 0.2 s gap), every 100th row written twice,
/// every 50th row (from row 60 on, away from the gap) written 40–120 rows too early, and one
/// row 0.4 ms off the grid. The reader gives back every clean row outside the gap, in order,
/// and counts 39 duplicates, 76 moved rows, 1 off-grid row and one gap of 200 rows that ends a
/// segment.
#[test]
fn a_faulty_logger_is_repaired_and_counted() {
    let tmp = tempfile::tempdir().unwrap();
    let clean = clean_rows(4000);
    let in_gap = |k: usize| (2000..2200).contains(&k);
    let mut rows: Vec<(usize, String)> = Vec::new();
    let (mut duplicates, mut moved) = (0, 0);
    for (k, s) in clean.iter().enumerate() {
        if in_gap(k) {
            continue;
        }
        rows.push((k, line(s)));
        if k % 100 == 7 && k > 0 {
            rows.push((k, line(s)));
            duplicates += 1;
        }
    }
    // Move rows early: take the row of sample k and put it `by` rows before its place.
    let mut k = 60;
    while k < 3900 {
        if !in_gap(k) && !(1900..2300).contains(&k) && k % 100 != 7 {
            let by = 40 + (k * 7) % 80;
            let from = rows.iter().position(|(i, _)| *i == k).unwrap();
            let row = rows.remove(from);
            rows.insert(from - by, row);
            moved += 1;
        }
        k += 50;
    }
    let mut lines: Vec<String> = rows.into_iter().map(|(_, l)| l).collect();
    // One row off the grid, between two grid rows near the end.
    let mut off = clean[3950];
    off.t += 4e-4;
    let at = lines.iter().position(|l| l == &line(&clean[3950])).unwrap();
    lines.insert(at + 1, line(&off));
    let path = write(tmp.path(), "faulty.csv", &lines);

    let mut reader = LogReader::<6>::open(&path, &ColumnMap::csv()).unwrap();
    let got: Vec<_> = reader.by_ref().collect::<Result<_, _>>().unwrap();
    let want: Vec<_> = clean
        .iter()
        .enumerate()
        .filter(|(k, _)| !in_gap(*k))
        .map(|(_, s)| *s)
        .collect();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g, w, "the repaired log is the clean one");
    }
    let f = reader.repairs();
    println!("{f}");
    assert_eq!(f.duplicates, duplicates);
    assert_eq!(f.reordered, moved);
    assert_eq!(f.off_grid, 1);
    assert_eq!((f.gap_count, f.filled), (1, 0));
    let g = f.gaps[0];
    assert_eq!(
        (g.t_before, g.t_after, g.missing, g.filled),
        (1.999, 2.2, 200, false)
    );
    assert!(f.to_string().contains("1 ending a segment"), "{f}");
}

/// A torque delay never pairs a state with a torque from the other side of a gap. 4000 clean
/// rows with rows 2000..2200 removed, read with `torque_delay` = 0.05 s (50 rows): every state
/// at row k carries row k + 50's torque exactly, the 50 states before the gap (whose torque fell
/// in it) and the last 50 of the log (never logged) are dropped, and nothing else is; and
/// `log::ChannelCorrection::torque_delay` on the log read without the delay gives the same samples.
/// Before, the 50 states before the gap took the torque logged 0.2 s after theirs, and on a
/// 100 Hz log with a 0.1 s sensor delay that raised a false contact just before each gap.
#[test]
fn a_torque_delay_never_reaches_across_a_gap() {
    let tmp = tempfile::tempdir().unwrap();
    let clean = clean_rows(4000);
    let in_gap = |k: usize| (2000..2200).contains(&k);
    let lines: Vec<String> = clean
        .iter()
        .enumerate()
        .filter(|(k, _)| !in_gap(*k))
        .map(|(_, s)| line(s))
        .collect();
    let path = write(tmp.path(), "gap.csv", &lines);
    let mut map = ColumnMap::csv();
    map.torque_delay = 0.05;
    let got: Vec<_> = LogReader::<6>::open(&path, &map)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let kept = |k: usize| !in_gap(k) && !in_gap(k + 50) && k + 50 < clean.len();
    let want: Vec<Sample<f64, 6>> = (0..clean.len())
        .filter(|&k| kept(k))
        .map(|k| Sample {
            tau: clean[k + 50].tau,
            ..clean[k]
        })
        .collect();
    assert_eq!(got.len(), want.len());
    assert_eq!(got.len(), 4000 - 200 - 50 - 50);
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g, w, "the state at {} with the torque 50 ms later", w.t);
    }
    let undelayed = LogReader::<6>::open(&path, &ColumnMap::csv())
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    let realigned = tauwatch::log::ChannelCorrection::torque_delay(0.05).log(&undelayed, 1e-3);
    assert_eq!(realigned, want);
}

/// Gaps of up to 10 periods are filled by linear interpolation between the rows around them
/// (exact to 1e-12 against the interpolation computed here); 11 missing rows end a segment.
#[test]
fn short_gaps_are_filled_and_long_ones_end_a_segment() {
    let tmp = tempfile::tempdir().unwrap();
    let clean = clean_rows(600);
    let short = MAX_GAP_PERIODS as usize - 1; // 9 rows missing: 10 periods between the rows
    let mut lines: Vec<String> = Vec::new();
    for (k, s) in clean.iter().enumerate() {
        if (100..100 + short).contains(&k) || (300..311).contains(&k) {
            continue;
        }
        lines.push(line(s));
    }
    let path = write(tmp.path(), "gaps.csv", &lines);
    let mut reader = LogReader::<6>::open(&path, &ColumnMap::csv()).unwrap();
    let got: Vec<_> = reader.by_ref().collect::<Result<_, _>>().unwrap();
    assert_eq!(
        got.len(),
        600 - 11,
        "the short gap filled, the long one not"
    );
    let (a, b) = (&clean[99], &clean[100 + short]);
    for k in 0..short {
        let s = &got[100 + k];
        let w = (k + 1) as f64 / (short + 1) as f64;
        assert!(
            (s.t - (a.t + (k + 1) as f64 * 1e-3)).abs() < 1e-12,
            "{}",
            s.t
        );
        for j in 0..6 {
            let q = a.q[j] + (b.q[j] - a.q[j]) * w;
            assert!((s.q[j] - q).abs() < 1e-12, "row {k} joint {j}");
        }
    }
    let f = reader.repairs();
    assert_eq!((f.gap_count, f.filled), (2, short as u64));
    assert!(f.gaps[0].filled && !f.gaps[1].filled);
    assert_eq!(f.gaps[1].missing, 11);
}

/// A row older than everything the reorder window has handed on cannot be put back: an error
/// naming its line and the window, not a silently shuffled log.
#[test]
fn a_row_beyond_the_reorder_window_is_an_error_at_its_line() {
    let tmp = tempfile::tempdir().unwrap();
    let clean = clean_rows(3000);
    let mut lines: Vec<String> = clean.iter().map(line).collect();
    let early = lines.remove(10);
    lines.insert(2500, early);
    let path = write(tmp.path(), "far.csv", &lines);
    let r: Result<Vec<_>, _> = LogReader::<6>::open(&path, &ColumnMap::csv())
        .unwrap()
        .collect();
    let e = r.unwrap_err();
    assert!(
        matches!(
            e,
            LogError::NonMonotonic {
                line: 2502,
                window: 1024,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("far.csv") && e.to_string().contains("line 2502"),
        "{e}"
    );
}

/// Velocities derived from q are one-sided at a segment's ends: across the gap the difference
/// would be (q_after − q_before)/0.2 s, not a velocity.
#[test]
fn derived_velocities_do_not_cross_a_gap() {
    let tmp = tempfile::tempdir().unwrap();
    let clean = clean_rows(1200);
    let text: Vec<String> = clean
        .iter()
        .enumerate()
        .filter(|(k, _)| !(500..700).contains(k))
        .map(|(_, s)| {
            let mut row = vec![format!("{}", s.t)];
            row.extend(s.q.iter().map(|x| format!("{x}")));
            row.extend(s.tau.iter().map(|x| format!("{x}")));
            row.join(",")
        })
        .collect();
    let p = tmp.path().join("noqd.csv");
    std::fs::write(
        &p,
        format!(
            "t,q1,q2,q3,q4,q5,q6,tau1,tau2,tau3,tau4,tau5,tau6\n{}\n",
            text.join("\n")
        ),
    )
    .unwrap();
    let map = ColumnMap {
        qd: None,
        ..ColumnMap::csv()
    };
    let got: Vec<_> = LogReader::<6>::open(&p, &map)
        .unwrap()
        .map(|s| s.unwrap())
        .collect();
    let (before, after) = (&got[499], &got[500]);
    assert_eq!((before.t, after.t), (0.499, 0.7));
    let one_sided_before = (clean[499].q - clean[498].q) / 1e-3;
    let one_sided_after = (clean[701].q - clean[700].q) / 1e-3;
    assert!((before.qd - one_sided_before).norm() < 1e-9);
    assert!((after.qd - one_sided_after).norm() < 1e-9);
}

/// Through the monitor: a 0.3 s gap in a simulated run (1.0–1.3 s, the arm moving) is a new
/// segment. The output at the first sample after it reports the gap, its time is the sample's
/// (the clock jumps), the observers restart without a false alarm, and the impact at 2.6 s is
/// still a collision within 10 ms.
#[test]
fn a_long_gap_restarts_the_monitor_which_keeps_detecting() {
    let run = impact_run();
    let samples: Vec<Sample<f64, 6>> = run
        .iter()
        .enumerate()
        .filter(|(k, _)| !(1001..1300).contains(k))
        .map(|(_, s)| s.sample)
        .collect();
    let mut m = monitor();
    let mut outputs = Vec::new();
    m.step_block(&samples, |s, o| outputs.push((s.t, *o)));
    let gaps: Vec<_> = outputs.iter().filter(|(_, o)| o.gap.is_some()).collect();
    assert_eq!(gaps.len(), 1);
    let (t, o) = gaps[0];
    assert!((t - 1.3).abs() < 1e-9, "{t}");
    assert!((o.gap.unwrap() - 0.3).abs() < 1e-9, "{:?}", o.gap);
    for (t, o) in &outputs {
        assert!(
            (o.t - t).abs() < 1e-9,
            "the output's time is the sample's: {} vs {t}",
            o.t
        );
    }
    let mut episodes: Vec<_> = outputs.iter().filter_map(|(_, o)| o.closed).collect();
    episodes.extend(m.finish());
    for e in &episodes {
        println!("{e}");
    }
    assert_eq!(episodes.len(), 1, "no false alarm before or after the gap");
    let e = &episodes[0];
    assert_eq!(e.kind, EpisodeKind::Collision);
    assert!(e.t_detect >= 2.6 && e.t_detect <= 2.61, "{}", e.t_detect);
}

/// After a gap mid-motion the observers' convolutions start anew, so the model torque τ̂ they
/// give rises from 0 to the model's within a few filter time constants. With N1 growing with
/// the held dynamic torque D and the model torque's change Δ (slopes 0.2 and 0.4 here), that
/// start must not read as motion: once the warm-up is over (1.35 s), N1 is at most 5 % above
/// the uninterrupted run's (measured 1.00×; it may be lower: the gap took the held peak's
/// memory). With the rise counted as a change, N1 here was up to 80× the uninterrupted (on the
/// reallike `heavy_friction_100hz`, gaps placed every 0.37 s: 2×). No false alarm, and the
/// impact at 2.6 s is found within 10 ms.
#[test]
fn a_restart_mid_motion_does_not_lift_the_enveloped_threshold() {
    let run = impact_run();
    let all: Vec<Sample<f64, 6>> = run.iter().map(|s| s.sample).collect();
    let cut: Vec<Sample<f64, 6>> = all
        .iter()
        .enumerate()
        .filter(|(k, _)| !(1001..1300).contains(k))
        .map(|(_, s)| *s)
        .collect();
    assert!(
        all[1300].qd.amax() > 0.3,
        "the arm moves at the restart: {}",
        all[1300].qd.amax()
    );
    let n1_of = |samples: &[Sample<f64, 6>]| {
        // N1's constant part low, so that the envelope is what N1 is while the arm moves.
        let mut options = SupervisorOptions::new(V6::repeat(0.05), V6::repeat(1.0));
        options.lpob_envelope.dynamic = V6::repeat(0.2);
        options.lpob_envelope.change = V6::repeat(0.4);
        let mut m = paper_monitor(
            ChainDynamics::new(builtin::UR5),
            NoFriction,
            ObserverOptions::new(1e-3),
            options,
        )
        .unwrap();
        let mut out = Vec::new();
        let mut episodes = Vec::new();
        m.step_block(samples, |s, o| {
            out.push((s.t, o.lpob_thresholds));
            episodes.extend(o.closed);
        });
        episodes.extend(m.finish());
        (out, episodes)
    };
    let (uninterrupted, _) = n1_of(&all);
    let (restarted, episodes) = n1_of(&cut);
    let (mut highest, mut lowest, mut enveloped) = (0.0f64, f64::INFINITY, 0.0f64);
    for (t, n1) in restarted.iter().filter(|(t, _)| (1.35..1.65).contains(t)) {
        let k = (t / 1e-3).round() as usize;
        let (t0, n0) = uninterrupted[k];
        assert!((t0 - t).abs() < 1e-9);
        for i in 0..6 {
            let r = n1[i] / n0[i];
            assert!(r.is_finite(), "{t} joint {}: {} / {}", i + 1, n1[i], n0[i]);
            highest = highest.max(r);
            lowest = lowest.min(r);
            enveloped = enveloped.max(n0[i]);
        }
    }
    println!(
        "N1 after the restart ÷ uninterrupted, 1.35–1.65 s: {lowest:.3}–{highest:.3} (uninterrupted N1 up to {enveloped:.2} N·m)"
    );
    assert!(enveloped > 0.5, "the envelope is N1 there: {enveloped}");
    assert!(highest <= 1.05, "{highest}");
    for e in &episodes {
        println!("{e}");
    }
    assert_eq!(episodes.len(), 1, "no false alarm before or after the gap");
    assert_eq!(episodes[0].kind, EpisodeKind::Collision);
    assert!(episodes[0].t_detect >= 2.6 && episodes[0].t_detect <= 2.61);
}

/// `observe` on a log with a long gap: exit 0 (the log is not rejected), the gap in the text
/// summary and in the JSON document's `repairs`, read back through the library's types.
#[test]
fn observe_reports_a_gap_in_text_and_json() {
    let tmp = tempfile::tempdir().unwrap();
    let clean = clean_rows(3000);
    let lines: Vec<String> = clean
        .iter()
        .enumerate()
        .filter(|(k, _)| !(1000..1200).contains(k))
        .map(|(_, s)| line(s))
        .collect();
    let path = write(tmp.path(), "gap.csv", &lines);
    let p = path.to_str().unwrap();
    let args = [
        "observe",
        "--robot",
        "ur5",
        "--lpob-threshold",
        "20",
        "--impact-threshold",
        "20",
        p,
    ];
    let (code, out, err) = common::cli::run(&args);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("gap of 0.201 s (200 rows) from 0.999 s to 1.200 s"),
        "{out}"
    );
    let mut json_args = args.to_vec();
    json_args.insert(1, "--json");
    let (code, out, err) = common::cli::run(&json_args);
    assert_eq!(code, 0, "{err}");
    let doc: tauwatch::report::events::EventsDocument = serde_json::from_str(&out).unwrap();
    assert_eq!(doc.repairs.len(), 1);
    assert_eq!(doc.repairs[0].log.as_deref(), Some("gap"));
    let g = doc.repairs[0].repairs.gaps[0];
    assert_eq!(
        (g.t_before, g.t_after, g.missing, g.filled),
        (0.999, 1.2, 200, false)
    );
}

/// Issue 16, item 6: a controller's own units and conventions. The clean log written in
/// degrees and degrees per second, joint 2 counted the other way and joint 3 from another zero
/// (`q_log = −q` and `q_log = q − 0.3 rad`, in degrees) is read back with `angle_unit = deg`,
/// `q_sign` and `q_offset` as the SI log (1e-9 rad, 1e-9 rad/s: the degrees are printed with
/// 12 significant digits); and `observe --angle-unit deg --q-sign … --q-offset …` on it gives
/// the episodes of the SI log.
#[test]
fn degrees_signs_and_offsets_are_read_as_the_model_counts() {
    let tmp = tempfile::tempdir().unwrap();
    // clean/test_00: a collision on link 2 at 3.64 s.
    let clean = read_log::<6>(&session("clean").join("test_00.csv.gz")).unwrap();
    let sign = [1.0, -1.0, 1.0, 1.0, 1.0, 1.0];
    let offset = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0];
    let deg = 180.0 / std::f64::consts::PI;
    let lines: Vec<String> = clean
        .iter()
        .map(|s| {
            let mut row = vec![format!("{}", s.t)];
            row.extend((0..6).map(|j| format!("{:.12e}", sign[j] * (s.q[j] - offset[j]) * deg)));
            row.extend((0..6).map(|j| format!("{:.12e}", sign[j] * s.qd[j] * deg)));
            row.extend(s.tau.iter().map(|x| format!("{x}")));
            row.join(",")
        })
        .collect();
    let path = write(tmp.path(), "deg.csv", &lines);
    let map = ColumnMap {
        angle_unit: tauwatch::log::AngleUnit::Deg,
        q_sign: nalgebra::SVector::from(sign),
        q_offset: nalgebra::SVector::from(offset),
        ..ColumnMap::csv()
    };
    let got: Vec<_> = LogReader::<6>::open(&path, &map)
        .unwrap()
        .map(|s| s.unwrap())
        .collect();
    assert_eq!(got.len(), clean.len());
    for (g, w) in got.iter().zip(&clean) {
        assert!(
            (g.q - w.q).amax() < 1e-9 && (g.qd - w.qd).amax() < 1e-9,
            "{}",
            g.t
        );
        assert_eq!(g.tau, w.tau);
    }
    let si = write(
        tmp.path(),
        "si.csv",
        &clean.iter().map(line).collect::<Vec<_>>(),
    );
    let observe = |extra: &[&str], log: &Path| {
        let mut args = vec![
            "observe",
            "--robot",
            "ur5",
            "--lpob-threshold",
            "3",
            "--impact-threshold",
            "3",
            "--json",
        ];
        args.extend_from_slice(extra);
        args.push(log.to_str().unwrap());
        let (code, out, err) = common::cli::run(&args);
        assert_eq!(code, 0, "{err}");
        let doc: tauwatch::report::events::EventsDocument = serde_json::from_str(&out).unwrap();
        doc.events
            .into_iter()
            .map(|e| (e.episode.kind, e.episode.link, e.episode.t_detect))
            .collect::<Vec<_>>()
    };
    let want = observe(&[], &si);
    let got = observe(
        &[
            "--angle-unit",
            "deg",
            "--q-sign",
            "1,-1,1,1,1,1",
            "--q-offset",
            "0,0,0.3,0,0,0",
        ],
        &path,
    );
    assert!(!want.is_empty(), "the SI log has episodes to compare");
    assert_eq!(got, want);
}

/// Issue 16, item 6: a whitespace-separated file without a header (a controller's own text
/// log: fields aligned with runs of spaces and tabs, columns by number). With
/// `delimiter = "blanks"`, `header = false` and patterns `{j+1}` (q1 in column 2), it reads as
/// the clean CSV (`==`: the same numbers printed), and an error names the file's own line.
#[test]
fn blank_separated_files_without_a_header_are_read_by_column_number() {
    let tmp = tempfile::tempdir().unwrap();
    let clean = clean_rows(500);
    let mut text = String::new();
    for (k, s) in clean.iter().enumerate() {
        let mut cells = vec![format!("{}", s.t)];
        for v in [&s.q, &s.qd, &s.tau] {
            cells.extend(v.iter().map(|x| format!("{x}")));
        }
        // Leading blanks, runs of spaces and a tab, trailing blanks.
        let sep = if k % 2 == 0 { "   " } else { " \t " };
        text.push_str(&format!("  {}  \n", cells.join(sep)));
    }
    let p = tmp.path().join("controller.txt");
    std::fs::write(&p, &text).unwrap();
    let map = ColumnMap::<6> {
        blank_separated: true,
        header: false,
        time: "1".into(),
        q: "{j+1}".into(),
        qd: Some("{j+7}".into()),
        effort: tauwatch::log::Effort::Torque("{j+13}".into()),
        strict: true,
        ..ColumnMap::csv()
    };
    let got: Vec<_> = LogReader::<6>::open(&p, &map)
        .unwrap()
        .map(|s| s.unwrap())
        .collect();
    assert_eq!(got, clean);
    // A bad cell on the file's line 301 is reported there.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[300] = lines[300].replacen(&format!("{}", clean[300].q[2]), "x", 1);
    std::fs::write(&p, lines.join("\n")).unwrap();
    let r: Result<Vec<_>, _> = LogReader::<6>::open(&p, &map).unwrap().collect();
    let e = r.unwrap_err().to_string();
    assert!(
        e.contains("controller.txt") && e.contains("line 301") && e.contains("`4`"),
        "{e}"
    );
}
