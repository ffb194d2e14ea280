//! Estimates from the detector's levels and the arm's kinematics: what a contact must be to
//! be seen. The contact-force estimate of an episode comes here.

mod detectable;

pub use detectable::smallest_flange_force;
