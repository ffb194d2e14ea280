//! LPOB + BPOB + supervisor on one evaluation of the dynamics per sample (paper Sect. 4.3).

use nalgebra::SVector;

use crate::distinction::{Event, Priority, Supervisor, SupervisorOptions};
use crate::observer::{ObserverOptions, ResidualFilter};
use crate::startup::{StartupCorrection, StartupOptions};
use crate::{ConvolutionFilter, DiscretizeError, JointFriction, ObserverDynamics, Scalar};

/// What one monitor step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorOutput<T: Scalar, const N: usize> {
    /// LPOB residual (after the start-of-motion correction, if enabled).
    pub lpob: SVector<T, N>,
    /// BPOB residual (after the start-of-motion correction, if enabled).
    pub bpob: SVector<T, N>,
    /// The supervisor's priority after this sample.
    pub priority: Priority,
    /// The event decided at this sample, if any.
    pub event: Option<Event<T, N>>,
}

/// The paper's collision detection and distinction scheme for any dynamics, friction model and
/// pair of filters: the low-pass observer `L` (order `OL`) and the band-pass observer `B`
/// (order `OB`) share the dynamics evaluation; a [`Supervisor`] turns their residuals into
/// events. `step` allocates nothing.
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
    supervisor: Supervisor<T, N>,
    startup: Option<StartupCorrection<T, N>>,
    /// Samples stepped so far; time is k·dt (no accumulated rounding).
    k: u64,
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
    /// Builds both observers at `options.dt`.
    ///
    /// # Errors
    /// [`DiscretizeError`] for a bad period or filter parameters.
    pub fn new(
        dynamics: D,
        friction: Fr,
        lowpass: L,
        bandpass: B,
        options: ObserverOptions<T, N>,
        supervisor: SupervisorOptions<T, N>,
    ) -> Result<Self, DiscretizeError> {
        Ok(Self {
            lpob: ResidualFilter::new(lowpass, options.dt, options.discretization)?,
            bpob: ResidualFilter::new(bandpass, options.dt, options.discretization)?,
            dynamics,
            friction,
            options,
            supervisor: Supervisor::new(supervisor),
            startup: None,
            k: 0,
        })
    }

    /// Enables the start-of-motion correction of Eq. 34 on both residuals.
    pub fn with_startup_correction(mut self, options: StartupOptions<T, N>) -> Self {
        self.startup = Some(StartupCorrection::new(options));
        self
    }

    /// One sample with motor torques; time advances by `dt` per call, from 0.
    pub fn step(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
    ) -> MonitorOutput<T, N> {
        let terms = self.dynamics.observer_terms(q, qd);
        let friction = self.options.compensated_friction(&self.friction, qd);
        let mut lpob = self.lpob.step(&terms, &friction, tau_motor);
        let mut bpob = self.bpob.step(&terms, &friction, tau_motor);
        if let Some(s) = self.startup.as_mut() {
            let delta = s.step(qd, self.options.dt);
            lpob = StartupCorrection::correct(&lpob, &delta);
            bpob = StartupCorrection::correct(&bpob, &delta);
        }
        let event = self.supervisor.step(self.time(), &lpob, &bpob);
        self.k += 1;
        MonitorOutput {
            lpob,
            bpob,
            priority: self.supervisor.priority(),
            event,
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

    /// Clears a latched collision.
    pub fn reset_supervisor(&mut self) {
        self.supervisor.reset();
    }

    /// Time of the next sample, s.
    pub fn time(&self) -> T {
        T::of_f64(self.k as f64 * self.options.dt.as_f64())
    }
}
