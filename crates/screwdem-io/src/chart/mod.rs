//! Charts (PNG and SVG) drawn with `plotters` and the embedded font: line charts with error bars
//! and reference lines ([`LinePlot`], and the simple [`Chart`] of [`Series`]), grouped bars
//! ([`BarChart`]), heat maps with a colour bar ([`HeatMap`]) and arrow maps ([`Quiver`]).
//!
//! Every kind implements [`Draw`] (it draws itself on a drawing area of any backend) and is
//! written by [`write_png_svg`]: the same drawing once on a bitmap (encoded as PNG) and once as
//! SVG, each file written atomically.

mod bars;
mod heatmap;
mod line;
mod quiver;

pub use bars::{BarChart, BarGroup};
pub use heatmap::HeatMap;
pub use line::{Chart, Curve, LinePlot, Style, write_chart};
pub use plotters::chart::SeriesLabelPosition;
pub use quiver::{Arrow, Quiver};

use crate::output::write_atomic;
use crate::render::{FONT_FAMILY, Image, ensure_font, png_bytes};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

/// One named line of (x, y) points, for the simple [`Chart`].
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Default picture size (pixels).
pub const SIZE: (u32, u32) = (900, 600);

/// Line and bar colours, in order.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// A drawing area of any backend.
pub type Area<DB> = DrawingArea<DB, Shift>;

/// A chart that draws itself on a drawing area.
pub trait Draw {
    /// Picture size in pixels.
    fn size(&self) -> (u32, u32) {
        SIZE
    }

    /// Draws the whole picture (background included) on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), String>;
}

/// A drawing error as text.
pub(crate) fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Tick-label font of every chart.
pub(crate) const TICK_FONT: (&str, u32) = (FONT_FAMILY, 16);

/// Axis-title font of every chart.
pub(crate) const AXIS_FONT: (&str, u32) = (FONT_FAMILY, 18);

/// Draws the legend of the chart's labelled series at `position`: a white box with a black
/// border, in the tick-label font.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    c: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    c.configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(TICK_FONT)
        .draw()
        .map_err(draw_err)
}

/// Caption font of every chart.
pub(crate) fn title_font() -> (&'static str, u32) {
    (FONT_FAMILY, 24)
}

/// The range [lo, hi] of `values` (finite ones), padded by 8 % on each side; with
/// `include_zero` it is widened to include 0 (and not padded below a lower bound of 0). Empty
/// input gives 0..1.
pub(crate) fn padded_range(values: impl Iterator<Item = f64>, include_zero: bool) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let pad = if hi > lo { 0.08 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    let below = if include_zero && lo == 0.0 { 0.0 } else { pad };
    (lo - below)..(hi + pad)
}

/// Writes `chart` as a PNG and as an SVG (each atomically).
pub fn write_png_svg(chart: &impl Draw, png: &Path, svg: &Path) -> Result<(), String> {
    ensure_font().map_err(|e| e.to_string())?;
    let (w, h) = chart.size();
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        chart.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let bytes = png_bytes(&Image { width: w, height: h, rgb }).map_err(|e| e.to_string())?;
    write_atomic(png, &bytes).map_err(|e| format!("cannot write {}: {e}", png.display()))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        chart.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    write_atomic(svg, text.as_bytes()).map_err(|e| format!("cannot write {}: {e}", svg.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-series chart writes a PNG (by its signature and size) and a well-formed SVG.
    #[test]
    fn writes_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("screwdem-chart-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let series = [
            Series { name: "open".into(), points: vec![(50.0, 40.0), (100.0, 80.0)] },
            Series { name: "restricted".into(), points: vec![(50.0, 30.0), (100.0, 55.0)] },
        ];
        let chart = Chart { title: "throughput", x_label: "screw speed (rpm)", y_label: "kg/h", series: &series };
        let (png, svg) = (dir.join("c.png"), dir.join("c.svg"));
        write_chart(&chart, &png, &svg).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), SIZE.0);
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>") && text.contains("restricted"));
        std::fs::remove_dir_all(dir).unwrap();
    }

    /// Padding: a zero-based range is not padded below 0; a single value gets a unit-wide range.
    #[test]
    fn ranges() {
        let r = padded_range([0.0, 10.0].into_iter(), true);
        assert_eq!(r.start, 0.0);
        assert!((r.end - 10.8).abs() < 1e-12);
        let r = padded_range([2.0, f64::NAN].into_iter(), false);
        assert!(r.start < 2.0 && r.end > 2.0);
        assert_eq!(padded_range(std::iter::empty(), false), 0.0..1.0);
    }
}
