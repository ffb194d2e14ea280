//! UR5 scenarios for the observer tests: PD-controlled point-to-point motion in the plain
//! forward-dynamics simulator of `robots::simulation`, 1 kHz sampling, 10 RK4 substeps.
#![allow(dead_code)]

use nalgebra::{SVector, Vector3};
use observer_core::JointFriction;
use robots::model::builtin;
use robots::model::friction::{SmoothStribeck, StribeckParams};
use robots::simulation::{
    ExternalForce, ForceProfile, PdGains, PointToPoint, Simulated, Simulator,
};

pub const DT: f64 = 1e-3;

pub fn motion() -> PointToPoint<6> {
    PointToPoint {
        from: SVector::from([0.0, -1.2, 1.4, -0.5, 1.2, 0.0]),
        to: SVector::from([0.8, -0.6, 0.8, -0.9, 1.6, 0.5]),
        start: 0.2,
        duration: 3.0,
    }
}

pub fn gains() -> PdGains<6> {
    PdGains {
        kp: SVector::from([400.0, 400.0, 300.0, 50.0, 50.0, 20.0]),
        kd: SVector::from([40.0, 40.0, 30.0, 5.0, 5.0, 2.0]),
    }
}

/// A force on `link` at 0.2 m along the link's z axis (the UR5 links' long axis), vertical.
pub fn force(link: usize, profile: ForceProfile, down: bool) -> ExternalForce {
    ExternalForce {
        link,
        point: Vector3::new(0.0, 0.0, 0.2),
        direction: Vector3::new(0.0, 0.0, if down { -1.0 } else { 1.0 }),
        profile,
    }
}

pub fn push(start: f64, duration: f64, peak: f64) -> ForceProfile {
    ForceProfile::RaisedCosine {
        start,
        duration,
        peak,
    }
}

pub fn impact(start: f64, duration: f64, peak: f64) -> ForceProfile {
    ForceProfile::HalfSine {
        start,
        duration,
        peak,
    }
}

pub fn run_with<Fr: JointFriction<f64, 6>>(
    friction: Fr,
    forces: &[ExternalForce],
    duration: f64,
) -> Vec<Simulated<6>> {
    let mut sim = Simulator::new(builtin::UR5, friction, gains(), motion(), DT, 10).unwrap();
    for f in forces {
        sim.push(*f).unwrap();
    }
    sim.run(duration).expect("simulation stays physical")
}

pub fn run(forces: &[ExternalForce], duration: f64) -> Vec<Simulated<6>> {
    run_with(observer_core::NoFriction, forces, duration)
}

/// max |x|, or +∞ as soon as one value is NaN or infinite (so `max_abs(..) < tol` fails on
/// them; a plain `f64::max` fold would drop the NaN).
pub fn max_abs(xs: impl Iterator<Item = f64>) -> f64 {
    let mut m = 0.0f64;
    for x in xs {
        if !x.is_finite() {
            return f64::INFINITY;
        }
        m = m.max(x.abs());
    }
    m
}

/// Stribeck friction (Coulomb 2 N·m, viscous 1.5 N·m·s/rad, Stribeck `stribeck` N·m at
/// 0.05 rad/s) on the three heavy joints; ε = 0.02 rad/s keeps the smoothed sign non-stiff for
/// the 0.1 ms RK4 steps (a sharper one would chatter between substeps).
pub fn heavy_joint_friction(stribeck: f64) -> SmoothStribeck<f64, 6> {
    let p = StribeckParams {
        coulomb: 2.0,
        viscous: 1.5,
        stribeck,
        stribeck_velocity: 0.05,
        shape: 2.0,
        offset: 0.0,
    };
    let z = StribeckParams::zero();
    SmoothStribeck {
        joints: [p, p, p, z, z, z],
        epsilon: nalgebra::SVector::repeat(0.02),
    }
}
