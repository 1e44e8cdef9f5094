//! `drillstab paper`: the paper's whole analysis on one parameter set, as a self-contained
//! HTML report with the PNG/SVG and CSV of every figure. Every sentence with a number in
//! the findings is computed here from the data.

use super::figures::{chart_figure, rop_figure, RPM_PER_RAD_S};
use super::html::{self, escape, Section};
use super::limit_figures::{
    convergence_table_csv, wearflat_caption, wob_limit_csv, wob_limit_figure,
};
use super::plot::{Figure, PlotError};
use super::sim_figures::{operating_point_label, sim_figures};
use super::units::UnitSystem;
use crate::analysis::chart::{trace_chart, ChartSpec, POINTS_HEADER};
use crate::analysis::wob_limit::convergence::convergence_table;
use crate::analysis::wob_limit::study::{limit_curve, scale_damping, Curve};
use crate::analysis::wob_limit::{threshold_speed, Threshold, WobLimitOptions, WobMax};
use crate::analysis::{DrillingModel, ModelError};
use crate::params::{Damping, ParamError, Params};
use crate::sim::{simulate, SimError, SimOptions};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
/// What can go wrong while writing the report.
pub enum PaperError {
    #[error(transparent)]
    /// The model failed.
    Model(#[from] ModelError),
    #[error(transparent)]
    /// The parameters cannot be used.
    Param(#[from] ParamError),
    #[error(transparent)]
    /// A figure could not be drawn.
    Plot(#[from] PlotError),
    #[error(transparent)]
    /// A simulation failed.
    Sim(#[from] SimError),
    #[error("{path}: {source}")]
    /// A file could not be written.
    Io {
        /// The file path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    #[error("the threshold speed could not be found in the search range; the report needs it to place its speed axis")]
    /// No threshold speed in the search range.
    NoThreshold,
}

/// Resolution of the report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperOptions {
    /// Speeds per W0_max curve.
    pub curve_points: usize,
    /// Chart refinement levels over 16 coarse cells.
    pub chart_levels: u32,
    /// Simulated time of each time-domain run \[s\].
    pub sim_duration: f64,
    /// Units of the figures' axes and labels.
    pub units: UnitSystem,
}

impl Default for PaperOptions {
    fn default() -> Self {
        Self {
            curve_points: 41,
            chart_levels: 3,
            sim_duration: 60.0,
            units: UnitSystem::Si,
        }
    }
}

impl PaperOptions {
    /// A coarse report (tests, previews).
    pub fn quick() -> Self {
        Self {
            curve_points: 9,
            chart_levels: 1,
            sim_duration: 10.0,
            units: UnitSystem::Si,
        }
    }
}

/// What the run produced.
#[derive(Debug, Clone)]
pub struct PaperSummary {
    /// The findings, one sentence each.
    pub findings: Vec<String>,
    /// The files written.
    pub files: Vec<PathBuf>,
    /// The threshold speed the report is built around.
    pub threshold: Threshold,
}

/// (Ω, W0_max) where a limit exists.
fn limit_points(c: &Curve) -> Vec<(f64, f64)> {
    c.limits
        .iter()
        .filter_map(|l| l.wob().map(|w| (l.rotary_speed, w)))
        .collect()
}

/// "rises to a peak, then falls" / "decreases monotonically" / ... from the numbers.
fn shape(c: &Curve) -> String {
    let p = limit_points(c);
    if p.len() < 3 {
        return "has too few stable speeds to describe".into();
    }
    let k = p
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .map(|x| x.0)
        .unwrap_or(0);
    let rise = (p[k].1 - p[0].1) / p[k].1;
    let fall = (p[k].1 - p[p.len() - 1].1) / p[k].1;
    let decreasing = p.windows(2).all(|w| w[1].1 <= w[0].1 * (1.0 + 1e-9));
    let increasing = p.windows(2).all(|w| w[1].1 >= w[0].1 * (1.0 - 1e-9));
    if decreasing {
        "decreases monotonically".into()
    } else if increasing {
        "increases monotonically".into()
    } else if rise > 0.02 && fall > 0.02 {
        format!(
            "rises by {:.0} % to a peak of {:.1} kN at {:.1} rad/s, then falls by {:.0} %",
            100.0 * rise,
            p[k].1 / 1e3,
            p[k].0,
            100.0 * fall
        )
    } else {
        format!(
            "is nearly flat with a shallow peak ({:.1} % rise, {:.1} % fall)",
            100.0 * rise,
            100.0 * fall
        )
    }
}

fn curve(label: &str, p: &Params, speeds: &[f64]) -> Result<Curve, PaperError> {
    Ok(limit_curve(label, p, speeds, &WobLimitOptions::default())?)
}

struct Writer {
    dir: PathBuf,
    files: Vec<PathBuf>,
}

impl Writer {
    fn text(&mut self, name: &str, text: &str) -> Result<String, PaperError> {
        let path = self.dir.join(name);
        super::write_atomic(&path, text.as_bytes()).map_err(|source| PaperError::Io {
            path: path.clone(),
            source,
        })?;
        self.files.push(path);
        Ok(name.to_string())
    }

    /// Writes stem.png, stem.svg and returns the SVG text.
    fn figure(&mut self, stem: &str, fig: &Figure) -> Result<String, PaperError> {
        let path = self.dir.join(stem);
        fig.write(&path)?;
        self.files.push(path.with_extension("png"));
        self.files.push(path.with_extension("svg"));
        Ok(fig.to_svg()?)
    }
}

fn kn(w: f64) -> String {
    format!("{:.1} kN", w / 1e3)
}

fn speed_text(w: f64) -> String {
    format!("{:.2} rad/s ({:.0} rpm)", w, w * RPM_PER_RAD_S)
}

/// The inputs, with units.
fn inputs_table(p: &Params, model: &DrillingModel) -> String {
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut add = |k: &str, v: String| rows.push(vec![k.to_string(), v]);
    for (i, s) in p.string.sections.iter().enumerate() {
        add(
            &format!("section {} ({})", i + 1, s.name),
            format!(
                "L = {} m, OD = {:.2} mm, ID = {:.2} mm, E = {} GPa, G = {} GPa, ρ = {} kg/m³ (A = {:.4e} m², J = {:.4e} m⁴)",
                s.length,
                s.outer_diameter * 1e3,
                s.inner_diameter * 1e3,
                s.youngs_modulus / 1e9,
                s.shear_modulus / 1e9,
                s.density,
                s.area(),
                s.polar_moment()
            ),
        );
    }
    add(
        "string mass m, weight W_s",
        format!(
            "{:.1} kg, {}",
            model.structure.total_mass,
            kn(model.structure.total_mass * p.string.gravity)
        ),
    );
    add(
        "bit",
        format!(
            "radius a = {} mm, N = {} blades",
            p.bit.radius * 1e3,
            p.bit.blades
        ),
    );
    add(
        "rock",
        format!(
            "ε = {} MPa, ζ = {}, σ = {} MPa, ℓ = {} mm (total), γ = {}",
            p.rock.intrinsic_specific_energy / 1e6,
            p.rock.cutting_force_ratio,
            p.rock.contact_strength / 1e6,
            p.rock.wearflat_length * 1e3,
            p.rock.bit_constant
        ),
    );
    add("wearflat load a·σ·ℓ", kn(model.bit.wearflat_force()));
    add(
        "friction",
        format!(
            "{} law, μ_s = {}, μ_c = {}, decay = {}, acting on the {}",
            p.friction.law.as_str(),
            p.friction.static_coefficient,
            p.friction.kinetic_coefficient,
            match p.friction.law {
                crate::params::FrictionLaw::Exponential =>
                    format!("γ_v = {} s/rad", p.friction.decay),
                crate::params::FrictionLaw::Gaussian => format!("ω_s = {} rad/s", p.friction.decay),
                crate::params::FrictionLaw::Constant => "none (constant μ)".to_string(),
            },
            p.friction.acts_on.as_str()
        ),
    );
    add(
        "damping",
        match p.damping {
            Damping::Modal { axial_ratio, torsional_ratio, rigid_body_drag } => format!(
                "modal: ζ_a = {axial_ratio}, ζ_t = {torsional_ratio}, rigid-body drag c_r = {rigid_body_drag} N·s/m"
            ),
            Damping::MassProportional { axial_rate, torsional_rate } => {
                format!("mass-proportional: α_a = {axial_rate} 1/s, α_t = {torsional_rate} 1/s")
            }
            Damping::Rayleigh { axial_mass_rate, torsional_mass_rate, axial_stiffness_rate, torsional_stiffness_rate } => format!(
                "Rayleigh: α_a = {axial_mass_rate} 1/s, α_t = {torsional_mass_rate} 1/s, β_a = {axial_stiffness_rate} s, β_t = {torsional_stiffness_rate} s"
            ),
        },
    );
    add(
        "model",
        format!(
            "{} top, {} axial + {} torsional modes (highest kept: {:.1} rad/s), state-dependent delay: {}, velocity weakening: {}, regenerative cutting: {}",
            p.model.top.as_str(),
            p.model.axial_modes,
            p.model.torsional_modes,
            model.structure.omega_max,
            p.model.state_dependent_delay,
            p.model.velocity_weakening,
            p.model.regenerative
        ),
    );
    add(
        "SDM",
        format!(
            "{} order, steps per delay: {}",
            p.analysis.sdm_order.as_str(),
            p.analysis
                .steps_per_delay
                .map_or("auto: max(30, ⌈τ0/(T_min/20)⌉)".to_string(), |k| k
                    .to_string())
        ),
    );
    html::table(&["input", "value"], &rows)
}

const ASSUMPTIONS: &[&str] = &[
    "Axial motion = rigid-body motion of the centre of mass U(t) + elastic vibration on free–free bar modes; torsion on fixed–free shaft modes (ideal speed source at the top) (docs/model.md#the-drill-string-equations).",
    "Hook-load top: the hook load is constant, H = W_s − W0, so W0 is the weight minus the hook load (docs/model.md#the-drill-string-equations).",
    "Bit–rock law of Detournay & Defourny / Richard et al.: cutting W_c = aζεd, T_c = ½a²εd and wearflat friction T_f = ½aγμ(Φ̇_b)·aσℓ (docs/model.md#bit-rock-law); d is the depth per revolution, ℓ the total wearflat length (docs/model.md#modelling-choices-and-limits).",
    "Regenerative cutting with the state-dependent delay Φ_b(t) − Φ_b(t − τ) = 2π/N, linearized including the delay perturbation (term −r[φ_b − φ_b(t − τ0)], r = V0/Ω) (docs/model.md#linearisation).",
    "Stability boundaries on the exact route: the scalar characteristic function of the bit loop with the bit receptances of the continuous string, no mode count (docs/model.md#the-exact-route); W0_max by the D-subdivision in the depth of cut with an argument-principle count, the threshold by the D-subdivision of the two loops in the rotary speed. Independent check: first-order semi-discretization of the finite-mode model (automatic mode counts plus a residual-flexibility coordinate, trivial multiplier μ = 1 of the hook model removed) just below and above each W0_max (docs/model.md#the-modal-route-and-semi-discretization).",
    "Mechanism (bit bounce or stick-slip): the loop of the bit that the critical root comes from, followed to a vanishing depth of cut (docs/model.md#mechanism); the energy split of the mode is its motion.",
    "The constant-top-velocity model is compared at the same steady state (same Ω, V0, d0 and bit WOB) (docs/model.md#top-boundary-conditions).",
];

/// Runs the whole analysis and writes `report.html` and every figure into `out`.
pub fn write_paper(
    params: &Params,
    out: &Path,
    options: &PaperOptions,
    progress: &dyn Fn(&str),
) -> Result<PaperSummary, PaperError> {
    std::fs::create_dir_all(out).map_err(|source| PaperError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let mut w = Writer {
        dir: out.to_path_buf(),
        files: Vec::new(),
    };
    let model = DrillingModel::new(params)?;
    let wearflat = model.bit.wearflat_force();
    let units = options.units;
    let mut sections: Vec<Section> = Vec::new();
    let mut findings: Vec<String> = Vec::new();

    progress("threshold speed");
    let th = threshold_speed(&model)?.ok_or(PaperError::NoThreshold)?;
    findings.push(format!(
        "Steady drilling is unstable for every WOB below the threshold speed {}; the instability there is {} (critical frequency {:.2} rad/s = {:.2}·Ω).",
        speed_text(th.rotary_speed),
        th.mechanism.label(),
        th.frequency,
        th.frequency / th.rotary_speed
    ));
    let lo = 0.6 * th.rotary_speed;
    let hi = (3.3 * th.rotary_speed).max(lo + 1.0);
    let n = options.curve_points.max(3);
    let speeds: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();

    // 1. chart
    progress("stability chart");
    let spec = ChartSpec {
        speed: (0.5 * th.rotary_speed, hi),
        wob: (0.5 * wearflat, 300e3_f64.max(4.0 * wearflat)),
        coarse_cells: 16,
        levels: options.chart_levels,
    };
    let chart = trace_chart(
        &spec,
        &BTreeMap::new(),
        |s, wob| model.chart_node(s, wob),
        |_| Ok::<(), ModelError>(()),
    )?;
    let mut csv = format!("{POINTS_HEADER}\n");
    for nd in &chart.nodes {
        csv.push_str(&nd.csv_row());
        csv.push('\n');
    }
    let files = vec![
        w.text("chart_points.csv", &csv)?,
        "chart.png".into(),
        "chart.svg".into(),
    ];
    let exact = match model.route() {
        crate::params::Route::Exact => Some(crate::analysis::wob_limit::exact_boundary(
            &model,
            chart.spec.speed,
            chart.spec.finest_cells() as usize + 1,
        )?),
        crate::params::Route::Modal => None,
    };
    let svg = w.figure(
        "chart",
        &chart_figure(&chart, None, wearflat, exact.as_deref(), units),
    )?;
    sections.push(Section {
        id: "fig-chart".into(),
        title: "Stability chart in the (rotary speed, WOB) plane".into(),
        intro: format!(
            "<p>Adaptive SDM tracing: {} nodes evaluated (a brute-force grid at the same resolution has {}). Shading: stable; unstable by bit bounce or by stick-slip (the loop the rightmost root comes from, followed to a vanishing depth of cut); no cutting below the wearflat load.</p>",
            chart.evaluations,
            (spec.finest_cells() + 1).pow(2)
        ),
        figures: vec![svg],
        files,
        ..Default::default()
    });

    // 2. damping levels
    progress("W0_max for three damping levels");
    let damping: Vec<Curve> = [
        (1.0, "baseline damping"),
        (2.0, "damping × 2"),
        (3.0, "damping × 3"),
    ]
    .iter()
    .map(|&(s, label)| {
        curve(
            label,
            &{
                let mut q = params.clone();
                q.damping = scale_damping(&params.damping, s);
                q
            },
            &speeds,
        )
    })
    .collect::<Result<_, _>>()?;
    for c in &damping {
        findings.push(format!(
            "With {}, W0_max(Ω) {} over {:.1}–{:.1} rad/s.",
            c.label,
            shape(c),
            lo,
            hi
        ));
    }
    let files = vec![
        w.text("wob_max_damping.csv", &wob_limit_csv(&damping))?,
        "wob_max_damping.png".into(),
        "wob_max_damping.svg".into(),
    ];
    let svg = w.figure(
        "wob_max_damping",
        &wob_limit_figure(
            &damping,
            "Maximum allowable WOB for three damping levels",
            units,
        ),
    )?;
    sections.push(Section {
        id: "fig-damping".into(),
        title: "Maximum allowable WOB vs rotary speed for three damping levels".into(),
        intro: "<p>W0_max(Ω): the first loss of stability along increasing WOB (no marker: unstable at every WOB). Damping × s multiplies ζ_a, ζ_t and c_r (or α_a, α_t).</p>".into(),
        figures: vec![svg],
        files,
        ..Default::default()
    });

    // 3. hook vs constant velocity
    progress("hook-load vs constant-top-velocity model");
    let baseline = &damping[0];
    let cv = curve(
        "constant top velocity",
        &params.with_override("model.top", "constant-velocity")?,
        &speeds,
    )?;
    let hook = Curve {
        label: "hook load (axial rigid-body dynamics)".into(),
        ..baseline.clone()
    };
    let ratios: Vec<f64> = hook
        .limits
        .iter()
        .zip(&cv.limits)
        .filter_map(|(a, b)| Some((b.wob()? - wearflat) / (a.wob()? - wearflat)))
        .collect();
    let area_ratio = cv.stable_area() / hook.stable_area();
    if !ratios.is_empty() {
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        findings.push(format!(
            "The constant-top-velocity model, compared at the same steady state, allows on average {:.0} % of the hook-load model's excess WOB W0_max − W_f (range {:.0}–{:.0} %), a stable area {:.0} % as large; its W0_max(Ω) {}.",
            100.0 * mean,
            100.0 * ratios.iter().copied().fold(f64::INFINITY, f64::min),
            100.0 * ratios.iter().copied().fold(0.0, f64::max),
            100.0 * area_ratio,
            shape(&cv)
        ));
    }
    let pair = [hook, cv];
    let files = vec![
        w.text("wob_max_top.csv", &wob_limit_csv(&pair))?,
        "wob_max_top.png".into(),
        "wob_max_top.svg".into(),
    ];
    let svg = w.figure(
        "wob_max_top",
        &wob_limit_figure(&pair, "Hook-load model vs constant top velocity", units),
    )?;
    sections.push(Section {
        id: "fig-top".into(),
        title: "Axial rigid-body dynamics (hook load) vs constant top velocity".into(),
        figures: vec![svg],
        files,
        ..Default::default()
    });

    // 4. mechanisms
    progress("velocity weakening, regeneration, state-dependent delay");
    let mut variants = vec![Curve {
        label: "full model".into(),
        ..baseline.clone()
    }];
    for (key, label) in [
        ("model.velocity_weakening", "no velocity weakening (μ' = 0)"),
        (
            "model.regenerative",
            "no regeneration (quasi-static depth of cut)",
        ),
        ("model.state_dependent_delay", "constant delay (r = 0)"),
    ] {
        let mut p = params.with_override(key, "false")?;
        let mut label = label.to_string();
        if key == "model.regenerative" && p.analysis.route == crate::params::Route::Exact {
            // the quasi-static cut has no exact route (its loop gain grows with frequency)
            p.analysis.route = crate::params::Route::Modal;
            label = "no regeneration (quasi-static depth of cut; finite-mode model)".into();
        }
        variants.push(curve(&label, &p, &speeds)?);
    }
    let no_limit = |c: &Curve| {
        c.limits
            .iter()
            .filter(|l| matches!(l.wob_max, WobMax::NoLimitBelow { .. }))
            .count()
    };
    let first_stable = |c: &Curve| {
        c.limits
            .iter()
            .find(|l| !matches!(l.wob_max, WobMax::UnstableAtEveryWob))
            .map(|l| l.rotary_speed)
    };
    let just_above = baseline.limits.iter().position(|l| l.wob().is_some());
    if let Some(k) = just_above {
        if let (Some(a), Some(b)) = (baseline.limits[k].wob(), variants[1].limits[k].wob()) {
            findings.push(format!(
                "Without velocity weakening W0_max just above the threshold ({:.1} rad/s) is {} instead of {} (× {:.2}); the baseline curve {} while this one {}.",
                baseline.limits[k].rotary_speed,
                kn(b),
                kn(a),
                (b - wearflat) / (a - wearflat),
                shape(baseline),
                shape(&variants[1])
            ));
        }
    }
    if let (Some(a), Some(b)) = (first_stable(baseline), first_stable(&variants[2])) {
        findings.push(format!(
            "Without regeneration the first stable speed of the grid is {:.1} rad/s instead of {:.1} rad/s.",
            b, a
        ));
    }
    findings.push(format!(
        "With a constant delay (no state-dependent term, r = 0), {} of the {} speeds above the first stable one have no WOB limit up to the string weight (full model: {}).",
        no_limit(&variants[3]),
        variants[3].limits.iter().filter(|l| !matches!(l.wob_max, WobMax::UnstableAtEveryWob)).count(),
        no_limit(baseline)
    ));
    let files = vec![
        w.text("wob_max_variants.csv", &wob_limit_csv(&variants))?,
        "wob_max_variants.png".into(),
        "wob_max_variants.svg".into(),
    ];
    let svg = w.figure(
        "wob_max_variants",
        &wob_limit_figure(
            &variants,
            "Effect of velocity weakening, regeneration and the state-dependent delay",
            units,
        ),
    )?;
    sections.push(Section {
        id: "fig-variants".into(),
        title: "Velocity-weakening friction, regenerative cutting and the state-dependent delay".into(),
        intro: "<p>Each mechanism switched off in turn (docs/model.md#model-variants). A curve missing at high WOB means no limit up to the string weight.</p>".into(),
        figures: vec![svg],
        files,
        ..Default::default()
    });

    // 5. parameters
    progress("parameter studies");
    let last = params.string.sections.len();
    let bha_od = params.string.sections[last - 1].outer_diameter;
    let bha_len_key = format!("string.section.{last}.length");
    let bha_od_key = format!("string.section.{last}.outer_diameter");
    let studies: Vec<Study> = vec![
        Study::new(
            "rock.intrinsic_specific_energy",
            "intrinsic specific energy ε",
            scaled(params.rock.intrinsic_specific_energy, 1e-6, "MPa"),
        ),
        Study::new(
            "rock.contact_strength",
            "contact strength σ",
            scaled(params.rock.contact_strength, 1e-6, "MPa"),
        ),
        Study::new(
            "rock.cutting_force_ratio",
            "cutting-force ratio ζ",
            scaled(params.rock.cutting_force_ratio, 1.0, ""),
        ),
        Study::new(
            "rock.wearflat_length",
            "wearflat length ℓ",
            scaled(params.rock.wearflat_length, 1e3, "mm"),
        ),
        Study::new(
            "string.section.1.length",
            "drill-pipe length L1",
            scaled(params.string.sections[0].length, 1.0, "m"),
        ),
        Study::new(
            &bha_len_key,
            "BHA length",
            scaled(params.string.sections[last - 1].length, 1.0, "m"),
        ),
        Study::new(
            &bha_od_key,
            "BHA outer diameter",
            [0.92, 1.0, 1.08]
                .iter()
                .map(|f| (format!("{:.1} mm", f * bha_od * 1e3), f * bha_od))
                .collect(),
        ),
    ];
    let mut figures = Vec::new();
    let mut files = Vec::new();
    let mut rows: Vec<Vec<String>> = Vec::new();
    // (study, what its figure draws as W_f), to say it in the caption
    let mut wearflat_notes: Vec<(String, String)> = Vec::new();
    for Study { key, name, values } in &studies {
        let mut cs = Vec::new();
        for (label, v) in values {
            let p = params.with_override(key, &format!("{v}"))?;
            let c = curve(&format!("{name} = {label}"), &p, &speeds)?;
            let t = c.threshold;
            let peak = c.peak();
            rows.push(vec![
                name.clone(),
                label.clone(),
                t.map_or("—".into(), |t| format!("{:.2}", t.rotary_speed)),
                peak.map_or("—".into(), |p| format!("{:.1}", p.1 / 1e3)),
                peak.map_or("—".into(), |p| format!("{:.1}", p.0)),
                format!("{:.0}", c.stable_area() / 1e3),
            ]);
            cs.push(c);
        }
        let stem = format!("study_{}", key.replace('.', "_"));
        files.push(w.text(&format!("{stem}.csv"), &wob_limit_csv(&cs))?);
        files.push(format!("{stem}.png"));
        figures.push(w.figure(
            &stem,
            &wob_limit_figure(&cs, &format!("Effect of the {name}"), units),
        )?);
        wearflat_notes.push((name.clone(), wearflat_caption(&cs, units)));
    }
    sections.push(Section {
        id: "fig-parameters".into(),
        title: "Effect of rock and drill-string parameters".into(),
        intro: format!(
            "<p>Each parameter at 75 %, 100 % and 125 % of its value (BHA outer diameter ± 8 %), all else fixed. The table gives the threshold speed, the peak of W0_max and the stable area ∫(W0_max − W_f) dΩ over the speed grid (computed with each set's own W_f). The figures draw {}.</p>",
            escape(&{
                // the common caption once, then the studies whose figure draws otherwise
                let mut seen: Vec<(&str, Vec<&str>)> = Vec::new();
                for (name, note) in &wearflat_notes {
                    match seen.iter_mut().find(|(n, _)| *n == note.as_str()) {
                        Some((_, names)) => names.push(name),
                        None => seen.push((note, vec![name])),
                    }
                }
                seen.iter()
                    .map(|(note, names)| format!("{note} for {}", names.join(", ")))
                    .collect::<Vec<_>>()
                    .join("; ")
            })
        ),
        figures,
        table: html::table(&["parameter", "value", "threshold [rad/s]", "peak W0_max [kN]", "at [rad/s]", "stable area [kN·rad/s]"], &rows),
        files,
        ..Default::default()
    });

    // 6. steady state
    progress("steady axial speed");
    let rop_speeds: Vec<f64> = (0..41)
        .map(|k| hi * (0.02 + 0.98 * k as f64 / 40.0))
        .collect();
    let rop_wobs: Vec<f64> = (0..41).map(|k| 300e3 * k as f64 / 40.0).collect();
    let rop = crate::analysis::rop::rop_curves(
        &model,
        &rop_speeds,
        &[50e3, 100e3, 150e3],
        &rop_wobs,
        &[
            th.rotary_speed,
            2.0 * th.rotary_speed,
            3.0 * th.rotary_speed,
        ],
    )?;
    let mut rop_rows = super::records::RopRecord::rows(&rop.vs_speed);
    rop_rows.extend(super::records::RopRecord::rows(&rop.vs_wob));
    let rop_csv = super::records::to_csv(&rop_rows).expect("ROP records are flat");
    let s_ref = model.steady_or_idle(th.rotary_speed * 2.0, 100e3)?;
    findings.push(format!(
        "The steady axial speed is zero up to the wearflat load ({}) and V0 = Ω(W0 − aσℓ)/(2πaζε + C00Ω) above it: {:.2} m/h at {} and 100 kN (depth of cut {:.2} mm per revolution).",
        kn(wearflat),
        s_ref.v0 * 3600.0,
        speed_text(s_ref.rotary_speed),
        s_ref.depth_of_cut * 1e3
    ));
    let files = vec![
        w.text("rop.csv", &rop_csv)?,
        "rop_vs_speed.png".into(),
        "rop_vs_wob.png".into(),
    ];
    let f1 = w.figure(
        "rop_vs_speed",
        &rop_figure(
            "Steady axial speed vs rotary speed",
            &rop.vs_speed,
            rop.threshold.as_ref(),
            true,
            units,
        ),
    )?;
    let f2 = w.figure(
        "rop_vs_wob",
        &rop_figure(
            "Steady axial speed vs WOB",
            &rop.vs_wob,
            rop.threshold.as_ref(),
            false,
            units,
        ),
    )?;
    let unstable_share = {
        let cutting: Vec<_> = rop
            .vs_speed
            .iter()
            .chain(&rop.vs_wob)
            .flat_map(|c| &c.points)
            .filter(|p| p.steady.v0 > 0.0)
            .collect();
        let n = cutting.iter().filter(|p| !p.stable).count();
        100.0 * n as f64 / cutting.len().max(1) as f64
    };
    sections.push(Section {
        id: "fig-rop".into(),
        title: "Steady-state axial speed (rate of penetration)".into(),
        intro: format!(
            "<p>Solid where steady drilling is stable (W_f &lt; W0 &lt; W0_max(Ω)), dashed where the linear analysis finds it unstable: such a ROP is not achievable as steady drilling. {:.0} % of the drawn points with cutting are unstable. The vertical line is the threshold speed {}, below which no WOB is stable; on the ROP-vs-WOB curves W0_max is marked.</p>",
            unstable_share,
            escape(&super::figures::speed_text(units, th.rotary_speed))
        ),
        figures: vec![f1, f2],
        files,
        ..Default::default()
    });

    // 7. convergence
    progress("convergence table");
    let probe = [
        1.25 * th.rotary_speed,
        1.65 * th.rotary_speed,
        2.5 * th.rotary_speed,
    ];
    let table = convergence_table(params, &probe)?;
    let rows: Vec<Vec<String>> = table
        .iter()
        .map(|r| {
            let exact = r.route == crate::params::Route::Exact;
            let mut row = vec![
                if exact {
                    "exact: continuous string".to_string()
                } else {
                    r.axial_modes.to_string()
                },
                if exact {
                    "—".to_string()
                } else {
                    r.torsional_modes.to_string()
                },
                if exact {
                    "—".to_string()
                } else {
                    format!("× {}", r.steps_factor)
                },
                r.threshold.map_or("—".into(), |t| format!("{t:.3}")),
            ];
            row.extend(r.wob_max.iter().map(|w| match w {
                WobMax::Limit { wob, .. } => format!("{:.2}", wob / 1e3),
                WobMax::UnstableAtEveryWob => "unstable".into(),
                WobMax::NoLimitBelow { .. } => "no limit".into(),
            }));
            row
        })
        .collect();
    let heads: Vec<String> = probe
        .iter()
        .map(|w| format!("W0_max at {w:.1} rad/s [kN]"))
        .collect();
    let mut header = vec![
        "axial modes",
        "torsional modes",
        "SDM steps (× automatic)",
        "threshold [rad/s]",
    ];
    header.extend(heads.iter().map(String::as_str));
    let files = vec![w.text("convergence.csv", &convergence_table_csv(&probe, &table))?];
    sections.push(Section {
        id: "tab-convergence".into(),
        title: "Convergence in the number of modes and SDM steps".into(),
        intro: "<p>Every other number of this report is computed on the exact route: the bit receptances of the continuous string, with no mode count (last row). The rows above are the finite-mode (Galerkin) model at fixed mode counts, for comparison: its threshold speed converges slowly to the exact one, like 1/n_a (the truncated modes' static bit compliance is missing), while W0_max above the threshold converges fast. On the modal rows W0_max comes from the same characteristic equation with the finite-mode receptances (confirmed by the SDM), so doubling the SDM steps moves only the SDM-bisected threshold.</p>".into(),
        table: html::table(&header, &rows),
        files,
        ..Default::default()
    });

    // 8. time domain
    progress("time-domain simulations");
    let s_sim = 1.65 * th.rotary_speed;
    let k_sim = speeds.iter().position(|&s| s >= s_sim).unwrap_or(0);
    let limit_there = baseline.limits.get(k_sim).and_then(|l| l.wob());
    let mut sim_section = Section {
        id: "fig-time".into(),
        title: "Time-domain confirmation (nonlinear simulation)".into(),
        intro: "<p>The nonlinear reduced model (state-dependent delay solved at every step, loss of contact, stick) started from the steady state with a bit-speed kick of 0.5 rad/s, on each side of the stability boundary. An unstable point runs until the perturbation has grown about e¹² times, so the limit cycle is reached.</p>".into(),
        ..Default::default()
    };
    match limit_there {
        Some(limit) => {
            let s = baseline.limits[k_sim].rotary_speed;
            let mut rows = Vec::new();
            for (label, wob) in [
                ("stable", wearflat + 0.6 * (limit - wearflat)),
                ("unstable", wearflat + 1.3 * (limit - wearflat)),
            ] {
                let verdict = model.point(s, wob)?;
                let duration = if verdict.stable {
                    options.sim_duration
                } else {
                    (12.0 / verdict.growth_rate.max(1e-9)).clamp(options.sim_duration, 600.0)
                };
                let mut opts = SimOptions {
                    duration,
                    ..SimOptions::default()
                };
                opts.perturbation.bit_speed = 0.5;
                let r = simulate(&model, s, wob, &opts)?;
                let prefix = format!(
                    "{} ({label} by the linear analysis)",
                    operating_point_label(&r, units)
                );
                for (stem, fig) in sim_figures(&r, &prefix, units) {
                    // the bit speed, WOB and torque histories and the phase portrait
                    if ["sim_bit_speed", "sim_wob", "sim_torque", "sim_phase_torque"]
                        .contains(&stem.as_str())
                    {
                        let stem = format!("{stem}_{label}");
                        sim_section.figures.push(w.figure(&stem, &fig)?);
                        sim_section.files.push(format!("{stem}.png"));
                    }
                }
                let mut ts = String::from("t_s,bit_speed_rad_s,wob_bit_N,torque_on_bit_N_m,depth_of_cut_m,stuck,off_bottom\n");
                for x in &r.samples {
                    let _ = writeln!(
                        ts,
                        "{},{},{},{},{},{},{}",
                        x.time,
                        x.bit_speed,
                        x.wob_bit,
                        x.torque_on_bit,
                        x.depth_of_cut,
                        x.stuck,
                        x.off_bottom
                    );
                }
                sim_section
                    .files
                    .push(w.text(&format!("sim_{label}.csv"), &ts)?);
                rows.push(vec![
                    label.to_string(),
                    format!("{:.1}", wob / 1e3),
                    format!("{:+.4}", verdict.growth_rate),
                    format!("{duration:.0}"),
                    r.summary.regime.as_str().to_string(),
                    format!("{:.2}", r.summary.stick_slip_severity),
                    format!("{:.0} %", 100.0 * r.summary.stuck_fraction),
                    format!("{:.0} %", 100.0 * r.summary.off_bottom_fraction),
                ]);
                findings.push(format!(
                    "At {} and W0 = {} the linear analysis says {} (growth rate {:+.4} 1/s); the nonlinear simulation over {:.0} s ends in '{}' (stick-slip severity {:.2}, stuck {:.0} % of the time).",
                    speed_text(s),
                    kn(wob),
                    label,
                    verdict.growth_rate,
                    duration,
                    r.summary.regime.as_str(),
                    r.summary.stick_slip_severity,
                    100.0 * r.summary.stuck_fraction
                ));
            }
            sim_section.table = html::table(
                &[
                    "point",
                    "W0 [kN]",
                    "linear growth rate [1/s]",
                    "simulated [s]",
                    "simulated regime",
                    "stick-slip severity",
                    "time stuck",
                    "time off bottom",
                ],
                &rows,
            );
        }
        None => {
            sim_section.missing = Some(
                "no WOB limit at the simulation speed, so no stable/unstable pair to simulate"
                    .into(),
            )
        }
    }
    sections.push(sim_section);

    // the document
    let mut preamble = String::from("<p>Generated by drillstab from the parameter set below. Every number in the findings is computed from the data of this run.</p>\n<h2 id=\"inputs\">Inputs</h2>\n");
    preamble.push_str(&inputs_table(params, &model));
    preamble.push_str("<h2 id=\"assumptions\">Assumptions (docs/model.md choices)</h2>\n<ul>\n");
    for a in ASSUMPTIONS {
        preamble.push_str(&format!("<li>{}</li>\n", escape(a)));
    }
    preamble.push_str("</ul>\n<h2 id=\"findings\">Findings</h2>\n<ol class=\"findings\">\n");
    for f in &findings {
        preamble.push_str(&format!("<li>{}</li>\n", escape(f)));
    }
    preamble.push_str("</ol>\n");
    let doc = html::document(
        "Stability of rotary drilling with axial rigid-body dynamics",
        &preamble,
        &sections,
    );
    w.text("report.html", &doc)?;
    Ok(PaperSummary {
        findings,
        files: w.files,
        threshold: th,
    })
}

/// One parameter study: a key path and its values (label, SI value).
struct Study {
    key: String,
    name: String,
    values: Vec<(String, f64)>,
}

impl Study {
    fn new(key: &str, name: &str, values: Vec<(String, f64)>) -> Self {
        Self {
            key: key.into(),
            name: name.into(),
            values,
        }
    }
}

/// 75 %, 100 %, 125 % of an SI value, labelled in `unit` (`factor` converts SI to it).
fn scaled(v: f64, factor: f64, unit: &str) -> Vec<(String, f64)> {
    [0.75, 1.0, 1.25]
        .iter()
        .map(|f| {
            (
                format!("{} {unit}", fmt_sig(f * v * factor))
                    .trim()
                    .to_string(),
                f * v,
            )
        })
        .collect()
}

fn fmt_sig(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
