//! The one runtime: a `Session` steps time-first samples, one at a time (a live stream) or in
//! blocks, and holds them to what a log reader holds a file to. On a stream with the faults
//! real loggers and networks make (a repeated sample, a short gap, a long one) and the
//! channel faults an arm's wiring makes (the torque 5 ms late, a joint's torque at −½ its
//! gain, a joint's q negated), the live steps, the block steps and the file replay of the
//! same rows give the same outputs bit for bit, and the same repairs.
//!
//! The expected values are the replays' own (each path against the others), on a simulated
//! UR5 run (`robots::simulation`, 1 kHz) with a push and an impact, detected by an
//! uncalibrated detector on the exact model.

mod common;
#[path = "common/sim.rs"]
mod sim;

use nalgebra::SVector;
use observer_core::{Episode, MonitorOutput};
use tauwatch::detector::Detector;
use tauwatch::log::{ColumnMap, Sample};
use tauwatch::report::{ReportError, Sink};
use tauwatch::settings::{Arm, BuiltinArm};

/// Torque delay, periods of 1 ms.
const DELAY: usize = 5;

/// The arm's channel faults, as `[input]` corrects them.
fn layout() -> ColumnMap<6> {
    let mut map = ColumnMap::<6>::csv();
    map.torque_delay = DELAY as f64 * sim::DT;
    map.torque_gain[1] = -2.0;
    map.q_sign[2] = -1.0;
    map
}

fn detector() -> Detector {
    Detector::uncalibrated(Arm::builtin(BuiltinArm::Ur5), 5.0, 1.0, None, layout())
}

/// The run as the faulty arm logs it (the torque `DELAY` samples late, joint 2's divided by
/// −2, joint 3's q and q̇ negated: every factor exact in binary), with the stream's faults: row
/// 500 sent twice, rows 1200..1204 lost (a short gap), rows 2500..2550 lost (a long one).
fn stream() -> Vec<Sample<6>> {
    let run = sim::run(
        &[
            sim::force(3, sim::push(1.0, 0.6, 60.0), true),
            sim::force(2, sim::impact(2.2, 0.02, 150.0), false),
        ],
        3.2,
    );
    let n = run.len();
    let mut logged: Vec<Sample<6>> = (0..n)
        .map(|k: usize| {
            let s = run[k].sample;
            let late = run[k.saturating_sub(DELAY)].sample.tau;
            let sign = SVector::<f64, 6>::from([1.0, 1.0, -1.0, 1.0, 1.0, 1.0]);
            Sample {
                t: s.t,
                q: s.q.component_mul(&sign),
                qd: s.qd.component_mul(&sign),
                tau: late.component_mul(&SVector::from([1.0, -0.5, 1.0, 1.0, 1.0, 1.0])),
            }
        })
        .collect();
    logged.drain(2500..2550);
    logged.drain(1200..1204);
    logged.insert(500, logged[500]);
    logged
}

/// What a path stepped: each sample's time and residuals, and the episodes.
#[derive(Debug, Default, PartialEq)]
struct Stepped {
    t: Vec<f64>,
    lpob: Vec<SVector<f64, 6>>,
    impact: Vec<SVector<f64, 6>>,
    episodes: Vec<Episode<f64, 6>>,
}

impl Sink<6> for Stepped {
    fn sample(
        &mut self,
        s: &Sample<6>,
        o: &MonitorOutput<f64, 6>,
        _truth: Option<&SVector<f64, 6>>,
    ) -> Result<(), ReportError> {
        self.t.push(s.t);
        self.lpob.push(o.lpob);
        self.impact.push(o.impact);
        Ok(())
    }

    fn episode(&mut self, e: &Episode<f64, 6>) -> Result<(), ReportError> {
        self.episodes.push(*e);
        Ok(())
    }
}

/// `a` and `b` bit for bit, naming the first sample where they differ; the times of filled
/// samples within 1e-12 s (each path puts them at the last time + k periods, and the reader's
/// period is the median of the first steps, the session's the calibration's: an ulp apart).
fn same(a: &Stepped, b: &Stepped, what: &str) {
    assert_eq!(a.t.len(), b.t.len(), "{what}: samples stepped");
    for k in 0..a.t.len() {
        let (x, y) = ((a.lpob[k], a.impact[k]), (b.lpob[k], b.impact[k]));
        assert!(x == y, "{what}: sample {k} differs: {x:?} live, {y:?}");
        let dt = (a.t[k] - b.t[k]).abs();
        assert!(
            dt <= 1e-12,
            "{what}: sample {k} at {} s live, {} s",
            a.t[k],
            b.t[k]
        );
    }
    assert_eq!(a.episodes, b.episodes, "{what}: episodes");
}

/// Live (one sample a step), in blocks, and from the file: the same samples stepped, the
/// same residuals and episodes bit for bit, and the same repairs (1 duplicate, 2 gaps, 4
/// samples filled). The run has episodes, so the comparison is not of empty lists.
#[test]
fn live_block_and_file_replays_are_one_runtime() {
    let det = detector();
    let log = stream();
    let dt = log[1].t - log[0].t;

    let mut live = Stepped::default();
    let mut session = det.session(dt).unwrap();
    for s in &log {
        session.step(s, &mut live).unwrap();
    }
    live.episodes.extend(session.finish());
    let live_repairs = session.repairs().clone();

    let mut block = Stepped::default();
    let mut session = det.session(dt).unwrap();
    for chunk in log.chunks(700) {
        session.step_block(chunk, &mut block).unwrap();
    }
    block.episodes.extend(session.finish());

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stream.csv");
    common::free_motion::write_csv(&path, &log);
    let mut file = Stepped::default();
    let replay = det.replay_file(&path, false, &mut file).unwrap();
    assert_eq!(file.episodes, replay.episodes);

    assert!(
        live.episodes.len() >= 2,
        "the push and the impact: {:?}",
        live.episodes
    );
    // The last DELAY states never get their torque, nor the DELAY before the long gap; the
    // short gap's 4 are filled, the duplicate dropped.
    assert_eq!(live.t.len(), log.len() - 1 + 4 - 2 * DELAY);
    same(&live, &block, "block");
    same(&live, &file, "file");
    assert_eq!(
        (
            live_repairs.duplicates,
            live_repairs.gap_count,
            live_repairs.filled
        ),
        (1, 2, 4)
    );
    assert_eq!(
        (
            replay.repairs.duplicates,
            replay.repairs.gap_count,
            replay.repairs.filled
        ),
        (1, 2, 4)
    );
    assert_eq!(live_repairs.gaps, replay.repairs.gaps);
}

/// A time that is not finite is an error naming it and the last time, and the session goes
/// on: the next sample steps as if the bad one never came. A sample before the last one is
/// dropped and counted off the grid.
#[test]
fn a_bad_time_is_refused_and_the_stream_goes_on() {
    let det = Detector::uncalibrated(
        Arm::builtin(BuiltinArm::Ur5),
        5.0,
        1.0,
        None,
        ColumnMap::csv(),
    );
    let log = stream();
    let mut session = det.session(sim::DT).unwrap();
    let mut steps = 0;
    for s in &log[..10] {
        steps += session.step(s, &mut ()).unwrap();
    }
    let bad = Sample {
        t: f64::NAN,
        ..log[10]
    };
    let e = session.step(&bad, &mut ()).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("t = NaN s after t = 0.009"), "{text}");
    assert_eq!(session.step(&log[3], &mut ()).unwrap(), 0);
    assert_eq!(session.repairs().off_grid, 1);
    steps += session.step(&log[10], &mut ()).unwrap();
    assert_eq!(steps, 11);
}

/// A sink that fails once.
struct FailsAt(usize, usize);

impl Sink<6> for FailsAt {
    fn sample(
        &mut self,
        _: &Sample<6>,
        _: &MonitorOutput<f64, 6>,
        _: Option<&SVector<f64, 6>>,
    ) -> Result<(), ReportError> {
        self.0 += 1;
        if self.0 == self.1 {
            return Err(ReportError::Io {
                path: "sink".into(),
                source: std::io::Error::other("full"),
            });
        }
        Ok(())
    }
}

/// A sink's error is returned, and the monitor has stepped every sample all the same, those
/// after the failure within the same block too: the outputs after it are those of a session
/// whose sink never failed, bit for bit.
#[test]
fn a_sink_error_is_returned_and_the_stream_stays_whole() {
    let det = detector();
    let log = stream();
    let mut session = det.session(sim::DT).unwrap();
    let e = session
        .step_block(&log[..400], &mut FailsAt(0, 100))
        .unwrap_err();
    assert!(e.to_string().contains("full"), "{e}");
    let mut after = Stepped::default();
    session.step_block(&log[400..], &mut after).unwrap();
    let mut session = det.session(sim::DT).unwrap();
    let mut count = Count(0);
    session.step_block(&log[..400], &mut count).unwrap();
    let mut reference = Stepped::default();
    session.step_block(&log[400..], &mut reference).unwrap();
    assert!(count.0 > 100 && !after.t.is_empty());
    same(&after, &reference, "after a sink error");
}

/// Counts the samples it is given.
struct Count(usize);

impl Sink<6> for Count {
    fn sample(
        &mut self,
        _: &Sample<6>,
        _: &MonitorOutput<f64, 6>,
        _: Option<&SVector<f64, 6>>,
    ) -> Result<(), ReportError> {
        self.0 += 1;
        Ok(())
    }
}
