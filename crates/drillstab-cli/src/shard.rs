//! Sharding: `--shard i/N` splits a command's work into N deterministic parts, each
//! computed into its own `--out` directory (on one machine or many), and
//! `drillstab merge OUT DIR...` assembles them into exactly the files an unsharded run
//! writes, byte for byte (docs/sharding.md).
//!
//! # The model
//!
//! A sharded command describes its run by a **spec** (everything the result depends on: the
//! `inputs` echo, the parameter set, the command's own options, the unit system of the
//! figures, the drillstab version) and splits its work into **units** numbered
//! `0..units(spec)`. Each unit produces one **row** (a serde value). Shard `i/N` owns the
//! units `u` with `u % N == i - 1` ([`Shard::owns`]: round-robin, so neighbouring units,
//! which often cost alike, land on different shards).
//!
//! The unsharded run takes the same path as a merge: every unit is computed, each row is
//! encoded to its JSON line and decoded again, the spec likewise, and the command's
//! `finish` turns (spec, rows in unit order) into its files. A merge reads the same lines
//! from the shard directories, so `finish` sees identical values either way: that is why
//! the merged files are byte-identical.
//!
//! # A shard directory
//!
//! - `shard.json`, the manifest: `{"schema": "drillstab.shard.v1", "command": "study",
//!   "shard": "2/3", "units": 18, "spec": {...}, "complete": false|true}`, written
//!   atomically when the shard starts (`complete: false`) and again when its last unit is
//!   saved (`complete: true`);
//! - `rows.jsonl`: one line `{"unit": U, "row": {...}}` per computed unit, appended (and
//!   synced) as each unit finishes, so an interrupted shard keeps what it computed; with
//!   `--resume` it continues (a cut-short last line is dropped and recomputed).
//!
//! No figures: those come from `finish` in the unsharded run or the merge.
//!
//! # Plugging in a command
//!
//! 1. Implement [`ShardedCommand`]: `NAME`, the `Spec` type (serde; everything the result
//!    depends on), the `Row` type (serde; floats as [`ExactF64`] when they must come back
//!    bit for bit), `units(spec)`, `compute(spec, units, sink)` (computes the given units,
//!    in parallel if it likes, calling `sink(unit, row)` as each one is ready; in a shard
//!    that appends the row to `rows.jsonl` at once) and `finish(spec, rows, out, print)`
//!    (all rows in unit order → the command's files and stdout).
//! 2. In the command: validate the options, build the spec, lock `--out`, then
//!    `shard::run::<MyShards>(&spec, shard, out, resume, print, &progress)` for both the
//!    sharded and the unsharded run (`--shard` needs `--out`: check it first).
//! 3. Register the merge, one line in [`REGISTRY`]:
//!
//! ```ignore
//! pub const REGISTRY: &[(&str, MergeFn)] = &[
//!     ("study", merge_as::<crate::limit_cmd::StudyShards>),
//!     ("map", crate::map_cmd::merge),
//! ];
//! ```

use crate::input_error;
use anyhow::Context;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Name and version of the manifest's schema.
pub const MANIFEST_SCHEMA: &str = "drillstab.shard.v1";
/// The manifest's file name in a shard directory.
pub const MANIFEST: &str = "shard.json";
/// The rows' file name in a shard directory.
pub const ROWS: &str = "rows.jsonl";
/// The largest shard count accepted.
pub const MAX_SHARDS: usize = 10_000;

/// `--shard i/N`: the `index`-th (1-based) of `count` parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Shard {
    /// i, 1 ≤ i ≤ N.
    pub index: usize,
    /// N, 1 ≤ N ≤ [`MAX_SHARDS`].
    pub count: usize,
}

impl Shard {
    /// Parses `i/N` given to `option`; anything else is an input error (exit 2) naming the
    /// option, the value and what is accepted.
    pub fn parse(option: &str, text: &str) -> anyhow::Result<Self> {
        let accepted = format!(
            "accepted: i/N with whole numbers 1 <= i <= N <= {MAX_SHARDS}, e.g. {option} 2/8 \
             (the 2nd of 8 shards)"
        );
        let parsed = text.trim().split_once('/').and_then(|(i, n)| {
            Some((
                i.trim().parse::<usize>().ok()?,
                n.trim().parse::<usize>().ok()?,
            ))
        });
        let Some((index, count)) = parsed else {
            return Err(input_error(format!(
                "{option} {text:?}: not i/N; {accepted}"
            )));
        };
        if count == 0 || count > MAX_SHARDS {
            return Err(input_error(format!(
                "{option} {text:?}: the shard count N = {count} is out of range; {accepted}"
            )));
        }
        if index == 0 || index > count {
            return Err(input_error(format!(
                "{option} {text:?}: the shard index i = {index} must be from 1 to N = {count}; \
                 {accepted}"
            )));
        }
        Ok(Shard { index, count })
    }

    /// Whether this shard computes `unit` (round-robin: `unit % N == i - 1`).
    pub fn owns(&self, unit: usize) -> bool {
        unit % self.count == self.index - 1
    }

    /// The units of `0..units` this shard computes, ascending.
    pub fn units(&self, units: usize) -> Vec<usize> {
        (self.index - 1..units).step_by(self.count).collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a finished run prints on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Print {
    /// The human-readable summary (as without `--json`).
    pub text: bool,
    /// The `--json` document.
    pub json: bool,
}

/// Receives each unit's row as soon as it is computed (from any worker thread).
pub type Sink<'a, R> = &'a (dyn Fn(usize, R) -> anyhow::Result<()> + Sync);

/// A command whose work can be split into shards (module documentation).
pub trait ShardedCommand {
    /// The command's name, as in `shard.json` and on the command line ("study").
    const NAME: &'static str;
    /// Everything the result depends on. Its JSON must be the same for all shards of one
    /// run and differ whenever the result would.
    type Spec: Serialize + DeserializeOwned;
    /// The result of one unit; its JSON must decode to the same value (floats: see
    /// [`ExactF64`]).
    type Row: Serialize + DeserializeOwned + Send;
    /// Whether an unsharded run with `--out` keeps its rows in `out` as shard 1/1 does
    /// (`shard.json`, `rows.jsonl`: a killed run resumes with `--resume`) and finishes from
    /// them; for long runs (default: rows in memory).
    const CHECKPOINTED: bool = false;
    /// The number of units of a run.
    fn units(spec: &Self::Spec) -> usize;
    /// Computes `units` (ascending, a subset of `0..units(spec)`), handing each row to
    /// `sink` (in any order, from any thread); `out` is the run's directory, if it has one
    /// (for files beside the rows, e.g. `map --save-states`).
    fn compute(
        spec: &Self::Spec,
        units: &[usize],
        out: Option<&Path>,
        sink: Sink<'_, Self::Row>,
    ) -> anyhow::Result<()>;
    /// Writes the outputs of the whole run into `out` (when given) from all rows in unit
    /// order, printing what `print` asks for.
    fn finish(
        spec: &Self::Spec,
        rows: Vec<Self::Row>,
        out: Option<&Path>,
        print: Print,
    ) -> anyhow::Result<()>;
}

/// The manifest `shard.json`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    schema: String,
    command: String,
    shard: String,
    units: usize,
    spec: Value,
    complete: bool,
}

/// One line of `rows.jsonl`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Line<R> {
    unit: usize,
    row: R,
}

fn encode<T: Serialize>(value: &T) -> anyhow::Result<String> {
    serde_json::to_string(value).context("encoding a shard row")
}

/// Runs `C` on `spec`: unsharded (`shard` None; outputs into `out` when given), or as one
/// shard into `out` (required then, the caller checks it), resuming an earlier run of the
/// same shard and spec with `resume`.
pub fn run<C: ShardedCommand>(
    spec: &C::Spec,
    shard: Option<Shard>,
    out: Option<&Path>,
    resume: bool,
    print: Print,
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<()> {
    // the spec as a shard or a merge sees it: through its JSON
    let spec_value = serde_json::to_value(spec).context("encoding the shard spec")?;
    let spec: C::Spec = serde_json::from_value(spec_value.clone()).context("decoding the spec")?;
    let units = C::units(&spec);
    match (shard, out) {
        (Some(shard), Some(dir)) => run_shard::<C>(
            &spec,
            &spec_value,
            units,
            shard,
            dir,
            resume,
            progress,
            true,
        ),
        (None, Some(dir)) if C::CHECKPOINTED => {
            let whole = Shard { index: 1, count: 1 };
            run_shard::<C>(
                &spec,
                &spec_value,
                units,
                whole,
                dir,
                resume,
                progress,
                false,
            )?;
            let (lines, _) = read_rows(&dir.join(ROWS))?;
            let rows = decode_rows::<C::Row>(units, lines, "the checkpointed run")?;
            C::finish(&spec, rows, out, print)
        }
        _ => {
            let all: Vec<usize> = (0..units).collect();
            let lines = std::sync::Mutex::new(BTreeMap::new());
            C::compute(&spec, &all, out, &|unit, row| {
                let text = encode(&row)?;
                lines
                    .lock()
                    .map_err(|_| anyhow::anyhow!("a worker failed"))?
                    .insert(unit, text);
                progress();
                Ok(())
            })?;
            let lines = lines
                .into_inner()
                .map_err(|_| anyhow::anyhow!("a worker failed"))?;
            let rows = decode_rows::<C::Row>(units, lines, "the unsharded run")?;
            C::finish(&spec, rows, out, print)
        }
    }
}

/// All rows in unit order from their JSON texts; every unit of `0..units` must be there.
fn decode_rows<R: DeserializeOwned>(
    units: usize,
    lines: BTreeMap<usize, String>,
    whence: &str,
) -> anyhow::Result<Vec<R>> {
    if lines.len() != units || lines.keys().next_back().is_some_and(|&u| u >= units) {
        anyhow::bail!(
            "{whence}: {} of {units} units computed (this is a bug)",
            lines.len()
        );
    }
    lines
        .into_values()
        .map(|t| serde_json::from_str(&t).context("decoding a shard row"))
        .collect()
}

fn write_manifest(dir: &Path, m: &Manifest) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(m)?;
    text.push('\n');
    crate::common::write_atomic(&dir.join(MANIFEST), text.as_bytes())
}

fn read_manifest(dir: &Path) -> anyhow::Result<Option<Manifest>> {
    let path = dir.join(MANIFEST);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(input_error(format!("cannot read {}: {e}", path.display()))),
    };
    let m: Manifest = serde_json::from_str(&text).map_err(|e| {
        input_error(format!(
            "{}: not a shard manifest of this drillstab version ({e})",
            path.display()
        ))
    })?;
    if m.schema != MANIFEST_SCHEMA {
        return Err(input_error(format!(
            "{}: schema {:?}, this drillstab reads {MANIFEST_SCHEMA:?}",
            path.display(),
            m.schema
        )));
    }
    Ok(Some(m))
}

/// The rows of `rows.jsonl` as (unit → JSON text of the row), with the line numbers of the
/// lines that do not parse (a cut-short last line after an interruption).
fn read_rows(path: &Path) -> anyhow::Result<(BTreeMap<usize, String>, Vec<usize>)> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(input_error(format!("cannot read {}: {e}", path.display()))),
    };
    let mut rows = BTreeMap::new();
    let mut bad = Vec::new();
    for (i, line) in text.lines().enumerate() {
        match serde_json::from_str::<Line<Value>>(line) {
            Ok(l) => {
                if rows
                    .insert(l.unit, serde_json::to_string(&l.row)?)
                    .is_some()
                {
                    return Err(input_error(format!(
                        "{} line {}: unit {} appears twice",
                        path.display(),
                        i + 1,
                        l.unit
                    )));
                }
            }
            Err(_) => bad.push(i + 1),
        }
    }
    Ok((rows, bad))
}

/// Computes the units of `shard` into `dir` (`announce`: say so on stderr).
#[allow(clippy::too_many_arguments)]
fn run_shard<C: ShardedCommand>(
    spec: &C::Spec,
    spec_value: &Value,
    units: usize,
    shard: Shard,
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn() + Sync),
    announce: bool,
) -> anyhow::Result<()> {
    use std::io::Write;
    let rows_path = dir.join(ROWS);
    let mut done = BTreeMap::new();
    if resume {
        if let Some(m) = read_manifest(dir)? {
            let same =
                m.command == C::NAME && m.shard == shard.to_string() && &m.spec == spec_value;
            if !same {
                return Err(input_error(format!(
                    "--resume: {} holds shard {} of another `{}` run{}; use another --out or \
                     drop --resume",
                    dir.display(),
                    m.shard,
                    m.command,
                    first_difference(&m.spec, spec_value, "spec")
                        .map_or(String::new(), |d| format!(" ({d})"))
                )));
            }
            let (rows, bad) = read_rows(&rows_path)?;
            if !bad.is_empty() && !crate::common::quiet() {
                eprintln!(
                    "note: --resume: dropped {} unreadable line(s) of {} (cut short), \
                     recomputing them",
                    bad.len(),
                    rows_path.display()
                );
            }
            done = rows
                .into_iter()
                .filter(|(u, _)| *u < units && shard.owns(*u))
                .collect();
        }
    }
    let mut manifest = Manifest {
        schema: MANIFEST_SCHEMA.to_string(),
        command: C::NAME.to_string(),
        shard: shard.to_string(),
        units,
        spec: spec_value.clone(),
        complete: false,
    };
    write_manifest(dir, &manifest)?;
    // the rows kept, rewritten whole (atomically); new rows are appended to it
    let mut kept = String::new();
    for (u, row) in &done {
        kept.push_str(&format!("{{\"unit\":{u},\"row\":{row}}}\n"));
    }
    crate::common::write_atomic(&rows_path, kept.as_bytes())?;
    let todo: Vec<usize> = shard
        .units(units)
        .into_iter()
        .filter(|u| !done.contains_key(u))
        .collect();
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&rows_path)
        .with_context(|| format!("cannot write {}", rows_path.display()))?;
    let file = std::sync::Mutex::new(file);
    C::compute(spec, &todo, Some(dir), &|unit, row| {
        let mut line = encode(&Line { unit, row })?;
        line.push('\n');
        let mut f = file
            .lock()
            .map_err(|_| anyhow::anyhow!("a worker failed"))?;
        // one write per line, synced: an interruption loses at most the line being written
        f.write_all(line.as_bytes())
            .and_then(|_| f.sync_data())
            .with_context(|| format!("cannot write {}", rows_path.display()))?;
        progress();
        Ok(())
    })?;
    let (rows, bad) = read_rows(&rows_path)?;
    let missing = shard
        .units(units)
        .iter()
        .filter(|u| !rows.contains_key(u))
        .count();
    if missing > 0 || !bad.is_empty() {
        anyhow::bail!(
            "{}: {missing} unit(s) of shard {shard} missing after the run (this is a bug)",
            rows_path.display()
        );
    }
    manifest.complete = true;
    write_manifest(dir, &manifest)?;
    if !announce {
        return Ok(());
    }
    crate::common::wrote(format!(
        "{}/{{{MANIFEST}, {ROWS}}}: shard {shard} of `{}`, {} of {units} units ({} computed \
         now); assemble with `drillstab merge OUT DIR...`",
        dir.display(),
        C::NAME,
        shard.units(units).len(),
        todo.len()
    ));
    Ok(())
}

/// The first place where two JSON values differ, as "PATH: A vs B" (None when equal).
pub fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    let show = |v: &Value| {
        let t = v.to_string();
        if t.chars().count() > 120 {
            format!("{}…", t.chars().take(120).collect::<String>())
        } else {
            t
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let p = format!("{path}.{k}");
                match y.get(k) {
                    Some(vb) => {
                        if let Some(d) = first_difference(va, vb, &p) {
                            return Some(d);
                        }
                    }
                    None => return Some(format!("{p}: {} vs (absent)", show(va))),
                }
            }
            y.iter()
                .find(|(k, _)| !x.contains_key(*k))
                .map(|(k, vb)| format!("{path}.{k}: (absent) vs {}", show(vb)))
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(d) = first_difference(va, vb, &format!("{path}[{i}]")) {
                    return Some(d);
                }
            }
            (x.len() != y.len())
                .then(|| format!("{path}: {} entries vs {} entries", x.len(), y.len()))
        }
        _ => (a != b).then(|| format!("{path}: {} vs {}", show(a), show(b))),
    }
}

/// `drillstab merge OUT DIR...`
#[derive(clap::Args)]
pub struct MergeArgs {
    /// Directory for the merged outputs (the files an unsharded run writes into --out; its
    /// figures in the --units the shards were run with).
    #[arg(value_name = "OUT")]
    out: PathBuf,
    /// The shard directories (each a `--shard i/N --out DIR` of the same run), in any order.
    #[arg(value_name = "DIR", required = true, num_args = 1..)]
    dirs: Vec<PathBuf>,
}

/// One shard directory given to `merge`.
pub struct ShardDir {
    /// The directory.
    pub dir: PathBuf,
    shard: Shard,
    manifest: Manifest,
}

/// `drillstab merge`: checks that the directories are the complete set of shards of one
/// run, then hands them to the command's merge (the registry).
pub fn merge(args: MergeArgs) -> anyhow::Result<()> {
    let mut shards: Vec<ShardDir> = Vec::new();
    for dir in &args.dirs {
        let Some(manifest) = read_manifest(dir)? else {
            return Err(input_error(format!(
                "merge: {} has no {MANIFEST}: not the --out of a `--shard i/N` run (or the \
                 shard has not started)",
                dir.display()
            )));
        };
        let shard = Shard::parse("shard", &manifest.shard)
            .map_err(|e| input_error(format!("merge: {}/{MANIFEST}: {e}", dir.display())))?;
        shards.push(ShardDir {
            dir: dir.clone(),
            shard,
            manifest,
        });
    }
    let first = &shards[0];
    for s in &shards[1..] {
        let (a, b) = (&first.manifest, &s.manifest);
        let names = format!("{} and {}", first.dir.display(), s.dir.display());
        if a.command != b.command {
            return Err(input_error(format!(
                "merge: {names} are shards of different commands ({} vs {})",
                a.command, b.command
            )));
        }
        if let Some(d) = first_difference(&a.spec, &b.spec, "spec") {
            return Err(input_error(format!(
                "merge: {names} are shards of different runs: {d}; merge only the shards of \
                 one run (same command line and inputs)"
            )));
        }
        if first.shard.count != s.shard.count || a.units != b.units {
            return Err(input_error(format!(
                "merge: {names} split the run differently (shard {} vs {}); every shard \
                 of a run needs the same N in --shard i/N",
                first.shard, s.shard
            )));
        }
    }
    let count = first.shard.count;
    let mut by_index: BTreeMap<usize, &ShardDir> = BTreeMap::new();
    for s in &shards {
        if let Some(other) = by_index.insert(s.shard.index, s) {
            return Err(input_error(format!(
                "merge: shard {} given twice: {} and {}",
                s.shard,
                other.dir.display(),
                s.dir.display()
            )));
        }
    }
    let missing: Vec<String> = (1..=count)
        .filter(|i| !by_index.contains_key(i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(input_error(format!(
            "merge: shard{} {} missing (given: {}); a merge needs all {count} shards",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            by_index
                .keys()
                .map(|i| format!("{i}/{count}"))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    if let Some(s) = shards.iter().find(|s| !s.manifest.complete) {
        return Err(input_error(format!(
            "merge: shard {} in {} is incomplete (still running, or interrupted: continue it \
             with the same command and --resume)",
            s.shard,
            s.dir.display()
        )));
    }
    let _lock = crate::common::OutLock::acquire("OUT", &args.out, "drillstab merge")?;
    let out = std::fs::canonicalize(&args.out)?;
    for s in &shards {
        if std::fs::canonicalize(&s.dir).is_ok_and(|d| d == out) {
            return Err(input_error(format!(
                "merge: OUT {} is also a shard directory; choose another OUT",
                args.out.display()
            )));
        }
    }
    let command = first.manifest.command.clone();
    let first_dir = first.dir.clone();
    shards.sort_by_key(|s| s.shard.index);
    match REGISTRY.iter().find(|(name, _)| *name == command) {
        Some((_, merge)) => merge(&args.out, &shards),
        None => Err(input_error(format!(
            "merge: {} is a shard of `{command}`, which this drillstab cannot merge (accepted: \
             {})",
            first_dir.display(),
            REGISTRY
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// The merge of one sharded command.
pub type MergeFn = fn(&Path, &[ShardDir]) -> anyhow::Result<()>;

/// The sharded commands and their merges: one line per command.
pub const REGISTRY: &[(&str, MergeFn)] = &[
    ("study", merge_as::<crate::limit_cmd::StudyShards>),
    ("map", crate::map_cmd::merge),
];

/// The merge of one command: every shard's rows, checked against its units, in unit order,
/// then the command's `finish` into `out` (the summary on stdout).
pub fn merge_as<C: ShardedCommand>(out: &Path, shards: &[ShardDir]) -> anyhow::Result<()> {
    let spec_value = &shards[0].manifest.spec;
    let spec: C::Spec = serde_json::from_value(spec_value.clone()).map_err(|e| {
        input_error(format!(
            "merge: {}/{MANIFEST}: not a `{}` spec of this drillstab version ({e})",
            shards[0].dir.display(),
            C::NAME
        ))
    })?;
    let units = C::units(&spec);
    let mut all = BTreeMap::new();
    for s in shards {
        let path = s.dir.join(ROWS);
        let (rows, bad) = read_rows(&path)?;
        if let Some(line) = bad.first() {
            return Err(input_error(format!(
                "merge: {} line {line}: not a row (the file was altered?)",
                path.display()
            )));
        }
        if let Some(u) = rows.keys().find(|&&u| u >= units || !s.shard.owns(u)) {
            return Err(input_error(format!(
                "merge: {}: unit {u} does not belong to shard {} of {units} units",
                path.display(),
                s.shard
            )));
        }
        let owned = s.shard.units(units);
        if rows.len() != owned.len() {
            return Err(input_error(format!(
                "merge: {}: {} of the {} units of shard {} (incomplete; continue it with the \
                 same command and --resume)",
                path.display(),
                rows.len(),
                owned.len(),
                s.shard
            )));
        }
        all.extend(rows);
    }
    let rows = decode_rows::<C::Row>(units, all, "merge")?;
    C::finish(
        &spec,
        rows,
        Some(out),
        Print {
            text: true,
            json: false,
        },
    )
}

/// An f64 whose JSON form decodes to the same bits: a number when finite (shortest
/// round-trip digits), else the string "NaN", "inf" or "-inf".
#[derive(Debug, Clone, Copy)]
pub struct ExactF64(pub f64);

impl Serialize for ExactF64 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if x.is_finite() {
            s.serialize_f64(x)
        } else if x.is_nan() {
            s.serialize_str("NaN")
        } else if x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

impl<'de> Deserialize<'de> for ExactF64 {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Number(f64),
            Text(String),
        }
        match Repr::deserialize(d)? {
            Repr::Number(x) => Ok(ExactF64(x)),
            Repr::Text(t) => match t.as_str() {
                "NaN" => Ok(ExactF64(f64::NAN)),
                "inf" => Ok(ExactF64(f64::INFINITY)),
                "-inf" => Ok(ExactF64(f64::NEG_INFINITY)),
                _ => Err(serde::de::Error::custom(format!("{t:?} is not a number"))),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_own() {
        let s = Shard::parse("--shard", "2/3").unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert_eq!(s.units(8), vec![1, 4, 7]);
        assert!(s.owns(4) && !s.owns(5));
        for bad in ["0/3", "4/3", "a/b", "3", "1/0", "1/10001", "-1/3", ""] {
            assert!(Shard::parse("--shard", bad).is_err(), "{bad}");
        }
        // every unit has exactly one owner
        for n in 1..6 {
            for u in 0..20 {
                let owners = (1..=n)
                    .filter(|&i| Shard { index: i, count: n }.owns(u))
                    .count();
                assert_eq!(owners, 1);
            }
        }
    }

    #[test]
    fn exact_floats() {
        for x in [
            0.1,
            -0.0,
            1e-300,
            170570.0372479051,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            let t = serde_json::to_string(&ExactF64(x)).unwrap();
            let back: ExactF64 = serde_json::from_str(&t).unwrap();
            assert_eq!(back.0.to_bits(), x.to_bits(), "{t}");
        }
        let t = serde_json::to_string(&ExactF64(f64::NAN)).unwrap();
        assert!(serde_json::from_str::<ExactF64>(&t).unwrap().0.is_nan());
    }

    #[test]
    fn differences_name_the_path() {
        let a = serde_json::json!({"a": 1, "b": {"c": [1, 2]}});
        let b = serde_json::json!({"a": 1, "b": {"c": [1, 3]}});
        assert_eq!(
            first_difference(&a, &b, "spec").unwrap(),
            "spec.b.c[1]: 2 vs 3"
        );
        assert!(first_difference(&a, &a, "spec").is_none());
    }
}
