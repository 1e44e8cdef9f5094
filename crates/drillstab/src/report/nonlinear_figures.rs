//! Figures of the nonlinear maps and sweeps ([`crate::nonlinear`]): the class map and the
//! severity map with the linear boundary W0_max(Ω) drawn over them, and the hysteresis
//! sweep (severity and mean ROP against the swept value, up and down).

use super::figures::{AXIAL, NO_DRILLING, STABLE};
use super::plot::{Figure, Line, Rect, PALETTE};
use super::records::{MapResult, MapRow, SweepRecord};
use super::units::UnitSystem;
use crate::nonlinear::{Class, Direction};

/// Colour of the bistable class (strong, so the few such cells stand out).
const BISTABLE: (u8, u8, u8) = (120, 60, 160);

/// The cell of point (i, j): halfway to the neighbours (the grid's ends at the ends).
fn cell(values: &[f64], i: usize) -> (f64, f64) {
    let lo = if i == 0 {
        values[0]
    } else {
        0.5 * (values[i - 1] + values[i])
    };
    let hi = if i + 1 == values.len() {
        values[i]
    } else {
        0.5 * (values[i] + values[i + 1])
    };
    (lo, hi)
}

/// A map figure: one cell per point coloured by `colour`, the W0_max line on top.
fn map_figure(
    r: &MapResult,
    units: UnitSystem,
    title: &str,
    colour: impl Fn(&MapRow) -> (u8, u8, u8),
    legend: Vec<(String, (u8, u8, u8))>,
) -> Figure {
    let (sp, f) = (units.speed(), units.force());
    let nw = r.wobs_N.len();
    let mut rects = Vec::with_capacity(r.points.len());
    for (k, row) in r.points.iter().enumerate() {
        let (i, j) = (k / nw.max(1), k % nw.max(1));
        let (x, y) = (cell(&r.speeds_rad_s, i), cell(&r.wobs_N, j));
        rects.push(Rect {
            x: (sp.of(x.0), sp.of(x.1)),
            y: (f.of(y.0), f.of(y.1)),
            colour: colour(row),
        });
    }
    let boundary: Vec<(f64, f64)> = r
        .speeds_rad_s
        .iter()
        .zip(&r.wob_max_N)
        .map(|(&w, m)| (sp.of(w), m.map_or(f64::NAN, |m| f.of(m))))
        .collect();
    let range = |v: &[f64], u: super::units::DisplayUnit| (u.of(v[0]), u.of(v[v.len().max(1) - 1]));
    Figure {
        title: title.to_string(),
        x_label: format!("rotary speed [{}]", sp.symbol),
        y_label: format!("WOB W0 [{}]", f.symbol),
        x_range: Some(range(&r.speeds_rad_s, sp)),
        y_range: Some(range(&r.wobs_N, f)),
        rects,
        shading_legend: legend,
        lines: vec![Line {
            label: Some("linear boundary W0_max(Ω)".into()),
            points: boundary,
            colour: (0, 0, 0),
            width: 2,
            ..Default::default()
        }],
        ..Default::default()
    }
}

/// The class map: stable, bistable, unstable, undecided, with W0_max(Ω).
pub fn class_figure(r: &MapResult, units: UnitSystem) -> Figure {
    let colour = |c: Class| match c {
        Class::Stable => STABLE,
        Class::Bistable => BISTABLE,
        Class::Unstable => AXIAL,
        Class::Undecided => NO_DRILLING,
    };
    map_figure(
        r,
        units,
        "Attractors of the nonlinear model (two starts per point)",
        |row| colour(row.class),
        vec![
            ("stable: one attractor, steady".into(), STABLE),
            ("bistable: stable, and another attractor".into(), BISTABLE),
            ("unstable: the small kick leaves steady".into(), AXIAL),
            ("undecided (not identified in time)".into(), NO_DRILLING),
        ],
    )
}

/// The bins of the severity map: (upper bound, label, colour). A stick-slip cycle whose
/// bit just comes to rest (min ≈ 0, max ≈ 2 mean) has a severity of about 1, known to a
/// few per cent (the stopping tolerance of the runs): one bin around 1 keeps such cycles
/// together instead of scattering them over two bins by their noise.
const SEVERITY_BINS: [(f64, &str, (u8, u8, u8)); 6] = [
    (0.05, "(max − min)/(2 mean) < 0.05", (240, 240, 240)),
    (0.5, "0.05–0.5", (253, 204, 138)),
    (0.9, "0.5–0.9", (252, 141, 89)),
    (1.1, "0.9–1.1", (215, 48, 31)),
    (1.5, "1.1–1.5", (165, 15, 21)),
    (f64::INFINITY, "≥ 1.5", (90, 0, 0)),
];

/// The severity of a run's attractor (0 for a steady end, [`super::records::RunRecord::of`]);
/// `missing` when the mean bit speed is zero.
fn attractor_severity(r: &super::records::RunRecord, missing: f64) -> f64 {
    r.stick_slip_severity.unwrap_or(missing)
}

/// The severity map: the larger stick-slip severity (max − min)/(2 mean) of the bit speed
/// of the two runs' attractors, in bins, with W0_max(Ω).
pub fn severity_figure(r: &MapResult, units: UnitSystem) -> Figure {
    let colour = |row: &MapRow| {
        let severity = |r| attractor_severity(r, f64::INFINITY);
        let s = severity(&row.kick).max(severity(&row.large));
        SEVERITY_BINS
            .iter()
            .find(|b| s < b.0)
            .map_or(SEVERITY_BINS[SEVERITY_BINS.len() - 1].2, |b| b.2)
    };
    map_figure(
        r,
        units,
        "Stick-slip severity (max − min)/(2 mean) of the bit speed, the worse of two starts",
        colour,
        SEVERITY_BINS
            .iter()
            .map(|b| (b.1.to_string(), b.2))
            .collect(),
    )
}

/// The sweep figure: the stick-slip severity of each run against the swept value, up and
/// down (solid up, dashed down, a marker at every run), with W0_max (a WOB sweep) or the
/// values where the linear verdict changes (a speed sweep) as vertical lines.
pub fn sweep_figure(r: &SweepRecord, units: UnitSystem, rop: bool) -> Figure {
    let (sp, f) = (units.speed(), units.force());
    let by_wob = r.swept == "wob";
    let x = |row: &super::records::SweepRow| {
        if by_wob {
            f.of(row.wob_N)
        } else {
            sp.of(row.speed_rad_s)
        }
    };
    let y = |row: &super::records::SweepRow| {
        if rop {
            units.rop().of(row.run.mean_rop_m_h / 3600.0)
        } else {
            attractor_severity(&row.run, f64::NAN)
        }
    };
    let mut lines = Vec::new();
    for (k, dir) in [Direction::Up, Direction::Down].into_iter().enumerate() {
        let rows: Vec<_> = r.runs.iter().filter(|row| row.direction == dir).collect();
        let name = if dir == Direction::Up { "up" } else { "down" };
        lines.push(Line {
            label: Some(format!("sweep {name}")),
            points: rows.iter().map(|row| (x(row), y(row))).collect(),
            colour: PALETTE[k],
            width: 2,
            markers: true,
            dashed: dir == Direction::Down,
        });
    }
    let ys: Vec<f64> = r.runs.iter().map(y).collect();
    let top = ys
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-3)
        * 1.05;
    let changes: Vec<f64> = match r.wob_max_N {
        Some(w) if by_wob => vec![f.of(w)],
        _ => r
            .linear_changes
            .iter()
            .map(|p| {
                if by_wob {
                    f.of(p.wob_N)
                } else {
                    sp.of(p.speed_rad_s)
                }
            })
            .collect(),
    };
    let label = if by_wob && r.wob_max_N.is_some() {
        "linear boundary W0_max"
    } else {
        "linear stability changes (between steps)"
    };
    for (k, &xv) in changes.iter().enumerate() {
        lines.push(Line {
            label: (k == 0).then(|| label.to_string()),
            points: vec![(xv, 0.0), (xv, top)],
            colour: (0, 0, 0),
            width: 1,
            dashed: true,
            ..Default::default()
        });
    }
    let (what, unit) = if rop {
        ("mean ROP", format!(" [{}]", units.rop().symbol))
    } else {
        ("stick-slip severity", String::new())
    };
    Figure {
        title: format!(
            "Hysteresis sweep: {what} up and down ({})",
            if by_wob {
                "WOB at fixed speed"
            } else {
                "speed at fixed WOB"
            }
        ),
        x_label: if by_wob {
            format!("WOB W0 [{}]", f.symbol)
        } else {
            format!("rotary speed [{}]", sp.symbol)
        },
        y_label: format!("{what}{unit}"),
        x_range: None,
        y_range: Some((0.0, top)),
        lines,
        ..Default::default()
    }
}
