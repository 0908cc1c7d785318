//! Grouped bar charts over whole-number categories (e.g. a histogram of contacts per pellet).

use super::{AXIS_FONT, Area, Draw, PALETTE, TICK_FONT, draw_err, draw_legend, padded_range, title_font};
use plotters::prelude::*;

/// One named set of bars, a value per category.
#[derive(Clone, Debug)]
pub struct BarGroup {
    pub name: String,
    /// Bar heights, one per category (non-finite: no bar).
    pub values: Vec<f64>,
}

/// Bars at categories 0, 1, 2, … (the x axis shows the category numbers), the groups side by
/// side within each category.
pub struct BarChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub groups: Vec<BarGroup>,
}

impl Draw for BarChart {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), String> {
        root.fill(&WHITE).map_err(draw_err)?;
        let n = self.groups.iter().map(|g| g.values.len()).max().unwrap_or(0).max(1);
        let y_range = padded_range(self.groups.iter().flat_map(|g| g.values.iter().copied()), true);
        let mut c = ChartBuilder::on(root)
            .caption(&self.title, title_font())
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(85)
            .build_cartesian_2d(-0.6..(n as f64 - 0.4), y_range)
            .map_err(draw_err)?;
        c.configure_mesh()
            .disable_x_mesh()
            .x_labels(n.min(30))
            .x_label_formatter(&|x| if (x - x.round()).abs() < 1e-6 { format!("{}", x.round()) } else { String::new() })
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(TICK_FONT)
            .axis_desc_style(AXIS_FONT)
            .draw()
            .map_err(draw_err)?;
        let groups = self.groups.len().max(1) as f64;
        let width = 0.8 / groups;
        for (k, g) in self.groups.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let left = -0.4 + k as f64 * width;
            let bars = g.values.iter().enumerate().filter(|(_, v)| v.is_finite()).map(move |(i, v)| {
                let x = i as f64 + left;
                Rectangle::new([(x, 0.0), (x + width, *v)], colour.mix(0.85).filled())
            });
            c.draw_series(bars)
                .map_err(draw_err)?
                .label(g.name.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], colour.filled()));
        }
        if self.groups.len() > 1 {
            draw_legend(&mut c, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }
}
