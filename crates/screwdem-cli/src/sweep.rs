//! `screwdem sweep`: runs the product of `--set key=v1,v2,…` lists, one output folder per case
//! (each case a separate `screwdem run` process, so a failed case cannot stop the others), then
//! writes `sweep.csv` and charts of the key figures against screw speed.

use screwdem_io::chart::{Chart, Series, write_chart};
use screwdem_io::output::{format_number, write_atomic};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// One swept key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<String>,
}

/// Splits `key=v1,v2,…` at top-level commas (commas inside [...], {...} or quotes belong to a
/// value).
pub fn parse_axis(set: &str) -> Result<Axis, String> {
    let (key, values) = set.split_once('=').ok_or_else(|| format!("--set {set}: expected key=value or key=v1,v2,…"))?;
    let (mut out, mut current, mut depth, mut quoted) = (Vec::new(), String::new(), 0i32, false);
    for c in values.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(current.trim().to_string());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    out.push(current.trim().to_string());
    if out.iter().any(|v| v.is_empty()) {
        return Err(format!("--set {set}: an empty value in the list"));
    }
    Ok(Axis { key: key.trim().to_string(), values: out })
}

/// Every combination of the axes' values, the first axis varying slowest.
pub fn cases(axes: &[Axis]) -> Vec<Vec<(String, String)>> {
    let mut all = vec![Vec::new()];
    for axis in axes {
        all = all
            .into_iter()
            .flat_map(|case: Vec<(String, String)>| {
                axis.values.iter().map(move |v| {
                    let mut c = case.clone();
                    c.push((axis.key.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    all
}

/// Where a case's run lives.
fn case_dir(out: &Path, index: usize) -> PathBuf {
    out.join(format!("case-{index:03}"))
}

/// Runs every case not marked `skip` with at most `jobs` at a time; returns each case's exit
/// code (2 for skipped, invalid cases).
pub fn run_cases(
    base: &[String],
    cases: &[Vec<(String, String)>],
    skip: &[bool],
    out: &Path,
    jobs: usize,
    threads: usize,
    quiet: bool,
) -> std::io::Result<Vec<Option<i32>>> {
    let exe = std::env::current_exe()?;
    let mut codes: Vec<Option<i32>> = skip.iter().map(|&s| s.then_some(2)).collect();
    let mut running: Vec<(usize, Child)> = Vec::new();
    let mut next = 0;
    while next < cases.len() || !running.is_empty() {
        while running.len() < jobs.max(1) && next < cases.len() {
            if skip[next] {
                next += 1;
                continue;
            }
            let dir = case_dir(out, next);
            let mut cmd = Command::new(&exe);
            cmd.arg("run").args(base).arg("--out").arg(&dir).arg("--quiet").arg("--threads").arg(threads.to_string());
            for (k, v) in &cases[next] {
                cmd.arg("--set").arg(format!("{k}={v}"));
            }
            let log = std::fs::File::create(out.join(format!("case-{next:03}.log")))?;
            cmd.stdout(Stdio::from(log.try_clone()?)).stderr(Stdio::from(log));
            if !quiet {
                let label: Vec<String> = cases[next].iter().map(|(k, v)| format!("{k}={v}")).collect();
                eprintln!("case {next}: {}", label.join(" "));
            }
            running.push((next, cmd.spawn()?));
            next += 1;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        let mut still = Vec::new();
        for (k, mut child) in running {
            match child.try_wait()? {
                Some(status) => codes[k] = Some(status.code().unwrap_or(-1)),
                None => still.push((k, child)),
            }
        }
        running = still;
    }
    Ok(codes)
}

/// One row of `sweep.csv`.
struct Row {
    values: Vec<String>,
    status: String,
    figures: [Option<f64>; 7],
}

/// Names of the figures in `sweep.csv`, after the swept keys and the status.
const FIGURES: [&str; 7] = [
    "rpm",
    "throughput_kg_per_h",
    "specific_throughput_g_per_rev",
    "torque_n_m",
    "power_w",
    "coordination_mean",
    "lost",
];

fn read_row(dir: &Path, case: &[(String, String)], code: Option<i32>) -> Row {
    let values = case.iter().map(|(_, v)| v.clone()).collect();
    let summary = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    let status = match (code, &summary) {
        (Some(0), Some(_)) => "ok".to_string(),
        (Some(2), None) => "invalid (exit 2)".to_string(),
        (Some(c), _) => format!("failed (exit {c}; see case log)"),
        (None, _) => "not run".to_string(),
    };
    let Some(s) = summary.filter(|_| code == Some(0)) else { return Row { values, status, figures: [None; 7] } };
    let rpm = s["screw"]["rpm"].as_f64();
    let kg_h = s["throughput"]["kg_per_h"]["mean"].as_f64();
    let specific = match (kg_h, rpm) {
        (Some(g), Some(n)) if n > 0.0 => Some(g * 1000.0 / (n * 60.0)),
        _ => None,
    };
    Row {
        values,
        status,
        figures: [
            rpm,
            kg_h,
            specific,
            s["screw"]["torque_n_m"]["mean"].as_f64(),
            s["screw"]["power_w"]["mean"].as_f64(),
            s["coordination"]["mean"].as_f64(),
            s["particles"]["lost"].as_f64(),
        ],
    }
}

/// Writes `sweep.csv` and the charts; returns the number of failed cases.
pub fn report(
    out: &Path,
    axes: &[Axis],
    cases: &[Vec<(String, String)>],
    codes: &[Option<i32>],
) -> Result<usize, String> {
    let rows: Vec<Row> = cases.iter().enumerate().map(|(k, c)| read_row(&case_dir(out, k), c, codes[k])).collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = vec!["case".into()];
    header.extend(axes.iter().map(|a| a.key.clone()));
    header.push("status".into());
    header.extend(FIGURES.iter().map(|f| f.to_string()));
    w.write_record(&header).map_err(|e| e.to_string())?;
    for (k, r) in rows.iter().enumerate() {
        let mut rec = vec![format!("case-{k:03}")];
        rec.extend(r.values.iter().cloned());
        rec.push(r.status.clone());
        rec.extend(r.figures.iter().map(|f| f.map_or(String::new(), format_number)));
        w.write_record(&rec).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    write_atomic(&out.join("sweep.csv"), &bytes).map_err(|e| e.to_string())?;

    // Charts against rpm (or case number), one line per combination of the other keys.
    let rpm_axis = axes.iter().position(|a| a.key == "operation.screw_rpm");
    let x_of = |k: usize, r: &Row| if rpm_axis.is_some() { r.figures[0] } else { Some(k as f64) };
    let group_of = |r: &Row| -> String {
        let parts: Vec<String> = axes
            .iter()
            .zip(&r.values)
            .enumerate()
            .filter(|(i, _)| Some(*i) != rpm_axis)
            .map(|(_, (a, v))| format!("{}={v}", a.key.rsplit('.').next().unwrap_or(&a.key)))
            .collect();
        if parts.is_empty() { "all".into() } else { parts.join(", ") }
    };
    let x_label = if rpm_axis.is_some() { "screw speed (rpm)" } else { "case" };
    let charts = [
        (1, "throughput", "throughput (kg/h)"),
        (2, "specific-throughput", "specific throughput (g/rev)"),
        (3, "torque", "drive torque (N·m)"),
        (4, "power", "drive power (W)"),
        (5, "coordination", "mean coordination number"),
    ];
    for (figure, name, label) in charts {
        let mut series: Vec<Series> = Vec::new();
        for (k, r) in rows.iter().enumerate() {
            let (Some(x), Some(y)) = (x_of(k, r), r.figures[figure]) else { continue };
            let g = group_of(r);
            match series.iter_mut().find(|s| s.name == g) {
                Some(s) => s.points.push((x, y)),
                None => series.push(Series { name: g, points: vec![(x, y)] }),
            }
        }
        for s in &mut series {
            s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let chart = Chart { title: label, x_label, y_label: label, series: &series };
        write_chart(&chart, &out.join(format!("sweep-{name}.png")), &out.join(format!("sweep-{name}.svg")))?;
    }
    // The paper's Fig. 7: the coordination histograms of the finished extruder cases, one curve each.
    let with_coordination: Vec<PathBuf> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.status == "ok" && r.figures[5].is_some())
        .map(|(k, _)| case_dir(out, k))
        .collect();
    if !with_coordination.is_empty() {
        screwdem_io::figures::write_coordination_sweep(
            &with_coordination,
            &out.join("sweep-coordination-histograms.png"),
            &out.join("sweep-coordination-histograms.svg"),
        )?;
    }
    Ok(rows.iter().filter(|r| r.status != "ok").count())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lists split at top-level commas only; the product varies the first key slowest.
    #[test]
    fn axes_and_cases() {
        let a = parse_axis("operation.screw_rpm=50, 75,100").unwrap();
        assert_eq!(a.values, ["50", "75", "100"]);
        let b = parse_axis("physics.gravity=[0, -9.81, 0],[0,0,0]").unwrap();
        assert_eq!(b.values, ["[0, -9.81, 0]", "[0,0,0]"]);
        let c = parse_axis("operation.exit=\"open\",restricted").unwrap();
        assert_eq!(c.values, ["\"open\"", "restricted"]);
        let all = cases(&[a, c]);
        assert_eq!(all.len(), 6);
        assert_eq!(
            all[1],
            vec![("operation.screw_rpm".into(), "50".into()), ("operation.exit".into(), "restricted".into())]
        );
        assert!(parse_axis("x=1,,2").is_err());
    }
}
