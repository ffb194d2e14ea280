//! Series composition of channel filters: a pair of designs with a pair of states.

use nalgebra::SVector;

use crate::filter_bank::ChannelFilter;
use crate::filter_bank::NoSteadyState;
use crate::scalar::Scalar;

/// `first` followed by `second`: the output of `first` is the input of `second`.
///
/// Composition lives in this wrapper rather than in a product transfer function, since stable
/// Rust cannot name the order `N1 + N2` generically. With Tustin discretization the series of two
/// discretized sections equals the discretized product exactly (the bilinear map is a
/// substitution); with a hold method it does so only as dt → 0.
#[derive(Clone, Copy, Debug)]
pub struct Series<A, B> {
    /// The section the input enters.
    pub first: A,
    /// The section whose output is returned.
    pub second: B,
}

impl<A, B> Series<A, B> {
    /// `first` then `second`.
    pub fn new(first: A, second: B) -> Self {
        Self { first, second }
    }
}

impl<T: Scalar, const CH: usize, A: ChannelFilter<T, CH>, B: ChannelFilter<T, CH>>
    ChannelFilter<T, CH> for Series<A, B>
{
    #[inline]
    fn step(&mut self, u: &SVector<T, CH>) -> SVector<T, CH> {
        let mid = self.first.step(u);
        self.second.step(&mid)
    }

    fn output(&self, u: &SVector<T, CH>) -> SVector<T, CH> {
        self.second.output(&self.first.output(u))
    }

    fn reset(&mut self) {
        self.first.reset();
        self.second.reset();
    }

    fn reset_to_steady_state(&mut self, u: &SVector<T, CH>) -> Result<(), NoSteadyState> {
        // The steady output of `first` to a constant input is constant: its DC gain times u.
        self.first.reset_to_steady_state(u)?;
        let mid = self.first.output(u);
        self.second.reset_to_steady_state(&mid)
    }
}
