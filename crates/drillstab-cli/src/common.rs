//! What every drilling command shares: the parameter set and quantities with units.

use crate::input_error;
use drillstab::params::Params;
use drillstab::units::{parse_quantity, Dimension};
use std::path::PathBuf;

/// `--params FILE` (TOML or JSON); the embedded default set when absent.
#[derive(clap::Args, Clone, Debug)]
pub struct ParamsArg {
    /// Parameter file (.toml or .json); default: the embedded set (`drillstab params`).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Change one key of the set, e.g. --set rock.intrinsic_specific_energy="70 MPa"
    /// (repeatable; applied after --params).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Route of the stability boundary: "exact" (the continuous string's bit receptances,
    /// no mode count; the default) or "modal" (the finite-mode model, with the mode counts
    /// of the parameter set). Same as --set analysis.route=...
    #[arg(long, value_name = "exact|modal")]
    pub route: Option<String>,
}

impl ParamsArg {
    /// Loads and validates the set; warnings go to stderr.
    pub fn load(&self) -> anyhow::Result<Params> {
        let p = self.load_sets()?;
        match &self.route {
            None => Ok(p),
            Some(r) => p
                .with_override("analysis.route", r)
                .map_err(|_| input_error(format!("--route {r:?}: accepted: exact, modal"))),
        }
    }

    fn load_sets(&self) -> anyhow::Result<Params> {
        let base = self.load_file()?;
        if self.set.is_empty() {
            return Ok(base);
        }
        let pairs = self
            .set
            .iter()
            .map(|kv| {
                kv.split_once('=').ok_or_else(|| {
                    input_error(format!(
                        "--set {kv:?}: expected KEY=VALUE, e.g. --set damping.axial_ratio=0.2"
                    ))
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let (p, warnings) = base
            .with_overrides(&pairs)
            .map_err(|e| input_error(format!("--set: {e}")))?;
        for w in warnings {
            eprintln!("warning: --set: {w}");
        }
        Ok(p)
    }

    fn load_file(&self) -> anyhow::Result<Params> {
        match &self.params {
            None => Ok(Params::default()),
            Some(path) => {
                let (p, warnings) =
                    Params::from_path(path).map_err(|e| input_error(format!("--params: {e}")))?;
                for w in warnings {
                    eprintln!("warning: {}: {w}", path.display());
                }
                Ok(p)
            }
        }
    }
}

/// A quantity given on the command line, e.g. `--speed "60 rpm"`.
pub fn quantity(option: &str, text: &str, dim: Dimension) -> anyhow::Result<f64> {
    parse_quantity(text, dim).map_err(|e| input_error(format!("{option} {text:?}: {e}")))
}

/// The operating point (rotary speed, WOB).
#[derive(clap::Args, Clone, Debug)]
pub struct PointArgs {
    /// Rotary (top) speed, e.g. "120 rpm" or "12.5 rad/s".
    #[arg(long)]
    pub speed: String,
    /// Nominal weight on bit W0 (string weight minus hook load), e.g. "80 kN" or "18 klbf".
    #[arg(long)]
    pub wob: String,
}

impl PointArgs {
    /// (Ω [rad/s], W0 \[N\]).
    pub fn parse(&self) -> anyhow::Result<(f64, f64)> {
        let speed = quantity("--speed", &self.speed, Dimension::AngularVelocity)?;
        let wob = quantity("--wob", &self.wob, Dimension::Force)?;
        if speed <= 0.0 {
            return Err(input_error(format!(
                "--speed {:?}: the rotary speed must be > 0",
                self.speed
            )));
        }
        Ok((speed, wob))
    }
}

pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

/// An analysis failure that comes from the operating point, or from a route that cannot be
/// combined with the damping, is the user's input.
pub fn model_error(e: drillstab::analysis::ModelError) -> anyhow::Error {
    use drillstab::analysis::ModelError;
    use drillstab::receptance::ReceptanceError;
    match e {
        ModelError::OperatingPoint(_)
        | ModelError::Receptance(ReceptanceError::Undamped { .. })
        | ModelError::Receptance(ReceptanceError::QuasiStatic)
        | ModelError::Receptance(ReceptanceError::BandTooWide { .. }) => input_error(e.to_string()),
        other => anyhow::Error::new(other),
    }
}

/// The drilling model of a parameter set (errors as in [`model_error`]).
pub fn build_model(p: &Params) -> anyhow::Result<drillstab::analysis::DrillingModel> {
    drillstab::analysis::DrillingModel::new(p).map_err(model_error)
}

/// One line saying how the boundary is computed and which mode counts the SDM checks use.
pub fn route_line(model: &drillstab::analysis::DrillingModel) -> String {
    let s = &model.structure;
    let count = |n: usize, residual: bool| {
        if residual {
            format!("{n} + 1 residual-flexibility coordinate")
        } else {
            n.to_string()
        }
    };
    let sdm = format!(
        "SDM checks on {} axial and {} torsional modes",
        count(s.axial_modes, s.residual[0]),
        count(s.torsional_modes, s.residual[1])
    );
    match model.route() {
        drillstab::params::Route::Exact => {
            format!("route exact (bit receptances of the continuous string, no mode count); {sdm}")
        }
        drillstab::params::Route::Modal => format!("route modal (finite-mode model); {sdm}"),
    }
}

/// A range `FROM..TO` of quantities, e.g. `"10 rpm".."300 rpm"`, as (from, to) in SI with
/// from < to.
pub fn quantity_range(option: &str, text: &str, dim: Dimension) -> anyhow::Result<(f64, f64)> {
    let (a, b) = drillstab::units::parse_range(text).map_err(|e| {
        input_error(format!(
            "{option} {text:?}: {e}; write e.g. \"10 rpm..300 rpm\""
        ))
    })?;
    let (lo, hi) = (quantity(option, &a, dim)?, quantity(option, &b, dim)?);
    if lo >= hi {
        return Err(input_error(format!(
            "{option} {text:?}: the lower end must be below the upper end"
        )));
    }
    Ok((lo, hi))
}

static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// `--quiet`: no progress bars and no "wrote …" lines (warnings and errors still show).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
}

pub fn quiet() -> bool {
    QUIET.load(std::sync::atomic::Ordering::Relaxed)
}

/// A message about files written ("wrote …"): on stderr, so stdout carries only results;
/// silent with `--quiet`.
pub fn wrote(message: impl std::fmt::Display) {
    if !quiet() {
        eprintln!("wrote {message}");
    }
}

/// Progress on stderr, drawn only when stderr is a terminal and `--quiet` is not given.
fn draw_target() -> indicatif::ProgressDrawTarget {
    use std::io::IsTerminal;
    if quiet() || !std::io::stderr().is_terminal() {
        indicatif::ProgressDrawTarget::hidden()
    } else {
        indicatif::ProgressDrawTarget::stderr()
    }
}

fn ticking(pb: indicatif::ProgressBar) -> indicatif::ProgressBar {
    if !pb.is_hidden() {
        pb.enable_steady_tick(std::time::Duration::from_millis(120));
    }
    pb
}

/// A spinner counting evaluations, for work of unknown length.
pub fn progress(message: &'static str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::with_draw_target(None, draw_target());
    pb.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {msg}: {pos} evaluated [{elapsed}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    pb.set_message(message);
    ticking(pb)
}

/// A spinner showing the current stage (its message), for work in named stages.
pub fn stages(message: &'static str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::with_draw_target(None, draw_target());
    pb.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {prefix}: {msg} [{elapsed}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    pb.set_prefix(message);
    ticking(pb)
}

/// A bar of `total` steps.
pub fn bar(message: &'static str, total: u64) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::with_draw_target(Some(total), draw_target());
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} {msg} [{bar:30}] {pos}/{len} [{elapsed}, about {eta} left]",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.set_message(message);
    ticking(pb)
}
