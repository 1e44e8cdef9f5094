//! Physical quantities written with units: `"1000 m"`, `"5 in"`, `"60 MPa"`, `"120 rpm"`.
//!
//! [`parse_quantity`] turns such a text into its SI value for a given [`Dimension`]. A plain
//! number (`"0.5"`, `"1e-3"`) is taken to be in SI units already. A unit is a factor
//! `mul × 10^exp / div` in plain f64 arithmetic; its power of ten shifts the decimal exponent
//! of the number, so `"108.6 mm"` is the f64 nearest to 0.1086 (as `108.6e-3` would be) and
//! `"5 in"` (5 × 254 × 10⁻⁴) the one nearest to 0.127. Other products cost a rounding or two.
//!
//! ASCII and Unicode spellings are both accepted: `N*m`, `N.m`, `N·m`, `kg/m^3`, `kg/m3`,
//! `kg/m³`, `s^-1`, `s⁻¹`, with or without spaces between the number and the unit.

use std::fmt;

use thiserror::Error;

/// An example of a range of quantities of dimension `dim`, for messages: a force range for
/// a force, a speed range in rpm for a speed.
pub fn range_example(dim: Dimension) -> &'static str {
    match dim {
        Dimension::Force => "25 kN..300 kN",
        Dimension::AngularVelocity => "10 rpm..300 rpm",
        Dimension::Frequency => "0.01 Hz..10 Hz",
        Dimension::RotationalDamping => "1000 N*m*s/rad..100000 N*m*s/rad",
        Dimension::RotationalStiffness => "0 N*m/rad..200000 N*m/rad",
        _ => "FROM..TO with units",
    }
}

/// The physical dimension a quantity must have; it selects the accepted units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dimension {
    /// m
    Length,
    /// m²
    Area,
    /// N
    Force,
    /// Pa
    Pressure,
    /// kg/m³
    Density,
    /// m/s²
    Acceleration,
    /// rad/s
    AngularVelocity,
    /// s/rad (e.g. the velocity-weakening rate γ_v)
    InverseAngularVelocity,
    /// m/s
    Velocity,
    /// s
    Time,
    /// 1/s (e.g. a mass-proportional damping rate)
    Rate,
    /// N·s/m
    LinearDamping,
    /// kg
    Mass,
    /// N·m
    Torque,
    /// kg·m² (a moment of inertia, e.g. the top drive's)
    MomentOfInertia,
    /// N·m·s/rad (a rotational damping coefficient, e.g. a speed controller's proportional gain)
    RotationalDamping,
    /// N·m/rad (a rotational stiffness, e.g. a speed controller's integral gain)
    RotationalStiffness,
    /// Hz (cycles per second)
    Frequency,
    /// a pure number
    Dimensionless,
}

impl Dimension {
    /// Every dimension, in declaration order.
    pub const ALL: [Dimension; 19] = [
        Dimension::Length,
        Dimension::Area,
        Dimension::Force,
        Dimension::Pressure,
        Dimension::Density,
        Dimension::Acceleration,
        Dimension::AngularVelocity,
        Dimension::InverseAngularVelocity,
        Dimension::Velocity,
        Dimension::Time,
        Dimension::Rate,
        Dimension::LinearDamping,
        Dimension::Mass,
        Dimension::Torque,
        Dimension::MomentOfInertia,
        Dimension::RotationalDamping,
        Dimension::RotationalStiffness,
        Dimension::Frequency,
        Dimension::Dimensionless,
    ];

    /// Name with its article, for messages: "a length", "an area".
    pub fn article_name(self) -> &'static str {
        match self {
            Dimension::Length => "a length",
            Dimension::Area => "an area",
            Dimension::Force => "a force",
            Dimension::Pressure => "a pressure",
            Dimension::Density => "a density",
            Dimension::Acceleration => "an acceleration",
            Dimension::AngularVelocity => "an angular velocity",
            Dimension::InverseAngularVelocity => "an inverse angular velocity",
            Dimension::Velocity => "a velocity",
            Dimension::Time => "a time",
            Dimension::Rate => "a rate",
            Dimension::LinearDamping => "a linear damping coefficient",
            Dimension::Mass => "a mass",
            Dimension::Torque => "a torque",
            Dimension::MomentOfInertia => "a moment of inertia",
            Dimension::RotationalDamping => "a rotational damping coefficient",
            Dimension::RotationalStiffness => "a rotational stiffness",
            Dimension::Frequency => "a frequency",
            Dimension::Dimensionless => "a dimensionless number",
        }
    }

    /// Name without article: "length", "area".
    pub fn name(self) -> &'static str {
        let s = self.article_name();
        s.split_once(' ').map_or(s, |(_, rest)| rest)
    }

    /// The SI unit in which values of this dimension are stored.
    pub fn si_unit(self) -> &'static str {
        match self {
            Dimension::Length => "m",
            Dimension::Area => "m^2",
            Dimension::Force => "N",
            Dimension::Pressure => "Pa",
            Dimension::Density => "kg/m^3",
            Dimension::Acceleration => "m/s^2",
            Dimension::AngularVelocity => "rad/s",
            Dimension::InverseAngularVelocity => "s/rad",
            Dimension::Velocity => "m/s",
            Dimension::Time => "s",
            Dimension::Rate => "1/s",
            Dimension::LinearDamping => "N*s/m",
            Dimension::Mass => "kg",
            Dimension::Torque => "N*m",
            Dimension::MomentOfInertia => "kg*m^2",
            Dimension::RotationalDamping => "N*m*s/rad",
            Dimension::RotationalStiffness => "N*m/rad",
            Dimension::Frequency => "Hz",
            Dimension::Dimensionless => "",
        }
    }
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a quantity or a range could not be parsed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum UnitError {
    /// Nothing was given.
    #[error("empty value for {}; expected a number, optionally followed by a unit ({})", .dim.article_name(), format_units(*.dim))]
    Empty {
        /// The expected dimension.
        dim: Dimension,
    },
    /// The text does not start with a number.
    #[error("\"{text}\" is not a number with a unit for {}; accepted units: {}", .dim.article_name(), format_units(*.dim))]
    NotANumber {
        /// The text given.
        text: String,
        /// The expected dimension.
        dim: Dimension,
    },
    /// NaN or infinity (also a number too large for an f64).
    #[error("\"{text}\": not a finite number")]
    NotFinite {
        /// The text given.
        text: String,
    },
    /// The unit is not one of those accepted for the dimension.
    #[error("unknown unit \"{unit}\" for {}; accepted: {}", .dim.article_name(), format_units(*.dim))]
    UnknownUnit {
        /// The unit given.
        unit: String,
        /// The expected dimension.
        dim: Dimension,
    },
    /// The unit is deliberately refused because it can be read in more than one way.
    #[error("unit \"{unit}\" is ambiguous for {}: {hint}; accepted: {}", .dim.article_name(), format_units(*.dim))]
    Ambiguous {
        /// The unit given.
        unit: String,
        /// The expected dimension.
        dim: Dimension,
        /// How to disambiguate.
        hint: &'static str,
    },
    /// A range `A..B` that could not be split.
    #[error("\"{text}\" is not a range: {reason} (write it as FROM..TO)")]
    BadRange {
        /// The text given.
        text: String,
        /// Why it is not a range.
        reason: &'static str,
    },
}

/// A unit conversion factor to SI: `mul × 10^exp / div`. The power of ten is applied by
/// shifting the decimal exponent of the number (so `"108.6 mm"` is the f64 nearest to
/// 0.1086, as if `108.6e-3` had been written); `mul` and `div` are plain f64 products.
#[derive(Debug, Clone, Copy)]
struct Factor {
    mul: f64,
    exp: i32,
    div: f64,
}

/// `mul × 10^exp`.
const fn dec(mul: f64, exp: i32) -> Factor {
    Factor { mul, exp, div: 1.0 }
}

/// `mul × 10^exp / div`.
const fn ratio(mul: f64, exp: i32, div: f64) -> Factor {
    Factor { mul, exp, div }
}

struct UnitDef {
    /// Spellings; the first one is the one listed in messages.
    spellings: &'static [&'static str],
    factor: Factor,
}

const fn u(spellings: &'static [&'static str], factor: Factor) -> UnitDef {
    UnitDef { spellings, factor }
}

// Definitions: 1 in = 0.0254 m, 1 ft = 0.3048 m, 1 lb = 0.45359237 kg,
// 1 lbf = 0.45359237 kg × 9.80665 m/s² = 4.4482216152605 N.
const LBF: Factor = dec(44_482_216_152_605.0, -13);
const KLBF: Factor = dec(44_482_216_152_605.0, -10);
// 1 psi = 1 lbf / in² = 4.4482216152605 / 0.00064516 Pa
const PSI: Factor = ratio(44_482_216_152_605.0, -13, 0.00064516);
const KSI: Factor = ratio(44_482_216_152_605.0, -10, 0.00064516);
// 1 lb/ft³ = 0.45359237 / 0.3048³ kg/m³ = 0.45359237 / 0.028316846592
const LB_PER_FT3: Factor = ratio(45_359_237.0, -8, 0.028316846592);
const PI_OVER_30: Factor = dec(std::f64::consts::PI / 30.0, 0);
const TWO_PI: Factor = dec(2.0 * std::f64::consts::PI, 0);
const PI_OVER_180: Factor = dec(std::f64::consts::PI / 180.0, 0);
// 1 ft·lbf = 0.3048 × 4.4482216152605 N·m = 1.3558179483314004 N·m
const FT_LBF: Factor = dec(1.355_817_948_331_400_4, 0);
const ONE: Factor = dec(1.0, 0);

const LENGTH: &[UnitDef] = &[
    u(&["m"], dec(1.0, 0)),
    u(&["mm"], dec(1.0, -3)),
    u(&["cm"], dec(1.0, -2)),
    u(&["km"], dec(1.0, 3)),
    u(&["in", "inch"], dec(254.0, -4)),
    u(&["ft"], dec(3048.0, -4)),
];
const AREA: &[UnitDef] = &[
    u(&["m^2"], dec(1.0, 0)),
    u(&["mm^2"], dec(1.0, -6)),
    u(&["cm^2"], dec(1.0, -4)),
    u(&["in^2"], dec(64_516.0, -8)),
    u(&["ft^2"], dec(9_290_304.0, -8)),
];
const FORCE: &[UnitDef] = &[
    u(&["N"], dec(1.0, 0)),
    u(&["kN"], dec(1.0, 3)),
    u(&["MN"], dec(1.0, 6)),
    u(&["lbf"], LBF),
    u(&["klbf", "kip"], KLBF),
];
const PRESSURE: &[UnitDef] = &[
    u(&["Pa", "N/m^2"], dec(1.0, 0)),
    u(&["kPa"], dec(1.0, 3)),
    u(&["MPa", "N/mm^2"], dec(1.0, 6)),
    u(&["GPa"], dec(1.0, 9)),
    u(&["psi"], PSI),
    u(&["ksi"], KSI),
    u(&["bar"], dec(1.0, 5)),
];
const DENSITY: &[UnitDef] = &[
    u(&["kg/m^3"], dec(1.0, 0)),
    u(&["g/cm^3"], dec(1.0, 3)),
    u(&["lb/ft^3"], LB_PER_FT3),
];
const ACCELERATION: &[UnitDef] = &[u(&["m/s^2"], dec(1.0, 0)), u(&["ft/s^2"], dec(3048.0, -4))];
const ANGULAR_VELOCITY: &[UnitDef] = &[
    u(&["rad/s"], dec(1.0, 0)),
    u(&["rpm", "RPM", "rev/min", "r/min"], PI_OVER_30),
    u(&["rev/s"], TWO_PI),
    u(&["deg/s"], PI_OVER_180),
];
const INVERSE_ANGULAR_VELOCITY: &[UnitDef] = &[u(&["s/rad", "s"], dec(1.0, 0))];
const VELOCITY: &[UnitDef] = &[
    u(&["m/s"], dec(1.0, 0)),
    u(&["mm/s"], dec(1.0, -3)),
    u(&["m/h", "m/hr"], ratio(1.0, 0, 3600.0)),
    u(&["ft/h", "ft/hr"], ratio(3048.0, -4, 3600.0)),
];
const TIME: &[UnitDef] = &[
    u(&["s"], dec(1.0, 0)),
    u(&["ms"], dec(1.0, -3)),
    u(&["min"], dec(60.0, 0)),
    u(&["h"], dec(3600.0, 0)),
];
const RATE: &[UnitDef] = &[
    u(&["1/s", "s^-1"], dec(1.0, 0)),
    u(&["1/min", "min^-1"], ratio(1.0, 0, 60.0)),
];
const LINEAR_DAMPING: &[UnitDef] = &[
    u(&["N*s/m", "Ns/m", "kg/s"], dec(1.0, 0)),
    u(&["kN*s/m", "kNs/m"], dec(1.0, 3)),
];
const MASS: &[UnitDef] = &[
    u(&["kg"], dec(1.0, 0)),
    u(&["g"], dec(1.0, -3)),
    u(&["t"], dec(1.0, 3)),
    u(&["lb"], dec(45_359_237.0, -8)),
];
const TORQUE: &[UnitDef] = &[
    u(&["N*m", "Nm"], dec(1.0, 0)),
    u(&["kN*m", "kNm"], dec(1.0, 3)),
    u(&["ft*lbf", "lbf*ft"], FT_LBF),
];
// 1 lb·ft² = 0.45359237 kg × 0.3048² m² = 0.0421401100938048 kg·m²
const LB_FT2: Factor = dec(0.042_140_110_093_804_8, 0);
const MOMENT_OF_INERTIA: &[UnitDef] = &[
    u(&["kg*m^2", "kgm^2"], dec(1.0, 0)),
    u(&["t*m^2"], dec(1.0, 3)),
    u(&["lb*ft^2"], LB_FT2),
];
const ROTATIONAL_DAMPING: &[UnitDef] = &[
    u(&["N*m*s/rad", "N*m*s", "Nms/rad", "Nms"], dec(1.0, 0)),
    u(&["kN*m*s/rad", "kN*m*s"], dec(1.0, 3)),
    u(&["ft*lbf*s/rad", "ft*lbf*s"], FT_LBF),
];
const ROTATIONAL_STIFFNESS: &[UnitDef] = &[
    u(&["N*m/rad", "Nm/rad"], dec(1.0, 0)),
    u(&["kN*m/rad", "kNm/rad"], dec(1.0, 3)),
    u(&["ft*lbf/rad"], FT_LBF),
];
const FREQUENCY: &[UnitDef] = &[
    u(&["Hz", "1/s", "s^-1"], dec(1.0, 0)),
    u(&["mHz"], dec(1.0, -3)),
    u(&["1/min", "min^-1"], ratio(1.0, 0, 60.0)),
];
const DIMENSIONLESS: &[UnitDef] = &[u(&["%"], dec(1.0, -2))];

fn table(dim: Dimension) -> &'static [UnitDef] {
    match dim {
        Dimension::Length => LENGTH,
        Dimension::Area => AREA,
        Dimension::Force => FORCE,
        Dimension::Pressure => PRESSURE,
        Dimension::Density => DENSITY,
        Dimension::Acceleration => ACCELERATION,
        Dimension::AngularVelocity => ANGULAR_VELOCITY,
        Dimension::InverseAngularVelocity => INVERSE_ANGULAR_VELOCITY,
        Dimension::Velocity => VELOCITY,
        Dimension::Time => TIME,
        Dimension::Rate => RATE,
        Dimension::LinearDamping => LINEAR_DAMPING,
        Dimension::Mass => MASS,
        Dimension::Torque => TORQUE,
        Dimension::MomentOfInertia => MOMENT_OF_INERTIA,
        Dimension::RotationalDamping => ROTATIONAL_DAMPING,
        Dimension::RotationalStiffness => ROTATIONAL_STIFFNESS,
        Dimension::Frequency => FREQUENCY,
        Dimension::Dimensionless => DIMENSIONLESS,
    }
}

/// The accepted units of a dimension, as listed in error messages (the SI unit first).
/// A plain number is always accepted and taken to be in the SI unit.
pub fn format_units(dim: Dimension) -> &'static str {
    match dim {
        Dimension::Length => "m, mm, cm, km, in, ft",
        Dimension::Area => "m^2, mm^2, cm^2, in^2, ft^2",
        Dimension::Force => "N, kN, MN, lbf, klbf",
        Dimension::Pressure => "Pa, kPa, MPa, GPa, psi, ksi, bar",
        Dimension::Density => "kg/m^3, g/cm^3, lb/ft^3",
        Dimension::Acceleration => "m/s^2, ft/s^2",
        Dimension::AngularVelocity => "rad/s, rpm, rev/min, rev/s, deg/s",
        Dimension::InverseAngularVelocity => "s/rad, s",
        Dimension::Velocity => "m/s, mm/s, m/h, ft/h",
        Dimension::Time => "s, ms, min, h",
        Dimension::Rate => "1/s, s^-1, 1/min",
        Dimension::LinearDamping => "N*s/m, N.s/m, Ns/m, kN*s/m",
        Dimension::Mass => "kg, g, t, lb",
        Dimension::Torque => "N*m, N.m, kN*m, ft*lbf",
        Dimension::MomentOfInertia => "kg*m^2, t*m^2, lb*ft^2",
        Dimension::RotationalDamping => "N*m*s/rad, kN*m*s/rad, ft*lbf*s/rad",
        Dimension::RotationalStiffness => "N*m/rad, kN*m/rad, ft*lbf/rad",
        Dimension::Frequency => "Hz, mHz, 1/s, 1/min",
        Dimension::Dimensionless => "a plain number, or %",
    }
}

/// Brings a unit to a canonical spelling: `·`, `⋅`, `×` and `.` become `*`; superscripts become
/// `^n`; a digit right after a letter is an exponent (`m3` → `m^3`, `s-1` → `s^-1`); spaces
/// around operators are dropped and other spaces mean `*`.
fn normalize_unit(unit: &str) -> String {
    let mut out = String::with_capacity(unit.len() + 4);
    let mut in_superscript = false;
    for c in unit.trim().chars() {
        let sup = match c {
            '⁻' => Some('-'),
            '⁰' => Some('0'),
            '¹' => Some('1'),
            '²' => Some('2'),
            '³' => Some('3'),
            '⁴' => Some('4'),
            '⁵' => Some('5'),
            '⁶' => Some('6'),
            '⁷' => Some('7'),
            '⁸' => Some('8'),
            '⁹' => Some('9'),
            _ => None,
        };
        if let Some(s) = sup {
            if !in_superscript {
                out.push('^');
                in_superscript = true;
            }
            out.push(s);
            continue;
        }
        in_superscript = false;
        match c {
            '·' | '⋅' | '×' | '.' | '∙' => out.push('*'),
            'µ' => out.push('μ'),
            c if c.is_whitespace() => out.push(' '),
            c => out.push(c),
        }
    }
    // Spaces: drop those next to an operator, others mean multiplication.
    let chars: Vec<char> = out.chars().collect();
    let mut spaced = String::with_capacity(chars.len());
    let is_op = |c: char| matches!(c, '*' | '/' | '^' | ' ');
    let mut i = 0;
    while i < chars.len() {
        if chars[i] == ' ' {
            let mut j = i;
            while j < chars.len() && chars[j] == ' ' {
                j += 1;
            }
            let prev = spaced.chars().last();
            let next = chars.get(j).copied();
            if let (Some(p), Some(n)) = (prev, next) {
                if !is_op(p) && !is_op(n) {
                    spaced.push('*');
                }
            }
            i = j;
            continue;
        }
        spaced.push(chars[i]);
        i += 1;
    }
    // Implicit exponents: "m3" -> "m^3", "s-1" -> "s^-1".
    let chars: Vec<char> = spaced.chars().collect();
    let mut result = String::with_capacity(chars.len() + 2);
    for (k, &c) in chars.iter().enumerate() {
        let prev = if k > 0 { Some(chars[k - 1]) } else { None };
        let prev_letter = prev.is_some_and(|p| p.is_alphabetic());
        let exponent_start = c.is_ascii_digit()
            || (c == '-' && chars.get(k + 1).is_some_and(|n| n.is_ascii_digit()));
        if prev_letter && exponent_start {
            result.push('^');
        }
        result.push(c);
    }
    result
}

/// Splits the leading number (`-2.5E2`, `.25`, `3.`, `1e-3`) from the unit after it.
fn split_number(text: &str) -> Option<(&str, &str)> {
    let b = text.as_bytes();
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let mut n = digits(&mut i);
    // a dot, unless it starts a range "1..2"
    if b.get(i) == Some(&b'.') && b.get(i + 1) != Some(&b'.') {
        i += 1;
        n += digits(&mut i);
    }
    if n == 0 {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1 + usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
        if digits(&mut j) > 0 {
            i = j;
        }
    }
    Some(text.split_at(i))
}

/// `x × mul × 10^exp / div`; the power of ten shifts the decimal exponent.
fn apply(x: f64, f: Factor) -> f64 {
    let v = x * f.mul;
    let shifted = match format!("{v:e}").split_once('e') {
        Some((mantissa, e)) if f.exp != 0 => e
            .parse::<i32>()
            .ok()
            .and_then(|e| format!("{mantissa}e{}", e + f.exp).parse().ok())
            .unwrap_or(f64::NAN),
        _ => v,
    };
    shifted / f.div
}

/// Parses `"<number> [unit]"` into the SI value of a quantity of dimension `dim`.
///
/// A number without a unit is taken to be SI. The result is always finite.
pub fn parse_quantity(text: &str, dim: Dimension) -> Result<f64, UnitError> {
    let t = text.trim();
    if t.is_empty() {
        return Err(UnitError::Empty { dim });
    }
    let Some((number, rest)) = split_number(t) else {
        // "inf", "NaN", "infinity" are numbers, just not finite ones.
        let lower = t.trim_start_matches(['+', '-']).to_ascii_lowercase();
        if lower.starts_with("inf") || lower.starts_with("nan") {
            return Err(UnitError::NotFinite {
                text: text.trim().to_string(),
            });
        }
        return Err(UnitError::NotANumber {
            text: t.to_string(),
            dim,
        });
    };
    let unit_text = rest.trim();
    let factor = if unit_text.is_empty() {
        ONE
    } else {
        let unit = normalize_unit(unit_text);
        if dim == Dimension::AngularVelocity && unit.eq_ignore_ascii_case("hz") {
            return Err(UnitError::Ambiguous {
                unit: unit_text.to_string(),
                dim,
                hint: "it may mean rev/s or rad/s; write \"rev/s\", \"rpm\" or \"rad/s\"",
            });
        }
        if dim == Dimension::AngularVelocity && (unit == "1/s" || unit == "s^-1") {
            return Err(UnitError::Ambiguous {
                unit: unit_text.to_string(),
                dim,
                hint: "it does not say whether radians or revolutions are meant; write \"rad/s\" or \"rev/s\"",
            });
        }
        let found = table(dim)
            .iter()
            .find(|def| def.spellings.iter().any(|s| normalize_unit(s) == unit));
        match found {
            Some(def) => def.factor,
            None => {
                return Err(UnitError::UnknownUnit {
                    unit: unit_text.to_string(),
                    dim,
                })
            }
        }
    };
    let x: f64 = number.parse().unwrap_or(f64::NAN);
    let v = apply(x, factor);
    if !v.is_finite() {
        return Err(UnitError::NotFinite {
            text: t.to_string(),
        });
    }
    Ok(v)
}

/// Splits a range `FROM..TO` (e.g. `"10 rpm".."300 rpm"`, `10rpm..300rpm`, `1e3..2e3`) into its
/// two ends, trimmed and with surrounding quotes removed. The ends are not parsed.
pub fn parse_range(text: &str) -> Result<(String, String), UnitError> {
    let bad = |reason: &'static str| UnitError::BadRange {
        text: text.to_string(),
        reason,
    };
    if text.contains("...") {
        return Err(bad("\"...\" is ambiguous; use exactly two dots"));
    }
    let (a, b) = text
        .split_once("..")
        .ok_or_else(|| bad("no \"..\" found"))?;
    if b.contains("..") {
        return Err(bad("more than one \"..\""));
    }
    let clean = |s: &str| -> String {
        let s = s.trim();
        let s = s
            .strip_prefix('"')
            .and_then(|s| s.strip_suffix('"'))
            .or_else(|| s.strip_prefix('\'').and_then(|s| s.strip_suffix('\'')))
            .unwrap_or(s);
        s.trim().to_string()
    };
    let (a, b) = (clean(a), clean(b));
    if a.is_empty() {
        return Err(bad("the lower end is empty"));
    }
    if b.is_empty() {
        return Err(bad("the upper end is empty"));
    }
    Ok((a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn q(text: &str, dim: Dimension) -> f64 {
        parse_quantity(text, dim).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    /// Relative closeness; exact factors are applied with at most a few roundings.
    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn plain_numbers_are_si() {
        assert_eq!(q("0.5", Dimension::Length), 0.5);
        assert_eq!(q("1e-3", Dimension::Force), 1e-3);
        assert_eq!(q("  -2.5E2 ", Dimension::Pressure), -250.0);
        assert_eq!(q("+7", Dimension::Mass), 7.0);
        assert_eq!(q(".25", Dimension::Time), 0.25);
        assert_eq!(q("3.", Dimension::Time), 3.0);
        assert_eq!(q("0", Dimension::Dimensionless), 0.0);
    }

    #[test]
    fn decimal_units_are_exact() {
        // Exactly the literal: decimal shifting, not multiplication by 1e-3.
        assert_eq!(q("108.6 mm", Dimension::Length), 0.1086);
        assert_eq!(q("71.44 mm", Dimension::Length), 0.07144);
        assert_eq!(q("3.5 mm", Dimension::Length), 0.0035);
        assert_eq!(q("1.2mm", Dimension::Length), 0.0012);
        assert_eq!(q("60 MPa", Dimension::Pressure), 60e6);
        assert_eq!(q("210 GPa", Dimension::Pressure), 210e9);
        assert_eq!(q("79 GPa", Dimension::Pressure), 79e9);
        assert_eq!(q("2.5 km", Dimension::Length), 2500.0);
        assert_eq!(q("12 cm", Dimension::Length), 0.12);
        assert_eq!(q("150 kN", Dimension::Force), 150_000.0);
        assert_eq!(q("1.5 MN", Dimension::Force), 1.5e6);
        assert_eq!(q("350 kPa", Dimension::Pressure), 350_000.0);
        assert_eq!(q("2 bar", Dimension::Pressure), 200_000.0);
        assert_eq!(q("7.85 g/cm^3", Dimension::Density), 7850.0);
        assert_eq!(q("10 %", Dimension::Dimensionless), 0.1);
        assert_eq!(q("2 t", Dimension::Mass), 2000.0);
        assert_eq!(q("500 g", Dimension::Mass), 0.5);
        assert_eq!(q("250 ms", Dimension::Time), 0.25);
        assert_eq!(q("2 min", Dimension::Time), 120.0);
        assert_eq!(q("1.5 h", Dimension::Time), 5400.0);
        assert_eq!(q("20 mm/s", Dimension::Velocity), 0.02);
        assert_eq!(q("3 kN*m", Dimension::Torque), 3000.0);
        assert_eq!(q("4 kN*s/m", Dimension::LinearDamping), 4000.0);
    }

    #[test]
    fn field_units_against_exact_factors() {
        assert_eq!(q("1 in", Dimension::Length), 0.0254);
        assert_eq!(q("5 in", Dimension::Length), 0.127);
        assert_eq!(q("6.75 in", Dimension::Length), 0.17145);
        assert_eq!(q("1 ft", Dimension::Length), 0.3048);
        assert_eq!(q("1 lbf", Dimension::Force), 4.4482216152605);
        assert_eq!(q("1 klbf", Dimension::Force), 4448.2216152605);
        assert_eq!(q("1 lb", Dimension::Mass), 0.45359237);
        assert_eq!(q("1 in^2", Dimension::Area), 0.00064516);
        assert!(close(
            q("1 psi", Dimension::Pressure),
            6894.757293168,
            1e-12
        ));
        assert!(close(
            q("1 ksi", Dimension::Pressure),
            6894757.293168,
            1e-12
        ));
        // 1 lb/ft^3 = 0.45359237 / 0.3048^3 = 16.018463373960138...
        assert!(close(
            q("1 lb/ft^3", Dimension::Density),
            16.018_463_373_960_14,
            1e-14
        ));
        assert!(close(
            q("1 rpm", Dimension::AngularVelocity),
            2.0 * PI / 60.0,
            1e-15
        ));
        assert!(close(
            q("60 rev/min", Dimension::AngularVelocity),
            2.0 * PI,
            1e-15
        ));
        assert!(close(
            q("1 rev/s", Dimension::AngularVelocity),
            2.0 * PI,
            1e-15
        ));
        assert!(close(q("180 deg/s", Dimension::AngularVelocity), PI, 1e-15));
        assert!(close(
            q("1 ft*lbf", Dimension::Torque),
            1.3558179483314004,
            1e-15
        ));
        assert!(close(q("3600 m/h", Dimension::Velocity), 1.0, 1e-15));
        assert!(close(
            q("1 ft/h", Dimension::Velocity),
            0.3048 / 3600.0,
            1e-15
        ));
        assert!(close(q("60 1/min", Dimension::Rate), 1.0, 1e-15));
        assert!(close(
            q("32.174 ft/s^2", Dimension::Acceleration),
            9.8066352,
            1e-12
        ));
    }

    #[test]
    fn unicode_and_ascii_spellings() {
        let d = Dimension::Density;
        for s in [
            "7850 kg/m^3",
            "7850 kg/m3",
            "7850 kg/m³",
            "7850kg/m^3",
            "7850 kg / m^3",
        ] {
            assert_eq!(q(s, d), 7850.0, "{s}");
        }
        let t = Dimension::Torque;
        for s in ["2 N*m", "2 N.m", "2 N·m", "2 N⋅m", "2 Nm", "2 N m"] {
            assert_eq!(q(s, t), 2.0, "{s}");
        }
        let c = Dimension::LinearDamping;
        for s in ["5 N*s/m", "5 N.s/m", "5 Ns/m", "5 N·s/m", "5 kg/s"] {
            assert_eq!(q(s, c), 5.0, "{s}");
        }
        let r = Dimension::Rate;
        for s in ["0.5 1/s", "0.5 s^-1", "0.5 s⁻¹", "0.5 s-1", "0.5"] {
            assert_eq!(q(s, r), 0.5, "{s}");
        }
        for s in ["9.81 m/s^2", "9.81 m/s²", "9.81 m/s2"] {
            assert_eq!(q(s, Dimension::Acceleration), 9.81, "{s}");
        }
        assert_eq!(q("0.15 s/rad", Dimension::InverseAngularVelocity), 0.15);
        assert_eq!(q("0.15 s", Dimension::InverseAngularVelocity), 0.15);
        assert_eq!(q("3 rad/s", Dimension::AngularVelocity), 3.0);
        assert_eq!(q("1 m^2", Dimension::Area), 1.0);
        assert_eq!(q("1 m²", Dimension::Area), 1.0);
        assert!(close(
            q("120 RPM", Dimension::AngularVelocity),
            4.0 * PI,
            1e-15
        ));
    }

    #[test]
    fn unknown_units_list_the_accepted_ones() {
        let e = parse_quantity("3 furlong", Dimension::Length).unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown unit \"furlong\" for a length; accepted: m, mm, cm, km, in, ft"
        );
        // Wrong dimension: a pressure unit for a length.
        let e = parse_quantity("3 MPa", Dimension::Length).unwrap_err();
        assert!(matches!(e, UnitError::UnknownUnit { .. }), "{e}");
        // Case matters: mPa is not MPa.
        assert!(parse_quantity("3 mpa", Dimension::Pressure).is_err());
        assert!(parse_quantity("3 M", Dimension::Length).is_err());
    }

    #[test]
    fn hz_is_refused_for_angular_speed() {
        let e = parse_quantity("2 Hz", Dimension::AngularVelocity).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, UnitError::Ambiguous { .. }));
        assert!(msg.contains("ambiguous") && msg.contains("rev/s"), "{msg}");
        let e = parse_quantity("2 1/s", Dimension::AngularVelocity).unwrap_err();
        assert!(matches!(e, UnitError::Ambiguous { .. }), "{e}");
    }

    #[test]
    fn non_finite_and_non_numbers() {
        for s in [
            "nan", "NaN", "inf", "-inf", "infinity", "1e999", "1e400 m", "inf m",
        ] {
            let e = parse_quantity(s, Dimension::Length).unwrap_err();
            assert!(e.to_string().contains("not a finite number"), "{s}: {e}");
        }
        let e = parse_quantity("abc", Dimension::Length).unwrap_err();
        assert!(matches!(e, UnitError::NotANumber { .. }));
        assert!(e.to_string().contains("m, mm, cm"), "{e}");
        let e = parse_quantity("   ", Dimension::Force).unwrap_err();
        assert!(matches!(e, UnitError::Empty { .. }));
        // A dangling exponent letter is read as a unit, and refused.
        assert!(parse_quantity("1e", Dimension::Length).is_err());
        assert!(parse_quantity("1 e3", Dimension::Length).is_err());
        assert_eq!(q("1e-999", Dimension::Length), 0.0);
    }

    #[test]
    fn every_listed_unit_parses() {
        for dim in Dimension::ALL {
            for name in format_units(dim).split(", ") {
                if name.starts_with("a plain number") {
                    continue;
                }
                let name = name.trim_start_matches("or ");
                let text = format!("1 {name}");
                assert!(parse_quantity(&text, dim).is_ok(), "{text} for {dim}");
                assert!(q(&text, dim) > 0.0);
            }
            // And every table spelling is listed or is an alias of a listed unit.
            for def in table(dim) {
                let listed = format_units(dim);
                assert!(
                    def.spellings.iter().any(|s| listed.contains(s)),
                    "{:?} not listed for {dim}",
                    def.spellings
                );
            }
            assert_eq!(q(&format!("2.5 {}", dim.si_unit()), dim), 2.5);
        }
    }

    #[test]
    fn ranges_split_on_two_dots() {
        assert_eq!(
            parse_range("\"10 rpm\"..\"300 rpm\"").unwrap(),
            ("10 rpm".to_string(), "300 rpm".to_string())
        );
        assert_eq!(
            parse_range("10rpm..300rpm").unwrap(),
            ("10rpm".to_string(), "300rpm".to_string())
        );
        assert_eq!(
            parse_range(" 1.5 .. 2.5e3 ").unwrap(),
            ("1.5".to_string(), "2.5e3".to_string())
        );
        assert!(parse_range("10 rpm").is_err());
        assert!(parse_range("..5").is_err());
        assert!(parse_range("5..").is_err());
        assert!(parse_range("1...5").is_err());
        assert!(parse_range("1..2..3").is_err());
        let e = parse_range("10 rpm").unwrap_err().to_string();
        assert!(e.contains("10 rpm") && e.contains(".."), "{e}");
        // The ends parse as quantities.
        let (a, b) = parse_range("10 rpm..300 rpm").unwrap();
        assert!(close(q(&a, Dimension::AngularVelocity), PI / 3.0, 1e-15));
        assert!(close(q(&b, Dimension::AngularVelocity), 10.0 * PI, 1e-15));
    }

    #[test]
    fn normalization() {
        assert_eq!(normalize_unit("kg/m³"), "kg/m^3");
        assert_eq!(normalize_unit("s⁻¹"), "s^-1");
        assert_eq!(normalize_unit("N · s / m"), "N*s/m");
        assert_eq!(normalize_unit("N s/m"), "N*s/m");
        assert_eq!(normalize_unit("kg/m3"), "kg/m^3");
        assert_eq!(normalize_unit("ft.lbf"), "ft*lbf");
    }
}
