//! Figures, CSV and JSON of W0_max curves, comparisons, parameter studies and convergence
//! checks (issue #4), built from computed results so that the commands and the HTML report
//! share them.

use super::plot::{Figure, Line, Marker, PALETTE};
use crate::analysis::wob_limit::convergence::{ConvergenceCheck, TableRow};
use crate::analysis::wob_limit::study::Curve;
use crate::analysis::wob_limit::{LimitMethod, WobLimit, WobMax};
use std::fmt::Write as _;

/// rpm per rad/s.
pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

/// Status word of a W0_max result.
pub fn status(w: &WobMax) -> &'static str {
    match w {
        WobMax::Limit { .. } => "limit",
        WobMax::UnstableAtEveryWob => "unstable-at-every-wob",
        WobMax::NoLimitBelow { .. } => "no-limit-below-ceiling",
    }
}

/// Method word of a W0_max result.
pub fn method_name(m: LimitMethod) -> &'static str {
    match m {
        LimitMethod::Characteristic => "characteristic",
        LimitMethod::Confirmed => "characteristic+sdm",
        LimitMethod::SdmBisection => "sdm-bisection",
        LimitMethod::SdmDisagrees => "characteristic, sdm-disagrees",
    }
}

/// The legend text of a curve, saying how a non-hook top was compared.
pub fn legend(curve: &Curve) -> String {
    match curve.same_steady_state_drag {
        Some(c_r) => format!(
            "{} [V0 of the hook model, c_r = {c_r:.0} N s/m]",
            curve.label
        ),
        None => curve.label.clone(),
    }
}

/// W0_max \[kN\] vs rotary speed \[rpm\]: one line per curve (gaps where there is no limit),
/// the wearflat load W_f as a grey reference line (of the first curve), and each curve's
/// threshold speed as a cross on W_f plus a thin vertical line in the curve's colour.
pub fn wob_limit_figure(curves: &[Curve], title: &str) -> Figure {
    let speeds: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.limits.iter().map(|l| l.rotary_speed * RPM_PER_RAD_S))
        .collect();
    let x_lo = speeds.iter().copied().fold(f64::INFINITY, f64::min);
    let x_hi = speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let y_hi = curves
        .iter()
        .flat_map(|c| c.limits.iter().filter_map(WobLimit::wob))
        .chain(curves.iter().map(|c| c.wearflat_force))
        .fold(0.0, f64::max)
        / 1e3;
    let y_top = if y_hi > 0.0 { 1.15 * y_hi } else { 1.0 };
    let mut fig = Figure {
        title: title.into(),
        x_label: "rotary speed [rpm]".into(),
        y_label: "maximum WOB W0_max [kN]".into(),
        x_range: (x_lo.is_finite() && x_hi > x_lo).then_some((x_lo, x_hi)),
        y_range: Some((0.0, y_top)),
        ..Default::default()
    };
    for (k, c) in curves.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        fig.lines.push(Line {
            label: Some(legend(c)),
            points: c
                .limits
                .iter()
                .map(|l| {
                    (
                        l.rotary_speed * RPM_PER_RAD_S,
                        l.wob().map_or(f64::NAN, |w| w / 1e3),
                    )
                })
                .collect(),
            colour,
            width: 2,
            markers: c.limits.len() <= 12,
        });
        if let Some(t) = &c.threshold {
            let x = t.rotary_speed * RPM_PER_RAD_S;
            if x_lo.is_finite() && (x_lo..=x_hi).contains(&x) {
                fig.lines.push(Line {
                    label: None,
                    points: vec![(x, 0.0), (x, y_top)],
                    colour,
                    width: 1,
                    markers: false,
                });
                let none = if c.limits.iter().all(|l| l.wob().is_none()) {
                    format!(" - {}: no W0 limit found", c.label)
                } else {
                    String::new()
                };
                fig.markers.push(Marker {
                    label: format!("threshold {:.1} rpm ({:.2} rad/s){none}", x, t.rotary_speed),
                    point: (x, c.wearflat_force / 1e3),
                    colour,
                });
            }
        }
    }
    if let (Some(c), true) = (curves.first(), x_lo.is_finite()) {
        let w = c.wearflat_force / 1e3;
        fig.lines.push(Line {
            label: Some(format!("wearflat load W_f = {w:.1} kN")),
            points: vec![(x_lo, w), (x_hi, w)],
            colour: (110, 110, 110),
            width: 1,
            markers: false,
        });
    }
    fig
}

/// `wob_limit.csv`: the rows of [`records::wob_limit_rows`](super::records::wob_limit_rows)
/// (columns = the JSON keys of a W0_max record).
pub fn wob_limit_csv(curves: &[Curve]) -> String {
    super::records::to_csv(&super::records::wob_limit_rows(curves))
        .expect("W0_max records are flat")
}

/// `study.csv`: one [`SummaryRecord`](super::records::SummaryRecord) per curve.
pub fn summary_csv(curves: &[Curve]) -> String {
    let rows: Vec<_> = curves
        .iter()
        .map(|c| super::records::CurveRecord::of(c).summary())
        .collect();
    super::records::to_csv(&rows).expect("summary records are flat")
}

/// The summary as an aligned text table (for the terminal), WOB in the unit of `units`.
pub fn summary_text(curves: &[Curve], units: super::units::UnitSystem) -> String {
    let mut out = format!(
        "{:<48}  {:>22}  {:>9}  {:>14}  {:>16}\n",
        "curve", "threshold [rad/s (rpm)]", "mechanism", "peak W0_max", "at [rad/s (rpm)]"
    );
    for c in curves {
        let th = c.threshold.map_or(("none found".to_string(), "-"), |t| {
            (
                format!(
                    "{:.3} ({:.1})",
                    t.rotary_speed,
                    t.rotary_speed * RPM_PER_RAD_S
                ),
                t.mechanism.as_str(),
            )
        });
        let (pw, ps) = c
            .peak()
            .map_or(("none".to_string(), "-".to_string()), |(w, f)| {
                (
                    format!("{:.2} {}", units.force().of(f), units.force().symbol),
                    format!("{w:.2} ({:.1})", w * RPM_PER_RAD_S),
                )
            });
        let _ = writeln!(
            out,
            "{:<48}  {:>22}  {:>9}  {:>14}  {:>16}",
            c.label, th.0, th.1, pw, ps
        );
    }
    out
}

fn wob_cell(w: &WobMax) -> String {
    match w {
        WobMax::Limit { wob, .. } => format!("{:.6}", wob / 1e3),
        _ => String::new(),
    }
}

fn change_cell(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3e}")
    } else {
        "status-changed".into()
    }
}

/// `convergence.csv` of a [`ConvergenceCheck`]: per speed the three W0_max values and the
/// relative changes, then a last row `threshold` with Ω_th of the three runs [rad/s].
pub fn convergence_csv(check: &ConvergenceCheck) -> String {
    let (na, nt) = check.base_modes;
    let (ma, mt) = check.more_modes;
    let mut out = format!(
        "speed_rad_s,speed_rpm,wob_max_kN_na{na}_nt{nt},wob_max_kN_steps_x2,wob_max_kN_na{ma}_nt{mt},rel_change_steps_x2,rel_change_more_modes,status\n"
    );
    for r in &check.rows {
        let _ = writeln!(
            out,
            "{:.6},{:.4},{},{},{},{},{},{}",
            r.rotary_speed,
            r.rotary_speed * RPM_PER_RAD_S,
            wob_cell(&r.base),
            wob_cell(&r.doubled_steps),
            wob_cell(&r.more_modes),
            change_cell(r.change_steps),
            change_cell(r.change_modes),
            status(&r.base)
        );
    }
    let cell = |t: Option<f64>| t.map_or(String::new(), |t| format!("{t:.6}"));
    let (cs, cm) = check.threshold_changes();
    let _ = writeln!(
        out,
        "threshold,,{},{},{},{},{},",
        cell(check.thresholds[0]),
        cell(check.thresholds[1]),
        cell(check.thresholds[2]),
        change_cell(cs),
        change_cell(cm)
    );
    out
}

/// The report's convergence table as CSV: n_a, n_t, steps_factor, W0_max at each speed
/// \[kN\] (empty when none), threshold_rad_s.
pub fn convergence_table_csv(speeds: &[f64], rows: &[TableRow]) -> String {
    let mut out = String::from("route,n_a,n_t,steps_factor");
    for w in speeds {
        let _ = write!(out, ",wob_max_kN_at_{w}_rad_s");
    }
    out.push_str(",threshold_rad_s\n");
    for r in rows {
        let _ = match r.route {
            crate::params::Route::Modal => write!(
                out,
                "modal,{},{},{}",
                r.axial_modes, r.torsional_modes, r.steps_factor
            ),
            crate::params::Route::Exact => write!(out, "exact,,,{}", r.steps_factor),
        };
        for w in &r.wob_max {
            let _ = write!(out, ",{}", wob_cell(w));
        }
        let _ = writeln!(
            out,
            ",{}",
            r.threshold.map_or(String::new(), |t| format!("{t:.6}"))
        );
    }
    out
}
