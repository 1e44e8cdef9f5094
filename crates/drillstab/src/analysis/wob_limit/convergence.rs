//! Convergence of W0_max and Ω_th in the mode counts and the SDM step (docs/model.md#modelling-choices-and-limits).
//!
//! The characteristic W0_max (D-subdivision) does not depend on the SDM step: the SDM enters
//! only through the confirmation (and the fallback bisection when it disagrees) and through
//! the threshold speed, which is bisected on the SDM growth rate. Doubling the SDM steps
//! therefore checks those; the mode counts are the real truncation (docs/model.md#why-the-defaults-are-what-they-are: W0_max
//! converges fast except within ~1 rad/s of the threshold, Ω_th slowly in n_a).

use super::study::{limit_curve, limits_at_same_steady_state, Curve};
use super::{WobLimitOptions, WobMax};
use crate::analysis::{DrillingModel, ModelError};
use crate::params::{ModeCount, Params, Route};
use rayon::prelude::*;

/// The SDM steps per delay that `params` uses at speed Ω (auto or fixed), at W0 just above
/// W_f.
pub fn steps_per_delay(model: &DrillingModel, rotary_speed: f64) -> Result<usize, ModelError> {
    let wob = super::wob_just_above_wearflat(model, rotary_speed);
    let lin = model.linearize(rotary_speed, wob)?;
    Ok(model.method().steps_per_delay(&lin.dde)?)
}

/// `params` with k fixed to `factor` × the steps it would use at `reference_speed`.
fn with_steps_factor(
    params: &Params,
    factor: usize,
    reference_speed: f64,
) -> Result<Params, ModelError> {
    let model = DrillingModel::new(params)?;
    let k = steps_per_delay(&model, reference_speed)?;
    let mut p = params.clone();
    p.analysis.steps_per_delay = Some(factor * k);
    Ok(p)
}

/// W0_max at each speed with the SDM steps × `factor` (k fixed per speed to `factor` × the
/// baseline k at that speed), and Ω_th with k = `factor` × the baseline k at `threshold`.
fn curve_with_steps(
    label: &str,
    params: &Params,
    speeds: &[f64],
    options: &WobLimitOptions,
    factor: usize,
    threshold_hint: Option<f64>,
) -> Result<Curve, ModelError> {
    if factor == 1 {
        return limit_curve(label, params, speeds, options);
    }
    let per_speed = speeds
        .par_iter()
        .map(|&w| {
            let p = with_steps_factor(params, factor, w)?;
            let model = DrillingModel::new(&p)?;
            limits_at_same_steady_state(&model, &[w], options)
        })
        .collect::<Result<Vec<_>, ModelError>>()?;
    let same_steady_state_drag = per_speed.first().and_then(|r| r.1);
    let limits = per_speed.into_iter().flat_map(|r| r.0).collect();
    let reference = threshold_hint.unwrap_or(speeds.first().copied().unwrap_or(10.0));
    let p = with_steps_factor(params, factor, reference)?;
    let model = DrillingModel::new(&p)?;
    let threshold = super::threshold_speed(&model)?;
    Ok(Curve {
        label: label.to_string(),
        params: p,
        limits,
        threshold,
        wearflat_force: model.bit.wearflat_force(),
        same_steady_state_drag,
    })
}

/// Relative change of two W0_max results at one speed: |b − a|/a for two limits, 0 when
/// both have the same kind of non-limit, ∞ when the kind differs.
pub fn relative_change(a: &WobMax, b: &WobMax) -> f64 {
    match (a, b) {
        (WobMax::Limit { wob: x, .. }, WobMax::Limit { wob: y, .. }) => (y - x).abs() / x.abs(),
        (WobMax::UnstableAtEveryWob, WobMax::UnstableAtEveryWob) => 0.0,
        (WobMax::NoLimitBelow { .. }, WobMax::NoLimitBelow { .. }) => 0.0,
        _ => f64::INFINITY,
    }
}

/// One speed of a [`ConvergenceCheck`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckRow {
    /// Ω [rad/s]
    pub rotary_speed: f64,
    /// W0_max at the base settings.
    pub base: WobMax,
    /// SDM steps × 2
    pub doubled_steps: WobMax,
    /// n_a + `extra_modes`, n_t + `extra_modes`
    pub more_modes: WobMax,
    /// Relative change of W0_max with doubled SDM steps [-].
    pub change_steps: f64,
    /// Relative change of W0_max with more modes [-].
    pub change_modes: f64,
}

/// `--check-convergence`: W0_max and Ω_th recomputed with doubled SDM steps and with more
/// modes.
#[derive(Debug, Clone)]
pub struct ConvergenceCheck {
    /// Mode counts (n_a, n_t) of the base settings.
    pub base_modes: (usize, usize),
    /// Mode counts (n_a, n_t) of the more-modes check.
    pub more_modes: (usize, usize),
    /// One row per checked speed.
    pub rows: Vec<CheckRow>,
    /// Ω_th of the base, doubled-steps and more-modes runs [rad/s].
    pub thresholds: [Option<f64>; 3],
}

impl ConvergenceCheck {
    /// Largest relative change of W0_max over the rows with speed ≥ `from` (steps, modes).
    pub fn max_changes_from(&self, from: f64) -> (f64, f64) {
        self.rows
            .iter()
            .filter(|r| r.rotary_speed >= from)
            .fold((0.0, 0.0), |(s, m), r| {
                (s.max(r.change_steps), m.max(r.change_modes))
            })
    }

    /// Largest relative change of W0_max over all speeds (steps, modes).
    pub fn max_changes(&self) -> (f64, f64) {
        self.max_changes_from(f64::NEG_INFINITY)
    }

    /// Relative change of Ω_th (steps, modes); NaN when a threshold is missing.
    pub fn threshold_changes(&self) -> (f64, f64) {
        let rel = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => (b - a).abs() / a,
            (None, None) => 0.0,
            _ => f64::NAN,
        };
        (
            rel(self.thresholds[0], self.thresholds[1]),
            rel(self.thresholds[0], self.thresholds[2]),
        )
    }
}

/// Recomputes W0_max at `speeds` and Ω_th with the SDM steps doubled and with n_a, n_t both
/// increased by `extra_modes`. `base` may be the already computed curve of `params`.
pub fn check_convergence(
    params: &Params,
    speeds: &[f64],
    options: &WobLimitOptions,
    extra_modes: usize,
    base: Option<&Curve>,
) -> Result<ConvergenceCheck, ModelError> {
    let base = match base {
        Some(c) => c.clone(),
        None => limit_curve("base", params, speeds, options)?,
    };
    let hint = base.threshold.map(|t| t.rotary_speed);
    let doubled = curve_with_steps("steps x2", params, speeds, options, 2, hint)?;
    let counts = |p: &Params| -> Result<(usize, usize), ModelError> {
        let m = DrillingModel::new(p)?;
        Ok((m.structure.axial_modes, m.structure.torsional_modes))
    };
    // "auto" counts are resolved first, so that the check really adds modes (it then runs
    // without the residual-flexibility coordinates, which fixed counts do not have)
    let (n_a, n_t) = counts(params)?;
    let mut p = params.clone();
    p.model.axial_modes = ModeCount::Fixed(n_a + extra_modes);
    p.model.torsional_modes = ModeCount::Fixed(n_t + extra_modes);
    let more = limit_curve("more modes", &p, speeds, options)?;
    let rows = base
        .limits
        .iter()
        .zip(&doubled.limits)
        .zip(&more.limits)
        .map(|((a, b), c)| CheckRow {
            rotary_speed: a.rotary_speed,
            base: a.wob_max,
            doubled_steps: b.wob_max,
            more_modes: c.wob_max,
            change_steps: relative_change(&a.wob_max, &b.wob_max),
            change_modes: relative_change(&a.wob_max, &c.wob_max),
        })
        .collect();
    Ok(ConvergenceCheck {
        base_modes: (n_a, n_t),
        more_modes: counts(&p)?,
        rows,
        thresholds: [
            hint,
            doubled.threshold.map(|t| t.rotary_speed),
            more.threshold.map(|t| t.rotary_speed),
        ],
    })
}

/// The mode counts of the report's convergence table.
pub const TABLE_MODES: [(usize, usize); 5] = [(4, 2), (8, 4), (12, 6), (16, 8), (32, 16)];

/// One row of [`convergence_table`].
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// Modal rows: the finite-mode model at the row's counts; the exact row: the continuous
    /// string (the counts are those of its SDM checks).
    pub route: Route,
    /// n_a, the number of axial modes.
    pub axial_modes: usize,
    /// n_t, the number of torsional modes.
    pub torsional_modes: usize,
    /// SDM steps factor (1 or 2) over the automatic choice.
    pub steps_factor: usize,
    /// W0_max at each speed of the table.
    pub wob_max: Vec<WobMax>,
    /// Ω_th [rad/s]
    pub threshold: Option<f64>,
}

/// W0_max at `speeds` and Ω_th on the modal route for (n_a, n_t) ∈ [`TABLE_MODES`] and SDM
/// steps × 1, × 2 (rows in that order), with the SDM-confirmed characteristic route; then one
/// row of the exact route (the continuous string; SDM steps × 1).
pub fn convergence_table(params: &Params, speeds: &[f64]) -> Result<Vec<TableRow>, ModelError> {
    let options = WobLimitOptions::default();
    let mut rows = Vec::new();
    for (n_a, n_t) in TABLE_MODES {
        let mut p = params.clone();
        p.analysis.route = Route::Modal;
        p.model.axial_modes = ModeCount::Fixed(n_a);
        p.model.torsional_modes = ModeCount::Fixed(n_t);
        let mut hint = None;
        for factor in [1, 2] {
            let c = curve_with_steps("table", &p, speeds, &options, factor, hint)?;
            let threshold = c.threshold.map(|t| t.rotary_speed);
            if factor == 1 {
                hint = threshold;
            }
            rows.push(TableRow {
                route: Route::Modal,
                axial_modes: n_a,
                torsional_modes: n_t,
                steps_factor: factor,
                wob_max: c.limits.iter().map(|l| l.wob_max).collect(),
                threshold,
            });
        }
    }
    let mut p = params.clone();
    p.analysis.route = Route::Exact;
    let c = limit_curve("exact", &p, speeds, &options)?;
    let m = DrillingModel::new(&p)?;
    rows.push(TableRow {
        route: Route::Exact,
        axial_modes: m.structure.axial_modes,
        torsional_modes: m.structure.torsional_modes,
        steps_factor: 1,
        wob_max: c.limits.iter().map(|l| l.wob_max).collect(),
        threshold: c.threshold.map(|t| t.rotary_speed),
    });
    Ok(rows)
}
