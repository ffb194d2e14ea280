//! What the simulated arm is asked to do, and the controller that makes it.

use nalgebra::SVector;

use super::error::{check, SimError};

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

    pub(super) fn validate(&self) -> Result<(), SimError> {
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
