//! Issue 3 benchmarks: ns per call on the UR5 for P, Cᵀq̇, G, the fused observer terms, M
//! (CRBA), RNEA and forward dynamics, in f64 and f32, cycling over 1024 random states as the
//! Pinocchio baseline (`shared/bench/run.sh`) does. Compare at the same instruction-set level:
//! `RUSTFLAGS="-C target-cpu=native" cargo bench --bench dynamics` against `run.sh`, or plain
//! `cargo bench` against `MARCH= run.sh`.
#![allow(missing_docs)] // criterion_group! generates undocumented functions

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::SVector;
use robots::{
    dynamics::crba::crba, dynamics::observer_terms, dynamics::rnea::rnea, forward_dynamics,
    model::builtin, ChainData, SerialChain,
};
use std::hint::black_box;

#[path = "support/states.rs"]
mod states;

fn bench_scalar<T: observer_core::Scalar>(
    c: &mut Criterion,
    label: &str,
    model: SerialChain<T, 6>,
) {
    let states: Vec<(SVector<T, 6>, SVector<T, 6>, SVector<T, 6>)> = states::states(1024)
        .into_iter()
        .map(|(q, qd, tau)| (q.map(T::of_f64), qd.map(T::of_f64), tau.map(T::of_f64)))
        .collect();
    let mut data = ChainData::<T, 6>::new();
    let mut g = c.benchmark_group(format!("ur5_{label}"));
    macro_rules! case {
        ($name:expr, |$q:ident, $qd:ident, $tau:ident| $body:expr) => {{
            let mut i = 0usize;
            g.bench_function($name, |b| {
                b.iter(|| {
                    let ($q, $qd, $tau) = &states[i & 1023];
                    let _ = ($q, $qd, $tau);
                    i += 1;
                    black_box($body)
                })
            });
        }};
    }
    case!("momentum", |q, qd, tau| observer_terms::momentum(
        &model, &mut data, q, qd
    ));
    case!("coriolis_transpose", |q, qd, tau| {
        observer_terms::coriolis_transpose(&model, &mut data, q, qd)
    });
    case!("gravity", |q, qd, tau| observer_terms::gravity(
        &model, &mut data, q
    ));
    case!("observer_terms_fused", |q, qd, tau| {
        observer_terms::observer_terms(&model, &mut data, q, qd)
    });
    case!("crba", |q, qd, tau| crba(&model, &mut data, q));
    case!("rnea", |q, qd, tau| rnea(&model, &mut data, q, qd, tau));
    case!("forward_dynamics", |q, qd, tau| forward_dynamics(
        &model, &mut data, q, qd, tau
    ));
    g.finish();
}

fn dynamics(c: &mut Criterion) {
    bench_scalar(c, "f64", builtin::UR5);
    bench_scalar(c, "f32", builtin::UR5.cast::<f32>());
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
