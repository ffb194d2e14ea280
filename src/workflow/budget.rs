//! What the collision-free residual is made of, per joint (issue 16, item 4: the residual
//! budget `check` and `calibrate` report): the torque channel's noise, the model error the
//! calibrated model leaves while the joint moves, the residual at rest (static friction holds
//! a resting joint with any torque up to its breakaway value), and the friction the model
//! compensates. It says where a threshold comes from and what would lower it: a noisy channel,
//! a model to identify better, or stiction only a rest threshold can cover.

use nalgebra::SVector;
use observer_core::{JointFriction, JointStateOptions, JointStates, SampleRole};

use super::roles::role_at;
use super::{CalibrationSetup, WorkflowError, PUSH_GUARD_S};
use crate::log::{Label, Sample};

/// One joint's budget, N·m RMS over the collision-free samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointBudget {
    /// What the torque channel's white noise alone leaves in the LPOB: σ_τ·√((1 − a)/(1 + a))
    /// for the one-pole LPOB a = exp(−ω·dt), σ_τ from the logged torque's sample-to-sample
    /// change while the whole arm rests (Δτ = n_k − n_{k−1}, variance 2σ_τ²; 0 when the logs
    /// never rest).
    pub noise: f64,
    /// The LPOB while the joint has been moving for a while.
    pub moving: f64,
    /// Of it, what the noise does not explain: √(moving² − noise²), the model error left.
    pub model_error: f64,
    /// The LPOB while the joint rests or has just started or stopped.
    pub rest: f64,
    /// The friction torque F(q̇) the model compensates while the joint moves.
    pub friction: f64,
    /// Samples moving and at rest.
    pub samples: (u64, u64),
}

/// Sums of squares per joint.
#[derive(Clone, Copy, Default)]
struct Sums {
    moving: (f64, u64),
    rest: (f64, u64),
    friction: f64,
    noise: (f64, u64),
}

fn rms((sum, n): (f64, u64)) -> f64 {
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).sqrt()
    }
}

/// Replays the collision-free samples of the logs (outside the labelled pushes and their
/// decay, no input fault, after the first 0.05 s) through the setup's observers and splits
/// each joint's LPOB as [`JointBudget`] says.
///
/// # Errors
/// [`WorkflowError::Observer`] for an invalid period.
pub fn residual_budget<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    states: JointStateOptions<f64>,
) -> Result<[JointBudget; N], WorkflowError> {
    let mut sums = [Sums::default(); N];
    for (log, labels) in logs {
        let mut m = setup.residuals()?;
        let mut js = JointStates::<f64, N>::new(states);
        let mut last: Option<(SVector<f64, N>, [bool; N])> = None;
        let t0 = log.first().map_or(0.0, |s| s.t);
        m.step_block(log, |s, out| {
            js.step(s.t, &s.qd);
            let free = out.fault.is_none()
                && out.gap.is_none()
                && s.t - t0 >= 0.05
                && role_at(s.t, labels, PUSH_GUARD_S) == SampleRole::CollisionFree;
            let moving = js.settled();
            if !free {
                last = None;
                return;
            }
            let friction = setup.friction.friction(&s.qd);
            // The noise from pairs of samples at which every joint rests: then the torque the
            // arm needs (gravity, the controller's hold) does not change.
            let still = last.as_ref().filter(|(_, was_moving)| {
                !was_moving.iter().chain(moving.iter()).any(|m| *m)
                    && s.qd.iter().all(|v| v.abs() < states.standstill_speed)
            });
            for i in 0..N {
                let r2 = out.lpob[i] * out.lpob[i];
                let j = &mut sums[i];
                if moving[i] {
                    j.moving.0 += r2;
                    j.moving.1 += 1;
                    j.friction += friction[i] * friction[i];
                } else {
                    j.rest.0 += r2;
                    j.rest.1 += 1;
                    if let Some((tau, _)) = still {
                        let d = s.tau[i] - tau[i];
                        j.noise.0 += d * d;
                        j.noise.1 += 1;
                    }
                }
            }
            last = Some((s.tau, moving));
        });
    }
    let a = (-2.0 * std::f64::consts::PI * filters::paper::LPOB_CUTOFF_HZ * setup.dt).exp();
    let through_lpob = ((1.0 - a) / (1.0 + a)).sqrt();
    Ok(core::array::from_fn(|i| {
        let j = &sums[i];
        let sigma = rms(j.noise) / std::f64::consts::SQRT_2;
        let noise = sigma * through_lpob;
        let moving = rms(j.moving);
        JointBudget {
            noise,
            moving,
            model_error: (moving * moving - noise * noise).max(0.0).sqrt(),
            rest: rms(j.rest),
            friction: rms((j.friction, j.moving.1)),
            samples: (j.moving.1, j.rest.1),
        }
    }))
}
