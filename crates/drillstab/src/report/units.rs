//! Units of what the tool prints and draws. Every computation is in SI; a [`UnitSystem`]
//! only scales values and names their units at the edges (printed tables, figure axes,
//! captions). JSON and CSV files stay SI, with the unit in each key.
//!
//! | quantity            | SI      | field    | 1 field unit in SI        |
//! |---------------------|---------|----------|---------------------------|
//! | rotary / bit speed  | rpm     | rpm      | —                         |
//! | WOB, forces         | kN      | klbf     | 4 448.221 615 260 5 N     |
//! | torque              | kN·m    | kft·lbf  | 1 355.817 948 331 4 N·m   |
//! | rate of penetration | m/h     | ft/h     | 0.3048 m / 3600 s         |
//! | depth of cut        | mm/rev  | in/rev   | 0.0254 m                  |
//! | length              | m       | ft       | 0.3048 m                  |
//!
//! Rotary speed is in rpm in both systems (what a driller reads off the rig); angular
//! frequencies and growth rates stay rad/s and 1/s.

/// The unit system of printed tables and figure axes (`--units si|field`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum UnitSystem {
    /// SI (kN, kN·m, m/h, mm).
    #[default]
    Si,
    /// Oilfield units (klbf, kft·lbf, ft/h, in).
    Field,
}

/// A display unit: its symbol and the factor from SI (`shown = si_value * per_si`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    /// Unit symbol, as printed in a table header or an axis label.
    pub symbol: &'static str,
    /// Display units per SI unit.
    pub per_si: f64,
}

impl DisplayUnit {
    /// `si` in this unit.
    pub fn of(self, si: f64) -> f64 {
        si * self.per_si
    }

    /// `shown` (in this unit) back to SI.
    pub fn to_si(self, shown: f64) -> f64 {
        shown / self.per_si
    }
}

/// One pound-force in newtons (exact by definition of the pound and g_n).
pub const LBF_N: f64 = 4.448_221_615_260_5;
/// One foot in metres (exact).
pub const FT_M: f64 = 0.3048;
/// One inch in metres (exact).
pub const IN_M: f64 = 0.0254;
/// rpm per rad/s.
pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

impl UnitSystem {
    /// The names accepted by `--units`.
    pub const NAMES: &'static str = "si, field";

    /// Parses `si` or `field` (case-insensitive).
    pub fn parse(text: &str) -> Option<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "si" => Some(Self::Si),
            "field" => Some(Self::Field),
            _ => None,
        }
    }

    /// The name of the system (`si` or `field`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Si => "si",
            Self::Field => "field",
        }
    }

    /// Rotary and bit speed: rpm in both systems.
    pub fn speed(self) -> DisplayUnit {
        DisplayUnit {
            symbol: "rpm",
            per_si: RPM_PER_RAD_S,
        }
    }

    /// WOB and other forces: kN or klbf.
    pub fn force(self) -> DisplayUnit {
        match self {
            Self::Si => DisplayUnit {
                symbol: "kN",
                per_si: 1e-3,
            },
            Self::Field => DisplayUnit {
                symbol: "klbf",
                per_si: 1e-3 / LBF_N,
            },
        }
    }

    /// Torque: kN·m or kft·lbf.
    pub fn torque(self) -> DisplayUnit {
        match self {
            Self::Si => DisplayUnit {
                symbol: "kN·m",
                per_si: 1e-3,
            },
            Self::Field => DisplayUnit {
                symbol: "kft·lbf",
                per_si: 1e-3 / (LBF_N * FT_M),
            },
        }
    }

    /// Rate of penetration: m/h or ft/h.
    pub fn rop(self) -> DisplayUnit {
        match self {
            Self::Si => DisplayUnit {
                symbol: "m/h",
                per_si: 3600.0,
            },
            Self::Field => DisplayUnit {
                symbol: "ft/h",
                per_si: 3600.0 / FT_M,
            },
        }
    }

    /// Depth of cut per revolution: mm/rev or in/rev.
    pub fn depth_of_cut(self) -> DisplayUnit {
        match self {
            Self::Si => DisplayUnit {
                symbol: "mm/rev",
                per_si: 1e3,
            },
            Self::Field => DisplayUnit {
                symbol: "in/rev",
                per_si: 1.0 / IN_M,
            },
        }
    }

    /// Length and depth: m or ft.
    pub fn length(self) -> DisplayUnit {
        match self {
            Self::Si => DisplayUnit {
                symbol: "m",
                per_si: 1.0,
            },
            Self::Field => DisplayUnit {
                symbol: "ft",
                per_si: 1.0 / FT_M,
            },
        }
    }
}

/// `x` rounded to `digits` significant digits, with `-0` turned into `0`: what JSON and
/// tables print, so that `59.99999999999999` reads `60` and `-7.1e-15` next to values of
/// order 1 is not mistaken for a result. `digits` = 10 keeps far more than any result here
/// is converged to (see docs/outputs.md) and removes only floating-point noise.
pub fn clean(x: f64, digits: i32) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return if x == 0.0 { 0.0 } else { x };
    }
    let magnitude = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits - 1 - magnitude);
    let r = if scale.is_finite() && scale > 0.0 {
        (x * scale).round() / scale
    } else {
        x
    };
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Field factors against independently known conversions.
    #[test]
    fn field_factors() {
        let f = UnitSystem::Field;
        // 100 klbf = 444.822 kN
        assert!((f.force().to_si(100.0) - 444_822.161_526_05).abs() < 1e-6);
        // 1 kft·lbf = 1355.818 N·m
        assert!((f.torque().to_si(1.0) - 1_355.817_948_331_4).abs() < 1e-9);
        // 100 ft/h = 30.48 m/h
        let si = f.rop().to_si(100.0);
        assert!((UnitSystem::Si.rop().of(si) - 30.48).abs() < 1e-12);
        // 1 in/rev = 25.4 mm/rev
        let d = f.depth_of_cut().to_si(1.0);
        assert!((UnitSystem::Si.depth_of_cut().of(d) - 25.4).abs() < 1e-12);
        assert!((f.length().of(0.3048) - 1.0).abs() < 1e-15);
        assert_eq!(f.speed().symbol, "rpm");
        assert!((f.speed().of(2.0 * std::f64::consts::PI) - 60.0).abs() < 1e-12);
    }

    #[test]
    fn parse_names() {
        assert_eq!(UnitSystem::parse("SI"), Some(UnitSystem::Si));
        assert_eq!(UnitSystem::parse(" field"), Some(UnitSystem::Field));
        assert_eq!(UnitSystem::parse("imperial"), None);
    }

    /// Noise goes, meaningful digits stay.
    #[test]
    fn clean_removes_noise_only() {
        assert_eq!(clean(59.999_999_999_999_99, 10), 60.0);
        assert_eq!(clean(-0.0, 10), 0.0);
        assert!(clean(-0.0, 10).is_sign_positive());
        assert_eq!(clean(170_570.037_247_905_1, 10), 170_570.037_2);
        assert_eq!(clean(1.318_474_123_456e-7, 7), 1.318_474e-7);
        assert_eq!(clean(-7.1e-15, 10), -7.1e-15);
        assert!(clean(f64::NAN, 10).is_nan());
    }
}
