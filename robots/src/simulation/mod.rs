//! A plain forward-dynamics simulation of an arm under joint-space PD control with gravity
//! compensation, pushed or hit by external forces: the ground truth the observer tests and the
//! examples run against. RK4 with the controller evaluated at every stage (a servo much faster
//! than the observer's sampling), so the motor torque is a smooth signal.

mod error;
mod force;
pub mod measurement;
mod trajectory;

use error::check;
pub use error::SimError;
pub use force::{ExternalForce, ForceProfile};
pub use trajectory::{Controller, PdGains, PointToPoint, Sweep, Trajectory};

use nalgebra::SVector;
use observer_core::{JointFriction, Sample};

use crate::dynamics::data::ChainData;
use crate::dynamics::forward_dynamics::{forward_dynamics, SingularMassMatrix};
use crate::dynamics::kinematics::{forward_kinematics, point_jacobian};
use crate::dynamics::observer_terms;
use crate::model::chain::SerialChain;

/// One control-rate sample of the simulated run: the library's [`Sample`] (q, q̇ and the motor
/// torque τ, exact: [`Measurement`](crate::simulation::measurement::Measurement) adds the sensors), plus
/// the ground truth. It reads as its sample (`s.q`, `s.tau`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Simulated<const N: usize> {
    /// What the controller has: time, q, q̇ and the motor torque τ at t.
    pub sample: Sample<f64, N>,
    /// True external joint torque Jᵀ F at t, N·m.
    pub tau_ext: SVector<f64, N>,
}

impl<const N: usize> core::ops::Deref for Simulated<N> {
    type Target = Sample<f64, N>;

    fn deref(&self) -> &Sample<f64, N> {
        &self.sample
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
                crate::dynamics::rnea::rnea(&self.model, &mut self.data, q, qd, &a)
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
    pub fn sample(&mut self) -> Simulated<N> {
        let (t, q, qd) = (self.t, self.q, self.qd);
        Simulated {
            sample: Sample::new(t, q, qd, self.control(t, &q, &qd)),
            tau_ext: self.external(t, &q),
        }
    }

    /// Returns the current sample, then advances by one control period. The controller is
    /// digital: its torque, computed at the sample, is held over the period (as a drive applies
    /// it), while the external force and friction act continuously.
    ///
    /// # Errors
    /// [`SimError::Singular`] if the state became non-physical (e.g. it diverged).
    pub fn step(&mut self) -> Result<Simulated<N>, SimError> {
        let s = self.sample();
        let h = self.dt / self.substeps as f64;
        for _ in 0..self.substeps {
            let (t, q, v) = (self.t, self.q, self.qd);
            let u = &s.tau;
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
    pub fn run(&mut self, duration: f64) -> Result<Vec<Simulated<N>>, SimError> {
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
