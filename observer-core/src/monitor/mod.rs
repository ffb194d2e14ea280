//! LPOB + BPOB + supervisor on one evaluation of the dynamics per sample (paper Sect. 4.3),
//! with every input sample checked before it reaches a filter.
//!
//! # No sample can blind the monitor
//! A NaN that entered a filter would stay in its state for ever, and an absurd value (a torque
//! spike of 1e9 N·m from a bus error) would ring through it for seconds. So each sample is
//! checked first: every value finite, |q̇| and |τ| within [`SampleLimits`], and q where the
//! velocities say it can be from the last valid sample (an encoder glitch). A rejected sample is
//! reported as a [`SampleFault`] and replaced by the last valid sample (the inputs are held, the
//! filters keep their time base); after more than `max_bridged` rejected samples in a row the
//! observers stop and restart cleanly at the next valid sample. A channel that repeats its
//! value bit for bit for longer than its calibrated [`StuckLimits`] is stuck: the observers stop
//! at once and restart when it changes (a frozen velocity reads as a force at once). The
//! monitor keeps detecting afterwards, and a NaN never becomes a 0 in the output: while samples are rejected the output
//! holds the last valid residuals and says so. No episode opens on a bridged sample, and
//! within the supervisor's warm-up after one only an LPOB beyond what the hold can have left
//! opens one ([`crate::supervisor`] derives the bound): holding the inputs for a sample
//! disturbs the residuals itself, and that is no external force, but a force far beyond it
//! is (issue 37: a torque channel saturated for one row at an impact hid the impact).

mod input;
mod residuals;

pub use input::{
    FaultReason, JointLimits, RepeatTracker, SampleFault, SampleLimits, Signal, StuckChannels,
    StuckLimits, JOINT_LIMIT_FACTOR, PREDICTED_UP_TO, REPAIR_FROM, STUCK_ALLOWANCE, STUCK_FACTOR,
};
pub use residuals::{ResidualMonitor, ResidualOutput, HOLD_MARGIN, IMPACT_BAND_HZ};

use nalgebra::SVector;

use crate::dynamics::{JointFriction, ObserverDynamics};
use crate::episode::Episode;
use crate::observer::ObserverOptions;
use crate::sample::Sample;
use crate::scalar::Scalar;
use crate::startup::StartupOptions;
use crate::supervisor::{Event, Priority, Supervisor, SupervisorOptions, SupervisorOutput};
use crate::thresholds::Motion;
use crate::transfer::ConvolutionFilter;
use crate::validate::ConfigError;
use residuals::{Passed, Run};

/// What one monitor step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorOutput<T: Scalar, const N: usize> {
    /// The sample's time on the monitor's clock: the start time + k·dt, s.
    pub t: T,
    /// N1, the LPOB thresholds in force at this sample (they follow the joint states), N·m.
    pub lpob_thresholds: SVector<T, N>,
    /// LPOB residual (after the start-of-motion correction, if enabled).
    pub lpob: SVector<T, N>,
    /// BPOB residual (after the start-of-motion correction, if enabled).
    pub bpob: SVector<T, N>,
    /// The impact band: the BPOB through one more high-pass section.
    pub impact: SVector<T, N>,
    /// The supervisor's priority after this sample.
    pub priority: Priority,
    /// The event decided at this sample, if any, on the monitor's clock.
    pub event: Option<Event<T, N>>,
    /// The episode that closed at this sample, if any, on the monitor's clock.
    pub closed: Option<Episode<T, N>>,
    /// Why this input sample was rejected, if it was.
    pub fault: Option<SampleFault>,
    /// The time without samples before this one, s, when it ends a gap in a log: a new segment
    /// starts here (the observers restart, detection re-arms after the warm-up, and the
    /// episode in progress closed at the last sample before the gap, in `closed`).
    pub gap: Option<T>,
}

/// The paper's collision detection and distinction scheme for any dynamics, friction model and
/// pair of filters: a [`ResidualMonitor`] (the low-pass observer `L` of order `OL` and the
/// band-pass observer `B` of order `OB` on one dynamics evaluation) followed by a
/// [`Supervisor`] that turns their residuals into events and episodes. `step` allocates
/// nothing and never panics.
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
    residuals: ResidualMonitor<T, D, Fr, L, B, OL, OB, N>,
    supervisor: Supervisor<T, N>,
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
        let supervisor = Supervisor::new(supervisor)?;
        let mut residuals = ResidualMonitor::new(dynamics, friction, lowpass, bandpass, options)?;
        if supervisor.is_enveloped() {
            residuals = residuals.with_dynamic_torque();
        }
        Ok(Self {
            residuals,
            supervisor,
        })
    }

    /// Sets the time of the first sample, s (0 by default): the times of the outputs, events
    /// and episodes count from it, as the log's clock does.
    ///
    /// # Errors
    /// [`ConfigError`] unless `t0` is finite.
    pub fn with_start_time(mut self, t0: T) -> Result<Self, ConfigError> {
        self.residuals.set_start_time(t0)?;
        Ok(self)
    }

    /// As [`with_start_time`](Self::with_start_time), in place (before a replay of a log).
    ///
    /// # Errors
    /// [`ConfigError`] unless `t0` is finite; the start time is then unchanged.
    pub fn set_start_time(&mut self, t0: T) -> Result<(), ConfigError> {
        self.residuals.set_start_time(t0)
    }

    /// Sets the corner of the impact band's high-pass section, Hz.
    ///
    /// # Errors
    /// [`ConfigError`] unless 0 < `hz` < Nyquist.
    pub fn with_impact_band_hz(mut self, hz: T) -> Result<Self, ConfigError> {
        self.residuals = self.residuals.with_impact_band_hz(hz)?;
        Ok(self)
    }

    /// Both observers for a torque channel logged through a first-order low-pass
    /// ([`ResidualMonitor::with_torque_lowpass`]).
    ///
    /// # Errors
    /// [`ConfigError`] unless `time_constant` is finite and in [0, 1] s.
    pub fn with_torque_lowpass(mut self, time_constant: T) -> Result<Self, ConfigError> {
        self.residuals = self.residuals.with_torque_lowpass(time_constant)?;
        Ok(self)
    }

    /// Replaces the input plausibility limits.
    ///
    /// # Errors
    /// [`ConfigError`] unless every limit is finite and > 0.
    pub fn with_sample_limits(mut self, limits: SampleLimits<T, N>) -> Result<Self, ConfigError> {
        self.residuals = self.residuals.with_sample_limits(limits)?;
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
        self.residuals = self.residuals.with_startup_correction(options)?;
        Ok(self)
    }

    /// The supervisor after the residuals of one sample (`qd` its velocities).
    #[inline(always)]
    fn supervise(
        supervisor: &mut Supervisor<T, N>,
        residuals: &ResidualMonitor<T, D, Fr, L, B, OL, OB, N>,
        p: Passed<T>,
    ) -> MonitorOutput<T, N> {
        let (lpob, bpob, impact) = residuals.last();
        let interrupted = match p.gap {
            Some((from, _)) => supervisor.interrupt(from),
            None => None,
        };
        let mut out = match p.run {
            Run::Stopped => SupervisorOutput::NOTHING,
            Run::Fresh {
                restarted,
                after_hold,
            } => {
                if restarted {
                    supervisor.restarted(p.clock);
                }
                if after_hold {
                    supervisor.hold_ended(residuals.hold_transient());
                }
                let [dynamic, model, gravity, spread] = residuals.motion();
                // The velocities the observers took (a repeating one as predicted).
                let m = Motion {
                    qd: residuals.held_qd(),
                    dynamic,
                    model,
                    gravity,
                    spread,
                };
                supervisor.step(p.clock, &m, lpob, bpob, impact)
            }
            Run::Bridged => {
                // A held sample stands in for a rejected one: the hold itself disturbs the
                // residuals (the momentum stops changing for a sample), so no episode may open
                // on it or while that decays. Detection re-arms the warm-up after the last
                // rejected sample (issue 17: a rejected sample never opens an episode).
                supervisor.rearm(p.clock);
                if p.fault.is_some_and(|f| f.is_saturation()) {
                    supervisor.saturated();
                }
                let [dynamic, model, gravity, spread] = residuals.motion();
                let m = Motion {
                    qd: residuals.held_qd(),
                    dynamic,
                    model,
                    gravity,
                    spread,
                };
                supervisor.step(p.clock, &m, lpob, bpob, impact)
            }
        };
        if interrupted.is_some() {
            out.closed = interrupted;
        }
        let start = residuals.start_time();
        let mut o = MonitorOutput {
            t: p.clock + start,
            lpob_thresholds: supervisor.lpob_thresholds(),
            lpob: *lpob,
            bpob: *bpob,
            impact: *impact,
            priority: supervisor.priority(),
            event: None,
            closed: None,
            fault: p.fault,
            gap: p.gap.map(|g| g.1),
        };
        // Most samples have neither: only then are the large options moved into the output.
        if out.event.is_some() || out.closed.is_some() {
            o.event = out.event.map(|mut e| {
                e.shift_time(start);
                e
            });
            o.closed = out.closed.map(|mut e| {
                e.shift_time(start);
                e
            });
        }
        o
    }

    /// One sample with motor torques; time advances by `dt` per call, from the start time.
    pub fn step(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
    ) -> MonitorOutput<T, N> {
        let p = self.residuals.pass(q, qd, tau_motor, None, None);
        Self::supervise(&mut self.supervisor, &self.residuals, p)
    }

    /// As [`step`](Self::step) with motor currents (τ = n_har·K_dri·i_m).
    pub fn step_current(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        current: &SVector<T, N>,
    ) -> MonitorOutput<T, N> {
        let tau = self.residuals.options().motor.torque(current);
        self.step(q, qd, &tau)
    }

    /// Steps every sample of `samples` in order and hands each output to `sink` with its
    /// sample: the same outputs as [`step`](Self::step) one by one, bit for bit, but the
    /// dynamics of [`TERMS_BATCH`](crate::TERMS_BATCH) samples are evaluated at once
    /// ([`ObserverDynamics::observer_terms_batch`], SIMD lanes for the built-in arm models).
    /// For log replay. The monitor's clock is the start time + k·dt, on the grid a log reader
    /// delivers; a sample more than half a period after it ends a gap
    /// ([`MonitorOutput::gap`]).
    pub fn step_block(
        &mut self,
        samples: &[Sample<T, N>],
        mut sink: impl FnMut(&Sample<T, N>, &MonitorOutput<T, N>),
    ) {
        let stepped = self.try_step_block(samples, |s, o| {
            sink(s, o);
            Ok::<(), core::convert::Infallible>(())
        });
        if let Err(never) = stepped {
            match never {}
        }
    }

    /// As [`step_block`](Self::step_block) with a sink that can fail (a full disk): stops at
    /// the first error of `sink` and returns it.
    ///
    /// # Errors
    /// The first error `sink` returns.
    pub fn try_step_block<E>(
        &mut self,
        samples: &[Sample<T, N>],
        mut sink: impl FnMut(&Sample<T, N>, &MonitorOutput<T, N>) -> Result<(), E>,
    ) -> Result<(), E> {
        let supervisor = &mut self.supervisor;
        self.residuals.pass_block(samples, |res, s, p| {
            sink(s, &Self::supervise(supervisor, res, p))
        })
    }

    /// Clears a latched collision (the observers keep running).
    pub fn reset_supervisor(&mut self) {
        self.supervisor.reset();
    }

    /// Back to the state after construction: observers restart at the next sample, the
    /// supervisor is normal, time is the start time.
    pub fn reset(&mut self) {
        self.residuals.reset();
        self.supervisor.reset();
    }

    /// The supervisor (its options, priority, and the episode in progress on its own clock,
    /// which counts from 0).
    pub fn supervisor(&self) -> &Supervisor<T, N> {
        &self.supervisor
    }

    /// The observers' half.
    pub fn residuals(&self) -> &ResidualMonitor<T, D, Fr, L, B, OL, OB, N> {
        &self.residuals
    }

    /// The episode in progress so far, if any, on the monitor's clock.
    pub fn current_episode(&self) -> Option<Episode<T, N>> {
        self.supervisor.current_episode().map(|e| {
            let mut e = *e;
            e.shift_time(self.residuals.start_time());
            e
        })
    }

    /// Closes the episode in progress at the last sample's time (at the end of a log).
    pub fn finish(&mut self) -> Option<Episode<T, N>> {
        let t = self.residuals.last_clock();
        self.supervisor.close_episode(t).map(|mut e| {
            e.shift_time(self.residuals.start_time());
            e
        })
    }

    /// Time of the next sample on the monitor's clock, s.
    pub fn time(&self) -> T {
        self.residuals.time()
    }
}
