//! One module per subcommand, each a clap `Args` struct and a `run`.

pub mod calibrate;
pub mod common;
pub mod identify_friction;
pub mod observe;
pub mod simulate;
