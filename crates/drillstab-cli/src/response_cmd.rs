//! `drillstab response`: the frequency response of the string as the linear analysis sees
//! it (task::response), as a table, JSON, and with --out a CSV and Bode figures.

use crate::common::{write_atomic, write_staged, ParamsArg};
use crate::observe::{task_error, Progress};
use anyhow::Context;
use drillstab::report::records::{to_csv, to_json, Output};
use drillstab::task::ResponseTask;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Frequency range FROM..TO, log-spaced (see --points), e.g. "0.01 Hz..10 Hz".
    #[arg(long, default_value = ResponseTask::DEFAULT_FREQUENCY, value_name = "RANGE")]
    frequency: String,
    /// Number of frequencies (2 to 20000).
    #[arg(long, default_value_t = ResponseTask::DEFAULT_POINTS.to_string(), allow_hyphen_values = true)]
    points: String,
    /// Print JSON (the document also written to response.json with --out).
    #[arg(long)]
    json: bool,
    /// Directory for response.csv, response.json and the Bode figures
    /// response_magnitude.png/svg and response_phase.png/svg.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    params: ParamsArg,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    use drillstab::analysis::ModelError;
    use drillstab::receptance::ReceptanceError;
    let points =
        crate::common::parse_count("--points", &args.points, 2..=ResponseTask::MAX_POINTS)?;
    let task = ResponseTask::parse(&args.frequency, points).map_err(task_error)?;
    let params = args.params.load()?;
    let progress = Progress::new();
    // a field-damped set the exact route refuses (undamped, no band end) still has a
    // response: the transfer matrices need no band
    let (result, inputs) = match drillstab::DrillingModel::new(&params) {
        Ok(model) => (
            task.run(&model, &progress).map_err(task_error)?,
            args.params.inputs(&model),
        ),
        Err(
            e @ ModelError::Receptance(
                ReceptanceError::Undamped { .. } | ReceptanceError::BandTooWide { .. },
            ),
        ) if params.damping.field().is_some() => {
            eprintln!(
                "note: the exact route refuses this set ({e}); the response needs no band and \
                 is evaluated by the transfer matrices of the continuous string"
            );
            let r = task
                .run_without_band(&params, &e.to_string(), &progress)
                .map_err(task_error)?;
            (r, inputs_without_model(&args.params, &params))
        }
        Err(e) => return Err(crate::common::model_error(e)),
    };
    let json = to_json(&Output::new("response", inputs, &result))?;
    if args.json {
        print!("{json}");
    } else {
        print_table(&result);
    }
    if let Some(dir) = &args.out {
        let _lock = crate::common::OutLock::acquire("--out", dir, "drillstab response")?;
        write_atomic(&dir.join("response.csv"), to_csv(&result.rows)?.as_bytes())?;
        write_atomic(&dir.join("response.json"), json.as_bytes())?;
        let figures = drillstab::report::response_figures::bode(&result);
        write_staged(dir, |stage| {
            for (name, f) in &figures {
                f.write(&stage.join(name))
                    .with_context(|| format!("drawing {name}.png/svg"))?;
            }
            Ok(())
        })?;
        crate::common::wrote(format!(
            "{}/response.{{csv, json}}, response_magnitude.{{png, svg}}, response_phase.{{png, svg}}",
            dir.display()
        ));
    }
    Ok(())
}

fn print_table(r: &drillstab::task::ResponseResult) {
    println!("frequency response on λ = iω (docs/model.md#the-top-drive-in-the-loop)");
    println!("R_a, R_t      {}", r.receptances);
    println!("P             {}", r.transmission);
    match &r.top_drive {
        Some(t) => println!("top drive     {t}"),
        None => println!("top           ideal (rotary speed imposed exactly; reflection r = −1)"),
    }
    println!(
        "pipe impedance ζ = {:.6e} N·m·s/rad (top section)",
        r.pipe_impedance_N_m_s_rad
    );
    let show = |m: Option<f64>, p: Option<f64>| match (m, p) {
        (Some(m), Some(p)) => format!("{m:>12.5e} {p:>8.2}"),
        _ => format!("{:>12} {:>8}", "-", "-"),
    };
    println!(
        "{:>11}  {:>12} {:>8}  {:>12} {:>8}  {:>12} {:>8}  {:>12} {:>8}",
        "f [Hz]", "|R_a| [m/N]", "deg", "|R_t| [1/Nm]", "deg", "|P|", "deg", "|r|", "deg"
    );
    for row in &r.rows {
        println!(
            "{:>11.5}  {}  {}  {}  {}",
            row.frequency_hz,
            show(
                row.axial_receptance_magnitude_m_N,
                row.axial_receptance_phase_deg
            ),
            show(
                row.torsional_receptance_magnitude_rad_N_m,
                row.torsional_receptance_phase_deg
            ),
            show(row.transmission_magnitude, row.transmission_phase_deg),
            show(row.reflection_magnitude, row.reflection_phase_deg),
        );
    }
}

/// The inputs of the document when no model could be built (the exact route refuses the
/// set): no finite-mode model either, so its mode counts are 0.
fn inputs_without_model(
    given: &ParamsArg,
    p: &drillstab::Params,
) -> drillstab::report::records::ModelInputs {
    use drillstab::report::records::{ModelInputs, SdmModes, TopDriveRecord};
    let sections = drillstab::structure::section_props(p);
    let top_drive = match drillstab::boundary::TorsionalTop::of(&p.top_drive, &sections) {
        Ok(drillstab::boundary::TorsionalTop::TopDrive(t)) => Some(TopDriveRecord::of(&t)),
        _ => None,
    };
    let mut overrides = given.set.clone();
    if let Some(t) = &given.top {
        overrides.push(format!("model.top={t}"));
    }
    if let Some(r) = &given.route {
        overrides.push(format!("analysis.route={r}"));
    }
    if let Some(t) = &given.top_drive {
        overrides.push(format!("top_drive.controller={t}"));
    }
    eprintln!("note: no finite-mode model is built either: inputs.sdm_modes are 0");
    ModelInputs {
        parameters: given
            .params
            .as_ref()
            .map_or_else(|| "default".to_string(), |p| p.display().to_string()),
        overrides,
        route: p.analysis.route.as_str().to_string(),
        top: p.model.top.as_str().to_string(),
        sdm_modes: SdmModes {
            axial: 0,
            torsional: 0,
            axial_residual_flexibility: false,
            torsional_residual_flexibility: false,
        },
        top_drive,
    }
}
