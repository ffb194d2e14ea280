//! The observers' half of the monitor: input checks, one dynamics evaluation for both
//! observers, the start-of-motion correction and the impact band, without a supervisor. A
//! calibration replays logs through it (it has no thresholds to set), and
//! [`CollisionMonitor`](super::CollisionMonitor) puts a supervisor after it.

use nalgebra::SVector;

mod hold;
mod impact_band;

use super::input::admission::{Admission, Admitted, Held};
use super::input::{SampleFault, SampleLimits};
use crate::dynamics::{JointFriction, ObserverDynamics, ObserverTerms, TERMS_BATCH};
use crate::filter_bank::{ChannelFilter, FilterBank};
use crate::observer::{ObserverOptions, ObserverStart, ResidualFilter};
use crate::sample::Sample;
use crate::scalar::Scalar;
use crate::startup::{StartupCorrection, StartupOptions};
use crate::transfer::ConvolutionFilter;
use crate::validate::ConfigError;
use hold::Hold;
pub use hold::HOLD_MARGIN;
use impact_band::impact_band;

/// Corner of the impact band's extra high-pass section, Hz (see [`crate::supervisor`]).
pub const IMPACT_BAND_HZ: f64 = 10.0;

/// What one residual step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidualOutput<T: Scalar, const N: usize> {
    /// The sample's time on the monitor's clock: the start time + k·dt, s.
    pub t: T,
    /// LPOB residual (after the start-of-motion correction, if enabled).
    pub lpob: SVector<T, N>,
    /// BPOB residual (after the start-of-motion correction, if enabled).
    pub bpob: SVector<T, N>,
    /// The impact band: the BPOB through one more high-pass section.
    pub impact: SVector<T, N>,
    /// The model's dynamic torque through the LPOB filter, f * (Mq̈ + Cq̇), N·m (what the
    /// thresholds' envelope scales with, [`crate::envelope`]); zero unless the monitor was
    /// built [`with_dynamic_torque`](ResidualMonitor::with_dynamic_torque).
    pub dynamic: SVector<T, N>,
    /// The model's whole torque through the LPOB filter, τ̂_f (Eq. 30), N·m; zero unless the
    /// monitor was built [`with_dynamic_torque`](ResidualMonitor::with_dynamic_torque).
    pub model: SVector<T, N>,
    /// The model's gravity torque G(q) of the sample (of the held one when bridged), N·m; zero
    /// unless the monitor was built [`with_dynamic_torque`](ResidualMonitor::with_dynamic_torque).
    pub gravity: SVector<T, N>,
    /// The standard deviation of the model's torque at rest at the sample's pose
    /// ([`ObserverDynamics::rest_torque_spread`]), N·m; zero unless the monitor was built
    /// [`with_dynamic_torque`](ResidualMonitor::with_dynamic_torque).
    pub spread: SVector<T, N>,
    /// Why this input sample was rejected, if it was.
    pub fault: Option<SampleFault>,
    /// The time without samples before this one, s, when this sample ends a gap in a log
    /// (its time is more than half a period after the clock's): a new segment starts here,
    /// the observers restart and the clock jumps to the sample's time.
    pub gap: Option<T>,
}

/// The LPOB's dynamic torque, the model's whole torque, the gravity torque and the rest
/// torque's spread of a sample, N·m (what the thresholds' envelope scales with).
pub(crate) type Motions<T, const N: usize> = [SVector<T, N>; 4];

/// How a sample went through the observers, for what comes after them: small, so that it
/// is handed on in registers; the residuals stay in the monitor ([`ResidualMonitor::last`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Passed<T: Scalar> {
    /// The sample's time from the start, s (the supervisor's clock).
    pub(crate) clock: T,
    /// Why the sample was rejected, if it was.
    pub(crate) fault: Option<SampleFault>,
    /// A gap that ends at this sample: the clock of the last sample before it, and its length.
    pub(crate) gap: Option<(T, T)>,
    /// What the observers did.
    pub(crate) run: Run,
}

/// What the observers did with a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Run {
    /// They are stopped: the output holds.
    Stopped,
    /// They ran on the sample itself (restarted at it after an outage, or not).
    Fresh {
        /// The observers restarted at this sample.
        restarted: bool,
        /// This is the first sample after a hold: [`ResidualMonitor::hold_transient`] bounds
        /// what the hold left in the LPOB.
        after_hold: bool,
    },
    /// They ran on the held sample, which stood in for a rejected one.
    Bridged,
}

/// The LPOB `L` (order `OL`) and the BPOB `B` (order `OB`) on one evaluation of the dynamics
/// per sample, every input checked first (see the [module](super) docs), the optional Eq. 34
/// correction, and the impact band. `step` allocates nothing and never panics.
#[derive(Clone, Debug)]
pub struct ResidualMonitor<T: Scalar, D, Fr, L, B, const OL: usize, const OB: usize, const N: usize>
{
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
    lpob: ResidualFilter<T, L, OL, N>,
    bpob: ResidualFilter<T, B, OB, N>,
    impact: FilterBank<T, 1, N>,
    startup: Option<StartupCorrection<T, N>>,
    /// Which samples reach the observers, and what stands in for the others.
    input: Admission<T, N>,
    /// The hold in progress, if samples are being bridged.
    hold: Option<Hold<T, N>>,
    /// What the last hold can have left in the LPOB, N·m per joint ([`HOLD_MARGIN`] times
    /// the bound, [`hold_transient`](Self::hold_transient)).
    hold_transient: SVector<T, N>,
    last: (SVector<T, N>, SVector<T, N>, SVector<T, N>),
    /// The LPOB's dynamic and whole model torques, the gravity torque and the rest torque's
    /// spread of the last filtered sample.
    motion: Motions<T, N>,
    /// Samples stepped so far; time is k·dt from the start (no accumulated rounding).
    k: u64,
    /// The time of the first sample, s. The supervisor counts from 0 (so its timings keep
    /// their precision when a log's clock reads 1.7e9 s); what the monitor reports is shifted.
    start: T,
}

impl<T, D, Fr, L, B, const OL: usize, const OB: usize, const N: usize>
    ResidualMonitor<T, D, Fr, L, B, OL, OB, N>
where
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    L: ConvolutionFilter<T, OL>,
    B: ConvolutionFilter<T, OB>,
{
    /// Builds both observers at `options.dt`, the impact band at [`IMPACT_BAND_HZ`], and the
    /// default [`SampleLimits`].
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or filter parameters.
    pub fn new(
        dynamics: D,
        friction: Fr,
        lowpass: L,
        bandpass: B,
        options: ObserverOptions<T, N>,
    ) -> Result<Self, ConfigError> {
        let o = &options;
        Ok(Self {
            lpob: ResidualFilter::named(
                lowpass,
                o.dt,
                o.discretization,
                o.torque_hold,
                o.start,
                "lpob",
            )?,
            bpob: ResidualFilter::named(
                bandpass,
                o.dt,
                o.discretization,
                o.torque_hold,
                o.start,
                "bpob",
            )?,
            impact: impact_band(T::of_f64(IMPACT_BAND_HZ), o.dt)?,
            dynamics,
            friction,
            options,
            startup: None,
            input: Admission::new(),
            hold: None,
            hold_transient: SVector::zeros(),
            last: (SVector::zeros(), SVector::zeros(), SVector::zeros()),
            motion: [SVector::zeros(); 4],
            k: 0,
            start: T::zero(),
        })
    }

    /// Sets the time of the first sample, s (0 by default): the times of the outputs, events
    /// and episodes count from it, as the log's clock does.
    ///
    /// # Errors
    /// [`ConfigError`] unless `t0` is finite.
    pub fn with_start_time(mut self, t0: T) -> Result<Self, ConfigError> {
        self.set_start_time(t0)?;
        Ok(self)
    }

    /// As [`with_start_time`](Self::with_start_time), in place (before a replay of a log).
    ///
    /// # Errors
    /// [`ConfigError`] unless `t0` is finite; the start time is then unchanged.
    pub fn set_start_time(&mut self, t0: T) -> Result<(), ConfigError> {
        if !t0.is_finite() {
            return Err(ConfigError::OutOfRange {
                field: "start_time",
                value: t0.as_f64(),
                expected: "a finite time",
            });
        }
        self.start = t0;
        Ok(())
    }

    /// Sets the corner of the impact band's high-pass section, Hz.
    ///
    /// # Errors
    /// [`ConfigError`] unless 0 < `hz` < Nyquist.
    pub fn with_impact_band_hz(mut self, hz: T) -> Result<Self, ConfigError> {
        self.impact = impact_band(hz, self.options.dt)?;
        Ok(self)
    }

    /// Computes the model's dynamic and whole torques through the LPOB filter at each step
    /// ([`ResidualOutput::dynamic`], [`ResidualOutput::model`]): what thresholds that grow with
    /// the arm's state need (a calibration, a supervisor with an envelope). It costs one more
    /// filter bank per step (Cᵀq̇ filtered apart), so it is off otherwise.
    pub fn with_dynamic_torque(mut self) -> Self {
        self.lpob = self.lpob.keeping_dynamic_torque();
        self
    }

    /// Both observers for a torque channel logged through a first-order low-pass of time
    /// constant `time_constant` s ([`ResidualFilter::with_sensor_lowpass`]; 0: none).
    ///
    /// # Errors
    /// [`ConfigError`] unless `time_constant` is finite and in [0, 1] s.
    pub fn with_torque_lowpass(mut self, time_constant: T) -> Result<Self, ConfigError> {
        let dt = self.options.dt;
        self.lpob.set_sensor_lowpass(time_constant, dt)?;
        self.bpob.set_sensor_lowpass(time_constant, dt)?;
        Ok(self)
    }

    /// Replaces the input plausibility limits.
    ///
    /// # Errors
    /// [`ConfigError`] unless every limit is finite and > 0.
    pub fn with_sample_limits(mut self, limits: SampleLimits<T, N>) -> Result<Self, ConfigError> {
        limits.validate()?;
        self.input.set_limits(limits);
        Ok(self)
    }

    /// Enables the start-of-motion correction of Eq. 34 on both residuals.
    ///
    /// # Errors
    /// [`ConfigError`] from [`StartupOptions::validate`].
    pub fn with_startup_correction(
        mut self,
        options: StartupOptions<T, N>,
    ) -> Result<Self, ConfigError> {
        options.validate()?;
        self.startup = Some(StartupCorrection::new(options));
        Ok(self)
    }

    /// The observers' settings.
    pub fn options(&self) -> &ObserverOptions<T, N> {
        &self.options
    }

    /// The time of the first sample, s.
    pub fn start_time(&self) -> T {
        self.start
    }

    /// Admits a sample (`checked`: its limits' verdict) at the next tick of the clock, and
    /// restarts the observers where they were stopped; the clock's time of the sample, and
    /// what was decided.
    #[inline(always)]
    fn admit(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
        checked: Option<SampleFault>,
    ) -> (T, Admitted) {
        let t = self.clock();
        self.k += 1;
        let admitted = self.input.admit(self.options.dt, q, qd, tau_motor, checked);
        match admitted {
            Admitted::Sample {
                restarted: true, ..
            } => {
                // Restart after an outage: an arm that moves restarts with the convolutions
                // beginning now (exact for its momentum), one at rest in the steady state;
                // detection re-arms after the warm-up either way.
                let start = ObserverStart::restart(qd, self.options.start);
                self.lpob.reset_with(start);
                self.bpob.reset_with(start);
                self.impact.reset();
            }
            Admitted::Stopped { .. } => self.hold = None,
            Admitted::Sample { .. } => {}
        }
        (t, admitted)
    }

    /// A sample at `t` (s, on the log's clock) more than half a period after the clock's
    /// time ends a gap: the clock jumps to it and the observers restart at it, as after an
    /// outage. Returns the clock of the last sample before the gap and the gap's length.
    fn resume_at(&mut self, t: T) -> Option<(T, T)> {
        let dt = self.options.dt;
        if self.k == 0 || !(t - self.time() > dt * T::of_f64(0.5)) {
            return None;
        }
        let last = self.last_clock();
        let k = ((t - self.start) / dt).round().as_f64();
        self.k = self.k.max(k as u64);
        self.input.stop();
        self.hold = None;
        Some((last, t - (last + self.start)))
    }

    /// One sample through the checks and the observers. `terms` are the sample's own
    /// dynamics terms when the caller has them (from a batch); they are computed otherwise.
    /// `t` is the sample's time where the caller has it (a log), to find gaps.
    #[inline(always)]
    pub(crate) fn pass(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
        terms: Option<&ObserverTerms<T, N>>,
        t: Option<T>,
    ) -> Passed<T> {
        let gap = match t {
            Some(t) => self.resume_at(t),
            None => None,
        };
        // A position or velocity that keeps repeating is taken as predicted (its dynamics
        // terms then are the prediction's).
        let (repaired, checked) = self.input.check(self.options.dt, q, qd, tau);
        let (q, qd, terms) = match &repaired {
            Some((q1, qd1)) => (q1, qd1, None),
            None => (q, qd, terms),
        };
        match self.admit(q, qd, tau, checked) {
            (t, Admitted::Stopped { fault }) => Passed {
                clock: t,
                fault: Some(fault),
                gap,
                run: Run::Stopped,
            },
            (
                t,
                Admitted::Sample {
                    bridged: true,
                    fault,
                    ..
                },
            ) => {
                // The held sample stands in for a rejected one: its terms are recomputed.
                let held = *self.held();
                let terms = self.dynamics.observer_terms(&held.q, &held.qd);
                self.filter(&held.q, &held.qd, &held.tau, &terms);
                self.hold_sample(&held, &terms);
                Passed {
                    clock: t,
                    fault,
                    gap,
                    run: Run::Bridged,
                }
            }
            // The inputs are used in place: no copy of them per step.
            (
                t,
                Admitted::Sample {
                    bridged: false,
                    restarted,
                    fault,
                },
            ) => {
                match terms {
                    Some(terms) => self.filter(q, qd, tau, terms),
                    None => {
                        let terms = self.dynamics.observer_terms(q, qd);
                        self.filter(q, qd, tau, &terms);
                    }
                }
                let after_hold = self.end_hold();
                Passed {
                    clock: t,
                    fault,
                    gap,
                    run: Run::Fresh {
                        restarted,
                        after_hold,
                    },
                }
            }
        }
    }

    /// The LPOB's inputs other than the momentum: G + F − Cᵀq̇, N·m.
    #[inline(always)]
    fn model_input(&self, qd: &SVector<T, N>, terms: &ObserverTerms<T, N>) -> SVector<T, N> {
        terms.gravity + self.options.compensated_friction(&self.friction, qd)
            - terms.coriolis_transpose
    }

    /// The last valid sample.
    #[inline(always)]
    fn held(&self) -> &Held<T, N> {
        self.input.held()
    }

    /// Steps every sample of `samples` in order and hands each to `f` with the monitor as it
    /// left it; the dynamics of [`TERMS_BATCH`] samples are evaluated at once
    /// ([`ObserverDynamics::observer_terms_batch`]). Stops at the first error of `f`.
    #[inline(always)]
    pub(crate) fn pass_block<E>(
        &mut self,
        samples: &[Sample<T, N>],
        mut f: impl FnMut(&Self, &Sample<T, N>, Passed<T>) -> Result<(), E>,
    ) -> Result<(), E> {
        let mut chunks = samples.chunks_exact(TERMS_BATCH);
        for chunk in &mut chunks {
            let q: [SVector<T, N>; TERMS_BATCH] = core::array::from_fn(|k| chunk[k].q);
            let qd: [SVector<T, N>; TERMS_BATCH] = core::array::from_fn(|k| chunk[k].qd);
            let terms = self.dynamics.observer_terms_batch(&q, &qd);
            for k in 0..TERMS_BATCH {
                let s = &chunk[k];
                let p = self.pass(&q[k], &qd[k], &s.tau, Some(&terms[k]), Some(s.t));
                f(self, s, p)?;
            }
        }
        for s in chunks.remainder() {
            let p = self.pass(&s.q, &s.qd, &s.tau, None, Some(s.t));
            f(self, s, p)?;
        }
        Ok(())
    }

    /// The LPOB, BPOB and impact-band residuals of the last sample (held while stopped).
    #[inline(always)]
    pub(crate) fn last(&self) -> &(SVector<T, N>, SVector<T, N>, SVector<T, N>) {
        &self.last
    }

    /// The LPOB's dynamic and whole model torques, the gravity torque and the rest torque's
    /// spread of the last filtered sample.
    #[inline(always)]
    pub(crate) fn motion(&self) -> &Motions<T, N> {
        &self.motion
    }

    /// The velocities of the last valid sample as the observers took them (also what a
    /// bridged sample used).
    #[inline(always)]
    pub(crate) fn held_qd(&self) -> &SVector<T, N> {
        &self.held().qd
    }

    /// One sample with motor torques; time advances by `dt` per call, from the start time.
    pub fn step(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
    ) -> ResidualOutput<T, N> {
        let p = self.pass(q, qd, tau_motor, None, None);
        self.output(&p)
    }

    /// As [`step`](Self::step) with motor currents (τ = n_har·K_dri·i_m).
    pub fn step_current(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        current: &SVector<T, N>,
    ) -> ResidualOutput<T, N> {
        let tau = self.options.motor.torque(current);
        self.step(q, qd, &tau)
    }

    /// Steps every sample of `samples` in order and hands each output to `sink` with its
    /// sample: the outputs of [`step`](Self::step) one by one, bit for bit, with the dynamics
    /// of [`TERMS_BATCH`] samples evaluated at once. A sample more than half a period after
    /// the clock ends a gap ([`ResidualOutput::gap`]).
    pub fn step_block(
        &mut self,
        samples: &[Sample<T, N>],
        mut sink: impl FnMut(&Sample<T, N>, &ResidualOutput<T, N>),
    ) {
        let stepped = self.pass_block(samples, |m, s, p| {
            sink(s, &m.output(&p));
            Ok::<(), core::convert::Infallible>(())
        });
        if let Err(never) = stepped {
            match never {}
        }
    }

    /// The observers, the start-of-motion correction and the impact band on an admitted
    /// sample.
    #[inline(always)]
    fn filter(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
        terms: &ObserverTerms<T, N>,
    ) {
        let friction = self.options.compensated_friction(&self.friction, qd);
        let mut lpob = self.lpob.step(terms, &friction, tau);
        let mut bpob = self.bpob.step(terms, &friction, tau);
        if let Some(s) = self.startup.as_mut() {
            let delta = s.step(self.options.dt, qd);
            lpob = StartupCorrection::correct(&lpob, &delta);
            bpob = StartupCorrection::correct(&bpob, &delta);
        }
        let impact = self.impact.step(&bpob);
        self.last = (lpob, bpob, impact);
        if self.lpob.keeps_dynamic_torque() {
            self.motion = [
                *self.lpob.dynamic_torque(),
                self.lpob.model_torque(),
                terms.gravity,
                self.dynamics.rest_torque_spread(q),
            ];
        }
    }

    #[inline(always)]
    fn output(&self, p: &Passed<T>) -> ResidualOutput<T, N> {
        ResidualOutput {
            t: p.clock + self.start,
            lpob: self.last.0,
            bpob: self.last.1,
            impact: self.last.2,
            dynamic: self.motion[0],
            model: self.motion[1],
            gravity: self.motion[2],
            spread: self.motion[3],
            fault: p.fault,
            gap: p.gap.map(|g| g.1),
        }
    }

    /// Back to the state after construction: observers restart at the next sample, time is
    /// the start time.
    pub fn reset(&mut self) {
        self.lpob.reset();
        self.bpob.reset();
        self.impact.reset();
        if let Some(s) = self.startup.as_mut() {
            s.reset();
        }
        self.input.reset();
        self.hold = None;
        self.hold_transient = SVector::zeros();
        self.last = (SVector::zeros(), SVector::zeros(), SVector::zeros());
        self.motion = [SVector::zeros(); 4];
        self.k = 0;
    }

    /// Time of the next sample on the monitor's clock, s.
    pub fn time(&self) -> T {
        self.clock() + self.start
    }

    /// Time of the next sample from the start, s: the supervisor's clock.
    pub(crate) fn clock(&self) -> T {
        T::of_f64(self.k as f64 * self.options.dt.as_f64())
    }

    /// Time of the last sample from the start, s (0 before any).
    pub(crate) fn last_clock(&self) -> T {
        T::of_f64(self.k.saturating_sub(1) as f64 * self.options.dt.as_f64())
    }
}
