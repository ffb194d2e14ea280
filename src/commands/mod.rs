//! One module per subcommand, each a clap `Args` struct and a `run`.

/// `println!` that survives a closed standard output (see [`stdout`]).
macro_rules! say {
    () => {
        $crate::commands::stdout::write(format_args!(""), true)
    };
    ($($arg:tt)*) => {
        $crate::commands::stdout::write(format_args!($($arg)*), true)
    };
}

/// `print!` that survives a closed standard output (see [`stdout`]).
macro_rules! say_raw {
    ($($arg:tt)*) => {
        $crate::commands::stdout::write(format_args!($($arg)*), false)
    };
}

pub mod args;
pub mod calibrate;
pub mod error;
pub mod identify_friction;
pub mod observe;
pub mod output;
pub mod simulate;
pub mod stdout;
