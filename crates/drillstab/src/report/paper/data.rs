//! The report's data: every number the paper shows, computed through the tasks of the
//! commands ([`ThresholdTask`], [`ChartTask`], [`WobLimitTask`]) and the library calls the
//! CLI uses ([`study`], [`rop_curves`], [`convergence_table`],
//! [`DrillingModel::point`], [`simulate`], and the nonlinear map ([`MapResult::column`]) and [`sweep`] with the
//! records the CLI writes of them). Nothing here formats text; the rendering is in
//! [`super::render`].
//!
//! Adding a section: a field of [`PaperData`] filled by one function called from
//! [`PaperData::compute`], and a render function listed in [`super::render::SECTIONS`].

use super::{PaperError, PaperOptions};
use crate::analysis::chart::Chart;
use crate::analysis::rop::{rop_curves, RopCurves};
use crate::analysis::wob_limit::convergence::{convergence_table, TableRow};
use crate::analysis::wob_limit::study::{study, Comparison, Curve};
use crate::analysis::wob_limit::wob_limit_with;
use crate::analysis::wob_limit::{Threshold, WobLimitOptions};
use crate::analysis::{DrillingModel, ModelError, PointVerdict};
use crate::nonlinear::{sweep, NonlinearOptions, SweepAxis};
use crate::numerics::linspace;
use crate::params::{Params, Route, TopBoundary};
use crate::report::records::{
    MapResult, MapRow, OperatingPoint, PaperNonlinearRecord, PaperSweepRecord, SweepRecord,
    SweepRow,
};
use crate::sim::{simulate, SimOptions, SimResult};
use crate::steady::SteadyState;
use crate::task::{
    ChartTask, GivenRange, KnownNodes, Observer, TaskError, ThresholdTask, WobLimitTask,
};
use rayon::prelude::*;

/// Everything the report shows, section by section.
pub struct PaperData {
    /// The parameter set of the report.
    pub params: Params,
    /// Its model.
    pub model: DrillingModel,
    /// Ω_th, the speed the report's axes are built around.
    pub threshold: Threshold,
    /// The speed range of the W0_max curves, (0.6 Ω_th, max(3.3 Ω_th, 0.6 Ω_th + 1)) [rad/s].
    pub speed_range: (f64, f64),
    /// The speeds of every W0_max curve [rad/s].
    pub speeds: Vec<f64>,
    /// The stability chart.
    pub chart: ChartData,
    /// W0_max for damping × 1, × 2, × 3 (the first is the baseline).
    pub damping: Vec<Curve>,
    /// The hook-load baseline and the constant-top-velocity model at the same steady state.
    pub top: [Curve; 2],
    /// The full model, then velocity weakening, regeneration and the state-dependent delay
    /// switched off in turn.
    pub variants: Vec<Curve>,
    /// The ideal torsional top, then the top drive under a stiff PI, soft-speed and
    /// z-torque (docs/model.md#the-top-drive-in-the-loop).
    pub top_drive: Vec<Curve>,
    /// The parameter studies.
    pub studies: Vec<StudyData>,
    /// The steady axial speed.
    pub rop: RopData,
    /// The convergence table.
    pub convergence: ConvergenceData,
    /// The time-domain pair (None: no WOB limit at the simulation speed).
    pub time_domain: Option<TimeDomain>,
    /// The nonlinear class map and the hysteresis sweep.
    pub nonlinear: NonlinearData,
}

/// The nonlinear map of the attractors over (Ω_th, 3 Ω_th) × (max(0.2 W_top, 1.5 W_f),
/// W_top), W_top = max(300 kN, 4 W_f) the chart's top, as `drillstab map`; and a WOB sweep
/// at 2 Ω_th over W_f + (0.25 … 1.35)(W0_max − W_f), as `drillstab sweep`.
pub struct NonlinearData {
    /// The map, as `drillstab map` records it (with W0_max at its speeds).
    pub map: MapResult,
    /// The sweep (None: no WOB limit at its speed, so no boundary to sweep across).
    pub sweep: Option<SweepData>,
    /// The grid is too coarse to locate the bistable band (`paper --quick`).
    pub coarse: bool,
}

/// A hysteresis sweep over WOB at a fixed speed.
pub struct SweepData {
    /// The sweep, as `drillstab sweep` records it.
    pub record: SweepRecord,
    /// The fixed speed [rad/s].
    pub speed: f64,
    /// W0_max at that speed \[N\].
    pub wob_max: f64,
}

/// The stability chart and, on the exact route, the exact W0_max(Ω) over it.
pub struct ChartData {
    /// The traced chart.
    pub chart: Chart,
    /// The exact boundary (Ω, W0_max) at the chart's finest speed grid (exact route only).
    pub exact: Option<Vec<(f64, f64)>>,
}

/// One parameter study: its key path, its name and its curves (75 %, 100 %, 125 %).
pub struct StudyData {
    /// The parameter key path, e.g. `rock.contact_strength`.
    pub key: String,
    /// Its name in the report, e.g. "contact strength σ".
    pub name: String,
    /// The values as the report writes them, e.g. "40 MPa".
    pub values: Vec<String>,
    /// One curve per value, labelled "NAME = VALUE".
    pub curves: Vec<Curve>,
}

/// ROP curves and the reference steady state of the findings (2 Ω_th, 100 kN).
pub struct RopData {
    /// ROP vs speed at 50, 100, 150 kN and vs WOB at 1, 2, 3 × Ω_th.
    pub curves: RopCurves,
    /// The steady state at 2 Ω_th and 100 kN.
    pub reference: SteadyState,
}

/// W0_max and Ω_th against the mode counts and the SDM steps.
pub struct ConvergenceData {
    /// The probe speeds 1.25, 1.65 and 2.5 × Ω_th [rad/s].
    pub probe: [f64; 3],
    /// The rows of [`convergence_table`].
    pub table: Vec<TableRow>,
}

/// Two simulations at 1.65 Ω_th: below and above W0_max.
pub struct TimeDomain {
    /// The speed of both runs (the grid speed at or above 1.65 Ω_th) [rad/s].
    pub speed: f64,
    /// The stable run, then the unstable one.
    pub runs: Vec<SimRun>,
}

/// One simulation of the time-domain pair.
pub struct SimRun {
    /// "stable" or "unstable" (by the linear analysis).
    pub label: &'static str,
    /// W0 \[N\].
    pub wob: f64,
    /// The linear verdict at (speed, W0).
    pub verdict: PointVerdict,
    /// The simulated time \[s\].
    pub duration: f64,
    /// The simulation.
    pub result: SimResult,
}

impl PaperData {
    /// Runs the report's whole analysis, through the tasks of the commands where there is
    /// one; the observer sees each stage as it starts.
    pub fn compute(
        params: &Params,
        options: &PaperOptions,
        observer: &dyn Observer,
    ) -> Result<Self, PaperError> {
        let progress = |stage: &'static str| observer.stage(stage, None);
        let model = DrillingModel::new(params)?;
        let th = ThresholdTask
            .run(&model, observer)?
            .ok_or(PaperError::NoThreshold)?;
        let lo = 0.6 * th.rotary_speed;
        let hi = (3.3 * th.rotary_speed).max(lo + 1.0);
        let n = options.curve_points.max(3);
        let speeds = linspace(lo, hi, n);
        let chart = chart(&model, &th, hi, options.chart_levels, observer)?;
        let Variants {
            damping,
            top,
            variants,
            top_drive,
        } = model_variants(&model, &speeds, observer)?;
        progress("parameter studies");
        let studies = parameter_studies(params, &speeds)?;
        progress("steady axial speed");
        let rop = rop(&model, &th, hi)?;
        progress("convergence table");
        let convergence = convergence(params, &th)?;
        progress("time-domain simulations");
        let time_domain = time_domain(&model, &th, &speeds, &damping[0], options)?;
        progress("nonlinear map and hysteresis sweep");
        let nonlinear = nonlinear(&model, &th, options)?;
        Ok(Self {
            params: params.clone(),
            model,
            threshold: th,
            speed_range: (lo, hi),
            speeds,
            chart,
            damping,
            top,
            variants,
            top_drive,
            studies,
            rop,
            convergence,
            time_domain,
            nonlinear,
        })
    }
}

/// The chart over (0.5 Ω_th, `hi`) × (0.5 W_f, max(300 kN, 4 W_f)) (at most the string
/// weight, where the hook load would turn negative), as `drillstab chart`.
fn chart(
    model: &DrillingModel,
    th: &Threshold,
    hi: f64,
    levels: u32,
    observer: &dyn Observer,
) -> Result<ChartData, TaskError> {
    let wearflat = model.bit.wearflat_force();
    let mut wob_hi = 300e3_f64.max(4.0 * wearflat);
    let weight = model.params.string.gravity * model.structure.total_mass;
    if model.structure.top != TopBoundary::Lumped && weight > 0.0 {
        wob_hi = wob_hi.min(weight);
    }
    let range = |lo: f64, hi: f64, unit: &str| GivenRange {
        lo,
        hi,
        shown: format!("{lo} {unit}..{hi} {unit}"),
    };
    let task = ChartTask {
        speed: range(0.5 * th.rotary_speed, hi, "rad/s"),
        wob: range(0.5 * wearflat, wob_hi, "N"),
        coarse: ChartTask::DEFAULT_COARSE,
        levels: i64::from(levels),
        mark: None,
    };
    let outcome = task.run(model, &KnownNodes::new(), observer, &mut |_| Ok(()))?;
    Ok(ChartData {
        chart: outcome.chart,
        exact: outcome.exact,
    })
}

/// The model comparisons of sections 2–4, as `drillstab compare` (one baseline):
/// (damping × 1, 2, 3), (hook, constant top velocity), (full model, no velocity weakening,
/// no regeneration, constant delay), labelled for the report.
fn model_variants(
    model: &DrillingModel,
    speeds: &[f64],
    observer: &dyn Observer,
) -> Result<Variants, PaperError> {
    use Comparison::*;
    let params = &model.params;
    let comparisons = [
        DampingScale(2.0),
        DampingScale(3.0),
        Top(TopBoundary::ConstantVelocity),
        NoVelocityWeakening,
        NoRegeneration,
        ConstantDelay,
    ]
    .into_iter()
    .chain(TOP_DRIVES.iter().map(|c| Override {
        key: "top_drive.controller".into(),
        value: (*c).into(),
    }))
    .collect::<Vec<_>>();
    let mut task = WobLimitTask::new(speeds.to_vec());
    task.compare = comparisons.iter().map(|c| (c.label(), c.clone())).collect();
    let curves = task.run(model, observer)?.curves;
    let regeneration = match params.analysis.route {
        // the quasi-static cut has no exact route: the comparison is the finite-mode model
        Route::Exact => "no regeneration (quasi-static depth of cut; finite-mode model)",
        Route::Modal => "no regeneration (quasi-static depth of cut)",
    };
    let labelled = |k: usize, label: &str| Curve {
        label: label.into(),
        ..curves[k].clone()
    };
    let damping = vec![
        labelled(0, "baseline damping"),
        labelled(1, "damping × 2"),
        labelled(2, "damping × 3"),
    ];
    let top = [
        labelled(0, "hook load (axial rigid-body dynamics)"),
        labelled(3, "constant top velocity"),
    ];
    let variants = vec![
        labelled(0, "full model"),
        labelled(4, "no velocity weakening (μ' = 0)"),
        labelled(5, regeneration),
        labelled(6, "constant delay (r = 0)"),
    ];
    let ideal = match params.top_drive.controller {
        crate::params::Controller::Ideal => "ideal speed source (clamped torsional top)",
        _ => "the parameter set's top drive",
    };
    let top_drive = std::iter::once(labelled(0, ideal))
        .chain(TOP_DRIVES.iter().enumerate().map(|(i, c)| {
            let label = match *c {
                "pi" => "stiff PI speed loop (field gains)",
                "soft-speed" => "soft-speed (tuned to the stick-slip frequency)",
                _ => "z-torque (torque feedback, matched to the pipe)",
            };
            labelled(7 + i, label)
        }))
        .collect();
    Ok(Variants {
        damping,
        top,
        variants,
        top_drive,
    })
}

/// The controllers of the top-drive section, after the ideal top.
const TOP_DRIVES: [&str; 3] = ["pi", "soft-speed", "z-torque"];

/// The curves of sections 2–4 and of the top drive ([`PaperData::damping`], `top`,
/// `variants` and `top_drive`).
struct Variants {
    damping: Vec<Curve>,
    top: [Curve; 2],
    variants: Vec<Curve>,
    top_drive: Vec<Curve>,
}

/// One parameter study to run: key path, name, values (label, SI value).
struct StudySpec {
    key: String,
    name: &'static str,
    values: Vec<(String, f64)>,
}

/// ε, σ, ζ, ℓ, the drill-pipe and BHA lengths at 75 %, 100 %, 125 %, the BHA outer
/// diameter at 92 %, 100 %, 108 %.
fn study_specs(params: &Params) -> Vec<StudySpec> {
    let last = params.string.sections.len();
    let bha = &params.string.sections[last - 1];
    let spec = |key: &str, name, values| StudySpec {
        key: key.to_string(),
        name,
        values,
    };
    let rock = &params.rock;
    vec![
        spec(
            "rock.intrinsic_specific_energy",
            "intrinsic specific energy ε",
            scaled(rock.intrinsic_specific_energy, 1e-6, "MPa"),
        ),
        spec(
            "rock.contact_strength",
            "contact strength σ",
            scaled(rock.contact_strength, 1e-6, "MPa"),
        ),
        spec(
            "rock.cutting_force_ratio",
            "cutting-force ratio ζ",
            scaled(rock.cutting_force_ratio, 1.0, ""),
        ),
        spec(
            "rock.wearflat_length",
            "wearflat length ℓ",
            scaled(rock.wearflat_length, 1e3, "mm"),
        ),
        spec(
            "string.section.1.length",
            "drill-pipe length L1",
            scaled(params.string.sections[0].length, 1.0, "m"),
        ),
        spec(
            &format!("string.section.{last}.length"),
            "BHA length",
            scaled(bha.length, 1.0, "m"),
        ),
        spec(
            &format!("string.section.{last}.outer_diameter"),
            "BHA outer diameter",
            [0.92, 1.0, 1.08]
                .iter()
                .map(|f| {
                    (
                        format!("{:.1} mm", f * bha.outer_diameter * 1e3),
                        f * bha.outer_diameter,
                    )
                })
                .collect(),
        ),
    ]
}

/// Every study of [`study_specs`], as `drillstab study`, labelled "NAME = VALUE UNIT".
fn parameter_studies(params: &Params, speeds: &[f64]) -> Result<Vec<StudyData>, PaperError> {
    study_specs(params)
        .into_iter()
        .map(|s| {
            let values: Vec<String> = s.values.iter().map(|(_, v)| format!("{v}")).collect();
            let curves = study(
                params,
                &s.key,
                &values,
                speeds,
                &WobLimitOptions::default(),
                &mut |_| {},
            )?;
            let curves = curves
                .into_iter()
                .zip(&s.values)
                .map(|(c, (label, _))| Curve {
                    label: format!("{} = {label}", s.name),
                    ..c
                })
                .collect();
            Ok(StudyData {
                key: s.key,
                name: s.name.to_string(),
                values: s.values.into_iter().map(|(label, _)| label).collect(),
                curves,
            })
        })
        .collect()
}

/// 75 %, 100 %, 125 % of an SI value, labelled in `unit` (`factor` converts SI to it).
fn scaled(v: f64, factor: f64, unit: &str) -> Vec<(String, f64)> {
    [0.75, 1.0, 1.25]
        .iter()
        .map(|f| {
            let label = format!("{} {unit}", fmt_sig(f * v * factor));
            (label.trim().to_string(), f * v)
        })
        .collect()
}

/// At most 4 decimals, without trailing zeros.
fn fmt_sig(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// ROP over 2–100 % of `hi` at 50, 100, 150 kN and over 0–300 kN at 1, 2, 3 × Ω_th, as
/// `drillstab rop`.
fn rop(model: &DrillingModel, th: &Threshold, hi: f64) -> Result<RopData, ModelError> {
    let speeds: Vec<f64> = (0..41)
        .map(|k| hi * (0.02 + 0.98 * k as f64 / 40.0))
        .collect();
    let wobs: Vec<f64> = (0..41).map(|k| 300e3 * k as f64 / 40.0).collect();
    let w = th.rotary_speed;
    let curves = rop_curves(
        model,
        &speeds,
        &[50e3, 100e3, 150e3],
        &wobs,
        &[w, 2.0 * w, 3.0 * w],
    )?;
    let reference = model.steady_or_idle(w * 2.0, 100e3)?;
    Ok(RopData { curves, reference })
}

/// The convergence table at 1.25, 1.65 and 2.5 × Ω_th, as `drillstab study
/// --check-convergence`.
fn convergence(params: &Params, th: &Threshold) -> Result<ConvergenceData, ModelError> {
    let w = th.rotary_speed;
    let probe = [1.25 * w, 1.65 * w, 2.5 * w];
    let table = convergence_table(params, &probe)?;
    Ok(ConvergenceData { probe, table })
}

/// At the first grid speed at or above 1.65 Ω_th: W0 = W_f + 0.6 (W0_max − W_f) and
/// W_f + 1.3 (W0_max − W_f), kicked by 0.5 rad/s at the bit; an unstable run lasts until
/// the perturbation has grown about e¹² times (within [duration, 600 s]).
fn time_domain(
    model: &DrillingModel,
    th: &Threshold,
    speeds: &[f64],
    baseline: &Curve,
    options: &PaperOptions,
) -> Result<Option<TimeDomain>, PaperError> {
    let k = speeds
        .iter()
        .position(|&s| s >= 1.65 * th.rotary_speed)
        .unwrap_or(0);
    let Some(limit) = baseline.limits.get(k).and_then(|l| l.wob()) else {
        return Ok(None);
    };
    let speed = baseline.limits[k].rotary_speed;
    let wearflat = model.bit.wearflat_force();
    let mut runs = Vec::new();
    for (label, share) in [("stable", 0.6), ("unstable", 1.3)] {
        let wob = wearflat + share * (limit - wearflat);
        let verdict = model.point(speed, wob)?;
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
        let result = simulate(model, speed, wob, &opts)?;
        runs.push(SimRun {
            label,
            wob,
            verdict,
            duration,
            result,
        });
    }
    Ok(Some(TimeDomain { speed, runs }))
}

/// Points within this share of W0_max from it are near the boundary (as in the test of
/// the map against the linear verdict, `tests/nonlinear.rs`).
pub const NEAR_BOUNDARY: f64 = 0.25;

impl NonlinearData {
    /// W0_max at the speed of the map's `k`-th point \[N\].
    pub fn limit_of(&self, k: usize) -> Option<f64> {
        let nw = self.map.wobs_N.len().max(1);
        self.map.wob_max_N.get(k / nw).copied().flatten()
    }

    /// Whether the map's `k`-th point is away from the linear boundary: no W0_max at its
    /// speed, or |W0 − W0_max| ≥ [`NEAR_BOUNDARY`] W0_max.
    pub fn away(&self, k: usize) -> bool {
        let w = self.map.points[k].wob_N;
        self.limit_of(k)
            .is_none_or(|l| (w - l).abs() >= NEAR_BOUNDARY * l)
    }

    /// The point's class is the linear verdict's: `unstable` where linearly unstable,
    /// `stable` or `bistable` where linearly stable.
    pub fn agrees(r: &MapRow) -> bool {
        use crate::nonlinear::Class;
        if r.linear_stable {
            matches!(r.class, Class::Stable | Class::Bistable)
        } else {
            r.class == Class::Unstable
        }
    }

    /// The numbers of the section for `paper --json`.
    pub fn record(&self) -> PaperNonlinearRecord {
        let at = |r: &MapRow| OperatingPoint::of((r.speed_rad_s, r.wob_N));
        let points = &self.map.points;
        PaperNonlinearRecord {
            classes: self.map.classes.clone(),
            coarse: self.coarse,
            bistable: points
                .iter()
                .filter(|r| r.class == crate::nonlinear::Class::Bistable)
                .map(at)
                .collect(),
            disagreeing_away: (0..points.len())
                .filter(|&k| self.away(k) && !Self::agrees(&points[k]))
                .map(|k| at(&points[k]))
                .collect(),
            sweep: self.sweep.as_ref().map(|s| PaperSweepRecord {
                speed_rad_s: s.speed,
                speed_rpm: s.speed * crate::report::units::RPM_PER_RAD_S,
                wob_max_N: s.wob_max,
                cycle_down_to_N: s.on_cycle_down().last().map(|r| r.wob_N),
                bistable_from_N: s.bistable_from(),
                differing: s.record.differing.clone(),
            }),
        }
    }
}

impl SweepData {
    /// The up and down runs, each in ascending WOB.
    pub fn legs(&self) -> (Vec<&SweepRow>, Vec<&SweepRow>) {
        use crate::nonlinear::Direction;
        let leg = |dir: Direction| {
            let mut rows: Vec<&SweepRow> = self
                .record
                .runs
                .iter()
                .filter(|r| r.direction == dir)
                .collect();
            rows.sort_by(|a, b| a.wob_N.total_cmp(&b.wob_N));
            rows
        };
        (leg(Direction::Up), leg(Direction::Down))
    }

    /// The runs of the sweep down from the top that stay off the steady state (not
    /// identified as steady, and not steady over their last segment), in descending WOB, up
    /// to the first that returns to it; empty when the first run does not end on a
    /// recurrent attractor.
    pub fn on_cycle_down(&self) -> Vec<&SweepRow> {
        use crate::sim::AttractorKind::{Recurrent, Steady};
        let (_, down) = self.legs();
        let on: Vec<&SweepRow> = down
            .into_iter()
            .rev()
            .take_while(|r| r.run.end != Some(Steady) && r.run.regime != "steady")
            .collect();
        if on.first().is_some_and(|r| r.run.end == Some(Recurrent)) {
            on
        } else {
            Vec::new()
        }
    }

    /// The lowest linearly stable WOB where the sweep up ends steady and the sweep down on
    /// a recurrent attractor \[N\].
    pub fn bistable_from(&self) -> Option<f64> {
        use crate::sim::AttractorKind::{Recurrent, Steady};
        let (up, down) = self.legs();
        up.iter()
            .zip(&down)
            .filter(|(a, b)| {
                a.linear_stable && a.run.end == Some(Steady) && b.run.end == Some(Recurrent)
            })
            .map(|(a, _)| a.wob_N)
            .reduce(f64::min)
    }
}

/// The map and the sweep of [`NonlinearData`], computed side by side (the map is parallel
/// over its speeds, the sweep is one chain of runs).
fn nonlinear(
    model: &DrillingModel,
    th: &Threshold,
    options: &PaperOptions,
) -> Result<NonlinearData, PaperError> {
    let m = &options.nonlinear;
    let run = NonlinearOptions {
        max_time: m.max_time,
        ..NonlinearOptions::default()
    };
    let limit = |w: f64| -> Result<Option<f64>, ModelError> {
        Ok(wob_limit_with(model, w, &WobLimitOptions::default())?.wob())
    };
    let wearflat = model.bit.wearflat_force();
    let w = th.rotary_speed;
    let top = 300e3_f64.max(4.0 * wearflat);
    let speeds = linspace(w, 3.0 * w, m.grid.0);
    let wobs = linspace((0.2 * top).max(1.5 * wearflat), top, m.grid.1);
    let sweep_speed = 2.0 * w;
    let (columns, swept) = rayon::join(
        || {
            speeds
                .par_iter()
                .map(|&s| MapResult::column(model, s, &wobs, &run))
                .collect::<Result<Vec<_>, _>>()
        },
        || -> Result<Option<SweepData>, PaperError> {
            let Some(wob_max) = limit(sweep_speed)? else {
                return Ok(None);
            };
            let excess = wob_max - wearflat;
            let values = linspace(
                wearflat + 0.25 * excess,
                wearflat + 1.35 * excess,
                m.sweep_steps,
            );
            let axis = SweepAxis::Wob {
                rotary_speed: sweep_speed,
            };
            let r = sweep(model, axis, &values, &run, &mut |_| true)?;
            Ok(Some(SweepData {
                record: SweepRecord::of(&r, run.max_time, Some(wob_max)),
                speed: sweep_speed,
                wob_max,
            }))
        },
    );
    let map = MapResult::new(speeds, wobs, &run, columns?);
    Ok(NonlinearData {
        map,
        sweep: swept?,
        coarse: m.grid.0 < 4 || m.grid.1 < 4,
    })
}
