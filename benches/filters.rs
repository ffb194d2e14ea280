//! Issue 2 benchmark: one step of a 6-channel filter bank for orders 1, 2 and 4, f64 and f32.
#![allow(missing_docs)] // criterion_group! generates undocumented functions

use criterion::{criterion_group, criterion_main, Criterion};
use filters::{BandPass2, ButterworthBandPass4, LowPass1};
use nalgebra::SVector;
use observer_core::{ChannelFilter, Discretization, FilterBank, Scalar, TransferFunction};
use std::hint::black_box;

fn bank<T: Scalar, const O: usize>(c: &mut Criterion, name: &str, f: &impl TransferFunction<T, O>) {
    let d = f
        .state_space()
        .discretize(T::of_f64(1e-3), Discretization::FirstOrderHold)
        .unwrap();
    let mut bank = FilterBank::<T, O, 6>::new(d);
    let inputs: Vec<SVector<T, 6>> = (0..1024)
        .map(|k| SVector::from_fn(|i, _| T::of_f64(((k * 7 + i) as f64 * 0.01).sin())))
        .collect();
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k += 1;
            black_box(bank.step(&inputs[k & 1023]))
        })
    });
}

fn filter_banks(c: &mut Criterion) {
    let dt = 1e-3;
    bank::<f64, 1>(
        c,
        "bank6_order1_f64",
        &LowPass1::from_cutoff_hz(19.5, dt).unwrap(),
    );
    bank::<f32, 1>(
        c,
        "bank6_order1_f32",
        &LowPass1::from_cutoff_hz(19.5, dt).unwrap(),
    );
    bank::<f64, 2>(
        c,
        "bank6_order2_f64",
        &BandPass2::from_band_hz(4.6, 19.5, dt).unwrap(),
    );
    bank::<f32, 2>(
        c,
        "bank6_order2_f32",
        &BandPass2::from_band_hz(4.6, 19.5, dt).unwrap(),
    );
    bank::<f64, 4>(
        c,
        "bank6_order4_f64",
        &ButterworthBandPass4::from_band_hz(4.6, 19.5, dt).unwrap(),
    );
    bank::<f32, 4>(
        c,
        "bank6_order4_f32",
        &ButterworthBandPass4::from_band_hz(4.6, 19.5, dt).unwrap(),
    );
}

criterion_group!(benches, filter_banks);
criterion_main!(benches);
