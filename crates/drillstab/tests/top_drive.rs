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
