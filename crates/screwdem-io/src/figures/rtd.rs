//! Cumulative residence-time distributions F(λ) (Figs. 9–10) from
//! `profiles/rtd_feed_throat.csv` and `profiles/rtd_screw_channel.csv`
//! (`plane_s_d,t_s,lambda,F`).

use super::data::{Run, groups, plane_name};
use super::{Drawn, Fail, save};
use crate::chart::{Curve, LinePlot, SeriesLabelPosition, Style};
use plotters::style::RGBColor;
use std::path::Path;

/// The two tracer injections: (summary name, file, legend text, stem).
const INJECTIONS: [(&str, &str, &str, &str); 2] = [
    ("feed_throat", "profiles/rtd_feed_throat.csv", "feed-throat tracers", "fig09-rtd-feed-throat"),
    ("screw_channel", "profiles/rtd_screw_channel.csv", "screw-channel tracers", "fig09-rtd-screw-channel"),
];

/// One plane's F(λ): points with ascending λ.
struct Curve1 {
    plane: f64,
    points: Vec<(f64, f64)>,
}

/// The F(λ) curves of one injection file, one per plane, ascending plane.
fn read(run: &Run, file: &str) -> Result<Vec<Curve1>, Fail> {
    let t = run.table(file)?;
    let [plane, lambda, f] = t.columns(["plane_s_d", "lambda", "F"])?;
    let mut out: Vec<Curve1> = groups(&plane)
        .into_iter()
        .map(|(s, rows)| {
            let mut points: Vec<(f64, f64)> =
                rows.iter().map(|&k| (lambda[k], f[k])).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Curve1 { plane: s, points }
        })
        .filter(|c| !c.points.is_empty())
        .collect();
    if out.is_empty() {
        return Err(Fail::Skip(format!("{file} has no finite (λ, F) point")));
    }
    out.sort_by(|a, b| a.plane.total_cmp(&b.plane));
    Ok(out)
}

/// F at λ = 1 of a cumulative curve: the last value at λ ≤ 1 (0 before the first crossing).
fn f_at_one(points: &[(f64, f64)]) -> f64 {
    points.iter().take_while(|p| p.0 <= 1.0).last().map_or(0.0, |p| p.1)
}

/// A chart of F(λ) with the plug-flow and perfect-mixing references up to the data's λ.
fn rtd_plot(title: String, curves: Vec<Curve>) -> LinePlot {
    let lambda_max = curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)).fold(2.0f64, f64::max).min(10.0);
    let mut plot = LinePlot::new(
        title,
        "λ = t / t_mean (time over the mean residence time)",
        "F(λ) (cumulative fraction of tracers)",
    );
    plot.x_range = Some(0.0..lambda_max * 1.02);
    plot.y_range = Some(0.0..1.1);
    plot.legend = SeriesLabelPosition::LowerRight;
    plot.curves = curves
        .into_iter()
        .map(|c| if c.points.len() > 30 { c.styled(Style::Line) } else { c })
        .chain([
            Curve::new("plug flow", vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (lambda_max, 1.0)])
                .styled(Style::Dashed)
                .coloured(RGBColor(0, 0, 0)),
            Curve::new(
                "perfect mixing 1 − e^−λ",
                (0..=100).map(|k| lambda_max * k as f64 / 100.0).map(|l| (l, 1.0 - (-l).exp())).collect(),
            )
            .styled(Style::Dashed)
            .coloured(RGBColor(120, 120, 120)),
        ])
        .collect();
    plot
}

/// Fig. 9: per injection, F(λ) at each plane.
pub(crate) fn along_screw(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    run.measured("rtd")?;
    let (mut images, mut missing, mut statements) = (Vec::new(), Vec::new(), Vec::new());
    for (_, file, what, stem) in INJECTIONS {
        let curves = match read(run, file) {
            Ok(c) => c,
            Err(Fail::Skip(why)) => {
                missing.push(why);
                continue;
            }
            Err(e) => return Err(e),
        };
        let f1: Vec<String> =
            curves.iter().map(|c| format!("{:.2} at {}", f_at_one(&c.points), plane_name(c.plane))).collect();
        statements.push(format!("{what}: F(1) = {}", f1.join(", ")));
        let lines = curves.into_iter().map(|c| Curve::new(plane_name(c.plane), c.points)).collect();
        save(&rtd_plot(format!("Fig. 9: residence-time distribution, {what}"), lines), plots, stem)?;
        images.push(stem.to_string());
    }
    if images.is_empty() {
        return Err(Fail::Skip(missing.join("; ")));
    }
    let details = if missing.is_empty() { String::new() } else { format!("Not drawn: {}.", missing.join("; ")) };
    statements.push("F(1) is 1 for plug flow, 0.63 for perfect mixing".into());
    Ok(Drawn::of(images, details, statements.join("; ")))
}

/// Fig. 10: both injections at the farthest plane they share.
pub(crate) fn injections(run: &Run, plots: &Path) -> Result<Drawn, Fail> {
    run.measured("rtd")?;
    let throat = read(run, INJECTIONS[0].1)?;
    let channel = read(run, INJECTIONS[1].1)?;
    let Some(plane) = throat.iter().rev().map(|c| c.plane).find(|s| channel.iter().any(|c| c.plane == *s)) else {
        return Err(Fail::Skip("the two RTD files share no plane".into()));
    };
    let pick = |v: &[Curve1]| v.iter().find(|c| c.plane == plane).map(|c| c.points.clone()).unwrap_or_default();
    let (a, b) = (pick(&throat), pick(&channel));
    let run_text = format!(
        "at {}: F(1) = {:.2} (feed-throat tracers), {:.2} (screw-channel tracers)",
        plane_name(plane),
        f_at_one(&a),
        f_at_one(&b)
    );
    let curves = vec![Curve::new(INJECTIONS[0].2, a), Curve::new(INJECTIONS[1].2, b)];
    let stem = "fig10-rtd-injection";
    save(&rtd_plot(format!("Fig. 10: tracer injection compared, {}", plane_name(plane)), curves), plots, stem)?;
    Ok(Drawn::of(vec![stem.into()], format!("Plane {}.", plane_name(plane)), run_text))
}

#[cfg(test)]
mod tests {
    #[test]
    fn f_at_one_is_the_step_value() {
        assert_eq!(super::f_at_one(&[(0.5, 0.2), (1.0, 0.6), (1.5, 1.0)]), 0.6);
        assert_eq!(super::f_at_one(&[(1.5, 1.0)]), 0.0);
    }
}
