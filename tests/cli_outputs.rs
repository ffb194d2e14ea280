//! What the command-line tools write: complete outputs or none, the simulate report, and a
//! closed standard output.

mod common;

use common::cli::{bin, edited_log, fails_with, run, s, session};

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
    // The residual CSV of `observe --out`, with the true external torque after it: one
    // writer for both commands.
    let csv = std::fs::read_to_string(out.join("collision-reaction.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 4 * 6 + 1 + 6, "{header:?}");
    assert_eq!(
        (header[0], header[1], header[19], header[25], header[26]),
        ("t", "lpob1", "n11", "priority", "tau_ext1")
    );
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows.len() > 1000);
    assert!(rows.iter().any(|r| r.contains(",collision,")));
    for r in &rows {
        let cells: Vec<&str> = r.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{r}");
        for (k, c) in cells.iter().enumerate().filter(|(k, _)| *k != 25) {
            let v: f64 = c.parse().unwrap_or(f64::NAN);
            assert!(v.is_finite(), "column {} of {r}", header[k]);
        }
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

/// An output is never one of the run's inputs, nor something that is no regular file
/// (issue 17): `calibrate -o` onto its `--free` log and `identify-friction -o` onto a sweep
/// exit 2 naming the input, and leave it byte for byte; `-o /dev/null` (a device) and `-o` a
/// folder exit 2 and leave them as they were.
#[test]
fn an_output_is_never_an_input_nor_a_device() {
    let tmp = tempfile::tempdir().unwrap();
    let free = tmp.path().join("free.csv.gz");
    std::fs::copy(session("clean").join("calib_free.csv.gz"), &free).unwrap();
    let before = std::fs::read(&free).unwrap();
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "-o",
        s(&free),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("is also an input") && err.contains("--free"),
        "{err}"
    );
    assert_eq!(std::fs::read(&free).unwrap(), before);
    let sweep = tmp.path().join("sweep_j2.csv.gz");
    std::fs::copy(session("friction").join("sweep_j2.csv.gz"), &sweep).unwrap();
    let sweep_bytes = std::fs::read(&sweep).unwrap();
    let (code, _, err) = run(&[
        "identify-friction",
        "--robot",
        "ur5",
        s(&sweep),
        "-o",
        s(&sweep),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is also an input"), "{err}");
    assert_eq!(std::fs::read(&sweep).unwrap(), sweep_bytes);
    for target in [
        std::path::PathBuf::from("/dev/null"),
        tmp.path().to_path_buf(),
    ] {
        let (code, _, err) = run(&[
            "calibrate",
            "--robot",
            "ur5",
            "--free",
            s(&free),
            "-o",
            s(&target),
        ]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("not a regular file"), "{err}");
    }
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(!meta.is_file(), "/dev/null is still a device");
}

/// Outputs get the permissions the umask gives (0666 less it), like any file a user creates:
/// under umask 022, detector.toml and observe's outputs are 0644 (a controller service can
/// read them), and no temporary file is left.
#[cfg(unix)]
#[test]
fn outputs_respect_the_umask() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    let free = session("clean").join("calib_free.csv.gz");
    let toml = tmp.path().join("detector.toml");
    let out = tmp.path().join("out");
    let script = format!(
        "umask 022 && {bin} calibrate --robot ur5 --free {free} -o {toml} && {bin} observe --config {toml} {log} --out {out}",
        bin = env!("CARGO_BIN_EXE_tauwatch"),
        free = s(&free),
        toml = s(&toml),
        log = s(&session("clean").join("test_00.csv.gz")),
        out = s(&out),
    );
    let st = std::process::Command::new("sh")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let mode = |p: &std::path::Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&toml), 0o644);
    for ext in ["residuals.csv", "events.json", "png"] {
        assert_eq!(mode(&out.join(format!("test_00.{ext}"))), 0o644, "{ext}");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// Two logs of the same file name in different folders keep their own outputs: the folder's
/// name goes before each (`a_test_00`, `b_test_00`), and each report holds its own log's
/// episodes (expected: the clean session's test_00 has one collision, its test_02 none).
#[test]
fn logs_of_the_same_name_do_not_overwrite_each_other() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    std::fs::copy(
        session("clean").join("test_00.csv.gz"),
        a.join("test_00.csv.gz"),
    )
    .unwrap();
    std::fs::copy(
        session("clean").join("test_02.csv.gz"),
        b.join("test_00.csv.gz"),
    )
    .unwrap();
    let toml = tmp.path().join("detector.toml");
    let free = session("clean").join("calib_free.csv.gz");
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "-o",
        s(&toml),
    ]);
    assert_eq!(code, 0, "{err}");
    let out = tmp.path().join("out");
    let (la, lb) = (a.join("test_00.csv.gz"), b.join("test_00.csv.gz"));
    let (code, _, err) = run(&[
        "observe",
        "--config",
        s(&toml),
        s(&la),
        s(&lb),
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let events =
        |name: &str| std::fs::read_to_string(out.join(format!("{name}.events.json"))).unwrap();
    // a/ holds the clean session's test_00 (a collision), b/ its test_02 (no event).
    let (ea, eb) = (
        common::cli::episodes(&events("a_test_00")),
        common::cli::episodes(&events("b_test_00")),
    );
    assert_eq!(ea.len(), 1, "{ea:?}");
    assert!(ea.iter().all(|(log, _)| log == "a_test_00"));
    assert!(eb.is_empty(), "{eb:?}");
}
