//! One full monitor step for the UR5 — dynamics (one fused evaluation), the paper's friction
//! model, LPOB, BPOB, the impact band, sample checks, joint states and the episode supervisor —
//! in f64 and f32, and, in the same process, the baseline it is measured against: the fused
//! dynamics evaluation alone (`observer_terms_f64`), so the decision layer's cost is a ratio.
//! The `_x4` entries are the same through the batch paths a log replay takes: the terms of
//! four samples at once in SIMD lanes, and `step_block` over 256 samples (time per call).
#![allow(missing_docs)] // criterion_group! generates undocumented functions

use criterion::{criterion_group, criterion_main, Criterion};
use filters::paper::paper_monitor;
use nalgebra::SVector;
use observer_core::{ObserverOptions, Scalar, SupervisorOptions};
use robots::dynamics::rest_torque_spread::RestTorqueSpread;
use robots::model::friction::PaperFriction;
use robots::{model::builtin, ChainDynamics};
use std::hint::black_box;

#[path = "support/states.rs"]
mod states;

fn monitor<T: Scalar>(c: &mut Criterion, name: &str) {
    let states: Vec<_> = states::states(1024)
        .into_iter()
        .map(|(q, qd, tau)| (q.map(T::of_f64), qd.map(T::of_f64), tau.map(T::of_f64)))
        .collect();
    let sup = SupervisorOptions::new(
        SVector::repeat(T::of_f64(1e9)),
        SVector::repeat(T::of_f64(1e9)),
    );
    let mut m = paper_monitor(
        ChainDynamics::new(builtin::UR5.cast::<T>()),
        PaperFriction::<T, 6>::table1(),
        ObserverOptions::new(T::of_f64(1e-3)),
        sup,
    )
    .unwrap();
    let mut i = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            let (q, qd, tau) = &states[i & 1023];
            i += 1;
            black_box(m.step(q, qd, tau))
        })
    });
}

/// The paper's monitor of the UR5 at 1 kHz with Table 1's friction (what the block entries run).
fn ur5_monitor(
    sup: SupervisorOptions<f64, 6>,
) -> filters::paper::PaperMonitor<f64, ChainDynamics<f64, 6>, PaperFriction<f64, 6>, 6> {
    paper_monitor(
        ChainDynamics::new(builtin::UR5),
        PaperFriction::<f64, 6>::table1(),
        ObserverOptions::new(1e-3),
        sup,
    )
    .unwrap()
}

/// The states as a log at 1 kHz.
fn samples(
    states: &[(SVector<f64, 6>, SVector<f64, 6>, SVector<f64, 6>)],
) -> Vec<observer_core::Sample<f64, 6>> {
    states
        .iter()
        .enumerate()
        .map(|(k, (q, qd, tau))| observer_core::Sample::new(k as f64 * 1e-3, *q, *qd, *tau))
        .collect()
}

/// `step_block` over 256 of `samples` per call, cycling through 4 blocks.
fn block_entry(
    c: &mut Criterion,
    name: &str,
    m: &mut filters::paper::PaperMonitor<f64, ChainDynamics<f64, 6>, PaperFriction<f64, 6>, 6>,
    samples: &[observer_core::Sample<f64, 6>],
) {
    let mut j = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            let k = (j & 3) * 256;
            j += 1;
            m.step_block(&samples[k..k + 256], |_, o| {
                black_box(o);
            })
        })
    });
}

fn terms(c: &mut Criterion) {
    use observer_core::ObserverDynamics;
    let states = states::states(1024);
    let mut d = ChainDynamics::new(builtin::UR5);
    let mut i = 0usize;
    c.bench_function("observer_terms_f64", |b| {
        b.iter(|| {
            let (q, qd, _) = &states[i & 1023];
            i += 1;
            black_box(d.observer_terms(q, qd))
        })
    });
}

fn batches(c: &mut Criterion) {
    use observer_core::ObserverDynamics;
    let states = states::states(1024);
    let mut d = ChainDynamics::new(builtin::UR5);
    let q: Vec<[SVector<f64, 6>; 4]> = states
        .chunks_exact(4)
        .map(|c| core::array::from_fn(|l| c[l].0))
        .collect();
    let qd: Vec<[SVector<f64, 6>; 4]> = states
        .chunks_exact(4)
        .map(|c| core::array::from_fn(|l| c[l].1))
        .collect();
    let mut i = 0usize;
    c.bench_function("observer_terms_f64_x4", |b| {
        b.iter(|| {
            let k = i & 255;
            i += 1;
            black_box(d.observer_terms_batch(&q[k], &qd[k]))
        })
    });
    let sup = SupervisorOptions::new(SVector::repeat(1e9), SVector::repeat(1e9));
    let mut m = ur5_monitor(sup);
    let samples = samples(&states);
    block_entry(
        c,
        "lpob_bpob_supervisor_step_block_256_f64",
        &mut m,
        &samples,
    );
    // The same with thresholds that grow with the arm's state (observer_core::envelope).
    let mut sup = SupervisorOptions::new(SVector::repeat(1e9), SVector::repeat(1e9));
    sup.lpob_envelope.speed = SVector::repeat(0.1);
    sup.lpob_envelope.dynamic = SVector::repeat(0.1);
    sup.lpob_envelope.change = SVector::repeat(0.1);
    sup.lpob_envelope.gravity = SVector::repeat(0.01);
    let mut m = ur5_monitor(sup);
    block_entry(
        c,
        "lpob_bpob_supervisor_envelope_step_block_256_f64",
        &mut m,
        &samples,
    );
}

/// `step_block` as above with the stuck-channel check a calibration sets (`[stuck]`: each run of
/// repeats counted, positions and velocities predicted where they repeat). The states
/// change every sample, so this is the check's cost on a sample that needs no repair.
fn stuck_check(c: &mut Criterion) {
    let states = states::states(1024);
    let samples = samples(&states);
    let sup = SupervisorOptions::new(SVector::repeat(1e9), SVector::repeat(1e9));
    let limits = observer_core::SampleLimits::default().with_stuck(observer_core::StuckLimits {
        position: [8; 6],
        velocity: [8; 6],
        torque: [8; 6],
    });
    let mut m = ur5_monitor(sup).with_sample_limits(limits).unwrap();
    block_entry(
        c,
        "lpob_bpob_supervisor_stuck_check_step_block_256_f64",
        &mut m,
        &samples,
    );
}

/// One step with N1's envelope in the arm's state, without and with the rest torque's spread
/// (`robots::identify::gravity_spread`): the states are 1024 independent poses, so every step takes σ
/// anew (its worst case; a real motion moves under 0.01 rad per step and reuses it).
fn spread(c: &mut Criterion) {
    let states = states::states(1024);
    let mut sup = SupervisorOptions::new(SVector::repeat(1e9), SVector::repeat(1e9));
    sup.lpob_envelope.gravity = SVector::repeat(1e-3);
    let p = 30;
    let a = nalgebra::DMatrix::from_fn(p, 12, |r, c| ((r * 7 + c * 3) % 11) as f64 * 0.01 - 0.04);
    let cov = &a * a.transpose();
    let s = RestTorqueSpread::from_covariance(&builtin::UR5, &cov).unwrap();
    for (name, with) in [
        ("lpob_bpob_supervisor_envelope_step_f64", false),
        ("lpob_bpob_supervisor_envelope_spread_step_f64", true),
    ] {
        let dynamics = if with {
            sup.lpob_envelope.spread = SVector::repeat(4.0);
            ChainDynamics::new(builtin::UR5).with_rest_spread(s)
        } else {
            ChainDynamics::new(builtin::UR5)
        };
        let mut m = paper_monitor(
            dynamics,
            PaperFriction::<f64, 6>::table1(),
            ObserverOptions::new(1e-3),
            sup,
        )
        .unwrap();
        let mut i = 0usize;
        c.bench_function(name, |b| {
            b.iter(|| {
                let (q, qd, tau) = &states[i & 1023];
                i += 1;
                black_box(m.step(q, qd, tau))
            })
        });
    }
}

fn monitors(c: &mut Criterion) {
    terms(c);
    spread(c);
    batches(c);
    stuck_check(c);
    monitor::<f64>(c, "lpob_bpob_supervisor_step_f64");
    monitor::<f32>(c, "lpob_bpob_supervisor_step_f32");
}

criterion_group!(benches, monitors);
criterion_main!(benches);
