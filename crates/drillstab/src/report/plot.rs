//! Figures as PNG and SVG: shaded regions, lines and markers on linear axes, with a legend.
//! One drawing routine serves both backends; the fonts are embedded (DejaVu Sans), so no
//! system font library is needed.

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

/// A polyline; NaN coordinates break it into pieces.
#[derive(Debug, Clone)]
pub struct Line {
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub colour: Colour,
    pub width: u32,
    /// Draw a marker at every point.
    pub markers: bool,
}

/// A shaded rectangle [x0, x1] × [y0, y1].
#[derive(Debug, Clone, Copy)]
pub struct Rect {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub colour: Colour,
}

/// A single labelled point.
#[derive(Debug, Clone)]
pub struct Marker {
    pub label: String,
    pub point: (f64, f64),
    pub colour: Colour,
}

/// A figure on linear axes.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Axis ranges; `None`: from the data.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub rects: Vec<Rect>,
    /// Legend entries for the shading.
    pub shading_legend: Vec<(String, Colour)>,
    pub lines: Vec<Line>,
    pub markers: Vec<Marker>,
}

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot draw {what}: {message}")]
    Draw { what: String, message: String },
    #[error("figure '{0}' has no finite data to set its axes")]
    Empty(String),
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

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let err = |e: &dyn std::fmt::Display| PlotError::Draw {
            what: self.title.clone(),
            message: e.to_string(),
        };
        let (xr, yr) = self.ranges()?;
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| err(&e))?;
        for r in &self.rects {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(r.x.0, r.y.0), (r.x.1, r.y.1)],
                    rgb(r.colour).filled(),
                )))
                .map_err(|e| err(&e))?;
        }
        for (label, colour) in &self.shading_legend {
            let c = rgb(*colour);
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(|e| err(&e))?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], c.filled()));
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
            for (k, piece) in pieces.iter().enumerate() {
                let series = chart
                    .draw_series(LineSeries::new(piece.iter().copied(), style))
                    .map_err(|e| err(&e))?;
                if k == 0 {
                    if let Some(label) = &line.label {
                        series
                            .label(label)
                            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], style));
                    }
                }
                if line.markers {
                    chart
                        .draw_series(piece.iter().map(|&p| Circle::new(p, 3, c.filled())))
                        .map_err(|e| err(&e))?;
                }
            }
        }
        for m in &self.markers {
            let c = rgb(m.colour);
            chart
                .draw_series(std::iter::once(Cross::new(m.point, 7, c.stroke_width(3))))
                .map_err(|e| err(&e))?
                .label(&m.label)
                .legend(move |(x, y)| Cross::new((x + 8, y), 5, c.stroke_width(2)));
        }
        let has_legend = !self.shading_legend.is_empty()
            || !self.markers.is_empty()
            || self.lines.iter().any(|l| l.label.is_some());
        if has_legend {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        register_fonts();
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (900, 600)).into_drawing_area();
            self.draw(root)?;
        }
        Ok(text)
    }

    /// Writes `<stem>.png` and `<stem>.svg`.
    /// Writes stem.png and stem.svg, each to a temporary file in the same directory that is
    /// then renamed over the target (a reader never sees a half-written figure).
    pub fn write(&self, stem: &Path) -> Result<(), PlotError> {
        register_fonts();
        let io = |e: std::io::Error| PlotError::Draw {
            what: self.title.clone(),
            message: e.to_string(),
        };
        let png = stem.with_extension("png");
        // the image encoder picks the format by the extension: keep .png last
        let png_tmp = super::partial_path(&png, "png");
        {
            let root = BitMapBackend::new(&png_tmp, (900, 600)).into_drawing_area();
            self.draw(root)?;
        }
        std::fs::rename(&png_tmp, &png).map_err(io)?;
        let svg = self.to_svg()?;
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
            }],
            markers: vec![Marker {
                label: "operating point".into(),
                point: (0.4, 0.4),
                colour: (0, 0, 0),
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
}
