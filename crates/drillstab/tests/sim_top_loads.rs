//! Top torque and hook load of the simulation (issue #5, item 3): signs and convergence of
//! the modal sums, and exactness at the steady state.

use drillstab::analysis::DrillingModel;
use drillstab::params::Params;
use drillstab::sim::{simulate, HookLoad, Perturbation, SimOptions, TopLoads};

fn model(top: &str, n: usize) -> DrillingModel {
    let mut p = Params::truncated(8, 4)
        .with_override("model.top", top)
        .unwrap();
    p.model.axial_modes = drillstab::params::ModeCount::Fixed(n);
    p.model.torsional_modes = drillstab::params::ModeCount::Fixed(n);
    DrillingModel::new(&p).unwrap()
}

/// Change of the top load per unit static load at the bit, by the modal sum:
/// torque: a bit torque T gives p = −T β_t/K, so Δ(top torque)/T = −Σ c_k β_k/K_k (→ 1);
/// axial: a bit force W gives q = −W β_a/K, so ΔH/W = −Σ c_j β_j/K_j (→ −1: the bit
/// carries what the hook no longer does).
fn static_ratios(m: &DrillingModel) -> (f64, f64) {
    let s = &m.structure;
    let st = m.steady(20.0, 100e3).unwrap();
    let tl = TopLoads::from_model(m, &st).unwrap();
    let torque: f64 = (0..s.n_q())
        .map(|i| -tl.torque_coeff[i] * s.bit_torsional[i] / s.stiffness[i])
        .filter(|x| x.is_finite())
        .sum();
    let hook = match &tl.hook {
        HookLoad::Modal { coeff, .. } => (0..s.n_axial)
            .map(|j| -coeff[j] * s.bit_axial[j] / s.stiffness[j])
            .sum(),
        _ => f64::NAN,
    };
    (torque, hook)
}

#[test]
fn modal_sums_have_the_right_sign_and_converge() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    // the strain at the clamped top converges like an alternating 1/k series: 60 modes give
    // the static transmission of a bit load to the top to < 1 %; the default n = 4 to ≈ 2 %
    let (t60, h60) = static_ratios(&model("constant-velocity", 60));
    let (t4, h4) = static_ratios(&model("constant-velocity", 4));
    eprintln!("torque: n=4 {t4:.4}, n=60 {t60:.4}; hook: n=4 {h4:.4}, n=60 {h60:.4}");
    assert!((t60 - 1.0).abs() < 0.02, "{t60}");
    assert!((h60 + 1.0).abs() < 0.02, "{h60}");
    // with few modes (stepped string, the BHA dominates the bit end)
    assert!((t4 - 1.0).abs() < 0.03, "{t4}");
    assert!((h4 + 1.0).abs() < 0.03, "{h4}");
}

#[test]
fn loads_at_the_top_are_exact_at_the_steady_state() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let opts = SimOptions {
        duration: 5.0,
        perturbation: Perturbation::default(),
        output_rows: 200,
        ..SimOptions::default()
    };
    for top in ["hook", "constant-velocity", "lumped"] {
        let m = model(top, 4);
        let r = simulate(&m, 20.0, 100e3, &opts).unwrap();
        let weight = m.params.string.gravity * m.structure.total_mass;
        for s in &r.samples {
            assert!(
                (s.top_torque - r.torque_bar).abs() < 1e-9 * r.torque_bar,
                "{top}: {s:?}"
            );
            match top {
                "hook" => assert_eq!(s.hook_load, weight - 100e3),
                "constant-velocity" => assert!(
                    (s.hook_load - (weight - r.wob_bar)).abs() < 1e-9 * weight,
                    "{top}: {s:?}"
                ),
                _ => assert!(s.hook_load.is_nan()),
            }
        }
    }
}

#[test]
fn perturbed_top_torque_oscillates_about_the_bit_torque() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    // a stable point: a kick makes the top torque ring and die out towards T̄
    let m = model("constant-velocity", 4);
    let opts = SimOptions {
        duration: 60.0,
        perturbation: Perturbation {
            bit_speed: 0.5,
            bit_axial_velocity: 0.0,
        },
        output_rows: 3000,
        ..SimOptions::default()
    };
    let r = simulate(&m, 20.0, 60e3, &opts).unwrap();
    let dev = |from: f64, to: f64| {
        r.samples
            .iter()
            .filter(|s| s.time >= from && s.time < to)
            .map(|s| (s.top_torque - r.torque_bar).abs())
            .fold(0.0, f64::max)
    };
    let (early, late) = (dev(0.0, 10.0), dev(50.0, 60.0));
    eprintln!("|top torque − T̄|: first 10 s {early:.1} N·m, last 10 s {late:.1} N·m");
    assert!(early > 10.0, "{early}");
    assert!(late < 0.5 * early, "{early} {late}");
    assert!(r.samples.iter().all(|s| s.hook_load.is_finite()));
}
