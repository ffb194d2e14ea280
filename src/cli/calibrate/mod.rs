//! `tauwatch calibrate`: the library's calibration over the user's logs, written as
//! `detector.toml` for `tauwatch observe`.

mod friction_report;

use std::path::{Path, PathBuf};

use crate::log::{check_labels, read_labels, Label, Sample};
use crate::settings::{
    CalibrationSection, DetectorFile, FilterSection, FrictionFile, LogFormat, RobotSection,
};
use crate::workflow::{
    calibrate, calibrate_startup, diagnose, fit_inertial, relabelled, residual_budget,
    with_found_events, with_torque_delay, CalibrationSetup, JointBudget, SpreadSigmas,
    FRICTION_SIGN_SCALE, PUSH_GUARD_S,
};
use clap::Args as ClapArgs;
use observer_core::envelope::SPREAD_SIGMAS;
use observer_core::CalibrationOptions;
use robots::friction::SmoothStribeck;
use robots::inertial::InertialParameters;

use super::args::{InputArgs, RobotArgs};
use super::error::{CliError, CliResult};
use super::output::check_output;
use super::output::write_atomic;

/// Calibrate the detector on collision-free logs (and labeled push logs): correct the model's
/// inertial parameters, set every threshold by the documented rule, write detector.toml.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    pub robot: RobotArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// The logs' layout: a TOML file with only an `[input]` section (a controller's own text
    /// log: columns by number, units, joint directions, motor model), as in detector.toml;
    /// the flags above override it, and detector.toml carries it on to `observe`.
    #[arg(long = "input", value_name = "input.toml")]
    pub layout: Option<PathBuf>,
    /// Collision-free logs.
    #[arg(long, required = true, num_args = 1.., value_name = "LOG")]
    pub free: Vec<PathBuf>,
    /// Logs with intentional pushes, each followed by its labels file (--labels).
    #[arg(long, value_name = "LOG", requires = "labels")]
    pub push: Vec<PathBuf>,
    /// Labels (`push,kind,link,t_start,t_end`) of each --push log, in the same order.
    #[arg(long, value_name = "LABELS.csv")]
    pub labels: Vec<PathBuf>,
    /// Friction model from `tauwatch identify-friction` (sweeps). Without it, each joint's
    /// Coulomb and viscous friction is identified from the collision-free logs' ordinary
    /// motion, jointly with the model correction.
    #[arg(long, value_name = "friction.toml")]
    pub friction: Option<PathBuf>,
    /// Also calibrate the start-of-motion correction (Eq. 34) from the motion onsets.
    #[arg(long)]
    pub startup: bool,
    /// Identify a gain and sign per joint of the logged torque (motor currents converted with
    /// published constants), report it, and write it as `[input] torque_gain`.
    #[arg(long)]
    pub identify_torque_gain: bool,
    /// Find the torque channel's delay after the state (a late torque sensor) by
    /// cross-correlation, calibrate on the realigned logs, and write it as
    /// `[input] torque_delay`.
    #[arg(long)]
    pub identify_torque_delay: bool,
    /// Look for an unmodelled payload (a tool) on the last body: its mass and centre of mass
    /// are corrected with a prior of 10 kg instead of 10 % of the URDF's, and reported.
    #[arg(long)]
    pub identify_payload: bool,
    /// Grow N1 by this many standard deviations of the model's torque at rest at each pose
    /// (`[model_spread]`: what the logs left unknown of gravity and the offsets), so that N1
    /// holds at poses the logs did not visit; 0: not at all. `auto` (the default): 4 on the
    /// joints where 4 of them away from the logs' poses exceed the joint's smallest N1, none on
    /// the others.
    #[arg(long, default_value = "auto", value_name = "SIGMAS|auto", value_parser = spread_sigmas)]
    pub spread_sigmas: SpreadSigmas,
    /// Identify each joint's rotor inertia (armature: gear ratio² × the motor's rotor inertia,
    /// which a URDF lacks), report it, and write it in `[model] armature`.
    #[arg(long)]
    pub identify_armature: bool,
    /// Identify the drives' torque ripple at once and twice per motor revolution on these
    /// gears (motor revolutions per joint revolution, 6 values), and write it as `[ripple]`.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub ripple_gear_ratio: Option<Vec<f64>>,
    /// The most samples read over all the logs: calibrate keeps them in memory, about 480
    /// bytes a sample at its peak with the envelope fit's (the default is about 1.9 GB).
    #[arg(long, default_value_t = MAX_CALIBRATION_SAMPLES, value_name = "N")]
    pub max_samples: usize,
    /// Output file (`calibrate` only: `check` writes nothing; detector.toml by default).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

impl Args {
    /// The file `calibrate` writes.
    pub fn output(&self) -> PathBuf {
        self.output
            .clone()
            .unwrap_or_else(|| PathBuf::from("detector.toml"))
    }
}

/// Samples `calibrate` holds at most, over all its logs. It keeps them in memory (the fits
/// pass over them several times): 152 bytes a sample of 6 joints, and the thresholds'
/// envelope fit 6 × 56 more, about 480 at the peak (1.72 GB measured on a one-hour log at
/// 1 kHz), so this bound is about 1.9 GB — 66 minutes at 1 kHz, 11 hours at 100 Hz, where a
/// calibration needs a minute.
pub const MAX_CALIBRATION_SAMPLES: usize = 4_000_000;

/// A whole log, and what the reader repaired in it; `budget` is what is left of
/// [`MAX_CALIBRATION_SAMPLES`], and a log that would go past it is an error, read no further.
fn read_all(
    path: &Path,
    map: &crate::log::ColumnMap<6>,
    budget: &mut usize,
    limit: usize,
) -> CliResult<(Vec<Sample<6>>, crate::log::LogFaults)> {
    let mut reader = crate::log::LogReader::<6>::open(path, map)?;
    let mut log = Vec::new();
    for s in reader.by_ref() {
        if log.len() == *budget {
            return Err(CliError(format!(
                "{}: the calibration logs hold more than {limit} samples, the most calibrate reads (--max-samples; it keeps them in memory, about 480 bytes a sample); a few minutes of motion are enough: give shorter logs",
                path.display()
            )));
        }
        log.push(s?);
    }
    *budget -= log.len();
    Ok((log, reader.faults().clone()))
}

/// What the run does with its result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// `calibrate`: write detector.toml.
    Write,
    /// `check`: report only.
    Check,
}

/// Runs the command.
pub fn run(args: &Args) -> CliResult<()> {
    run_as(args, Mode::Write)
}

/// Runs the calibration and its report; writes detector.toml in [`Mode::Write`].
pub fn run_as(args: &Args, mode: Mode) -> CliResult<()> {
    if !args.robot.given() {
        return Err(CliError(
            "calibrate needs --robot ur5|ur10|puma560 or --urdf FILE".into(),
        ));
    }
    if mode == Mode::Check {
        if let Some(o) = &args.output {
            return Err(CliError(format!(
                "-o {}: check writes no file (it reports on the logs); -o applies to calibrate",
                o.display()
            )));
        }
    }
    let output = args.output();
    if mode == Mode::Write {
        // Checked before any work: the output is never one of the inputs, nor a device.
        let inputs = args
            .free
            .iter()
            .map(|p| ("--free", p.as_path()))
            .chain(args.push.iter().map(|p| ("--push", p.as_path())))
            .chain(args.labels.iter().map(|p| ("--labels", p.as_path())))
            .chain(args.friction.iter().map(|p| ("--friction", p.as_path())))
            .chain(args.layout.iter().map(|p| ("--input", p.as_path())))
            .chain(args.robot.urdf.iter().map(|p| ("--urdf", p.as_path())));
        check_output(&output, inputs)?;
    }
    let arm = args
        .robot
        .arm()?
        .ok_or_else(|| CliError("calibrate needs --robot or --urdf".into()))?;
    // A centre of mass its link cannot carry (inertial origins written in another frame) is
    // moved to the link's midpoint before anything fits against the model.
    let (base, doubts) = robots::com_plausibility::recentred(&arm.model);
    if args.push.len() != args.labels.len() {
        return Err(CliError(format!(
            "{} --push logs but {} --labels files: give one labels file per push log",
            args.push.len(),
            args.labels.len()
        )));
    }
    let layout = args
        .layout
        .as_deref()
        .map(crate::settings::read_input_file)
        .transpose()?;
    let section = args.input.section(layout.as_ref());
    let mut map = args.input.column_map(layout.as_ref())?;
    map.bag.joints.clone_from(&arm.joint_names);
    let friction = match &args.friction {
        Some(p) => FrictionFile::read(p)?.model(FRICTION_SIGN_SCALE),
        None => SmoothStribeck::none(FRICTION_SIGN_SCALE),
    };
    let mut logs: Vec<(Vec<Sample<6>>, Vec<Label>, PathBuf)> = Vec::new();
    let mut repairs = Vec::new();
    let mut budget = args.max_samples;
    for p in &args.free {
        let (log, faults) = read_all(p, &map, &mut budget, args.max_samples)?;
        repairs.push((p.clone(), faults, log.len()));
        logs.push((log, Vec::new(), p.clone()));
    }
    for (p, l) in args.push.iter().zip(&args.labels) {
        let labels = read_labels(l)?;
        let (log, faults) = read_all(p, &map, &mut budget, args.max_samples)?;
        if let (Some(a), Some(b)) = (log.first(), log.last()) {
            check_labels(l, &labels, (a.t, b.t), 6)?;
        }
        repairs.push((p.clone(), faults, log.len()));
        logs.push((log, labels, p.clone()));
    }
    let dt = logs[0].0[1].t - logs[0].0[0].t;
    for (log, _, p) in &logs {
        let d = log[1].t - log[0].t;
        if (d - dt).abs() > 0.01 * dt {
            return Err(CliError(format!(
                "{}: sample period {d} s differs from the first log's {dt} s; calibrate logs of one rate",
                p.display()
            )));
        }
    }
    say!("logs ({} samples per second):", (1.0 / dt).round());
    for (p, faults, n) in &repairs {
        say!("  {}: {n} samples, {faults}", p.display());
    }
    for d in &doubts {
        let link = if d.body < base.joints.len() {
            format!("the segment from joint {} to joint {}", d.body, d.body + 1)
        } else {
            format!("the origin of joint {}'s frame", d.body)
        };
        say!(
            "  body {}: the URDF puts its centre of mass {:.3} m from its link ({link}; at most {:.3} m expected): its inertial origin is probably not in the link's frame; the model correction starts it at the link's midpoint ({:.3}, {:.3}, {:.3}) m",
            d.body, d.distance, d.limit, d.midpoint[0], d.midpoint[1], d.midpoint[2]
        );
    }
    let states = CalibrationOptions::default().joint_states;
    let refs: Vec<(&[Sample<6>], &[Label])> = logs
        .iter()
        .map(|(s, l, _)| (s.as_slice(), l.as_slice()))
        .collect();
    let samples: Vec<&[Sample<6>]> = refs.iter().map(|(s, _)| *s).collect();
    let (limits, raised) = crate::workflow::covering_logs(&arm.limits, &samples, None);
    for line in raised.sentences() {
        say!("  {line}");
    }
    let mut setup = CalibrationSetup::new(base, friction, dt)
        .with_limits(limits)
        .with_spread_sigmas(args.spread_sigmas);
    if args.friction.is_none() {
        setup = setup.identifying_friction();
    }
    if args.identify_torque_gain {
        setup = setup.identifying_torque_gain();
    }
    if let Some(g) = &args.ripple_gear_ratio {
        if g.len() != 6 || g.iter().any(|x| !(x.is_finite() && *x != 0.0)) {
            return Err(CliError(format!(
                "--ripple-gear-ratio: expected 6 non-zero numbers separated by commas, got {g:?}"
            )));
        }
        setup = setup.identifying_ripple(nalgebra::SVector::from_column_slice(g));
    }
    if args.identify_payload {
        setup = setup.identifying_payload();
    }
    if args.identify_armature {
        setup = setup.identifying_armature();
    }
    let options = CalibrationOptions::default();
    let first = calibrate(&setup, &refs, options)?;
    // The torque channel against the URDF's model: a constant or sign shows here, before a
    // model correction could absorb part of it; on the logs without the events the
    // calibration found where none is labelled (a push would be blamed on a constant).
    let found = with_found_events(&refs, &first.excluded);
    let clean = relabelled(&refs, &found);
    let before = diagnose(
        &CalibrationSetup::new(base, friction, dt).with_limits(limits),
        &clean,
        states,
    )?;
    let sentences = before.torque_sentences();
    for line in &sentences {
        say!("  {line}");
    }
    if before.payload_suspected() && !args.identify_payload {
        // Say how heavy the suspected payload is, so that the sentence has its number.
        if let Some(i) = fit_inertial(&setup.identifying_payload(), &clean, states)? {
            match added_payload(&base, &i.model) {
                Some((dm, c)) => say!(
                    "  a fit with a payload on body 6 finds {dm:.2} kg, centre of mass ({:.3}, {:.3}, {:.3}) m in its frame (model residual RMS {:.3} -> {:.3} N·m); calibrate --identify-payload uses it",
                    c[0], c[1], c[2], i.rms_before, i.rms_after
                ),
                None => say!("  a fit with a payload on body 6 finds none: the URDF's masses are more likely off"),
            }
        }
    }
    // The delay against the URDF's model: a model corrected on the late torque would absorb
    // the lag (as would friction fitted on it).
    let delay_sentence = before.delay_sentence();
    let unchecked = before.unchecked_sentence();
    if sentences.is_empty() && delay_sentence.is_none() {
        say!(
            "torque channel: {} torque follows the model's, without delay",
            if unchecked.is_some() {
                "every checked joint's"
            } else {
                "every joint's"
            }
        );
    }
    if let Some(line) = &unchecked {
        say!("  {line}");
    }
    if let Some(line) = &delay_sentence {
        say!("  {line}");
    }
    let delay = if args.identify_torque_delay {
        before.torque_delay()
    } else {
        None
    };
    let lowpass = delay.and(before.torque_lowpass());
    if let Some(d) = delay {
        for (log, _, _) in logs.iter_mut() {
            *log = with_torque_delay(log, d, dt);
        }
        match lowpass {
            Some(t) => {
                setup = setup.with_torque_lowpass(t);
                say!(
                    "calibrating on the logs realigned by the torque delay of {:.0} ms, the model's torque smoothed by the sensor's low-pass of {:.0} ms",
                    1e3 * d,
                    1e3 * t
                );
            }
            None => say!(
                "calibrating on the logs realigned by the torque delay of {:.0} ms",
                1e3 * d
            ),
        }
    }
    let refs: Vec<(&[Sample<6>], &[Label])> = logs
        .iter()
        .map(|(s, l, _)| (s.as_slice(), l.as_slice()))
        .collect();
    let cal = match delay {
        Some(_) => calibrate(&setup, &refs, options)?,
        None => first,
    };
    for e in &cal.excluded {
        let (joint, peak) = e.strongest();
        say!(
            "{}: a force from {:.3} s to {:.3} s where none is labelled (joint {joint}: {peak:.2} N·m, the log's free motion stays within {:.2} N·m there): excluded from the fits and the thresholds; label it if it was a push",
            logs[e.log].2.display(),
            e.t_start,
            e.t_end,
            e.level[joint - 1]
        );
    }
    let startup = if args.startup {
        let free: Vec<&[Sample<6>]> = logs
            .iter()
            .filter(|(_, l, _)| l.is_empty())
            .map(|(s, _, _)| s.as_slice())
            .collect();
        let corrected = setup.with_model(cal.model).with_friction(cal.friction);
        calibrate_startup(&corrected, &free, &cal.calibration, 0.3, 1.5)?
    } else {
        None
    };
    // Each label must show a push: one over a window where nothing pushed would be taken
    // as a force the detector must see.
    let labelled = logs.iter().zip(&cal.pushes).skip(args.free.len());
    for (((_, labels, log), strengths), file) in labelled.zip(&args.labels) {
        for (k, (label, p)) in labels.iter().zip(strengths).enumerate() {
            if !p.seen() {
                let peak = if p.joint == 0 {
                    "no valid sample falls inside it".to_string()
                } else {
                    format!(
                        "its largest LPOB is {:.2} × the collision-free peak (joint {}), not the {} × a push reaches",
                        p.ratio,
                        p.joint,
                        crate::workflow::PUSH_EVIDENCE
                    )
                };
                return Err(CliError(format!(
                    "{}: line {}: the label {}…{} s shows no push in {}: {peak}; correct its times, or remove it",
                    file.display(),
                    k + 2,
                    label.t_start,
                    label.t_end,
                    log.display()
                )));
            }
        }
    }
    let weakest = cal
        .pushes
        .iter()
        .flatten()
        .min_by(|a, b| a.ratio.total_cmp(&b.ratio));
    if let Some(p) = weakest {
        say!(
            "labelled pushes: {}, each above the collision-free noise (the weakest at {:.1} × its peak, joint {})",
            cal.pushes.iter().map(Vec::len).sum::<usize>(),
            p.ratio,
            p.joint
        );
    }
    let c = &cal.calibration;
    // On the torques the identified gain corrects, as observe will check them: a constant
    // found 60 % low lifts them by 1.6, past a limit the logs as read did not reach.
    let samples: Vec<&[Sample<6>]> = refs.iter().map(|(s, _)| *s).collect();
    let (limits, after_gain) =
        crate::workflow::covering_logs(&arm.limits, &samples, cal.torque_gain.as_ref());
    for r in &after_gain.raised {
        if !raised
            .raised
            .iter()
            .any(|b| (b.joint, b.signal) == (r.joint, r.signal))
        {
            say!("  with the identified torque gain, {}", r.sentence());
        }
    }
    let margins = c.margins();
    let finite =
        |v: nalgebra::SVector<f64, 6>| v.map(|x| if x.is_finite() && x < 1e9 { x } else { 1e9 });
    let file = DetectorFile {
        robot: RobotSection {
            builtin: args.robot.robot,
            urdf: args
                .robot
                .urdf
                .as_ref()
                .map(|u| std::fs::canonicalize(u).unwrap_or_else(|_| u.clone())),
            identity: Some(arm.identity()),
        },
        dt,
        filters: FilterSection::default(),
        friction: cal.friction,
        // The corrected model, or the recentred one where nothing corrected it.
        model: (cal.inertial.is_some() || !doubts.is_empty())
            .then(|| InertialParameters::of_chain(&cal.model)),
        payload: None,
        ripple: cal.ripple,
        model_spread: cal.spread,
        supervisor: c.supervisor_options(),
        startup: startup.as_ref().map(|s| s.options),
        input: {
            let mut section = section;
            if let Some(d) = delay {
                section.torque_delay = Some(section.torque_delay.unwrap_or(0.0) + d);
            }
            if let Some(t) = lowpass {
                section.torque_lowpass = Some(t);
            }
            if let Some(k) = cal.torque_gain {
                // On top of a gain the logs were already read with.
                let before = section
                    .torque_gain
                    .unwrap_or(nalgebra::SVector::repeat(1.0));
                section.torque_gain = Some(before.component_mul(&k));
            }
            (section.format != LogFormat::Csv
                || section.resample.is_some()
                || section.torque_gain.is_some()
                || section.torque_delay.is_some()
                || section.torque_lowpass.is_some()
                || section.angle_unit.is_some()
                || section.q_sign.is_some()
                || section.q_offset.is_some())
            .then_some(section)
        },
        limits: (!raised.is_empty() || !after_gain.is_empty()).then(|| limits.joint_limits()),
        stuck: Some(cal.stuck),
        calibration: Some(CalibrationSection {
            logs: logs
                .iter()
                .map(|(_, _, p)| p.display().to_string())
                .collect(),
            lpob_margin_rest: finite(margins.lpob.rest),
            lpob_margin_moving: finite(margins.lpob.moving),
            impact_margin_rest: finite(margins.impact.rest),
            impact_margin_moving: finite(margins.impact.moving),
        }),
    };
    // Checked before anything is written: an invalid result never replaces a good file.
    file.validate(&output)?;
    if mode == Mode::Write {
        let text = file
            .to_toml()
            .map_err(|e| CliError(format!("{}: {e}", output.display())))?;
        write_atomic(&output, text.as_bytes())?;
        DetectorFile::read(&output)?; // and the text parses back as observe will read it
    }
    say!(
        "calibrated on {} logs ({} collision-free, {} with pushes; samples within {PUSH_GUARD_S} s after a push ignored)",
        logs.len(),
        args.free.len(),
        args.push.len()
    );
    if let Some(i) = &cal.inertial {
        say!(
            "model correction: residual RMS on moving joints {:.3} -> {:.3} N·m ({} rows); the URDF's inertial parameters held to ±{:.0} % (the prior the held-out blocks of the logs chose)",
            i.rms_before,
            i.rms_after,
            i.rows,
            100.0 * robots::inertial_id::PRIOR_SCALE * i.prior_widening
        );
    }
    if args.identify_payload {
        if let Some(i) = &cal.inertial {
            match added_payload(&base, &cal.model) {
                Some((dm, c)) => say!(
                    "an unmodelled payload of {dm:.2} kg on body 6, centre of mass ({:.3}, {:.3}, {:.3}) m in its frame (model residual RMS {:.3} -> {:.3} N·m)",
                    c[0], c[1], c[2], i.rms_before, i.rms_after
                ),
                None => say!(
                    "no payload found on body 6 (mass change {:.2} kg)",
                    cal.model.joints[5].mass - base.joints[5].mass
                ),
            }
        }
    }
    if let Some(a) = cal.inertial.as_ref().and_then(|i| i.armature) {
        let a: Vec<String> = a.iter().map(|v| format!("{v:.3}")).collect();
        say!(
            "rotor inertia (armature) per joint: {} kg·m², written in [model] armature",
            a.join(", ")
        );
    }
    if let (Some(r), Some(_)) = (&cal.ripple, &args.ripple_gear_ratio) {
        let a = r.amplitude();
        let shown: Vec<String> = (0..6)
            .filter(|&j| a[j] > 0.0)
            .map(|j| format!("joint {} {:.3} N·m", j + 1, a[j]))
            .collect();
        if shown.is_empty() {
            say!("no torque ripple at once or twice per motor revolution shows in the logs");
        } else {
            say!(
                "torque ripple at once and twice per motor revolution (amplitude, written as [ripple]): {}",
                shown.join(", ")
            );
        }
    }
    if let Some(k) = &cal.torque_gain {
        for (j, g) in k.iter().enumerate() {
            if (g + 1.0).abs() < 1e-9 {
                // Exactly −1 is the sign alone, from the friction (robots::torque_gain).
                say!(
                    "joint {}: the friction in the logged torque pushes with the motion, so its sign is flipped (written as input.torque_gain = -1); the model's torque on this joint is too small beside its friction to give its constant, which is kept",
                    j + 1
                );
            } else if (g - 1.0).abs() > 0.1 {
                say!(
                    "joint {}: the logged torque is {:.3} × the torque the model explains; its {} (written as input.torque_gain)",
                    j + 1,
                    1.0 / g,
                    if *g < 0.0 { "sign is flipped" } else { "constant is probably off" }
                );
            }
        }
    }
    if setup.identify_friction {
        friction_report::report(&cal);
    }
    let row = |name: &str, v: &[f64]| {
        let cells: Vec<String> = v.iter().map(|x| format!("{x:8.3}")).collect();
        say!("  {name:<22}{}", cells.join(""));
    };
    say!(
        "  {:<22}{}",
        "joint",
        (1..=6).map(|j| format!("{j:>8}")).collect::<String>()
    );
    row("N1 rest (N·m)", c.lpob.rest.as_slice());
    row("N1 moving (N·m)", c.lpob.moving.as_slice());
    let e = &c.lpob_envelope;
    if !e.is_constant() {
        // N1 grows with the arm's state (observer_core::envelope): the larger of the rows above
        // and A + the slopes × the state.
        row("envelope A rest (N·m)", e.rest.as_slice());
        row("envelope A moving", e.moving.as_slice());
        row("+ per rad/s", e.speed.as_slice());
        row("+ per N·m dynamic", e.dynamic.as_slice());
        row("+ per N·m change", e.change.as_slice());
        row("+ per N·m gravity", e.gravity.as_slice());
    }
    row("N2 rest (N·m)", c.impact.rest.as_slice());
    row("N2 moving (N·m)", c.impact.moving.as_slice());
    row("margin N1 rest", finite(margins.lpob.rest).as_slice());
    row("margin N1 moving", finite(margins.lpob.moving).as_slice());
    // What the collision-free residual is made of, on the calibrated model.
    let corrected = setup.with_model(cal.model).with_friction(cal.friction);
    let found = with_found_events(&refs, &cal.excluded);
    let clean = relabelled(&refs, &found);
    let budget = residual_budget(
        &corrected,
        &clean,
        CalibrationOptions::default().joint_states,
    )?;
    say!("  residual budget, collision-free LPOB (N·m RMS):");
    let column = |f: fn(&JointBudget) -> f64| budget.iter().map(f).collect::<Vec<f64>>();
    row("moving", &column(|b| b.moving));
    row("  of it noise", &column(|b| b.noise));
    row("  of it model error", &column(|b| b.model_error));
    row("at rest", &column(|b| b.rest));
    row("friction compensated", &column(|b| b.friction));
    if let Some(e) = cal.inertial.as_ref().and_then(|i| i.excitation.as_ref()) {
        // Posterior ÷ prior σ per body coordinate: ≈ 1 the logs said nothing (the URDF's
        // value kept), ≪ 1 the logs determined it.
        say!(
            "  excitation: the logs determine {} of the fit's {} parameter directions; posterior ÷ prior σ per body (1: not excited, URDF kept):",
            e.determined.0,
            e.determined.1
        );
        let body = |f: &dyn Fn(&robots::inertial_id::BodyExcitation) -> f64| {
            e.bodies.iter().map(f).collect::<Vec<f64>>()
        };
        say!(
            "  {:<22}{}",
            "body",
            (1..=6).map(|j| format!("{j:>8}")).collect::<String>()
        );
        row("mass", &body(&|b| b.mass));
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            row(
                &format!("first moment {axis}"),
                &body(&|b| b.first_moment[k]),
            );
        }
        let fold = |b: &robots::inertial_id::BodyExcitation, best: bool| {
            b.inertia.iter().copied().fold(
                if best { f64::INFINITY } else { 0.0 },
                if best { f64::min } else { f64::max },
            )
        };
        row("inertia, best seen", &body(&|b| fold(b, true)));
        row("inertia, least seen", &body(&|b| fold(b, false)));
        if e.bodies.iter().all(|b| fold(b, true) > 0.5) {
            say!(
                "the logs hardly excite any rotational inertia (posterior ≥ 0.5 × prior σ on every body): motions faster than these will show the URDF's inertia errors; record faster calibration motions, or rely on the thresholds' envelope"
            );
        }
    }
    if let Some(s) = &cal.spread {
        let logs: Vec<&[Sample<6>]> = logs.iter().map(|(s, _, _)| s.as_slice()).collect();
        spread_sentence(s, &cal.model, &cal.calibration, &logs);
    }
    if let Some(s) = &startup {
        say!(
            "Eq. 34 from {} onsets: a = {:.3}, b = {:.4} rad/s²",
            s.onsets,
            s.a,
            s.b
        );
    }
    detectable(&cal.model, &cal.calibration, &logs[0].0);
    let st = &cal.stuck;
    let list = |v: &[u32; 6]| {
        v.iter()
            .map(|n| {
                if *n == u32::MAX {
                    "-".to_string()
                } else {
                    n.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    say!(
        "stuck channels: a value repeated bit for bit more often in a row than q [{}], q̇ [{}], τ [{}] is a stuck channel (2 × the longest run in these logs + 2)",
        list(&st.position),
        list(&st.velocity),
        list(&st.torque)
    );
    if mode == Mode::Write {
        say!("wrote {}", output.display());
    }
    Ok(())
}

/// `--spread-sigmas`: `auto` or a number ≥ 0.
fn spread_sigmas(s: &str) -> Result<SpreadSigmas, String> {
    if s == "auto" {
        return Ok(SpreadSigmas::Auto);
    }
    match s.parse::<f64>() {
        Ok(u) if u.is_finite() && u >= 0.0 => Ok(SpreadSigmas::Fixed(u)),
        _ => Err(format!("{s}: expected `auto` or a number ≥ 0")),
    }
}

/// Where the logs leave the model's rest torque uncertain: per joint, its spread σ at the logs'
/// poses and elsewhere, and the joints where U σ elsewhere (the U N1 grows by, else
/// [`SPREAD_SIGMAS`]) exceeds the smallest N1, which a motion to those poses may then cross.
fn spread_sentence(
    spread: &robots::gravity_spread::RestTorqueSpread<f64, 6>,
    model: &robots::SerialChain<f64, 6>,
    c: &observer_core::Calibration<f64, 6>,
    logs: &[&[Sample<6>]],
) {
    let cov = crate::workflow::spread_coverage(spread, model, logs);
    let sigmas = c.lpob_envelope.spread.max();
    let u = if sigmas > 0.0 { sigmas } else { SPREAD_SIGMAS };
    let fmt = |v: &[f64; 6]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    say!(
        "the model's torque at rest is uncertain by (1σ, N·m per joint) [{}] at the logs' poses and up to [{}] at {:.0} % of poses across the joints' turns",
        fmt(&cov.at_logs),
        fmt(&cov.elsewhere),
        100.0 * crate::workflow::COVERAGE_QUANTILE
    );
    let rest = |i: usize| crate::workflow::smallest_n1(c, i);
    let matters = crate::workflow::spread_matters(&cov, c, u);
    let short: Vec<String> = (0..6)
        .filter(|&i| matters[i])
        .map(|i| {
            format!(
                "joint {} ({:.2} against its smallest N1 {:.2} N·m)",
                i + 1,
                u * cov.elsewhere[i],
                rest(i)
            )
        })
        .collect();
    if sigmas > 0.0 {
        let most = if short.is_empty() {
            String::new()
        } else {
            format!(": most on {}", short.join(", "))
        };
        let on: Vec<String> = (0..6)
            .filter(|&i| c.lpob_envelope.spread[i] > 0.0)
            .map(|i| (i + 1).to_string())
            .collect();
        let joints = if on.len() == 1 { "joint" } else { "joints" };
        say!(
            "N1 grows by {sigmas} σ of it on {joints} {} where the arm leaves the logs' poses{most}",
            on.join(", ")
        );
    } else if !short.is_empty() {
        say!(
            "the logs do not cover the poses where {u} σ of it exceeds the smallest N1: {}; a motion there may raise false alarms: record calibration motions there, or calibrate with --spread-sigmas auto (N1 then grows by {u} σ of it on those joints)",
            short.join(", ")
        );
    }
}

/// The smallest external torque each joint can detect (N1 moving and at rest), and the
/// smallest force at the tool flange that is detected whatever its direction, at the first
/// log's mean pose: min over directions d of max_j |(Jᵀd)_j| / N1_j, inverted.
fn detectable(
    model: &robots::SerialChain<f64, 6>,
    c: &observer_core::Calibration<f64, 6>,
    log: &[Sample<6>],
) {
    let n1 = c.lpob.moving;
    say!(
        "smallest detectable external torque (N1 moving; at rest): {}{}",
        (0..6)
            .map(|j| format!("joint {} {:.2}; {:.2} N·m", j + 1, n1[j], c.lpob.rest[j]))
            .collect::<Vec<_>>()
            .join(", "),
        if c.lpob_envelope.is_constant() {
            ""
        } else {
            " (N1 grows with the motion by the envelope above)"
        }
    );
    let q = log
        .iter()
        .fold(nalgebra::SVector::<f64, 6>::zeros(), |a, s| a + s.q)
        / log.len().max(1) as f64;
    let mut data = robots::ChainData::new();
    robots::kinematics::forward_kinematics(model, &mut data, &q);
    let jac = robots::kinematics::point_jacobian(&data, 6, &nalgebra::Vector3::zeros());
    let linear = jac.fixed_rows::<3>(3).into_owned();
    // Directions on a Fibonacci sphere: 2000 of them put every direction within 3°.
    let k = 2000;
    let mut worst = f64::INFINITY;
    for i in 0..k {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / k as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = i as f64 * std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let d = nalgebra::Vector3::new(r * phi.cos(), r * phi.sin(), z);
        let tau = linear.transpose() * d;
        let seen = (0..6).map(|j| tau[j].abs() / n1[j]).fold(0.0, f64::max);
        worst = worst.min(seen);
    }
    if worst > 0.0 && worst.is_finite() {
        say!(
            "smallest force at the tool flange detected in every direction (moving, at the mean pose of the first log): {:.1} N",
            1.0 / worst
        );
    }
}

/// The payload the corrected model's last body gained over the URDF's: its mass and its centre
/// of mass in the last body's frame, if it gained more than 0.5 kg.
fn added_payload(
    base: &robots::SerialChain<f64, 6>,
    corrected: &robots::SerialChain<f64, 6>,
) -> Option<(f64, nalgebra::Vector3<f64>)> {
    let (before, after) = (&base.joints[5], &corrected.joints[5]);
    let dm = after.mass - before.mass;
    (dm > 0.5).then(|| (dm, (after.com * after.mass - before.com * before.mass) / dm))
}
