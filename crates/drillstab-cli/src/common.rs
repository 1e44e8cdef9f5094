//! What every drilling command shares: the parameter set and quantities with units.

use crate::input_error;
use anyhow::Context;
use drillstab::analysis::wob_limit::study::Comparison;
use drillstab::params::{Params, TopBoundary};
use drillstab::units::{parse_quantity, Dimension};
use std::path::{Path, PathBuf};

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
    /// Top boundary of the string: "hook" (constant hook load, the default),
    /// "constant-velocity" (the top moves at the steady rate of penetration) or "lumped"
    /// (the two-degree-of-freedom lumped limit; docs/model.md#top-boundary-conditions).
    /// Same as --set model.top=...
    #[arg(long, value_name = "hook|constant-velocity|lumped")]
    pub top: Option<String>,
    /// The top drive's speed controller: "ideal" (the rotary speed imposed exactly, the
    /// default), "pi" (the gains of top_drive.proportional_gain and integral_gain),
    /// "soft-speed" (tuned to absorb torsional waves) or "z-torque" (torque feedback);
    /// docs/model.md#the-top-drive-in-the-loop. Same as --set top_drive.controller=...
    #[arg(long, value_name = "ideal|pi|soft-speed|z-torque")]
    pub top_drive: Option<String>,
}

impl ParamsArg {
    /// Loads and validates the set; warnings go to stderr.
    pub fn load(&self) -> anyhow::Result<Params> {
        let mut p = self.load_sets()?;
        if let Some(t) = &self.top {
            p = p.with_override("model.top", t).map_err(|_| {
                input_error(format!(
                    "--top {t:?}: accepted: hook, constant-velocity, lumped"
                ))
            })?;
        }
        match &self.route {
            None => Ok(p),
            Some(r) => p
                .with_override("analysis.route", r)
                .map_err(|_| input_error(format!("--route {r:?}: accepted: exact, modal"))),
        }
    }

    fn load_sets(&self) -> anyhow::Result<Params> {
        let mut base = self.load_file()?;
        // --top-drive first, so that --set top_drive.KEY=… applies to that controller
        if let Some(t) = &self.top_drive {
            base = base
                .with_override("top_drive.controller", t)
                .map_err(|e| input_error(format!("--top-drive {t:?}: {e}")))?;
        }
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

impl ParamsArg {
    /// The inputs echoed in every `--json` document of a drilling command.
    pub fn inputs(
        &self,
        model: &drillstab::analysis::DrillingModel,
    ) -> drillstab::report::records::ModelInputs {
        let file = self
            .params
            .as_ref()
            .map_or_else(|| "default".to_string(), |p| p.display().to_string());
        let mut overrides = self.set.clone();
        if let Some(t) = &self.top {
            overrides.push(format!("model.top={t}"));
        }
        if let Some(r) = &self.route {
            overrides.push(format!("analysis.route={r}"));
        }
        if let Some(t) = &self.top_drive {
            overrides.push(format!("top_drive.controller={t}"));
        }
        drillstab::report::records::ModelInputs::of(model, file, overrides)
    }
}

/// Prints the `--json` document of `command` on stdout.
pub fn print_json<I: serde::Serialize, R: serde::Serialize>(
    command: &str,
    inputs: I,
    result: R,
) -> anyhow::Result<()> {
    use drillstab::report::records::{to_json, Output};
    print!("{}", to_json(&Output::new(command, inputs, result))?);
    Ok(())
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
    /// The operating point as the library's task.
    pub fn task(&self) -> anyhow::Result<drillstab::task::PointTask> {
        use drillstab::task::{point, Given};
        let given =
            |arg, text: &str, dim| Given::parse(arg, text, dim).map_err(crate::observe::task_error);
        Ok(drillstab::task::PointTask {
            speed: given(point::SPEED, &self.speed, Dimension::AngularVelocity)?,
            wob: given(point::WOB, &self.wob, Dimension::Force)?,
        })
    }

    /// (Ω [rad/s], W0 \[N\]), checked by [`check_speed`] and [`check_wob`].
    pub fn parse(&self) -> anyhow::Result<(f64, f64)> {
        let speed = quantity("--speed", &self.speed, Dimension::AngularVelocity)?;
        let wob = quantity("--wob", &self.wob, Dimension::Force)?;
        let speed = check_speed("--speed", &self.speed, speed)?;
        let wob = check_wob("--wob", &self.wob, wob)?;
        Ok((speed, wob))
    }
}

pub use drillstab::report::units::RPM_PER_RAD_S;

/// An analysis failure that comes from the operating point, or from a route that cannot be
/// combined with the damping, is the user's input.
pub fn model_error(e: drillstab::analysis::ModelError) -> anyhow::Error {
    use drillstab::analysis::ModelError;
    use drillstab::receptance::ReceptanceError;
    match e {
        ModelError::OperatingPoint(_)
        | ModelError::Receptance(ReceptanceError::Undamped { .. })
        | ModelError::Receptance(ReceptanceError::QuasiStatic)
        | ModelError::Receptance(ReceptanceError::BandTooWide { .. })
        | ModelError::Unsupported(_) => input_error(e.to_string()),
        other => anyhow::Error::new(other),
    }
}

/// The drilling model of a parameter set (errors as in [`model_error`]).
pub fn build_model(p: &Params) -> anyhow::Result<drillstab::analysis::DrillingModel> {
    drillstab::analysis::DrillingModel::new(p).map_err(model_error)
}

/// The model for a command that needs no stability boundary (`modes`, `steady`,
/// `linearize`): where the exact route refuses the set (a band without limit, an undamped
/// string), the finite-mode model of the modal route, with a note on stderr saying so.
pub fn build_model_without_boundary(
    p: &Params,
    command: &str,
) -> anyhow::Result<drillstab::analysis::DrillingModel> {
    use drillstab::analysis::{DrillingModel, ModelError};
    use drillstab::receptance::ReceptanceError;
    match DrillingModel::new(p) {
        Err(
            e @ ModelError::Receptance(
                ReceptanceError::BandTooWide { .. } | ReceptanceError::Undamped { .. },
            ),
        ) if p.analysis.route == drillstab::params::Route::Exact => {
            eprintln!(
                "note: the exact route refuses this set ({e}); `{command}` needs no stability \
                 boundary and runs on the finite-mode model of the modal route"
            );
            let mut modal = p.clone();
            modal.analysis.route = drillstab::params::Route::Modal;
            build_model(&modal)
        }
        other => other.map_err(model_error),
    }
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
    let route = match model.route() {
        drillstab::params::Route::Exact => {
            format!("route exact (bit receptances of the continuous string, no mode count); {sdm}")
        }
        drillstab::params::Route::Modal => format!("route modal (finite-mode model); {sdm}"),
    };
    match top_drive_line(model) {
        Some(t) => format!("{route}\ntop drive         {t}"),
        None => route,
    }
}

/// The top drive's controller and gains, None for the ideal top.
pub fn top_drive_line(model: &drillstab::analysis::DrillingModel) -> Option<String> {
    model
        .structure
        .top_drive
        .as_ref()
        .map(|t| t.drive.describe())
}

pub use drillstab::units::range_example;

/// A range `FROM..TO` of quantities, e.g. `"10 rpm".."300 rpm"` or `"25 kN".."300 kN"`, as
/// (from, to) in SI with from < to.
pub fn quantity_range(option: &str, text: &str, dim: Dimension) -> anyhow::Result<(f64, f64)> {
    let (a, b) = drillstab::units::parse_range(text).map_err(|e| {
        input_error(format!(
            "{option} {text:?}: {e}; write e.g. \"{}\"",
            range_example(dim)
        ))
    })?;
    let (lo, hi) = (quantity(option, &a, dim)?, quantity(option, &b, dim)?);
    if lo >= hi {
        return Err(reversed_range(option, text, dim));
    }
    Ok((lo, hi))
}

/// The one message for a range of `dim` whose ends are reversed or equal.
pub fn reversed_range(option: &str, text: &str, dim: Dimension) -> anyhow::Error {
    input_error(format!(
        "{option} {text:?}: the upper end must exceed the lower end (FROM..TO, e.g. \"{}\")",
        range_example(dim)
    ))
}

static UNITS: std::sync::OnceLock<drillstab::report::units::UnitSystem> =
    std::sync::OnceLock::new();

/// `--units si|field`: the unit system of printed tables and figure axes (JSON and CSV
/// files stay SI, with the unit in every key).
pub fn set_units(units: drillstab::report::units::UnitSystem) {
    let _ = UNITS.set(units);
}

/// The unit system chosen with `--units` (SI unless given).
pub fn units() -> drillstab::report::units::UnitSystem {
    UNITS.get().copied().unwrap_or_default()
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

pub use drillstab::limits::MAX_SPEEDS;

/// A value given as `text` to `option` outside the model's operating limits
/// ([`drillstab::limits`]): an input error naming the option, the text and what is accepted.
fn limit_error(option: &str, text: &str, e: drillstab::limits::LimitError) -> anyhow::Error {
    input_error(format!("{option} {text:?}: {e}"))
}

/// Checks a rotary speed \[rad/s\] given as `text` to `option` against [`drillstab::limits::SPEED_RANGE`].
pub fn check_speed(option: &str, text: &str, speed: f64) -> anyhow::Result<f64> {
    drillstab::limits::check_speed(speed).map_err(|e| limit_error(option, text, e))
}

/// Checks a WOB \[N\] given as `text` to `option`: finite and |W| ≤ [`drillstab::limits::WOB_LIMIT`] (the
/// string weight is checked where the model is known).
pub fn check_wob(option: &str, text: &str, wob: f64) -> anyhow::Result<f64> {
    drillstab::limits::check_wob(wob).map_err(|e| limit_error(option, text, e))
}

/// A count given as `text` to `option` (clap takes it as text, with
/// `allow_hyphen_values`, so that "-1" reaches this message): a whole number in `accepted`
/// (inclusive), or an input error naming the option, the value as given and the range.
pub fn parse_count(
    option: &str,
    text: &str,
    accepted: std::ops::RangeInclusive<usize>,
) -> anyhow::Result<usize> {
    let t = text.trim();
    let digits = t.strip_prefix(['-', '+']).unwrap_or(t);
    let whole = !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit());
    if !whole {
        return Err(input_error(format!(
            "{option} {text:?}: not a whole number; accepted is {} to {}",
            accepted.start(),
            accepted.end()
        )));
    }
    match t.parse::<usize>() {
        Ok(n) if accepted.contains(&n) => Ok(n),
        // negative, or beyond usize: out of range as well, shown as given
        _ => Err(input_error(format!(
            "{option} {t}: accepted is {} to {}",
            accepted.start(),
            accepted.end()
        ))),
    }
}

/// A size in bytes for `--max-memory`: "2 GiB", "512 MiB", "1.5 GB", "100000000".
pub fn parse_bytes(text: &str) -> anyhow::Result<u64> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == 'E'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let factor = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "kib" => 1024.0,
        "m" | "mb" => 1e6,
        "mib" => 1024.0 * 1024.0,
        "g" | "gb" => 1e9,
        "gib" => 1024.0 * 1024.0 * 1024.0,
        "t" | "tb" => 1e12,
        "tib" => 1024f64.powi(4),
        _ => f64::NAN,
    };
    let v = num.parse::<f64>().unwrap_or(f64::NAN) * factor;
    if v.is_finite() && (1024.0 * 1024.0..=1e18).contains(&v) {
        return Ok(v as u64);
    }
    Err(input_error(format!(
        "--max-memory {text:?}: expected a size from 1 MiB to 1 EB, e.g. \"2 GiB\", \"512 MiB\", \
         \"4 GB\""
    )))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed,
/// synced, then renamed over `path`, so a reader (or a crash) sees the old file or the new
/// one, never a part.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    use std::io::Write;
    let dir = parent_dir(path);
    let mut tmp =
        temp_file_in(dir).with_context(|| format!("cannot write in {}", dir.display()))?;
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .with_context(|| format!("cannot write {}", path.display()))?;
    tmp.persist(path)
        .map_err(|e| anyhow::Error::new(e.error))
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// Prefix of the temporary files and directories of [`write_atomic`], [`temp_file_in`] and
/// [`write_staged`]; [`OutLock::acquire`] removes those a killed run left behind.
const TEMP_PREFIX: &str = ".drillstab-tmp";

/// A temporary file in `dir` created with mode 0666 less the umask, so that the file it
/// becomes is as readable as any file the user creates (tempfile's default is 0600).
pub fn temp_file_in(dir: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let mut b = tempfile::Builder::new();
    b.prefix(TEMP_PREFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
}

/// Removes the temporary files and staging directories a killed run left in `dir`.
fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        if !e.file_name().to_string_lossy().starts_with(TEMP_PREFIX) {
            continue;
        }
        let path = e.path();
        let _ = match e.file_type() {
            Ok(t) if t.is_dir() => std::fs::remove_dir_all(&path),
            _ => std::fs::remove_file(&path),
        };
    }
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes files through `write` into a staging directory inside `dir`, then renames each
/// into `dir` (one atomic rename per file): for writers that take a path, like the
/// figures. Returns what `write` returns.
pub fn write_staged<T>(
    dir: &Path,
    write: impl FnOnce(&Path) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    let stage = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .tempdir_in(dir)
        .with_context(|| format!("cannot write in {}", dir.display()))?;
    let out = write(stage.path())?;
    for entry in std::fs::read_dir(stage.path())? {
        let entry = entry?;
        let target = dir.join(entry.file_name());
        std::fs::rename(entry.path(), &target)
            .with_context(|| format!("cannot write {}", target.display()))?;
    }
    Ok(out)
}

/// An exclusive lock on an output directory, held while a command writes into it: a
/// second writer is refused (exit 2) with the holder's process id and command. The lock
/// is `DIR/.drillstab.lock` (an advisory `flock`, released when the process ends, however
/// it ends).
pub struct OutLock {
    _file: std::fs::File,
}

impl OutLock {
    /// Creates `dir` if needed and locks it for `command`.
    pub fn acquire(option: &str, dir: &Path, command: &str) -> anyhow::Result<Self> {
        use std::io::{Read, Seek, Write};
        std::fs::create_dir_all(dir)
            .map_err(|e| input_error(format!("{option} {}: {e}", dir.display())))?;
        let path = dir.join(".drillstab.lock");
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| input_error(format!("{option} {}: {e}", dir.display())))?;
        if file.try_lock().is_err() {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            return Err(input_error(format!(
                "{option} {}: another drillstab is writing there ({}); wait for it to finish \
                 or choose another {option}",
                dir.display(),
                match holder.trim() {
                    "" => "holder unknown",
                    h => h,
                }
            )));
        }
        // this run holds the lock: what a killed run left half-written goes
        remove_stale_temporaries(dir);
        file.set_len(0)?;
        file.rewind()?;
        write!(file, "pid {}, drillstab {command}", std::process::id())?;
        file.flush()?;
        Ok(Self { _file: file })
    }
}

/// What `--compare` accepts, for error messages.
pub const COMPARISON_SYNTAX: &str = "top=constant-velocity (or top=hook, top=lumped), \
no-velocity-weakening, no-regeneration, constant-delay, damping=xS (S > 0, e.g. damping=x2, \
damping=x3), or a parameter override KEY=VALUE with a key path such as \
damping.axial_ratio=0.2 or rock.intrinsic_specific_energy=\"80 MPa\"";

/// Parses one `--compare` value ([`COMPARISON_SYNTAX`]). Overrides are checked only when
/// applied ([`Comparison::apply`]).
pub fn parse_comparison(text: &str) -> Result<Comparison, String> {
    let t = text.trim();
    match t {
        "no-velocity-weakening" => return Ok(Comparison::NoVelocityWeakening),
        "no-regeneration" => return Ok(Comparison::NoRegeneration),
        "constant-delay" => return Ok(Comparison::ConstantDelay),
        _ => {}
    }
    let Some((key, value)) = t.split_once('=') else {
        return Err(format!("unknown comparison; accepted: {COMPARISON_SYNTAX}"));
    };
    let (key, value) = (key.trim(), value.trim());
    match key {
        "top" | "model.top" => match value {
            "constant-velocity" => Ok(Comparison::Top(TopBoundary::ConstantVelocity)),
            "hook" => Ok(Comparison::Top(TopBoundary::Hook)),
            "lumped" => Ok(Comparison::Top(TopBoundary::Lumped)),
            _ => Err(format!(
                "top={value}: the top boundary is one of constant-velocity, hook, lumped"
            )),
        },
        "damping" => {
            let factor = value
                .strip_prefix(['x', 'X', '*', '×'])
                .and_then(|s| s.trim().parse::<f64>().ok())
                .filter(|s| s.is_finite() && *s > 0.0);
            factor.map(Comparison::DampingScale).ok_or_else(|| {
                format!("damping={value}: write damping=xS with a factor S > 0, e.g. damping=x2")
            })
        }
        _ if key.contains('.') && !value.is_empty() => Ok(Comparison::Override {
            key: key.to_string(),
            value: value.to_string(),
        }),
        _ => Err(format!(
            "{t:?} is not a comparison; accepted: {COMPARISON_SYNTAX}"
        )),
    }
}

/// The plausibility flags of an operating point as `note:` lines under its result
/// (stdout, part of the result; docs/outputs.md#plausibility-flags).
pub fn print_plausibility(flags: &[drillstab::plausibility::Flag]) {
    for f in flags {
        println!("note: {}", f.message());
    }
    if !flags.is_empty() {
        println!(
            "note: outside usual field practice, not invalid: the results above are the model's"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comparison_syntax() {
        assert_eq!(
            parse_comparison("top=constant-velocity"),
            Ok(Comparison::Top(TopBoundary::ConstantVelocity))
        );
        assert_eq!(
            parse_comparison("damping=x3"),
            Ok(Comparison::DampingScale(3.0))
        );
        assert_eq!(
            parse_comparison("no-regeneration"),
            Ok(Comparison::NoRegeneration)
        );
        assert_eq!(
            parse_comparison("damping.axial_ratio=0.2"),
            Ok(Comparison::Override {
                key: "damping.axial_ratio".into(),
                value: "0.2".into()
            })
        );
        for bad in ["", "fast", "damping=2", "damping=x0", "top=floating", "x=1"] {
            assert!(parse_comparison(bad).is_err(), "{bad}");
        }
    }
}
