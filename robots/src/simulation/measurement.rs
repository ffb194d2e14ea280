//! What an arm's controller measures, from the simulator's truth: motor currents through the
//! drive model τ = n_har·K_dri·i_m (paper Sect. 5.1) with the current sensor's noise and
//! resolution, encoder positions with their resolution, and velocities with noise. Seeded, so a
//! run repeats exactly.
//!
//! Noise on the current is noise on the torque scaled by n_har·K_dri: a 0.1 N·m torque noise on a
//! UR5 joint (n_har = 101, K_dri = 0.125 N·m/A) is 7.9 mA at the motor.

use nalgebra::SVector;

use observer_core::{MotorModel, Sample};

use crate::simulation::{SimError, Simulated};

/// A deterministic normal generator (xorshift64* and Box–Muller): runs repeat for a seed.
#[derive(Clone, Debug)]
pub struct Noise(u64);

impl Noise {
    /// From a seed (any value).
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }

    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }

    /// A vector of N(0, σ²).
    pub fn vector<const N: usize>(&mut self, sigma: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| sigma * self.normal())
    }
}

/// Rounds to a multiple of `step` (no rounding for a zero step).
pub fn quantize(v: f64, step: f64) -> f64 {
    if step > 0.0 {
        (v / step).round() * step
    } else {
        v
    }
}

/// The drives and their current sensors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorCurrentSensor<const N: usize> {
    /// The drives: gear ratio n_har and torque constant K_dri per joint.
    pub motor: MotorModel<f64, N>,
    /// Current noise σ at the motor, A.
    pub noise: SVector<f64, N>,
    /// Current sensor resolution, A (0: none).
    pub resolution: SVector<f64, N>,
}

impl<const N: usize> MotorCurrentSensor<N> {
    /// Drives with these gears and constants whose current noise and resolution amount to
    /// `torque_noise` and `torque_step` N·m at the joint.
    pub fn with_torque_equivalents(
        gear_ratio: SVector<f64, N>,
        torque_constant: SVector<f64, N>,
        torque_noise: f64,
        torque_step: f64,
    ) -> Self {
        let motor = MotorModel::new(gear_ratio, torque_constant);
        let per_amp = motor.torque_per_amp();
        Self {
            motor,
            noise: per_amp.map(|k| torque_noise / k),
            resolution: per_amp.map(|k| torque_step / k),
        }
    }

    /// N·m per A at the joint, n_har·K_dri.
    pub fn torque_per_amp(&self) -> SVector<f64, N> {
        self.motor.torque_per_amp()
    }

    /// The current the sensor reports for a motor torque τ (joint side): τ/(n·K) plus noise,
    /// rounded to the resolution.
    pub fn current(&self, tau: &SVector<f64, N>, rng: &mut Noise) -> SVector<f64, N> {
        let k = self.torque_per_amp();
        SVector::from_fn(|i, _| {
            quantize(
                tau[i] / k[i] + self.noise[i] * rng.normal(),
                self.resolution[i],
            )
        })
    }

    /// τ = n_har·K_dri·i_m.
    pub fn torque(&self, current: &SVector<f64, N>) -> SVector<f64, N> {
        self.motor.torque(current)
    }
}

/// The measurement chain of one arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const N: usize> {
    /// Motor currents.
    pub current: MotorCurrentSensor<N>,
    /// Encoder noise σ, rad.
    pub position_noise: f64,
    /// Encoder resolution, rad (0: none).
    pub position_resolution: f64,
    /// Velocity noise σ, rad/s.
    pub velocity_noise: f64,
}

/// One logged sample: what the controller logs, and the motor currents behind its torques.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured<const N: usize> {
    /// Encoder positions, velocities, and the joint torque the controller computes from the
    /// currents, n_har·K_dri·i_m.
    pub sample: Sample<f64, N>,
    /// Motor currents, A.
    pub current: SVector<f64, N>,
}

impl<const N: usize> Measurement<N> {
    /// Checks every field (finite, non-negative; gears and constants positive).
    ///
    /// # Errors
    /// [`SimError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        let c = &self.current;
        let bad = |field: &'static str, value: f64, expected: &'static str| {
            Err(SimError::Invalid {
                field,
                value,
                expected,
            })
        };
        for (field, v) in c.motor.gear_ratio.iter().map(|v| ("gear_ratio", *v)).chain(
            c.motor
                .torque_constant
                .iter()
                .map(|v| ("torque_constant", *v)),
        ) {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, v, "a finite value > 0");
            }
        }
        for (field, v) in c
            .noise
            .iter()
            .map(|v| ("current noise", *v))
            .chain(c.resolution.iter().map(|v| ("current resolution", *v)))
            .chain([
                ("position_noise", self.position_noise),
                ("position_resolution", self.position_resolution),
                ("velocity_noise", self.velocity_noise),
            ])
        {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v, "a finite value >= 0");
            }
        }
        Ok(())
    }

    /// What the controller logs at a simulated sample.
    pub fn measure(&self, s: &Simulated<N>, rng: &mut Noise) -> Measured<N> {
        let q = (s.q + rng.vector::<N>(self.position_noise))
            .map(|v| quantize(v, self.position_resolution));
        let qd = s.qd + rng.vector::<N>(self.velocity_noise);
        let current = self.current.current(&s.tau, rng);
        Measured {
            sample: Sample::new(s.t, q, qd, self.current.torque(&current)),
            current,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The torque the controller computes from the measured current is τ within the sensor's
    /// resolution when there is no noise, and its noise is σ_i·n·K (sample estimate within 3 %).
    #[test]
    fn currents_become_torques() {
        let sensor = MotorCurrentSensor::<1>::with_torque_equivalents(
            SVector::from([101.0]),
            SVector::from([0.125]),
            0.0,
            1e-3,
        );
        let mut rng = Noise::new(3);
        let tau = SVector::from([12.3456]);
        let back = sensor.torque(&sensor.current(&tau, &mut rng));
        assert!((back[0] - tau[0]).abs() <= 0.5e-3 + 1e-12, "{}", back[0]);

        let noisy = MotorCurrentSensor::<1>::with_torque_equivalents(
            SVector::from([101.0]),
            SVector::from([0.125]),
            0.1,
            0.0,
        );
        assert!((noisy.noise[0] - 0.1 / 12.625).abs() < 1e-15);
        let n = 20_000;
        let var: f64 = (0..n)
            .map(|_| (noisy.torque(&noisy.current(&tau, &mut rng))[0] - tau[0]).powi(2))
            .sum::<f64>()
            / n as f64;
        assert!((var.sqrt() - 0.1).abs() < 0.003, "{}", var.sqrt());
    }
}
