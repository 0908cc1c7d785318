//! Cross-channel profiles: pressure (Fig. 5), coordination numbers (Figs. 6–7) and velocities
//! (Fig. 8).

use super::data::{Run, Table, groups, plane_name};
use super::{Drawn, Fail, save};
use crate::chart::{BarChart, BarGroup, Curve, LinePlot, SeriesLabelPosition, Style, write_png_svg};
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// Fig. 5 from `profiles/pressure.csv`: one curve per plane of the main transducer face, error
/// bars = std. The file lists the main face first and then each compared face
/// (`pressure.compare_diameters`), told apart by `diameter_m`; only the main face is drawn (a
/// file without that column, from before the compared faces, holds one face).
pub(crate) fn pressure(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    run.measured("pressure_kpa")?;
    let t = run.table("profiles/pressure.csv")?;
    let [plane, x, mean, std, samples] = t.columns(["plane_s_d", "x_star", "mean_kpa", "std_kpa", "samples"])?;
    let main_face: Vec<bool> = match t.columns(["diameter_m"]) {
        Ok([diameter]) => diameter.iter().map(|d| *d == diameter[0]).collect(),
        Err(_) => vec![true; plane.len()],
    };
    let mut plot = LinePlot::new(
        "Fig. 5: cross-channel pressure at the barrel",
        "x* (normalized cross-channel location)",
        "pressure (kPa)",
    );
    plot.x_range = Some(0.0..1.0);
    let mut statements = Vec::new();
    for (s, rows) in groups(&plane) {
        let rows: Vec<usize> =
            rows.into_iter().filter(|&k| main_face[k] && samples[k] > 0.0 && mean[k].is_finite()).collect();
        let (Some(first), Some(last)) = (rows.first(), rows.last()) else { continue };
        let peak = rows.iter().copied().max_by(|a, b| mean[*a].total_cmp(&mean[*b])).expect("non-empty");
        statements.push(format!(
            "{}: peak {:.3} kPa at x* = {:.2}, {:.3} / {:.3} kPa at the flights",
            plane_name(s),
            mean[peak],
            x[peak],
            mean[*first],
            mean[*last]
        ));
        plot.curves.push(
            Curve::new(plane_name(s), rows.iter().map(|&k| (x[k], mean[k])).collect())
                .with_errors(rows.iter().map(|&k| std[k]).collect()),
        );
    }
    if plot.curves.is_empty() {
        return Err(Fail::Skip("profiles/pressure.csv has no bin with samples".into()));
    }
    save(&plot, plots, "fig05-pressure")?;
    let total: f64 = samples.iter().zip(&main_face).filter(|(v, main)| **main && v.is_finite()).map(|(v, _)| v).sum();
    Ok(Drawn::of(vec!["fig05-pressure".into()], format!("{total} samples in all."), statements.join("; ")))
}

/// Fractions per contact count (index = count) of one column of `profiles/coordination.csv`.
fn histogram(t: &Table, column: &str) -> Result<Vec<f64>, Fail> {
    let [contacts, fraction] = t.columns(["contacts", column])?;
    let n = contacts.iter().filter(|c| c.is_finite() && **c >= 0.0).fold(0.0f64, |a, c| a.max(*c)) as usize + 1;
    let mut h = vec![0.0; n.min(1000)];
    for (c, f) in contacts.iter().zip(&fraction) {
        if c.is_finite() && *c >= 0.0 && (*c as usize) < h.len() && f.is_finite() {
            h[*c as usize] += f;
        }
    }
    Ok(h)
}

/// The summary's histogram `coordination.<key>` (fractions for 0, 1, 2, … contacts).
fn summary_histogram(run: &Run, key: &str) -> Option<Vec<f64>> {
    let list = run.field(&["coordination", key])?.as_array()?;
    list.iter().map(|v| v.as_f64().filter(|f| f.is_finite())).collect()
}

/// The pellet–pellet and with-walls histograms and where they came from:
/// `profiles/coordination.csv`, else the summary's `coordination` histograms.
fn histograms(run: &Run) -> Result<(Vec<f64>, Vec<f64>, &'static str), Fail> {
    match run.table("profiles/coordination.csv") {
        Ok(t) => Ok((histogram(&t, "fraction")?, histogram(&t, "fraction_with_walls")?, "profiles/coordination.csv")),
        Err(Fail::Skip(why)) => {
            match (summary_histogram(run, "histogram"), summary_histogram(run, "histogram_with_walls")) {
                (Some(pp), Some(all)) => Ok((pp, all, "summary.json coordination histograms")),
                _ => Err(Fail::Skip(format!("{why}, and summary.json has no coordination histograms"))),
            }
        }
        Err(e) => Err(e),
    }
}

/// Mean of a histogram of fractions (index = value).
fn histogram_mean(h: &[f64]) -> f64 {
    let total: f64 = h.iter().sum();
    h.iter().enumerate().map(|(k, f)| k as f64 * f).sum::<f64>() / total
}

/// Fig. 6: pellet–pellet and with-walls histograms as bars.
pub(crate) fn coordination(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    run.measured("coordination")?;
    let (pp, all, source) = histograms(run)?;
    if pp.iter().sum::<f64>() <= 0.0 {
        return Err(Fail::Skip(format!("{source}: no pellets (all fractions zero)")));
    }
    let chart = BarChart {
        title: "Fig. 6: coordination-number distribution".into(),
        x_label: "simultaneous contacts per pellet".into(),
        y_label: "fraction of pellets".into(),
        groups: vec![
            BarGroup { name: "pellet–pellet contacts".into(), values: pp.clone() },
            BarGroup { name: "pellets and walls".into(), values: all.clone() },
        ],
    };
    save(&chart, plots, "fig06-coordination")?;
    let mean = run.number(&["coordination", "mean"]).unwrap_or_else(|| histogram_mean(&pp));
    let mean_all = run.number(&["coordination", "mean_with_walls"]).unwrap_or_else(|| histogram_mean(&all));
    let above_8: f64 = pp.iter().skip(9).sum::<f64>() / pp.iter().sum::<f64>();
    let region = match run.field(&["coordination", "region_s_d"]).and_then(|v| v.as_array()) {
        Some(r) if r.len() == 2 => {
            format!(
                " Monitored section s = {}–{} D.",
                r[0].as_f64().unwrap_or(f64::NAN),
                r[1].as_f64().unwrap_or(f64::NAN)
            )
        }
        _ => String::new(),
    };
    let details = format!("Data: {source}.{region}");
    Ok(Drawn::of(
        vec!["fig06-coordination".into()],
        details,
        format!(
            "mean {mean:.2} pellet–pellet contacts ({mean_all:.2} with walls); {:.1} % of pellets above 8 pellet contacts",
            100.0 * above_8
        ),
    ))
}

/// Fig. 7 from several run folders (a speed sweep): the with-walls coordination histogram of
/// each run (`profiles/coordination.csv`, else its summary's) as one curve, labelled with its screw speed, written
/// to `png` and `svg`.
pub fn write_coordination_sweep(runs: &[PathBuf], png: &Path, svg: &Path) -> Result<(), String> {
    let mut curves = Vec::new();
    for dir in runs {
        let run = Run::open(dir);
        let why = |f: Fail| match f {
            Fail::Skip(s) | Fail::Write(s) => format!("{}: {s}", dir.display()),
        };
        let (_, h, _) = histograms(&run).map_err(why)?;
        let rpm = run.screw_rpm().unwrap_or(f64::NAN);
        curves
            .push((rpm, Curve::new(format!("{rpm} rpm"), h.iter().enumerate().map(|(k, f)| (k as f64, *f)).collect())));
    }
    if curves.is_empty() {
        return Err("no run folders given".into());
    }
    curves.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut plot = LinePlot::new(
        "Fig. 7: coordination number against screw speed",
        "simultaneous contacts per pellet (pellets and walls)",
        "fraction of pellets",
    );
    plot.curves = curves.into_iter().map(|c| c.1).collect();
    write_png_svg(&plot, png, svg)
}

/// The paper's cross-channel velocity V/V_b ≈ 0.28 (§3.3), drawn as a reference.
const PAPER_CROSS: f64 = 0.28;

/// Fig. 8 from `profiles/velocity.csv`: one picture per frame, cross- and down-channel curves.
pub(crate) fn velocity(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    run.measured("velocity")?;
    let t = run.table("profiles/velocity.csv")?;
    let plane = run.number(&["velocity", "plane_s_d"]).map(plane_name).unwrap_or_else(|| "plane not stated".into());
    let [x] = t.columns(["x_star"])?;
    let mut images = Vec::new();
    let mut statements = Vec::new();
    for (frame, stem, what) in [
        ("screw", "fig08-velocity-screw-frame", "screw frame (co-rotating)"),
        ("lab", "fig08-velocity-lab-frame", "lab frame (barrel at rest)"),
    ] {
        let c = |s: &str| format!("{frame}_{s}");
        let [cm, cs, dm, ds] = t.columns([&c("cross_mean"), &c("cross_std"), &c("down_mean"), &c("down_std")])?;
        let finite: Vec<usize> = (0..x.len()).filter(|&k| cm[k].is_finite() && x[k].is_finite()).collect();
        if finite.is_empty() {
            return Err(Fail::Skip(format!("profiles/velocity.csv has no filled bin in the {frame} frame")));
        }
        let mut plot = LinePlot::new(
            format!("Fig. 8: velocity across the channel, {what}, {plane}"),
            "x* (normalized cross-channel location)",
            "V / V_b",
        );
        plot.x_range = Some(0.0..1.0);
        plot.legend = SeriesLabelPosition::LowerRight;
        plot.curves = vec![
            Curve::new("cross-channel V_x/V_b", x.iter().copied().zip(cm.iter().copied()).collect()).with_errors(cs),
            Curve::new("down-channel V_z/V_b", x.iter().copied().zip(dm.iter().copied()).collect()).with_errors(ds),
            Curve::new("paper: cross-channel ≈ 0.28", vec![(0.0, PAPER_CROSS), (1.0, PAPER_CROSS)])
                .styled(Style::Dashed)
                .coloured(RGBColor(90, 90, 90)),
        ];
        save(&plot, plots, stem)?;
        images.push(stem.to_string());
        let mean_cross = finite.iter().map(|&k| cm[k]).sum::<f64>() / finite.len() as f64;
        let down: Vec<usize> = (0..x.len()).filter(|&k| dm[k].is_finite()).collect();
        let ends = match (down.first(), down.last()) {
            (Some(&a), Some(&b)) => {
                format!(", down-channel {:+.3} at x* = {:.2} and {:+.3} at x* = {:.2}", dm[a], x[a], dm[b], x[b])
            }
            _ => String::new(),
        };
        statements.push(format!("{what}: cross-channel V/V_b {mean_cross:.3} on average{ends}"));
    }
    let samples = run.number(&["velocity", "samples"]).map_or(String::new(), |n| format!(", {n} pellet samples"));
    Ok(Drawn::of(images, format!("Plane {plane}{samples}."), statements.join("; ")))
}

#[cfg(test)]
mod tests {
    #[test]
    fn histogram_mean_weights_counts() {
        assert!((super::histogram_mean(&[0.0, 0.5, 0.5]) - 1.5).abs() < 1e-12);
    }
}
