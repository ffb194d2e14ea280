//! `tauwatch observe`: replays logs through LPOB + BPOB + supervisor and reports one line per
//! episode, a summary, and optionally JSON and per-log output files.

use std::path::{Path, PathBuf};

use clap::Args as ClapArgs;
use filters::{BandPass2, LowPass1};
use nalgebra::SVector;
use observer_core::{CollisionMonitor, Episode, EpisodeKind, ObserverOptions, SupervisorOptions};
use robots::friction::SmoothStribeck;
use robots::ChainDynamics;
use tauwatch::log::{ColumnMap, LogReader};
use tauwatch::prelude::ArmMonitor;
use tauwatch::report::{events_document, Rejected, ResidualCsv, Traces};
use tauwatch::settings::{Arm, DetectorFile, FrictionFile};
use tauwatch::workflow::{stream_log, FRICTION_SIGN_SCALE};

use super::args::{urdf_arm, InputArgs, RobotArgs};
use super::error::{CliError, CliResult};
use super::output::{check_output, log_name, write_atomic, write_png_atomic};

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
    /// Logs to replay.
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<PathBuf>,
}

/// Everything a replay needs, resolved from the config and the flags.
struct Setup {
    model: robots::SerialChain<f64, 6>,
    limits: observer_core::SampleLimits<f64, 6>,
    ripple: Option<robots::ripple::TorqueRipple<6>>,
    friction: SmoothStribeck<f64, 6>,
    dt: Option<f64>,
    lowpass_hz: f64,
    band: (f64, f64),
    impact_hz: f64,
    supervisor: SupervisorOptions<f64, 6>,
    startup: Option<observer_core::StartupOptions<f64, 6>>,
    map: ColumnMap<6>,
}

fn setup(args: &Args) -> CliResult<Setup> {
    let cfg = match &args.config {
        Some(p) => Some(DetectorFile::read(p)?),
        None => None,
    };
    // The file's own arm, and the arm of this run: the flags' when given.
    let file_arm = |c: &DetectorFile| -> CliResult<Arm> {
        match (&c.robot.builtin, &c.robot.urdf) {
            (Some(b), _) => Ok(Arm::builtin(*b)),
            (None, Some(u)) => urdf_arm(u),
            (None, None) => Err(CliError("config has no robot".into())),
        }
    };
    let arm = match (args.robot.arm()?, &cfg) {
        (Some(arm), _) => arm,
        (None, Some(c)) => file_arm(c)?,
        (None, None) => return Err(CliError("observe needs --config detector.toml, or --robot/--urdf with --lpob-threshold and --impact-threshold".into())),
    };
    // Settings calibrated on one arm are never run on another: the arm's parameters must be
    // the ones the calibration recorded (or, in a file without the record, its own arm's).
    if let (Some(c), Some(path)) = (&cfg, &args.config) {
        let recorded = match (&c.robot.identity, args.robot.given()) {
            (Some(id), _) => Some(id.clone()),
            (None, true) => Some(file_arm(c)?.identity()),
            // No record and no flags: the run's arm is the file's own.
            (None, false) => None,
        };
        let this = arm.identity();
        if let Some(recorded) = recorded.filter(|r| r.fingerprint != this.fingerprint) {
            return Err(CliError(format!(
                "{}: calibrated on the arm `{}` (parameters {}), but this run's arm is `{}` (parameters {}): calibrate this arm, or run without --robot/--urdf",
                path.display(),
                tauwatch::log::clip(&recorded.name),
                recorded.fingerprint,
                this.name,
                this.fingerprint
            )));
        }
    }
    // The arm is the calibrated one: its model correction applies.
    let base = arm.model;
    let model = match &cfg {
        Some(c) => c.apply_model(&base),
        None => base,
    };
    let model = match &args.payload {
        Some(v) => {
            let [mass, x, y, z] = v[..] else {
                return Err(CliError(format!(
                    "--payload: expected MASS,X,Y,Z (kg, m), got {v:?}"
                )));
            };
            let p = robots::inertial::Payload::point(mass, nalgebra::Vector3::new(x, y, z));
            p.validate()
                .map_err(|e| CliError(format!("--payload: {e}")))?;
            // The flag replaces the file's payload: the model without it, then this one.
            let without = match &cfg {
                Some(c) => c.model.as_ref().map_or(base, |m| m.apply_to(&base)),
                None => base,
            };
            p.attach_to(&without)
        }
        None => model,
    };
    let friction = match (&args.friction, &cfg) {
        (Some(p), _) => FrictionFile::read(p)?.model(FRICTION_SIGN_SCALE),
        (None, Some(c)) => c.friction,
        (None, None) => SmoothStribeck::none(FRICTION_SIGN_SCALE),
    };
    let mut supervisor = match &cfg {
        Some(c) => c.supervisor,
        None => match (args.lpob_threshold, args.impact_threshold) {
            (Some(a), Some(b)) => SupervisorOptions::new(SVector::repeat(a), SVector::repeat(b)),
            _ => {
                return Err(CliError(
                    "without --config, give --lpob-threshold and --impact-threshold".into(),
                ))
            }
        },
    };
    if cfg.is_some() {
        if let Some(a) = args.lpob_threshold {
            supervisor.lpob_thresholds =
                observer_core::JointThresholds::uniform(SVector::repeat(a));
        }
        if let Some(b) = args.impact_threshold {
            supervisor.impact_thresholds =
                observer_core::JointThresholds::uniform(SVector::repeat(b));
        }
    }
    let map = args
        .input
        .column_map(cfg.as_ref().and_then(|c| c.input.as_ref()))?;
    Ok(Setup {
        model,
        limits: arm.limits,
        ripple: cfg.as_ref().and_then(|c| c.ripple),
        friction,
        dt: cfg.as_ref().map(|c| c.dt),
        lowpass_hz: cfg
            .as_ref()
            .map_or(filters::paper::LPOB_CUTOFF_HZ, |c| c.filters.lpob_hz),
        band: cfg.as_ref().map_or(
            (filters::paper::BPOB_LOW_HZ, filters::paper::BPOB_HIGH_HZ),
            |c| (c.filters.bpob_low_hz, c.filters.bpob_high_hz),
        ),
        impact_hz: cfg
            .as_ref()
            .map_or(observer_core::IMPACT_BAND_HZ, |c| c.filters.impact_band_hz),
        supervisor,
        startup: cfg.as_ref().and_then(|c| c.startup),
        map,
    })
}

fn monitor(s: &Setup, dt: f64) -> CliResult<ArmMonitor> {
    let l = LowPass1::from_cutoff_hz(s.lowpass_hz, dt)
        .map_err(|e| CliError(format!("filters.lpob_hz: {e}")))?;
    let b = BandPass2::from_band_hz(s.band.0, s.band.1, dt)
        .map_err(|e| CliError(format!("filters.bpob: {e}")))?;
    let m = CollisionMonitor::new(
        robots::ripple::RippleDynamics::new(ChainDynamics::new(s.model), s.ripple),
        s.friction,
        l,
        b,
        ObserverOptions::new(dt),
        s.supervisor,
    )?
    .with_impact_band_hz(s.impact_hz)?
    .with_sample_limits(s.limits)?
    .with_torque_lowpass(s.map.torque_lowpass)?;
    Ok(match s.startup {
        Some(o) => m.with_startup_correction(o)?,
        None => m,
    })
}

/// What one log gave.
struct Outcome {
    name: String,
    samples: usize,
    dt: f64,
    episodes: Vec<Episode<f64, 6>>,
    faults: usize,
    /// What the reader repaired in the log.
    repairs: tauwatch::log::LogFaults,
    /// The input samples the monitor rejected.
    rejected: Rejected,
}

fn csv_error(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError(format!("{}: {e}", path.display()))
}

fn replay_log(
    s: &Setup,
    (path, name): (&Path, String),
    out: Option<(&Path, &[(&str, &Path)])>,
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
    let mut reader = LogReader::<6>::open(path, &s.map)?;
    // The first sample alone does not give the period: read two, then build the monitor.
    let first = reader
        .next()
        .ok_or_else(|| CliError(format!("{}: no samples", path.display())))??;
    let second = reader.next().transpose()?;
    let dt = match (&second, s.dt) {
        (Some(b), _) => b.t - first.t,
        (None, Some(d)) => d,
        (None, None) => 1e-3,
    };
    if let Some(cfg_dt) = s.dt {
        if (dt - cfg_dt).abs() > 0.01 * cfg_dt {
            return Err(CliError(format!(
                "{}: sample period {dt} s, but the detector was calibrated at {cfg_dt} s",
                path.display()
            )));
        }
    }
    let mut m = monitor(s, dt)?.with_start_time(first.t)?;
    let csv = match out {
        Some(dir) => Some(ResidualCsv::create(
            &dir.join(format!("{name}.residuals.csv")),
            false,
        )?),
        None => None,
    };
    let mut traces = Traces::new(csv, out.is_some());
    let handle = |smp: &tauwatch::log::Sample<6>, o: &observer_core::MonitorOutput<f64, 6>| {
        if traces.samples % 65_536 == 65_535 {
            progress.inc(65_536);
        }
        traces.push(smp, o, None).map_err(CliError::from)
    };
    let head: Vec<_> = std::iter::once(first).chain(second).collect();
    let repairs = stream_log(&mut m, &head, reader, read_ahead, handle)?;
    traces.finish(m.finish())?;
    if let Some(dir) = out {
        let json = events_document(
            [(Some(name.as_str()), traces.episodes.as_slice())],
            [(Some(name.as_str()), &repairs)],
            [(Some(name.as_str()), &traces.rejected)],
        );
        write_atomic(&dir.join(format!("{name}.events.json")), json.as_bytes())?;
        if let Some(env) = &traces.envelope {
            write_png_atomic(dir, &name, |p| {
                tauwatch::plot::plot(p, &name, env, &traces.episodes)
            })?;
        }
    }
    let Traces {
        episodes,
        faults,
        samples,
        rejected,
        ..
    } = traces;
    Ok(Outcome {
        name,
        samples,
        dt,
        episodes,
        faults,
        repairs,
        rejected,
    })
}

/// Runs the command.
pub fn run(args: &Args) -> CliResult<()> {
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
        .map(|(path, name)| replay_log(&s, (path, name), out, &progress, read_ahead))
        .collect();
    progress.finish_and_clear();
    let mut all = Vec::new();
    for r in results {
        let o = r?;
        if !args.json {
            for e in &o.episodes {
                say!("{}: {e}", o.name);
            }
        }
        all.push(o);
    }
    if args.json {
        let logs = all
            .iter()
            .map(|o| (Some(o.name.as_str()), o.episodes.as_slice()));
        let repairs = all.iter().map(|o| (Some(o.name.as_str()), &o.repairs));
        let rejected = all.iter().map(|o| (Some(o.name.as_str()), &o.rejected));
        say_raw!("{}", events_document(logs, repairs, rejected));
        return Ok(());
    }
    say!("\nsummary");
    let (mut contacts, mut collisions, mut faults) = (0, 0, 0);
    for o in &all {
        let c = o
            .episodes
            .iter()
            .filter(|e| e.kind == EpisodeKind::Contact)
            .count();
        let k = o.episodes.len() - c;
        say!(
            "  {}: {} samples at {:.4} s ({:.1} s), {c} contact(s), {k} collision(s), {} rejected sample(s)",
            o.name,
            o.samples,
            o.dt,
            o.samples as f64 * o.dt,
            o.faults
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
        contacts += c;
        collisions += k;
        faults += o.faults;
    }
    say!("  total: {} log(s), {contacts} contact(s), {collisions} collision(s), {faults} rejected sample(s)", all.len());
    Ok(())
}
