//! The paper's experiments (Sect. 5.3–5.5) as named, seeded simulations on the built-in UR5,
//! and a randomized evaluation suite, behind `tauwatch simulate`.
//!
//! Every run follows the same path a user's arm does: a simulated arm that differs from the
//! model (masses and centres of mass perturbed by `mismatch`), measured with noise, is first
//! run collision-free on the scenario's motion; the library calibrates the detector on that
//! log; then the run with the scenario's forces is replayed and scored against its truth.

mod catalogue;
mod friction;
mod friction_plot;
mod plant;
mod run;

pub use catalogue::{paper_scenarios, random_scenario, Force, Scenario};
pub use friction::{friction_experiment, FrictionExperiment, FrictionJoint};
pub use friction_plot::plot_friction;
pub use plant::{perturbed, SimSettings};
pub use robots::simulation::measurement::Noise;
pub use run::{
    run_scenario, run_scenario_into, simulate, Outcome, Run, ScenarioDetector, ScenarioError,
};
