//! The top drive on the exact route (docs/model.md#the-top-drive-in-the-loop): what must not
//! depend on the torsional top, and what must.

use drillstab::analysis::wob_limit::{loop_thresholds, threshold_search_range};
use drillstab::analysis::DrillingModel;
use drillstab::params::Params;

fn with_top(p: &Params, controller: &str) -> DrillingModel {
    let (q, _) = p
        .with_overrides(&[("top_drive.controller", controller)])
        .unwrap();
    DrillingModel::new(&q).unwrap()
}

fn hard_rock() -> Params {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/field/hard_rock_pdc.toml"
    );
    Params::from_path(std::path::Path::new(path)).unwrap().0
}

/// The axial bit-bounce threshold Ω_a is the axial loop's alone, 1 + E k_w R_a: the same
/// (to the bisection's 1e-6) whatever the torsional top; the friction loop's Ω_f moves.
#[test]
fn bit_bounce_threshold_does_not_depend_on_the_torsional_top() {
    for p in [Params::default(), hard_rock()] {
        let ideal = DrillingModel::new(&p).unwrap();
        let (lo, hi) = threshold_search_range(&ideal);
        let (a0, f0) = loop_thresholds(&ideal, lo, hi).unwrap();
        for c in ["pi", "soft-speed", "z-torque"] {
            let m = with_top(&p, c);
            let (a, f) = loop_thresholds(&m, lo, hi).unwrap();
            match (a0, a) {
                (Some(x), Some(y)) => assert!((x - y).abs() <= 2e-6 * x, "{c}: Ω_a {x} vs {y}"),
                (x, y) => assert_eq!(x, y, "{c}: Ω_a"),
            }
            eprintln!("{c}: Ω_a {a:?} (ideal {a0:?}), Ω_f {f:?} (ideal {f0:?})");
        }
    }
}

/// On the default route (exact, finite-mode model grown to agree), soft-speed moves W0_max
/// at 150 rpm from 160 kN (ideal top) to 243 kN, and the simulation with the controller
/// confirms both sides of the new boundary: growth rates within 1 % of the linear ones.
#[test]
fn soft_speed_raises_w0_max_and_the_simulation_confirms_it() {
    use drillstab::analysis::wob_limit::wob_limit;
    use drillstab::sim_verify::{verify_point, VerifyOptions};
    let speed = 150.0 * std::f64::consts::PI / 30.0;
    let limit = |m: &DrillingModel| wob_limit(m, speed).unwrap().wob().unwrap();
    let ideal = limit(&DrillingModel::new(&Params::default()).unwrap());
    let soft = with_top(&Params::default(), "soft-speed");
    let w0 = limit(&soft);
    assert!((ideal - 160.018e3).abs() < 0.01e3, "{ideal}");
    assert!((w0 - 242.971e3).abs() < 0.01e3, "{w0}");
    for (wob, stable) in [(0.95 * w0, true), (1.05 * w0, false)] {
        let v = verify_point(&soft, speed, wob, &VerifyOptions::default()).unwrap();
        assert_eq!(v.linear.stable, stable);
        assert!(v.agree && v.growth_matches, "{v:?}");
        let g = v.measured_growth.unwrap();
        assert!(
            (g - v.linear.growth_rate).abs() <= 0.01 * v.linear.growth_rate.abs(),
            "{g} vs {}",
            v.linear.growth_rate
        );
    }
}

/// With a top drive, the finite-mode model (the top rotation as a Craig–Bampton coordinate)
/// converges to the exact route as the torsional mode count grows: the bit receptance R_t(iω)
/// over 0.5–60 rad/s under soft-speed, plain truncation at 4, 8, 16, 32, 64 torsional modes
/// (error falling like 1/n: 6.8e-3, 5.0e-4, 2.4e-4, 1.0e-4, 5.4e-5), and the stick-slip root
/// at 120 rpm / 80 kN within 2e-5 (there the 16 axial modes set the error).
#[test]
fn finite_mode_top_drive_converges_to_the_exact_route() {
    use faer::c64;
    const TOP: &str = "soft-speed";
    let speed = 4.0 * std::f64::consts::PI;
    let soft = |extra: &[(&str, &str)]| {
        let mut sets = vec![("top_drive.controller", TOP)];
        sets.extend_from_slice(extra);
        DrillingModel::new(&Params::default().with_overrides(&sets).unwrap().0).unwrap()
    };
    let exact = soft(&[]);
    let target = exact.exact_point(speed, 80e3).unwrap().unwrap().roots[0];
    let mut last = f64::INFINITY;
    for n in ["4", "8", "16", "32", "64"] {
        let m = soft(&[
            ("analysis.route", "modal"),
            ("model.axial_modes", "16"),
            ("model.torsional_modes", n),
        ]);
        let (mut diff, mut size) = (0.0f64, 0.0f64);
        for k in 0..=60 {
            let l = c64::new(0.0, 0.5 * 120f64.powf(k as f64 / 60.0));
            let (a, b) = (
                m.receptances.torsional.at(l),
                exact.receptances.torsional.at(l),
            );
            diff = diff.max((a - b).norm());
            size = size.max(b.norm());
        }
        let err = diff / size;
        let root = m.point(speed, 80e3).unwrap().rightmost_root;
        let root_err = (root - target).norm() / target.norm();
        eprintln!("n_t = {n}: R_t error {err:e}, root {root} vs {target} ({root_err:e})");
        assert!(err < 0.6 * last, "n_t = {n}: {err} after {last}");
        assert!(root_err < 1e-4, "{root_err}");
        last = err;
    }
    assert!(last < 0.01, "{last}");
}
