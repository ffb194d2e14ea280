//! The log reader on any bytes, in the layouts users declare, then the monitor on what it
//! read. Checked: no panic; the reader's samples are in strictly increasing finite time; an
//! error is the reader's last item; the monitor replays whatever the reader accepted
//! (non-finite cells are faults it rejects, never a panic), with finite residuals on every
//! sample it did not reject. Bit 2 of the first byte turns on the stuck-channel check with a
//! limit of 2 repeats (its predictions and stuck faults on arbitrary values).

use tauwatch::filters::paper::paper_monitor;
use tauwatch::log::{AngleUnit, ColumnMap, Effort, LogReader, Sample};
use tauwatch::observer_core::{
    MotorModel, NoFriction, ObserverOptions, SampleLimits, StuckLimits, SupervisorOptions,
};
use tauwatch::robots::{model::builtin, ChainDynamics};
use tauwatch::workflow::replay_into;

/// Samples looked at per input: enough for the filters' warm-up and a few episodes.
const SAMPLES: usize = 4000;

/// The layout the first byte picks: the sessions' CSV; degrees resampled onto 10 ms with a
/// torque delay; blank-separated without a header, columns by number, derived velocities;
/// the RTDE recorder's currents.
fn layout(selector: u8) -> ColumnMap<6> {
    let mut map = ColumnMap::<6>::csv();
    match selector % 4 {
        0 => {}
        1 => {
            map.angle_unit = AngleUnit::Deg;
            map.resample = Some(0.01);
            map.torque_delay = 0.02;
            map.reorder_window = 8;
        }
        2 => {
            map.blank_separated = true;
            map.header = false;
            map.time = "1".into();
            map.q = "{j+1}".into();
            map.qd = None;
            map.effort = Effort::Torque("{j+7}".into());
        }
        _ => {
            let motor = MotorModel {
                gear_ratio: nalgebra_vector(101.0),
                torque_constant: nalgebra_vector(0.125),
            };
            map = ColumnMap::rtde(motor);
        }
    }
    map
}

fn nalgebra_vector(v: f64) -> nalgebra::SVector<f64, 6> {
    nalgebra::SVector::repeat(v)
}

/// Runs the checks on one input.
pub fn check(data: &[u8]) {
    let Some((&selector, body)) = data.split_first() else {
        return;
    };
    let path = crate::scratch::file_with("log.csv", body);
    let Ok(mut reader) = LogReader::<6>::open(&path, &layout(selector)) else {
        return;
    };
    let mut samples: Vec<Sample<6>> = Vec::new();
    let mut last = f64::NEG_INFINITY;
    while samples.len() < SAMPLES {
        match reader.next() {
            Some(Ok(s)) => {
                assert!(
                    s.t.is_finite() && s.t > last,
                    "sample {} at t = {} after {last}",
                    samples.len(),
                    s.t
                );
                last = s.t;
                samples.push(s);
            }
            Some(Err(_)) => {
                assert!(reader.next().is_none(), "the reader went on after an error");
                break;
            }
            None => break,
        }
    }
    let Some(dt) = reader.dt() else {
        return;
    };
    let thresholds = nalgebra_vector(5.0);
    let Ok(mut monitor) = paper_monitor(
        ChainDynamics::new(builtin::UR5),
        NoFriction,
        ObserverOptions::new(dt),
        SupervisorOptions::new(thresholds, thresholds),
    ) else {
        return; // a period the filters cannot be discretized at is a typed error
    };
    if selector & 4 != 0 {
        let stuck = StuckLimits {
            position: [2; 6],
            velocity: [2; 6],
            torque: [2; 6],
        };
        monitor = monitor
            .with_sample_limits(SampleLimits::default().with_stuck(stuck))
            .expect("valid limits");
    }
    let _ = replay_into(&mut monitor, &samples, |s, out| {
        if out.fault.is_none() && finite(s) {
            assert!(
                out.lpob
                    .iter()
                    .chain(out.bpob.iter())
                    .all(|x| x.is_finite()),
                "non-finite residual at t = {} from a finite sample",
                s.t
            );
        }
    });
}

/// Every value of the sample is finite and within what an arm can log (|q| of a turn many
/// times over, velocities and torques far beyond any drive): only such samples must give a
/// finite residual.
fn finite(s: &Sample<6>) -> bool {
    s.q.iter().all(|x| x.is_finite() && x.abs() < 1e3)
        && s.qd.iter().all(|x| x.is_finite() && x.abs() < 1e3)
        && s.tau.iter().all(|x| x.is_finite() && x.abs() < 1e6)
}
