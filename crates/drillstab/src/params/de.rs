//! The serde side of the parameter layer: field deserializers (quantities with units,
//! integers, "auto" counts, names), the translation of serde errors into [`ParamError`]s
//! that name the key, the value and what is accepted, the JSON → value-tree conversion and
//! the `--set KEY=VALUE` edit of the value tree.
//!
//! Field deserializers report only the reason; the key comes from `serde_path_to_error`
//! and the value, as written, from the value tree. Reasons travel through serde's error
//! type as a [`Fail`] encoded behind [`MARK`].

use std::cell::Cell;
use std::fmt;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use toml::Value;

use super::{
    Bit, Damping, ModeCount, ParamError, Params, Result, Route, SdmOrder, Section, MAX_MODES,
};
use crate::units::{format_units, parse_quantity, Dimension};

thread_local! {
    /// Set while deserializing overrides: command-line text is untyped, so a string is read
    /// as whatever the key expects (an integer, a boolean).
    static LOOSE: Cell<bool> = const { Cell::new(false) };
}

fn loose() -> bool {
    LOOSE.with(Cell::get)
}

/// Deserializes a value tree into [`Params`]; serde errors become [`ParamError`]s.
pub(super) fn deserialize(root: &Value, loose: bool) -> Result<Params> {
    let before = LOOSE.with(|l| l.replace(loose));
    let result = run(root);
    LOOSE.with(|l| l.set(before));
    result.map_err(|(path, message)| translate(root, path, &message, true))
}

/// The bare deserialization: on error the key path (sections counted from 1) and serde's message.
fn run(root: &Value) -> std::result::Result<Params, (Vec<String>, String)> {
    serde_path_to_error::deserialize(root.clone()).map_err(|e| {
        use serde_path_to_error::Segment;
        let path = e
            .path()
            .iter()
            .filter_map(|s| match s {
                Segment::Seq { index } => Some((index + 1).to_string()),
                Segment::Map { key } => Some(key.clone()),
                Segment::Enum { .. } | Segment::Unknown => None,
            })
            .collect();
        (path, e.inner().message().to_string())
    })
}

// ------------------------------------------------------------------------------------------
// Reasons and their translation.
// ------------------------------------------------------------------------------------------

/// Marks a message that is an encoded [`Fail`] rather than serde's own text.
const MARK: char = '\u{1}';

/// A failure found by a field deserializer, relative to the key where it was raised.
#[derive(Debug, Serialize, Deserialize)]
pub(super) enum Fail {
    /// `key.sub = value: reason`
    Value { sub: String, reason: String },
    /// `key.sub: reason`
    Plain { sub: String, reason: String },
    /// missing key `key.sub`
    Missing { sub: String, what: String },
    /// unknown key `key.sub`
    Unknown {
        sub: String,
        place: String,
        accepted: String,
    },
}

impl fmt::Display for Fail {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let json = serde_json::to_string(self).map_err(|_| fmt::Error)?;
        write!(f, "{MARK}{json}")
    }
}

fn reason<E: serde::de::Error>(reason: impl Into<String>) -> E {
    E::custom(Fail::Value {
        sub: String::new(),
        reason: reason.into(),
    })
}

/// How a value is shown in messages.
pub(super) fn show(v: &Value) -> String {
    match v {
        Value::String(s) => format!("{s:?}"),
        Value::Integer(i) => i.to_string(),
        Value::Float(f) => format!("{f:?}"),
        Value::Boolean(b) => b.to_string(),
        Value::Array(_) => "an array".to_string(),
        Value::Table(_) => "a table".to_string(),
        Value::Datetime(_) => "a date-time".to_string(),
    }
}

/// The value at a dotted key path (sections by index from 1).
pub(super) fn at<'v>(root: &'v Value, key: &str) -> Option<&'v Value> {
    key.split('.').try_fold(root, |v, k| match v {
        Value::Table(t) => t.get(k),
        Value::Array(a) => k
            .parse::<usize>()
            .ok()?
            .checked_sub(1)
            .and_then(|i| a.get(i)),
        _ => None,
    })
}

/// Where a table is, for unknown-key messages.
fn place(path: &[String]) -> String {
    match path {
        [] => "at the top level".to_string(),
        [s, sec, n] if s == "string" && sec == "section" => {
            format!("in [[string.section]] (section {n})")
        }
        _ => format!("in [{}]", path.join(".")),
    }
}

/// The names between backticks in serde's message, e.g. the expected fields.
fn backticked(s: &str) -> Vec<&str> {
    s.split('`').skip(1).step_by(2).collect()
}

/// Turns serde's message at `path` into a [`ParamError`]. `probe`: describe missing keys by
/// what the key's deserializer accepts (see [`describe_missing`]).
fn translate(root: &Value, path: Vec<String>, message: &str, probe: bool) -> ParamError {
    let join = |path: &[String], sub: &str| {
        let mut parts: Vec<&str> = path.iter().map(String::as_str).collect();
        if !sub.is_empty() {
            parts.push(sub);
        }
        parts.join(".")
    };
    let value_at = |key: &str| at(root, key).map_or_else(|| "?".to_string(), show);
    if let Some(fail) = message
        .strip_prefix(MARK)
        .and_then(|json| serde_json::from_str::<Fail>(json).ok())
    {
        return match fail {
            Fail::Value { sub, reason } => {
                let key = join(&path, &sub);
                ParamError::InvalidValue {
                    value: value_at(&key),
                    key,
                    reason,
                }
            }
            Fail::Plain { sub, reason } => ParamError::Invalid {
                key: join(&path, &sub),
                reason,
            },
            Fail::Missing { sub, what } => ParamError::MissingKey {
                key: join(&path, &sub),
                what,
            },
            Fail::Unknown {
                sub,
                place,
                accepted,
            } => ParamError::UnknownKey {
                key: join(&path, &sub),
                place,
                accepted,
            },
        };
    }
    if let Some(rest) = message.strip_prefix("unknown field ") {
        let names = backticked(rest);
        let field = names.first().copied().unwrap_or("?");
        // the path may or may not already end at the unknown key
        let table = match path.last() {
            Some(last) if last == field => &path[..path.len() - 1],
            _ => &path[..],
        };
        return ParamError::UnknownKey {
            key: join(table, field),
            place: place(table),
            accepted: names[1.min(names.len())..].join(", "),
        };
    }
    if let Some(rest) = message.strip_prefix("missing field ") {
        let field = backticked(rest).first().copied().unwrap_or("?").to_string();
        let key = join(&path, &field);
        let what = if probe {
            describe_missing(root, &key)
        } else {
            String::new()
        };
        return ParamError::MissingKey { key, what };
    }
    let key = join(&path, "");
    if message.starts_with("invalid length ") && message.contains(", expected struct ") {
        // a derived struct given an array
        return ParamError::InvalidValue {
            value: value_at(&key),
            key,
            reason: "expected a table".into(),
        };
    }
    if let Some((_, expected)) = message
        .strip_prefix("invalid type: ")
        .and_then(|m| m.split_once(", expected "))
    {
        let expected = match expected {
            "a sequence" => "an array",
            e if e.starts_with("struct ") || e == "a map" => "a table",
            e => e,
        };
        return ParamError::InvalidValue {
            value: value_at(&key),
            key,
            reason: format!("expected {expected}"),
        };
    }
    match at(root, &key) {
        Some(v) if !path.is_empty() => ParamError::InvalidValue {
            key,
            value: show(v),
            reason: message.to_string(),
        },
        _ => ParamError::Invalid {
            key: if key.is_empty() {
                "(top level)".into()
            } else {
                key
            },
            reason: message.to_string(),
        },
    }
}

/// What a missing key accepts: the reason its deserializer gives for a value no key
/// accepts (an empty array), e.g. "a positive length: a number in m or ...".
fn describe_missing(root: &Value, key: &str) -> String {
    let mut probe = root.clone();
    let (table, field) = key.rsplit_once('.').unwrap_or(("", key));
    let parent = if table.is_empty() {
        Some(&mut probe)
    } else {
        at_mut(&mut probe, table)
    };
    if let Some(Value::Table(t)) = parent {
        t.insert(field.to_string(), Value::Array(Vec::new()));
    }
    let description = match run(&probe) {
        Err((path, message)) if path.join(".") == key => {
            match translate(&probe, path, &message, false) {
                ParamError::InvalidValue { reason, .. } | ParamError::Invalid { reason, .. } => {
                    reason
                }
                _ => String::new(),
            }
        }
        _ => String::new(),
    };
    let d = description.as_str();
    if d == "expected a table" {
        return format!("a table [{key}]");
    }
    if let Some((what, accepted)) = d
        .strip_prefix("unknown ")
        .and_then(|r| r.split_once("; accepted: "))
    {
        return format!("{what}: one of {accepted}");
    }
    let d = d.strip_prefix("expected ").unwrap_or(d);
    let d = d.strip_prefix("must be ").unwrap_or(d);
    match d
        .strip_suffix(')')
        .and_then(|d| d.split_once(" ("))
        .filter(|(accepted, _)| accepted.starts_with("an integer"))
    {
        // "an integer >= 1 (number of blades)" -> "number of blades, an integer >= 1"
        Some((accepted, what)) => format!("{what}, {accepted}"),
        None if d.is_empty() => "required".to_string(),
        None => d.to_string(),
    }
}

fn at_mut<'v>(root: &'v mut Value, key: &str) -> Option<&'v mut Value> {
    key.split('.').try_fold(root, |v, k| match v {
        Value::Table(t) => t.get_mut(k),
        Value::Array(a) => {
            let i = k.parse::<usize>().ok()?.checked_sub(1)?;
            a.get_mut(i)
        }
        _ => None,
    })
}

// ------------------------------------------------------------------------------------------
// Quantities.
// ------------------------------------------------------------------------------------------

/// A sign constraint on a quantity.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Cond {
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

fn adjective(cond: Cond) -> &'static str {
    match cond {
        Cond::Positive => "positive",
        Cond::NonNegative => "non-negative",
    }
}

/// "must be a positive length; accepted units: m, mm, ..."
pub(super) fn cond_phrase(cond: Cond, dim: Dimension) -> String {
    if dim == Dimension::Dimensionless {
        format!("must be a {} number", adjective(cond))
    } else {
        format!(
            "must be a {} {}; {}",
            adjective(cond),
            dim.name(),
            units_hint(dim)
        )
    }
}

/// A number in SI or a string with a unit (see [`parse_quantity`]), finite and of the sign
/// `cond`; the error is the reason.
pub(super) fn quantity(v: &Value, dim: Dimension, cond: Cond) -> std::result::Result<f64, String> {
    let x = match v {
        Value::Integer(i) => *i as f64,
        Value::Float(f) => *f,
        Value::String(s) => parse_quantity(s, dim).map_err(|e| e.to_string())?,
        _ => {
            return Err(match dim {
                Dimension::Dimensionless => format!("expected a {} number", adjective(cond)),
                _ => format!(
                    "expected a {} {}: a number in {} or a string with a unit; {}",
                    adjective(cond),
                    dim.name(),
                    dim.si_unit(),
                    units_hint(dim)
                ),
            })
        }
    };
    if !x.is_finite() {
        return Err("not a finite number".to_string());
    }
    let ok = match cond {
        Cond::Positive => x > 0.0,
        Cond::NonNegative => x >= 0.0,
    };
    if !ok {
        return Err(cond_phrase(cond, dim));
    }
    Ok(x)
}

fn field<'de, D: Deserializer<'de>>(
    d: D,
    dim: Dimension,
    cond: Cond,
) -> std::result::Result<f64, D::Error> {
    let v = Value::deserialize(d)?;
    quantity(&v, dim, cond).map_err(reason)
}

/// One deserializer per (dimension, sign) used by a field: `deserialize_with = "de::NAME"`.
macro_rules! quantity_fields {
    ($($name:ident: $dim:ident, $cond:ident;)*) => {$(
        #[doc = concat!("A ", stringify!($dim), " quantity, ", stringify!($cond), ".")]
        pub(super) fn $name<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
            field(d, Dimension::$dim, Cond::$cond)
        }
    )*};
}

quantity_fields! {
    length_pos: Length, Positive;
    length_nonneg: Length, NonNegative;
    pressure_pos: Pressure, Positive;
    density_pos: Density, Positive;
    acceleration_nonneg: Acceleration, NonNegative;
    number_pos: Dimensionless, Positive;
    number_nonneg: Dimensionless, NonNegative;
}

/// The friction decay: its unit depends on the law, so either an inverse angular velocity
/// or an angular velocity is read here (their units are disjoint and their SI values the
/// same number), NaN if neither; `validate` reads it again with the law's dimension.
pub(super) fn decay<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    let v = Value::deserialize(d)?;
    let q = |dim| quantity(&v, dim, Cond::NonNegative);
    Ok(q(Dimension::InverseAngularVelocity)
        .or_else(|_| q(Dimension::AngularVelocity))
        .unwrap_or(f64::NAN))
}

/// An optional quantity: `deserialize_with` on an `Option<f64>` field with `default`.
macro_rules! optional_quantity_fields {
    ($($name:ident: $dim:ident, $cond:ident;)*) => {$(
        #[doc = concat!("An optional ", stringify!($dim), " quantity, ", stringify!($cond), ".")]
        pub(super) fn $name<'de, D: Deserializer<'de>>(
            d: D,
        ) -> std::result::Result<Option<f64>, D::Error> {
            field(d, Dimension::$dim, Cond::$cond).map(Some)
        }
    )*};
}

optional_quantity_fields! {
    inertia: MomentOfInertia, NonNegative;
    rotational_damping: RotationalDamping, NonNegative;
    rotational_stiffness: RotationalStiffness, NonNegative;
    frequency: Frequency, Positive;
    max_torque: Torque, Positive;
}

pub(super) fn ideal_controller() -> super::Controller {
    super::Controller::Ideal
}

pub(super) fn standard_gravity() -> f64 {
    9.81
}

pub(super) fn exact_route() -> Route {
    Route::Exact
}

// ------------------------------------------------------------------------------------------
// Integers, flags, names.
// ------------------------------------------------------------------------------------------

fn integer_range(min: i64, max: i64) -> String {
    if max >= 1_000_000 {
        format!("an integer >= {min}")
    } else {
        format!("an integer from {min} to {max}")
    }
}

/// An integer in [min, max] (from text too when loose); the error is the reason.
fn integer(v: &Value, min: i64, max: i64) -> std::result::Result<i64, String> {
    let n = match v {
        Value::Integer(i) => Some(*i),
        Value::String(s) if loose() => s.trim().parse::<i64>().ok(),
        _ => None,
    };
    match n {
        Some(n) if (min..=max).contains(&n) => Ok(n),
        _ => Err(format!("must be {}", integer_range(min, max))),
    }
}

/// `"auto"` (None) or an integer in [min, max].
fn auto_or_integer(v: &Value, min: i64, max: i64) -> std::result::Result<Option<i64>, String> {
    match v {
        Value::String(s) if s.trim() == "auto" => Ok(None),
        _ => integer(v, min, max)
            .map(Some)
            .map_err(|r| format!("{r}, or \"auto\"")),
    }
}

/// The number of blades, an integer >= 1.
pub(super) fn blades<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    let v = Value::deserialize(d)?;
    integer(&v, 1, i64::from(u32::MAX))
        .map(|n| n as u32)
        .map_err(|r| reason(format!("{r} (number of blades)")))
}

/// A mode count: "auto" or an integer from MIN to [`MAX_MODES`].
pub(super) fn modes<'de, const MIN: i64, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<ModeCount, D::Error> {
    let v = Value::deserialize(d)?;
    match auto_or_integer(&v, MIN, MAX_MODES as i64).map_err(reason)? {
        None => Ok(ModeCount::Auto),
        Some(n) => Ok(ModeCount::Fixed(n as usize)),
    }
}

/// Steps per delay: "auto" (None) or an integer >= 2.
pub(super) fn steps<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<usize>, D::Error> {
    let v = Value::deserialize(d)?;
    Ok(auto_or_integer(&v, 2, i64::MAX)
        .map_err(reason)?
        .map(|n| n as usize))
}

/// Serializes None as "auto".
pub(super) fn auto_or<S: Serializer>(
    n: &Option<usize>,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    match n {
        None => s.serialize_str("auto"),
        Some(n) => s.serialize_u64(*n as u64),
    }
}

/// true or false (also as text when loose).
pub(super) fn flag<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<bool, D::Error> {
    match Value::deserialize(d)? {
        Value::Boolean(b) => Ok(b),
        Value::String(s) if loose() && s.trim() == "true" => Ok(true),
        Value::String(s) if loose() && s.trim() == "false" => Ok(false),
        _ => Err(reason("expected true or false")),
    }
}

fn quoted_list(names: impl IntoIterator<Item = &'static str>) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for n in names {
        if !seen.contains(&n) {
            seen.push(n);
        }
    }
    seen.iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One of the names of `choices`.
pub(super) fn choice<'de, D: Deserializer<'de>, T: Copy>(
    d: D,
    choices: &[(&'static str, T)],
    what: &str,
) -> std::result::Result<T, D::Error> {
    let v = Value::deserialize(d)?;
    let name = match &v {
        Value::String(s) => s.trim(),
        _ => "",
    };
    choices
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, c)| *c)
        .ok_or_else(|| {
            let names = quoted_list(choices.iter().map(|(n, _)| *n));
            reason(format!("unknown {what}; accepted: {names}"))
        })
}

/// The SDM order: 1, 0 or a name.
pub(super) fn sdm_order<'de, D: Deserializer<'de>>(
    d: D,
    choices: &[(&'static str, SdmOrder)],
) -> std::result::Result<SdmOrder, D::Error> {
    let v = Value::deserialize(d)?;
    let name = match &v {
        Value::Integer(1) => "first",
        Value::Integer(0) => "zeroth",
        Value::String(s) if loose() && s.trim() == "1" => "first",
        Value::String(s) if loose() && s.trim() == "0" => "zeroth",
        Value::String(s) => s.trim(),
        _ => "",
    };
    choices
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, c)| *c)
        .ok_or_else(|| {
            let names = quoted_list(choices.iter().map(|(n, _)| *n));
            reason(format!("unknown SDM order; accepted: 1, 0, {names}"))
        })
}

// ------------------------------------------------------------------------------------------
// Tables that serde's derive cannot express.
// ------------------------------------------------------------------------------------------

/// The string sections: a non-empty array of tables.
pub(super) fn sections<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<Section>, D::Error> {
    struct Sections;
    impl<'de> serde::de::Visitor<'de> for Sections {
        type Value = Vec<Section>;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("an array of tables ([[string.section]])")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> std::result::Result<Vec<Section>, A::Error> {
            let mut sections = Vec::new();
            while let Some(s) = seq.next_element()? {
                sections.push(s);
            }
            if sections.is_empty() {
                return Err(A::Error::custom(Fail::Plain {
                    sub: String::new(),
                    reason: "at least one section is required ([[string.section]] tables)".into(),
                }));
            }
            Ok(sections)
        }
    }
    d.deserialize_seq(Sections)
}

/// `[bit]` as written: `radius` or `diameter` (`validate` refuses both or neither).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BitFile {
    #[serde(default = "nan", deserialize_with = "length_pos")]
    radius: f64,
    #[serde(default = "nan", deserialize_with = "length_pos")]
    diameter: f64,
    #[serde(deserialize_with = "blades")]
    blades: u32,
}

fn nan() -> f64 {
    f64::NAN
}

impl From<BitFile> for Bit {
    fn from(b: BitFile) -> Bit {
        let radius = if b.radius.is_nan() {
            b.diameter / 2.0
        } else {
            b.radius
        };
        Bit {
            radius,
            blades: b.blades,
        }
    }
}

/// The damping models and the keys of each besides `model` (the fields of the variants of
/// [`Damping`], in order), all non-negative quantities. serde's internally tagged enums
/// buffer their content and so lose the key path; this table keeps it.
pub(super) const DAMPING_MODELS: [(&str, &[(&str, Dimension)]); 3] = [
    (
        "modal",
        &[
            ("axial_ratio", Dimension::Dimensionless),
            ("torsional_ratio", Dimension::Dimensionless),
            ("rigid_body_drag", Dimension::LinearDamping),
        ],
    ),
    (
        "mass-proportional",
        &[
            ("axial_rate", Dimension::Rate),
            ("torsional_rate", Dimension::Rate),
        ],
    ),
    (
        "rayleigh",
        &[
            ("axial_mass_rate", Dimension::Rate),
            ("torsional_mass_rate", Dimension::Rate),
            ("axial_stiffness_rate", Dimension::Time),
            ("torsional_stiffness_rate", Dimension::Time),
        ],
    ),
];

/// `[damping]` as written, checked against [`DAMPING_MODELS`].
#[derive(Deserialize)]
#[serde(transparent)]
pub(super) struct DampingFile(toml::Table);

impl TryFrom<DampingFile> for Damping {
    type Error = Fail;

    fn try_from(DampingFile(t): DampingFile) -> std::result::Result<Damping, Fail> {
        let names = || quoted_list(DAMPING_MODELS.iter().map(|(n, _)| *n));
        let model = t.get("model").ok_or_else(|| Fail::Missing {
            sub: "model".into(),
            what: format!("damping model: one of {}", names()),
        })?;
        let name = model.as_str().map_or("", str::trim);
        let (index, (name, keys)) = DAMPING_MODELS
            .iter()
            .enumerate()
            .find(|(_, (n, _))| *n == name)
            .ok_or_else(|| Fail::Value {
                sub: "model".into(),
                reason: format!("unknown damping model; accepted: {}", names()),
            })?;
        let accepted = || {
            std::iter::once("model")
                .chain(keys.iter().map(|(k, _)| *k))
                .collect::<Vec<_>>()
                .join(", ")
        };
        if let Some(k) = t
            .keys()
            .find(|k| *k != "model" && !keys.iter().any(|(n, _)| n == k))
        {
            return Err(Fail::Unknown {
                sub: k.clone(),
                place: format!("in [damping] with model = \"{name}\""),
                accepted: accepted(),
            });
        }
        let mut v = Vec::with_capacity(keys.len());
        for &(k, dim) in keys.iter() {
            let raw = t.get(k).ok_or_else(|| Fail::Missing {
                sub: k.into(),
                what: format!(
                    "required with model = \"{name}\"; {}",
                    cond_phrase(Cond::NonNegative, dim)
                ),
            })?;
            v.push(
                quantity(raw, dim, Cond::NonNegative).map_err(|reason| Fail::Value {
                    sub: k.into(),
                    reason,
                })?,
            );
        }
        Ok(match index {
            0 => Damping::Modal {
                axial_ratio: v[0],
                torsional_ratio: v[1],
                rigid_body_drag: v[2],
            },
            1 => Damping::MassProportional {
                axial_rate: v[0],
                torsional_rate: v[1],
            },
            _ => Damping::Rayleigh {
                axial_mass_rate: v[0],
                torsional_mass_rate: v[1],
                axial_stiffness_rate: v[2],
                torsional_stiffness_rate: v[3],
            },
        })
    }
}

// ------------------------------------------------------------------------------------------
// JSON input and overrides.
// ------------------------------------------------------------------------------------------

/// A JSON document as a value tree; null (which TOML lacks) is refused with its key.
pub(super) fn from_json(v: serde_json::Value, key: &str) -> Result<Value> {
    use serde_json::Value as J;
    let sub = |k: &str| {
        if key.is_empty() {
            k.to_string()
        } else {
            format!("{key}.{k}")
        }
    };
    Ok(match v {
        J::Null => {
            return Err(ParamError::InvalidValue {
                key: if key.is_empty() {
                    "(top level)".into()
                } else {
                    key.into()
                },
                value: "null".into(),
                reason: "null is not a value; give one or leave the key out".into(),
            })
        }
        J::Bool(b) => Value::Boolean(b),
        J::Number(n) => match n.as_i64() {
            Some(i) => Value::Integer(i),
            None => Value::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        J::String(s) => Value::String(s),
        J::Array(a) => Value::Array(
            a.into_iter()
                .enumerate()
                .map(|(i, v)| from_json(v, &sub(&(i + 1).to_string())))
                .collect::<Result<_>>()?,
        ),
        J::Object(o) => Value::Table(
            o.into_iter()
                .map(|(k, v)| Ok((k.clone(), from_json(v, &sub(&k))?)))
                .collect::<Result<_>>()?,
        ),
    })
}

/// Refuses TOML date-times, which no key accepts (and which serde would hand to the field
/// deserializers as text), naming the first one's key.
pub(super) fn refuse_datetimes(v: &Value, key: &str) -> Result<()> {
    let sub = |k: &str| {
        if key.is_empty() {
            k.to_string()
        } else {
            format!("{key}.{k}")
        }
    };
    match v {
        Value::Datetime(_) => Err(ParamError::InvalidValue {
            key: key.into(),
            value: "a date-time".into(),
            reason: "no key accepts a date-time; write a number or a quoted string".into(),
        }),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| refuse_datetimes(v, &sub(&(i + 1).to_string()))),
        Value::Table(t) => t.iter().try_for_each(|(k, v)| refuse_datetimes(v, &sub(k))),
        _ => Ok(()),
    }
}

/// The keys a table of `root` accepts, in declaration order: those serde lists when the
/// table is given an unknown key.
fn accepted_keys(root: &Value, table: &str) -> Vec<String> {
    let mut probe = root.clone();
    let target = if table.is_empty() {
        Some(&mut probe)
    } else {
        at_mut(&mut probe, table)
    };
    let Some(Value::Table(t)) = target else {
        return Vec::new();
    };
    let own: Vec<String> = t.keys().cloned().collect();
    t.insert("?".into(), Value::Boolean(true));
    match run(&probe).map_err(|(path, message)| translate(&probe, path, &message, false)) {
        Err(ParamError::UnknownKey { accepted, .. }) => {
            accepted.split(", ").map(str::to_string).collect()
        }
        _ => own,
    }
}

/// Sets `key_path` in the value tree of a parameter set to the command-line text `value`
/// (a string, read as whatever the key expects when deserialized).
pub(super) fn set_path(root: &mut Value, key_path: &str, value: &str) -> Result<()> {
    let value = value.trim();
    let value = value
        .strip_prefix('"')
        .and_then(|v| v.strip_suffix('"'))
        .unwrap_or(value);
    let text = Value::String(value.to_string());
    let parts: Vec<&str> = key_path.trim().split('.').collect();
    let snapshot = root.clone();
    let accepted = |table: &str| accepted_keys(&snapshot, table);
    let Value::Table(top) = root else {
        return Err(ParamError::Invalid {
            key: key_path.into(),
            reason: "no parameter tree".into(),
        });
    };
    if parts[0] == "top_drive" && !top.contains_key("top_drive") {
        // the optional table is left out of the tree of an ideal top drive
        top.insert("top_drive".into(), Value::Table(toml::Table::new()));
    }
    let Some(Value::Table(table)) = top.get_mut(parts[0]) else {
        return Err(ParamError::UnknownKey {
            key: key_path.to_string(),
            place: "at the top level".to_string(),
            accepted: accepted("").join(", "),
        });
    };
    let need_key = |accepted: Vec<String>, place: &str| ParamError::Invalid {
        key: key_path.to_string(),
        reason: format!(
            "name a single value, e.g. {place}.{}; accepted keys in [{place}]: {}",
            accepted.first().map_or("", String::as_str),
            accepted.join(", ")
        ),
    };
    if parts[0] == "string" && parts.get(1) == Some(&"section") {
        let Some(Value::Array(sections)) = table.get_mut("section") else {
            return Err(need_key(Vec::new(), "string.section.N"));
        };
        let name = |s: &Value| s.get("name").and_then(Value::as_str).map(str::to_string);
        let list = sections
            .iter()
            .enumerate()
            .map(|(i, s)| match name(s) {
                Some(n) => format!("{} = {n}", i + 1),
                None => format!("{}", i + 1),
            })
            .collect::<Vec<_>>()
            .join(", ");
        if parts.len() != 4 {
            let keys = accepted("string.section.1");
            return Err(ParamError::Invalid {
                key: key_path.to_string(),
                reason: format!(
                    "write string.section.<index or name>.<key>, e.g. string.section.1.length; \
                     sections: {list}; keys: {}",
                    keys.join(", ")
                ),
            });
        }
        let which = parts[2];
        let matching = |exact: bool| -> Vec<usize> {
            (0..sections.len())
                .filter(|&i| {
                    name(&sections[i]).is_some_and(|n| {
                        if exact {
                            n == which
                        } else {
                            n.eq_ignore_ascii_case(which)
                        }
                    })
                })
                .collect()
        };
        let index = if let Ok(i) = which.parse::<usize>() {
            (1..=sections.len()).contains(&i).then(|| i - 1)
        } else {
            match (matching(true).as_slice(), matching(false).as_slice()) {
                ([i], _) | ([], [i]) => Some(*i),
                _ => None,
            }
        };
        let Some(Value::Table(section)) = index.and_then(|i| sections.get_mut(i)) else {
            return Err(ParamError::Invalid {
                key: key_path.to_string(),
                reason: format!(
                    "no single section \"{which}\"; sections (index from 1 = top) are: {list}"
                ),
            });
        };
        section.insert(parts[3].to_string(), text);
        return Ok(());
    }
    if parts.len() != 2 {
        return Err(need_key(accepted(parts[0]), parts[0]));
    }
    let key = match (parts[0], parts[1]) {
        ("friction", "static_coefficient") => "static",
        ("friction", "kinetic_coefficient") => "kinetic",
        ("bit", "radius") => {
            table.remove("diameter");
            "radius"
        }
        ("bit", "diameter") => {
            table.remove("radius");
            "diameter"
        }
        ("damping", "model") => {
            if let Some((_, keys)) = DAMPING_MODELS.iter().find(|(n, _)| *n == value) {
                table.retain(|k, _| k == "model" || keys.iter().any(|(n, _)| *n == k));
            }
            "model"
        }
        (_, k) => k,
    };
    table.insert(key.to_string(), text);
    Ok(())
}
