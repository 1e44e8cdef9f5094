//! `drillstab chart`: the stability chart in the (rotary speed, WOB) plane.

use crate::common::{progress, quantity, quantity_range, ParamsArg, RPM_PER_RAD_S};
use crate::input_error;
use anyhow::Context;
use drillstab::analysis::chart::{
    trace_chart, Chart, ChartNode, ChartSpec, NodeValue, POINTS_HEADER,
};
use drillstab::report::figures::chart_figure;
use drillstab::units::Dimension;
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    params: ParamsArg,
    /// Rotary-speed range, e.g. "10 rpm..300 rpm".
    #[arg(long, default_value = "10 rpm..300 rpm")]
    speed: String,
    /// WOB range, e.g. "1 kN..300 kN" (below the wearflat load the bit does not cut).
    #[arg(long, default_value = "1 kN..300 kN")]
    wob: String,
    /// Cells per axis of the coarse grid.
    #[arg(long, default_value_t = 16)]
    coarse: u32,
    /// Refinement levels: the boundary is resolved on coarse·2^levels cells per axis.
    #[arg(long, default_value_t = 4)]
    levels: u32,
    /// Output directory.
    #[arg(long, default_value = "chart")]
    out: PathBuf,
    /// Continue an interrupted run in --out: nodes already in points.csv are not recomputed.
    #[arg(long)]
    resume: bool,
    /// Mark an operating point: its rotary speed (with --mark-wob).
    #[arg(long, requires = "mark_wob")]
    mark_speed: Option<String>,
    /// Mark an operating point: its WOB (with --mark-speed).
    #[arg(long, requires = "mark_speed")]
    mark_wob: Option<String>,
}

/// The nodes of an earlier run's points.csv.
fn read_known(path: &Path) -> anyhow::Result<BTreeMap<(u32, u32), NodeValue>> {
    let file = std::fs::File::open(path)
        .map_err(|e| input_error(format!("--resume: cannot read {}: {e}", path.display())))?;
    let mut known = BTreeMap::new();
    for (k, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line?;
        if k == 0 {
            if line != POINTS_HEADER {
                return Err(input_error(format!(
                    "--resume: {} is not a drillstab points.csv",
                    path.display()
                )));
            }
            continue;
        }
        // a line cut short by the interruption is dropped and recomputed
        let Some(n) = ChartNode::from_csv_row(&line) else {
            continue;
        };
        known.insert((n.i, n.j), n.value);
    }
    Ok(known)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let p = args.params.load()?;
    let speed = quantity_range("--speed", &args.speed, Dimension::AngularVelocity)?;
    let wob = quantity_range("--wob", &args.wob, Dimension::Force)?;
    if speed.0 <= 0.0 {
        return Err(input_error(format!(
            "--speed {:?}: rotary speeds must be > 0",
            args.speed
        )));
    }
    if !(2..=256).contains(&args.coarse) || args.levels > 8 {
        return Err(input_error(
            "--coarse must be in 2..=256 and --levels in 0..=8",
        ));
    }
    let mark = match (&args.mark_speed, &args.mark_wob) {
        (Some(s), Some(w)) => Some((
            quantity("--mark-speed", s, Dimension::AngularVelocity)?,
            quantity("--mark-wob", w, Dimension::Force)?,
        )),
        _ => None,
    };
    let spec = ChartSpec {
        speed,
        wob,
        coarse_cells: args.coarse,
        levels: args.levels,
    };
    let model = crate::common::build_model(&p)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| input_error(format!("--out {}: {e}", args.out.display())))?;

    // the spec is stored beside the points so a resume can check it is the same chart
    let spec_path = args.out.join("chart_spec.json");
    let spec_json = serde_json::json!({
        "speed_rad_s": [speed.0, speed.1], "wob_N": [wob.0, wob.1],
        "coarse": args.coarse, "levels": args.levels, "params": p.to_json_value(),
    });
    let points_path = args.out.join("points.csv");
    let known = if args.resume && points_path.exists() {
        let old: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&spec_path).unwrap_or_default())
                .map_err(|_| {
                    input_error(format!(
                        "--resume: {} is missing or unreadable",
                        spec_path.display()
                    ))
                })?;
        if old != spec_json {
            return Err(input_error(format!(
                "--resume: {} was made with other ranges, resolution or parameters; use another --out or drop --resume",
                args.out.display()
            )));
        }
        read_known(&points_path)?
    } else {
        BTreeMap::new()
    };
    std::fs::write(&spec_path, serde_json::to_string_pretty(&spec_json)?)?;
    // rewrite the kept rows (a partial last line is dropped), then append as we go
    let mut out = std::io::BufWriter::new(std::fs::File::create(&points_path)?);
    writeln!(out, "{POINTS_HEADER}")?;
    for (&(i, j), v) in &known {
        let n = ChartNode {
            i,
            j,
            speed: spec.speed_at(i),
            wob: spec.wob_at(j),
            value: *v,
        };
        writeln!(out, "{}", n.csv_row())?;
    }
    out.flush()?;

    faer::set_global_parallelism(faer::Par::Seq);
    let pb = progress("stability chart");
    pb.set_position(0);
    let chart = trace_chart(
        &spec,
        &known,
        |s, w| {
            let r = model.chart_node(s, w).map_err(anyhow::Error::from);
            pb.inc(1);
            r
        },
        |batch| -> anyhow::Result<()> {
            for n in batch {
                writeln!(out, "{}", n.csv_row())?;
            }
            out.flush()?;
            Ok(())
        },
    )
    .context("stability chart")?;
    pb.finish_and_clear();
    drop(out);

    write_boundary(&args.out, &chart)?;
    chart_figure(&chart, mark, model.bit.wearflat_force()).write(&args.out.join("chart"))?;
    let fine = spec.finest_cells() + 1;
    println!(
        "chart: {} nodes ({} computed now) against {} of a brute-force {fine}x{fine} grid; {} boundary polylines",
        chart.nodes.len(),
        chart.evaluations,
        fine * fine,
        chart.boundary.len()
    );
    crate::common::wrote(format!(
        "{}/{{points.csv, boundary.csv, boundary.json, chart.png, chart.svg}}",
        args.out.display()
    ));
    Ok(())
}

fn write_boundary(dir: &Path, chart: &Chart) -> anyhow::Result<()> {
    let mut csv = String::from("polyline,speed_rpm,speed_rad_s,wob_kN\n");
    let mut json = Vec::new();
    for (k, line) in chart.boundary.iter().enumerate() {
        for &(s, w) in line {
            csv.push_str(&format!("{k},{},{s},{}\n", s * RPM_PER_RAD_S, w / 1e3));
        }
        json.push(serde_json::json!({
            "speed_rad_s": line.iter().map(|p| p.0).collect::<Vec<_>>(),
            "wob_N": line.iter().map(|p| p.1).collect::<Vec<_>>(),
        }));
    }
    std::fs::write(dir.join("boundary.csv"), csv)?;
    std::fs::write(
        dir.join("boundary.json"),
        serde_json::to_string_pretty(
            &serde_json::json!({"units": {"speed": "rad/s", "wob": "N"}, "polylines": json}),
        )?,
    )?;
    Ok(())
}
