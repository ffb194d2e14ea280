//! The one runtime's cost over the monitor it owns: `Session::step` (a live sample: its time
//! admitted, its channels corrected, the torque delay's ring, one monitor step) and
//! `Session::step_block` over 256 samples, against the same detector's monitor stepped
//! directly (`monitor_step_f64`: `step(q, q̇, τ)`; `monitor_step_block_256_f64`), in the same
//! process, so the session's overhead is a ratio. The UR5 without friction at 1 kHz, thresholds
//! out of reach (no episode), 1024 distinct states cycled on an increasing clock.
#![allow(missing_docs)] // criterion_group! generates undocumented functions

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tauwatch::detector::Detector;
use tauwatch::log::{ColumnMap, Sample};
use tauwatch::report::Each;
use tauwatch::settings::{Arm, BuiltinArm};

#[path = "support/states.rs"]
mod states;

fn detector(delay: f64) -> Detector {
    let mut map = ColumnMap::<6>::csv();
    map.torque_delay = delay;
    Detector::uncalibrated(Arm::builtin(BuiltinArm::Ur5), 1e9, 1e9, None, map)
}

fn session(c: &mut Criterion) {
    let states = states::states(1024);
    let at = |k: usize| {
        let (q, qd, tau) = states[k & 1023];
        Sample::new(k as f64 * 1e-3, q, qd, tau)
    };
    let mut m = detector(0.0).monitor(1e-3).unwrap();
    let mut i = 0usize;
    c.bench_function("monitor_step_f64", |b| {
        b.iter(|| {
            let (q, qd, tau) = &states[i & 1023];
            i += 1;
            black_box(m.step(q, qd, tau))
        })
    });
    for (name, delay) in [
        ("session_step_f64", 0.0),
        ("session_step_delayed_f64", 5e-3),
    ] {
        let mut s = detector(delay).session(1e-3).unwrap();
        let mut k = 0usize;
        c.bench_function(name, |b| {
            b.iter(|| {
                let x = at(k);
                k += 1;
                s.step(
                    &x,
                    &mut Each(|_: &Sample<6>, o: &_| {
                        black_box(o);
                    }),
                )
                .unwrap()
            })
        });
    }
    let block: Vec<Sample<6>> = (0..1 << 16).map(at).collect();
    let d = detector(0.0);
    let mut m = d.monitor(1e-3).unwrap();
    let mut j = 0usize;
    c.bench_function("monitor_step_block_256_f64", |b| {
        b.iter(|| {
            let k = (j % 256) * 256;
            // As the session below: a new monitor at each lap.
            if k == 0 && j > 0 {
                m = d.monitor(1e-3).unwrap();
            }
            j += 1;
            m.step_block(&block[k..k + 256], |_, o| {
                black_box(o);
            })
        })
    });
    let mut s = d.session(1e-3).unwrap();
    let mut j = 0usize;
    c.bench_function("session_step_block_256_f64", |b| {
        b.iter(|| {
            let k = (j % 256) * 256;
            // A new session at each lap of the 65 536 samples (their clock starts again): one
            // in 256 calls.
            if k == 0 && j > 0 {
                s = d.session(1e-3).unwrap();
            }
            j += 1;
            s.step_block(
                &block[k..k + 256],
                &mut Each(|_: &Sample<6>, o: &_| {
                    black_box(o);
                }),
            )
            .unwrap()
        })
    });
}

criterion_group!(benches, session);
criterion_main!(benches);
