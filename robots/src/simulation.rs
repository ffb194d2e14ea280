//! A plain forward-dynamics simulation of an arm under joint-space PD control with gravity
//! compensation, pushed or hit by external forces: the ground truth the observer tests and the
//! examples run against. RK4 with the controller evaluated at every stage (a servo much faster
//! than the observer's sampling), so the motor torque is a smooth signal.

use nalgebra::{SVector, Vector3};
use observer_core::JointFriction;

use crate::kinematics::{forward_kinematics, point_jacobian};
use crate::{forward_dynamics, observer_terms, ChainData, SerialChain, SingularMassMatrix};

/// The time course of an external force's magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ForceProfile {
    /// peak·½(1 − cos(2π(t − start)/duration)) on [start, start + duration]: a smooth push whose
    /// spectrum lies below ~2/duration Hz (a hand).
    RaisedCosine {
        /// Onset, s.
        start: f64,
        /// Length, s.
        duration: f64,
        /// Peak force, N.
        peak: f64,
    },
    /// peak·sin(π(t − start)/duration) on [start, start + duration]: an impact (10–30 ms).
    HalfSine {
        /// Onset, s.
        start: f64,
        /// Length, s.
        duration: f64,
        /// Peak force, N.
        peak: f64,
    },
}

impl ForceProfile {
    /// The magnitude at time t, N.
    pub fn at(&self, t: f64) -> f64 {
        use core::f64::consts::PI;
        let (start, duration, peak, shape): (f64, f64, f64, fn(f64) -> f64) = match *self {
            ForceProfile::RaisedCosine {
                start,
                duration,
                peak,
            } => (start, duration, peak, |s| {
                0.5 * (1.0 - (2.0 * PI * s).cos())
            }),
            ForceProfile::HalfSine {
                start,
                duration,
                peak,
            } => (start, duration, peak, |s| (PI * s).sin()),
        };
        let s = (t - start) / duration;
        if (0.0..=1.0).contains(&s) {
            peak * shape(s)
        } else {
            0.0
        }
    }
}

/// A force on a point of a link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalForce {
    /// The link, 1-based.
    pub link: usize,
    /// The point of application in the link's frame, m.
    pub point: Vector3<f64>,
    /// Unit direction in the world frame.
    pub direction: Vector3<f64>,
    /// Magnitude over time.
    pub profile: ForceProfile,
}

/// A quintic point-to-point motion from `from` to `to` over `duration` starting at `start`
/// (zero velocity and acceleration at both ends).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointToPoint<const N: usize> {
    /// Start configuration, rad.
    pub from: SVector<f64, N>,
    /// End configuration, rad.
    pub to: SVector<f64, N>,
    /// Start time, s.
    pub start: f64,
    /// Duration, s.
    pub duration: f64,
}

impl<const N: usize> PointToPoint<N> {
    /// Desired position and velocity at t.
    pub fn at(&self, t: f64) -> (SVector<f64, N>, SVector<f64, N>) {
        let (q, qd, _) = self.at_full(t);
        (q, qd)
    }

    /// Desired position, velocity and acceleration at t.
    pub fn at_full(&self, t: f64) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>) {
        let s = ((t - self.start) / self.duration).clamp(0.0, 1.0);
        let blend = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
        let inside = (0.0..1.0).contains(&s) && t >= self.start;
        let (rate, acc) = if inside {
            (
                (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / self.duration,
                (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / self.duration.powi(2),
            )
        } else {
            (0.0, 0.0)
        };
        let d = self.to - self.from;
        (self.from + d * blend, d * rate, d * acc)
    }
}

/// A friction-identification sweep (paper Sect. 4.2): joint `joint` (1-based) moves from
/// `start` at each velocity level in turn — a forward pass (raised-cosine ramp of `ramp` s,
/// `hold` s at constant velocity, ramp down), `pause` s, the backward pass over the same
/// interval, `pause` s — after `lead` s at rest; the other joints are held.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep<const N: usize> {
    /// The held pose and the swept joint's start, rad.
    pub start: SVector<f64, N>,
    /// The swept joint, 1-based.
    pub joint: usize,
    /// Velocity levels, rad/s (> 0).
    pub levels: Vec<f64>,
    /// Ramp, s.
    pub ramp: f64,
    /// Constant-velocity part, s.
    pub hold: f64,
    /// Rest between passes, s.
    pub pause: f64,
    /// Rest before the first pass, s.
    pub lead: f64,
}

impl<const N: usize> Sweep<N> {
    /// The paper's protocol at the sessions' ten levels 0.02–0.35 rad/s.
    pub fn paper(start: SVector<f64, N>, joint: usize) -> Self {
        Self {
            start,
            joint,
            levels: vec![
                0.02, 0.0275, 0.0378, 0.0519, 0.0714, 0.0981, 0.1348, 0.1853, 0.2547, 0.35,
            ],
            ramp: 0.1,
            hold: 0.4,
            pause: 0.15,
            lead: 0.5,
        }
    }

    /// Total length, s.
    pub fn duration(&self) -> f64 {
        self.lead + self.levels.len() as f64 * 2.0 * (2.0 * self.ramp + self.hold + self.pause)
    }

    /// (offset, velocity, acceleration) of the swept joint at t.
    fn profile(&self, t: f64) -> (f64, f64, f64) {
        use core::f64::consts::PI;
        let pass = 2.0 * self.ramp + self.hold;
        let distance = |v: f64| v * (self.ramp + self.hold); // each ramp covers v·ramp/2
        let mut tau = t - self.lead;
        if tau < 0.0 {
            return (0.0, 0.0, 0.0);
        }
        for &v in &self.levels {
            for dir in [1.0, -1.0] {
                let base = if dir > 0.0 { 0.0 } else { distance(v) };
                if tau < pass {
                    let (x, xd, xdd) = if tau < self.ramp {
                        let p = PI * tau / self.ramp;
                        (
                            v * (tau / 2.0 - self.ramp / (2.0 * PI) * p.sin()),
                            v * 0.5 * (1.0 - p.cos()),
                            v * 0.5 * PI / self.ramp * p.sin(),
                        )
                    } else if tau < self.ramp + self.hold {
                        (v * (self.ramp / 2.0 + tau - self.ramp), v, 0.0)
                    } else {
                        let r = tau - self.ramp - self.hold;
                        let p = PI * r / self.ramp;
                        (
                            v * (self.ramp / 2.0
                                + self.hold
                                + r / 2.0
                                + self.ramp / (2.0 * PI) * p.sin()),
                            v * 0.5 * (1.0 + p.cos()),
                            -v * 0.5 * PI / self.ramp * p.sin(),
                        )
                    };
                    return (base + dir * x, dir * xd, dir * xdd);
                }
                tau -= pass;
                if tau < self.pause {
                    return (if dir > 0.0 { distance(v) } else { 0.0 }, 0.0, 0.0);
                }
                tau -= self.pause;
            }
        }
        (0.0, 0.0, 0.0)
    }
}

/// A reference motion.
#[derive(Clone, Debug, PartialEq)]
pub enum Trajectory<const N: usize> {
    /// One quintic point-to-point move.
    PointToPoint(PointToPoint<N>),
    /// Quintic moves one after another (each from where the previous one ended; a segment's
    /// `start` is its start time).
    Segments(Vec<PointToPoint<N>>),
    /// A friction-identification sweep.
    Sweep(Sweep<N>),
}

impl<const N: usize> From<PointToPoint<N>> for Trajectory<N> {
    fn from(p: PointToPoint<N>) -> Self {
        Trajectory::PointToPoint(p)
    }
}

impl<const N: usize> Trajectory<N> {
    /// Desired position, velocity and acceleration at t.
    pub fn at(&self, t: f64) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>) {
        match self {
            Trajectory::PointToPoint(p) => p.at_full(t),
            Trajectory::Segments(s) => {
                let seg = s.iter().rev().find(|p| t >= p.start).or_else(|| s.first());
                match seg {
                    Some(p) => p.at_full(t),
                    None => (SVector::zeros(), SVector::zeros(), SVector::zeros()),
                }
            }
            Trajectory::Sweep(w) => {
                let (x, xd, xdd) = w.profile(t);
                let mut q = w.start;
                let (mut qd, mut qdd) = (SVector::zeros(), SVector::zeros());
                let j = w.joint - 1;
                q[j] += x;
                qd[j] = xd;
                qdd[j] = xdd;
                (q, qd, qdd)
            }
        }
    }

    /// The configuration at the start.
    pub fn initial(&self) -> SVector<f64, N> {
        match self {
            Trajectory::PointToPoint(p) => p.from,
            Trajectory::Segments(s) => s.first().map_or(SVector::zeros(), |p| p.from),
            Trajectory::Sweep(w) => w.start,
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        let p2p = |p: &PointToPoint<N>| -> Result<(), SimError> {
            for v in p.from.iter().chain(p.to.iter()) {
                check("trajectory position", *v, true, "a finite angle")?;
            }
            check(
                "trajectory.start",
                p.start,
                p.start >= 0.0,
                "a finite time ≥ 0",
            )?;
            check(
                "trajectory.duration",
                p.duration,
                p.duration > 0.0,
                "a finite duration > 0",
            )
        };
        match self {
            Trajectory::PointToPoint(p) => p2p(p),
            Trajectory::Segments(s) => {
                if s.is_empty() {
                    return Err(SimError::Invalid {
                        field: "segments",
                        value: 0.0,
                        expected: "at least one segment",
                    });
                }
                s.iter().try_for_each(p2p)
            }
            Trajectory::Sweep(w) => {
                if !(1..=N).contains(&w.joint) {
                    return Err(SimError::Link {
                        link: w.joint,
                        links: N,
                    });
                }
                for v in &w.levels {
                    check("sweep level", *v, *v > 0.0, "a finite velocity > 0")?;
                }
                check("sweep.ramp", w.ramp, w.ramp > 0.0, "a finite duration > 0")?;
                check("sweep.hold", w.hold, w.hold > 0.0, "a finite duration > 0")?;
                check(
                    "sweep.pause",
                    w.pause,
                    w.pause >= 0.0,
                    "a finite duration ≥ 0",
                )?;
                check("sweep.lead", w.lead, w.lead >= 0.0, "a finite duration ≥ 0")
            }
        }
    }
}

/// The joint controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Controller<const N: usize> {
    /// τ = G(q) + Kp(q_d − q) + Kd(q̇_d − q̇).
    PdGravity(PdGains<N>),
    /// Computed torque: τ = M(q)(q̈_d + Kp e + Kd ė) + C(q,q̇)q̇ + G(q), on the simulated arm's
    /// own model (the sessions' controller, without the integral term).
    ComputedTorque(PdGains<N>),
}

/// Joint-space PD gains; the control law is τ = G(q) + Kp(q_d − q) + Kd(q̇_d − q̇).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdGains<const N: usize> {
    /// Stiffness, N·m/rad.
    pub kp: SVector<f64, N>,
    /// Damping, N·m·s/rad.
    pub kd: SVector<f64, N>,
}

/// One control-rate sample of the simulated run: what the robot's controller measures, plus the
/// ground truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time, s.
    pub t: f64,
    /// Joint positions, rad.
    pub q: SVector<f64, N>,
    /// Joint velocities, rad/s.
    pub qd: SVector<f64, N>,
    /// Motor torques at t, N·m.
    pub tau_motor: SVector<f64, N>,
    /// True external joint torque Jᵀ F at t, N·m.
    pub tau_ext: SVector<f64, N>,
}

/// Why a simulation could not be set up or run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The sample period is not finite and positive.
    #[error("sample period dt = {0} s: expected a finite value > 0")]
    Period(f64),
    /// No substep.
    #[error("substeps = 0: expected at least one RK4 step per sample")]
    Substeps,
    /// A force on a link the arm does not have.
    #[error("a force on link {link}: the arm's links are 1..={links}")]
    Link {
        /// The link given.
        link: usize,
        /// The arm's links.
        links: usize,
    },
    /// A force or trajectory value out of range.
    #[error("{field} = {value}: expected {expected}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The state became non-physical (it diverged).
    #[error(transparent)]
    Singular(#[from] SingularMassMatrix),
}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), SimError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SimError::Invalid {
            field,
            value,
            expected,
        })
    }
}

/// The simulator: model, plant friction, controller, trajectory and forces.
#[derive(Clone, Debug)]
pub struct Simulator<Fr, const N: usize> {
    model: SerialChain<f64, N>,
    data: ChainData<f64, N>,
    friction: Fr,
    trajectory: Trajectory<N>,
    controller: Controller<N>,
    forces: Vec<ExternalForce>,
    dt: f64,
    substeps: usize,
    t: f64,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
}

impl<Fr: JointFriction<f64, N>, const N: usize> Simulator<Fr, N> {
    /// Starts at rest at the trajectory's start, sampling every `dt` s with `substeps` RK4 steps
    /// in between.
    ///
    /// # Errors
    /// [`SimError`] for a period that is not finite and positive, no substep, gains or a
    /// trajectory with non-finite or negative values.
    pub fn new(
        model: SerialChain<f64, N>,
        friction: Fr,
        gains: PdGains<N>,
        trajectory: impl Into<Trajectory<N>>,
        dt: f64,
        substeps: usize,
    ) -> Result<Self, SimError> {
        let trajectory = trajectory.into();
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SimError::Period(dt));
        }
        if substeps == 0 {
            return Err(SimError::Substeps);
        }
        for v in gains.kp.iter().chain(gains.kd.iter()) {
            check("gain", *v, *v >= 0.0, "a finite gain ≥ 0")?;
        }
        trajectory.validate()?;
        Ok(Self {
            model,
            data: ChainData::new(),
            friction,
            q: trajectory.initial(),
            qd: SVector::zeros(),
            trajectory,
            controller: Controller::PdGravity(gains),
            forces: Vec::new(),
            dt,
            substeps,
            t: 0.0,
        })
    }

    /// Adds an external force.
    ///
    /// # Errors
    /// [`SimError`] for a link outside 1..=N, a zero or non-finite direction or point, or a
    /// profile with a negative or non-finite start, duration or peak.
    pub fn push(&mut self, f: ExternalForce) -> Result<(), SimError> {
        if !(1..=N).contains(&f.link) {
            return Err(SimError::Link {
                link: f.link,
                links: N,
            });
        }
        for v in f.point.iter().chain(f.direction.iter()) {
            check("force point/direction", *v, true, "finite coordinates")?;
        }
        let norm = f.direction.norm();
        check(
            "force direction norm",
            norm,
            norm > 0.0,
            "a non-zero direction",
        )?;
        let (start, duration, peak) = match f.profile {
            ForceProfile::RaisedCosine {
                start,
                duration,
                peak,
            }
            | ForceProfile::HalfSine {
                start,
                duration,
                peak,
            } => (start, duration, peak),
        };
        check("force start", start, start >= 0.0, "a finite time ≥ 0")?;
        check(
            "force duration",
            duration,
            duration > 0.0,
            "a finite duration > 0",
        )?;
        check("force peak", peak, true, "a finite force, N")?;
        self.forces.push(ExternalForce {
            direction: f.direction / norm,
            ..f
        });
        Ok(())
    }

    /// Replaces the controller (PD with gravity compensation by default).
    ///
    /// # Errors
    /// [`SimError::Invalid`] for negative or non-finite gains.
    pub fn with_controller(mut self, controller: Controller<N>) -> Result<Self, SimError> {
        let (Controller::PdGravity(g) | Controller::ComputedTorque(g)) = controller;
        for v in g.kp.iter().chain(g.kd.iter()) {
            check("gain", *v, *v >= 0.0, "a finite gain ≥ 0")?;
        }
        self.controller = controller;
        Ok(self)
    }

    fn control(&mut self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let (qr, qdr, qddr) = self.trajectory.at(t);
        match self.controller {
            Controller::PdGravity(g) => {
                observer_terms::gravity(&self.model, &mut self.data, q)
                    + g.kp.component_mul(&(qr - q))
                    + g.kd.component_mul(&(qdr - qd))
            }
            Controller::ComputedTorque(g) => {
                let a = qddr + g.kp.component_mul(&(qr - q)) + g.kd.component_mul(&(qdr - qd));
                crate::rnea::rnea(&self.model, &mut self.data, q, qd, &a)
            }
        }
    }

    fn external(&mut self, t: f64, q: &SVector<f64, N>) -> SVector<f64, N> {
        let mut tau = SVector::zeros();
        if self.forces.iter().all(|f| f.profile.at(t) == 0.0) {
            return tau;
        }
        forward_kinematics(&self.model, &mut self.data, q);
        for f in &self.forces {
            let mag = f.profile.at(t);
            if mag != 0.0 {
                let jac = point_jacobian(&self.data, f.link, &f.point);
                let force = f.direction * mag;
                tau += jac.fixed_rows::<3>(0).transpose() * force;
            }
        }
        tau
    }

    fn accel(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau_motor: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, SingularMassMatrix> {
        let tau = tau_motor + self.external(t, q) - self.friction.friction(qd);
        forward_dynamics(&self.model, &mut self.data, q, qd, &tau)
    }

    /// The sample at the current time (before advancing).
    pub fn sample(&mut self) -> Sample<N> {
        let (t, q, qd) = (self.t, self.q, self.qd);
        Sample {
            t,
            q,
            qd,
            tau_motor: self.control(t, &q, &qd),
            tau_ext: self.external(t, &q),
        }
    }

    /// Returns the current sample, then advances by one control period. The controller is
    /// digital: its torque, computed at the sample, is held over the period (as a drive applies
    /// it), while the external force and friction act continuously.
    ///
    /// # Errors
    /// [`SimError::Singular`] if the state became non-physical (e.g. it diverged).
    pub fn step(&mut self) -> Result<Sample<N>, SimError> {
        let s = self.sample();
        let h = self.dt / self.substeps as f64;
        for _ in 0..self.substeps {
            let (t, q, v) = (self.t, self.q, self.qd);
            let u = &s.tau_motor;
            let a1 = self.accel(t, &q, &v, u)?;
            let (q2, v2) = (q + v * (h / 2.0), v + a1 * (h / 2.0));
            let a2 = self.accel(t + h / 2.0, &q2, &v2, u)?;
            let (q3, v3) = (q + v2 * (h / 2.0), v + a2 * (h / 2.0));
            let a3 = self.accel(t + h / 2.0, &q3, &v3, u)?;
            let (q4, v4) = (q + v3 * h, v + a3 * h);
            let a4 = self.accel(t + h, &q4, &v4, u)?;
            self.q = q + (v + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
            self.qd = v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
            self.t = t + h;
        }
        Ok(s)
    }

    /// Runs for `duration` s and returns the samples.
    ///
    /// # Errors
    /// [`SimError::Invalid`] for a negative or non-finite duration; as [`step`](Self::step).
    pub fn run(&mut self, duration: f64) -> Result<Vec<Sample<N>>, SimError> {
        check(
            "duration",
            duration,
            duration >= 0.0,
            "a finite duration ≥ 0 s",
        )?;
        let n = (duration / self.dt).round() as usize;
        (0..n).map(|_| self.step()).collect()
    }
}
