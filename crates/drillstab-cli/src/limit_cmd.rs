//! `drillstab wob-limit` and `drillstab threshold` (MODEL.md §7.7, §15).

use crate::common::ParamsArg;
use crate::input_error;
use anyhow::Context;
use drillstab::analysis::wob_limit::{
    threshold_speed, wob_limits, LimitMethod, WobLimit, WobLimitOptions, WobMax,
};
use drillstab::analysis::DrillingModel;
use drillstab::units::{parse_quantity, parse_range, Dimension};
use serde_json::{json, Value};
use std::f64::consts::PI;

const RPM: f64 = 30.0 / PI;

#[derive(clap::Args)]
pub struct WobLimitArgs {
    /// Rotary speed, e.g. "20 rad/s" or "120 rpm", or a range "10 rpm..300 rpm" (evenly
    /// spaced, see --points). Repeat for several.
    #[arg(long, required = true, value_name = "SPEED")]
    speed: Vec<String>,
    /// Number of speeds in each range given to --speed (>= 2).
    #[arg(long, default_value_t = 50)]
    points: usize,
    /// Largest WOB searched, e.g. "600 kN"; default: the string weight m·g.
    #[arg(long, value_name = "WOB")]
    ceiling: Option<String>,
    /// Characteristic route only: skip the SDM confirmation (faster).
    #[arg(long)]
    no_confirm: bool,
    /// Print a JSON array, one object per speed.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    params: ParamsArg,
}

#[derive(clap::Args)]
pub struct ThresholdArgs {
    /// Print JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    params: ParamsArg,
}

fn parse_speed(option: &str, text: &str) -> anyhow::Result<f64> {
    let v = parse_quantity(text, Dimension::AngularVelocity)
        .map_err(|e| input_error(format!("{option} {text:?}: {e}")))?;
    if v.is_nan() || v <= 0.0 {
        return Err(input_error(format!(
            "{option} {text:?}: a rotary speed must be > 0 (e.g. \"20 rad/s\", \"120 rpm\")"
        )));
    }
    Ok(v)
}

/// The speeds of all --speed values, in the order given [rad/s].
fn speeds(values: &[String], points: usize) -> anyhow::Result<Vec<f64>> {
    let mut out = Vec::new();
    for text in values {
        if !text.contains("..") {
            out.push(parse_speed("--speed", text)?);
            continue;
        }
        let (a, b) =
            parse_range(text).map_err(|e| input_error(format!("--speed {text:?}: {e}")))?;
        let (lo, hi) = (parse_speed("--speed", &a)?, parse_speed("--speed", &b)?);
        if points < 2 {
            return Err(input_error(format!(
                "--points {points}: a range needs at least 2 points"
            )));
        }
        if hi <= lo {
            return Err(input_error(format!(
                "--speed {text:?}: the upper end must exceed the lower end (FROM..TO, e.g. \"10 rpm..300 rpm\")"
            )));
        }
        out.extend((0..points).map(|i| lo + (hi - lo) * i as f64 / (points - 1) as f64));
    }
    Ok(out)
}

fn status(l: &WobLimit) -> &'static str {
    match l.wob_max {
        WobMax::Limit { .. } => "limit",
        WobMax::UnstableAtEveryWob => "unstable-at-every-wob",
        WobMax::NoLimitBelow { .. } => "no-limit-below-ceiling",
    }
}

fn method_name(m: LimitMethod) -> &'static str {
    match m {
        LimitMethod::Characteristic => "characteristic",
        LimitMethod::Confirmed => "characteristic+sdm",
        LimitMethod::SdmBisection => "sdm-bisection",
    }
}

fn to_json(l: &WobLimit, ceiling: f64) -> Value {
    json!({
        "speed_rad_s": l.rotary_speed,
        "speed_rpm": l.rotary_speed * RPM,
        "wob_max": l.wob(),
        "status": status(l),
        "frequency": l.frequency,
        "dominant": l.dominant.map(|d| d.as_str()),
        "method": method_name(l.method),
        "wob_ceiling": ceiling,
    })
}

pub fn run_wob_limit(args: WobLimitArgs) -> anyhow::Result<()> {
    let speeds = speeds(&args.speed, args.points)?;
    let params = args.params.load()?;
    let model = DrillingModel::new(&params).context("building the drilling model")?;
    let ceiling = match &args.ceiling {
        Some(text) => {
            let v = parse_quantity(text, Dimension::Force)
                .map_err(|e| input_error(format!("--ceiling {text:?}: {e}")))?;
            let w_f = model.bit.wearflat_force();
            if v <= w_f {
                return Err(input_error(format!(
                    "--ceiling {text:?}: must exceed the wearflat load W_f = {:.3} kN (e.g. \"600 kN\")",
                    w_f / 1e3
                )));
            }
            v
        }
        None => drillstab::analysis::wob_limit::default_wob_ceiling(&model),
    };
    let options = WobLimitOptions {
        confirm: !args.no_confirm,
        wob_ceiling: Some(ceiling),
    };
    let limits = wob_limits(&model, &speeds, &options).context("W0_max computation failed")?;
    if args.json {
        let out: Vec<Value> = limits.iter().map(|l| to_json(l, ceiling)).collect();
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "W0_max (MODEL.md §7.7, §15); W_f = {:.3} kN, search ceiling {:.1} kN",
        model.bit.wearflat_force() / 1e3,
        ceiling / 1e3
    );
    println!(
        "{:>11}  {:>13}  {:>24}  {:>17}  {:>9}  method",
        "speed [rpm]", "speed [rad/s]", "W0_max [kN]", "frequency [rad/s]", "dominant"
    );
    for l in &limits {
        let wob = match l.wob_max {
            WobMax::Limit { wob, .. } => format!("{:.3}", wob / 1e3),
            WobMax::UnstableAtEveryWob => "unstable at every WOB".to_string(),
            WobMax::NoLimitBelow { ceiling } => format!("none below {:.1}", ceiling / 1e3),
        };
        println!(
            "{:>11.2}  {:>13.4}  {:>24}  {:>17}  {:>9}  {}",
            l.rotary_speed * RPM,
            l.rotary_speed,
            wob,
            l.frequency.map_or("-".to_string(), |f| format!("{f:.4}")),
            l.dominant.map_or("-", |d| d.as_str()),
            method_name(l.method)
        );
    }
    Ok(())
}

pub fn run_threshold(args: ThresholdArgs) -> anyhow::Result<()> {
    let params = args.params.load()?;
    let model = DrillingModel::new(&params).context("building the drilling model")?;
    let th = threshold_speed(&model).context("threshold computation failed")?;
    if args.json {
        let out = match th {
            Some(t) => json!({
                "speed_rad_s": t.rotary_speed,
                "speed_rpm": t.rotary_speed * RPM,
                "mechanism": t.mechanism.as_str(),
                "frequency": t.frequency,
                "bit_bounce_rad_s": t.bit_bounce,
                "stick_slip_rad_s": t.stick_slip,
                "sdm_confirmed": t.sdm_confirmed,
            }),
            None => json!({
                "speed_rad_s": null,
                "speed_rpm": null,
                "mechanism": null,
            }),
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let (lo, hi) = drillstab::analysis::wob_limit::threshold_search_range(&model);
    match th {
        None => println!(
            "no threshold: stable as W0 -> W_f+ at every speed in [{lo} rad/s, {hi:.1} rad/s]"
        ),
        Some(t) => {
            println!(
                "threshold speed    {:.4} rad/s ({:.2} rpm){}",
                t.rotary_speed,
                t.rotary_speed * RPM,
                if t.sdm_confirmed {
                    "  (SDM bisection)"
                } else {
                    "  (characteristic; the SDM did not change sign nearby)"
                }
            );
            println!(
                "mechanism          {}",
                match t.mechanism {
                    drillstab::analysis::Motion::Axial => "axial (bit bounce)",
                    drillstab::analysis::Motion::Torsional => "torsional (stick-slip)",
                }
            );
            println!("onset frequency    {:.4} rad/s", t.frequency);
            let show = |v: Option<f64>| {
                v.map_or("none found".to_string(), |w| {
                    format!("{w:.4} rad/s ({:.2} rpm)", w * RPM)
                })
            };
            println!("bit bounce  Ω_a    {}", show(t.bit_bounce));
            println!("stick-slip  Ω_f    {}", show(t.stick_slip));
            println!("unstable at every WOB below the threshold (MODEL.md §7.7, §15)");
        }
    }
    Ok(())
}
