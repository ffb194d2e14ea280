//! The paper's experiments (Sect. 5.3–5.5) as named, seeded simulations on the built-in UR5,
//! and a randomized evaluation suite, behind `tauwatch simulate`.
//!
//! Every run follows the same path a user's arm does: a simulated arm that differs from the
//! model (masses and centres of mass perturbed by `mismatch`), measured with noise, is first
//! run collision-free on the scenario's motion; the library calibrates the detector on that
//! log; then the run with the scenario's forces is replayed and scored against its truth.

use nalgebra::{SVector, Vector3};
use observer_core::{CalibrationOptions, EpisodeKind};
use robots::friction::{SmoothStribeck, StribeckParams};
use robots::simulation::{ExternalForce, ForceProfile, PdGains, PointToPoint, SimError, Simulator};
use robots::SerialChain;

use crate::log::Sample;
use crate::replay::{build_monitor, calibrate, friction_model, replay, ReplayError};
use crate::scoring::{Score, TruthEvent};

pub use robots::measurement::Noise;
use robots::measurement::{Measurement, MotorCurrentSensor};

/// Measurement and plant settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimSettings {
    /// Motor-current noise σ, as the torque it makes at the joint (n_har·K_dri·σ_i), N·m.
    pub tau_noise: f64,
    /// Position noise σ, rad.
    pub q_noise: f64,
    /// Velocity noise σ, rad/s.
    pub qd_noise: f64,
    /// Current-sensor resolution, as the torque step it makes at the joint (resolution ×
    /// n_har × K_dri), N·m.
    pub tau_step: f64,
    /// Gear ratio n_har of every joint (the UR5's harmonic drives: 101).
    pub gear_ratio: f64,
    /// Motor torque constant K_dri, N·m/A.
    pub torque_constant: f64,
    /// Encoder resolution, rad.
    pub q_step: f64,
    /// Relative mass error of the simulated arm (and centre-of-mass shift, × 0.2 m).
    pub mismatch: f64,
    /// Coulomb friction of the simulated joints, N·m (viscous = the same number in N·m·s/rad);
    /// the observer compensates it with a 10 % error.
    pub friction: f64,
    /// Seed.
    pub seed: u64,
}

impl Default for SimSettings {
    /// Current noise of 0.1 N·m and resolution of 1 mN·m at the joint (7.9 mA and 79 µA at
    /// the motor through n_har = 101, K_dri = 0.125 N·m/A), encoders of 1 µrad with 1e-5 rad
    /// noise, 2e-4 rad/s velocity noise, 5 % mass/COM mismatch, no joint friction.
    fn default() -> Self {
        Self {
            tau_noise: 0.1,
            q_noise: 1e-5,
            qd_noise: 2e-4,
            tau_step: 1e-3,
            gear_ratio: 101.0,
            torque_constant: 0.125,
            q_step: 1e-6,
            mismatch: 0.05,
            friction: 0.0,
            seed: 1,
        }
    }
}

impl SimSettings {
    /// The measurement chain these settings describe: currents through n_har·K_dri with the
    /// noise and resolution given as joint torques, encoders, velocities.
    ///
    /// # Errors
    /// [`SimError::Invalid`] for a negative or non-finite level, a gear or constant ≤ 0.
    pub fn measurement(&self) -> Result<Measurement<6>, SimError> {
        let m = Measurement {
            current: MotorCurrentSensor::with_torque_equivalents(
                SVector::repeat(self.gear_ratio),
                SVector::repeat(self.torque_constant),
                self.tau_noise,
                self.tau_step,
            ),
            position_noise: self.q_noise,
            position_resolution: self.q_step,
            velocity_noise: self.qd_noise,
        };
        m.validate()?;
        Ok(m)
    }
}

/// The simulated arm: `model` with masses scaled by 1 ± `mismatch` and centres of mass shifted
/// by up to ±0.2·`mismatch` m per coordinate.
pub fn perturbed(
    model: &SerialChain<f64, 6>,
    mismatch: f64,
    rng: &mut Noise,
) -> SerialChain<f64, 6> {
    let mut m = *model;
    for j in m.joints.iter_mut() {
        let s = 1.0 + mismatch * (2.0 * rng.uniform() - 1.0);
        j.mass *= s;
        j.inertia *= s;
        j.com += Vector3::from_fn(|_, _| 0.2 * mismatch * (2.0 * rng.uniform() - 1.0));
    }
    m
}

fn plant_friction(level: f64) -> SmoothStribeck<f64, 6> {
    let mut joints = [StribeckParams::zero(); 6];
    for (i, j) in joints.iter_mut().enumerate() {
        let scale = if i < 3 { 1.0 } else { 0.3 };
        j.coulomb = level * scale;
        j.viscous = level * scale;
    }
    SmoothStribeck {
        joints,
        epsilon: 0.02,
    }
}

/// The PD gains of the paper's UR5 experiments (the ratio below is exactly 1 on the UR5); for
/// another arm the same closed-loop bandwidths: each joint's gains scaled by its inertia M_ii relative to the UR5's at the
/// motion's start pose (a heavier or lighter link keeps the UR5's ω_n and damping ratio, and
/// the loop closed at 1 ms stays as stable as on the UR5).
fn gains(model: &SerialChain<f64, 6>, pose: &SVector<f64, 6>) -> PdGains<6> {
    let ur5 = PdGains {
        kp: SVector::from([900.0, 900.0, 600.0, 100.0, 100.0, 40.0]),
        kd: SVector::from([60.0, 60.0, 45.0, 8.0, 8.0, 3.0]),
    };
    use observer_core::Inertia as _;
    let m = robots::ChainDynamics::new(*model).mass_matrix(pose);
    let m_ur5 = robots::ChainDynamics::new(robots::builtin::UR5).mass_matrix(pose);
    let ratio = SVector::<f64, 6>::from_fn(|i, _| {
        let r = m[(i, i)] / m_ur5[(i, i)];
        if r.is_finite() && r > 0.0 {
            r
        } else {
            1.0
        }
    });
    PdGains {
        kp: ur5.kp.component_mul(&ratio),
        kd: ur5.kd.component_mul(&ratio),
    }
}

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

    fn window(&self) -> (f64, f64) {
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

/// A simulated, measured run and its truth.
#[derive(Clone, Debug)]
pub struct Run {
    /// What the controller logs (noisy, quantized).
    pub log: Vec<Sample<6>>,
    /// The true external torque per sample.
    pub tau_ext: Vec<SVector<f64, 6>>,
    /// The true events.
    pub truth: Vec<TruthEvent>,
}

/// Simulates `forces` on `plant` along `motion` under the PD controller designed for `model`
/// (the arm the user knows), logs with the measurement model.
///
/// # Errors
/// [`SimError`] for an invalid argument or a diverging run.
pub fn simulate(
    model: &SerialChain<f64, 6>,
    plant: &SerialChain<f64, 6>,
    motion: PointToPoint<6>,
    forces: &[Force],
    seconds: f64,
    settings: &SimSettings,
    rng: &mut Noise,
) -> Result<Run, SimError> {
    let mut sim = Simulator::new(
        *plant,
        plant_friction(settings.friction),
        gains(model, &motion.from),
        motion,
        1e-3,
        10,
    )?;
    for f in forces {
        sim.push(f.force)?;
    }
    let measurement = settings.measurement()?;
    let samples = sim.run(seconds)?;
    let mut log = Vec::with_capacity(samples.len());
    let mut tau_ext = Vec::with_capacity(samples.len());
    for s in &samples {
        // The controller logs currents and reports τ = n_har·K_dri·i_m.
        let m = measurement.measure(s, rng);
        log.push(Sample {
            t: m.t,
            q: m.q,
            qd: m.qd,
            tau: m.tau,
        });
        tau_ext.push(s.tau_ext);
    }
    let truth = forces
        .iter()
        .map(|f| {
            let (a, b) = f.window();
            let mut peak = [0.0f64; 6];
            for (s, e) in samples.iter().zip(&tau_ext) {
                if s.t >= a && s.t <= b {
                    for i in 0..6 {
                        peak[i] = peak[i].max(e[i].abs());
                    }
                }
            }
            TruthEvent {
                kind: f.kind,
                link: f.force.link,
                t_start: a,
                t_end: b,
                peak_tau: peak,
            }
        })
        .collect();
    Ok(Run {
        log,
        tau_ext,
        truth,
    })
}

/// Why a scenario could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Calibration or replay failed.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// The monitor could not be built.
    #[error(transparent)]
    Observer(#[from] filters::paper::ObserverError),
    /// A sweep gave no usable levels.
    #[error("friction sweep: {0}")]
    Sweep(String),
}

/// The detector a scenario calibrated: the corrected model, the friction compensation and the
/// supervisor settings.
#[derive(Clone, Copy, Debug)]
pub struct Detector {
    /// The model with its inertial correction.
    pub model: SerialChain<f64, 6>,
    /// The friction compensation.
    pub friction: SmoothStribeck<f64, 6>,
    /// Thresholds and decision settings.
    pub options: observer_core::SupervisorOptions<f64, 6>,
}

impl Detector {
    /// A fresh monitor.
    ///
    /// # Errors
    /// [`ScenarioError::Observer`] for invalid settings.
    pub fn monitor(&self) -> Result<crate::replay::ArmMonitor, ScenarioError> {
        Ok(build_monitor(
            self.model,
            self.friction,
            1e-3,
            self.options,
        )?)
    }
}

/// The outcome of one scenario.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The test run.
    pub run: Run,
    /// The detector calibrated on the collision-free run.
    pub detector: Detector,
    /// The detector's episodes on the test run.
    pub episodes: Vec<observer_core::Episode<f64, 6>>,
    /// The score against the truth (the test run and its collision-free twin).
    pub score: Score,
}

/// The observer's friction model: the simulated arm's with a 10 % error.
fn observer_friction(settings: &SimSettings) -> SmoothStribeck<f64, 6> {
    let fc = [1.0, 1.0, 1.0, 0.3, 0.3, 0.3].map(|s: f64| s * settings.friction * 0.9);
    friction_model(&fc, &fc)
}

/// Runs a scenario: simulate the arm collision-free and calibrate on it, simulate it again with
/// the forces and replay that, and also replay a second collision-free run of another seed
/// (false alarms there count as well).
///
/// # Errors
/// [`ScenarioError`].
pub fn run_scenario(
    model: &SerialChain<f64, 6>,
    scenario: &Scenario,
    settings: &SimSettings,
) -> Result<Outcome, ScenarioError> {
    let mut rng = Noise::new(settings.seed);
    let plant = perturbed(model, settings.mismatch, &mut rng);
    let sim = |forces: &[Force], rng: &mut Noise| {
        simulate(
            model,
            &plant,
            scenario.motion,
            forces,
            scenario.seconds,
            settings,
            rng,
        )
    };
    let free = sim(&[], &mut rng)?;
    let friction = observer_friction(settings);
    let cal = calibrate(
        *model,
        friction,
        1e-3,
        &[(&free.log, &[])],
        CalibrationOptions::default(),
    )?;
    let detector = Detector {
        model: cal.model,
        friction,
        options: cal.calibration.supervisor_options(),
    };
    let run = sim(&scenario.forces, &mut rng)?;
    let r = replay(&mut detector.monitor()?, &run.log);
    let mut score = Score::default();
    score.add(&scenario.name, &run.truth, &r.episodes);
    let other = sim(&[], &mut rng)?;
    let quiet = replay(&mut detector.monitor()?, &other.log);
    score.add(
        &format!("{} (collision-free twin)", scenario.name),
        &[],
        &quiet.episodes,
    );
    Ok(Outcome {
        run,
        detector,
        episodes: r.episodes,
        score,
    })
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

/// One joint of the friction experiment.
#[derive(Clone, Debug)]
pub struct FrictionJoint {
    /// Joint, 1-based.
    pub joint: usize,
    /// The simulated arm's Eq. 36 parameters λ1..λ4 (N·m, N·m·s/rad, N·m, s/rad).
    pub truth: [f64; 4],
    /// The Eq. 40 levels and the Coulomb + viscous fit.
    pub linear: robots::friction_id::CoulombViscousFit,
    /// The Eq. 36 fit, if it converged.
    pub stribeck: Option<robots::friction_id::StribeckFit>,
}

/// The friction experiment of Sect. 5.2 (Fig. 4–6, Table 1).
#[derive(Clone, Debug)]
pub struct FrictionExperiment {
    /// Joints 2 and 3, identified from simulated sweeps.
    pub joints: Vec<FrictionJoint>,
    /// Largest |LPOB| of the moving joints 2–3 on a collision-free motion without friction
    /// compensation, N·m.
    pub residual_uncompensated: f64,
    /// The same compensating the Coulomb + viscous fit, N·m.
    pub residual_linear: f64,
    /// The same compensating the model identify-friction keeps (Eq. 36 where it is real), N·m.
    pub residual_compensated: f64,
    /// Fig. 6 traces: t and the LPOB of joints 2–3 without compensation, with the
    /// Coulomb + viscous fit, with the kept model.
    pub fig6: Vec<(f64, [[f64; 2]; 3])>,
}

/// Sect. 5.2 on a simulated UR5 whose joints 2 and 3 have the paper's Table 1 friction
/// (Eq. 36): sweeps of each joint under computed-torque control, Eq. 40 per level, the linear
/// and Eq. 36 fits; then the LPOB on a collision-free motion with and without compensating the
/// identified friction (Fig. 6).
///
/// # Errors
/// [`ScenarioError`].
pub fn friction_experiment(
    model: &SerialChain<f64, 6>,
    settings: &SimSettings,
) -> Result<FrictionExperiment, ScenarioError> {
    use robots::friction::{PaperFriction, PaperFrictionParams};
    use robots::friction_id::{fit_coulomb_viscous, fit_stribeck, friction_levels, SweepOptions};
    use robots::simulation::{Controller, Sweep, Trajectory};
    let table = PaperFriction::<f64, 6>::table1();
    let plant_friction = SmoothStribeck {
        joints: table.joints.map(|p| p.to_stribeck()),
        epsilon: 1e-3,
    };
    let ct = Controller::ComputedTorque(PdGains {
        kp: SVector::repeat(2500.0),
        kd: SVector::repeat(100.0),
    });
    let mut rng = Noise::new(settings.seed);
    let plant = perturbed(model, settings.mismatch, &mut rng);
    let measurement = settings.measurement()?;
    let pose = SVector::<f64, 6>::from([0.0, -1.3, 1.33, -1.36, 0.04, -0.17]);
    let log_run = |traj: Trajectory<6>,
                   seconds: f64,
                   rng: &mut Noise|
     -> Result<Vec<Sample<6>>, ScenarioError> {
        let mut sim = Simulator::new(plant, plant_friction, gains(model, &pose), traj, 1e-3, 20)?
            .with_controller(ct)?;
        let samples = sim.run(seconds)?;
        Ok(samples
            .iter()
            .map(|s| {
                let m = measurement.measure(s, rng);
                Sample {
                    t: m.t,
                    q: m.q,
                    qd: m.qd,
                    tau: m.tau,
                }
            })
            .collect())
    };
    let mut out = Vec::new();
    let mut fc = [0.0; 6];
    let mut fv = [0.0; 6];
    let mut kept: [Option<[f64; 4]>; 6] = [None; 6];
    for joint in [2usize, 3] {
        let sweep = Sweep::paper(pose, joint);
        let seconds = sweep.duration();
        let log = log_run(Trajectory::Sweep(sweep), seconds, &mut rng)?;
        let j = joint - 1;
        let q: Vec<f64> = log.iter().map(|s| s.q[j]).collect();
        let qd: Vec<f64> = log.iter().map(|s| s.qd[j]).collect();
        let tau: Vec<f64> = log.iter().map(|s| s.tau[j]).collect();
        let levels = friction_levels(&q, &qd, &tau, 1e-3, &SweepOptions::default())
            .map_err(|e| ScenarioError::Sweep(e.to_string()))?;
        let linear =
            fit_coulomb_viscous(&levels).map_err(|e| ScenarioError::Sweep(e.to_string()))?;
        let stribeck = fit_stribeck(&levels, &linear).ok();
        fc[j] = linear.coulomb;
        fv[j] = linear.viscous;
        if let Some(st) = stribeck
            .as_ref()
            .filter(|st| robots::friction_id::prefer_stribeck(&linear, st))
        {
            kept[j] = Some([st.lambda1, st.lambda2, st.lambda3, st.lambda4]);
        }
        let p = &table.joints[j];
        out.push(FrictionJoint {
            joint,
            truth: [p.lambda1, p.lambda2, p.lambda3, p.lambda4],
            linear,
            stribeck,
        });
    }
    // Fig. 6: a collision-free motion of joints 2–3, LPOB with and without compensation.
    let motion = PointToPoint {
        from: pose,
        to: pose + SVector::from([0.0, 0.6, -0.6, 0.0, 0.0, 0.0]),
        start: 0.5,
        duration: 3.0,
    };
    let log = log_run(Trajectory::PointToPoint(motion), 4.0, &mut rng)?;
    // Peaks over joints 2–3 while they have been moving for 50 ms: at rest a joint is held by
    // static friction with any torque up to its breakaway value, which no F(q̇) can model.
    let peak = |friction: SmoothStribeck<f64, 6>| -> Result<(f64, Vec<[f64; 2]>), ScenarioError> {
        let sup = observer_core::SupervisorOptions::new(SVector::repeat(1e6), SVector::repeat(1e6));
        let mut m = build_monitor(*model, friction, 1e-3, sup)?;
        let mut states = observer_core::JointStates::<f64, 6>::new(Default::default());
        let mut p = 0.0f64;
        let mut trace = Vec::with_capacity(log.len());
        for s in &log {
            let o = m.step(&s.q, &s.qd, &s.tau);
            trace.push([o.lpob[1], o.lpob[2]]);
            states.step(s.t, &s.qd);
            for i in [1usize, 2] {
                if states.settled_moving(i) {
                    let v = o.lpob[i];
                    p = if v.is_finite() {
                        p.max(v.abs())
                    } else {
                        f64::INFINITY
                    };
                }
            }
        }
        Ok((p, trace))
    };
    let mut kept_model = friction_model(&fc, &fv);
    for (i, k) in kept.iter().enumerate() {
        if let Some([lambda1, lambda2, lambda3, lambda4]) = *k {
            kept_model.joints[i] = PaperFrictionParams {
                lambda1,
                lambda2,
                lambda3,
                lambda4,
            }
            .to_stribeck();
        }
    }
    let (uncompensated, t0) = peak(friction_model(&[0.0; 6], &[0.0; 6]))?;
    let (linear, t1) = peak(friction_model(&fc, &fv))?;
    let (compensated, t2) = peak(kept_model)?;
    let fig6 = log
        .iter()
        .enumerate()
        .map(|(k, s)| (s.t, [t0[k], t1[k], t2[k]]))
        .collect();
    Ok(FrictionExperiment {
        joints: out,
        residual_uncompensated: uncompensated,
        residual_linear: linear,
        residual_compensated: compensated,
        fig6,
    })
}
