//! The paper's figures from a run folder: a synthetic extruder run (every file of the data
//! contract, with known values) goes through `screwdem report DIR`; every plot must be a
//! decodable, non-blank PNG and a well-formed SVG, the page must show each figure with the run's
//! numbers beside the paper's, and missing data must skip a figure with its reason.

use serde_json::{Value, json};
use std::collections::HashSet;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn screwdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_screwdem")).args(args).output().expect("screwdem runs")
}

/// Screw speed of the preset (rpm) and its rotation frequency (Hz).
const RPM: f64 = 100.0;
const FREQUENCY: f64 = RPM / 60.0;

/// Writes `rows` of numbers under `header` to `dir/name`; NaN is written as an empty cell.
fn csv(dir: &Path, name: &str, header: &str, rows: impl IntoIterator<Item = Vec<f64>>) {
    let mut text = format!("{header}\n");
    for row in rows {
        let cells: Vec<String> = row.iter().map(|v| if v.is_nan() { String::new() } else { format!("{v}") }).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// Bin centres of `n` equal bins on [0, 1].
fn bins(n: usize) -> Vec<f64> {
    (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect()
}

/// The summary of the synthetic run (fields of the data contract).
fn summary(rpm: f64) -> Value {
    json!({
        "version": "0.1.0", "scenario": "moysey2005-open", "seed": 2005, "threads": 1,
        "simulated_time_s": 3.0, "steps": 63560, "wall_time_s": 12.5, "particle_steps_per_second": 1.0e6,
        "particles": {"inserted": 400, "removed": 100, "in_system": 300, "lost": 0},
        "screw": {"rpm": rpm, "frequency_hz": rpm / 60.0, "torque_n_m": {"mean": 1.2, "std": 0.1}, "power_w": {"mean": 12.6, "std": 1.0}},
        "throughput": {
            "kg_per_h": {"mean": 20.0, "std": 3.5}, "steady_window_s": [1.2, 3.0], "spectrum_peak_hz": rpm / 60.0,
            "darnell_mol_kg_per_h": 96.0, "solid_nut_kg_per_h": 150.0,
            "planes": (0..5).map(|s| json!({"plane_s_d": s as f64, "kg_per_h": {"mean": 20.0, "std": 3.0}})).collect::<Vec<_>>()
        },
        "coordination": {"mean": 3.9, "mean_with_walls": 4.6, "histogram": [0.1, 0.9], "histogram_with_walls": [0.0, 1.0], "region_s_d": [2.0, 4.0], "samples": 1000},
        "velocity": {"plane_s_d": 2.5, "x_bins": bins(10), "lab": null, "screw": null, "samples": 5000},
        "pressure_kpa": [{"plane_s_d": 4.0, "x_bins": bins(10), "mean": [0.0], "std": [0.0], "samples": [1]}],
        "temperature_c": {"plane_s_d": 4.0, "x_bins": bins(8), "y_bins": bins(6), "mean": [[40.0]], "core_mean": 41.0, "wall_mean": 57.0},
        "rtd": [{"injection": "feed_throat", "plane_s_d": 4.0, "tracers": 500, "crossed": 480, "mean_residence_time_s": 6.0, "lambda": [1.0], "F": [1.0]}],
        "fill_degree": {"s_d": [0.0, 1.0], "fraction": [0.9, 0.85]},
        "warnings": ["synthetic test run"]
    })
}

/// A pellet grid: the annulus of the channel along the barrel, and a block in the throat.
fn pellet_positions(open: f64, d: f64, throat_top: f64) -> Vec<[f64; 3]> {
    let (rb, rs) = (0.5 * d, 0.5 * d - 0.01016);
    let mut p = Vec::new();
    let mut z = -d + 2e-3;
    while z < open + 5.0 * d {
        for r in [rs + 2.5e-3, rb - 2.5e-3] {
            for k in 0..24 {
                let a = 2.0 * PI * k as f64 / 24.0;
                p.push([r * a.cos(), r * a.sin(), z]);
            }
        }
        z += 4e-3;
    }
    let w = 0.49 * d - 2e-3;
    let (mut x, mut y) = (-w, rb + 2e-3);
    while y < throat_top - 2e-3 {
        while x < w {
            let mut z = -d + 2e-3;
            while z < d - 2e-3 {
                p.push([x, y, z]);
                z += 4e-3;
            }
            x += 4e-3;
        }
        x = -w;
        y += 4e-3;
    }
    p
}

/// Builds a complete synthetic extruder run folder in `dir` at screw speed `rpm`.
fn make_run(dir: &Path, rpm: f64) {
    std::fs::create_dir_all(dir).unwrap();
    let preset = screwdem(&["preset", "moysey2005-open"]);
    assert!(preset.status.success());
    let toml = String::from_utf8(preset.stdout).unwrap();
    std::fs::write(dir.join("scenario.toml"), &toml).unwrap();
    let scenario = screwdem_io::scenario::Scenario::parse("scenario.toml", &toml).unwrap();
    let info = scenario.extruder.as_ref().unwrap();
    let (open, d) = (info.opening_end, info.barrel_diameter);
    let throat_top = info.feed_throat.map_or(0.06, |t| t.top);
    std::fs::write(dir.join("summary.json"), serde_json::to_vec_pretty(&summary(rpm)).unwrap()).unwrap();
    csv(
        dir,
        "stats.csv",
        &screwdem_io::run::STATS_COLUMNS.join(","),
        (0..6).map(|k| {
            let t = 0.5 * k as f64;
            vec![t, 300.0, 400.0, 100.0, 0.0, 1e-3, 1e-4, 900.0, 300.0, 10.0, 0.01 * t, 1.2, 25.0]
        }),
    );
    // Cumulative masses whose rate is 20 kg/h + 5 kg/h · sin(2π f t): pulsing at the screw frequency.
    let (rate, amplitude) = (20.0 / 3600.0, 5.0 / 3600.0);
    let w = 2.0 * PI * FREQUENCY;
    let mass = |t: f64| rate * t + amplitude / w * (1.0 - (w * t).cos());
    let mut text = String::from(
        "time_s,exit_kg,crossed_kg_at_0D,crossed_kg_at_1D,crossed_kg_at_2D,crossed_kg_at_3D,crossed_kg_at_4D\n",
    );
    for k in 0..=150 {
        let t = 0.02 * k as f64;
        write!(text, "{t:.2},{}", mass(t)).unwrap();
        for s in 0..5 {
            write!(text, ",{}", mass(t) + 0.001 * (5 - s) as f64).unwrap();
        }
        text.push('\n');
    }
    std::fs::write(dir.join("throughput.csv"), text).unwrap();
    let x10 = bins(10);
    csv(
        dir,
        "profiles/velocity.csv",
        "x_star,lab_cross_mean,lab_cross_std,lab_down_mean,lab_down_std,screw_cross_mean,screw_cross_std,screw_down_mean,screw_down_std,samples",
        x10.iter().enumerate().map(|(k, x)| {
            let down = if k == 0 {
                0.2
            } else if k == 9 {
                -0.1
            } else {
                0.02
            };
            // Bin 5 is empty in the lab frame (no samples there).
            let lab = if k == 5 { f64::NAN } else { 1.0 };
            vec![*x, 0.25 * lab, 0.05 * lab, 0.5 * lab, 0.1 * lab, 0.30, 0.05, down, 0.08, 500.0]
        }),
    );
    // The main 6 mm face, then a compared 4 mm face reading twice as much (not drawn).
    csv(
        dir,
        "profiles/pressure.csv",
        "diameter_m,plane_s_d,x_star,mean_kpa,std_kpa,samples",
        [(0.006, 1.0), (0.004, 2.0)].into_iter().flat_map(|(diameter, scale)| {
            let x10 = x10.clone();
            [3.0, 4.0, 5.0].into_iter().flat_map(move |s| {
                let x10 = x10.clone();
                x10.into_iter().map(move |x| {
                    let p = scale * s * (PI * x).sin();
                    vec![diameter, s, x, p, 0.1 * p, 50.0]
                })
            })
        }),
    );
    let (x8, y6) = (bins(8), bins(6));
    csv(
        dir,
        "profiles/temperature.csv",
        "x_star,y_star,mean_c,std_c,samples",
        x8.iter().enumerate().flat_map(|(i, x)| {
            let y6 = y6.clone();
            y6.into_iter().enumerate().map(move |(j, y)| {
                let empty = i == 0 && j == 5;
                let t = 60.0 - 20.0 * (PI * x).sin() * (PI * y).sin();
                vec![*x, y, if empty { f64::NAN } else { t }, 1.0, if empty { 0.0 } else { 10.0 }]
            })
        }),
    );
    // F(λ) on λ = 0.1 … 3: perfect mixing for the feed throat, a steep S around λ = 1 in the channel.
    for (name, f) in [
        ("profiles/rtd_feed_throat.csv", (|l: f64| 1.0 - (-l).exp()) as fn(f64) -> f64),
        ("profiles/rtd_screw_channel.csv", |l: f64| 1.0 / (1.0 + (-(l - 1.0) * 10.0).exp())),
    ] {
        csv(
            dir,
            name,
            "plane_s_d,t_s,lambda,F",
            (0..5).flat_map(move |s| {
                (1..=30).map(move |k| {
                    let l = (k as f64 * 0.1 * 10.0).round() / 10.0;
                    vec![s as f64, 6.0 * l, l, f(l)]
                })
            }),
        );
    }
    csv(
        dir,
        "profiles/fill_degree.csv",
        "s_d,fraction",
        (0..=10).map(|k| vec![0.5 * k as f64, 0.9 - 0.025 * k as f64]),
    );
    csv(
        dir,
        "profiles/throat_velocity.csv",
        "z_m,y_m,vz_m_s,vy_m_s,samples",
        (-5..=5).flat_map(|i| {
            (3..=7).map(move |j| {
                let (z, y) = (0.01 * i as f64, 0.01 * j as f64);
                vec![z, y, -(y - 0.05) * 10.0, 10.0 * z - 0.05, 5.0]
            })
        }),
    );
    csv(
        dir,
        "profiles/coordination.csv",
        "contacts,fraction,fraction_with_walls",
        (0..16).map(|k| {
            let poisson = |m: f64| (-m).exp() * m.powi(k) / (1..=k).map(f64::from).product::<f64>();
            vec![f64::from(k), poisson(4.0), poisson(5.0)]
        }),
    );
    // Snapshots: no tracers at first, then a tracer layer in the throat and tracers in the first lead.
    let positions = pellet_positions(open, d, throat_top);
    csv(dir, "snapshots/index.csv", "index,time_s", (0..3).map(|k| vec![k as f64, 2.0 + 0.5 * k as f64]));
    for k in 0..3 {
        let rows = positions.iter().enumerate().map(|(id, p)| {
            let tagged =
                k > 0 && ((p[1] > 0.5 * d + 5e-3 && p[1] < 0.5 * d + 15e-3) || (p[2] > open && p[2] < open + d));
            vec![id as f64, p[0], p[1], p[2], 1.5e-3, if tagged { 1.0 } else { 0.0 }]
        });
        csv(dir, &format!("snapshots/snapshot_{k:03}.csv"), "id,x,y,z,radius,tracer", rows);
    }
}

/// Decodes a PNG: (width, height, RGB pixels).
fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("{}: unexpected colour type {other:?}", path.display()),
    };
    let pixels = buf[..info.buffer_size()].chunks(channels).map(|c| [c[0], c[1], c[2]]).collect();
    (info.width, info.height, pixels)
}

/// Checks that a PNG decodes and is not blank: many distinct colours, a fair share not white.
fn assert_picture(path: &Path) {
    let (w, h, pixels) = decode_png(path);
    assert_eq!(pixels.len(), (w * h) as usize);
    let distinct: HashSet<[u8; 3]> = pixels.iter().copied().collect();
    assert!(distinct.len() >= 10, "{}: only {} colours", path.display(), distinct.len());
    let inked = pixels.iter().filter(|p| **p != [255, 255, 255]).count();
    assert!(inked * 50 > pixels.len(), "{}: almost blank ({inked} of {} pixels)", path.display(), pixels.len());
}

/// A small well-formedness check of XML: one `<svg` root, balanced and properly nested tags,
/// quoted attributes, no bare `<` or `&` in text.
fn check_svg(text: &str) -> Result<(), String> {
    let mut rest = text.trim_start();
    if let Some(after) = rest.strip_prefix("<?xml") {
        rest = &after[after.find("?>").ok_or("unterminated XML declaration")? + 2..];
        rest = rest.trim_start();
    }
    if !rest.starts_with("<svg") {
        return Err("the root element is not <svg>".into());
    }
    let mut stack: Vec<String> = Vec::new();
    let mut roots = 0;
    while let Some(open) = rest.find('<') {
        let content = &rest[..open];
        if stack.is_empty() && !content.trim().is_empty() {
            return Err(format!("text outside the root: {content:?}"));
        }
        for (k, _) in content.match_indices('&') {
            let entity = &content[k..content[k..].find(';').map_or(content.len(), |e| k + e + 1)];
            if !entity.ends_with(';')
                || entity.len() < 3
                || entity[1..entity.len() - 1].contains(|c: char| !c.is_ascii_alphanumeric() && c != '#')
            {
                return Err(format!("bare & in text: {entity:?}"));
            }
        }
        rest = &rest[open..];
        if let Some(after) = rest.strip_prefix("<!--") {
            rest = &after[after.find("-->").ok_or("unterminated comment")? + 3..];
            continue;
        }
        // The tag ends at the first '>' outside quotes.
        let mut quote = None;
        let end = rest
            .char_indices()
            .find(|&(_, c)| match (quote, c) {
                (None, '"' | '\'') => {
                    quote = Some(c);
                    false
                }
                (Some(q), c) if c == q => {
                    quote = None;
                    false
                }
                (None, '>') => true,
                _ => false,
            })
            .map(|(k, _)| k)
            .ok_or("unterminated tag")?;
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            let top = stack.pop().ok_or(format!("</{name}> without an open tag"))?;
            if top != name.trim() {
                return Err(format!("</{name}> closes <{top}>"));
            }
        } else {
            let name: String = tag.chars().take_while(|c| !c.is_whitespace() && *c != '/').collect();
            if name.is_empty() || tag.contains('<') {
                return Err(format!("bad tag <{tag}>"));
            }
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
    }
    match (stack.is_empty(), roots, rest.trim().is_empty()) {
        (true, 1, true) => Ok(()),
        _ => Err(format!("unclosed tags {stack:?} or {roots} roots or trailing text")),
    }
}

#[test]
fn svg_checker_catches_bad_xml() {
    assert!(check_svg("<svg a=\"1>2\"><g><path d=\"M0 0\"/></g><text>a &amp; b</text></svg>").is_ok());
    for bad in ["<svg><g></svg>", "<svg></svg><svg></svg>", "<g></g>", "<svg>a & b</svg>", "<svg><a></b></svg>", "<svg"]
    {
        assert!(check_svg(bad).is_err(), "{bad}");
    }
}

/// Pixels darker than 60 in every channel (black pellets, outlines, text).
fn dark_pixels(path: &Path) -> usize {
    decode_png(path).2.iter().filter(|p| p.iter().all(|c| *c < 60)).count()
}

/// Every picture of a fully populated run: (shown on the page, all files).
fn expected_plots() -> (Vec<String>, Vec<String>) {
    let mut shown: Vec<String> = [
        "fig03-feed-sheet",
        "fig04-conveying-sheet",
        "fig05-pressure",
        "fig06-coordination",
        "fig08-velocity-screw-frame",
        "fig08-velocity-lab-frame",
        "fig09-rtd-feed-throat",
        "fig09-rtd-screw-channel",
        "fig10-rtd-injection",
        "fig11-12-temperature",
        "throughput-planes",
        "throughput-spectrum",
        "fill-degree",
        "throat-velocity",
    ]
    .map(String::from)
    .to_vec();
    let mut all = shown.clone();
    for k in 1..=3 {
        all.push(format!("fig03-feed-{k:02}"));
        all.push(format!("fig04-conveying-{k:02}"));
    }
    for stem in ["throughput", "torque", "particles", "kinetic-energy"] {
        shown.push(stem.into());
        all.push(stem.into());
    }
    (shown, all)
}

/// The page without its embedded images (their base64 text could contain anything).
fn without_images(html: &str) -> String {
    let mut out = String::new();
    let mut rest = html;
    while let Some(k) = rest.find("base64,") {
        out.push_str(&rest[..k]);
        rest = &rest[k..];
        rest = &rest[rest.find('"').unwrap_or(rest.len())..];
    }
    out + rest
}

#[test]
fn report_draws_every_figure_of_a_full_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    make_run(&dir, RPM);
    let o = screwdem(&["report", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (shown, all) = expected_plots();
    for stem in &all {
        assert_picture(&dir.join(format!("plots/{stem}.png")));
        let svg = std::fs::read_to_string(dir.join(format!("plots/{stem}.svg"))).unwrap();
        check_svg(&svg).unwrap_or_else(|e| panic!("plots/{stem}.svg: {e}"));
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert_eq!(
        html.matches("src=\"data:image/png;base64,").count(),
        shown.len(),
        "one embedded picture per shown plot"
    );
    let text = without_images(&html);
    for stem in &shown {
        assert!(text.contains(&format!("plots/{stem}.png")), "report names plots/{stem}.png");
    }
    for id in [
        "fig03-feed",
        "fig04-conveying",
        "fig05-pressure",
        "fig06-coordination",
        "fig08-velocity",
        "fig09-rtd",
        "fig10-rtd-injection",
        "fig11-12-temperature",
        "throughput-planes",
        "throughput-spectrum",
        "fill-degree",
        "throat-velocity",
    ] {
        assert!(text.contains(&format!("<section class=\"figure\" id=\"{id}\">")), "section {id}");
    }
    assert!(
        !text.contains("Not drawn"),
        "nothing skipped: {}",
        &text[text.find("Not drawn").unwrap_or(0)..][..300.min(text.len())]
    );
    for external in ["http:", "https:", "src=\"//", "<link", "<script"] {
        assert!(!text.contains(external), "the page is self-contained ({external})");
    }
    // The run's figures, computed from the known data, beside the paper's statements.
    for expected in [
        "screw frame (co-rotating): cross-channel V/V_b 0.300 on average, down-channel +0.200 at x* = 0.05 and -0.100 at x* = 0.95",
        "lab frame (barrel at rest): cross-channel V/V_b 0.250 on average",
        "cross-channel V/V_b ≈ 0.28, flat",
        "s = 4 D: peak 3.951 kPa at x* = 0.",
        "0.469 / 0.469 kPa at the flights; s = 4 D",
        "1500 samples in all.",
        "mean 3.90 pellet–pellet contacts (4.60 with walls)",
        "Data: profiles/coordination.csv. Monitored section s = 2–4 D.",
        "at s = 4 D: F(1) = 0.63 (feed-throat tracers), 0.50 (screw-channel tracers)",
        "core mean 41.00 °C, near-wall mean 57.00 °C (core -16.00 K relative to the walls)",
        "compare the paper's Fig. 11",
        "peak at 1.667 Hz",
        "screw frequency 1.667 Hz",
        "mean exit rate over the steady window 20.000 kg/h; Darnell–Mol plug flow 96.000 kg/h",
        "25 of 55 bins move upward on average",
        "fill degree 0.65–0.90 along the screw",
        "3 snapshots at 100 rpm",
        "The paper's figures (12 of 12 drawn)",
    ] {
        assert!(text.contains(expected), "report says {expected:?}");
    }
    // Rates are interval means: the 5 kg/h pulsing shows attenuated by sinc(π f Δt).
    assert!(!text.contains("peak 7.902 kPa"), "the compared 4 mm face is not drawn as Fig. 5");
    let x = PI * FREQUENCY * 0.02;
    let amplitude = format!("amplitude {:.3} kg/h", 5.0 * x.sin() / x);
    assert!(text.contains(&amplitude), "report says {amplitude:?}");
    let svg = std::fs::read_to_string(dir.join("plots/fig08-velocity-screw-frame.svg")).unwrap();
    assert!(
        svg.contains("paper: cross-channel ≈ 0.28") && svg.contains("V / V_b"),
        "the paper's value drawn as a reference"
    );
    // Tracer pellets are black: the snapshots with tracers have far more dark pixels.
    for id in ["fig03-feed", "fig04-conveying"] {
        let (plain, tagged) = (
            dark_pixels(&dir.join(format!("plots/{id}-01.png"))),
            dark_pixels(&dir.join(format!("plots/{id}-02.png"))),
        );
        assert!(tagged > plain + 5000, "{id}: dark pixels {plain} without tracers, {tagged} with");
    }
}

#[test]
fn missing_or_bad_data_skip_figures_with_reasons() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    make_run(&dir, RPM);
    std::fs::remove_file(dir.join("profiles/velocity.csv")).unwrap();
    std::fs::remove_file(dir.join("snapshots/snapshot_001.csv")).unwrap();
    std::fs::write(dir.join("profiles/pressure.csv"), "plane_s_d,x_star,mean,std_kpa,samples\n4,0.5,1,0.1,3\n")
        .unwrap();
    std::fs::write(dir.join("profiles/fill_degree.csv"), "s_d,fraction\n").unwrap();
    // Without its CSV, Fig. 6 falls back to the summary's histograms.
    std::fs::remove_file(dir.join("profiles/coordination.csv")).unwrap();
    let mut s = summary(RPM);
    s["rtd"] = Value::Null;
    std::fs::write(dir.join("summary.json"), serde_json::to_vec(&s).unwrap()).unwrap();
    let o = screwdem(&["report", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = without_images(&std::fs::read_to_string(dir.join("report.html")).unwrap());
    for reason in [
        "Not drawn: profiles/velocity.csv not found.",
        "Not drawn: snapshots/snapshot_001.csv not found.",
        "Not drawn: profiles/pressure.csv has no column `mean_kpa`.",
        "Not drawn: profiles/fill_degree.csv has no rows.",
        "Not drawn: summary.json `rtd` is null: not measured (see the warnings).",
        "The paper's figures (5 of 12 drawn)",
        "Data: summary.json coordination histograms.",
    ] {
        assert!(text.contains(reason), "report says {reason:?}");
    }
    for stem in [
        "fig08-velocity-screw-frame",
        "fig05-pressure",
        "fig09-rtd-feed-throat",
        "fig10-rtd-injection",
        "fill-degree",
        "fig03-feed-sheet",
    ] {
        assert!(!dir.join(format!("plots/{stem}.png")).exists(), "{stem} not drawn");
    }
    for stem in ["fig06-coordination", "fig11-12-temperature", "throughput-spectrum", "throat-velocity"] {
        assert_picture(&dir.join(format!("plots/{stem}.png")));
    }
    assert_eq!(text.matches("class=\"skipped\"").count(), 7);
}

#[test]
fn coordination_sweep_draws_one_curve_per_run() {
    let tmp = tempfile::tempdir().unwrap();
    let runs: Vec<PathBuf> = [50.0, 200.0].iter().map(|rpm| tmp.path().join(format!("run-{rpm}"))).collect();
    for (dir, rpm) in runs.iter().zip([50.0, 200.0]) {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("summary.json"), serde_json::to_vec(&summary(rpm)).unwrap()).unwrap();
        csv(
            dir,
            "profiles/coordination.csv",
            "contacts,fraction,fraction_with_walls",
            (0..4).map(|k| vec![f64::from(k), 0.25, 0.25]),
        );
    }
    let (png, svg) = (tmp.path().join("fig07.png"), tmp.path().join("fig07.svg"));
    screwdem_io::figures::write_coordination_sweep(&runs, &png, &svg).unwrap();
    assert_picture(&png);
    let text = std::fs::read_to_string(&svg).unwrap();
    check_svg(&text).unwrap();
    assert!(text.contains("50 rpm") && text.contains("200 rpm"), "legend names each speed");
    let missing = [tmp.path().join("nothing")];
    let err = screwdem_io::figures::write_coordination_sweep(&missing, &png, &svg).unwrap_err();
    assert!(err.contains("profiles/coordination.csv not found"), "{err}");
}
