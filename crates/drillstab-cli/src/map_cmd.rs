//! `drillstab map`: the attractors of the nonlinear model over a (speed, WOB) grid
//! (docs/model.md#nonlinear-maps), two simulations per point, with the linear boundary.
//!
//! Work and files. A speed is one unit of work (its points depend on each other through
//! the warm starts, the speeds do not). Each finished speed is written at once and
//! atomically to `DIR/columns/speed_NNNN.json` (its rows, W0_max at that speed, and the
//! key of the run's specification), so a killed run loses at most the speeds in progress
//! and `--resume` computes only the missing ones. When every speed is there, the outputs
//! are made from the column files alone — map.json, map.csv and the figures — the same
//! bytes whether the speeds were computed in one run, resumed, or in shards and merged.

use crate::common::{quantity, quantity_range, write_atomic, write_staged, OutLock, ParamsArg};
use crate::input_error;
use anyhow::Context;
use drillstab::analysis::wob_limit::{wob_limit_with, WobLimitOptions};
use drillstab::nonlinear::{map_speed, NonlinearOptions};
use drillstab::report::nonlinear_figures::{class_figure, severity_figure};
use drillstab::report::records::{to_csv, to_json, ClassCounts, MapResult, MapRow, Output};
use drillstab::sim::SimOptions;
use drillstab::units::Dimension;
use drillstab::DrillingModel;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

/// Options of every nonlinear run (map and sweep).
#[derive(clap::Args, Clone, Debug)]
pub struct RunArgs {
    /// The longest simulated time of one run, e.g. "200 s" (a run stops earlier once its
    /// attractor is identified).
    #[arg(long, default_value = "200 s")]
    pub max_time: String,
    /// The small kick of the bit speed, as a fraction of the rotary speed (0 < k ≤ 0.5).
    #[arg(long, default_value_t = 0.01)]
    pub kick: f64,
    /// Integration steps per shortest period of the model (8..=200).
    #[arg(long, default_value_t = 40.0)]
    pub points_per_period: f64,
}

impl RunArgs {
    /// The checked options.
    pub fn options(&self) -> anyhow::Result<NonlinearOptions> {
        let max_time = quantity("--max-time", &self.max_time, Dimension::Time)?;
        if !(max_time > 0.0 && max_time <= 1e4) {
            return Err(input_error(format!(
                "--max-time {:?}: must be a time > 0 and at most 10000 s (e.g. \"200 s\")",
                self.max_time
            )));
        }
        if !(self.kick > 0.0 && self.kick <= 0.5) {
            return Err(input_error(format!(
                "--kick {}: must be a fraction of the rotary speed in (0, 0.5] (default 0.01)",
                self.kick
            )));
        }
        if !(8.0..=200.0).contains(&self.points_per_period) {
            return Err(input_error(format!(
                "--points-per-period {}: must be in 8..=200 (default 40)",
                self.points_per_period
            )));
        }
        Ok(NonlinearOptions {
            sim: SimOptions {
                output_rows: 1,
                points_per_period: self.points_per_period,
                ..SimOptions::default()
            },
            max_time,
            kick: self.kick,
            ..NonlinearOptions::default()
        })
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
    #[arg(long, default_value = "16x12")]
    grid: String,
    #[command(flatten)]
    run: RunArgs,
    /// Output directory.
    #[arg(long, default_value = "map")]
    out: PathBuf,
    /// Continue an interrupted run in --out: the speeds already in DIR/columns are kept.
    #[arg(long)]
    resume: bool,
    /// Print map.json on stdout.
    #[arg(long)]
    json: bool,
}

/// Everything the map's result depends on (`DIR/map_spec.json`); its CRC keys the column
/// files.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
}

/// One finished speed (`DIR/columns/speed_NNNN.json`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Column {
    /// CRC-32 of the spec text.
    pub key: u32,
    pub index: usize,
    /// W0_max at this speed [N] (None: not found below the ceiling).
    pub wob_max_N: Option<f64>,
    pub rows: Vec<MapRow>,
}

/// (start, end) of `n` evenly spaced values from `lo` to `hi` (one value: `lo`).
fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if n == 1 {
                lo
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// "NxM" → (N, M), each in 1..=256, N·M ≤ 16384.
fn parse_grid(text: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || {
        input_error(format!(
            "--grid {text:?}: expected SPEEDSxWOBS with each count in 1..=256 and at most 16384 \
             points, e.g. \"16x12\""
        ))
    };
    let (a, b) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let n: usize = a.trim().parse().map_err(|_| bad())?;
    let m: usize = b.trim().parse().map_err(|_| bad())?;
    if !(1..=256).contains(&n) || !(1..=256).contains(&m) || n * m > 16384 {
        return Err(bad());
    }
    Ok((n, m))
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
    let wf = model.bit.wearflat_force();
    if wob.0 <= wf {
        return Err(input_error(format!(
            "--wob {:?}: starts at or below the wearflat load a·σ·ℓ = {:.3} kN, where the bit \
             does not cut; start the range above it",
            args.wob,
            wf / 1e3
        )));
    }
    Ok((linspace(speed.0, speed.1, n), linspace(wob.0, wob.1, m)))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let params = args.params.load()?;
    let model = crate::common::build_model(&params)?;
    let (speeds, wobs) = grid(&args, &model)?;
    let options = args.run.options()?;
    let spec = MapSpec {
        inputs: serde_json::to_value(args.params.inputs(&model))?,
        parameters: params.to_json_value(),
        speeds_rad_s: speeds.clone(),
        wobs_N: wobs.clone(),
        max_time_s: options.max_time,
        kick_fraction: options.kick,
        points_per_period: options.sim.points_per_period,
    };
    let stop = crate::chart_cmd::stop_flag()?;
    let _lock = OutLock::acquire("--out", &args.out, "map")?;
    let (key, done) = prepare(&args.out, &spec, args.resume)?;
    let todo: Vec<usize> = (0..speeds.len()).filter(|i| !done.contains(i)).collect();
    let pb = crate::common::bar("map (speeds)", todo.len() as u64);
    let computed = todo
        .par_iter()
        .map(|&i| -> anyhow::Result<()> {
            if stop.load(Ordering::Relaxed) {
                return Ok(());
            }
            let column = compute_column(&model, &spec, key, i, &options)?;
            write_column(&args.out, &column)?;
            pb.inc(1);
            Ok(())
        })
        .collect::<anyhow::Result<Vec<()>>>();
    pb.finish_and_clear();
    computed?;
    if stop.load(Ordering::Relaxed) {
        return Err(crate::chart_cmd::Interrupted(format!(
            "interrupted: the finished speeds are saved in {}; continue with the same \
             command and --resume",
            args.out.join("columns").display()
        ))
        .into());
    }
    let columns = read_columns(&args.out, &spec, key)?;
    let (json, result) = finish(&args.out, &spec, &columns)?;
    if args.json {
        print!("{json}");
    } else {
        let c = &result.classes;
        println!(
            "map of {} points ({} speeds x {} WOBs): {} stable, {} bistable, {} unstable, {} \
             undecided",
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

/// Writes the spec and returns its key and the speeds already done: with `resume`, the
/// column files of the same spec (a spec of another map is refused); without, none (the
/// old column files are removed).
fn prepare(
    dir: &Path,
    spec: &MapSpec,
    resume: bool,
) -> anyhow::Result<(u32, std::collections::BTreeSet<usize>)> {
    let spec_path = dir.join("map_spec.json");
    let text = serde_json::to_string_pretty(spec)? + "\n";
    let key = crc32fast::hash(text.as_bytes());
    let columns = dir.join("columns");
    let mut done = std::collections::BTreeSet::new();
    if resume {
        if let Ok(old) = std::fs::read_to_string(&spec_path) {
            if old != text {
                return Err(input_error(format!(
                    "--resume: {} was made with other ranges, grid, options or parameters; \
                     use another --out or drop --resume",
                    dir.display()
                )));
            }
        }
        done = read_columns_partial(dir, key)?.into_iter().map(|c| c.index).collect();
    } else if columns.exists() {
        std::fs::remove_dir_all(&columns)
            .with_context(|| format!("cannot clear {}", columns.display()))?;
    }
    std::fs::create_dir_all(&columns)
        .with_context(|| format!("cannot create {}", columns.display()))?;
    write_atomic(&spec_path, text.as_bytes())?;
    Ok((key, done))
}

/// Speed `index`: W0_max there and the map points in ascending WOB.
pub fn compute_column(
    model: &DrillingModel,
    spec: &MapSpec,
    key: u32,
    index: usize,
    options: &NonlinearOptions,
) -> anyhow::Result<Column> {
    let w = spec.speeds_rad_s[index];
    let limit = wob_limit_with(model, w, &WobLimitOptions::default())
        .map_err(crate::common::model_error)?;
    let nodes = map_speed(model, w, &spec.wobs_N, options)
        .with_context(|| format!("map at {w} rad/s"))?;
    Ok(Column {
        key,
        index,
        wob_max_N: limit.wob(),
        rows: nodes.iter().map(MapRow::of).collect(),
    })
}

fn column_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("columns").join(format!("speed_{index:04}.json"))
}

/// Writes a column atomically (numbers as in every JSON document of the tool).
pub fn write_column(dir: &Path, column: &Column) -> anyhow::Result<()> {
    write_atomic(&column_path(dir, column.index), to_json(column)?.as_bytes())
}

/// The column files of `dir` with this key (others — another spec, cut short — are
/// skipped).
fn read_columns_partial(dir: &Path, key: u32) -> anyhow::Result<Vec<Column>> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir.join("columns")) else {
        return Ok(out);
    };
    for e in entries {
        let path = e?.path();
        let column: Option<Column> = std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        if let Some(c) = column.filter(|c| c.key == key) {
            if column_path(dir, c.index) == path {
                out.push(c);
            }
        }
    }
    out.sort_by_key(|c| c.index);
    Ok(out)
}

/// Every column of the spec, in speed order; an error names the first missing one.
pub fn read_columns(dir: &Path, spec: &MapSpec, key: u32) -> anyhow::Result<Vec<Column>> {
    let columns = read_columns_partial(dir, key)?;
    let n = spec.speeds_rad_s.len();
    if let Some(missing) = (0..n).find(|&i| columns.get(i).is_none_or(|c| c.index != i)) {
        anyhow::bail!(
            "{}: speed {missing} of {n} is missing; run the map again with --resume",
            dir.join("columns").display()
        );
    }
    Ok(columns)
}

/// map.json, map.csv and the figures from the spec and the columns alone; returns the
/// JSON document and the result.
pub fn finish(
    dir: &Path,
    spec: &MapSpec,
    columns: &[Column],
) -> anyhow::Result<(String, MapResult)> {
    let points: Vec<MapRow> = columns.iter().flat_map(|c| c.rows.clone()).collect();
    let result = MapResult {
        speeds_rad_s: spec.speeds_rad_s.clone(),
        wobs_N: spec.wobs_N.clone(),
        max_time_s: spec.max_time_s,
        kick_fraction: spec.kick_fraction,
        points_per_period: spec.points_per_period,
        classes: ClassCounts::of(&points),
        wob_max_N: columns.iter().map(|c| c.wob_max_N).collect(),
        points,
    };
    let json = to_json(&Output::new("map", &spec.inputs, &result))?;
    write_atomic(&dir.join("map.json"), json.as_bytes())?;
    write_atomic(&dir.join("map.csv"), to_csv(&result.points)?.as_bytes())?;
    let units = crate::common::units();
    let (class, severity) = (class_figure(&result, units), severity_figure(&result, units));
    write_staged(dir, |stage| {
        class.write(&stage.join("map_class"))?;
        severity.write(&stage.join("map_severity"))?;
        Ok(())
    })?;
    crate::common::wrote(format!(
        "{}/{{map.json, map.csv, map_class.png, map_class.svg, map_severity.png, map_severity.svg}}",
        dir.display()
    ));
    Ok((json, result))
}
