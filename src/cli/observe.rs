//! `tauwatch observe`: replays logs through LPOB + BPOB + supervisor and reports one line per
//! episode, a summary, and optionally JSON and per-log output files.

use std::path::{Path, PathBuf};

use clap::Args as ClapArgs;
use observer_core::EpisodeKind;
use tauwatch::detector::{Detector, DetectorError, LogReplay, Overrides, Watched};
use tauwatch::report::{events_document, EventsFile, PlotFile, ResidualCsv, Sink};
use tauwatch::scoring::{load_truth, Score, Scored, TABLE_HEADER};
use tauwatch::settings::{Arm, DetectorFile, FrictionFile};
use tauwatch::workflow::FRICTION_SIGN_SCALE;

use super::args::{InputArgs, RobotArgs};
use super::error::{CliError, CliResult};
use super::output::{check_output, log_name};

/// Replay logs through the detector: one line per episode (kind, start, detection and end
/// times, link, direction, peak residuals), then a summary.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// Settings from `tauwatch calibrate`; the flags below override them.
    #[arg(long, value_name = "detector.toml")]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    pub robot: RobotArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// Friction model from `tauwatch identify-friction` (overrides the config's).
    #[arg(long, value_name = "friction.toml")]
    pub friction: Option<PathBuf>,
    /// N1 on every joint and state, N·m (without --config: required).
    #[arg(long, value_name = "N·m")]
    pub lpob_threshold: Option<f64>,
    /// N2 on every joint and state, N·m (without --config: required).
    #[arg(long, value_name = "N·m")]
    pub impact_threshold: Option<f64>,
    /// A tool on the last body the calibration did not have (a tool change): mass in kg and
    /// centre of mass in the last body's frame in m, `MASS,X,Y,Z` (overrides `[payload]`).
    #[arg(
        long,
        value_name = "KG,X,Y,Z",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub payload: Option<Vec<f64>>,
    /// Print the episodes as JSON: {"events": [...]} (one entry per episode).
    #[arg(long)]
    pub json: bool,
    /// Write per log <name>.residuals.csv and <name>.events.json into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Score each log's episodes against its ground truth, `<name>.json` beside it (the
    /// scenario sessions' `events`): events found, kind and link right, false alarms and
    /// collision delays, with one line per miss or false alarm.
    #[arg(long)]
    pub truth: bool,
    /// Logs to replay.
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<PathBuf>,
}

/// The detector of this run: the config resolved with the flags over it.
fn setup(args: &Args) -> CliResult<Detector> {
    let payload = match &args.payload {
        Some(v) => {
            let [mass, x, y, z] = v[..] else {
                return Err(CliError(format!(
                    "--payload: expected MASS,X,Y,Z (kg, m), got {v:?}"
                )));
            };
            Some(robots::model::inertial::Payload::point(
                mass,
                nalgebra::Vector3::new(x, y, z),
            ))
        }
        None => None,
    };
    let friction = match &args.friction {
        Some(p) => Some(FrictionFile::read(p)?.model(FRICTION_SIGN_SCALE)),
        None => None,
    };
    let arm = args.robot.arm()?;
    let Some(path) = &args.config else {
        let Some(arm) = arm else {
            return Err(CliError("observe needs --config detector.toml, or --robot/--urdf with --lpob-threshold and --impact-threshold".into()));
        };
        let (Some(a), Some(b)) = (args.lpob_threshold, args.impact_threshold) else {
            return Err(CliError(
                "without --config, give --lpob-threshold and --impact-threshold".into(),
            ));
        };
        let arm = match payload {
            Some(p) => {
                p.validate().map_err(DetectorError::Payload)?;
                Arm {
                    model: p.attach_to(&arm.model),
                    ..arm
                }
            }
            None => arm,
        };
        return Ok(Detector::uncalibrated(
            arm,
            a,
            b,
            friction,
            args.input.column_map(None)?,
        ));
    };
    let cfg = DetectorFile::read(path)?;
    let map = args.input.column_map(cfg.input.as_ref())?;
    let overrides = Overrides {
        arm,
        friction,
        payload,
        lpob_threshold: args.lpob_threshold,
        impact_threshold: args.impact_threshold,
        map: Some(map),
    };
    Ok(Detector::from_file(cfg, Some(path), overrides)?)
}

/// What one log gave.
struct Outcome {
    name: String,
    replay: LogReplay,
    /// Its score, with `--truth`.
    score: Option<Score>,
}

/// The progress bar's count of samples replayed.
struct Progress<'a> {
    bar: &'a indicatif::ProgressBar,
    seen: usize,
}

impl Sink<6> for Progress<'_> {
    fn sample(
        &mut self,
        _s: &tauwatch::log::Sample<6>,
        _o: &observer_core::MonitorOutput<f64, 6>,
        _truth: Option<&nalgebra::SVector<f64, 6>>,
    ) -> Result<(), tauwatch::report::ReportError> {
        self.seen += 1;
        if self.seen.is_multiple_of(65_536) {
            self.bar.inc(65_536);
        }
        Ok(())
    }
}

/// The folder of `--out` with the run's inputs, which no output may be.
type OutDir<'a> = Option<(&'a Path, &'a [(&'a str, &'a Path)])>;

fn csv_error(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError(format!("{}: {e}", path.display()))
}

fn replay_log(
    s: &Detector,
    (path, name): (&Path, String),
    (out, truth): (OutDir<'_>, bool),
    progress: &indicatif::ProgressBar,
    read_ahead: bool,
) -> CliResult<Outcome> {
    // Every output of this log is checked before it is written: never an input, nor a device.
    let out = match out {
        Some((dir, inputs)) => {
            for ext in ["residuals.csv", "events.json", "png"] {
                check_output(&dir.join(format!("{name}.{ext}")), inputs.iter().copied())?;
            }
            Some(dir)
        }
        None => None,
    };
    let truth = match truth {
        true => {
            let file = path.with_file_name(format!("{}.json", log_name(path)));
            Some(Scored::new(
                name.clone(),
                load_truth(&file).map_err(CliError)?,
            ))
        }
        false => None,
    };
    let csv = match out {
        Some(dir) => Some(ResidualCsv::create(
            &dir.join(format!("{name}.residuals.csv")),
            false,
        )?),
        None => None,
    };
    let files = out.map(|dir| {
        (
            EventsFile::new(dir.join(format!("{name}.events.json")), Some(name.clone())),
            PlotFile::new(dir, name.clone()),
        )
    });
    let mut sinks = (
        Progress {
            bar: progress,
            seen: 0,
        },
        csv,
        files,
        truth,
    );
    let replay = s.replay_file(path, read_ahead, &mut sinks)?;
    let score = sinks.3.map(|t| t.score);
    Ok(Outcome {
        name,
        replay,
        score,
    })
}

/// What the logs' faults say of the run, once every log is reported
/// ([`LogReplay::verdict`](tauwatch::detector::LogReplay::verdict)): an error when a log's
/// samples were beyond the joint limits too often, else whether some log was watched for less
/// than half its samples.
///
/// # Errors
/// [`CliError`] naming the log, the count and the first such value.
fn verdict(all: &[Outcome]) -> CliResult<super::Completion> {
    let mut short = Vec::new();
    for o in all {
        match o
            .replay
            .verdict(&o.name)
            .map_err(|e| CliError(e.to_string()))?
        {
            Watched::Mostly => {}
            Watched::LessThanHalf { watched, samples } => {
                short.push(format!("{} watched {watched} of {samples} samples", o.name));
            }
        }
    }
    Ok(if short.is_empty() {
        super::Completion::Done
    } else {
        super::Completion::Unmonitored(format!(
            "less than half of a log was watched: {} (the rest was rejected; the summary says why)",
            short.join(", ")
        ))
    })
}

/// Runs the command.
pub fn run(args: &Args) -> CliResult<super::Completion> {
    let s = setup(args)?;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(|e| csv_error(dir, e))?;
    }
    // Logs replay in parallel (one per core, rayon); results are reported in the order given.
    // Progress (samples replayed) goes to stderr, and only when it is a terminal.
    let progress = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        indicatif::ProgressBar::new_spinner().with_message("samples replayed")
    } else {
        indicatif::ProgressBar::hidden()
    };
    use rayon::prelude::*;
    // With a core to spare per log, each log is also parsed ahead on a thread of its own.
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let read_ahead = 2 * args.logs.len() <= cores;
    // One report name per log: two logs of the same file name in different folders get the
    // folder's name before theirs, so their outputs never overwrite each other.
    let paths: Vec<&Path> = args.logs.iter().map(PathBuf::as_path).collect();
    let names = tauwatch::report::output::report_names(&paths, log_name);
    let inputs: Vec<(&str, &Path)> = paths
        .iter()
        .map(|p| ("a log", *p))
        .chain(args.config.iter().map(|p| ("--config", p.as_path())))
        .chain(args.friction.iter().map(|p| ("--friction", p.as_path())))
        .collect();
    let out = args.out.as_deref().map(|d| (d, inputs.as_slice()));
    let results: Vec<CliResult<Outcome>> = paths
        .par_iter()
        .zip(names.into_par_iter())
        .map(|(path, name)| replay_log(&s, (path, name), (out, args.truth), &progress, read_ahead))
        .collect();
    progress.finish_and_clear();
    let mut all = Vec::new();
    for r in results {
        let o = r?;
        if !args.json {
            for e in &o.replay.episodes {
                say!("{}: {e}", o.name);
            }
        }
        all.push(o);
    }
    if args.json {
        let logs = all
            .iter()
            .map(|o| (Some(o.name.as_str()), o.replay.episodes.as_slice()));
        let repairs = all
            .iter()
            .map(|o| (Some(o.name.as_str()), &o.replay.repairs));
        let rejected = all
            .iter()
            .map(|o| (Some(o.name.as_str()), &o.replay.rejected));
        say_raw!("{}", events_document(logs, repairs, rejected));
        scores(&all, true);
        return verdict(&all);
    }
    say!("\nsummary");
    let (mut contacts, mut collisions, mut faults) = (0, 0, 0);
    for Outcome {
        name, replay: o, ..
    } in &all
    {
        let c = o
            .episodes
            .iter()
            .filter(|e| e.kind == EpisodeKind::Contact)
            .count();
        let k = o.episodes.len() - c;
        say!(
            "  {}: {} samples at {:.4} s ({:.1} s), {c} contact(s), {k} collision(s), {} rejected sample(s)",
            name,
            o.samples,
            o.dt,
            o.samples as f64 * o.dt,
            o.rejected.count
        );
        if !o.repairs.is_clean() {
            say!("    log repaired: {}", o.repairs);
            for g in o.repairs.segments_ended() {
                say!(
                    "    gap of {:.3} s ({} rows) from {:.3} s to {:.3} s: the observers restarted after it",
                    g.duration(),
                    g.missing,
                    g.t_before,
                    g.t_after
                );
            }
        }
        for w in &o.rejected.unwatched {
            say!(
                "    not watched from {:.3} s to {:.3} s ({} sample(s) rejected with the observers stopped; they restarted at the next valid sample)",
                w.from,
                w.to,
                w.samples
            );
        }
        let listed: usize = o.rejected.unwatched.iter().map(|w| w.samples).sum();
        if o.rejected.unwatched_samples() > listed {
            say!(
                "    not watched: {} more sample(s) in windows after the first {}",
                o.rejected.unwatched_samples() - listed,
                o.rejected.unwatched.len()
            );
        }
        contacts += c;
        collisions += k;
        faults += o.rejected.count;
    }
    say!("  total: {} log(s), {contacts} contact(s), {collisions} collision(s), {faults} rejected sample(s)", all.len());
    scores(&all, false);
    verdict(&all)
}

/// With `--truth`: each miss and false alarm, then the logs' score as a table (on stderr
/// under `--json`, whose stdout is the document).
fn scores(all: &[Outcome], json: bool) {
    let mut total = Score::default();
    for o in all {
        if let Some(s) = &o.score {
            total.merge(s);
        }
    }
    if all.iter().all(|o| o.score.is_none()) {
        return;
    }
    let mut text = String::from("\nscore against the truth\n");
    for p in &total.problems {
        text.push_str(&format!("  {p}\n"));
    }
    text.push_str(&format!("{TABLE_HEADER}\n{}", total.row("all logs")));
    if json {
        eprintln!("{text}");
    } else {
        say!("{text}");
    }
}
