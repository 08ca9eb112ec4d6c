//! PNG line plots (plotters, with a bundled DejaVu Sans font so no system font is needed).

use anyhow::{Result, anyhow};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A line through the points.
    Line,
    /// Circles at the points (measurements, reference data).
    Markers,
    /// Crosses at the points.
    Crosses,
}

/// One data series of a plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// Index into the colour cycle; `None` takes the series' position in the plot.
    pub color: Option<usize>,
}

impl Series {
    /// A series coloured by its position in the plot.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            color: None,
        }
    }

    /// The same series with colour `k` of the cycle.
    pub fn color(mut self, k: usize) -> Self {
        self.color = Some(k);
        self
    }
}

/// A plot with axis labels (units included by the caller).
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
}

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

impl Plot {
    /// Renders the plot to a PNG of 900×600 pixels, the axes spanning all the data.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !(x0.is_finite() && y0.is_finite()) {
            return Err(anyhow!("plot `{}` has no finite data", self.title));
        }
        let pad = |a: f64, b: f64| {
            let d = if b > a {
                0.05 * (b - a)
            } else {
                0.5 * a.abs().max(1.0)
            };
            (a - d, b + d)
        };
        self.write_png_within(path, pad(x0, x1), pad(y0, y1))
    }

    /// Renders the plot to a PNG of 900×600 pixels over the axis ranges `(x0, x1)` and
    /// `(y0, y1)`: points outside the x range are left out, and y values outside the y range
    /// are drawn at its edge (a spike shows as a flat top), so that a zoomed view of a
    /// series with a tall spike stays readable.
    pub fn write_png_within(
        &self,
        path: &Path,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
    ) -> Result<()> {
        register_font();
        // The bitmap encoder picks the format from the extension, so the temporary name ends in .png.
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("plot");
        let tmp = path.with_file_name(format!("{stem}.tmp.png"));
        {
            let root = BitMapBackend::new(&tmp, (900, 600)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
            let mut chart = ChartBuilder::on(&root)
                .caption(&self.title, ("sans-serif", 22))
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| anyhow!("{e}"))?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .x_label_formatter(&|v| tick_label(*v, x1 - x0))
                .y_label_formatter(&|v| tick_label(*v, y1 - y0))
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
            for (k, s) in self.series.iter().enumerate() {
                let color = COLORS[s.color.unwrap_or(k) % COLORS.len()];
                let data = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite() && (x0..=x1).contains(&p.0))
                    .map(|(x, y)| (x, y.clamp(y0, y1)));
                let ann = match s.style {
                    Style::Line => chart
                        .draw_series(LineSeries::new(data, color.stroke_width(2)))
                        .map_err(|e| anyhow!("{e}"))?,
                    Style::Markers => chart
                        .draw_series(data.map(|p| Circle::new(p, 4, color.stroke_width(2))))
                        .map_err(|e| anyhow!("{e}"))?,
                    Style::Crosses => chart
                        .draw_series(data.map(|p| Cross::new(p, 5, color.stroke_width(2))))
                        .map_err(|e| anyhow!("{e}"))?,
                };
                ann.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
            root.present().map_err(|e| anyhow!("{e}"))?;
        }
        std::fs::rename(&tmp, path)?;
        Ok(())
    }
}

/// A tick label readable for any axis span: scientific notation for very small or very
/// large spans, otherwise as many decimals as the span needs.
fn tick_label(v: f64, span: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&span.abs()) {
        return format!("{v:.2e}");
    }
    let decimals = (2.0 - span.abs().log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// A colour map from blue (low) through green to red (high), for `t` in [0, 1].
fn colour_map(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let (r, g, b) = if t < 0.5 {
        let s = t / 0.5;
        (0.0, s, 1.0 - s)
    } else {
        let s = (t - 0.5) / 0.5;
        (s, 1.0 - s, 0.0)
    };
    RGBColor((255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8)
}

/// A scatter picture of particles coloured by a field (e.g. pressure), with the colour
/// range in the title, and `overlay` points (a body's wall particles; may be empty) drawn
/// in black on top. `extent` is the (x0, x1, z0, z1) window (m), `spacing` the particle
/// spacing (m) that sets the dot size.
#[allow(clippy::too_many_arguments)]
pub fn particle_field_png(
    path: &Path,
    spacing: f64,
    title: &str,
    field_label: &str,
    points: &[(f64, f64)],
    values: &[f64],
    overlay: &[(f64, f64)],
    extent: (f64, f64, f64, f64),
) -> Result<()> {
    register_font();
    let (x0, x1, z0, z1) = extent;
    // Colour range from the 1st to the 99th percentile, so a few outliers do not wash out
    // the field; values beyond it take the end colours.
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if sorted.is_empty() {
        return Err(anyhow!("no finite values to draw in `{title}`"));
    }
    sorted.sort_unstable_by(f64::total_cmp);
    let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
    let (vmin, vmax) = (at(0.01), at(0.99));
    let span = if vmax > vmin { vmax - vmin } else { 1.0 };
    let width = 1000u32;
    let aspect = ((z1 - z0) / (x1 - x0)).clamp(0.2, 3.0);
    let height = ((width as f64 - 100.0) * aspect) as u32 + 120;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("field");
    let tmp = path.with_file_name(format!("{stem}.tmp.png"));
    {
        let root = BitMapBackend::new(&tmp, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let caption =
            format!("{title}   {field_label}: {vmin:.4e} (blue) … {vmax:.4e} (red), 1–99 %");
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, z0..z1)
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("z (m)")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        // Dots the size of a particle's lattice cell, at least one pixel.
        let px_per_m = (width as f64 - 100.0) / (x1 - x0);
        let dot = (0.5 * spacing * px_per_m).round().max(1.0) as i32;
        chart
            .draw_series(
                points
                    .iter()
                    .zip(values)
                    .map(|(&p, &v)| Circle::new(p, dot, colour_map((v - vmin) / span).filled())),
            )
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .draw_series(
                overlay
                    .iter()
                    .map(|&p| Circle::new(p, dot.max(2), BLACK.filled())),
            )
            .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}
