//! The hot paths allocate nothing: a counting global allocator must see zero allocations made
//! by the measuring thread across thousands of steps (the harness's own threads may allocate at
//! any time, so only the thread inside `count` is counted).
#![allow(unsafe_code)] // GlobalAlloc is an unsafe trait; the impl only forwards and counts.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use filters::{BandPass2, ButterworthBandPass4, LowPass1};
use nalgebra::SVector;
use observer_core::{
    ChannelFilter, ConvolutionFilter, Discretization, FilterBank, Sample, TransferFunction,
};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

// SAFETY: forwards every call unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    let r = f();
    COUNTING.with(|c| c.set(false));
    (ALLOCATIONS.load(Ordering::SeqCst) - before, r)
}

#[test]
fn filter_bank_step_allocates_nothing() {
    let dt = 1e-3;
    let fo = Discretization::FirstOrderHold;
    let lp = LowPass1::<f64>::from_cutoff_hz(19.5, dt).unwrap();
    let bp = BandPass2::<f32>::from_band_hz(4.6, 19.5, dt).unwrap();
    let bw = ButterworthBandPass4::<f64>::from_band_hz(4.6, 19.5, dt).unwrap();
    let mut a =
        FilterBank::<f64, 1, 6>::new(lp.derivative().state_space().discretize(dt, fo).unwrap());
    let mut b = FilterBank::<f32, 2, 6>::new(
        bp.state_space()
            .discretize(dt as f32, Discretization::FirstOrderHold)
            .unwrap(),
    );
    let mut c = FilterBank::<f64, 4, 6>::new(bw.state_space().discretize(dt, fo).unwrap());
    let (n, acc) = count(|| {
        let mut acc = 0.0;
        for k in 0..5000 {
            let u = SVector::<f64, 6>::repeat((k as f64 * 0.01).sin());
            acc += a.step(&u)[0] + c.step(&u)[5];
            acc += f64::from(b.step(&u.map(|v| v as f32))[2]);
        }
        a.reset();
        b.reset_to_steady_state(&SVector::repeat(1.0)).unwrap();
        acc
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "filter bank steps allocated {n} times");
}

#[test]
fn dynamics_and_monitor_steps_allocate_nothing() {
    use filters::paper::paper_monitor;
    use observer_core::{NoFriction, ObserverDynamics, ObserverOptions, SupervisorOptions};
    use robots::{
        dynamics::crba::crba, dynamics::rnea::rnea, forward_dynamics, model::builtin, ChainData,
        ChainDynamics,
    };
    let model = builtin::UR5;
    let mut data = ChainData::new();
    let mut dynamics = ChainDynamics::new(model);
    // The f64 monitor with thresholds that grow with the arm's state (its features' update, the
    // dynamic torque's bank and the rest torque's spread on the step path); the f32 one with
    // constant thresholds.
    let mut sup = SupervisorOptions::new(SVector::repeat(5.0), SVector::repeat(5.0));
    sup.lpob_envelope.speed = SVector::repeat(0.1);
    sup.lpob_envelope.dynamic = SVector::repeat(0.1);
    sup.lpob_envelope.change = SVector::repeat(0.1);
    sup.lpob_envelope.gravity = SVector::repeat(0.01);
    // And the rest torque's spread, taken anew as the poses below move (built before counting).
    sup.lpob_envelope.spread = SVector::repeat(4.0);
    let a = nalgebra::DMatrix::from_fn(30, 4, |r, c| ((r * 3 + c) % 5) as f64 * 0.01 - 0.02);
    let spread = robots::dynamics::rest_torque_spread::RestTorqueSpread::from_covariance(
        &model,
        &(&a * a.transpose()),
    )
    .unwrap();
    let mut monitor = paper_monitor(
        ChainDynamics::new(model).with_rest_spread(spread),
        NoFriction,
        ObserverOptions::new(1e-3),
        sup,
    )
    .unwrap();
    let mut monitor32 = paper_monitor(
        ChainDynamics::new(model.cast::<f32>()),
        robots::model::friction::PaperFriction::<f32, 6>::table1(),
        ObserverOptions::new(1e-3f32),
        SupervisorOptions::new(SVector::repeat(5.0f32), SVector::repeat(5.0f32)),
    )
    .unwrap();
    // The loop's samples below, for `step_block` (built before the counting), with
    // a 0.1 s gap after every 300 samples: the gap path too, which closes the episode then
    // in progress (the arm's motion here is no physical one, so its residual stays over N1).
    let block: Vec<Sample<f64, 6>> = (0..2000)
        .map(|k| {
            let t = k as f64 * 1e-3 + (k / 300) as f64 * 0.1;
            let mut tau = SVector::<f64, 6>::repeat(if (100..150).contains(&(k % 500)) {
                80.0
            } else {
                0.0
            });
            if k % 333 == 0 {
                tau[1] = f64::NAN;
            }
            Sample::new(
                t,
                SVector::from_fn(|i, _| (t + i as f64).sin()),
                SVector::from_fn(|i, _| (2.0 * t + i as f64).cos()),
                tau,
            )
        })
        .collect();
    let block32: Vec<Sample<f32, 6>> = block
        .iter()
        .map(|s| {
            Sample::new(
                s.t as f32,
                s.q.map(|v| v as f32),
                s.qd.map(|v| v as f32),
                s.tau.map(|v| v as f32),
            )
        })
        .collect();
    let mut block_monitor = monitor.clone();
    let mut block_monitor32 = monitor32.clone();
    let mut block_paths = (0usize, 0usize, 0usize);
    let mut paths = (0usize, 0usize, 0usize); // events, closed episodes, faults
    let (n, acc) = count(|| {
        let mut acc = 0.0;
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let q = SVector::<f64, 6>::from_fn(|i, _| (t + i as f64).sin());
            let qd = SVector::<f64, 6>::from_fn(|i, _| (2.0 * t + i as f64).cos());
            // Large torques on some samples so that the supervisor takes its event paths too.
            let mut tau = SVector::<f64, 6>::repeat(if (100..150).contains(&(k % 500)) {
                80.0
            } else {
                0.0
            });
            let tau_fd = tau;
            if k % 333 == 0 {
                tau[1] = f64::NAN; // the fault path too
            }
            acc += dynamics.observer_terms(&q, &qd).momentum[0];
            acc += crba(&model, &mut data, &q)[(1, 1)];
            acc += rnea(&model, &mut data, &q, &qd, &qd)[2];
            acc += forward_dynamics(&model, &mut data, &q, &qd, &tau_fd).unwrap()[3];
            let out = monitor.step(&q, &qd, &tau);
            acc += out.lpob[1] + out.bpob[2] + f64::from(u8::from(out.event.is_some()));
            paths.0 += usize::from(out.event.is_some());
            paths.1 += usize::from(out.closed.is_some());
            paths.2 += usize::from(out.fault.is_some());
            let out32 = monitor32.step(
                &q.map(|v| v as f32),
                &qd.map(|v| v as f32),
                &tau.map(|v| v as f32),
            );
            acc += f64::from(out32.lpob[1]);
            if k % 700 == 0 {
                monitor.reset_supervisor();
            }
        }
        // In blocks (SIMD lanes for f64, the provided one-by-one batch for f32).
        for chunk in block.chunks(300) {
            block_monitor.step_block(chunk, |_, o| {
                acc += o.lpob[1];
                block_paths.0 += usize::from(o.event.is_some());
                block_paths.1 += usize::from(o.closed.is_some());
                block_paths.2 += usize::from(o.fault.is_some());
            });
        }
        block_monitor32.step_block(&block32, |_, o| {
            acc += f64::from(o.lpob[1]);
        });
        acc
    });
    assert!(
        block_paths.0 > 0 && block_paths.1 > 0 && block_paths.2 > 0,
        "step_block: events, episodes and faults must all occur: {block_paths:?}"
    );
    assert!(acc.is_finite());
    assert!(
        paths.0 > 0 && paths.1 > 0 && paths.2 > 0,
        "events, episodes and faults must all occur: {paths:?}"
    );
    assert_eq!(
        n, 0,
        "dynamics and monitor steps (one by one and in blocks) allocated {n} times"
    );
}

/// The stuck-channel check (`[stuck]`) on the step path allocates nothing either: positions and
/// velocities frozen for 12 rows every 200 take the prediction path (from the first repeat) and
/// the stuck fault (past the limit of 8), which stops and restarts the observers.
#[test]
fn the_stuck_channel_check_allocates_nothing() {
    use filters::paper::paper_monitor;
    use observer_core::{
        FaultReason, NoFriction, ObserverOptions, SampleLimits, StuckLimits, SupervisorOptions,
    };
    let limits = SampleLimits::default().with_stuck(StuckLimits {
        position: [8; 6],
        velocity: [8; 6],
        torque: [u32::MAX; 6],
    });
    let mut monitor = paper_monitor(
        robots::ChainDynamics::new(robots::model::builtin::UR5),
        NoFriction,
        ObserverOptions::new(1e-3),
        SupervisorOptions::new(SVector::repeat(5.0), SVector::repeat(5.0)),
    )
    .unwrap()
    .with_sample_limits(limits)
    .unwrap();
    let samples: Vec<Sample<f64, 6>> = (0..2000)
        .map(|k| {
            // Frozen at the value of row k0 for rows k0+1 … k0+12.
            let k_held = if k % 200 > 100 && k % 200 <= 112 {
                k - (k % 200 - 100)
            } else {
                k
            };
            let t = k_held as f64 * 1e-3;
            Sample::new(
                k as f64 * 1e-3,
                SVector::from_fn(|i, _| (t + i as f64).sin()),
                SVector::from_fn(|i, _| (t + i as f64).cos()),
                SVector::repeat(0.0),
            )
        })
        .collect();
    let mut stuck = 0usize;
    let (n, ()) = count(|| {
        for s in &samples[..1000] {
            let o = monitor.step(&s.q, &s.qd, &s.tau);
            stuck += usize::from(o.fault.is_some_and(|f| f.reason == FaultReason::Stuck));
        }
        monitor.step_block(&samples[1000..], |_, o| {
            stuck += usize::from(o.fault.is_some_and(|f| f.reason == FaultReason::Stuck));
        });
    });
    // Rows 9–12 of each of the 10 frozen runs are past the limit of 8 repeats.
    assert_eq!(stuck, 40, "stuck faults");
    assert_eq!(n, 0, "the stuck-channel check allocated {n} times");
}
