//! The Bode figures of `drillstab response`: magnitude (in dB re 1 SI unit, so that R_a
//! [m/N], R_t [rad/(N·m)] and the dimensionless P and r share one axis) and phase
//! \[degrees\], against a logarithmic frequency axis.

use super::plot::{Figure, Line, PALETTE};
use crate::task::{ResponseResult, ResponseRow};

type Pick = fn(&ResponseRow) -> (Option<f64>, Option<f64>);

/// The curves: label, (magnitude, phase) of a row.
fn curves(r: &ResponseResult) -> Vec<(&'static str, Pick)> {
    let mut out: Vec<(&'static str, Pick)> = vec![
        ("R_a, axial bit receptance [dB re 1 m/N]", |w| {
            (
                w.axial_receptance_magnitude_m_N,
                w.axial_receptance_phase_deg,
            )
        }),
        ("R_t, torsional bit receptance [dB re 1 rad/(N m)]", |w| {
            (
                w.torsional_receptance_magnitude_rad_N_m,
                w.torsional_receptance_phase_deg,
            )
        }),
        ("P = bit/top rotation, free bit [dB]", |w| {
            (w.transmission_magnitude, w.transmission_phase_deg)
        }),
    ];
    if r.top_drive.is_some() {
        out.push(("r, top drive's reflection coefficient [dB]", |w| {
            (w.reflection_magnitude, w.reflection_phase_deg)
        }));
    }
    out
}

/// (stem, figure) of the magnitude and the phase plot.
pub fn bode(r: &ResponseResult) -> Vec<(String, Figure)> {
    let x_range = match (r.rows.first(), r.rows.last()) {
        (Some(a), Some(b)) if b.frequency_hz > a.frequency_hz => {
            Some((a.frequency_hz, b.frequency_hz))
        }
        _ => None,
    };
    let top = match &r.top_drive {
        Some(_) => format!("top drive {}", r.controller),
        None => "ideal top".to_string(),
    };
    let figure = |phase: bool| {
        let lines = curves(r)
            .into_iter()
            .enumerate()
            .map(|(k, (label, pick))| Line {
                label: Some(if phase {
                    label.split(" [").next().unwrap_or(label).to_string()
                } else {
                    label.to_string()
                }),
                points: r
                    .rows
                    .iter()
                    .map(|w| {
                        let (m, p) = pick(w);
                        let y = if phase {
                            p
                        } else {
                            m.filter(|m| *m > 0.0).map(|m| 20.0 * m.log10())
                        };
                        (w.frequency_hz, y.unwrap_or(f64::NAN))
                    })
                    .collect(),
                colour: PALETTE[k % PALETTE.len()],
                width: 2,
                ..Default::default()
            })
            .collect();
        Figure {
            title: if phase {
                format!("Frequency response, phase ({top})")
            } else {
                format!("Frequency response, magnitude ({top})")
            },
            x_label: "frequency [Hz] (log scale)".into(),
            y_label: if phase {
                "phase [degrees]".into()
            } else {
                "magnitude [dB re 1 SI unit: 20 log10 |.|]".into()
            },
            x_range,
            y_range: phase.then_some((-180.0, 180.0)),
            lines,
            x_log: true,
            ..Default::default()
        }
    };
    vec![
        ("response_magnitude".to_string(), figure(false)),
        ("response_phase".to_string(), figure(true)),
    ]
}
