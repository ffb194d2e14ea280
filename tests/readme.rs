//! Every output the README quotes is what the program prints today: each ```text block after
//! a `<!-- output: NAME -->` marker is checked line for line against the command NAME runs
//! (every quoted line, in order, is a line of its standard output). The commands are the
//! README's own quick start, on the vendored friction session.

mod common;

use std::path::Path;

use common::cli::{run, s, session};

/// The README's quoted outputs: (marker name, the block's lines).
fn quoted() -> Vec<(String, Vec<String>)> {
    let text = include_str!("../README.md");
    let mut out = Vec::new();
    let mut lines = text.lines();
    while let Some(l) = lines.next() {
        let Some(name) = l
            .strip_prefix("<!-- output: ")
            .and_then(|r| r.strip_suffix(" -->"))
        else {
            continue;
        };
        assert_eq!(
            lines.next(),
            Some("```text"),
            "{name}: a ```text block follows"
        );
        let block: Vec<String> = lines
            .by_ref()
            .take_while(|l| *l != "```")
            .map(str::to_string)
            .collect();
        assert!(!block.is_empty(), "{name}: an empty quote checks nothing");
        out.push((name.to_string(), block));
    }
    out
}

/// Whether every line of `block` is a line of `stdout`, in order.
fn in_order(block: &[String], stdout: &str) -> Result<(), String> {
    let mut printed = stdout.lines();
    for want in block {
        if !printed.any(|p| p == want) {
            return Err(format!("not printed (in this order): {want}"));
        }
    }
    Ok(())
}

fn ok(args: &[&str]) -> String {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    stdout
}

#[test]
fn every_output_the_readme_quotes_is_what_the_program_prints() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let f = session("friction");
    let at = |name: &str| f.join(name);
    let sweeps: Vec<String> = (1..=6)
        .map(|j| s(&at(&format!("sweep_j{j}.csv.gz"))).to_string())
        .collect();
    let friction = d.join("friction.toml");
    let mut args = vec!["identify-friction", "--robot", "ur5"];
    args.extend(sweeps.iter().map(String::as_str));
    args.extend(["-o", s(&friction)]);
    ok(&args);
    let detector = d.join("detector.toml");
    let calibrate = ok(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&at("calib_free.csv.gz")),
        "--push",
        s(&at("calib_push.csv.gz")),
        "--labels",
        s(&at("calib_push.labels.csv")),
        "--friction",
        s(&friction),
        "-o",
        s(&detector),
    ]);
    let tests: Vec<String> = (0..4)
        .map(|k| s(&at(&format!("test_0{k}.csv.gz"))).to_string())
        .collect();
    let mut args = vec!["observe", "--config", s(&detector)];
    args.extend(tests.iter().map(String::as_str));
    let observe = ok(&args);
    let simulate = ok(&["simulate", "--out", s(&d.join("report"))]);
    let blocks = quoted();
    assert!(
        blocks.len() >= 4,
        "the README quotes {} outputs",
        blocks.len()
    );
    for (name, block) in &blocks {
        let printed = match name.as_str() {
            "simulate" => &simulate,
            "calibrate-friction" => &calibrate,
            "observe-friction" => &observe,
            other => panic!("README: no command for the output marker `{other}`"),
        };
        if let Err(e) = in_order(block, printed) {
            panic!("README, output `{name}`: {e}\nthe program printed:\n{printed}");
        }
    }
    assert!(Path::new(&d.join("report")).is_dir());
}
