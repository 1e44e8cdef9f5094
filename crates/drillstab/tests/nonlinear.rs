//! The nonlinear maps (crate::nonlinear) and the simulation starts they use: a continued
//! run is the same run, a change of operating point keeps the bit's motion continuous,
//! the map's classes agree with the linear verdict away from the boundary, and a bistable
//! point has two runs ending on two attractors.

use drillstab::nonlinear::{map_speed, Class, NonlinearOptions};
use drillstab::sim::{simulate, AttractorKind, Regime, SimOptions, Start};
use drillstab::{DrillingModel, Params};
use std::sync::Arc;

fn model() -> DrillingModel {
    DrillingModel::new(&Params::default()).unwrap()
}

/// 2⁻¹² s: below the automatic step of the default set (0.25 ms), and a divisor of every
/// duration used here, so all runs take the same step.
const STEP: f64 = 1.0 / 4096.0;

fn options(duration: f64, start: Start) -> SimOptions {
    SimOptions {
        duration,
        max_step: Some(STEP),
        output_rows: 0,
        start,
        ..SimOptions::default()
    }
}

/// 30 s from a stuck bit, then 10 s more from its end, against 40 s at once, in a large
/// oscillation on its way to stick-slip (20 rad/s, 200 kN): the continued run retraces the direct one (the history carried over at the
/// same step, the stick flag kept) to round-off amplified over 10 s of stick-slip.
#[test]
fn a_continued_run_is_the_same_run() {
    let m = model();
    let (w, wob) = (20.0, 200e3);
    let first = simulate(&m, w, wob, &options(30.0, Start::StuckBit)).unwrap();
    let next = simulate(
        &m,
        w,
        wob,
        &options(10.0, Start::From(Arc::new(first.end.clone()))),
    )
    .unwrap();
    let direct = simulate(&m, w, wob, &options(40.0, Start::StuckBit)).unwrap();
    assert_eq!((first.step, next.step, direct.step), (STEP, STEP, STEP));
    let tail = &direct.samples[direct.samples.len() - next.samples.len()..];
    let mut worst: f64 = 0.0;
    for (a, b) in next.samples.iter().zip(tail) {
        assert!((a.time + 30.0 - b.time).abs() < 1e-9);
        worst = worst.max((a.bit_speed - b.bit_speed).abs());
    }
    // a large motion (the test means something: severity 0.09 on the finite-mode model
    // checked at the point, 9 % of Ω), retraced to 1e-9 Ω (4e-14 rad/s seen)
    assert!(
        direct.summary.stick_slip_severity > 0.05,
        "{:?}",
        direct.summary
    );
    assert!(
        worst < 1e-9 * w,
        "largest bit speed difference {worst} rad/s"
    );
}

/// A new operating point continues the bit's motion: Φ̇_b and U̇_b at the start of the
/// new run are those at the end of the old one (to round-off), although Ω and V0 changed.
#[test]
fn a_new_operating_point_keeps_the_bit_motion_continuous() {
    let m = model();
    let first = simulate(&m, 20.0, 200e3, &options(20.0, Start::Kick)).unwrap();
    let last = first.samples.last().unwrap();
    for (w, wob) in [(22.0, 200e3), (20.0, 150e3)] {
        let next = simulate(
            &m,
            w,
            wob,
            &options(1.0, Start::From(Arc::new(first.end.clone()))),
        )
        .unwrap();
        let start = &next.samples[0];
        assert!(
            (start.bit_speed - last.bit_speed).abs() < 1e-9 * w,
            "{start:?} vs {last:?}"
        );
        assert!(
            (start.bit_axial_velocity - last.bit_axial_velocity).abs() < 1e-9,
            "{start:?} vs {last:?}"
        );
        assert_eq!(start.stuck, last.stuck);
    }
}

/// The stuck-bit start is at rest.
#[test]
fn a_stuck_bit_start_is_at_rest() {
    let r = simulate(&model(), 20.0, 100e3, &options(0.01, Start::StuckBit)).unwrap();
    let s = &r.samples[0];
    assert!(s.bit_speed.abs() < 1e-9, "{s:?}");
}

/// Map points away from the boundary (|W0 − W0_max| ≥ 25 % of W0_max) at 15 and 25 rad/s:
/// the map's class is `unstable` exactly where the linear verdict is, and `stable` or
/// `bistable` elsewhere, each run identified.
#[test]
fn the_map_agrees_with_the_linear_verdict_away_from_the_boundary() {
    let m = model();
    let opts = NonlinearOptions::default();
    for w in [15.0, 25.0] {
        let limit = drillstab::wob_limit(&m, w).unwrap().wob().unwrap();
        let wobs = [0.4 * limit, 0.7 * limit, 1.3 * limit, 1.6 * limit];
        let nodes = map_speed(&m, w, &wobs, &opts).unwrap();
        for n in &nodes {
            let what = format!("{} rad/s, {:.0} kN: {:?}", w, n.wob / 1e3, n.class);
            assert_eq!(n.linear.stable, n.wob < limit, "{what}");
            if n.linear.stable {
                assert!(matches!(n.class, Class::Stable | Class::Bistable), "{what}");
                assert_eq!(n.small.attractor, Some(AttractorKind::Steady), "{what}");
            } else {
                assert_eq!(n.class, Class::Unstable, "{what}");
            }
        }
    }
}

/// A bistable point of the default set below W0_max (162.86 rpm, 135 kN; W0_max is
/// 166.5 kN there): the small kick decays to the steady state, the stick-slip cycle
/// followed down from 300 kN persists — two runs, two attractors — and it stays stick-slip
/// when continued for another 30 s.
#[test]
fn a_bistable_point_has_two_runs_on_two_attractors() {
    let m = model();
    // the fourth speed of the default 8-speed map over 60–300 rpm (162.86 rpm)
    let w = (60.0 + 240.0 * 3.0 / 7.0) / drillstab::report::units::RPM_PER_RAD_S;
    let wobs = [135e3, 190e3, 245e3, 300e3];
    let nodes = map_speed(&m, w, &wobs, &NonlinearOptions::default()).unwrap();
    let n = &nodes[0];
    assert!(n.linear.stable);
    assert_eq!(
        n.class,
        Class::Bistable,
        "{:?} {:?}",
        n.small.summary,
        n.large.summary
    );
    assert!(n.small.steady());
    assert_eq!(n.large.summary.regime, Regime::StickSlip);
    let on = simulate(
        &m,
        w,
        135e3,
        &SimOptions {
            duration: 30.0,
            start: Start::From(n.large.end.clone()),
            ..SimOptions::default()
        },
    )
    .unwrap();
    assert!(on.summary.stick_slip_severity > 0.8, "{:?}", on.summary);
}

/// The map is converged in the step at its default of 40 points per period: around W0_max
/// at 140 and 220 rpm (stable, bistable and unstable points, 90–200 kN), the classes at 40,
/// 80 and 160 points per period are the same, and where the large run ends on a cycle at
/// both its severity is within 2 % and its mean ROP within 0.5 % of the run at 160
/// (measured: at most 0.9 % and 0.3 %).
#[test]
fn the_map_is_converged_in_the_step() {
    let m = model();
    let wobs: Vec<f64> = (0..10).map(|i| 90e3 + 12.2e3 * i as f64).collect();
    for rpm in [140.0, 220.0] {
        let w = rpm / drillstab::report::units::RPM_PER_RAD_S;
        let at = |p: f64| {
            let mut o = NonlinearOptions::default();
            o.sim.points_per_period = p;
            map_speed(&m, w, &wobs, &o).unwrap()
        };
        assert_eq!(
            NonlinearOptions::default().sim.points_per_period,
            drillstab::nonlinear::POINTS_PER_PERIOD
        );
        let fine = at(160.0);
        let classes: Vec<Class> = fine.iter().map(|n| n.class).collect();
        assert!(classes.contains(&Class::Unstable), "{classes:?}");
        assert!(classes.iter().any(|c| *c != Class::Unstable), "{classes:?}");
        for p in [drillstab::nonlinear::POINTS_PER_PERIOD, 80.0] {
            for (a, b) in at(p).iter().zip(&fine) {
                let what = format!("{rpm} rpm, {:.1} kN, p = {p}", a.wob / 1e3);
                assert_eq!(a.class, b.class, "{what}");
                let cycle = |o: &drillstab::nonlinear::Outcome| {
                    o.attractor == Some(AttractorKind::Recurrent)
                };
                if cycle(&a.large) && cycle(&b.large) {
                    let (x, y) = (&a.large.summary, &b.large.summary);
                    let rel = |u: f64, v: f64| ((u - v) / v).abs();
                    let sev = rel(x.stick_slip_severity, y.stick_slip_severity);
                    let rop = rel(x.mean_rop, y.mean_rop);
                    assert!(sev < 0.02, "{what}: severity {x:?} vs {y:?}");
                    assert!(rop < 0.005, "{what}: ROP {x:?} vs {y:?}");
                }
            }
        }
    }
}
