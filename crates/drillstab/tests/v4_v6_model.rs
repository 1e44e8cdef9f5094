//! docs/validation.md#v4-axial-rigid-body-alone and V6: the drilling model's linearization on cases with known answers.

mod common;

use drillstab::bit::BitRock;
use drillstab::dde::{analyse, Method, Order, TRIVIAL_TOLERANCE};
use drillstab::linear::{linearize, Variants};
use drillstab::params::{Params, TopBoundary};
use drillstab::steady::steady_state;
use drillstab::structure::Structure;
use faer::c64;

/// m ü + k_w[u − u(t−τ0)] = 0 at rotary speed Ω (the bit only cuts: W0 just above W_f).
fn rigid_body_growth(bit: &BitRock, m: f64, speed: f64, k: usize) -> f64 {
    let s = Structure::from_lumped(&[(m, 0.0, 0.0)], &[], TopBoundary::Hook);
    let steady = steady_state(bit, 0.0, speed, bit.wearflat_force() * 1.001).unwrap();
    let lin = linearize(&s, bit, &steady, Variants::default()).unwrap();
    analyse(
        &lin.dde,
        &Method::new(Order::First, k),
        Some(TRIVIAL_TOLERANCE),
    )
    .unwrap()
    .spectrum
    .growth_rate
}

#[test]
fn v4_rigid_body_threshold_speed() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let params = Params::d0();
    let bit = BitRock::from_params(&params);
    let m = 56_680.3;
    // exact: Ω_th = (2/N)√(2k_w/m) = 11.7128 rad/s
    let exact = 2.0 / 4.0 * (2.0 * bit.axial_cutting_stiffness() / m).sqrt();
    assert!((exact - 11.7128).abs() < 5e-5, "exact {exact}");
    for (k, want) in [(20, 11.7068), (40, 11.7113), (200, 11.7128)] {
        let (mut lo, mut hi) = (8.0, 16.0);
        assert!(rigid_body_growth(&bit, m, lo, k) > 0.0 && rigid_body_growth(&bit, m, hi, k) < 0.0);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if rigid_body_growth(&bit, m, mid, k) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let th = 0.5 * (lo + hi);
        assert!((th - want).abs() < 1e-4, "k = {k}: {th:.6} vs {want}");
    }
}

/// The V6 lumped model's rightmost root (see `common::v6_case`).
fn v6_root(variants: Variants) -> c64 {
    let (s, bit, steady) = common::v6_case();
    let lin = linearize(&s, &bit, &steady, variants).unwrap();
    let v = analyse(
        &lin.dde,
        &Method::new(Order::First, 100),
        Some(TRIVIAL_TOLERANCE),
    )
    .unwrap();
    assert!(v.newton_converged);
    v.rightmost_root
}

#[test]
fn v6_state_dependent_delay_linearization() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    // linearized rightmost root −0.05877 + 3.40852 i (SDM k = 100, Newton-refined here)
    let root = v6_root(Variants::default());
    assert!((root.re + 0.05877).abs() < 5e-5, "{root}");
    assert!((root.im - 3.40852).abs() < 5e-5, "{root}");
    // constant delay (r = 0): −0.1000 + 3.0610 i
    let root = v6_root(Variants {
        state_dependent_delay: false,
        ..Variants::default()
    });
    assert!((root.re + 0.1000).abs() < 5e-4, "{root}");
    assert!((root.im - 3.0610).abs() < 5e-4, "{root}");
}

#[test]
fn splitting_a_section_into_identical_halves_changes_no_verdict() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    use drillstab::analysis::DrillingModel;
    let base = Params::truncated(8, 4);
    let mut split = base.clone();
    let pipe = split.string.sections[0].clone();
    let mut half = pipe.clone();
    half.length = pipe.length / 2.0;
    split.string.sections = vec![half.clone(), half, split.string.sections[1].clone()];
    let (a, b) = (
        DrillingModel::new(&base).unwrap(),
        DrillingModel::new(&split).unwrap(),
    );
    for (speed, wob) in [(15.0, 80e3), (20.0, 200e3), (8.0, 60e3)] {
        let (va, vb) = (a.point(speed, wob).unwrap(), b.point(speed, wob).unwrap());
        assert_eq!(va.stable, vb.stable);
        assert!(
            (va.rightmost_root - vb.rightmost_root).norm() < 1e-8 * va.rightmost_root.norm(),
            "{speed} {wob}"
        );
    }
}
