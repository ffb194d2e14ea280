//! One test per kind of bad input to the command-line tools: each a one-line error naming the
//! file (and line and column where there is one), exit code 2, no panic, no output file left
//! behind.

mod common;

use common::cli::{
    calibrate_ur5, edited_log, fails_with, observe_args, observe_bad, run, s, session,
};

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
    // A non-finite number in a time cell is an error (the time is how rows are ordered); in a
    // data cell it is a fault the monitor bridges (`nonfinite_cells_are_bridged_faults`).
    let log = edited_log(d, "nan_time.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        let cells: Vec<&str> = lines[10].splitn(2, ',').collect();
        lines[10] = format!("nan,{}", cells[1]);
        lines.join("\n")
    });
    observe_bad(
        &log,
        &["nan_time.csv", "line 11", "`t`", "not a finite number"],
    );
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
    // A logger's faults are repaired and said: a row with the time of an earlier one is a
    // duplicate (dropped; the first is kept), and the sample it displaced is a one-row gap,
    // filled by interpolation.
    let log = edited_log(d, "backwards.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        let earlier = lines[38].split(',').next().unwrap().to_string();
        let rest: Vec<&str> = lines[40].split(',').skip(1).collect();
        lines[40] = format!("{earlier},{}", rest.join(","));
        lines.join("\n")
    });
    let (code, out, err) = run(&observe_args(&[], &log));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("1 duplicate row(s) dropped") && out.contains("1 row(s) filled"),
        "{out}"
    );
    // A missing row is a one-row gap, filled and said.
    let log = edited_log(d, "irregular.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        lines.remove(50);
        lines.join("\n")
    });
    let (code, out, err) = run(&observe_args(&[], &log));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("1 gap(s)") && out.contains("1 row(s) filled"),
        "{out}"
    );
    // Time stamps off any grid (every third row 0.3 ms late) are an irregular log: an error
    // that says to resample it.
    let log = edited_log(d, "jitter.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        for (k, l) in lines.iter_mut().enumerate().skip(1) {
            if k % 3 == 0 {
                let mut cells: Vec<String> = l.split(',').map(String::from).collect();
                let t: f64 = cells[0].parse().unwrap();
                cells[0] = format!("{}", t + 3e-4);
                *l = cells.join(",");
            }
        }
        lines.join("\n")
    });
    observe_bad(&log, &["jitter.csv", "time step", "resample"]);
    // … unless resampling is asked for.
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
    let good = calibrate_ur5("clean", &detector);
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
    // A huge value is quoted in exponent form, not as 301 digits.
    let p = variant(
        "huge.toml",
        good.replacen("pause_after = 0.5", "pause_after = -1e300", 1),
    );
    let (code, _, err) = run(&["observe", "--config", s(&p), s(&log)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("huge.toml") && err.contains("pause_after") && err.contains("-1e300"),
        "{err}"
    );
    assert!(err.len() < 300, "{} characters: {err}", err.len());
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
        &[
            "labels.csv",
            "line 3",
            "t_end",
            "expected a time after t_start",
        ],
    );
    let labels = write(
        "link.csv",
        "push,kind,link,t_start,t_end\n1,contact,2.5,6.2,7.6\n",
    );
    calibrate_fails(
        &["--push", s(&push), "--labels", s(&labels)],
        &["link.csv", "line 2", "link"],
    );
    // Labels that would turn a push into collision-free data, or name what the arm lacks
    // (issue 17): none at all, a kind that is neither contact nor collision, a link the arm
    // does not have, times outside the 20 s log (100–300 s, and negative), a window where
    // nothing pushed (its LPOB stays below the collision-free peak).
    for (name, text, needles) in [
        (
            "empty.csv",
            "push,kind,link,t_start,t_end\n",
            &["empty.csv", "no labels"][..],
        ),
        (
            "kind.csv",
            "push,kind,link,t_start,t_end\n1,foo,1,6.2,7.6\n",
            &["kind.csv", "line 2", "kind", "contact or collision"][..],
        ),
        (
            "link99.csv",
            "push,kind,link,t_start,t_end\n1,contact,99,6.2,7.6\n",
            &["link99.csv", "line 2", "link", "a link of the arm, 1…6"][..],
        ),
        (
            "link0.csv",
            "push,kind,link,t_start,t_end\n1,contact,0,6.2,7.6\n",
            &["link0.csv", "line 2", "`0`: expected a link's number"][..],
        ),
        (
            "late.csv",
            "push,kind,link,t_start,t_end\n1,contact,1,6.2,7.6\n2,contact,2,100,300\n",
            &["late.csv", "line 3", "within its log, which spans"][..],
        ),
        (
            "negative.csv",
            "push,kind,link,t_start,t_end\n1,contact,1,-5,-1\n",
            &["negative.csv", "line 2", "within its log, which spans"][..],
        ),
        // The session's three pushes, and a fourth label where nothing pushed.
        (
            "quiet.csv",
            "push,kind,link,t_start,t_end\n1,contact,1,6.196,7.611\n2,contact,4,9.378,11.159\n3,contact,3,17.498,18.723\n4,contact,2,1.0,2.0\n",
            &["quiet.csv", "line 5", "1…2 s", "shows no push"][..],
        ),
    ] {
        let labels = write(name, text);
        calibrate_fails(&["--push", s(&push), "--labels", s(&labels)], needles);
    }
    // A motor model for a log of torques cannot apply: an error, not ignored (issue 17).
    calibrate_fails(
        &["--gear-ratio", "100,100,100,100,100,100"],
        &["--gear-ratio", "motor currents"],
    );
    calibrate_fails(
        &["--torque-constant", "0.1,0.1,0.1,0.1,0.1,0.1"],
        &["--torque-constant", "motor currents"],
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

/// The flags of issue 16 refuse bad values on one line naming the flag, exit code 2: a
/// payload without its centre of mass or with a negative mass, a joint direction that is not
/// ±1, a wrong number of joints, a NaN offset, an angle unit that is neither rad nor deg.
#[test]
fn bad_payload_and_log_convention_flags_are_one_line_errors() {
    let log = session("clean").join("test_00.csv.gz");
    let observe = |extra: &[&str]| {
        let mut a = vec![
            "observe",
            "--robot",
            "ur5",
            "--lpob-threshold",
            "3",
            "--impact-threshold",
            "3",
        ];
        a.extend_from_slice(extra);
        a.push(s(&log));
        a.iter().map(|x| x.to_string()).collect::<Vec<_>>()
    };
    for (extra, needles) in [
        (&["--payload", "2.5"][..], &["--payload", "MASS,X,Y,Z"][..]),
        (
            &["--payload", "-2.5,0,0.1,0"],
            &["--payload", "payload.mass", "-2.5"],
        ),
        (&["--q-sign", "1,1,2,1,1,1"], &["q_sign[3]", "2"]),
        (&["--q-sign", "1,1,1"], &["--q-sign", "6 numbers"]),
        (&["--q-offset", "0,0,nan,0,0,0"], &["q_offset[3]", "NaN"]),
    ] {
        let args = observe(extra);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        fails_with(&a, needles);
    }
    // A value clap itself refuses: its own message (with its help hint), exit code 2.
    let args = observe(&["--angle-unit", "grad"]);
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = run(&a);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("grad") && err.contains("rad or deg"), "{err}");
}

/// Small defects of issue 17: a gzip log named `.GZ` (or not named at all) is read as gzip; a
/// 2 MB column name or cell is quoted clipped to 200 characters, not echoed whole; a header of
/// blanks says so; `simulate --suite` with an absurd count is a one-line error, not a panic.
#[test]
fn names_sizes_and_counts_are_handled() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let upper = d.join("TEST_00.CSV.GZ");
    std::fs::copy(session("clean").join("test_00.csv.gz"), &upper).unwrap();
    let plain_name = d.join("test_00_without_extension");
    std::fs::copy(session("clean").join("test_00.csv.gz"), &plain_name).unwrap();
    let toml = d.join("detector.toml");
    calibrate_ur5("clean", &toml);
    for log in [&upper, &plain_name] {
        let (code, out, err) = run(&["observe", "--config", s(&toml), s(log), "--json"]);
        assert_eq!(code, 0, "{err}");
        // The clean session's test_00 holds one collision.
        assert_eq!(common::cli::episodes(&out).len(), 1, "{out}");
    }
    let huge = "x".repeat(2 << 20);
    let wide = d.join("wide.csv");
    std::fs::write(&wide, format!("t,{huge}\n0,1\n")).unwrap();
    let (code, _, err) = run(&["observe", "--config", s(&toml), s(&wide)]);
    assert_eq!(code, 2, "{}", &err[..err.len().min(500)]);
    assert!(err.len() < 2000, "the error echoes {} bytes", err.len());
    // The header's bound stops the reader after 64 KiB of it (issue 37).
    assert!(err.contains("a header longer than 64 KiB"), "{err}");
    let blank = d.join("blank.csv");
    std::fs::write(&blank, "   \n0,1\n").unwrap();
    let (code, _, err) = run(&["observe", "--config", s(&toml), s(&blank)]);
    assert_eq!(code, 2, "{err}");
    assert!(!err.contains("header has: )"), "{err}");
    fails_with(
        &[
            "simulate",
            "--robot",
            "ur5",
            "--suite",
            "18446744073709551615",
        ],
        &["--suite", "at most"],
    );
}
