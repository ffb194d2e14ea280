//! The monitor and its supervisor under any sequence of input faults (issue 37: no blind
//! window). The bytes pick an external torque and the faults before it; the plant is the
//! exact UR5 model held at a pose by its motors (τ_m = G(q) − τ_ext, no motion, no noise), so
//! the residual is f * τ_ext and what must happen is known.
//!
//! Checked: a torque of 10–60 × N1 on one joint, held for 20 ms, opens an episode within
//! 10 ms of its first logged row, whatever faults come before it (NaN rows and cells,
//! saturated torques, encoder glitches, velocity spikes, bursts beyond `max_bridged`, gaps of
//! 1–255 rows), the last at its first row at the latest; and the faults alone open none.
//! `tests/blind_window.rs` checks the same on a moving arm with noise, by proptest.

use tauwatch::filters::paper::paper_monitor;
use tauwatch::observer_core::{
    NoFriction, ObserverDynamics, ObserverOptions, Sample, SampleLimits, SupervisorOptions,
};
use tauwatch::robots::{model::builtin, ChainDynamics};

type V6 = nalgebra::SVector<f64, 6>;

const DT: f64 = 1e-3;
/// Rows in a run; the torque starts at row 300 + byte.
const ROWS: usize = 800;

/// The run's rows (`None`: a row the logger lost), with or without the torque, and the
/// time of the first row that carries it.
fn rows(data: &[u8], with_torque: bool) -> Option<(Vec<Sample<f64, 6>>, f64)> {
    let (&joint, rest) = data.split_first()?;
    let (&size, rest) = rest.split_first()?;
    let (&start, faults) = rest.split_first()?;
    let joint = usize::from(joint) % 6;
    let size = (10.0 + f64::from(size % 51)) * if size >= 128 { -1.0 } else { 1.0 };
    let start = 300 + usize::from(start);
    let q = V6::from([0.3, -1.2, 1.4, -0.5, 1.2, 0.2]);
    let gravity = ChainDynamics::new(builtin::UR5)
        .observer_terms(&q, &V6::zeros())
        .gravity;
    let limits = limits();
    let mut rows: Vec<Option<Sample<f64, 6>>> = (0..ROWS)
        .map(|k| {
            let mut tau = gravity;
            if with_torque && (start..start + 20).contains(&k) {
                tau[joint] -= size;
            }
            Some(Sample::new(k as f64 * DT, q, V6::zeros(), tau))
        })
        .collect();
    let nan = V6::repeat(f64::NAN);
    for f in faults.chunks_exact(3).take(8) {
        let (kind, before, x) = (f[0] % 6, usize::from(f[1] % 100), f[2]);
        let k = start - before;
        let j = usize::from(x) % 6;
        match kind {
            0 => {
                if let Some(s) = rows[k].as_mut() {
                    (s.q, s.qd, s.tau) = (nan, nan, nan);
                }
            }
            1 => {
                if let Some(s) = rows[k].as_mut() {
                    s.tau[j] = (1.01 + f64::from(x)) * limits.max_torque[j];
                }
            }
            2 => {
                if let Some(s) = rows[k].as_mut() {
                    s.q[j] += 0.05 + f64::from(x) / 255.0;
                }
            }
            3 => {
                if let Some(s) = rows[k].as_mut() {
                    s.qd[j] = 60.0;
                }
            }
            4 => {
                let n = 2 + usize::from(x % 12);
                for s in rows[k..(k + n).min(start + 1)].iter_mut().flatten() {
                    (s.q, s.qd, s.tau) = (nan, nan, nan);
                }
            }
            _ => {
                let n = 1 + usize::from(x);
                for s in &mut rows[k.saturating_sub(n.saturating_sub(before + 1))..=k] {
                    *s = None;
                }
            }
        }
    }
    let first = rows[start..].iter().flatten().next()?.t;
    Some((rows.into_iter().flatten().collect(), first))
}

fn limits() -> SampleLimits<f64, 6> {
    SampleLimits::from_joint_limits([None; 6], [150.0, 150.0, 150.0, 28.0, 28.0, 28.0].map(Some))
}

/// The detection times of the episodes the monitor opens on `rows`.
fn detections(rows: &[Sample<f64, 6>]) -> Vec<f64> {
    let mut m = paper_monitor(
        ChainDynamics::new(builtin::UR5),
        NoFriction,
        ObserverOptions::new(DT),
        SupervisorOptions::new(V6::repeat(1.0), V6::repeat(1.0)),
    )
    .expect("the monitor builds")
    .with_sample_limits(limits())
    .expect("the limits are valid");
    let mut found = Vec::new();
    m.step_block(rows, |_, o| {
        if let Some(e) = &o.event {
            found.push(e.t_detect);
        }
    });
    found
}

/// Runs the checks on one input.
pub fn check(data: &[u8]) {
    let Some((with, first)) = rows(data, true) else {
        return;
    };
    let found = detections(&with);
    assert!(
        found.iter().any(|&t| t <= first + 0.010 + 1e-9),
        "no episode within 10 ms of {first:.3} s: {found:?}"
    );
    let Some((without, _)) = rows(data, false) else {
        return;
    };
    let found = detections(&without);
    assert!(
        found.is_empty(),
        "the faults alone opened episodes at {found:?}"
    );
}
