//! The `tauwatch` command line: the parser and one module per subcommand, each a clap `Args`
//! struct and a `run` that calls the library's operation and prints its result. It is the
//! program's, not the library's: the library prints nothing, and the Python package calls the
//! same operations (`tauwatch::workflow::calibrate`) directly.
//!
//! Exit codes: 0 success; 2 bad input (a log, a settings file, a URDF, an argument); 3 a run
//! that went to its end but watched less than half of a log's samples ([`Completion`]).
// The subcommands' arguments are documented by their clap help; helpers are internal.
#![allow(missing_docs)]

/// `println!` that survives a closed standard output (see [`stdout`]).
macro_rules! say {
    () => {
        $crate::cli::stdout::write(format_args!(""), true)
    };
    ($($arg:tt)*) => {
        $crate::cli::stdout::write(format_args!($($arg)*), true)
    };
}

/// `print!` that survives a closed standard output (see [`stdout`]).
macro_rules! say_raw {
    ($($arg:tt)*) => {
        $crate::cli::stdout::write(format_args!($($arg)*), false)
    };
}

pub mod args;
pub mod calibrate;
pub mod check;
pub mod error;
pub mod identify_friction;
pub mod observe;
pub mod output;
pub mod simulate;
pub mod stdout;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Sensorless collision detection and contact/collision distinction for robot arms
/// (Li, Ye, Wu 2019: convolution-filtering dynamic model, LPOB + BPOB observers).
#[derive(Parser, Debug)]
#[command(name = "tauwatch", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Identify joint friction from constant-velocity sweep logs (Sect. 4.2, Eq. 37–41).
    IdentifyFriction(identify_friction::Args),
    /// Calibrate thresholds (and the model) on collision-free and labeled push logs.
    Calibrate(calibrate::Args),
    /// Say what is wrong with the calibration logs (logger faults, the torque channel's gain,
    /// sign and delay, friction, the smallest detectable torque and force): calibrate's report
    /// without writing detector.toml.
    Check(calibrate::Args),
    /// Replay logs through the detector and report episodes.
    Observe(observe::Args),
    /// Reproduce the paper's experiments on a simulated arm, with a report folder.
    Simulate(simulate::Args),
}

/// How a command that ran to its end went.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Completion {
    /// It did all it was asked.
    Done,
    /// It reported on every log, but watched less than half of some log's samples: the
    /// sentence says which, and how much (exit code 3).
    Unmonitored(String),
}

/// Runs a parsed command line.
///
/// # Errors
/// The command's one-line error (already naming the file, line and column).
pub fn run_parsed(cli: &Cli) -> error::CliResult<Completion> {
    let result = match &cli.command {
        Command::IdentifyFriction(a) => identify_friction::run(a).map(|()| Completion::Done),
        Command::Calibrate(a) => calibrate::run(a).map(|()| Completion::Done),
        Command::Check(a) => check::run(a).map(|()| Completion::Done),
        Command::Observe(a) => observe::run(a),
        Command::Simulate(a) => simulate::run(a).map(|()| Completion::Done),
    };
    result.and_then(|c| match stdout::failure() {
        Some(e) => Err(error::CliError(e)),
        None => Ok(c),
    })
}

/// The program: parses the process's arguments, runs the command, reports an error once on
/// standard error, and gives the exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run_parsed(&cli) {
        Ok(Completion::Done) => ExitCode::SUCCESS,
        Ok(Completion::Unmonitored(why)) => {
            eprintln!("tauwatch: {why}");
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("tauwatch: {e}");
            ExitCode::from(2)
        }
    }
}
