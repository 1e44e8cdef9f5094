//! `drillstab map`: the attractors of the nonlinear model over a (speed, WOB) grid
//! (docs/model.md#nonlinear-maps), two simulations per point, with the linear boundary.
//!
//! Work and files. A speed is one unit of work ([`crate::shard`]): its points depend on
//! each other through the warm starts, the speeds do not. Every finished speed is
//! appended at once to `DIR/rows.jsonl` (with `DIR/shard.json`, the run's specification),
//! so a killed run loses at most the speeds in progress and `--resume` computes only the
//! missing ones; `--shard i/N` computes every N-th speed, and `drillstab merge` assembles
//! the shards. The outputs — map.json, map.csv and the figures — are made from the spec
//! and the rows alone: the same bytes whether the speeds were computed in one run,
//! resumed, or in shards and merged.

use crate::common::{quantity, quantity_range, write_atomic, write_staged, OutLock, ParamsArg};
use crate::input_error;
use crate::shard::{Print, Shard, ShardedCommand, Sink};
use anyhow::Context;
use drillstab::limits::Limited;
use drillstab::nonlinear::{MapRun, NonlinearOptions};
use drillstab::params::Params;
use drillstab::report::nonlinear_figures::{class_figure, severity_figure};
use drillstab::report::records::{to_csv, to_json, MapResult, MapRow, Output};
use drillstab::report::units::UnitSystem;
use drillstab::sim::SimError;
use drillstab::units::Dimension;
use drillstab::DrillingModel;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Options of every nonlinear run (map and sweep).
#[derive(clap::Args, Clone, Debug)]
pub struct RunArgs {
    /// The longest simulated time of one run, e.g. "200 s" (a run stops earlier once its
    /// attractor is identified).
    #[arg(long, default_value = "200 s", allow_hyphen_values = true)]
    pub max_time: String,
    /// The small kick, as a fraction of the rotary speed: the bit speed kicked by k·Ω (at a
    /// linearly unstable point, its growing mode started at that size; 0 < k ≤ 0.5).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub kick: f64,
    /// Integration steps per shortest resolved period of the model: the highest mode or the
    /// cutting stiffness at the bit (8..=200; docs/model.md#the-integrator-and-its-step).
    #[arg(long, default_value_t = drillstab::nonlinear::POINTS_PER_PERIOD, allow_hyphen_values = true)]
    pub points_per_period: f64,
}

impl RunArgs {
    /// The checked options.
    pub fn options(&self) -> anyhow::Result<NonlinearOptions> {
        let max_time = quantity("--max-time", &self.max_time, Dimension::Time)?;
        drillstab::limits::check_nonlinear_options(max_time, self.kick, self.points_per_period)
            .map_err(|e| {
                let (option, shown) = match e.quantity {
                    Limited::MaxTime => ("--max-time", format!("{:?}", self.max_time)),
                    Limited::Kick => ("--kick", self.kick.to_string()),
                    _ => ("--points-per-period", self.points_per_period.to_string()),
                };
                input_error(format!("{option} {shown}: {e}"))
            })?;
        Ok(NonlinearOptions::with(
            max_time,
            self.kick,
            self.points_per_period,
        ))
    }
}

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    params: ParamsArg,
    /// Rotary-speed range, e.g. "60 rpm..300 rpm".
    #[arg(long, default_value = "60 rpm..300 rpm")]
    speed: String,
    /// WOB range, e.g. "25 kN..300 kN"; it must start above the wearflat load a·σ·ℓ (below
    /// it the bit does not cut).
    #[arg(long, default_value = "25 kN..300 kN")]
    wob: String,
    /// Points of the grid: speeds x WOBs, e.g. "16x12" (each 1..=256, at most 16384 in all).
    #[arg(long, default_value = "16x12", allow_hyphen_values = true)]
    grid: String,
    #[command(flatten)]
    run: RunArgs,
    /// Output directory.
    #[arg(long, default_value = "map")]
    out: PathBuf,
    /// Continue an interrupted run (or shard) in --out: the speeds already in
    /// DIR/rows.jsonl are kept.
    #[arg(long)]
    resume: bool,
    /// Compute only the i-th of N deterministic parts of the speeds into --out, e.g. "2/8";
    /// assemble the parts with `drillstab merge OUT DIR...` (docs/sharding.md).
    #[arg(long, value_name = "i/N", allow_hyphen_values = true)]
    shard: Option<String>,
    /// Also write, for every point whose large disturbance started from its neighbour's
    /// attractor, that start (the neighbour run's end state, up to a few MB each) to
    /// DIR/states/; the row's `large_from_state` names the file, and `drillstab simulate
    /// --speed S --wob W --from DIR/<file>` reruns the point's large disturbance.
    #[arg(long)]
    save_states: bool,
    /// Print map.json on stdout.
    #[arg(long)]
    json: bool,
}

/// Everything the map's result depends on (the `spec` of `DIR/shard.json`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// The inputs echoed in map.json.
    pub inputs: serde_json::Value,
    /// The whole parameter set.
    pub parameters: serde_json::Value,
    pub speeds_rad_s: Vec<f64>,
    pub wobs_N: Vec<f64>,
    pub max_time_s: f64,
    pub kick_fraction: f64,
    pub points_per_period: f64,
    /// The unit system of the figures.
    pub units: String,
    /// `--save-states`: the starts of the neighbour-started runs are written to states/.
    #[serde(default)]
    pub save_states: bool,
    pub drillstab_version: String,
}

impl MapSpec {
    fn params(&self) -> anyhow::Result<Params> {
        let (p, _) = Params::from_json_str(&self.parameters.to_string())
            .context("the parameter set of the map spec")?;
        Ok(p)
    }

    fn options(&self) -> NonlinearOptions {
        NonlinearOptions::with(self.max_time_s, self.kick_fraction, self.points_per_period)
    }
}

/// One finished speed: a row of `rows.jsonl`.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Column {
    /// W0_max at this speed [N] (None: not found below the ceiling).
    pub wob_max_N: Option<f64>,
    /// The points in ascending WOB.
    pub rows: Vec<MapRow>,
}

/// How a map is sharded: a unit is one speed (module documentation).
pub struct MapShards;

/// Set by SIGINT/SIGTERM: the workers start no new speed.
static STOP: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();

impl ShardedCommand for MapShards {
    const NAME: &'static str = "map";
    const CHECKPOINTED: bool = true;
    type Spec = MapSpec;
    type Row = Column;

    fn units(spec: &MapSpec) -> usize {
        spec.speeds_rad_s.len()
    }

    fn compute(
        spec: &MapSpec,
        units: &[usize],
        out: Option<&Path>,
        sink: Sink<'_, Column>,
    ) -> anyhow::Result<()> {
        let model = crate::common::build_model(&spec.params()?)?;
        let options = spec.options();
        units.par_iter().try_for_each(|&i| {
            if STOP.get().is_some_and(|s| s.load(Ordering::Relaxed)) {
                return Err(crate::chart_cmd::Interrupted(
                    "interrupted: the finished speeds are saved in rows.jsonl; continue with \
                     the same command and --resume"
                        .to_string(),
                )
                .into());
            }
            sink(i, compute_column(&model, spec, i, &options, out)?)
        })
    }

    fn finish(
        spec: &MapSpec,
        columns: Vec<Column>,
        out: Option<&Path>,
        print: Print,
    ) -> anyhow::Result<()> {
        let (json, result) = finish(out, spec, &columns)?;
        if print.json {
            print!("{json}");
        }
        if print.text {
            let c = &result.classes;
            println!(
                "map of {} points ({} speeds x {} WOBs): {} stable, {} bistable, {} unstable, \
                 {} undecided",
                result.points.len(),
                result.speeds_rad_s.len(),
                result.wobs_N.len(),
                c.stable,
                c.bistable,
                c.unstable,
                c.undecided
            );
        }
        Ok(())
    }
}

/// "NxM" → (N, M), each in 1..=256, N·M ≤ 16384 (`limits::parse_map_grid`).
fn parse_grid(text: &str) -> anyhow::Result<(usize, usize)> {
    drillstab::limits::parse_map_grid(text)
        .map_err(|e| input_error(format!("--grid {text:?}: {e}")))
}

/// The grid's speeds and WOBs, checked against the model's limits and the wearflat load.
fn grid(args: &Args, model: &DrillingModel) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let (n, m) = parse_grid(&args.grid)?;
    let speed = quantity_range("--speed", &args.speed, Dimension::AngularVelocity)?;
    let wob = quantity_range("--wob", &args.wob, Dimension::Force)?;
    for s in [speed.0, speed.1] {
        crate::common::check_speed("--speed", &args.speed, s)?;
    }
    if speed.0 <= 0.0 {
        return Err(input_error(format!(
            "--speed {:?}: rotary speeds must be > 0",
            args.speed
        )));
    }
    for w in [wob.0, wob.1] {
        crate::common::check_wob("--wob", &args.wob, w)?;
    }
    drillstab::limits::check_map_wob_start(wob.0, model.bit.wearflat_force())
        .map_err(|e| input_error(format!("--wob {:?}: {e}", args.wob)))?;
    check_weight("--wob", &args.wob, model, wob.1)?;
    use drillstab::numerics::linspace;
    Ok((linspace(speed.0, speed.1, n), linspace(wob.0, wob.1, m)))
}

/// With a hook or constant-velocity top, a WOB `wob` \[N\] (given as `text` to `option`)
/// must not exceed the string weight m·g (the hook load would be negative): an input
/// error, found before any simulation.
pub fn check_weight(
    option: &str,
    text: &str,
    model: &DrillingModel,
    wob: f64,
) -> anyhow::Result<()> {
    let weight = model.params.string.gravity * model.structure.total_mass;
    drillstab::limits::check_string_weight(wob, model.structure.top, weight)
        .map_err(|e| input_error(format!("{option} {text:?}: {e}")))?;
    Ok(())
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let shard = args
        .shard
        .as_deref()
        .map(|t| Shard::parse("--shard", t))
        .transpose()?;
    if shard.is_some() && args.json {
        return Err(input_error(
            "--json with --shard: a shard has no result of its own; merge the shards and \
             read OUT/map.json",
        ));
    }
    let params = args.params.load()?;
    let model = crate::common::build_model(&params)?;
    let (speeds, wobs) = grid(&args, &model)?;
    let options = args.run.options()?;
    let spec = MapSpec {
        inputs: serde_json::to_value(args.params.inputs(&model))?,
        parameters: params.to_json_value(),
        speeds_rad_s: speeds,
        wobs_N: wobs,
        max_time_s: options.max_time,
        kick_fraction: options.kick,
        points_per_period: options.sim.points_per_period,
        units: crate::common::units().as_str().to_string(),
        save_states: args.save_states,
        drillstab_version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let _ = STOP.set(crate::chart_cmd::stop_flag()?);
    let _lock = OutLock::acquire("--out", &args.out, "map")?;
    let todo = shard.map_or(spec.speeds_rad_s.len(), |s| {
        s.units(spec.speeds_rad_s.len()).len()
    });
    let pb = crate::common::bar("map (speeds)", todo as u64);
    let print = Print {
        text: !args.json,
        json: args.json,
    };
    let done =
        crate::shard::run::<MapShards>(&spec, shard, Some(&args.out), args.resume, print, &|| {
            pb.inc(1)
        });
    pb.finish_and_clear();
    done
}

/// Speed `index`: W0_max there and the map points in ascending WOB; with
/// `spec.save_states`, the starts of the neighbour-started runs written to `out/states/`
/// (before the row is appended: a kill between the two leaves a state that the resumed
/// run writes again, with the same bytes).
pub fn compute_column(
    model: &DrillingModel,
    spec: &MapSpec,
    index: usize,
    options: &NonlinearOptions,
    out: Option<&Path>,
) -> anyhow::Result<Column> {
    let w = spec.speeds_rad_s[index];
    let (wob_max, nodes) =
        MapResult::column_nodes(model, w, &spec.wobs_N, options).map_err(|e| match e {
            SimError::Model(e) => crate::common::model_error(e),
            e => anyhow::Error::new(e).context(format!("map at {w} rad/s")),
        })?;
    let mut rows: Vec<MapRow> = nodes.iter().map(MapRow::of).collect();
    if spec.save_states {
        for (row, node) in rows.iter_mut().zip(&nodes) {
            let Some(from) = node.large.from else {
                continue;
            };
            let source = nodes.iter().position(|n| n.wob == from.wob);
            let (Some(j), Some(run)) = (source, from.run) else {
                anyhow::bail!("map at {w} rad/s: the start of a point is not a point of its speed");
            };
            let name = state_file(index, j, run);
            if let Some(dir) = out {
                let end = match run {
                    MapRun::Kick => &nodes[j].small.end,
                    MapRun::Large => &nodes[j].large.end,
                };
                std::fs::create_dir_all(dir.join(STATES))?;
                write_atomic(&dir.join(&name), serde_json::to_string(&**end)?.as_bytes())?;
            }
            row.large.from_state = Some(name);
        }
    }
    Ok(Column {
        wob_max_N: wob_max,
        rows,
    })
}

/// The directory of `--save-states` in the map's `--out`.
pub const STATES: &str = "states";

/// The file of `--save-states` of the end state of run `run` at the grid point
/// (`speed`, `wob`) (0-based indices), relative to the map's `--out`.
fn state_file(speed: usize, wob: usize, run: MapRun) -> String {
    format!("{STATES}/{speed:03}-{wob:03}-{}.json", run.as_str())
}

/// The merge of map shards: the rows ([`crate::shard::merge_as`]), then every shard's
/// `states/` copied into `out/states/` (the files of the unsharded run).
pub fn merge(out: &Path, shards: &[crate::shard::ShardDir]) -> anyhow::Result<()> {
    crate::shard::merge_as::<MapShards>(out, shards)?;
    for s in shards {
        let from = s.dir.join(STATES);
        let Ok(entries) = std::fs::read_dir(&from) else {
            continue;
        };
        let mut names: Vec<_> = entries
            .map(|e| e.map(|e| e.file_name()))
            .collect::<Result<_, _>>()?;
        names.sort();
        std::fs::create_dir_all(out.join(STATES))?;
        for name in names {
            if !name.to_string_lossy().ends_with(".json") {
                continue;
            }
            let bytes = std::fs::read(from.join(&name))
                .with_context(|| format!("merge: cannot read {}", from.join(&name).display()))?;
            write_atomic(&out.join(STATES).join(&name), &bytes)?;
        }
    }
    Ok(())
}

/// map.json, map.csv and the figures (into `dir` when given) from the spec and the
/// columns alone; returns the JSON document and the result.
pub fn finish(
    dir: Option<&Path>,
    spec: &MapSpec,
    columns: &[Column],
) -> anyhow::Result<(String, MapResult)> {
    let result = MapResult::new(
        spec.speeds_rad_s.clone(),
        spec.wobs_N.clone(),
        &spec.options(),
        columns.iter().map(|c| (c.wob_max_N, c.rows.clone())),
    );
    let json = to_json(&Output::new("map", &spec.inputs, &result))?;
    let Some(dir) = dir else {
        return Ok((json, result));
    };
    write_atomic(&dir.join("map.json"), json.as_bytes())?;
    write_atomic(&dir.join("map.csv"), to_csv(&result.points)?.as_bytes())?;
    let units = UnitSystem::parse(&spec.units)
        .ok_or_else(|| anyhow::anyhow!("unit system {:?} in the map spec", spec.units))?;
    let (class, severity) = (
        class_figure(&result, units),
        severity_figure(&result, units),
    );
    write_staged(dir, |stage| {
        class.write(&stage.join("map_class"))?;
        severity.write(&stage.join("map_severity"))?;
        Ok(())
    })?;
    crate::common::wrote(format!(
        "{}/{{map.json, map.csv, map_class.png, map_class.svg, map_severity.png, \
         map_severity.svg}}",
        dir.display()
    ));
    Ok((json, result))
}
