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
        let tests = ["calib_push", "test_00", "test_01", "test_02", "test_03"];
        let r = pipeline::run_session(
            dir,
            if std::env::var("WITH_CALIB").is_ok() {
                &tests[..]
            } else {
                &tests[1..]
            },
        );
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        if verbose {
            println!("== {name}");
            if let Some((c, v)) = r.friction {
                println!("friction Fc {c:.4?}\n         Fv {v:.4?}");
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
