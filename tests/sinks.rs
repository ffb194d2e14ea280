//! Reports as sinks: a replay feeds every sink it is handed in the one pass, and each
//! writes what its front end needs. On a simulated UR5 run (`robots::simulation`, 1 kHz) with
//! a push and an impact, detected by an uncalibrated detector on the exact model:
//! - JSON lines carry every event and every episode as they happen, and the episodes read back
//!   are the replay's own, bit for bit;
//! - the residual CSV, the events JSON and the PNG plot written together are complete (a row
//!   a sample, the document `events_document` makes of the summary, a PNG image);
//! - tuples, `Option`s and `Vec`s of sinks each see every sample;
//! - a sink that cannot write fails the replay with its path, and leaves no file behind.

mod common;
#[path = "common/sim.rs"]
mod sim;

use observer_core::{Episode, MonitorOutput};
use tauwatch::detector::{Detector, DetectorError};
use tauwatch::log::{ColumnMap, Sample};
use tauwatch::report::{
    events_document, EventsFile, JsonLines, PlotFile, ReportError, ResidualCsv, Sink,
};
use tauwatch::settings::{Arm, BuiltinArm};

fn detector() -> Detector {
    Detector::uncalibrated(
        Arm::builtin(BuiltinArm::Ur5),
        5.0,
        1.0,
        None,
        ColumnMap::csv(),
    )
}

fn run() -> Vec<Sample<6>> {
    sim::run(
        &[
            sim::force(3, sim::push(1.0, 0.6, 60.0), true),
            sim::force(2, sim::impact(2.2, 0.02, 150.0), false),
        ],
        3.0,
    )
    .iter()
    .map(|s| s.sample)
    .collect()
}

/// Counts what it is fed.
#[derive(Default)]
struct Count {
    samples: usize,
    events: usize,
    episodes: usize,
    finished: usize,
}

impl Sink<6> for Count {
    fn sample(
        &mut self,
        _: &Sample<6>,
        _: &MonitorOutput<f64, 6>,
        _: Option<&nalgebra::SVector<f64, 6>>,
    ) -> Result<(), ReportError> {
        self.samples += 1;
        Ok(())
    }
    fn event(&mut self, _: &observer_core::Event<f64, 6>) -> Result<(), ReportError> {
        self.events += 1;
        Ok(())
    }
    fn episode(&mut self, _: &Episode<f64, 6>) -> Result<(), ReportError> {
        self.episodes += 1;
        Ok(())
    }
    fn finish(&mut self, _: &tauwatch::report::LogReplay<6>) -> Result<(), ReportError> {
        self.finished += 1;
        Ok(())
    }
}

/// Every event and episode is one JSON line, in order; the episodes parsed back equal the
/// replay's (serde_json writes f64 so that it reads back exactly).
#[test]
fn json_lines_carry_every_event_and_episode() {
    let samples = run();
    let mut lines = JsonLines::new(Vec::new(), "memory", Some("run".into()));
    let mut count = Count::default();
    let replay = detector()
        .replay_samples(&samples, &mut (&mut lines, &mut count))
        .unwrap();
    let text = String::from_utf8(lines.into_inner()).unwrap();
    let parsed: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(replay.episodes.len() >= 2, "{:?}", replay.episodes);
    let episodes: Vec<Episode<f64, 6>> = parsed
        .iter()
        .filter(|v| v["type"] == "episode")
        .map(|v| {
            // The line's own keys, then the episode's (which refuses any other).
            let mut fields = v.as_object().unwrap().clone();
            fields.remove("type");
            fields.remove("log");
            serde_json::from_value(serde_json::Value::Object(fields)).unwrap()
        })
        .collect();
    assert_eq!(episodes, replay.episodes);
    let events: Vec<f64> = parsed
        .iter()
        .filter(|v| v["type"] == "event")
        .map(|v| v["t_detect"].as_f64().unwrap())
        .collect();
    assert_eq!(events.len(), count.events);
    assert!(events.len() >= replay.episodes.len());
    assert!(events.windows(2).all(|w| w[0] <= w[1]), "{events:?}");
    assert!(parsed.iter().all(|v| v["log"] == "run"));
    assert_eq!(
        (count.samples, count.episodes, count.finished),
        (replay.samples, replay.episodes.len(), 1)
    );
}

/// The CSV, the events JSON and the plot, fed together in one replay, are each complete.
#[test]
fn files_written_in_one_pass_are_complete() {
    let samples = run();
    let dir = tempfile::tempdir().unwrap();
    let csv = ResidualCsv::create(&dir.path().join("run.residuals.csv"), false).unwrap();
    let events = EventsFile::new(dir.path().join("run.events.json"), Some("run".into()));
    let plot = PlotFile::new(dir.path(), "run");
    let mut counts = vec![Count::default(), Count::default()];
    let replay = detector()
        .replay_samples(&samples, &mut (csv, Some(events), plot, &mut counts))
        .unwrap();
    let rows = std::fs::read_to_string(dir.path().join("run.residuals.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, replay.samples + 1);
    let json = std::fs::read_to_string(dir.path().join("run.events.json")).unwrap();
    let expected = events_document(
        [(Some("run"), replay.episodes.as_slice())],
        [(Some("run"), &replay.repairs)],
        [(Some("run"), &replay.rejected)],
    );
    assert_eq!(json, expected);
    let png = std::fs::read(dir.path().join("run.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(counts.iter().all(|c| c.samples == replay.samples));
    // Nothing but the three files (no temporary left).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
}

/// An events file whose path is a folder fails the replay with an error naming it, and the
/// CSV of the same replay is not left half-written.
#[test]
fn a_sink_that_cannot_write_fails_the_replay() {
    let samples = run();
    let dir = tempfile::tempdir().unwrap();
    let blocked = dir.path().join("blocked");
    std::fs::create_dir(&blocked).unwrap();
    let csv = ResidualCsv::create(&dir.path().join("run.residuals.csv"), false).unwrap();
    let e = detector()
        .replay_samples(&samples, &mut (EventsFile::new(&blocked, None), csv))
        .unwrap_err();
    assert!(matches!(e, DetectorError::Report(_)), "{e:?}");
    assert!(e.to_string().contains("blocked"), "{e}");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("blocked")], "{left:?}");
}
