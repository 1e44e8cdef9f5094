//! The exact (truncation-free) route: bit receptances of the continuous string and the
//! answers built on them, against closed forms, the static flexibility, the modal route
//! extrapolated in the mode count, and the continuum reference values of the default set.

use drillstab::analysis::wob_limit::{
    loop_thresholds, threshold_speed, wob_limit, wob_limit_with, WobLimitOptions, WobMax,
};
use drillstab::analysis::{DrillingModel, Mechanism};
use drillstab::modes::{Family, ModeSet};
use drillstab::params::{ModeCount, Params, Route};
use drillstab::receptance::static_flexibility;
use drillstab::structure::section_props;
use faer::c64;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// docs/validation.md#v8-static-flexibility-of-the-default-string-at-the-bit: the inertia-relief static flexibility of the free–free default string at
/// the bit, G_a = (1/m²)∫μ(x)²/EA dx = 1.318474e-7 m/N, and Σ_k X_k(L)²/(m_k ω_k²) over
/// the free–free modes converges to it (the tail falls like 1/K).
#[test]
fn v8_static_flexibility_of_the_free_free_string() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let sections = section_props(&Params::default());
    let g = static_flexibility(&sections, Family::AxialFreeFree);
    assert!(rel(g, 1.318474e-7) < 1e-6, "G_a = {g:e}");
    let set = ModeSet::compute(&sections, Family::AxialFreeFree, 2000).unwrap();
    let partial = |k: usize| -> f64 {
        set.modes[..k]
            .iter()
            .map(|m| m.bit * m.bit / m.modal_mass / (m.omega * m.omega))
            .sum()
    };
    let (e100, e1000) = (g - partial(100), g - partial(1000));
    assert!(
        e100 > 0.0 && e1000 > 0.0,
        "the partial sums approach G_a from below"
    );
    assert!(e1000 < 2e-3 * g, "{e1000:e}");
    // like 1/K: ten times the modes, about a tenth of the tail
    assert!((e100 / e1000 - 10.0).abs() < 2.0, "{}", e100 / e1000);
}

/// The default set on the exact route: the continuum reference values (bit-bounce threshold
/// Ω_a = 10.470 rad/s, stick-slip Ω_f = 10.380 rad/s; W0_max 115.4 kN at 12.5 rad/s, 170.6 at 20,
/// 131.9 at 40), to the precision they are quoted.
#[test]
fn default_set_continuum_values() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let model = DrillingModel::new(&Params::default()).unwrap();
    assert_eq!(model.route(), Route::Exact);
    let th = threshold_speed(&model).unwrap().unwrap();
    let (a, f) = (th.bit_bounce.unwrap(), th.stick_slip.unwrap());
    assert!((a - 10.470).abs() < 5e-4, "Ω_a = {a}");
    assert!((f - 10.380).abs() < 5e-4, "Ω_f = {f}");
    assert_eq!(th.rotary_speed, a);
    assert_eq!(th.mechanism, Mechanism::BitBounce);
    // the SDM of the auto finite-mode model (with residual coordinates) agrees to 0.1 %
    let sdm = th.sdm_rotary_speed.unwrap();
    assert!(rel(sdm, a) < 1e-3, "SDM threshold {sdm} vs {a}");
    for (speed, kn) in [(12.5, 115.4), (20.0, 170.6), (40.0, 131.9)] {
        let l = wob_limit(&model, speed).unwrap();
        let w = l.wob().unwrap() / 1e3;
        assert!(
            (w - kn).abs() < 0.05,
            "W0_max({speed}) = {w} kN, expected {kn}"
        );
        assert_eq!(l.mechanism, Some(Mechanism::StickSlip));
    }
}

/// The default string with Rayleigh damping (mass and Kelvin–Voigt rates): every mode damped,
/// so the transfer-matrix route has a band end.
fn rayleigh() -> Params {
    Params::default()
        .with_overrides(&[
            ("damping.model", "rayleigh"),
            ("damping.axial_mass_rate", "0.5"),
            ("damping.torsional_mass_rate", "0.05"),
            ("damping.axial_stiffness_rate", "2e-3"),
            ("damping.torsional_stiffness_rate", "1e-3"),
        ])
        .unwrap()
        .0
}

fn thresholds(p: &Params) -> (f64, f64) {
    let m = DrillingModel::new(p).unwrap();
    let (a, f) = loop_thresholds(&m, 0.2, 100.0).unwrap();
    (a.unwrap(), f.unwrap())
}

/// The modal route converges to the exact route as the mode count grows, like 1/n for the
/// bit-bounce threshold (the static compliance of the missing modes), so that its Richardson
/// extrapolation 2Ω(2n) − Ω(n) agrees with the exact value: modal damping ratios (the default
/// family: modal sum with tail correction) and Rayleigh damping (transfer matrices).
#[test]
fn modal_route_extrapolated_in_the_mode_count_agrees_with_the_exact_route() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let rayleigh = rayleigh();
    for (name, base, tolerance) in [
        ("modal ratios", Params::default(), 5e-3),
        ("rayleigh", rayleigh, 2e-3),
    ] {
        let (exact_a, exact_f) = thresholds(&base);
        let modal = |n: usize| {
            let mut p = base.clone();
            p.analysis.route = Route::Modal;
            p.model.axial_modes = ModeCount::Fixed(n);
            p.model.torsional_modes = ModeCount::Fixed(n / 2);
            thresholds(&p)
        };
        let (m16, m32, m64) = (modal(16).0, modal(32).0, modal(64).0);
        let (e16, e32, e64) = (m16 - exact_a, m32 - exact_a, m64 - exact_a);
        assert!(
            e16 > e32 && e32 > e64 && e64 > 0.0,
            "{name}: {m16} {m32} {m64} vs {exact_a}"
        );
        for ratio in [e16 / e32, e32 / e64] {
            assert!(
                (1.6..2.5).contains(&ratio),
                "{name}: 1/n convergence, ratio {ratio}"
            );
        }
        let extrapolated = 2.0 * m64 - m32;
        assert!(
            rel(extrapolated, exact_a) < tolerance,
            "{name}: extrapolated {extrapolated} vs exact {exact_a}"
        );
        // one torsional mode decides the stick-slip threshold: no truncation effect
        assert!(rel(modal(16).1, exact_f) < 1e-6, "{name}");
    }
}

/// The transfer-matrix receptance of the default geometry with field damping is matched by the
/// finite-mode model's receptance as n grows, much faster with the residual-flexibility
/// coordinate of `"auto"` counts than without it.
#[test]
fn finite_mode_receptance_converges_to_the_transfer_matrix() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let base = rayleigh();
    let exact = DrillingModel::new(&base).unwrap();
    let lambda = c64::new(0.2, 7.0);
    let target = exact.receptances.axial.at(lambda);
    let err = |n: usize| {
        let mut p = base.clone();
        p.analysis.route = Route::Modal;
        p.model.axial_modes = ModeCount::Fixed(n);
        let m = DrillingModel::new(&p).unwrap();
        (m.receptances.axial.at(lambda) - target).norm() / target.norm()
    };
    let (e8, e16, e32) = (err(8), err(16), err(32));
    assert!(e8 > e16 && e16 > e32, "{e8} {e16} {e32}");
    assert!(e32 < 0.02, "{e32}");
    let mut p = base.clone();
    p.analysis.route = Route::Modal;
    let auto = DrillingModel::new(&p).unwrap();
    let n = auto.structure.axial_modes;
    let e_auto = (auto.receptances.axial.at(lambda) - target).norm() / target.norm();
    assert!(
        e_auto < err(n) / 10.0,
        "auto ({n} modes + residual) {e_auto} vs {}",
        err(n)
    );
}

/// One mechanism label: the point just above W0_max, the W0_max row and the threshold name
/// the same loop, whatever the share of the mode's energy that is axial.
#[test]
fn one_mechanism_label_for_the_same_point() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let model = DrillingModel::new(&Params::default()).unwrap();
    let options = WobLimitOptions::default();
    for speed in [13.0, 20.0, 30.0] {
        let l = wob_limit_with(&model, speed, &options).unwrap();
        let WobMax::Limit { wob, .. } = l.wob_max else {
            panic!("no limit at {speed}");
        };
        let above = model.point(speed, wob * 1.01).unwrap();
        assert!(!above.stable);
        assert_eq!(above.mechanism, l.mechanism, "at {speed} rad/s");
        let below = model.point(speed, wob * 0.99).unwrap();
        assert!(below.stable && below.mechanism.is_none());
    }
    // below the threshold: bit bounce at every WOB, although the mode's energy is mostly
    // torsional (k_T drives the torsion)
    let v = model.point(8.0, 80e3).unwrap();
    assert_eq!(v.mechanism, Some(Mechanism::BitBounce));
    assert!(v.axial_energy_share < 0.5);
    let l = wob_limit(&model, 8.0).unwrap();
    assert_eq!(l.wob_max, WobMax::UnstableAtEveryWob);
    assert_eq!(l.mechanism, Some(Mechanism::BitBounce));
    // without velocity weakening the friction loop is B ≡ 1: the torsional root then tends to
    // a torsional mode of the string, still stick-slip
    let no_vw = DrillingModel::new(
        &Params::default()
            .with_override("model.velocity_weakening", "false")
            .unwrap(),
    )
    .unwrap();
    let l = wob_limit(&no_vw, 20.0).unwrap();
    assert_eq!(l.mechanism, Some(Mechanism::StickSlip));
    // the characteristic root of the exact route agrees with the SDM's to 1 %
    let r = v.characteristic_root.unwrap();
    assert!((r - v.rightmost_root).norm() < 0.01 * r.norm());
}

/// The undamped string cannot go the exact route (poles on the axis): a clear error.
#[test]
fn undamped_modes_refused_on_the_exact_route() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let p = Params::default()
        .with_override("damping.torsional_ratio", "0")
        .unwrap();
    let e = DrillingModel::new(&p).unwrap_err().to_string();
    assert!(
        e.contains("route \"exact\"") && e.contains("--route modal"),
        "{e}"
    );
}

/// The lumped limit (two degrees of freedom): the regenerative axial loop of a mass on its
/// spring reaches the axis well above the mass's resonance (near √(2k_w/m)), outside the
/// resonance band, and the crossing scan extends its grid until the loop gain is small. The
/// exact route's bit-bounce threshold then agrees with the SDM's own bisection (measured:
/// 14.0265 against 14.0231 rad/s, onset at 28.60 rad/s; before, the scan stopped at twice the
/// resonance and reported 1.07 rad/s).
#[test]
fn lumped_limit_threshold_agrees_with_the_sdm() {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut p = Params::default();
    p.model.top = drillstab::params::TopBoundary::Lumped;
    let m = DrillingModel::new(&p).unwrap();
    let t = threshold_speed(&m).unwrap().unwrap();
    assert_eq!(t.mechanism, Mechanism::BitBounce, "{t:?}");
    let sdm = t.sdm_rotary_speed.unwrap();
    assert!(rel(t.rotary_speed, sdm) < 1e-3, "{t:?}");
    assert!(t.rotary_speed > 13.0 && t.rotary_speed < 15.0, "{t:?}");
    // the onset frequency is the crossing's, twice the speed (N = 4 blades: NΩ/2)
    assert!(rel(t.frequency, 2.0 * t.rotary_speed) < 0.05, "{t:?}");
}
