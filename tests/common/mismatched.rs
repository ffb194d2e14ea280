//! A simulated UR5 unlike its observer's model, logged as a drive would: masses ±5 %, centres
//! of mass moved by 1–2 cm, Coulomb + viscous joint friction, measurement noise on τ, q and q̇.
#![allow(dead_code)]

use nalgebra::Vector3;
use observer_core::{Episode, EpisodeKind};
use robots::model::friction::{SmoothStribeck, StribeckParams};
use robots::simulation::{ExternalForce, ForceProfile, PointToPoint, Simulated, Simulator};
use robots::{model::builtin, SerialChain};
use tauwatch::log::{Label, Sample};
use tauwatch::workflow::friction_model;

use super::arm::{force, gains, DT, V6};
use super::scoring::{Score, TruthEvent};

/// A deterministic normal generator (xorshift64* and Box–Muller), so runs repeat exactly.
pub struct Noise(pub u64);

impl Noise {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
    pub fn vector(&mut self, sigma: f64) -> V6 {
        V6::from_fn(|_, _| sigma * self.normal())
    }
}

/// The simulated arm: the UR5 with masses changed by ±5 % and centres of mass moved by 1–2 cm.
pub fn plant_model() -> SerialChain<f64, 6> {
    let mut m = builtin::UR5;
    let scale = [1.05, 0.95, 1.04, 0.96, 1.05, 0.95];
    let shift = [0.01, -0.02, 0.015, -0.01, 0.01, -0.01];
    for (i, j) in m.joints.iter_mut().enumerate() {
        j.mass *= scale[i];
        j.inertia *= scale[i];
        j.com += Vector3::new(shift[i], -0.5 * shift[i], 0.5 * shift[i]);
    }
    m
}

pub const COULOMB: [f64; 6] = [2.0, 1.5, 1.2, 0.4, 0.4, 0.3];
pub const VISCOUS: [f64; 6] = [1.5, 1.2, 1.0, 0.6, 0.6, 0.5];

pub fn plant_friction() -> SmoothStribeck<f64, 6> {
    joint_friction(COULOMB, VISCOUS)
}

/// Coulomb + viscous friction per joint, the sign smoothed over 0.02 rad/s.
pub fn joint_friction(coulomb: [f64; 6], viscous: [f64; 6]) -> SmoothStribeck<f64, 6> {
    let mut joints = [StribeckParams::zero(); 6];
    for i in 0..6 {
        joints[i].coulomb = coulomb[i];
        joints[i].viscous = viscous[i];
    }
    SmoothStribeck {
        joints,
        epsilon: nalgebra::SVector::repeat(0.02),
    }
}

/// The friction compensation an identification gives for `coulomb` and `viscous`: known to
/// ±10 % (joints 1, 3, 5 with Coulomb 10 % high and viscous 10 % low, the others the reverse).
pub fn friction_known_to_10_percent(
    coulomb: [f64; 6],
    viscous: [f64; 6],
) -> SmoothStribeck<f64, 6> {
    let fc: [f64; 6] = std::array::from_fn(|i| coulomb[i] * if i % 2 == 0 { 1.1 } else { 0.9 });
    let fv: [f64; 6] = std::array::from_fn(|i| viscous[i] * if i % 2 == 0 { 0.9 } else { 1.1 });
    friction_model(&fc, &fv)
}

/// The two pushes of the calibration's push log, with the operator's labels: `peak` N, raised
/// cosine, 0.15 m along link 2 from 1.0 s for 1.3 s and along link 4 from 3.0 s for 1.2 s.
pub fn labelled_pushes(peak: f64) -> (Vec<ExternalForce>, Vec<Label>) {
    let pushes = [(2usize, 1.0, 1.3), (4, 3.0, 1.2)];
    let forces = pushes
        .iter()
        .map(|&(link, start, duration)| {
            force(
                link,
                0.15,
                [0.3, 1.0, -0.5],
                ForceProfile::RaisedCosine {
                    start,
                    duration,
                    peak,
                },
            )
        })
        .collect();
    let labels = pushes
        .iter()
        .map(|&(link, start, duration)| Label {
            kind: "contact".into(),
            link,
            t_start: start,
            t_end: start + duration,
        })
        .collect();
    (forces, labels)
}

/// Simulates and logs with noise (τ 0.1 N·m, q 1e-5 rad, q̇ 2e-4 rad/s), as a drive would.
pub fn simulate(
    trajectory: PointToPoint<6>,
    forces: &[ExternalForce],
    seconds: f64,
    seed: u64,
) -> (Vec<Sample<6>>, Vec<Simulated<6>>) {
    simulate_plant(plant_model(), trajectory, forces, seconds, seed)
}

/// As [`simulate`] on another plant (the mismatched arm carrying a tool, say).
pub fn simulate_plant(
    plant: SerialChain<f64, 6>,
    trajectory: PointToPoint<6>,
    forces: &[ExternalForce],
    seconds: f64,
    seed: u64,
) -> (Vec<Sample<6>>, Vec<Simulated<6>>) {
    simulate_with(plant, plant_friction(), trajectory, forces, seconds, seed)
}

/// As [`simulate_plant`] with the plant's joints carrying `friction`.
pub fn simulate_with(
    plant: SerialChain<f64, 6>,
    friction: SmoothStribeck<f64, 6>,
    trajectory: PointToPoint<6>,
    forces: &[ExternalForce],
    seconds: f64,
    seed: u64,
) -> (Vec<Sample<6>>, Vec<Simulated<6>>) {
    let mut sim = Simulator::new(plant, friction, gains(), trajectory, DT, 10).unwrap();
    for f in forces {
        sim.push(*f).unwrap();
    }
    let truth = sim.run(seconds).expect("the simulation stays physical");
    let mut noise = Noise(seed);
    let log = truth
        .iter()
        .map(|s| {
            Sample::new(
                s.t,
                s.q + noise.vector(1e-5),
                s.qd + noise.vector(2e-4),
                s.tau + noise.vector(0.1),
            )
        })
        .collect();
    (log, truth)
}

/// The ground truth of one force from the simulated external torque.
pub fn truth_event(
    kind: EpisodeKind,
    link: usize,
    start: f64,
    end: f64,
    sim: &[Simulated<6>],
) -> TruthEvent {
    let mut peak = [0.0f64; 6];
    for s in sim.iter().filter(|s| s.t >= start && s.t <= end) {
        for i in 0..6 {
            peak[i] = peak[i].max(s.tau_ext[i].abs());
        }
    }
    TruthEvent {
        kind,
        link,
        t_start: start,
        t_end: end,
        peak_tau: peak,
    }
}

/// The test forces of the mismatched-arm tests: a 40 N push on link 3 (raised cosine from
/// 0.8 s for 1.2 s) and a 200 N impact on link 2 (half sine at 2.9 s for 15 ms).
pub fn push_and_impact() -> [ExternalForce; 2] {
    [
        force(
            3,
            0.25,
            [0.0, 0.3, -1.0],
            ForceProfile::RaisedCosine {
                start: 0.8,
                duration: 1.2,
                peak: 40.0,
            },
        ),
        force(
            2,
            0.2,
            [0.2, -1.0, 0.1],
            ForceProfile::HalfSine {
                start: 2.9,
                duration: 0.015,
                peak: 200.0,
            },
        ),
    ]
}

/// Asserts that `episodes` of a log simulated with [`push_and_impact`] (truth `sim`) are the
/// two events exactly: found, right kind and link, no false alarm, the impact within 10 ms.
pub fn assert_push_and_impact_found(
    name: &str,
    sim: &[Simulated<6>],
    episodes: &[Episode<f64, 6>],
) {
    for e in episodes {
        println!("{e}");
    }
    let truth = [
        truth_event(EpisodeKind::Contact, 3, 0.8, 2.0, sim),
        truth_event(EpisodeKind::Collision, 2, 2.9, 2.915, sim),
    ];
    let mut score = Score::default();
    score.add(name, &truth, episodes);
    for p in &score.problems {
        println!("  {p}");
    }
    assert_eq!(score.found, 2);
    assert_eq!(score.false_alarms, 0);
    assert_eq!((score.kind_right, score.link_right), (2, 2));
    let delay = score.max_delay_ms();
    assert!(delay.is_finite() && delay <= 10.0, "delay {delay} ms");
}
