//! Running the built `tauwatch` binary as a user does, and the fixtures its tests edit.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use observer_core::Episode;

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tauwatch"))
}

/// Runs the binary; returns (exit code, stdout, stderr).
pub fn run(args: &[&str]) -> (i32, String, String) {
    let out = bin().args(args).output().expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

pub fn session(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/sessions")
        .join(name)
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Episodes from `observe --json`, read back through the library's types.
pub fn episodes(json: &str) -> Vec<(String, Episode<f64, 6>)> {
    let doc: tauwatch::report::events::EventsDocument =
        serde_json::from_str(json).expect("observe --json is the events document");
    doc.events
        .into_iter()
        .map(|e| (e.log.expect("observe names each episode's log"), e.episode))
        .collect()
}

/// Rewrites a session log into another layout: RTDE (space separated, `timestamp`,
/// `actual_q_i`, `actual_qd_i`, `actual_current_i` with τ = n·K·i), or without q̇.
pub fn rewrite(src: &Path, dst: &Path, rtde: bool, gear: &[f64; 6], kt: &[f64; 6]) {
    let log = tauwatch::log::read_log::<6>(src).unwrap();
    let mut text = String::new();
    if rtde {
        let mut h = vec!["timestamp".to_string()];
        for p in ["actual_q_", "actual_qd_", "actual_current_"] {
            h.extend((0..6).map(|i| format!("{p}{i}")));
        }
        h.push("robot_mode".into()); // recorders log more than the arm's state
        text.push_str(&h.join(" "));
    } else {
        let mut h = vec!["t".to_string()];
        for p in ["q", "tau"] {
            h.extend((1..=6).map(|j| format!("{p}{j}")));
        }
        text.push_str(&h.join(","));
    }
    text.push('\n');
    for smp in &log {
        let mut row = vec![format!("{}", smp.t + if rtde { 1000.0 } else { 0.0 })];
        row.extend(smp.q.iter().map(|v| format!("{v}")));
        if rtde {
            row.extend(smp.qd.iter().map(|v| format!("{v}")));
            row.extend((0..6).map(|i| format!("{}", smp.tau[i] / (gear[i] * kt[i]))));
            row.push("7".into());
            text.push_str(&row.join(" "));
        } else {
            row.extend(smp.tau.iter().map(|v| format!("{v}")));
            text.push_str(&row.join(","));
        }
        text.push('\n');
    }
    std::fs::write(dst, text).unwrap();
}

pub fn observe_flags(log: &Path, extra: &[&str]) -> Vec<(String, Episode<f64, 6>)> {
    let mut args = vec![
        "observe",
        "--robot",
        "ur5",
        "--lpob-threshold",
        "1.0",
        "--impact-threshold",
        "1.0",
        "--json",
    ];
    args.extend_from_slice(extra);
    args.push(s(log));
    let (code, out, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    episodes(&out)
}

/// A bad input: exit code 2, one line on stderr that contains every `needle`, no panic.
/// `calibrate --robot ur5 --free <session>/calib_free.csv.gz -o <output>`, which must succeed;
/// returns the file written.
pub fn calibrate_ur5(session_name: &str, output: &Path) -> String {
    let free = session(session_name).join("calib_free.csv.gz");
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "-o",
        s(output),
    ]);
    assert_eq!(code, 0, "{err}");
    std::fs::read_to_string(output).unwrap()
}

/// The README's three commands on the vendored friction session, into `dir`:
/// `identify-friction` on its sweeps, then `calibrate` on its free and labelled push logs with
/// that friction; both must succeed. Returns the `detector.toml` written.
pub fn calibrate_friction_session(dir: &Path) -> PathBuf {
    let session = session("friction");
    let friction = dir.join("friction.toml");
    let detector = dir.join("detector.toml");
    let sweeps: Vec<String> = (1..=6)
        .map(|j| s(&session.join(format!("sweep_j{j}.csv.gz"))).to_string())
        .collect();
    let mut args = vec!["identify-friction", "--robot", "ur5"];
    args.extend(sweeps.iter().map(String::as_str));
    args.extend(["-o", s(&friction)]);
    let (code, _, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    let (free, push, labels) = (
        session.join("calib_free.csv.gz"),
        session.join("calib_push.csv.gz"),
        session.join("calib_push.labels.csv"),
    );
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "--push",
        s(&push),
        "--labels",
        s(&labels),
        "--friction",
        s(&friction),
        "-o",
        s(&detector),
    ]);
    assert_eq!(code, 0, "{err}");
    detector
}

/// A log's samples as CSV rows `t,q1..q6,qd1..qd6,tau1..tau6`, each cell as read.
pub fn csv_rows(log: &[tauwatch::log::Sample<6>]) -> Vec<String> {
    log.iter()
        .map(|smp| {
            let mut row = vec![format!("{}", smp.t)];
            for v in [&smp.q, &smp.qd, &smp.tau] {
                row.extend(v.iter().map(|x| format!("{x}")));
            }
            row.join(",")
        })
        .collect()
}

pub fn fails_with(args: &[&str], needles: &[&str]) {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "exit code for {args:?}: stdout {out} stderr {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

/// CSV text with cells replaced: `(line, column, value)`, line 0 the header.
pub fn with_cells(text: &str, cells: &[(usize, usize, &str)]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for &(line, column, value) in cells {
        let mut row: Vec<&str> = lines[line].split(',').collect();
        row[column] = value;
        lines[line] = row.join(",");
    }
    lines.join("\n")
}

/// A session log with its text changed by `edit`.
pub fn edited_log(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let src = session("clean").join("test_02.csv.gz");
    let log = tauwatch::log::read_log::<6>(&src).unwrap();
    let mut text =
        String::from("t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6\n");
    for smp in log.iter().take(300) {
        let mut row = vec![format!("{}", smp.t)];
        for v in [&smp.q, &smp.qd, &smp.tau] {
            row.extend(v.iter().map(|x| format!("{x}")));
        }
        text.push_str(&row.join(","));
        text.push('\n');
    }
    let p = dir.join(name);
    std::fs::write(&p, edit(text)).unwrap();
    p
}

/// `observe` on the UR5 with fixed thresholds, `extra` flags, and `log`.
pub fn observe_args<'a>(extra: &[&'a str], log: &'a Path) -> Vec<&'a str> {
    let mut args = vec![
        "observe",
        "--robot",
        "ur5",
        "--lpob-threshold",
        "1",
        "--impact-threshold",
        "1",
    ];
    args.extend_from_slice(extra);
    args.push(s(log));
    args
}

pub fn observe_bad(log: &Path, needles: &[&str]) {
    fails_with(&observe_args(&[], log), needles);
}
