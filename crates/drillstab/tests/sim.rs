//! Nonlinear simulation (issue #5) against the linear analysis: VALIDATION.md V6 and the
//! default continuous model; steady-state exactness; limit cycles; classification.

use drillstab::analysis::DrillingModel;
use drillstab::bit::BitRock;
use drillstab::linear::Variants;
use drillstab::params::{FrictionLaw, Params, TopBoundary};
use drillstab::sim::{
    envelope_growth, simulate, simulate_structure, Perturbation, Regime, SimOptions, SimResult,
};
use drillstab::steady::steady_state;
use drillstab::structure::Structure;
use faer::Mat;

/// A hand-built structure: axial coordinates first, then torsional (as in v4_v6_model.rs).
fn structure(
    axial: &[(f64, f64, f64)],
    torsional: &[(f64, f64, f64)],
    top: TopBoundary,
) -> Structure {
    let all: Vec<(f64, f64, f64)> = axial.iter().chain(torsional).copied().collect();
    let nq = all.len();
    let na = axial.len();
    let damping = Mat::from_fn(nq, nq, |i, j| if i == j { all[i].2 } else { 0.0 });
    Structure {
        top,
        n_axial: na,
        n_torsional: torsional.len(),
        mass: all.iter().map(|x| x.0).collect(),
        stiffness: all.iter().map(|x| x.1).collect(),
        damping,
        bit_axial: (0..nq).map(|i| if i < na { 1.0 } else { 0.0 }).collect(),
        bit_torsional: (0..nq).map(|i| if i >= na { 1.0 } else { 0.0 }).collect(),
        top_axial: vec![0.0; na],
        torsional_drag_load: vec![0.0; torsional.len()],
        rigid_body_drag: 0.0,
        total_mass: axial.first().map_or(0.0, |x| x.0),
        omega_max: 0.0,
        natural_frequency: vec![0.0; nq],
    }
}

fn every_step(duration: f64, kick: f64) -> SimOptions {
    SimOptions {
        duration,
        perturbation: Perturbation {
            bit_speed: kick,
            bit_axial_velocity: 0.0,
        },
        output_rows: 0,
        analysis_fraction: 0.5,
        ..SimOptions::default()
    }
}

/// (growth, frequency) of φ̇_b − Ω from the envelope over [t_from, t_to].
fn measured(r: &SimResult, t_from: f64, t_to: f64) -> (f64, f64) {
    let omega = r.steady.rotary_speed;
    let t: Vec<f64> = r.samples.iter().map(|s| s.time).collect();
    let x: Vec<f64> = r.samples.iter().map(|s| s.bit_speed - omega).collect();
    envelope_growth(&t, &x, t_from, t_to).expect("enough peaks")
}

fn v6_case() -> (Structure, BitRock, drillstab::steady::SteadyState) {
    let mut params = Params::d0();
    params.friction.law = FrictionLaw::Constant;
    params.friction.static_coefficient = 0.6;
    params.friction.kinetic_coefficient = 0.6;
    let bit = BitRock::from_params(&params);
    let s = structure(
        &[(56_680.0, 0.0, 0.0)],
        &[(100.0, 938.0, 20.0)],
        TopBoundary::Hook,
    );
    let steady = steady_state(&bit, 0.0, 20.0, 100e3).unwrap();
    (s, bit, steady)
}

#[test]
fn v6_nonlinear_simulation_matches_linearization() {
    // VALIDATION.md V6: linear root −0.05877 + 3.40852 i; simulation with a 1e-6
    // perturbation must give −0.0588 s⁻¹ (2 %) and 3.409 rad/s (0.5 %).
    let (s, bit, steady) = v6_case();
    let r = simulate_structure(&s, &bit, Variants::default(), &steady, &every_step(45.0, 1e-6))
        .unwrap();
    let (growth, freq) = measured(&r, 10.0, 45.0);
    eprintln!("V6: growth {growth:.6} 1/s, frequency {freq:.6} rad/s, h = {:.3e}", r.step);
    assert!((growth + 0.05877).abs() < 0.02 * 0.05877, "growth {growth}");
    assert!((freq - 3.40852).abs() < 0.005 * 3.40852, "frequency {freq}");
}
