//! `drillstab sweep`: a hysteresis sweep (docs/model.md#nonlinear-maps). One of `--speed`
//! and `--wob` is a range, stepped up and then down; every simulation continues from the
//! end of the previous one, and each stops once its attractor is identified.

use crate::common::{quantity, quantity_range, write_atomic, write_staged, OutLock, ParamsArg};
use crate::input_error;
use crate::map_cmd::RunArgs;
use drillstab::nonlinear::{sweep, SweepAxis};
use drillstab::report::nonlinear_figures::sweep_figure;
use drillstab::report::records::{to_csv, to_json, Output, SweepRecord};
use drillstab::units::Dimension;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    params: ParamsArg,
    /// Rotary speed: one value for a WOB sweep ("120 rpm"), or a range for a speed sweep
    /// ("60 rpm..300 rpm").
    #[arg(long)]
    speed: String,
    /// WOB: a range for a WOB sweep ("50 kN..250 kN"), or one value for a speed sweep.
    #[arg(long)]
    wob: String,
    /// Values of the swept range (2..=200), each run up and down.
    #[arg(long, default_value = "12", allow_hyphen_values = true)]
    steps: String,
    #[command(flatten)]
    run: RunArgs,
    /// Output directory.
    #[arg(long, default_value = "sweep")]
    out: PathBuf,
    /// Print sweep.json on stdout.
    #[arg(long)]
    json: bool,
}

/// The axis and the swept values, checked.
fn axis(args: &Args, model: &drillstab::DrillingModel) -> anyhow::Result<(SweepAxis, Vec<f64>)> {
    let wearflat = model.bit.wearflat_force();
    let (speed_range, wob_range) = (args.speed.contains(".."), args.wob.contains(".."));
    let n = crate::common::parse_count("--steps", &args.steps, drillstab::limits::SWEEP_STEPS)?;
    let steps = |lo: f64, hi: f64| drillstab::numerics::linspace(lo, hi, n);
    let check_wob = |text: &str, w: f64| -> anyhow::Result<()> {
        crate::common::check_wob("--wob", text, w)?;
        drillstab::limits::check_sweep_wob(w, wearflat)
            .map_err(|e| input_error(format!("--wob {text:?}: {e}")))?;
        crate::map_cmd::check_weight("--wob", text, model, w)
    };
    let check_speed = |text: &str, s: f64| -> anyhow::Result<()> {
        crate::common::check_speed("--speed", text, s)?;
        if s <= 0.0 {
            return Err(input_error(format!(
                "--speed {text:?}: rotary speeds must be > 0"
            )));
        }
        Ok(())
    };
    match (speed_range, wob_range) {
        (false, true) => {
            let w = quantity("--speed", &args.speed, Dimension::AngularVelocity)?;
            check_speed(&args.speed, w)?;
            let (lo, hi) = quantity_range("--wob", &args.wob, Dimension::Force)?;
            check_wob(&args.wob, lo)?;
            check_wob(&args.wob, hi)?;
            Ok((SweepAxis::Wob { rotary_speed: w }, steps(lo, hi)))
        }
        (true, false) => {
            let wob = quantity("--wob", &args.wob, Dimension::Force)?;
            check_wob(&args.wob, wob)?;
            let (lo, hi) = quantity_range("--speed", &args.speed, Dimension::AngularVelocity)?;
            check_speed(&args.speed, lo)?;
            check_speed(&args.speed, hi)?;
            Ok((SweepAxis::Speed { wob }, steps(lo, hi)))
        }
        _ => Err(input_error(format!(
            "--speed {:?} --wob {:?}: exactly one of them must be a range FROM..TO (the swept \
             quantity), the other one value, e.g. --speed \"120 rpm\" --wob \"50 kN..250 kN\"",
            args.speed, args.wob
        ))),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let params = args.params.load()?;
    let model = crate::common::build_model(&params)?;
    let (axis, values) = axis(&args, &model)?;
    let options = args.run.options()?;
    let _lock = OutLock::acquire("--out", &args.out, "sweep")?;
    let pb = crate::common::bar("sweep (runs up and down)", 2 * values.len() as u64);
    let result = sweep(&model, axis, &values, &options, &mut |_| {
        pb.inc(1);
        true
    })
    .map_err(|e| anyhow::Error::from(e).context("sweep"))?;
    pb.finish_and_clear();
    let wob_max = match axis {
        SweepAxis::Wob { rotary_speed } => drillstab::wob_limit(&model, rotary_speed)
            .map_err(crate::common::model_error)?
            .wob(),
        SweepAxis::Speed { .. } => None,
    };
    let record = SweepRecord::of(&result, options.max_time, wob_max);
    let json = to_json(&Output::new("sweep", args.params.inputs(&model), &record))?;
    let dir = &args.out;
    write_atomic(&dir.join("sweep.json"), json.as_bytes())?;
    write_atomic(&dir.join("sweep.csv"), to_csv(&record.runs)?.as_bytes())?;
    let units = crate::common::units();
    let (severity, rop) = (
        sweep_figure(&record, units, false),
        sweep_figure(&record, units, true),
    );
    write_staged(dir, |stage| {
        severity.write(&stage.join("sweep_severity"))?;
        rop.write(&stage.join("sweep_rop"))?;
        Ok(())
    })?;
    if args.json {
        print!("{json}");
    } else {
        print_table(&record, units);
    }
    crate::common::wrote(format!(
        "{}/{{sweep.json, sweep.csv, sweep_severity.png, sweep_severity.svg, sweep_rop.png, \
         sweep_rop.svg}}",
        dir.display()
    ));
    Ok(())
}

/// The sweep as a table: per value, the linear verdict and the regime up and down.
fn print_table(r: &SweepRecord, units: drillstab::report::units::UnitSystem) {
    let (sp, f) = (units.speed(), units.force());
    let by_wob = r.swept == "wob";
    let n = r.runs.len() / 2;
    let (up, down) = r.runs.split_at(n);
    let head = if by_wob {
        format!("WOB [{}]", f.symbol)
    } else {
        format!("speed [{}]", sp.symbol)
    };
    println!(
        "{head:>12}  {:<8}  {:<24}  {:<24}",
        "linear", "up: regime (severity)", "down: regime (severity)"
    );
    for (u, d) in up.iter().zip(down.iter().rev()) {
        let v = if by_wob {
            f.of(u.wob_N)
        } else {
            sp.of(u.speed_rad_s)
        };
        let cell = |x: &drillstab::report::records::SweepRow| {
            let mark = if x.run.end.is_none() { "?" } else { "" };
            match x.run.stick_slip_severity {
                Some(s) => format!("{}{mark} ({s:.2})", x.run.regime),
                None => format!("{}{mark} (-)", x.run.regime),
            }
        };
        println!(
            "{v:>12.2}  {:<8}  {:<24}  {:<24}",
            if u.linear_stable {
                "stable"
            } else {
                "unstable"
            },
            cell(u),
            cell(d)
        );
    }
    if r.runs.iter().any(|x| x.run.end.is_none()) {
        println!(
            "?: not identified within --max-time {} s (the motion over its last segment)",
            r.max_time_s
        );
    }
    if r.differing.is_empty() {
        println!("up and down end on the same attractors at every value: no hysteresis seen");
    } else {
        let vals: Vec<String> = r
            .differing
            .iter()
            .map(|p| {
                if by_wob {
                    format!("{:.2}", f.of(p.wob_N))
                } else {
                    format!("{:.2}", sp.of(p.speed_rad_s))
                }
            })
            .collect();
        println!(
            "hysteresis: up and down end on different attractors at {} {}",
            vals.join(", "),
            if by_wob { f.symbol } else { sp.symbol }
        );
    }
}
