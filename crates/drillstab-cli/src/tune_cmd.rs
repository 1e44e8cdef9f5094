//! `drillstab tune`: the top drive's gains that maximise W0_max at a speed or the stable
//! area over a speed range (task::tune).

use crate::common::{write_atomic, write_staged, ParamsArg};
use crate::observe::{task_error, Progress};
use anyhow::Context;
use drillstab::report::records::{to_json, Output};
use drillstab::task::tune::{self, Bound, TuneCandidate, TuneControl};
use drillstab::task::{TaskError, TuneTask};
use drillstab::units::Dimension;
use std::path::PathBuf;

use crate::common::RPM_PER_RAD_S as RPM;

#[derive(clap::Args)]
pub struct Args {
    /// Rotary speed ("120 rpm": maximise W0_max there) or a range FROM..TO ("60 rpm..200 rpm",
    /// see --points: maximise the stable area ∫ (W0_max − W_f) dΩ).
    #[arg(long, value_name = "SPEED")]
    speed: String,
    /// Speeds in a --speed range (2 to 2000).
    #[arg(long, default_value = "13", allow_hyphen_values = true)]
    points: String,
    /// The controller tuned: "pi" (k_p and k_i) or "soft-speed" (its tuning frequency).
    #[arg(long, default_value = "pi", value_name = "pi|soft-speed")]
    controller: String,
    /// k_p bounds FROM..TO or a fixed value [N·m·s/rad]; default 0.1 ζ..100000 N*m*s/rad
    /// (ζ the pipe's torsional impedance).
    #[arg(long, value_name = "RANGE")]
    kp: Option<String>,
    /// k_i bounds FROM..TO or a fixed value [N·m/rad]; default 200..200000 N*m/rad.
    #[arg(long, value_name = "RANGE")]
    ki: Option<String>,
    /// soft-speed: tuning frequency bounds FROM..TO [Hz]; default 0.25..4 × the first
    /// torsional frequency.
    #[arg(long, value_name = "RANGE")]
    tuning_frequency: Option<String>,
    /// Values per free coordinate of the coarse grid (2 to 25).
    #[arg(long, default_value_t = TuneTask::DEFAULT_GRID.to_string(), allow_hyphen_values = true)]
    grid: String,
    /// Most evaluations of the Nelder–Mead refinement (0 to 1000; 0: the grid only).
    #[arg(long, default_value_t = TuneTask::DEFAULT_REFINEMENTS.to_string(), allow_hyphen_values = true)]
    refine: String,
    /// Print JSON (the document also written to tune.json with --out).
    #[arg(long)]
    json: bool,
    /// Directory for tune.json and the figure tune.png/svg: W0_max(Ω) of the ideal top,
    /// the start and the tuned gains (over the --speed range, or 10..300 rpm for one speed).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    params: ParamsArg,
}

fn bound(
    arg: drillstab::task::Arg,
    text: &Option<String>,
    dim: Dimension,
) -> anyhow::Result<Option<Bound>> {
    text.as_deref()
        .map(|t| Bound::parse(arg, t, dim))
        .transpose()
        .map_err(task_error)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let points =
        crate::common::parse_count("--points", &args.points, 2..=crate::common::MAX_SPEEDS)?;
    let grid = crate::common::parse_count("--grid", &args.grid, 2..=25)?;
    let refine = crate::common::parse_count("--refine", &args.refine, 0..=1000)?;
    let speeds = TuneTask::speeds_of(&args.speed, points).map_err(task_error)?;
    let control = match args.controller.as_str() {
        "pi" => {
            if let Some(f) = &args.tuning_frequency {
                return Err(task_error(TaskError::input(
                    tune::TUNING,
                    format!("{f:?}"),
                    "tunes controller soft-speed; with --controller pi give --kp and --ki",
                )));
            }
            TuneControl::Pi {
                kp: bound(tune::KP, &args.kp, Dimension::RotationalDamping)?,
                ki: bound(tune::KI, &args.ki, Dimension::RotationalStiffness)?,
            }
        }
        "soft-speed" => {
            if let Some((arg, t)) = [(tune::KP, &args.kp), (tune::KI, &args.ki)]
                .into_iter()
                .find_map(|(a, t)| t.as_ref().map(|t| (a, t)))
            {
                return Err(task_error(TaskError::input(
                    arg,
                    format!("{t:?}"),
                    "soft-speed derives its gains from the string; with --controller \
                     soft-speed give --tuning-frequency, or tune --controller pi",
                )));
            }
            TuneControl::SoftSpeed {
                frequency: bound(tune::TUNING, &args.tuning_frequency, Dimension::Frequency)?,
            }
        }
        other => {
            return Err(task_error(TaskError::input(
                tune::CONTROLLER,
                format!("{other:?}"),
                "accepted: pi, soft-speed",
            )))
        }
    };
    let mut task = TuneTask::new(control, speeds);
    task.grid = grid;
    task.max_refinements = refine;
    let params = args.params.load()?;
    task.check(&params).map_err(task_error)?;
    // the model of the set as given: its inputs for the document, and an early refusal
    let model = crate::common::build_model(&params)?;
    let _lock = args
        .out
        .as_deref()
        .map(|d| crate::common::OutLock::acquire("--out", d, "drillstab tune"))
        .transpose()?;
    let started = std::time::Instant::now();
    let progress = Progress::new();
    let outcome = task.run(&params, &progress).map_err(task_error)?;
    let seconds = started.elapsed().as_secs_f64();
    let r = &outcome.result;
    let json = to_json(&Output::new("tune", args.params.inputs(&model), r))?;
    if args.json {
        print!("{json}");
    } else {
        print_result(r, seconds);
    }
    if let Some(dir) = &args.out {
        write_atomic(&dir.join("tune.json"), json.as_bytes())?;
        let speeds = if r.speeds_rad_s.len() > 1 {
            r.speeds_rad_s.clone()
        } else {
            drillstab::numerics::linspace(10.0 / RPM, 300.0 / RPM, 30)
        };
        let curves = outcome.curves(&speeds, &progress).map_err(task_error)?;
        let title = match r.speeds_rad_s.as_slice() {
            [s] => format!(
                "W0_max before and after tuning ({} at {:.1} rpm)",
                r.tuned.controller,
                s * RPM
            ),
            _ => format!(
                "W0_max before and after tuning ({}, stable area)",
                r.tuned.controller
            ),
        };
        let figure = drillstab::report::limit_figures::wob_limit_figure(
            &curves,
            &title,
            crate::common::units(),
        );
        write_staged(dir, |stage| {
            figure
                .write(&stage.join("tune"))
                .context("drawing tune.png/svg")
        })?;
        crate::common::wrote(format!("{}/tune.{{json, png, svg}}", dir.display()));
    }
    Ok(())
}

fn print_result(r: &drillstab::task::TuneResult, seconds: f64) {
    let f = crate::common::units().force();
    let single = r.speeds_rad_s.len() == 1;
    match r.speeds_rad_s.as_slice() {
        [s] => println!(
            "tune {}: maximise W0_max at {:.2} rpm ({:.4} rad/s)",
            r.tuned.controller,
            s * RPM,
            s
        ),
        s => println!(
            "tune {}: maximise the stable area ∫ (W0_max − W_f) dΩ over {:.2}..{:.2} rpm ({} speeds)",
            r.tuned.controller,
            s[0] * RPM,
            s[s.len() - 1] * RPM,
            s.len()
        ),
    }
    let s = &r.search;
    println!("search        {}", s.method);
    let range = |b: Option<[f64; 2]>, unit: &str, name: &str| {
        if let Some([lo, hi]) = b {
            println!("              {name} in [{lo:.6e}, {hi:.6e}] {unit}");
        }
    };
    range(s.proportional_gain_bounds_N_m_s_rad, "N·m·s/rad", "k_p");
    range(s.integral_gain_bounds_N_m_rad, "N·m/rad", "k_i");
    range(s.tuning_frequency_bounds_hz, "Hz", "f_s");
    println!(
        "evaluations   {} (grid {} + refinement {}; {} failed and skipped), each W0_max at {} speed(s); {:.1} s",
        s.grid_evaluations + s.refinement_evaluations,
        s.grid_evaluations,
        s.refinement_evaluations,
        s.failed_evaluations,
        r.speeds_rad_s.len(),
        seconds
    );
    let value = |c: &TuneCandidate| {
        if single {
            c.objective_wob_max_N
                .map_or("unstable at every WOB".to_string(), |w| {
                    format!("{:.3} {}", f.of(w), f.symbol)
                })
        } else {
            format!("{:.6e} N·rad/s", c.stable_area_N_rad_s.unwrap_or(0.0))
        }
    };
    let gain = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.6e}"));
    println!(
        "{:<10} {:>11} {:>16} {:>15} {:>12}  {}",
        "",
        "controller",
        "k_p [N·m·s/rad]",
        "k_i [N·m/rad]",
        "f_s [Hz]",
        if single {
            "W0_max (certified)"
        } else {
            "stable area (certified)"
        }
    );
    for c in [&r.ideal, &r.start, &r.tuned] {
        println!(
            "{:<10} {:>11} {:>16} {:>15} {:>12}  {}",
            c.label,
            c.controller,
            gain(c.proportional_gain_N_m_s_rad),
            gain(c.integral_gain_N_m_rad),
            c.tuning_frequency_hz
                .map_or("-".into(), |v| format!("{v:.5}")),
            value(c)
        );
    }
    for c in [&r.ideal, &r.start, &r.tuned] {
        if c.uncertified_speeds > 0 {
            println!(
                "note: {}: {} speed(s) not certified (the root count and its SDM fallback could \
                 not decide); the D-subdivision's W0_max is given there",
                c.label, c.uncertified_speeds
            );
        }
    }
    let pct = |x: Option<f64>| x.map_or("n/a".to_string(), |x| format!("{:+.2} %", 100.0 * x));
    let what = if single {
        "W0_max − W_f"
    } else {
        "stable area"
    };
    println!(
        "bought        {what}: {} against the ideal top, {} against the start",
        pct(r.relative_gain_over_ideal),
        pct(r.relative_gain_over_start)
    );
    if s.on_bound {
        println!("note: the tuned value lies on a bound of the search: widen it to look further");
    }
}
