//! Log-replay throughput (the log-tools issue): samples per second for the observer alone
//! (LPOB + BPOB + impact band + supervisor on in-memory samples, in blocks through
//! `step_block` as a replay runs them, and one per `step` call), for CSV parsing alone
//! (`tauwatch::log::LogReader`), and end to end from a CSV file, on one core and on every core
//! (one log per thread), with the peak resident memory, on a generated 6-joint, 1 kHz log.
//!
//! `cargo bench --bench throughput` replays a 10-minute log; `TAUWATCH_BENCH_SECONDS=3600`
//! gives the 1-hour log of the issue. The log is a UR5 following slow sinusoids with the torque
//! its model needs plus noise, written once to a temporary folder.

use std::io::Write;
use std::time::Instant;

use nalgebra::SVector;
use observer_core::{Inertia, ObserverDynamics, SupervisorOptions};
use robots::{model::builtin, ChainDynamics};
use tauwatch::log::ReadAhead;
use tauwatch::log::{ColumnMap, LogReader, Sample};
use tauwatch::prelude::Monitor;
use tauwatch::workflow::{no_friction, CalibrationSetup};

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .map(|v| v.parse::<f64>().unwrap_or(0.0))
            })
        })
        .unwrap_or(f64::NAN)
        / 1024.0
}

fn generate(path: &std::path::Path, seconds: f64) -> usize {
    let dt = 1e-3;
    let n = (seconds / dt) as usize;
    let mut d = ChainDynamics::new(builtin::UR5);
    let f = std::fs::File::create(path).unwrap();
    let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
    writeln!(
        w,
        "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6"
    )
    .unwrap();
    let mut seed = 0x1234_5678_9abc_def1u64;
    let mut noise = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2
    };
    for k in 0..n {
        let t = k as f64 * dt;
        let q = SVector::<f64, 6>::from_fn(|i, _| {
            0.5 * (0.3 * t + i as f64).sin() - 1.0 * (i == 1) as u8 as f64
        });
        let qd = SVector::<f64, 6>::from_fn(|i, _| 0.15 * (0.3 * t + i as f64).cos());
        let qdd = SVector::<f64, 6>::from_fn(|i, _| -0.045 * (0.3 * t + i as f64).sin());
        let terms = d.observer_terms(&q, &qd);
        let m = d.mass_matrix(&q);
        // τ = M q̈ + C q̇ + G with C q̇ ≈ Ṗ − M q̈ − ... : the observer's own H keeps the residual
        // small; exactness does not matter for throughput.
        let tau = m * qdd + terms.gravity;
        write!(w, "{:.3}", t).unwrap();
        for v in q.iter() {
            write!(w, ",{v:.6}").unwrap();
        }
        for v in qd.iter() {
            write!(w, ",{v:.5}").unwrap();
        }
        for v in tau.iter() {
            write!(w, ",{:.3}", v + noise()).unwrap();
        }
        writeln!(w).unwrap();
    }
    w.flush().unwrap();
    n
}

fn monitor() -> Monitor<6> {
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), 1e-3);
    setup
        .monitor(SupervisorOptions::new(
            SVector::repeat(5.0),
            SVector::repeat(2.0),
        ))
        .unwrap()
}

fn end_to_end(path: &std::path::Path, read_ahead: bool) -> usize {
    let mut m = monitor();
    let mut n = 0;
    let mut episodes = 0;
    let reader = LogReader::<6>::open(path, &ColumnMap::csv()).unwrap();
    // As `tauwatch observe`: blocks through `step_block`, of 256 samples from the plain
    // reader, the reader thread's own blocks when read ahead.
    let mut step = |m: &mut Monitor<6>, block: &[Sample<6>]| {
        m.step_block(block, |_, o| {
            episodes += usize::from(o.closed.is_some());
        });
    };
    if read_ahead {
        let mut ahead = ReadAhead::new(reader);
        while let Some(b) = ahead.next_block() {
            let b = b.unwrap();
            n += b.len();
            step(&mut m, b);
        }
    } else {
        let mut block = Vec::with_capacity(256);
        for s in reader {
            block.push(s.unwrap());
            n += 1;
            if block.len() == 256 {
                step(&mut m, &block);
                block.clear();
            }
        }
        step(&mut m, &block);
    }
    std::hint::black_box(episodes);
    n
}

fn main() {
    let seconds: f64 = std::env::var("TAUWATCH_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600.0);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("generated.csv");
    let t = Instant::now();
    let n = generate(&path, seconds);
    let bytes = std::fs::metadata(&path).unwrap().len() as f64;
    println!(
        "generated {seconds} s at 1 kHz: {n} samples, {:.0} MB, in {:.1} s",
        bytes / 1e6,
        t.elapsed().as_secs_f64()
    );
    let rss0 = peak_rss_mb();

    // CSV parsing alone.
    let t = Instant::now();
    let mut parsed = 0usize;
    let mut acc = 0.0;
    for s in LogReader::<6>::open(&path, &ColumnMap::csv()).unwrap() {
        let s = s.unwrap();
        acc += s.tau[1];
        parsed += 1;
    }
    std::hint::black_box(acc);
    let parse_s = t.elapsed().as_secs_f64();
    let rss_parse = peak_rss_mb();

    // The observer alone, on in-memory samples (one minute of them, cycled): in blocks through
    // `step_block` (as a replay runs it), and one sample at a time through `step` (as a 1 kHz
    // control loop does).
    let chunk: Vec<Sample<6>> = LogReader::<6>::open(&path, &ColumnMap::csv())
        .unwrap()
        .take(60_000)
        .map(|s| s.unwrap())
        .collect();
    let mut m = monitor();
    let t = Instant::now();
    let mut stepped = 0usize;
    while stepped < n {
        for block in chunk.chunks(256) {
            m.step_block(block, |_, o| {
                std::hint::black_box(o);
            });
        }
        stepped += chunk.len();
    }
    let obs_s = t.elapsed().as_secs_f64();
    let mut m = monitor();
    let t = Instant::now();
    let mut single = 0usize;
    while single < n {
        for s in &chunk {
            std::hint::black_box(m.step(&s.q, &s.qd, &s.tau));
        }
        single += chunk.len();
    }
    let single_s = t.elapsed().as_secs_f64();

    // End to end, one core.
    let t = Instant::now();
    let e2e = end_to_end(&path, false);
    let e2e_s = t.elapsed().as_secs_f64();
    let rss_e2e = peak_rss_mb();

    // End to end, one log parsed ahead on a second thread (`observe` with a core to spare).
    let t = Instant::now();
    let ahead = end_to_end(&path, true);
    let ahead_s = t.elapsed().as_secs_f64();
    let rss_ahead = peak_rss_mb();

    // End to end, one log per core, in parallel.
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let t = Instant::now();
    let total: usize = std::thread::scope(|sc| {
        let hs: Vec<_> = (0..cores)
            .map(|_| sc.spawn(|| end_to_end(&path, false)))
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).sum()
    });
    let par_s = t.elapsed().as_secs_f64();

    let rate = |n: usize, s: f64| n as f64 / s / 1e6;
    println!(
        "observer alone:        {:6.2} M samples/s ({:.0} ns/sample)",
        rate(stepped, obs_s),
        obs_s / stepped as f64 * 1e9
    );
    println!(
        "observer, one sample per call: {:6.2} M samples/s ({:.0} ns/sample)",
        rate(single, single_s),
        single_s / single as f64 * 1e9
    );
    println!(
        "CSV parsing alone:     {:6.2} M samples/s ({:.0} MB/s)",
        rate(parsed, parse_s),
        bytes / parse_s / 1e6
    );
    println!(
        "end to end, 1 core:    {:6.2} M samples/s ({:.0} MB/s)",
        rate(e2e, e2e_s),
        bytes / e2e_s / 1e6
    );
    println!(
        "end to end, 1 log read ahead on a 2nd thread: {:6.2} M samples/s ({:.0} MB/s)",
        rate(ahead, ahead_s),
        bytes / ahead_s / 1e6
    );
    println!(
        "end to end, {cores} logs on {cores} cores: {:6.2} M samples/s ({:.2}× one core)",
        rate(total, par_s),
        rate(total, par_s) / rate(e2e, e2e_s)
    );
    println!("peak resident memory: {rss0:.0} MB after generating, {rss_parse:.0} MB after parsing, {rss_e2e:.0} MB after the end-to-end replay, {rss_ahead:.0} MB after the read-ahead replay");
}
