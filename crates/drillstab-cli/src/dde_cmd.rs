//! `drillstab dde CASE.json`

use crate::input_error;
use anyhow::Context;
use drillstab::dde::case::DdeCase;
use drillstab::dde::{analyse, LinearDde, Method, Order, StepChoice, TRIVIAL_TOLERANCE};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// JSON file: {"A": [[..]], "B": [[[..]], ..], "tau": [..], "name": ".."} (row-major;
    /// one B and one τ per delay; or factors "b" and "F" with B_j = b_j F_j instead of
    /// "B"). A B of numerical rank r < n is factored, so its map stores r delayed signals.
    case: PathBuf,
    /// Semi-discretization order: 1 (first), 0 (zeroth, updated) or 0-original.
    #[arg(long, default_value = "1")]
    order: String,
    /// Steps per (largest) delay, 2..=200000; default: automatic (k ≥ 20, h ≤ T_min/20).
    #[arg(long, allow_hyphen_values = true)]
    steps: Option<String>,
    /// Remove a multiplier μ = 1 (checked to 1e-8) before judging stability.
    #[arg(long)]
    exclude_trivial: bool,
    /// Print machine-readable JSON.
    #[arg(long)]
    json: bool,
}

pub fn parse_order(s: &str) -> anyhow::Result<Order> {
    match s {
        "1" | "first" => Ok(Order::First),
        "0" | "zeroth" | "0-updated" => Ok(Order::ZerothUpdated),
        "0-original" => Ok(Order::ZerothOriginal),
        _ => Err(input_error(format!(
            "--order {s:?}: accepted values are 1 (first order), 0 (zeroth order, updated), 0-original"
        ))),
    }
}

fn load(path: &PathBuf) -> anyhow::Result<(LinearDde, Option<String>, bool)> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("cannot read {}: {e}", path.display())))?;
    let case: DdeCase = serde_json::from_str(&text)
        .map_err(|e| input_error(format!("{}: not a valid DDE case: {e}", path.display())))?;
    let dde = case
        .to_dde()
        .map_err(|e| input_error(format!("{}: {e}", path.display())))?;
    Ok((dde, case.name, case.exclude_trivial))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let order = parse_order(&args.order)?;
    let (dde, name, case_trivial) = load(&args.case)?;
    // the map's size is at least k: a k above the size limit is refused here, with the flag
    let steps = match &args.steps {
        Some(text) => StepChoice::StepsPerDelay(crate::common::parse_count(
            "--steps",
            text,
            2..=drillstab::dde::sdm::STRUCTURED_LIMIT,
        )?),
        None => Method::default().steps,
    };
    let method = Method { order, steps };
    let trivial = (args.exclude_trivial || case_trivial).then_some(TRIVIAL_TOLERANCE);
    let pb = crate::common::stages("dde");
    pb.set_message("semi-discretized map and its spectrum");
    let v = analyse(&dde, &method, trivial);
    pb.finish_and_clear();
    let v = v.context("stability analysis failed")?;
    if args.json {
        let inputs = drillstab::report::records::DdeInputs {
            case: args.case.display().to_string(),
            name: name.clone(),
            dimension: dde.dim(),
            delays_s: dde.terms().iter().map(|t| t.tau).collect(),
            delay_ranks: dde.signal_widths(),
            order: match order {
                Order::First => "first",
                Order::ZerothUpdated => "zeroth-updated",
                Order::ZerothOriginal => "zeroth-original",
            }
            .to_string(),
            exclude_trivial: trivial.is_some(),
        };
        crate::common::print_json(
            "dde",
            inputs,
            drillstab::report::records::DdeRecord::from(&v),
        )?;
    } else {
        if let Some(n) = name {
            println!("{n}");
        }
        println!(
            "verdict            {}",
            if v.stable { "STABLE" } else { "UNSTABLE" }
        );
        println!(
            "spectral radius    {:.12}  (one step of the map)",
            v.spectrum.spectral_radius
        );
        println!(
            "growth rate        {:+.6e} 1/s  (ln|mu|/h)",
            v.spectrum.growth_rate
        );
        println!("frequency          {:.6} rad/s", v.spectrum.frequency);
        println!(
            "rightmost root     {:+.8} {:+.8}i 1/s  (Newton {})",
            v.rightmost_root.re,
            v.rightmost_root.im,
            match (v.newton_converged, v.newton_agrees) {
                (true, true) => "converged, agrees with SDM",
                (true, false) => "converged elsewhere; SDM estimate shown",
                _ => "did not converge; SDM estimate shown",
            }
        );
        let order_name = match order {
            Order::First => "first order",
            Order::ZerothUpdated => "zeroth order (updated)",
            Order::ZerothOriginal => "zeroth order (original)",
        };
        println!(
            "discretization     {order_name}, k = {} steps per delay, h = {:.6e} s",
            v.steps_per_delay, v.spectrum.step
        );
    }
    Ok(())
}
