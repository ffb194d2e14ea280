//! The observers' half of the monitor: input checks, one dynamics evaluation for both
//! observers, the start-of-motion correction and the impact band, without a supervisor. A
//! calibration replays logs through it (it has no thresholds to set), and
//! [`CollisionMonitor`](super::CollisionMonitor) puts a supervisor after it.

use nalgebra::{Matrix1, SMatrix, SVector};

use super::input::{FaultReason, SampleFault, SampleLimits, Signal};
use super::stuck::StuckChannels;
use crate::discretize::{nyquist_hz, Discretization};
use crate::dynamics::{JointFriction, ObserverDynamics, ObserverTerms, TERMS_BATCH};
use crate::filter_bank::{ChannelFilter, FilterBank};
use crate::observer::{ObserverOptions, ObserverStart, ResidualFilter};
use crate::sample::Sample;
use crate::scalar::Scalar;
use crate::startup::{StartupCorrection, StartupOptions};
use crate::state_space::ContinuousStateSpace;
use crate::transfer::ConvolutionFilter;
use crate::validate::{positive, ConfigError};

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

/// What [`ResidualMonitor::admit`] decided for a sample.
enum Admitted<T> {
    /// The observers are stopped at time `t`: the output holds, with this fault.
    Stopped { t: T, fault: SampleFault },
    /// The sample (or the held one, if `bridged`) goes through the observers at time `t`.
    Sample {
        t: T,
        bridged: bool,
        restarted: bool,
        fault: Option<SampleFault>,
    },
}

/// The last valid input sample, which stands in for rejected ones.
#[derive(Clone, Copy, Debug)]
struct Held<T: Scalar, const N: usize> {
    q: SVector<T, N>,
    qd: SVector<T, N>,
    tau: SVector<T, N>,
}

/// How many times the bound of what a hold leaves in the LPOB the warm-up's override adds:
/// the bound extrapolates the inputs' change over the period before the hold, which noise
/// and the motion's own curvature can exceed.
pub const HOLD_MARGIN: f64 = 2.0;

/// A hold in progress: how many samples it has bridged, and per joint Σ over the LPOB's
/// inputs (P, G + F − Cᵀq̇, τ) of its path's gain after the pulse × the input's change over
/// the period before the hold, N·m.
#[derive(Clone, Copy, Debug)]
struct Hold<T: Scalar, const N: usize> {
    samples: u32,
    rate: SVector<T, N>,
}

/// The impact band's high-pass section s/(s + ω_h), bilinear (it filters a sampled sequence).
fn impact_band<T: Scalar, const N: usize>(
    hz: T,
    dt: T,
) -> Result<FilterBank<T, 1, N>, ConfigError> {
    positive("impact_band_hz", hz)?;
    if !(hz < nyquist_hz(dt)) {
        return Err(ConfigError::OutOfRange {
            field: "impact_band_hz",
            value: hz.as_f64(),
            expected: "a frequency below Nyquist",
        });
    }
    let w = T::two_pi() * hz;
    let ct = ContinuousStateSpace {
        a: Matrix1::new(-w),
        b: SVector::<T, 1>::new(T::one()),
        c: SMatrix::<T, 1, 1>::new(-w),
        d: T::one(),
    };
    Ok(FilterBank::new(ct.discretize(
        dt,
        Discretization::Tustin { prewarp_hz: None },
    )?))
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
    limits: SampleLimits<T, N>,
    /// The runs of repeated values per channel and their predictions, kept only when
    /// `limits.stuck` checks a channel.
    stuck: Option<StuckChannels<T, N>>,
    /// Whether `held` holds a valid sample yet.
    has_valid: bool,
    /// The last two valid samples, `newest` the index of the last: it stands in for a
    /// rejected sample, and the one before says how fast the inputs were changing.
    held: [Held<T, N>; 2],
    newest: usize,
    /// Valid samples since the observers last (re)started, up to 2: whether the two held
    /// ones are consecutive samples of one segment.
    run_valid: u8,
    faults_in_row: u32,
    /// q and q̇ of the last sample, when it was rejected for a velocity or torque beyond the
    /// limits (its position plausible): the next may follow from it.
    after_limit: Option<(SVector<T, N>, SVector<T, N>)>,
    stopped: bool,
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
            limits: SampleLimits::default(),
            stuck: None,
            has_valid: false,
            held: [Held {
                q: SVector::zeros(),
                qd: SVector::zeros(),
                tau: SVector::zeros(),
            }; 2],
            newest: 0,
            run_valid: 0,
            faults_in_row: 0,
            after_limit: None,
            stopped: false,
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
        self.limits = limits;
        self.stuck = (!limits.stuck.is_off()).then(StuckChannels::new);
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

    /// Checks a sample and updates the fault state: [`Admitted::Stopped`] when the observers
    /// are stopped (the output holds), otherwise whether the held sample stands in for it.
    #[inline(always)]
    /// `checked` is [`SampleLimits::check`] of this sample, which the caller has already run.
    fn admit(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
        checked: Option<SampleFault>,
    ) -> Admitted<T> {
        let t = self.clock();
        self.k += 1;
        let mut fault = checked;
        if let (None, Some(s)) = (fault, self.stuck.as_ref()) {
            fault = s.stuck(&self.limits.stuck);
        }
        if fault.is_none() && self.has_valid && !self.stopped {
            // Against the last valid sample, as many periods back as samples were bridged.
            let elapsed = self.options.dt * T::of_f64(f64::from(self.faults_in_row + 1));
            fault = self
                .limits
                .check_step(q, qd, &self.held().q, &self.held().qd, elapsed);
            // A sample rejected for its speed or torque alone (a collision's spike beyond
            // limits set too low) moved the arm as its velocity said; against the last valid
            // sample the next one then looks like a position glitch, and every one after it,
            // until the observers stop. It follows from that sample: it is none.
            if let (Some(_), Some((q0, qd0))) = (fault, self.after_limit.as_ref()) {
                if self
                    .limits
                    .check_step(q, qd, q0, qd0, self.options.dt)
                    .is_none()
                {
                    fault = None;
                }
            }
        }
        self.after_limit = match fault {
            Some(f)
                if f.reason == FaultReason::Limit
                    && f.signal != Signal::Position
                    && q.iter().chain(qd.iter()).all(|x| x.is_finite()) =>
            {
                Some((*q, *qd))
            }
            _ => None,
        };
        let mut restarted = false;
        let bridged = match fault.as_mut() {
            None => {
                self.faults_in_row = 0;
                if self.stopped {
                    // Restart after an outage: an arm that moves restarts with the convolutions
                    // beginning now (exact for its momentum), one at rest in the steady state;
                    // detection re-arms after the warm-up either way.
                    self.stopped = false;
                    restarted = true;
                    self.run_valid = 0;
                    let start = ObserverStart::restart(qd, self.options.start);
                    self.lpob.reset_with(start);
                    self.bpob.reset_with(start);
                    self.impact.reset();
                }
                // Field by field: three small copies the compiler inlines, into the older
                // slot.
                self.newest ^= 1;
                let h = &mut self.held[self.newest];
                h.q = *q;
                h.qd = *qd;
                h.tau = *tau_motor;
                self.run_valid = (self.run_valid + 1).min(2);
                self.has_valid = true;
                false
            }
            Some(f)
                if self.has_valid
                    && !self.stopped
                    && f.reason != FaultReason::Stuck
                    && self.faults_in_row < self.limits.max_bridged =>
            {
                self.faults_in_row += 1;
                f.bridged = true;
                true
            }
            Some(f) => {
                // Too many in a row (or nothing valid yet), or a stuck channel: stop the
                // observers, hold the output. A stuck channel is found only after its run
                // exceeds the limit, so the samples before were already filtered with the
                // frozen value; holding would keep their error in the filters, a restart
                // when the channel moves again clears it.
                f.bridged = false;
                self.stopped = true;
                self.hold = None;
                return Admitted::Stopped { t, fault: *f };
            }
        };
        Admitted::Sample {
            t,
            bridged,
            restarted,
            fault,
        }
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
        self.stopped = true;
        self.hold = None;
        self.faults_in_row = 0;
        if let Some(s) = self.stuck.as_mut() {
            s.restart();
        }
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
        let dt = self.options.dt;
        let checked = self.limits.check(q, qd, tau);
        let repaired = match self.stuck.as_mut() {
            // A value the limits reject (a spike) never feeds a prediction.
            Some(s) => s.observe(&self.limits.stuck, dt, q, qd, tau, checked.is_none()),
            None => None,
        };
        let (q, qd, terms, checked) = match &repaired {
            Some((q1, qd1)) => (q1, qd1, None, self.limits.check(q1, qd1, tau)),
            None => (q, qd, terms, checked),
        };
        match self.admit(q, qd, tau, checked) {
            Admitted::Stopped { t, fault } => Passed {
                clock: t,
                fault: Some(fault),
                gap,
                run: Run::Stopped,
            },
            Admitted::Sample {
                t,
                bridged: true,
                fault,
                ..
            } => {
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
            Admitted::Sample {
                t,
                bridged: false,
                restarted,
                fault,
            } => {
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
        &self.held[self.newest]
    }

    /// A held sample went through the observers (`terms` its own): the hold begins at it,
    /// or lasts one more.
    #[inline(never)]
    fn hold_sample(&mut self, held: &Held<T, N>, terms: &ObserverTerms<T, N>) {
        if let Some(h) = self.hold.as_mut() {
            h.samples += 1;
            return;
        }
        // How fast the inputs were changing: from the valid sample before the held one (none
        // at a segment's first sample, where the warm-up of its start is in force anyway).
        let rate = if self.run_valid >= 2 {
            let before = self.held[self.newest ^ 1];
            let t0 = self.dynamics.observer_terms(&before.q, &before.qd);
            let (m0, m1) = (
                self.model_input(&before.qd, &t0),
                self.model_input(&held.qd, terms),
            );
            let g = self.lpob.hold_gains();
            SVector::from_fn(|i, _| {
                g.momentum * (terms.momentum[i] - t0.momentum[i]).abs()
                    + g.model * (m1[i] - m0[i]).abs()
                    + g.torque * (held.tau[i] - before.tau[i]).abs()
            })
        } else {
            SVector::zeros()
        };
        self.hold = Some(Hold { samples: 1, rate });
    }

    /// At a fresh sample: if it ends a hold of n samples, sets
    /// [`hold_transient`](Self::hold_transient) and says so. The inputs at the m-th held
    /// sample were off by about m × their change per period before the hold, so the hold left
    /// at most Σ_m m = n(n + 1)/2 times that change through each path's gain, times
    /// [`HOLD_MARGIN`]. The change across the hold itself is not used: it holds whatever force
    /// began meanwhile, which must be seen, not discounted.
    #[inline(always)]
    fn end_hold(&mut self) -> bool {
        match self.hold.take() {
            None => false,
            Some(h) => {
                let n = f64::from(h.samples);
                self.hold_transient = h.rate * T::of_f64(HOLD_MARGIN * n * (n + 1.0) / 2.0);
                true
            }
        }
    }

    /// What the last hold can have left in the LPOB, N·m per joint: [`HOLD_MARGIN`] × its
    /// bound (see [`crate::supervisor`]), set at the first valid sample after it.
    pub fn hold_transient(&self) -> &SVector<T, N> {
        &self.hold_transient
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
        if let Some(s) = self.stuck.as_mut() {
            s.restart();
        }
        self.has_valid = false;
        self.run_valid = 0;
        self.faults_in_row = 0;
        self.after_limit = None;
        self.stopped = false;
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
