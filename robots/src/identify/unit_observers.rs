//! The unit observers of a fit: one residual filter per column, discretized as the monitor's
//! and started in the steady state, so that a column is exactly what the observer makes of a
//! unit parameter.

use observer_core::{
    ConfigError, ConvolutionFilter, Discretization, ObserverStart, ResidualFilter,
};

/// `count` observers of the filter discretized as the monitor's (model terms by `method`, the
/// torque held), started in the steady state: the units of a fit.
///
/// # Errors
/// [`ConfigError`] for an unstable filter or a bad period.
pub fn unit_observers<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize>(
    filter: F,
    dt: f64,
    method: Discretization<f64>,
    count: usize,
) -> Result<Vec<ResidualFilter<f64, F, O, N>>, ConfigError> {
    (0..count)
        .map(|_| {
            ResidualFilter::new(
                filter,
                dt,
                method,
                Discretization::ZeroOrderHold,
                ObserverStart::SteadyState,
            )
        })
        .collect()
}
