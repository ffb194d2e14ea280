//! The calibration as one operation: logs in, a detector and its report out. `tauwatch
//! calibrate` and `check`, Python's `calibrate` and the tests all call [`calibrate`]; they
//! only present its [`CalibrationReport`] and write its [`DetectorFile`].

mod error;
mod file;
mod findings;
mod inputs;
pub mod report;

pub use error::CalibrateError;
pub use inputs::{CalibrationInputs, CalibrationLog, MAX_CALIBRATION_SAMPLES};
use report::*;

use std::borrow::Cow;

use nalgebra::SVector;
use observer_core::CalibrationOptions;
use robots::model::friction::SmoothStribeck;

use crate::log::{ChannelCorrection, Label, Sample};
use crate::settings::{DetectorFile, IdentificationOptions};
use crate::workflow::{
    calibrate_startup, covering_logs, diagnose, fit_detector, fit_inertial, relabelled,
    residual_budget, with_found_events, CalibrationSetup, FRICTION_SIGN_SCALE,
};

/// A calibration's outcome: the detector to write, and what was found on the way.
#[derive(Clone, Debug)]
pub struct CalibrationOutcome {
    /// The detector, checked as `observe` will read it.
    pub file: DetectorFile,
    /// The findings, in order.
    pub report: CalibrationReport,
}

/// Calibrates a detector on `inputs` with the choices `options`: the model's correction, the
/// friction where no sweeps gave it, the thresholds by the documented rule, and whatever
/// `options` asks to identify; the report says what was found and what the file applies.
///
/// # Errors
/// [`CalibrateError`]: logs of different rates or too short, invalid options, a label that
/// shows no push, a fit that fails (named), a result that fails the file's checks.
pub fn calibrate(
    inputs: &CalibrationInputs,
    options: &IdentificationOptions,
) -> Result<CalibrationOutcome, CalibrateError> {
    let dt = inputs.period()?;
    let mut report = CalibrationReport::default();
    let mut say = |f: Finding| report.findings.push(f);
    say(Finding::Logs(LogsRead {
        rate: 1.0 / dt,
        logs: (inputs.logs.iter())
            .map(|l| LogRead {
                path: l.path.display().to_string(),
                samples: l.samples.len(),
                repairs: l.repairs.clone(),
            })
            .collect(),
    }));
    // A centre of mass its link cannot carry (inertial origins written in another frame) is
    // moved to the link's midpoint before anything fits against the model.
    let (base, doubts) = robots::identify::com_plausibility::recentred(&inputs.arm.model);
    for d in &doubts {
        say(Finding::CentreOfMass(CentreOfMass {
            body: d.body,
            last: d.body >= base.joints.len(),
            distance: d.distance,
            limit: d.limit,
            midpoint: d.midpoint.into(),
        }));
    }
    let states = CalibrationOptions::default().joint_states;
    // The logs as read, borrowed: copied only where the torque delay realigns them.
    let mut logs: Vec<Cow<'_, [Sample<6>]>> = (inputs.logs.iter())
        .map(|l| Cow::Borrowed(l.samples.as_slice()))
        .collect();
    let labels: Vec<&[Label]> = inputs.logs.iter().map(CalibrationLog::labels).collect();
    let samples: Vec<&[Sample<6>]> = logs.iter().map(|l| &**l).collect();
    let (limits, raised) = covering_logs(&inputs.arm.limits, &samples, None);
    if !raised.is_empty() {
        say(Finding::Limits(raised.clone()));
    }
    let friction = inputs
        .friction
        .unwrap_or_else(|| SmoothStribeck::none(FRICTION_SIGN_SCALE));
    let mut setup = CalibrationSetup::new(base, friction, dt)
        .with_limits(limits)
        .with_spread_sigmas(options.spread_sigmas);
    if inputs.friction.is_none() {
        setup = setup.identifying_friction();
    }
    if options.identify_torque_gain {
        setup = setup.identifying_torque_gain();
    }
    if let Some(g) = &options.ripple_gear_ratio {
        if g.len() != 6 || g.iter().any(|x| !(x.is_finite() && *x != 0.0)) {
            return Err(CalibrateError::RippleGearRatio {
                joints: 6,
                given: g.clone(),
            });
        }
        setup = setup.identifying_ripple(SVector::from_column_slice(g));
    }
    if options.identify_payload {
        setup = setup.identifying_payload();
    }
    if options.identify_armature {
        setup = setup.identifying_armature();
    }
    let threshold_options = CalibrationOptions::default();
    let first = fit_detector(&setup, &pair(&logs, &labels), threshold_options)?;
    // The torque channel against the URDF's model: a constant or sign shows here, before a
    // model correction could absorb part of it; on the logs without the events the
    // calibration found where none is labelled (a push would be blamed on a constant).
    let found = with_found_events(&pair(&logs, &labels), &first.excluded);
    let clean = relabelled(&pair(&logs, &labels), &found);
    let before = diagnose(
        &CalibrationSetup::new(base, friction, dt).with_limits(limits),
        &clean,
        states,
    )?;
    let mut channel = TorqueChannel::new(
        &before,
        options.identify_torque_gain,
        options.identify_torque_delay,
    );
    if before.payload_suspected() && !options.identify_payload {
        // How heavy the suspected payload is, so that the sentence has its number.
        if let Some(i) = fit_inertial(&setup.identifying_payload(), &clean, states)? {
            channel.suspected_payload = Some(SuspectedPayload {
                found: added_payload(&base, &i.model).map(|(dm, c)| (dm, c.into())),
                rms: (i.rms_before, i.rms_after),
            });
        }
    }
    say(Finding::TorqueChannel(channel));
    // The delay against the URDF's model: a model corrected on the late torque would absorb
    // the lag (as would friction fitted on it).
    let delay = before
        .torque_delay()
        .filter(|_| options.identify_torque_delay);
    let lowpass = delay.and(before.torque_lowpass());
    if let Some(d) = delay {
        for log in logs.iter_mut() {
            *log = Cow::Owned(ChannelCorrection::torque_delay(d).log(log, dt));
        }
        if let Some(t) = lowpass {
            setup = setup.with_torque_lowpass(t);
        }
        say(Finding::RealignedByDelay(RealignedByDelay {
            delay: d,
            lowpass,
        }));
    }
    let cal = match delay {
        Some(_) => fit_detector(&setup, &pair(&logs, &labels), threshold_options)?,
        None => first,
    };
    for e in &cal.excluded {
        let (joint, peak) = e.strongest();
        say(Finding::UnlabelledForce(UnlabelledForce {
            log: inputs.logs[e.log].path.display().to_string(),
            t_start: e.t_start,
            t_end: e.t_end,
            joint,
            peak,
            level: e.level[joint - 1],
        }));
    }
    let free = inputs.logs.iter().filter(|l| l.labels.is_none()).count();
    let startup = if options.startup {
        let free: Vec<&[Sample<6>]> = (logs.iter().zip(&inputs.logs))
            .filter(|(_, l)| l.labels.is_none())
            .map(|(s, _)| &**s)
            .collect();
        let corrected = setup.with_model(cal.model).with_friction(cal.friction);
        calibrate_startup(&corrected, &free, &cal.calibration, 0.3, 1.5)?
    } else {
        None
    };
    check_pushes(inputs, &cal.pushes)?;
    if let Some(p) = (cal.pushes.iter().flatten()).min_by(|a, b| a.ratio.total_cmp(&b.ratio)) {
        say(Finding::LabelledPushes(LabelledPushes {
            count: cal.pushes.iter().map(Vec::len).sum(),
            weakest: p.ratio,
            joint: p.joint,
        }));
    }
    // On the torques the identified gain corrects, as observe will check them: a constant
    // found 60 % low lifts them by 1.6, past a limit the logs as read did not reach.
    let samples: Vec<&[Sample<6>]> = logs.iter().map(|l| &**l).collect();
    let (limits, after_gain) =
        covering_logs(&inputs.arm.limits, &samples, cal.torque_gain.as_ref());
    for r in &after_gain.raised {
        if !(raised.raised.iter()).any(|b| (b.joint, b.signal) == (r.joint, r.signal)) {
            say(Finding::LimitWithGain(*r));
        }
    }
    let file = file::detector_file(
        inputs,
        options,
        &cal,
        &file::Applied {
            dt,
            recentred: !doubts.is_empty(),
            delay,
            lowpass,
            limits: (!raised.is_empty() || !after_gain.is_empty()).then_some(limits),
            startup: startup.as_ref().map(|s| s.options),
        },
    );
    // Checked before anything is written: an invalid result never replaces a good file.
    file.validate(&inputs.destination)?;
    say(Finding::CalibratedOn(CalibratedOn {
        free,
        push: inputs.logs.len() - free,
    }));
    findings::model(&mut say, &base, &cal, options, setup.identify_friction);
    let corrected = setup.with_model(cal.model).with_friction(cal.friction);
    findings::thresholds(&mut say, &cal);
    // What the collision-free residual is made of, on the calibrated model.
    let found = with_found_events(&pair(&logs, &labels), &cal.excluded);
    let budget = residual_budget(
        &corrected,
        &relabelled(&pair(&logs, &labels), &found),
        states,
    )?;
    say(Finding::ResidualBudget(findings::budget(&budget)));
    if let Some(e) = cal.inertial.as_ref().and_then(|i| i.excitation.as_ref()) {
        say(Finding::Excitation(findings::excitation(e)));
    }
    if let Some(s) = &cal.spread {
        say(Finding::RestTorqueSpread(findings::spread(
            s, &cal, &samples,
        )));
    }
    if let Some(s) = &startup {
        say(Finding::Startup(StartupCorrection {
            onsets: s.onsets,
            a: s.a,
            b: s.b,
        }));
    }
    say(Finding::Detectable(findings::detectable(&cal, &logs[0])));
    say(Finding::StuckChannels(StuckChannels {
        position: cal.stuck.position.to_vec(),
        velocity: cal.stuck.velocity.to_vec(),
        torque: cal.stuck.torque.to_vec(),
    }));
    Ok(CalibrationOutcome { file, report })
}

/// Each log with its labels.
fn pair<'a>(
    logs: &'a [Cow<'_, [Sample<6>]>],
    labels: &[&'a [Label]],
) -> Vec<(&'a [Sample<6>], &'a [Label])> {
    logs.iter()
        .map(|l| &**l)
        .zip(labels.iter().copied())
        .collect()
}

/// Each label must show a push: one over a window where nothing pushed would be taken as a
/// force the detector must see.
fn check_pushes(
    inputs: &CalibrationInputs,
    pushes: &[Vec<crate::workflow::PushStrength>],
) -> Result<(), CalibrateError> {
    for (log, strengths) in inputs.logs.iter().zip(pushes) {
        let Some((file, labels)) = &log.labels else {
            continue;
        };
        for (k, (label, p)) in labels.iter().zip(strengths).enumerate() {
            if !p.seen() {
                let why = if p.joint == 0 {
                    "no valid sample falls inside it".to_string()
                } else {
                    format!(
                        "its largest LPOB is {:.2} × the collision-free peak (joint {}), not the {} × a push reaches",
                        p.ratio,
                        p.joint,
                        crate::workflow::PUSH_EVIDENCE
                    )
                };
                return Err(CalibrateError::NoPush {
                    labels: file.clone(),
                    line: k + 2,
                    t_start: label.t_start,
                    t_end: label.t_end,
                    log: log.path.clone(),
                    why,
                });
            }
        }
    }
    Ok(())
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
