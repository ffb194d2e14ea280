//! Replays session folders as a user would (friction from the sweeps, the calibration operation
//! on `calib_free` + labeled `calib_push`, the detector it writes, then the test logs) and
//! prints the per-condition table of the detection goals. Usage: `cargo run --release --example
//! sessions_report -- DIR…` (each DIR one session, e.g. `../shared/scenarios/sessions/clean`);
//! `VERBOSE=1` adds the calibration's report, the thresholds and every episode.
#[path = "../tests/common/session_run.rs"]
mod pipeline;
use tauwatch::scoring;

use std::path::Path;

fn main() {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    let mut total = scoring::Score::default();
    let mut rows = Vec::new();
    let verbose = std::env::var("VERBOSE").is_ok();
    for d in &dirs {
        let dir = Path::new(d);
        // Every test log of the session (4 in `sessions/`, 8 in `reallike/`), in order.
        let mut tests: Vec<String> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{d}: {e}"))
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.starts_with("test_") && !n.contains(".truth.") && n.contains(".csv"))
            .map(|n| n.split('.').next().unwrap_or_default().to_string())
            .collect();
        tests.sort();
        tests.dedup();
        if std::env::var("WITH_CALIB").is_ok() {
            tests.insert(0, "calib_push".into());
        }
        let names: Vec<&str> = tests.iter().map(String::as_str).collect();
        // FRICTION_FROM_MOTION: ignore the sweeps; NO_FRICTION_ID: no identification either;
        // SENSOR=d,T: every log's torque through a sensor d s late and T s smoothed first;
        // COLLISION_FREE: no labels, the pushes cut out of calib_push.
        let options = pipeline::SessionOptions {
            use_sweeps: std::env::var("FRICTION_FROM_MOTION").is_err(),
            identify_friction: std::env::var("NO_FRICTION_ID").is_err(),
            identify_torque_gain: std::env::var("TORQUE_GAIN_ID").is_ok(),
            identify_torque_delay: std::env::var("TORQUE_DELAY_ID").is_ok(),
            identify_payload: std::env::var("PAYLOAD_ID").is_ok(),
            identify_armature: std::env::var("ARMATURE_ID").is_ok(),
            collision_free_only: std::env::var("COLLISION_FREE").is_ok(),
            sensor: std::env::var("SENSOR").ok().map(|v| {
                let x: Vec<f64> = v
                    .split(',')
                    .map(|p| p.trim().parse().expect("SENSOR=delay_s,time_constant_s"))
                    .collect();
                assert_eq!(x.len(), 2, "SENSOR=delay_s,time_constant_s");
                (x[0], x[1])
            }),
        };
        let r = pipeline::run_session_with(dir, &names, options);
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        if verbose {
            println!("== {name}");
            if let Some((c, v)) = r.friction {
                println!("friction Fc {c:.4?}\n         Fv {v:.4?}");
            }
            if let Some(d) = r.torque_delay {
                println!(
                    "torque delay {:.0} ms, low-pass {:.0} ms",
                    1e3 * d,
                    1e3 * r.torque_lowpass
                );
            }
            if let Some(k) = &r.torque_gain {
                println!("torque gain {:.3?}", k.as_slice());
            }
            println!("{}", r.report);
            let c = &r.supervisor;
            println!(
                "N1 rest {:.3?}\nN1 move {:.3?}\nN2 rest {:.3?}\nN2 move {:.3?}",
                c.lpob_thresholds.rest,
                c.lpob_thresholds.moving,
                c.impact_thresholds.rest,
                c.impact_thresholds.moving
            );
            let e = &c.lpob_envelope;
            println!(
                "N1 per rad/s {:.3?}\nN1 per N·m dynamic {:.3?}\nN1 per N·m change {:.3?}\nN1 per N·m gravity {:.4?}",
                e.speed, e.dynamic, e.change, e.gravity
            );
            for (log, eps) in &r.episodes {
                for e in eps {
                    println!("  {log}: {e}");
                }
            }
            for (log, ratio, joint, t) in &r.margins {
                println!("  {log}: away from events, |LPOB| / N1 peaks at {ratio:.2} (joint {joint}, {t:.3} s)");
            }
            for p in &r.score.problems {
                println!("  ! {p}");
            }
        }
        hidden_report(dir, &r);
        rows.push(r.score.row(&name));
        total.merge(&r.score);
    }
    println!("{}", scoring::TABLE_HEADER);
    for r in rows {
        println!("{r}");
    }
    println!("{}", total.row("all"));
}

/// For a session whose simulated joints carry friction (`session.json` `plant.friction`), shows
/// from the truth why each missed event was missed. A joint held by static friction (|q̇| below
/// the detector's standstill speed) takes up any torque up to its Coulomb value, so the motor current sees only the
/// part of the true τ_ext beyond it; a moving joint's current sees all of it. That visible
/// torque, through the LPOB's own low-pass (19.5 Hz, exact for a torque held over each row),
/// is the largest residual a perfect model would give; it is compared with the joint's N1 for
/// its state (the constant part: the envelope only adds to it). Below N1 on every joint, the
/// force was hidden.
fn hidden_report(dir: &Path, r: &pipeline::SessionResult) {
    let Ok(text) = std::fs::read_to_string(dir.join("session.json")) else {
        return;
    };
    let Ok(meta) = serde_json::from_str::<serde_json::Value>(&text) else {
        return;
    };
    let Some(coulomb) = meta["plant"]["friction"]["coulomb_Nm"].as_array() else {
        return;
    };
    let coulomb: Vec<f64> = coulomb.iter().filter_map(|v| v.as_f64()).collect();
    if coulomb.len() != 6 {
        return;
    }
    let held = observer_core::JointStateOptions::<f64>::default().standstill_speed;
    let n1 = &r.supervisor.lpob_thresholds;
    let (rest, moving) = (n1.rest, n1.moving);
    for (log, t) in &r.score.missed {
        let samples = tauwatch::log::read_log::<6>(&pipeline::log_path(dir, log))
            .unwrap_or_else(|e| panic!("{log}: {e}"));
        let truth = read_truth_torques(&dir.join(format!("{log}.truth.csv.gz")));
        let dt = samples[1].t - samples[0].t;
        let a = (-2.0 * std::f64::consts::PI * filters::paper::LPOB_CUTOFF_HZ * dt).exp();
        let mut ideal = [0.0f64; 6];
        // Per joint: the largest |ideal LPOB| / N1; whether the joint was held at the largest
        // |τ_ext|, and that torque.
        let mut worst = [(0.0f64, false, 0.0f64); 6];
        for (s, (tt, ext)) in samples.iter().zip(&truth) {
            if (s.t - tt).abs() > 1e-6 || *tt > t.t_end + 0.05 {
                continue;
            }
            for j in 0..6 {
                let stuck = s.qd[j].abs() < held;
                let visible = if stuck {
                    ext[j].signum() * (ext[j].abs() - coulomb[j]).max(0.0)
                } else {
                    ext[j]
                };
                ideal[j] = a * ideal[j] + (1.0 - a) * visible;
                let n1 = if stuck { rest[j] } else { moving[j] };
                let ratio = ideal[j].abs() / n1;
                if *tt >= t.t_start {
                    worst[j].0 = worst[j].0.max(ratio);
                    if ext[j].abs() > worst[j].2 {
                        (worst[j].1, worst[j].2) = (stuck, ext[j].abs());
                    }
                }
            }
        }
        let hidden = worst.iter().all(|w| w.0 < 1.0);
        let by_friction = hidden && worst.iter().any(|w| w.1 && w.2 >= 1.0);
        println!(
            "missed: {log} {} on link {} at {:.2} s: {}",
            t.kind.name(),
            t.link,
            t.t_start,
            match (hidden, by_friction) {
                (true, true) => "hidden (static friction takes up the force on the joints it loads; the rest stays below N1)",
                (true, false) => "below N1 on every joint even with a perfect model (not friction: the force's own size)",
                _ => "NOT hidden: a perfect model's residual crosses N1",
            }
        );
        for (j, w) in worst.iter().enumerate() {
            if w.2 >= 0.5 {
                println!(
                    "    joint {}: |τ_ext| up to {:.2} N·m, {} there (Coulomb {:.2}); a perfect model's LPOB reaches {:.2} × N1",
                    j + 1,
                    w.2,
                    if w.1 { "held" } else { "moving" },
                    coulomb[j],
                    w.0
                );
            }
        }
    }
}

/// The truth CSV's `t, tau_ext1..6` rows.
fn read_truth_torques(path: &Path) -> Vec<(f64, [f64; 6])> {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = csv::Reader::from_reader(flate2::read::GzDecoder::new(file));
    reader
        .records()
        .map(|r| {
            let r = r.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let v = |i: usize| r[i].trim().parse::<f64>().unwrap_or(f64::NAN);
            (v(0), core::array::from_fn(|j| v(j + 1)))
        })
        .collect()
}
