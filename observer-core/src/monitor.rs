//! LPOB + BPOB + supervisor on one evaluation of the dynamics per sample (paper Sect. 4.3),
//! with every input sample checked before it reaches a filter.
//!
//! # No sample can blind the monitor
//! A NaN that entered a filter would stay in its state for ever, and an absurd value (a torque
//! spike of 1e9 N·m from a bus error) would ring through it for seconds. So each sample is
//! checked first: every value finite, |q̇| and |τ| within [`SampleLimits`]. A rejected sample is
//! reported as a [`SampleFault`] and replaced by the last valid sample (the inputs are held, the
//! filters keep their time base); after more than `max_bridged` rejected samples in a row the
//! observers stop and restart cleanly at the next valid sample. The monitor keeps detecting
//! afterwards, and a NaN never becomes a 0 in the output: while samples are rejected the output
//! holds the last valid residuals and says so.

use nalgebra::{Matrix1, SMatrix, SVector};

use crate::discretize::Discretization;
use crate::dynamics::JointFriction;
use crate::dynamics::ObserverDynamics;
use crate::dynamics::ObserverTerms;
use crate::dynamics::TERMS_BATCH;
use crate::episode::Episode;
use crate::filter_bank::ChannelFilter;
use crate::filter_bank::FilterBank;
use crate::observer::{ObserverOptions, ObserverStart, ResidualFilter};
use crate::scalar::Scalar;
use crate::startup::{StartupCorrection, StartupOptions};
use crate::state_space::ContinuousStateSpace;
use crate::supervisor::{Event, Priority, Supervisor, SupervisorOptions};
use crate::transfer::ConvolutionFilter;
use crate::validate::{positive, ConfigError};

/// Which input a fault was found in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Signal {
    /// Joint positions q.
    Position,
    /// Joint velocities q̇.
    Velocity,
    /// Motor torques τ (or currents).
    Torque,
}

/// A rejected input sample.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SampleFault {
    /// The input.
    pub signal: Signal,
    /// The joint, 1-based.
    pub joint: usize,
    /// The value (NaN, ±inf or out of range).
    pub value: f64,
    /// `true` if the last valid sample stood in for it; `false` once the observers were
    /// stopped (too many faults in a row) and will restart at the next valid sample.
    pub bridged: bool,
}

/// Plausibility limits of an input sample.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SampleLimits<T> {
    /// Largest credible |q_i|, rad (joints may turn several times: 100 by default).
    pub max_position: T,
    /// Largest credible |q̇_i|, rad/s (50 by default, above any industrial arm's joint speed).
    pub max_velocity: T,
    /// Largest credible |τ_i|, N·m (1e4 by default).
    pub max_torque: T,
    /// How many rejected samples in a row are bridged by holding the last valid one (5).
    pub max_bridged: u32,
}

impl<T: Scalar> Default for SampleLimits<T> {
    fn default() -> Self {
        Self {
            max_position: T::of_f64(100.0),
            max_velocity: T::of_f64(50.0),
            max_torque: T::of_f64(1e4),
            max_bridged: 5,
        }
    }
}

impl<T: Scalar> SampleLimits<T> {
    fn validate(&self) -> Result<(), ConfigError> {
        positive("max_position", self.max_position)?;
        positive("max_velocity", self.max_velocity)?;
        positive("max_torque", self.max_torque)
    }
}

/// Corner of the impact band's extra high-pass section, Hz (see [`crate::supervisor`]).
pub const IMPACT_BAND_HZ: f64 = 10.0;

/// What one monitor step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorOutput<T: Scalar, const N: usize> {
    /// LPOB residual (after the start-of-motion correction, if enabled).
    pub lpob: SVector<T, N>,
    /// BPOB residual (after the start-of-motion correction, if enabled).
    pub bpob: SVector<T, N>,
    /// The impact band: the BPOB through one more high-pass section.
    pub impact: SVector<T, N>,
    /// The supervisor's priority after this sample.
    pub priority: Priority,
    /// The event decided at this sample, if any.
    pub event: Option<Event<T, N>>,
    /// The episode that closed at this sample, if any.
    pub closed: Option<Episode<T, N>>,
    /// Why this input sample was rejected, if it was.
    pub fault: Option<SampleFault>,
}

/// The paper's collision detection and distinction scheme for any dynamics, friction model and
/// pair of filters: the low-pass observer `L` (order `OL`) and the band-pass observer `B`
/// (order `OB`) share the dynamics evaluation; a [`Supervisor`] turns their residuals into
/// events and episodes. `step` allocates nothing and never panics.
#[derive(Clone, Debug)]
pub struct CollisionMonitor<
    T: Scalar,
    D,
    Fr,
    L,
    B,
    const OL: usize,
    const OB: usize,
    const N: usize,
> {
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
    lpob: ResidualFilter<T, L, OL, N>,
    bpob: ResidualFilter<T, B, OB, N>,
    impact: FilterBank<T, 1, N>,
    supervisor: Supervisor<T, N>,
    startup: Option<StartupCorrection<T, N>>,
    limits: SampleLimits<T>,
    /// Whether `held` holds a valid sample yet.
    has_valid: bool,
    held: Held<T, N>,
    faults_in_row: u32,
    stopped: bool,
    last: (SVector<T, N>, SVector<T, N>, SVector<T, N>),
    /// Samples stepped so far; time is k·dt (no accumulated rounding).
    k: u64,
}

/// What [`CollisionMonitor::admit`] decided for a sample.
enum Admitted<T> {
    /// The observers are stopped: the output holds, with this fault.
    Stopped(SampleFault),
    /// The sample (or the held one, if `bridged`) goes through the observers at time `t`.
    Sample {
        t: T,
        bridged: bool,
        fault: Option<SampleFault>,
    },
}

/// One input sample for [`CollisionMonitor::step_block`]: positions, velocities and motor
/// torques, whatever else the caller's record holds.
pub trait JointSample<T: Scalar, const N: usize> {
    /// q, rad.
    fn q(&self) -> &SVector<T, N>;
    /// q̇, rad/s.
    fn qd(&self) -> &SVector<T, N>;
    /// Motor torque τ, N·m.
    fn tau(&self) -> &SVector<T, N>;
}

impl<T: Scalar, const N: usize> JointSample<T, N>
    for (SVector<T, N>, SVector<T, N>, SVector<T, N>)
{
    fn q(&self) -> &SVector<T, N> {
        &self.0
    }
    fn qd(&self) -> &SVector<T, N> {
        &self.1
    }
    fn tau(&self) -> &SVector<T, N> {
        &self.2
    }
}

/// The last valid input sample, which stands in for rejected ones.
#[derive(Clone, Copy, Debug)]
struct Held<T: Scalar, const N: usize> {
    q: SVector<T, N>,
    qd: SVector<T, N>,
    tau: SVector<T, N>,
}

/// The impact band's high-pass section s/(s + ω_h), bilinear (it filters a sampled sequence).
fn impact_band<T: Scalar, const N: usize>(
    hz: T,
    dt: T,
) -> Result<FilterBank<T, 1, N>, ConfigError> {
    positive("impact_band_hz", hz)?;
    let nyquist = T::one() / (dt + dt);
    if !(hz < nyquist) {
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

impl<T, D, Fr, L, B, const OL: usize, const OB: usize, const N: usize>
    CollisionMonitor<T, D, Fr, L, B, OL, OB, N>
where
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    L: ConvolutionFilter<T, OL>,
    B: ConvolutionFilter<T, OB>,
{
    /// Builds both observers at `options.dt`, the impact band at [`IMPACT_BAND_HZ`], the
    /// supervisor, and the default [`SampleLimits`].
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or filter parameters, or a
    /// supervisor setting out of range (named).
    pub fn new(
        dynamics: D,
        friction: Fr,
        lowpass: L,
        bandpass: B,
        options: ObserverOptions<T, N>,
        supervisor: SupervisorOptions<T, N>,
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
            supervisor: Supervisor::new(supervisor)?,
            dynamics,
            friction,
            options,
            startup: None,
            limits: SampleLimits::default(),
            has_valid: false,
            held: Held {
                q: SVector::zeros(),
                qd: SVector::zeros(),
                tau: SVector::zeros(),
            },
            faults_in_row: 0,
            stopped: false,
            last: (SVector::zeros(), SVector::zeros(), SVector::zeros()),
            k: 0,
        })
    }

    /// Sets the corner of the impact band's high-pass section, Hz.
    ///
    /// # Errors
    /// [`ConfigError`] unless 0 < `hz` < Nyquist.
    pub fn with_impact_band_hz(mut self, hz: T) -> Result<Self, ConfigError> {
        self.impact = impact_band(hz, self.options.dt)?;
        Ok(self)
    }

    /// Replaces the input plausibility limits.
    ///
    /// # Errors
    /// [`ConfigError`] unless every limit is finite and > 0.
    pub fn with_sample_limits(mut self, limits: SampleLimits<T>) -> Result<Self, ConfigError> {
        limits.validate()?;
        self.limits = limits;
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

    fn check(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> Option<SampleFault> {
        let l = &self.limits;
        // Every value at once first (no early exit, so no branch per value; NaN fails `<=`),
        // then, for a bad sample only, which one.
        let mut ok = true;
        for i in 0..N {
            ok &= (q[i].abs() <= l.max_position)
                & (qd[i].abs() <= l.max_velocity)
                & (tau[i].abs() <= l.max_torque);
        }
        if ok {
            return None;
        }
        for (signal, v, max) in [
            (Signal::Position, q, l.max_position),
            (Signal::Velocity, qd, l.max_velocity),
            (Signal::Torque, tau, l.max_torque),
        ] {
            for i in 0..N {
                if !v[i].is_finite() || v[i].abs() > max {
                    return Some(SampleFault {
                        signal,
                        joint: i + 1,
                        value: v[i].as_f64(),
                        bridged: true,
                    });
                }
            }
        }
        None
    }

    /// Checks a sample and updates the fault state: [`Admitted::Stopped`] when the observers
    /// are stopped (the output holds), otherwise whether the held sample stands in for it.
    #[inline(always)]
    fn admit(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
    ) -> Admitted<T> {
        let t = self.time();
        self.k += 1;
        let mut fault = self.check(q, qd, tau_motor);
        let bridged = match fault.as_mut() {
            None => {
                self.faults_in_row = 0;
                if self.stopped {
                    // Restart after an outage: an arm that moves restarts with the convolutions
                    // beginning now (exact for its momentum), one at rest in the steady state;
                    // detection re-arms after the warm-up either way.
                    self.stopped = false;
                    let moving = qd.iter().any(|v| v.abs() >= T::of_f64(1e-3));
                    let start = if moving {
                        ObserverStart::Moving
                    } else {
                        self.options.start
                    };
                    self.lpob.reset_with(start);
                    self.bpob.reset_with(start);
                    self.impact.reset();
                    self.supervisor.rearm(t);
                }
                // Field by field: three small copies the compiler inlines.
                self.held.q = *q;
                self.held.qd = *qd;
                self.held.tau = *tau_motor;
                self.has_valid = true;
                false
            }
            Some(f)
                if self.has_valid
                    && !self.stopped
                    && self.faults_in_row < self.limits.max_bridged =>
            {
                self.faults_in_row += 1;
                f.bridged = true;
                true
            }
            Some(f) => {
                // Too many in a row (or nothing valid yet): stop the observers, hold the output.
                f.bridged = false;
                self.stopped = true;
                return Admitted::Stopped(*f);
            }
        };
        Admitted::Sample { t, bridged, fault }
    }

    /// One sample with motor torques; time advances by `dt` per call, from 0.
    pub fn step(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
    ) -> MonitorOutput<T, N> {
        match self.admit(q, qd, tau_motor) {
            Admitted::Stopped(fault) => self.output(None, None, Some(fault)),
            Admitted::Sample {
                t,
                bridged: true,
                fault,
            } => self.advance_held(t, fault),
            // The inputs are used in place: no copy of them per step.
            Admitted::Sample {
                t,
                bridged: false,
                fault,
            } => {
                let terms = self.dynamics.observer_terms(q, qd);
                self.advance(t, qd, tau_motor, &terms, fault)
            }
        }
    }

    /// [`advance`](Self::advance) on the held sample, which stands in for a rejected one.
    fn advance_held(&mut self, t: T, fault: Option<SampleFault>) -> MonitorOutput<T, N> {
        let held = self.held;
        let terms = self.dynamics.observer_terms(&held.q, &held.qd);
        self.advance(t, &held.qd, &held.tau, &terms, fault)
    }

    /// Steps every sample of `samples` in order and hands each output to `sink`, with the
    /// monitor as that step left it and the sample: the same outputs as [`step`](Self::step) one by one, bit
    /// for bit, but the dynamics of [`TERMS_BATCH`] samples are evaluated at once
    /// ([`ObserverDynamics::observer_terms_batch`], SIMD lanes for the built-in arm models).
    /// For log replay. Stops at the first error of `sink` and returns it.
    ///
    /// # Errors
    /// The first error `sink` returns.
    pub fn step_block<S, E>(
        &mut self,
        samples: &[S],
        mut sink: impl FnMut(&Self, &S, &MonitorOutput<T, N>) -> Result<(), E>,
    ) -> Result<(), E>
    where
        S: JointSample<T, N>,
    {
        let mut chunks = samples.chunks_exact(TERMS_BATCH);
        for chunk in &mut chunks {
            let q: [SVector<T, N>; TERMS_BATCH] = core::array::from_fn(|k| *chunk[k].q());
            let qd: [SVector<T, N>; TERMS_BATCH] = core::array::from_fn(|k| *chunk[k].qd());
            let terms = self.dynamics.observer_terms_batch(&q, &qd);
            for k in 0..TERMS_BATCH {
                let tau = chunk[k].tau();
                let out = match self.admit(&q[k], &qd[k], tau) {
                    Admitted::Stopped(fault) => self.output(None, None, Some(fault)),
                    Admitted::Sample {
                        t,
                        bridged: false,
                        fault,
                    } => self.advance(t, &qd[k], tau, &terms[k], fault),
                    Admitted::Sample {
                        t,
                        bridged: true,
                        fault,
                    } => self.advance_held(t, fault),
                };
                sink(self, &chunk[k], &out)?;
            }
        }
        for s in chunks.remainder() {
            let out = self.step(s.q(), s.qd(), s.tau());
            sink(self, s, &out)?;
        }
        Ok(())
    }

    /// The observers, the impact band and the supervisor on an admitted sample at time `t`.
    #[inline(always)]
    fn advance(
        &mut self,
        t: T,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
        terms: &ObserverTerms<T, N>,
        fault: Option<SampleFault>,
    ) -> MonitorOutput<T, N> {
        let friction = self.options.compensated_friction(&self.friction, qd);
        let mut lpob = self.lpob.step(terms, &friction, tau);
        let mut bpob = self.bpob.step(terms, &friction, tau);
        if let Some(s) = self.startup.as_mut() {
            let delta = s.step(qd, self.options.dt);
            lpob = StartupCorrection::correct(&lpob, &delta);
            bpob = StartupCorrection::correct(&bpob, &delta);
        }
        let impact = self.impact.step(&bpob);
        self.last = (lpob, bpob, impact);
        let out = self.supervisor.step(t, qd, &lpob, &bpob, &impact);
        if out.event.is_none() && out.closed.is_none() {
            // Most samples: no event or episode to move into the output.
            return self.output(None, None, fault);
        }
        self.output(out.event, out.closed, fault)
    }

    // Inlined so that a `None` event or episode is written as a tag, not copied in full.
    #[inline(always)]
    fn output(
        &self,
        event: Option<Event<T, N>>,
        closed: Option<Episode<T, N>>,
        fault: Option<SampleFault>,
    ) -> MonitorOutput<T, N> {
        MonitorOutput {
            lpob: self.last.0,
            bpob: self.last.1,
            impact: self.last.2,
            priority: self.supervisor.priority(),
            event,
            closed,
            fault,
        }
    }

    /// As [`step`](Self::step) with motor currents (τ = n_har·K_dri·i_m).
    pub fn step_current(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        current: &SVector<T, N>,
    ) -> MonitorOutput<T, N> {
        let tau = self.options.motor.torque(current);
        self.step(q, qd, &tau)
    }

    /// Clears a latched collision (the observers keep running).
    pub fn reset_supervisor(&mut self) {
        self.supervisor.reset();
    }

    /// Back to the state after construction: observers restart at the next sample, the
    /// supervisor is normal, time is 0.
    pub fn reset(&mut self) {
        self.lpob.reset();
        self.bpob.reset();
        self.impact.reset();
        self.supervisor.reset();
        if let Some(s) = self.startup.as_mut() {
            s.reset();
        }
        self.has_valid = false;
        self.faults_in_row = 0;
        self.stopped = false;
        self.last = (SVector::zeros(), SVector::zeros(), SVector::zeros());
        self.k = 0;
    }

    /// The supervisor (its options, priority and the episode in progress).
    pub fn supervisor(&self) -> &Supervisor<T, N> {
        &self.supervisor
    }

    /// The episode in progress, if any (a log tool closes it at the end of a log).
    pub fn current_episode(&self) -> Option<&Episode<T, N>> {
        self.supervisor.current_episode()
    }

    /// Closes the episode in progress at the last sample's time (at the end of a log).
    pub fn finish(&mut self) -> Option<Episode<T, N>> {
        let t = T::of_f64(self.k.saturating_sub(1) as f64 * self.options.dt.as_f64());
        self.supervisor.close_episode(t)
    }

    /// Time of the next sample, s.
    pub fn time(&self) -> T {
        T::of_f64(self.k as f64 * self.options.dt.as_f64())
    }
}
