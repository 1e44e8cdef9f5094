//! The project's standard figures, built from computed results (shared by the commands
//! and the report).

use super::plot::{Figure, Line, Marker, Rect, PALETTE};
use crate::analysis::chart::{Chart, NodeClass};
use crate::steady::SteadyState;

/// rpm per rad/s.
pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

pub const STABLE: (u8, u8, u8) = (198, 233, 198);
pub const AXIAL: (u8, u8, u8) = (246, 190, 180);
pub const TORSIONAL: (u8, u8, u8) = (250, 221, 160);
pub const NO_DRILLING: (u8, u8, u8) = (225, 225, 225);

/// The chart as a figure: shaded leaf cells, the boundary, the wearflat load.
/// The stability chart: SDM leaves shaded by class, the boundary traced through them, and
/// with `exact` the exact route's W0_max(Ω) (points (Ω [rad/s], W0 \[N\])) drawn over it.
pub fn chart_figure(
    chart: &Chart,
    mark: Option<(f64, f64)>,
    wearflat: f64,
    exact: Option<&[(f64, f64)]>,
) -> Figure {
    let colour = |c: NodeClass| match c {
        NodeClass::Stable => STABLE,
        NodeClass::UnstableAxial => AXIAL,
        NodeClass::UnstableTorsional => TORSIONAL,
        NodeClass::NoDrilling => NO_DRILLING,
    };
    let mut fig = Figure {
        title: "Stability of steady drilling".into(),
        x_label: "rotary speed [rpm]".into(),
        y_label: "WOB W0 [kN]".into(),
        x_range: Some((
            chart.spec.speed.0 * RPM_PER_RAD_S,
            chart.spec.speed.1 * RPM_PER_RAD_S,
        )),
        y_range: Some((chart.spec.wob.0 / 1e3, chart.spec.wob.1 / 1e3)),
        // the no-cutting band exactly, then the leaves clipped to W0 ≥ W_f
        rects: std::iter::once(Rect {
            x: (
                chart.spec.speed.0 * RPM_PER_RAD_S,
                chart.spec.speed.1 * RPM_PER_RAD_S,
            ),
            y: (
                chart.spec.wob.0 / 1e3,
                wearflat.clamp(chart.spec.wob.0, chart.spec.wob.1) / 1e3,
            ),
            colour: NO_DRILLING,
        })
        .chain(
            chart
                .leaves
                .iter()
                .filter(|l| l.class != NodeClass::NoDrilling)
                .map(|l| Rect {
                    x: (l.speed.0 * RPM_PER_RAD_S, l.speed.1 * RPM_PER_RAD_S),
                    y: (l.wob.0.max(wearflat) / 1e3, l.wob.1.max(wearflat) / 1e3),
                    colour: colour(l.class),
                }),
        )
        .collect(),
        shading_legend: vec![
            ("stable".into(), STABLE),
            ("unstable: bit bounce (axial loop)".into(), AXIAL),
            ("unstable: stick-slip (friction loop)".into(), TORSIONAL),
            ("no cutting (W0 <= a*sigma*l)".into(), NO_DRILLING),
        ],
        ..Default::default()
    };
    for (k, line) in chart.boundary.iter().enumerate() {
        fig.lines.push(Line {
            label: (k == 0).then(|| "stability boundary (SDM nodes)".to_string()),
            points: line
                .iter()
                .map(|&(s, w)| (s * RPM_PER_RAD_S, w / 1e3))
                .collect(),
            colour: (0, 0, 0),
            width: 2,
            markers: false,
        });
    }
    if let Some(points) = exact.filter(|p| !p.is_empty()) {
        let inside = |w: f64| w <= chart.spec.wob.1;
        fig.lines.push(Line {
            label: Some("W0_max, exact route (continuous string)".to_string()),
            points: points
                .iter()
                .filter(|p| inside(p.1))
                .map(|&(s, w)| (s * RPM_PER_RAD_S, w / 1e3))
                .collect(),
            colour: (20, 60, 200),
            width: 1,
            markers: false,
        });
    }
    fig.lines.push(Line {
        label: Some(format!("wearflat load {:.1} kN", wearflat / 1e3)),
        points: vec![
            (chart.spec.speed.0 * RPM_PER_RAD_S, wearflat / 1e3),
            (chart.spec.speed.1 * RPM_PER_RAD_S, wearflat / 1e3),
        ],
        colour: (110, 110, 110),
        width: 1,
        markers: false,
    });
    if let Some((s, w)) = mark {
        fig.markers.push(Marker {
            label: format!(
                "operating point ({:.0} rpm, {:.0} kN)",
                s * RPM_PER_RAD_S,
                w / 1e3
            ),
            point: (s * RPM_PER_RAD_S, w / 1e3),
            colour: (0, 0, 160),
        });
    }
    fig
}

/// Rate of penetration curves: `curves` = (label, points (x, steady state)); `x_is_speed`
/// selects the x axis (rotary speed in rpm, or WOB in kN). ROP in m/h.
pub fn rop_figure(title: &str, curves: &[(String, Vec<SteadyState>)], x_is_speed: bool) -> Figure {
    Figure {
        title: title.into(),
        x_label: if x_is_speed {
            "rotary speed [rpm]".into()
        } else {
            "WOB W0 [kN]".into()
        },
        y_label: "rate of penetration V0 [m/h]".into(),
        lines: curves
            .iter()
            .enumerate()
            .map(|(k, (label, states))| Line {
                label: Some(label.clone()),
                points: states
                    .iter()
                    .map(|s| {
                        let x = if x_is_speed {
                            s.rotary_speed * RPM_PER_RAD_S
                        } else {
                            s.wob / 1e3
                        };
                        (x, s.v0 * 3600.0)
                    })
                    .collect(),
                colour: PALETTE[k % PALETTE.len()],
                width: 2,
                markers: false,
            })
            .collect(),
        ..Default::default()
    }
}
