//! `drillstab rop`: steady rate of penetration vs rotary speed and vs WOB (docs/model.md#steady-state).

use crate::common::{quantity, quantity_range, ParamsArg, RPM_PER_RAD_S};
use crate::input_error;
use drillstab::report::figures::rop_figure;
use drillstab::steady::SteadyState;
use drillstab::units::Dimension;
use std::fmt::Write as _;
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
    /// Points per curve.
    #[arg(long, default_value_t = 61)]
    points: usize,
    /// Output directory.
    #[arg(long, default_value = "rop")]
    out: PathBuf,
}

fn list(option: &str, text: &str, dim: Dimension) -> anyhow::Result<Vec<f64>> {
    text.split(',')
        .map(|t| quantity(option, t.trim(), dim))
        .collect()
}

fn linspace((a, b): (f64, f64), n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
        .collect()
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let p = args.params.load()?;
    let model = crate::common::build_model(&p)?;
    crate::common::check_count("--points", args.points, 2..=100_000)?;
    let speeds = linspace(
        quantity_range("--speed", &args.speed, Dimension::AngularVelocity)?,
        args.points,
    );
    let wobs = linspace(
        quantity_range("--wob", &args.wob, Dimension::Force)?,
        args.points,
    );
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

    let header = "speed_rpm,speed_rad_s,wob_kN,rop_m_s,rop_m_h,rop_ft_h,depth_of_cut_mm_per_rev\n";
    let rows = |curves: &[(String, Vec<SteadyState>)]| {
        let mut csv = String::from(header);
        for (_, states) in curves {
            for s in states {
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{},{},{}",
                    s.rotary_speed * RPM_PER_RAD_S,
                    s.rotary_speed,
                    s.wob / 1e3,
                    s.v0,
                    s.v0 * 3600.0,
                    s.v0 * 3600.0 / 0.3048,
                    s.depth_of_cut * 1e3
                );
            }
        }
        csv
    };
    let vs_speed: Vec<(String, Vec<SteadyState>)> = wob_levels
        .iter()
        .map(|&w| -> anyhow::Result<_> {
            Ok((
                format!("W0 = {:.0} kN", w / 1e3),
                speeds
                    .iter()
                    .map(|&s| model.steady_or_idle(s, w))
                    .collect::<Result<_, _>>()?,
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    let vs_wob: Vec<(String, Vec<SteadyState>)> = speed_levels
        .iter()
        .map(|&s| -> anyhow::Result<_> {
            Ok((
                format!("{:.0} rpm", s * RPM_PER_RAD_S),
                wobs.iter()
                    .map(|&w| model.steady_or_idle(s, w))
                    .collect::<Result<_, _>>()?,
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    crate::common::write_atomic(
        &args.out.join("rop_vs_speed.csv"),
        rows(&vs_speed).as_bytes(),
    )?;
    crate::common::write_atomic(&args.out.join("rop_vs_wob.csv"), rows(&vs_wob).as_bytes())?;
    crate::common::write_staged(&args.out, |stage| {
        rop_figure(
            "Steady rate of penetration vs rotary speed",
            &vs_speed,
            true,
        )
        .write(&stage.join("rop_vs_speed"))?;
        rop_figure("Steady rate of penetration vs WOB", &vs_wob, false)
            .write(&stage.join("rop_vs_wob"))?;
        Ok(())
    })?;
    println!(
        "wearflat load a*sigma*l = {:.2} kN: no penetration at or below it",
        model.bit.wearflat_force() / 1e3
    );
    crate::common::wrote(format!(
        "{}/{{rop_vs_speed, rop_vs_wob}}.{{csv, png, svg}}",
        args.out.display()
    ));
    Ok(())
}
