//! `drillstab`: the command-line front end. It parses, calls the library and prints;
//! all numerics live in the `drillstab` crate.

mod chart_cmd;
mod common;
mod dde_cmd;
mod limit_cmd;
mod map_cmd;
mod model_cmd;
mod observe;
mod paper_cmd;
mod response_cmd;
mod rop_cmd;
mod shard;
mod simulate_cmd;
mod sweep_cmd;
mod tune_cmd;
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
    /// Memory budget: sizes that follow from the input (maps, histories, grids) are
    /// checked against it before any work, e.g. "4 GiB".
    #[arg(long, global = true, value_name = "SIZE", default_value = "2 GiB")]
    max_memory: String,
    /// No progress bars and no "wrote …" lines on stderr (warnings and errors still show).
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Units of printed tables and figure axes: "si" (kN, kN·m, m/h, mm) or "field"
    /// (klbf, kft·lbf, ft/h, in). JSON and CSV files are SI whatever this says.
    #[arg(long, global = true, value_name = "SYSTEM", default_value = "si")]
    units: String,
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
    "kp",
    "ki",
    "tuning_frequency",
    "frequency",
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
    /// Threshold speed: above it drilling is stable at small WOB, below it only in the
    /// stability windows it lists (docs/model.md#w0_max-and-the-threshold-speed).
    Threshold(limit_cmd::ThresholdArgs),
    /// Parameter study: W0_max curves and threshold speeds for several values of one key.
    Study(limit_cmd::StudyArgs),
    /// Nonlinear map: the attractors of the simulated model over a (speed, WOB) grid, two
    /// starts per point (stable, bistable, unstable), with the linear boundary
    /// (docs/model.md#nonlinear-maps).
    Map(map_cmd::Args),
    /// Hysteresis sweep: WOB (or speed) stepped up and down, each simulation continued from
    /// the last (docs/model.md#nonlinear-maps).
    Sweep(sweep_cmd::Args),
    /// Frequency response of the string as the linear analysis sees it: bit receptances
    /// R_a(iω), R_t(iω), the top-to-bit transmission and the top drive's reflection.
    Response(response_cmd::Args),
    /// Top-drive gains (pi: k_p, k_i; soft-speed: the tuning frequency) that maximise
    /// W0_max at a speed or the stable area over a speed range.
    Tune(tune_cmd::Args),
    /// Assemble the shard directories of one `--shard i/N` run (map or study) into OUT: exactly
    /// the files the unsharded run writes (docs/sharding.md).
    Merge(shard::MergeArgs),
    /// The JSON Schema of a command's --json document (docs/schema/), or the list of
    /// commands that have one.
    Schema(model_cmd::SchemaCmd),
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

/// A panic is a bug: one line naming the command and asking for a report, no backtrace.
fn install_panic_hook(command: String) {
    std::panic::set_hook(Box::new(move |info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!(
            "error: internal error in `drillstab {command}` ({what}{at}); this is a bug, \
             please report it with the command line and input files"
        );
    }));
}

/// A closed stdout (`drillstab modes | head`) ends the program quietly, as other Unix
/// tools do: SIGPIPE gets its default action back (Rust ignores it, turning every later
/// print into a panic).
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to the default before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Address space each worker thread may reserve: its stack, and faer's matrix-product
/// buffers (private-gemm-x86 keeps 2 × the L3 size per thread, reserved, mostly untouched).
fn per_thread_reservation() -> u64 {
    let l3 = std::fs::read_to_string("/sys/devices/system/cpu/cpu0/cache/index3/size")
        .ok()
        .and_then(|t| {
            let t = t.trim();
            let (num, mul) = match t.chars().last() {
                Some('K') => (&t[..t.len() - 1], 1u64 << 10),
                Some('M') => (&t[..t.len() - 1], 1u64 << 20),
                Some('G') => (&t[..t.len() - 1], 1u64 << 30),
                _ => (t, 1),
            };
            num.parse::<u64>().ok().map(|v| v * mul)
        })
        .unwrap_or(32 << 20);
    2 * l3 + WORKER_STACK as u64
}

/// Stack of a worker thread.
const WORKER_STACK: usize = 8 << 20;

/// The worker pool: RAYON_NUM_THREADS (or the available cores), but no more threads than
/// fit in half of an address-space limit (`ulimit -v`) at [`per_thread_reservation`] each,
/// so a limited machine gets fewer threads instead of an abort. Results do not depend on
/// the thread count.
fn configure_threads() {
    let wanted = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes into the struct it is given.
    let known = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } == 0;
    let threads = if known && limit.rlim_cur != libc::RLIM_INFINITY {
        let fit = (limit.rlim_cur / 2) / per_thread_reservation();
        wanted.min(fit.max(1) as usize)
    } else {
        wanted
    };
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .stack_size(WORKER_STACK)
        .build_global();
}

/// Exit code 2 for what the user gave (an [`InputError`], or an input too large for the
/// budget or the engine, anywhere in the chain), 1 for a failure of the computation.
fn exit_code(e: &anyhow::Error) -> u8 {
    let input = e.chain().any(|c| {
        c.is::<InputError>()
            || c.is::<drillstab::budget::OverBudget>()
            || c.downcast_ref::<drillstab::task::TaskError>()
                .is_some_and(|t| t.kind() == drillstab::task::ErrorKind::Input)
            || c.downcast_ref::<drillstab::dde::DdeError>()
                .is_some_and(|d| d.is_input_size())
    });
    if input {
        2
    } else {
        1
    }
}

/// The chain of messages, each once (a wrapper that already shows its source's message is
/// not followed by it again).
fn message(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in e.chain() {
        let m = c.to_string();
        if !parts.last().is_some_and(|p| p.contains(&m)) {
            parts.push(m);
        }
    }
    parts.join(": ")
}

fn main() -> ExitCode {
    restore_sigpipe();
    let cli = {
        use clap::FromArgMatches;
        let matches = command_line().get_matches();
        Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    };
    common::set_quiet(cli.quiet);
    match drillstab::report::units::UnitSystem::parse(&cli.units) {
        Some(u) => common::set_units(u),
        None => {
            eprintln!(
                "error: --units {:?}: unknown unit system; accepted: {}",
                cli.units,
                drillstab::report::units::UnitSystem::NAMES
            );
            return ExitCode::from(2);
        }
    }
    let name = std::env::args().nth(1).unwrap_or_default();
    install_panic_hook(name);
    configure_threads();
    match common::parse_bytes(&cli.max_memory) {
        Ok(b) => drillstab::budget::set_max_memory(b),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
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
        Command::Map(args) => map_cmd::run(args),
        Command::Sweep(args) => sweep_cmd::run(args),
        Command::Response(args) => response_cmd::run(args),
        Command::Tune(args) => tune_cmd::run(args),
        Command::Merge(args) => shard::merge(args),
        Command::Schema(args) => model_cmd::schema(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<chart_cmd::Interrupted>() => {
            eprintln!("{e}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::from(exit_code(&e))
        }
    }
}
