//! The simulation's step (docs/model.md#the-integrator-and-its-step): it resolves the modes and
//! the cutting stiffness, keeps the residual-flexibility coordinates and the contact
//! regularisation merely stable, and the statistics of a run are converged at it — shown
//! at several steps, with a coarser step that the same tolerances reject.

use drillstab::analysis::DrillingModel;
use drillstab::params::Params;
use drillstab::sim::{simulate, Perturbation, SimOptions, Summary};
use std::f64::consts::PI;

fn model() -> DrillingModel {
    DrillingModel::new(&Params::default()).unwrap()
}

/// A run of `duration` s at Ω [rad/s], W0 \[N\] kicked by `kick` rad/s, summarised over its
/// second half, with `points_per_period` and an optional upper bound on the step.
fn run(
    m: &DrillingModel,
    (omega, wob): (f64, f64),
    (duration, kick): (f64, f64),
    points_per_period: f64,
    max_step: Option<f64>,
) -> (f64, Summary) {
    let o = SimOptions {
        duration,
        perturbation: Perturbation {
            bit_speed: kick,
            bit_axial_velocity: 0.0,
        },
        points_per_period,
        max_step,
        output_rows: 1,
        ..SimOptions::default()
    };
    let r = simulate(m, omega, wob, &o).unwrap();
    (r.step, r.summary)
}

fn rpm(n: f64) -> f64 {
    n * PI / 30.0
}

#[test]
fn the_default_step_resolves_the_modes_and_only_keeps_the_stiff_parts_stable() {
    let m = model();
    let s = &m.structure;
    // the fastest resolved motion: the highest mode (the cutting stiffness at the bit is
    // slower on the default set); the residual coordinates are faster and do not count
    let modes = (0..s.n_q())
        .filter(|&i| !s.is_residual(i))
        .map(|i| (s.stiffness[i] / s.mass[i]).sqrt())
        .fold(0.0, f64::max);
    let residual = (0..s.n_q())
        .filter(|&i| s.is_residual(i))
        .map(|i| (s.stiffness[i] / s.mass[i]).sqrt())
        .fold(0.0, f64::max);
    assert!(residual > 1.5 * modes, "{residual} vs {modes}");
    let (h, _) = run(&m, (rpm(160.0), 150e3), (20.0, 0.1), 80.0, None);
    let want = 2.0 * PI / modes / 80.0;
    // the whole-number adjustment shortens the step by at most one step in 20 s
    assert!(
        h <= want && h > want * (1.0 - 1e-3),
        "h = {h}, T_min/80 = {want}"
    );
}

#[test]
fn a_smooth_oscillation_is_converged_to_many_digits() {
    // 200 rpm, 250 kN: a growing oscillation without stick or loss of contact
    let m = model();
    let at = (rpm(200.0), 250e3);
    let (_, a) = run(&m, at, (60.0, 0.1), 80.0, None);
    let (_, b) = run(&m, at, (60.0, 0.1), 80.0, Some(0.2e-3));
    assert_eq!(a.stuck_fraction + a.off_bottom_fraction, 0.0, "{a:?}");
    let rel = |x: f64, y: f64| ((x - y) / y).abs();
    assert!(
        rel(a.stick_slip_severity, b.stick_slip_severity) < 1e-5,
        "{a:?}\n{b:?}"
    );
    assert!(rel(a.mean_rop, b.mean_rop) < 1e-8, "{a:?}\n{b:?}");
}

/// The statistics of a stick-slip cycle that sticks once a period, within the stated
/// tolerances of the finest step's: mean ROP 0.5 %, severity and largest bit speed 1 %,
/// stuck fraction 20 % (the cycle's second minimum grazes zero speed, so how long the
/// first one sticks moves by a few per cent under any perturbation, even between two fine
/// steps; at the default step it is up to 15 % short).
fn within_tolerance(a: &Summary, fine: &Summary) -> Result<(), String> {
    let rel = |x: f64, y: f64| ((x - y) / y).abs();
    let checks = [
        ("mean ROP", a.mean_rop, fine.mean_rop, 0.005),
        (
            "severity",
            a.stick_slip_severity,
            fine.stick_slip_severity,
            0.01,
        ),
        (
            "largest bit speed",
            a.max_bit_speed,
            fine.max_bit_speed,
            0.01,
        ),
        (
            "stuck fraction",
            a.stuck_fraction,
            fine.stuck_fraction,
            0.20,
        ),
    ];
    for (name, x, y, tol) in checks {
        let r = rel(x, y);
        if r.is_nan() || r > tol {
            return Err(format!("{name}: {x} vs {y} (tolerance {tol})"));
        }
    }
    Ok(())
}

#[test]
fn stick_slip_statistics_are_converged_at_the_default_step() {
    // 300 rpm, 275 kN, kicked by 30 rpm: a stick-slip cycle with a stick of about 0.1 s
    // once a period (4.4 rad/s) and a second minimum that only grazes zero speed
    let m = model();
    let at = (rpm(300.0), 275e3);
    let span = (150.0, rpm(30.0));
    let (h, default) = run(&m, at, span, 80.0, None);
    let (_, half) = run(&m, at, span, 80.0, Some(0.5 * h));
    let (_, fine) = run(&m, at, span, 80.0, Some(0.1 * h));
    assert!(fine.stuck_fraction > 0.01, "{fine:?}");
    within_tolerance(&default, &fine).unwrap();
    within_tolerance(&half, &fine).unwrap();
    // the tolerances discriminate: at p = 40 the grazing minimum decides in only some
    // periods whether the bit sticks, and the stuck fraction is about half
    let (_, coarse) = run(&m, at, span, 40.0, None);
    assert!(within_tolerance(&coarse, &fine).is_err(), "{coarse:?}");
}
