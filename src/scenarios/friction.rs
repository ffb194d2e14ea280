//! The friction experiment of Sect. 5.2: sweeps, Eq. 40 levels, the linear and Eq. 36 fits,
//! and the LPOB with and without compensating them (Fig. 4–6, Table 1).

use nalgebra::SVector;
use robots::model::friction::SmoothStribeck;
use robots::simulation::measurement::Noise;
use robots::simulation::{PdGains, PointToPoint, Simulator};
use robots::SerialChain;

use super::plant::{gains, perturbed, SimSettings};
use super::run::ScenarioError;
use crate::log::Sample;
use crate::workflow::{friction_model, CalibrationSetup};

/// One joint of the friction experiment.
#[derive(Clone, Debug)]
pub struct FrictionJoint {
    /// Joint, 1-based.
    pub joint: usize,
    /// The simulated arm's Eq. 36 parameters λ1..λ4 (N·m, N·m·s/rad, N·m, s/rad).
    pub truth: [f64; 4],
    /// The Eq. 40 levels and the Coulomb + viscous fit.
    pub linear: robots::identify::friction::CoulombViscousFit,
    /// The Eq. 36 fit, if it converged.
    pub stribeck: Option<robots::identify::friction::StribeckFit>,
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
    use robots::identify::friction::{
        fit_coulomb_viscous, fit_stribeck, friction_levels, SweepOptions,
    };
    use robots::model::friction::{PaperFriction, PaperFrictionParams};
    use robots::simulation::{Controller, Sweep, Trajectory};
    let table = PaperFriction::<f64, 6>::table1();
    let plant_friction = SmoothStribeck {
        joints: table.joints.map(|p| p.to_stribeck()),
        epsilon: nalgebra::SVector::repeat(1e-3),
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
            .map(|s| measurement.measure(s, rng).sample)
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
            .filter(|st| robots::identify::friction::prefer_stribeck(&linear, st))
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
        let setup = CalibrationSetup::new(*model, friction, 1e-3);
        let mut m = setup.residuals()?;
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
