//! Inputs that used to cost the whole machine, or gave a message that misled (issue 37,
//! findings 6 and 7): a line or a header beyond its bound is a one-line error after at most
//! that much is read; a header quoted as one column, a time column scaled by 0, and a
//! settings file with a huge array each say what is wrong in one line of at most 300
//! characters; `simulate` checks its flags before it makes its folder, and a later run
//! removes what a killed run left.

mod common;

use std::io::Write;

use common::cli::{fails_with, run, s, session};

const HEADER: &str = "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6";

fn observe(log: &std::path::Path, needles: &[&str]) {
    fails_with(
        &[
            "observe",
            "--robot",
            "ur5",
            "--lpob-threshold",
            "5",
            "--impact-threshold",
            "5",
            s(log),
        ],
        needles,
    );
}

/// 40 MB of zeros gzip-compressed to 40 KB (one endless line), and a 2 MB data line: each a
/// one-line error naming the bound. The reader gives up after the bound (measured by the
/// error's arriving at all: before, the zeros took 22.9 GB and 84 s at 4.6 MB).
#[test]
fn an_endless_line_or_header_is_an_error_at_its_bound() {
    let tmp = tempfile::tempdir().unwrap();
    let zeros = tmp.path().join("zeros.csv.gz");
    let mut gz = flate2::write::GzEncoder::new(
        std::fs::File::create(&zeros).unwrap(),
        flate2::Compression::best(),
    );
    let block = vec![0u8; 1 << 20];
    for _ in 0..40 {
        gz.write_all(&block).unwrap();
    }
    gz.finish().unwrap();
    observe(
        &zeros,
        &["zeros.csv.gz", "line 1", "a header longer than 64 KiB"],
    );
    let long = tmp.path().join("long.csv");
    let mut text = format!("{HEADER}\n0,");
    text.push_str(&"1".repeat(2 << 20));
    std::fs::write(&long, text).unwrap();
    observe(
        &long,
        &["long.csv", "line 2", "a line longer than 1024 KiB"],
    );
}

#[test]
fn misleading_inputs_say_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    // A header written as one quoted cell.
    let rows = common::cli::csv_rows(
        &tauwatch::log::read_log::<6>(&session("clean").join("test_00.csv.gz")).unwrap(),
    );
    let quoted = tmp.path().join("quoted.csv");
    std::fs::write(
        &quoted,
        format!("\"{HEADER}\"\n{}\n", rows[..100].join("\n")),
    )
    .unwrap();
    observe(
        &quoted,
        &[
            "quoted.csv",
            "line 1",
            "the header is one column",
            "quoted together",
        ],
    );
    // Each name quoted apart reads as the plain header.
    let apart = tmp.path().join("apart.csv");
    let names: Vec<String> = HEADER.split(',').map(|n| format!("\"{n}\"")).collect();
    std::fs::write(
        &apart,
        format!("{}\n{}\n", names.join(","), rows[..100].join("\n")),
    )
    .unwrap();
    let (code, _, err) = run(&[
        "observe",
        "--robot",
        "ur5",
        "--lpob-threshold",
        "5",
        "--impact-threshold",
        "5",
        s(&apart),
    ]);
    assert_eq!(code, 0, "{err}");
    // Every row at one time: the rows that repeat it are named as the cause.
    let same = tmp.path().join("same.csv");
    let stamped: Vec<String> = rows[..100]
        .iter()
        .map(|r| format!("0{}", &r[r.find(',').unwrap()..]))
        .collect();
    std::fs::write(&same, format!("{HEADER}\n{}\n", stamped.join("\n"))).unwrap();
    observe(
        &same,
        &["same.csv", "1 sample(s) after 99 row(s) that repeat a time"],
    );
    // `time_scale = 0` in a layout file: refused by its key.
    let layout = tmp.path().join("input.toml");
    std::fs::write(
        &layout,
        "[input]\nformat = \"custom\"\ntime = \"t\"\ntime_scale = 0\nq = \"q{j}\"\nqd = \"qd{j}\"\ntau = \"tau{j}\"\n",
    )
    .unwrap();
    let free = session("clean").join("calib_free.csv.gz");
    fails_with(
        &[
            "check",
            "--robot",
            "ur5",
            "--input",
            s(&layout),
            "--free",
            s(&free),
        ],
        &["time_scale = 0", "> 0"],
    );
    // A 100 000-value array where six are expected: the message names the line and the
    // length, and never quotes the array.
    let detector = tmp.path().join("detector.toml");
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "-o",
        s(&detector),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&detector).unwrap();
    let huge = vec!["1.0"; 100_000].join(", ");
    let edited: String = text
        .lines()
        .map(|l| {
            if l.starts_with("epsilon =") {
                format!("epsilon = [{huge}]")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let bad = tmp.path().join("huge.toml");
    std::fs::write(&bad, edited).unwrap();
    let (code, _, err) = run(&["observe", "--config", s(&bad), s(&free)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.len() <= 300,
        "{} characters: {}",
        err.len(),
        &err[..300]
    );
    assert!(err.contains("huge.toml") && err.contains("line "), "{err}");
}

#[test]
fn simulate_checks_its_flags_before_its_folder_and_removes_a_killed_runs_leftover() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    fails_with(
        &["simulate", "--noise=-1", "--out", s(&out)],
        &["--noise -1", "expected a value in [0, 10]"],
    );
    assert!(
        !out.exists(),
        "the folder was made for a run that could not start"
    );
    // A killed run's leftover (no run holds it, an hour old) is removed by the next run that
    // writes that output; a fresh one (a run writing it now) is left.
    std::fs::create_dir_all(&out).unwrap();
    let old = out.join(".lpob-vs-bpob-link2.csv.ab12cd.partial");
    let fresh = out.join(".lpob-vs-bpob-link2.csv.ef34gh.partial");
    for p in [&old, &fresh] {
        std::fs::write(p, "x").unwrap();
    }
    let hour_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
    std::fs::File::options()
        .write(true)
        .open(&old)
        .unwrap()
        .set_modified(hour_ago)
        .unwrap();
    let (code, _, err) = run(&[
        "simulate",
        "--scenario",
        "lpob-vs-bpob-link2",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!old.exists(), "the killed run's leftover is still there");
    assert!(fresh.exists(), "a fresh partial file was removed");
}
