//! Nonlinear simulation (issue #5) against the linear analysis: docs/validation.md#v6-the-state-dependent-delay-linearisation-against-a-nonlinear-simulation and the
//! default continuous model; steady-state exactness; limit cycles; classification.

mod common;

use common::v6_case;
use drillstab::analysis::DrillingModel;
use drillstab::linear::Variants;
use drillstab::params::Params;
use drillstab::sim::{
    envelope_growth, simulate, simulate_structure, Perturbation, Regime, SimOptions, SimResult,
};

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

#[test]
fn v6_nonlinear_simulation_matches_linearization() {
    // docs/validation.md#v6-the-state-dependent-delay-linearisation-against-a-nonlinear-simulation: linear root −0.05877 + 3.40852 i; simulation with a 1e-6
    // perturbation must give −0.0588 s⁻¹ (2 %) and 3.409 rad/s (0.5 %).
    let (s, bit, steady) = v6_case();
    let r = simulate_structure(
        &s,
        &bit,
        Variants::default(),
        &steady,
        &every_step(45.0, 1e-6),
    )
    .unwrap();
    let (growth, freq) = measured(&r, 10.0, 45.0);
    eprintln!(
        "V6: growth {growth:.6} 1/s, frequency {freq:.6} rad/s, h = {:.3e}",
        r.step
    );
    assert!((growth + 0.05877).abs() < 0.02 * 0.05877, "growth {growth}");
    assert!((freq - 3.40852).abs() < 0.005 * 3.40852, "frequency {freq}");
}

/// |a − b| ≤ rel·|b|
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn default_model_small_perturbation_growth_matches_linear() {
    // Params::truncated(8, 4) (REC, hook, n_a = 8, n_t = 4) at Ω = 20 rad/s: W0 = 60 kN is stable
    // (σ* ≈ −0.0307 1/s), 200 kN unstable (σ* ≈ +0.0134 1/s), both on torsional mode 1.
    // A 1e-6 rad/s kick stays linear over 60 s; the envelope over 20–60 s must give the
    // linear growth rate to 2 % and the frequency to 0.5 %.
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    for (wob, want_stable) in [(60e3, true), (200e3, false)] {
        let lin = model.point(20.0, wob).unwrap();
        assert_eq!(lin.stable, want_stable, "W0 = {wob}: {lin:?}");
        let r = simulate(&model, 20.0, wob, &every_step(60.0, 1e-6)).unwrap();
        let (g, f) = measured(&r, 20.0, 60.0);
        eprintln!(
            "W0 = {wob}: linear {:.6} 1/s {:.5} rad/s; simulated {g:.6} 1/s {f:.5} rad/s",
            lin.growth_rate, lin.frequency
        );
        assert!(
            close(g, lin.growth_rate, 0.02),
            "growth {g} vs {}",
            lin.growth_rate
        );
        assert!(
            close(f, lin.frequency, 0.005),
            "frequency {f} vs {}",
            lin.frequency
        );
    }
}

#[test]
fn unperturbed_simulation_stays_exactly_steady() {
    // no perturbation: y ≡ 0 must be an exact equilibrium (to round-off) for every top,
    // with τ = τ0, d = d0, W = W̄, T = T̄ and U_b advancing at exactly V0, over 10 s
    for top in ["hook", "constant-velocity", "lumped"] {
        let p = Params::truncated(8, 4)
            .with_override("model.top", top)
            .unwrap();
        let model = DrillingModel::new(&p).unwrap();
        let r = simulate(&model, 20.0, 100e3, &every_step(10.0, 0.0)).unwrap();
        let st = r.steady;
        assert!(r.max_deviation < 1e-12, "{top}: |y| {}", r.max_deviation);
        assert!(
            r.max_velocity_deviation < 1e-12,
            "{top}: |ẏ| {}",
            r.max_velocity_deviation
        );
        for s in &r.samples {
            assert!((s.bit_speed - 20.0).abs() < 1e-12, "{top}: {s:?}");
            assert!((s.bit_axial_velocity - st.v0).abs() < 1e-15, "{top}: {s:?}");
            assert!(close(s.delay, st.tau0, 1e-12), "{top}: {s:?}");
            assert!(
                close(s.depth_of_cut, st.depth_of_cut, 1e-12),
                "{top}: {s:?}"
            );
            assert!(close(s.wob_bit, st.wob_bit, 1e-12), "{top}: {s:?}");
            assert!(close(s.torque_on_bit, st.torque, 1e-12), "{top}: {s:?}");
            assert!(!s.stuck && !s.off_bottom);
        }
        assert!(
            close(r.summary.mean_rop, st.v0, 1e-12),
            "{top}: {:?}",
            r.summary
        );
        assert_eq!(r.summary.regime, Regime::Steady, "{top}");
    }
}

#[test]
fn beyond_the_boundary_the_motion_is_a_bounded_limit_cycle() {
    // Ω = 8 rad/s is below the threshold speed (unstable at every WOB) and W0 = 300 kN at
    // 20 rad/s is above W0_max: the linear growth is positive; the nonlinear motion must
    // saturate (stick, back-spin or bounce) without NaN or blow-up over 60 s.
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    for (omega, wob) in [(8.0, 60e3), (20.0, 300e3)] {
        let lin = model.point(omega, wob).unwrap();
        assert!(!lin.stable, "Ω = {omega}, W0 = {wob}: {lin:?}");
        // a large kick (2 rad/s) so that the limit cycle is reached in the first half
        let opts = SimOptions {
            duration: 60.0,
            perturbation: Perturbation {
                bit_speed: 2.0,
                bit_axial_velocity: 0.0,
            },
            ..SimOptions::default()
        };
        let r = simulate(&model, omega, wob, &opts).unwrap();
        let sm = &r.summary;
        eprintln!("Ω = {omega}, W0 = {wob}: {sm:?}");
        for s in &r.samples {
            assert!(
                s.bit_speed.is_finite() && s.depth_of_cut.is_finite() && s.wob_bit.is_finite(),
                "{s:?}"
            );
            assert!(s.bit_speed.abs() < 5.0 * omega, "{s:?}");
            assert!(s.depth_of_cut.abs() < 1.0, "{s:?}");
        }
        // a sustained large oscillation in the second half, not a decay
        assert_ne!(sm.regime, Regime::Steady, "{sm:?}");
        assert!(sm.stick_slip_severity > 0.5, "{sm:?}");
        // saturated: the last quarter is no larger than the third
        let n = r.samples.len();
        let (q3, q4) = (n / 2, 3 * n / 4);
        let amp = |s: &[drillstab::sim::Sample]| {
            s.iter()
                .map(|x| (x.bit_speed - omega).abs())
                .fold(0.0, f64::max)
        };
        let (a3, a4) = (amp(&r.samples[q3..q4]), amp(&r.samples[q4..]));
        eprintln!("  amplitude of Φ̇_b − Ω: third quarter {a3:.3}, last quarter {a4:.3} rad/s");
        assert!(a4 < 1.5 * a3 && a4 > 0.5 * a3, "{a3} {a4}");
        // the mean bit speed stays the top speed (the twist is bounded)
        assert!(close(sm.mean_bit_speed, omega, 0.05), "{sm:?}");
    }
}

#[test]
fn classification_of_obvious_cases() {
    // lumped model, Ω = 20 rad/s, W0 = 300 kN: violent torsional stick-slip (the bit stops
    // for a third of the time) with the bit always on bottom
    let p = Params::truncated(8, 4)
        .with_override("model.top", "lumped")
        .unwrap();
    let model = DrillingModel::new(&p).unwrap();
    let opts = SimOptions {
        duration: 60.0,
        ..SimOptions::default()
    };
    let r = simulate(&model, 20.0, 300e3, &opts).unwrap();
    let sm = r.summary;
    assert_eq!(sm.regime, Regime::StickSlip, "{sm:?}");
    assert!(
        sm.stuck_fraction > 0.1 && sm.stick_slip_severity > 1.0,
        "{sm:?}"
    );
    assert!(sm.off_bottom_fraction == 0.0, "{sm:?}");
    assert!(
        sm.dominant_frequency > 0.5 && sm.dominant_frequency < 5.0,
        "{sm:?}"
    );
    // hook model at a linearly stable point: a 0.1 rad/s kick dies out → steady
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    assert!(model.point(20.0, 60e3).unwrap().stable);
    let opts = SimOptions {
        duration: 200.0,
        ..SimOptions::default()
    };
    let r = simulate(&model, 20.0, 60e3, &opts).unwrap();
    assert_eq!(r.summary.regime, Regime::Steady, "{:?}", r.summary);
    assert!(
        close(r.summary.mean_rop, r.steady.v0, 1e-3),
        "{:?}",
        r.summary
    );
    // below the threshold speed at low WOB: stick-slip and bit bounce together
    let r = simulate(&model, 3.0, 60e3, &SimOptions::default()).unwrap();
    assert_eq!(
        r.summary.regime,
        Regime::StickSlipAndBitBounce,
        "{:?}",
        r.summary
    );
}

#[test]
fn bad_options_are_errors_not_panics() {
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    for opts in [
        SimOptions {
            duration: -1.0,
            ..SimOptions::default()
        },
        SimOptions {
            duration: f64::NAN,
            ..SimOptions::default()
        },
        SimOptions {
            analysis_fraction: 0.0,
            ..SimOptions::default()
        },
        SimOptions {
            max_step: Some(0.0),
            ..SimOptions::default()
        },
        SimOptions {
            perturbation: Perturbation {
                bit_speed: f64::INFINITY,
                bit_axial_velocity: 0.0,
            },
            ..SimOptions::default()
        },
    ] {
        assert!(simulate(&model, 20.0, 100e3, &opts).is_err(), "{opts:?}");
    }
    // below the wearflat load the bit does not cut: an error, not a simulation
    assert!(simulate(&model, 20.0, 10e3, &SimOptions::default()).is_err());
}
