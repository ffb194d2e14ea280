//! One discrete filter run on `CH` channels at once (one per joint), its state on the stack.

use nalgebra::{SMatrix, SVector};

use crate::scalar::Scalar;
use crate::state_space::DiscreteStateSpace;

/// A processing block with `CH` input and output channels, stepped once per sample.
///
/// Implemented by [`FilterBank`] and by [`Series`](crate::series::Series) compositions of them.
pub trait ChannelFilter<T: Scalar, const CH: usize> {
    /// Consumes one sample per channel and returns one output sample per channel.
    fn step(&mut self, u: &SVector<T, CH>) -> SVector<T, CH>;
    /// The output [`step`](Self::step) would return for `u` now, without advancing the state.
    fn output(&self, u: &SVector<T, CH>) -> SVector<T, CH>;
    /// Returns to the zero state.
    fn reset(&mut self);
    /// Sets the state that a constant input `u` held forever would leave, so that the next
    /// outputs are the steady-state response to `u` (no start transient).
    ///
    /// # Errors
    /// [`NoSteadyState`] if a section has a pole at z = 1 (an integrator).
    fn reset_to_steady_state(&mut self, u: &SVector<T, CH>) -> Result<(), NoSteadyState>;
}

/// The filter has a pole at z = 1 (an integrator), so a constant input has no steady state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the filter has a pole at z = 1 (an integrator): a constant input has no steady state")]
pub struct NoSteadyState;

/// The same discrete filter of order `ORDER` applied independently to `CH` channels.
///
/// The design (A, B, C, D) is shared; the state is an `ORDER × CH` matrix on the stack, so
/// [`step`](ChannelFilter::step) allocates nothing and has no data-dependent branches.
///
/// # Examples
/// ```
/// use observer_core::{ChannelFilter, ContinuousStateSpace, Discretization, FilterBank};
/// use nalgebra::{Matrix1, SMatrix, SVector, Vector1};
/// // f(s) = K/(s+K), K = 2π·19.5 (Eq. 16 with α = β = K)
/// let k = 2.0 * core::f64::consts::PI * 19.5;
/// let ct = ContinuousStateSpace { a: Matrix1::new(-k), b: Vector1::new(1.0), c: SMatrix::<f64, 1, 1>::new(k), d: 0.0 };
/// let design = ct.discretize(1e-3, Discretization::ZeroOrderHold).unwrap();
/// let mut bank = FilterBank::<f64, 1, 6>::new(design);
/// let y = bank.step(&SVector::<f64, 6>::repeat(1.0));
/// assert_eq!(y[0], 0.0); // strictly proper: the first output does not see the first input
/// ```
#[derive(Clone, Copy, Debug)]
pub struct FilterBank<T: Scalar, const ORDER: usize, const CH: usize> {
    design: DiscreteStateSpace<T, ORDER>,
    steady_gain: Option<SVector<T, ORDER>>,
    x: SMatrix<T, ORDER, CH>,
}

impl<T: Scalar, const ORDER: usize, const CH: usize> FilterBank<T, ORDER, CH> {
    /// A bank in the zero state.
    pub fn new(design: DiscreteStateSpace<T, ORDER>) -> Self {
        Self {
            design,
            steady_gain: design.steady_state_gain(),
            x: SMatrix::zeros(),
        }
    }

    /// The discrete design the bank runs.
    pub fn design(&self) -> &DiscreteStateSpace<T, ORDER> {
        &self.design
    }

    /// The current state, one column per channel.
    pub fn state(&self) -> &SMatrix<T, ORDER, CH> {
        &self.x
    }

    /// Replaces the (discrete) state, one column per channel.
    pub fn set_state(&mut self, x: SMatrix<T, ORDER, CH>) {
        self.x = x;
    }

    /// Sets the state from the continuous filter's state `x` (one column per channel) at a
    /// sample whose input will be `u`, through the discretization's state map. A hold or
    /// bilinear filter started this way continues the continuous one exactly, with no
    /// artefact from its interpolation of the first input.
    pub fn set_continuous_state(&mut self, x: &SMatrix<T, ORDER, CH>, u: &SVector<T, CH>) {
        self.x = self.design.state_map * x - self.design.input_map * u.transpose();
    }
}

impl<T: Scalar, const ORDER: usize, const CH: usize> ChannelFilter<T, CH>
    for FilterBank<T, ORDER, CH>
{
    #[inline]
    fn output(&self, u: &SVector<T, CH>) -> SVector<T, CH> {
        (self.design.c * self.x).transpose() + u * self.design.d
    }

    #[inline]
    fn step(&mut self, u: &SVector<T, CH>) -> SVector<T, CH> {
        let y = self.output(u);
        self.x = self.design.a * self.x + self.design.b * u.transpose();
        y
    }

    fn reset(&mut self) {
        self.x = SMatrix::zeros();
    }

    fn reset_to_steady_state(&mut self, u: &SVector<T, CH>) -> Result<(), NoSteadyState> {
        let g = self.steady_gain.ok_or(NoSteadyState)?;
        self.x = g * u.transpose();
        Ok(())
    }
}
