//! `sim_verify` (issue #5): the simulated verdict agrees with the linear one on both sides
//! of the stability boundary, and the growth rates match.

use drillstab::analysis::DrillingModel;
use drillstab::params::Params;
use drillstab::sim_verify::{verify_across_boundary, verify_point, VerifyOptions};

#[test]
fn verdicts_agree_across_the_boundary_at_20_rad_s() {
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    let b = verify_across_boundary(&model, 20.0, &VerifyOptions::default()).unwrap();
    for v in [&b.below, &b.above] {
        eprintln!(
            "W0 = {:.1} kN ({:?}): linear {:+.6} 1/s {:.5} rad/s; simulated {:?} 1/s {:?} rad/s \
             over {:.0} s; growth error {:?}, frequency error {:?}",
            v.wob / 1e3,
            v.channel,
            v.linear.growth_rate,
            v.linear.frequency,
            v.measured_growth,
            v.measured_frequency,
            v.duration,
            v.growth_error,
            v.frequency_error
        );
    }
    eprintln!("W0_max = {:.2} kN", b.wob_max / 1e3);
    assert!(b.below.linear.stable && !b.above.linear.stable);
    assert!(b.agree(), "{b:?}");
    for v in [&b.below, &b.above] {
        assert!(v.growth_matches, "growth error {:?}", v.growth_error);
        assert!(v.frequency_error.unwrap() < 0.01, "{:?}", v.frequency_error);
    }
}

#[test]
fn verdicts_agree_far_from_the_boundary() {
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    for wob in [60e3, 200e3] {
        let v = verify_point(&model, 20.0, wob, &VerifyOptions::default()).unwrap();
        assert!(v.agree && v.growth_matches, "{v:?}");
    }
}
