//! `tauwatch identify-friction`: the paper's friction identification (Sect. 4.2, Eq. 37–41)
//! from constant-velocity sweeps of single joints.

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::Args as ClapArgs;
use robots::identify::friction::{
    fit_coulomb_viscous, fit_stribeck, friction_levels, prefer_stribeck, FrictionLevel,
    SweepOptions,
};
use tauwatch::log::LogReader;
use tauwatch::settings::{FrictionFile, FrictionModelKind, JointFrictionFit};

use super::args::{InputArgs, RobotArgs};
use super::error::{CliError, CliResult};
use super::output::check_output;
use super::output::{log_name, write_atomic};

/// Identify joint friction from sweep logs: Eq. 40 per constant-velocity level, then a
/// Coulomb + viscous fit (linear least squares) and the Stribeck model of Eq. 36
/// (Levenberg–Marquardt).
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    pub robot: RobotArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// The logs' layout: a TOML file with only an `[input]` section, as `calibrate --input`
    /// takes it (its `torque_gain` corrects a flipped or wrong constant before the fit).
    #[arg(long = "input", value_name = "input.toml")]
    pub layout: Option<PathBuf>,
    /// Sweep logs; each moves one joint through forward and backward passes at constant
    /// velocities (the swept joint is found from the logged motion).
    #[arg(required = true, value_name = "SWEEP")]
    pub sweeps: Vec<PathBuf>,
    /// Output file.
    #[arg(short, long, default_value = "friction.toml")]
    pub output: PathBuf,
}

/// Runs the command.
pub fn run(args: &Args) -> CliResult<()> {
    // Checked before any work: the output is never one of the sweeps, nor a device.
    check_output(
        &args.output,
        args.sweeps
            .iter()
            .map(|p| ("a sweep", p.as_path()))
            .chain(args.layout.iter().map(|p| ("--input", p.as_path()))),
    )?;
    // A bad URDF is an error even though Eq. 40 needs no model; its joint names read bags.
    let arm = args.robot.arm()?;
    let layout = args
        .layout
        .as_deref()
        .map(tauwatch::settings::read_input_file)
        .transpose()?;
    let mut map = args.input.column_map(layout.as_ref())?;
    if let Some(arm) = &arm {
        map.bag.joints.clone_from(&arm.joint_names);
    }
    let mut by_joint: BTreeMap<usize, (Vec<FrictionLevel>, Vec<String>)> = BTreeMap::new();
    for path in &args.sweeps {
        let mut cols: [Vec<f64>; 18] = Default::default();
        let mut reader = LogReader::<6>::open(path, &map)?;
        for s in reader.by_ref() {
            let s = s?;
            for i in 0..6 {
                cols[i].push(s.q[i]);
                cols[6 + i].push(s.qd[i]);
                cols[12 + i].push(s.tau[i]);
            }
        }
        if !reader.repairs().is_clean() {
            say!("{}: log repaired: {}", path.display(), reader.repairs());
        }
        let dt = reader.dt().unwrap_or(1e-3);
        // The swept joint moves the most; a sweep moves one joint.
        let range = |v: &Vec<f64>| {
            v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().cloned().fold(f64::INFINITY, f64::min)
        };
        let mut ranges: Vec<(usize, f64)> = (0..6).map(|i| (i, range(&cols[i]))).collect();
        ranges.sort_by(|a, b| b.1.total_cmp(&a.1));
        let (joint, r0) = ranges[0];
        if !(r0 > 1e-3) || ranges[1].1 > 0.2 * r0 {
            return Err(CliError(format!(
                "{}: a sweep moves one joint; joint {} moved {:.4} rad and joint {} {:.4} rad",
                path.display(),
                ranges[0].0 + 1,
                r0,
                ranges[1].0 + 1,
                ranges[1].1
            )));
        }
        let levels = friction_levels(
            &cols[joint],
            &cols[6 + joint],
            &cols[12 + joint],
            dt,
            &SweepOptions::default(),
        )?;
        if levels.is_empty() {
            return Err(CliError(format!(
                "{}: joint {} moves, but no pair of constant-velocity passes (forward and back at the same speed) was found",
                path.display(),
                joint + 1
            )));
        }
        let e = by_joint.entry(joint).or_default();
        e.0.extend(levels);
        e.1.push(log_name(path));
    }
    let mut file = FrictionFile { joint: Vec::new() };
    say!(
        "{:>5} {:>6} {:>10} {:>12} {:>9}   {:>8} {:>8} {:>8} {:>8} {:>9}   kept",
        "joint",
        "levels",
        "F_c N·m",
        "F_v N·m·s",
        "rms N·m",
        "λ1",
        "λ2",
        "λ3",
        "λ4",
        "rms N·m"
    );
    for (joint, (levels, logs)) in &by_joint {
        let lin = fit_coulomb_viscous(levels)?;
        let st = fit_stribeck(levels, &lin).ok();
        // A Stribeck fit with λ3 < 0 or λ4 ≤ 0 (or a runaway λ3) says the data has no low-speed
        // excess: it is reported as such, not as numbers.
        let physical = |s: &robots::identify::friction::StribeckFit| {
            s.converged
                && s.lambda3 >= 0.0
                && s.lambda4 > 0.0
                && s.lambda3 < 10.0 * lin.coulomb.abs().max(1.0)
        };
        let st = st.filter(physical);
        // The Stribeck model is kept only where its fit is physical and finite, so the file never
        // names a model it has no parameters for.
        let fitted = st.as_ref().filter(|s| {
            [s.lambda1, s.lambda2, s.lambda3, s.lambda4, s.rms_residual]
                .iter()
                .all(|v| v.is_finite())
        });
        let kind = if fitted.is_some_and(|s| prefer_stribeck(&lin, s)) {
            FrictionModelKind::Stribeck
        } else {
            FrictionModelKind::CoulombViscous
        };
        let model = match kind {
            FrictionModelKind::Stribeck => "stribeck",
            FrictionModelKind::CoulombViscous => "coulomb_viscous",
        };
        let (l, r) = match &st {
            Some(s) => ([s.lambda1, s.lambda2, s.lambda3, s.lambda4], s.rms_residual),
            None => ([f64::NAN; 4], f64::NAN),
        };
        let stribeck_cols = if st.is_some() {
            format!(
                "{:>8.4} {:>8.4} {:>8.4} {:>8.3} {:>9.4}",
                l[0], l[1], l[2], l[3], r
            )
        } else {
            format!("{:>45}", "no Stribeck effect (Eq. 36 fit unphysical)")
        };
        say!(
            "{:>5} {:>6} {:>10.4} {:>12.4} {:>9.4}   {stribeck_cols}   {model}",
            joint + 1,
            levels.len(),
            lin.coulomb,
            lin.viscous,
            lin.rms_residual,
        );
        file.joint.push(JointFrictionFit {
            joint: joint + 1,
            logs: logs.clone(),
            model: kind,
            coulomb: lin.coulomb,
            viscous: lin.viscous,
            rms_linear: lin.rms_residual,
            stribeck: fitted.map(|_| nalgebra::Vector4::from(l)),
            rms_stribeck: fitted.map(|s| s.rms_residual),
            levels: levels.len(),
        });
    }
    // Friction opposes the motion: a fit whose Coulomb and viscous parts both push with it is
    // a torque of the wrong sign (one of them alone below zero is a poor fit, which the
    // file's check below names).
    let flipped: Vec<String> = file
        .joint
        .iter()
        .filter(|j| j.coulomb < 0.0 && j.viscous <= 0.0)
        .map(|j| format!("joint {} (F_c = {:.3} N·m)", j.joint, j.coulomb))
        .collect();
    if !flipped.is_empty() {
        // In one line of at most 300 characters: more than three joints by number only.
        let flipped: Vec<String> = if flipped.len() > 3 {
            flipped
                .iter()
                .map(|j| j.split(" (").next().unwrap_or(j).to_string())
                .collect()
        } else {
            flipped
        };
        return Err(CliError(format!(
            "the friction identified pushes with the motion on {}: the torque's sign is flipped there; wrote nothing. Set them to -1 in [input] torque_gain of an input.toml (`tauwatch check` finds signs) and rerun with --input input.toml",
            flipped.join(", ")
        )));
    }
    // What is written must load as `calibrate --friction` will load it: checked before writing.
    file.validate(&args.output)?;
    let text = file
        .to_toml()
        .map_err(|e| CliError(format!("{}: {e}", args.output.display())))?;
    write_atomic(&args.output, text.as_bytes())?;
    FrictionFile::read(&args.output)?; // and the text parses back
    say!("wrote {}", args.output.display());
    Ok(())
}
