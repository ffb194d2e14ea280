//! The corrections of the arm's channels that `[input]` holds beside a file's encoding — q's
//! sign and offset, the torque's gain, the torque's delay — for samples that come from memory
//! (arrays, a live stream) and not through a [`LogReader`](crate::log::LogReader), which
//! applies them to a file's. Units, the effort's kind and the time scale describe a file's
//! numbers only: samples from memory are in SI units (rad, rad/s, N·m, s).
//!
//! They are the arm's, not the file's: `calibrate --identify-torque-gain` and
//! `--identify-torque-delay` find them from the logs, and a replay that skipped them would
//! answer for another arm (on the reallike `sensor_delay` session, arrays replayed without the
//! 62 ms delay gave two false contacts and missed the labelled one).

use std::collections::VecDeque;

use nalgebra::SVector;

use crate::log::{ColumnMap, Sample};
use crate::workflow::with_torque_delay;

/// q = sign·q + offset, q̇ = sign·q̇, τ = gain·τ, and the torque of `delay` later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelCorrection {
    q_sign: SVector<f64, 6>,
    q_offset: SVector<f64, 6>,
    torque_gain: SVector<f64, 6>,
    /// s.
    delay: f64,
}

impl ChannelCorrection {
    /// The corrections of a layout.
    pub fn of(map: &ColumnMap<6>) -> Self {
        Self {
            q_sign: map.q_sign,
            q_offset: map.q_offset,
            torque_gain: map.torque_gain,
            delay: map.torque_delay,
        }
    }

    /// Whether every value passes unchanged (then arrays need no copy).
    pub fn is_identity(&self) -> bool {
        self.q_sign.iter().all(|s| *s == 1.0)
            && self.q_offset.iter().all(|o| *o == 0.0)
            && self.torque_gain.iter().all(|k| *k == 1.0)
            && !(self.delay > 0.0)
    }

    /// The delay in whole periods of `dt` (what a reader moves the torque by).
    pub fn delay_periods(&self, dt: f64) -> usize {
        if self.delay > 0.0 && dt > 0.0 {
            (self.delay / dt).round() as usize
        } else {
            0
        }
    }

    /// One sample's values corrected (sign, offset, gain; not the delay).
    #[inline]
    pub fn values(&self, s: &Sample<6>) -> Sample<6> {
        Sample {
            t: s.t,
            q: s.q.component_mul(&self.q_sign) + self.q_offset,
            qd: s.qd.component_mul(&self.q_sign),
            tau: s.tau.component_mul(&self.torque_gain),
        }
    }

    /// A log's samples (on a grid of `dt`, gaps allowed) corrected as a reader corrects a
    /// file's: each state with the torque logged `delay` later, a state whose torque fell in
    /// a gap or after the end dropped.
    pub fn log(&self, samples: &[Sample<6>], dt: f64) -> Vec<Sample<6>> {
        let values: Vec<Sample<6>> = samples.iter().map(|s| self.values(s)).collect();
        match self.delay_periods(dt) {
            0 => values,
            _ => with_torque_delay(&values, self.delay, dt),
        }
    }
}

/// Live samples realigned by the torque delay: each state is held until the torque logged
/// `delay` after it arrives, so the sample a monitor steps is `delay` older than the newest
/// one. The buffer is allocated once.
#[derive(Clone, Debug)]
pub struct LiveRealigner {
    correction: ChannelCorrection,
    periods: usize,
    held: VecDeque<Sample<6>>,
}

impl LiveRealigner {
    /// A realigner at period `dt`, s.
    pub fn new(correction: ChannelCorrection, dt: f64) -> Self {
        let periods = correction.delay_periods(dt);
        Self {
            correction,
            periods,
            held: VecDeque::with_capacity(periods + 1),
        }
    }

    /// The newest sample in; out, the state `delay` before it with this sample's torque, once
    /// that state has been seen (`None` for the first `periods` samples).
    pub fn push(&mut self, s: &Sample<6>) -> Option<Sample<6>> {
        let s = self.correction.values(s);
        if self.periods == 0 {
            return Some(s);
        }
        self.held.push_back(s);
        if self.held.len() <= self.periods {
            return None;
        }
        self.held.pop_front().map(|state| Sample {
            tau: s.tau,
            ..state
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: usize) -> Sample<6> {
        let x = k as f64;
        Sample {
            t: x * 1e-3,
            q: SVector::repeat(x),
            qd: SVector::repeat(-x),
            tau: SVector::repeat(10.0 * x),
        }
    }

    fn correction(delay: f64) -> ChannelCorrection {
        let mut map = ColumnMap::<6>::csv();
        map.q_sign[1] = -1.0;
        map.q_offset[2] = 0.5;
        map.torque_gain[3] = -2.0;
        map.torque_delay = delay;
        ChannelCorrection::of(&map)
    }

    /// Each state gets the torque of 3 periods later, its values corrected, live and from a
    /// log alike; the live realigner holds the first 3.
    #[test]
    fn live_and_logged_samples_are_realigned_alike() {
        let c = correction(3e-3);
        assert!(!c.is_identity());
        let samples: Vec<Sample<6>> = (0..10).map(sample).collect();
        let logged = c.log(&samples, 1e-3);
        assert_eq!(logged.len(), 7);
        let mut live = LiveRealigner::new(c, 1e-3);
        let streamed: Vec<Sample<6>> = samples.iter().filter_map(|s| live.push(s)).collect();
        assert_eq!(streamed, logged);
        let s = logged[2];
        assert_eq!(
            (s.t, s.q[0], s.q[1], s.q[2], s.qd[1]),
            (2e-3, 2.0, -2.0, 2.5, 2.0)
        );
        assert_eq!((s.tau[0], s.tau[3]), (50.0, -100.0));
    }

    /// The default layout corrects nothing.
    #[test]
    fn the_default_layout_is_the_identity() {
        let c = ChannelCorrection::of(&ColumnMap::<6>::csv());
        assert!(c.is_identity());
        assert_eq!(c.values(&sample(4)), sample(4));
    }
}
