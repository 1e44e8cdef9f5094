//! Comparisons, parameter studies and convergence of W0_max (docs/model.md#model-variants;
//! docs/validation.md#the-papers-claims-c1-to-c6), computed on the default set (REC, n_a = 8, n_t = 4); no expected
//! number is typed in except the qualitative bounds of the claims.

use drillstab::analysis::wob_limit::convergence::{
    check_convergence, convergence_table, TABLE_MODES,
};
use drillstab::analysis::wob_limit::study::{compare, study, Comparison, Curve};
use drillstab::analysis::wob_limit::{WobLimitOptions, WobMax};
use drillstab::params::Route;
use drillstab::params::{Params, TopBoundary};
use drillstab::report::limit_figures;

fn speeds(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

fn curves(base: &Params, cmp: &[Comparison], speeds: &[f64]) -> Vec<Curve> {
    compare(
        base,
        None,
        cmp,
        speeds,
        &WobLimitOptions::default(),
        &mut |_| {},
    )
    .unwrap()
}

fn wobs(c: &Curve) -> Vec<f64> {
    c.limits
        .iter()
        .map(|l| {
            l.wob()
                .unwrap_or_else(|| panic!("{}: no limit at {l:?}", c.label))
        })
        .collect()
}

fn threshold(c: &Curve) -> f64 {
    c.threshold.as_ref().unwrap().rotary_speed
}

/// docs/validation.md#the-papers-claims-c1-to-c6: the constant-top-velocity model, compared at the same steady state,
/// gives W0_max about half or less of the hook-load model's over 12.5–40 rad/s (every speed
/// ≤ 0.6, on average ≤ 0.5), a stable area about a third (0.25–0.45) and a different shape:
/// rising to a peak beyond 20 rad/s, then flat (within 10 % of the peak at 40 rad/s), while
/// the hook model falls by more than 15 % from its peak.
#[test]
fn c4_constant_top_velocity_halves_w0_max_at_the_same_steady_state() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let s = speeds(12.5, 40.0, 23);
    let c = curves(
        &Params::truncated(8, 4),
        &[Comparison::Top(TopBoundary::ConstantVelocity)],
        &s,
    );
    let (hook, cv) = (&c[0], &c[1]);
    assert_eq!(cv.params.model.top, TopBoundary::ConstantVelocity);
    // the default set has c_r = 0: the same steady state means the same nominal W0
    assert_eq!(cv.same_steady_state_drag, Some(0.0));
    assert!(hook.same_steady_state_drag.is_none());
    let (h, v) = (wobs(hook), wobs(cv));
    let ratios: Vec<f64> = h
        .iter()
        .zip(&v)
        .map(|(h, v)| (v - cv.wearflat_force) / (h - hook.wearflat_force))
        .collect();
    let nominal: Vec<f64> = h.iter().zip(&v).map(|(h, v)| v / h).collect();
    println!("C4 ratio of W0_max (cv/hook): {nominal:.3?}");
    println!("C4 ratio of W0_max - W_f: {ratios:.3?}");
    assert!(nominal.iter().all(|&r| r <= 0.6), "{nominal:?}");
    assert!(nominal.iter().sum::<f64>() / nominal.len() as f64 <= 0.5);
    let area = cv.stable_area() / hook.stable_area();
    println!("C4 stable-area ratio {area:.3}");
    assert!((0.25..0.45).contains(&area), "{area}");
    let (w_peak, peak) = cv.peak().unwrap();
    assert!(w_peak > 20.0, "constant-velocity peak at {w_peak} rad/s");
    assert!(*v.last().unwrap() > 0.9 * peak);
    let (_, hook_peak) = hook.peak().unwrap();
    assert!(*h.last().unwrap() < 0.85 * hook_peak);
}

/// docs/validation.md#the-papers-claims-c1-to-c6: no regeneration lowers the threshold speed (by > 1 rad/s at baseline
/// damping, and strongly — to less than half — with damping × 3); no velocity weakening
/// roughly doubles W0_max just above the threshold (≥ 1.6× at 13 rad/s) and removes the rise
/// (monotone decrease); a constant delay removes every WOB limit above the threshold.
#[test]
fn c5_regeneration_velocity_weakening_and_delay_variants() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let s = speeds(13.0, 40.0, 10);
    let base = Params::truncated(8, 4);
    let c = curves(
        &base,
        &[
            Comparison::NoRegeneration,
            Comparison::NoVelocityWeakening,
            Comparison::ConstantDelay,
        ],
        &s,
    );
    let (b, noregen, novw, cdelay) = (&c[0], &c[1], &c[2], &c[3]);
    println!(
        "C5 thresholds: baseline {:.4}, no regeneration {:.4} rad/s",
        threshold(b),
        threshold(noregen)
    );
    assert!(threshold(noregen) < threshold(b) - 1.0);
    let x3 = Comparison::DampingScale(3.0).apply(&base).unwrap();
    let c3 = curves(&x3, &[Comparison::NoRegeneration], &[20.0]);
    println!(
        "C5 thresholds at damping x3: {:.4}, no regeneration {:.4} rad/s",
        threshold(&c3[0]),
        threshold(&c3[1])
    );
    assert!(threshold(&c3[1]) < 0.5 * threshold(&c3[0]));
    let (wb, wv) = (wobs(b), wobs(novw));
    assert!(wv[0] >= 1.6 * wb[0], "{} vs {}", wv[0], wb[0]);
    assert!(wv.windows(2).all(|p| p[1] < p[0]), "{wv:?}");
    assert!(cdelay
        .limits
        .iter()
        .all(|l| matches!(l.wob_max, WobMax::NoLimitBelow { .. })));
}

/// docs/validation.md#the-papers-claims-c1-to-c6 through the `damping=x3` shortcut: W0_max decreases monotonically over
/// the whole stable range (threshold to 40 rad/s); at baseline damping it rises then falls
/// (C2); `damping=x2` is the transition (a bump of less than 5 %).
#[test]
fn c3_damping_x3_shortcut_makes_w0_max_monotone() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let base = Params::truncated(8, 4);
    let c = curves(
        &base,
        &[Comparison::DampingScale(2.0), Comparison::DampingScale(3.0)],
        &[20.0],
    );
    let th3 = threshold(&c[2]);
    let th2 = threshold(&c[1]);
    let s3 = speeds(th3 + 0.05, 40.0, 25);
    let w3 = wobs(&curves(&base, &[Comparison::DampingScale(3.0)], &s3)[1]);
    assert!(w3.windows(2).all(|p| p[1] < p[0]), "{w3:?}");
    let s2 = speeds(th2 + 0.05, 40.0, 25);
    let w2 = wobs(&curves(&base, &[Comparison::DampingScale(2.0)], &s2)[1]);
    let peak = w2.iter().copied().fold(0.0, f64::max);
    println!("C3 damping x2: bump {:.2} %", 100.0 * (peak / w2[0] - 1.0));
    assert!(peak / w2[0] - 1.0 < 0.05);
    let th = threshold(&c[0]);
    let w1 = wobs(&curves(&base, &[], &speeds(th + 0.5, 40.0, 25))[0]);
    let k = w1
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0;
    assert!(
        k > 0 && k < w1.len() - 1,
        "C2: interior peak, got index {k}"
    );
}

/// The study gives one curve per value, labelled by the value, with the value applied;
/// W0_max − W_f grows with ε (docs/model.md#why-the-defaults-are-what-they-are: ∝ ε²).
#[test]
fn study_has_one_curve_per_value() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let values: Vec<String> = ["40 MPa", "60 MPa", "80 MPa"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut seen = 0;
    let c = study(
        &Params::truncated(8, 4),
        "rock.intrinsic_specific_energy",
        &values,
        &[25.0, 35.0],
        &WobLimitOptions::default(),
        &mut |_| seen += 1,
    )
    .unwrap();
    assert_eq!(c.len(), 3);
    assert_eq!(seen, 3);
    for (curve, (v, eps)) in c.iter().zip(values.iter().zip([40e6, 60e6, 80e6])) {
        assert_eq!(curve.label, format!("rock.intrinsic_specific_energy = {v}"));
        assert_eq!(curve.params.rock.intrinsic_specific_energy, eps);
        assert_eq!(curve.limits.len(), 2);
    }
    let excess: Vec<f64> = c.iter().map(|c| wobs(c)[0] - c.wearflat_force).collect();
    assert!(excess.windows(2).all(|p| p[1] > p[0]), "{excess:?}");
    let csv = limit_figures::summary_csv(&c);
    assert_eq!(csv.lines().count(), 4);
    let fig =
        limit_figures::wob_limit_figure(&c, "study", drillstab::report::units::UnitSystem::Si);
    assert!(fig.lines.iter().filter(|l| l.label.is_some()).count() >= 4);
    assert!(fig.to_svg().unwrap().contains("<svg"));
    let csv = limit_figures::wob_limit_csv(&c);
    assert_eq!(csv.lines().count(), 1 + 3 * 2);
    assert!(study(
        &Params::truncated(8, 4),
        "rock.no_such_key",
        &values,
        &[25.0],
        &WobLimitOptions::default(),
        &mut |_| {}
    )
    .is_err());
}

/// Convergence table (issue #6 item 7). docs/model.md#why-the-defaults-are-what-they-are: W0_max above the threshold converges
/// fast in the mode counts ("within 0.5 % from (4, 2)"), except within ~1 rad/s of the
/// threshold, where high torsional modes matter. Tolerance: 0.5 % from (8, 4) to (12, 6) at
/// every speed ≥ Ω_th + 1 rad/s — the bound docs/model.md#why-the-defaults-are-what-they-are states for the coarser step from
/// (4, 2). The characteristic W0_max does not depend on the SDM step (× 2 gives the same
/// numbers to 1e-9); Ω_th moves by < 0.1 % with the step and decreases slowly with n_a
/// (towards ≈ 11 rad/s, docs/validation.md#the-papers-claims-c1-to-c6), staying within 11–12.5 rad/s from (8, 4) on.
#[test]
fn convergence_table_changes_little_above_the_threshold() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let s = [13.0, 14.0, 15.0, 20.0, 30.0, 40.0];
    let rows = convergence_table(&Params::truncated(8, 4), &s).unwrap();
    assert_eq!(rows.len(), 2 * TABLE_MODES.len() + 1);
    let exact = rows.last().unwrap();
    assert_eq!(exact.route, Route::Exact);
    let row = |na, f| {
        rows.iter()
            .find(|r| r.route == Route::Modal && r.axial_modes == na && r.steps_factor == f)
            .unwrap()
    };
    for r in &rows[..rows.len() - 1] {
        let ref_row = row(r.axial_modes, 1);
        for (a, b) in r.wob_max.iter().zip(&ref_row.wob_max) {
            if let (WobMax::Limit { wob: a, .. }, WobMax::Limit { wob: b, .. }) = (a, b) {
                assert!((a - b).abs() <= 1e-9 * b);
            }
        }
        let (t, t1) = (r.threshold.unwrap(), ref_row.threshold.unwrap());
        assert!((t - t1).abs() < 1e-3 * t1);
    }
    let (r8, r12) = (row(8, 1), row(12, 1));
    let th = r8.threshold.unwrap();
    for ((w, a), b) in s.iter().zip(&r8.wob_max).zip(&r12.wob_max) {
        if *w < th + 1.0 {
            continue;
        }
        let (WobMax::Limit { wob: a, .. }, WobMax::Limit { wob: b, .. }) = (a, b) else {
            panic!("no limit at {w} rad/s");
        };
        let change = (b - a).abs() / a;
        println!("(8,4) -> (12,6) at {w} rad/s: {:.3} %", 100.0 * change);
        assert!(change < 5e-3);
    }
    let ths: Vec<f64> = TABLE_MODES
        .iter()
        .map(|&(na, _)| row(na, 1).threshold.unwrap())
        .collect();
    println!("thresholds {ths:.4?}");
    assert!(ths.windows(2).all(|p| p[1] < p[0]));
    assert!(ths[1..].iter().all(|t| (10.5..12.5).contains(t)));
    // the modal thresholds approach the exact one from above (continuum 10.470 rad/s)
    let t_exact = exact.threshold.unwrap();
    assert!((t_exact - 10.470).abs() < 2e-3, "{t_exact}");
    assert!(ths.iter().all(|t| *t > t_exact));
    assert!(ths[ths.len() - 1] - t_exact < 0.06 * t_exact);
}

/// `--check-convergence` on the baseline: above Ω_th + 1 rad/s W0_max changes by < 0.5 %
/// with n_a + 4, n_t + 4 (same justification as the table) and not at all with doubled SDM
/// steps; the threshold by < 0.1 % with the steps.
#[test]
fn check_convergence_reports_small_changes() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let s = speeds(13.0, 40.0, 8);
    let k = check_convergence(
        &Params::truncated(8, 4),
        &s,
        &WobLimitOptions::default(),
        4,
        None,
    )
    .unwrap();
    assert_eq!(k.more_modes, (12, 8));
    let from = k.thresholds[0].unwrap() + 1.0;
    let (steps, modes) = k.max_changes_from(from);
    println!("check: steps {steps:e}, modes {modes:e}");
    assert!(steps <= 1e-9 && modes < 5e-3);
    let (ts, _) = k.threshold_changes();
    assert!(ts < 1e-3);
    let csv = limit_figures::convergence_csv(&k);
    assert_eq!(csv.lines().count(), 1 + s.len() + 1);
}
