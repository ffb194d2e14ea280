//! `tauwatch simulate`: the paper's experiments (Sect. 5.3–5.5) on a simulated arm that differs
//! from its model, calibrated and replayed as a user would, with a report folder; `--suite N`
//! adds a seeded randomized evaluation.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args as ClapArgs;
use observer_core::EpisodeKind;
use tauwatch::report::{EventsFile, PlotFile, ResidualCsv};
use tauwatch::scenarios::{
    paper_scenarios, random_scenario, run_scenario, run_scenario_into, Noise, Scenario, SimSettings,
};
use tauwatch::scoring::{delay_cell, Score, TABLE_HEADER};

use tauwatch::settings::BuiltinArm;

use super::args::RobotArgs;
use super::error::{CliError, CliResult};
use super::output::{write_atomic, write_png_atomic};

/// Reproduce the paper's experiments on a simulated arm (with noise and model mismatch) and
/// write a report folder: CSV traces, events JSON and PNG plots per scenario.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The arm: `--robot ur5|ur10|puma560` or `--urdf FILE` (default: the UR5). The scenarios'
    /// poses and gains are the paper's UR5 experiments; other arms run the same joint motions.
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Scenarios to run (default: all); `--list` shows them.
    #[arg(long, value_name = "NAME")]
    pub scenario: Vec<String>,
    /// List the scenarios and exit.
    #[arg(long)]
    pub list: bool,
    /// Also run N seeded randomized runs (a third collision-free, a third pushes, a third
    /// impacts) and report delay percentiles, accuracies and false alarms per hour.
    #[arg(long, value_name = "N")]
    pub suite: Option<usize>,
    /// Torque noise σ, N·m.
    #[arg(long, default_value_t = 0.1)]
    pub noise: f64,
    /// Relative mass and centre-of-mass error of the simulated arm.
    #[arg(long, default_value_t = 0.05)]
    pub mismatch: f64,
    /// Coulomb friction of the simulated heavy joints, N·m (the observer knows it to 10 %).
    #[arg(long, default_value_t = 0.0)]
    pub friction: f64,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Report folder.
    #[arg(long, default_value = "tauwatch-report")]
    pub out: PathBuf,
}

fn settings(args: &Args, seed: u64) -> CliResult<SimSettings> {
    for (name, v, max) in [
        ("--noise", args.noise, 10.0),
        ("--mismatch", args.mismatch, 0.5),
        ("--friction", args.friction, 20.0),
    ] {
        if !(v >= 0.0 && v <= max) {
            return Err(CliError(format!(
                "{name} {v}: expected a value in [0, {max}]"
            )));
        }
    }
    Ok(SimSettings {
        tau_noise: args.noise,
        mismatch: args.mismatch,
        friction: args.friction,
        seed,
        ..SimSettings::default()
    })
}

/// Runs a scenario, its test run's traces going to `<name>.csv` and the plot as it is replayed,
/// then writes its events and plot.
fn run_and_report(
    dir: &Path,
    model: &robots::SerialChain<f64, 6>,
    sc: &Scenario,
    s: &SimSettings,
) -> CliResult<tauwatch::scenarios::Outcome> {
    let csv = ResidualCsv::create(&dir.join(format!("{}.csv", sc.name)), true)?;
    let events = EventsFile::new(dir.join(format!("{}.events.json", sc.name)), None);
    let plot = PlotFile::new(dir, sc.name.clone());
    run_scenario_into(model, sc, s, &mut (csv, events, plot))
        .map_err(|e| CliError(format!("{}: {e}", sc.name)))
}

/// The friction experiment's CSV (Eq. 40 levels, Fig. 6 traces) and plot.
fn friction_report(dir: &Path, f: &tauwatch::scenarios::FrictionExperiment) -> CliResult<()> {
    let mut csv = String::from("joint,velocity,friction,forward_samples,backward_samples\n");
    for j in &f.joints {
        for l in &j.linear.levels {
            let _ = writeln!(
                csv,
                "{},{},{},{},{}",
                j.joint, l.velocity, l.friction, l.samples.0, l.samples.1
            );
        }
    }
    write_atomic(&dir.join("friction-levels.csv"), csv.as_bytes())?;
    let mut csv = String::from(
        "t,lpob2_uncompensated,lpob3_uncompensated,lpob2_linear,lpob3_linear,lpob2_kept,lpob3_kept\n",
    );
    for (t, c) in &f.fig6 {
        let _ = writeln!(
            csv,
            "{t},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}",
            c[0][0], c[0][1], c[1][0], c[1][1], c[2][0], c[2][1]
        );
    }
    write_atomic(&dir.join("friction-fig6.csv"), csv.as_bytes())?;
    write_png_atomic(dir, "friction", |p| {
        tauwatch::scenarios::plot_friction(p, f)
    })
    .map_err(|e| CliError(format!("friction: {e}")))?;
    Ok(())
}

/// Runs the command.
pub fn run(args: &Args) -> CliResult<()> {
    if let Some(n) = args.suite.filter(|n| *n > MAX_SUITE) {
        return Err(CliError(format!(
            "--suite {n}: at most {MAX_SUITE} runs (about 9 hours on 2 cores)"
        )));
    }
    let all = paper_scenarios();
    const FRICTION: &str = "friction";
    if args.list {
        say!(
            "{FRICTION:<26} Sect. 5.2, Fig. 4–6, Table 1: sweeps of joints 2–3 with the paper's friction, Eq. 40, linear and Eq. 36 fits; LPOB with and without compensation"
        );
        for s in &all {
            say!("{:<26} {}", s.name, s.description);
        }
        return Ok(());
    }
    let with_friction = args.scenario.is_empty() || args.scenario.iter().any(|n| n == FRICTION);
    let chosen: Vec<&Scenario> = if args.scenario.is_empty() {
        all.iter().collect()
    } else {
        let mut v = Vec::new();
        for name in args.scenario.iter().filter(|n| *n != FRICTION) {
            let s = all.iter().find(|s| &s.name == name).ok_or_else(|| {
                CliError(format!(
                    "--scenario {name}: unknown; expected one of {}",
                    all.iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?;
            v.push(s);
        }
        v
    };
    let model = args.robot.model()?.unwrap_or(BuiltinArm::Ur5.model());
    let arm = match (&args.robot.robot, &args.robot.urdf) {
        (Some(r), _) => r.name().to_string(),
        (None, Some(u)) => u.display().to_string(),
        (None, None) => BuiltinArm::Ur5.name().to_string(),
    };
    // Every flag is checked before the folder is made.
    let s = settings(args, args.seed)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError(format!("{}: {e}", args.out.display())))?;
    say!(
        "{} on a simulated arm: torque noise {} N·m, mass/COM mismatch {} %, joint friction {} N·m; seed {}\n",
        arm,
        s.tau_noise,
        100.0 * s.mismatch,
        s.friction,
        s.seed
    );
    if with_friction {
        let f = tauwatch::scenarios::friction_experiment(&model, &s)
            .map_err(|e| CliError(format!("friction: {e}")))?;
        say!("friction (Sect. 5.2): joints 2–3 of the simulated arm carry the paper's Table 1 friction (Eq. 36)");
        say!("| joint | true λ1, λ2, λ3, λ4 | Eq. 40 levels | Coulomb + viscous fit (rms) | Eq. 36 fit λ1..λ4 (rms) |");
        say!("| --- | --- | --- | --- | --- |");
        for j in &f.joints {
            let st = match &j.stribeck {
                Some(x) => format!(
                    "{:.3}, {:.3}, {:.3}, {:.1} ({:.4} N·m)",
                    x.lambda1, x.lambda2, x.lambda3, x.lambda4, x.rms_residual
                ),
                None => "did not converge".into(),
            };
            say!(
                "| {} | {:.3}, {:.3}, {:.3}, {:.1} | {} | F_c {:.3} N·m, F_v {:.3} N·m·s/rad ({:.4} N·m) | {st} |",
                j.joint,
                j.truth[0],
                j.truth[1],
                j.truth[2],
                j.truth[3],
                j.linear.levels.len(),
                j.linear.coulomb,
                j.linear.viscous,
                j.linear.rms_residual
            );
        }
        say!(
            "LPOB peak of the moving joints 2–3 on a collision-free motion (Fig. 6): {:.2} N·m without friction compensation, {:.2} N·m compensating Coulomb + viscous, {:.2} N·m compensating the kept (Eq. 36) model\n",
            f.residual_uncompensated, f.residual_linear, f.residual_compensated
        );
        friction_report(&args.out, &f)?;
    }
    say!("{TABLE_HEADER}");
    let mut total = Score::default();
    for sc in &chosen {
        let o = run_and_report(&args.out, &model, sc, &s)?;
        say!("{}", o.score.row(&sc.name));
        for p in &o.score.problems {
            eprintln!("  {p}");
        }
        total.merge(&o.score);
    }
    say!("{}", total.row("all scenarios"));
    if let Some(n) = args.suite {
        suite(args, &model, n)?;
    }
    say!("\nreport: {}", args.out.display());
    Ok(())
}

/// Most runs of `--suite` (each is drawn before any runs, so the count bounds the memory).
const MAX_SUITE: usize = 100_000;

fn suite(args: &Args, model: &robots::SerialChain<f64, 6>, n: usize) -> CliResult<()> {
    let mut rng = Noise::new(args.seed ^ 0x5eed);
    let mut total = Score::default();
    let mut free_seconds = 0.0;
    let mut free_alarms = 0;
    let mut skipped = 0;
    let mut impacts = 0;
    let mut impacts_found = 0;
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        indicatif::ProgressBar::new(n as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    // Draw every scenario first (one generator, so a seed gives the same suite), then run them
    // in parallel (rayon).
    let drawn: Vec<Scenario> = (0..n).map(|i| random_scenario(i, &mut rng)).collect();
    use rayon::prelude::*;
    let outcomes: Vec<CliResult<tauwatch::scenarios::Outcome>> = drawn
        .par_iter()
        .enumerate()
        .map(|(i, sc)| {
            let s = settings(args, args.seed.wrapping_add(1000 + i as u64))?;
            let o = run_scenario(model, sc, &s).map_err(|e| CliError(format!("{}: {e}", sc.name)));
            bar.inc(1);
            o
        })
        .collect();
    for (sc, o) in drawn.iter().zip(outcomes) {
        let o = o?;
        // As in the sessions: a force whose torque stays below 3 N·m on every joint (its line
        // passes near the axes) is not an event a detector can be asked to see.
        if o.run
            .truth
            .iter()
            .any(|t| t.peak_tau.iter().cloned().fold(0.0, f64::max) < 3.0)
        {
            skipped += 1;
            continue;
        }
        for t in &o.run.truth {
            if t.kind == EpisodeKind::Collision {
                impacts += 1;
            }
        }
        impacts_found += o.score.collisions_found;
        if sc.forces.is_empty() {
            free_seconds += 2.0 * sc.seconds;
            free_alarms += o.score.false_alarms;
        } else {
            free_seconds += sc.seconds; // the collision-free twin
        }
        total.merge(&o.score);
    }
    bar.finish_and_clear();
    say!("\nsuite: {n} seeded runs ({skipped} redrawn-out: < 3 N·m on every joint)");
    say!("| impacts detected | delay p50 / p90 / max (ms) | distinction | isolation | false alarms | collision-free motion |");
    say!("| --- | --- | --- | --- | --- | --- |");
    say!(
        "| {impacts_found}/{impacts} | {} / {} / {} | {}/{} ({:.1} %) | {}/{} ({:.1} %) | {} ({:.1} per hour; {free_alarms} in collision-free runs) | {:.2} h |",
        delay_cell(total.delay_percentile_ms(50.0)),
        delay_cell(total.delay_percentile_ms(90.0)),
        delay_cell(total.delay_percentile_ms(100.0)),
        total.kind_right,
        total.found,
        100.0 * total.kind_right as f64 / total.found.max(1) as f64,
        total.link_right,
        total.found,
        100.0 * total.link_right as f64 / total.found.max(1) as f64,
        total.false_alarms,
        total.false_alarms as f64 / (free_seconds / 3600.0).max(1e-9),
        free_seconds / 3600.0
    );
    for p in total.problems.iter().take(20) {
        eprintln!("  {p}");
    }
    Ok(())
}
