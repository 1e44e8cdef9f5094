//! Physical quantities written with units: `"1000 m"`, `"5 in"`, `"60 MPa"`, `"120 rpm"`.
//!
//! [`parse_quantity`] turns such a text into its SI value for a given [`Dimension`]. A plain
//! number (`"0.5"`, `"1e-3"`) is taken to be in SI units already. Units made of powers of ten
//! and of the exactly defined field units (in, ft, lb, lbf, ...) are applied in exact decimal
//! arithmetic, so `"108.6 mm"` gives exactly the `f64` nearest to 0.1086 and `"5 in"` exactly
//! the one nearest to 0.127. The others (psi, rpm, deg/s, m/h, ...) cost at most a couple of
//! roundings.
//!
//! ASCII and Unicode spellings are both accepted: `N*m`, `N.m`, `N·m`, `kg/m^3`, `kg/m3`,
//! `kg/m³`, `s^-1`, `s⁻¹`, with or without spaces between the number and the unit.

use std::fmt;

use thiserror::Error;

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
    /// a pure number
    Dimensionless,
}

impl Dimension {
    /// Every dimension, in declaration order.
    pub const ALL: [Dimension; 15] = [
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
    Empty { dim: Dimension },
    /// The text does not start with a number.
    #[error("\"{text}\" is not a number with a unit for {}; accepted units: {}", .dim.article_name(), format_units(*.dim))]
    NotANumber { text: String, dim: Dimension },
    /// NaN or infinity (also a number too large for an f64).
    #[error("\"{text}\": not a finite number")]
    NotFinite { text: String },
    /// The unit is not one of those accepted for the dimension.
    #[error("unknown unit \"{unit}\" for {}; accepted: {}", .dim.article_name(), format_units(*.dim))]
    UnknownUnit { unit: String, dim: Dimension },
    /// The unit is deliberately refused because it can be read in more than one way.
    #[error("unit \"{unit}\" is ambiguous for {}: {hint}; accepted: {}", .dim.article_name(), format_units(*.dim))]
    Ambiguous {
        unit: String,
        dim: Dimension,
        hint: &'static str,
    },
    /// A range `A..B` that could not be split.
    #[error(
        "\"{text}\" is not a range: {reason} (write it as FROM..TO, e.g. \"10 rpm..300 rpm\")"
    )]
    BadRange { text: String, reason: &'static str },
}

/// A unit conversion factor to SI.
#[derive(Debug, Clone, Copy)]
enum Factor {
    /// Exactly `m × 10^e`.
    Dec(u64, i32),
    /// Exactly `(m1 × 10^e1) / (m2 × 10^e2)`.
    Ratio(u64, i32, u64, i32),
    /// Irrational (π) factors.
    Float(f64),
}

struct UnitDef {
    /// Spellings; the first one is the one listed in messages.
    spellings: &'static [&'static str],
    factor: Factor,
}

const fn u(spellings: &'static [&'static str], factor: Factor) -> UnitDef {
    UnitDef { spellings, factor }
}

use Factor::{Dec, Float, Ratio};

// Exact definitions: 1 in = 0.0254 m, 1 ft = 0.3048 m, 1 lb = 0.45359237 kg,
// 1 lbf = 0.45359237 kg × 9.80665 m/s² = 4.4482216152605 N.
const LBF: Factor = Dec(44_482_216_152_605, -13);
const KLBF: Factor = Dec(44_482_216_152_605, -10);
// 1 psi = 1 lbf / in² = 4.4482216152605 / 0.00064516 Pa
const PSI: Factor = Ratio(44_482_216_152_605, -13, 64_516, -8);
const KSI: Factor = Ratio(44_482_216_152_605, -10, 64_516, -8);
// 1 lb/ft³ = 0.45359237 / 0.3048³ kg/m³ = 0.45359237 / 0.028316846592
const LB_PER_FT3: Factor = Ratio(45_359_237, -8, 28_316_846_592, -12);
const PI_OVER_30: Factor = Float(std::f64::consts::PI / 30.0);
const TWO_PI: Factor = Float(2.0 * std::f64::consts::PI);
const PI_OVER_180: Factor = Float(std::f64::consts::PI / 180.0);
// 1 ft·lbf = 0.3048 × 4.4482216152605 N·m = 1.35581794833140040 N·m (exact decimal)
const FT_LBF: Factor = Dec(135_581_794_833_140_040, -17);

const LENGTH: &[UnitDef] = &[
    u(&["m"], Dec(1, 0)),
    u(&["mm"], Dec(1, -3)),
    u(&["cm"], Dec(1, -2)),
    u(&["km"], Dec(1, 3)),
    u(&["in", "inch"], Dec(254, -4)),
    u(&["ft"], Dec(3048, -4)),
];
const AREA: &[UnitDef] = &[
    u(&["m^2"], Dec(1, 0)),
    u(&["mm^2"], Dec(1, -6)),
    u(&["cm^2"], Dec(1, -4)),
    u(&["in^2"], Dec(64_516, -8)),
    u(&["ft^2"], Dec(9_290_304, -8)),
];
const FORCE: &[UnitDef] = &[
    u(&["N"], Dec(1, 0)),
    u(&["kN"], Dec(1, 3)),
    u(&["MN"], Dec(1, 6)),
    u(&["lbf"], LBF),
    u(&["klbf", "kip"], KLBF),
];
const PRESSURE: &[UnitDef] = &[
    u(&["Pa", "N/m^2"], Dec(1, 0)),
    u(&["kPa"], Dec(1, 3)),
    u(&["MPa", "N/mm^2"], Dec(1, 6)),
    u(&["GPa"], Dec(1, 9)),
    u(&["psi"], PSI),
    u(&["ksi"], KSI),
    u(&["bar"], Dec(1, 5)),
];
const DENSITY: &[UnitDef] = &[
    u(&["kg/m^3"], Dec(1, 0)),
    u(&["g/cm^3"], Dec(1, 3)),
    u(&["lb/ft^3"], LB_PER_FT3),
];
const ACCELERATION: &[UnitDef] = &[u(&["m/s^2"], Dec(1, 0)), u(&["ft/s^2"], Dec(3048, -4))];
const ANGULAR_VELOCITY: &[UnitDef] = &[
    u(&["rad/s"], Dec(1, 0)),
    u(&["rpm", "RPM", "rev/min", "r/min"], PI_OVER_30),
    u(&["rev/s"], TWO_PI),
    u(&["deg/s"], PI_OVER_180),
];
const INVERSE_ANGULAR_VELOCITY: &[UnitDef] = &[u(&["s/rad", "s"], Dec(1, 0))];
const VELOCITY: &[UnitDef] = &[
    u(&["m/s"], Dec(1, 0)),
    u(&["mm/s"], Dec(1, -3)),
    u(&["m/h", "m/hr"], Ratio(1, 0, 36, 2)),
    u(&["ft/h", "ft/hr"], Ratio(3048, -4, 36, 2)),
];
const TIME: &[UnitDef] = &[
    u(&["s"], Dec(1, 0)),
    u(&["ms"], Dec(1, -3)),
    u(&["min"], Dec(60, 0)),
    u(&["h"], Dec(3600, 0)),
];
const RATE: &[UnitDef] = &[
    u(&["1/s", "s^-1"], Dec(1, 0)),
    u(&["1/min", "min^-1"], Ratio(1, 0, 60, 0)),
];
const LINEAR_DAMPING: &[UnitDef] = &[
    u(&["N*s/m", "Ns/m", "kg/s"], Dec(1, 0)),
    u(&["kN*s/m", "kNs/m"], Dec(1, 3)),
];
const MASS: &[UnitDef] = &[
    u(&["kg"], Dec(1, 0)),
    u(&["g"], Dec(1, -3)),
    u(&["t"], Dec(1, 3)),
    u(&["lb"], Dec(45_359_237, -8)),
];
const TORQUE: &[UnitDef] = &[
    u(&["N*m", "Nm"], Dec(1, 0)),
    u(&["kN*m", "kNm"], Dec(1, 3)),
    u(&["ft*lbf", "lbf*ft"], FT_LBF),
];
const DIMENSIONLESS: &[UnitDef] = &[u(&["%"], Dec(1, -2))];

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

/// A decimal number split from the text: `negative`, the digits (no dot) and the decimal
/// exponent, so that value = ± digits × 10^exponent. `rest` is the text after the number.
struct Decimal<'a> {
    negative: bool,
    digits: String,
    exponent: i64,
    number_text: &'a str,
    rest: &'a str,
}

fn scan_number(text: &str) -> Option<Decimal<'_>> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut negative = false;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        negative = b[i] == b'-';
        i += 1;
    }
    let mut digits = String::new();
    let mut n_int = 0;
    while i < b.len() && b[i].is_ascii_digit() {
        digits.push(b[i] as char);
        i += 1;
        n_int += 1;
    }
    let mut n_frac = 0i64;
    if i < b.len() && b[i] == b'.' && !(i + 1 < b.len() && b[i + 1] == b'.') {
        i += 1;
        while i < b.len() && b[i].is_ascii_digit() {
            digits.push(b[i] as char);
            i += 1;
            n_frac += 1;
        }
    }
    if n_int == 0 && n_frac == 0 {
        return None;
    }
    let mut exponent = 0i64;
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        let mut exp_negative = false;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            exp_negative = b[j] == b'-';
            j += 1;
        }
        let start = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > start {
            // Saturate absurd exponents; the f64 parse then gives 0 or inf.
            let e: i64 = text[start..j].parse().unwrap_or(1_000_000).min(1_000_000);
            exponent = if exp_negative { -e } else { e };
            i = j;
        }
    }
    Some(Decimal {
        negative,
        digits,
        exponent: exponent - n_frac,
        number_text: &text[..i],
        rest: &text[i..],
    })
}

/// `± digits × m × 10^(exponent + e)`, correctly rounded when the product fits in a u128.
fn exact_product(d: &Decimal<'_>, m: u64, e: i32) -> f64 {
    let trimmed = d.digits.trim_start_matches('0');
    let sign = if d.negative { -1.0 } else { 1.0 };
    if trimmed.is_empty() {
        return 0.0 * sign;
    }
    if trimmed.len() <= 20 {
        if let Ok(n) = trimmed.parse::<u128>() {
            if let Some(p) = n.checked_mul(u128::from(m)) {
                let s = format!("{}e{}", p, d.exponent + i64::from(e));
                if let Ok(v) = s.parse::<f64>() {
                    return sign * v;
                }
            }
        }
    }
    // Very long mantissas: plain floating point.
    let v: f64 = d.number_text.parse().unwrap_or(f64::NAN);
    v * (m as f64) * 10f64.powi(e)
}

fn apply(d: &Decimal<'_>, factor: Factor) -> f64 {
    match factor {
        Factor::Dec(m, e) => exact_product(d, m, e),
        Factor::Ratio(m1, e1, m2, e2) => {
            let num = exact_product(d, m1, e1);
            let den: f64 = format!("{m2}e{e2}").parse().unwrap_or(f64::NAN);
            num / den
        }
        Factor::Float(f) => exact_product(d, 1, 0) * f,
    }
}

/// Parses `"<number> [unit]"` into the SI value of a quantity of dimension `dim`.
///
/// A number without a unit is taken to be SI. The result is always finite.
pub fn parse_quantity(text: &str, dim: Dimension) -> Result<f64, UnitError> {
    let t = text.trim();
    if t.is_empty() {
        return Err(UnitError::Empty { dim });
    }
    let Some(d) = scan_number(t) else {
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
    let unit_text = d.rest.trim();
    let factor = if unit_text.is_empty() {
        Factor::Dec(1, 0)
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
    let v = apply(&d, factor);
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
