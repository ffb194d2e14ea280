//! The convolution-filtering force observer (paper Sect. 3–4.1, Eq. 9–14, 29–31): a virtual
//! force sensor from joint positions, velocities and motor torques (or currents), needing no
//! acceleration.
//!
//! # Sign convention
//! The arm obeys M q̈ + C q̇ + G + F = τ_m + τ_ext (Eq. 1 with the motor torque τ_m and the
//! external joint torque τ_ext = Jᵀ F_c, Eq. 27). The observer returns
//!
//! r = τ̂_f − f * τ_m ≈ f * τ_ext,
//!
//! the external torque seen through the filter, positive in the direction it pushes the joint.
//! The paper writes τ_cf = f * τ − τ̂_f (Eq. 31) with τ the joint torque that already contains
//! the collision torque; with the measured motor torque in its place that expression is −f * τ_ext,
//! so it is negated here so that the sign of r is the direction of the force (Eq. 33).

use nalgebra::{SMatrix, SVector};

use crate::discretize::Discretization;
use crate::dynamics::JointFriction;
use crate::dynamics::ObserverDynamics;
use crate::dynamics::ObserverTerms;
use crate::filter_bank::ChannelFilter;
use crate::filter_bank::FilterBank;
use crate::motor::MotorModel;
use crate::scalar::Scalar;
use crate::transfer::ConvolutionFilter;
use crate::transfer::TransferFunction;
use crate::validate::{positive, ConfigError};

/// How the observer's filters are started at the first sample (or after a reset).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ObserverStart {
    /// As if every input (momentum, model terms, motor torque) had been constant before the first
    /// sample: the filters start in their steady state, so the LPOB starts at the apparent
    /// external torque F(0)·(G + F − Cᵀq̇ − τ_m) and the BPOB (zero DC gain) at 0. Exact for an arm
    /// at rest, which is how every log and every controller start begins; a residual offset at
    /// the first sample (model error, a payload) then gives no start transient in any filter.
    #[default]
    SteadyState,
    /// The convolutions start at the first sample (Eq. 11 with the −f·P(0) term): the residual
    /// starts at 0 and no momentum transient appears even on a moving arm, but an offset in the
    /// residual enters as a step (a band-pass transient). For starting mid-motion on a model
    /// that fits.
    Moving,
}

impl ObserverStart {
    /// A joint faster than this, rad/s, makes a restart [`Moving`](Self::Moving).
    pub const MOVING_SPEED: f64 = 1e-3;

    /// How observers restart after an outage or a gap at a sample with velocities `qd`: an arm
    /// that moves restarts with the convolutions beginning there (exact for its momentum), one
    /// at rest with `at_rest`. The monitor and every fit that mirrors its residual restart by
    /// this one rule, so that their filters agree sample for sample after the restart.
    pub fn restart<T: Scalar, const N: usize>(qd: &SVector<T, N>, at_rest: Self) -> Self {
        if qd.iter().any(|v| v.abs() >= T::of_f64(Self::MOVING_SPEED)) {
            Self::Moving
        } else {
            at_rest
        }
    }
}

/// Settings of a [`ConvolutionObserver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverOptions<T: Scalar, const N: usize> {
    /// Sample period, s (1e-3 for a 1 kHz loop).
    pub dt: T,
    /// Discretization of f and ḟ for the model terms P, G, F(q̇), Cᵀq̇: samples of continuous
    /// signals, so a first-order hold (linear interpolation) by default (see
    /// [`crate::discretize`]).
    pub discretization: Discretization<T>,
    /// Discretization of f for the motor torque. A drive applies the commanded torque (current)
    /// for the whole period after the sample, so the logged torque is held: zero-order hold by
    /// default. Interpolating it instead (FOH) smears every torque step over two samples and
    /// leaves a floor after a large impact (measured on the MuJoCo UR5 logs: 60× the reference
    /// momentum observer's).
    pub torque_hold: Discretization<T>,
    /// How the filters start.
    pub start: ObserverStart,
    /// Subtract the friction model F(q̇) (paper Sect. 4.2, Fig. 6). On by default.
    pub friction_compensation: bool,
    /// For [`ConvolutionObserver::step_current`].
    pub motor: MotorModel<T, N>,
}

impl<T: Scalar, const N: usize> ObserverOptions<T, N> {
    /// The friction torque the observer subtracts: F(q̇) when compensation is on, else zero.
    #[inline]
    pub fn compensated_friction<Fr: JointFriction<T, N>>(
        &self,
        friction: &Fr,
        qd: &SVector<T, N>,
    ) -> SVector<T, N> {
        if self.friction_compensation {
            friction.friction(qd)
        } else {
            SVector::zeros()
        }
    }

    /// Defaults at sample period `dt`.
    pub fn new(dt: T) -> Self {
        Self {
            dt,
            discretization: Discretization::FirstOrderHold,
            torque_hold: Discretization::ZeroOrderHold,
            start: ObserverStart::SteadyState,
            friction_compensation: true,
            motor: MotorModel::default(),
        }
    }
}

/// The filtering half of the observer (Eq. 30–31) for a strictly proper filter `F` of order
/// `ORDER` on `N` joints, fed with precomputed model terms. [`ConvolutionObserver`] wraps it
/// with a dynamics model; [`CollisionMonitor`](crate::monitor::CollisionMonitor) runs two of them on one
/// evaluation of the dynamics. It contains no filter-specific code: f and its ḟ counterpart
/// come from [`ConvolutionFilter`].
#[derive(Clone, Debug)]
pub struct ResidualFilter<T: Scalar, F, const ORDER: usize, const N: usize> {
    filter: F,
    /// f * (G + F − Cᵀq̇) with the model-term discretization, or f * (G + F) alone when the
    /// dynamic torque is kept.
    f_bank: FilterBank<T, ORDER, N>,
    /// f * Cᵀq̇, kept apart (only with [`keeping_dynamic_torque`](Self::keeping_dynamic_torque))
    /// so that the model's dynamic torque f * (Mq̈ + Cq̇) is known.
    coriolis_bank: FilterBank<T, ORDER, N>,
    /// Whether the dynamic and model torques are computed (one more bank per step).
    keep_dynamic: bool,
    /// f * τ_m with the torque hold.
    torque_bank: FilterBank<T, ORDER, N>,
    /// ḟ * P.
    fdot_bank: FilterBank<T, ORDER, N>,
    start_mode: ObserverStart,
    /// Overrides `start_mode` for the next start only (a restart mid-motion).
    next_start: Option<ObserverStart>,
    /// f(0⁺).
    f0: T,
    /// Continuous input column B of f: the state f leaves after a unit impulse.
    b_cont: SVector<T, ORDER>,
    started: bool,
    residual: SVector<T, N>,
    /// f * (Mq̈ + Cq̇) = ḟ*P + f(0⁺)P − f*Cᵀq̇ of the last sample.
    dynamic: SVector<T, N>,
    /// f * (G + F) of the last sample.
    static_torque: SVector<T, N>,
    /// A torque channel that reaches the log through a first-order low-pass (a joint-torque
    /// sensor): the same low-pass on the model's side.
    sensor: Option<SensorLowPass<T, N>>,
    /// What a one-sample error in each input can leave in the residual afterwards.
    hold_gains: HoldGains<T>,
}

/// How far a one-sample error in each input of the residual can move it at any later sample:
/// the peak of each path's discrete impulse response after the pulse
/// ([`DiscreteStateSpace::impulse_tail_peak`](crate::DiscreteStateSpace::impulse_tail_peak)).
/// A held sample (the last valid one standing in for a rejected one) is such an error in
/// every input, of the size of what the inputs moved meanwhile, so these gains bound what the
/// hold leaves in the residual once samples return ([`crate::monitor`]). The f(0⁺)·P term
/// acts at its own sample only and is not part of the momentum's tail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldGains<T> {
    /// From the momentum P, through ḟ, 1/s.
    pub momentum: T,
    /// From the model terms G + F − Cᵀq̇, through f (first-order hold by default).
    pub model: T,
    /// From the motor torque, through f with the torque's hold.
    pub torque: T,
}

impl<T: Scalar, F: ConvolutionFilter<T, ORDER>, const ORDER: usize, const N: usize>
    ResidualFilter<T, F, ORDER, N>
{
    /// Discretizes f and ḟ at period `dt` with `method` for the model terms and `torque_hold`
    /// for the motor torque, starting as `start` says.
    ///
    /// # Errors
    /// [`ConfigError::UnstableFilter`] if f has a pole with non-negative real part (its residual
    /// would drift or diverge); [`ConfigError::Discretize`] for a bad period or parameters.
    pub fn new(
        filter: F,
        dt: T,
        method: Discretization<T>,
        torque_hold: Discretization<T>,
        start: ObserverStart,
    ) -> Result<Self, ConfigError> {
        Self::named(filter, dt, method, torque_hold, start, "observer")
    }

    /// As [`new`](Self::new), naming the filter in the error.
    pub fn named(
        filter: F,
        dt: T,
        method: Discretization<T>,
        torque_hold: Discretization<T>,
        start: ObserverStart,
        which: &'static str,
    ) -> Result<Self, ConfigError> {
        positive("dt", dt)?;
        if !filter.is_stable() || !filter.denominator().iter().all(|c| c.is_finite()) {
            return Err(ConfigError::UnstableFilter { which });
        }
        let f_ss = filter.state_space();
        let fd = f_ss.discretize(dt, method)?;
        let ft = f_ss.discretize(dt, torque_hold)?;
        let gd = filter.derivative().state_space().discretize(dt, method)?;
        let hold_gains = HoldGains {
            momentum: gd.impulse_tail_peak(),
            model: fd.impulse_tail_peak(),
            torque: ft.impulse_tail_peak(),
        };
        Ok(Self {
            hold_gains,
            f0: filter.initial_value(),
            filter,
            f_bank: FilterBank::new(fd),
            coriolis_bank: FilterBank::new(fd),
            keep_dynamic: false,
            torque_bank: FilterBank::new(ft),
            fdot_bank: FilterBank::new(gd),
            start_mode: start,
            next_start: None,
            b_cont: f_ss.b,
            started: false,
            residual: SVector::zeros(),
            dynamic: SVector::zeros(),
            static_torque: SVector::zeros(),
            sensor: None,
        })
    }

    /// The same filter for a torque channel logged through a first-order low-pass of time
    /// constant `time_constant` s (a torque sensor's smoothing; 0: none): the model's side of
    /// Eq. 31 passes through the same low-pass, so the residual is the low-passed f * τ_ext
    /// instead of f * τ_ext plus the model torque's change over the sensor's lag. Filters
    /// commute: L·(f*τ) − L·τ̂_f = L·(f*τ − τ̂_f). No torque is differentiated (deconvolving
    /// the sensor would amplify its noise by T·ω_f).
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] unless `time_constant` is finite and in [0, 1] s.
    pub fn with_sensor_lowpass(mut self, time_constant: T, dt: T) -> Result<Self, ConfigError> {
        self.set_sensor_lowpass(time_constant, dt)?;
        Ok(self)
    }

    /// As [`with_sensor_lowpass`](Self::with_sensor_lowpass), in place.
    ///
    /// # Errors
    /// As [`with_sensor_lowpass`](Self::with_sensor_lowpass).
    pub fn set_sensor_lowpass(&mut self, time_constant: T, dt: T) -> Result<(), ConfigError> {
        crate::validate::in_range(
            "torque_lowpass",
            time_constant,
            0.0,
            1.0,
            "a time constant in [0, 1] s",
        )?;
        self.sensor = (time_constant > T::zero()).then(|| SensorLowPass {
            pole: (-dt / time_constant).exp(),
            momentum: SVector::zeros(),
            gf: SVector::zeros(),
            coriolis: SVector::zeros(),
        });
        Ok(())
    }

    /// The same filter computing the model's dynamic and whole torques at each step
    /// ([`dynamic_torque`](Self::dynamic_torque), [`model_torque`](Self::model_torque)), which
    /// thresholds that grow with the state need: Cᵀq̇ is filtered apart, one more bank.
    pub fn keeping_dynamic_torque(mut self) -> Self {
        self.keep_dynamic = true;
        self
    }

    /// Whether the dynamic and model torques are computed.
    #[inline(always)]
    pub fn keeps_dynamic_torque(&self) -> bool {
        self.keep_dynamic
    }

    /// Starts at a sample with generalized momentum P(0), model terms G + F and Cᵀq̇ and
    /// motor torque τ(0), as the [`ObserverStart`] mode says. [`step`](Self::step) calls it on
    /// the first sample after a reset.
    pub fn start(
        &mut self,
        p0: &SVector<T, N>,
        gf0: &SVector<T, N>,
        ctq0: &SVector<T, N>,
        tau0: &SVector<T, N>,
    ) {
        match self.next_start.take().unwrap_or(self.start_mode) {
            ObserverStart::SteadyState => {
                // Constant inputs forever: every bank at its steady state (a strictly stable
                // filter always has one). ḟ has DC gain −f(0⁺), so ḟ*P + f(0⁺)P = 0 and the
                // residual is F(0)·(G + F − Cᵀq̇ − τ).
                let u0 = self.model_input(gf0, ctq0);
                let ok = self.f_bank.reset_to_steady_state(&u0).is_ok()
                    && self.coriolis_bank.reset_to_steady_state(ctq0).is_ok()
                    && self.torque_bank.reset_to_steady_state(tau0).is_ok()
                    && self.fdot_bank.reset_to_steady_state(p0).is_ok();
                if !ok {
                    self.start_moving(p0, gf0, ctq0, tau0);
                }
            }
            ObserverStart::Moving => self.start_moving(p0, gf0, ctq0, tau0),
        }
        self.residual = SVector::zeros();
        self.dynamic = SVector::zeros();
        self.started = true;
    }

    /// The convolutions of Eq. 30 start at this instant, so the −f·P(0) term of Eq. 11 puts f's
    /// continuous state at −B·P(0) and ḟ's at zero; an arm that is already moving then gives no
    /// start transient.
    fn start_moving(
        &mut self,
        p0: &SVector<T, N>,
        gf0: &SVector<T, N>,
        ctq0: &SVector<T, N>,
        tau0: &SVector<T, N>,
    ) {
        let u0 = self.model_input(gf0, ctq0);
        let start = self.b_cont * p0.transpose();
        if self.keep_dynamic {
            // The −f·P(0) term is the motion's own, so it belongs in the dynamic torque
            // f * (Mq̈ + Cq̇), which the envelope holds for 0.1 s: in the G + F bank it would
            // leave D at f(0⁺)·P(0) (hundreds of N·m on a moving arm) after every restart, and
            // N1 raised with it. The Coriolis bank is the same filter f and is subtracted, so
            // it takes +B·P(0); the residual is the same either way (f is linear).
            self.f_bank.set_continuous_state(&SMatrix::zeros(), &u0);
            self.coriolis_bank.set_continuous_state(&start, ctq0);
        } else {
            self.f_bank.set_continuous_state(&(-start), &u0);
            self.coriolis_bank
                .set_continuous_state(&SMatrix::zeros(), ctq0);
        }
        self.torque_bank
            .set_continuous_state(&SMatrix::zeros(), tau0);
        self.fdot_bank.set_continuous_state(&SMatrix::zeros(), p0);
    }

    /// What `f_bank` filters: G + F alone when Cᵀq̇ has a bank of its own, else G + F − Cᵀq̇.
    #[inline(always)]
    fn model_input(&self, gf: &SVector<T, N>, ctq: &SVector<T, N>) -> SVector<T, N> {
        if self.keep_dynamic {
            *gf
        } else {
            gf - ctq
        }
    }

    /// What a one-sample error in each input can leave in the residual afterwards.
    pub fn hold_gains(&self) -> &HoldGains<T> {
        &self.hold_gains
    }

    /// Has [`start`](Self::start) been called since the last reset?
    pub fn is_started(&self) -> bool {
        self.started
    }

    /// One sample from the model terms, the friction torque (zero when compensation is off) and
    /// the motor torque; returns r ≈ f * τ_ext.
    #[inline]
    pub fn step(
        &mut self,
        terms: &ObserverTerms<T, N>,
        friction: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
    ) -> SVector<T, N> {
        // H = G + F − Cᵀq̇ (Eq. 8 with Eq. 2). The paper prints +Cᵀq̇ in Eq. 13, 14 and 30: a sign
        // error, since −Ṁq̇ + Cq̇ = −(C + Cᵀ)q̇ + Cq̇ = −Cᵀq̇. The De Luca equivalence test fails
        // with the printed sign.
        let first = !self.started;
        let (momentum, gf, ctq) = match self.sensor.as_mut() {
            Some(lp) => lp.step(
                &terms.momentum,
                &(terms.gravity + friction),
                &terms.coriolis_transpose,
                first,
            ),
            None => (
                terms.momentum,
                terms.gravity + friction,
                terms.coriolis_transpose,
            ),
        };
        if first {
            self.start(&momentum, &gf, &ctq, tau_motor);
        }
        let fdot_p = self.fdot_bank.step(&momentum);
        let f_tau = self.torque_bank.step(tau_motor);
        if self.keep_dynamic {
            // Filtered apart (f is linear): G + F, and Cᵀq̇, so the dynamic torque is known.
            self.dynamic = fdot_p + momentum * self.f0 - self.coriolis_bank.step(&ctq);
            self.static_torque = self.f_bank.step(&gf);
            self.residual = self.dynamic + self.static_torque - f_tau;
        } else {
            let u = gf - ctq;
            let filtered = self.f_bank.step(&u) - f_tau;
            self.residual = fdot_p + momentum * self.f0 + filtered;
        }
        self.residual
    }

    /// The model's whole joint torque of the last sample through the filter,
    /// f * (Mq̈ + Cq̇ + G + F) = τ̂_f of Eq. 30: what the torque channel should read, filtered.
    /// Zero unless the filter was built
    /// [`keeping_dynamic_torque`](Self::keeping_dynamic_torque).
    pub fn model_torque(&self) -> SVector<T, N> {
        self.dynamic + self.static_torque
    }

    /// The model's dynamic torque of the last sample through the filter, f * (Mq̈ + Cq̇)
    /// = ḟ*P + f(0⁺)P − f*Cᵀq̇ (Eq. 10–13 without G and F): what the arm's own motion asks
    /// of the motors, with no acceleration differentiated. It is what an inertial error
    /// ΔM·q̈ scales with, so thresholds grow with it ([`crate::envelope`]). Zero unless the
    /// filter was built [`keeping_dynamic_torque`](Self::keeping_dynamic_torque).
    pub fn dynamic_torque(&self) -> &SVector<T, N> {
        &self.dynamic
    }

    /// The last residual.
    pub fn residual(&self) -> &SVector<T, N> {
        &self.residual
    }

    /// The filter f.
    pub fn filter(&self) -> &F {
        &self.filter
    }

    /// Forgets the state; the next step starts afresh with `start` instead of the configured
    /// mode (once).
    pub fn reset_with(&mut self, start: ObserverStart) {
        self.reset();
        self.next_start = Some(start);
    }

    /// Forgets the state; the next step starts afresh.
    pub fn reset(&mut self) {
        self.started = false;
        self.f_bank.reset();
        self.coriolis_bank.reset();
        self.torque_bank.reset();
        self.fdot_bank.reset();
        self.residual = SVector::zeros();
        self.dynamic = SVector::zeros();
        self.static_torque = SVector::zeros();
    }
}

/// The observer of Eq. 30–31 for any dynamics `D`, friction model `Fr` and strictly proper
/// filter `F` of order `ORDER`, on `N` joints.
#[derive(Clone, Debug)]
pub struct ConvolutionObserver<T: Scalar, D, Fr, F, const ORDER: usize, const N: usize> {
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
    core: ResidualFilter<T, F, ORDER, N>,
}

impl<T, D, Fr, F, const ORDER: usize, const N: usize> ConvolutionObserver<T, D, Fr, F, ORDER, N>
where
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    F: ConvolutionFilter<T, ORDER>,
{
    /// Discretizes f and ḟ at `options.dt`.
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or filter parameters.
    pub fn new(
        dynamics: D,
        friction: Fr,
        filter: F,
        options: ObserverOptions<T, N>,
    ) -> Result<Self, ConfigError> {
        Ok(Self {
            core: ResidualFilter::new(
                filter,
                options.dt,
                options.discretization,
                options.torque_hold,
                options.start,
            )?,
            dynamics,
            friction,
            options,
        })
    }

    /// One control sample: joint positions, velocities and motor torques; returns the residual
    /// r ≈ f * τ_ext (see the module documentation for the sign). Allocation-free, no
    /// data-dependent loops.
    pub fn step(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
    ) -> SVector<T, N> {
        let terms = self.dynamics.observer_terms(q, qd);
        let friction = self.options.compensated_friction(&self.friction, qd);
        self.core.step(&terms, &friction, tau_motor)
    }

    /// As [`step`](Self::step) with motor currents, converted by [`ObserverOptions::motor`].
    pub fn step_current(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        current: &SVector<T, N>,
    ) -> SVector<T, N> {
        let tau = self.options.motor.torque(current);
        self.step(q, qd, &tau)
    }

    /// The last residual.
    pub fn residual(&self) -> &SVector<T, N> {
        self.core.residual()
    }

    /// Switches friction compensation (paper Fig. 6 compares both).
    pub fn set_friction_compensation(&mut self, on: bool) {
        self.options.friction_compensation = on;
    }

    /// The settings.
    pub fn options(&self) -> &ObserverOptions<T, N> {
        &self.options
    }

    /// The filter f.
    pub fn filter(&self) -> &F {
        self.core.filter()
    }

    /// The dynamics model.
    pub fn dynamics(&self) -> &D {
        &self.dynamics
    }

    /// Forgets the state; the next [`step`](Self::step) starts afresh at that sample, with the
    /// −f·P(0) term of Eq. 11 taken from it, so the arm may be moving (no start transient).
    pub fn reset(&mut self) {
        self.core.reset();
    }
}

/// The torque sensor's first-order low-pass on the model's side, applied to the model's terms
/// (P, G + F, Cᵀq̇) before the convolutions. Filters commute, so in a run begun at rest this is
/// the low-pass of τ̂_f; but the logged torque's own low-pass has run since long before a
/// restart mid-motion, so the model's must too: it starts at the first terms' steady state,
/// and the convolutions that begin at the restart see terms already through it. Applied to
/// τ̂_f instead, it started at the restart with the convolutions and lagged their rise, a
/// transient of the whole model torque through the sensor's lag (6.6 N·m on joint 2 of the
/// reallike `sensor_delay` session, still 0.35 N·m at the warm-up's end: a false contact).
#[derive(Clone, Copy, Debug)]
struct SensorLowPass<T: Scalar, const N: usize> {
    /// e^(−dt/T).
    pole: T,
    momentum: SVector<T, N>,
    gf: SVector<T, N>,
    coriolis: SVector<T, N>,
}

impl<T: Scalar, const N: usize> SensorLowPass<T, N> {
    /// The terms of one sample through the low-pass (at `first`, its steady state for them).
    #[inline(always)]
    fn step(
        &mut self,
        momentum: &SVector<T, N>,
        gf: &SVector<T, N>,
        coriolis: &SVector<T, N>,
        first: bool,
    ) -> (SVector<T, N>, SVector<T, N>, SVector<T, N>) {
        let a = self.pole;
        let b = T::one() - a;
        for (y, x) in [
            (&mut self.momentum, momentum),
            (&mut self.gf, gf),
            (&mut self.coriolis, coriolis),
        ] {
            *y = if first { *x } else { *y * a + x * b };
        }
        (self.momentum, self.gf, self.coriolis)
    }
}
