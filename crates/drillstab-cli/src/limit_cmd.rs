//! `drillstab wob-limit`, `drillstab threshold` and `drillstab study` (docs/model.md#w0_max-and-the-threshold-speed,
//! docs/model.md#top-boundary-conditions, docs/model.md#why-the-defaults-are-what-they-are).

use crate::common::{progress, ParamsArg};
use crate::input_error;
use crate::shard::{ExactF64, Print};
use anyhow::Context;
use drillstab::analysis::wob_limit::convergence::{check_convergence, ConvergenceCheck};
use drillstab::analysis::wob_limit::study::{
    hook_rigid_body_drag, limits_at_same_steady_state, Comparison, Curve, StudyError,
};
use drillstab::analysis::wob_limit::{
    threshold_speed, LimitMethod, Threshold, WobLimit, WobLimitOptions, WobMax,
};
use drillstab::params::{Params, TopBoundary};
use drillstab::report::limit_figures;
use drillstab::report::records::{
    to_json, CurveRecord, LimitStatus, Output, StudyResult, ThresholdRecord,
};
use drillstab::report::units::UnitSystem;
use drillstab::units::Dimension;
use drillstab::{DrillingModel, Mechanism, Motion};
use std::path::{Path, PathBuf};

use crate::common::RPM_PER_RAD_S as RPM;

#[derive(clap::Args)]
pub struct WobLimitArgs {
    /// Rotary speed, e.g. "20 rad/s" or "120 rpm", or a range "10 rpm..300 rpm" (evenly
    /// spaced, see --points). Repeat for several.
    #[arg(long, required = true, value_name = "SPEED")]
    speed: Vec<String>,
    /// Number of speeds in each range given to --speed (2 to 2000).
    #[arg(long, default_value_t = drillstab::task::WobLimitTask::DEFAULT_POINTS.to_string(), allow_hyphen_values = true)]
    points: String,
    /// Largest WOB searched, e.g. "600 kN"; default: the string weight m·g.
    #[arg(long, value_name = "WOB")]
    ceiling: Option<String>,
    /// Skip the confirmation of each W0_max (on the exact route the argument-principle
    /// count of the continuous string, on the modal route the SDM).
    #[arg(long, conflicts_with = "sdm_confirm")]
    no_confirm: bool,
    /// Exact route: confirm each W0_max with the SDM of the finite-mode model (dense
    /// eigenvalues, about 15× slower) instead of the argument-principle count.
    #[arg(long)]
    sdm_confirm: bool,
    /// Print a JSON array, one object per speed (and curve, with --compare).
    #[arg(long)]
    json: bool,
    /// Add a curve next to the baseline (repeatable): top=constant-velocity (compared at
    /// the same steady state, docs/model.md#top-boundary-conditions), no-velocity-weakening, no-regeneration,
    /// constant-delay, damping=x2 / damping=x3 (ζ_a, ζ_t, c_r or α_a, α_t scaled together),
    /// or any override KEY=VALUE, e.g. damping.axial_ratio=0.2.
    #[arg(long, value_name = "SPEC")]
    compare: Vec<String>,
    /// Directory for wob_limit.csv, wob_limit.json, wob_limit.png and wob_limit.svg (and
    /// convergence.csv with --check-convergence).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Recompute with doubled SDM steps and with n_a + 4, n_t + 4 modes; report the largest
    /// relative change of W0_max and of the threshold speed (baseline curve only).
    #[arg(long)]
    check_convergence: bool,
    #[command(flatten)]
    params: ParamsArg,
}

#[derive(clap::Args)]
pub struct ThresholdArgs {
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Directory for threshold.json.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    params: ParamsArg,
}

#[derive(clap::Args)]
pub struct StudyArgs {
    /// The parameter and its values, KEY=V1,V2,... with units, e.g.
    /// --vary rock.intrinsic_specific_energy="40 MPa,60 MPa,80 MPa" or
    /// --vary string.section.BHA.length="100 m,200 m,300 m".
    #[arg(long, required = true, value_name = "KEY=V1,V2,...")]
    vary: String,
    /// Rotary speed range FROM..TO (evenly spaced, see --points).
    #[arg(long, default_value = "10 rpm..300 rpm", value_name = "RANGE")]
    speed: String,
    /// Number of speeds in the range (2 to 2000).
    #[arg(long, default_value = "31", allow_hyphen_values = true)]
    points: String,
    /// Directory for study.csv (summary), wob_limit.csv, wob_limit.json,
    /// wob_limit.png/svg (and convergence.csv with --check-convergence).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Skip the confirmation of each W0_max (on the exact route the argument-principle
    /// count of the continuous string, on the modal route the SDM).
    #[arg(long, conflicts_with = "sdm_confirm")]
    no_confirm: bool,
    /// Exact route: confirm each W0_max with the SDM of the finite-mode model (dense
    /// eigenvalues, about 15× slower) instead of the argument-principle count.
    #[arg(long)]
    sdm_confirm: bool,
    /// Check the convergence of every curve (doubled SDM steps, n_a + 4, n_t + 4).
    #[arg(long)]
    check_convergence: bool,
    /// Print the curves as JSON (the document also written to wob_limit.json).
    #[arg(long)]
    json: bool,
    /// Compute only shard i of N (1 <= i <= N) into --out: its rows and shard.json, no
    /// figures; `drillstab merge` assembles the shards (docs/sharding.md).
    #[arg(long, value_name = "i/N")]
    shard: Option<String>,
    /// With --shard: continue an interrupted shard in the same --out (same command line).
    #[arg(long)]
    resume: bool,
    #[command(flatten)]
    params: ParamsArg,
}

/// Extra modes of --check-convergence.
const EXTRA_MODES: usize = 4;

fn parse_comparisons(values: &[String]) -> anyhow::Result<Vec<(String, Comparison)>> {
    values
        .iter()
        .map(|t| {
            crate::common::parse_comparison(t)
                .map(|c| (t.clone(), c))
                .map_err(|e| input_error(format!("--compare {t:?}: {e}")))
        })
        .collect()
}

/// A study/comparison failure: parameter errors are the user's (exit 2).
fn study_error(option: &str, e: StudyError) -> anyhow::Error {
    match e {
        StudyError::Params { .. } | StudyError::Invalid { .. } => {
            input_error(format!("{option}: {e}"))
        }
        StudyError::Model { .. } => anyhow::Error::new(e).context("W0_max computation failed"),
    }
}

/// Creates and locks `--out` for the command (a second writer gets exit 2).
fn lock_out(dir: Option<&Path>, command: &str) -> anyhow::Result<Option<crate::common::OutLock>> {
    dir.map(|d| crate::common::OutLock::acquire("--out", d, command))
        .transpose()
}

/// wob_limit.{csv,json,png,svg} into `dir`; `json` is the document of wob_limit.json.
fn write_curves(
    dir: &Path,
    curves: &[Curve],
    json: &str,
    title: &str,
    units: drillstab::report::units::UnitSystem,
) -> anyhow::Result<()> {
    use crate::common::{write_atomic, write_staged};
    write_atomic(
        &dir.join("wob_limit.csv"),
        limit_figures::wob_limit_csv(curves).as_bytes(),
    )?;
    write_atomic(&dir.join("wob_limit.json"), json.as_bytes())?;
    let figure = limit_figures::wob_limit_figure(curves, title, units);
    write_staged(dir, |stage| {
        figure
            .write(&stage.join("wob_limit"))
            .context("drawing wob_limit.png/svg")
    })?;
    Ok(())
}

fn print_table(curve: &Curve) {
    let f = crate::common::units().force();
    println!(
        "{:>11}  {:>13}  {:>24}  {:>17}  {:>10}  {:>9}  method",
        "speed [rpm]",
        "speed [rad/s]",
        format!("W0_max [{}]", f.symbol),
        "frequency [rad/s]",
        "mechanism",
        "motion"
    );
    for l in &curve.limits {
        let wob = match l.wob_max {
            WobMax::Limit { wob, .. } => format!("{:.3}", f.of(wob)),
            WobMax::UnstableAtEveryWob => "unstable at every WOB".to_string(),
            WobMax::NoLimitBelow { ceiling } => format!("none below {:.1}", f.of(ceiling)),
        };
        let sdm = match &l.sdm_wob_max {
            Some(WobMax::Limit { wob, .. }) => format!(" (SDM: {:.3} {})", f.of(*wob), f.symbol),
            Some(other) => format!(" (SDM: {})", LimitStatus::from(other).as_str()),
            None => String::new(),
        };
        println!(
            "{:>11.2}  {:>13.4}  {:>24}  {:>17}  {:>10}  {:>9}  {}{}",
            l.rotary_speed * RPM,
            l.rotary_speed,
            wob,
            l.frequency.map_or("-".to_string(), |f| format!("{f:.4}")),
            l.mechanism.map_or("-", |m| m.label()),
            l.dominant.map_or("-", |d| d.as_str()),
            l.method.as_str(),
            sdm
        );
    }
}

/// Runs the convergence check on each curve, prints the summary and returns the checks.
fn convergence(
    curves: &[Curve],
    speeds: &[f64],
    options: &WobLimitOptions,
) -> anyhow::Result<Vec<ConvergenceCheck>> {
    let pb = progress("convergence check (curves)");
    let mut out = Vec::new();
    for c in curves {
        let check = check_convergence(&c.params, speeds, options, EXTRA_MODES, Some(c))
            .with_context(|| format!("convergence check of {}", c.label))?;
        pb.inc(1);
        out.push(check);
    }
    pb.finish_and_clear();
    print_convergence(curves, &out);
    Ok(out)
}

/// The summary of the convergence checks of `curves`.
fn print_convergence(curves: &[Curve], checks: &[ConvergenceCheck]) {
    println!();
    println!(
        "convergence: W0_max and threshold recomputed with doubled SDM steps and with n_a + {EXTRA_MODES}, n_t + {EXTRA_MODES}"
    );
    println!("  (the characteristic W0_max does not depend on the SDM step; doubling it re-checks the SDM confirmation and the threshold bisection)");
    if curves
        .first()
        .is_some_and(|c| c.params.analysis.route == drillstab::params::Route::Exact)
    {
        println!("  (exact route: W0_max and the threshold come from the continuous string and depend on no mode count; more modes re-check only the SDM confirmation)");
    }
    for (c, k) in curves.iter().zip(checks) {
        let (s_all, m_all) = k.max_changes();
        let above = k.thresholds[0].map(|t| t + 1.0);
        let (ts, tm) = k.threshold_changes();
        let pct = |x: f64| {
            if x.is_finite() {
                format!("{:.3} %", 100.0 * x)
            } else if x.is_nan() {
                "n/a".to_string()
            } else {
                "status changed".to_string()
            }
        };
        println!("  {}:", c.label);
        println!(
            "    largest relative change of W0_max: steps x2 {}, modes ({},{}) -> ({},{}) {}",
            pct(s_all),
            k.base_modes.0,
            k.base_modes.1,
            k.more_modes.0,
            k.more_modes.1,
            pct(m_all)
        );
        if let Some(from) = above {
            let (s, m) = k.max_changes_from(from);
            println!(
                "    at speeds >= threshold + 1 rad/s ({from:.2} rad/s): steps x2 {}, more modes {}",
                pct(s),
                pct(m)
            );
        }
        println!(
            "    relative change of the threshold speed: steps x2 {}, more modes {}",
            pct(ts),
            pct(tm)
        );
    }
}

fn write_convergence(
    dir: &Path,
    curves: &[Curve],
    checks: &[ConvergenceCheck],
) -> anyhow::Result<()> {
    // one block per curve, with the curve's name as a first column when there are several
    let several = curves.len() > 1;
    let mut w = csv::WriterBuilder::new()
        .flexible(true)
        .from_writer(Vec::new());
    for (k, (c, check)) in curves.iter().zip(checks).enumerate() {
        let block = limit_figures::convergence_csv(check);
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(block.as_bytes());
        for (i, record) in r.records().enumerate() {
            let record = record?;
            if i == 0 && k > 0 {
                continue; // one header
            }
            let first = if i == 0 { "curve" } else { c.label.as_str() };
            if several {
                w.write_record(std::iter::once(first).chain(record.iter()))?;
            } else {
                w.write_record(&record)?;
            }
        }
    }
    let text = w
        .into_inner()
        .map_err(|e| anyhow::anyhow!("{}", e.error()))?;
    crate::common::write_atomic(&dir.join("convergence.csv"), &text)?;
    Ok(())
}

fn print_threshold_line(c: &Curve) {
    match &c.threshold {
        Some(t) => println!(
            "threshold speed {:.4} rad/s ({:.2} rpm), {}",
            t.rotary_speed,
            t.rotary_speed * RPM,
            t.mechanism.label()
        ),
        None => println!("no threshold speed found"),
    }
}

pub fn run_wob_limit(args: WobLimitArgs) -> anyhow::Result<()> {
    use crate::observe::{task_error, Progress};
    use drillstab::task::{limits, Given, SpeedItem, WobLimitTask};
    let points =
        crate::common::parse_count("--points", &args.points, 2..=crate::common::MAX_SPEEDS)?;
    let items: Vec<SpeedItem> = args.speed.iter().cloned().map(SpeedItem::Text).collect();
    let speeds = limits::sweep_speeds(&items, points).map_err(task_error)?;
    let mut task = WobLimitTask::new(speeds);
    task.compare = parse_comparisons(&args.compare)?;
    task.confirm = !args.no_confirm;
    task.sdm_confirmation = args.sdm_confirm;
    task.check_convergence = args.check_convergence;
    task.ceiling = match &args.ceiling {
        Some(text) => {
            Some(Given::parse(limits::CEILING, text, Dimension::Force).map_err(task_error)?)
        }
        None => None,
    };
    let params = args.params.load()?;
    let model = crate::common::build_model(&params)?;
    task.check(&model).map_err(task_error)?;
    let _lock = lock_out(args.out.as_deref(), "drillstab wob-limit")?;
    let outcome = task.run(&model, &Progress::new()).map_err(task_error)?;
    let (curves, shown_ceiling) = (&outcome.curves, outcome.ceiling);
    let document = Output::new("wob-limit", args.params.inputs(&model), outcome.record());
    let json = to_json(&document)?;
    if args.json {
        print!("{json}");
    } else {
        let f = crate::common::units().force();
        println!(
            "W0_max (docs/model.md#w0_max-and-the-threshold-speed); W_f = {:.3} {u}, search ceiling {:.1} {u}",
            f.of(model.bit.wearflat_force()),
            f.of(shown_ceiling),
            u = f.symbol
        );
        println!("{}", crate::common::route_line(&model));
        for c in curves {
            if curves.len() > 1 {
                println!();
                println!("== {} ==", limit_figures::legend(c));
            }
            print_table(c);
            print_threshold_line(c);
        }
        if curves.len() > 1 {
            println!();
            print!(
                "{}",
                limit_figures::summary_text(curves, crate::common::units())
            );
            if curves.iter().any(|c| c.same_steady_state_drag.is_some()) {
                println!("(a different top boundary is compared at the hook model's steady state: same Ω, V0, d0; docs/model.md#top-boundary-conditions)");
            }
        }
    }
    let checks = outcome.convergence.map(|c| vec![c]);
    if let Some(checks) = &checks {
        print_convergence(&curves[..1], checks);
    }
    if let Some(dir) = &args.out {
        write_curves(
            dir,
            curves,
            &json,
            "Maximum allowable WOB W0_max",
            crate::common::units(),
        )?;
        if let Some(checks) = &checks {
            write_convergence(dir, &curves[..1], checks)?;
        }
        crate::common::wrote(format!(
            "{}/wob_limit.{{csv, json, png, svg}}{}",
            dir.display(),
            if checks.is_some() {
                " and convergence.csv"
            } else {
                ""
            }
        ));
    }
    Ok(())
}

/// KEY=V1,V2,... of --vary.
fn parse_vary(text: &str) -> anyhow::Result<(String, Vec<String>)> {
    let accepted = "write KEY=V1,V2,... with a parameter key path and values with units, e.g. --vary rock.intrinsic_specific_energy=\"40 MPa,60 MPa,80 MPa\"";
    let Some((key, values)) = text.split_once('=') else {
        return Err(input_error(format!("--vary {text:?}: {accepted}")));
    };
    let key = key.trim();
    let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
    if key.is_empty() || !key.contains('.') {
        return Err(input_error(format!(
            "--vary {text:?}: {key:?} is not a key path (SECTION.KEY, as in `drillstab params`); {accepted}"
        )));
    }
    if values.iter().any(String::is_empty) {
        return Err(input_error(format!(
            "--vary {text:?}: empty value in the list; {accepted}"
        )));
    }
    Ok((key.to_string(), values))
}

/// The spec of a study run (crate::shard): everything its files depend on.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// drillstab's version (the numerics may change between versions).
    drillstab_version: String,
    /// The `inputs` echo of the JSON document (parameter file name, overrides, route, …).
    inputs: serde_json::Value,
    /// The whole parameter set after --params, --set and --route (SI numbers).
    parameter_set: serde_json::Value,
    /// --vary: the key and its values, as written.
    key: String,
    values: Vec<String>,
    /// --speed FROM..TO and --points [rad/s].
    speed_from_rad_s: ExactF64,
    speed_to_rad_s: ExactF64,
    points: usize,
    /// Not --no-confirm.
    confirm: bool,
    /// --sdm-confirm (absent in the specs of earlier versions: false).
    #[serde(default)]
    sdm_confirm: bool,
    /// --check-convergence (never with --shard).
    check_convergence: bool,
    /// --units of the figures and the printed summary.
    units: String,
}

impl StudySpec {
    fn speeds(&self) -> Vec<f64> {
        let (lo, hi, n) = (self.speed_from_rad_s.0, self.speed_to_rad_s.0, self.points);
        drillstab::numerics::linspace(lo, hi, n)
    }

    fn options(&self) -> WobLimitOptions {
        WobLimitOptions {
            confirm: self.confirm,
            sdm_confirmation: self.sdm_confirm,
            wob_ceiling: None,
        }
    }

    /// The parameter set (`to_json_value` parses back to exactly the same set).
    fn params(&self) -> anyhow::Result<Params> {
        let (p, _) = Params::from_json_str(&self.parameter_set.to_string())
            .context("the parameter set of the study spec")?;
        Ok(p)
    }

    fn label(&self, value: &str) -> String {
        format!("{} = {value}", self.key)
    }

    /// The parameter set of the `j`-th value.
    fn params_of(&self, base: &Params, j: usize) -> anyhow::Result<Params> {
        let v = &self.values[j];
        base.with_override(&self.key, v).map_err(|e| {
            study_error(
                "--vary",
                StudyError::Params {
                    what: self.label(v),
                    source: e,
                },
            )
        })
    }

    /// Units per curve: one per speed (its W0_max), then one for the curve itself (the
    /// threshold speed, W_f and the drag of the same-steady-state reading).
    fn per_curve(&self) -> usize {
        self.points + 1
    }
}

/// How a study is sharded (crate::shard). A unit is one W0_max(Ω) of one value (each
/// speed is computed independently of the others: no continuation along Ω, see
/// `wob_limits`) or the threshold speed of one value; unit u is value u / (points + 1),
/// speed u % (points + 1) (the last one of each value: its threshold).
pub struct StudyShards;

/// A W0_max as stored in a shard row.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
#[allow(non_snake_case)] // the unit in the key, as in the JSON records
enum WobMaxRow {
    Limit {
        wob_N: ExactF64,
        depth_of_cut_m: ExactF64,
    },
    UnstableAtEveryWob,
    NoLimitBelow {
        ceiling_N: ExactF64,
    },
}

impl WobMaxRow {
    fn of(w: &WobMax) -> Self {
        match *w {
            WobMax::Limit { wob, depth_of_cut } => Self::Limit {
                wob_N: ExactF64(wob),
                depth_of_cut_m: ExactF64(depth_of_cut),
            },
            WobMax::UnstableAtEveryWob => Self::UnstableAtEveryWob,
            WobMax::NoLimitBelow { ceiling } => Self::NoLimitBelow {
                ceiling_N: ExactF64(ceiling),
            },
        }
    }

    fn value(&self) -> WobMax {
        match self {
            Self::Limit {
                wob_N,
                depth_of_cut_m,
            } => WobMax::Limit {
                wob: wob_N.0,
                depth_of_cut: depth_of_cut_m.0,
            },
            Self::UnstableAtEveryWob => WobMax::UnstableAtEveryWob,
            Self::NoLimitBelow { ceiling_N } => WobMax::NoLimitBelow {
                ceiling: ceiling_N.0,
            },
        }
    }
}

fn mechanism_of(text: &str) -> anyhow::Result<Mechanism> {
    [Mechanism::BitBounce, Mechanism::StickSlip]
        .into_iter()
        .find(|m| m.as_str() == text)
        .ok_or_else(|| anyhow::anyhow!("{text:?} is not a mechanism"))
}

fn motion_of(text: &str) -> anyhow::Result<Motion> {
    [Motion::Axial, Motion::Torsional]
        .into_iter()
        .find(|m| m.as_str() == text)
        .ok_or_else(|| anyhow::anyhow!("{text:?} is not a motion"))
}

const METHODS: [(LimitMethod, &str); 5] = [
    (LimitMethod::Characteristic, "characteristic"),
    (LimitMethod::Certified, "certified"),
    (LimitMethod::Confirmed, "sdm-confirmed"),
    (LimitMethod::SdmBisection, "sdm-bisection"),
    (LimitMethod::SdmDisagrees, "sdm-disagrees"),
];

/// One W0_max(Ω) ([`WobLimit`]) as stored in a shard row.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitRow {
    rotary_speed_rad_s: ExactF64,
    wob_max: WobMaxRow,
    frequency_rad_s: Option<ExactF64>,
    dominant: Option<String>,
    mechanism: Option<String>,
    method: String,
    sdm_wob_max: Option<WobMaxRow>,
}

impl LimitRow {
    fn of(l: &WobLimit) -> Self {
        LimitRow {
            rotary_speed_rad_s: ExactF64(l.rotary_speed),
            wob_max: WobMaxRow::of(&l.wob_max),
            frequency_rad_s: l.frequency.map(ExactF64),
            dominant: l.dominant.map(|d| d.as_str().to_string()),
            mechanism: l.mechanism.map(|m| m.as_str().to_string()),
            method: METHODS
                .iter()
                .find(|(m, _)| *m == l.method)
                .map_or("?", |(_, t)| t)
                .to_string(),
            sdm_wob_max: l.sdm_wob_max.as_ref().map(WobMaxRow::of),
        }
    }

    fn value(&self) -> anyhow::Result<WobLimit> {
        Ok(WobLimit {
            rotary_speed: self.rotary_speed_rad_s.0,
            wob_max: self.wob_max.value(),
            frequency: self.frequency_rad_s.map(|f| f.0),
            dominant: self.dominant.as_deref().map(motion_of).transpose()?,
            mechanism: self.mechanism.as_deref().map(mechanism_of).transpose()?,
            method: METHODS
                .iter()
                .find(|(_, t)| *t == self.method)
                .map(|(m, _)| *m)
                .ok_or_else(|| anyhow::anyhow!("{:?} is not a method", self.method))?,
            sdm_wob_max: self.sdm_wob_max.as_ref().map(WobMaxRow::value),
        })
    }
}

/// A threshold speed ([`Threshold`]) as stored in a shard row.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdRow {
    rotary_speed_rad_s: ExactF64,
    mechanism: String,
    sdm_rotary_speed_rad_s: Option<ExactF64>,
    frequency_rad_s: ExactF64,
    bit_bounce_rad_s: Option<ExactF64>,
    stick_slip_rad_s: Option<ExactF64>,
    sdm_confirmed: bool,
}

impl ThresholdRow {
    fn of(t: &Threshold) -> Self {
        ThresholdRow {
            rotary_speed_rad_s: ExactF64(t.rotary_speed),
            mechanism: t.mechanism.as_str().to_string(),
            sdm_rotary_speed_rad_s: t.sdm_rotary_speed.map(ExactF64),
            frequency_rad_s: ExactF64(t.frequency),
            bit_bounce_rad_s: t.bit_bounce.map(ExactF64),
            stick_slip_rad_s: t.stick_slip.map(ExactF64),
            sdm_confirmed: t.sdm_confirmed,
        }
    }

    fn value(&self) -> anyhow::Result<Threshold> {
        Ok(Threshold {
            rotary_speed: self.rotary_speed_rad_s.0,
            mechanism: mechanism_of(&self.mechanism)?,
            sdm_rotary_speed: self.sdm_rotary_speed_rad_s.map(|x| x.0),
            frequency: self.frequency_rad_s.0,
            bit_bounce: self.bit_bounce_rad_s.map(|x| x.0),
            stick_slip: self.stick_slip_rad_s.map(|x| x.0),
            sdm_confirmed: self.sdm_confirmed,
            windows: None, // a study's curves carry none (`wob_limit::study::curve`)
        })
    }
}

/// The row of one study unit.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
#[allow(non_snake_case)] // the unit in the key, as in the JSON records
pub enum StudyRow {
    /// W0_max at one speed of one value.
    Limit(LimitRow),
    /// The rest of one value's curve.
    Curve {
        threshold: Option<ThresholdRow>,
        wearflat_force_N: ExactF64,
        same_steady_state_drag_N_s_per_m: Option<ExactF64>,
    },
}

impl crate::shard::ShardedCommand for StudyShards {
    const NAME: &'static str = "study";
    type Spec = StudySpec;
    type Row = StudyRow;

    fn units(spec: &StudySpec) -> usize {
        spec.values.len() * spec.per_curve()
    }

    fn compute(
        spec: &StudySpec,
        units: &[usize],
        _out: Option<&Path>,
        sink: crate::shard::Sink<'_, StudyRow>,
    ) -> anyhow::Result<()> {
        use rayon::prelude::*;
        let base = spec.params()?;
        let speeds = spec.speeds();
        let options = spec.options();
        let per = spec.per_curve();
        let model_error = |j: usize, e| {
            study_error(
                "--vary",
                StudyError::Model {
                    what: spec.label(&spec.values[j]),
                    source: e,
                },
            )
        };
        // one model per value with work here
        let mut models = std::collections::BTreeMap::new();
        for &u in units {
            let j = u / per;
            if let std::collections::btree_map::Entry::Vacant(e) = models.entry(j) {
                let p = spec.params_of(&base, j)?;
                e.insert(DrillingModel::new(&p).map_err(|e| model_error(j, e))?);
            }
        }
        units.par_iter().try_for_each(|&u| {
            let (j, k) = (u / per, u % per);
            let model = &models[&j];
            let row = if k < speeds.len() {
                let (limits, _) = limits_at_same_steady_state(model, &speeds[k..=k], &options)
                    .map_err(|e| model_error(j, e))?;
                StudyRow::Limit(LimitRow::of(&limits[0]))
            } else {
                let threshold = threshold_speed(model).map_err(|e| model_error(j, e))?;
                let drag = match model.params.model.top {
                    TopBoundary::Hook => None,
                    _ => Some(hook_rigid_body_drag(&model.params).map_err(|e| model_error(j, e))?),
                };
                StudyRow::Curve {
                    threshold: threshold.as_ref().map(ThresholdRow::of),
                    wearflat_force_N: ExactF64(model.bit.wearflat_force()),
                    same_steady_state_drag_N_s_per_m: drag.map(ExactF64),
                }
            };
            sink(u, row)
        })
    }

    fn finish(
        spec: &StudySpec,
        rows: Vec<StudyRow>,
        out: Option<&Path>,
        print: Print,
    ) -> anyhow::Result<()> {
        let units = UnitSystem::parse(&spec.units)
            .ok_or_else(|| anyhow::anyhow!("unit system {:?} in the spec", spec.units))?;
        let base = spec.params()?;
        let speeds = spec.speeds();
        let options = spec.options();
        let curves = study_curves(spec, &base, rows)?;
        let key = &spec.key;
        if print.text {
            println!(
                "parameter study of {key} over {:.2}..{:.2} rad/s ({} speeds)",
                spec.speed_from_rad_s.0, spec.speed_to_rad_s.0, spec.points
            );
            print!("{}", limit_figures::summary_text(&curves, units));
        }
        let checks = if spec.check_convergence {
            Some(convergence(&curves, &speeds, &options)?)
        } else {
            None
        };
        let json = to_json(&Output::new(
            "study",
            &spec.inputs,
            StudyResult {
                key: key.clone(),
                values: spec.values.clone(),
                curves: curves.iter().map(CurveRecord::of).collect(),
            },
        ))?;
        if print.json {
            print!("{json}");
        }
        if let Some(dir) = out {
            write_curves(
                dir,
                &curves,
                &json,
                &format!("W0_max: study of {key}"),
                units,
            )?;
            crate::common::write_atomic(
                &dir.join("study.csv"),
                limit_figures::summary_csv(&curves).as_bytes(),
            )?;
            if let Some(checks) = &checks {
                write_convergence(dir, &curves, checks)?;
            }
            crate::common::wrote(format!(
                "{}/study.csv and wob_limit.{{csv, json, png, svg}}{}",
                dir.display(),
                if checks.is_some() {
                    " and convergence.csv"
                } else {
                    ""
                }
            ));
        }
        Ok(())
    }
}

/// The curves of a study from all its rows in unit order.
fn study_curves(
    spec: &StudySpec,
    base: &Params,
    rows: Vec<StudyRow>,
) -> anyhow::Result<Vec<Curve>> {
    let per = spec.per_curve();
    let mut curves = Vec::with_capacity(spec.values.len());
    let mut rows = rows.into_iter();
    for (j, v) in spec.values.iter().enumerate() {
        let mut limits = Vec::with_capacity(spec.points);
        for _ in 0..per - 1 {
            match rows.next() {
                Some(StudyRow::Limit(l)) => limits.push(l.value()?),
                _ => anyhow::bail!("study rows: expected a W0_max row for {}", spec.label(v)),
            }
        }
        let Some(StudyRow::Curve {
            threshold,
            wearflat_force_N,
            same_steady_state_drag_N_s_per_m,
        }) = rows.next()
        else {
            anyhow::bail!("study rows: expected the curve row of {}", spec.label(v));
        };
        curves.push(Curve {
            label: spec.label(v),
            params: spec.params_of(base, j)?,
            limits,
            threshold: threshold.as_ref().map(ThresholdRow::value).transpose()?,
            wearflat_force: wearflat_force_N.0,
            same_steady_state_drag: same_steady_state_drag_N_s_per_m.map(|x| x.0),
        });
    }
    Ok(curves)
}

pub fn run_study(args: StudyArgs) -> anyhow::Result<()> {
    let shard = args
        .shard
        .as_deref()
        .map(|t| crate::shard::Shard::parse("--shard", t))
        .transpose()?;
    if let Some(s) = shard {
        if args.out.is_none() {
            return Err(input_error(format!(
                "--shard {s} needs --out DIR: each shard writes its rows there, for `drillstab merge`"
            )));
        }
        if args.json {
            return Err(input_error(format!(
                "--json with --shard {s}: a shard has no document; `drillstab merge` writes wob_limit.json"
            )));
        }
        if args.check_convergence {
            return Err(input_error(format!(
                "--check-convergence with --shard {s}: the check recomputes whole curves and is not sharded; run it unsharded"
            )));
        }
    } else if args.resume {
        return Err(input_error(
            "--resume continues a shard: give it with --shard i/N and the shard's --out (an unsharded study is not resumable)",
        ));
    }
    let (key, values) = parse_vary(&args.vary)?;
    let points =
        crate::common::parse_count("--points", &args.points, 2..=crate::common::MAX_SPEEDS)?;
    let (lo, hi) =
        crate::common::quantity_range("--speed", &args.speed, Dimension::AngularVelocity)?;
    if lo <= 0.0 {
        return Err(input_error(format!(
            "--speed {:?}: rotary speeds must be > 0",
            args.speed
        )));
    }
    crate::common::check_speed("--speed", &args.speed, lo)?;
    crate::common::check_speed("--speed", &args.speed, hi)?;
    let params: Params = args.params.load()?;
    // validate every value before computing anything
    for v in &values {
        params
            .with_override(&key, v)
            .map_err(|e| input_error(format!("--vary {key}={v}: {e}")))?;
    }
    let model = crate::common::build_model(&params)?;
    let spec = StudySpec {
        drillstab_version: env!("CARGO_PKG_VERSION").to_string(),
        inputs: serde_json::to_value(args.params.inputs(&model))?,
        parameter_set: params.to_json_value(),
        key,
        values,
        speed_from_rad_s: ExactF64(lo),
        speed_to_rad_s: ExactF64(hi),
        points,
        confirm: !args.no_confirm,
        sdm_confirm: args.sdm_confirm,
        check_convergence: args.check_convergence,
        units: crate::common::units().as_str().to_string(),
    };
    let _lock = lock_out(args.out.as_deref(), "drillstab study")?;
    let pb = progress(if shard.is_some() {
        "study shard (units)"
    } else {
        "study (units)"
    });
    crate::shard::run::<StudyShards>(
        &spec,
        shard,
        args.out.as_deref(),
        args.resume,
        Print {
            text: !args.json,
            json: args.json,
        },
        &|| pb.inc(1),
    )?;
    pb.finish_and_clear();
    Ok(())
}

/// The stability windows of a threshold: the speeds stable at small WOB, and what the
/// threshold does and does not say below it.
fn print_windows(t: &drillstab::Threshold) {
    let Some(w) = &t.windows else {
        println!(
            "below the threshold unstable as W0 -> W_f+ (the windows were not found; \
             wob-limit and chart give W0_max per speed)"
        );
        return;
    };
    let span =
        |&(a, b): &(f64, f64)| format!("{:.1}–{:.1} rpm ({a:.3}–{b:.3} rad/s)", a * RPM, b * RPM);
    println!("stable at small WOB (W0 -> W_f+) over {}:", span(&w.range));
    for i in &w.stable {
        println!("                   {}", span(i));
    }
    for (name, l) in [("bit bounce", &w.bit_bounce), ("stick-slip", &w.stick_slip)] {
        let n = l.unstable.len();
        match l.onset {
            Some(c) => println!(
                "{name:<10} onset  {:.2} rpm at {:.4} rad/s; unstable on {n} interval{}",
                c.speed * RPM,
                c.frequency,
                if n == 1 { "" } else { "s" }
            ),
            None => println!("{name:<10} onset  none in the range"),
        }
    }
    let below = w.stable.iter().filter(|i| i.1 < t.rotary_speed).count();
    if below == 0 {
        println!("below the threshold unstable as W0 -> W_f+ at every speed of the range");
    } else {
        println!(
            "below the threshold {below} stability window{} at small WOB (wob-limit gives \
             W0_max there)",
            if below == 1 { "" } else { "s" }
        );
    }
}

pub fn run_threshold(args: ThresholdArgs) -> anyhow::Result<()> {
    let params = args.params.load()?;
    let model = crate::common::build_model(&params)?;
    let observer = crate::observe::Progress::new();
    let th = drillstab::task::ThresholdTask
        .run(&model, &observer)
        .map_err(crate::observe::task_error)?;
    let json = to_json(&Output::new(
        "threshold",
        args.params.inputs(&model),
        ThresholdRecord::from(th.as_ref()),
    ))?;
    let _lock = lock_out(args.out.as_deref(), "drillstab threshold")?;
    if let Some(dir) = &args.out {
        crate::common::write_atomic(&dir.join("threshold.json"), json.as_bytes())?;
        crate::common::wrote(format!("{}/threshold.json", dir.display()));
    }
    if args.json {
        print!("{json}");
        return Ok(());
    }
    let (lo, hi) = drillstab::analysis::wob_limit::threshold_search_range(&model);
    match th {
        None => println!(
            "no threshold: stable as W0 -> W_f+ at every speed in [{lo} rad/s, {hi:.1} rad/s]"
        ),
        Some(t) => {
            let exact = model.route() == drillstab::params::Route::Exact;
            println!(
                "threshold speed    {:.4} rad/s ({:.2} rpm){}",
                t.rotary_speed,
                t.rotary_speed * RPM,
                match (exact, t.sdm_confirmed) {
                    (true, _) => "  (exact route)",
                    (false, true) => "  (SDM bisection)",
                    (false, false) => "  (characteristic; the SDM did not change sign nearby)",
                }
            );
            if exact {
                match t.sdm_rotary_speed {
                    Some(w) => println!(
                        "SDM check          {:.4} rad/s ({:+.3} % from the exact value)",
                        w,
                        100.0 * (w / t.rotary_speed - 1.0)
                    ),
                    None => {
                        println!("SDM check          no sign change of the SDM growth rate found")
                    }
                }
            }
            println!("mechanism          {}", t.mechanism.label());
            println!("onset frequency    {:.4} rad/s", t.frequency);
            let show = |v: Option<f64>| {
                v.map_or("none found".to_string(), |w| {
                    format!("{w:.4} rad/s ({:.2} rpm)", w * RPM)
                })
            };
            println!("bit bounce  Ω_a    {}", show(t.bit_bounce));
            println!("stick-slip  Ω_f    {}", show(t.stick_slip));
            print_windows(&t);
        }
    }
    Ok(())
}
