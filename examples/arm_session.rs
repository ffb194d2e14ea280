//! Writes a rehearsal session for any 6-joint arm's URDF, as an engineer records one: seven
//! collision-free calibration moves (`calib_0.csv` … `calib_6.csv`, 5 s each) and nine test logs
//! (`test_00.csv` … `test_08.csv`, 7 s each) with a push (45 N, 1.3 s) and an impact (260 N,
//! 15 ms) on links 2–6 during and after a move between poses off the calibration tour, each
//! with its truth (`test_XX.json`, read by `tools/rehearsal/score.py`). The arm is simulated
//! from PLANT.urdf under its own controller with the scenarios' noise and `FRICTION` N·m of
//! Coulomb (and N·m·s/rad of viscous) friction on joints 1–3, 0.3 × that on the wrist.
//! `tools/rehearsal/controller_logs.py` then rewrites the logs as a real controller's.
//!
//! `FRICTION=8 cargo run --release --example arm_session -- PLANT.urdf OUT_DIR`
#[path = "../tests/common/free_motion.rs"]
#[allow(dead_code)]
mod free_motion;

use free_motion::{write_csv, TOUR};
use nalgebra::SVector;
use robots::model::urdf::read_urdf_file;
use robots::simulation::PointToPoint;
use robots::SerialChain;
use tauwatch::scenarios::{simulate, Force, Noise, SimSettings};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [plant, out] = args.as_slice() else {
        panic!("usage: arm_session PLANT.urdf OUT_DIR");
    };
    let spec =
        read_urdf_file(std::path::Path::new(plant)).unwrap_or_else(|e| panic!("{plant}: {e}"));
    let plant: SerialChain<f64, 6> =
        SerialChain::from_spec(&spec).unwrap_or_else(|e| panic!("{e}"));
    let out = std::path::PathBuf::from(out);
    std::fs::create_dir_all(&out).unwrap();
    let friction = std::env::var("FRICTION").map_or(0.0, |v| v.parse().expect("FRICTION=N·m"));
    let settings = SimSettings {
        friction,
        mismatch: 0.0,
        ..SimSettings::default()
    };
    let mut rng = Noise::new(21);
    let motion = |from: [f64; 6], to: [f64; 6], duration: f64| PointToPoint {
        from: SVector::from(from),
        to: SVector::from(to),
        start: 0.5,
        duration,
    };
    for (k, w) in TOUR.windows(2).enumerate() {
        let r = simulate(
            &plant,
            &plant,
            motion(w[0], w[1], 3.5),
            &[],
            5.0,
            &settings,
            &mut rng,
        )
        .unwrap();
        write_csv(&out.join(format!("calib_{k}.csv")), &r.log);
    }
    let dirs = [[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    for k in 0..9 {
        let (a, b) = (TOUR[k % 8], TOUR[(k + 3) % 8]);
        let from: [f64; 6] =
            core::array::from_fn(|j| 0.5 * (a[j] + b[j]) + 0.15 * ((k + j) % 3) as f64 - 0.15);
        let to = TOUR[(k + 5) % 8];
        let (first, second) = (2 + k % 5, 2 + (k + 2) % 5);
        // A force along a joint's axis through it loads nothing: the first direction that
        // loads every event's joints by 3 N·m or more is kept.
        let mut run = None;
        for t in 0..dirs.len() {
            let (d1, d2) = (dirs[(k + t) % 3], dirs[(k + t + 1) % 3]);
            let forces = if k % 2 == 0 {
                [
                    Force::push(first, 1.0, 1.3, 45.0, 0.08, d1),
                    Force::impact(second, 5.0, 0.015, 260.0, 0.08, d2),
                ]
            } else {
                [
                    Force::impact(first, 2.0, 0.015, 260.0, 0.08, d1),
                    Force::push(second, 4.6, 1.3, 45.0, 0.08, d2),
                ]
            };
            let r = simulate(
                &plant,
                &plant,
                motion(from, to, 3.0),
                &forces,
                7.0,
                &settings,
                &mut rng,
            )
            .unwrap();
            let weakest = r
                .truth
                .iter()
                .map(|e| e.peak_tau.iter().copied().fold(0.0, f64::max))
                .fold(f64::INFINITY, f64::min);
            if weakest >= 3.0 || t + 1 == dirs.len() {
                run = Some(r);
                break;
            }
        }
        let r = run.expect("at least one run");
        write_csv(&out.join(format!("test_{k:02}.csv")), &r.log);
        let events: Vec<serde_json::Value> = r
            .truth
            .iter()
            .map(|e| {
                serde_json::json!({
                    "kind": e.kind.name(),
                    "link": e.link,
                    "t_start": e.t_start,
                    "t_end": e.t_end,
                    "peak_abs_tau_ext_Nm": e.peak_tau,
                })
            })
            .collect();
        let text = serde_json::to_string_pretty(&serde_json::json!({ "events": events })).unwrap();
        std::fs::write(out.join(format!("test_{k:02}.json")), text).unwrap();
    }
    println!("wrote {}", out.display());
}
