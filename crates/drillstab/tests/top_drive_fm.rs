//! The top drive in the finite-mode model and the simulation (issue #24): the stiff limit
//! converges to the ideal top, the simulation with the controller confirms the linear
//! verdict, and motor-torque saturation shows in the time series. The modal route with
//! fixed mode counts (the exact route with a top drive is the lead's part of the issue).

use drillstab::dde::refine_root;
use drillstab::params::{Controller, ModeCount, Route};
use drillstab::sim::{simulate, Perturbation, SimOptions};
use drillstab::sim_verify::{verify_point, VerifyOptions};
use drillstab::{DrillingModel, Params};
use std::path::PathBuf;

fn case(name: &str) -> Params {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/field")
        .join(format!("{name}.toml"));
    Params::from_path(&path).unwrap().0
}

/// `p` on the modal route with fixed counts and the controller.
fn with(mut p: Params, modes: [usize; 2], controller: Controller) -> Params {
    p.analysis.route = Route::Modal;
    p.model.axial_modes = ModeCount::Fixed(modes[0]);
    p.model.torsional_modes = ModeCount::Fixed(modes[1]);
    p.top_drive.controller = controller;
    p
}

/// Stiff limit: a PI loop with k_p = s·10⁴ N·m·s/rad, k_i = s·2·10⁴ N·m/rad clamps the
/// top as s grows; the rightmost root of the linear DDE (Newton on det Δ from the ideal
/// model's root) converges to the ideal top's, the error falling with every decade of s,
/// on the default set (a stable torsional root, the one the top drive moves most, and
/// unstable ones) and on two field cases.
#[test]
fn stiff_pi_converges_to_the_ideal_top() {
    faer::set_global_parallelism(faer::Par::Seq);
    let cases = [
        (Params::default(), 20.0, 60e3),
        (Params::default(), 12.566, 80e3),
        (Params::default(), 2.0 * std::f64::consts::PI, 60e3),
        (case("hard_rock_pdc"), 15.0, 120e3),
        (case("long_bha"), 12.0, 80e3),
    ];
    for (base, speed, wob) in cases {
        let ideal = DrillingModel::new(&with(base.clone(), [6, 6], Controller::Ideal)).unwrap();
        let root = ideal.point(speed, wob).unwrap().rightmost_root;
        let mut errors = Vec::new();
        for s in [1e2, 1e3, 1e4, 1e5] {
            let mut p = with(base.clone(), [6, 6], Controller::Pi);
            p.top_drive.proportional_gain = Some(1e4 * s);
            p.top_drive.integral_gain = Some(2e4 * s);
            let m = DrillingModel::new(&p).unwrap();
            let lin = m.linearize(speed, wob).unwrap();
            let r = refine_root(&lin.dde, root, 1e-13, 60);
            assert!(r.converged, "Newton from the ideal root at s = {s}");
            errors.push((r.root - root).norm() / root.norm());
        }
        eprintln!("Ω = {speed} rad/s, W0 = {wob} N, ideal root {root}: relative errors {errors:?}");
        assert!(
            errors.windows(2).all(|w| w[1] < 0.5 * w[0] || w[1] < 1e-10),
            "{errors:?}"
        );
        assert!(*errors.last().unwrap() < 1e-4, "{errors:?}");
    }
}

/// The simulation with the controller in the loop confirms the linear verdict: the
/// growth of a small perturbation has the sign (and, within `verify_point`'s tolerance, the
/// size) of the rightmost root, at stable and unstable points, for `pi` and
/// `soft-speed`, on the default set and a field case.
#[test]
fn simulation_confirms_the_linear_verdict_with_a_top_drive() {
    faer::set_global_parallelism(faer::Par::Seq);
    // default: a stable torsional root and an unstable bit-bounce one; long_bha: a
    // stable torsional root and an unstable stick-slip one (mechanism of `point`)
    let points: [(Params, f64, f64); 4] = [
        (Params::default(), 20.0, 60e3),
        (Params::default(), 2.0 * std::f64::consts::PI, 60e3),
        (case("long_bha"), 20.0, 60e3),
        (case("long_bha"), 20.0, 120e3),
    ];
    let mut seen = [false, false];
    for controller in [Controller::Pi, Controller::SoftSpeed] {
        for (base, speed, wob) in &points {
            let m = DrillingModel::new(&with(base.clone(), [6, 6], controller)).unwrap();
            let v = verify_point(&m, *speed, *wob, &VerifyOptions::default()).unwrap();
            eprintln!(
                "{controller:?} Ω = {speed} W0 = {wob}: linear σ = {:+.5} ω = {:.4}; simulated {:?} {:?}; agree {} growth {}",
                v.linear.growth_rate,
                v.linear.frequency,
                v.measured_growth,
                v.measured_frequency,
                v.agree,
                v.growth_matches
            );
            assert!(v.agree && v.growth_matches, "{v:?}");
            seen[usize::from(v.linear.stable)] = true;
        }
    }
    assert_eq!(seen, [true, true], "a stable and an unstable point");
}

/// Saturation: with the motor limit a little above the steady torque, a large kick drives
/// the motor to its limit; the time series shows T_m = ±T_max there and never beyond, the
/// top speed leaves Ω, and without the kick the motor holds the steady torque.
#[test]
fn motor_torque_saturates_in_the_time_series() {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut p = with(Params::default(), [6, 6], Controller::Pi);
    let (speed, wob) = (12.566, 80e3);
    let steady = DrillingModel::new(&p).unwrap().steady(speed, wob).unwrap();
    let limit = 1.05 * steady.torque;
    p.top_drive.max_torque = Some(limit);
    let m = DrillingModel::new(&p).unwrap();
    let run = |kick: f64| {
        let o = SimOptions {
            duration: 20.0,
            perturbation: Perturbation {
                bit_speed: kick,
                bit_axial_velocity: 0.0,
            },
            ..SimOptions::default()
        };
        simulate(&m, speed, wob, &o).unwrap()
    };
    let quiet = run(0.0);
    assert!(quiet.top_drive.is_some());
    for s in &quiet.samples {
        assert!(
            (s.motor_torque - steady.torque).abs() <= 1e-9 * steady.torque,
            "{s:?}"
        );
        assert!((s.top_speed - speed).abs() <= 1e-9 * speed);
    }
    assert_eq!(quiet.saturated_fraction, 0.0);
    let kicked = run(-6.0);
    let at_limit = kicked
        .samples
        .iter()
        .filter(|s| s.motor_torque.abs() == limit)
        .count();
    assert!(at_limit > 0, "the motor never reached its limit");
    assert!(kicked.samples.iter().all(|s| s.motor_torque.abs() <= limit));
    assert!(kicked.saturated_fraction > 0.0);
    let top_range = kicked
        .samples
        .iter()
        .map(|s| (s.top_speed - speed).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "saturated in {:.1} % of the samples, top speed off Ω by up to {top_range:.4} rad/s",
        100.0 * kicked.saturated_fraction
    );
    assert!(top_range > 1e-3);
    // the ideal top has neither
    let ideal = DrillingModel::new(&with(Params::default(), [6, 6], Controller::Ideal)).unwrap();
    let r = simulate(
        &ideal,
        speed,
        wob,
        &SimOptions {
            duration: 2.0,
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert!(r.top_drive.is_none());
    assert!(r
        .samples
        .iter()
        .all(|s| s.motor_torque.is_nan() && s.top_speed.is_nan()));
}
