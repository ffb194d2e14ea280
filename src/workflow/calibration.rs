//! The thresholds (N1, N2 per joint and joint state) and the inertial correction, from
//! collision-free and labelled push logs replayed through the observers alone.

use observer_core::{
    Calibration, CalibrationError, CalibrationOptions, Calibrator, JointStateOptions, JointStates,
    Motion, ObserverOptions, ObserverStart, RepeatTracker, SampleRole, StuckLimits,
};
use robots::dynamics::rest_torque_spread::RestTorqueSpread;
use robots::identify::inertial::{FrictionDelta, InertialCorrection, InertialFit};
use robots::model::friction::SmoothStribeck;
use robots::model::ripple::TorqueRipple;
use robots::SerialChain;

use super::contamination::FoundEvent;
use super::coverage::{spread_coverage, spread_matters};
use super::push_check::{push_strengths, PushStrength};
use super::roles::{role_at, EXCLUDED, PUSH_GUARD_S};
use super::{CalibrationSetup, SpreadSigmas, WorkflowError};
use crate::log::{ChannelCorrection, Label, Sample};
use filters::paper::ObserverError;
use observer_core::thresholds::SPREAD_SIGMAS;

/// The identification fits (model, friction, gains, ripple, the torque channel's delay) take a
/// joint's rows from this many sign scales ε up, where the compensation's smoothed sign is
/// within 4 % of ±1 (tanh 2 = 0.964). Slower, a joint crawls where a real drive's friction
/// (breakaway, the controller's own friction feed-forward with its own smoothing) is least like
/// the compensation's tanh; those rows are left to the thresholds, which see them from ε up
/// (`JointStateOptions::standstill_speed`). On the reallike `sensor_delay` logs, fitting from
/// ε up moved the sensor's split from 62 + 14 ms to 51 + 24 ms (true: 61 + 11.7).
pub const FIT_SPEED_IN_EPSILON: f64 = 2.0;

/// Replays `log` through the setup's observers and hands each sample to `f` with its LPOB
/// residual, which joints' rows a fit may use, and, where the sample starts a segment (the
/// log's first sample, or the first after a gap), how the monitor's observers start there: the
/// fit (re)starts its filters alike, so it needs no call of its own at a log's start.
/// A row counts where it is collision-free (outside the labelled pushes and their decay, no
/// input fault) and its joint has been moving for longer than the transition hold (a joint at
/// rest is held by static friction with any torque up to its breakaway value), at no less than
/// [`FIT_SPEED_IN_EPSILON`] × the friction compensation's sign scale ε.
///
/// # Errors
/// [`WorkflowError::Observer`] for an invalid period.
pub fn each_free_moving<const N: usize>(
    setup: &CalibrationSetup<N>,
    log: &[Sample<N>],
    labels: &[Label],
    states: JointStateOptions<f64>,
    mut f: impl FnMut(&Sample<N>, &nalgebra::SVector<f64, N>, &[bool; N], Option<ObserverStart>),
) -> Result<(), WorkflowError> {
    let mut m = setup.residuals()?;
    // On the log's clock, as a replay is: a log that does not start at 0 is no gap.
    if let Some(first) = log.first() {
        m.set_start_time(first.t).map_err(ObserverError::from)?;
    }
    let fit_speed = setup.friction.epsilon * FIT_SPEED_IN_EPSILON;
    let mut js = JointStates::<f64, N>::new(JointStateOptions {
        standstill_speed: states.standstill_speed.max(fit_speed.min()),
        ..states
    });
    // A rejected sample (a logger's `nan`) reaches the fits as the last valid one, as the
    // monitor bridges it, and gives no rows: the fits' own filters run on every sample.
    let mut last_valid: Option<Sample<N>> = None;
    let mut first = true;
    m.step_block(log, |s, out| {
        let s = match (out.fault, &last_valid) {
            (None, _) => {
                last_valid = Some(*s);
                *s
            }
            (Some(_), Some(held)) => Sample { t: s.t, ..*held },
            (Some(_), None) => return,
        };
        let s = &s;
        // A segment starts at the log's first sample and after each gap: the monitor's
        // observers restart there, so the fits' own filters must too (else they carry the
        // state from before the gap into rows whose residual starts afresh), and every joint
        // counts as just started.
        let segment_start = if first {
            first = false;
            Some(ObserverStart::SteadyState)
        } else {
            out.gap
                .map(|_| ObserverStart::restart(&s.qd, ObserverStart::SteadyState))
        };
        if segment_start.is_some() {
            js.reset();
        }
        js.step(s.t, &s.qd);
        let free =
            out.fault.is_none() && role_at(s.t, labels, PUSH_GUARD_S) == SampleRole::CollisionFree;
        let rows: [bool; N] =
            core::array::from_fn(|i| free && js.settled_moving(i) && s.qd[i].abs() >= fit_speed[i]);
        f(s, &out.lpob, &rows, segment_start);
    });
    Ok(())
}

/// The outcome of [`fit_detector`](super::fit_detector).
#[derive(Clone, Debug)]
pub struct Calibrated<const N: usize> {
    /// The arm model with its masses and centres of mass corrected from the collision-free
    /// samples (the model the monitor should run).
    pub model: SerialChain<f64, N>,
    /// The friction compensation the monitor should run: the setup's, or the identified one.
    pub friction: SmoothStribeck<f64, N>,
    /// The identified gain per joint of the logged torque (`[input] torque_gain`), if asked
    /// for: the thresholds were calibrated on the torques it corrects.
    pub torque_gain: Option<nalgebra::SVector<f64, N>>,
    /// The inertial correction applied, if there were moving samples to fit it.
    pub inertial: Option<InertialCorrection<N>>,
    /// The torque ripple the monitor should run: the setup's, plus the identified one.
    pub ripple: Option<TorqueRipple<N>>,
    /// What the inertial fit left unknown of the model's torque at rest, which N1 grows with
    /// (`[model_spread]`), if there was a fit.
    pub spread: Option<RestTorqueSpread<f64, N>>,
    /// The thresholds, computed with the corrected model.
    pub calibration: Calibration<f64, N>,
    /// Per log and label, how far the push rose above the collision-free noise.
    pub pushes: Vec<Vec<PushStrength>>,
    /// The events found in logs said to be free of them, and excluded from every fit and
    /// threshold ([`super::contamination`]).
    pub excluded: Vec<FoundEvent<N>>,
    /// The stuck-channel limits for logs like these ([`stuck_limits`]).
    pub stuck: StuckLimits<N>,
}

/// The stuck-channel limits for logs like `logs`: [`StuckLimits::from_longest`] of the longest
/// run of bit-identical values each channel shows in them (their resolution and noise).
pub fn stuck_limits<const N: usize>(logs: &[(&[Sample<N>], &[Label])]) -> StuckLimits<N> {
    let mut runs = RepeatTracker::<f64, N>::new();
    for (log, _) in logs {
        runs.restart();
        for s in *log {
            runs.observe(&s.q, &s.qd, &s.tau);
        }
    }
    StuckLimits::from_longest(&runs.longest())
}

/// Fits the inertial correction ([`robots::identify::inertial`]) on the collision-free samples of the
/// logs: LPOB residual rows of joints that have been moving for longer than the transition
/// hold.
///
/// # Errors
/// [`WorkflowError::Observer`] for an invalid period.
pub fn fit_inertial<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    states: JointStateOptions<f64>,
) -> Result<Option<InertialCorrection<N>>, WorkflowError> {
    fit_inertial_on(setup, logs, states, [true; N])
}

/// [`fit_inertial`] on the rows of the joints `joints` marks only.
fn fit_inertial_on<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    states: JointStateOptions<f64>,
    joints: [bool; N],
) -> Result<Option<InertialCorrection<N>>, WorkflowError> {
    let dt = setup.dt;
    let lp = filters::LowPass1::from_cutoff_hz(filters::paper::LPOB_CUTOFF_HZ, dt)
        .map_err(ObserverError::from)?;
    let method = ObserverOptions::<f64, N>::new(dt).discretization;
    let mut fit = InertialFit::new(&setup.model, lp, dt, method).map_err(ObserverError::from)?;
    if setup.identify_friction {
        fit = fit
            .with_friction(lp, dt, method, &setup.friction)
            .map_err(ObserverError::from)?;
    }
    if setup.identify_payload {
        fit = fit.with_payload(super::PAYLOAD_PRIOR);
    }
    if let Some(gears) = setup.identify_ripple {
        fit = fit
            .with_ripple(lp, dt, method, gears)
            .map_err(ObserverError::from)?;
    }
    if setup.identify_armature {
        fit = fit
            .with_armature(lp, dt, method)
            .map_err(ObserverError::from)?;
    }
    if setup.identify_torque_gain {
        fit = fit
            .with_torque_gain(lp, dt, method, setup.friction.epsilon)
            .map_err(ObserverError::from)?;
    }
    for (log, labels) in logs {
        each_free_moving(
            setup,
            log,
            labels,
            states,
            |s, lpob, rows, segment_start| {
                if let Some(start) = segment_start {
                    fit.restart(start);
                }
                let rows: [bool; N] = core::array::from_fn(|i| rows[i] && joints[i]);
                fit.add(&s.q, &s.qd, &s.tau, lpob, &rows)
            },
        )?;
    }
    Ok(fit.solve())
}

/// The identification on the logs as labelled: the inertial correction, with the friction,
/// gains, ripple and payload the setup asks for, on the collision-free moving rows.
///
/// # Errors
/// As [`fit_inertial`], and [`WorkflowError::Calibration`] for invalid options (named).
pub(super) fn identify<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    options: CalibrationOptions<f64>,
) -> Result<Option<InertialCorrection<N>>, WorkflowError> {
    // The caller's options as given: the floors derived from them take their maximum with
    // them, which would pass a NaN or negative one over in silence.
    options.validate().map_err(CalibrationError::from)?;
    if setup.identify_torque_gain && setup.identify_payload {
        fit_gains_and_payload(setup, logs, options.joint_states)
    } else {
        fit_inertial(setup, logs, options.joint_states)
    }
}

/// What an identification changes of the setup: the monitor's model, friction and ripple,
/// and the torque gain its logs are to be corrected by.
pub(super) struct Identified<const N: usize> {
    /// The setup with the corrected model, friction and ripple.
    pub setup: CalibrationSetup<N>,
    /// The identified torque gain, if any.
    pub torque_gain: Option<nalgebra::SVector<f64, N>>,
}

impl<const N: usize> Identified<N> {
    /// `setup` corrected by `inertial`.
    pub fn new(setup: &CalibrationSetup<N>, inertial: Option<&InertialCorrection<N>>) -> Self {
        let corrected = inertial.map_or(setup.model, |g| g.model);
        let friction = match inertial.and_then(|g| g.friction_delta) {
            Some(delta) => identified_friction(&setup.friction, &delta),
            None => setup.friction,
        };
        let torque_gain = inertial
            .and_then(|g| g.torque_gain)
            .map(nalgebra::SVector::from);
        let ripple = match (setup.ripple, inertial.and_then(|g| g.ripple)) {
            (Some(given), Some(found)) => Some(TorqueRipple {
                sin1: given.sin1 + found.sin1,
                cos1: given.cos1 + found.cos1,
                sin2: given.sin2 + found.sin2,
                cos2: given.cos2 + found.cos2,
                ..given
            }),
            (given, found) => found.or(given),
        };
        Self {
            setup: setup
                .with_model(corrected)
                .with_friction(friction)
                .with_ripple(ripple),
            torque_gain,
        }
    }

    /// The logs with their torques corrected by the identified gain (none: as given).
    pub fn logs<'a>(
        &self,
        logs: &[(&'a [Sample<N>], &'a [Label])],
    ) -> Vec<(std::borrow::Cow<'a, [Sample<N>]>, &'a [Label])> {
        logs.iter()
            .map(|(log, labels)| {
                let log = match &self.torque_gain {
                    Some(k) => {
                        std::borrow::Cow::Owned(ChannelCorrection::torque_gain(k).values_of(log))
                    }
                    None => std::borrow::Cow::Borrowed(*log),
                };
                (log, *labels)
            })
            .collect()
    }
}

/// The thresholds on the logs as labelled, with the model `inertial` corrects.
///
/// # Errors
/// As [`super::calibrate`].
pub(super) fn calibrate_with<const N: usize>(
    setup: &CalibrationSetup<N>,
    inertial: Option<InertialCorrection<N>>,
    logs: &[(&[Sample<N>], &[Label])],
    options: CalibrationOptions<f64>,
) -> Result<Calibrated<N>, WorkflowError> {
    options.validate().map_err(CalibrationError::from)?;
    let Identified {
        setup: corrected_setup,
        torque_gain,
    } = Identified::new(setup, inertial.as_ref());
    let corrected = corrected_setup.model;
    let friction = corrected_setup.friction;
    let ripple = corrected_setup.ripple;
    // At a pose no calibration log reached, the fitted model is only as good as the prior
    // left it: N1 grows with that spread there (`observer_core::thresholds`).
    let spread = inertial
        .as_ref()
        .and_then(|g| RestTorqueSpread::from_covariance(&corrected, &g.rest_covariance));
    // The thresholds, and what each push shows against them, on the torques they correct.
    let scaled: Vec<(Vec<Sample<N>>, &[Label])> = match torque_gain {
        Some(k) => logs
            .iter()
            .map(|(log, labels)| (ChannelCorrection::torque_gain(&k).values_of(log), *labels))
            .collect(),
        None => Vec::new(),
    };
    let refs: Vec<(&[Sample<N>], &[Label])> = match torque_gain {
        Some(_) => scaled.iter().map(|(l, b)| (l.as_slice(), *b)).collect(),
        None => logs.to_vec(),
    };
    let options = CalibrationOptions {
        envelope_dynamic_floor: options
            .envelope_dynamic_floor
            .max(inertia_left_uncertain(inertial.as_ref())),
        // One row's change of the model torque (see `CalibrationOptions::envelope_change_floor`).
        // A hold of 0 has no change to scale (Δ is 0).
        envelope_change_floor: if options.envelope_hold > 0.0 {
            options
                .envelope_change_floor
                .max(setup.dt / options.envelope_hold)
        } else {
            options.envelope_change_floor
        },
        ..options
    };
    // N1 grows with the spread as the setup asks; `Auto` only where the logs leave the model
    // uncertain enough elsewhere to cross N1 (`workflow::coverage`). σ costs a kinematics pass
    // per pose step, so the replay carries the spread only where N1 grows with it.
    let with_spread = |u: f64, joints: [bool; N]| {
        let replayed = corrected_setup.with_spread(spread.filter(|_| u > 0.0));
        let options = CalibrationOptions {
            envelope_spread: u,
            ..options
        };
        thresholds_on(&replayed, &refs, options, joints).map(|c| (replayed, c))
    };
    let (replayed, calibration) = match (setup.spread_sigmas, &spread) {
        (SpreadSigmas::Fixed(u), _) => with_spread(u, [true; N])?,
        (SpreadSigmas::Auto, None) => with_spread(0.0, [true; N])?,
        (SpreadSigmas::Auto, Some(s)) => {
            let first = with_spread(0.0, [true; N])?;
            let samples: Vec<&[Sample<N>]> = refs.iter().map(|(l, _)| *l).collect();
            let cov = spread_coverage(s, &corrected, &samples);
            let matters = spread_matters(&cov, &first.1, SPREAD_SIGMAS);
            if matters.contains(&true) {
                with_spread(SPREAD_SIGMAS, matters)?
            } else {
                first
            }
        }
    };
    // What each labelled push shows (the events excluded here are no pushes).
    let user: Vec<Vec<Label>> = refs
        .iter()
        .map(|(_, b)| b.iter().filter(|l| l.kind != EXCLUDED).cloned().collect())
        .collect();
    let user_refs: Vec<(&[Sample<N>], &[Label])> = refs
        .iter()
        .zip(&user)
        .map(|((l, _), b)| (*l, b.as_slice()))
        .collect();
    let pushes = push_strengths(&replayed, &user_refs, &calibration, options.joint_states)?;
    Ok(Calibrated {
        model: corrected,
        friction,
        torque_gain,
        inertial,
        ripple,
        spread,
        calibration,
        pushes,
        excluded: Vec::new(),
        stuck: stuck_limits(logs),
    })
}

/// The torque gains and a payload together. The gains-first fit can take only their signs
/// when a payload is looked for (a tool's torque on the proximal joints would be taken as their
/// constants), and a joint whose torque is mostly the tool's (a wrist without friction) shows
/// no sign at all against the URDF's model, while its flipped rows would mislead the payload's
/// fit. So: the payload is fitted on the joints whose channel the URDF's model establishes
/// (the slope beyond friction, the friction's own sign, or a plain correlation ≥
/// `MIN_GAIN_CORRELATION`), their signs corrected; every joint's gain is then fitted against
/// that model, where the tool's torque is explained; and the model once more on the logs
/// corrected by those gains, on every joint, which the thresholds then see.
///
/// # Errors
/// As [`fit_inertial`].
fn fit_gains_and_payload<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    states: JointStateOptions<f64>,
) -> Result<Option<InertialCorrection<N>>, WorkflowError> {
    let d = super::diagnose(setup, logs, states)?;
    let established: [bool; N] = core::array::from_fn(|j| {
        let (g, p) = (&d.gains[j], &d.joints[j]);
        g.slope_identified()
            || g.friction_says_flipped()
            || p.correlation.abs() >= robots::identify::inertial::MIN_GAIN_CORRELATION
    });
    let signs = nalgebra::SVector::<f64, N>::from_fn(|j, _| {
        let (g, p) = (&d.gains[j], &d.joints[j]);
        if !established[j] {
            1.0
        } else if g.slope_identified() || g.friction_says_flipped() {
            g.correction().signum()
        } else {
            p.slope.signum()
        }
    });
    let corrected_by = |k: &nalgebra::SVector<f64, N>| -> Vec<(Vec<Sample<N>>, &[Label])> {
        logs.iter()
            .map(|(log, labels)| (ChannelCorrection::torque_gain(k).values_of(log), *labels))
            .collect()
    };
    let plain = CalibrationSetup {
        identify_torque_gain: false,
        ..*setup
    };
    let signed = corrected_by(&signs);
    let Some(first) = fit_inertial_on(&plain, &as_refs(&signed), states, established)? else {
        return Ok(None);
    };
    let against = CalibrationSetup {
        identify_payload: false,
        ..setup.with_model(first.model)
    };
    let kappa = match fit_inertial(&against, &as_refs(&signed), states)?.and_then(|g| g.torque_gain)
    {
        Some(k) => signs.component_mul(&nalgebra::SVector::from(k)),
        None => signs,
    };
    let corrected = corrected_by(&kappa);
    let mut last = fit_inertial(&plain, &as_refs(&corrected), states)?;
    if let Some(g) = last.as_mut() {
        g.torque_gain = Some(kappa.into());
    }
    Ok(last)
}

/// Borrowed views of owned logs and their labels.
fn as_refs<'a, const N: usize>(
    v: &'a [(Vec<Sample<N>>, &'a [Label])],
) -> Vec<(&'a [Sample<N>], &'a [Label])> {
    v.iter().map(|(l, b)| (l.as_slice(), *b)).collect()
}

/// The relative uncertainty the calibration leaves on the model's rotational inertia, the least
/// dynamic-torque slope of N1's envelope: the inertial prior's width (10 % of each parameter's
/// scale, times the widening the logs chose) times how little the logs taught of it, the mean
/// over the bodies of their best-seen inertia coordinate's posterior ÷ prior σ (1: not excited
/// at all, as on every reallike session). Calibration motions that leave the inertia at its
/// prior say nothing of the residual a faster motion shows, and the envelope's fit alone, the
/// tightest bound on the samples, then grows with the dynamic torque only as far as they did:
/// at 100 Hz, `payload_fast`'s faster test motions raised contacts of 0.7–1.3 N·m at their
/// onsets on joint 3, whose fitted slope was 0. Without an inertial fit, 0.
fn inertia_left_uncertain<const N: usize>(inertial: Option<&InertialCorrection<N>>) -> f64 {
    let Some((g, e)) = inertial.and_then(|g| g.excitation.as_ref().map(|e| (g, e))) else {
        return 0.0;
    };
    let seen: f64 = e
        .bodies
        .iter()
        .map(|b| {
            b.inertia
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
                .clamp(0.0, 1.0)
        })
        .sum::<f64>()
        / N as f64;
    robots::identify::inertial::PRIOR_SCALE * g.prior_widening * seen
}

/// The compensation after the identified change: each coefficient moved by its delta, the
/// Coulomb and viscous ones kept non-negative (friction dissipates; a negative fit is noise on
/// a joint that barely moved); the offset has either sign. A Stribeck excess the logs show is
/// added (Eq. 36, σ = 1) on a joint whose given compensation has none; one the sweeps
/// measured is kept as it is. A broader sign scale the logs show becomes the joint's ε.
fn identified_friction<const N: usize>(
    given: &SmoothStribeck<f64, N>,
    delta: &[FrictionDelta; N],
) -> SmoothStribeck<f64, N> {
    let mut f = *given;
    for (e, d) in f.epsilon.iter_mut().zip(delta) {
        if let Some(scale) = d.sign_scale {
            *e = scale;
        }
    }
    for (j, d) in f.joints.iter_mut().zip(delta) {
        j.coulomb = (j.coulomb + d.coulomb).max(0.0);
        j.viscous = (j.viscous + d.viscous).max(0.0);
        j.offset += d.offset;
        if let Some(s) = d.stribeck.filter(|_| j.stribeck == 0.0) {
            j.stribeck = s.level;
            j.stribeck_velocity = s.velocity;
            j.shape = 1.0;
        }
    }
    f
}

/// The thresholds alone, on the setup's model as given.
///
/// # Errors
/// As [`fit_detector`](super::fit_detector).
pub fn calibrate_thresholds<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    options: CalibrationOptions<f64>,
) -> Result<Calibration<f64, N>, WorkflowError> {
    thresholds_on(setup, logs, options, [true; N])
}

/// [`calibrate_thresholds`] with N1 growing with the rest torque's spread on the joints
/// `spread_joints` marks only ([`Calibrator::with_spread_joints`]).
fn thresholds_on<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    options: CalibrationOptions<f64>,
    spread_joints: [bool; N],
) -> Result<Calibration<f64, N>, WorkflowError> {
    let mut cal = Calibrator::<f64, N>::new(options)
        .map_err(CalibrationError::from)?
        .with_spread_joints(spread_joints);
    for (log, labels) in logs {
        let mut m = setup.residuals()?;
        cal.start_log();
        m.step_block(log, |s, out| {
            if out.fault.is_none() {
                let role = role_at(s.t, labels, PUSH_GUARD_S);
                let motion = Motion {
                    qd: &s.qd,
                    dynamic: &out.dynamic,
                    model: &out.model,
                    gravity: &out.gravity,
                    spread: &out.spread,
                };
                cal.observe(s.t, &motion, &out.lpob, &out.impact, role);
            }
        });
    }
    Ok(cal.finish()?)
}
