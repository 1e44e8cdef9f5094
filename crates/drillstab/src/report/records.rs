//! The output records: what every command writes as JSON, and the rows of its CSV files.
//!
//! One struct per result. Each derives `Serialize` (JSON through `serde_json`, CSV through
//! the `csv` crate, so a CSV column has the same name as the JSON key) and `JsonSchema`
//! (the JSON Schema of each command, `drillstab schema COMMAND`, committed under
//! `docs/schema/`, is generated from these structs). A field is written once, here.
//!
//! Conventions (docs/outputs.md):
//! - keys are snake_case with the SI unit as suffix: `speed_rad_s`, `speed_rpm`, `wob_N`,
//!   `wob_max_N`, `torque_N_m`, `rop_m_s`, `rop_m_h`, `depth_of_cut_m`, `delay_s`,
//!   `growth_rate_1_s`, `frequency_rad_s`; a dimensionless quantity has no suffix;
//! - the same quantity has the same key in every command; absent values are `null`
//!   (empty in CSV), never omitted;
//! - every `--json` document is an [`Output`]: the schema name, the program version, the
//!   inputs it was computed from ([`ModelInputs`]: parameter file, overrides, route, top,
//!   SDM mode counts) and the result, which echoes its own operating point;
//! - numbers carry at most [`SIGNIFICANT_DIGITS`] significant digits and no `-0`
//!   ([`to_json`]); how many of them are converged is stated per key in the schema.
#![allow(non_snake_case)]

use super::units::{clean, RPM_PER_RAD_S};
use crate::analysis::wob_limit::study::Curve;
use crate::analysis::wob_limit::{LimitMethod, Threshold, WobLimit, WobMax};
use crate::analysis::{DrillingModel, ExactVerdict, Mechanism, Motion, PointVerdict};
use crate::plausibility::Flag;
use crate::steady::SteadyState;
use schemars::JsonSchema;
use serde::Serialize;

/// Significant digits of every number in a JSON document: enough to carry any result of
/// the tool at its tolerance, few enough to drop floating-point noise.
pub const SIGNIFICANT_DIGITS: i32 = 10;

/// A `--json` document.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Output<I, R> {
    /// Name and version of this document's schema: `drillstab.<command>.v1`.
    pub schema: String,
    /// Version of drillstab that wrote it.
    pub drillstab_version: String,
    /// What the result was computed from.
    pub inputs: I,
    /// The result.
    pub result: R,
}

impl<I, R> Output<I, R> {
    /// The document of `command`.
    pub fn new(command: &str, inputs: I, result: R) -> Self {
        Output {
            schema: schema_name(command),
            drillstab_version: env!("CARGO_PKG_VERSION").to_string(),
            inputs,
            result,
        }
    }
}

/// `drillstab.<command>.v1`.
pub fn schema_name(command: &str) -> String {
    format!("drillstab.{command}.v1")
}

/// `value` as pretty JSON with every number rounded to [`SIGNIFICANT_DIGITS`] and `-0`
/// written `0`.
pub fn to_json<T: Serialize>(value: &T) -> serde_json::Result<String> {
    let mut v = serde_json::to_value(value)?;
    clean_numbers(&mut v);
    let mut text = serde_json::to_string_pretty(&v)?;
    text.push('\n');
    Ok(text)
}

fn clean_numbers(v: &mut serde_json::Value) {
    use serde_json::Value;
    match v {
        Value::Number(n) if n.is_f64() => {
            if let Some(x) = n
                .as_f64()
                .and_then(|x| serde_json::Number::from_f64(clean(x, SIGNIFICANT_DIGITS)))
            {
                *n = x;
            }
        }
        Value::Array(a) => a.iter_mut().for_each(clean_numbers),
        Value::Object(o) => o.values_mut().for_each(clean_numbers),
        _ => {}
    }
}

/// [`to_csv`], with the header alone when there are no rows (a file that says what it would
/// hold, rather than 0 bytes).
pub fn to_csv_with_header<T: Serialize + Default>(rows: &[T]) -> Result<String, CsvError> {
    if !rows.is_empty() {
        return to_csv(rows);
    }
    let one = to_csv(&[T::default()])?;
    Ok(one
        .lines()
        .next()
        .map_or(String::new(), |h| format!("{h}\n")))
}

/// Rows as CSV: the header is the field names (the JSON keys; the fields of a nested
/// object are columns `<key>_<field>`), numbers are cleaned as in [`to_json`], `null` is
/// an empty cell. Rows hold no lists.
pub fn to_csv<T: Serialize>(rows: &[T]) -> Result<String, CsvError> {
    use serde_json::Value;
    let mut w = csv::Writer::from_writer(Vec::new());
    for (k, row) in rows.iter().enumerate() {
        let mut v = serde_json::to_value(row)?;
        clean_numbers(&mut v);
        let Value::Object(nested) = v else {
            return Err(CsvError::NotFlat("a row is not an object".into()));
        };
        let fields = flatten(nested);
        if k == 0 {
            w.write_record(fields.keys())?;
        }
        let cells = fields
            .iter()
            .map(|(key, value)| match value {
                Value::Null => Ok(String::new()),
                Value::String(s) => Ok(s.clone()),
                Value::Bool(b) => Ok(b.to_string()),
                Value::Number(n) => Ok(n.to_string()),
                _ => Err(CsvError::NotFlat(format!("column {key} is not a scalar"))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        w.write_record(&cells)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| CsvError::Csv(e.into_error().into()))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// The fields of a row with nested objects flattened: key `a` holding {`b`: x} becomes
/// `a_b`: x.
fn flatten(
    fields: serde_json::Map<String, serde_json::Value>,
) -> serde_json::Map<String, serde_json::Value> {
    let mut flat = serde_json::Map::new();
    for (key, value) in fields {
        match value {
            serde_json::Value::Object(inner) => {
                for (k, v) in flatten(inner) {
                    flat.insert(format!("{key}_{k}"), v);
                }
            }
            v => {
                flat.insert(key, v);
            }
        }
    }
    flat
}

/// A record that cannot be written as a CSV row (a bug, not an input error).
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    #[error("CSV record: {0}")]
    /// The record is not a flat table row.
    NotFlat(String),
    #[error("CSV record: {0}")]
    /// The record could not be serialized.
    Json(#[from] serde_json::Error),
    #[error("CSV: {0}")]
    /// The CSV writer failed.
    Csv(#[from] csv::Error),
}

/// The inputs of a drilling result.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelInputs {
    /// The parameter file given with `--params`, or `"default"` (the embedded set).
    pub parameters: String,
    /// The `--set KEY=VALUE` overrides applied after it, in order.
    pub overrides: Vec<String>,
    /// How stability boundaries are computed: `exact` (the continuous string's bit
    /// receptances) or `modal` (the finite-mode model).
    pub route: String,
    /// The top boundary: `hook`, `constant-velocity` or `lumped`.
    pub top: String,
    /// Mode counts of the finite-mode (SDM) model used for checks and time simulation.
    pub sdm_modes: SdmModes,
    /// The top drive and the gains its controller uses (absent for the ideal top, which
    /// imposes the rotary speed exactly).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub top_drive: Option<TopDriveRecord>,
}

/// A top drive under a speed controller, as the analysis used it
/// (docs/model.md#the-top-drive-in-the-loop).
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TopDriveRecord {
    /// `pi`, `soft-speed` or `z-torque`.
    pub controller: String,
    /// J_td, the inertia in the top's impedance [kg·m²] (0 for z-torque's stiff loop).
    pub inertia_kg_m2: f64,
    /// k_p, given or derived [N·m·s/rad].
    pub proportional_gain_N_m_s_rad: f64,
    /// k_i, given or derived [N·m/rad].
    pub integral_gain_N_m_rad: f64,
    /// The tuning frequency of soft-speed and z-torque \[Hz\] (null for pi).
    pub tuning_frequency_hz: Option<f64>,
    /// The motor torque limit [N·m].
    pub max_torque_N_m: f64,
    /// ζ = J √(Gρ) of the top section [N·m·s/rad].
    pub pipe_impedance_N_m_s_rad: f64,
}

impl TopDriveRecord {
    /// The record of a resolved top drive.
    pub fn of(t: &crate::boundary::TopDrive) -> Self {
        Self {
            controller: t.controller.as_str().to_string(),
            inertia_kg_m2: t.impedance.inertia,
            proportional_gain_N_m_s_rad: t.impedance.damping,
            integral_gain_N_m_rad: t.impedance.stiffness,
            tuning_frequency_hz: t.tuning_frequency.map(|w| w / (2.0 * std::f64::consts::PI)),
            max_torque_N_m: t.max_torque,
            pipe_impedance_N_m_s_rad: t.pipe_impedance,
        }
    }

    /// The record of a model's top drive (None for the ideal top).
    pub fn of_model(model: &DrillingModel) -> Option<Self> {
        model
            .structure
            .top_drive
            .as_ref()
            .map(|t| Self::of(&t.drive))
    }
}

impl ModelInputs {
    /// The inputs of `model`, loaded from `parameters` with `overrides`.
    pub fn of(model: &DrillingModel, parameters: String, overrides: Vec<String>) -> Self {
        let s = &model.structure;
        ModelInputs {
            parameters,
            overrides,
            route: model.route().as_str().to_string(),
            top: model.params.model.top.as_str().to_string(),
            sdm_modes: SdmModes {
                axial: s.axial_modes,
                torsional: s.torsional_modes,
                axial_residual_flexibility: s.residual[0],
                torsional_residual_flexibility: s.residual[1],
            },
            top_drive: TopDriveRecord::of_model(model),
        }
    }
}

/// Mode counts of the finite-mode model.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SdmModes {
    /// Axial elastic modes.
    pub axial: usize,
    /// Torsional modes.
    pub torsional: usize,
    /// An axial residual-flexibility coordinate carries the static flexibility of the
    /// dropped axial modes.
    pub axial_residual_flexibility: bool,
    /// The same for the torsional modes.
    pub torsional_residual_flexibility: bool,
}

/// A complex characteristic root λ = σ + iω.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Root {
    /// Real part σ: growth rate [1/s].
    pub re_1_s: f64,
    /// Imaginary part ω [rad/s].
    pub im_rad_s: f64,
}

impl From<faer::c64> for Root {
    fn from(z: faer::c64) -> Self {
        Root {
            re_1_s: z.re,
            im_rad_s: z.im,
        }
    }
}

/// Steady drilling at one operating point (`drillstab steady`).
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SteadyRecord {
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed Ω \[rpm\].
    pub speed_rpm: f64,
    /// Nominal weight on bit W0 = string weight − hook load \[N\].
    pub wob_N: f64,
    /// Rate of penetration V0 [m/s] (closed form, exact to rounding).
    pub rop_m_s: f64,
    /// Rate of penetration V0 [m/h].
    pub rop_m_h: f64,
    /// Depth of cut per revolution d0 = 2πV0/Ω \[m\].
    pub depth_of_cut_m: f64,
    /// Delay between blades τ0 = 2π/(NΩ) \[s\].
    pub delay_s: f64,
    /// Torque on bit T̄ [N·m].
    pub torque_N_m: f64,
    /// Force on the bit W̄ = W0 − C_rb V0 \[N\] (W0 less the rigid-body drag).
    pub wob_bit_N: f64,
    /// Where this steady state lies outside usual field practice for the bit (depth of cut
    /// per blade, ROP, WOB per inch of bit diameter, WOB against the BHA's and the string's
    /// weight; docs/outputs.md#plausibility-flags): empty when inside it; null where the
    /// record is nested in one that carries the flags itself (`simulate`).
    pub plausibility: Option<Vec<Flag>>,
}

impl From<&SteadyState> for SteadyRecord {
    fn from(s: &SteadyState) -> Self {
        SteadyRecord {
            speed_rad_s: s.rotary_speed,
            speed_rpm: s.rotary_speed * RPM_PER_RAD_S,
            wob_N: s.wob,
            rop_m_s: s.v0,
            rop_m_h: s.v0 * 3600.0,
            depth_of_cut_m: s.depth_of_cut,
            delay_s: s.tau0,
            torque_N_m: s.torque,
            wob_bit_N: s.wob_bit,
            plausibility: None,
        }
    }
}

impl SteadyRecord {
    /// The record of `s` on `model`, with its plausibility flags.
    pub fn checked(model: &DrillingModel, s: &SteadyState) -> Self {
        Self {
            plausibility: Some(crate::plausibility::flags(model, s)),
            ..Self::from(s)
        }
    }
}

/// The linear verdict at one operating point (`drillstab point`).
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointRecord {
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed Ω \[rpm\].
    pub speed_rpm: f64,
    /// Nominal weight on bit W0 \[N\].
    pub wob_N: f64,
    /// Steady drilling is linearly stable at this point: the exact route's certified
    /// verdict (`exact`) when there is one, else the SDM's.
    pub stable: bool,
    /// The exact route's certified verdict: root counts and the rightmost roots of the
    /// continuous string (null on the modal route, or where a count is not clean).
    pub exact: Option<ExactPointRecord>,
    /// Growth rate of the critical mode σ* = ln|μ*|/h [1/s] (SDM; Newton-refined when it
    /// converges, then to about 1e-10).
    pub growth_rate_1_s: f64,
    /// Angular frequency of the critical mode |Im λ| [rad/s].
    pub frequency_rad_s: f64,
    /// The loop the critical root comes from: `bit-bounce` (axial loop) or `stick-slip`
    /// (friction loop); null when stable.
    pub mechanism: Option<Mechanism>,
    /// The motion carrying most of the critical mode's energy: `axial` or `torsional`.
    pub motion: Motion,
    /// Share of the critical mode's energy that is axial, in [0, 1].
    pub axial_energy_share: f64,
    /// Rightmost non-trivial root of the finite-mode (SDM) model.
    pub rightmost_root: Root,
    /// Newton converged on `rightmost_root` (else it is the SDM estimate).
    pub newton_converged: bool,
    /// The rightmost root by Newton on the scalar characteristic function of the route
    /// (exact route: no mode count); null when Newton fails.
    pub characteristic_root: Option<Root>,
    /// SDM steps per delay k.
    pub steps_per_delay: usize,
    /// SDM step h = τ0/k \[s\].
    pub step_s: f64,
    /// Where the point's steady state lies outside usual field practice for the bit
    /// (docs/outputs.md#plausibility-flags): empty when inside it; null where not assessed
    /// (the `linear` record of `verify`).
    pub plausibility: Option<Vec<Flag>>,
}

/// The exact route's certified verdict at a point (docs/model.md#certified-roots).
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExactPointRecord {
    /// No characteristic root of the continuous string in the closed right half-plane.
    pub stable: bool,
    /// Characteristic roots in the right half-plane (argument principle; conjugates counted).
    pub unstable_roots: usize,
    /// The rightmost roots (Im ≥ 0, rightmost first, at most 8), each alone in a counted
    /// rectangle and Newton-refined there.
    pub rightmost_roots: Vec<Root>,
    /// The roots are complete to the right of this real part [1/s].
    pub complete_right_of_1_s: f64,
    /// ... and below this imaginary part [rad/s].
    pub complete_below_rad_s: f64,
    /// The loop the rightmost root comes from when unstable (`bit-bounce`, `stick-slip`).
    pub mechanism: Option<Mechanism>,
    /// The same right-half-plane count on the finite-mode (SDM, simulation) model.
    pub finite_mode_unstable_roots: Option<usize>,
    /// The finite-mode model has as many unstable roots as the continuous string.
    pub finite_mode_agrees: Option<bool>,
    /// Axial elastic modes of the finite-mode model checked (grown at the point until its
    /// count agrees, docs/model.md#the-finite-mode-model-converged).
    pub finite_mode_axial_modes: usize,
    /// Torsional elastic modes of the finite-mode model checked.
    pub finite_mode_torsional_modes: usize,
}

impl From<&ExactVerdict> for ExactPointRecord {
    fn from(e: &ExactVerdict) -> Self {
        Self {
            stable: e.stable,
            unstable_roots: e.unstable_roots,
            rightmost_roots: e.roots.iter().map(|&z| Root::from(z)).collect(),
            complete_right_of_1_s: e.search.re.0,
            complete_below_rad_s: e.search.im.1,
            mechanism: e.mechanism,
            finite_mode_unstable_roots: e.finite_mode_unstable_roots,
            finite_mode_agrees: e.finite_mode_agrees(),
            finite_mode_axial_modes: e.finite_mode_modes[0],
            finite_mode_torsional_modes: e.finite_mode_modes[1],
        }
    }
}

impl PointRecord {
    /// The record of a point: the SDM verdict `v` and, on the exact route, its certified
    /// verdict `exact`, which then decides `stable` and `mechanism`.
    pub fn new(v: &PointVerdict, exact: Option<&ExactVerdict>) -> Self {
        let mut r = Self::from(v);
        if let Some(e) = exact {
            r.stable = e.stable;
            r.mechanism = e.mechanism;
            r.exact = Some(e.into());
        }
        r
    }

    /// The record with the plausibility flags of its steady state on `model`.
    pub fn with_plausibility(self, model: &DrillingModel, v: &PointVerdict) -> Self {
        Self {
            plausibility: Some(crate::plausibility::flags(model, &v.steady)),
            ..self
        }
    }
}

impl From<&PointVerdict> for PointRecord {
    fn from(v: &PointVerdict) -> Self {
        PointRecord {
            speed_rad_s: v.steady.rotary_speed,
            speed_rpm: v.steady.rotary_speed * RPM_PER_RAD_S,
            wob_N: v.steady.wob,
            stable: v.stable,
            exact: None,
            growth_rate_1_s: v.growth_rate,
            frequency_rad_s: v.frequency,
            mechanism: v.mechanism,
            motion: v.dominant,
            axial_energy_share: v.axial_energy_share,
            rightmost_root: v.rightmost_root.into(),
            newton_converged: v.newton_converged,
            characteristic_root: v.characteristic_root.map(Root::from),
            steps_per_delay: v.steps_per_delay,
            step_s: v.step,
            plausibility: None,
        }
    }
}

/// What limits the WOB at one speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LimitStatus {
    /// Stable for W_f < W0 < W0_max, unstable just above.
    Limit,
    /// Unstable as W0 → W_f⁺: below the threshold speed, no WOB drills smoothly.
    UnstableAtEveryWob,
    /// Stable at every W0 up to the search ceiling.
    NoLimitBelowCeiling,
}

impl From<&WobMax> for LimitStatus {
    fn from(w: &WobMax) -> Self {
        match w {
            WobMax::Limit { .. } => LimitStatus::Limit,
            WobMax::UnstableAtEveryWob => LimitStatus::UnstableAtEveryWob,
            WobMax::NoLimitBelow { .. } => LimitStatus::NoLimitBelowCeiling,
        }
    }
}

impl LimitStatus {
    /// The JSON/CSV value: its serde name.
    pub fn as_str(self) -> &'static str {
        super::unit_variant_name(&self)
    }
}

/// W0_max at one rotary speed: a row of `wob_limit.csv` and of `wob-limit --json`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WobLimitRecord {
    /// The curve (baseline, or the `--compare` / `--vary` variant) this row belongs to.
    pub curve: String,
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed Ω \[rpm\].
    pub speed_rpm: f64,
    /// What limits the WOB at this speed.
    pub status: LimitStatus,
    /// Maximum allowable WOB W0_max \[N\] (status `limit`). Exact route: independent of
    /// any mode count, converged to about 1e-7 relative (the modal-sum receptance's
    /// tolerance; field damping's transfer matrices are exact); modal route: of the
    /// finite-mode model in `inputs.sdm_modes`.
    pub wob_max_N: Option<f64>,
    /// Steady depth of cut per revolution at W0_max \[m\].
    pub depth_of_cut_m: Option<f64>,
    /// |Im λ| of the critical root at W0_max (or as W0 → W_f⁺) [rad/s].
    pub frequency_rad_s: Option<f64>,
    /// The loop the critical root comes from: `bit-bounce` or `stick-slip`.
    pub mechanism: Option<Mechanism>,
    /// The motion carrying most of the critical mode's energy.
    pub motion: Option<Motion>,
    /// How the value was obtained.
    pub method: LimitMethod,
    /// The finite-mode (SDM) model's own W0_max when it disagrees with the exact route
    /// \[N\] (method `sdm-disagrees`).
    pub sdm_wob_max_N: Option<f64>,
    /// Status `no-limit-below-ceiling`: the WOB up to which instability was searched \[N\].
    pub wob_ceiling_N: Option<f64>,
}

impl WobLimitRecord {
    /// The row of `l` on `curve`.
    pub fn of(l: &WobLimit, curve: &str) -> Self {
        WobLimitRecord {
            curve: curve.to_string(),
            speed_rad_s: l.rotary_speed,
            speed_rpm: l.rotary_speed * RPM_PER_RAD_S,
            status: (&l.wob_max).into(),
            wob_max_N: l.wob(),
            depth_of_cut_m: match l.wob_max {
                WobMax::Limit { depth_of_cut, .. } => Some(depth_of_cut),
                _ => None,
            },
            frequency_rad_s: l.frequency,
            mechanism: l.mechanism,
            motion: l.dominant,
            method: l.method,
            sdm_wob_max_N: match l.sdm_wob_max {
                Some(WobMax::Limit { wob, .. }) => Some(wob),
                _ => None,
            },
            wob_ceiling_N: match l.wob_max {
                WobMax::NoLimitBelow { ceiling } => Some(ceiling),
                _ => None,
            },
        }
    }
}

/// The threshold speed Ω_th: the top of the highest speed interval unstable at small WOB
/// (W0 → W_f⁺). Above it every speed is stable there; below it drilling is unstable at
/// small WOB except in the stability windows (`windows`), where W0_max is finite.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ThresholdRecord {
    /// A threshold was found in the search range.
    pub found: bool,
    /// Ω_th [rad/s] (exact route: to about 1e-7 relative, as W0_max; modal route: of the
    /// finite-mode model, bisected to 1e-7).
    pub speed_rad_s: Option<f64>,
    /// Ω_th \[rpm\].
    pub speed_rpm: Option<f64>,
    /// The loop that loses stability at Ω_th: `bit-bounce` or `stick-slip`.
    pub mechanism: Option<Mechanism>,
    /// Frequency of the critical root at onset [rad/s].
    pub frequency_rad_s: Option<f64>,
    /// Where the axial loop alone crosses, Ω_a [rad/s].
    pub bit_bounce_speed_rad_s: Option<f64>,
    /// Where the friction loop alone crosses, Ω_f [rad/s].
    pub stick_slip_speed_rad_s: Option<f64>,
    /// Exact route: the finite-mode (SDM) model's own threshold, as a check [rad/s].
    pub sdm_speed_rad_s: Option<f64>,
    /// The SDM growth rate changes sign at the threshold.
    pub sdm_confirmed: bool,
    /// The speeds stable at small WOB, as intervals (docs/model.md#stability-windows); null
    /// where they were not found.
    pub windows: Option<WindowsRecord>,
}

/// An interval of rotary speeds.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpeedInterval {
    /// Lower end [rad/s].
    pub from_rad_s: f64,
    /// Upper end [rad/s].
    pub to_rad_s: f64,
    /// Lower end \[rpm\].
    pub from_rpm: f64,
    /// Upper end \[rpm\].
    pub to_rpm: f64,
}

impl From<&(f64, f64)> for SpeedInterval {
    fn from(&(a, b): &(f64, f64)) -> Self {
        Self {
            from_rad_s: a,
            to_rad_s: b,
            from_rpm: a * RPM_PER_RAD_S,
            to_rpm: b * RPM_PER_RAD_S,
        }
    }
}

/// Stability at small WOB (W0 → W_f⁺) over a range of speeds.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WindowsRecord {
    /// The speeds covered.
    pub range: SpeedInterval,
    /// Where both loops are stable: steady drilling at small WOB (ascending).
    pub stable: Vec<SpeedInterval>,
    /// Where the axial loop is unstable (bit bounce).
    pub bit_bounce_unstable: Vec<SpeedInterval>,
    /// Where the friction loop is unstable (stick-slip).
    pub stick_slip_unstable: Vec<SpeedInterval>,
    /// The frequency of the axial loop's highest onset [rad/s].
    pub bit_bounce_onset_frequency_rad_s: Option<f64>,
    /// The frequency of the friction loop's highest onset [rad/s].
    pub stick_slip_onset_frequency_rad_s: Option<f64>,
}

impl From<&crate::analysis::windows::SpeedWindows> for WindowsRecord {
    fn from(w: &crate::analysis::windows::SpeedWindows) -> Self {
        let all = |v: &[(f64, f64)]| v.iter().map(SpeedInterval::from).collect();
        Self {
            range: SpeedInterval::from(&w.range),
            stable: all(&w.stable),
            bit_bounce_unstable: all(&w.bit_bounce.unstable),
            stick_slip_unstable: all(&w.stick_slip.unstable),
            bit_bounce_onset_frequency_rad_s: w.bit_bounce.onset.map(|c| c.frequency),
            stick_slip_onset_frequency_rad_s: w.stick_slip.onset.map(|c| c.frequency),
        }
    }
}

impl From<Option<&Threshold>> for ThresholdRecord {
    fn from(t: Option<&Threshold>) -> Self {
        match t {
            Some(t) => ThresholdRecord {
                found: true,
                speed_rad_s: Some(t.rotary_speed),
                speed_rpm: Some(t.rotary_speed * RPM_PER_RAD_S),
                mechanism: Some(t.mechanism),
                frequency_rad_s: Some(t.frequency),
                bit_bounce_speed_rad_s: t.bit_bounce,
                stick_slip_speed_rad_s: t.stick_slip,
                sdm_speed_rad_s: t.sdm_rotary_speed,
                sdm_confirmed: t.sdm_confirmed,
                windows: t.windows.as_ref().map(WindowsRecord::from),
            },
            None => ThresholdRecord {
                found: false,
                speed_rad_s: None,
                speed_rpm: None,
                mechanism: None,
                frequency_rad_s: None,
                bit_bounce_speed_rad_s: None,
                stick_slip_speed_rad_s: None,
                sdm_speed_rad_s: None,
                sdm_confirmed: false,
                windows: None,
            },
        }
    }
}

/// The highest W0_max of a curve.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Peak {
    /// Rotary speed of the peak [rad/s] (one of the computed speeds).
    pub speed_rad_s: f64,
    /// Rotary speed of the peak \[rpm\].
    pub speed_rpm: f64,
    /// W0_max there \[N\].
    pub wob_max_N: f64,
}

/// One W0_max curve (baseline or variant) with its threshold and summary.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CurveRecord {
    /// Name of the curve.
    pub curve: String,
    /// Its legend in the figure (says how a different top boundary was compared).
    pub legend: String,
    /// Wearflat load W_f = aσℓ below which the bit does not cut \[N\].
    pub wearflat_force_N: f64,
    /// A different top compared at the hook model's steady state: the rigid-body drag
    /// that gives it the same V0 [N·s/m]; null otherwise.
    pub same_steady_state_drag_N_s_m: Option<f64>,
    /// The curve's threshold speed.
    pub threshold: ThresholdRecord,
    /// The highest W0_max of the curve; null when there is no limit at any speed.
    pub peak: Option<Peak>,
    /// Area of the stable region between W_f and W0_max over the speed range [N·rad/s]
    /// (trapezoidal rule over the computed speeds).
    pub stable_area_N_rad_s: f64,
    /// W0_max at each speed.
    pub limits: Vec<WobLimitRecord>,
}

impl CurveRecord {
    /// The record of `c`.
    pub fn of(c: &Curve) -> Self {
        CurveRecord {
            curve: c.label.clone(),
            legend: super::limit_figures::legend(c),
            wearflat_force_N: c.wearflat_force,
            same_steady_state_drag_N_s_m: c.same_steady_state_drag,
            threshold: c.threshold.as_ref().into(),
            peak: c.peak().map(|(w, f)| Peak {
                speed_rad_s: w,
                speed_rpm: w * RPM_PER_RAD_S,
                wob_max_N: f,
            }),
            stable_area_N_rad_s: c.stable_area(),
            limits: c
                .limits
                .iter()
                .map(|l| WobLimitRecord::of(l, &c.label))
                .collect(),
        }
    }

    /// The curve's row of `study.csv`.
    pub fn summary(&self) -> SummaryRecord {
        SummaryRecord {
            curve: self.curve.clone(),
            threshold_speed_rad_s: self.threshold.speed_rad_s,
            threshold_speed_rpm: self.threshold.speed_rpm,
            mechanism: self.threshold.mechanism,
            peak_wob_max_N: self.peak.map(|p| p.wob_max_N),
            peak_speed_rad_s: self.peak.map(|p| p.speed_rad_s),
            peak_speed_rpm: self.peak.map(|p| p.speed_rpm),
            stable_area_N_rad_s: self.stable_area_N_rad_s,
        }
    }
}

/// A row of `study.csv`: one curve's threshold, peak and stable area.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SummaryRecord {
    /// The curve's name (as `curve` in the JSON and in `wob_limit.csv`).
    pub curve: String,
    /// Threshold speed [rad/s].
    pub threshold_speed_rad_s: Option<f64>,
    /// Threshold speed \[rpm\].
    pub threshold_speed_rpm: Option<f64>,
    /// Mechanism at the threshold.
    pub mechanism: Option<Mechanism>,
    /// Highest W0_max \[N\].
    pub peak_wob_max_N: Option<f64>,
    /// Its speed [rad/s].
    pub peak_speed_rad_s: Option<f64>,
    /// Its speed \[rpm\].
    pub peak_speed_rpm: Option<f64>,
    /// Stable area [N·rad/s].
    pub stable_area_N_rad_s: f64,
}

/// The result of `wob-limit` (and `wob_limit.json`): the curves, baseline first.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WobLimitResult {
    /// The WOB up to which instability was searched \[N\] (default: the string weight).
    pub wob_ceiling_N: f64,
    /// Baseline curve first, then one per `--compare`.
    pub curves: Vec<CurveRecord>,
}

/// The rows of `wob_limit.csv`: the `limits` of every curve's record, curve by curve.
pub fn wob_limit_rows(curves: &[Curve]) -> Vec<WobLimitRecord> {
    curves
        .iter()
        .flat_map(|c| CurveRecord::of(c).limits)
        .collect()
}

/// The result of `study`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StudyResult {
    /// The parameter varied (key path).
    pub key: String,
    /// Its values, as given.
    pub values: Vec<String>,
    /// One curve per value.
    pub curves: Vec<CurveRecord>,
}

/// One natural mode of the string (`drillstab modes`). Shapes are normalised so that the
/// largest |shape| along the string is 1 and the bit value is ≥ 0
/// (docs/model.md#modes-of-the-stepped-string).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModeRecord {
    /// Mode number, from 1.
    pub index: usize,
    /// Natural angular frequency ω_j [rad/s] (roots bracketed to 1e-12 relative).
    pub omega_rad_s: f64,
    /// Natural frequency f_j = ω_j/2π \[Hz\].
    pub frequency_hz: f64,
    /// Axial modes: modal mass ∫ρA X² dx \[kg\]; null for torsional modes.
    pub modal_mass_kg: Option<f64>,
    /// Torsional modes: modal inertia ∫ρJ Θ² dx [kg·m²]; null for axial modes.
    pub modal_inertia_kg_m2: Option<f64>,
    /// Shape value at the top, x = 0.
    pub top: f64,
    /// Shape value at the bit, x = L.
    pub bit: f64,
}

impl ModeRecord {
    /// The record of mode `index` (from 1) of an axial (`axial`) or torsional family.
    pub fn of(index: usize, m: &crate::modes::Mode, axial: bool) -> Self {
        ModeRecord {
            index,
            omega_rad_s: m.omega,
            frequency_hz: m.omega / (2.0 * std::f64::consts::PI),
            modal_mass_kg: axial.then_some(m.modal_mass),
            modal_inertia_kg_m2: (!axial).then_some(m.modal_mass),
            top: m.top,
            bit: m.bit,
        }
    }

    /// The records of a mode set.
    pub fn list(set: &crate::modes::ModeSet) -> Vec<Self> {
        let axial = set.family != crate::modes::Family::TorsionalFixedFree;
        set.modes
            .iter()
            .enumerate()
            .map(|(j, m)| Self::of(j + 1, m, axial))
            .collect()
    }
}

/// The string and its modes (`drillstab modes`).
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModesResult {
    /// Number of sections, top to bottom.
    pub sections: usize,
    /// Total length L \[m\].
    pub length_m: f64,
    /// Total mass m \[kg\] (the axial rigid-body mode of the hook model has ω = 0 and
    /// bit²/modal mass = 1/m).
    pub mass_kg: f64,
    /// Axial modes, free top (hook load), rigid-body mode excluded.
    pub axial: Vec<ModeRecord>,
    /// Axial modes, fixed top (constant top velocity).
    pub axial_fixed_free: Vec<ModeRecord>,
    /// Torsional modes, fixed top (rotary table).
    pub torsional: Vec<ModeRecord>,
}

/// The result of `drillstab simulate` (and its `summary.json`): the run and the motion
/// over its analysis window.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationRecord {
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed Ω \[rpm\].
    pub speed_rpm: f64,
    /// Nominal weight on bit W0 \[N\].
    pub wob_N: f64,
    /// The steady state the run starts from (the simulation's own bit law at it:
    /// `wob_bit_N`, `torque_N_m`).
    pub steady: SteadyRecord,
    /// How the run was integrated.
    pub integration: IntegrationRecord,
    /// Start of the analysis window \[s\] (the last `--window` fraction of the run).
    pub window_start_s: f64,
    /// Mean rate of penetration over the window [m/s].
    pub mean_rop_m_s: Option<f64>,
    /// Mean rate of penetration over the window [m/h].
    pub mean_rop_m_h: Option<f64>,
    /// Stick-slip severity (max − min)/(2·mean) of the bit speed over the window.
    pub stick_slip_severity: Option<f64>,
    /// The same for the axial bit velocity.
    pub axial_severity: Option<f64>,
    /// Smallest bit speed over the window [rad/s].
    pub bit_speed_min_rad_s: Option<f64>,
    /// Largest bit speed over the window [rad/s].
    pub bit_speed_max_rad_s: Option<f64>,
    /// Mean bit speed over the window [rad/s].
    pub bit_speed_mean_rad_s: Option<f64>,
    /// Fraction of the window with the bit stuck: the stick constraint active (bit speed
    /// held at exactly 0 while the torque stays inside the static-friction band). A bit
    /// that slows to a small positive speed and turns on is not stuck.
    pub stuck_fraction: f64,
    /// Fraction of the window with the bit off bottom (depth of cut ≤ 0).
    pub off_bottom_fraction: f64,
    /// Dominant angular frequency of the bit speed, from its mean crossings [rad/s]
    /// (0: fewer than two crossings).
    pub dominant_frequency_rad_s: f64,
    /// The same in Hz.
    pub dominant_frequency_hz: f64,
    /// The motion over the window: `steady`, `stick-slip`, `bit-bounce`,
    /// `stick-slip+bit-bounce` or `oscillation`.
    pub regime: String,
    /// What the top-load columns of timeseries.csv mean for this top boundary.
    pub top_loads: TopLoadsNote,
    /// Where the operating point's steady state lies outside usual field practice for the
    /// bit (docs/outputs.md#plausibility-flags): empty when inside it.
    pub plausibility: Vec<Flag>,
}

/// The integration of a simulation.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IntegrationRecord {
    /// The scheme.
    pub method: String,
    /// Step h \[s\].
    pub step_s: f64,
    /// Number of steps.
    pub steps: usize,
    /// Simulated time \[s\].
    pub duration_s: f64,
    /// How the run started: `kick` (the steady state kicked), `stuck-bit` (the bit
    /// brought to rest) or `from-state` (the end of an earlier run, `simulate --from`).
    pub start: String,
    /// Initial kick of the bit speed [rad/s].
    pub perturbation_bit_speed_rad_s: f64,
    /// Initial kick of the axial bit velocity [m/s].
    pub perturbation_axial_velocity_m_s: f64,
}

/// What the columns `top_torque_N_m` and `hook_load_N` of timeseries.csv are.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TopLoadsNote {
    /// How the top torque is computed.
    pub top_torque: String,
    /// How the hook load is computed.
    pub hook_load: String,
    /// Hook model: the constant hook load H = W_s − W0 \[N\].
    pub hook_load_N: Option<f64>,
}

impl SimulationRecord {
    /// The record of a run `r` at (Ω, W0) on `model` from `start` with the given kicks.
    pub fn of(
        model: &DrillingModel,
        r: &crate::sim::SimResult,
        duration: f64,
        (start, kicks): (&crate::sim::Start, (f64, f64)),
    ) -> Self {
        let sm = &r.summary;
        let finite = |x: f64| x.is_finite().then_some(x);
        let mut steady = SteadyRecord::from(&r.steady);
        steady.wob_bit_N = r.wob_bar;
        steady.torque_N_m = r.torque_bar;
        SimulationRecord {
            speed_rad_s: r.steady.rotary_speed,
            speed_rpm: r.steady.rotary_speed * RPM_PER_RAD_S,
            wob_N: r.steady.wob,
            steady,
            integration: IntegrationRecord {
                method: "RK4, fixed step, cubic-Hermite history".into(),
                step_s: r.step,
                steps: r.steps,
                duration_s: duration,
                start: start.as_str().into(),
                perturbation_bit_speed_rad_s: kicks.0,
                perturbation_axial_velocity_m_s: kicks.1,
            },
            window_start_s: sm.window_start,
            mean_rop_m_s: finite(sm.mean_rop),
            mean_rop_m_h: finite(sm.mean_rop * 3600.0),
            stick_slip_severity: finite(sm.stick_slip_severity),
            axial_severity: finite(sm.axial_severity),
            bit_speed_min_rad_s: finite(sm.min_bit_speed),
            bit_speed_max_rad_s: finite(sm.max_bit_speed),
            bit_speed_mean_rad_s: finite(sm.mean_bit_speed),
            stuck_fraction: sm.stuck_fraction,
            off_bottom_fraction: sm.off_bottom_fraction,
            dominant_frequency_rad_s: sm.dominant_frequency,
            dominant_frequency_hz: sm.dominant_frequency / (2.0 * std::f64::consts::PI),
            regime: sm.regime.as_str().to_string(),
            top_loads: TopLoadsNote::of(model.params.model.top, r),
            plausibility: crate::plausibility::flags(model, &r.steady),
        }
    }
}

impl TopLoadsNote {
    fn of(top: crate::params::TopBoundary, r: &crate::sim::SimResult) -> Self {
        use crate::params::TopBoundary;
        let torque = "-G1 J1 theta_x(0,t): T_bar + Omega*int(c_t) + modal sum over the \
                      torsional modes";
        match top {
            TopBoundary::Hook => TopLoadsNote {
                top_torque: torque.into(),
                hook_load: "constant: H = W_s - W0".into(),
                hook_load_N: r.samples.first().map(|s| s.hook_load),
            },
            TopBoundary::ConstantVelocity => TopLoadsNote {
                top_torque: torque.into(),
                hook_load: "E1 A1 u_x(0,t): W_s - W_bar - C_drag V0 + modal sum over the \
                            axial modes"
                    .into(),
                hook_load_N: None,
            },
            _ => TopLoadsNote {
                top_torque: "spring and dashpot torque T_bar - K_t phi - C_t phi'".into(),
                hook_load: "not defined for the lumped model (no string weight)".into(),
                hook_load_N: None,
            },
        }
    }
}

/// The inputs of `drillstab dde`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DdeInputs {
    /// The case file.
    pub case: String,
    /// Its `name`, if it has one.
    pub name: Option<String>,
    /// Dimension n of the state.
    pub dimension: usize,
    /// The delays τ_j \[s\].
    pub delays_s: Vec<f64>,
    /// Width m_j of the delayed signal of each term: the numerical rank of B_j when it was
    /// factored (B_j = b_j F_j), the given m_j for factors from the case file, n for a B_j
    /// kept full.
    pub delay_ranks: Vec<usize>,
    /// Semi-discretization order: `first`, `zeroth-updated` or `zeroth-original`.
    pub order: String,
    /// A multiplier μ = 1 was removed before stability was judged.
    pub exclude_trivial: bool,
}

/// The verdict of `drillstab dde`.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DdeRecord {
    /// Every characteristic root (but an excluded trivial one) has Re λ < 0.
    pub stable: bool,
    /// Spectral radius |μ*| of the one-step map.
    pub spectral_radius: f64,
    /// Growth rate σ* = ln|μ*|/h [1/s].
    pub growth_rate_1_s: f64,
    /// |Im λ| of the critical root [rad/s].
    pub frequency_rad_s: f64,
    /// The rightmost root (Newton-refined when it agrees with the SDM estimate).
    pub rightmost_root: Root,
    /// Newton converged.
    pub newton_converged: bool,
    /// Newton's root is within 2 % of the SDM estimate.
    pub newton_agrees: bool,
    /// Steps per (largest) delay k.
    pub steps_per_delay: usize,
    /// Step h \[s\].
    pub step_s: f64,
}

impl From<&crate::dde::Verdict> for DdeRecord {
    fn from(v: &crate::dde::Verdict) -> Self {
        DdeRecord {
            stable: v.stable,
            spectral_radius: v.spectrum.spectral_radius,
            growth_rate_1_s: v.spectrum.growth_rate,
            frequency_rad_s: v.spectrum.frequency,
            rightmost_root: v.rightmost_root.into(),
            newton_converged: v.newton_converged,
            newton_agrees: v.newton_agrees,
            steps_per_delay: v.steps_per_delay,
            step_s: v.spectrum.step,
        }
    }
}

/// Simulated small-perturbation growth against the linear verdict at one point.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VerificationRecord {
    /// Where the point lies: null for a given point, or its place across W0_max.
    pub role: Option<String>,
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed Ω \[rpm\].
    pub speed_rpm: f64,
    /// Nominal weight on bit W0 \[N\].
    pub wob_N: f64,
    /// The motion measured (the linear critical mode's): `axial` or `torsional`.
    pub channel: Motion,
    /// The linear verdict.
    pub linear: PointRecord,
    /// Stable by the simulation (measured growth < 0); null when not measurable.
    pub simulated_stable: Option<bool>,
    /// Growth rate fitted to the simulated envelope [1/s].
    pub simulated_growth_rate_1_s: Option<f64>,
    /// Angular frequency of the simulated motion [rad/s].
    pub simulated_frequency_rad_s: Option<f64>,
    /// Simulated time \[s\].
    pub duration_s: f64,
    /// Start of the fit window \[s\].
    pub fit_from_s: f64,
    /// |σ_sim − σ*|/|σ*|.
    pub growth_relative_error: Option<f64>,
    /// |ω_sim − ω*|/ω*.
    pub frequency_relative_error: Option<f64>,
    /// growth_relative_error ≤ the tolerance.
    pub growth_matches: bool,
    /// The simulated and linear verdicts agree.
    pub agree: bool,
}

impl VerificationRecord {
    /// The record of `v`, with its `role`.
    pub fn of(v: &crate::sim_verify::Verification, role: Option<&str>) -> Self {
        VerificationRecord {
            role: role.map(str::to_string),
            speed_rad_s: v.rotary_speed,
            speed_rpm: v.rotary_speed * RPM_PER_RAD_S,
            wob_N: v.wob,
            channel: v.channel,
            linear: (&v.linear).into(),
            simulated_stable: v.simulated_stable,
            simulated_growth_rate_1_s: v.measured_growth,
            simulated_frequency_rad_s: v.measured_frequency,
            duration_s: v.duration,
            fit_from_s: v.fit_from,
            growth_relative_error: v.growth_error,
            frequency_relative_error: v.frequency_error,
            growth_matches: v.growth_matches,
            agree: v.agree,
        }
    }
}

/// W0_max at one speed and the verdicts on both sides of it (`verify --across-boundary`).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundaryCheckRecord {
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// W0_max there \[N\].
    pub wob_max_N: f64,
    /// Wearflat load W_f \[N\].
    pub wearflat_force_N: f64,
    /// Both sides agree with the linear verdict.
    pub agree: bool,
}

/// The result of `drillstab verify`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VerifyResult {
    /// Relative tolerance on the growth rate.
    pub growth_tolerance: f64,
    /// With `--across-boundary`: one per speed.
    pub boundaries: Vec<BoundaryCheckRecord>,
    /// Every point simulated.
    pub points: Vec<VerificationRecord>,
    /// Every verdict agrees.
    pub all_agree: bool,
    /// Every growth rate matches within the tolerance.
    pub all_growth_match: bool,
}

/// One polyline of the chart's stability boundary.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Polyline {
    /// Rotary speeds of its points [rad/s].
    pub speed_rad_s: Vec<f64>,
    /// WOB of its points \[N\].
    pub wob_N: Vec<f64>,
}

/// A row of `boundary.csv`.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundaryRow {
    /// Index of the polyline.
    pub polyline: usize,
    /// Rotary speed [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed \[rpm\].
    pub speed_rpm: f64,
    /// WOB \[N\] (interpolated between SDM nodes).
    pub wob_N: f64,
}

/// A point of the exact route's W0_max(Ω): a row of `boundary_exact.csv`.
#[derive(Debug, Clone, Copy, Default, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExactBoundaryRow {
    /// Rotary speed [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed \[rpm\].
    pub speed_rpm: f64,
    /// W0_max \[N\].
    pub wob_max_N: f64,
}

impl ExactBoundaryRow {
    /// The rows of points (Ω [rad/s], W0_max \[N\]).
    pub fn list(points: &[(f64, f64)]) -> Vec<Self> {
        points
            .iter()
            .map(|&(s, w)| ExactBoundaryRow {
                speed_rad_s: s,
                speed_rpm: s * RPM_PER_RAD_S,
                wob_max_N: w,
            })
            .collect()
    }
}

/// The result of `drillstab chart` (and its `boundary.json`).
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ChartResult {
    /// Rotary-speed range [rad/s].
    pub speed_range_rad_s: [f64; 2],
    /// WOB range \[N\].
    pub wob_range_N: [f64; 2],
    /// Cells per axis of the coarse grid.
    pub coarse_cells: u32,
    /// Refinement levels: the finest grid has coarse_cells·2^levels cells per axis, and
    /// the SDM boundary is located to one finest cell.
    pub levels: u32,
    /// Nodes of the finest grid per axis.
    pub finest_nodes_per_axis: u32,
    /// Nodes evaluated in all (this run and any resumed one).
    pub nodes: usize,
    /// Nodes evaluated in this run.
    pub evaluated_now: usize,
    /// Wearflat load W_f \[N\]: below it the bit does not cut.
    pub wearflat_force_N: f64,
    /// The SDM boundary traced through the nodes (finite-mode model).
    pub boundary: Vec<Polyline>,
    /// Exact route: W0_max(Ω) of the continuous string at the finest speed resolution;
    /// null on the modal route.
    pub exact_boundary: Option<Vec<ExactBoundaryRow>>,
}

impl ChartResult {
    /// The record of `chart` (with the exact route's points, if any).
    pub fn of(
        chart: &crate::analysis::chart::Chart,
        wearflat: f64,
        exact: Option<&[(f64, f64)]>,
    ) -> Self {
        let spec = &chart.spec;
        ChartResult {
            speed_range_rad_s: [spec.speed.0, spec.speed.1],
            wob_range_N: [spec.wob.0, spec.wob.1],
            coarse_cells: spec.coarse_cells,
            levels: spec.levels,
            finest_nodes_per_axis: spec.finest_cells() + 1,
            nodes: chart.nodes.len(),
            evaluated_now: chart.evaluations,
            wearflat_force_N: wearflat,
            boundary: chart
                .boundary
                .iter()
                .map(|l| Polyline {
                    speed_rad_s: l.iter().map(|p| p.0).collect(),
                    wob_N: l.iter().map(|p| p.1).collect(),
                })
                .collect(),
            exact_boundary: exact.map(ExactBoundaryRow::list),
        }
    }

    /// The rows of `boundary.csv`.
    pub fn boundary_rows(&self) -> Vec<BoundaryRow> {
        self.boundary
            .iter()
            .enumerate()
            .flat_map(|(k, l)| {
                l.speed_rad_s
                    .iter()
                    .zip(&l.wob_N)
                    .map(move |(&s, &w)| BoundaryRow {
                        polyline: k,
                        speed_rad_s: s,
                        speed_rpm: s * RPM_PER_RAD_S,
                        wob_N: w,
                    })
            })
            .collect()
    }
}

/// The result of `drillstab paper`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PaperResult {
    /// The report's findings, computed from the data.
    pub findings: Vec<String>,
    /// Every file written.
    pub files: Vec<String>,
    /// The baseline threshold speed.
    pub threshold: ThresholdRecord,
    /// The nonlinear section: the class map and the hysteresis sweep.
    pub nonlinear: PaperNonlinearRecord,
}

/// The numbers of the paper's nonlinear section (docs/model.md#nonlinear-maps).
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PaperNonlinearRecord {
    /// Points per class of the map.
    pub classes: ClassCounts,
    /// The map is coarse (`paper --quick`): too few points to locate a bistable band.
    pub coarse: bool,
    /// The bistable points of the map: linearly stable, the small kick decays, the large
    /// disturbance ends on another attractor.
    pub bistable: Vec<OperatingPoint>,
    /// The points away from the linear boundary (|W0 − W0_max| ≥ 25 % of W0_max) whose
    /// class is not the linear verdict's (`unstable` where linearly unstable, `stable` or
    /// `bistable` where linearly stable): undecided points, or contradictions.
    pub disagreeing_away: Vec<OperatingPoint>,
    /// The WOB sweep at 2 Ω_th (null: no WOB limit there).
    pub sweep: Option<PaperSweepRecord>,
}

/// The hysteresis sweep of the paper's nonlinear section.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PaperSweepRecord {
    /// The fixed rotary speed [rad/s].
    pub speed_rad_s: f64,
    /// The fixed rotary speed \[rpm\].
    pub speed_rpm: f64,
    /// W0_max at that speed \[N\].
    pub wob_max_N: f64,
    /// The lowest WOB down to which the sweep down stays off the steady state, starting on
    /// a recurrent attractor at the top (every run from the top down to here neither
    /// identified as steady nor steady over its last segment) \[N\]; null: its first run
    /// does not end on a recurrent attractor.
    pub cycle_down_to_N: Option<f64>,
    /// The lowest linearly stable WOB of the sweep where the sweep up ends steady and the
    /// sweep down on a recurrent attractor: bistable from here up to W0_max \[N\]; null:
    /// no such WOB.
    pub bistable_from_N: Option<f64>,
    /// The points where the two directions end on different attractors.
    pub differing: Vec<OperatingPoint>,
}

/// One point of a steady-ROP curve: a row of `rop_vs_speed.csv` / `rop_vs_wob.csv`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RopRecord {
    /// What the curve sweeps: `speed` (ROP vs speed at the fixed `wob_N`) or `wob` (ROP vs
    /// WOB at the fixed `speed_rad_s`).
    pub swept: String,
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed Ω \[rpm\].
    pub speed_rpm: f64,
    /// Nominal weight on bit W0 \[N\].
    pub wob_N: f64,
    /// Steady rate of penetration V0 [m/s] (0 at or below W_f).
    pub rop_m_s: f64,
    /// Steady rate of penetration V0 [m/h].
    pub rop_m_h: f64,
    /// Steady depth of cut per revolution \[m\].
    pub depth_of_cut_m: f64,
    /// Steady drilling is stable here (W_f < W0 < W0_max(Ω), or no cutting at all).
    pub stable: bool,
    /// The mechanism of the instability where unstable.
    pub mechanism: Option<Mechanism>,
}

impl RopRecord {
    /// The rows of `curves`.
    pub fn rows(curves: &[crate::analysis::rop::RopCurve]) -> Vec<Self> {
        use crate::analysis::rop::RopLevel;
        curves
            .iter()
            .flat_map(|c| {
                let sweep = match c.level {
                    RopLevel::Wob(_) => "speed",
                    RopLevel::Speed(_) => "wob",
                };
                c.points.iter().map(move |p| {
                    let s = &p.steady;
                    RopRecord {
                        swept: sweep.to_string(),
                        speed_rad_s: s.rotary_speed,
                        speed_rpm: s.rotary_speed * RPM_PER_RAD_S,
                        wob_N: s.wob,
                        rop_m_s: s.v0,
                        rop_m_h: s.v0 * 3600.0,
                        depth_of_cut_m: s.depth_of_cut,
                        stable: p.stable,
                        mechanism: p.mechanism,
                    }
                })
            })
            .collect()
    }
}

/// The result of `drillstab rop`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RopResult {
    /// Wearflat load W_f = aσℓ \[N\]: no penetration at or below it.
    pub wearflat_force_N: f64,
    /// The threshold speed (below it no WOB drills stably).
    pub threshold: ThresholdRecord,
    /// ROP vs rotary speed, one curve per WOB level.
    pub vs_speed: Vec<RopRecord>,
    /// ROP vs WOB, one curve per speed level.
    pub vs_wob: Vec<RopRecord>,
}

/// The commands with a `--json` document, in the order of `drillstab --help`.
pub const JSON_COMMANDS: &[&str] = &[
    "dde",
    "params",
    "modes",
    "steady",
    "point",
    "linearize",
    "chart",
    "rop",
    "paper",
    "simulate",
    "verify",
    "wob-limit",
    "threshold",
    "study",
    "map",
    "sweep",
    "response",
    "tune",
];

/// The JSON Schema (draft 2020-12) of the `--json` document of `command`; None for a
/// command without one. `linearize --json` writes a DDE case, the input of `dde`.
pub fn json_schema(command: &str) -> Option<serde_json::Value> {
    use crate::dde::case::DdeCase;
    use schemars::schema_for;
    type Doc<R> = Output<ModelInputs, R>;
    let schema = match command {
        "dde" => schema_for!(Output<DdeInputs, DdeRecord>),
        "params" => schema_for!(Doc<crate::task::DerivedQuantities>),
        "modes" => schema_for!(Doc<ModesResult>),
        "steady" => schema_for!(Doc<SteadyRecord>),
        "point" => schema_for!(Doc<PointRecord>),
        "linearize" => schema_for!(DdeCase),
        "chart" => schema_for!(Doc<ChartResult>),
        "rop" => schema_for!(Doc<RopResult>),
        "paper" => schema_for!(Doc<PaperResult>),
        "simulate" => schema_for!(Doc<SimulationRecord>),
        "verify" => schema_for!(Doc<VerifyResult>),
        "wob-limit" => schema_for!(Doc<WobLimitResult>),
        "threshold" => schema_for!(Doc<ThresholdRecord>),
        "study" => schema_for!(Doc<StudyResult>),
        "map" => schema_for!(Doc<MapResult>),
        "sweep" => schema_for!(Doc<SweepRecord>),
        "response" => schema_for!(Doc<crate::task::ResponseResult>),
        "tune" => schema_for!(Doc<crate::task::TuneResult>),
        _ => return None,
    };
    let mut v = serde_json::to_value(schema).ok()?;
    unescape_descriptions(&mut v);
    if let Some(o) = v.as_object_mut() {
        let title = if command == "linearize" {
            "drillstab DDE case (linearize --json, the input of dde)".to_string()
        } else {
            schema_name(command)
        };
        o.insert("title".into(), title.into());
        if command != "linearize" {
            // the document names its own schema
            if let Some(p) = o.get_mut("properties").and_then(|p| p.get_mut("schema")) {
                p["const"] = schema_name(command).into();
            }
        }
    }
    Some(v)
}

// ---- nonlinear maps and sweeps (crate::nonlinear) ----

/// The end of one run of a map or a sweep.
#[derive(Debug, Clone, Serialize, serde::Deserialize, JsonSchema)]
pub struct RunRecord {
    /// How the run started: `kick` (the steady state with the bit speed kicked by
    /// `perturbation_rad_s`: `drillstab simulate --perturb`), `growing-mode` (at a linearly
    /// unstable point, the steady state displaced along its growing mode by the map's
    /// `kick_fraction`), `stuck-bit` (the bit brought to rest and held: `simulate --start
    /// stuck-bit`), `neighbour` (the end state of the run at `from_speed_rad_s`,
    /// `from_wob_N`: in a map, the `from_run` of the next higher WOB; in a sweep, the
    /// previous point; `simulate --from` that run's end state, which `map --save-states`
    /// writes to `from_state`).
    pub start: crate::nonlinear::StartKind,
    /// The bit-speed kick of a `kick` start [rad/s] (null for the other starts).
    pub perturbation_rad_s: Option<f64>,
    /// Ω of the run a `neighbour` start continued from [rad/s] (null for the other starts).
    pub from_speed_rad_s: Option<f64>,
    /// W0 of the run a `neighbour` start continued from \[N\] (null for the other starts).
    pub from_wob_N: Option<f64>,
    /// Which run of that map point it continued from: `kick` or `large` (null in a sweep
    /// and for the other starts).
    pub from_run: Option<crate::nonlinear::MapRun>,
    /// The file, relative to the map's `--out`, that `drillstab map --save-states` wrote
    /// the state of a `neighbour` start to (`states/<speed index>-<WOB index>-<run>.json`,
    /// 0-based grid indices of the run continued from); null without `--save-states`, in
    /// a sweep, and for the other starts.
    pub from_state: Option<String>,
    /// What the run ended on: `steady`, `recurrent` (a limit cycle or a bounded recurrent
    /// motion: consecutive segments alike), `irregular` (five segments in a row stick or
    /// leave the rock without repeating: a chaotic motion, at a point not linearly
    /// stable; the statistics are over those segments), `departing` (the deviation grew
    /// over three segments, or to three times the kick, from a linearly unstable steady
    /// state; the run stops there); null: not identified within the longest time.
    pub end: Option<crate::sim::AttractorKind>,
    /// The motion over the last segment (`steady`, `stick-slip`, `bit-bounce`,
    /// `stick-slip+bit-bounce`, `oscillation`); `steady` whenever `end` is.
    pub regime: String,
    /// Simulated time \[s\] until the attractor was identified (or the longest time).
    pub time_s: f64,
    /// (max − min)/(2 mean) of the bit speed over the last segment (null when the mean is
    /// zero). This and the fields below are the steady state's own values when `end` is
    /// `steady`: 0, Ω, Ω, 0, 0 and the steady rate of penetration.
    pub stick_slip_severity: Option<f64>,
    /// Smallest bit speed over the last segment [rad/s].
    pub bit_speed_min_rad_s: f64,
    /// Largest bit speed over the last segment [rad/s].
    pub bit_speed_max_rad_s: f64,
    /// Fraction of the last segment with the bit held at rest.
    pub stuck_fraction: f64,
    /// Fraction of the last segment with the bit off bottom.
    pub off_bottom_fraction: f64,
    /// Mean rate of penetration over the last segment [m/h].
    pub mean_rop_m_h: f64,
}

impl RunRecord {
    /// The record of a run: the statistics of its last segment, or, when it ended steady,
    /// those of the steady state it ended on (severity 0, bit speed Ω, neither stuck nor
    /// off bottom, mean ROP V0) — not of the last segment of the decay, which the test may
    /// take while it is still large (three segments each decaying by more than ε_t).
    pub fn of(o: &crate::nonlinear::Outcome) -> Self {
        let s = &o.summary;
        let (omega, v0) = (o.end.rotary_speed, o.end.v0);
        let (regime, severity, bit_speed, stuck, off_bottom, rop) = if o.steady() {
            ("steady", Some(0.0), (omega, omega), 0.0, 0.0, v0)
        } else {
            (
                s.regime.as_str(),
                Some(s.stick_slip_severity).filter(|v| v.is_finite()),
                (s.min_bit_speed, s.max_bit_speed),
                s.stuck_fraction,
                s.off_bottom_fraction,
                s.mean_rop,
            )
        };
        RunRecord {
            start: o.start,
            perturbation_rad_s: o.kick,
            from_speed_rad_s: o.from.map(|f| f.rotary_speed),
            from_wob_N: o.from.map(|f| f.wob),
            from_run: o.from.and_then(|f| f.run),
            from_state: None,
            end: o.attractor,
            regime: regime.to_string(),
            time_s: o.time,
            stick_slip_severity: severity,
            bit_speed_min_rad_s: bit_speed.0,
            bit_speed_max_rad_s: bit_speed.1,
            stuck_fraction: stuck,
            off_bottom_fraction: off_bottom,
            mean_rop_m_h: rop * 3600.0,
        }
    }
}

/// One point of a map: the linear verdict and the two runs (CSV: the runs' fields as
/// `kick_<field>` and `large_<field>` columns).
#[derive(Debug, Clone, Serialize, serde::Deserialize, JsonSchema)]
pub struct MapRow {
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed \[rpm\].
    pub speed_rpm: f64,
    /// Nominal WOB W0 \[N\].
    pub wob_N: f64,
    /// The linear verdict: steady drilling locally stable.
    pub linear_stable: bool,
    /// Growth rate of the rightmost root of the linearisation \[1/s\].
    pub growth_rate_1_s: f64,
    /// The loop the rightmost root comes from, when unstable (`bit-bounce`, `stick-slip`).
    pub mechanism: Option<Mechanism>,
    /// `stable` (linearly stable, both runs end steady), `bistable` (linearly stable, the
    /// small kick ends steady and the large disturbance on another attractor), `unstable`
    /// (linearly unstable, the small kick leaves the steady state), `undecided` (a run not
    /// identified, or a simulation contradicting the linear verdict).
    pub class: crate::nonlinear::Class,
    /// Run (a): the steady state with a small kick.
    pub kick: RunRecord,
    /// Run (b): the large disturbance.
    pub large: RunRecord,
}

impl MapRow {
    /// The row of a map point.
    pub fn of(n: &crate::nonlinear::MapNode) -> Self {
        MapRow {
            speed_rad_s: n.rotary_speed,
            speed_rpm: n.rotary_speed * RPM_PER_RAD_S,
            wob_N: n.wob,
            linear_stable: n.linear.stable,
            growth_rate_1_s: n.linear.growth_rate,
            mechanism: n.linear.mechanism,
            class: n.class,
            kick: RunRecord::of(&n.small),
            large: RunRecord::of(&n.large),
        }
    }
}

/// How many points of a map are in each class.
#[derive(Debug, Clone, Default, Serialize, JsonSchema)]
pub struct ClassCounts {
    /// Points of class `stable`.
    pub stable: usize,
    /// Points of class `bistable`.
    pub bistable: usize,
    /// Points of class `unstable`.
    pub unstable: usize,
    /// Points of class `undecided`.
    pub undecided: usize,
}

impl ClassCounts {
    /// The counts of `rows`.
    pub fn of(rows: &[MapRow]) -> Self {
        use crate::nonlinear::Class;
        let count = |c: Class| rows.iter().filter(|r| r.class == c).count();
        ClassCounts {
            stable: count(Class::Stable),
            bistable: count(Class::Bistable),
            unstable: count(Class::Unstable),
            undecided: count(Class::Undecided),
        }
    }
}

/// The result of `drillstab map`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct MapResult {
    /// Rotary speeds of the grid [rad/s] (ascending).
    pub speeds_rad_s: Vec<f64>,
    /// WOBs of the grid \[N\] (ascending).
    pub wobs_N: Vec<f64>,
    /// The longest run \[s\].
    pub max_time_s: f64,
    /// κ, the small kick as a fraction of the rotary speed (the bit speed kicked by κΩ, or
    /// a linearly unstable point's growing mode started at that relative size).
    pub kick_fraction: f64,
    /// Steps per shortest period of the integration.
    pub points_per_period: f64,
    /// Points per class.
    pub classes: ClassCounts,
    /// The linear boundary W0_max(Ω) at the grid speeds \[N\] (null where none is found
    /// below the ceiling), exact to about 1e-7 relative on the exact route.
    pub wob_max_N: Vec<Option<f64>>,
    /// The points, speed by speed, each in ascending WOB.
    pub points: Vec<MapRow>,
}

impl MapResult {
    /// One speed Ω [rad/s] of a map over `wobs` \[N\], the unit of its work: W0_max there
    /// (None: not found below the ceiling) and the points of [`crate::nonlinear::map_speed`]
    /// as rows in ascending WOB (a W0_max search fails as [`SimError::Model`]).
    ///
    /// [`SimError::Model`]: crate::sim::SimError::Model
    pub fn column(
        model: &DrillingModel,
        rotary_speed: f64,
        wobs: &[f64],
        options: &crate::nonlinear::NonlinearOptions,
    ) -> Result<(Option<f64>, Vec<MapRow>), crate::sim::SimError> {
        let (limit, nodes) = Self::column_nodes(model, rotary_speed, wobs, options)?;
        Ok((limit, nodes.iter().map(MapRow::of).collect()))
    }

    /// [`MapResult::column`] with the points as computed (their runs' end states kept: the
    /// CLI's `map --save-states`).
    pub fn column_nodes(
        model: &DrillingModel,
        rotary_speed: f64,
        wobs: &[f64],
        options: &crate::nonlinear::NonlinearOptions,
    ) -> Result<(Option<f64>, Vec<crate::nonlinear::MapNode>), crate::sim::SimError> {
        let options_limit = crate::analysis::wob_limit::WobLimitOptions::default();
        let limit =
            crate::analysis::wob_limit::wob_limit_with(model, rotary_speed, &options_limit)?;
        let nodes = crate::nonlinear::map_speed(model, rotary_speed, wobs, options)?;
        Ok((limit.wob(), nodes))
    }

    /// The result of a map over `speeds` x `wobs` \[rad/s\], \[N\] run with `options`,
    /// from its columns, one per speed in the order of `speeds`: W0_max there \[N\] and
    /// its points in ascending WOB (the CLI's map.json and Python's `Model.map`).
    #[allow(non_snake_case)]
    pub fn new(
        speeds_rad_s: Vec<f64>,
        wobs_N: Vec<f64>,
        options: &crate::nonlinear::NonlinearOptions,
        columns: impl IntoIterator<Item = (Option<f64>, Vec<MapRow>)>,
    ) -> Self {
        let (wob_max_N, rows): (Vec<Option<f64>>, Vec<Vec<MapRow>>) = columns.into_iter().unzip();
        let points: Vec<MapRow> = rows.into_iter().flatten().collect();
        MapResult {
            speeds_rad_s,
            wobs_N,
            max_time_s: options.max_time,
            kick_fraction: options.kick,
            points_per_period: options.sim.points_per_period,
            classes: ClassCounts::of(&points),
            wob_max_N,
            points,
        }
    }
}

/// One run of a sweep.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SweepRow {
    /// `up` or `down`.
    pub direction: crate::nonlinear::Direction,
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed \[rpm\].
    pub speed_rpm: f64,
    /// Nominal WOB W0 \[N\].
    pub wob_N: f64,
    /// The linear verdict: steady drilling locally stable.
    pub linear_stable: bool,
    /// Growth rate of the rightmost root of the linearisation \[1/s\].
    pub growth_rate_1_s: f64,
    /// What the run ended on.
    pub run: RunRecord,
}

impl SweepRow {
    /// The row of a sweep point.
    pub fn of(p: &crate::nonlinear::SweepPoint) -> Self {
        SweepRow {
            direction: p.direction,
            speed_rad_s: p.rotary_speed,
            speed_rpm: p.rotary_speed * RPM_PER_RAD_S,
            wob_N: p.wob,
            linear_stable: p.linear.stable,
            growth_rate_1_s: p.linear.growth_rate,
            run: RunRecord::of(&p.outcome),
        }
    }
}

/// An operating point.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
pub struct OperatingPoint {
    /// Rotary speed Ω [rad/s].
    pub speed_rad_s: f64,
    /// Rotary speed \[rpm\].
    pub speed_rpm: f64,
    /// Nominal WOB W0 \[N\].
    pub wob_N: f64,
}

impl OperatingPoint {
    /// (Ω [rad/s], W0 \[N\]).
    pub fn of((speed, wob): (f64, f64)) -> Self {
        OperatingPoint {
            speed_rad_s: speed,
            speed_rpm: speed * RPM_PER_RAD_S,
            wob_N: wob,
        }
    }
}

/// The result of `drillstab sweep`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SweepRecord {
    /// The swept quantity: `wob` (at fixed speed) or `speed` (at fixed WOB).
    pub swept: String,
    /// The fixed rotary speed [rad/s] (a WOB sweep) or null.
    pub speed_rad_s: Option<f64>,
    /// The fixed WOB \[N\] (a speed sweep) or null.
    pub wob_N: Option<f64>,
    /// The longest run \[s\].
    pub max_time_s: f64,
    /// The points where the two directions end on different attractors: the motion depends
    /// on the path there (hysteresis).
    pub differing: Vec<OperatingPoint>,
    /// Where the linear verdict changes: the midpoints of the steps of the sweep where it
    /// does.
    pub linear_changes: Vec<OperatingPoint>,
    /// A WOB sweep: the linear boundary W0_max at its speed \[N\] (exact to about 1e-7
    /// relative on the exact route; null when none is found, and for a speed sweep).
    pub wob_max_N: Option<f64>,
    /// The runs: up in ascending value, then down in descending value.
    pub runs: Vec<SweepRow>,
}

impl SweepRecord {
    /// The record of a sweep.
    pub fn of(r: &crate::nonlinear::SweepResult, max_time: f64, wob_max: Option<f64>) -> Self {
        use crate::nonlinear::SweepAxis;
        let (swept, speed, wob) = match r.axis {
            SweepAxis::Wob { rotary_speed } => ("wob", Some(rotary_speed), None),
            SweepAxis::Speed { wob } => ("speed", None, Some(wob)),
        };
        let at = |v: f64| OperatingPoint::of(r.axis.point(v));
        let linear_changes =
            r.up.windows(2)
                .filter(|p| p[0].linear.stable != p[1].linear.stable)
                .map(|p| at(0.5 * (p[0].value + p[1].value)))
                .collect();
        SweepRecord {
            swept: swept.to_string(),
            speed_rad_s: speed,
            wob_N: wob,
            max_time_s: max_time,
            differing: r.differing().into_iter().map(at).collect(),
            wob_max_N: wob_max,
            linear_changes,
            runs: r
                .up
                .iter()
                .chain(r.down.iter().rev())
                .map(SweepRow::of)
                .collect(),
        }
    }
}

/// Descriptions come from doc comments, where rustdoc needs units in brackets escaped
/// (`\[N\]`); the schema shows them as written for a reader (`[N]`).
fn unescape_descriptions(v: &mut serde_json::Value) {
    use serde_json::Value;
    match v {
        Value::Object(o) => {
            for (k, x) in o.iter_mut() {
                match x {
                    Value::String(s) if k == "description" => {
                        *s = s.replace("\\[", "[").replace("\\]", "]");
                    }
                    _ => unescape_descriptions(x),
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(unescape_descriptions),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Noise is removed at every depth of the document and integers are untouched.
    #[test]
    fn to_json_cleans_numbers_everywhere() {
        let v = serde_json::json!({"a": 59.99999999999999, "b": [-0.0, 1.0e-300], "n": 7,
                                   "c": {"d": 170570.0372479051}});
        let text = to_json(&v).unwrap();
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back["a"], 60.0);
        assert_eq!(back["b"][0].as_f64().unwrap().to_bits(), 0.0f64.to_bits());
        assert_eq!(back["b"][1], 1.0e-300);
        assert_eq!(back["n"], 7);
        assert_eq!(back["c"]["d"], 170570.0372);
        assert!(!text.contains("-0.0"));
    }

    /// CSV header = the JSON keys; None is an empty cell.
    #[test]
    fn csv_has_the_json_keys() {
        let t = ThresholdRecord::from(None);
        let csv = to_csv(&[t]).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(header.starts_with("found,speed_rad_s,speed_rpm,mechanism"));
        assert!(csv.lines().nth(1).unwrap().starts_with("false,,,"));
    }
}
