//! Log replay as a user does it offline: identify friction from sweeps, calibrate the detector on
//! collision-free and labeled push logs, then replay test logs into episodes.
//!
//! The monitor is the paper's (LPOB 19.5 Hz, BPOB 4.6–19.5 Hz) on a [`ChainDynamics`] model with
//! Coulomb + viscous friction compensation ([`SmoothStribeck`] with no Stribeck term).

use filters::paper::{paper_monitor, ObserverError};
use nalgebra::SVector;
use observer_core::{
    Calibration, CalibrationError, CalibrationOptions, Calibrator, Episode, JointStateOptions,
    JointStates, MonitorOutput, ObserverOptions, SampleFault, SampleRole, StartupOptions,
    SupervisorOptions,
};
use robots::friction::{SmoothStribeck, StribeckParams};
use robots::friction_id::{identify_coulomb_viscous, CoulombViscousFit, SweepError, SweepOptions};
use robots::inertial_id::{InertialCorrection, InertialFit};
use robots::ChainDynamics;

use crate::log::{Label, Sample};

/// Velocity scale of the friction compensation's smoothed sign, rad/s: the compensation reaches
/// 76 % of F_c at 5e-3 rad/s, ten times the velocity noise of the logs, so a joint at rest is
/// not compensated by its noise (at rest the friction is static and unknown, which the rest
/// thresholds absorb).
pub const FRICTION_SIGN_SCALE: f64 = 5e-3;

/// The compensation model for identified Coulomb + viscous coefficients.
pub fn friction_model<const N: usize>(
    coulomb: &[f64; N],
    viscous: &[f64; N],
) -> SmoothStribeck<f64, N> {
    let mut joints = [StribeckParams::zero(); N];
    for i in 0..N {
        joints[i].coulomb = coulomb[i];
        joints[i].viscous = viscous[i];
    }
    SmoothStribeck {
        joints,
        epsilon: FRICTION_SIGN_SCALE,
    }
}

/// No friction compensation.
pub fn no_friction<const N: usize>() -> SmoothStribeck<f64, N> {
    friction_model(&[0.0; N], &[0.0; N])
}

/// Identifies joint `joint` (0-based) from its sweep log (Eq. 40, then the linear fit).
///
/// # Errors
/// [`SweepError`] when too few constant-velocity levels are found.
pub fn identify_joint<const N: usize>(
    log: &[Sample<N>],
    joint: usize,
    dt: f64,
) -> Result<CoulombViscousFit, SweepError> {
    let q: Vec<f64> = log.iter().map(|s| s.q[joint]).collect();
    let qd: Vec<f64> = log.iter().map(|s| s.qd[joint]).collect();
    let tau: Vec<f64> = log.iter().map(|s| s.tau[joint]).collect();
    identify_coulomb_viscous(&q, &qd, &tau, dt, &SweepOptions::default())
}

pub use crate::prelude::ArmMonitor;

/// Builds the paper monitor for an arm model, friction model and supervisor settings.
///
/// # Errors
/// [`ObserverError`] for an invalid period or setting.
pub fn build_monitor(
    model: robots::SerialChain<f64, 6>,
    friction: SmoothStribeck<f64, 6>,
    dt: f64,
    supervisor: SupervisorOptions<f64, 6>,
) -> Result<ArmMonitor, ObserverError> {
    paper_monitor(
        ChainDynamics::new(model),
        friction,
        ObserverOptions::new(dt),
        supervisor,
    )
}

/// The role of the sample at `t` in a calibration log with these labels: inside a push, the
/// decay after one (`guard` s), or collision-free.
pub fn role_at(t: f64, labels: &[Label], guard: f64) -> SampleRole {
    for l in labels {
        if t >= l.t_start && t <= l.t_end {
            return SampleRole::Push;
        }
        if t > l.t_end && t <= l.t_end + guard {
            return SampleRole::Ignore;
        }
    }
    SampleRole::CollisionFree
}

/// How long after a labeled push its samples are ignored by calibration, s: the LPOB decays in
/// 8 ms and the BPOB in 35 ms, so 0.3 s leaves nothing of the push.
pub const PUSH_GUARD_S: f64 = 0.3;

/// Calibrates on logs, each with its labels (empty for a collision-free log): every log is
/// replayed through a monitor with placeholder thresholds, and its residuals go to a
/// [`Calibrator`].
///
/// Why a calibration replay failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The monitor could not be built.
    #[error(transparent)]
    Observer(#[from] ObserverError),
    /// The calibration rule could not be applied.
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
}

/// The outcome of [`calibrate`].
#[derive(Clone, Debug)]
pub struct Calibrated {
    /// The arm model with its masses and centres of mass corrected from the collision-free
    /// samples (the model the monitor should run).
    pub model: robots::SerialChain<f64, 6>,
    /// The inertial correction applied, if there were moving samples to fit it.
    pub inertial: Option<InertialCorrection<6>>,
    /// The thresholds, computed with the corrected model.
    pub calibration: Calibration<f64, 6>,
}

/// Fits the inertial correction ([`robots::inertial_id`]) on the collision-free samples of the
/// logs: LPOB residual rows of joints that have been moving for longer than the transition
/// hold.
///
/// # Errors
/// [`ReplayError::Observer`] for an invalid period.
pub fn fit_inertial(
    model: robots::SerialChain<f64, 6>,
    friction: SmoothStribeck<f64, 6>,
    dt: f64,
    logs: &[(&[Sample<6>], &[Label])],
    states: JointStateOptions<f64>,
) -> Result<Option<InertialCorrection<6>>, ReplayError> {
    let placeholder = SupervisorOptions::new(SVector::repeat(1e6), SVector::repeat(1e6));
    let lp = filters::LowPass1::from_cutoff_hz(filters::paper::LPOB_CUTOFF_HZ, dt)
        .map_err(ObserverError::from)?;
    let mut fit = InertialFit::new(
        &model,
        lp,
        dt,
        ObserverOptions::<f64, 6>::new(dt).discretization,
    )
    .map_err(ObserverError::from)?;
    for (log, labels) in logs {
        let mut m = build_monitor(model, friction, dt, placeholder)?;
        fit.start_log();
        let mut js = JointStates::<f64, 6>::new(states);
        each_output(&mut m, log, |s, out| {
            js.step(s.t, &s.qd);
            let free = out.fault.is_none()
                && role_at(s.t, labels, PUSH_GUARD_S) == SampleRole::CollisionFree;
            let rows: [bool; 6] = core::array::from_fn(|i| free && js.settled_moving(i));
            fit.add(&s.q, &s.qd, &out.lpob, &rows);
        });
    }
    Ok(fit.solve())
}

/// The whole calibration: the inertial correction from the collision-free samples, then the
/// thresholds from every log replayed with the corrected model.
///
/// # Errors
/// [`ReplayError`]: an invalid period, no collision-free samples, a non-finite residual.
pub fn calibrate(
    model: robots::SerialChain<f64, 6>,
    friction: SmoothStribeck<f64, 6>,
    dt: f64,
    logs: &[(&[Sample<6>], &[Label])],
    options: CalibrationOptions<f64>,
) -> Result<Calibrated, ReplayError> {
    let inertial = fit_inertial(model, friction, dt, logs, options.joint_states)?;
    let corrected = inertial.as_ref().map_or(model, |g| g.model);
    let calibration = calibrate_thresholds(corrected, friction, dt, logs, options)?;
    Ok(Calibrated {
        model: corrected,
        inertial,
        calibration,
    })
}

/// The thresholds alone, on `model` as given.
///
/// # Errors
/// As [`calibrate`].
pub fn calibrate_thresholds(
    model: robots::SerialChain<f64, 6>,
    friction: SmoothStribeck<f64, 6>,
    dt: f64,
    logs: &[(&[Sample<6>], &[Label])],
    options: CalibrationOptions<f64>,
) -> Result<Calibration<f64, 6>, ReplayError> {
    let mut cal = Calibrator::<f64, 6>::new(options).map_err(CalibrationError::from)?;
    let placeholder = SupervisorOptions::new(SVector::repeat(1e6), SVector::repeat(1e6));
    for (log, labels) in logs {
        let mut m = build_monitor(model, friction, dt, placeholder)?;
        cal.start_log();
        each_output(&mut m, log, |s, out| {
            if out.fault.is_none() {
                let role = role_at(s.t, labels, PUSH_GUARD_S);
                cal.observe(s.t, &s.qd, &out.lpob, &out.impact, role);
            }
        });
    }
    Ok(cal.finish()?)
}

/// What a replay produced.
#[derive(Clone, Debug, Default)]
pub struct Replay {
    /// Every episode, in order (one still open at the end of the log is closed there).
    pub episodes: Vec<Episode<f64, 6>>,
    /// Rejected samples: (sample index, fault).
    pub faults: Vec<(usize, SampleFault)>,
}

/// Steps `log` through `monitor` in blocks ([`CollisionMonitor::step_block`](observer_core::CollisionMonitor::step_block):
/// the outputs of one `step` per sample) and hands each sample with its output to `f`.
pub fn each_output(
    monitor: &mut ArmMonitor,
    log: &[Sample<6>],
    mut f: impl FnMut(&Sample<6>, &MonitorOutput<f64, 6>),
) {
    let stepped = monitor.step_block(log, |_, s, o| {
        f(s, o);
        Ok::<(), core::convert::Infallible>(())
    });
    if let Err(never) = stepped {
        match never {}
    }
}

/// Replays a log through a monitor.
pub fn replay(monitor: &mut ArmMonitor, log: &[Sample<6>]) -> Replay {
    let mut out = Replay::default();
    let mut k = 0;
    each_output(monitor, log, |_, o| {
        if let Some(f) = o.fault {
            out.faults.push((k, f));
        }
        if let Some(e) = o.closed {
            out.episodes.push(e);
        }
        k += 1;
    });
    if let Some(e) = monitor.finish() {
        out.episodes.push(e);
    }
    // The monitor counts time from 0; report in the log's time.
    if let Some(first) = log.first() {
        for e in out.episodes.iter_mut() {
            e.shift_time(first.t);
        }
    }
    out
}

/// The start-of-motion correction of Eq. 34, calibrated from collision-free logs.
#[derive(Clone, Debug, PartialEq)]
pub struct StartupFit {
    /// The options to pass to the monitor's `with_startup_correction`.
    pub options: StartupOptions<f64, 6>,
    /// The fitted a (dimensionless, after the margin).
    pub a: f64,
    /// The fitted b, rad/s² (after the margin).
    pub b: f64,
    /// Motion onsets found in the logs.
    pub onsets: usize,
    /// Per joint, the largest excess of |LPOB| over the moving threshold N1 in an onset window,
    /// N·m.
    pub worst_excess: [f64; 6],
}

/// Calibrates Eq. 34, Δτ_i = a·W_i + b·G_i, from the motion onsets of collision-free logs.
///
/// * W_i (N·m) is the drive's breakaway torque, taken as the identified Coulomb friction F_c,i;
/// * G_i (kg·m²) is the joint's inertia M_ii at the onset poses (the largest seen);
/// * at every onset (the arm leaves a rest of at least 0.2 s) the excess of |LPOB_i| over the
///   moving threshold N1 during `window` seconds is measured; a (dimensionless) and b (rad/s²,
///   the acceleration the servo demands at onset) are the non-negative least-squares fit of
///   excess ≈ a·W + b·G over all joints and onsets, scaled up until a·W + b·G covers every
///   measured excess, then multiplied by `margin`.
///
/// `None` when the logs have no onset.
///
/// # Errors
/// [`ReplayError`] for an invalid period.
pub fn calibrate_startup(
    model: robots::SerialChain<f64, 6>,
    friction: SmoothStribeck<f64, 6>,
    dt: f64,
    logs: &[&[Sample<6>]],
    calibration: &Calibration<f64, 6>,
    window: f64,
    margin: f64,
) -> Result<Option<StartupFit>, ReplayError> {
    use observer_core::Inertia;
    let placeholder = SupervisorOptions::new(SVector::repeat(1e6), SVector::repeat(1e6));
    let still = calibration.joint_states.standstill_speed;
    let n1 = calibration.lpob.moving;
    let w: [f64; 6] = core::array::from_fn(|i| friction.joints[i].coulomb.abs());
    let mut g = [0.0f64; 6];
    let mut rows: Vec<(f64, usize)> = Vec::new(); // (excess, joint)
    let mut worst = [0.0f64; 6];
    let mut onsets = 0;
    let mut dynamics = ChainDynamics::new(model);
    for log in logs {
        let mut m = build_monitor(model, friction, dt, placeholder)?;
        let mut rest_since: Option<f64> = None;
        let mut window_end: Option<f64> = None;
        let mut excess = [0.0f64; 6];
        for s in log.iter() {
            let out = m.step(&s.q, &s.qd, &s.tau);
            let resting = s.qd.iter().all(|v| v.abs() < still);
            if let Some(end) = window_end {
                for i in 0..6 {
                    excess[i] = excess[i].max(out.lpob[i].abs() - n1[i]);
                }
                if s.t >= end {
                    for i in 0..6 {
                        rows.push((excess[i].max(0.0), i));
                        worst[i] = worst[i].max(excess[i]);
                    }
                    window_end = None;
                }
            }
            if resting {
                rest_since.get_or_insert(s.t);
            } else {
                if window_end.is_none() && rest_since.is_some_and(|r| s.t - r >= 0.2) {
                    onsets += 1;
                    excess = [0.0; 6];
                    window_end = Some(s.t + window);
                    let mm = dynamics.mass_matrix(&s.q);
                    for i in 0..6 {
                        g[i] = g[i].max(mm[(i, i)]);
                    }
                }
                rest_since = None;
            }
        }
    }
    if onsets == 0 {
        return Ok(None);
    }
    // Non-negative least squares in two unknowns: the unconstrained solution, else the best of
    // the two one-parameter fits.
    let (mut sww, mut sgg, mut swg, mut sew, mut seg) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(e, i) in &rows {
        sww += w[i] * w[i];
        sgg += g[i] * g[i];
        swg += w[i] * g[i];
        sew += e * w[i];
        seg += e * g[i];
    }
    let cost = |a: f64, b: f64| -> f64 {
        rows.iter()
            .map(|&(e, i)| (e - a * w[i] - b * g[i]).powi(2))
            .sum()
    };
    let det = sww * sgg - swg * swg;
    let mut best = (0.0, 0.0);
    let mut candidates = vec![
        (if sww > 0.0 { (sew / sww).max(0.0) } else { 0.0 }, 0.0),
        (0.0, if sgg > 0.0 { (seg / sgg).max(0.0) } else { 0.0 }),
    ];
    if det.abs() > 1e-12 {
        let a = (sew * sgg - seg * swg) / det;
        let b = (seg * sww - sew * swg) / det;
        if a >= 0.0 && b >= 0.0 {
            candidates.push((a, b));
        }
    }
    let mut best_cost = cost(0.0, 0.0);
    for (a, b) in candidates {
        let c = cost(a, b);
        if c < best_cost {
            best_cost = c;
            best = (a, b);
        }
    }
    // Scale the fitted shape so that it covers every onset of the calibration logs, then apply
    // the margin: a bound on the calibration data, not only a fit.
    let mut cover = 1.0f64;
    for &(e, i) in &rows {
        let d = best.0 * w[i] + best.1 * g[i];
        if e > 0.0 && d > 0.0 {
            cover = cover.max(e / d);
        }
    }
    let (a, b) = (best.0 * cover * margin, best.1 * cover * margin);
    Ok(Some(StartupFit {
        options: StartupOptions {
            a: SVector::repeat(a),
            b: SVector::repeat(b),
            w: SVector::from(w),
            g: SVector::from(g),
            window,
            standstill_speed: still,
        },
        a,
        b,
        onsets,
        worst_excess: worst,
    }))
}
