//! Which link was hit and from which side (paper Eq. 32–33), the one implementation of both.
//!
//! A force on link i produces torque only at joints 1..=i, so scanning from the tip, link i is
//! the collided one when joint i carries the force and joint i+1 does not. Links are numbered
//! 1..=N as in the paper (link i moves with joint i). The direction is the sign of each carrying
//! joint's residual (the residual has the sign of τ_ext). [`detect`] applies the scan to one
//! residual sample; the supervisor's windowed isolator applies it to the peaks of an episode.

use nalgebra::SVector;

use super::options::IsolationOptions;
use crate::episode::EpisodeKind;
use crate::scalar::Scalar;

/// Eq. 32: the collided link (1-based), the most distal joint that carries the force, or
/// `None` if no joint does.
#[inline]
pub fn isolate<const N: usize>(carries: &[bool; N]) -> Option<usize> {
    (0..N).rev().find(|&i| carries[i]).map(|i| i + 1)
}

/// Eq. 33: the sign of `residual` on each carrying joint, 0 elsewhere.
#[inline]
pub fn directions<T: Scalar, const N: usize>(
    carries: &[bool; N],
    residual: &SVector<T, N>,
) -> [i8; N] {
    let mut direction = [0i8; N];
    for i in 0..N {
        if carries[i] {
            direction[i] = if residual[i] > T::zero() { 1 } else { -1 };
        }
    }
    direction
}

/// The outcome of comparing one residual sample with the thresholds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Detection<const N: usize> {
    /// |τ_cf,i| > N_i.
    pub exceeded: [bool; N],
    /// Eq. 33: the sign of τ_cf,i where it exceeds N_i, else 0.
    pub direction: [i8; N],
    /// The collided link, 1-based (Eq. 32), `None` if nothing exceeds.
    pub link: Option<usize>,
}

impl<const N: usize> Detection<N> {
    /// Does any joint exceed its threshold?
    pub fn any(&self) -> bool {
        self.link.is_some()
    }
}

/// Compares one residual sample with `thresholds` (N_i > 0): a joint carries the force when it
/// exceeds its threshold. NaN residuals never exceed.
#[inline]
pub fn detect<T: Scalar, const N: usize>(
    residual: &SVector<T, N>,
    thresholds: &SVector<T, N>,
) -> Detection<N> {
    let mut exceeded = [false; N];
    for i in 0..N {
        exceeded[i] = residual[i].abs() > thresholds[i];
    }
    Detection {
        exceeded,
        direction: directions(&exceeded, residual),
        link: isolate(&exceeded),
    }
}

/// Windowed isolation state of one episode.
#[derive(Clone, Copy, Debug)]
pub(super) struct Isolator<T: Scalar, const N: usize> {
    /// Largest |r_i| / N1_i seen per joint.
    score: SVector<T, N>,
    /// Signed LPOB value per joint at its largest magnitude.
    peak: SVector<T, N>,
    /// Largest max_i |r_i| in the window, for the end-of-rise test.
    norm_peak: T,
    pub(super) frozen: bool,
}

impl<T: Scalar, const N: usize> Isolator<T, N> {
    pub(super) fn new() -> Self {
        Self {
            score: SVector::zeros(),
            peak: SVector::zeros(),
            norm_peak: T::zero(),
            frozen: false,
        }
    }

    pub(super) fn update(&mut self, lpob: &SVector<T, N>, n1: &SVector<T, N>) {
        if self.frozen {
            return;
        }
        let mut norm = T::zero();
        for i in 0..N {
            let a = lpob[i].abs();
            if a / n1[i] > self.score[i] {
                self.score[i] = a / n1[i];
            }
            if a > self.peak[i].abs() {
                self.peak[i] = lpob[i];
            }
            if a > norm {
                norm = a;
            }
        }
        if norm > self.norm_peak {
            self.norm_peak = norm;
        }
    }

    /// Has the LPOB fallen to half its window peak (the rise is over)?
    pub(super) fn past_peak(&self, lpob: &SVector<T, N>) -> bool {
        let norm = lpob.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        norm < self.norm_peak * T::of_f64(0.5)
    }

    /// Eq. 32 from the tip over the window; Eq. 33 signs of the carrying joints.
    pub(super) fn decide(
        &self,
        o: &IsolationOptions<T>,
        kind: EpisodeKind,
    ) -> (Option<usize>, [i8; N]) {
        let largest = self.peak.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        let relative = match kind {
            EpisodeKind::Contact => o.relative,
            EpisodeKind::Collision => o.collision_relative,
        };
        let mut carries = [false; N];
        for i in 0..N {
            let p = self.peak[i].abs();
            carries[i] = self.score[i] > o.margin && p >= relative * largest && p >= o.min_torque;
        }
        let direction = directions(&carries, &self.peak);
        let mut link = isolate(&carries);
        if link.is_none() {
            // Nothing reached the isolation margin (an impact seen first in the impact band):
            // the joint with the largest score.
            let mut best = T::zero();
            for i in 0..N {
                if self.score[i] > best {
                    best = self.score[i];
                    link = Some(i + 1);
                }
            }
        }
        (link, direction)
    }
}

#[cfg(test)]
mod tests {
    use super::isolate;

    #[test]
    fn scans_from_the_tip() {
        assert_eq!(isolate(&[false; 6]), None);
        // A force on link 3 shows on joints 1–3 (joint 1 may stay below its threshold).
        assert_eq!(isolate(&[false, true, true, false, false, false]), Some(3));
        assert_eq!(isolate(&[true, false, false, false, false, false]), Some(1));
        assert_eq!(isolate(&[true, true, true, true, true, true]), Some(6));
    }
}
