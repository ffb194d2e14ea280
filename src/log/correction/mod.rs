//! The corrections of the arm's channels that `[input]` holds beside a file's encoding: q's
//! sign and offset, the torque's gain and the torque's delay. Units, the effort's kind and the
//! time scale describe a file's numbers; these describe the arm, so they apply alike to a
//! file's samples (the [`LogReader`](super::LogReader) applies them as it reads), to arrays
//! and to a live stream (a [`Session`](crate::detector::Session) applies them as it steps),
//! and to the calibration's logs while it identifies the gain and the delay. This type is
//! the one place that does it.
//!
//! `calibrate --identify-torque-gain` and `--identify-torque-delay` find them from the logs,
//! and a replay that skipped them would answer for another arm (on the reallike
//! `sensor_delay` session, arrays replayed without the 62 ms delay gave two false contacts
//! and missed the labelled one).

mod delay;

pub use delay::TorqueDelay;

use nalgebra::SVector;

use super::{ColumnMap, Sample};

/// q = sign·q + offset, q̇ = sign·q̇, τ = gain·τ, and the torque of `delay` later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelCorrection<const N: usize> {
    q_sign: SVector<f64, N>,
    q_offset: SVector<f64, N>,
    torque_gain: SVector<f64, N>,
    /// s.
    delay: f64,
}

impl<const N: usize> ChannelCorrection<N> {
    /// The corrections of a layout.
    pub fn of(map: &ColumnMap<N>) -> Self {
        Self {
            q_sign: map.q_sign,
            q_offset: map.q_offset,
            torque_gain: map.torque_gain,
            delay: map.torque_delay,
        }
    }

    /// Only a torque gain per joint (what the calibration tries while it identifies one).
    pub fn torque_gain(gain: &SVector<f64, N>) -> Self {
        Self {
            q_sign: SVector::repeat(1.0),
            q_offset: SVector::zeros(),
            torque_gain: *gain,
            delay: 0.0,
        }
    }

    /// Only a torque delay, s.
    pub fn torque_delay(delay: f64) -> Self {
        Self {
            delay,
            ..Self::torque_gain(&SVector::repeat(1.0))
        }
    }

    /// The torque delay, s.
    pub fn delay(&self) -> f64 {
        self.delay
    }

    /// Whether every value passes unchanged (then arrays need no copy).
    pub fn is_identity(&self) -> bool {
        self.q_sign.iter().all(|s| *s == 1.0)
            && self.q_offset.iter().all(|o| *o == 0.0)
            && self.torque_gain.iter().all(|k| *k == 1.0)
            && !(self.delay > 0.0)
    }

    /// The delay in whole periods of `dt` (what the torque is moved by).
    pub fn delay_periods(&self, dt: f64) -> usize {
        delay::periods(self.delay, dt)
    }

    /// This correction of a file's raw numbers: q and q̇ first scaled by `q_scale` (the
    /// file's angle unit), τ per joint by `tau_scale` (its effort encoding: a motor current's
    /// n·K, a unit's factor), folded into one product per value.
    pub fn encoded(&self, q_scale: f64, tau_scale: &SVector<f64, N>) -> Self {
        Self {
            q_sign: self.q_sign * q_scale,
            torque_gain: tau_scale.component_mul(&self.torque_gain),
            ..*self
        }
    }

    /// q corrected.
    #[inline]
    pub fn q(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        q.component_mul(&self.q_sign) + self.q_offset
    }

    /// q̇ corrected.
    #[inline]
    pub fn qd(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        qd.component_mul(&self.q_sign)
    }

    /// τ corrected.
    #[inline]
    pub fn tau(&self, tau: &SVector<f64, N>) -> SVector<f64, N> {
        tau.component_mul(&self.torque_gain)
    }

    /// One SI sample's values corrected (sign, offset, gain; not the delay).
    #[inline]
    pub fn values(&self, s: &Sample<N>) -> Sample<N> {
        Sample {
            t: s.t,
            q: self.q(&s.q),
            qd: self.qd(&s.qd),
            tau: self.tau(&s.tau),
        }
    }

    /// Every sample's values corrected (not the delay).
    pub fn values_of(&self, samples: &[Sample<N>]) -> Vec<Sample<N>> {
        samples.iter().map(|s| self.values(s)).collect()
    }

    /// A log's samples (on a grid of `dt`, gaps allowed) corrected: each state's values, with
    /// the torque logged `delay` later ([`TorqueDelay`]); a state whose torque fell in a gap
    /// or after the end is dropped.
    pub fn log(&self, samples: &[Sample<N>], dt: f64) -> Vec<Sample<N>> {
        match self.delay_periods(dt) {
            0 => self.values_of(samples),
            _ => {
                let values = samples.iter().map(|s| self.values(s));
                let mut delay = TorqueDelay::new(self.delay, Some(dt));
                let mut out = Vec::with_capacity(samples.len());
                for s in values {
                    delay.push(s);
                    out.extend(delay.pop(Some(dt)));
                }
                out
            }
        }
    }
}

#[cfg(test)]
mod tests;
