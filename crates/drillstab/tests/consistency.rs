//! The consistency suite of issue #22 (item 5, docs/validation.md#consistency-suite): on every
//! field case of examples/field/, the default set, and randomly drawn field-plausible sets, the
//! commands answer alike at the same speed:
//!
//! * **counts**: at every point checked, the finite-mode model checked there
//!   ([`DrillingModel::for_point`]) has as many right-half-plane roots as the continuous
//!   string (the exact route's argument-principle count), and where the exact rightmost root
//!   is more than [`ROOT_TOLERANCE`] from the axis its SDM verdict (`point`'s finite-mode
//!   check) is the exact one;
//! * **`point` = `wob-limit`**: with W0_max from `wob-limit` (certified by the counts), the
//!   exact verdict of `point` is stable at W_f + f (W0_max − W_f) for f = 0.3 and 0.97 and
//!   unstable at f = 1.03; where `wob-limit` says "unstable at every WOB", `point` is
//!   unstable just above W_f and halfway to the WOB ceiling of the set; where it finds no
//!   limit below its ceiling, `point` is stable halfway there;
//! * **`threshold` = `wob-limit`**: a speed inside one of the threshold's stable intervals
//!   (at small WOB, W0 → W_f⁺) has a W0_max > W_f (or none below the ceiling); a speed
//!   outside them is "unstable at every WOB".
//!
//! Field-plausible sets ([`random_case`]): 500–5000 m of 3½–5½ in pipe, 50–300 m of 6–8 in
//! collars, a 6½–12¼ in bit (at least ½ in over the collars), ε 20–200 MPa, σ 20–150 MPa,
//! wearflat 0.5–4 mm, on the hard-rock case's other keys; speeds 40–250 rpm; WOBs between
//! W_f and min(string weight, 5 klbf per inch of bit diameter). The generator is a seeded
//! LCG: the same sets on every run.
//!
//! `cargo test --release -p drillstab --test consistency` runs the cases (but the uniform rod)
//! and 6 random sets; `-- --ignored` runs the uniform rod and 200 random sets
//! (`DRILLSTAB_CONSISTENCY_SETS` others) on every core.

use drillstab::analysis::wob_limit::{threshold_speed, wob_just_above_wearflat, wob_limit, WobMax};
use drillstab::{DrillingModel, Params};
use std::f64::consts::PI;
use std::path::PathBuf;

const RPM: f64 = PI / 30.0;

/// How far (in Re λ, 1/s) the SDM's rightmost root may lie from the exact one, as in
/// field_cases.rs: where the exact rightmost root is closer to the axis than this, the SDM
/// verdict is not compared (the counts still are).
const ROOT_TOLERANCE: f64 = 0.1;

/// The fractions of W0_max − W_f checked below (stable) and above (unstable) the limit; the
/// certificate of `wob-limit` brackets it to ±0.5 % in depth of cut, i.e. in W0 − W_f.
const BELOW: [f64; 2] = [0.3, 0.97];
const ABOVE: f64 = 1.03;

fn case(name: &str) -> Params {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/field")
        .join(format!("{name}.toml"));
    Params::from_path(&path).unwrap().0
}

const CASES: &[&str] = &[
    "hard_rock_pdc",
    "soft_formation",
    "deep_slim_hole",
    "lightly_damped",
    "long_bha",
    "stick_slip_period",
];

/// The WOB ceiling of a set: min(string weight, 5 klbf per inch of bit diameter) [N].
fn wob_ceiling(m: &DrillingModel) -> f64 {
    let weight = m.structure.total_mass * m.params.string.gravity;
    let diameter_in = 2.0 * m.params.bit.radius / 0.0254;
    weight.min(5000.0 * 4.448_221_615_260_5 * diameter_in)
}

/// What one set showed: the points checked, and every disagreement found (empty: none).
#[derive(Default)]
struct Report {
    points: usize,
    speeds: usize,
    failures: Vec<String>,
}

impl Report {
    fn fail(&mut self, what: String) {
        eprintln!("DISAGREEMENT {what}");
        self.failures.push(what);
    }

    /// `point` at (Ω, W0): the exact verdict, its count against the finite-mode model's,
    /// and the SDM verdict where the margin allows; returns the exact verdict's stability
    /// (None: no clean count there, a root on the axis).
    fn point(&mut self, name: &str, m: &DrillingModel, speed: f64, wob: f64) -> Option<bool> {
        let at = format!("{name} at {:.3} rpm, {:.1} N", speed / RPM, wob);
        let (_, sdm, exact) = match m.point_with_exact(speed, wob) {
            Ok(v) => v,
            Err(drillstab::ModelError::Dde(e)) => {
                // the SDM refuses a map it cannot certify: no verdict, said so
                eprintln!("{at}: no SDM verdict: {e}");
                return m.exact_point(speed, wob).ok().flatten().map(|e| e.stable);
            }
            Err(e) => {
                self.fail(format!("{at}: point failed: {e}"));
                return None;
            }
        };
        let e = exact?;
        self.points += 1;
        if e.finite_mode_unstable_roots != Some(e.unstable_roots) {
            self.fail(format!(
                "{at}: exact count {} against the finite-mode count {:?} ({:?} modes)",
                e.unstable_roots, e.finite_mode_unstable_roots, e.finite_mode_modes
            ));
        }
        let margin = e.rightmost().map_or(1.0, |r| r.re.abs());
        if margin > ROOT_TOLERANCE && sdm.stable != e.stable {
            self.fail(format!(
                "{at}: SDM {} (root {}) against exact {} (rightmost {:?})",
                sdm.stable,
                sdm.rightmost_root,
                e.stable,
                e.rightmost()
            ));
        }
        Some(e.stable)
    }

    /// Every check of one set at `speeds` [rad/s].
    fn set(&mut self, name: &str, m: &DrillingModel, speeds: &[f64]) {
        let w_f = m.bit.wearflat_force();
        let ceiling = wob_ceiling(m);
        let clock = std::time::Instant::now();
        let threshold = match threshold_speed(m) {
            Ok(t) => t,
            Err(e) => return self.fail(format!("{name}: threshold failed: {e}")),
        };
        let windows = threshold.as_ref().and_then(|t| t.windows.clone());
        eprintln!(
            "{name}: threshold in {:.1} s",
            clock.elapsed().as_secs_f64()
        );
        for &speed in speeds {
            self.speeds += 1;
            let at = format!("{name} at {:.3} rpm", speed / RPM);
            eprintln!("{at}: from {:.1} s", clock.elapsed().as_secs_f64());
            let limit = match wob_limit(m, speed) {
                Ok(l) => l,
                Err(e) => {
                    self.fail(format!("{at}: wob-limit failed: {e}"));
                    continue;
                }
            };
            // threshold = wob-limit: the stable intervals at small WOB are the speeds with a
            // W0_max above W_f (away from their edges, where either may round)
            if let Some(w) = &windows {
                let inside = |s: f64| w.stable.iter().any(|i| i.0 < s && s < i.1);
                let near_edge = w
                    .stable
                    .iter()
                    .flat_map(|i| [i.0, i.1])
                    .any(|e| (speed - e).abs() < 1e-3 * e);
                let walked = w.range.0 < speed && speed < w.range.1;
                let has_limit = !matches!(limit.wob_max, WobMax::UnstableAtEveryWob);
                if walked && !near_edge && inside(speed) != has_limit {
                    self.fail(format!(
                        "{at}: threshold's stable intervals {:?} say {}, wob-limit says {:?}",
                        w.stable,
                        inside(speed),
                        limit.wob_max
                    ));
                }
            }
            // point = wob-limit
            let mut expect = |wob: f64, stable: bool, what: &str| {
                if wob <= w_f || wob > ceiling {
                    return;
                }
                if let Some(got) = self.point(name, m, speed, wob) {
                    if got != stable {
                        self.fail(format!(
                            "{at}, {wob:.1} N ({what}): point says stable = {got}, wob-limit \
                             {:?}",
                            limit.wob_max
                        ));
                    }
                }
            };
            match limit.wob_max {
                WobMax::Limit { wob, .. } => {
                    for f in BELOW {
                        expect(w_f + f * (wob - w_f), true, "below W0_max");
                    }
                    expect(w_f + ABOVE * (wob - w_f), false, "above W0_max");
                }
                WobMax::UnstableAtEveryWob => {
                    expect(wob_just_above_wearflat(m, speed), false, "just above W_f");
                    expect(0.5 * (w_f + ceiling), false, "unstable at every WOB");
                }
                WobMax::NoLimitBelow { ceiling: c } => {
                    expect(
                        0.5 * (w_f + c.min(ceiling)),
                        true,
                        "no limit below the ceiling",
                    );
                }
            }
        }
    }
}

fn model(p: &Params) -> Result<DrillingModel, drillstab::ModelError> {
    faer::set_global_parallelism(faer::Par::Seq);
    DrillingModel::new(p)
}

/// The speeds of the corpus checks [rpm].
const CASE_RPM: [f64; 4] = [60.0, 120.0, 180.0, 240.0];

fn cases(names: &[&str]) {
    let mut r = Report::default();
    for &name in names {
        let p = if name == "default" {
            Params::default()
        } else {
            case(name)
        };
        let m = model(&p).unwrap();
        let speeds: Vec<f64> = CASE_RPM.iter().map(|s| s * RPM).collect();
        r.set(name, &m, &speeds);
    }
    eprintln!(
        "{names:?}: {} speeds, {} points checked",
        r.speeds, r.points
    );
    assert!(r.points >= 4 * names.len(), "{} points", r.points);
    assert!(r.failures.is_empty(), "{}", r.failures.join("\n"));
}

#[test]
fn the_commands_agree_on_the_hard_rock_and_default_sets() {
    cases(&["hard_rock_pdc", "default"]);
}

#[test]
fn the_commands_agree_on_the_other_field_cases() {
    cases(&CASES[1..]);
}

/// A field-plausible set drawn from `seed` (module documentation) and two speeds [rad/s].
fn random_case(seed: u64) -> (Params, Vec<f64>) {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move |lo: f64, hi: f64| -> f64 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let pipe_od = next(3.5, 5.5);
    let bit = next(6.5, 12.25);
    let bha_od = next(6.0, 8.0_f64.min(bit - 0.5));
    let set = [
        (
            "string.section.pipe.length",
            format!("{} m", next(500.0, 5000.0)),
        ),
        (
            "string.section.pipe.outer_diameter",
            format!("{pipe_od} in"),
        ),
        (
            "string.section.pipe.inner_diameter",
            format!("{} in", pipe_od * next(0.78, 0.88)),
        ),
        (
            "string.section.BHA.length",
            format!("{} m", next(50.0, 300.0)),
        ),
        ("string.section.BHA.outer_diameter", format!("{bha_od} in")),
        (
            "string.section.BHA.inner_diameter",
            format!("{} in", next(2.25, 3.0)),
        ),
        ("bit.radius", format!("{} in", 0.5 * bit)),
        (
            "rock.intrinsic_specific_energy",
            format!("{} MPa", next(20.0, 200.0)),
        ),
        (
            "rock.contact_strength",
            format!("{} MPa", next(20.0, 150.0)),
        ),
        ("rock.wearflat_length", format!("{} mm", next(0.5, 4.0))),
    ];
    let p = case("hard_rock_pdc").with_overrides(&set).unwrap().0;
    let speeds = vec![next(40.0, 250.0) * RPM, next(40.0, 250.0) * RPM];
    (p, speeds)
}

fn random_sets(seeds: impl Iterator<Item = u64>) -> Report {
    let mut r = Report::default();
    for seed in seeds {
        let (p, speeds) = random_case(seed);
        let m = match model(&p) {
            Ok(m) => m,
            Err(drillstab::ModelError::Receptance(e)) => {
                eprintln!("seed {seed}: refused: {e}");
                continue;
            }
            Err(e) => {
                r.fail(format!("seed {seed}: the model failed: {e}"));
                continue;
            }
        };
        r.set(&format!("seed {seed}"), &m, &speeds);
    }
    r
}

/// The uniform rod of the published distributed model (examples/field/uniform_rod.toml):
/// its SDM needs thousands of steps per delay at low speed (minutes per point), so it runs
/// with the ignored variant: `cargo test --release -p drillstab --test consistency --
/// --ignored`.
#[test]
#[ignore]
fn the_commands_agree_on_the_uniform_rod() {
    cases(&["uniform_rod"]);
}

#[test]
fn the_commands_agree_on_random_field_plausible_sets() {
    let r = random_sets(0..6);
    eprintln!(
        "6 random sets: {} speeds, {} points checked",
        r.speeds, r.points
    );
    assert!(r.points >= 12, "{} points", r.points);
    assert!(r.failures.is_empty(), "{}", r.failures.join("\n"));
}

/// [`the_commands_agree_on_random_field_plausible_sets`] on 200 sets
/// (`DRILLSTAB_CONSISTENCY_SETS` others) on every core: `cargo test --release -p drillstab
/// --test consistency -- --ignored`.
#[test]
#[ignore]
fn the_commands_agree_on_many_random_field_plausible_sets() {
    let n: u64 = std::env::var("DRILLSTAB_CONSISTENCY_SETS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200);
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()) as u64;
    let reports: Vec<Report> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| scope.spawn(move || random_sets((6..6 + n).filter(move |s| s % threads == t))))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let points: usize = reports.iter().map(|r| r.points).sum();
    let failures: Vec<&String> = reports.iter().flat_map(|r| &r.failures).collect();
    eprintln!(
        "{n} random sets: {points} points checked, {} disagreements",
        failures.len()
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
