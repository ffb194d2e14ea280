//! `tauwatch check`: the calibration's report on the logs, without writing a detector.

use super::calibrate::Args;
use super::error::{CliError, CliResult};

/// Runs the command: calibrates as `calibrate` does and prints the report.
pub fn run(args: &Args) -> CliResult<()> {
    if let Some(o) = &args.output {
        return Err(CliError(format!(
            "-o {}: check writes no file (it reports on the logs); -o applies to calibrate",
            o.display()
        )));
    }
    for finding in &args.calibrate()?.report.findings {
        say!("{finding}");
    }
    Ok(())
}
