//! What the logs tell of the model: the inertial correction (a filtered least-squares fit of
//! the observer, linear in the parameters), friction from sweeps, the torque channel's gain,
//! fit and sensor response, what the fit leaves unknown of the torque at rest, and a centre
//! of mass its link cannot carry.

pub mod com_plausibility;
pub mod friction;
pub mod friction_columns;
pub mod gravity_spread;
pub mod inertial;
pub mod sensor_response;
pub mod torque_fit;
pub mod torque_gain;
pub mod unit_observers;
