//! Large SDM maps (low rotary speed, long delay): the structured, count-certified
//! dominant multiplier equals the dense one.

use drillstab::analysis::DrillingModel;
use drillstab::dde::{Mapping, TRIVIAL_TOLERANCE};
use drillstab::params::Params;

#[test]
fn low_speed_drilling_maps_structured_equals_dense() {
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    for (speed, wob) in [(1.0, 60e3), (0.7, 150e3), (0.5, 40e3)] {
        let lin = model.linearize(speed, wob).unwrap();
        let map = Mapping::new(&lin.dde, &model.method()).unwrap();
        assert!(
            map.dim() > drillstab::dde::sdm::STRUCTURED_ABOVE,
            "{}",
            map.dim()
        );
        let s = map
            .structured_spectrum(Some(TRIVIAL_TOLERANCE))
            .unwrap()
            .expect("certified");
        assert_eq!(map.spectrum(Some(TRIVIAL_TOLERANCE)).unwrap(), s);
        let d = map.dense_spectrum(Some(TRIVIAL_TOLERANCE)).unwrap();
        assert!(
            (s.dominant - d.dominant).norm() < 1e-9,
            "Ω = {speed}, W0 = {wob}, N = {}: {} vs {}",
            map.dim(),
            s.dominant,
            d.dominant
        );
        assert_eq!(s.stable(), d.stable());
    }
}

#[test]
fn maps_beyond_the_dense_limit_are_certified_and_agree_with_newton() {
    // Ω = 0.05 rad/s: τ0 = 31.4 s, k ≈ 10 600, N ≈ 10 650 > DENSE_LIMIT; the SDM estimate
    // of the rightmost root must agree with Newton on the exact characteristic equation
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    let lin = model.linearize(0.05, 50e3).unwrap();
    let map = Mapping::new(&lin.dde, &model.method()).unwrap();
    assert!(
        map.dim() > drillstab::dde::sdm::DENSE_LIMIT,
        "{}",
        map.dim()
    );
    assert!(
        map.multipliers().is_err(),
        "no dense eigenvalues at this size"
    );
    let v = drillstab::dde::analyse(&lin.dde, &model.method(), Some(TRIVIAL_TOLERANCE)).unwrap();
    assert!(v.newton_converged && v.newton_agrees, "{v:?}");
    let est = v.spectrum.root_estimate();
    assert!(
        (est - v.rightmost_root).norm() < 1e-3 * v.rightmost_root.norm(),
        "{est} vs {}",
        v.rightmost_root
    );
    assert!(!v.stable);
}
