//! Velocities for logs without q̇: central differences with one row of look-ahead,
//! q̇_k = (q_{k+1} − q_{k−1})/(t_{k+1} − t_{k−1}), one-sided at the ends of the log and of
//! every segment (a difference across a gap would not be a velocity).

use nalgebra::SVector;

use super::error::LogError;
use super::faults::LogFaults;
use super::ordered::Ordered;
use super::rows::{Raw, Rows};
use super::timeline::Timeline;
use super::Sample;

/// The adapter from rows to samples: the rows before and at the sample being returned.
pub(super) struct Velocities<const N: usize> {
    prev: Option<Raw<N>>,
    cur: Option<Raw<N>>,
}

impl<const N: usize> Velocities<N> {
    pub(super) fn new() -> Self {
        Self {
            prev: None,
            cur: None,
        }
    }

    /// The next sample and the byte offset of its row, `None` at the end.
    pub(super) fn next(
        &mut self,
        timeline: &mut Timeline<N>,
        ordered: &mut Ordered<N>,
        rows: &mut Rows<N>,
        faults: &mut LogFaults,
    ) -> Result<Option<(Sample<N>, u64)>, LogError> {
        if self.cur.is_none() && self.prev.is_none() {
            // First call: fill the look-ahead.
            self.cur = timeline.next(ordered, rows, faults)?;
        }
        let Some(cur) = self.cur else {
            return Ok(None);
        };
        let next = timeline.next(ordered, rows, faults)?;
        let before = self.prev.filter(|_| !cur.segment_start);
        let after = next.filter(|n| !n.segment_start);
        let qd = match cur.qd {
            Some(qd) => qd,
            None => match (&before, &after) {
                (Some(p), Some(n)) => (n.q - p.q) / (n.t - p.t),
                (None, Some(n)) => (n.q - cur.q) / (n.t - cur.t),
                (Some(p), None) => (cur.q - p.q) / (cur.t - p.t),
                (None, None) => SVector::zeros(),
            },
        };
        self.prev = Some(cur);
        self.cur = next;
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
}
