//! Figures of a nonlinear simulation (issue #5): bit speed, WOB at the bit, torque on bit and
//! depth of cut against time, and two phase plots. Shared by `drillstab simulate --out` and
//! the HTML report.
//!
//! Every time plot shades the intervals where the bit is stuck (bit speed, torque) or off
//! bottom (WOB, depth of cut) and draws the steady-state value as a black reference line.

use super::figures::{force_text, num_sig};
use super::plot::{Figure, Line, Marker, MarkerShape, Rect, PALETTE};
use super::units::UnitSystem;
use crate::sim::{Sample, SimResult};

/// Shading of the intervals with the bit stuck.
pub const STUCK: (u8, u8, u8) = (250, 221, 160);
/// Shading of the intervals with the bit off bottom.
pub const OFF_BOTTOM: (u8, u8, u8) = (215, 215, 215);
const REFERENCE: (u8, u8, u8) = (0, 0, 0);

/// "Ω = 191 rpm (20.000 rad/s), W0 = 100 kN": the operating point of a run, for titles.
pub fn operating_point_label(result: &SimResult, units: UnitSystem) -> String {
    let st = &result.steady;
    format!(
        "Ω = {:.0} {} ({:.3} rad/s), W0 = {}",
        units.speed().of(st.rotary_speed),
        units.speed().symbol,
        st.rotary_speed,
        force_text(units, st.wob)
    )
}

/// (min, max) of the finite values, padded by 5 % (or ±1 % of |value| when flat).
fn padded(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return None;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.01 * lo.abs().max(1e-9)
    };
    Some((lo - pad, hi + pad))
}

/// Time intervals where `flag` holds, merged over consecutive samples, as shaded
/// rectangles of height `y`.
fn intervals(
    samples: &[Sample],
    flag: impl Fn(&Sample) -> bool,
    y: (f64, f64),
    colour: (u8, u8, u8),
) -> Vec<Rect> {
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for (i, s) in samples.iter().enumerate() {
        match (flag(s), start) {
            (true, None) => start = Some(s.time),
            (false, Some(t0)) => {
                out.push(Rect {
                    x: (t0, samples[i.saturating_sub(1)].time.max(t0)),
                    y,
                    colour,
                });
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(t0), Some(last)) = (start, samples.last()) {
        out.push(Rect {
            x: (t0, last.time),
            y,
            colour,
        });
    }
    out
}

fn line(label: &str, points: Vec<(f64, f64)>, colour: (u8, u8, u8), width: u32) -> Line {
    Line {
        label: Some(label.to_string()),
        points,
        colour,
        width,
        ..Default::default()
    }
}

/// (legend label, which samples, colour) of a shading.
type Shade<'a> = (&'a str, fn(&Sample) -> bool, (u8, u8, u8));
/// (transient points, later points, split time).
type PhaseData = (Vec<(f64, f64)>, Vec<(f64, f64)>, f64);

/// A time plot of one or more channels with a steady reference and shaded intervals.
struct TimePlot<'a> {
    title: String,
    y_label: String,
    curves: Vec<Line>,
    reference: Option<(String, f64)>,
    shade: Option<Shade<'a>>,
}

fn time_figure(samples: &[Sample], p: TimePlot) -> Figure {
    let t_range = padded(samples.iter().map(|s| s.time)).map(|(a, b)| {
        // time axis starts at the data (no padding before t = 0)
        let t0 = samples.first().map_or(a, |s| s.time);
        (t0, b)
    });
    let ys = p
        .curves
        .iter()
        .flat_map(|l| l.points.iter().map(|q| q.1))
        .chain(p.reference.iter().map(|r| r.1));
    let mut y_range = padded(ys);
    // room for the legend above the data
    if let Some((a, b)) = y_range {
        y_range = Some((a, b + 0.22 * (b - a)));
    }
    let mut fig = Figure {
        title: p.title,
        x_label: "time t [s]".into(),
        y_label: p.y_label,
        x_range: t_range,
        y_range,
        ..Default::default()
    };
    if let (Some((label, flag, colour)), Some(y)) = (p.shade, y_range) {
        let rects = intervals(samples, flag, y, colour);
        if !rects.is_empty() {
            fig.shading_legend.push((label.to_string(), colour));
        }
        fig.rects = rects;
    }
    fig.lines.extend(p.curves);
    // the reference on top of the data, so that it stays visible
    if let Some((label, value)) = p.reference {
        let (t0, t1) = t_range.unwrap_or((0.0, 1.0));
        fig.lines
            .push(line(&label, vec![(t0, value), (t1, value)], REFERENCE, 1));
    }
    fig
}

/// The figures of a run, as (file stem, figure): `sim_bit_speed`, `sim_wob`, `sim_torque`,
/// `sim_depth_of_cut`, `sim_phase_angle` (bit speed vs bit angle deviation) and
/// `sim_phase_torque` (torque on bit vs bit speed). Titles start with `title_prefix`
/// (e.g. [`operating_point_label`]). Units: `units` (speeds in rpm, forces, torques, depth of
/// cut per revolution), angles in rad.
pub fn sim_figures(
    result: &SimResult,
    title_prefix: &str,
    units: UnitSystem,
) -> Vec<(String, Figure)> {
    let (sp, f, tq, dc) = (
        units.speed(),
        units.force(),
        units.torque(),
        units.depth_of_cut(),
    );
    let s = &result.samples;
    let st = &result.steady;
    let omega = st.rotary_speed;
    let title = |what: &str| {
        if title_prefix.is_empty() {
            what.to_string()
        } else {
            format!("{title_prefix}: {what}")
        }
    };
    let series = |g: &dyn Fn(&Sample) -> f64| s.iter().map(|x| (x.time, g(x))).collect::<Vec<_>>();
    let stuck = |x: &Sample| x.stuck;
    let off = |x: &Sample| x.off_bottom;
    let mut out = Vec::new();

    out.push((
        "sim_bit_speed".to_string(),
        time_figure(
            s,
            TimePlot {
                title: title("bit speed"),
                y_label: format!("bit speed [{}]", sp.symbol),
                curves: vec![line(
                    "bit speed dΦ_b/dt",
                    series(&|x| sp.of(x.bit_speed)),
                    PALETTE[0],
                    1,
                )],
                reference: Some((
                    format!(
                        "rotary speed Ω = {:.0} {} ({omega:.3} rad/s)",
                        sp.of(omega),
                        sp.symbol
                    ),
                    sp.of(omega),
                )),
                shade: Some(("bit stuck", stuck, STUCK)),
            },
        ),
    ));

    out.push((
        "sim_wob".to_string(),
        time_figure(
            s,
            TimePlot {
                title: title("weight on bit"),
                y_label: format!("WOB at the bit W [{}]", f.symbol),
                curves: vec![line(
                    "WOB at the bit W",
                    series(&|x| f.of(x.wob_bit)),
                    PALETTE[1],
                    1,
                )],
                reference: Some((
                    format!(
                        "steady W = {} {}",
                        num_sig(f.of(result.wob_bar), 4),
                        f.symbol
                    ),
                    f.of(result.wob_bar),
                )),
                shade: Some(("bit off bottom", off, OFF_BOTTOM)),
            },
        ),
    ));

    let mut torque_curves = vec![line(
        "torque on bit T",
        series(&|x| tq.of(x.torque_on_bit)),
        PALETTE[2],
        1,
    )];
    if s.iter().any(|x| x.top_torque.is_finite()) {
        torque_curves.push(line(
            "torque at the top",
            series(&|x| tq.of(x.top_torque)),
            PALETTE[3],
            1,
        ));
    }
    out.push((
        "sim_torque".to_string(),
        time_figure(
            s,
            TimePlot {
                title: title("torque"),
                y_label: format!("torque [{}]", tq.symbol),
                curves: torque_curves,
                reference: Some((
                    format!(
                        "steady T = {} {}",
                        num_sig(tq.of(result.torque_bar), 4),
                        tq.symbol
                    ),
                    tq.of(result.torque_bar),
                )),
                shade: Some(("bit stuck", stuck, STUCK)),
            },
        ),
    ));

    out.push((
        "sim_depth_of_cut".to_string(),
        time_figure(
            s,
            TimePlot {
                title: title("depth of cut"),
                y_label: format!("depth of cut d [{}]", dc.symbol),
                curves: vec![line(
                    "depth of cut d (< 0: off bottom)",
                    series(&|x| dc.of(x.depth_of_cut)),
                    PALETTE[4],
                    1,
                )],
                reference: Some((
                    format!(
                        "steady d0 = {} {}",
                        num_sig(dc.of(st.depth_of_cut), 4),
                        dc.symbol
                    ),
                    dc.of(st.depth_of_cut),
                )),
                shade: Some(("bit off bottom", off, OFF_BOTTOM)),
            },
        ),
    ));

    // phase plots: the start (first tenth) and the rest in different colours, so the
    // transient and the attractor are told apart
    let split = s.len() / 10;
    let phase = |g: &dyn Fn(&Sample) -> (f64, f64)| {
        let early: Vec<(f64, f64)> = s[..(split + 1).min(s.len())].iter().map(g).collect();
        let late: Vec<(f64, f64)> = s[split.min(s.len())..].iter().map(g).collect();
        let t_split = s.get(split).map_or(0.0, |x| x.time);
        (early, late, t_split)
    };
    let phase_fig = |what: &str,
                     x_label: &str,
                     y_label: &str,
                     (early, late, t_split): PhaseData,
                     steady: Marker| {
        let x_range = padded(early.iter().chain(&late).map(|p| p.0));
        let y_range = padded(
            early
                .iter()
                .chain(&late)
                .map(|p| p.1)
                .chain(std::iter::once(steady.point.1)),
        )
        .map(|(a, b)| (a, b + 0.22 * (b - a)));
        // the transient on top of the rest, in a second colour
        let lines = vec![
            line(&format!("t ≥ {t_split:.1} s"), late, PALETTE[0], 1),
            line(&format!("t < {t_split:.1} s"), early, PALETTE[1], 1),
        ];
        Figure {
            title: title(what),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_range,
            y_range,
            lines,
            markers: vec![steady],
            ..Default::default()
        }
    };
    out.push((
        "sim_phase_angle".to_string(),
        phase_fig(
            "phase plane",
            "bit angle deviation Φ_b − Ωt [rad] (constant offset removed)",
            &format!("bit speed [{}]", sp.symbol),
            phase(&|x| (x.bit_angle_deviation, sp.of(x.bit_speed))),
            Marker {
                label: format!("steady state (0, Ω = {:.0} {})", sp.of(omega), sp.symbol),
                point: (0.0, sp.of(omega)),
                colour: REFERENCE,
                shape: MarkerShape::Cross,
            },
        ),
    ));
    out.push((
        "sim_phase_torque".to_string(),
        phase_fig(
            "torque on bit vs bit speed",
            &format!("bit speed [{}]", sp.symbol),
            &format!("torque on bit T [{}]", tq.symbol),
            phase(&|x| (sp.of(x.bit_speed), tq.of(x.torque_on_bit))),
            Marker {
                label: format!(
                    "steady state (Ω, T) = ({:.0} {}, {} {})",
                    sp.of(omega),
                    sp.symbol,
                    num_sig(tq.of(result.torque_bar), 4),
                    tq.symbol
                ),
                point: (sp.of(omega), tq.of(result.torque_bar)),
                colour: REFERENCE,
                shape: MarkerShape::Cross,
            },
        ),
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::DrillingModel;
    use crate::params::Params;
    use crate::sim::{simulate, SimOptions};

    #[test]
    fn figures_of_a_stick_slip_run_have_labels_and_shading() {
        let p = Params::default()
            .with_override("model.top", "lumped")
            .unwrap();
        let model = DrillingModel::new(&p).unwrap();
        let opts = SimOptions {
            duration: 20.0,
            output_rows: 1000,
            ..SimOptions::default()
        };
        let r = simulate(&model, 20.0, 300e3, &opts).unwrap();
        let figs = sim_figures(
            &r,
            &operating_point_label(&r, UnitSystem::Si),
            UnitSystem::Si,
        );
        let stems: Vec<&str> = figs.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            stems,
            [
                "sim_bit_speed",
                "sim_wob",
                "sim_torque",
                "sim_depth_of_cut",
                "sim_phase_angle",
                "sim_phase_torque"
            ]
        );
        for (stem, f) in &figs {
            let svg = f.to_svg().unwrap();
            assert!(svg.contains("W0 = 300 kN"), "{stem}: title");
            assert!(
                svg.contains(&f.x_label) && svg.contains(&f.y_label),
                "{stem}"
            );
            assert!(svg.contains("<polyline"), "{stem}");
        }
        // the run sticks: the bit speed plot shades the stuck intervals
        assert!(!figs[0].1.rects.is_empty());
        assert!(figs[0].1.lines[1].label.as_deref().unwrap().contains("Ω ="));
        // the lumped model has a top torque
        assert_eq!(figs[2].1.lines.len(), 3);
    }

    #[test]
    fn intervals_merge_consecutive_samples() {
        let mk = |t: f64, stuck: bool| Sample {
            time: t,
            bit_speed: 0.0,
            bit_axial_velocity: 0.0,
            depth_of_cut: 0.0,
            wob_bit: 0.0,
            torque_on_bit: 0.0,
            delay: 0.0,
            bit_axial_deviation: 0.0,
            bit_angle_deviation: 0.0,
            top_torque: f64::NAN,
            hook_load: f64::NAN,
            top_speed: f64::NAN,
            motor_torque: f64::NAN,
            stuck,
            off_bottom: false,
        };
        let s: Vec<Sample> = [false, true, true, false, true]
            .iter()
            .enumerate()
            .map(|(i, &b)| mk(i as f64, b))
            .collect();
        let r = intervals(&s, |x| x.stuck, (0.0, 1.0), STUCK);
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].x, (1.0, 2.0));
        assert_eq!(r[1].x, (4.0, 4.0));
    }
}
