//! Steps 100 000 samples of a UR5 detector (no friction, 1 kHz, thresholds out of reach) one
//! way, for an instruction count that does not depend on the machine's load:
//!
//! ```sh
//! cargo build --release --example step_cost
//! for m in setup monitor session session-delayed monitor-block session-block; do
//!   valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/step_cost $m 2>&1 | grep refs
//! done
//! ```
//!
//! `setup` builds everything and steps nothing: subtract it, divide by 100 000, and the rest
//! is one sample's cost through `Monitor::step` (`monitor`), `Session::step` (`session`; with
//! a 5 ms torque delay, `session-delayed`), and blocks of 256 through `Monitor::step_block` and
//! `Session::step_block`.

use std::hint::black_box;

use nalgebra::SVector;
use tauwatch::detector::Detector;
use tauwatch::log::{ColumnMap, Sample};
use tauwatch::report::Each;
use tauwatch::settings::{Arm, BuiltinArm};

const SAMPLES: usize = 100_000;

fn detector(delay: f64) -> Detector {
    let mut map = ColumnMap::<6>::csv();
    map.torque_delay = delay;
    Detector::uncalibrated(Arm::builtin(BuiltinArm::Ur5), 1e9, 1e9, None, map)
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "setup".into());
    // A slow motion with the torque a rough model would need: every sample distinct.
    let samples: Vec<Sample<6>> = (0..SAMPLES)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let q = SVector::<f64, 6>::from_fn(|j, _| 0.3 * (t * (0.5 + 0.1 * j as f64)).sin());
            let qd = SVector::<f64, 6>::from_fn(|j, _| {
                0.3 * (0.5 + 0.1 * j as f64) * (t * (0.5 + 0.1 * j as f64)).cos()
            });
            let tau = SVector::<f64, 6>::from_fn(|j, _| {
                10.0 * q[j] + [0.0, -40.0, -12.0, 0.0, 0.0, 0.0][j]
            });
            Sample::new(t, q, qd, tau)
        })
        .collect();
    let mut sink = Each(|_: &Sample<6>, o: &_| {
        black_box(o);
    });
    match mode.as_str() {
        "setup" => {
            black_box((
                detector(0.0).session(1e-3).unwrap(),
                detector(0.0).monitor(1e-3).unwrap(),
            ));
        }
        "monitor" => {
            let mut m = detector(0.0).monitor(1e-3).unwrap();
            for s in &samples {
                black_box(m.step(&s.q, &s.qd, &s.tau));
            }
        }
        "session" | "session-delayed" => {
            let delay = if mode == "session" { 0.0 } else { 5e-3 };
            let mut s = detector(delay).session(1e-3).unwrap();
            for x in &samples {
                s.step(x, &mut sink).unwrap();
            }
        }
        "monitor-block" => {
            let mut m = detector(0.0).monitor(1e-3).unwrap();
            for b in samples.chunks(256) {
                m.step_block(b, |_, o| {
                    black_box(o);
                });
            }
        }
        "session-block" => {
            let mut s = detector(0.0).session(1e-3).unwrap();
            for b in samples.chunks(256) {
                s.step_block(b, &mut sink).unwrap();
            }
        }
        other => panic!("unknown mode {other}"),
    }
}
