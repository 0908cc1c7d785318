//! Arrow (quiver) maps of a planar velocity field, with equal scales on both axes so that the
//! arrows point the way the pellets move.

use super::{AXIS_FONT, Area, Draw, TICK_FONT, draw_err, padded_range, title_font};
use plotters::coord::ReverseCoordTranslate;
use plotters::prelude::*;

/// One arrow: its tail at `at` (axis units) and a velocity `v` (speed units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    pub at: (f64, f64),
    pub v: (f64, f64),
}

/// Arrows on a plane; upward-moving arrows (v.1 > 0) red, the others blue.
pub struct Quiver {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Unit of the velocities, for the reference arrow (e.g. "m/s").
    pub speed_unit: String,
    pub arrows: Vec<Arrow>,
}

const UP: RGBColor = RGBColor(200, 40, 40);
const DOWN: RGBColor = RGBColor(30, 90, 180);
const QUIVER_SIZE: (u32, u32) = (900, 750);
const MARGIN: u32 = 20;
const X_LABELS: u32 = 55;
const Y_LABELS: u32 = 85;

/// 1, 2 or 5 × 10ᵏ nearest below `v` (> 0).
fn nice_below(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|m| m * p).find(|x| *x <= v).unwrap_or(p)
}

/// The smallest positive spacing between distinct values (the grid step), if any.
fn grid_step(mut values: Vec<f64>) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    values.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 1e-12).min_by(f64::total_cmp)
}

impl Quiver {
    /// Axis ranges with equal scales in a plotting area of `w` × `h` pixels.
    fn ranges(&self, w: f64, h: f64) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
        let x = padded_range(self.arrows.iter().map(|a| a.at.0), false);
        let y = padded_range(self.arrows.iter().map(|a| a.at.1), false);
        let (sx, sy) = (w / (x.end - x.start), h / (y.end - y.start));
        let s = sx.min(sy);
        let widen = |r: std::ops::Range<f64>, pixels: f64| {
            let (c, half) = (0.5 * (r.start + r.end), 0.5 * pixels / s);
            (c - half)..(c + half)
        };
        (widen(x, w), widen(y, h))
    }
}

impl Draw for Quiver {
    fn size(&self) -> (u32, u32) {
        QUIVER_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), String> {
        root.fill(&WHITE).map_err(draw_err)?;
        let inner = root.titled(&self.title, title_font()).map_err(draw_err)?;
        let (w, h) = inner.dim_in_pixel();
        let (pw, ph) = ((w - 2 * MARGIN - Y_LABELS) as f64, (h - 2 * MARGIN - X_LABELS) as f64);
        let (x_range, y_range) = self.ranges(pw, ph);
        let mut c = ChartBuilder::on(&inner)
            .margin(MARGIN)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(x_range, y_range)
            .map_err(draw_err)?;
        c.configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(TICK_FONT)
            .axis_desc_style(AXIS_FONT)
            .draw()
            .map_err(draw_err)?;
        let speed = |a: &Arrow| a.v.0.hypot(a.v.1);
        let v_max = self.arrows.iter().map(speed).filter(|s| s.is_finite()).fold(0.0, f64::max);
        if v_max <= 0.0 {
            return Ok(());
        }
        let step = grid_step(self.arrows.iter().flat_map(|a| [a.at.0, a.at.1]).collect()).unwrap_or(1.0);
        let k = 0.9 * step / v_max;
        let arrow = |from: (f64, f64), v: (f64, f64), colour: RGBColor| -> Vec<PathElement<(i32, i32)>> {
            let a = c.backend_coord(&from);
            let b = c.backend_coord(&(from.0 + k * v.0, from.1 + k * v.1));
            let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
            let len = dx.hypot(dy);
            let mut parts = vec![PathElement::new(vec![a, b], colour.stroke_width(2))];
            if len >= 2.0 {
                let head = 8.0f64.min(0.5 * len);
                for turn in [0.45f64, -0.45] {
                    let (cs, sn) = (turn.cos(), turn.sin());
                    let (ux, uy) = (-(dx * cs - dy * sn) / len, -(dx * sn + dy * cs) / len);
                    let tip = (b.0 + (head * ux).round() as i32, b.1 + (head * uy).round() as i32);
                    parts.push(PathElement::new(vec![b, tip], colour.stroke_width(2)));
                }
            }
            parts
        };
        for a in self.arrows.iter().filter(|a| speed(a).is_finite()) {
            for part in arrow(a.at, a.v, if a.v.1 > 0.0 { UP } else { DOWN }) {
                root.draw(&part).map_err(draw_err)?;
            }
        }
        // Reference arrow and colour key, top left of the plotting area.
        let reference = nice_below(v_max);
        let (x_lo, y_hi) = (c.x_range().start, c.y_range().end);
        let origin = c.backend_coord(&(x_lo, y_hi));
        let font = TICK_FONT.into_font();
        let tail = c.as_coord_spec().reverse_translate((origin.0 + 12, origin.1 + 22)).unwrap_or((x_lo, y_hi));
        for part in arrow(tail, (reference, 0.0), BLACK) {
            root.draw(&part).map_err(draw_err)?;
        }
        let text_x = c.backend_coord(&(tail.0 + k * reference, tail.1)).0 + 8;
        let decimals = (-reference.log10().floor()).max(0.0) as usize;
        let text = format!("{reference:.decimals$} {}", self.speed_unit);
        root.draw(&Text::new(text, (text_x, origin.1 + 14), font.clone())).map_err(draw_err)?;
        root.draw(&Text::new("red: moving up", (origin.0 + 12, origin.1 + 36), font.clone().color(&UP)))
            .map_err(draw_err)?;
        root.draw(&Text::new("blue: moving down", (origin.0 + 12, origin.1 + 56), font.color(&DOWN)))
            .map_err(draw_err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_values_and_steps() {
        assert_eq!(nice_below(0.37), 0.2);
        assert_eq!(nice_below(7.0), 5.0);
        assert_eq!(nice_below(1.0), 1.0);
        assert_eq!(grid_step(vec![3.0, 1.0, 2.0, 2.0]), Some(1.0));
        assert_eq!(grid_step(vec![1.0]), None);
    }
}
