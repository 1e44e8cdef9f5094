//! `drillstab params | modes | steady | point | linearize`: the model at one operating point.

use crate::common::{model_error, ParamsArg, PointArgs, RPM_PER_RAD_S};
use drillstab::modes::{Family, ModeSet};
use drillstab::params::DEFAULT_TOML;
use drillstab::structure::section_props;
use serde_json::json;

#[derive(clap::Args)]
pub struct ParamsCmd {
    /// Print the given file as the validated set in SI instead of the default template.
    #[command(flatten)]
    params: ParamsArg,
}

pub fn params(args: ParamsCmd) -> anyhow::Result<()> {
    match args.params.params {
        None => print!("{DEFAULT_TOML}"),
        Some(_) => print!("{}", args.params.load()?.to_toml_string()),
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct ModesCmd {
    #[command(flatten)]
    params: ParamsArg,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn modes(args: ModesCmd) -> anyhow::Result<()> {
    let p = args.params.load()?;
    let sections = section_props(&p);
    let model = crate::common::build_model(&p)?;
    let (na, nt) = (model.structure.axial_modes, model.structure.torsional_modes);
    let axial = ModeSet::compute(&sections, Family::AxialFreeFree, na)?;
    let fixed = ModeSet::compute(&sections, Family::AxialFixedFree, na)?;
    let torsion = ModeSet::compute(&sections, Family::TorsionalFixedFree, nt)?;
    if args.json {
        let list = |set: &ModeSet, mass_key: &str, with_top: bool| -> Vec<serde_json::Value> {
            set.modes
                .iter()
                .map(|m| {
                    let mut o = json!({"omega": m.omega, mass_key: m.modal_mass, "bit": m.bit});
                    if with_top {
                        o["top"] = json!(m.top);
                    }
                    o
                })
                .collect()
        };
        let out = json!({
            "axial": list(&axial, "modal_mass", true),
            "axial_fixed_free": list(&fixed, "modal_mass", true),
            "torsional": list(&torsion, "modal_inertia", false),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let table = |title: &str, set: &ModeSet, mass_unit: &str| {
        println!("{title}");
        println!(
            "  {:>3} {:>12} {:>10} {:>14} {:>10} {:>10} {:>16}",
            "j",
            "omega rad/s",
            "f Hz",
            format!("modal mass {mass_unit}"),
            "bit",
            "top",
            format!("bit^2/mass 1/{mass_unit}")
        );
        for (j, m) in set.modes.iter().enumerate() {
            println!(
                "  {:>3} {:>12.4} {:>10.4} {:>14.6e} {:>10.6} {:>10.6} {:>16.6e}",
                j + 1,
                m.omega,
                m.omega / (2.0 * std::f64::consts::PI),
                m.modal_mass,
                m.bit,
                m.top,
                m.bit * m.bit / m.modal_mass
            );
        }
    };
    println!(
        "string: {} sections, L = {:.1} m, m = {:.1} kg (rigid-body mode, free-free: omega = 0, bit^2/mass = 1/m = {:.6e} 1/kg)",
        sections.len(),
        axial.total_length(),
        axial.total_mass(),
        1.0 / axial.total_mass()
    );
    table("axial, free-free (hook-load top)", &axial, "kg");
    table("axial, fixed-free (constant-velocity top)", &fixed, "kg");
    table("torsional, fixed-free", &torsion, "kg*m^2");
    Ok(())
}

#[derive(clap::Args)]
pub struct PointCmd {
    #[command(flatten)]
    params: ParamsArg,
    #[command(flatten)]
    point: PointArgs,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn steady(args: PointCmd) -> anyhow::Result<()> {
    let p = args.params.load()?;
    let (speed, wob) = args.point.parse()?;
    let model = crate::common::build_model(&p)?;
    let s = model.steady(speed, wob).map_err(model_error)?;
    if args.json {
        let out = json!({
            "speed_rad_s": s.rotary_speed, "wob": s.wob,
            "v0": s.v0, "depth_of_cut": s.depth_of_cut, "tau0": s.tau0,
            "torque": s.torque, "wob_bit": s.wob_bit,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "operating point   {:.4} rad/s ({:.2} rpm), W0 = {:.3} kN",
        speed,
        speed * RPM_PER_RAD_S,
        wob / 1e3
    );
    println!(
        "rate of penetration V0   {:.6e} m/s  = {:.3} m/h = {:.2} ft/h",
        s.v0,
        s.v0 * 3600.0,
        s.v0 * 3600.0 / 0.3048
    );
    println!(
        "depth of cut d0          {:.4} mm per revolution",
        s.depth_of_cut * 1e3
    );
    println!("delay tau0               {:.6} s", s.tau0);
    println!("torque on bit            {:.2} N*m", s.torque);
    println!("WOB at the bit           {:.3} kN", s.wob_bit / 1e3);
    Ok(())
}

pub fn point(args: PointCmd) -> anyhow::Result<()> {
    let p = args.params.load()?;
    let (speed, wob) = args.point.parse()?;
    let model = crate::common::build_model(&p)?;
    let v = model.point(speed, wob).map_err(model_error)?;
    if args.json {
        let out = json!({
            "stable": v.stable,
            "growth_rate": v.growth_rate,
            "frequency": v.frequency,
            "mechanism": v.mechanism.map(|m| m.as_str()),
            "motion": v.dominant.as_str(),
            "axial_energy_share": v.axial_energy_share,
            "rightmost_root": {"re": v.rightmost_root.re, "im": v.rightmost_root.im},
            "newton_converged": v.newton_converged,
            "characteristic_root": v.characteristic_root.map(|r| json!({"re": r.re, "im": r.im})),
            "route": model.route().as_str(),
            "sdm_modes": {
                "axial": model.structure.axial_modes,
                "torsional": model.structure.torsional_modes,
                "residual_flexibility_coordinates": model.structure.residual,
            },
            "steps_per_delay": v.steps_per_delay,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "operating point   {:.4} rad/s ({:.2} rpm), W0 = {:.3} kN, {} top",
        speed,
        speed * RPM_PER_RAD_S,
        wob / 1e3,
        p.model.top.as_str()
    );
    println!("model             {}", crate::common::route_line(&model));
    println!(
        "verdict           {}",
        if v.stable {
            "STABLE (steady drilling)"
        } else {
            "UNSTABLE"
        }
    );
    println!("growth rate       {:+.6e} 1/s", v.growth_rate);
    println!(
        "frequency         {:.4} rad/s ({:.4} Hz)",
        v.frequency,
        v.frequency / (2.0 * std::f64::consts::PI)
    );
    if let Some(m) = v.mechanism {
        println!(
            "mechanism         {} (the loop the critical root comes from)",
            m.label()
        );
    }
    println!(
        "critical motion   {} ({:.0} % of the mode's energy axial)",
        v.dominant.as_str(),
        100.0 * v.axial_energy_share,
    );
    println!(
        "rightmost root    {:+.6} {:+.6}i 1/s (SDM model, {})",
        v.rightmost_root.re,
        v.rightmost_root.im,
        if v.newton_converged {
            "Newton-refined"
        } else {
            "SDM estimate"
        }
    );
    if let Some(r) = v.characteristic_root {
        println!(
            "                  {:+.6} {:+.6}i 1/s (Newton on the characteristic function, route {})",
            r.re,
            r.im,
            model.route().as_str()
        );
    }
    println!(
        "SDM               k = {} steps per delay, h = {:.4e} s",
        v.steps_per_delay, v.step
    );
    Ok(())
}

pub fn linearize(args: PointCmd) -> anyhow::Result<()> {
    let p = args.params.load()?;
    let (speed, wob) = args.point.parse()?;
    let model = crate::common::build_model(&p)?;
    let lin = model.linearize(speed, wob).map_err(model_error)?;
    let n = lin.dde.dim();
    let rows = |m: &faer::Mat<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
            .collect()
    };
    let b = lin.dde.delay_matrix(0);
    let out = json!({
        "name": format!(
            "drillstab linearization at {speed} rad/s, W0 = {wob} N; state x = [q; dq/dt], n_q = {}, q = axial coordinates then torsional (SI)",
            lin.n_q
        ),
        "A": rows(lin.dde.a()),
        "B": [rows(&b)],
        "tau": [lin.tau0],
        "exclude_trivial": lin.has_trivial_root,
    });
    debug_assert_eq!(b.nrows(), n);
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
