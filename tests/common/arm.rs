//! The simulated UR5 runs the detector tests share: gains, motions, forces, a monitor.
#![allow(dead_code)]

use filters::paper::paper_monitor;
use nalgebra::{SVector, Vector3};
use observer_core::{NoFriction, ObserverOptions, SupervisorOptions};
use robots::simulation::{
    ExternalForce, ForceProfile, PdGains, PointToPoint, Simulated, Simulator,
};
use robots::{model::builtin, ChainDynamics};

pub type V6 = SVector<f64, 6>;
pub const DT: f64 = 1e-3;

/// The paper's UR5 PD gains.
pub fn gains() -> PdGains<6> {
    PdGains {
        kp: V6::from([900.0, 900.0, 600.0, 100.0, 100.0, 40.0]),
        kd: V6::from([60.0, 60.0, 45.0, 8.0, 8.0, 3.0]),
    }
}

/// A quintic point-to-point motion.
pub fn motion(from: [f64; 6], to: [f64; 6], start: f64, duration: f64) -> PointToPoint<6> {
    PointToPoint {
        from: V6::from(from),
        to: V6::from(to),
        start,
        duration,
    }
}

/// A force on `link` at z along the link, in a normalized direction.
pub fn force(link: usize, z: f64, direction: [f64; 3], profile: ForceProfile) -> ExternalForce {
    ExternalForce {
        link,
        point: Vector3::new(0.0, 0.0, z),
        direction: Vector3::from(direction).normalize(),
        profile,
    }
}

/// A clean simulated run with a 150 N impact on link 2 at 2.6 s, for the fault tests.
pub fn impact_run() -> Vec<Simulated<6>> {
    let mut sim = Simulator::new(
        builtin::UR5,
        NoFriction,
        gains(),
        motion(
            [0.0, -1.2, 1.4, -0.5, 1.2, 0.0],
            [0.8, -0.6, 0.8, -0.9, 1.6, 0.5],
            0.2,
            3.0,
        ),
        DT,
        10,
    )
    .unwrap();
    sim.push(force(
        2,
        0.2,
        [0.0, 0.0, -1.0],
        ForceProfile::HalfSine {
            start: 2.6,
            duration: 0.02,
            peak: 150.0,
        },
    ))
    .unwrap();
    sim.run(3.0).unwrap()
}

/// The paper monitor on the exact UR5 without friction, N1 = N2 = 1 N·m.
pub fn monitor() -> filters::paper::PaperMonitor<f64, ChainDynamics<f64, 6>, NoFriction, 6> {
    paper_monitor(
        ChainDynamics::new(builtin::UR5),
        NoFriction,
        ObserverOptions::new(DT),
        SupervisorOptions::new(V6::repeat(1.0), V6::repeat(1.0)),
    )
    .unwrap()
}
