//! The `tauwatch` command-line program: a thin shell over the library. It parses the command
//! line, dispatches to one module per subcommand (`commands/`), and reports an error once, on
//! one line naming the file, line and column, with exit code 2.
//!
//! Exit codes: 0 success; 2 bad input (a log, a settings file, a URDF, an argument).

mod commands;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Sensorless collision detection and contact/collision distinction for robot arms
/// (Li, Ye, Wu 2019: convolution-filtering dynamic model, LPOB + BPOB observers).
#[derive(Parser, Debug)]
#[command(name = "tauwatch", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Identify joint friction from constant-velocity sweep logs (Sect. 4.2, Eq. 37–41).
    IdentifyFriction(commands::identify_friction::Args),
    /// Calibrate thresholds (and the model) on collision-free and labeled push logs.
    Calibrate(commands::calibrate::Args),
    /// Say what is wrong with the calibration logs (logger faults, the torque channel's gain,
    /// sign and delay, friction, the smallest detectable torque and force): calibrate's report
    /// without writing detector.toml.
    Check(commands::calibrate::Args),
    /// Replay logs through the detector and report episodes.
    Observe(commands::observe::Args),
    /// Reproduce the paper's experiments on a simulated arm, with a report folder.
    Simulate(commands::simulate::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match &cli.command {
        Command::IdentifyFriction(a) => commands::identify_friction::run(a),
        Command::Calibrate(a) => commands::calibrate::run(a),
        Command::Check(a) => commands::calibrate::run_as(a, commands::calibrate::Mode::Check),
        Command::Observe(a) => commands::observe::run(a),
        Command::Simulate(a) => commands::simulate::run(a),
    };
    match (result, commands::stdout::failure()) {
        (Ok(()), None) => ExitCode::SUCCESS,
        (Err(e), _) => {
            eprintln!("tauwatch: {e}");
            ExitCode::from(2)
        }
        (Ok(()), Some(e)) => {
            eprintln!("tauwatch: {e}");
            ExitCode::from(2)
        }
    }
}
