//! `report.html` and its charts, regenerated from a run folder's files alone (so
//! `screwdem report DIR` needs no re-run): the summary table and warnings from `summary.json`,
//! the paper's figures ([`crate::figures`]: each beside the paper's reference statement, or the
//! reason it was skipped) and the time-series charts of `stats.csv`. The page embeds its
//! pictures (PNG, base64), links nothing outside itself and opens offline.

use crate::chart::{Chart, Series, write_chart};
use crate::figures::{FigureEntry, write_figures};
use crate::output::write_atomic;
use crate::run::STATS_COLUMNS;
use std::path::Path;

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot read {path}: {why}")]
    Read { path: String, why: String },
    #[error("cannot write the report: {0}")]
    Write(String),
}

/// The time-series charts: (file stem, title, y label, column, derivative?).
const CHARTS: [(&str, &str, &str, &str, bool); 4] = [
    ("throughput", "discharge rate", "kg/h", "discharged_kg", true),
    ("torque", "drive torque", "N·m", "drive_torque_n_m", false),
    ("particles", "pellets in the system", "pellets", "particles", false),
    ("kinetic-energy", "translational kinetic energy", "J", "kinetic_translational_j", false),
];

fn read_stats(dir: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), ReportError> {
    let path = dir.join("stats.csv");
    crate::output::read_numbers(&path).map_err(|why| ReportError::Read { path: path.display().to_string(), why })
}

/// Standard base64 (RFC 4648) of `bytes`.
pub(crate) fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            out.push(if k <= chunk.len() { ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The time-series charts from `stats.csv`, written to `plots/` and returned as HTML figures.
fn time_series(plots: &Path, header: &[String], rows: &[Vec<f64>]) -> Result<String, ReportError> {
    let col = |name: &str| header.iter().position(|h| h == name);
    let t = col(STATS_COLUMNS[0]).unwrap_or(0);
    let mut figures = String::new();
    for (stem, title, unit, column, derivative) in CHARTS {
        let Some(c) = col(column) else { continue };
        let points: Vec<(f64, f64)> = if derivative {
            rows.windows(2).map(|w| (w[1][t], (w[1][c] - w[0][c]) / (w[1][t] - w[0][t]) * 3600.0)).collect()
        } else {
            rows.iter().map(|r| (r[t], r[c])).collect()
        };
        let series = [Series { name: title.into(), points }];
        let chart = Chart { title, x_label: "time (s)", y_label: unit, series: &series };
        let png = plots.join(format!("{stem}.png"));
        write_chart(&chart, &png, &plots.join(format!("{stem}.svg"))).map_err(ReportError::Write)?;
        figures.push_str(&format!(
            "<figure>{}<figcaption>{} (plots/{stem}.png)</figcaption></figure>\n",
            img(plots, stem, title)?,
            escape(title)
        ));
    }
    Ok(figures)
}

/// An `<img>` element embedding `plots/<stem>.png` (base64).
fn img(plots: &Path, stem: &str, alt: &str) -> Result<String, ReportError> {
    let path = plots.join(format!("{stem}.png"));
    let bytes =
        std::fs::read(&path).map_err(|e| ReportError::Write(format!("cannot read back {}: {e}", path.display())))?;
    Ok(format!("<img alt=\"{}\" src=\"data:image/png;base64,{}\">", escape(alt), base64(&bytes)))
}

/// `x` to 6 significant digits: plain between 1e-3 and 1e6 (trailing zeros dropped), in
/// scientific notation beyond.
fn significant(x: f64) -> String {
    let magnitude = x.abs();
    if x == 0.0 || !x.is_finite() {
        return x.to_string();
    }
    if !(1e-3..1e6).contains(&magnitude) {
        return format!("{x:.5e}");
    }
    let decimals = (5 - magnitude.log10().floor() as i32).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
}

/// A summary value as table text.
fn cell(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => "—".into(),
        serde_json::Value::Number(n) if n.is_u64() || n.is_i64() => n.to_string(),
        serde_json::Value::Number(n) => n.as_f64().map_or(n.to_string(), significant),
        serde_json::Value::String(s) => escape(s),
        other => escape(&other.to_string()),
    }
}

/// The summary table rows.
fn summary_table(summary: &serde_json::Value) -> String {
    let rows_of: [(&str, &serde_json::Value); 21] = [
        ("scenario", &summary["scenario"]),
        ("simulated time (s)", &summary["simulated_time_s"]),
        ("steps", &summary["steps"]),
        ("pellets inserted", &summary["particles"]["inserted"]),
        ("discharged", &summary["particles"]["removed"]),
        ("in system", &summary["particles"]["in_system"]),
        ("lost", &summary["particles"]["lost"]),
        ("screw speed (rpm)", &summary["screw"]["rpm"]),
        ("throughput (kg/h)", &summary["throughput"]["kg_per_h"]["mean"]),
        ("Darnell–Mol (kg/h)", &summary["throughput"]["darnell_mol_kg_per_h"]),
        ("solid-nut bound (kg/h)", &summary["throughput"]["solid_nut_kg_per_h"]),
        ("friction mobilised at the barrel", &summary["wall_friction"]["barrel"]["mobilised"]),
        ("friction mobilised at the screw", &summary["wall_friction"]["screw"]["mobilised"]),
        ("Darnell–Mol at the mobilised friction (kg/h)", &summary["throughput"]["darnell_mol_mobilised_kg_per_h"]),
        ("Darnell–Mol at the effective friction (kg/h)", &summary["throughput"]["darnell_mol_effective_kg_per_h"]),
        ("bed angular speed, barrel / root (rigid plug: 1)", &summary["depth_profile"]["barrel_to_root_angular_speed"]),
        ("throughput spectrum peak (Hz)", &summary["throughput"]["spectrum_peak_hz"]),
        ("drive torque (N·m)", &summary["screw"]["torque_n_m"]["mean"]),
        ("drive power (W)", &summary["screw"]["power_w"]["mean"]),
        ("mean coordination", &summary["coordination"]["mean"]),
        ("particle-steps/s", &summary["particle_steps_per_second"]),
    ];
    rows_of.iter().map(|(k, v)| format!("<tr><th>{k}</th><td>{}</td></tr>\n", cell(v))).collect()
}

/// One paper figure as an HTML section: pictures, caption, the run beside the paper; or the
/// reason it was skipped.
fn figure_section(plots: &Path, f: &FigureEntry) -> Result<String, ReportError> {
    let mut html =
        format!("<section class=\"figure\" id=\"{}\"><h3>{}: {}</h3>\n", f.id, escape(f.label), escape(f.title));
    match &f.skipped {
        Some(why) => html.push_str(&format!(
            "<p class=\"skipped\">Not drawn: {}.</p>\n<p class=\"caption\">{}</p>\n",
            escape(why),
            escape(&f.caption)
        )),
        None => {
            for stem in &f.shown {
                html.push_str(&format!(
                    "<figure>{}<figcaption>plots/{stem}.png</figcaption></figure>\n",
                    img(plots, stem, f.title)?
                ));
            }
            html.push_str(&format!("<p class=\"caption\">{}</p>\n", escape(&f.caption)));
        }
    }
    html.push_str(&format!(
        "<table class=\"compare\"><tr><th>this run</th><td>{}</td></tr><tr><th>paper</th><td>{}</td></tr></table></section>\n",
        f.run.as_deref().map_or("— (not drawn)".into(), escape),
        escape(f.paper)
    ));
    Ok(html)
}

/// Writes `plots/*.png|svg` (time series and the paper's figures) and `report.html` into the
/// run folder `dir`.
pub fn write_report(dir: &Path) -> Result<(), ReportError> {
    let (header, rows) = read_stats(dir)?;
    let summary_path = dir.join("summary.json");
    let summary: serde_json::Value = std::fs::read_to_string(&summary_path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        .map_err(|why| ReportError::Read { path: summary_path.display().to_string(), why })?;
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| ReportError::Write(e.to_string()))?;
    let series = time_series(&plots, &header, &rows)?;
    let entries = write_figures(dir).map_err(|e| ReportError::Write(e.to_string()))?;
    let drawn = entries.iter().filter(|f| f.skipped.is_none()).count();
    let index: String = entries
        .iter()
        .map(|f| {
            let state = f.skipped.as_ref().map_or("drawn".to_string(), |why| format!("skipped: {}", escape(why)));
            format!("<li><a href=\"#{}\">{}: {}</a> — {state}</li>\n", f.id, escape(f.label), escape(f.title))
        })
        .collect();
    let mut sections = String::new();
    for f in &entries {
        sections.push_str(&figure_section(&plots, f)?);
    }
    let mut warnings: String = summary["warnings"]
        .as_array()
        .map(|w| w.iter().map(|x| format!("<li>{}</li>\n", escape(x.as_str().unwrap_or("")))).collect())
        .unwrap_or_default();
    if warnings.is_empty() {
        warnings = "<li>none</li>\n".into();
    }
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>screwdem report: {name}</title>\n<style>{STYLE}</style></head>\n<body><h1>screwdem report: {name}</h1>\n<table>\n{table}</table>\n<p class=\"note\">— : not measured (the warnings say why) or not applicable to this scenario.</p>\n<h2>Warnings</h2><ul>\n{warnings}</ul>\n<h2>The paper's figures ({drawn} of {total} drawn)</h2>\n<p>Each figure is set beside the reference statement of Moysey &amp; Thompson (2005). Pictures are in plots/ as PNG and SVG.</p>\n<ul class=\"index\">\n{index}</ul>\n{sections}<h2>Time series</h2>\n{series}</body></html>\n",
        name = cell(&summary["scenario"]),
        table = summary_table(&summary),
        total = entries.len(),
    );
    write_atomic(&dir.join("report.html"), html.as_bytes()).map_err(|e| ReportError::Write(e.to_string()))
}

/// The page's style sheet.
const STYLE: &str = "body{font-family:sans-serif;max-width:1000px;margin:2em auto}table{border-collapse:collapse}\
th,td{border:1px solid #ccc;padding:4px 10px;text-align:left}img{max-width:100%}\
section.figure{border-top:2px solid #ddd;margin-top:2em}p.skipped{color:#a33}p.caption{color:#333}\
table.compare th{width:7em;background:#f4f4f4}figure{margin:1em 0}";

#[cfg(test)]
mod tests {
    /// RFC 4648 test vectors.
    #[test]
    fn base64_vectors() {
        for (input, out) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foobar", "Zm9vYmFy")] {
            assert_eq!(super::base64(input.as_bytes()), out);
        }
    }

    #[test]
    fn table_numbers_have_six_significant_digits() {
        for (x, text) in [
            (100.0, "100"),
            (2.499995, "2.5"),
            (96.164522, "96.1645"),
            (0.0453538, "0.0453538"),
            (1.0, "1"),
            (0.0, "0"),
            (1.078270e6, "1.07827e6"),
            (2.5e-5, "2.50000e-5"),
            (-12.5, "-12.5"),
        ] {
            assert_eq!(super::significant(x), text, "{x}");
        }
    }
}
