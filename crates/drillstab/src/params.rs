//! Model parameters: plain SI structs, read from TOML or JSON files with units.
//!
//! The file layout is the one of [`DEFAULT_TOML`] (the REC set of docs/parameters.md#the-default-set-rec), which is also
//! the commented template that `drillstab params` prints. TOML and JSON files have the same
//! structure. Every quantity is either a plain number in SI units or a string with a unit
//! (`"5 in"`, `"60 MPa"`, see [`crate::units`]).
//!
//! There is one parsing and validation path: a file (TOML or JSON), an override
//! ([`Params::with_override`]) and a serialized [`Params`] all go through the same value tree
//! and the same checks. Errors always name the key path, the offending value and what is
//! accepted.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::sync::OnceLock;

use thiserror::Error;

use crate::units::{format_units, parse_quantity, Dimension};

/// The embedded default parameter file: the REC set of docs/parameters.md#the-default-set-rec, fully commented.
pub const DEFAULT_TOML: &str = include_str!("default_params.toml");

/// The largest accepted number of axial or torsional trial functions.
pub const MAX_MODES: usize = 200;

// ------------------------------------------------------------------------------------------
// The parameter structs (SI units throughout).
// ------------------------------------------------------------------------------------------

/// All model and analysis parameters, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    pub string: DrillString,
    pub bit: Bit,
    pub rock: Rock,
    pub friction: Friction,
    pub damping: Damping,
    pub model: ModelOptions,
    pub analysis: Analysis,
}

/// The drill string: piecewise-constant sections.
#[derive(Debug, Clone, PartialEq)]
pub struct DrillString {
    /// From the top (x = 0, the rig) down to the bit. Section 1 is the drill pipe, the last one
    /// the BHA (docs/model.md#conventions-and-notation).
    pub sections: Vec<Section>,
    /// Gravitational acceleration g [m/s²] (optional key, default 9.81).
    pub gravity: f64,
}

/// One uniform section of the string.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    pub name: String,
    /// \[m\]
    pub length: f64,
    /// \[m\]
    pub outer_diameter: f64,
    /// \[m\]; 0 = solid section.
    pub inner_diameter: f64,
    /// E \[Pa\]
    pub youngs_modulus: f64,
    /// G \[Pa\]
    pub shear_modulus: f64,
    /// ρ [kg/m³]
    pub density: f64,
}

/// The bit.
#[derive(Debug, Clone, PartialEq)]
pub struct Bit {
    /// a \[m\]
    pub radius: f64,
    /// N
    pub blades: u32,
}

/// Rock and bit–rock interaction constants (docs/model.md#bit-rock-law).
#[derive(Debug, Clone, PartialEq)]
pub struct Rock {
    /// ε \[Pa\]
    pub intrinsic_specific_energy: f64,
    /// ζ [-]
    pub cutting_force_ratio: f64,
    /// σ \[Pa\]
    pub contact_strength: f64,
    /// ℓ \[m\], the total over all blades.
    pub wearflat_length: f64,
    /// γ [-]
    pub bit_constant: f64,
}

/// The velocity-weakening law μ(ω) (docs/model.md#velocity-weakening-friction).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrictionLaw {
    /// μ_c + (μ_s − μ_c) exp(−γ_v |ω|)
    Exponential,
    /// μ_c + (μ_s − μ_c) exp(−(ω/ω_s)²)
    Gaussian,
    /// μ_c
    Constant,
}

/// Which normal force the wearflat friction acts on (docs/model.md#velocity-weakening-friction).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrictionActsOn {
    /// T_f = ½ a γ μ W_f (Richard / Detournay; the default).
    Wearflat,
    /// T_f = ½ a γ μ W (total weight on bit).
    TotalWob,
}

/// Wearflat friction.
#[derive(Debug, Clone, PartialEq)]
pub struct Friction {
    pub law: FrictionLaw,
    /// μ_s [-] (key `static`)
    pub static_coefficient: f64,
    /// μ_c [-] (key `kinetic`)
    pub kinetic_coefficient: f64,
    /// Key `decay`. Exponential: γ_v [s/rad]; Gaussian: ω_s [rad/s]; Constant: ignored (0 when
    /// omitted).
    pub decay: f64,
    pub acts_on: FrictionActsOn,
}

/// Structural damping (docs/model.md#modelling-choices-and-limits).
#[derive(Debug, Clone, PartialEq)]
pub enum Damping {
    /// Constant modal damping ratios and a rigid-body drag [N·s/m].
    Modal {
        axial_ratio: f64,
        torsional_ratio: f64,
        rigid_body_drag: f64,
    },
    /// c_a = α_a ρA, c_t = α_t ρJ; rates in 1/s.
    MassProportional {
        axial_rate: f64,
        torsional_rate: f64,
    },
    /// Rayleigh damping with a field equation: mass-proportional rates α [1/s] on the
    /// absolute velocity plus stiffness-proportional (Kelvin–Voigt) rates β \[s\], i.e.
    /// ρA u_tt + α ρA u_t − ((1 + β ∂_t) EA u_x)_x = 0 (β alone: stiffness-proportional).
    Rayleigh {
        axial_mass_rate: f64,
        torsional_mass_rate: f64,
        axial_stiffness_rate: f64,
        torsional_stiffness_rate: f64,
    },
}

/// The damping of a field equation ρA u_tt + α ρA u_t − ((1 + β∂_t) EA u_x)_x = 0 for
/// one family (axial or torsional).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldDamping {
    /// α [1/s], on the absolute velocity
    pub mass_rate: f64,
    /// β \[s\], Kelvin–Voigt
    pub stiffness_rate: f64,
}

impl Damping {
    /// (axial, torsional) field-equation damping, None for modal-ratio damping (which has
    /// no field equation).
    pub fn field(&self) -> Option<(FieldDamping, FieldDamping)> {
        let fd = |mass_rate, stiffness_rate| FieldDamping {
            mass_rate,
            stiffness_rate,
        };
        match *self {
            Damping::Modal { .. } => None,
            Damping::MassProportional {
                axial_rate,
                torsional_rate,
            } => Some((fd(axial_rate, 0.0), fd(torsional_rate, 0.0))),
            Damping::Rayleigh {
                axial_mass_rate,
                torsional_mass_rate,
                axial_stiffness_rate,
                torsional_stiffness_rate,
            } => Some((
                fd(axial_mass_rate, axial_stiffness_rate),
                fd(torsional_mass_rate, torsional_stiffness_rate),
            )),
        }
    }
}

/// A number of trial functions: fixed, or chosen from the frequency band of the answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeCount {
    /// Every mode below the band where the bit loops can matter, plus one
    /// residual-flexibility coordinate (see `structure`).
    Auto,
    /// Exactly this many modes, no residual coordinate (the plain Galerkin truncation).
    Fixed(usize),
}

impl ModeCount {
    /// The fixed count, None for auto.
    pub fn fixed(self) -> Option<usize> {
        match self {
            ModeCount::Auto => None,
            ModeCount::Fixed(n) => Some(n),
        }
    }
}

impl std::fmt::Display for ModeCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModeCount::Auto => f.write_str("auto"),
            ModeCount::Fixed(n) => write!(f, "{n}"),
        }
    }
}

/// How the stability boundary (W0_max, threshold, rightmost roots) is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Route {
    /// The scalar characteristic function of the bit loop with the bit receptances of the
    /// continuous string (no mode count).
    Exact,
    /// The same function with the receptances of the finite-mode (Galerkin) model.
    Modal,
}

impl Route {
    pub const CHOICES: &'static [(&'static str, Route)] =
        &[("exact", Route::Exact), ("modal", Route::Modal)];
    /// The name used in files and on the command line.
    pub fn as_str(self) -> &'static str {
        name_of(Self::CHOICES, self)
    }
}

/// Top boundary condition (docs/model.md#top-boundary-conditions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TopBoundary {
    /// Constant hook load, free top (the seed's model).
    Hook,
    /// Top moves at constant velocity (previous literature).
    ConstantVelocity,
    /// 2-DOF lumped limit (docs/model.md#top-boundary-conditions).
    Lumped,
}

/// Model switches and truncation.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOptions {
    pub top: TopBoundary,
    /// n_a, "auto" or 0..=200
    pub axial_modes: ModeCount,
    /// n_t, "auto" or 1..=200
    pub torsional_modes: ModeCount,
    pub state_dependent_delay: bool,
    pub velocity_weakening: bool,
    pub regenerative: bool,
}

/// Order of the semi-discretization (docs/model.md#the-modal-route-and-semi-discretization).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SdmOrder {
    First,
    ZerothUpdated,
    ZerothOriginal,
}

/// Numerical analysis settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    pub sdm_order: SdmOrder,
    /// k = steps per nominal delay; None = "auto" (docs/model.md#the-modal-route-and-semi-discretization).
    pub steps_per_delay: Option<usize>,
    /// The route of the stability boundary.
    pub route: Route,
}

// ------------------------------------------------------------------------------------------
// Names of the enum values in files.
// ------------------------------------------------------------------------------------------

impl FrictionLaw {
    const CHOICES: &'static [(&'static str, FrictionLaw)] = &[
        ("exponential", FrictionLaw::Exponential),
        ("gaussian", FrictionLaw::Gaussian),
        ("constant", FrictionLaw::Constant),
    ];
    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        name_of(Self::CHOICES, self)
    }
}

impl FrictionActsOn {
    const CHOICES: &'static [(&'static str, FrictionActsOn)] = &[
        ("wearflat", FrictionActsOn::Wearflat),
        ("total-wob", FrictionActsOn::TotalWob),
    ];
    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        name_of(Self::CHOICES, self)
    }
}

impl TopBoundary {
    const CHOICES: &'static [(&'static str, TopBoundary)] = &[
        ("hook", TopBoundary::Hook),
        ("constant-velocity", TopBoundary::ConstantVelocity),
        ("lumped", TopBoundary::Lumped),
    ];
    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        name_of(Self::CHOICES, self)
    }
}

impl SdmOrder {
    const CHOICES: &'static [(&'static str, SdmOrder)] = &[
        ("first", SdmOrder::First),
        ("zeroth", SdmOrder::ZerothUpdated),
        ("zeroth-updated", SdmOrder::ZerothUpdated),
        ("zeroth-original", SdmOrder::ZerothOriginal),
    ];
    /// The name used in files (`zeroth-updated` rather than its alias `zeroth`).
    pub fn as_str(self) -> &'static str {
        match self {
            SdmOrder::First => "first",
            SdmOrder::ZerothUpdated => "zeroth-updated",
            SdmOrder::ZerothOriginal => "zeroth-original",
        }
    }
}

impl Damping {
    /// The name used in files: "modal" or "mass-proportional".
    pub fn model_name(&self) -> &'static str {
        match self {
            Damping::Modal { .. } => "modal",
            Damping::MassProportional { .. } => "mass-proportional",
            Damping::Rayleigh { .. } => "rayleigh",
        }
    }
}

fn name_of<T: PartialEq + Copy>(choices: &[(&'static str, T)], v: T) -> &'static str {
    choices
        .iter()
        .find(|(_, c)| *c == v)
        .map(|(n, _)| *n)
        .unwrap_or("?")
}

macro_rules! display_as_str {
    ($($t:ty),*) => {$(
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }
    )*};
}
display_as_str!(FrictionLaw, FrictionActsOn, TopBoundary, SdmOrder);

// ------------------------------------------------------------------------------------------
// Derived quantities.
// ------------------------------------------------------------------------------------------

impl Section {
    /// Cross-section area A = π/4 (OD² − ID²) \[m²\].
    pub fn area(&self) -> f64 {
        std::f64::consts::FRAC_PI_4 * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2))
    }

    /// Polar second moment of area J = π/32 (OD⁴ − ID⁴) \[m⁴\].
    pub fn polar_moment(&self) -> f64 {
        std::f64::consts::PI / 32.0 * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4))
    }

    /// Mass ρ A L \[kg\].
    pub fn mass(&self) -> f64 {
        self.density * self.area() * self.length
    }

    /// Poisson ratio ν = E/(2G) − 1 implied by E and G.
    pub fn poisson_ratio(&self) -> f64 {
        self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0
    }
}

impl DrillString {
    /// Total length L \[m\].
    pub fn total_length(&self) -> f64 {
        self.sections.iter().map(|s| s.length).sum()
    }

    /// Total mass m \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.sections.iter().map(Section::mass).sum()
    }
}

impl Bit {
    /// 2a \[m\]
    pub fn diameter(&self) -> f64 {
        2.0 * self.radius
    }
}

impl Friction {
    /// μ(ω) for the bit speed magnitude ω = |ω_b| [rad/s] (docs/model.md#velocity-weakening-friction).
    pub fn coefficient(&self, omega: f64) -> f64 {
        let w = omega.abs();
        let dmu = self.static_coefficient - self.kinetic_coefficient;
        match self.law {
            FrictionLaw::Exponential => self.kinetic_coefficient + dmu * (-self.decay * w).exp(),
            FrictionLaw::Gaussian => {
                self.kinetic_coefficient + dmu * (-(w / self.decay).powi(2)).exp()
            }
            FrictionLaw::Constant => self.kinetic_coefficient,
        }
    }

    /// dμ/dω at ω > 0 [s/rad] (docs/model.md#velocity-weakening-friction); negative under velocity weakening.
    pub fn slope(&self, omega: f64) -> f64 {
        let dmu = self.static_coefficient - self.kinetic_coefficient;
        match self.law {
            FrictionLaw::Exponential => -self.decay * dmu * (-self.decay * omega).exp(),
            FrictionLaw::Gaussian => {
                let x = omega / self.decay;
                -2.0 * x / self.decay * dmu * (-x * x).exp()
            }
            FrictionLaw::Constant => 0.0,
        }
    }
}

// ------------------------------------------------------------------------------------------
// Errors.
// ------------------------------------------------------------------------------------------

/// A parameter file or override that cannot be used. The message always names the key path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    #[error("TOML syntax error at line {line}, column {column}: {message}")]
    TomlSyntax {
        line: usize,
        column: usize,
        message: String,
    },
    #[error("JSON syntax error at line {line}, column {column}: {message}")]
    JsonSyntax {
        line: usize,
        column: usize,
        message: String,
    },
    #[error("cannot read parameter file \"{path}\": {message}")]
    Io { path: String, message: String },
    #[error("parameter file \"{path}\": unknown file type; accepted extensions: .toml, .json")]
    UnknownFormat { path: String },
    #[error("{path}: {source}")]
    InFile {
        path: String,
        source: Box<ParamError>,
    },
    #[error("unknown key \"{key}\"; accepted keys {place}: {accepted}")]
    UnknownKey {
        key: String,
        place: String,
        accepted: String,
    },
    #[error("missing key \"{key}\" ({what})")]
    MissingKey { key: String, what: String },
    #[error("{key} = {value}: {reason}")]
    InvalidValue {
        key: String,
        value: String,
        reason: String,
    },
    #[error("{key}: {reason}")]
    Invalid { key: String, reason: String },
}

type Result<T> = std::result::Result<T, ParamError>;

/// Parameters and the warnings found while validating them.
type Parsed = (Params, Vec<String>);

// ------------------------------------------------------------------------------------------
// The raw value tree shared by TOML, JSON and overrides.
// ------------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Raw {
    Str(String),
    Int(i64),
    Float(f64),
    Bool(bool),
    Array(Vec<Raw>),
    Table(BTreeMap<String, Raw>),
    /// Untyped text from the command line: read as whatever the key expects.
    Loose(String),
    /// A value of a type never accepted (TOML date-time, JSON null).
    Other(&'static str),
}

impl Raw {
    fn from_toml(v: toml::Value) -> Raw {
        match v {
            toml::Value::String(s) => Raw::Str(s),
            toml::Value::Integer(i) => Raw::Int(i),
            toml::Value::Float(f) => Raw::Float(f),
            toml::Value::Boolean(b) => Raw::Bool(b),
            toml::Value::Datetime(_) => Raw::Other("a date-time"),
            toml::Value::Array(a) => Raw::Array(a.into_iter().map(Raw::from_toml).collect()),
            toml::Value::Table(t) => {
                Raw::Table(t.into_iter().map(|(k, v)| (k, Raw::from_toml(v))).collect())
            }
        }
    }

    fn from_json(v: serde_json::Value) -> Raw {
        use serde_json::Value as J;
        match v {
            J::Null => Raw::Other("null"),
            J::Bool(b) => Raw::Bool(b),
            J::Number(n) => match n.as_i64() {
                Some(i) => Raw::Int(i),
                None => Raw::Float(n.as_f64().unwrap_or(f64::NAN)),
            },
            J::String(s) => Raw::Str(s),
            J::Array(a) => Raw::Array(a.into_iter().map(Raw::from_json).collect()),
            J::Object(o) => {
                Raw::Table(o.into_iter().map(|(k, v)| (k, Raw::from_json(v))).collect())
            }
        }
    }

    fn to_toml(&self) -> toml::Value {
        match self {
            Raw::Str(s) | Raw::Loose(s) => toml::Value::String(s.clone()),
            Raw::Int(i) => toml::Value::Integer(*i),
            Raw::Float(f) => toml::Value::Float(*f),
            Raw::Bool(b) => toml::Value::Boolean(*b),
            Raw::Array(a) => toml::Value::Array(a.iter().map(Raw::to_toml).collect()),
            Raw::Table(t) => {
                toml::Value::Table(t.iter().map(|(k, v)| (k.clone(), v.to_toml())).collect())
            }
            Raw::Other(s) => toml::Value::String((*s).to_string()),
        }
    }

    fn to_json(&self) -> serde_json::Value {
        use serde_json::Value as J;
        match self {
            Raw::Str(s) | Raw::Loose(s) => J::String(s.clone()),
            Raw::Int(i) => J::from(*i),
            Raw::Float(f) => serde_json::Number::from_f64(*f).map_or(J::Null, J::Number),
            Raw::Bool(b) => J::Bool(*b),
            Raw::Array(a) => J::Array(a.iter().map(Raw::to_json).collect()),
            Raw::Table(t) => J::Object(t.iter().map(|(k, v)| (k.clone(), v.to_json())).collect()),
            Raw::Other(_) => J::Null,
        }
    }

    /// How the value is shown in messages.
    fn show(&self) -> String {
        match self {
            Raw::Str(s) | Raw::Loose(s) => format!("{s:?}"),
            Raw::Int(i) => i.to_string(),
            Raw::Float(f) => format!("{f:?}"),
            Raw::Bool(b) => b.to_string(),
            Raw::Array(_) => "an array".to_string(),
            Raw::Table(_) => "a table".to_string(),
            Raw::Other(s) => (*s).to_string(),
        }
    }
}

fn invalid(key: &str, raw: &Raw, reason: impl Into<String>) -> ParamError {
    ParamError::InvalidValue {
        key: key.to_string(),
        value: raw.show(),
        reason: reason.into(),
    }
}

/// A constraint on a parsed quantity.
#[derive(Clone, Copy, PartialEq)]
enum Cond {
    Positive,
    NonNegative,
}

fn units_hint(dim: Dimension) -> String {
    if dim == Dimension::Dimensionless {
        "a plain number".to_string()
    } else {
        format!("accepted units: {}", format_units(dim))
    }
}

fn cond_phrase(cond: Cond, dim: Dimension) -> String {
    let adj = match cond {
        Cond::Positive => "positive",
        Cond::NonNegative => "non-negative",
    };
    if dim == Dimension::Dimensionless {
        format!("must be a {adj} number")
    } else {
        format!("must be a {adj} {}; {}", dim.name(), units_hint(dim))
    }
}

fn quantity(key: &str, raw: &Raw, dim: Dimension, cond: Cond) -> Result<f64> {
    let v = match raw {
        Raw::Int(i) => *i as f64,
        Raw::Float(f) => *f,
        Raw::Str(s) | Raw::Loose(s) => {
            parse_quantity(s, dim).map_err(|e| invalid(key, raw, e.to_string()))?
        }
        _ => {
            let example = match dim {
                Dimension::Dimensionless => "expected a number".to_string(),
                _ => format!(
                    "expected {}: a number in {} or a string with a unit; {}",
                    dim.article_name(),
                    dim.si_unit(),
                    units_hint(dim)
                ),
            };
            return Err(invalid(key, raw, example));
        }
    };
    if !v.is_finite() {
        return Err(invalid(key, raw, "not a finite number"));
    }
    let ok = match cond {
        Cond::Positive => v > 0.0,
        Cond::NonNegative => v >= 0.0,
    };
    if !ok {
        return Err(invalid(key, raw, cond_phrase(cond, dim)));
    }
    Ok(v)
}

fn integer_range(min: i64, max: i64) -> String {
    if max >= 1_000_000 {
        format!("an integer >= {min}")
    } else {
        format!("an integer from {min} to {max}")
    }
}

fn integer(key: &str, raw: &Raw, min: i64, max: i64, what: &str) -> Result<i64> {
    let reason = || format!("must be {} ({what})", integer_range(min, max));
    let v = match raw {
        Raw::Int(i) => *i,
        Raw::Loose(s) => s
            .trim()
            .parse::<i64>()
            .map_err(|_| invalid(key, raw, reason()))?,
        _ => return Err(invalid(key, raw, reason())),
    };
    if v < min || v > max {
        return Err(invalid(key, raw, reason()));
    }
    Ok(v)
}

fn boolean(key: &str, raw: &Raw) -> Result<bool> {
    match raw {
        Raw::Bool(b) => Ok(*b),
        Raw::Loose(s) if s.trim() == "true" => Ok(true),
        Raw::Loose(s) if s.trim() == "false" => Ok(false),
        _ => Err(invalid(key, raw, "expected true or false")),
    }
}

fn text<'r>(key: &str, raw: &'r Raw, what: &str) -> Result<&'r str> {
    match raw {
        Raw::Str(s) | Raw::Loose(s) => Ok(s),
        _ => Err(invalid(key, raw, format!("expected {what}, a string"))),
    }
}

fn quoted_list(names: &[&str]) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for n in names {
        if !seen.contains(n) {
            seen.push(n);
        }
    }
    seen.iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

fn choice<T: Copy>(key: &str, raw: &Raw, choices: &[(&str, T)], what: &str) -> Result<T> {
    let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
    let reason = || format!("unknown {what}; accepted: {}", quoted_list(&names));
    let s = match raw {
        Raw::Str(s) | Raw::Loose(s) => s.trim(),
        _ => return Err(invalid(key, raw, reason())),
    };
    choices
        .iter()
        .find(|(n, _)| *n == s)
        .map(|(_, v)| *v)
        .ok_or_else(|| invalid(key, raw, reason()))
}

/// A table being read: its key path ("rock", "string.section.2") and how it is named in
/// messages ("[rock]").
struct Tab<'a> {
    path: String,
    place: String,
    map: &'a BTreeMap<String, Raw>,
}

impl<'a> Tab<'a> {
    fn key(&self, k: &str) -> String {
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{}", self.path, k)
        }
    }

    /// Refuses keys that are not in `accepted`.
    fn check_keys(&self, accepted: &[&str]) -> Result<()> {
        for k in self.map.keys() {
            if !accepted.contains(&k.as_str()) {
                return Err(ParamError::UnknownKey {
                    key: self.key(k),
                    place: self.place.clone(),
                    accepted: accepted.join(", "),
                });
            }
        }
        Ok(())
    }

    fn get(&self, k: &str) -> Option<&'a Raw> {
        self.map.get(k)
    }

    fn req(&self, k: &str, what: &str) -> Result<&'a Raw> {
        self.map.get(k).ok_or_else(|| ParamError::MissingKey {
            key: self.key(k),
            what: what.to_string(),
        })
    }

    fn table(&self, k: &str, what: &str) -> Result<Tab<'a>> {
        let raw = self.req(k, what)?;
        let key = self.key(k);
        match raw {
            Raw::Table(map) => Ok(Tab {
                place: format!("in [{key}]"),
                path: key,
                map,
            }),
            _ => Err(invalid(&key, raw, format!("expected a table ({what})"))),
        }
    }

    fn quantity(&self, k: &str, dim: Dimension, cond: Cond, what: &str) -> Result<f64> {
        let raw = self.req(k, &format!("{what}; {}", cond_phrase(cond, dim)))?;
        quantity(&self.key(k), raw, dim, cond)
    }

    fn integer(&self, k: &str, min: i64, max: i64, what: &str) -> Result<i64> {
        let raw = self.req(k, &format!("{what}, {}", integer_range(min, max)))?;
        integer(&self.key(k), raw, min, max, what)
    }

    fn boolean(&self, k: &str, what: &str) -> Result<bool> {
        let raw = self.req(k, &format!("{what}: true or false"))?;
        boolean(&self.key(k), raw)
    }

    fn choice<T: Copy>(&self, k: &str, choices: &[(&str, T)], what: &str) -> Result<T> {
        let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
        let raw = self.req(k, &format!("{what}: one of {}", quoted_list(&names)))?;
        choice(&self.key(k), raw, choices, what)
    }
}

const TOP_KEYS: &[&str] = &[
    "string", "bit", "rock", "friction", "damping", "model", "analysis",
];
const STRING_KEYS: &[&str] = &["gravity", "section"];
const SECTION_KEYS: &[&str] = &[
    "name",
    "length",
    "outer_diameter",
    "inner_diameter",
    "youngs_modulus",
    "shear_modulus",
    "density",
];
const BIT_KEYS: &[&str] = &["radius", "diameter", "blades"];
const ROCK_KEYS: &[&str] = &[
    "intrinsic_specific_energy",
    "cutting_force_ratio",
    "contact_strength",
    "wearflat_length",
    "bit_constant",
];
const FRICTION_KEYS: &[&str] = &["law", "static", "kinetic", "decay", "acts_on"];
const MODAL_KEYS: &[&str] = &["model", "axial_ratio", "torsional_ratio", "rigid_body_drag"];
const MASS_PROP_KEYS: &[&str] = &["model", "axial_rate", "torsional_rate"];
const RAYLEIGH_KEYS: &[&str] = &[
    "model",
    "axial_mass_rate",
    "torsional_mass_rate",
    "axial_stiffness_rate",
    "torsional_stiffness_rate",
];
/// The damping models of files: 0 modal, 1 mass-proportional, 2 rayleigh.
const DAMPING_MODELS: &[(&str, usize)] = &[("modal", 0), ("mass-proportional", 1), ("rayleigh", 2)];
const MODEL_KEYS: &[&str] = &[
    "top",
    "axial_modes",
    "torsional_modes",
    "state_dependent_delay",
    "velocity_weakening",
    "regenerative",
];
const ANALYSIS_KEYS: &[&str] = &["sdm_order", "steps_per_delay", "route"];

fn damping_keys(model: usize) -> &'static [&'static str] {
    match model {
        0 => MODAL_KEYS,
        1 => MASS_PROP_KEYS,
        _ => RAYLEIGH_KEYS,
    }
}

// ------------------------------------------------------------------------------------------
// Validation: raw tree -> Params.
// ------------------------------------------------------------------------------------------

fn parse_root(root: &Raw) -> Result<(Params, Vec<String>)> {
    let Raw::Table(map) = root else {
        return Err(ParamError::Invalid {
            key: "(top level)".to_string(),
            reason: "a parameter file must be a table of tables".to_string(),
        });
    };
    let top = Tab {
        path: String::new(),
        place: "at the top level".to_string(),
        map,
    };
    top.check_keys(TOP_KEYS)?;
    let mut warnings = Vec::new();
    let string = parse_string(
        &top.table("string", "table [string] with [[string.section]] tables")?,
        &mut warnings,
    )?;
    let bit = parse_bit(&top.table("bit", "table [bit]: bit radius and blades")?)?;
    let rock = parse_rock(&top.table("rock", "table [rock]: rock and bit-rock constants")?)?;
    let friction = parse_friction(
        &top.table("friction", "table [friction]: wearflat friction law")?,
        &mut warnings,
    )?;
    let damping = parse_damping(&top.table("damping", "table [damping]: structural damping")?)?;
    let model = parse_model(&top.table("model", "table [model]: model options")?)?;
    let analysis = parse_analysis(&top.table("analysis", "table [analysis]: SDM settings")?)?;
    let params = Params {
        string,
        bit,
        rock,
        friction,
        damping,
        model,
        analysis,
    };
    check_derived(&params)?;
    Ok((params, warnings))
}

/// The scale of derived quantities the model computes with, in SI: every one must be
/// finite and within 1e-100..1e100 in magnitude (valid inputs can still overflow or
/// underflow in a product, e.g. OD = 1e300 m or G = 5e-324 Pa).
const DERIVED_RANGE: (f64, f64) = (1e-100, 1e100);

/// Refuses a set whose derived quantities (section area, moments, stiffnesses, wave
/// speeds, the string weight, the bit–rock constants) leave [`DERIVED_RANGE`], naming the
/// key and the inputs to check.
fn check_derived(p: &Params) -> Result<()> {
    let ok = |v: f64| v.is_finite() && (DERIVED_RANGE.0..=DERIVED_RANGE.1).contains(&v.abs());
    let refuse = |key: String, what: &str, v: f64, inputs: &str| ParamError::Invalid {
        key,
        reason: format!(
            "the derived {what} = {v:e} is outside the range the model computes with (1e-100 \
             to 1e100 in SI); check {inputs}"
        ),
    };
    for (i, s) in p.string.sections.iter().enumerate() {
        let key = format!("string.section.{}", i + 1);
        let dia = "outer_diameter and inner_diameter";
        for (what, v, inputs) in [
            ("area A", s.area(), dia),
            ("polar moment J", s.polar_moment(), dia),
            ("mass ρAL", s.mass(), "density, length and the diameters"),
            (
                "stiffness EA",
                s.youngs_modulus * s.area(),
                "youngs_modulus and the diameters",
            ),
            (
                "stiffness GJ",
                s.shear_modulus * s.polar_moment(),
                "shear_modulus and the diameters",
            ),
            (
                "wave speed √(E/ρ)",
                (s.youngs_modulus / s.density).sqrt(),
                "youngs_modulus and density",
            ),
            (
                "wave speed √(G/ρ)",
                (s.shear_modulus / s.density).sqrt(),
                "shear_modulus and density",
            ),
        ] {
            if !ok(v) {
                return Err(refuse(key, what, v, inputs));
            }
        }
    }
    let weight = p.string.total_mass() * p.string.gravity;
    if !(weight.is_finite() && weight <= DERIVED_RANGE.1) {
        return Err(refuse(
            "string".into(),
            "weight m·g",
            weight,
            "gravity and the sections",
        ));
    }
    let (a, r) = (p.bit.radius, &p.rock);
    let load = weight.max(1e6);
    // (key, quantity, value, may it be 0 or tiny: ℓ, γ and μ may, ε and ζ may not)
    for (key, what, v, zero_ok) in [
        (
            "rock.wearflat_length",
            "wearflat load aσℓ",
            a * r.contact_strength * r.wearflat_length,
            true,
        ),
        (
            "rock.cutting_force_ratio",
            "cutting stiffness Naζε",
            f64::from(p.bit.blades) * a * r.cutting_force_ratio * r.intrinsic_specific_energy,
            false,
        ),
        (
            "rock.intrinsic_specific_energy",
            "cutting torque per depth ½a²ε",
            0.5 * a * a * r.intrinsic_specific_energy,
            false,
        ),
        (
            "rock.bit_constant",
            "friction torque ½aγμ_s·W (W = max(m·g, 1 MN))",
            0.5 * a
                * r.bit_constant
                * p.friction
                    .static_coefficient
                    .max(p.friction.kinetic_coefficient)
                * load,
            true,
        ),
    ] {
        // a quantity that may be zero may also be tiny (it acts as zero); never huge
        let small_ok = zero_ok && v.is_finite() && v.abs() <= DERIVED_RANGE.1;
        if !(ok(v) || small_ok) {
            return Err(refuse(
                key.into(),
                what,
                v,
                "bit.radius and the [rock] and [friction] values",
            ));
        }
    }
    Ok(())
}

fn parse_string(t: &Tab<'_>, warnings: &mut Vec<String>) -> Result<DrillString> {
    t.check_keys(STRING_KEYS)?;
    let gravity = match t.get("gravity") {
        Some(raw) => quantity(
            &t.key("gravity"),
            raw,
            Dimension::Acceleration,
            Cond::NonNegative,
        )?,
        None => 9.81,
    };
    let key = t.key("section");
    let raw = t.req(
        "section",
        "the string sections, [[string.section]] tables from the top down to the bit",
    )?;
    let Raw::Array(items) = raw else {
        return Err(invalid(
            &key,
            raw,
            "expected an array of tables ([[string.section]])",
        ));
    };
    if items.is_empty() {
        return Err(ParamError::Invalid {
            key,
            reason: "at least one section is required ([[string.section]] tables)".to_string(),
        });
    }
    let mut sections = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let path = format!("{key}.{}", i + 1);
        let Raw::Table(map) = item else {
            return Err(invalid(
                &path,
                item,
                "expected a table ([[string.section]])",
            ));
        };
        let s = Tab {
            place: format!("in [[string.section]] (section {})", i + 1),
            path,
            map,
        };
        sections.push(parse_section(&s, i + 1, warnings)?);
    }
    for (i, a) in sections.iter().enumerate() {
        if sections[..i].iter().any(|b| b.name == a.name) {
            warnings.push(format!(
                "{key}.{}: section name \"{}\" is used twice; address it by index",
                i + 1,
                a.name
            ));
        }
    }
    Ok(DrillString { sections, gravity })
}

fn parse_section(t: &Tab<'_>, index: usize, warnings: &mut Vec<String>) -> Result<Section> {
    t.check_keys(SECTION_KEYS)?;
    let name = match t.get("name") {
        Some(raw) => text(&t.key("name"), raw, "the section name")?.to_string(),
        None => format!("section {index}"),
    };
    let length = t.quantity(
        "length",
        Dimension::Length,
        Cond::Positive,
        "section length",
    )?;
    let outer_diameter = t.quantity(
        "outer_diameter",
        Dimension::Length,
        Cond::Positive,
        "outer diameter",
    )?;
    let inner_diameter = t.quantity(
        "inner_diameter",
        Dimension::Length,
        Cond::NonNegative,
        "inner diameter, 0 for a solid section",
    )?;
    if inner_diameter >= outer_diameter {
        let id = t.req("inner_diameter", "")?;
        let od = t.req("outer_diameter", "")?;
        return Err(invalid(
            &t.key("inner_diameter"),
            id,
            format!("must be smaller than outer_diameter = {}", od.show()),
        ));
    }
    let youngs_modulus = t.quantity(
        "youngs_modulus",
        Dimension::Pressure,
        Cond::Positive,
        "Young's modulus E",
    )?;
    let shear_modulus = t.quantity(
        "shear_modulus",
        Dimension::Pressure,
        Cond::Positive,
        "shear modulus G",
    )?;
    let density = t.quantity("density", Dimension::Density, Cond::Positive, "density ρ")?;
    let section = Section {
        name,
        length,
        outer_diameter,
        inner_diameter,
        youngs_modulus,
        shear_modulus,
        density,
    };
    let nu = section.poisson_ratio();
    if !(nu > 0.0 && nu < 0.5) {
        warnings.push(format!(
            "{}: Poisson ratio ν = E/(2G) − 1 = {nu:.4} is outside (0, 0.5); check youngs_modulus \
             and shear_modulus",
            t.path
        ));
    }
    Ok(section)
}

fn parse_bit(t: &Tab<'_>) -> Result<Bit> {
    t.check_keys(BIT_KEYS)?;
    let radius = match (t.get("radius"), t.get("diameter")) {
        (Some(r), Some(d)) => {
            return Err(ParamError::Invalid {
                key: t.key("radius"),
                reason: format!(
                    "give exactly one of bit.radius and bit.diameter, not both (radius = {}, \
                     diameter = {})",
                    r.show(),
                    d.show()
                ),
            })
        }
        (Some(r), None) => quantity(&t.key("radius"), r, Dimension::Length, Cond::Positive)?,
        (None, Some(d)) => {
            quantity(&t.key("diameter"), d, Dimension::Length, Cond::Positive)? / 2.0
        }
        (None, None) => {
            return Err(ParamError::MissingKey {
                key: t.key("radius"),
                what: format!(
                    "bit radius a, or give bit.diameter instead; {}",
                    cond_phrase(Cond::Positive, Dimension::Length)
                ),
            })
        }
    };
    let blades = t.integer("blades", 1, i64::from(u32::MAX), "number of blades")? as u32;
    Ok(Bit { radius, blades })
}

fn parse_rock(t: &Tab<'_>) -> Result<Rock> {
    t.check_keys(ROCK_KEYS)?;
    Ok(Rock {
        intrinsic_specific_energy: t.quantity(
            "intrinsic_specific_energy",
            Dimension::Pressure,
            Cond::Positive,
            "intrinsic specific energy ε",
        )?,
        cutting_force_ratio: t.quantity(
            "cutting_force_ratio",
            Dimension::Dimensionless,
            Cond::Positive,
            "cutting-force ratio ζ",
        )?,
        contact_strength: t.quantity(
            "contact_strength",
            Dimension::Pressure,
            Cond::Positive,
            "contact strength σ",
        )?,
        wearflat_length: t.quantity(
            "wearflat_length",
            Dimension::Length,
            Cond::NonNegative,
            "total wearflat length ℓ",
        )?,
        bit_constant: t.quantity(
            "bit_constant",
            Dimension::Dimensionless,
            Cond::Positive,
            "bit constant γ",
        )?,
    })
}

fn parse_friction(t: &Tab<'_>, warnings: &mut Vec<String>) -> Result<Friction> {
    t.check_keys(FRICTION_KEYS)?;
    let law = t.choice("law", FrictionLaw::CHOICES, "friction law")?;
    let static_coefficient = t.quantity(
        "static",
        Dimension::Dimensionless,
        Cond::NonNegative,
        "static friction coefficient μ_s",
    )?;
    let kinetic_coefficient = t.quantity(
        "kinetic",
        Dimension::Dimensionless,
        Cond::NonNegative,
        "kinetic friction coefficient μ_c, 0 <= μ_c <= μ_s",
    )?;
    if kinetic_coefficient > static_coefficient {
        return Err(invalid(
            &t.key("kinetic"),
            t.req("kinetic", "")?,
            format!(
                "must not exceed friction.static = {} (0 <= kinetic <= static)",
                t.req("static", "")?.show()
            ),
        ));
    }
    let decay = match law {
        FrictionLaw::Exponential => t.quantity(
            "decay",
            Dimension::InverseAngularVelocity,
            Cond::NonNegative,
            "velocity-weakening rate γ_v of the exponential law",
        )?,
        FrictionLaw::Gaussian => t.quantity(
            "decay",
            Dimension::AngularVelocity,
            Cond::Positive,
            "speed scale ω_s of the gaussian law",
        )?,
        FrictionLaw::Constant => match t.get("decay") {
            None => 0.0,
            Some(raw) => {
                let key = t.key("decay");
                let v = quantity(
                    &key,
                    raw,
                    Dimension::InverseAngularVelocity,
                    Cond::NonNegative,
                )
                .or_else(|_| quantity(&key, raw, Dimension::AngularVelocity, Cond::NonNegative))?;
                if v != 0.0 {
                    warnings.push(format!(
                        "{key} = {}: ignored by the constant friction law",
                        raw.show()
                    ));
                }
                v
            }
        },
    };
    let acts_on = t.choice(
        "acts_on",
        FrictionActsOn::CHOICES,
        "normal force for the friction torque",
    )?;
    Ok(Friction {
        law,
        static_coefficient,
        kinetic_coefficient,
        decay,
        acts_on,
    })
}

fn parse_damping(t: &Tab<'_>) -> Result<Damping> {
    let model = t.choice("model", DAMPING_MODELS, "damping model")?;
    let keys = damping_keys(model);
    for k in t.map.keys() {
        if !keys.contains(&k.as_str()) {
            return Err(ParamError::UnknownKey {
                key: t.key(k),
                place: format!("in [damping] with model = \"{}\"", DAMPING_MODELS[model].0),
                accepted: keys.join(", "),
            });
        }
    }
    let nn = Cond::NonNegative;
    if model == 2 {
        let rate = |k: &str, dim, what: &str| t.quantity(k, dim, nn, what);
        return Ok(Damping::Rayleigh {
            axial_mass_rate: rate(
                "axial_mass_rate",
                Dimension::Rate,
                "mass-proportional axial damping rate α_a",
            )?,
            torsional_mass_rate: rate(
                "torsional_mass_rate",
                Dimension::Rate,
                "mass-proportional torsional damping rate α_t",
            )?,
            axial_stiffness_rate: rate(
                "axial_stiffness_rate",
                Dimension::Time,
                "stiffness-proportional (Kelvin-Voigt) axial damping time β_a",
            )?,
            torsional_stiffness_rate: rate(
                "torsional_stiffness_rate",
                Dimension::Time,
                "stiffness-proportional (Kelvin-Voigt) torsional damping time β_t",
            )?,
        });
    }
    Ok(if model == 0 {
        Damping::Modal {
            axial_ratio: t.quantity(
                "axial_ratio",
                Dimension::Dimensionless,
                nn,
                "modal damping ratio ζ_a of the elastic axial modes",
            )?,
            torsional_ratio: t.quantity(
                "torsional_ratio",
                Dimension::Dimensionless,
                nn,
                "modal damping ratio ζ_t of the torsional modes",
            )?,
            rigid_body_drag: t.quantity(
                "rigid_body_drag",
                Dimension::LinearDamping,
                nn,
                "drag c_r on the axial rigid-body motion",
            )?,
        }
    } else {
        Damping::MassProportional {
            axial_rate: t.quantity(
                "axial_rate",
                Dimension::Rate,
                nn,
                "mass-proportional axial damping rate α_a",
            )?,
            torsional_rate: t.quantity(
                "torsional_rate",
                Dimension::Rate,
                nn,
                "mass-proportional torsional damping rate α_t",
            )?,
        }
    })
}

fn parse_model(t: &Tab<'_>) -> Result<ModelOptions> {
    t.check_keys(MODEL_KEYS)?;
    let max = MAX_MODES as i64;
    Ok(ModelOptions {
        top: t.choice("top", TopBoundary::CHOICES, "top boundary condition")?,
        axial_modes: mode_count(t, "axial_modes", 0, max, "number of elastic axial modes")?,
        torsional_modes: mode_count(t, "torsional_modes", 1, max, "number of torsional modes")?,
        state_dependent_delay: t.boolean(
            "state_dependent_delay",
            "keep the state-dependent part of the delay",
        )?,
        velocity_weakening: t.boolean("velocity_weakening", "keep the friction's μ'(Ω)")?,
        regenerative: t.boolean(
            "regenerative",
            "keep the regenerative (delayed) depth of cut",
        )?,
    })
}

/// "auto" or an integer in [min, max].
fn mode_count(t: &Tab<'_>, k: &str, min: i64, max: i64, what: &str) -> Result<ModeCount> {
    let raw = t.req(k, &format!("{what}: \"auto\" or an integer {min}..{max}"))?;
    match raw {
        Raw::Str(s) | Raw::Loose(s) if s.trim() == "auto" => Ok(ModeCount::Auto),
        _ => Ok(ModeCount::Fixed(t.integer(k, min, max, what)? as usize)),
    }
}

fn parse_analysis(t: &Tab<'_>) -> Result<Analysis> {
    t.check_keys(ANALYSIS_KEYS)?;
    let names = "1, 0, \"first\", \"zeroth\", \"zeroth-updated\", \"zeroth-original\"";
    let key = t.key("sdm_order");
    let raw = t.req("sdm_order", &format!("SDM order: one of {names}"))?;
    let bad = || invalid(&key, raw, format!("unknown SDM order; accepted: {names}"));
    let sdm_order = match raw {
        Raw::Int(1) => SdmOrder::First,
        Raw::Int(0) => SdmOrder::ZerothUpdated,
        Raw::Loose(s) if s.trim() == "1" => SdmOrder::First,
        Raw::Loose(s) if s.trim() == "0" => SdmOrder::ZerothUpdated,
        Raw::Str(_) | Raw::Loose(_) => {
            choice(&key, raw, SdmOrder::CHOICES, "SDM order").map_err(|_| bad())?
        }
        _ => return Err(bad()),
    };
    let key = t.key("steps_per_delay");
    let what = "steps per nominal delay: \"auto\" or an integer >= 2";
    let raw = t.req("steps_per_delay", what)?;
    let steps_per_delay = match raw {
        Raw::Str(s) | Raw::Loose(s) if s.trim() == "auto" => None,
        Raw::Int(_) | Raw::Loose(_) => {
            Some(integer(&key, raw, 2, i64::MAX, "steps per delay, or \"auto\"")? as usize)
        }
        _ => return Err(invalid(&key, raw, format!("expected {what}"))),
    };
    let route = match t.map.get("route") {
        None => Route::Exact,
        Some(_) => t.choice("route", Route::CHOICES, "stability route")?,
    };
    Ok(Analysis {
        sdm_order,
        steps_per_delay,
        route,
    })
}

// ------------------------------------------------------------------------------------------
// Params -> raw tree (SI numbers), for serialization and overrides.
// ------------------------------------------------------------------------------------------

fn table_of(items: Vec<(&str, Raw)>) -> Raw {
    Raw::Table(items.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

impl Params {
    fn to_raw(&self) -> Raw {
        let f = Raw::Float;
        let sections = self
            .string
            .sections
            .iter()
            .map(|s| {
                table_of(vec![
                    ("name", Raw::Str(s.name.clone())),
                    ("length", f(s.length)),
                    ("outer_diameter", f(s.outer_diameter)),
                    ("inner_diameter", f(s.inner_diameter)),
                    ("youngs_modulus", f(s.youngs_modulus)),
                    ("shear_modulus", f(s.shear_modulus)),
                    ("density", f(s.density)),
                ])
            })
            .collect();
        let damping = match &self.damping {
            Damping::Modal {
                axial_ratio,
                torsional_ratio,
                rigid_body_drag,
            } => table_of(vec![
                ("model", Raw::Str("modal".into())),
                ("axial_ratio", f(*axial_ratio)),
                ("torsional_ratio", f(*torsional_ratio)),
                ("rigid_body_drag", f(*rigid_body_drag)),
            ]),
            Damping::MassProportional {
                axial_rate,
                torsional_rate,
            } => table_of(vec![
                ("model", Raw::Str("mass-proportional".into())),
                ("axial_rate", f(*axial_rate)),
                ("torsional_rate", f(*torsional_rate)),
            ]),
            Damping::Rayleigh {
                axial_mass_rate,
                torsional_mass_rate,
                axial_stiffness_rate,
                torsional_stiffness_rate,
            } => table_of(vec![
                ("model", Raw::Str("rayleigh".into())),
                ("axial_mass_rate", f(*axial_mass_rate)),
                ("torsional_mass_rate", f(*torsional_mass_rate)),
                ("axial_stiffness_rate", f(*axial_stiffness_rate)),
                ("torsional_stiffness_rate", f(*torsional_stiffness_rate)),
            ]),
        };
        let count = |c: ModeCount| match c {
            ModeCount::Auto => Raw::Str("auto".into()),
            ModeCount::Fixed(n) => Raw::Int(n as i64),
        };
        let m = &self.model;
        table_of(vec![
            (
                "string",
                table_of(vec![
                    ("gravity", f(self.string.gravity)),
                    ("section", Raw::Array(sections)),
                ]),
            ),
            (
                "bit",
                table_of(vec![
                    ("radius", f(self.bit.radius)),
                    ("blades", Raw::Int(i64::from(self.bit.blades))),
                ]),
            ),
            (
                "rock",
                table_of(vec![
                    (
                        "intrinsic_specific_energy",
                        f(self.rock.intrinsic_specific_energy),
                    ),
                    ("cutting_force_ratio", f(self.rock.cutting_force_ratio)),
                    ("contact_strength", f(self.rock.contact_strength)),
                    ("wearflat_length", f(self.rock.wearflat_length)),
                    ("bit_constant", f(self.rock.bit_constant)),
                ]),
            ),
            (
                "friction",
                table_of(vec![
                    ("law", Raw::Str(self.friction.law.as_str().into())),
                    ("static", f(self.friction.static_coefficient)),
                    ("kinetic", f(self.friction.kinetic_coefficient)),
                    ("decay", f(self.friction.decay)),
                    ("acts_on", Raw::Str(self.friction.acts_on.as_str().into())),
                ]),
            ),
            ("damping", damping),
            (
                "model",
                table_of(vec![
                    ("top", Raw::Str(m.top.as_str().into())),
                    ("axial_modes", count(m.axial_modes)),
                    ("torsional_modes", count(m.torsional_modes)),
                    ("state_dependent_delay", Raw::Bool(m.state_dependent_delay)),
                    ("velocity_weakening", Raw::Bool(m.velocity_weakening)),
                    ("regenerative", Raw::Bool(m.regenerative)),
                ]),
            ),
            (
                "analysis",
                table_of(vec![
                    (
                        "sdm_order",
                        Raw::Str(self.analysis.sdm_order.as_str().into()),
                    ),
                    (
                        "steps_per_delay",
                        match self.analysis.steps_per_delay {
                            None => Raw::Str("auto".into()),
                            Some(k) => Raw::Int(k as i64),
                        },
                    ),
                    ("route", Raw::Str(self.analysis.route.as_str().into())),
                ]),
            ),
        ])
    }
}

/// Sets `key_path` in the raw tree to the untyped text `value`.
fn set_path(root: &mut Raw, key_path: &str, value: &str) -> Result<()> {
    let value = value.trim();
    let value = value
        .strip_prefix('"')
        .and_then(|v| v.strip_suffix('"'))
        .unwrap_or(value);
    let parts: Vec<&str> = key_path.trim().split('.').collect();
    let unknown_top = || ParamError::UnknownKey {
        key: key_path.to_string(),
        place: "at the top level".to_string(),
        accepted: TOP_KEYS.join(", "),
    };
    let Raw::Table(top) = root else {
        return Err(unknown_top());
    };
    let first = parts[0];
    if !TOP_KEYS.contains(&first) {
        return Err(unknown_top());
    }
    let Some(Raw::Table(table)) = top.get_mut(first) else {
        return Err(unknown_top());
    };
    let need_key = |accepted: &[&str], place: &str| ParamError::Invalid {
        key: key_path.to_string(),
        reason: format!(
            "name a single value, e.g. {place}.{}; accepted keys in [{place}]: {}",
            accepted[0],
            accepted.join(", ")
        ),
    };
    if first == "string" && parts.get(1) == Some(&"section") {
        let Some(Raw::Array(sections)) = table.get_mut("section") else {
            return Err(need_key(SECTION_KEYS, "string.section.N"));
        };
        let list = sections
            .iter()
            .enumerate()
            .map(|(i, s)| match s {
                Raw::Table(m) => match m.get("name") {
                    Some(Raw::Str(n)) => format!("{} = {n}", i + 1),
                    _ => format!("{}", i + 1),
                },
                _ => format!("{}", i + 1),
            })
            .collect::<Vec<_>>()
            .join(", ");
        if parts.len() != 4 {
            return Err(ParamError::Invalid {
                key: key_path.to_string(),
                reason: format!(
                    "write string.section.<index or name>.<key>, e.g. string.section.1.length; \
                     sections: {list}; keys: {}",
                    SECTION_KEYS.join(", ")
                ),
            });
        }
        let which = parts[2];
        let name_matches = |s: &Raw, exact: bool| match s {
            Raw::Table(m) => match m.get("name") {
                Some(Raw::Str(n)) => {
                    if exact {
                        n == which
                    } else {
                        n.eq_ignore_ascii_case(which)
                    }
                }
                _ => false,
            },
            _ => false,
        };
        let index = if let Ok(i) = which.parse::<usize>() {
            (1..=sections.len()).contains(&i).then(|| i - 1)
        } else {
            let exact: Vec<usize> = (0..sections.len())
                .filter(|&i| name_matches(&sections[i], true))
                .collect();
            let loose: Vec<usize> = (0..sections.len())
                .filter(|&i| name_matches(&sections[i], false))
                .collect();
            if exact.len() == 1 {
                Some(exact[0])
            } else if exact.is_empty() && loose.len() == 1 {
                Some(loose[0])
            } else {
                None
            }
        };
        let Some(index) = index else {
            return Err(ParamError::Invalid {
                key: key_path.to_string(),
                reason: format!(
                    "no single section \"{which}\"; sections (index from 1 = top) are: {list}"
                ),
            });
        };
        if let Raw::Table(m) = &mut sections[index] {
            m.insert(parts[3].to_string(), Raw::Loose(value.to_string()));
        }
        return Ok(());
    }
    if parts.len() != 2 {
        let accepted: &[&str] = match first {
            "string" => STRING_KEYS,
            "bit" => BIT_KEYS,
            "rock" => ROCK_KEYS,
            "friction" => FRICTION_KEYS,
            "damping" => MODAL_KEYS,
            "model" => MODEL_KEYS,
            _ => ANALYSIS_KEYS,
        };
        return Err(need_key(accepted, first));
    }
    let mut key = parts[1];
    match (first, key) {
        ("friction", "static_coefficient") => key = "static",
        ("friction", "kinetic_coefficient") => key = "kinetic",
        ("bit", "radius") => {
            table.remove("diameter");
        }
        ("bit", "diameter") => {
            table.remove("radius");
        }
        ("damping", "model") => {
            if let Some(&(_, model)) = DAMPING_MODELS.iter().find(|(n, _)| *n == value) {
                let keys = damping_keys(model);
                table.retain(|k, _| keys.contains(&k.as_str()));
            }
        }
        _ => {}
    }
    table.insert(key.to_string(), Raw::Loose(value.to_string()));
    Ok(())
}

/// Writes the scalar entries of `table` in the given key order as `key = value` lines.
fn emit_keys(out: &mut String, table: &BTreeMap<String, Raw>, order: &[&str]) {
    for k in order {
        match table.get(*k) {
            None | Some(Raw::Array(_)) | Some(Raw::Table(_)) => {}
            Some(v) => out.push_str(&format!("{k} = {}\n", v.to_toml())),
        }
    }
}

fn toml_error(text: &str, e: &toml::de::Error) -> ParamError {
    let (line, column) = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            (line, column)
        }
        None => (0, 0),
    };
    ParamError::TomlSyntax {
        line,
        column,
        message: e.message().trim().replace('\n', "; "),
    }
}

// ------------------------------------------------------------------------------------------
// Public API.
// ------------------------------------------------------------------------------------------

impl Default for Params {
    /// The REC set of docs/parameters.md#the-default-set-rec, parsed from [`DEFAULT_TOML`].
    fn default() -> Self {
        static DEFAULT: OnceLock<Params> = OnceLock::new();
        DEFAULT
            .get_or_init(|| match Params::from_toml_str(DEFAULT_TOML) {
                Ok((p, _)) => p,
                Err(e) => panic!("the embedded default_params.toml is invalid: {e}"),
            })
            .clone()
    }
}

impl Params {
    /// The earlier set D0 of docs/parameters.md#the-default-set-rec: REC with ℓ = 1.2 mm, μ_s = 0.8, γ_v = 0.9 s/rad,
    /// mass-proportional damping α_a = α_t = 0.5 1/s and n_a = n_t = 2, on the modal route.
    pub fn d0() -> Self {
        let mut p = Params::default();
        p.rock.wearflat_length = 1.2e-3;
        p.friction.static_coefficient = 0.8;
        p.friction.decay = 0.9;
        p.damping = Damping::MassProportional {
            axial_rate: 0.5,
            torsional_rate: 0.5,
        };
        p.model.axial_modes = ModeCount::Fixed(2);
        p.model.torsional_modes = ModeCount::Fixed(2);
        // its mass-proportional damping leaves the high modes within reach of the bit
        // loops, so the exact route has no band limit: D0 is a finite-mode set
        p.analysis.route = Route::Modal;
        p
    }

    /// The default set on the finite-mode route with fixed mode counts (n_a, n_t): the
    /// plain Galerkin truncation (the first round's default was (8, 4)).
    pub fn truncated(axial_modes: usize, torsional_modes: usize) -> Self {
        let mut p = Self::default();
        p.model.axial_modes = ModeCount::Fixed(axial_modes);
        p.model.torsional_modes = ModeCount::Fixed(torsional_modes);
        p.analysis.route = Route::Modal;
        p
    }

    /// Parses and validates a TOML parameter file; returns the parameters and warnings.
    pub fn from_toml_str(text: &str) -> Result<(Params, Vec<String>)> {
        let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        parse_root(&Raw::from_toml(toml::Value::Table(table)))
    }

    /// Parses and validates a JSON parameter file (same structure as the TOML one).
    pub fn from_json_str(text: &str) -> Result<(Params, Vec<String>)> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| ParamError::JsonSyntax {
                line: e.line(),
                column: e.column(),
                message: {
                    let s = e.to_string();
                    match s.rfind(" at line ") {
                        Some(i) => s[..i].to_string(),
                        None => s,
                    }
                },
            })?;
        parse_root(&Raw::from_json(value))
    }

    /// Reads a `.toml` or `.json` parameter file; errors are prefixed with the path.
    pub fn from_path(path: &Path) -> Result<(Params, Vec<String>)> {
        let shown = path.display().to_string();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let parse: fn(&str) -> Result<Parsed> = match ext.as_deref() {
            Some("toml") => Params::from_toml_str,
            Some("json") => Params::from_json_str,
            _ => return Err(ParamError::UnknownFormat { path: shown }),
        };
        let text = std::fs::read_to_string(path).map_err(|e| ParamError::Io {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        parse(&text).map_err(|e| ParamError::InFile {
            path: shown,
            source: Box::new(e),
        })
    }

    /// A copy with one value changed, e.g. `("rock.intrinsic_specific_energy", "70 MPa")`,
    /// `("model.top", "constant-velocity")`, `("string.section.1.outer_diameter", "7 in")` or
    /// `("string.section.BHA.length", "150 m")` (sections by index from 1 or by name). The
    /// result is validated as a whole file would be.
    pub fn with_override(&self, key_path: &str, value: &str) -> Result<Params> {
        self.with_overrides(&[(key_path, value)]).map(|(p, _)| p)
    }

    /// Applies several overrides in order, then validates once (needed to switch
    /// `damping.model`, which changes the set of keys). Returns the warnings too.
    pub fn with_overrides<K: AsRef<str>, V: AsRef<str>>(
        &self,
        overrides: &[(K, V)],
    ) -> Result<(Params, Vec<String>)> {
        let mut raw = self.to_raw();
        for (k, v) in overrides {
            set_path(&mut raw, k.as_ref(), v.as_ref())?;
        }
        parse_root(&raw)
    }

    /// TOML text (SI numbers) that parses back to exactly these parameters.
    pub fn to_toml_string(&self) -> String {
        let mut out = String::from(
            "# drillstab parameters; all values in SI units (see `drillstab params`)\n",
        );
        let Raw::Table(top) = self.to_raw() else {
            return out;
        };
        for name in TOP_KEYS {
            let Some(Raw::Table(table)) = top.get(*name) else {
                continue;
            };
            out.push_str(&format!("\n[{name}]\n"));
            let order: &[&str] = match *name {
                "string" => STRING_KEYS,
                "bit" => BIT_KEYS,
                "rock" => ROCK_KEYS,
                "friction" => FRICTION_KEYS,
                "damping" => &[
                    "model",
                    "axial_ratio",
                    "torsional_ratio",
                    "rigid_body_drag",
                    "axial_rate",
                    "torsional_rate",
                    "axial_mass_rate",
                    "torsional_mass_rate",
                    "axial_stiffness_rate",
                    "torsional_stiffness_rate",
                ],
                "model" => MODEL_KEYS,
                _ => ANALYSIS_KEYS,
            };
            emit_keys(&mut out, table, order);
            if let Some(Raw::Array(sections)) = table.get("section") {
                for s in sections {
                    if let Raw::Table(m) = s {
                        out.push_str(&format!("\n[[{name}.section]]\n"));
                        emit_keys(&mut out, m, SECTION_KEYS);
                    }
                }
            }
        }
        out
    }

    /// The parameters as a JSON value (SI numbers, same structure as the files).
    pub fn to_json_value(&self) -> serde_json::Value {
        self.to_raw().to_json()
    }

    /// Pretty JSON text that parses back to exactly these parameters.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(&self.to_json_value()).unwrap_or_default()
    }
}

impl serde::Serialize for Params {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&self.to_json_value(), s)
    }
}

impl<'de> serde::Deserialize<'de> for Params {
    /// Validates like a file (warnings are dropped).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let v = <serde_json::Value as serde::Deserialize>::deserialize(d)?;
        parse_root(&Raw::from_json(v))
            .map(|(p, _)| p)
            .map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel_close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs())
    }

    /// Every f64 of a Params, in a fixed order, for tolerance comparisons.
    fn numbers(p: &Params) -> Vec<f64> {
        let mut v = vec![p.string.gravity];
        for s in &p.string.sections {
            v.extend([
                s.length,
                s.outer_diameter,
                s.inner_diameter,
                s.youngs_modulus,
                s.shear_modulus,
                s.density,
            ]);
        }
        let r = &p.rock;
        v.extend([
            p.bit.radius,
            r.intrinsic_specific_energy,
            r.cutting_force_ratio,
            r.contact_strength,
            r.wearflat_length,
            r.bit_constant,
            p.friction.static_coefficient,
            p.friction.kinetic_coefficient,
            p.friction.decay,
        ]);
        match p.damping {
            Damping::Modal {
                axial_ratio,
                torsional_ratio,
                rigid_body_drag,
            } => v.extend([axial_ratio, torsional_ratio, rigid_body_drag]),
            Damping::MassProportional {
                axial_rate,
                torsional_rate,
            } => v.extend([axial_rate, torsional_rate]),
            Damping::Rayleigh {
                axial_mass_rate,
                torsional_mass_rate,
                axial_stiffness_rate,
                torsional_stiffness_rate,
            } => v.extend([
                axial_mass_rate,
                torsional_mass_rate,
                axial_stiffness_rate,
                torsional_stiffness_rate,
            ]),
        }
        v
    }

    fn assert_same_to(a: &Params, b: &Params, rel: f64) {
        let (na, nb) = (numbers(a), numbers(b));
        assert_eq!(na.len(), nb.len());
        for (i, (x, y)) in na.iter().zip(&nb).enumerate() {
            assert!(
                x == y || rel_close(*x, *y, rel),
                "number {i}: {x} vs {y} (rel {rel})"
            );
        }
        // Everything that is not an f64 must be identical.
        let mut a2 = a.clone();
        let mut b2 = b.clone();
        for p in [&mut a2, &mut b2] {
            p.string.gravity = 0.0;
            for s in &mut p.string.sections {
                s.length = 0.0;
                s.outer_diameter = 0.0;
                s.inner_diameter = 0.0;
                s.youngs_modulus = 0.0;
                s.shear_modulus = 0.0;
                s.density = 0.0;
            }
            p.bit.radius = 0.0;
            p.rock = Rock {
                intrinsic_specific_energy: 0.0,
                cutting_force_ratio: 0.0,
                contact_strength: 0.0,
                wearflat_length: 0.0,
                bit_constant: 0.0,
            };
            p.friction.static_coefficient = 0.0;
            p.friction.kinetic_coefficient = 0.0;
            p.friction.decay = 0.0;
            p.damping = match p.damping {
                Damping::Modal { .. } => Damping::Modal {
                    axial_ratio: 0.0,
                    torsional_ratio: 0.0,
                    rigid_body_drag: 0.0,
                },
                Damping::MassProportional { .. } => Damping::MassProportional {
                    axial_rate: 0.0,
                    torsional_rate: 0.0,
                },
                Damping::Rayleigh { .. } => Damping::Rayleigh {
                    axial_mass_rate: 0.0,
                    torsional_mass_rate: 0.0,
                    axial_stiffness_rate: 0.0,
                    torsional_stiffness_rate: 0.0,
                },
            };
        }
        assert_eq!(a2, b2);
    }

    fn err_of(key: &str, value: &str) -> String {
        match Params::default().with_override(key, value) {
            Ok(_) => panic!("{key} = {value} was accepted"),
            Err(e) => e.to_string(),
        }
    }

    fn toml_err(text: &str) -> String {
        match Params::from_toml_str(text) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    /// The default file with one line replaced (the line must exist exactly once).
    fn default_with(old: &str, new: &str) -> String {
        assert_eq!(DEFAULT_TOML.matches(old).count(), 1, "{old}");
        DEFAULT_TOML.replace(old, new)
    }

    #[test]
    fn default_parses_without_warnings_and_equals_rec() {
        let (p, warnings) = Params::from_toml_str(DEFAULT_TOML).unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(p, Params::default());
        let expected = Params {
            string: DrillString {
                sections: vec![
                    Section {
                        name: "pipe".into(),
                        length: 1000.0,
                        outer_diameter: 0.1270,
                        inner_diameter: 0.1086,
                        youngs_modulus: 210e9,
                        shear_modulus: 79e9,
                        density: 7850.0,
                    },
                    Section {
                        name: "BHA".into(),
                        length: 200.0,
                        outer_diameter: 0.17145,
                        inner_diameter: 0.07144,
                        youngs_modulus: 210e9,
                        shear_modulus: 79e9,
                        density: 7850.0,
                    },
                ],
                gravity: 9.81,
            },
            bit: Bit {
                radius: 0.108,
                blades: 4,
            },
            rock: Rock {
                intrinsic_specific_energy: 60e6,
                cutting_force_ratio: 0.6,
                contact_strength: 60e6,
                wearflat_length: 3.5e-3,
                bit_constant: 1.0,
            },
            friction: Friction {
                law: FrictionLaw::Exponential,
                static_coefficient: 0.9,
                kinetic_coefficient: 0.5,
                decay: 0.15,
                acts_on: FrictionActsOn::Wearflat,
            },
            damping: Damping::Modal {
                axial_ratio: 0.10,
                torsional_ratio: 0.02,
                rigid_body_drag: 0.0,
            },
            model: ModelOptions {
                top: TopBoundary::Hook,
                axial_modes: ModeCount::Auto,
                torsional_modes: ModeCount::Auto,
                state_dependent_delay: true,
                velocity_weakening: true,
                regenerative: true,
            },
            analysis: Analysis {
                sdm_order: SdmOrder::First,
                steps_per_delay: None,
                route: Route::Exact,
            },
        };
        // Exact equality: the unit conversions of the file are exact decimal shifts.
        assert_eq!(p, expected);
    }

    #[test]
    fn default_derived_quantities_match_model_md() {
        let p = Params::default();
        let s = &p.string.sections;
        let four_digits = |x: f64, y: f64| rel_close(x, y, 5e-5);
        assert!(four_digits(s[0].area(), 3.4047e-3), "{}", s[0].area());
        assert!(four_digits(s[0].polar_moment(), 1.1884e-5));
        assert!(four_digits(s[1].area(), 1.9078e-2));
        assert!(four_digits(s[1].polar_moment(), 8.2273e-5));
        let m = p.string.total_mass();
        assert!((m - 56_680.3).abs() < 0.1, "{m}");
        assert_eq!(p.string.total_length(), 1200.0);
        // G J1 / L1 = 938.8 N·m/rad; W_f = a σ ℓ = 22.68 kN; K_f = ½ a² γ σ ℓ = 1224.72 N·m.
        let gj = s[0].shear_modulus * s[0].polar_moment() / s[0].length;
        assert!((gj - 938.8).abs() < 0.05, "{gj}");
        let wf = p.bit.radius * p.rock.contact_strength * p.rock.wearflat_length;
        assert!((wf - 22_680.0).abs() < 1e-6, "{wf}");
        let kf = 0.5 * p.bit.radius.powi(2) * p.rock.bit_constant * wf / p.bit.radius;
        assert!((kf - 1224.72).abs() < 1e-6, "{kf}");
        // Solid section helpers: ID = 0.
        let solid = Section {
            inner_diameter: 0.0,
            ..s[0].clone()
        };
        assert!(rel_close(
            solid.area(),
            std::f64::consts::PI * 0.127 * 0.127 / 4.0,
            1e-15
        ));
        assert!(rel_close(
            solid.polar_moment(),
            std::f64::consts::PI * 0.127f64.powi(4) / 32.0,
            1e-15
        ));
        assert!(rel_close(s[0].poisson_ratio(), 210.0 / 158.0 - 1.0, 1e-15));
    }

    #[test]
    fn d0_differs_in_the_starred_entries() {
        let d = Params::d0();
        let rec = Params::default();
        assert_eq!(d.rock.wearflat_length, 1.2e-3);
        assert_eq!(d.friction.static_coefficient, 0.8);
        assert_eq!(d.friction.decay, 0.9);
        assert_eq!(
            d.damping,
            Damping::MassProportional {
                axial_rate: 0.5,
                torsional_rate: 0.5
            }
        );
        assert_eq!(
            (d.model.axial_modes, d.model.torsional_modes),
            (ModeCount::Fixed(2), ModeCount::Fixed(2))
        );
        // Everything else is REC.
        let mut back = d.clone();
        back.rock.wearflat_length = rec.rock.wearflat_length;
        back.friction = rec.friction.clone();
        back.damping = rec.damping.clone();
        back.model = rec.model.clone();
        back.analysis.route = rec.analysis.route;
        assert_eq!(back, rec);
        // And D0 is a valid parameter set.
        let (again, w) = Params::from_toml_str(&d.to_toml_string()).unwrap();
        assert!(w.is_empty());
        assert_eq!(again, d);
    }

    #[test]
    fn every_key_of_the_default_file_has_a_comment() {
        let lines: Vec<&str> = DEFAULT_TOML.lines().collect();
        let mut keys = 0;
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') || t.starts_with('[') {
                continue;
            }
            assert!(t.contains('='), "line {}: {t}", i + 1);
            keys += 1;
            let prev = lines[..i]
                .iter()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap();
            assert!(
                prev.trim().starts_with('#'),
                "line {}: key without a comment above: {t}",
                i + 1
            );
        }
        // 1 gravity + 2 × 7 section keys + 2 bit + 5 rock + 5 friction + 4 damping + 6 model
        // + 3 analysis.
        assert_eq!(keys, 40);
    }

    #[test]
    fn toml_round_trip() {
        let mut variants = vec![Params::default(), Params::d0()];
        let mut p = Params::default();
        p.friction.law = FrictionLaw::Gaussian;
        p.friction.decay = 2.0 / 3.0;
        p.friction.acts_on = FrictionActsOn::TotalWob;
        p.model.top = TopBoundary::ConstantVelocity;
        p.model.axial_modes = ModeCount::Fixed(0);
        p.model.regenerative = false;
        p.analysis.sdm_order = SdmOrder::ZerothOriginal;
        p.analysis.steps_per_delay = Some(40);
        p.string.gravity = 0.0;
        p.string.sections[0].name = "a \"quoted\" name\twith tab".into();
        p.string.sections[1].inner_diameter = 0.0;
        p.rock.wearflat_length = 1e-300;
        p.bit.radius = 0.1 + 0.2; // not a short decimal
        variants.push(p.clone());
        p.friction.law = FrictionLaw::Constant;
        p.friction.decay = 0.0;
        p.analysis.sdm_order = SdmOrder::ZerothUpdated;
        p.model.top = TopBoundary::Lumped;
        p.string.sections.push(Section {
            name: "third".into(),
            ..p.string.sections[0].clone()
        });
        variants.push(p);
        for p in variants {
            let text = p.to_toml_string();
            let (q, _) = Params::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(q, p, "{text}");
            let json = p.to_json_string();
            let (q, _) = Params::from_json_str(&json).unwrap_or_else(|e| panic!("{e}\n{json}"));
            assert_eq!(q, p, "{json}");
            // serde impls use the same representation.
            let s = serde_json::to_string(&p).unwrap();
            let q: Params = serde_json::from_str(&s).unwrap();
            assert_eq!(q, p);
        }
    }

    #[test]
    fn toml_and_json_forms_give_the_same_params() {
        let json = r#"{
          "string": {
            "gravity": "9.81 m/s^2",
            "section": [
              {"name": "pipe", "length": "1000 m", "outer_diameter": "5 in",
               "inner_diameter": "108.6 mm", "youngs_modulus": "210 GPa",
               "shear_modulus": "79 GPa", "density": "7850 kg/m^3"},
              {"name": "BHA", "length": 200, "outer_diameter": "6.75 in",
               "inner_diameter": "71.44 mm", "youngs_modulus": 2.1e11,
               "shear_modulus": "79 GPa", "density": "7850 kg/m³"}
            ]
          },
          "bit": {"diameter": "216 mm", "blades": 4},
          "rock": {"intrinsic_specific_energy": "60 MPa", "cutting_force_ratio": 0.6,
                   "contact_strength": "60 MPa", "wearflat_length": "3.5 mm",
                   "bit_constant": 1},
          "friction": {"law": "exponential", "static": 0.9, "kinetic": 0.5,
                       "decay": "0.15 s/rad", "acts_on": "wearflat"},
          "damping": {"model": "modal", "axial_ratio": 0.1, "torsional_ratio": "2 %",
                      "rigid_body_drag": 0},
          "model": {"top": "hook", "axial_modes": "auto", "torsional_modes": "auto",
                    "state_dependent_delay": true, "velocity_weakening": true,
                    "regenerative": true},
          "analysis": {"sdm_order": "first", "steps_per_delay": "auto"}
        }"#;
        let (p, w) = Params::from_json_str(json).unwrap();
        assert!(w.is_empty());
        assert_eq!(p, Params::default());
    }

    #[test]
    fn field_units_and_si_give_the_same_params() {
        let si = Params::default().to_toml_string();
        let field = r#"
[string]
gravity = "32.185039370078741 ft/s^2"
[[string.section]]
name = "pipe"
length = "3280.8398950131232 ft"
outer_diameter = "5 in"
inner_diameter = "4.2755905511811028 in"
youngs_modulus = "30457924.923343934 psi"
shear_modulus = "11457.981280686528 ksi"
density = "490.05949052273519 lb/ft^3"
[[string.section]]
name = "BHA"
length = "656.16797900262463 ft"
outer_diameter = "6.75 in"
inner_diameter = "2.8125984251968505 in"
youngs_modulus = "2100000 bar"
shear_modulus = "790000 bar"
density = "7.85 g/cm^3"
[bit]
diameter = "8.5039370078740166 in"
blades = 4
[rock]
intrinsic_specific_energy = "8702.2642638125526 psi"
cutting_force_ratio = "60 %"
contact_strength = "60000 kPa"
wearflat_length = "0.35 cm"
bit_constant = 1
[friction]
law = "exponential"
static = 0.9
kinetic = 0.5
decay = "0.15 s"
acts_on = "wearflat"
[damping]
model = "modal"
axial_ratio = "10 %"
torsional_ratio = 0.02
rigid_body_drag = "0 kN*s/m"
[model]
top = "hook"
axial_modes = "auto"
torsional_modes = "auto"
state_dependent_delay = true
velocity_weakening = true
regenerative = true
[analysis]
sdm_order = 1
steps_per_delay = "auto"
route = "exact"
"#;
        let (a, _) = Params::from_toml_str(&si).unwrap();
        let (b, _) = Params::from_toml_str(field).unwrap();
        // The field values are the SI ones converted exactly (17 significant digits).
        assert_ne!(
            numbers(&a),
            numbers(&b),
            "some value should differ in the last bits"
        );
        assert_same_to(&a, &b, 1e-12);
        // Exact-arithmetic field units: converting SI -> in and back is exact to 1e-12.
        let text = default_with(
            "inner_diameter = \"108.6 mm\"",
            "inner_diameter = \"4.2755905511811028 in\"",
        );
        let (c, _) = Params::from_toml_str(&text).unwrap();
        assert_same_to(&c, &a, 1e-12);
    }

    #[test]
    fn unit_independence_with_exact_factors() {
        // Values given as exact conversions of the SI ones, e.g. 1 psi = 6894.757293168... Pa:
        // 60e6 Pa = 60e6/6894.757293168361 psi. Build the field text from the SI numbers.
        let p = Params::default();
        let psi = 4.4482216152605 / 0.00064516;
        let lbft3 = 0.45359237 / 0.3048f64.powi(3);
        let s0 = &p.string.sections[0];
        let text = DEFAULT_TOML
            .replace(
                "youngs_modulus = \"210 GPa\"",
                &format!("youngs_modulus = \"{} psi\"", s0.youngs_modulus / psi),
            )
            .replace(
                "density = \"7850 kg/m^3\"",
                &format!("density = \"{} lb/ft^3\"", s0.density / lbft3),
            )
            .replace(
                "length = \"1000 m\"",
                &format!("length = \"{} ft\"", 1000.0 / 0.3048),
            )
            .replace(
                "intrinsic_specific_energy = \"60 MPa\"",
                &format!(
                    "intrinsic_specific_energy = \"{} ksi\"",
                    60e6 / psi / 1000.0
                ),
            );
        assert_ne!(text, DEFAULT_TOML);
        let (q, _) = Params::from_toml_str(&text).unwrap();
        assert_ne!(
            numbers(&q),
            numbers(&p),
            "some value should differ in the last bits"
        );
        assert_same_to(&q, &p, 1e-12);
    }

    #[test]
    fn integers_accepted_where_floats_expected() {
        let text = default_with("cutting_force_ratio = 0.6", "cutting_force_ratio = 1")
            .replace("length = \"1000 m\"", "length = 1000");
        let (p, _) = Params::from_toml_str(&text).unwrap();
        assert_eq!(p.rock.cutting_force_ratio, 1.0);
        assert_eq!(p.string.sections[0].length, 1000.0);
    }

    #[test]
    fn optional_keys() {
        // gravity, section names, decay for the constant law.
        let text = default_with("gravity = \"9.81 m/s^2\"\n", "")
            .replace("name = \"pipe\"\n", "")
            .replace("law = \"exponential\"", "law = \"constant\"")
            .replace("decay = \"0.15 s/rad\"\n", "");
        let (p, w) = Params::from_toml_str(&text).unwrap();
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(p.string.gravity, 9.81);
        assert_eq!(p.string.sections[0].name, "section 1");
        assert_eq!(p.string.sections[1].name, "BHA");
        assert_eq!(p.friction.law, FrictionLaw::Constant);
        assert_eq!(p.friction.decay, 0.0);
        // A decay given with the constant law is kept but warned about.
        let text = default_with("law = \"exponential\"", "law = \"constant\"");
        let (p, w) = Params::from_toml_str(&text).unwrap();
        assert_eq!(p.friction.decay, 0.15);
        assert!(w.len() == 1 && w[0].contains("friction.decay"), "{w:?}");
        // Not optional for the other laws.
        let e = toml_err(&default_with("decay = \"0.15 s/rad\"\n", ""));
        assert!(e.starts_with("missing key \"friction.decay\""), "{e}");
    }

    #[test]
    fn error_messages_name_key_value_and_what_is_accepted() {
        let e = err_of("rock.wearflat_length", "-1 mm");
        assert_eq!(
            e,
            "rock.wearflat_length = \"-1 mm\": must be a non-negative length; accepted units: \
             m, mm, cm, km, in, ft"
        );
        let e = toml_err(&default_with("intrinsic_specific_energy = ", "epsilon = "));
        assert_eq!(
            e,
            "unknown key \"rock.epsilon\"; accepted keys in [rock]: intrinsic_specific_energy, \
             cutting_force_ratio, contact_strength, wearflat_length, bit_constant"
        );
        let e = toml_err(&default_with("blades = 4\n", ""));
        assert_eq!(
            e,
            "missing key \"bit.blades\" (number of blades, an integer >= 1)"
        );
        let e = toml_err(&default_with(
            "inner_diameter = \"71.44 mm\"",
            "inner_diameter = \"7 in\"",
        ));
        assert_eq!(
            e,
            "string.section.2.inner_diameter = \"7 in\": must be smaller than outer_diameter = \
             \"6.75 in\""
        );
        let e = toml_err(&default_with(
            "radius = \"108 mm\"",
            "radius = \"108 furlong\"",
        ));
        assert_eq!(
            e,
            "bit.radius = \"108 furlong\": unknown unit \"furlong\" for a length; accepted: m, \
             mm, cm, km, in, ft"
        );
    }

    #[test]
    fn unknown_keys_everywhere() {
        for (old, new, key) in [
            ("[bit]\n", "[bit]\nshape = 1\n", "bit.shape"),
            ("[model]\n", "[model]\nfoo = 1\n", "model.foo"),
            ("[analysis]\n", "[analysis]\nbar = 1\n", "analysis.bar"),
            ("[friction]\n", "[friction]\nmu = 1\n", "friction.mu"),
            ("[string]\n", "[string]\nlen = 1\n", "string.len"),
            (
                "name = \"BHA\"",
                "name = \"BHA\"\nod = 1",
                "string.section.2.od",
            ),
            (
                "[damping]\n",
                "[damping]\naxial_rate = 1\n",
                "damping.axial_rate",
            ),
            ("[rock]\n", "[fluid]\nmud = 1\n[rock]\n", "fluid"),
        ] {
            let e = toml_err(&default_with(old, new));
            assert!(e.starts_with(&format!("unknown key \"{key}\"")), "{e}");
            assert!(e.contains("accepted keys"), "{e}");
        }
        let e = err_of("rock.epsilon", "70 MPa");
        assert!(e.starts_with("unknown key \"rock.epsilon\""), "{e}");
        let e = err_of("fluid.density", "1");
        assert!(e.contains("\"fluid.density\"") && e.contains("rock"), "{e}");
    }

    #[test]
    fn missing_keys_and_tables() {
        for (old, key) in [
            ("cutting_force_ratio = 0.6\n", "rock.cutting_force_ratio"),
            ("kinetic = 0.5\n", "friction.kinetic"),
            ("acts_on = \"wearflat\"\n", "friction.acts_on"),
            ("torsional_ratio = 0.02\n", "damping.torsional_ratio"),
            ("model = \"modal\"\n", "damping.model"),
            ("top = \"hook\"\n", "model.top"),
            ("regenerative = true\n", "model.regenerative"),
            ("steps_per_delay = \"auto\"\n", "analysis.steps_per_delay"),
            ("sdm_order = 1\n", "analysis.sdm_order"),
            (
                "density = \"7850 kg/m^3\"\n\n# -",
                "string.section.2.density",
            ),
            ("radius = \"108 mm\"\n", "bit.radius"),
        ] {
            let new = if old.ends_with("# -") { "\n# -" } else { "" };
            let e = toml_err(&default_with(old, new));
            assert!(e.starts_with(&format!("missing key \"{key}\" (")), "{e}");
        }
        let e = toml_err("[bit]\nradius = 1\nblades = 4\n");
        assert!(e.starts_with("missing key \"string\""), "{e}");
        let text = DEFAULT_TOML.split("[analysis]").next().unwrap();
        let e = toml_err(text);
        assert!(e.starts_with("missing key \"analysis\""), "{e}");
    }

    #[test]
    fn wrong_types_are_errors() {
        for (old, new, key) in [
            (
                "cutting_force_ratio = 0.6",
                "cutting_force_ratio = true",
                "rock.cutting_force_ratio",
            ),
            (
                "length = \"200 m\"",
                "length = \"long\"",
                "string.section.2.length",
            ),
            (
                "length = \"200 m\"",
                "length = [200]",
                "string.section.2.length",
            ),
            ("blades = 4", "blades = \"4\"", "bit.blades"),
            ("blades = 4", "blades = 4.0", "bit.blades"),
            ("blades = 4", "blades = 4.5", "bit.blades"),
            ("law = \"exponential\"", "law = 1", "friction.law"),
            (
                "law = \"exponential\"",
                "law = \"stribeck\"",
                "friction.law",
            ),
            (
                "acts_on = \"wearflat\"",
                "acts_on = \"total_wob\"",
                "friction.acts_on",
            ),
            ("model = \"modal\"", "model = \"coulomb\"", "damping.model"),
            ("top = \"hook\"", "top = \"free\"", "model.top"),
            (
                "regenerative = true",
                "regenerative = 1",
                "model.regenerative",
            ),
            (
                "regenerative = true",
                "regenerative = \"true\"",
                "model.regenerative",
            ),
            (
                "axial_modes = \"auto\"",
                "axial_modes = \"many\"",
                "model.axial_modes",
            ),
            ("sdm_order = 1", "sdm_order = 2", "analysis.sdm_order"),
            (
                "sdm_order = 1",
                "sdm_order = \"second\"",
                "analysis.sdm_order",
            ),
            ("sdm_order = 1", "sdm_order = 1.0", "analysis.sdm_order"),
            (
                "steps_per_delay = \"auto\"",
                "steps_per_delay = \"many\"",
                "analysis.steps_per_delay",
            ),
            (
                "steps_per_delay = \"auto\"",
                "steps_per_delay = 30.5",
                "analysis.steps_per_delay",
            ),
            ("name = \"BHA\"", "name = 2", "string.section.2.name"),
            (
                "gravity = \"9.81 m/s^2\"",
                "gravity = 1979-05-27",
                "string.gravity",
            ),
            ("radius = \"108 mm\"", "radius = \"108 MPa\"", "bit.radius"),
            (
                "decay = \"0.15 s/rad\"",
                "decay = \"0.15 rad/s\"",
                "friction.decay",
            ),
        ] {
            let e = toml_err(&default_with(old, new));
            assert!(e.starts_with(&format!("{key} = ")), "{new}: {e}");
        }
        // Structure: [string] section must be an array of tables; tables must be tables.
        let e = toml_err(
            &DEFAULT_TOML
                .replace("[rock]\n", "[rock_]\n")
                .replace("[bit]\n", "rock = 5\n[bit]\n"),
        );
        assert!(e.contains("rock"), "{e}");
        let e = Params::from_json_str(r#"{"string": {"section": 5}}"#)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("string.section = 5: expected an array"),
            "{e}"
        );
        let e = Params::from_json_str(r#"{"string": {"section": []}}"#)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("string.section: at least one section"), "{e}");
        let e = Params::from_json_str(r#"{"string": {"gravity": null}}"#)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("string.gravity = null"), "{e}");
        let e = Params::from_json_str("[1, 2]").unwrap_err().to_string();
        assert!(e.contains("table"), "{e}");
    }

    #[test]
    fn non_finite_values_are_errors() {
        for (old, new, key) in [
            (
                "cutting_force_ratio = 0.6",
                "cutting_force_ratio = inf",
                "rock.cutting_force_ratio",
            ),
            (
                "cutting_force_ratio = 0.6",
                "cutting_force_ratio = nan",
                "rock.cutting_force_ratio",
            ),
            (
                "contact_strength = \"60 MPa\"",
                "contact_strength = \"1e400 MPa\"",
                "rock.contact_strength",
            ),
            (
                "contact_strength = \"60 MPa\"",
                "contact_strength = \"NaN\"",
                "rock.contact_strength",
            ),
            (
                "rigid_body_drag = \"0 N*s/m\"",
                "rigid_body_drag = -inf",
                "damping.rigid_body_drag",
            ),
        ] {
            let e = toml_err(&default_with(old, new));
            assert!(
                e.starts_with(&format!("{key} = ")) && e.contains("not a finite number"),
                "{e}"
            );
        }
    }

    #[test]
    fn positivity_and_range_rules() {
        let positive = [
            "string.section.1.length",
            "string.section.2.outer_diameter",
            "string.section.1.youngs_modulus",
            "string.section.2.shear_modulus",
            "string.section.1.density",
            "bit.radius",
            "bit.diameter",
            "rock.intrinsic_specific_energy",
            "rock.cutting_force_ratio",
            "rock.contact_strength",
            "rock.bit_constant",
        ];
        for key in positive {
            let e = err_of(key, "0");
            assert!(
                e.starts_with(&format!("{key} = \"0\": must be a positive")),
                "{e}"
            );
            assert!(err_of(key, "-1").starts_with(&format!("{key} = ")));
        }
        let non_negative = [
            "string.gravity",
            "string.section.1.inner_diameter",
            "rock.wearflat_length",
            "friction.static",
            "friction.kinetic",
            "friction.decay",
            "damping.axial_ratio",
            "damping.torsional_ratio",
            "damping.rigid_body_drag",
        ];
        let p = Params::default();
        for key in non_negative {
            let e = err_of(key, "-0.001");
            assert!(
                e.starts_with(&format!("{key} = \"-0.001\": must be a non-negative")),
                "{e}"
            );
            if key != "friction.static" {
                assert!(p.with_override(key, "0").is_ok(), "{key} = 0");
            }
        }
        // Mass-proportional rates.
        let mp = Params::d0();
        for key in ["damping.axial_rate", "damping.torsional_rate"] {
            let e = mp.with_override(key, "-1 1/s").unwrap_err().to_string();
            assert!(e.starts_with(&format!("{key} = ")), "{e}");
            assert_eq!(
                mp.with_override(key, "0").unwrap().damping.model_name(),
                "mass-proportional"
            );
        }
        // Gaussian needs a positive decay.
        let g = p.with_override("friction.law", "gaussian").unwrap();
        assert_eq!(g.friction.law, FrictionLaw::Gaussian);
        let e = g
            .with_override("friction.decay", "0")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("friction.decay = \"0\": must be a positive angular velocity"),
            "{e}"
        );
        let g2 = g.with_override("friction.decay", "30 rpm").unwrap();
        assert!(rel_close(g2.friction.decay, std::f64::consts::PI, 1e-15));
        // kinetic <= static.
        let e = err_of("friction.kinetic", "0.95");
        assert_eq!(
            e,
            "friction.kinetic = \"0.95\": must not exceed friction.static = 0.9 (0 <= kinetic \
             <= static)"
        );
        assert!(p.with_override("friction.kinetic", "0.9").is_ok());
        // Integers.
        assert!(
            err_of("bit.blades", "0").starts_with("bit.blades = \"0\": must be an integer >= 1")
        );
        assert!(err_of("bit.blades", "4294967296").starts_with("bit.blades = "));
        assert!(err_of("model.torsional_modes", "0").starts_with("model.torsional_modes = "));
        assert!(err_of("model.torsional_modes", "201").contains("from 1 to 200"));
        assert!(err_of("model.axial_modes", "201").contains("from 0 to 200"));
        assert!(err_of("model.axial_modes", "-1").starts_with("model.axial_modes = "));
        assert_eq!(
            p.with_override("model.axial_modes", "0")
                .unwrap()
                .model
                .axial_modes,
            ModeCount::Fixed(0)
        );
        assert_eq!(
            p.with_override("model.axial_modes", "200")
                .unwrap()
                .model
                .axial_modes,
            ModeCount::Fixed(200)
        );
        assert_eq!(
            p.with_override("model.axial_modes", "auto")
                .unwrap()
                .model
                .axial_modes,
            ModeCount::Auto
        );
        assert!(err_of("analysis.route", "fast").contains("exact"));
        let e = err_of("analysis.steps_per_delay", "1");
        assert!(
            e.starts_with("analysis.steps_per_delay = \"1\": must be an integer >= 2"),
            "{e}"
        );
        assert_eq!(
            p.with_override("analysis.steps_per_delay", "2")
                .unwrap()
                .analysis
                .steps_per_delay,
            Some(2)
        );
        // Inner diameter equal to the outer one.
        let e = err_of("string.section.1.inner_diameter", "5 in");
        assert!(
            e.contains("must be smaller than outer_diameter = 0.127"),
            "{e}"
        );
    }

    #[test]
    fn bit_radius_or_diameter() {
        let e = toml_err(&default_with(
            "radius = \"108 mm\"",
            "radius = \"108 mm\"\ndiameter = \"216 mm\"",
        ));
        assert!(
            e.starts_with("bit.radius: give exactly one of bit.radius and bit.diameter"),
            "{e}"
        );
        assert!(e.contains("\"216 mm\""), "{e}");
        let e = toml_err(&default_with("radius = \"108 mm\"\n", ""));
        assert!(
            e.starts_with("missing key \"bit.radius\" (bit radius a, or give bit.diameter"),
            "{e}"
        );
        let p = Params::default()
            .with_override("bit.diameter", "8.5 in")
            .unwrap();
        assert_eq!(p.bit.radius, 0.10795);
        assert_eq!(p.bit.diameter(), 0.2159);
        let p = p.with_override("bit.radius", "4 in").unwrap();
        assert_eq!(p.bit.radius, 0.1016);
    }

    #[test]
    fn poisson_ratio_out_of_range_is_only_a_warning() {
        let text = default_with(
            "shear_modulus = \"79 GPa\"\n# Density ρ [kg/m³], steel, without",
            "shear_modulus = \"60 GPa\"\n# Density ρ [kg/m³], steel, without",
        );
        let (p, w) = Params::from_toml_str(&text).unwrap();
        assert_eq!(p.string.sections[0].shear_modulus, 60e9);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("string.section.1: Poisson ratio"),
            "{}",
            w[0]
        );
        assert!(w[0].contains("0.7500"), "{}", w[0]);
        let (_, w) = Params::default()
            .with_overrides(&[("string.section.BHA.shear_modulus", "110 GPa")])
            .unwrap();
        assert!(
            w.len() == 1 && w[0].starts_with("string.section.2:"),
            "{w:?}"
        );
        let (_, w) = Params::default()
            .with_overrides(&[("string.section.2.name", "pipe")])
            .unwrap();
        assert!(w.len() == 1 && w[0].contains("used twice"), "{w:?}");
    }

    #[test]
    fn syntax_errors_carry_line_and_column() {
        let e = Params::from_toml_str("[rock]\nfoo = = 1\n").unwrap_err();
        match &e {
            ParamError::TomlSyntax { line, column, .. } => assert_eq!((*line, *column), (2, 7)),
            other => panic!("{other}"),
        }
        assert!(e
            .to_string()
            .starts_with("TOML syntax error at line 2, column 7: "));
        assert!(!e.to_string().contains('\n'));
        let e = Params::from_toml_str("[a]\nx = 1\n[a]\n").unwrap_err();
        assert!(matches!(e, ParamError::TomlSyntax { line: 3, .. }), "{e}");
        let e = Params::from_json_str("{\n  \"string\": {,\n}").unwrap_err();
        assert!(
            matches!(
                e,
                ParamError::JsonSyntax {
                    line: 2,
                    column: 14,
                    ..
                }
            ),
            "{e}"
        );
        assert!(
            e.to_string()
                .starts_with("JSON syntax error at line 2, column 14: "),
            "{e}"
        );
    }

    #[test]
    fn overrides_set_values_and_revalidate() {
        let p = Params::default();
        let q = p
            .with_override("rock.intrinsic_specific_energy", "70 MPa")
            .unwrap();
        assert_eq!(q.rock.intrinsic_specific_energy, 70e6);
        let mut expected = p.clone();
        expected.rock.intrinsic_specific_energy = 70e6;
        assert_eq!(q, expected);
        let q = p.with_override("damping.axial_ratio", "0.2").unwrap();
        assert_eq!(
            q.damping,
            Damping::Modal {
                axial_ratio: 0.2,
                torsional_ratio: 0.02,
                rigid_body_drag: 0.0
            }
        );
        let q = p.with_override("model.top", "constant-velocity").unwrap();
        assert_eq!(q.model.top, TopBoundary::ConstantVelocity);
        let q = p
            .with_override("string.section.1.outer_diameter", "7 in")
            .unwrap();
        assert_eq!(q.string.sections[0].outer_diameter, 0.1778);
        let q = p
            .with_override("string.section.BHA.length", "150 m")
            .unwrap();
        assert_eq!(q.string.sections[1].length, 150.0);
        let q = p
            .with_override("string.section.bha.length", "150 m")
            .unwrap();
        assert_eq!(q.string.sections[1].length, 150.0);
        let q = p
            .with_override("string.section.pipe.name", "drill pipe")
            .unwrap();
        assert_eq!(q.string.sections[0].name, "drill pipe");
        let q = p.with_override("string.section.1.name", "42").unwrap();
        assert_eq!(q.string.sections[0].name, "42");
        let q = p.with_override("model.regenerative", "false").unwrap();
        assert!(!q.model.regenerative);
        let q = p
            .with_override("analysis.sdm_order", "zeroth-original")
            .unwrap();
        assert_eq!(q.analysis.sdm_order, SdmOrder::ZerothOriginal);
        let q = p.with_override("analysis.sdm_order", "0").unwrap();
        assert_eq!(q.analysis.sdm_order, SdmOrder::ZerothUpdated);
        let q = q.with_override("analysis.sdm_order", "1").unwrap();
        assert_eq!(q.analysis.sdm_order, SdmOrder::First);
        let q = p.with_override("analysis.steps_per_delay", "40").unwrap();
        assert_eq!(q.analysis.steps_per_delay, Some(40));
        let q = q.with_override("analysis.steps_per_delay", "auto").unwrap();
        assert_eq!(q.analysis.steps_per_delay, None);
        let q = p
            .with_override("friction.static_coefficient", "0.8")
            .unwrap();
        assert_eq!(q.friction.static_coefficient, 0.8);
        let q = p
            .with_override("friction.acts_on", "\"total-wob\"")
            .unwrap();
        assert_eq!(q.friction.acts_on, FrictionActsOn::TotalWob);
        let q = p.with_override("string.gravity", "0").unwrap();
        assert_eq!(q.string.gravity, 0.0);
        // Re-validation: the BHA ID cannot exceed its OD.
        let e = err_of("string.section.2.inner_diameter", "7 in");
        assert_eq!(
            e,
            "string.section.2.inner_diameter = \"7 in\": must be smaller than outer_diameter = \
             0.17145"
        );
        let e = err_of("string.section.BHA.outer_diameter", "2 in");
        assert!(
            e.starts_with("string.section.2.inner_diameter = 0.07144: must be smaller"),
            "{e}"
        );
        // Bad addresses.
        let e = err_of("string.section.3.length", "1 m");
        assert!(e.contains("1 = pipe, 2 = BHA"), "{e}");
        let e = err_of("string.section.0.length", "1 m");
        assert!(
            e.starts_with("string.section.0.length: no single section"),
            "{e}"
        );
        let e = err_of("string.section.collar.length", "1 m");
        assert!(e.contains("\"collar\""), "{e}");
        let e = err_of("string.section.1.od", "1 m");
        assert!(e.starts_with("unknown key \"string.section.1.od\""), "{e}");
        let e = err_of("string.section.1", "1 m");
        assert!(
            e.starts_with("string.section.1: write string.section."),
            "{e}"
        );
        let e = err_of("rock", "1");
        assert!(e.starts_with("rock: name a single value"), "{e}");
        let e = err_of("rock.wearflat_length.x", "1");
        assert!(
            e.starts_with("rock.wearflat_length.x: name a single value"),
            "{e}"
        );
        // Overrides leave the original untouched.
        assert_eq!(p, Params::default());
    }

    #[test]
    fn switching_damping_model_by_overrides() {
        let p = Params::default();
        let e = p
            .with_override("damping.model", "mass-proportional")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("missing key \"damping.axial_rate\""), "{e}");
        let (q, _) = p
            .with_overrides(&[
                ("damping.model", "mass-proportional"),
                ("damping.axial_rate", "0.5 1/s"),
                ("damping.torsional_rate", "0.5 s⁻¹"),
                ("rock.wearflat_length", "1.2 mm"),
                ("friction.static", "0.8"),
                ("friction.decay", "0.9 s/rad"),
                ("model.axial_modes", "2"),
                ("model.torsional_modes", "2"),
                ("analysis.route", "modal"),
            ])
            .unwrap();
        assert_eq!(q, Params::d0());
        let (back, _) = q
            .with_overrides(&[
                ("damping.model", "modal"),
                ("damping.axial_ratio", "0.1"),
                ("damping.torsional_ratio", "0.02"),
                ("damping.rigid_body_drag", "0"),
            ])
            .unwrap();
        assert_eq!(back.damping, p.damping);
        let e = p
            .with_override("damping.model", "coulomb")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("damping.model = \"coulomb\": unknown damping model"),
            "{e}"
        );
    }

    #[test]
    fn from_path_chooses_by_extension() {
        let dir =
            std::env::temp_dir().join(format!("drillstab_params_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let toml_path = dir.join("p.toml");
        let json_path = dir.join("p.JSON");
        let yaml_path = dir.join("p.yaml");
        let bad_path = dir.join("bad.toml");
        std::fs::write(&toml_path, DEFAULT_TOML).unwrap();
        std::fs::write(&json_path, Params::d0().to_json_string()).unwrap();
        std::fs::write(&yaml_path, "a: 1").unwrap();
        std::fs::write(&bad_path, default_with("blades = 4", "blades = 0")).unwrap();
        assert_eq!(Params::from_path(&toml_path).unwrap().0, Params::default());
        assert_eq!(Params::from_path(&json_path).unwrap().0, Params::d0());
        let e = Params::from_path(&yaml_path).unwrap_err();
        assert!(matches!(e, ParamError::UnknownFormat { .. }));
        assert!(e.to_string().contains(".toml, .json"));
        let e = Params::from_path(&bad_path).unwrap_err().to_string();
        assert!(
            e.contains("bad.toml: bit.blades = 0: must be an integer >= 1"),
            "{e}"
        );
        let e = Params::from_path(&dir.join("missing.toml")).unwrap_err();
        assert!(matches!(e, ParamError::Io { .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn friction_laws() {
        let f = Params::default().friction;
        // μ(ω) = 0.5 + 0.4 exp(−0.15 ω)
        assert_eq!(f.coefficient(0.0), 0.9);
        assert!(rel_close(
            f.coefficient(10.0),
            0.5 + 0.4 * (-1.5f64).exp(),
            1e-15
        ));
        assert_eq!(f.coefficient(-10.0), f.coefficient(10.0));
        assert!(rel_close(
            f.slope(10.0),
            -0.15 * 0.4 * (-1.5f64).exp(),
            1e-15
        ));
        // Finite-difference check of the slope for both weakening laws.
        let mut g = f.clone();
        g.law = FrictionLaw::Gaussian;
        g.decay = 3.0;
        assert!(rel_close(
            g.coefficient(3.0),
            0.5 + 0.4 * (-1.0f64).exp(),
            1e-15
        ));
        for law in [&f, &g] {
            let w = 2.0;
            let h = 1e-6;
            let fd = (law.coefficient(w + h) - law.coefficient(w - h)) / (2.0 * h);
            assert!(
                rel_close(law.slope(w), fd, 1e-7),
                "{} vs {fd}",
                law.slope(w)
            );
        }
        let mut c = f.clone();
        c.law = FrictionLaw::Constant;
        assert_eq!(c.coefficient(0.0), 0.5);
        assert_eq!(c.slope(3.0), 0.0);
    }

    #[test]
    fn enum_names() {
        assert_eq!(FrictionLaw::Gaussian.to_string(), "gaussian");
        assert_eq!(FrictionActsOn::TotalWob.to_string(), "total-wob");
        assert_eq!(
            TopBoundary::ConstantVelocity.to_string(),
            "constant-velocity"
        );
        assert_eq!(SdmOrder::ZerothUpdated.to_string(), "zeroth-updated");
        assert_eq!(Params::d0().damping.model_name(), "mass-proportional");
        let text = default_with("sdm_order = 1", "sdm_order = \"zeroth\"");
        let (p, _) = Params::from_toml_str(&text).unwrap();
        assert_eq!(p.analysis.sdm_order, SdmOrder::ZerothUpdated);
        let text = default_with("sdm_order = 1", "sdm_order = 0");
        let (p, _) = Params::from_toml_str(&text).unwrap();
        assert_eq!(p.analysis.sdm_order, SdmOrder::ZerothUpdated);
        let text = default_with("steps_per_delay = \"auto\"", "steps_per_delay = 64");
        let (p, _) = Params::from_toml_str(&text).unwrap();
        assert_eq!(p.analysis.steps_per_delay, Some(64));
    }
}
