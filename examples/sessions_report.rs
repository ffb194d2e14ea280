//! Replays session folders as a user would (friction from the sweeps, thresholds from
//! `calib_free` + labeled `calib_push`, then the test logs) and prints the per-condition table of
//! the detection goals. Usage: `cargo run --release --example sessions_report -- DIR…`
//! (each DIR one session, e.g. `../shared/scenarios/sessions/clean`).
#[path = "../tests/common/pipeline.rs"]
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
        // FRICTION_FROM_MOTION: ignore the sweeps; NO_FRICTION_ID: no identification either.
        let options = pipeline::SessionOptions {
            use_sweeps: std::env::var("FRICTION_FROM_MOTION").is_err(),
            identify_friction: std::env::var("NO_FRICTION_ID").is_err(),
            identify_torque_gain: std::env::var("TORQUE_GAIN_ID").is_ok(),
            identify_torque_delay: std::env::var("TORQUE_DELAY_ID").is_ok(),
            identify_payload: std::env::var("PAYLOAD_ID").is_ok(),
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
            if let Some(g) = &r.gravity {
                println!(
                    "inertial fit: {} rows, rms {:.3} -> {:.3} N·m, dm {:.3?} kept {:?}",
                    g.rows, g.rms_before, g.rms_after, g.delta_mass, g.kept_urdf
                );
            }
            let c = &r.calibration;
            println!(
                "N1 rest {:.3?}\nN1 move {:.3?}\nN2 rest {:.3?}\nN2 move {:.3?}",
                c.lpob.rest, c.lpob.moving, c.impact.rest, c.impact.moving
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
            for p in &r.score.problems {
                println!("  ! {p}");
            }
        }
        rows.push(r.score.row(&name));
        total.merge(&r.score);
    }
    println!("{}", scoring::TABLE_HEADER);
    for r in rows {
        println!("{r}");
    }
    println!("{}", total.row("all"));
}
