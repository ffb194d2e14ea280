//! Velocities for logs without q̇: the least-squares slope of q over a centered window of
//! ±[`SLOPE_HALF_WIDTH`] s (at least one row each side); near a segment's ends, where one side
//! is short, a least-squares quadratic over as many rows of the segment, differentiated at the
//! row (a slope across a gap would not be a velocity).
//!
//! # Why not the central difference
//! The observer takes the velocity into the momentum P = M(q)q̇, and the LPOB passes P through
//! f(0⁺) = K ≈ 122 s⁻¹ at once: an encoder's noise of σ_q becomes σ_q/(√2·dt) of velocity noise
//! in a central difference (7 mrad/s from 10 µrad at 1 kHz), and ≈ K·M·that in the residual,
//! several N·m on a UR5's shoulder; it also flips the friction's sign at rest. On the vendored
//! friction session that made the whole log one collision (issue 37, finding 3). The slope
//! over 2m + 1 rows has the noise gain √(3/(m(m + 1)(2m + 1)))/dt: at m = 10 (1 kHz) 20 times
//! less than the central difference's 1/(√2·dt). It is exact for a motion whose q is a
//! quadratic over the window, and its error on a smooth motion is q⃛·(m·dt)²/6 (for a UR5's
//! quintic moves, well under 1 mrad/s). The price is latency: a sample is given once the row
//! `SLOPE_HALF_WIDTH` after it is read.

use std::collections::VecDeque;

use super::error::LogError;
use super::ordered::Ordered;
use super::raw::Raw;
use super::repairs::Repairs;
use super::rows::Rows;
use super::timeline::Timeline;
use super::Sample;

/// The half-width of the window a velocity is fitted over, s: 10 ms, so that the window (about
/// 20 ms) passes the motion up to the observer's band (the LPOB's 19.5 Hz) and keeps the
/// encoder's noise out of it.
pub const SLOPE_HALF_WIDTH: f64 = 0.01;

/// The adapter from rows to samples: the rows of the current segment around the one being
/// returned.
pub(super) struct Velocities<const N: usize> {
    /// Rows read and not yet dropped: those before the next to return (up to the half-width)
    /// and those after it (the look-ahead).
    window: VecDeque<Raw<N>>,
    /// Index in `window` of the next row to return.
    next: usize,
    /// Rows each side (m), set from the first two rows' period.
    half: Option<usize>,
    /// The rows have ended.
    done: bool,
}

impl<const N: usize> Velocities<N> {
    pub(super) fn new() -> Self {
        Self {
            window: VecDeque::new(),
            next: 0,
            half: None,
            done: false,
        }
    }

    /// The next sample and the byte offset of its row, `None` at the end.
    pub(super) fn next(
        &mut self,
        timeline: &mut Timeline<N>,
        ordered: &mut Ordered<N>,
        rows: &mut Rows<N>,
        repairs: &mut Repairs,
    ) -> Result<Option<(Sample<N>, u64)>, LogError> {
        // Read ahead until the row to return has m rows after it in its segment (or the
        // segment or the log ends there).
        loop {
            let half = self.half.unwrap_or(1);
            let after = self.window.len().saturating_sub(self.next + 1);
            let segment_ends = self
                .window
                .iter()
                .skip(self.next + 1)
                .any(|r| r.segment_start);
            if self.done || segment_ends || (self.window.len() > self.next && after >= half) {
                break;
            }
            match timeline.next(ordered, rows, repairs)? {
                Some(r) => {
                    if r.qd.is_some() && self.window.len() == self.next {
                        // A row with its own velocity needs no window.
                        self.window.push_back(r);
                        break;
                    }
                    self.window.push_back(r);
                    if self.half.is_none() && self.window.len() >= 2 {
                        let dt = self.window[1].t - self.window[0].t;
                        self.half = Some(if dt > 0.0 && dt.is_finite() {
                            ((SLOPE_HALF_WIDTH / dt).round() as usize).max(1)
                        } else {
                            1
                        });
                    }
                }
                None => self.done = true,
            }
        }
        let Some(cur) = self.window.get(self.next).copied() else {
            return Ok(None);
        };
        let qd = match cur.qd {
            Some(qd) => qd,
            None => self.slope(),
        };
        self.next += 1;
        // Keep 2m rows before the next one to return (the window of a segment's last rows
        // lies before them), none from before its segment.
        let half = self.half.unwrap_or(1);
        let start_here = self.window.get(self.next).is_some_and(|r| r.segment_start);
        let keep = if start_here { 0 } else { 2 * half };
        while self.next > keep {
            self.window.pop_front();
            self.next -= 1;
        }
        Ok(Some((
            Sample {
                t: cur.t,
                q: cur.q,
                qd,
                tau: cur.tau,
            },
            cur.offset,
        )))
    }

    /// The velocity at the current row from the rows of its segment nearest it: the 2m + 1
    /// rows centered on it where the segment has them each side (the least-squares slope,
    /// which has no delay), else the 2m + 1 rows nearest it within the segment (fewer in a
    /// shorter segment) through a least-squares quadratic, whose derivative at the row carries
    /// no lag from the window's lying to one side; a line through two rows, and zero for one.
    fn slope(&self) -> nalgebra::SVector<f64, N> {
        let c = self.next;
        let half = self.half.unwrap_or(1);
        // Rows of the same segment before (back to its first row) and after (up to the next
        // segment's first row).
        let mut before = 0;
        if !self.window[c].segment_start {
            while before < 2 * half && before < c {
                before += 1;
                if self.window[c - before].segment_start {
                    break;
                }
            }
        }
        let mut after = 0;
        while after < half
            && c + after + 1 < self.window.len()
            && !self.window[c + after + 1].segment_start
        {
            after += 1;
        }
        let centered = before >= half && after >= half;
        let (lo, hi) = if centered {
            (c - half, c + half)
        } else {
            let total = (before + after).min(2 * half);
            let a = after.min(total);
            (c - (total - a), c + a)
        };
        if hi == lo {
            return nalgebra::SVector::zeros();
        }
        let t_c = self.window[c].t;
        let q_c = self.window[c].q;
        let rows = self.window.range(lo..=hi);
        if centered || hi - lo == 1 {
            let n = (hi - lo + 1) as f64;
            let t_mean = rows.clone().map(|r| r.t - t_c).sum::<f64>() / n;
            let q_mean = rows
                .clone()
                .map(|r| r.q - q_c)
                .sum::<nalgebra::SVector<f64, N>>()
                / n;
            let (mut stt, mut stq) = (0.0, nalgebra::SVector::<f64, N>::zeros());
            for r in rows {
                let u = r.t - t_c - t_mean;
                stt += u * u;
                stq += (r.q - q_c - q_mean) * u;
            }
            return if stt > 0.0 {
                stq / stt
            } else {
                nalgebra::SVector::zeros()
            };
        }
        // q ≈ a + b·u + c·u², u = t − t_c: the normal equations, the same for every joint.
        let mut m = nalgebra::Matrix3::<f64>::zeros();
        let mut rhs = nalgebra::SMatrix::<f64, 3, N>::zeros();
        for r in rows {
            let u = r.t - t_c;
            let basis = nalgebra::Vector3::new(1.0, u, u * u);
            m += basis * basis.transpose();
            rhs += basis * (r.q - q_c).transpose();
        }
        match m.try_inverse() {
            Some(inv) => (inv * rhs).row(1).transpose(),
            None => nalgebra::SVector::zeros(),
        }
    }
}
