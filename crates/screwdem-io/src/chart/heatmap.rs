//! Heat maps: a filled grid of cells coloured by value, with a colour bar.

use super::{AXIS_FONT, Area, Draw, TICK_FONT, draw_err, title_font};
use crate::render::FONT_FAMILY;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A grid of values at cell centres `x[i]`, `y[j]` (each ascending), `values[i][j]`
/// (x-major); `None` cells (no samples) are drawn grey.
pub struct HeatMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Colour-bar label (quantity and unit).
    pub value_label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub values: Vec<Vec<Option<f64>>>,
}

/// Colour of empty cells.
const EMPTY: RGBColor = RGBColor(215, 215, 215);
/// Picture size (pixels).
const HEAT_SIZE: (u32, u32) = (960, 650);

/// A sequential colour map (dark blue → green → yellow) at t ∈ [0, 1].
pub fn colour_map(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let s = t * (STOPS.len() - 1) as f64;
    let k = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges around ascending centres: midpoints inside, half a spacing beyond the ends
/// (±0.5 around a single centre); edges within rounding of zero are exactly zero.
pub(crate) fn edges(centres: &[f64]) -> Vec<f64> {
    let span = centres.last().zip(centres.first()).map_or(1.0, |(a, b)| (a - b).abs().max(1.0));
    let mut e = raw_edges(centres);
    for v in &mut e {
        if v.abs() < 1e-12 * span {
            *v = 0.0;
        }
    }
    e
}

fn raw_edges(centres: &[f64]) -> Vec<f64> {
    match centres {
        [] => Vec::new(),
        [c] => vec![c - 0.5, c + 0.5],
        _ => {
            let n = centres.len();
            let mut e = vec![centres[0] - 0.5 * (centres[1] - centres[0])];
            e.extend(centres.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(centres[n - 1] + 0.5 * (centres[n - 1] - centres[n - 2]));
            e
        }
    }
}

impl HeatMap {
    /// The value range (min, max) of the filled cells; widened when flat.
    fn value_range(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in self.values.iter().flatten().flatten().filter(|v| v.is_finite()) {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi - lo < 1e-9 * lo.abs().max(1.0) {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        }
    }
}

impl Draw for HeatMap {
    fn size(&self) -> (u32, u32) {
        HEAT_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), String> {
        root.fill(&WHITE).map_err(draw_err)?;
        let inner = root.titled(&self.title, title_font()).map_err(draw_err)?;
        let (main, bar) = inner.split_horizontally(HEAT_SIZE.0 - 210);
        let (xe, ye) = (edges(&self.x), edges(&self.y));
        let (Some(x0), Some(x1), Some(y0), Some(y1)) = (xe.first(), xe.last(), ye.first(), ye.last()) else {
            return Err("a heat map needs at least one cell".into());
        };
        let (lo, hi) = self.value_range();
        let mut c = ChartBuilder::on(&main)
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(75)
            .build_cartesian_2d(*x0..*x1, *y0..*y1)
            .map_err(draw_err)?;
        c.configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(TICK_FONT)
            .axis_desc_style(AXIS_FONT)
            .draw()
            .map_err(draw_err)?;
        let mut cells = Vec::new();
        for (i, column) in self.values.iter().enumerate().take(self.x.len()) {
            for (j, v) in column.iter().enumerate().take(self.y.len()) {
                let colour = v.filter(|v| v.is_finite()).map_or(EMPTY, |v| colour_map((v - lo) / (hi - lo)));
                cells.push(Rectangle::new([(xe[i], ye[j]), (xe[i + 1], ye[j + 1])], colour.filled()));
            }
        }
        c.draw_series(cells).map_err(draw_err)?;
        // Cell labels with enough decimals to tell cells apart over the value range.
        let decimals = if hi - lo < 1.0 { 2 } else { 1 };
        if self.x.len() * self.y.len() <= 100 {
            let labels = self.values.iter().enumerate().take(self.x.len()).flat_map(|(i, column)| {
                column.iter().enumerate().take(self.y.len()).filter_map(move |(j, v)| {
                    let v = v.filter(|v| v.is_finite())?;
                    let light = (v - lo) / (hi - lo) < 0.6;
                    let style = (FONT_FAMILY, 14)
                        .into_font()
                        .color(if light { &WHITE } else { &BLACK })
                        .pos(Pos::new(HPos::Center, VPos::Center));
                    Some(Text::new(format!("{v:.decimals$}"), (self.x[i], self.y[j]), style))
                })
            });
            c.draw_series(labels).map_err(draw_err)?;
        }
        let mut b = ChartBuilder::on(&bar)
            .margin_top(20)
            .margin_bottom(75)
            .margin_left(10)
            .margin_right(30)
            .right_y_label_area_size(110)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(draw_err)?;
        b.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.value_label.as_str())
            .label_style((FONT_FAMILY, 15))
            .axis_desc_style((FONT_FAMILY, 17))
            .draw()
            .map_err(draw_err)?;
        let steps = 100;
        let strip = (0..steps).map(|k| {
            let (a, z) = (lo + (hi - lo) * k as f64 / steps as f64, lo + (hi - lo) * (k + 1) as f64 / steps as f64);
            Rectangle::new([(0.0, a), (1.0, z)], colour_map((k as f64 + 0.5) / steps as f64).filled())
        });
        b.draw_series(strip).map_err(draw_err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Edges of evenly spaced centres are the bin boundaries; the colour map spans its stops.
    #[test]
    fn edges_and_colours() {
        let e = edges(&[0.125, 0.375, 0.625, 0.875]);
        assert_eq!(e, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(edges(&[2.0]), vec![1.5, 2.5]);
        assert_eq!(colour_map(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour_map(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour_map(f64::NAN), colour_map(0.0));
    }
}
