//! The command-line tools as a user runs them (the built `tauwatch` binary): the whole workflow
//! identify-friction → calibrate → observe on the vendored UR5 sessions, scored against their
//! truth with the detection goals; the RTDE and derived-velocity inputs; and one test per bad
//! input — each a one-line error naming the file (and line and column where there is one),
//! exit code 2, no panic, no output file left behind.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::scoring::{read_truth, Score, TABLE_HEADER};
use observer_core::{Episode, EpisodeKind};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tauwatch"))
}

/// Runs the binary; returns (exit code, stdout, stderr).
fn run(args: &[&str]) -> (i32, String, String) {
    let out = bin().args(args).output().expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn session(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/sessions")
        .join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Episodes from `observe --json`, read back through the library's types.
fn episodes(json: &str) -> Vec<(String, Episode<f64, 6>)> {
    let doc: tauwatch::report::events::EventsDocument =
        serde_json::from_str(json).expect("observe --json is the events document");
    doc.events
        .into_iter()
        .map(|e| (e.log.expect("observe names each episode's log"), e.episode))
        .collect()
}

fn workflow(name: &str) {
    let dir = session(name);
    let tmp = tempfile::tempdir().unwrap();
    let friction = tmp.path().join("friction.toml");
    let detector = tmp.path().join("detector.toml");
    let mut calib = vec![
        "calibrate".to_string(),
        "--robot".into(),
        "ur5".into(),
        "--free".into(),
        dir.join("calib_free.csv.gz").display().to_string(),
        "--push".into(),
        dir.join("calib_push.csv.gz").display().to_string(),
        "--labels".into(),
        dir.join("calib_push.labels.csv").display().to_string(),
        "-o".into(),
        detector.display().to_string(),
    ];
    if dir.join("sweep_j1.csv.gz").exists() {
        let mut args = vec![
            "identify-friction".to_string(),
            "--robot".into(),
            "ur5".into(),
        ];
        for j in 1..=6 {
            args.push(dir.join(format!("sweep_j{j}.csv.gz")).display().to_string());
        }
        args.extend(["-o".into(), friction.display().to_string()]);
        let a: Vec<&str> = args.iter().map(|x| x.as_str()).collect();
        let (code, out, err) = run(&a);
        println!("{out}{err}");
        assert_eq!(code, 0);
        calib.extend(["--friction".into(), friction.display().to_string()]);
    }
    let a: Vec<&str> = calib.iter().map(|x| x.as_str()).collect();
    let (code, out, err) = run(&a);
    println!("{out}{err}");
    assert_eq!(code, 0);
    let tests = ["test_00", "test_01", "test_02", "test_03"];
    let mut args = vec![
        "observe".to_string(),
        "--config".into(),
        detector.display().to_string(),
        "--json".into(),
    ];
    for t in tests {
        args.push(dir.join(format!("{t}.csv.gz")).display().to_string());
    }
    let a: Vec<&str> = args.iter().map(|x| x.as_str()).collect();
    let (code, out, err) = run(&a);
    assert_eq!(code, 0, "{err}");
    let eps = episodes(&out);
    let mut score = Score::default();
    for t in tests {
        let mine: Vec<Episode<f64, 6>> = eps
            .iter()
            .filter(|(l, _)| l == t)
            .map(|(_, e)| *e)
            .collect();
        score.add(t, &read_truth(&dir.join(format!("{t}.json"))), &mine);
    }
    println!("{TABLE_HEADER}\n{}", score.row(name));
    for p in &score.problems {
        println!("  {p}");
    }
    assert_eq!(score.found, score.events);
    assert_eq!(score.false_alarms, 0);
    assert!(score.kind_right as f64 >= 0.97 * score.found as f64);
    assert!(score.link_right as f64 >= 0.98 * score.found as f64);
    let (median, max) = (score.median_delay_ms(), score.max_delay_ms());
    assert!(median <= 5.0 && max <= 10.0, "{median} {max}");
}

#[test]
fn workflow_on_the_clean_session() {
    workflow("clean");
}

#[test]
fn workflow_on_the_noise_and_mismatch_session() {
    workflow("noise_mismatch");
}

#[test]
fn workflow_on_the_friction_session() {
    workflow("friction");
}

/// identify-friction on the friction session's sweeps writes friction.toml whose Coulomb and
/// viscous coefficients match the simulated arm (Coulomb within 0.02 N·m, viscous within 5 %).
#[test]
fn identify_friction_matches_the_simulated_arm() {
    let dir = session("friction");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("f.toml");
    let mut args = vec!["identify-friction".to_string()];
    for j in 1..=6 {
        args.push(dir.join(format!("sweep_j{j}.csv.gz")).display().to_string());
    }
    args.extend(["-o".into(), out.display().to_string()]);
    let a: Vec<&str> = args.iter().map(|x| x.as_str()).collect();
    let (code, stdout, err) = run(&a);
    println!("{stdout}");
    assert_eq!(code, 0, "{err}");
    let f = tauwatch::settings::FrictionFile::read(&out).unwrap();
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("session.json")).unwrap()).unwrap();
    assert_eq!(f.joint.len(), 6);
    for j in &f.joint {
        let fc = meta["robot"]["friction"]["coulomb_Nm"][j.joint - 1]
            .as_f64()
            .unwrap();
        let fv = meta["robot"]["friction"]["viscous_Nms_per_rad"][j.joint - 1]
            .as_f64()
            .unwrap();
        assert!((j.coulomb - fc).abs() < 0.02, "joint {}", j.joint);
        assert!((j.viscous - fv).abs() < 0.05 * fv, "joint {}", j.joint);
        assert_eq!(j.levels, 10);
        assert_eq!(
            j.model,
            tauwatch::settings::FrictionModelKind::CoulombViscous,
            "MuJoCo's friction has no Stribeck term"
        );
    }
}

/// Rewrites a session log into another layout: RTDE (space separated, `timestamp`,
/// `actual_q_i`, `actual_qd_i`, `actual_current_i` with τ = n·K·i), or without q̇.
fn rewrite(src: &Path, dst: &Path, rtde: bool, gear: &[f64; 6], kt: &[f64; 6]) {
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

fn observe_flags(log: &Path, extra: &[&str]) -> Vec<(String, Episode<f64, 6>)> {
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

/// The RTDE recorder's layout with motor currents and the motor model, and a log without q̇
/// (derived by central differences), give the episodes of the original log.
#[test]
fn rtde_and_velocity_free_logs_are_read() {
    let src = session("clean").join("test_00.csv.gz");
    let tmp = tempfile::tempdir().unwrap();
    let gear = [101.0, 101.0, 101.0, 101.0, 101.0, 101.0];
    let kt = [0.125, 0.125, 0.125, 0.1, 0.1, 0.1];
    let rtde = tmp.path().join("rtde.txt");
    rewrite(&src, &rtde, true, &gear, &kt);
    let reference = observe_flags(&src, &[]);
    assert_eq!(reference.len(), 1);
    assert_eq!(reference[0].1.kind, EpisodeKind::Collision);
    let got = observe_flags(
        &rtde,
        &[
            "--format",
            "rtde",
            "--gear-ratio",
            "101,101,101,101,101,101",
            "--torque-constant",
            "0.125,0.125,0.125,0.1,0.1,0.1",
        ],
    );
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].1.kind, EpisodeKind::Collision);
    assert!((got[0].1.t_detect - 1000.0 - reference[0].1.t_detect).abs() < 1.5e-3);
    assert_eq!(got[0].1.link, reference[0].1.link);

    let noqd = tmp.path().join("noqd.csv");
    rewrite(&src, &noqd, false, &gear, &kt);
    let cfg = tmp.path().join("noqd.toml");
    let detector = tmp.path().join("d.toml");
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&session("clean").join("calib_free.csv.gz")),
        "-o",
        s(&detector),
    ]);
    assert_eq!(code, 0, "{err}");
    let mut text = std::fs::read_to_string(&detector).unwrap();
    text.push_str("\n[input]\nformat = \"custom\"\ntime = \"t\"\nq = \"q{j}\"\ntau = \"tau{j}\"\n");
    std::fs::write(&cfg, text).unwrap();
    let (code, out, err) = run(&["observe", "--config", s(&cfg), "--json", s(&noqd)]);
    assert_eq!(code, 0, "{err}");
    let got = episodes(&out);
    println!("{got:?}");
    assert!(got.iter().any(|(_, e)| e.kind == EpisodeKind::Collision
        && (e.t_detect - reference[0].1.t_detect).abs() < 5e-3));
}

/// A bad input: exit code 2, one line on stderr that contains every `needle`, no panic.
fn fails_with(args: &[&str], needles: &[&str]) {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "exit code for {args:?}: stdout {out} stderr {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

/// A session log with its text changed by `edit`.
fn edited_log(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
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
fn observe_args<'a>(extra: &[&'a str], log: &'a Path) -> Vec<&'a str> {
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

fn observe_bad(log: &Path, needles: &[&str]) {
    fails_with(&observe_args(&[], log), needles);
}

#[test]
fn bad_logs_are_one_line_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let log = edited_log(d, "missing.csv", |t| t.replacen(",qd3,", ",qdx,", 1));
    observe_bad(&log, &["missing.csv", "line 1", "qd3"]);
    let log = edited_log(d, "dup.csv", |t| t.replacen(",qd3,", ",qd2,", 1));
    observe_bad(&log, &["dup.csv", "line 1", "qd2", "twice"]);
    let log = edited_log(d, "unknown.csv", |t| {
        t.lines()
            .enumerate()
            .map(|(i, l)| {
                if i == 0 {
                    format!("{l},extra")
                } else {
                    format!("{l},0")
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    observe_bad(&log, &["unknown.csv", "unknown column `extra`"]);
    let log = edited_log(d, "seven.csv", |t| {
        t.lines()
            .enumerate()
            .map(|(i, l)| {
                if i == 0 {
                    format!("{l},q7")
                } else {
                    format!("{l},0")
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    observe_bad(&log, &["seven.csv", "q7", "joint 7", "6 joints"]);
    let log = edited_log(d, "nan.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        lines[10] = lines[10].replacen(",0,", ",NaN,", 1);
        lines.join("\n")
    });
    observe_bad(&log, &["nan.csv", "line 11", "NaN", "not a finite number"]);
    let log = edited_log(d, "inf.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[20].split(',').map(String::from).collect();
        cells[14] = "inf".into();
        lines[20] = cells.join(",");
        lines.join("\n")
    });
    observe_bad(&log, &["inf.csv", "line 21", "tau2", "inf"]);
    let log = edited_log(d, "text.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[30].split(',').map(String::from).collect();
        cells[3] = "abc".into();
        lines[30] = cells.join(",");
        lines.join("\n")
    });
    observe_bad(&log, &["text.csv", "line 31", "q3", "abc"]);
    // The line is the file's own, with Windows line ends and blank lines skipped by the
    // reader still counted: the bad cell is on line 31 + 2 blank lines = 33.
    let log = edited_log(d, "crlf.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[30].split(',').map(String::from).collect();
        cells[3] = "abc".into();
        lines[30] = cells.join(",");
        lines.insert(5, String::new());
        lines.insert(20, String::new());
        lines.join("\r\n")
    });
    observe_bad(&log, &["crlf.csv", "line 33", "q3", "abc"]);
    // … and of the decompressed text for a gzip-compressed log.
    let gz = d.join("text.csv.gz");
    let mut enc = flate2::write::GzEncoder::new(
        std::fs::File::create(&gz).unwrap(),
        flate2::Compression::fast(),
    );
    std::io::Write::write_all(&mut enc, &std::fs::read(d.join("text.csv")).unwrap()).unwrap();
    enc.finish().unwrap();
    observe_bad(&gz, &["text.csv.gz", "line 31", "q3", "abc"]);
    let log = edited_log(d, "backwards.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        let earlier = lines[38].split(',').next().unwrap().to_string();
        let rest: Vec<&str> = lines[40].split(',').skip(1).collect();
        lines[40] = format!("{earlier},{}", rest.join(","));
        lines.join("\n")
    });
    observe_bad(&log, &["backwards.csv", "line 41", "does not increase"]);
    let log = edited_log(d, "irregular.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        lines.remove(50);
        lines.join("\n")
    });
    observe_bad(&log, &["irregular.csv", "line 51", "time step", "constant"]);
    // … unless resampling is asked for: the missing sample is interpolated.
    let (code, out, err) = run(&observe_args(&["--resample", "0.001"], &log));
    assert_eq!(code, 0, "{out}{err}");
    fails_with(
        &observe_args(&["--resample", "0"], &log),
        &["resample", "0"],
    );
    // calibrate keeps the choice in detector.toml, for observe to use.
    let det = d.join("resampled.toml");
    let (code, out, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&log),
        "--resample",
        "0.001",
        "-o",
        s(&det),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let text = std::fs::read_to_string(&det).unwrap();
    assert!(text.contains("resample = 0.001"), "{text}");
    let log = edited_log(d, "empty.csv", |_| String::new());
    observe_bad(&log, &["empty.csv", "empty"]);
    let log = edited_log(d, "truncated.csv", |t| {
        let mut t = t.trim_end().to_string();
        let cut = t.rfind(',').unwrap();
        t.truncate(cut - 3);
        t
    });
    observe_bad(&log, &["truncated.csv", "line 301", "fields"]);
    observe_bad(&d.join("absent.csv"), &["absent.csv"]);
}

#[test]
fn bad_settings_and_robots_are_one_line_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let detector = d.join("detector.toml");
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&session("clean").join("calib_free.csv.gz")),
        "-o",
        s(&detector),
    ]);
    assert_eq!(code, 0, "{err}");
    let good = std::fs::read_to_string(&detector).unwrap();
    let log = session("clean").join("test_02.csv.gz");
    let variant = |name: &str, text: String| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let p = variant("typo.toml", good.replacen("pause_after", "pause_aftr", 1));
    fails_with(
        &["observe", "--config", s(&p), s(&log)],
        &["typo.toml", "pause_aftr"],
    );
    let p = variant(
        "missing.toml",
        good.lines()
            .filter(|l| !l.starts_with("moving"))
            .collect::<Vec<_>>()
            .join("\n"),
    );
    fails_with(
        &["observe", "--config", s(&p), s(&log)],
        &["missing.toml", "moving"],
    );
    let p = variant(
        "type.toml",
        good.replacen("warmup = 0.05", "warmup = \"soon\"", 1),
    );
    fails_with(
        &["observe", "--config", s(&p), s(&log)],
        &["type.toml", "line"],
    );
    let p = variant(
        "negative.toml",
        good.replacen("pause_after = 0.5", "pause_after = -1.0", 1),
    );
    fails_with(
        &["observe", "--config", s(&p), s(&log)],
        &["pause_after", "-1"],
    );
    let bad_urdf = variant(
        "bad.urdf",
        r#"<robot name="r"><link name="a"/><link name="a"/></robot>"#.into(),
    );
    fails_with(
        &[
            "observe",
            "--urdf",
            s(&bad_urdf),
            "--lpob-threshold",
            "1",
            "--impact-threshold",
            "1",
            s(&log),
        ],
        &["bad.urdf", "two links are named `a`"],
    );
    let deep = variant(
        "deep.urdf",
        format!(
            "<robot name=\"r\">{}{}</robot>",
            "<a>".repeat(20_000),
            "</a>".repeat(20_000)
        ),
    );
    fails_with(
        &[
            "calibrate",
            "--urdf",
            s(&deep),
            "--free",
            s(&log),
            "-o",
            s(&d.join("x.toml")),
        ],
        &["deep.urdf", "nests"],
    );
    let svg = variant("image.urdf", "<svg><rect/></svg>".into());
    fails_with(
        &[
            "calibrate",
            "--urdf",
            s(&svg),
            "--free",
            s(&log),
            "-o",
            s(&d.join("x.toml")),
        ],
        &["image.urdf", "<svg>", "not <robot>"],
    );
    assert!(
        !d.join("x.toml").exists(),
        "a failed calibrate writes no output"
    );
    fails_with(&["observe", s(&log)], &["--config"]);
    let (code, _, _) = run(&["observe", "--robot", "ur6", s(&log)]);
    assert_eq!(code, 2);
    // `custom` needs column patterns, which only a config's [input] can give.
    let (code, _, err) = run(&[
        "observe",
        "--format",
        "custom",
        "--config",
        s(&detector),
        s(&log),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("custom"), "{err}");
}

/// A run that fails on its second log leaves the first log's outputs complete and no partial
/// file of the second; an existing detector.toml is not replaced by a failed calibrate.
#[test]
fn outputs_are_complete_or_absent() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let good = session("clean").join("test_02.csv.gz");
    let bad = edited_log(d, "broken.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        lines[200] = lines[200].replacen(',', ",x", 1);
        lines.join("\n")
    });
    let out = d.join("out");
    let (code, _, err) = run(&[
        "observe",
        "--robot",
        "ur5",
        "--lpob-threshold",
        "1",
        "--impact-threshold",
        "1",
        "--out",
        s(&out),
        s(&good),
        s(&bad),
    ]);
    assert_eq!(code, 2, "{err}");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "test_02.events.json",
            "test_02.png",
            "test_02.residuals.csv"
        ]
    );
    let csv = std::fs::read_to_string(out.join("test_02.residuals.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6116, "header + every sample");
    serde_json::from_str::<serde_json::Value>(
        &std::fs::read_to_string(out.join("test_02.events.json")).unwrap(),
    )
    .unwrap();

    let detector = d.join("detector.toml");
    std::fs::write(&detector, "previous").unwrap();
    let (code, _, _) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&bad),
        "-o",
        s(&detector),
    ]);
    assert_eq!(code, 2);
    assert_eq!(std::fs::read_to_string(&detector).unwrap(), "previous");
}

/// `tauwatch simulate` on one of the paper's scenarios: exit 0, the summary table, and the
/// report folder with the trace CSV, the events JSON (one collision, link 3) and the PNG plot;
/// an unknown scenario is an error naming the known ones.
#[test]
fn simulate_writes_a_report() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    let (code, stdout, err) = run(&[
        "simulate",
        "--scenario",
        "collision-reaction",
        "--out",
        s(&out),
    ]);
    println!("{stdout}{err}");
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("| collision-reaction | 1/1 | 1/1 | 0 |"),
        "{stdout}"
    );
    for f in [
        "collision-reaction.csv",
        "collision-reaction.events.json",
        "collision-reaction.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("collision-reaction.events.json")).unwrap(),
    )
    .unwrap();
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.len(), 1);
    assert_eq!(events[0]["kind"], "collision");
    assert_eq!(events[0]["link"], 3);
    fails_with(
        &["simulate", "--scenario", "nope", "--out", s(&out)],
        &["nope", "collision-reaction"],
    );
    fails_with(&["simulate", "--noise=-1", "--out", s(&out)], &["--noise"]);
}

/// `tauwatch simulate --urdf` runs the scenarios on an arm loaded from a URDF (the UR10 of
/// robots/urdf, its license beside it) and `--robot ur10` on the built-in one: exit 0 and the
/// collision found on link 3 either way; a URDF that fails to load is a one-line error.
#[test]
fn simulate_runs_other_arms() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/urdf/ur10_robot.urdf");
    for arm in [vec!["--urdf", s(&urdf)], vec!["--robot", "ur10"]] {
        let mut args = vec![
            "simulate",
            "--scenario",
            "collision-reaction",
            "--out",
            s(&out),
        ];
        args.extend(arm.iter().copied());
        let (code, stdout, err) = run(&args);
        println!("{stdout}{err}");
        assert_eq!(code, 0, "{err}");
        assert!(
            stdout.contains("| collision-reaction | 1/1 | 1/1 | 0 |"),
            "{stdout}"
        );
    }
    let bad = tmp.path().join("bad.urdf");
    std::fs::write(&bad, "<robot name='x'><link name='a'/>").unwrap();
    fails_with(
        &["simulate", "--urdf", s(&bad), "--out", s(&out)],
        &["bad.urdf"],
    );
}

/// The other inputs of calibrate and observe: a labels file with a bad row, a friction file
/// with an unknown model or joint, a motor model of the wrong length, a --push without its
/// --labels. Each is a one-line error naming the file (and line) and what was expected.
#[test]
fn bad_labels_friction_and_motor_model_are_one_line_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let dir = session("clean");
    let free = dir.join("calib_free.csv.gz");
    let push = dir.join("calib_push.csv.gz");
    let out = d.join("detector.toml");
    // `calibrate --robot ur5 --free calib_free.csv.gz EXTRA… -o detector.toml` fails naming `needles`.
    let calibrate_fails = |extra: &[&str], needles: &[&str]| {
        let mut args = vec!["calibrate", "--robot", "ur5", "--free", s(&free)];
        args.extend_from_slice(extra);
        args.extend(["-o", s(&out)]);
        fails_with(&args, needles);
    };
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let labels = write(
        "labels.csv",
        "push,kind,link,t_start,t_end\n1,contact,1,6.196,7.611\n2,contact,4,9.5,9.4\n",
    );
    calibrate_fails(
        &["--push", s(&push), "--labels", s(&labels)],
        &["labels.csv", "line 3", "t_end", "not after"],
    );
    let labels = write(
        "link.csv",
        "push,kind,link,t_start,t_end\n1,contact,2.5,6.2,7.6\n",
    );
    calibrate_fails(
        &["--push", s(&push), "--labels", s(&labels)],
        &["link.csv", "line 2", "link"],
    );
    let good_labels = dir.join("calib_push.labels.csv");
    calibrate_fails(
        &[
            "--push",
            s(&push),
            "--push",
            s(&push),
            "--labels",
            s(&good_labels),
        ],
        &["2 --push logs but 1 --labels"],
    );
    let friction = write(
        "friction.toml",
        "[[joint]]\njoint = 2\nmodel = \"magic\"\ncoulomb = 1.0\nviscous = 1.0\nrms_linear = 0.0\nlevels = 10\n",
    );
    calibrate_fails(
        &["--friction", s(&friction)],
        &["friction.toml", "magic", "coulomb_viscous"],
    );
    let friction = write(
        "joint9.toml",
        "[[joint]]\njoint = 9\nmodel = \"coulomb_viscous\"\ncoulomb = 1.0\nviscous = 1.0\nrms_linear = 0.0\nlevels = 10\n",
    );
    calibrate_fails(&["--friction", s(&friction)], &["joint9.toml", "joint 9"]);
    fails_with(
        &[
            "observe",
            "--robot",
            "ur5",
            "--lpob-threshold",
            "1",
            "--impact-threshold",
            "1",
            "--format",
            "rtde",
            "--gear-ratio",
            "101,101",
            "--torque-constant",
            "0.1,0.1,0.1,0.1,0.1,0.1",
            s(&free),
        ],
        &["--gear-ratio", "6 positive numbers"],
    );
    fails_with(
        &[
            "observe",
            "--robot",
            "ur5",
            "--lpob-threshold",
            "1",
            "--impact-threshold",
            "1",
            "--format",
            "rtde",
            s(&free),
        ],
        &["gear_ratio", "torque_constant"],
    );
    assert!(!out.exists(), "no failed calibrate leaves a detector.toml");
}

/// Standard output closed by its reader (`tauwatch … | head`): no panic, exit 0, and the output
/// file is still written; standard output that fails otherwise (a full disk, `/dev/full`):
/// one line naming it, exit 2.
#[test]
fn a_closed_or_failing_stdout_is_not_a_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let s = session("friction");
    let mut args: Vec<String> = vec!["identify-friction".into(), "--robot".into(), "ur5".into()];
    for j in 1..=6 {
        args.push(s.join(format!("sweep_j{j}.csv.gz")).display().to_string());
    }
    let out = tmp.path().join("friction.toml");
    args.extend(["-o".into(), out.display().to_string()]);
    let mut child = bin()
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the program prints anything.
    drop(child.stdout.take());
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("coulomb"), "{text}");
    #[cfg(target_os = "linux")]
    {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let done = bin().args(&args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(2), "{err}");
        assert!(
            err.contains("standard output") && !err.contains("panicked"),
            "{err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}
