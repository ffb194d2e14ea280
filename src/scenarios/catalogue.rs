//! The named experiments of the paper and the random ones of the suite.

use nalgebra::{SVector, Vector3};
use observer_core::EpisodeKind;
use robots::simulation::measurement::Noise;
use robots::simulation::{ExternalForce, ForceProfile, PointToPoint};

/// One simulated force with its truth.
#[derive(Clone, Copy, Debug)]
pub struct Force {
    /// Contact (push) or collision (impact).
    pub kind: EpisodeKind,
    /// The force.
    pub force: ExternalForce,
}

impl Force {
    /// A raised-cosine push.
    pub fn push(
        link: usize,
        start: f64,
        duration: f64,
        peak: f64,
        point_z: f64,
        dir: [f64; 3],
    ) -> Self {
        Self {
            kind: EpisodeKind::Contact,
            force: ExternalForce {
                link,
                point: Vector3::new(0.0, 0.0, point_z),
                direction: Vector3::from(dir),
                profile: ForceProfile::RaisedCosine {
                    start,
                    duration,
                    peak,
                },
            },
        }
    }

    /// A half-sine impact.
    pub fn impact(
        link: usize,
        start: f64,
        duration: f64,
        peak: f64,
        point_z: f64,
        dir: [f64; 3],
    ) -> Self {
        Self {
            kind: EpisodeKind::Collision,
            force: ExternalForce {
                link,
                point: Vector3::new(0.0, 0.0, point_z),
                direction: Vector3::from(dir),
                profile: ForceProfile::HalfSine {
                    start,
                    duration,
                    peak,
                },
            },
        }
    }

    pub(super) fn window(&self) -> (f64, f64) {
        match self.force.profile {
            ForceProfile::RaisedCosine {
                start, duration, ..
            }
            | ForceProfile::HalfSine {
                start, duration, ..
            } => (start, start + duration),
        }
    }
}

/// A named experiment.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// What it reproduces.
    pub description: String,
    /// The motion.
    pub motion: PointToPoint<6>,
    /// Simulated seconds.
    pub seconds: f64,
    /// The forces.
    pub forces: Vec<Force>,
}

fn deg(v: [f64; 6]) -> SVector<f64, 6> {
    SVector::from(v.map(f64::to_radians))
}

/// The paper's experiments on the UR5 (angles as in Sect. 5.3: joints 2–3 from [60°, −60°] to
/// [120°, 0°], the others held).
pub fn paper_scenarios() -> Vec<Scenario> {
    let motion = PointToPoint {
        from: deg([0.0, -120.0, 60.0, -60.0, 90.0, 0.0]),
        to: deg([0.0, -60.0, 0.0, -60.0, 90.0, 0.0]),
        start: 0.5,
        duration: 4.0,
    };
    vec![
        Scenario {
            name: "lpob-vs-bpob-link2".into(),
            description: "Sect. 5.3, Fig. 7: a 40 N push on link 2 during the joint 2–3 motion: the LPOB sees it, the BPOB hardly".into(),
            motion,
            seconds: 5.0,
            forces: vec![Force::push(2, 1.5, 1.5, 40.0, 0.25, [0.0, 0.3, -1.0])],
        },
        Scenario {
            name: "lpob-vs-bpob-link3".into(),
            description: "Sect. 5.3, Fig. 8: the same push on link 3 (joints 2 and 3 see it)".into(),
            motion,
            seconds: 5.0,
            forces: vec![Force::push(3, 1.5, 1.5, 40.0, 0.25, [0.0, 0.3, -1.0])],
        },
        Scenario {
            name: "collision-reaction".into(),
            description: "Sect. 5.4, Fig. 10–11: a 200 N, 15 ms impact on link 3 mid-motion: detected within a few ms, the arm is told to stop".into(),
            motion,
            seconds: 4.0,
            forces: vec![Force::impact(3, 2.2, 0.015, 200.0, 0.3, [0.0, 1.0, -0.3])],
        },
        Scenario {
            name: "human-robot-interaction".into(),
            description: "Sect. 5.5, Fig. 13–15: a 30 N push on link 2 (contact: pause, resume), then a 250 N impact on link 3 (collision: stop)".into(),
            motion: PointToPoint {
                duration: 5.0,
                ..motion
            },
            seconds: 6.0,
            forces: vec![
                Force::push(2, 0.8, 1.3, 30.0, 0.2, [0.2, 1.0, 0.0]),
                Force::impact(3, 4.4, 0.02, 250.0, 0.3, [0.0, -1.0, 0.4]),
            ],
        },
    ]
}

/// A random scenario of the suite: a quintic motion between random poses, then either nothing,
/// a push (20–60 N, 1–2 s) or an impact (100–400 N, 10–30 ms) on a random link, at a random
/// point and direction.
pub fn random_scenario(index: usize, rng: &mut Noise) -> Scenario {
    let pose = |rng: &mut Noise| {
        SVector::<f64, 6>::from([
            rng.uniform() * 2.0 - 1.0,
            -1.6 + 0.8 * rng.uniform(),
            0.6 + 1.2 * rng.uniform(),
            -1.5 + rng.uniform(),
            0.5 + rng.uniform(),
            rng.uniform() - 0.5,
        ])
    };
    let from = pose(rng);
    let to = pose(rng);
    let motion = PointToPoint {
        from,
        to,
        start: 0.3,
        duration: 2.0 + rng.uniform(),
    };
    let link = 1 + (rng.uniform() * 6.0) as usize % 6;
    let dir = [rng.normal(), rng.normal(), rng.normal()];
    let z = 0.05 + 0.25 * rng.uniform();
    let start = 0.6 + 1.5 * rng.uniform();
    let kind = index % 3;
    let forces = match kind {
        0 => vec![],
        1 => vec![Force::push(
            link,
            start,
            1.0 + rng.uniform(),
            20.0 + 40.0 * rng.uniform(),
            z,
            dir,
        )],
        _ => vec![Force::impact(
            link,
            start,
            0.01 + 0.02 * rng.uniform(),
            150.0 + 250.0 * rng.uniform(),
            z,
            dir,
        )],
    };
    Scenario {
        name: format!("suite-{index:03}"),
        description: "randomized".into(),
        motion,
        seconds: 4.0,
        forces,
    }
}
