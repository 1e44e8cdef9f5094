//! `drillstab simulate --speed .. --wob .. --duration .. --out DIR`: nonlinear time-domain
//! simulation (library `drillstab::sim`), writing `timeseries.csv`, `summary.json` and the
//! figures of `drillstab::report::sim_figures` (PNG and SVG).

use crate::common::{write_atomic, write_staged, OutLock, ParamsArg};
use crate::input_error;
use crate::observe::task_error;
use anyhow::Context;
use drillstab::report::sim_figures;
use drillstab::sim::Start;
use drillstab::task::{Given, SimulateTask};
use drillstab::units::Dimension;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Rotary (top) speed, e.g. "120 rpm" or "12.5 rad/s".
    #[arg(long)]
    speed: String,
    /// Nominal weight on bit W0 (string weight minus hook load), e.g. "100 kN".
    #[arg(long)]
    wob: String,
    /// Simulated time, e.g. "60 s".
    #[arg(long, default_value = SimulateTask::DEFAULT_DURATION)]
    duration: String,
    /// Output directory (created if missing).
    #[arg(long, default_value = "simulate")]
    out: PathBuf,
    /// Print the summary as JSON (the document also written to summary.json).
    #[arg(long)]
    json: bool,
    /// Initial kick of the bit speed, e.g. "0.1 rad/s" or "1 rpm" (0: stay steady).
    #[arg(long, default_value = SimulateTask::DEFAULT_PERTURB)]
    perturb: String,
    /// Initial kick of the axial bit velocity, e.g. "1 mm/s".
    #[arg(long, default_value = SimulateTask::DEFAULT_PERTURB_AXIAL)]
    perturb_axial: String,
    #[command(flatten)]
    params: ParamsArg,
    /// Rows of timeseries.csv (the run is decimated to about this many; 0 = every step;
    /// at most 1e9, and within the memory budget).
    #[arg(long, default_value_t = SimulateTask::DEFAULT_ROWS.to_string(), allow_hyphen_values = true)]
    rows: String,
    /// Fraction of the run, at its end, summarised in summary.json (0 < f ≤ 1).
    #[arg(long, default_value_t = SimulateTask::DEFAULT_WINDOW, allow_hyphen_values = true)]
    window: f64,
    /// Upper bound on the integration step, e.g. "0.5 ms" (default: automatic).
    #[arg(long)]
    max_step: Option<String>,
    /// Do not write the figures (sim_*.png, sim_*.svg).
    #[arg(long)]
    no_plots: bool,
    /// How the run starts: "kick" (the steady state with the --perturb kicks) or "stuck-bit"
    /// (the bit brought to rest, the large disturbance of `map`).
    #[arg(long, default_value = "kick", value_parser = ["kick", "stuck-bit"], conflicts_with = "from")]
    start: String,
    /// Continue from the end of an earlier run: its end_state.json (written by every
    /// `simulate --out`), perhaps at another --speed/--wob; the run uses that run's
    /// finite-mode model and ignores --perturb.
    #[arg(long)]
    from: Option<PathBuf>,
}

/// The end state of an earlier run (`--from FILE`): at most the memory budget in size,
/// JSON of [`drillstab::sim::EndState`], every number usable (else exit 2 naming the file).
fn load_end_state(path: &std::path::Path) -> anyhow::Result<drillstab::sim::EndState> {
    let shown = path.display();
    let size = std::fs::metadata(path)
        .map_err(|e| input_error(format!("--from {shown}: cannot read it ({e})")))?
        .len();
    let budget = drillstab::budget::max_memory();
    if size > budget {
        return Err(input_error(format!(
            "--from {shown}: {size} bytes, more than the memory budget of {budget} bytes \
             (--max-memory); accepted: the end_state.json of a `simulate --out` run"
        )));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("--from {shown}: cannot read it ({e})")))?;
    drillstab::task::simulate::end_state(
        &text,
        &shown.to_string(),
        "the end_state.json of a `simulate --out` run",
    )
    .map_err(crate::observe::task_error)
}

fn csv_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.9e}")
    } else {
        String::new()
    }
}

impl Args {
    /// The run as the library's task.
    fn task(&self) -> anyhow::Result<SimulateTask> {
        use drillstab::task::simulate::{DURATION, MAX_STEP, PERTURB, PERTURB_AXIAL};
        let given = |arg, text: &str, dim| Given::parse(arg, text, dim).map_err(task_error);
        let point = crate::common::PointArgs {
            speed: self.speed.clone(),
            wob: self.wob.clone(),
        };
        let mut task = SimulateTask::new(point.task()?).map_err(task_error)?;
        task.duration = given(DURATION, &self.duration, Dimension::Time)?;
        task.perturb = given(PERTURB, &self.perturb, Dimension::AngularVelocity)?;
        task.perturb_axial = given(PERTURB_AXIAL, &self.perturb_axial, Dimension::Velocity)?;
        task.max_step = match &self.max_step {
            Some(t) => Some(given(MAX_STEP, t, Dimension::Time)?),
            None => None,
        };
        task.rows = crate::common::parse_count("--rows", &self.rows, 0..=1_000_000_000)? as i64;
        task.window = self.window;
        task.start = match self.start.as_str() {
            "stuck-bit" => Start::StuckBit,
            _ => Start::Kick,
        };
        Ok(task)
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut task = args.task()?;
    task.point.checked().map_err(task_error)?;
    let params = args.params.load()?;
    let base = crate::common::build_model(&params)?;
    if let Some(path) = &args.from {
        task.start = Start::From(std::sync::Arc::new(load_end_state(path)?));
    }
    let outcome = task
        .run(&base, &crate::observe::Progress::new())
        .map_err(task_error)?;
    let (model, r) = (&*outcome.model, &outcome.result);
    let _lock = OutLock::acquire("--out", &args.out, "simulate")?;

    // timeseries.csv, written to a temporary file and renamed into place
    let path = args.out.join("timeseries.csv");
    let file = crate::common::temp_file_in(&args.out)
        .with_context(|| format!("cannot write in {}", args.out.display()))?;
    let mut w = std::io::BufWriter::new(file);
    let has_top_torque = r.samples.iter().any(|s| s.top_torque.is_finite());
    let has_hook_load = r.samples.iter().any(|s| s.hook_load.is_finite());
    // a top drive: its speed and motor torque (saturated at top_drive.max_torque)
    let has_top_drive = r.top_drive.is_some();
    write!(
        w,
        "t_s,bit_speed_rad_s,bit_speed_rpm,bit_axial_velocity_m_s,depth_of_cut_m,wob_bit_N,\
         torque_on_bit_N_m,delay_s,bit_axial_deviation_m,bit_angle_deviation_rad,stuck,off_bottom"
    )?;
    if has_top_torque {
        write!(w, ",top_torque_N_m")?;
    }
    if has_hook_load {
        write!(w, ",hook_load_N")?;
    }
    if has_top_drive {
        write!(w, ",top_speed_rad_s,motor_torque_N_m")?;
    }
    writeln!(w)?;
    for s in &r.samples {
        write!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_number(s.time),
            csv_number(s.bit_speed),
            csv_number(s.bit_speed * crate::common::RPM_PER_RAD_S),
            csv_number(s.bit_axial_velocity),
            csv_number(s.depth_of_cut),
            csv_number(s.wob_bit),
            csv_number(s.torque_on_bit),
            csv_number(s.delay),
            csv_number(s.bit_axial_deviation),
            csv_number(s.bit_angle_deviation),
            s.stuck as u8,
            s.off_bottom as u8
        )?;
        if has_top_torque {
            write!(w, ",{}", csv_number(s.top_torque))?;
        }
        if has_hook_load {
            write!(w, ",{}", csv_number(s.hook_load))?;
        }
        if has_top_drive {
            write!(
                w,
                ",{},{}",
                csv_number(s.top_speed),
                csv_number(s.motor_torque)
            )?;
        }
        writeln!(w)?;
    }
    w.into_inner()
        .map_err(|e| anyhow::Error::new(e.into_error()))?
        .persist(&path)
        .map_err(|e| anyhow::Error::new(e.error))
        .with_context(|| format!("cannot write {}", path.display()))?;

    // summary.json: the same document as --json
    let sm = &r.summary;
    let record = outcome.record;
    let flags = record.plausibility.clone();
    let json = drillstab::report::records::to_json(&drillstab::report::records::Output::new(
        "simulate",
        args.params.inputs(model),
        record,
    ))?;
    let spath = args.out.join("summary.json");
    write_atomic(&spath, json.as_bytes())?;
    // end_state.json: where the run ended, to continue from (--from)
    let end = serde_json::to_string(&r.end)?;
    write_atomic(&args.out.join("end_state.json"), end.as_bytes())?;
    if args.json {
        print!("{json}");
    } else {
        println!(
            "{}: mean ROP {:.2} {}, stick-slip severity {:.3}, stuck (bit held at rest) {:.1} %, \
         off bottom {:.1} %, dominant frequency {:.3} rad/s",
            sm.regime.as_str(),
            crate::common::units().rop().of(sm.mean_rop),
            crate::common::units().rop().symbol,
            sm.stick_slip_severity,
            100.0 * sm.stuck_fraction,
            100.0 * sm.off_bottom_fraction,
            sm.dominant_frequency
        );
        if let Some(td) = &r.top_drive {
            println!(
                "{}; motor torque at its limit ±{:.1} N·m in {:.1} % of the samples \
                 (timeseries.csv: top_speed_rad_s, motor_torque_N_m)",
                td.describe(),
                td.max_torque,
                100.0 * r.saturated_fraction
            );
        }
        crate::common::print_plausibility(&flags);
    }
    crate::common::wrote(format!(
        "{} ({} rows), {} and end_state.json",
        path.display(),
        r.samples.len(),
        spath.display()
    ));
    if !args.no_plots {
        let prefix = format!(
            "{}, {} top",
            sim_figures::operating_point_label(r, crate::common::units()),
            params.model.top.as_str()
        );
        let figures = sim_figures::sim_figures(r, &prefix, crate::common::units());
        write_staged(&args.out, |stage| {
            for (stem, fig) in &figures {
                fig.write(&stage.join(stem))
                    .with_context(|| format!("cannot write the figure {stem}"))?;
            }
            Ok(())
        })?;
        let stems: Vec<&str> = figures.iter().map(|f| f.0.as_str()).collect();
        crate::common::wrote(format!(
            "{}/{{{}}}.{{png,svg}}",
            args.out.display(),
            stems.join(",")
        ));
    }
    Ok(())
}
