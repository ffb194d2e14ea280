//! One row as a reader extracts it, before the sample is made of it: the time, the joints'
//! values, where it was found and what it says of the log's order.

use nalgebra::SVector;

/// The raw row values the reader extracts: t, q, q̇ (if logged), effort.
#[derive(Clone, Copy)]
pub(super) struct Raw<const N: usize> {
    pub(super) t: f64,
    pub(super) q: SVector<f64, N>,
    pub(super) qd: Option<SVector<f64, N>>,
    pub(super) tau: SVector<f64, N>,
    /// Byte offset (in the decompressed stream) where the reader started looking for this row:
    /// its line is worked out only when an error needs it (`source::line_at`).
    pub(super) offset: u64,
    /// The first row after a gap that ends a segment.
    pub(super) segment_start: bool,
    /// The row was written ahead of rows older than it (counted once as reordered).
    pub(super) early: bool,
}
