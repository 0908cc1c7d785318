//! Fields: the cross-channel temperature map (Figs. 11–12), the fill degree along the screw and
//! the velocity map of the feed throat's mid-plane.

use super::data::{Run, plane_name};
use super::{Drawn, Fail, save};
use crate::chart::{Arrow, Curve, HeatMap, LinePlot, Quiver};
use std::path::Path;

/// Sorted distinct finite values.
fn distinct(values: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Mean of the filled cells `values[i][j]` for which `keep(i, j)` holds.
fn cell_mean(values: &[Vec<Option<f64>>], keep: impl Fn(usize, usize) -> bool) -> Option<f64> {
    let picked: Vec<f64> = values
        .iter()
        .enumerate()
        .flat_map(|(i, col)| col.iter().enumerate().filter_map(move |(j, v)| v.map(|v| (i, j, v))))
        .filter(|(i, j, _)| keep(*i, *j))
        .map(|(_, _, v)| v)
        .collect();
    (!picked.is_empty()).then(|| picked.iter().sum::<f64>() / picked.len() as f64)
}

/// Figs. 11–12 from `profiles/temperature.csv`: a filled map of the mean temperature.
pub(crate) fn temperature(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    run.measured("temperature_c")?;
    let t = run.table("profiles/temperature.csv")?;
    let [x, y, mean, samples] = t.columns(["x_star", "y_star", "mean_c", "samples"])?;
    let (xs, ys) = (distinct(&x), distinct(&y));
    let mut values = vec![vec![None; ys.len()]; xs.len()];
    for k in 0..x.len() {
        let (Some(i), Some(j)) = (xs.iter().position(|v| *v == x[k]), ys.iter().position(|v| *v == y[k])) else {
            continue;
        };
        if samples[k] > 0.0 && mean[k].is_finite() {
            values[i][j] = Some(mean[k]);
        }
    }
    if values.iter().flatten().all(Option::is_none) {
        return Err(Fail::Skip("profiles/temperature.csv has no bin with samples".into()));
    }
    let plane =
        run.number(&["temperature_c", "plane_s_d"]).map(plane_name).unwrap_or_else(|| "plane not stated".into());
    let exit = run.scenario.as_ref().ok().and_then(|s| s.extruder.as_ref()).map(|e| e.exit.clone());
    let figure = match exit.as_deref() {
        Some("restricted") => "Fig. 12",
        Some(_) => "Fig. 11",
        None => "Figs. 11–12",
    };
    let map = HeatMap {
        title: format!("{figure}: cross-channel temperature, {plane}"),
        x_label: "x* (normalized cross-channel location)".into(),
        y_label: "y* (normalized depth: 0 root, 1 barrel)".into(),
        value_label: "mean pellet temperature (°C)".into(),
        x: xs.clone(),
        y: ys.clone(),
        values: values.clone(),
    };
    save(&map, plots, "fig11-12-temperature")?;
    let core_of = |v: f64| (0.3..=0.7).contains(&v);
    let core = run
        .number(&["temperature_c", "core_mean"])
        .or_else(|| cell_mean(&values, |i, j| core_of(xs[i]) && core_of(ys[j])));
    let (nx, ny) = (xs.len(), ys.len());
    let wall = run
        .number(&["temperature_c", "wall_mean"])
        .or_else(|| cell_mean(&values, |i, j| i == 0 || j == 0 || i + 1 == nx || j + 1 == ny));
    let fmt = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.2} °C"));
    let difference = match (core, wall) {
        (Some(c), Some(w)) => format!(" (core {:+.2} K relative to the walls)", c - w),
        _ => String::new(),
    };
    Ok(Drawn::of(
        vec!["fig11-12-temperature".into()],
        format!("Plane {plane}, exit: {} (compare the paper's {figure}).", exit.unwrap_or_else(|| "not stated".into())),
        format!("core mean {}, near-wall mean {}{difference}", fmt(core), fmt(wall)),
    ))
}

/// The fill degree along the screw from `profiles/fill_degree.csv`.
pub(crate) fn fill_degree(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    run.measured("fill_degree")?;
    let t = run.table("profiles/fill_degree.csv")?;
    let [s, f] = t.columns(["s_d", "fraction"])?;
    let points: Vec<(f64, f64)> = s.into_iter().zip(f).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    if points.is_empty() {
        return Err(Fail::Skip("profiles/fill_degree.csv has no finite value".into()));
    }
    let mut plot = LinePlot::new(
        "degree of channel fill along the screw",
        "s / D (axial position from the feed opening)",
        "fill degree (fraction of the channel volume)",
    );
    plot.y_range = Some(0.0..1.05);
    plot.curves = vec![Curve::new("fill degree", points.clone())];
    save(&plot, plots, "fill-degree")?;
    let mean = points.iter().map(|p| p.1).sum::<f64>() / points.len() as f64;
    let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    Ok(Drawn::of(
        vec!["fill-degree".into()],
        String::new(),
        format!("fill degree {lo:.2}–{hi:.2} along the screw, mean {mean:.2}"),
    ))
}

/// The velocity map of the feed throat's mid-plane from `profiles/throat_velocity.csv`.
pub(crate) fn throat_velocity(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    let t = run.table("profiles/throat_velocity.csv")?;
    let [z, y, vz, vy, samples] = t.columns(["z_m", "y_m", "vz_m_s", "vy_m_s", "samples"])?;
    let arrows: Vec<Arrow> = (0..z.len())
        .filter(|&k| samples[k] > 0.0 && [z[k], y[k], vz[k], vy[k]].iter().all(|v| v.is_finite()))
        .map(|k| Arrow { at: (z[k] * 1e3, y[k] * 1e3), v: (vz[k], vy[k]) })
        .collect();
    if arrows.is_empty() {
        return Err(Fail::Skip("profiles/throat_velocity.csv has no bin with samples".into()));
    }
    let quiver = Quiver {
        title: "pellet velocity in the feed throat's mid-plane x = 0 (lab frame)".into(),
        x_label: "z (mm, along the screw axis toward the exit)".into(),
        y_label: "y (mm, up)".into(),
        speed_unit: "m/s".into(),
        arrows: arrows.clone(),
    };
    save(&quiver, plots, "throat-velocity")?;
    let up = arrows.iter().filter(|a| a.v.1 > 0.0).count();
    let fastest = arrows.iter().map(|a| a.v.0.hypot(a.v.1)).fold(0.0, f64::max);
    Ok(Drawn::of(
        vec!["throat-velocity".into()],
        format!("{} bins with samples.", arrows.len()),
        format!("{up} of {} bins move upward on average (recirculation); fastest bin {fastest:.3} m/s", arrows.len()),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_means_pick_cells() {
        let v = vec![vec![Some(1.0), None], vec![Some(3.0), Some(5.0)]];
        assert_eq!(cell_mean(&v, |_, _| true), Some(3.0));
        assert_eq!(cell_mean(&v, |i, _| i == 0), Some(1.0));
        assert_eq!(cell_mean(&v, |_, _| false), None);
        assert_eq!(distinct(&[0.5, 0.25, 0.5, f64::NAN]), vec![0.25, 0.5]);
    }
}
