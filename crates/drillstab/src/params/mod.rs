//! Model parameters: plain SI structs, read from TOML or JSON files with units.
//!
//! The file layout is the one of [`DEFAULT_TOML`] (the REC set of docs/parameters.md#the-default-set-rec), which is also
//! the commented template that `drillstab params` prints. TOML and JSON files have the same
//! structure. Every quantity is either a plain number in SI units or a string with a unit
//! (`"5 in"`, `"60 MPa"`, see [`crate::units`]).
//!
//! There is one parsing and validation path: a file (TOML or JSON) and an override
//! ([`Params::with_override`]) both become a `toml::Value` tree, which the serde-derived
//! structs below deserialize (each field declares its unit dimension and sign in its
//! `deserialize_with` attribute, see `de`); `validate` then checks what involves more
//! than one field. Errors always name the key path, the offending value and what is
//! accepted.

use std::fmt;
use std::path::Path;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};
use thiserror::Error;
use toml::Value;

use crate::units::Dimension;

mod de;
#[cfg(test)]
mod tests;

use de::{at, show, Cond};

/// The embedded default parameter file: the REC set of docs/parameters.md#the-default-set-rec, fully commented.
pub const DEFAULT_TOML: &str = include_str!("../default_params.toml");

/// The largest accepted number of axial or torsional trial functions.
pub const MAX_MODES: usize = 200;

// ------------------------------------------------------------------------------------------
// The parameter structs (SI units throughout). The serde names are the file keys.
// ------------------------------------------------------------------------------------------

/// All model and analysis parameters, in SI units.
///
/// The derived `Deserialize` reads the file layout but does not run `validate`; use
/// [`Params::from_toml_str`], [`Params::from_json_str`] or [`Params::from_path`] for input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// The drill string.
    pub string: DrillString,
    /// The bit.
    pub bit: Bit,
    /// The rock.
    pub rock: Rock,
    /// The wearflat friction.
    pub friction: Friction,
    /// The structural damping.
    pub damping: Damping,
    /// Model switches and truncation.
    pub model: ModelOptions,
    /// Numerical analysis settings.
    pub analysis: Analysis,
    /// The top drive and its speed controller (optional table `[top_drive]`, default the
    /// ideal speed source; written out only when it is not ideal).
    #[serde(default, skip_serializing_if = "TopDrive::is_ideal")]
    pub top_drive: TopDrive,
}

/// The drill string: piecewise-constant sections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrillString {
    /// Gravitational acceleration g [m/s²], ≥ 0 (optional key, default 9.81).
    #[serde(
        default = "de::standard_gravity",
        deserialize_with = "de::acceleration_nonneg"
    )]
    pub gravity: f64,
    /// Key `section` (`[[string.section]]`), at least one: from the top (x = 0, the rig) down
    /// to the bit. Section 1 is the drill pipe, the last one the BHA
    /// (docs/model.md#conventions-and-notation).
    #[serde(rename = "section", deserialize_with = "de::sections")]
    pub sections: Vec<Section>,
}

/// One uniform section of the string.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Name, used in messages and override keys (optional key, default "section N").
    #[serde(default)]
    pub name: String,
    /// Length \[m\], > 0.
    #[serde(deserialize_with = "de::length_pos")]
    pub length: f64,
    /// Outer diameter OD \[m\], > 0.
    #[serde(deserialize_with = "de::length_pos")]
    pub outer_diameter: f64,
    /// Inner diameter ID \[m\], 0 ≤ ID < OD; 0 = solid section.
    #[serde(deserialize_with = "de::length_nonneg")]
    pub inner_diameter: f64,
    /// Young's modulus E \[Pa\], > 0.
    #[serde(deserialize_with = "de::pressure_pos")]
    pub youngs_modulus: f64,
    /// Shear modulus G \[Pa\], > 0 (ν = E/(2G) − 1 outside (0, 0.5) is a warning).
    #[serde(deserialize_with = "de::pressure_pos")]
    pub shear_modulus: f64,
    /// Density ρ [kg/m³], > 0.
    #[serde(deserialize_with = "de::density_pos")]
    pub density: f64,
}

/// The bit. Files give `radius` or `diameter` (= 2a), not both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "de::BitFile")]
pub struct Bit {
    /// Radius a \[m\], > 0.
    pub radius: f64,
    /// Number of blades N, ≥ 1.
    pub blades: u32,
}

/// Rock and bit–rock interaction constants (docs/model.md#bit-rock-law).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rock {
    /// Intrinsic specific energy ε \[Pa\], > 0.
    #[serde(deserialize_with = "de::pressure_pos")]
    pub intrinsic_specific_energy: f64,
    /// Cutting-force ratio ζ [-], > 0.
    #[serde(deserialize_with = "de::number_pos")]
    pub cutting_force_ratio: f64,
    /// Contact strength σ \[Pa\], > 0.
    #[serde(deserialize_with = "de::pressure_pos")]
    pub contact_strength: f64,
    /// Wearflat length ℓ \[m\], ≥ 0, the total over all blades.
    #[serde(deserialize_with = "de::length_nonneg")]
    pub wearflat_length: f64,
    /// Bit constant γ [-], > 0.
    #[serde(deserialize_with = "de::number_pos")]
    pub bit_constant: f64,
}

/// Defines a enum of named values: the names used in files (each written once here),
/// `CHOICES`, `as_str`, `Display`, and serde as the name (accepted names listed on error).
macro_rules! named_enum {
    ($(#[$m:meta])* $T:ident ($what:literal) {
        $($(#[$vm:meta])* $V:ident = $name:literal,)*
    }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $T { $($(#[$vm])* $V,)* }

        impl $T {
            /// The names used in files and on the command line.
            pub const CHOICES: &'static [(&'static str, $T)] = &[$(($name, $T::$V)),*];
            /// The name used in files and on the command line.
            pub fn as_str(self) -> &'static str {
                match self { $($T::$V => $name,)* }
            }
        }

        impl fmt::Display for $T {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl Serialize for $T {
            fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
                s.serialize_str(self.as_str())
            }
        }

        impl<'de> Deserialize<'de> for $T {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
                de::choice(d, Self::CHOICES, $what)
            }
        }
    };
}

named_enum! {
    /// The velocity-weakening law μ(ω) (docs/model.md#velocity-weakening-friction).
    FrictionLaw("friction law") {
        /// μ_c + (μ_s − μ_c) exp(−γ_v |ω|)
        Exponential = "exponential",
        /// μ_c + (μ_s − μ_c) exp(−(ω/ω_s)²)
        Gaussian = "gaussian",
        /// μ_c
        Constant = "constant",
    }
}

named_enum! {
    /// Which normal force the wearflat friction acts on (docs/model.md#velocity-weakening-friction).
    FrictionActsOn("normal force for the friction torque") {
        /// T_f = ½ a γ μ W_f (Richard / Detournay; the default).
        Wearflat = "wearflat",
        /// T_f = ½ a γ μ W (total weight on bit).
        TotalWob = "total-wob",
    }
}

/// Wearflat friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// The friction law μ(Ω).
    pub law: FrictionLaw,
    /// μ_s [-], ≥ 0 (key `static`).
    #[serde(rename = "static", deserialize_with = "de::number_nonneg")]
    pub static_coefficient: f64,
    /// μ_c [-], 0 ≤ μ_c ≤ μ_s (key `kinetic`).
    #[serde(rename = "kinetic", deserialize_with = "de::number_nonneg")]
    pub kinetic_coefficient: f64,
    /// Key `decay`. Exponential: γ_v [s/rad] ≥ 0; Gaussian: ω_s [rad/s] > 0; Constant:
    /// ignored (optional, 0 when omitted). Its unit depends on the law: checked in `validate`.
    #[serde(default, deserialize_with = "de::decay")]
    pub decay: f64,
    /// Which WOB the friction acts on (wearflat or total).
    pub acts_on: FrictionActsOn,
}

/// Structural damping (docs/model.md#modelling-choices-and-limits). In files a table with
/// `model` = the variant name and the variant's fields, all ≥ 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", try_from = "de::DampingFile")]
pub enum Damping {
    /// Constant modal damping ratios [-] and a rigid-body drag [N·s/m].
    Modal {
        /// ζ_a, the modal damping ratio of every axial mode [-].
        axial_ratio: f64,
        /// ζ_t, the modal damping ratio of every torsional mode [-].
        torsional_ratio: f64,
        /// c_r, the rigid-body drag [N·s/m].
        rigid_body_drag: f64,
    },
    /// c_a = α_a ρA, c_t = α_t ρJ; rates in 1/s.
    MassProportional {
        /// α_a [1/s].
        axial_rate: f64,
        /// α_t [1/s].
        torsional_rate: f64,
    },
    /// Rayleigh damping with a field equation: mass-proportional rates α [1/s] on the
    /// absolute velocity plus stiffness-proportional (Kelvin–Voigt) rates β \[s\], i.e.
    /// ρA u_tt + α ρA u_t − ((1 + β ∂_t) EA u_x)_x = 0 (β alone: stiffness-proportional).
    Rayleigh {
        /// α_a, the axial mass-proportional rate [1/s].
        axial_mass_rate: f64,
        /// α_t, the torsional mass-proportional rate [1/s].
        torsional_mass_rate: f64,
        /// β_a, the axial stiffness-proportional rate \[s\].
        axial_stiffness_rate: f64,
        /// β_t, the torsional stiffness-proportional rate \[s\].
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

    /// The name used in files: "modal", "mass-proportional" or "rayleigh".
    pub fn model_name(&self) -> &'static str {
        de::DAMPING_MODELS[match self {
            Damping::Modal { .. } => 0,
            Damping::MassProportional { .. } => 1,
            Damping::Rayleigh { .. } => 2,
        }]
        .0
    }
}

/// A number of trial functions: fixed, or chosen from the frequency band of the answer.
/// In files `"auto"` or an integer.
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

impl fmt::Display for ModeCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModeCount::Auto => f.write_str("auto"),
            ModeCount::Fixed(n) => write!(f, "{n}"),
        }
    }
}

impl Serialize for ModeCount {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        de::auto_or(&self.fixed(), s)
    }
}

named_enum! {
    /// How the stability boundary (W0_max, threshold, rightmost roots) is computed.
    Route("stability route") {
        /// The scalar characteristic function of the bit loop with the bit receptances of the
        /// continuous string (no mode count).
        Exact = "exact",
        /// The same function with the receptances of the finite-mode (Galerkin) model.
        Modal = "modal",
    }
}

named_enum! {
    /// Top boundary condition (docs/model.md#top-boundary-conditions).
    TopBoundary("top boundary condition") {
        /// Constant hook load, free top (the seed's model).
        Hook = "hook",
        /// Top moves at constant velocity (previous literature).
        ConstantVelocity = "constant-velocity",
        /// 2-DOF lumped limit (docs/model.md#top-boundary-conditions).
        Lumped = "lumped",
    }
}

named_enum! {
    /// The top drive's speed controller (docs/model.md#the-top-drive-in-the-loop).
    Controller("top-drive controller") {
        /// The rotary speed is imposed exactly: a clamped top for every perturbation.
        Ideal = "ideal",
        /// A PI speed loop with the gains given.
        Pi = "pi",
        /// A PI speed loop tuned to absorb torsional waves at the tuning frequency.
        SoftSpeed = "soft-speed",
        /// Torque feedback that makes the top a matched damper for torsional waves.
        ZTorque = "z-torque",
    }
}

/// The top drive and its speed controller, as given (docs/model.md#the-top-drive-in-the-loop).
/// Every key but `controller` is optional; `crate::boundary` resolves the defaults and
/// the gains that the soft-speed and z-torque rules derive from the string.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopDrive {
    /// The speed controller (default "ideal").
    #[serde(default = "de::ideal_controller")]
    pub controller: Controller,
    /// J_td [kg·m²] ≥ 0: top drive and gearbox, referred to the string.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "de::inertia"
    )]
    pub inertia: Option<f64>,
    /// k_p [N·m·s/rad] ≥ 0 (`pi` only; derived by soft-speed and z-torque).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "de::rotational_damping"
    )]
    pub proportional_gain: Option<f64>,
    /// k_i [N·m/rad] ≥ 0 (`pi` only; derived by soft-speed and z-torque).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "de::rotational_stiffness"
    )]
    pub integral_gain: Option<f64>,
    /// f_tune \[Hz\] > 0 (soft-speed, z-torque): default the string's first torsional frequency.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "de::frequency"
    )]
    pub tuning_frequency: Option<f64>,
    /// T_max [N·m] > 0: the motor's torque limit (simulation).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "de::max_torque"
    )]
    pub max_torque: Option<f64>,
}

impl Default for TopDrive {
    fn default() -> Self {
        Self {
            controller: Controller::Ideal,
            inertia: None,
            proportional_gain: None,
            integral_gain: None,
            tuning_frequency: None,
            max_torque: None,
        }
    }
}

impl TopDrive {
    /// The ideal speed source (today's clamped torsional top).
    pub fn is_ideal(&self) -> bool {
        self.controller == Controller::Ideal
    }
}

/// Model switches and truncation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelOptions {
    /// The boundary condition at the top of the string.
    pub top: TopBoundary,
    /// n_a, "auto" or 0..=[`MAX_MODES`]
    #[serde(deserialize_with = "de::modes::<0, _>")]
    pub axial_modes: ModeCount,
    /// n_t, "auto" or 1..=[`MAX_MODES`]
    #[serde(deserialize_with = "de::modes::<1, _>")]
    pub torsional_modes: ModeCount,
    /// Keep the state-dependent part of the delay.
    #[serde(deserialize_with = "de::flag")]
    pub state_dependent_delay: bool,
    /// Keep the friction's μ'(Ω).
    #[serde(deserialize_with = "de::flag")]
    pub velocity_weakening: bool,
    /// Keep the regenerative (delayed) depth of cut.
    #[serde(deserialize_with = "de::flag")]
    pub regenerative: bool,
}

/// Order of the semi-discretization: the engine's [`crate::dde::Order`]
/// (docs/model.md#the-modal-route-and-semi-discretization). In files 1 or "first", 0 or
/// "zeroth" / "zeroth-updated", "zeroth-original".
pub use crate::dde::Order as SdmOrder;

/// The SDM order names accepted in files (`zeroth` is an alias of `zeroth-updated`).
const SDM_ORDER_CHOICES: &[(&str, SdmOrder)] = &[
    ("first", SdmOrder::First),
    ("zeroth", SdmOrder::ZerothUpdated),
    ("zeroth-updated", SdmOrder::ZerothUpdated),
    ("zeroth-original", SdmOrder::ZerothOriginal),
];

impl Serialize for SdmOrder {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for SdmOrder {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        de::sdm_order(d, SDM_ORDER_CHOICES)
    }
}

/// Numerical analysis settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Analysis {
    /// The order of the semi-discretization.
    pub sdm_order: SdmOrder,
    /// k = steps per nominal delay, ≥ 2; None = "auto" (docs/model.md#the-modal-route-and-semi-discretization).
    #[serde(serialize_with = "de::auto_or", deserialize_with = "de::steps")]
    pub steps_per_delay: Option<usize>,
    /// The route of the stability boundary (optional key, default "exact").
    #[serde(default = "de::exact_route")]
    pub route: Route,
}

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

// ------------------------------------------------------------------------------------------
// Errors.
// ------------------------------------------------------------------------------------------

/// A parameter file or override that cannot be used. The message always names the key path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    #[error("TOML syntax error at line {line}, column {column}: {message}")]
    /// The TOML text does not parse.
    TomlSyntax {
        /// Line of the error (1-based).
        line: usize,
        /// Column of the error (1-based).
        column: usize,
        /// The parser message.
        message: String,
    },
    #[error("JSON syntax error at line {line}, column {column}: {message}")]
    /// The JSON text does not parse.
    JsonSyntax {
        /// Line of the error (1-based).
        line: usize,
        /// Column of the error (1-based).
        column: usize,
        /// The parser message.
        message: String,
    },
    #[error("cannot read parameter file \"{path}\": {message}")]
    /// The parameter file cannot be read.
    Io {
        /// The file path.
        path: String,
        /// The I/O error message.
        message: String,
    },
    #[error("parameter file \"{path}\": unknown file type; accepted extensions: .toml, .json")]
    /// The file extension is neither `.toml` nor `.json`.
    UnknownFormat {
        /// The file path.
        path: String,
    },
    #[error("{path}: {source}")]
    /// An error in a parameter file, with the file path.
    InFile {
        /// The file path.
        path: String,
        /// The error in the file.
        source: Box<ParamError>,
    },
    #[error("unknown key \"{key}\"; accepted keys {place}: {accepted}")]
    /// A key that is not accepted at its place.
    UnknownKey {
        /// The unknown key.
        key: String,
        /// Where the key was found.
        place: String,
        /// The keys accepted there.
        accepted: String,
    },
    #[error("missing key \"{key}\" ({what})")]
    /// A required key is missing.
    MissingKey {
        /// The missing key.
        key: String,
        /// What the key describes.
        what: String,
    },
    #[error("{key} = {value}: {reason}")]
    /// A value that is out of range or of the wrong kind.
    InvalidValue {
        /// The key path.
        key: String,
        /// The value, as given.
        value: String,
        /// Why it is not accepted.
        reason: String,
    },
    #[error("{key}: {reason}")]
    /// An inconsistent parameter set (a rule across keys).
    Invalid {
        /// The key path.
        key: String,
        /// Why it is not accepted.
        reason: String,
    },
}

type Result<T> = std::result::Result<T, ParamError>;

/// Parameters and the warnings found while validating them.
type Parsed = (Params, Vec<String>);

// ------------------------------------------------------------------------------------------
// Validation: the checks that involve more than one field.
// ------------------------------------------------------------------------------------------

/// Deserializes the value tree of a file or of overrides and validates the result.
/// `loose`: strings are read as whatever the key expects (command-line text).
fn parse_tree(root: &Value, loose: bool) -> Result<Parsed> {
    if !root.is_table() {
        return Err(ParamError::Invalid {
            key: "(top level)".to_string(),
            reason: "a parameter file must be a table of tables".to_string(),
        });
    }
    let mut p = de::deserialize(root, loose)?;
    let warnings = validate(&mut p, root)?;
    Ok((p, warnings))
}

/// The checks after deserialization: every one that involves more than one field, the
/// defaults that depend on other keys, and the warnings. `root` is the value tree the
/// parameters came from, so that messages show the values as written.
fn validate(p: &mut Params, root: &Value) -> Result<Vec<String>> {
    let shown = |key: &str| at(root, key).map_or_else(|| "?".to_string(), show);
    let invalid = |key: &str, reason: String| ParamError::InvalidValue {
        key: key.to_string(),
        value: shown(key),
        reason,
    };
    let mut warnings = Vec::new();
    for (i, s) in p.string.sections.iter_mut().enumerate() {
        let key = format!("string.section.{}", i + 1);
        if at(root, &format!("{key}.name")).is_none() {
            s.name = format!("section {}", i + 1);
        }
        if s.inner_diameter >= s.outer_diameter {
            let reason = format!(
                "must be smaller than outer_diameter = {}",
                shown(&format!("{key}.outer_diameter"))
            );
            return Err(invalid(&format!("{key}.inner_diameter"), reason));
        }
        let nu = s.poisson_ratio();
        if !(nu > 0.0 && nu < 0.5) {
            warnings.push(format!(
                "{key}: Poisson ratio ν = E/(2G) − 1 = {nu:.4} is outside (0, 0.5); check \
                 youngs_modulus and shear_modulus"
            ));
        }
    }
    let sections = &p.string.sections;
    for (i, a) in sections.iter().enumerate() {
        if sections[..i].iter().any(|b| b.name == a.name) {
            warnings.push(format!(
                "string.section.{}: section name \"{}\" is used twice; address it by index",
                i + 1,
                a.name
            ));
        }
    }
    match (at(root, "bit.radius"), at(root, "bit.diameter")) {
        (Some(r), Some(d)) => {
            return Err(ParamError::Invalid {
                key: "bit.radius".into(),
                reason: format!(
                    "give exactly one of bit.radius and bit.diameter, not both (radius = {}, \
                     diameter = {})",
                    show(r),
                    show(d)
                ),
            })
        }
        (None, None) => {
            return Err(ParamError::MissingKey {
                key: "bit.radius".into(),
                what: format!(
                    "bit radius a, or give bit.diameter instead; {}",
                    de::cond_phrase(Cond::Positive, Dimension::Length)
                ),
            })
        }
        _ => {}
    }
    let f = &mut p.friction;
    if f.kinetic_coefficient > f.static_coefficient {
        let reason = format!(
            "must not exceed friction.static = {} (0 <= kinetic <= static)",
            shown("friction.static")
        );
        return Err(invalid("friction.kinetic", reason));
    }
    // The unit of the decay depends on the law.
    let (dim, cond, what) = match f.law {
        FrictionLaw::Exponential => (
            Dimension::InverseAngularVelocity,
            Cond::NonNegative,
            "velocity-weakening rate γ_v of the exponential law",
        ),
        FrictionLaw::Gaussian => (
            Dimension::AngularVelocity,
            Cond::Positive,
            "speed scale ω_s of the gaussian law",
        ),
        FrictionLaw::Constant => (Dimension::Dimensionless, Cond::NonNegative, ""),
    };
    match at(root, "friction.decay") {
        None if f.law == FrictionLaw::Constant => f.decay = 0.0,
        None => {
            return Err(ParamError::MissingKey {
                key: "friction.decay".into(),
                what: format!("{what}; {}", de::cond_phrase(cond, dim)),
            })
        }
        Some(raw) if f.law == FrictionLaw::Constant => {
            // either unit is fine: the value is ignored
            let q = |dim| de::quantity(raw, dim, Cond::NonNegative);
            f.decay = q(Dimension::InverseAngularVelocity)
                .or_else(|_| q(Dimension::AngularVelocity))
                .map_err(|reason| invalid("friction.decay", reason))?;
            if f.decay != 0.0 {
                warnings.push(format!(
                    "friction.decay = {}: ignored by the constant friction law",
                    show(raw)
                ));
            }
        }
        Some(raw) => {
            f.decay =
                de::quantity(raw, dim, cond).map_err(|reason| invalid("friction.decay", reason))?
        }
    }
    check_top_drive(&p.top_drive, root, &mut warnings)?;
    check_derived(p)?;
    Ok(warnings)
}

/// The keys of `[top_drive]` that each controller reads (the rest are refused or warned).
fn check_top_drive(t: &TopDrive, root: &Value, warnings: &mut Vec<String>) -> Result<()> {
    let given = |k: &str| at(root, &format!("top_drive.{k}")).map(show);
    let name = t.controller.as_str();
    let gains = ["proportional_gain", "integral_gain"];
    match t.controller {
        Controller::Ideal => {
            for k in [
                "inertia",
                gains[0],
                gains[1],
                "tuning_frequency",
                "max_torque",
            ] {
                if let Some(v) = given(k) {
                    warnings.push(format!(
                        "top_drive.{k} = {v}: ignored with top_drive.controller = \"ideal\" \
                         (the rotary speed is imposed exactly)"
                    ));
                }
            }
        }
        Controller::Pi => {
            if t.proportional_gain == Some(0.0) {
                return Err(ParamError::InvalidValue {
                    key: "top_drive.proportional_gain".into(),
                    value: given("proportional_gain").unwrap_or_default(),
                    reason: "a PI speed loop without proportional gain leaves the top drive's \
                             own mode J_td λ² + k_i = 0 undamped; accepted: a positive \
                             rotational damping, e.g. \"10000 N*m*s/rad\""
                        .into(),
                });
            }
            if let Some(v) = given("tuning_frequency") {
                warnings.push(format!(
                    "top_drive.tuning_frequency = {v}: ignored by controller = \"pi\" (the \
                     gains are given); it tunes \"soft-speed\" and \"z-torque\""
                ));
            }
        }
        Controller::SoftSpeed | Controller::ZTorque => {
            for k in gains {
                if let Some(v) = given(k) {
                    return Err(ParamError::InvalidValue {
                        key: format!("top_drive.{k}"),
                        value: v,
                        reason: format!(
                            "controller = \"{name}\" derives its gains from the string and the \
                             tuning frequency; set top_drive.tuning_frequency, or use \
                             controller = \"pi\" to give the gains"
                        ),
                    });
                }
            }
        }
    }
    Ok(())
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
    pub fn from_toml_str(text: &str) -> Result<Parsed> {
        let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        let root = Value::Table(table);
        de::refuse_datetimes(&root, "")?;
        parse_tree(&root, false)
    }

    /// Parses and validates a JSON parameter file (same structure as the TOML one).
    pub fn from_json_str(text: &str) -> Result<Parsed> {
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
        parse_tree(&de::from_json(value, "")?, false)
    }

    /// Reads a `.toml` or `.json` parameter file; errors are prefixed with the path.
    pub fn from_path(path: &Path) -> Result<Parsed> {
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

    /// Applies several overrides in order to the value tree of these parameters, then
    /// deserializes and validates once (needed to switch `damping.model`, which changes the
    /// set of keys). Returns the warnings too.
    pub fn with_overrides<K: AsRef<str>, V: AsRef<str>>(
        &self,
        overrides: &[(K, V)],
    ) -> Result<Parsed> {
        let mut root = self.to_value();
        for (k, v) in overrides {
            de::set_path(&mut root, k.as_ref(), v.as_ref())?;
        }
        parse_tree(&root, true)
    }

    /// The value tree of the file layout (SI numbers).
    fn to_value(&self) -> Value {
        Value::try_from(self).unwrap_or_else(|_| Value::Table(toml::Table::new()))
    }

    /// TOML text (SI numbers) that parses back to exactly these parameters.
    pub fn to_toml_string(&self) -> String {
        let body = toml::to_string(self).unwrap_or_default();
        format!("# drillstab parameters; all values in SI units (see `drillstab params`)\n\n{body}")
    }

    /// The parameters as a JSON value (SI numbers, same structure as the files).
    pub fn to_json_value(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_default()
    }

    /// Pretty JSON text that parses back to exactly these parameters.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(&self.to_json_value()).unwrap_or_default()
    }
}
