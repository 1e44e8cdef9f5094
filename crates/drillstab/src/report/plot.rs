//! Figures as PNG and SVG: shaded regions, lines and markers on linear axes (or a
//! logarithmic x axis), with a legend.
//! One drawing routine serves both backends; the fonts are embedded (DejaVu Sans), so no
//! system font library is needed.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// An axis range (min, max).
pub type Range = (f64, f64);

/// An RGB colour.
pub type Colour = (u8, u8, u8);

/// Colours for successive curves (colour-blind-safe, Okabe–Ito).
pub const PALETTE: [Colour; 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
];

/// A polyline; NaN coordinates break it into pieces. A line with a label and no points is a
/// legend entry only.
#[derive(Debug, Clone, Default)]
pub struct Line {
    /// Legend label; `None`: not in the legend.
    pub label: Option<String>,
    /// The points (x, y) of the polyline.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub colour: Colour,
    /// Line width \[px\].
    pub width: u32,
    /// Draw a marker at every point.
    pub markers: bool,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// A shaded rectangle [x0, x1] × [y0, y1].
#[derive(Debug, Clone, Copy)]
pub struct Rect {
    /// x range (from, to).
    pub x: (f64, f64),
    /// y range (from, to).
    pub y: (f64, f64),
    /// Fill colour.
    pub colour: Colour,
}

/// The shape of a [`Marker`] (markers at one place stay told apart by their shapes).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum MarkerShape {
    #[default]
    /// A marker drawn as ×.
    Cross,
    /// A marker drawn as ○.
    Circle,
    /// A marker drawn as △.
    Triangle,
    /// A marker drawn as □.
    Square,
    /// A marker drawn as ◇.
    Diamond,
    /// A marker drawn as +.
    Plus,
}

impl MarkerShape {
    /// Successive shapes, for markers of successive curves.
    pub const ALL: [MarkerShape; 6] = [
        MarkerShape::Cross,
        MarkerShape::Circle,
        MarkerShape::Triangle,
        MarkerShape::Square,
        MarkerShape::Diamond,
        MarkerShape::Plus,
    ];
}

/// A single labelled point.
#[derive(Debug, Clone, Default)]
pub struct Marker {
    /// Legend label; empty: not in the legend.
    pub label: String,
    /// Position (x, y).
    pub point: (f64, f64),
    /// Marker colour.
    pub colour: Colour,
    /// Marker shape.
    pub shape: MarkerShape,
}

/// A figure on linear axes.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    /// Figure title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Axis ranges; `None`: from the data.
    pub x_range: Option<(f64, f64)>,
    /// y axis range; `None`: from the data.
    pub y_range: Option<(f64, f64)>,
    /// Filled rectangles, drawn first.
    pub rects: Vec<Rect>,
    /// Legend entries for the shading.
    pub shading_legend: Vec<(String, Colour)>,
    /// Polylines.
    pub lines: Vec<Line>,
    /// Markers, drawn last.
    pub markers: Vec<Marker>,
    /// A logarithmic x axis (data and `x_range` in linear units, x > 0; ticks labelled
    /// with the values).
    pub x_log: bool,
}

#[derive(Debug, thiserror::Error)]
/// What can go wrong while drawing a figure.
pub enum PlotError {
    #[error("cannot draw {what}: {message}")]
    /// The drawing backend failed.
    Draw {
        /// What was being drawn.
        what: String,
        /// The backend message.
        message: String,
    },
    #[error("figure '{0}' has no finite data to set its axes")]
    /// Nothing to draw.
    Empty(String),
}

/// Where the legend goes: the corner of the plot area whose box covers the least data, or
/// right of the plot area when every corner covers some.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPlacement {
    /// Upper right corner of the plot area.
    UpperRight,
    /// Upper left corner of the plot area.
    UpperLeft,
    /// Lower right corner of the plot area.
    LowerRight,
    /// Lower left corner of the plot area.
    LowerLeft,
    /// Right of the plot area (the image is widened by the legend).
    Outside,
}

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // the bytes are a valid font shipped by the `dejavu` crate; failure would only
        // mean text-less bitmaps, which the tests would catch
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

fn rgb(c: Colour) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Size of the plot image without an outside legend.
const SIZE: (u32, u32) = (900, 600);
/// Number of labelled ticks per axis (plotters' default).
const TICKS: usize = 10;
const LEGEND_FONT: u32 = 13;
const LEGEND_ROW: i32 = 19;
const LEGEND_PAD: i32 = 6;
const LEGEND_GLYPH: i32 = 22;
/// Gap between the plot frame and an inside legend.
const LEGEND_INSET: i32 = 8;

/// The fewest decimals (0–9) at which every tick is printed exactly (to a millionth of the
/// smallest tick spacing): 0, 50, 300 → 0; 2.5, 5, 7.5 → 1.
pub fn tick_decimals(ticks: &[f64]) -> usize {
    let mut spacing = f64::INFINITY;
    for w in ticks.windows(2) {
        let d = (w[1] - w[0]).abs();
        if d > 0.0 {
            spacing = spacing.min(d);
        }
    }
    let scale = ticks.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    let tol = if spacing.is_finite() {
        1e-6 * spacing
    } else {
        1e-9 * scale.max(1e-300)
    };
    (0..=9)
        .find(|&d| {
            let f = 10f64.powi(d as i32);
            ticks.iter().all(|t| ((t * f).round() / f - t).abs() <= tol)
        })
        .unwrap_or(9)
}

/// A tick label with `decimals` decimals, never "-0".
pub fn format_tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// The label of a tick at log10 x = `v` on a logarithmic axis: x with 3 significant digits
/// (0.01, 0.0316, 1, 31.6, 1000).
fn log_tick(v: f64) -> String {
    let x = 10f64.powf(v);
    let digits = (2 - x.log10().floor() as i32).max(0) as usize;
    let s = format!("{:.*}", digits, x);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The labelled ticks plotters puts on an axis of range `r`.
fn ticks_of(r: Range) -> Vec<f64> {
    RangedCoordf64::from(r.0..r.1).key_points(TICKS)
}

/// What the glyph of a legend entry is.
#[derive(Debug, Clone, Copy)]
enum Glyph {
    Shade(Colour),
    Line {
        colour: Colour,
        width: u32,
        dashed: bool,
        markers: bool,
    },
    Marker(Colour, MarkerShape),
}

/// (frame, legend placement, legend size, image size) of a figure.
type Layout = (Frame, LegendPlacement, (i32, i32), (u32, u32));

/// The pixel box of the plot area and the map from data to pixels.
#[derive(Debug, Clone, Copy)]
struct Frame {
    px: (i32, i32),
    py: (i32, i32),
    xr: Range,
    yr: Range,
}

impl Frame {
    fn map(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let u = (x - self.xr.0) / (self.xr.1 - self.xr.0);
        let v = (y - self.yr.0) / (self.yr.1 - self.yr.0);
        (
            self.px.0 as f64 + u * (self.px.1 - self.px.0) as f64,
            self.py.1 as f64 - v * (self.py.1 - self.py.0) as f64,
        )
    }
}

/// Length of the segment a–b inside the box [x0, x1] × [y0, y1] (Liang–Barsky clipping).
fn clipped_length(a: (f64, f64), b: (f64, f64), bx: (f64, f64), by: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - bx.0),
        (dx, bx.1 - a.0),
        (-dy, a.1 - by.0),
        (dy, by.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return 0.0;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t1 <= t0 {
        0.0
    } else {
        (t1 - t0) * dx.hypot(dy).max(1.0)
    }
}

/// Draws a marker glyph of half-size `r` pixels centred at `c` (root pixel coordinates).
fn draw_glyph<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    shape: MarkerShape,
    colour: Colour,
    r: i32,
) -> Result<(), String> {
    let col = rgb(colour);
    let stroke = ShapeStyle::from(&col).stroke_width(2);
    let (x, y) = c;
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    match shape {
        MarkerShape::Cross => {
            root.draw(&PathElement::new(
                [(x - r, y - r), (x + r, y + r)],
                stroke.stroke_width(3),
            ))
            .map_err(e)?;
            root.draw(&PathElement::new(
                [(x - r, y + r), (x + r, y - r)],
                stroke.stroke_width(3),
            ))
            .map_err(e)
        }
        MarkerShape::Plus => {
            root.draw(&PathElement::new(
                [(x - r, y), (x + r, y)],
                stroke.stroke_width(3),
            ))
            .map_err(e)?;
            root.draw(&PathElement::new(
                [(x, y - r), (x, y + r)],
                stroke.stroke_width(3),
            ))
            .map_err(e)
        }
        MarkerShape::Circle => root
            .draw(&plotters::element::Circle::new((x, y), r, stroke))
            .map_err(e),
        MarkerShape::Square => root
            .draw(&plotters::element::Rectangle::new(
                [(x - r + 1, y - r + 1), (x + r - 1, y + r - 1)],
                stroke,
            ))
            .map_err(e),
        MarkerShape::Triangle => root
            .draw(&Polygon::new(
                vec![(x, y - r - 1), (x + r, y + r - 1), (x - r, y + r - 1)],
                col.filled(),
            ))
            .map_err(e),
        MarkerShape::Diamond => root
            .draw(&Polygon::new(
                vec![(x, y - r - 1), (x + r, y), (x, y + r + 1), (x - r, y)],
                col.filled(),
            ))
            .map_err(e),
    }
}

impl Figure {
    fn ranges(&self) -> Result<(Range, Range), PlotError> {
        let mut xs: Vec<f64> = Vec::new();
        let mut ys: Vec<f64> = Vec::new();
        for l in &self.lines {
            for &(x, y) in &l.points {
                xs.push(x);
                ys.push(y);
            }
        }
        for r in &self.rects {
            xs.extend([r.x.0, r.x.1]);
            ys.extend([r.y.0, r.y.1]);
        }
        for m in &self.markers {
            xs.push(m.point.0);
            ys.push(m.point.1);
        }
        let span = |v: &[f64]| -> Option<(f64, f64)> {
            let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
            let lo = f.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if !lo.is_finite() {
                return None;
            }
            let pad = if hi > lo {
                0.04 * (hi - lo)
            } else {
                lo.abs().max(1.0) * 0.1
            };
            Some((lo - pad, hi + pad))
        };
        let x = match self.x_range {
            Some(r) => r,
            None => span(&xs).ok_or_else(|| PlotError::Empty(self.title.clone()))?,
        };
        let y = match self.y_range {
            Some(r) => r,
            None => span(&ys).ok_or_else(|| PlotError::Empty(self.title.clone()))?,
        };
        Ok((x, y))
    }

    fn error(&self, e: &dyn std::fmt::Display) -> PlotError {
        PlotError::Draw {
            what: self.title.clone(),
            message: e.to_string(),
        }
    }

    /// The legend entries in drawing order: shading, labelled lines, markers.
    fn legend_entries(&self) -> Vec<(String, Glyph)> {
        let mut out: Vec<(String, Glyph)> = self
            .shading_legend
            .iter()
            .map(|(l, c)| (l.clone(), Glyph::Shade(*c)))
            .collect();
        for l in &self.lines {
            if let Some(label) = &l.label {
                out.push((
                    label.clone(),
                    Glyph::Line {
                        colour: l.colour,
                        width: l.width,
                        dashed: l.dashed,
                        markers: l.markers,
                    },
                ));
            }
        }
        for m in self.markers.iter().filter(|m| !m.label.is_empty()) {
            out.push((m.label.clone(), Glyph::Marker(m.colour, m.shape)));
        }
        out
    }

    /// Builds the chart (caption, axes, ticks) on `area`.
    fn chart_on<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        (xr, yr): (Range, Range),
    ) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, PlotError> {
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(|e| self.error(&e))?;
        let dx = tick_decimals(&ticks_of(xr));
        let dy = tick_decimals(&ticks_of(yr));
        let log = self.x_log;
        let fx = move |v: &f64| {
            if log {
                log_tick(*v)
            } else {
                format_tick(*v, dx)
            }
        };
        let fy = move |v: &f64| format_tick(*v, dy);
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_labels(TICKS)
            .y_labels(TICKS)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| self.error(&e))?;
        Ok(chart)
    }

    /// The legend box size in pixels.
    fn legend_size<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        entries: &[(String, Glyph)],
    ) -> Result<(i32, i32), PlotError> {
        let font = ("sans-serif", LEGEND_FONT).into_text_style(area);
        let mut w = 0;
        for (label, _) in entries {
            let (tw, _) = area
                .estimate_text_size(label, &font)
                .map_err(|e| self.error(&e))?;
            w = w.max(tw as i32);
        }
        Ok((
            2 * LEGEND_PAD + LEGEND_GLYPH + 6 + w,
            2 * LEGEND_PAD + LEGEND_ROW * entries.len() as i32,
        ))
    }

    /// How much of the drawn data a legend box covers: the length in pixels of the lines
    /// inside it (a line's width counted as a margin around the box), plus 50 per marker.
    fn covered(&self, frame: &Frame, bx: (f64, f64), by: (f64, f64)) -> f64 {
        let mut score = 0.0;
        for l in &self.lines {
            let m = 2.0 + l.width as f64 + if l.markers { 3.0 } else { 0.0 };
            let (ex, ey) = ((bx.0 - m, bx.1 + m), (by.0 - m, by.1 + m));
            let pts: Vec<Option<(f64, f64)>> = l
                .points
                .iter()
                .map(|&p| (p.0.is_finite() && p.1.is_finite()).then(|| frame.map(p)))
                .collect();
            for w in pts.windows(2) {
                if let (Some(a), Some(b)) = (w[0], w[1]) {
                    score += clipped_length(a, b, ex, ey);
                }
            }
            if pts.len() == 1 {
                if let Some(a) = pts[0] {
                    score += clipped_length(a, a, ex, ey);
                }
            }
        }
        for mk in &self.markers {
            let (x, y) = frame.map(mk.point);
            if x >= bx.0 - 9.0 && x <= bx.1 + 9.0 && y >= by.0 - 9.0 && y <= by.1 + 9.0 {
                score += 50.0;
            }
        }
        score
    }

    /// The plot frame and legend size as laid out on a scratch bitmap of the standard size.
    fn frame(&self) -> Result<(Frame, (i32, i32)), PlotError> {
        register_fonts();
        let ranges = self.ranges()?;
        let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        let chart = self.chart_on(&root, ranges)?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        let size = self.legend_size(&root, &self.legend_entries())?;
        Ok((
            Frame {
                px: (px.start, px.end),
                py: (py.start, py.end),
                xr: ranges.0,
                yr: ranges.1,
            },
            size,
        ))
    }

    /// The top-left pixel of the legend box in `placement` (inside placements only).
    fn corner(frame: &Frame, (w, h): (i32, i32), placement: LegendPlacement) -> (i32, i32) {
        let left = frame.px.0 + LEGEND_INSET;
        let right = frame.px.1 - LEGEND_INSET - w;
        let top = frame.py.0 + LEGEND_INSET;
        let bottom = frame.py.1 - LEGEND_INSET - h;
        match placement {
            LegendPlacement::UpperRight | LegendPlacement::Outside => (right, top),
            LegendPlacement::UpperLeft => (left, top),
            LegendPlacement::LowerRight => (right, bottom),
            LegendPlacement::LowerLeft => (left, bottom),
        }
    }

    /// The figure with every x replaced by log10 x when the x axis is logarithmic (the
    /// drawing works in those coordinates; only the tick labels show the values).
    fn prepared(&self) -> std::borrow::Cow<'_, Figure> {
        if !self.x_log {
            return std::borrow::Cow::Borrowed(self);
        }
        let l = |x: f64| if x > 0.0 { x.log10() } else { f64::NAN };
        let mut f = self.clone();
        f.x_range = f.x_range.map(|(a, b)| (l(a), l(b)));
        for line in &mut f.lines {
            line.points.iter_mut().for_each(|p| p.0 = l(p.0));
        }
        for r in &mut f.rects {
            r.x = (l(r.x.0), l(r.x.1));
        }
        for m in &mut f.markers {
            m.point.0 = l(m.point.0);
        }
        std::borrow::Cow::Owned(f)
    }

    /// Where the legend goes: the first of upper right, upper left, lower right, lower
    /// left whose box covers no line or marker, else outside (right of the plot area).
    pub fn legend_placement(&self) -> Result<LegendPlacement, PlotError> {
        let fig = self.prepared();
        let (frame, size) = fig.frame()?;
        Ok(fig.placement_in(&frame, size))
    }

    fn placement_in(&self, frame: &Frame, size: (i32, i32)) -> LegendPlacement {
        if self.legend_entries().is_empty() {
            return LegendPlacement::UpperRight;
        }
        let mut best = (f64::INFINITY, LegendPlacement::UpperRight);
        for p in [
            LegendPlacement::UpperRight,
            LegendPlacement::UpperLeft,
            LegendPlacement::LowerRight,
            LegendPlacement::LowerLeft,
        ] {
            let (x, y) = Self::corner(frame, size, p);
            let fits = x >= frame.px.0 && y >= frame.py.0;
            let score = if fits {
                self.covered(
                    frame,
                    (x as f64, (x + size.0) as f64),
                    (y as f64, (y + size.1) as f64),
                )
            } else {
                f64::INFINITY
            };
            if score < best.0 {
                best = (score, p);
            }
        }
        if best.0 == 0.0 {
            best.1
        } else {
            LegendPlacement::Outside
        }
    }

    fn draw_legend<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x0, y0): (i32, i32),
        (w, h): (i32, i32),
        entries: &[(String, Glyph)],
    ) -> Result<(), PlotError> {
        let err = |e: &dyn std::fmt::Display| self.error(e);
        root.draw(&plotters::element::Rectangle::new(
            [(x0, y0), (x0 + w, y0 + h)],
            WHITE.mix(0.88).filled(),
        ))
        .map_err(|e| err(&e))?;
        root.draw(&plotters::element::Rectangle::new(
            [(x0, y0), (x0 + w, y0 + h)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| err(&e))?;
        let font = ("sans-serif", LEGEND_FONT).into_text_style(root).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            ),
        );
        for (k, (label, glyph)) in entries.iter().enumerate() {
            let yc = y0 + LEGEND_PAD + LEGEND_ROW * k as i32 + LEGEND_ROW / 2;
            let gx = x0 + LEGEND_PAD;
            match *glyph {
                Glyph::Shade(c) => root
                    .draw(&plotters::element::Rectangle::new(
                        [(gx, yc - 6), (gx + LEGEND_GLYPH - 4, yc + 6)],
                        rgb(c).filled(),
                    ))
                    .map_err(|e| err(&e))?,
                Glyph::Line {
                    colour,
                    width,
                    dashed,
                    markers,
                } => {
                    let style = ShapeStyle::from(&rgb(colour)).stroke_width(width.max(1));
                    if dashed {
                        for s in [0, 8, 16] {
                            root.draw(&PathElement::new(
                                [(gx + s, yc), (gx + (s + 5).min(LEGEND_GLYPH - 2), yc)],
                                style,
                            ))
                            .map_err(|e| err(&e))?;
                        }
                    } else {
                        root.draw(&PathElement::new(
                            [(gx, yc), (gx + LEGEND_GLYPH - 2, yc)],
                            style,
                        ))
                        .map_err(|e| err(&e))?;
                    }
                    if markers {
                        root.draw(&plotters::element::Circle::new(
                            (gx + LEGEND_GLYPH / 2 - 1, yc),
                            3,
                            rgb(colour).filled(),
                        ))
                        .map_err(|e| err(&e))?;
                    }
                }
                Glyph::Marker(c, shape) => {
                    draw_glyph(root, (gx + LEGEND_GLYPH / 2 - 1, yc), shape, c, 5)
                        .map_err(|e| err(&e))?
                }
            }
            root.draw_text(label, &font, (gx + LEGEND_GLYPH + 6, yc))
                .map_err(|e| err(&e))?;
        }
        Ok(())
    }

    /// The image size for `placement` (wider by the legend when it is outside).
    fn image_size(placement: LegendPlacement, legend: (i32, i32)) -> (u32, u32) {
        match placement {
            LegendPlacement::Outside => (SIZE.0 + legend.0 as u32 + 12, SIZE.1),
            _ => SIZE,
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
        frame: &Frame,
        placement: LegendPlacement,
        legend: (i32, i32),
    ) -> Result<(), PlotError> {
        let err = |e: &dyn std::fmt::Display| self.error(e);
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (plot_area, _) = root.split_horizontally(SIZE.0);
        let chart = self.chart_on(&plot_area, (frame.xr, frame.yr))?;
        let mut chart = chart;
        for r in &self.rects {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(r.x.0, r.y.0), (r.x.1, r.y.1)],
                    rgb(r.colour).filled(),
                )))
                .map_err(|e| err(&e))?;
        }
        for line in &self.lines {
            let c = rgb(line.colour);
            let style = ShapeStyle::from(&c).stroke_width(line.width.max(1));
            let pieces: Vec<Vec<(f64, f64)>> = line
                .points
                .split(|p| !(p.0.is_finite() && p.1.is_finite()))
                .filter(|s| !s.is_empty())
                .map(|s| s.to_vec())
                .collect();
            for piece in &pieces {
                if line.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(piece.iter().copied(), 7, 5, style))
                        .map_err(|e| err(&e))?;
                } else {
                    chart
                        .draw_series(LineSeries::new(piece.iter().copied(), style))
                        .map_err(|e| err(&e))?;
                }
                if line.markers {
                    chart
                        .draw_series(piece.iter().map(|&p| Circle::new(p, 3, c.filled())))
                        .map_err(|e| err(&e))?;
                }
            }
        }
        let inside = |(x, y): (f64, f64)| {
            let (lo, hi) = (frame.xr.0.min(frame.xr.1), frame.xr.0.max(frame.xr.1));
            let (ylo, yhi) = (frame.yr.0.min(frame.yr.1), frame.yr.0.max(frame.yr.1));
            (lo..=hi).contains(&x) && (ylo..=yhi).contains(&y)
        };
        for m in &self.markers {
            if !inside(m.point) {
                continue;
            }
            let (x, y) = frame.map(m.point);
            draw_glyph(
                &root,
                (x.round() as i32, y.round() as i32),
                m.shape,
                m.colour,
                7,
            )
            .map_err(|e| err(&e))?;
        }
        let entries = self.legend_entries();
        if !entries.is_empty() {
            let at = match placement {
                LegendPlacement::Outside => (SIZE.0 as i32, frame.py.0),
                p => Self::corner(frame, legend, p),
            };
            self.draw_legend(&root, at, legend, &entries)?;
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }

    /// The layout shared by both backends: frame, legend placement and size, image size.
    fn layout(&self) -> Result<Layout, PlotError> {
        let (frame, legend) = self.frame()?;
        let placement = self.placement_in(&frame, legend);
        Ok((
            frame,
            placement,
            legend,
            Self::image_size(placement, legend),
        ))
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        self.prepared().svg_prepared()
    }

    fn svg_prepared(&self) -> Result<String, PlotError> {
        let (frame, placement, legend, size) = self.layout()?;
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
            self.draw(root, &frame, placement, legend)?;
        }
        Ok(text)
    }

    /// Writes stem.png and stem.svg, each to a temporary file in the same directory that is
    /// then renamed over the target (a reader never sees a half-written figure).
    pub fn write(&self, stem: &Path) -> Result<(), PlotError> {
        self.prepared().write_prepared(stem)
    }

    fn write_prepared(&self, stem: &Path) -> Result<(), PlotError> {
        let io = |e: std::io::Error| PlotError::Draw {
            what: self.title.clone(),
            message: e.to_string(),
        };
        let (frame, placement, legend, size) = self.layout()?;
        let png = stem.with_extension("png");
        // the image encoder picks the format by the extension: keep .png last
        let png_tmp = super::partial_path(&png, "png");
        {
            let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
            self.draw(root, &frame, placement, legend)?;
        }
        std::fs::rename(&png_tmp, &png).map_err(io)?;
        let svg = self.svg_prepared()?;
        super::write_atomic(&stem.with_extension("svg"), svg.as_bytes()).map_err(io)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Figure {
        Figure {
            title: "test figure".into(),
            x_label: "rotary speed [rpm]".into(),
            y_label: "WOB [kN]".into(),
            rects: vec![Rect {
                x: (0.0, 1.0),
                y: (0.0, 2.0),
                colour: (200, 230, 200),
            }],
            shading_legend: vec![("stable".into(), (200, 230, 200))],
            lines: vec![Line {
                label: Some("curve".into()),
                points: vec![
                    (0.0, 0.0),
                    (0.5, 1.0),
                    (f64::NAN, f64::NAN),
                    (0.7, 1.5),
                    (1.0, 2.0),
                ],
                colour: PALETTE[0],
                width: 2,
                markers: true,
                ..Default::default()
            }],
            markers: vec![Marker {
                label: "operating point".into(),
                point: (0.4, 0.4),
                colour: (0, 0, 0),
                ..Default::default()
            }],
            ..Default::default()
        }
    }

    #[test]
    fn svg_has_the_labels_and_the_curve() {
        let svg = sample().to_svg().unwrap();
        assert!(svg.starts_with("<svg"));
        for needle in [
            "rotary speed [rpm]",
            "WOB [kN]",
            "test figure",
            "curve",
            "stable",
            "operating point",
        ] {
            assert!(svg.contains(needle), "svg lacks {needle}");
        }
        // the NaN splits the curve into two polylines
        assert!(svg.matches("<polyline").count() >= 2);
    }

    #[test]
    fn png_is_written_and_not_blank() {
        let dir = std::env::temp_dir().join(format!("drillstab-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stem = dir.join("fig");
        sample().write(&stem).unwrap();
        let bytes = std::fs::read(stem.with_extension("png")).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(bytes.len() > 5_000, "{} bytes", bytes.len());
        assert!(stem.with_extension("svg").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn empty_figure_is_an_error_not_a_panic() {
        let f = Figure {
            title: "empty".into(),
            ..Default::default()
        };
        assert!(matches!(f.to_svg(), Err(PlotError::Empty(_))));
    }

    fn line(points: Vec<(f64, f64)>) -> Line {
        Line {
            label: Some("data".into()),
            points,
            colour: PALETTE[0],
            width: 2,
            ..Default::default()
        }
    }

    /// Data in the upper right: the legend goes to another corner, and that corner's box
    /// covers none of it.
    #[test]
    fn legend_avoids_data_in_the_upper_right() {
        // a curve rising steeply at the right end, flat along the bottom before
        let mut pts: Vec<(f64, f64)> = (0..=50).map(|k| (k as f64 / 50.0 * 0.7, 0.0)).collect();
        pts.extend((0..=50).map(|k| {
            let t = k as f64 / 50.0;
            (0.7 + 0.3 * t, t)
        }));
        let fig = Figure {
            title: "upper right".into(),
            lines: vec![line(pts)],
            x_range: Some((0.0, 1.0)),
            y_range: Some((0.0, 1.0)),
            ..Default::default()
        };
        let p = fig.legend_placement().unwrap();
        assert_eq!(p, LegendPlacement::UpperLeft);
        let (frame, size) = fig.frame().unwrap();
        let (x, y) = Figure::corner(&frame, size, LegendPlacement::UpperRight);
        let covered = fig.covered(
            &frame,
            (x as f64, (x + size.0) as f64),
            (y as f64, (y + size.1) as f64),
        );
        assert!(covered > 0.0, "the upper right box should cover the curve");
    }

    /// Data in every corner: the legend goes outside and the image is widened.
    #[test]
    fn legend_goes_outside_when_every_corner_is_covered() {
        // the diagonals cross every corner
        let fig = Figure {
            title: "full".into(),
            lines: vec![
                line(vec![(0.0, 0.0), (1.0, 1.0)]),
                Line {
                    label: None,
                    ..line(vec![(0.0, 1.0), (1.0, 0.0)])
                },
            ],
            x_range: Some((0.0, 1.0)),
            y_range: Some((0.0, 1.0)),
            ..Default::default()
        };
        assert_eq!(fig.legend_placement().unwrap(), LegendPlacement::Outside);
        let svg = fig.to_svg().unwrap();
        assert!(!svg.contains("width=\"900\""), "the image is widened");
        assert!(svg.contains("\ndata\n"));
    }

    #[test]
    fn ticks_have_no_spurious_decimals() {
        assert_eq!(tick_decimals(&[0.0, 50.0, 100.0, 300.0]), 0);
        assert_eq!(tick_decimals(&[0.0, 2.5, 5.0, 7.5]), 1);
        assert_eq!(tick_decimals(&[0.1, 0.2, 0.30000000000000004]), 1);
        assert_eq!(tick_decimals(&[0.25, 0.5, 0.75]), 2);
        assert_eq!(format_tick(50.0, 0), "50");
        assert_eq!(format_tick(2.5, 1), "2.5");
        assert_eq!(format_tick(-0.0001, 1), "0.0");
        assert_eq!(format_tick(-1e-17, 0), "0");
        // what plotters puts on the axes
        let t = ticks_of((0.0, 300.0));
        assert_eq!(tick_decimals(&t), 0, "{t:?}");
        let svg = Figure {
            title: "ticks".into(),
            lines: vec![line(vec![(10.0, 0.0), (300.0, 250.0)])],
            x_range: Some((0.0, 300.0)),
            y_range: Some((0.0, 250.0)),
            ..Default::default()
        }
        .to_svg()
        .unwrap();
        let labels: Vec<&str> = svg.lines().collect();
        assert!(
            labels.contains(&"50") && labels.contains(&"100"),
            "integer ticks: {t:?}"
        );
        assert!(!labels.contains(&"50.0") && !labels.contains(&"100.0"));
    }

    #[test]
    fn dashed_lines_and_marker_shapes_are_drawn() {
        let mut fig = sample();
        fig.lines[0].dashed = true;
        fig.markers = MarkerShape::ALL
            .iter()
            .enumerate()
            .map(|(k, &shape)| Marker {
                label: format!("m{k}"),
                point: (0.1 * k as f64, 0.5),
                colour: PALETTE[k],
                shape,
            })
            .collect();
        let svg = fig.to_svg().unwrap();
        for k in 0..MarkerShape::ALL.len() {
            assert!(svg.contains(&format!("\nm{k}\n")));
        }
        assert!(svg.contains("<polygon"), "triangle and diamond");
    }
}
