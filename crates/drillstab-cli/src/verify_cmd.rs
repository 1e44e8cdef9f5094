//! `drillstab verify`: the nonlinear simulation of a small perturbation against the linear
//! verdict (library `drillstab::sim_verify`), at given points or across W0_max at a speed.
//! Exit code 0 when every verdict agrees, 1 when one disagrees, 2 for bad input.

use crate::common::{model_error, quantity, ParamsArg, RPM_PER_RAD_S};
use crate::input_error;
use drillstab::report::records::{BoundaryCheckRecord, VerificationRecord, VerifyResult};
use drillstab::sim::SimError;
use drillstab::sim_verify::{
    verify_across_boundary_with_progress, verify_point, BoundaryError, Verification, VerifyOptions,
};
use drillstab::units::Dimension;

#[derive(clap::Args)]
pub struct Args {
    /// Rotary speed, e.g. "20 rad/s" (repeat together with --wob for several points; one
    /// speed with --across-boundary).
    #[arg(long)]
    speed: Vec<String>,
    /// Nominal WOB W0, e.g. "100 kN" (one per --speed).
    #[arg(long)]
    wob: Vec<String>,
    /// Verify on both sides of the boundary of a chart: at W_f + 0.9 (W0_max − W_f) and
    /// W_f + 1.1 (W0_max − W_f), W0_max at each --speed.
    #[arg(long, alias = "boundary")]
    across_boundary: bool,
    /// Longest simulated time per point, e.g. "300 s".
    #[arg(long, default_value = "300 s")]
    max_duration: String,
    /// Relative tolerance on the growth rate.
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    tolerance: f64,
    #[command(flatten)]
    params: ParamsArg,
    /// Top boundary: hook, constant-velocity or lumped (shorthand for --set model.top=..).
    #[arg(long)]
    top: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn sim_error(e: SimError) -> anyhow::Error {
    match e {
        SimError::Model(m) => model_error(m),
        e @ (SimError::Invalid { .. } | SimError::Unsupported(_)) => input_error(e.to_string()),
        e => anyhow::Error::new(e).context("simulation failed"),
    }
}

fn opt(x: Option<f64>, prec: usize) -> String {
    x.map_or("-".to_string(), |v| format!("{v:+.prec$}"))
}

fn verdict(stable: Option<bool>) -> &'static str {
    match stable {
        Some(true) => "stable",
        Some(false) => "unstable",
        None => "?",
    }
}

fn print_table(rows: &[(Option<&str>, Verification)]) {
    let f = crate::common::units().force();
    println!(
        "{:>8} {:>10} {:>9} {:>9} {:>11} {:>11} {:>9} {:>9} {:>8} {:>8}  agree",
        "Ω rad/s",
        format!("W0 {}", f.symbol),
        "linear",
        "sim",
        "σ* 1/s",
        "σ_sim 1/s",
        "ω* rad/s",
        "ω_sim",
        "Δσ/σ",
        "Δω/ω"
    );
    for (role, v) in rows {
        println!(
            "{:>8.3} {:>10.2} {:>9} {:>9} {:>11} {:>11} {:>9.5} {:>9} {:>8} {:>8}  {}{}",
            v.rotary_speed,
            f.of(v.wob),
            verdict(Some(v.linear.stable)),
            verdict(v.simulated_stable),
            format!("{:+.6}", v.linear.growth_rate),
            opt(v.measured_growth, 6),
            v.linear.frequency,
            v.measured_frequency
                .map_or("-".to_string(), |f| format!("{f:.5}")),
            v.growth_error
                .map_or("-".to_string(), |e| format!("{:.2}%", 100.0 * e)),
            v.frequency_error
                .map_or("-".to_string(), |e| format!("{:.2}%", 100.0 * e)),
            if v.agree { "yes" } else { "NO" },
            role.map_or(String::new(), |r| format!("  ({r})")),
        );
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let max_duration = quantity("--max-duration", &args.max_duration, Dimension::Time)?;
    if !(max_duration > 0.0 && max_duration <= 1e5) {
        return Err(input_error(format!(
            "--max-duration {:?}: must be a time > 0 and at most 1e5 s",
            args.max_duration
        )));
    }
    if !(args.tolerance > 0.0 && args.tolerance.is_finite()) {
        return Err(input_error(format!(
            "--tolerance {}: must be a fraction > 0, e.g. 0.05",
            args.tolerance
        )));
    }
    let speeds = args
        .speed
        .iter()
        .map(|s| {
            let v = quantity("--speed", s, Dimension::AngularVelocity)?;
            if v <= 0.0 {
                return Err(input_error(format!("--speed {s:?}: must be > 0")));
            }
            crate::common::check_speed("--speed", s, v)
        })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    let wobs = args
        .wob
        .iter()
        .map(|w| crate::common::check_wob("--wob", w, quantity("--wob", w, Dimension::Force)?))
        .collect::<anyhow::Result<Vec<f64>>>()?;
    if args.across_boundary {
        if speeds.is_empty() || !wobs.is_empty() {
            return Err(input_error(
                "--across-boundary takes one or more --speed and no --wob",
            ));
        }
    } else if speeds.is_empty() || speeds.len() != wobs.len() {
        return Err(input_error(format!(
            "give --speed and --wob in pairs (got {} --speed, {} --wob), or \
             --across-boundary --speed S",
            speeds.len(),
            wobs.len()
        )));
    }
    let mut params = args.params.clone();
    if let Some(top) = &args.top {
        params.set.insert(0, format!("model.top={top}"));
    }
    let params = params.load()?;
    let model = crate::common::build_model(&params)?;
    let options = VerifyOptions {
        max_duration,
        min_duration: VerifyOptions::default().min_duration.min(max_duration),
        growth_tolerance: args.tolerance,
        ..VerifyOptions::default()
    };

    let mut rows: Vec<(Option<&str>, Verification)> = Vec::new();
    let mut boundaries: Vec<BoundaryCheckRecord> = Vec::new();
    let mut boundaries_agree = true;
    let pb = if args.across_boundary {
        crate::common::bar("verify across the boundary", 3 * speeds.len() as u64)
    } else {
        crate::common::bar("verify", speeds.len() as u64)
    };
    if args.across_boundary {
        for (k, &speed) in speeds.iter().enumerate() {
            let progress = |done: usize, _total: usize| pb.set_position((3 * k + done) as u64);
            let b = match verify_across_boundary_with_progress(&model, speed, &options, &progress) {
                Ok(b) => b,
                Err(BoundaryError::Sim(e)) => return Err(sim_error(e)),
                Err(BoundaryError::Model(e)) => return Err(model_error(e)),
                Err(e @ BoundaryError::NoBoundary { .. }) => {
                    return Err(input_error(e.to_string()))
                }
            };
            boundaries_agree &= b.agree();
            boundaries.push(BoundaryCheckRecord {
                speed_rad_s: b.rotary_speed,
                wob_max_N: b.wob_max,
                wearflat_force_N: b.wearflat,
                agree: b.agree(),
            });
            if !args.json {
                pb.suspend(|| {
                    println!(
                        "W0_max = {:.2} {u} at Ω = {:.3} rad/s ({:.1} rpm); W_f = {:.2} {u}",
                        crate::common::units().force().of(b.wob_max),
                        b.rotary_speed,
                        b.rotary_speed * RPM_PER_RAD_S,
                        crate::common::units().force().of(b.wearflat),
                        u = crate::common::units().force().symbol
                    )
                });
            }
            rows.push((Some("0.9 (W0_max - W_f) + W_f"), b.below));
            rows.push((Some("1.1 (W0_max - W_f) + W_f"), b.above));
        }
    } else {
        for (&s, &w) in speeds.iter().zip(&wobs) {
            rows.push((
                None,
                verify_point(&model, s, w, &options).map_err(sim_error)?,
            ));
            pb.inc(1);
        }
    }
    pb.finish_and_clear();
    let all_agree = rows.iter().all(|r| r.1.agree) && boundaries_agree;
    let all_match = rows.iter().all(|r| r.1.growth_matches);
    if args.json {
        let result = VerifyResult {
            growth_tolerance: args.tolerance,
            boundaries,
            points: rows
                .iter()
                .map(|(r, v)| VerificationRecord::of(v, *r))
                .collect(),
            all_agree,
            all_growth_match: all_match,
        };
        crate::common::print_json("verify", args.params.inputs(&model), result)?;
    } else {
        print_table(&rows);
        println!(
            "verdicts {}; growth rates {} within {:.1} %",
            if all_agree { "agree" } else { "DISAGREE" },
            if all_match { "all" } else { "NOT all" },
            100.0 * args.tolerance
        );
    }
    if !all_agree {
        anyhow::bail!("the simulated and linear verdicts disagree");
    }
    Ok(())
}
