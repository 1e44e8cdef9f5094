//! `drillstab rop`: steady rate of penetration vs rotary speed and vs WOB (docs/model.md#steady-state),
//! with the stability verdict of every point (`drillstab::analysis::rop`).

use crate::common::{quantity, quantity_range, ParamsArg};
use crate::input_error;
use drillstab::analysis::rop::rop_curves;
use drillstab::report::figures::rop_figure;
use drillstab::report::records::{to_csv, RopRecord, RopResult};
use drillstab::units::Dimension;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    params: ParamsArg,
    /// Rotary-speed range of the ROP-vs-speed curves.
    #[arg(long, default_value = "10 rpm..300 rpm")]
    speed: String,
    /// WOB of each ROP-vs-speed curve (comma-separated).
    #[arg(long, default_value = "40 kN,80 kN,120 kN,160 kN")]
    wob_levels: String,
    /// WOB range of the ROP-vs-WOB curves.
    #[arg(long, default_value = "1 kN..300 kN")]
    wob: String,
    /// Rotary speed of each ROP-vs-WOB curve (comma-separated).
    #[arg(long, default_value = "60 rpm,120 rpm,180 rpm,240 rpm")]
    speed_levels: String,
    /// Points per curve (2 to 100000).
    #[arg(long, default_value = "61", allow_hyphen_values = true)]
    points: String,
    /// Output directory.
    #[arg(long, default_value = "rop")]
    out: PathBuf,
    /// Print the curves as JSON.
    #[arg(long)]
    json: bool,
}

fn list(option: &str, text: &str, dim: Dimension) -> anyhow::Result<Vec<f64>> {
    text.split(',')
        .map(|t| quantity(option, t.trim(), dim))
        .collect()
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let p = args.params.load()?;
    let model = crate::common::build_model(&p)?;
    let points = crate::common::parse_count("--points", &args.points, 2..=100_000)?;
    let (s0, s1) = quantity_range("--speed", &args.speed, Dimension::AngularVelocity)?;
    let (w0, w1) = quantity_range("--wob", &args.wob, Dimension::Force)?;
    let speeds = drillstab::numerics::linspace(s0, s1, points);
    let wobs = drillstab::numerics::linspace(w0, w1, points);
    let wob_levels = list("--wob-levels", &args.wob_levels, Dimension::Force)?;
    let speed_levels = list(
        "--speed-levels",
        &args.speed_levels,
        Dimension::AngularVelocity,
    )?;
    if speeds[0] <= 0.0 || speed_levels.iter().any(|&s| s <= 0.0) {
        return Err(input_error("rotary speeds must be > 0"));
    }
    for &s in speeds
        .iter()
        .take(1)
        .chain(speeds.last())
        .chain(&speed_levels)
    {
        crate::common::check_speed("--speed/--speed-levels", &format!("{s} rad/s"), s)?;
    }
    let _lock = crate::common::OutLock::acquire("--out", &args.out, "rop")?;

    let pb = crate::common::stages("rop");
    pb.set_message("steady states and W0_max at every speed of the curves");
    let curves = rop_curves(&model, &speeds, &wob_levels, &wobs, &speed_levels);
    pb.finish_and_clear();
    let curves = curves.map_err(crate::common::model_error)?;
    let (vs_speed, vs_wob) = (
        RopRecord::rows(&curves.vs_speed),
        RopRecord::rows(&curves.vs_wob),
    );
    crate::common::write_atomic(
        &args.out.join("rop_vs_speed.csv"),
        to_csv(&vs_speed)?.as_bytes(),
    )?;
    crate::common::write_atomic(
        &args.out.join("rop_vs_wob.csv"),
        to_csv(&vs_wob)?.as_bytes(),
    )?;
    let units = crate::common::units();
    crate::common::write_staged(&args.out, |stage| {
        rop_figure(
            "Steady rate of penetration vs rotary speed",
            &curves.vs_speed,
            curves.threshold.as_ref(),
            true,
            units,
        )
        .write(&stage.join("rop_vs_speed"))?;
        rop_figure(
            "Steady rate of penetration vs WOB",
            &curves.vs_wob,
            curves.threshold.as_ref(),
            false,
            units,
        )
        .write(&stage.join("rop_vs_wob"))?;
        Ok(())
    })?;
    if args.json {
        let result = RopResult {
            wearflat_force_N: curves.wearflat,
            threshold: curves.threshold.as_ref().into(),
            vs_speed,
            vs_wob,
        };
        crate::common::print_json("rop", args.params.inputs(&model), result)?;
    } else {
        let f = units.force();
        println!(
            "wearflat load W_f = {:.2} {}: no penetration at or below it",
            f.of(curves.wearflat),
            f.symbol
        );
        match &curves.threshold {
            Some(t) => println!("{}", threshold_summary(t)),
            None => println!("no threshold speed in the search range"),
        }
        let unstable = vs_speed.iter().chain(&vs_wob).filter(|r| !r.stable).count();
        println!(
            "{unstable} of {} points are unstable (dashed in the figures, stable = false in the CSV)",
            vs_speed.len() + vs_wob.len()
        );
    }
    crate::common::wrote(format!(
        "{}/{{rop_vs_speed, rop_vs_wob}}.{{csv, png, svg}}",
        args.out.display()
    ));
    Ok(())
}

/// The summary line of the threshold speed: what it says below it, from its stability
/// windows (`threshold`'s own wording): the windows below it, none at all in the range
/// walked, or that the windows were not found (then no claim about the speeds below).
fn threshold_summary(t: &drillstab::Threshold) -> String {
    let rpm = drillstab::report::units::RPM_PER_RAD_S;
    let head = format!("threshold speed {:.2} rpm", t.rotary_speed * rpm);
    let Some(w) = &t.windows else {
        return format!(
            "{head}: the stability windows below it were not found; wob-limit and chart give \
             W0_max per speed"
        );
    };
    let within = drillstab::report::figures::stability_windows(w);
    if within.is_empty() {
        return format!(
            "{head}: no stability window below it: steady drilling is unstable at small WOB \
             (W0 -> W_f+) at every speed from {:.2} rpm up to it",
            w.range.0 * rpm
        );
    }
    let list: Vec<String> = within
        .iter()
        .map(|i| format!("{:.2}-{:.2} rpm", i.0 * rpm, i.1 * rpm))
        .collect();
    format!(
        "{head}: below it steady drilling is unstable at small WOB except in the stability \
         window{} {} (shaded in rop_vs_speed; wob-limit gives W0_max there)",
        if within.len() == 1 { "" } else { "s" },
        list.join(", ")
    )
}
