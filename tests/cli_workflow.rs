//! The command-line workflow as a user runs it (the built `tauwatch` binary):
//! identify-friction → calibrate → observe on the vendored UR5 sessions, scored against their
//! truth with the detection goals; the RTDE and derived-velocity inputs.

mod common;

use common::cli::{episodes, observe_flags, rewrite, run, s, session};
use common::free_motion::write_csv;
use common::scoring::{read_truth, Score, TABLE_HEADER};
use observer_core::{Episode, EpisodeKind};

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
        "--truth".into(),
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
    // `--truth` scores each log against `<name>.json` beside it by the same rules, the table
    // on stderr under `--json`.
    assert!(
        err.contains(&format!("{TABLE_HEADER}\n{}", score.row("all logs"))),
        "{err}"
    );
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

/// The friction file `out` against the simulated arm of session `dir` (`session.json`,
/// MuJoCo's frictionloss and damping): Coulomb within 0.02 N·m, viscous within 5 %, each
/// joint from its 10 levels by the Coulomb + viscous model (MuJoCo's has no Stribeck term).
fn assert_friction_of_the_simulated_arm(out: &std::path::Path, dir: &std::path::Path) {
    let f = tauwatch::settings::FrictionFile::read(out).unwrap();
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
    assert_friction_of_the_simulated_arm(&out, &dir);
}

/// Issue 16 (a current constant of the wrong sign) on sweeps: with joints 3 and 6 of the
/// friction session's sweeps flipped, the friction fitted there pushes with the motion.
/// identify-friction says so, naming both joints and their numbers, exits 2 and writes nothing
/// (before, it failed on "coulomb[3] = -2.49: expected a finite value ≥ 0", as if the file
/// were at fault). With `--input` giving those joints -1 in `[input] torque_gain`, it writes
/// the simulated arm's friction (Coulomb within 0.02 N·m, viscous within 5 %, as unflipped);
/// an input file with another table is a one-line error and writes nothing.
#[test]
fn identify_friction_names_a_flipped_sign_and_takes_its_correction() {
    let dir = session("friction");
    let tmp = tempfile::tempdir().unwrap();
    let mut sweeps = Vec::new();
    for j in 1..=6 {
        let mut log =
            tauwatch::log::read_log::<6>(&dir.join(format!("sweep_j{j}.csv.gz"))).unwrap();
        for smp in &mut log {
            smp.tau[2] = -smp.tau[2];
            smp.tau[5] = -smp.tau[5];
        }
        let p = tmp.path().join(format!("sweep_j{j}.csv"));
        write_csv(&p, &log);
        sweeps.push(p.display().to_string());
    }
    let out = tmp.path().join("f.toml");
    let with = |extra: &[String]| {
        let mut args = vec!["identify-friction".to_string()];
        args.extend(extra.iter().cloned());
        args.extend(sweeps.iter().cloned());
        args.extend(["-o".into(), out.display().to_string()]);
        let a: Vec<&str> = args.iter().map(|x| x.as_str()).collect();
        run(&a)
    };
    let (code, _, err) = with(&[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("pushes with the motion on joint 3 (F_c = -")
            && err.contains("joint 6 (F_c = -")
            && err.contains("sign is flipped")
            && err.contains("wrote nothing"),
        "{err}"
    );
    // One line of at most 300 characters (issue 37, finding 7; 401 before, with two joints).
    assert!(
        err.trim_end().lines().count() == 1 && err.trim_end().chars().count() <= 300,
        "{err}"
    );
    assert!(!out.exists());
    // An input file holding another table is a one-line error naming it; nothing written.
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[input]\nformat = \"csv\"\n[model]\nx = 1\n").unwrap();
    let (code, _, err) = with(&["--input".into(), bad.display().to_string()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.toml") && err.contains("unknown field `model`"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!out.exists());
    let input = tmp.path().join("input.toml");
    std::fs::write(
        &input,
        "[input]\nformat = \"csv\"\ntorque_gain = [1, 1, -1, 1, 1, -1]\n",
    )
    .unwrap();
    let (code, _, err) = with(&["--input".into(), input.display().to_string()]);
    assert_eq!(code, 0, "{err}");
    assert_friction_of_the_simulated_arm(&out, &dir);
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

/// The friction session's log `name` decimated to every 10th row (a 100 Hz logger of a 1 kHz
/// controller), in the sessions' CSV layout.
fn decimated(dir: &std::path::Path, name: &str) -> Vec<tauwatch::log::Sample<6>> {
    let log = tauwatch::log::read_log::<6>(&dir.join(format!("{name}.csv.gz"))).unwrap();
    log.into_iter().step_by(10).collect()
}

/// Gear ratios and torque constants of the controller text logs below (a Doosan-like arm).
const GEAR: [f64; 6] = [120.0, 120.0, 100.0, 80.0, 80.0, 80.0];
const KT: [f64; 6] = [0.09, 0.09, 0.075, 0.06, 0.06, 0.06];

/// `log` as a controller writes its own text log: no header, fields aligned by runs of blanks,
/// time in ms, motor currents (A) before the joint positions (deg) and velocities (deg/s), a row
/// in 37 swapped with the next and a row in 53 written twice.
fn write_controller_text(log: &[tauwatch::log::Sample<6>], path: &std::path::Path) {
    let mut rows: Vec<String> = log
        .iter()
        .map(|s| {
            let mut row = vec![format!("{:>8.0}", s.t * 1e3)];
            row.extend((0..6).map(|j| format!("{:>14.9e}", s.tau[j] / (GEAR[j] * KT[j]))));
            row.extend(s.q.iter().map(|x| format!("{:>16.10}", x.to_degrees())));
            row.extend(s.qd.iter().map(|x| format!("{:>16.10}", x.to_degrees())));
            row.join("  ")
        })
        .collect();
    for k in (37..rows.len() - 1).step_by(37) {
        rows.swap(k, k + 1);
    }
    let mut text = String::new();
    for (k, r) in rows.iter().enumerate() {
        text.push_str(r);
        text.push('\n');
        if k % 53 == 52 {
            text.push_str(r);
            text.push('\n');
        }
    }
    std::fs::write(path, text).unwrap();
}

/// Issue 16, item 6: logs at 100 Hz work end to end. The friction session's logs decimated to
/// every 10th row (a 100 Hz logger of a 1 kHz controller, as the reallike
/// `heavy_friction_100hz` session), no sweeps: `calibrate` identifies the friction from the
/// ordinary motion and the detector runs at 0.01 s; `observe` finds both collisions of the test
/// logs (the contacts too, all with no false alarm), their delay within 25 ms (2.5 periods).
///
/// The same logs as a controller's own text log (issue 16, item 6: no header, blank-separated
/// columns by number, ms, degrees, motor currents, rows out of order and repeated) are
/// calibrated through `calibrate --input input.toml` and observed with the detector.toml it
/// writes: the thresholds equal the CSV route's within 1e-3 relative and every episode is the
/// same (kind, link, detection time). Not closer: the session quantizes q̇ to 1e-5 rad/s, one
/// `calib_push` sample sits exactly at the 0.01 rad/s standstill speed, and the degrees'
/// rounding puts it on the other side, so the fit has one row more or less (1e-5 relative on
/// N1 here).
#[test]
fn logs_at_100_hz_work_end_to_end() {
    let dir = session("friction");
    let tmp = tempfile::tempdir().unwrap();
    let names = [
        "calib_free",
        "calib_push",
        "test_00",
        "test_01",
        "test_02",
        "test_03",
    ];
    for name in names {
        let log = decimated(&dir, name);
        write_csv(&tmp.path().join(format!("{name}.csv")), &log);
        write_controller_text(&log, &tmp.path().join(format!("{name}.txt")));
    }
    let labels = dir.join("calib_push.labels.csv");
    let calibrate = |ext: &str, extra: &[&str], detector: &std::path::Path| {
        let (free, push) = (
            tmp.path().join(format!("calib_free.{ext}")),
            tmp.path().join(format!("calib_push.{ext}")),
        );
        let mut args = vec![
            "calibrate",
            "--robot",
            "ur5",
            "--free",
            s(&free),
            "--push",
            s(&push),
            "--labels",
            s(&labels),
            "-o",
            s(detector),
        ];
        args.extend(extra);
        let (code, out, err) = run(&args);
        println!("{out}{err}");
        assert_eq!(code, 0, "{err}");
        out
    };
    let observe = |ext: &str, detector: &std::path::Path, score: &mut Score| {
        let mut all = Vec::new();
        for name in &names[2..] {
            let log = tmp.path().join(format!("{name}.{ext}"));
            let (code, out, err) = run(&["observe", "--config", s(detector), "--json", s(&log)]);
            assert_eq!(code, 0, "{err}");
            let eps: Vec<Episode<f64, 6>> = episodes(&out).into_iter().map(|(_, e)| e).collect();
            score.add(name, &read_truth(&dir.join(format!("{name}.json"))), &eps);
            all.extend(eps);
        }
        all
    };
    let detector = tmp.path().join("detector.toml");
    let out = calibrate("csv", &[], &detector);
    assert!(out.contains("100 samples per second"), "{out}");
    assert!(
        out.contains("friction identified from the collision-free motion"),
        "{out}"
    );
    let cfg = tauwatch::settings::DetectorFile::read(&detector).unwrap();
    assert_eq!(cfg.dt, 0.01);
    let mut score = Score::default();
    let csv_episodes = observe("csv", &detector, &mut score);
    println!("{TABLE_HEADER}\n{}", score.row("friction at 100 Hz"));
    for p in &score.problems {
        println!("  {p}");
    }
    assert_eq!(score.collisions_found, score.collisions);
    assert_eq!(score.false_alarms, 0);
    let delay = score.max_delay_ms();
    assert!(delay.is_finite() && delay <= 25.0, "{delay} ms");

    let input = tmp.path().join("input.toml");
    let join = |v: &[f64; 6]| v.map(|x| x.to_string()).join(", ");
    std::fs::write(
        &input,
        format!(
            "[input]\nformat = \"custom\"\ndelimiter = \"blanks\"\nheader = false\n\
             time = \"1\"\ntime_scale = 0.001\ncurrent = \"{{j+1}}\"\nq = \"{{j+7}}\"\n\
             qd = \"{{j+13}}\"\nangle_unit = \"deg\"\n[input.motor]\ngear_ratio = [{}]\n\
             torque_constant = [{}]\n",
            join(&GEAR),
            join(&KT)
        ),
    )
    .unwrap();
    let text_detector = tmp.path().join("text_detector.toml");
    let out = calibrate("txt", &["--input", s(&input)], &text_detector);
    assert!(out.contains("100 samples per second"), "{out}");
    let text_cfg = tauwatch::settings::DetectorFile::read(&text_detector).unwrap();
    let layout = text_cfg
        .input
        .as_ref()
        .expect("detector.toml carries [input]");
    assert_eq!(layout.format, tauwatch::settings::LogFormat::Custom);
    assert_eq!(layout.angle_unit, Some(tauwatch::log::AngleUnit::Deg));
    let (a, b) = (
        &cfg.supervisor.lpob_thresholds,
        &text_cfg.supervisor.lpob_thresholds,
    );
    for (x, y) in a
        .rest
        .iter()
        .chain(&a.moving)
        .zip(b.rest.iter().chain(&b.moving))
    {
        assert!(
            x.is_finite() && y.is_finite() && (x - y).abs() <= 1e-3 * x.abs(),
            "N1 {x} by the CSV route, {y} by the text route"
        );
    }
    let mut text_score = Score::default();
    let text_episodes = observe("txt", &text_detector, &mut text_score);
    assert_eq!(text_episodes.len(), csv_episodes.len());
    for (x, y) in csv_episodes.iter().zip(&text_episodes) {
        assert_eq!((x.kind, x.link), (y.kind, y.link));
        assert!((x.t_detect - y.t_detect).abs() < 1e-9, "{x} / {y}");
    }
}
