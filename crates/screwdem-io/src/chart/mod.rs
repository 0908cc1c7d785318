//! Line charts (PNG and SVG) of y against x, one line per series, drawn with `plotters` and the
//! embedded font.

use crate::output::write_atomic;
use crate::render::{FONT_FAMILY, Image, ensure_font, png_bytes};
use plotters::prelude::*;
use std::path::Path;

/// One named line of (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A chart: title, axis labels and its series.
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series],
}

const SIZE: (u32, u32) = (900, 600);
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, chart: &Chart) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let points: Vec<(f64, f64)> = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let range = |f: fn(&(f64, f64)) -> f64, from_zero: bool| {
        let lo = points.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() { (if from_zero { lo.min(0.0) } else { lo }, hi) } else { (0.0, 1.0) };
        let pad = if hi > lo { 0.08 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
        (lo - if from_zero && lo == 0.0 { 0.0 } else { pad })..(hi + pad)
    };
    let mut c = ChartBuilder::on(&root)
        .caption(chart.title, (FONT_FAMILY, 26))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(range(|p| p.0, false), range(|p| p.1, true))
        .map_err(e)?;
    c.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .label_style((FONT_FAMILY, 16))
        .axis_desc_style((FONT_FAMILY, 18))
        .draw()
        .map_err(e)?;
    for (k, s) in chart.series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        c.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(e)?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        c.draw_series(pts.into_iter().map(|p| Circle::new(p, 5, colour.filled()))).map_err(e)?;
    }
    if chart.series.len() > 1 {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font((FONT_FAMILY, 16))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// Writes the chart as a PNG and an SVG (each atomically).
pub fn write_chart(chart: &Chart, png: &Path, svg: &Path) -> Result<(), String> {
    ensure_font().map_err(|e| e.to_string())?;
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw(BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area(), chart)?;
    let bytes = png_bytes(&Image { width: SIZE.0, height: SIZE.1, rgb }).map_err(|e| e.to_string())?;
    write_atomic(png, &bytes).map_err(|e| e.to_string())?;
    let mut text = String::new();
    draw(SVGBackend::with_string(&mut text, SIZE).into_drawing_area(), chart)?;
    write_atomic(svg, text.as_bytes()).map_err(|e| e.to_string())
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
}
