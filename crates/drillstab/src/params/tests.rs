//! Tests of the parameter layer: parsing, units, messages, overrides, round trips.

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
        top_drive: TopDrive::default(),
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
    assert!(err_of("bit.blades", "0").starts_with("bit.blades = \"0\": must be an integer >= 1"));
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
    let dir = std::env::temp_dir().join(format!("drillstab_params_test_{}", std::process::id()));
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

#[test]
fn serde_layer_messages() {
    // Date-times and JSON nulls are refused wherever they are, naming the key.
    let e = toml_err(&default_with("name = \"BHA\"", "name = 1979-05-27"));
    assert!(
        e.starts_with("string.section.2.name = a date-time: no key accepts a date-time"),
        "{e}"
    );
    let e = Params::from_json_str(r#"{"string": {"section": [{"name": null}]}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("string.section.1.name = null"), "{e}");
    // Errors inside the damping table keep the full key.
    let e = Params::d0()
        .with_overrides(&[
            ("damping.model", "rayleigh"),
            ("damping.axial_mass_rate", "1 s"),
        ])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("damping.axial_mass_rate = \"1 s\": unknown unit \"s\" for a rate"),
        "{e}"
    );
    // Missing keys say what the key accepts.
    let e = toml_err(&default_with("length = \"1000 m\"\n", ""));
    assert!(
        e.starts_with("missing key \"string.section.1.length\" (a positive length: "),
        "{e}"
    );
    // Override messages list the accepted keys in file order.
    let e = err_of("model", "1");
    assert!(
        e.ends_with(
            "accepted keys in [model]: top, axial_modes, torsional_modes, \
             state_dependent_delay, velocity_weakening, regenerative"
        ),
        "{e}"
    );
}

/// `[top_drive]`: optional, left out of the tree when ideal, settable with --set on a set
/// that has none; bad values name the key, the value and what is accepted.
#[test]
fn top_drive_keys_are_read_and_checked() {
    let p = Params::default();
    assert!(p.top_drive.is_ideal());
    assert!(!p.to_toml_string().contains("top_drive"));
    let (q, _) = p
        .with_overrides(&[
            ("top_drive.controller", "pi"),
            ("top_drive.inertia", "1500 kg*m^2"),
            ("top_drive.proportional_gain", "8 kN*m*s/rad"),
            ("top_drive.integral_gain", "12000 N*m/rad"),
        ])
        .unwrap();
    assert_eq!(q.top_drive.controller, Controller::Pi);
    assert_eq!(q.top_drive.inertia, Some(1500.0));
    assert_eq!(q.top_drive.proportional_gain, Some(8000.0));
    assert_eq!(q.top_drive.integral_gain, Some(12000.0));
    // round trip through the file layout
    let (r, _) = Params::from_toml_str(&q.to_toml_string()).unwrap();
    assert_eq!(r, q);
    let err = |pairs: &[(&str, &str)]| p.with_overrides(pairs).unwrap_err().to_string();
    let e = err(&[("top_drive.controller", "fuzzy")]);
    assert!(
        e.contains("top_drive.controller") && e.contains("soft-speed"),
        "{e}"
    );
    let e = err(&[
        ("top_drive.controller", "pi"),
        ("top_drive.inertia", "-5 kg*m^2"),
    ]);
    assert!(e.contains("top_drive.inertia") && e.contains("-5"), "{e}");
    let e = err(&[
        ("top_drive.controller", "pi"),
        ("top_drive.proportional_gain", "0"),
    ]);
    assert!(
        e.contains("top_drive.proportional_gain") && e.contains("undamped"),
        "{e}"
    );
    let e = err(&[
        ("top_drive.controller", "soft-speed"),
        ("top_drive.tuning_frequency", "0 Hz"),
    ]);
    assert!(
        e.contains("top_drive.tuning_frequency") && e.contains("positive"),
        "{e}"
    );
    let e = err(&[
        ("top_drive.controller", "soft-speed"),
        ("top_drive.integral_gain", "5"),
    ]);
    assert!(
        e.contains("top_drive.integral_gain") && e.contains("derives"),
        "{e}"
    );
    let e = err(&[
        ("top_drive.controller", "pi"),
        ("top_drive.max_torque", "0 N*m"),
    ]);
    assert!(e.contains("top_drive.max_torque"), "{e}");
    // k_i = 0 (a matched termination) is a valid top for the exact route; the SDM refuses
    // it where it is needed (`ModelError::Unsupported`)
    assert!(p
        .with_overrides(&[
            ("top_drive.controller", "pi"),
            ("top_drive.integral_gain", "0")
        ])
        .is_ok());
    let e = err(&[("top_drive.gain", "5")]);
    assert!(
        e.contains("top_drive.gain") && e.contains("proportional_gain"),
        "{e}"
    );
    let (_, warnings) = p.with_overrides(&[("top_drive.inertia", "5")]).unwrap();
    assert!(
        warnings.iter().any(|w| w.contains("ignored")),
        "{warnings:?}"
    );
}
