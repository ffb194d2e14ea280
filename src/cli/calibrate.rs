//! `tauwatch calibrate`: the library's calibration ([`tauwatch::workflow::calibrate`]) over the
//! user's logs, its report printed and its detector written as `detector.toml` for `observe`.

use std::path::PathBuf;

use clap::Args as ClapArgs;

use tauwatch::settings::{DetectorFile, IdentificationOptions, RobotSection};
use tauwatch::workflow::{
    calibrate, CalibrationInputs, CalibrationOutcome, MAX_CALIBRATION_SAMPLES,
};

use super::args::{InputArgs, RobotArgs};
use super::error::{CliError, CliResult};
use super::output::{check_output, write_atomic};

/// Calibrate the detector on collision-free logs (and labeled push logs): correct the model's
/// inertial parameters, set every threshold by the documented rule, write detector.toml.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    pub robot: RobotArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// The logs' layout: a TOML file with only an `[input]` section (a controller's own text
    /// log: columns by number, units, joint directions, motor model), as in detector.toml;
    /// the flags above override it, and detector.toml carries it on to `observe`.
    #[arg(long = "input", value_name = "input.toml")]
    pub layout: Option<PathBuf>,
    /// Collision-free logs.
    #[arg(long, required = true, num_args = 1.., value_name = "LOG")]
    pub free: Vec<PathBuf>,
    /// Logs with intentional pushes, each followed by its labels file (--labels).
    #[arg(long, value_name = "LOG", requires = "labels")]
    pub push: Vec<PathBuf>,
    /// Labels (`push,kind,link,t_start,t_end`) of each --push log, in the same order.
    #[arg(long, value_name = "LABELS.csv")]
    pub labels: Vec<PathBuf>,
    /// Friction model from `tauwatch identify-friction` (sweeps). Without it, each joint's
    /// Coulomb and viscous friction is identified from the collision-free logs' ordinary
    /// motion, jointly with the model correction.
    #[arg(long, value_name = "friction.toml")]
    pub friction: Option<PathBuf>,
    #[command(flatten)]
    pub options: IdentificationOptions,
    /// The most samples read over all the logs: calibrate keeps them in memory, about 480
    /// bytes a sample at its peak with the envelope fit's (the default is about 1.9 GB).
    #[arg(long, default_value_t = MAX_CALIBRATION_SAMPLES, value_name = "N")]
    pub max_samples: usize,
    /// Output file (`calibrate` only: `check` writes nothing; detector.toml by default).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

impl Args {
    /// The file `calibrate` writes.
    pub fn output(&self) -> PathBuf {
        self.output
            .clone()
            .unwrap_or_else(|| PathBuf::from("detector.toml"))
    }

    /// Reads what the flags name and runs the calibration on it.
    pub fn calibrate(&self) -> CliResult<CalibrationOutcome> {
        if !self.robot.given() {
            return Err(CliError(
                "calibrate needs --robot ur5|ur10|puma560 or --urdf FILE".into(),
            ));
        }
        let arm = (self.robot.arm()?)
            .ok_or_else(|| CliError("calibrate needs --robot or --urdf".into()))?;
        let layout = (self.layout.as_deref())
            .map(tauwatch::settings::read_input_file)
            .transpose()?;
        self.input.column_map(layout.as_ref())?; // the flags' own checks, named by flag
        let robot = RobotSection {
            builtin: self.robot.robot,
            urdf: (self.robot.urdf.as_ref())
                .map(|u| std::fs::canonicalize(u).unwrap_or_else(|_| u.clone())),
            identity: Some(arm.identity()),
        };
        let mut inputs = CalibrationInputs::read(
            arm,
            robot,
            self.input.section(layout.as_ref()),
            &self.free,
            &self.push,
            &self.labels,
            self.friction.as_deref(),
            self.max_samples,
        )?;
        inputs.destination = self.output();
        Ok(calibrate(&inputs, &self.options)?)
    }

    /// Every file the flags read, with its flag.
    pub fn inputs(&self) -> Vec<(&'static str, &std::path::Path)> {
        let mut all = Vec::new();
        for (flag, paths) in [
            ("--free", &self.free),
            ("--push", &self.push),
            ("--labels", &self.labels),
        ] {
            all.extend(paths.iter().map(|p| (flag, p.as_path())));
        }
        all.extend(self.friction.iter().map(|p| ("--friction", p.as_path())));
        all.extend(self.layout.iter().map(|p| ("--input", p.as_path())));
        all.extend(self.robot.urdf.iter().map(|p| ("--urdf", p.as_path())));
        all
    }
}

/// Runs the command: calibrates, writes the detector, prints the report.
pub fn run(args: &Args) -> CliResult<()> {
    let output = args.output();
    // Checked before any work: the output is never one of the inputs, nor a device.
    if args.robot.given() {
        check_output(&output, args.inputs())?;
    }
    let outcome = args.calibrate()?;
    let text =
        (outcome.file.to_toml()).map_err(|e| CliError(format!("{}: {e}", output.display())))?;
    write_atomic(&output, text.as_bytes())?;
    DetectorFile::read(&output)?; // and the text parses back as observe will read it
    for finding in &outcome.report.findings {
        say!("{finding}");
    }
    say!("wrote {}", output.display());
    Ok(())
}
