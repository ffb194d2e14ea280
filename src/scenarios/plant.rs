//! The simulated arm and how it is measured: settings, the perturbed plant, its friction and
//! the controller's gains.

use nalgebra::{SVector, Vector3};
use robots::model::friction::{SmoothStribeck, StribeckParams};
use robots::simulation::measurement::{Measurement, MotorCurrentSensor, Noise};
use robots::simulation::{PdGains, SimError};
use robots::SerialChain;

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

pub(super) fn plant_friction(level: f64) -> SmoothStribeck<f64, 6> {
    let mut joints = [StribeckParams::zero(); 6];
    for (i, j) in joints.iter_mut().enumerate() {
        let scale = if i < 3 { 1.0 } else { 0.3 };
        j.coulomb = level * scale;
        j.viscous = level * scale;
    }
    SmoothStribeck {
        joints,
        epsilon: SVector::repeat(0.02),
    }
}

/// The PD gains of the paper's UR5 experiments (the ratio below is exactly 1 on the UR5); for
/// another arm the same closed-loop bandwidths: each joint's gains scaled by its inertia M_ii relative to the UR5's at the
/// motion's start pose (a heavier or lighter link keeps the UR5's ω_n and damping ratio, and
/// the loop closed at 1 ms stays as stable as on the UR5).
pub(super) fn gains(model: &SerialChain<f64, 6>, pose: &SVector<f64, 6>) -> PdGains<6> {
    let ur5 = PdGains {
        kp: SVector::from([900.0, 900.0, 600.0, 100.0, 100.0, 40.0]),
        kd: SVector::from([60.0, 60.0, 45.0, 8.0, 8.0, 3.0]),
    };
    use observer_core::Inertia as _;
    let m = robots::ChainDynamics::new(*model).mass_matrix(pose);
    let m_ur5 = robots::ChainDynamics::new(robots::model::builtin::UR5).mass_matrix(pose);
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
