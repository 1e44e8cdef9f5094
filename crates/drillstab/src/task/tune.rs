//! `tune`: the top drive's controller gains that widen the stable window
//! (docs/model.md#the-top-drive-in-the-loop).
//!
//! The objective is W0_max at one rotary speed, or the stable area
//! ∫ (W0_max − W_f) dΩ over a speed range (trapezoidal rule over the speeds; a speed
//! unstable at every WOB counts W0_max = W_f, one without a limit below the ceiling counts
//! the ceiling). Each evaluation builds the [`DrillingModel`] of the candidate gains (the
//! parameter set with `top_drive.*` overridden) and computes W0_max on its exact route by
//! the D-subdivision (`analysis::wob_limit`, no confirmation during the search); the ideal
//! top, the starting gains and the tuned gains are then computed again with the root-count
//! certificate of `wob-limit`.
//!
//! The search, deterministic: every free coordinate is mapped to t ∈ [0, 1] — a log scale
//! x = lo·(hi/lo)^t when lo > 0, and x = hi·(1000^t − 1)/999 (log-spaced over three decades
//! above 0) when lo = 0 — then a coarse grid of `grid` values per coordinate (evaluated in
//! parallel), then Nelder–Mead from the best grid point (initial step half a grid cell,
//! trial points clamped to the box) until the simplex is smaller than `tolerance` in t or
//! `max_refinements` evaluations have been spent. A candidate whose model or W0_max fails is
//! counted and skipped.

use super::{Arg, Given, GivenRange, Observer, TaskError};
use crate::analysis::wob_limit::{self, WobLimitOptions, WobMax};
use crate::boundary::{self, characteristic_impedance, TorsionalTop};
use crate::limits::{check_speed, check_sweep_speed};
use crate::params::Params;
use crate::structure::section_props;
use crate::units::Dimension;
use crate::DrillingModel;
use rayon::prelude::*;
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::sync::Mutex;

/// The proportional gain's bounds.
pub const KP: Arg = Arg::new("--kp", "kp");
/// The integral gain's bounds.
pub const KI: Arg = Arg::new("--ki", "ki");
/// The tuning frequency's bounds (soft-speed).
pub const TUNING: Arg = Arg::new("--tuning-frequency", "tuning_frequency");
/// The controller tuned.
pub const CONTROLLER: Arg = Arg::new("--controller", "controller");
/// The speed or speed range.
pub const SPEED: Arg = Arg::new("--speed", "speed");
/// Speeds in the range.
pub const POINTS: Arg = Arg::new("--points", "points");
/// Grid values per coordinate.
pub const GRID: Arg = Arg::new("--grid", "grid");

/// A coordinate of the search: fixed at a value, or free within bounds.
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    /// Held at this value (SI), as given.
    Fixed(Given),
    /// Searched within [lo, hi] (SI).
    Range(GivenRange),
}

impl Bound {
    /// A value ("20000 N*m/rad": fixed) or a range ("200..200000 N*m/rad") of `dim` for `arg`.
    pub fn parse(arg: Arg, text: &str, dim: Dimension) -> Result<Self, TaskError> {
        if text.contains("..") {
            Given::range(arg, text, dim).map(Bound::Range)
        } else {
            Given::parse(arg, text, dim).map(Bound::Fixed)
        }
    }

    fn ends(&self) -> (f64, f64) {
        match self {
            Bound::Fixed(g) => (g.value, g.value),
            Bound::Range(r) => r.ends(),
        }
    }

    fn shown(&self) -> &str {
        match self {
            Bound::Fixed(g) => &g.shown,
            Bound::Range(r) => &r.shown,
        }
    }

    fn free(&self) -> bool {
        matches!(self, Bound::Range(_))
    }

    /// The value at t ∈ [0, 1] (module documentation).
    fn at(&self, t: f64) -> f64 {
        let (lo, hi) = self.ends();
        if !self.free() {
            return lo;
        }
        let t = t.clamp(0.0, 1.0);
        if t == 0.0 {
            return lo;
        }
        if t == 1.0 {
            return hi;
        }
        if lo > 0.0 {
            lo * (hi / lo).powf(t)
        } else {
            lo + (hi - lo) * (1000f64.powf(t) - 1.0) / 999.0
        }
    }

    /// How the coordinate is spaced, for outputs.
    fn spacing(&self) -> &'static str {
        match self {
            Bound::Fixed(_) => "fixed",
            Bound::Range(r) if r.lo > 0.0 => "log",
            Bound::Range(_) => "log over 3 decades above the lower end",
        }
    }
}

/// Which controller is tuned, and its coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum TuneControl {
    /// `pi`: k_p [N·m·s/rad] and k_i [N·m/rad] (None: the defaults 0.1 ζ..100 000 and
    /// 0..200 000).
    Pi {
        /// k_p
        kp: Option<Bound>,
        /// k_i
        ki: Option<Bound>,
    },
    /// `soft-speed`: the tuning frequency \[Hz\] (None: 0.25..4 × the first torsional
    /// frequency of the string on a clamped top).
    SoftSpeed {
        /// f_s
        frequency: Option<Bound>,
    },
}

/// The search of `drillstab tune`.
#[derive(Debug, Clone)]
pub struct TuneTask {
    /// The controller and its bounds.
    pub control: TuneControl,
    /// One speed (objective W0_max) or several (objective: the stable area) [rad/s].
    pub speeds: Vec<f64>,
    /// Grid values per free coordinate (default [`TuneTask::DEFAULT_GRID`]).
    pub grid: usize,
    /// Most Nelder–Mead evaluations (default [`TuneTask::DEFAULT_REFINEMENTS`]).
    pub max_refinements: usize,
    /// Simplex size in t at which the refinement stops (default [`TuneTask::DEFAULT_TOLERANCE`]).
    pub tolerance: f64,
}

/// One set of gains and what it buys.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct TuneCandidate {
    /// `ideal top`, `start`, `tuned`.
    pub label: String,
    /// The controller.
    pub controller: String,
    /// k_p [N·m·s/rad] (null for the ideal top).
    pub proportional_gain_N_m_s_rad: Option<f64>,
    /// k_i [N·m/rad] (null for the ideal top).
    pub integral_gain_N_m_rad: Option<f64>,
    /// The soft-speed tuning frequency \[Hz\] (null otherwise).
    pub tuning_frequency_hz: Option<f64>,
    /// W0_max at each speed \[N\], certified by the root count (null: unstable at every
    /// WOB; the ceiling where no limit was found below it).
    pub wob_max_N: Vec<Option<f64>>,
    /// The objective with one speed: W0_max \[N\] (null: unstable at every WOB).
    pub objective_wob_max_N: Option<f64>,
    /// The objective with a range: ∫ (W0_max − W_f) dΩ [N·rad/s] (null with one speed).
    pub stable_area_N_rad_s: Option<f64>,
    /// Speeds whose W0_max the root count (and its SDM fallback) could not certify: the
    /// D-subdivision's value is given there.
    pub uncertified_speeds: usize,
}

/// The search as run.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct TuneSearch {
    /// The method, in words (grid, spacing, refinement, tolerance).
    pub method: String,
    /// k_p bounds [N·m·s/rad] (equal ends: fixed; null: not a coordinate).
    pub proportional_gain_bounds_N_m_s_rad: Option<[f64; 2]>,
    /// k_i bounds [N·m/rad].
    pub integral_gain_bounds_N_m_rad: Option<[f64; 2]>,
    /// Tuning frequency bounds \[Hz\].
    pub tuning_frequency_bounds_hz: Option<[f64; 2]>,
    /// Grid values per free coordinate.
    pub grid_points_per_axis: usize,
    /// W0_max evaluations of the coarse grid (each at every speed).
    pub grid_evaluations: usize,
    /// W0_max evaluations of the refinement.
    pub refinement_evaluations: usize,
    /// Candidates whose model or W0_max failed (skipped).
    pub failed_evaluations: usize,
    /// Whether the tuned value lies on a bound of a free coordinate.
    pub on_bound: bool,
}

/// The result of `drillstab tune`.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct TuneResult {
    /// `wob-max` (one speed) or `stable-area` (a range).
    pub objective: String,
    /// The speeds [rad/s].
    pub speeds_rad_s: Vec<f64>,
    /// W_f \[N\].
    pub wearflat_force_N: f64,
    /// The search.
    pub search: TuneSearch,
    /// The ideal top (the rotary speed imposed exactly).
    pub ideal: TuneCandidate,
    /// The starting gains: the parameter set's own top drive when it has the tuned
    /// controller, else that controller's defaults.
    pub start: TuneCandidate,
    /// The gains found.
    pub tuned: TuneCandidate,
    /// (tuned − ideal)/ideal of the objective's excess over W_f (null when the ideal's is 0).
    pub relative_gain_over_ideal: Option<f64>,
    /// (tuned − start)/start of the objective's excess over W_f.
    pub relative_gain_over_start: Option<f64>,
}

/// The outcome: the record and the parameter sets of the three candidates (for figures).
pub struct TuneOutcome {
    /// The record.
    pub result: TuneResult,
    /// The parameter sets: ideal, start, tuned.
    pub params: [Params; 3],
}

impl TuneOutcome {
    /// W0_max(Ω) of the ideal top, the start and the tuned gains at `speeds` (the
    /// D-subdivision without confirmation, as the chart's boundary), for the figure.
    pub fn curves(
        &self,
        speeds: &[f64],
        observer: &dyn Observer,
    ) -> Result<Vec<crate::analysis::wob_limit::study::Curve>, TaskError> {
        let r = &self.result;
        let options = WobLimitOptions {
            confirm: false,
            sdm_confirmation: false,
            wob_ceiling: None,
        };
        let label = |c: &TuneCandidate| match (
            c.proportional_gain_N_m_s_rad,
            c.integral_gain_N_m_rad,
            c.tuning_frequency_hz,
        ) {
            (Some(kp), Some(ki), Some(f)) => format!(
                "{} ({}, f_s = {f:.4} Hz: k_p = {kp:.4e}, k_i = {ki:.4e})",
                c.label, c.controller
            ),
            (Some(kp), Some(ki), None) => format!(
                "{} ({}: k_p = {kp:.4e} N m s/rad, k_i = {ki:.4e} N m/rad)",
                c.label, c.controller
            ),
            _ => c.label.clone(),
        };
        observer.stage("tune: W0_max curves for the figure", Some(3));
        let out = [&r.ideal, &r.start, &r.tuned]
            .iter()
            .zip(&self.params)
            .map(|(c, p)| {
                let m = DrillingModel::new(p).map_err(|e| TaskError::model(e, "figure"))?;
                let curve = wob_limit::study::limit_curve_of(label(c), &m, speeds, &options, false)
                    .map_err(|e| TaskError::model(e, "W0_max curve of the figure"))?;
                observer.advance(1);
                Ok(curve)
            })
            .collect();
        observer.finish();
        out
    }
}

impl TuneTask {
    /// The name of the command.
    pub const COMMAND: &'static str = "tune";
    /// Grid values per free coordinate.
    pub const DEFAULT_GRID: usize = 6;
    /// Nelder–Mead evaluations at most.
    pub const DEFAULT_REFINEMENTS: usize = 40;
    /// Simplex size in t.
    pub const DEFAULT_TOLERANCE: f64 = 2e-3;
    /// Default upper k_p [N·m·s/rad].
    pub const KP_MAX: f64 = 100_000.0;
    /// Default lower k_p as a multiple of ζ.
    pub const KP_MIN_PER_ZETA: f64 = 0.1;
    /// Default lower k_i [N·m/rad] (a speed loop needs integral action, see
    /// `params::TopDrive`).
    pub const KI_MIN: f64 = 200.0;
    /// Default upper k_i [N·m/rad].
    pub const KI_MAX: f64 = 200_000.0;
    /// Default tuning frequency bounds as multiples of the first torsional frequency.
    pub const TUNING_SPAN: (f64, f64) = (0.25, 4.0);

    /// The task with default search settings.
    pub fn new(control: TuneControl, speeds: Vec<f64>) -> Self {
        Self {
            control,
            speeds,
            grid: Self::DEFAULT_GRID,
            max_refinements: Self::DEFAULT_REFINEMENTS,
            tolerance: Self::DEFAULT_TOLERANCE,
        }
    }

    /// The speeds of `text` (one speed, or FROM..TO with `points` evenly spaced speeds),
    /// each within the operating limits.
    pub fn speeds_of(text: &str, points: usize) -> Result<Vec<f64>, TaskError> {
        let one = |g: Given| {
            check_sweep_speed(g.value)
                .and_then(check_speed)
                .map_err(|e| TaskError::input(SPEED, &g.shown, e))
        };
        if !text.contains("..") {
            return Ok(vec![one(Given::parse(
                SPEED,
                text,
                Dimension::AngularVelocity,
            )?)?]);
        }
        let r = Given::range(SPEED, text, Dimension::AngularVelocity)?;
        for v in [r.lo, r.hi] {
            check_sweep_speed(v)
                .and_then(check_speed)
                .map_err(|e| TaskError::input(SPEED, &r.shown, e))?;
        }
        if !(2..=crate::limits::MAX_SPEEDS).contains(&points) {
            return Err(TaskError::input(
                POINTS,
                points.to_string(),
                format!(
                    "a speed range needs 2 to {} points",
                    crate::limits::MAX_SPEEDS
                ),
            ));
        }
        Ok(crate::numerics::linspace(r.lo, r.hi, points))
    }

    /// The bounds resolved for `params` (defaults from the string), checked.
    fn coordinates(&self, params: &Params) -> Result<Vec<(Arg, Bound)>, TaskError> {
        let sections = section_props(params);
        let zeta = sections.first().map_or(1.0, characteristic_impedance);
        let range = |lo: f64, hi: f64, unit: &str| {
            Bound::Range(GivenRange {
                lo,
                hi,
                shown: format!("\"{lo:.6} {unit}..{hi:.6} {unit}\" (default)"),
            })
        };
        let out = match &self.control {
            TuneControl::Pi { kp, ki } => {
                let kp = kp.clone().unwrap_or_else(|| {
                    range(Self::KP_MIN_PER_ZETA * zeta, Self::KP_MAX, "N*m*s/rad")
                });
                let ki = ki
                    .clone()
                    .unwrap_or_else(|| range(Self::KI_MIN, Self::KI_MAX, "N*m/rad"));
                let (lo, hi) = kp.ends();
                if !(lo > 0.0 && hi.is_finite()) {
                    return Err(TaskError::input(
                        KP,
                        kp.shown(),
                        "the proportional gain must be finite and > 0 (a PI loop without it \
                         leaves the top drive's own mode undamped); accepted: a value or \
                         FROM..TO with 0 < FROM < TO, e.g. \"1000 N*m*s/rad..100000 N*m*s/rad\"",
                    ));
                }
                let (lo, hi) = ki.ends();
                if !(lo > 0.0 && hi.is_finite()) {
                    return Err(TaskError::input(
                        KI,
                        ki.shown(),
                        "the integral gain must be finite and > 0 (without integral action \
                         the mean top speed droops); accepted: a value or FROM..TO with \
                         0 < FROM < TO, e.g. \"200 N*m/rad..200000 N*m/rad\"",
                    ));
                }
                vec![(KP, kp), (KI, ki)]
            }
            TuneControl::SoftSpeed { frequency } => {
                let f = match frequency {
                    Some(f) => f.clone(),
                    None => {
                        let w1 = boundary::first_torsional_frequency(&sections)
                            .map_err(|e| TaskError::failed(format!("the first mode: {e}")))?;
                        let f1 = w1 / (2.0 * PI);
                        range(Self::TUNING_SPAN.0 * f1, Self::TUNING_SPAN.1 * f1, "Hz")
                    }
                };
                let (lo, hi) = f.ends();
                if !(lo > 0.0 && hi.is_finite()) {
                    return Err(TaskError::input(
                        TUNING,
                        f.shown(),
                        "the tuning frequency must be finite and > 0; accepted: a value or \
                         FROM..TO with 0 < FROM < TO, e.g. \"0.05 Hz..1 Hz\"",
                    ));
                }
                vec![(TUNING, f)]
            }
        };
        Ok(out)
    }

    /// Checks the search settings and the bounds against `params`.
    pub fn check(&self, params: &Params) -> Result<(), TaskError> {
        if !(2..=25).contains(&self.grid) {
            return Err(TaskError::input(
                GRID,
                self.grid.to_string(),
                "accepted is 2 to 25 values per coordinate",
            ));
        }
        if self.speeds.is_empty() {
            return Err(TaskError::input(SPEED, "", "give a speed or a speed range"));
        }
        let coords = self.coordinates(params)?;
        if !coords.iter().any(|(_, b)| b.free()) {
            return Err(TaskError::input(
                coords[0].0,
                coords[0].1.shown(),
                "every coordinate is fixed: give at least one range FROM..TO",
            ));
        }
        Ok(())
    }

    /// The controller's name.
    fn controller(&self) -> &'static str {
        match self.control {
            TuneControl::Pi { .. } => "pi",
            TuneControl::SoftSpeed { .. } => "soft-speed",
        }
    }

    /// The parameter set with the candidate's values of the coordinates.
    fn candidate(&self, base: &Params, values: &[f64]) -> Result<Params, TaskError> {
        let mut p = base.clone();
        p.top_drive.proportional_gain = None;
        p.top_drive.integral_gain = None;
        p.top_drive.tuning_frequency = None;
        let texts: Vec<(String, String)> = match self.control {
            TuneControl::Pi { .. } => vec![
                ("top_drive.controller".into(), "pi".into()),
                (
                    "top_drive.proportional_gain".into(),
                    format!("{} N*m*s/rad", values[0]),
                ),
                (
                    "top_drive.integral_gain".into(),
                    format!("{} N*m/rad", values[1]),
                ),
            ],
            TuneControl::SoftSpeed { .. } => vec![
                ("top_drive.controller".into(), "soft-speed".into()),
                (
                    "top_drive.tuning_frequency".into(),
                    format!("{} Hz", values[0]),
                ),
            ],
        };
        let pairs: Vec<(&str, &str)> = texts
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        p.with_overrides(&pairs)
            .map(|(p, _)| p)
            .map_err(|e| TaskError::invalid(format!("the candidate gains: {e}")))
    }

    /// The excess W0_max − W_f at each speed of `model` (module documentation).
    fn excess(
        &self,
        model: &DrillingModel,
        confirm: bool,
    ) -> Result<Vec<(f64, WobMax, bool)>, crate::ModelError> {
        let options = WobLimitOptions {
            confirm,
            sdm_confirmation: false,
            wob_ceiling: None,
        };
        let w_f = model.bit.wearflat_force();
        // a certificate the engine cannot give (the SDM fallback of an unclean count can be
        // unresolved at low speed): the D-subdivision's value, counted as uncertified
        let plain = WobLimitOptions {
            confirm: false,
            ..options
        };
        let limits: Vec<(wob_limit::WobLimit, bool)> = self
            .speeds
            .par_iter()
            .map(|&w| match wob_limit::wob_limit_with(model, w, &options) {
                Ok(l) => Ok((l, true)),
                Err(_) if confirm => {
                    wob_limit::wob_limit_with(model, w, &plain).map(|l| (l, false))
                }
                Err(e) => Err(e),
            })
            .collect::<Result<_, _>>()?;
        Ok(limits
            .iter()
            .map(|(l, certified)| {
                let e = match l.wob_max {
                    WobMax::Limit { wob, .. } => wob - w_f,
                    WobMax::UnstableAtEveryWob => 0.0,
                    WobMax::NoLimitBelow { ceiling } => ceiling - w_f,
                };
                (e.max(0.0), l.wob_max, *certified)
            })
            .collect())
    }

    /// The objective of excesses: the excess itself at one speed, the trapezoidal area
    /// over a range.
    fn objective(&self, excess: &[f64]) -> f64 {
        if excess.len() == 1 {
            return excess[0];
        }
        self.speeds
            .windows(2)
            .zip(excess.windows(2))
            .map(|(s, e)| 0.5 * (e[0] + e[1]) * (s[1] - s[0]))
            .sum()
    }

    /// Searches the gains; the observer sees one item per evaluation.
    pub fn run(&self, base: &Params, observer: &dyn Observer) -> Result<TuneOutcome, TaskError> {
        self.check(base)?;
        let coords = self.coordinates(base)?;
        let free: Vec<usize> = (0..coords.len()).filter(|&i| coords[i].1.free()).collect();
        let values_at = |t: &[f64]| -> Vec<f64> {
            let mut k = 0;
            coords
                .iter()
                .map(|(_, b)| {
                    if b.free() {
                        k += 1;
                        b.at(t[k - 1])
                    } else {
                        b.at(0.0)
                    }
                })
                .collect()
        };
        // memoised objective of t (bits of t as the key: the same t, the same number)
        let memo: Mutex<BTreeMap<Vec<u64>, f64>> = Mutex::new(BTreeMap::new());
        let failed = Mutex::new(0usize);
        let evaluate = |t: &[f64]| -> Result<f64, TaskError> {
            let key: Vec<u64> = t.iter().map(|x| x.to_bits()).collect();
            if let Some(v) = memo.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
                return Ok(*v);
            }
            if observer.stop_requested() {
                return Err(TaskError::interrupted("tune: interrupted"));
            }
            let p = self.candidate(base, &values_at(t))?;
            let v = match DrillingModel::new(&p).and_then(|m| self.excess(&m, false)) {
                Ok(e) => self.objective(&e.iter().map(|x| x.0).collect::<Vec<_>>()),
                Err(_) => {
                    *failed.lock().unwrap_or_else(|e| e.into_inner()) += 1;
                    f64::NEG_INFINITY
                }
            };
            memo.lock()
                .unwrap_or_else(|e| e.into_inner())
                .insert(key, v);
            observer.advance(1);
            Ok(v)
        };
        // coarse grid
        let d = free.len();
        let n = self.grid;
        let cells = n.pow(d as u32);
        let grid: Vec<Vec<f64>> = (0..cells)
            .map(|mut c| {
                (0..d)
                    .map(|_| {
                        let i = c % n;
                        c /= n;
                        i as f64 / (n - 1) as f64
                    })
                    .collect()
            })
            .collect();
        observer.stage("tune: coarse grid", Some(cells as u64));
        let values: Vec<f64> = grid
            .par_iter()
            .map(|t| evaluate(t))
            .collect::<Result<_, _>>()?;
        observer.finish();
        let best = values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i)
            .ok_or_else(|| {
                TaskError::failed(
                    "tune: no candidate of the coarse grid could be evaluated (every model or \
                     W0_max failed); narrow the bounds",
                )
            })?;
        // Nelder–Mead from the best grid point
        observer.stage("tune: refinement", Some(self.max_refinements as u64));
        let before = memo.lock().unwrap_or_else(|e| e.into_inner()).len();
        let step = 0.5 / (n - 1) as f64;
        let t_best = nelder_mead(
            &|t| evaluate(t),
            &grid[best],
            step,
            self.tolerance,
            self.max_refinements,
        )?;
        observer.finish();
        let refinements = memo.lock().unwrap_or_else(|e| e.into_inner()).len() - before;
        let tuned_values = values_at(&t_best);
        // the three candidates, certified
        observer.stage("tune: certified W0_max (ideal, start, tuned)", Some(3));
        let mut ideal_p = base.clone();
        ideal_p.top_drive = Default::default();
        let start_p = self.start(base)?;
        let tuned_p = self.candidate(base, &tuned_values)?;
        let certified: Vec<(TuneCandidate, f64)> = [
            ("ideal top", &ideal_p),
            ("start", &start_p),
            ("tuned", &tuned_p),
        ]
        .par_iter()
        .map(|(label, p)| {
            let r = self.certified(label, p);
            observer.advance(1);
            r
        })
        .collect::<Result<_, _>>()?;
        observer.finish();
        let on_bound = t_best.iter().any(|&t| t <= 0.0 || t >= 1.0);
        let relative = |a: f64, b: f64| (b > 0.0).then(|| (a - b) / b);
        let bounds = |arg: Arg| {
            coords.iter().find(|(a, _)| *a == arg).map(|(_, b)| {
                let (lo, hi) = b.ends();
                [lo, hi]
            })
        };
        let spacing: Vec<String> = coords
            .iter()
            .map(|(a, b)| format!("{} {}", a.flag, b.spacing()))
            .collect();
        let method = format!(
            "coarse grid of {n} values per free coordinate ({cells} candidates; {}), then \
             Nelder–Mead from the best (initial step {step:.3} in t, stop at a simplex below \
             {} in t or after {} evaluations); W0_max by the D-subdivision of the exact \
             route during the search, certified by the root count for the three candidates",
            spacing.join(", "),
            self.tolerance,
            self.max_refinements
        );
        let (ideal, start, tuned) = (&certified[0], &certified[1], &certified[2]);
        let failed_evaluations = *failed.lock().unwrap_or_else(|e| e.into_inner());
        let w_f = DrillingModel::new(&ideal_p)
            .map(|m| m.bit.wearflat_force())
            .map_err(|e| TaskError::model(e, "the ideal top's model"))?;
        Ok(TuneOutcome {
            result: TuneResult {
                objective: if self.speeds.len() == 1 {
                    "wob-max".into()
                } else {
                    "stable-area".into()
                },
                speeds_rad_s: self.speeds.clone(),
                wearflat_force_N: w_f,
                search: TuneSearch {
                    method,
                    proportional_gain_bounds_N_m_s_rad: bounds(KP),
                    integral_gain_bounds_N_m_rad: bounds(KI),
                    tuning_frequency_bounds_hz: bounds(TUNING),
                    grid_points_per_axis: n,
                    grid_evaluations: cells,
                    refinement_evaluations: refinements,
                    failed_evaluations,
                    on_bound,
                },
                relative_gain_over_ideal: relative(tuned.1, ideal.1),
                relative_gain_over_start: relative(tuned.1, start.1),
                ideal: ideal.0.clone(),
                start: start.0.clone(),
                tuned: tuned.0.clone(),
            },
            params: [ideal_p, start_p, tuned_p],
        })
    }

    /// The starting set: the parameter set's own top drive when it has the tuned
    /// controller, else the controller with its defaults.
    fn start(&self, base: &Params) -> Result<Params, TaskError> {
        if base.top_drive.controller.as_str() == self.controller() {
            return Ok(base.clone());
        }
        let mut p = base.clone();
        p.top_drive.proportional_gain = None;
        p.top_drive.integral_gain = None;
        p.top_drive.tuning_frequency = None;
        p.with_overrides(&[("top_drive.controller", self.controller())])
            .map(|(p, _)| p)
            .map_err(|e| TaskError::invalid(format!("the starting gains: {e}")))
    }

    /// The candidate record of `p` with certified W0_max, and its objective.
    fn certified(&self, label: &str, p: &Params) -> Result<(TuneCandidate, f64), TaskError> {
        let what = format!("W0_max of the {label} gains");
        let model = DrillingModel::new(p).map_err(|e| TaskError::model(e, &what))?;
        let ex = self
            .excess(&model, true)
            .map_err(|e| TaskError::model(e, &what))?;
        let objective = self.objective(&ex.iter().map(|x| x.0).collect::<Vec<_>>());
        let sections = section_props(p);
        let top = TorsionalTop::of(&p.top_drive, &sections)
            .map_err(|e| TaskError::failed(format!("{what}: {e}")))?;
        let (kp, ki, f) = match top {
            TorsionalTop::Ideal => (None, None, None),
            TorsionalTop::TopDrive(d) => (
                Some(d.impedance.damping),
                Some(d.impedance.stiffness),
                d.tuning_frequency.map(|w| w / (2.0 * PI)),
            ),
        };
        let wob = |m: &WobMax| match *m {
            WobMax::Limit { wob, .. } => Some(wob),
            WobMax::UnstableAtEveryWob => None,
            WobMax::NoLimitBelow { ceiling } => Some(ceiling),
        };
        let single = self.speeds.len() == 1;
        Ok((
            TuneCandidate {
                label: label.to_string(),
                controller: top.controller().to_string(),
                proportional_gain_N_m_s_rad: kp,
                integral_gain_N_m_rad: ki,
                tuning_frequency_hz: f,
                wob_max_N: ex.iter().map(|x| wob(&x.1)).collect(),
                objective_wob_max_N: single.then(|| wob(&ex[0].1)).flatten(),
                stable_area_N_rad_s: (!single).then_some(objective),
                uncertified_speeds: ex.iter().filter(|x| !x.2).count(),
            },
            objective,
        ))
    }
}

/// Nelder–Mead on the box [0, 1]^d, maximising `f` from `x0` with initial step `step`
/// (towards the inside of the box), until every vertex is within `tol` (max norm) of the
/// best or `max_new` new evaluations were spent (memoised points cost nothing). Returns
/// the best point.
fn nelder_mead(
    f: &(dyn Fn(&[f64]) -> Result<f64, TaskError> + Sync),
    x0: &[f64],
    step: f64,
    tol: f64,
    max_new: usize,
) -> Result<Vec<f64>, TaskError> {
    let d = x0.len();
    let clamp = |x: Vec<f64>| -> Vec<f64> { x.into_iter().map(|v| v.clamp(0.0, 1.0)).collect() };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(d + 1);
    simplex.push((x0.to_vec(), f(x0)?));
    for i in 0..d {
        let mut x = x0.to_vec();
        x[i] = if x[i] + step <= 1.0 {
            x[i] + step
        } else {
            x[i] - step
        };
        let v = f(&x)?;
        simplex.push((x, v));
    }
    let mut spent = d;
    // higher is better; ties by the point, so that the order is deterministic
    let order = |s: &mut Vec<(Vec<f64>, f64)>| {
        s.sort_by(|a, b| {
            b.1.total_cmp(&a.1).then_with(|| {
                a.0.iter()
                    .zip(&b.0)
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
        })
    };
    loop {
        order(&mut simplex);
        let size = simplex[1..]
            .iter()
            .map(|(x, _)| {
                x.iter()
                    .zip(&simplex[0].0)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        if size < tol || spent >= max_new {
            return Ok(simplex[0].0.clone());
        }
        let worst = simplex[d].clone();
        let centroid: Vec<f64> = (0..d)
            .map(|j| simplex[..d].iter().map(|(x, _)| x[j]).sum::<f64>() / d as f64)
            .collect();
        let along = |a: f64| -> Vec<f64> {
            clamp(
                centroid
                    .iter()
                    .zip(&worst.0)
                    .map(|(c, w)| c + a * (c - w))
                    .collect(),
            )
        };
        let xr = along(1.0);
        let fr = f(&xr)?;
        spent += 1;
        if fr > simplex[0].1 {
            let xe = along(2.0);
            let fe = f(&xe)?;
            spent += 1;
            simplex[d] = if fe > fr { (xe, fe) } else { (xr, fr) };
            continue;
        }
        if fr > simplex[d - 1].1 {
            simplex[d] = (xr, fr);
            continue;
        }
        let (xc, fc) = if fr > worst.1 {
            let x = along(0.5);
            let v = f(&x)?;
            (x, v)
        } else {
            let x = along(-0.5);
            let v = f(&x)?;
            (x, v)
        };
        spent += 1;
        if fc > worst.1.max(fr) {
            simplex[d] = (xc, fc);
            continue;
        }
        // shrink towards the best
        let best = simplex[0].0.clone();
        for v in simplex.iter_mut().skip(1) {
            let x: Vec<f64> =
                v.0.iter()
                    .zip(&best)
                    .map(|(a, b)| b + 0.5 * (a - b))
                    .collect();
            let fx = f(&x)?;
            *v = (x, fx);
            spent += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{Front, Silent};

    fn given(arg: Arg, text: &str, dim: Dimension) -> Bound {
        Bound::parse(arg, text, dim).unwrap()
    }

    /// Nelder–Mead finds the maximum of a smooth function inside the box and on its edge.
    #[test]
    fn nelder_mead_finds_interior_and_edge_maxima() {
        let f = |t: &[f64]| Ok(-(t[0] - 0.37).powi(2) - 2.0 * (t[1] - 0.81).powi(2));
        let x = nelder_mead(&f, &[0.2, 0.4], 0.1, 1e-6, 500).unwrap();
        assert!(
            (x[0] - 0.37).abs() < 1e-5 && (x[1] - 0.81).abs() < 1e-5,
            "{x:?}"
        );
        let g = |t: &[f64]| Ok(t[0] - (t[1] - 0.5).powi(2));
        let x = nelder_mead(&g, &[0.5, 0.2], 0.1, 1e-6, 500).unwrap();
        assert!(
            (x[0] - 1.0).abs() < 1e-6 && (x[1] - 0.5).abs() < 1e-4,
            "{x:?}"
        );
    }

    /// With k_i fixed, the tuned k_p is the optimum of a dense scan of W0_max(k_p) at
    /// 120 rpm on the default string, to the scan's spacing (the search's tolerance is
    /// finer): the scan's best and the tuned W0_max agree to the scan's resolution, and
    /// no scan point beats the tuned value by more than 0.5 %.
    #[test]
    fn the_tuned_gain_is_the_dense_scan_optimum() {
        let p = Params::default();
        let speed = 120.0 / crate::report::units::RPM_PER_RAD_S;
        let kp = given(
            KP,
            "10 N*m*s/rad..100000 N*m*s/rad",
            Dimension::RotationalDamping,
        );
        let ki = given(KI, "20000 N*m/rad", Dimension::RotationalStiffness);
        let task = TuneTask::new(
            TuneControl::Pi {
                kp: Some(kp.clone()),
                ki: Some(ki),
            },
            vec![speed],
        );
        let out = task.run(&p, &Silent).unwrap();
        let tuned = out.result.tuned.objective_wob_max_N.unwrap();
        let k_tuned = out.result.tuned.proportional_gain_N_m_s_rad.unwrap();
        // the dense scan: 41 log-spaced k_p (0.1 decade)
        let scan: Vec<(f64, f64)> = (0..=40)
            .into_par_iter()
            .map(|i| {
                let k = kp.at(i as f64 / 40.0);
                let c = task.candidate(&p, &[k, 20000.0]).unwrap();
                let m = DrillingModel::new(&c).unwrap();
                let e = task.excess(&m, true).unwrap();
                (k, e[0].0 + m.bit.wearflat_force())
            })
            .collect();
        let (k_scan, w_scan) = scan
            .iter()
            .copied()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            tuned >= w_scan * (1.0 - 5e-3),
            "tuned {tuned} at k_p = {k_tuned} below the scan's {w_scan} at {k_scan}"
        );
        // within a scan step (0.1 decade) of the scan's optimum, or an equally good value
        let steps = (k_tuned / k_scan).log10().abs() / 0.1;
        assert!(
            steps <= 1.0 || tuned >= w_scan,
            "k_p {k_tuned} vs scan {k_scan} ({steps} steps): {scan:?}"
        );
        assert!(out.result.search.grid_evaluations == 6);
    }

    #[test]
    fn bad_bounds_name_the_flag_the_value_and_what_is_accepted() {
        let p = Params::default();
        let pi = |kp: &str, ki: &str| TuneControl::Pi {
            kp: Some(given(KP, kp, Dimension::RotationalDamping)),
            ki: Some(given(KI, ki, Dimension::RotationalStiffness)),
        };
        let msg = |c: TuneControl| {
            TuneTask::new(c, vec![10.0])
                .check(&p)
                .unwrap_err()
                .message(Front::Cli)
        };
        let m = msg(pi("-5..100", "1..1000"));
        assert!(
            m.starts_with("--kp \"-5..100\": ") && m.contains("> 0"),
            "{m}"
        );
        let m = msg(pi("1..100", "-1..1000"));
        assert!(
            m.starts_with("--ki \"-1..1000\": ") && m.contains("> 0"),
            "{m}"
        );
        let m = Bound::parse(KP, "100..1", Dimension::RotationalDamping)
            .unwrap_err()
            .message(Front::Cli);
        assert!(
            m.starts_with("--kp \"100..1\": the upper end must exceed"),
            "{m}"
        );
        let m = msg(pi("100", "1000"));
        assert!(m.contains("every coordinate is fixed"), "{m}");
        let m = TuneTask::speeds_of("2000 rpm", 2)
            .unwrap_err()
            .message(Front::Cli);
        assert!(
            m.starts_with("--speed \"2000 rpm\": ") && m.contains("1000 rpm"),
            "{m}"
        );
        let m = TuneTask::speeds_of("300 rpm..10 rpm", 5)
            .unwrap_err()
            .message(Front::Cli);
        assert!(m.contains("upper end must exceed"), "{m}");
    }
}
