//! Line charts: curves of (x, y) points with optional error bars, dashed reference lines and
//! vertical markers.

use super::{
    AXIS_FONT, Area, Draw, PALETTE, Series, TICK_FONT, draw_err, draw_legend, padded_range, title_font, write_png_svg,
};
use plotters::chart::SeriesLabelPosition;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A solid line with a marker at every point (measured data).
    LineMarkers,
    /// A solid line only.
    Line,
    /// A dashed line only (a reference such as plug flow).
    Dashed,
}

/// One named curve.
#[derive(Clone, Debug)]
pub struct Curve {
    pub name: String,
    /// (x, y) points; non-finite ones are left out.
    pub points: Vec<(f64, f64)>,
    /// Half-heights of the error bars (units of y), one per point, or empty for none; a
    /// non-finite or non-positive entry draws no bar.
    pub errors: Vec<f64>,
    pub style: Style,
    /// Colour; `None` takes the next palette colour.
    pub colour: Option<RGBColor>,
}

impl Curve {
    /// A solid line with markers, no error bars, palette colour.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self { name: name.into(), points, errors: Vec::new(), style: Style::LineMarkers, colour: None }
    }

    /// The same curve with error bars of half-height `errors` (one per point).
    pub fn with_errors(mut self, errors: Vec<f64>) -> Self {
        self.errors = errors;
        self
    }

    /// The same curve drawn in `style`.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// The same curve in `colour`.
    pub fn coloured(mut self, colour: RGBColor) -> Self {
        self.colour = Some(colour);
        self
    }

    /// The finite points with their error half-heights (0 where none).
    fn finite(&self) -> Vec<((f64, f64), f64)> {
        self.points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.0.is_finite() && p.1.is_finite())
            .map(|(k, p)| (*p, self.errors.get(k).copied().filter(|e| e.is_finite() && *e > 0.0).unwrap_or(0.0)))
            .collect()
    }
}

/// A line chart of curves.
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    /// Axis ranges; `None`: fitted to the data (and the markers), padded.
    pub x_range: Option<Range<f64>>,
    pub y_range: Option<Range<f64>>,
    /// Widen a fitted y range to include 0.
    pub y_from_zero: bool,
    /// Vertical marker lines: (x, text).
    pub markers: Vec<(f64, String)>,
    /// Where the legend goes (drawn when there is more than one curve).
    pub legend: SeriesLabelPosition,
}

impl LinePlot {
    /// An empty chart with these texts, fitted ranges (y from zero), legend upper right.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            curves: Vec::new(),
            x_range: None,
            y_range: None,
            y_from_zero: true,
            markers: Vec::new(),
            legend: SeriesLabelPosition::UpperRight,
        }
    }

    fn ranges(&self) -> (Range<f64>, Range<f64>) {
        let points: Vec<((f64, f64), f64)> = self.curves.iter().flat_map(Curve::finite).collect();
        let x = self.x_range.clone().unwrap_or_else(|| {
            padded_range(points.iter().map(|p| p.0.0).chain(self.markers.iter().map(|m| m.0)), false)
        });
        let y = self
            .y_range
            .clone()
            .unwrap_or_else(|| padded_range(points.iter().flat_map(|((_, y), e)| [y - e, y + e]), self.y_from_zero));
        (x, y)
    }
}

impl Draw for LinePlot {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), String> {
        root.fill(&WHITE).map_err(draw_err)?;
        let (x_range, y_range) = self.ranges();
        let cap = 0.006 * (x_range.end - x_range.start);
        let (y_lo, y_hi) = (y_range.start, y_range.end);
        let mut c = ChartBuilder::on(root)
            .caption(&self.title, title_font())
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(85)
            .build_cartesian_2d(x_range, y_range)
            .map_err(draw_err)?;
        c.configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(TICK_FONT)
            .axis_desc_style(AXIS_FONT)
            .draw()
            .map_err(draw_err)?;
        let mut palette = PALETTE.iter().cycle();
        for curve in &self.curves {
            let colour = curve.colour.unwrap_or_else(|| *palette.next().expect("cycle"));
            let points = curve.finite();
            let line: Vec<(f64, f64)> = points.iter().map(|p| p.0).collect();
            let stroke = colour.stroke_width(2);
            let drawn = match curve.style {
                Style::LineMarkers | Style::Line => c.draw_series(LineSeries::new(line.clone(), stroke)),
                Style::Dashed => c.draw_series(DashedLineSeries::new(line.clone(), 10, 6, stroke)),
            }
            .map_err(draw_err)?;
            drawn
                .label(curve.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2)));
            if curve.style == Style::LineMarkers {
                c.draw_series(line.iter().map(|p| Circle::new(*p, 4, colour.filled()))).map_err(draw_err)?;
            }
            let bars = points.iter().filter(|p| p.1 > 0.0).flat_map(|&((x, y), e)| {
                [
                    PathElement::new(vec![(x, y - e), (x, y + e)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - cap, y - e), (x + cap, y - e)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - cap, y + e), (x + cap, y + e)], colour.stroke_width(1)),
                ]
            });
            c.draw_series(bars).map_err(draw_err)?;
        }
        for (x, text) in &self.markers {
            let grey = RGBColor(90, 90, 90);
            c.draw_series(DashedLineSeries::new(vec![(*x, y_lo), (*x, y_hi)], 6, 4, grey.stroke_width(2)))
                .map_err(draw_err)?;
            let at = c.backend_coord(&(*x, y_hi));
            root.draw(&Text::new(text.clone(), (at.0 + 6, at.1 + 6), TICK_FONT.into_font().color(&grey)))
                .map_err(draw_err)?;
        }
        if self.curves.len() > 1 {
            draw_legend(&mut c, self.legend.clone())?;
        }
        Ok(())
    }
}

/// A simple chart: title, axis labels and its series (lines with markers).
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series],
}

/// Writes the chart as a PNG and an SVG (each atomically).
pub fn write_chart(chart: &Chart, png: &Path, svg: &Path) -> Result<(), String> {
    let mut plot = LinePlot::new(chart.title, chart.x_label, chart.y_label);
    plot.legend = SeriesLabelPosition::UpperLeft;
    plot.curves = chart.series.iter().map(|s| Curve::new(s.name.clone(), s.points.clone())).collect();
    write_png_svg(&plot, png, svg)
}
