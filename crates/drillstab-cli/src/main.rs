//! `drillstab`: the command-line front end. It parses, calls the library and prints;
//! all numerics live in the `drillstab` crate.

mod chart_cmd;
mod common;
mod dde_cmd;
mod limit_cmd;
mod model_cmd;
mod paper_cmd;
mod rop_cmd;
mod simulate_cmd;
mod verify_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Stability of rotary drilling: where the coupled axial–torsional motion runs smoothly
/// and where it turns into stick-slip or bit bounce.
#[derive(Parser)]
#[command(
    name = "drillstab",
    version,
    long_about = None,
    after_help = "Results go to stdout; messages, progress and \"wrote …\" lines to stderr.\n\
                  The model, every parameter and every output are documented in docs/README.md \
                  of the drillstab repository."
)]
struct Cli {
    /// No progress bars and no "wrote …" lines on stderr (warnings and errors still show).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

/// Options whose value is a quantity or a number: they take values starting with '-' (e.g.
/// `--wob "-80 kN"`), so a negative value reaches the validation and gets its message
/// instead of clap's "unexpected argument".
const SIGNED_VALUES: &[&str] = &[
    "speed",
    "wob",
    "mark_speed",
    "mark_wob",
    "ceiling",
    "duration",
    "max_duration",
    "max_step",
    "perturb",
    "perturb_axial",
    "wob_levels",
    "speed_levels",
    "tolerance",
    "window",
];

/// The command line, with [`SIGNED_VALUES`] accepting leading hyphens in every subcommand.
fn command_line() -> clap::Command {
    use clap::CommandFactory;
    let mut cmd = Cli::command();
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    for name in names {
        cmd = cmd.mut_subcommand(name, |mut sub| {
            let ids: Vec<String> = sub
                .get_arguments()
                .map(|a| a.get_id().to_string())
                .filter(|id| SIGNED_VALUES.contains(&id.as_str()))
                .collect();
            for id in ids {
                sub = sub.mut_arg(id, |a| a.allow_hyphen_values(true));
            }
            sub
        });
    }
    cmd
}

#[derive(Subcommand)]
enum Command {
    /// Stability of a linear DDE x' = A x + Σ B_j x(t − τ_j) given as JSON.
    Dde(dde_cmd::Args),
    /// Print the default parameter file (every key commented), or a given file validated.
    Params(model_cmd::ParamsCmd),
    /// Natural frequencies, modal masses and bit values of the drill string.
    Modes(model_cmd::ModesCmd),
    /// Steady drilling at one operating point: ROP, depth of cut, delay, torque.
    Steady(model_cmd::PointCmd),
    /// Stability at one operating point (rotary speed, WOB).
    Point(model_cmd::PointCmd),
    /// The linear DDE at one operating point, as a `drillstab dde` case (JSON).
    Linearize(model_cmd::PointCmd),
    /// Stability chart in the (rotary speed, WOB) plane, traced adaptively.
    Chart(chart_cmd::Args),
    /// Steady rate of penetration vs rotary speed and vs WOB (CSV and plots).
    Rop(rop_cmd::Args),
    /// The paper's whole analysis on one parameter set: report.html with every figure.
    Paper(paper_cmd::Args),
    /// Nonlinear time-domain simulation (stick-slip, bit bounce) at one operating point.
    Simulate(simulate_cmd::Args),
    /// Simulated small-perturbation growth vs the linear verdict, at points or across W0_max.
    Verify(verify_cmd::Args),
    /// Maximum allowable WOB W0_max at one or more rotary speeds
    /// (docs/model.md#w0_max-and-the-threshold-speed).
    WobLimit(limit_cmd::WobLimitArgs),
    /// Threshold speed below which drilling is unstable at every WOB
    /// (docs/model.md#w0_max-and-the-threshold-speed).
    Threshold(limit_cmd::ThresholdArgs),
    /// Parameter study: W0_max curves and threshold speeds for several values of one key.
    Study(limit_cmd::StudyArgs),
}

/// An error in what the user gave (exit code 2), as opposed to a failure of the
/// computation (exit code 1).
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Shorthand for an input error.
pub fn input_error(msg: impl Into<String>) -> anyhow::Error {
    InputError(msg.into()).into()
}

fn main() -> ExitCode {
    let cli = {
        use clap::FromArgMatches;
        let matches = command_line().get_matches();
        Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    };
    common::set_quiet(cli.quiet);
    // parallelism lives in the sweeps (rayon over operating points); faer stays sequential
    // so that every number is the same whatever the thread count
    faer::set_global_parallelism(faer::Par::Seq);
    let result = match cli.command {
        Command::Dde(args) => dde_cmd::run(args),
        Command::Params(args) => model_cmd::params(args),
        Command::Modes(args) => model_cmd::modes(args),
        Command::Steady(args) => model_cmd::steady(args),
        Command::Point(args) => model_cmd::point(args),
        Command::Linearize(args) => model_cmd::linearize(args),
        Command::Chart(args) => chart_cmd::run(args),
        Command::Rop(args) => rop_cmd::run(args),
        Command::Paper(args) => paper_cmd::run(args),
        Command::Simulate(args) => simulate_cmd::run(args),
        Command::Verify(args) => verify_cmd::run(args),
        Command::WobLimit(args) => limit_cmd::run_wob_limit(args),
        Command::Threshold(args) => limit_cmd::run_threshold(args),
        Command::Study(args) => limit_cmd::run_study(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
