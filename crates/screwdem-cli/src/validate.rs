//! `screwdem validate`: runs a validation suite against the paper (Moysey & Thompson 2005) and
//! classical references (Darnell & Mol 1956, Beverloo et al. 1961, the pellets' angle of repose)
//! and writes `validation.md` and `validation.html` (plots embedded) with, per check, the
//! reference, our value, the difference, the tolerance and a verdict, and every case's run
//! folder under `runs/`.
//!
//! `--quick` is the CI subset (small cases, a few minutes on 2 cores); without it the full suite
//! runs the paper's whole-machine cases (many hours; see docs/validation.md).

use screwdem::measure::plug_flow::{PlugFlowInput, darnell_mol};
use screwdem::measure::rtd::{Rtd, distance_to, perfect_mixing};
use screwdem_io::chart::{BarChart, BarGroup, Curve, LinePlot, SeriesLabelPosition, Style, write_png_svg};
use screwdem_io::run::{Progress, RunError, RunOptions, run};
use screwdem_io::scenario::{Scenario, apply_overrides};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

const SCREW_SECTION: &str = include_str!("../../../scenarios/screw-section.toml");
const OPEN: &str = include_str!("../../../scenarios/moysey2005-open.toml");
const RESTRICTED: &str = include_str!("../../../scenarios/moysey2005-restricted.toml");
const BEVERLOO: &str = include_str!("../../../scenarios/validation/beverloo.toml");
const REPOSE: &str = include_str!("../../../scenarios/validation/repose.toml");

/// The paper's time step below 200 rpm (s).
const PAPER_DT: f64 = 4.72e-5;
/// Pellet radius (m) and density (kg/m³) of the paper (Table 1).
const PELLET_RADIUS: f64 = 0.0015;
const PELLET_DENSITY: f64 = 945.0;
/// Gravity (m/s²).
const G: f64 = 9.81;

/// What `screwdem validate` was asked to do.
pub struct Options {
    pub quick: bool,
    pub out: PathBuf,
    pub threads: usize,
    /// Check names to run (empty: all of the suite).
    pub only: Vec<String>,
    /// `key=value` overrides applied to every case after its own (a smoke test of the suite:
    /// verdicts of shortened runs mean little).
    pub sets: Vec<String>,
    /// Reuse the cases already finished in `out/runs/` by an earlier invocation with the same
    /// version and overrides (a long suite run in pieces).
    pub reuse: bool,
    pub interrupt: Option<Arc<AtomicBool>>,
}

/// How the suite ended.
pub enum Outcome {
    /// Every case ran; `failed` verdicts of `total`.
    Completed { failed: usize, not_measured: usize, total: usize },
    /// At least one run failed (the report is still written).
    RunFailed(Vec<String>),
    /// Interrupted (Ctrl-C); the report of what finished is written.
    Interrupted,
}

/// A verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Pass,
    Fail,
    NotMeasured,
    /// A measured figure with no pass/fail criterion (a sensitivity, an input measured from a run).
    Info,
}

impl Verdict {
    fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::NotMeasured => "not-measured",
            Verdict::Info => "info",
        }
    }
    fn of(ok: bool) -> Self {
        if ok { Verdict::Pass } else { Verdict::Fail }
    }
}

/// One compared figure.
struct Row {
    quantity: String,
    reference: String,
    source: String,
    ours: String,
    difference: String,
    tolerance: String,
    verdict: Verdict,
}

impl Row {
    fn new(quantity: impl Into<String>, reference: impl Into<String>, source: impl Into<String>) -> Self {
        Self {
            quantity: quantity.into(),
            reference: reference.into(),
            source: source.into(),
            ours: "—".into(),
            difference: "—".into(),
            tolerance: "—".into(),
            verdict: Verdict::NotMeasured,
        }
    }
    fn ours(mut self, s: impl Into<String>) -> Self {
        self.ours = s.into();
        self
    }
    fn diff(mut self, s: impl Into<String>) -> Self {
        self.difference = s.into();
        self
    }
    fn tol(mut self, s: impl Into<String>) -> Self {
        self.tolerance = s.into();
        self
    }
    fn verdict(mut self, v: Verdict) -> Self {
        self.verdict = v;
        self
    }
}

/// The report section of one check.
struct Section {
    name: &'static str,
    title: String,
    what: String,
    rows: Vec<Row>,
    notes: Vec<String>,
    /// Figures, relative to the report folder (PNG).
    figures: Vec<(String, String)>,
    runs: Vec<String>,
}

impl Section {
    fn new(name: &'static str, title: impl Into<String>, what: impl Into<String>) -> Self {
        Self {
            name,
            title: title.into(),
            what: what.into(),
            rows: Vec::new(),
            notes: Vec::new(),
            figures: Vec::new(),
            runs: Vec::new(),
        }
    }
}

/// A check of the suite.
struct CheckDef {
    name: &'static str,
    /// In the `--quick` suite.
    quick: bool,
    /// In the full suite.
    full: bool,
    summary: &'static str,
    run: fn(&mut Ctx) -> Result<Section, String>,
}

const CHECKS: &[CheckDef] = &[
    CheckDef {
        name: "darnell-mol",
        quick: true,
        full: true,
        summary: "plug-flow model against the worked example (no run)",
        run: check_darnell_mol,
    },
    CheckDef {
        name: "beverloo",
        quick: true,
        full: true,
        summary: "bin discharge through an orifice vs Beverloo's correlation",
        run: check_beverloo,
    },
    CheckDef {
        name: "repose",
        quick: true,
        full: true,
        summary: "angle of repose of the pellets by column collapse",
        run: check_repose,
    },
    CheckDef {
        name: "screw-section",
        quick: true,
        full: true,
        summary: "periodic screw section: velocity profiles and coordination",
        run: check_screw_section,
    },
    CheckDef {
        name: "numerics",
        quick: true,
        full: true,
        summary: "periodic screw section: halved time step and another seed",
        run: check_numerics,
    },
    CheckDef {
        name: "coordination",
        quick: false,
        full: true,
        summary: "paper Fig. 6: coordination, open and restricted, 100 rpm",
        run: check_coordination,
    },
    CheckDef {
        name: "coordination-speed",
        quick: false,
        full: true,
        summary: "paper Fig. 7: coordination shift with speed, 50–1120 rpm",
        run: check_coordination_speed,
    },
    CheckDef {
        name: "velocity",
        quick: false,
        full: true,
        summary: "paper Fig. 8: velocity profiles at 2.5 D, whole machine",
        run: check_velocity,
    },
    CheckDef {
        name: "throughput",
        quick: false,
        full: true,
        summary: "specific throughput vs Darnell–Mol, 50–125 rpm",
        run: check_throughput,
    },
    CheckDef {
        name: "pressure",
        quick: false,
        full: true,
        summary: "paper Fig. 5: pressure along the barrel, restricted and open",
        run: check_pressure,
    },
    CheckDef {
        name: "rtd",
        quick: false,
        full: true,
        summary: "paper Figs. 9–10: residence time distributions",
        run: check_rtd,
    },
    CheckDef {
        name: "temperature",
        quick: false,
        full: true,
        summary: "paper Figs. 11–12: core colder than near the walls",
        run: check_temperature,
    },
    CheckDef {
        name: "pulsing",
        quick: false,
        full: true,
        summary: "solids pulsing: discharge spectrum peak at the screw frequency",
        run: check_pulsing,
    },
    CheckDef {
        name: "feed",
        quick: false,
        full: true,
        summary: "the screw fills from the hopper; recirculation in the feed opening",
        run: check_feed,
    },
    CheckDef {
        name: "seeds",
        quick: false,
        full: true,
        summary: "error bars from three seeds, open 100 rpm",
        run: check_seeds,
    },
    CheckDef {
        name: "sensitivity",
        quick: false,
        full: true,
        summary: "parameters the paper leaves out: torpedo gap, transducer size, hopper height",
        run: check_sensitivity,
    },
];

/// Names of all checks, for `--only`.
pub fn check_names() -> Vec<&'static str> {
    CHECKS.iter().map(|c| c.name).collect()
}

/// A finished case.
struct CaseRecord {
    name: String,
    sets: Vec<String>,
    wall_s: f64,
    summary: Option<Value>,
    error: Option<String>,
}

/// The suite's state: where it writes, the finished cases.
struct Ctx {
    out: PathBuf,
    quick: bool,
    threads: usize,
    interrupt: Option<Arc<AtomicBool>>,
    /// Overrides applied to every case after its own.
    sets: Vec<String>,
    /// Reuse finished cases of an earlier invocation with the same overrides.
    reuse: bool,
    cases: Vec<CaseRecord>,
    interrupted: bool,
}

impl Ctx {
    /// Runs case `name` (once: later calls return the same summary) from `base` with `sets`.
    fn case(&mut self, name: &str, base: &str, sets: &[String]) -> Result<Value, String> {
        if let Some(c) = self.cases.iter().find(|c| c.name == name) {
            return c.summary.clone().ok_or_else(|| c.error.clone().unwrap_or_default());
        }
        if self.interrupted {
            return Err("the suite was interrupted".into());
        }
        let dir = self.out.join("runs").join(name);
        let sets: Vec<String> = sets.iter().chain(&self.sets).cloned().collect();
        let sets = sets.as_slice();
        let stamp = serde_json::json!({ "version": env!("CARGO_PKG_VERSION"), "case": name, "sets": sets });
        if self.reuse
            && let Some(v) = reusable(&dir, &stamp)
        {
            eprintln!("validate: case `{name}` reused from {}", dir.display());
            self.cases.push(CaseRecord {
                name: name.to_string(),
                sets: sets.to_vec(),
                wall_s: 0.0,
                summary: Some(v.clone()),
                error: None,
            });
            return Ok(v);
        }
        let started = Instant::now();
        eprintln!("validate: case `{name}` {}", sets.join(" "));
        let result = (|| -> Result<Value, String> {
            let text = apply_overrides(name, base, sets).map_err(|e| format!("`{}`: {}", e.key, e.message))?;
            let scenario = Scenario::parse(name, &text).map_err(|e| format!("`{}`: {}", e.key, e.message))?;
            let opts = RunOptions {
                out_dir: dir.clone(),
                force: true,
                threads: self.threads,
                interrupt: self.interrupt.clone(),
            };
            let summary = match run(&scenario, &opts, progress_lines(name)) {
                Ok(s) => s,
                Err(e @ RunError::Interrupted { .. }) => {
                    self.interrupted = true;
                    return Err(e.to_string());
                }
                Err(e) => return Err(e.to_string()),
            };
            if summary.particles.lost > 0 {
                return Err(format!("{} pellets lost (escaped their walls)", summary.particles.lost));
            }
            let v = serde_json::to_value(&summary).map_err(|e| e.to_string())?;
            std::fs::write(dir.join("validate-case.json"), stamp.to_string())
                .map_err(|e| format!("cannot write {}: {e}", dir.join("validate-case.json").display()))?;
            Ok(v)
        })();
        let wall_s = started.elapsed().as_secs_f64();
        match &result {
            Ok(_) => eprintln!("validate: case `{name}` done in {wall_s:.1} s"),
            Err(e) => eprintln!("validate: case `{name}` FAILED: {e}"),
        }
        self.cases.push(CaseRecord {
            name: name.to_string(),
            sets: sets.to_vec(),
            wall_s,
            summary: result.as_ref().ok().cloned(),
            error: result.as_ref().err().cloned(),
        });
        result
    }

    fn run_dir(&self, name: &str) -> PathBuf {
        self.out.join("runs").join(name)
    }

    fn figure(&self, name: &str, chart: &impl screwdem_io::chart::Draw) -> Option<String> {
        let dir = self.out.join("figures");
        let (png, svg) = (dir.join(format!("{name}.png")), dir.join(format!("{name}.svg")));
        match write_png_svg(chart, &png, &svg) {
            Ok(()) => Some(format!("figures/{name}.png")),
            Err(e) => {
                eprintln!("validate: warning: figure {name}: {e}");
                None
            }
        }
    }
}

/// The summary of a finished case in `dir` that ran with exactly `stamp` (same version, case
/// and overrides), for `--reuse`.
fn reusable(dir: &Path, stamp: &Value) -> Option<Value> {
    let recorded: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("validate-case.json")).ok()?).ok()?;
    if &recorded != stamp {
        return None;
    }
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).ok()?).ok()
}

/// Progress lines at most every 20 s of wall time.
fn progress_lines(name: &str) -> impl FnMut(&Progress) + '_ {
    let mut last = Instant::now();
    move |p: &Progress| {
        if last.elapsed().as_secs_f64() >= 20.0 {
            eprintln!(
                "validate:   {name}: t = {:.2}/{:.2} s, {} particles, {:.2e} particle-steps/s",
                p.time, p.duration, p.particles, p.particle_steps_per_second
            );
            last = Instant::now();
        }
    }
}

/// Runs the suite and writes the report.
pub fn validate(opts: &Options) -> Result<Outcome, String> {
    let unknown: Vec<&String> = opts.only.iter().filter(|n| !CHECKS.iter().any(|c| c.name == n.as_str())).collect();
    if !unknown.is_empty() {
        return Err(format!(
            "unknown check(s) {}; checks: {}",
            unknown.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", "),
            check_names().join(", ")
        ));
    }
    std::fs::create_dir_all(opts.out.join("runs")).map_err(|e| format!("cannot create {}: {e}", opts.out.display()))?;
    std::fs::create_dir_all(opts.out.join("figures")).map_err(|e| format!("cannot create figures: {e}"))?;
    let mut ctx = Ctx {
        out: opts.out.clone(),
        quick: opts.quick,
        threads: opts.threads,
        interrupt: opts.interrupt.clone(),
        sets: opts.sets.clone(),
        reuse: opts.reuse,
        cases: Vec::new(),
        interrupted: false,
    };
    let started = Instant::now();
    let date = today();
    let mut sections = Vec::new();
    for check in CHECKS {
        let selected = if opts.only.is_empty() {
            if opts.quick { check.quick } else { check.full }
        } else {
            opts.only.iter().any(|n| n == check.name)
        };
        if !selected {
            continue;
        }
        eprintln!("validate: check `{}` ({})", check.name, check.summary);
        let section = match (check.run)(&mut ctx) {
            Ok(s) => s,
            Err(e) => {
                let mut s = Section::new(check.name, check.summary, "");
                s.rows.push(Row::new("the check", "—", "—").ours(format!("not measured: {e}")));
                s.notes.push(format!("The check could not be evaluated: {e}"));
                s
            }
        };
        sections.push(section);
        // The report so far, after every check: a long suite that is stopped leaves one.
        write_report(opts, &date, started.elapsed().as_secs_f64(), &sections, &ctx)?;
        if ctx.interrupted {
            break;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    let rows: Vec<&Row> = sections.iter().flat_map(|s| &s.rows).collect();
    let failed = rows.iter().filter(|r| r.verdict == Verdict::Fail).count();
    let not_measured = rows.iter().filter(|r| r.verdict == Verdict::NotMeasured).count();
    let failed_runs: Vec<String> =
        ctx.cases.iter().filter_map(|c| c.error.as_ref().map(|e| format!("{}: {e}", c.name))).collect();
    write_report(opts, &date, wall, &sections, &ctx)?;
    if ctx.interrupted {
        return Ok(Outcome::Interrupted);
    }
    if !failed_runs.is_empty() {
        return Ok(Outcome::RunFailed(failed_runs));
    }
    Ok(Outcome::Completed { failed, not_measured, total: rows.len() })
}

/// Writes `validation.md` and `validation.html` of the sections so far.
fn write_report(opts: &Options, date: &str, wall_s: f64, sections: &[Section], ctx: &Ctx) -> Result<(), String> {
    let report = Report { quick: opts.quick, date, wall_s, threads: opts.threads, sections, ctx };
    let md = report.markdown();
    std::fs::write(opts.out.join("validation.md"), md).map_err(|e| format!("cannot write validation.md: {e}"))?;
    let html = report.html();
    std::fs::write(opts.out.join("validation.html"), html).map_err(|e| format!("cannot write validation.html: {e}"))
}

// ---------------------------------------------------------------------------------------------
// JSON and CSV helpers

/// The value at a dotted path (`a.b.0.c`).
fn at<'v>(v: &'v Value, path: &str) -> Option<&'v Value> {
    path.split('.').try_fold(v, |v, k| match k.parse::<usize>() {
        Ok(i) => v.get(i),
        Err(_) => v.get(k),
    })
}

fn num(v: &Value, path: &str) -> Option<f64> {
    at(v, path).and_then(Value::as_f64)
}

/// A list of optional numbers (`null` → None).
fn nums(v: &Value, path: &str) -> Vec<Option<f64>> {
    at(v, path).and_then(Value::as_array).map(|a| a.iter().map(Value::as_f64).collect()).unwrap_or_default()
}

/// Reads a CSV file with a header into (header, rows of numbers).
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let header: Vec<String> =
        reader.headers().map_err(|e| format!("{}: {e}", path.display()))?.iter().map(str::to_string).collect();
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| format!("{}: {e}", path.display()))?;
        rows.push(record.iter().map(|s| s.trim().parse::<f64>().unwrap_or(f64::NAN)).collect());
    }
    Ok((header, rows))
}

fn column(header: &[String], name: &str) -> Result<usize, String> {
    header.iter().position(|h| h == name).ok_or_else(|| format!("no column `{name}`"))
}

/// Least-squares line y = a + b·x; None with fewer than 2 distinct x.
fn fit_line(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (sx, sy) = points.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    Some((my - b * mx, b))
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn std_dev(v: &[f64]) -> Option<f64> {
    let m = mean(v)?;
    (v.len() > 1).then(|| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt())
}

fn pellet_mass() -> f64 {
    PELLET_DENSITY * 4.0 / 3.0 * std::f64::consts::PI * PELLET_RADIUS.powi(3)
}

fn pct(ours: f64, reference: f64) -> String {
    format!("{:+.1} %", 100.0 * (ours / reference - 1.0))
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.digits$}"))
}

/// Today's date (UTC) as YYYY-MM-DD.
fn today() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let days = (secs / 86_400) as i64;
    // Civil-from-days (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

fn sets(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

// ---------------------------------------------------------------------------------------------
// Quick checks

/// The paper's screw with the worked example's friction (REFERENCES.md §C).
fn worked_example(rpm: f64, bulk_density: f64) -> PlugFlowInput {
    PlugFlowInput {
        barrel_diameter: 0.0508,
        channel_depth: 0.01016,
        lead: 0.0508,
        flight_width: 0.00508,
        starts: 1,
        barrel_friction: 0.28,
        screw_friction: 0.25,
        bulk_density,
        speed: rpm / 60.0,
    }
}

fn check_darnell_mol(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "darnell-mol",
        "Darnell–Mol plug-flow model, worked example",
        "Our implementation of the Darnell & Mol (1956) solids-conveying model in the Tadmor–Klein form \
         (`screwdem::measure::plug_flow::darnell_mol`, used for every run's `darnell_mol_kg_per_h`) against the \
         worked example of SPEC.md §3 and REFERENCES.md §C: D = 50.8 mm, H = 10.16 mm, L_s = 50.8 mm, e = 5.08 mm, \
         f_b = 0.28, f_s = 0.25, ρ_b = 519.8 kg/m³ (0.55 × 945). No simulation.",
    );
    let rho = 0.55 * PELLET_DENSITY;
    let source = "SPEC.md §3; REFERENCES.md §C (re-derived)";
    let p = darnell_mol(&worked_example(100.0, rho)).ok_or("the model predicts no conveying")?;
    let theta = p.conveying_angle.to_degrees();
    s.rows.push(
        Row::new("solids conveying angle θ", "19.34°", source)
            .ours(format!("{theta:.2}°"))
            .diff(format!("{:+.2}°", theta - 19.34))
            .tol("±0.1°")
            .verdict(Verdict::of((theta - 19.34).abs() <= 0.1)),
    );
    let specific = p.throughput * 3600.0 / 100.0;
    s.rows.push(
        Row::new("specific throughput G/N", "0.96 kg/h per rpm", source)
            .ours(format!("{specific:.4} kg/h per rpm"))
            .diff(pct(specific, 0.96))
            .tol("±1 % (the reference is given to 2 digits)")
            .verdict(Verdict::of((specific / 0.96 - 1.0).abs() <= 0.01)),
    );
    for (rpm, reference) in [(50.0, 48.1), (75.0, 72.1), (100.0, 96.2)] {
        let g = darnell_mol(&worked_example(rpm, rho)).map_or(f64::NAN, |p| p.throughput * 3600.0);
        s.rows.push(
            Row::new(format!("G at {rpm} rpm"), format!("{reference} kg/h"), "REFERENCES.md §C table")
                .ours(format!("{g:.2} kg/h"))
                .diff(pct(g, reference))
                .tol("±0.5 %")
                .verdict(Verdict::of((g / reference - 1.0).abs() <= 0.005)),
        );
    }
    let nut = p.solid_nut * 3600.0;
    s.rows.push(
        Row::new("solid-nut bound at 100 rpm", "183 kg/h", "REFERENCES.md §C table")
            .ours(format!("{nut:.1} kg/h"))
            .diff(pct(nut, 183.0))
            .tol("±1 %")
            .verdict(Verdict::of((nut / 183.0 - 1.0).abs() <= 0.01)),
    );
    // Sensitivity to the friction difference (REFERENCES.md §C: θ is sensitive to f_b − f_s).
    for (fb, fs, theta_ref, g_ref) in [(0.25, 0.25, 13.1, 77.5), (0.30, 0.25, 22.6, 103.8), (0.35, 0.25, 28.6, 115.8)] {
        let input = PlugFlowInput { barrel_friction: fb, screw_friction: fs, ..worked_example(100.0, rho) };
        let (t, g) = darnell_mol(&input)
            .map_or((f64::NAN, f64::NAN), |p| (p.conveying_angle.to_degrees(), p.throughput * 3600.0));
        s.rows.push(
            Row::new(
                format!("θ, G at f_b = {fb}, f_s = {fs}"),
                format!("{theta_ref}°, {g_ref} kg/h"),
                "REFERENCES.md §C sensitivity",
            )
            .ours(format!("{t:.2}°, {g:.1} kg/h"))
            .diff(format!("{:+.2}°, {}", t - theta_ref, pct(g, g_ref)))
            .tol("±0.1°, ±0.5 %")
            .verdict(Verdict::of((t - theta_ref).abs() <= 0.1 && (g / g_ref - 1.0).abs() <= 0.005)),
        );
    }
    let mut plot =
        LinePlot::new("Darnell–Mol throughput, paper's screw (ρ_b = 520 kg/m³)", "screw speed (rpm)", "G (kg/h)");
    plot.legend = SeriesLabelPosition::UpperLeft;
    let line: Vec<(f64, f64)> = (0..=26)
        .map(|k| 5.0 * k as f64)
        .map(|n| (n, darnell_mol(&worked_example(n.max(1e-9), rho)).map_or(f64::NAN, |p| p.throughput * 3600.0)))
        .collect();
    plot.curves.push(Curve::new("screwdem darnell_mol", line).styled(Style::Line));
    plot.curves.push(Curve::new("worked example (REFERENCES.md)", vec![(50.0, 48.1), (75.0, 72.1), (100.0, 96.2)]));
    if let Some(f) = ctx.figure("darnell_mol", &plot) {
        s.figures.push((
            f,
            "Darnell–Mol throughput of the paper's screw against screw speed, with the worked example's values.".into(),
        ));
    }
    Ok(s)
}

/// Beverloo's correlation W = C·ρ_b·√g·(D_o − k·d)^{5/2} (kg/s).
fn beverloo(c: f64, rho_b: f64, orifice: f64, k: f64, d: f64) -> f64 {
    c * rho_b * G.sqrt() * (orifice - k * d).max(0.0).powf(2.5)
}

fn check_beverloo(ctx: &mut Ctx) -> Result<Section, String> {
    const ORIFICE: f64 = 0.021;
    const BIN_RADIUS: f64 = 0.026;
    const GATE_OPENS: f64 = 0.45;
    let mut s = Section::new(
        "beverloo",
        "Bin discharge through an orifice vs Beverloo",
        "3000 of the paper's pellets (d = 3 mm, μ = 0.29, K1 = 375 N/m, e = 0.5) settle in a flat-bottomed steel bin \
         (radius 26 mm; floor 5° from horizontal) and discharge through a 21 mm orifice (7 d) when a gate opens at \
         0.45 s. Reference: Beverloo, Leniger & van de Velde, Chem. Eng. Sci. 15 (1961) 260–269, \
         W = C·ρ_b·√g·(D_o − k·d)^{5/2}, C = 0.58, k = 1.4–1.5, with ρ_b the bulk density measured in the settled bed \
         of the same run (the core, one pellet diameter clear of the wall, floor and surface).",
    );
    let name = "beverloo";
    s.runs.push(name.into());
    let overrides: Vec<String> = if ctx.quick { Vec::new() } else { sets(&["time.duration=1.6"]) };
    ctx.case(name, BEVERLOO, &overrides)?;
    let dir = ctx.run_dir(name);
    // Bulk density from the last trajectory row before the gate opens.
    let (h, rows) = read_csv(&dir.join("trajectory.csv"))?;
    let (ct, cx, cy, cz) = (column(&h, "t")?, column(&h, "x")?, column(&h, "y")?, column(&h, "z")?);
    let t_before = rows.iter().map(|r| r[ct]).filter(|t| *t < GATE_OPENS - 1e-9).fold(f64::NAN, f64::max);
    let bed: Vec<&Vec<f64>> = rows.iter().filter(|r| (r[ct] - t_before).abs() < 1e-9).collect();
    let mut heights: Vec<f64> = bed.iter().map(|r| r[cy]).collect();
    heights.sort_by(f64::total_cmp);
    let top = heights.get((heights.len() as f64 * 0.97) as usize).copied().ok_or("no trajectory rows")?;
    let d = 2.0 * PELLET_RADIUS;
    let (y_lo, y_hi, r_core) = (2.0 * d, top - d, BIN_RADIUS - d);
    let core =
        bed.iter().filter(|r| r[cy] >= y_lo && r[cy] < y_hi && (r[cx] * r[cx] + r[cz] * r[cz]).sqrt() < r_core).count();
    let rho_b = core as f64 * pellet_mass() / (std::f64::consts::PI * r_core * r_core * (y_hi - y_lo));
    // Discharge rate: slope of the discharged mass while the bin empties.
    let (h, stats) = read_csv(&dir.join("stats.csv"))?;
    let (ts, ms) = (column(&h, "time_s")?, column(&h, "discharged_kg")?);
    let total = bed.len() as f64 * pellet_mass();
    let window: Vec<(f64, f64)> = stats
        .iter()
        .filter(|r| r[ts] >= GATE_OPENS + 0.1 && r[ms] <= 0.6 * total && r[ms] > 0.0)
        .map(|r| (r[ts], r[ms]))
        .collect();
    let rate = fit_line(&window).map(|(_, b)| b);
    let halves = (window.len() >= 8).then(|| {
        let half = window.len() / 2;
        (fit_line(&window[..=half]).map(|f| f.1), fit_line(&window[half..]).map(|f| f.1))
    });
    let w_15 = beverloo(0.58, rho_b, ORIFICE, 1.5, d);
    let w_14 = beverloo(0.58, rho_b, ORIFICE, 1.4, d);
    let source = "Beverloo, Leniger & van de Velde 1961";
    s.rows.push(
        Row::new("bulk density of the settled bed ρ_b", "— (measured here: the correlation's input)", "this run")
            .ours(format!("{rho_b:.0} kg/m³ ({:.3} × 945; {core} pellets in the core)", rho_b / PELLET_DENSITY))
            .tol("— (an input of the correlation)")
            .verdict(Verdict::Info),
    );
    match rate {
        Some(w) if window.len() >= 5 => {
            let dev = w / w_15 - 1.0;
            s.rows.push(
                Row::new(
                    "discharge rate W",
                    format!("{:.1} g/s (k = 1.5); {:.1} g/s (k = 1.4)", w_15 * 1e3, w_14 * 1e3),
                    source,
                )
                .ours(format!(
                    "{:.1} g/s ({:.0} pellets/s), fit over {:.2}–{:.2} s",
                    w * 1e3,
                    w / pellet_mass(),
                    window[0].0,
                    window[window.len() - 1].0
                ))
                .diff(format!("{} vs k = 1.5, {} vs k = 1.4", pct(w, w_15), pct(w, w_14)))
                .tol("±20 % of k = 1.5 (C = 0.55–0.65 is the correlation's own scatter)")
                .verdict(Verdict::of(dev.abs() <= 0.2)),
            );
            if let Some((Some(a), Some(b))) = halves {
                s.rows.push(
                    Row::new(
                        "steadiness: rate in 2nd half / 1st half of the window",
                        "1 (Beverloo: rate independent of the head)",
                        source,
                    )
                    .ours(format!("{:.3} ({:.1} → {:.1} g/s)", b / a, a * 1e3, b * 1e3))
                    .diff(pct(b, a))
                    .tol("±15 %")
                    .verdict(Verdict::of((b / a - 1.0).abs() <= 0.15)),
                );
            }
        }
        _ => s.rows.push(
            Row::new("discharge rate W", format!("{:.1} g/s", w_15 * 1e3), source)
                .ours("no steady discharge window (the orifice may have jammed)"),
        ),
    }
    let mut plot = LinePlot::new("Bin discharge through a 21 mm orifice", "time (s)", "discharged mass (g)");
    plot.legend = SeriesLabelPosition::UpperLeft;
    plot.curves.push(Curve::new("screwdem", stats.iter().map(|r| (r[ts], r[ms] * 1e3)).collect()).styled(Style::Line));
    if let (Some((a, _)), Some(&(t0, _)), Some(&(t1, _))) = (fit_line(&window), window.first(), window.last()) {
        let w = rate.unwrap_or(0.0);
        plot.curves
            .push(Curve::new("fit", vec![(t0, (a + w * t0) * 1e3), (t1, (a + w * t1) * 1e3)]).styled(Style::Dashed));
        let mid = 0.5 * (t0 + t1);
        let m_mid = (a + w * mid) * 1e3;
        let b = w_15 * 1e3;
        plot.curves.push(
            Curve::new("Beverloo slope (k = 1.5)", vec![(t0, m_mid - b * (mid - t0)), (t1, m_mid + b * (t1 - mid))])
                .styled(Style::Dashed),
        );
    }
    plot.markers.push((GATE_OPENS, "gate opens".into()));
    if let Some(f) = ctx.figure("beverloo", &plot) {
        s.figures.push((
            f,
            "Discharged mass against time; the fitted slope and Beverloo's slope drawn through the window's midpoint."
                .into(),
        ));
    }
    s.notes.push(format!(
        "Bed before the gate opened: {} pellets, top of the bed (97th percentile of centre heights) at {:.1} mm; the bed height over the bin diameter is {:.2}.",
        bed.len(),
        top * 1e3,
        top / (2.0 * BIN_RADIUS)
    ));
    Ok(s)
}

fn check_repose(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "repose",
        "Angle of repose of the pellets",
        "2000 of the paper's pellets (3 mm HDPE, μ = 0.29 pellet–pellet, K1 = 375 N/m, e = 0.5) settle in a 30 mm tube \
         on a rough base (a layer of frozen pellets); the tube vanishes at 0.5 s and the column slumps into a heap. \
         The heap surface is the highest pellet top per radial bin (3 mm) and 45° sector, averaged over the sectors; \
         the angle is the slope of a straight-line fit of the surface between 15 % and 85 % of the heap's height above \
         its foot (the single layer of pellets spread over the base around it). \
         Reference: the paper (§2.5) says μ = 0.29 \"corresponds to an angle of repose of about 16°\" (it does not \
         say how that was measured). No rolling resistance, as in the paper.",
    );
    let name = "repose";
    s.runs.push(name.into());
    let summary = ctx.case(name, REPOSE, &[])?;
    let (h, rows) = read_csv(&ctx.run_dir(name).join("trajectory.csv"))?;
    let (ct, cx, cy, cz) = (column(&h, "t")?, column(&h, "x")?, column(&h, "y")?, column(&h, "z")?);
    let t_end = rows.iter().map(|r| r[ct]).fold(f64::NAN, f64::max);
    let heap: Vec<(f64, f64, f64)> =
        rows.iter().filter(|r| (r[ct] - t_end).abs() < 1e-9 && r[cy] > 0.0).map(|r| (r[cx], r[cy], r[cz])).collect();
    if heap.len() < 100 {
        return Err(format!("only {} pellets left on the base", heap.len()));
    }
    let (x0, z0) = (
        heap.iter().map(|p| p.0).sum::<f64>() / heap.len() as f64,
        heap.iter().map(|p| p.2).sum::<f64>() / heap.len() as f64,
    );
    const BIN: f64 = 0.003;
    const SECTORS: usize = 8;
    let nbins = 20;
    let mut top = vec![[f64::NAN; SECTORS]; nbins];
    for &(x, y, z) in &heap {
        let (dx, dz) = (x - x0, z - z0);
        let r = (dx * dx + dz * dz).sqrt();
        let k = (r / BIN) as usize;
        if k >= nbins {
            continue;
        }
        let sector = (((dz.atan2(dx) + std::f64::consts::PI) / (2.0 * std::f64::consts::PI) * SECTORS as f64) as usize)
            .min(SECTORS - 1);
        // The pellet's top above the base's top (base centres at y = 0, so both are y + R − R).
        let height = y;
        let t = &mut top[k][sector];
        if t.is_nan() || height > *t {
            *t = height;
        }
    }
    // Surface profile: sector-average of the highest pellet tops, where at least 6 sectors have one.
    let profile: Vec<(f64, f64)> = top
        .iter()
        .enumerate()
        .filter_map(|(k, t)| {
            let v: Vec<f64> = t.iter().copied().filter(|h| h.is_finite()).collect();
            (v.len() >= 6).then(|| ((k as f64 + 0.5) * BIN, mean(&v).unwrap_or(f64::NAN)))
        })
        .collect();
    // Fit between 15 % and 85 % of the heap's height above its foot (the single layer of
    // pellets that spreads over the base around the heap).
    let h_max = profile.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let h_min = profile.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let (lo, hi) = (h_min + 0.15 * (h_max - h_min), h_min + 0.85 * (h_max - h_min));
    let fit_points: Vec<(f64, f64)> = profile.iter().copied().filter(|p| p.1 >= lo && p.1 <= hi && p.0 > BIN).collect();
    let fit = fit_line(&fit_points);
    let angle = fit.map(|(_, b)| (-b).atan().to_degrees());
    let ke = num(&summary, "kinetic_energy_j");
    let row = Row::new("angle of repose", "about 16°", "Moysey & Thompson 2005, §2.5").tol("±4°");
    s.rows.push(match angle {
        Some(a) if fit_points.len() >= 3 => row
            .ours(format!(
                "{a:.1}° (fit over {} bins, r = {:.0}–{:.0} mm)",
                fit_points.len(),
                fit_points[0].0 * 1e3,
                fit_points[fit_points.len() - 1].0 * 1e3
            ))
            .diff(format!("{:+.1}°", a - 16.0))
            .verdict(Verdict::of((a - 16.0).abs() <= 4.0)),
        _ => row.ours("the heap surface could not be fitted"),
    });
    s.rows.push(
        Row::new("heap at rest at the end", "kinetic energy ≪ one pellet dropped by its diameter (4e-7 J)", "—")
            .ours(format!("{} J, {} pellets on the base", ke.map_or("—".into(), |e| format!("{e:.1e}")), heap.len()))
            .tol("< 1e-7 J")
            .verdict(ke.map_or(Verdict::NotMeasured, |e| Verdict::of(e < 1e-7))),
    );
    let mut plot = LinePlot::new(
        "Heap surface (column collapse, 2000 pellets)",
        "distance from the heap axis r (mm)",
        "surface height (mm)",
    );
    plot.curves.push(Curve::new("screwdem surface", profile.iter().map(|p| (p.0 * 1e3, p.1 * 1e3)).collect()));
    if let (Some((a, b)), Some(first), Some(last)) = (fit, fit_points.first(), fit_points.last()) {
        let (r0, r1) = (first.0, last.0);
        plot.curves.push(
            Curve::new(
                format!("fit: {:.1}°", angle.unwrap_or(f64::NAN)),
                vec![(r0 * 1e3, (a + b * r0) * 1e3), (r1 * 1e3, (a + b * r1) * 1e3)],
            )
            .styled(Style::Dashed),
        );
        let rm = 0.5 * (r0 + r1);
        let hm = a + b * rm;
        let s16 = 16f64.to_radians().tan();
        plot.curves.push(
            Curve::new(
                "16° (paper)",
                vec![(r0 * 1e3, (hm + s16 * (rm - r0)) * 1e3), (r1 * 1e3, (hm - s16 * (r1 - rm)) * 1e3)],
            )
            .styled(Style::Dashed),
        );
    }
    if let Some(f) = ctx.figure("repose", &plot) {
        s.figures
            .push((f, "Heap surface height against distance from its axis, the fitted slope and a 16° line.".into()));
    }
    s.notes.push(
        "Column collapse gives a heap that has run out dynamically; a slowly poured heap can stand a few degrees steeper. \
         Monodisperse spheres on a square lattice base can order locally, which also steepens the heap a little."
            .into(),
    );
    Ok(s)
}

/// Key figures of an extruder or screw-section summary.
#[derive(Clone, Debug, Default)]
struct Figures {
    cross_lab: Option<f64>,
    cross_spread: Option<f64>,
    down_adv_lab: Option<f64>,
    down_ret_lab: Option<f64>,
    down_mid_lab: Option<f64>,
    down_mid_spread_lab: Option<f64>,
    down_adv_screw: Option<f64>,
    down_ret_screw: Option<f64>,
    down_mid_screw: Option<f64>,
    coordination: Option<f64>,
    coordination_pp: Option<f64>,
    above_8: Option<f64>,
    torque: Option<f64>,
    throughput: Option<f64>,
}

/// Reads one key figure.
type Getter = fn(&Figures) -> Option<f64>;

fn figures(v: &Value) -> Figures {
    let x: Vec<f64> = nums(v, "velocity.x_bins").into_iter().map(|x| x.unwrap_or(f64::NAN)).collect();
    let profile = |path: &str| -> Vec<(f64, f64)> {
        x.iter().zip(nums(v, path)).filter_map(|(x, m)| m.map(|m| (*x, m))).collect()
    };
    let middle =
        |p: &[(f64, f64)]| -> Vec<f64> { p.iter().filter(|(x, _)| *x >= 0.3 && *x <= 0.7).map(|q| q.1).collect() };
    let spread = |v: &[f64]| -> Option<f64> {
        (!v.is_empty()).then(|| {
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
        })
    };
    let cross = profile("velocity.lab.cross.mean");
    let down = profile("velocity.lab.down.mean");
    let down_s = profile("velocity.screw.down.mean");
    let cross_values: Vec<f64> = cross.iter().map(|p| p.1).collect();
    let hist = nums(v, "coordination.histogram_with_walls");
    Figures {
        cross_lab: mean(&cross_values),
        cross_spread: spread(&cross_values),
        down_adv_lab: down.first().map(|p| p.1),
        down_ret_lab: down.last().map(|p| p.1),
        down_mid_lab: mean(&middle(&down)),
        down_mid_spread_lab: spread(&middle(&down)),
        down_adv_screw: down_s.first().map(|p| p.1),
        down_ret_screw: down_s.last().map(|p| p.1),
        down_mid_screw: mean(&middle(&down_s)),
        coordination: num(v, "coordination.mean_with_walls"),
        coordination_pp: num(v, "coordination.mean"),
        above_8: (!hist.is_empty()).then(|| hist.iter().skip(9).map(|h| h.unwrap_or(0.0)).sum()),
        torque: num(v, "screw.torque_n_m.mean"),
        throughput: num(v, "throughput.kg_per_h.mean"),
    }
}

/// Overrides of the periodic section: (duration, averaging start) quick or full.
fn section_sets(ctx: &Ctx, extra: &[&str]) -> Vec<String> {
    let (duration, from) = if ctx.quick { (1.2, 0.6) } else { (6.0, 2.0) };
    let mut v = vec![
        format!("time.duration={duration}"),
        format!("probes.average_from={from}"),
        "probes.velocity.thickness=1.0".to_string(),
        "output.vtk.interval=0.6".to_string(),
    ];
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

/// The velocity-profile, coordination rows of one case (`label` names it), shared by the
/// periodic section and the whole machine.
fn profile_rows(s: &mut Section, f: &Figures, label: &str, restricted: bool) {
    let source = "Moysey & Thompson 2005, §3.3 and Fig. 8";
    let row =
        Row::new(format!("{label}: cross-channel V_x/V_b, lab frame, mean over x*"), "0.28, flat", source).tol("±0.05");
    s.rows.push(match f.cross_lab {
        Some(c) => {
            row.ours(format!("{c:.3}")).diff(format!("{:+.3}", c - 0.28)).verdict(Verdict::of((c - 0.28).abs() <= 0.05))
        }
        None => row,
    });
    let row = Row::new(
        format!("{label}: cross-channel flatness (max − min over x*)"),
        "flat (\"constant across the channel\")",
        source,
    )
    .tol("≤ 0.10");
    s.rows.push(match f.cross_spread {
        Some(c) => row.ours(format!("{c:.3}")).diff(format!("{c:.3}")).verdict(Verdict::of(c <= 0.10)),
        None => row,
    });
    let shape = |adv: Option<f64>, mid: Option<f64>, ret: Option<f64>| -> Option<(bool, String)> {
        let (a, m, r) = (adv?, mid?, ret?);
        Some((
            a > 0.0 && r < 0.0 && r.abs() < a.abs(),
            format!("advancing {a:+.3}, middle {m:+.3}, retreating {r:+.3}"),
        ))
    };
    let reference = "positive at the advancing face, negative (smaller) at the retreating face, flat between";
    let lab = shape(f.down_adv_lab, f.down_mid_lab, f.down_ret_lab);
    let screw = shape(f.down_adv_screw, f.down_mid_screw, f.down_ret_screw);
    let row = Row::new(format!("{label}: down-channel V_z/V_b shape, lab frame"), reference, source)
        .tol("signs and |retreating| < |advancing|");
    s.rows.push(match &lab {
        Some((ok, text)) => {
            row.ours(text.clone()).diff(if *ok { "same shape" } else { "different shape" }).verdict(Verdict::of(*ok))
        }
        None => row,
    });
    let row = Row::new(format!("{label}: down-channel V_z/V_b shape, screw frame"), reference, source)
        .tol("signs and |retreating| < |advancing|");
    s.rows.push(match &screw {
        Some((ok, text)) => {
            row.ours(text.clone()).diff(if *ok { "same shape" } else { "different shape" }).verdict(Verdict::of(*ok))
        }
        None => row,
    });
    let row = Row::new(format!("{label}: down-channel flatness between x* = 0.3 and 0.7, lab frame"), "flat", source)
        .tol("max − min ≤ 0.10");
    s.rows.push(match f.down_mid_spread_lab {
        Some(c) => row.ours(format!("{c:.3}")).diff(format!("{c:.3}")).verdict(Verdict::of(c <= 0.10)),
        None => row,
    });
    let (target, tol, top, above) =
        if restricted { (5.0, 1.0, "up to 10", 10) } else { (4.0, 1.0, "virtually none above 8", 8) };
    let source = "Moysey & Thompson 2005, §3.2 and Fig. 6";
    let row = Row::new(format!("{label}: mean coordination (pellets and walls)"), format!("≈ {target}"), source)
        .tol(format!("±{tol}"));
    s.rows.push(match f.coordination {
        Some(c) => row
            .ours(format!("{c:.2} (pellet–pellet only {})", opt(f.coordination_pp, 2)))
            .diff(format!("{:+.2}", c - target))
            .verdict(Verdict::of((c - target).abs() <= tol)),
        None => row,
    });
    if !restricted {
        let row =
            Row::new(format!("{label}: fraction of pellets with more than {above} contacts"), top, source).tol("< 2 %");
        s.rows.push(match f.above_8 {
            Some(a) => row
                .ours(format!("{:.2} %", 100.0 * a))
                .diff(format!("{:.2} %", 100.0 * a))
                .verdict(Verdict::of(a < 0.02)),
            None => row,
        });
    }
}

/// Velocity-profile and coordination-histogram figures of one summary.
fn profile_figures(ctx: &Ctx, s: &mut Section, v: &Value, stem: &str, label: &str) {
    let x: Vec<f64> = nums(v, "velocity.x_bins").into_iter().map(|x| x.unwrap_or(f64::NAN)).collect();
    let curve = |name: &str, path: &str| -> Curve {
        let pts = x.iter().zip(nums(v, &format!("{path}.mean"))).map(|(x, m)| (*x, m.unwrap_or(f64::NAN))).collect();
        let err = nums(v, &format!("{path}.std")).into_iter().map(|e| e.unwrap_or(f64::NAN)).collect();
        Curve::new(name, pts).with_errors(err)
    };
    for (comp, title) in [("cross", "cross-channel"), ("down", "down-channel")] {
        let mut plot = LinePlot::new(
            format!("{label}: {title} velocity"),
            "x* (advancing 0 → retreating 1)",
            format!("V_{}/V_b", if comp == "cross" { "x" } else { "z" }),
        );
        plot.y_from_zero = true;
        plot.curves.push(curve("lab frame", &format!("velocity.lab.{comp}")));
        plot.curves.push(curve("screw frame", &format!("velocity.screw.{comp}")));
        if comp == "cross" {
            plot.curves.push(Curve::new("paper 0.28", vec![(0.0, 0.28), (1.0, 0.28)]).styled(Style::Dashed));
        }
        plot.legend = SeriesLabelPosition::LowerRight;
        if let Some(f) = ctx.figure(&format!("{stem}_{comp}"), &plot) {
            s.figures.push((f, format!("{label}: {title} velocity over V_b = πDN against x*, lab and screw frames; error bars are the standard deviation of the pellet samples.")));
        }
    }
    let hist = |p: &str| BarGroup {
        name: p.to_string(),
        values: nums(v, p).into_iter().map(|h| h.unwrap_or(f64::NAN)).collect(),
    };
    let mut pp = hist("coordination.histogram");
    pp.name = "pellet–pellet".into();
    let mut all = hist("coordination.histogram_with_walls");
    all.name = "pellets and walls".into();
    let chart = BarChart {
        title: format!("{label}: coordination number"),
        x_label: "contacts per pellet".into(),
        y_label: "fraction of pellets".into(),
        groups: vec![pp, all],
    };
    if let Some(f) = ctx.figure(&format!("{stem}_coordination"), &chart) {
        s.figures.push((
            f,
            format!("{label}: distribution of simultaneous contacts per pellet (the last bin holds 15 or more)."),
        ));
    }
}

fn check_screw_section(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "screw-section",
        "Periodic screw section: velocity profiles and coordination",
        "The `screw-section` preset (three leads of the paper's screw, periodic along z, 55 % fill, 100 rpm, dt 4.72e-5 s) \
         stands in for the fully developed channel of the paper's open-discharge case. The mixing-cup velocity slab is \
         1 D thick (the section is uniform along z), averaged over the second half of the run. Velocities over \
         V_b = πDN in both frames. Which frame the paper plots is not stated: its cross-channel velocity, 0.28 \"constant \
         across the channel\" and \"exclusively toward the retreating flight\", can only be the lab frame (in the screw \
         frame pellets cannot cross the flights, so the depth-averaged cross-channel velocity is near zero, and a pellet \
         carried with the screw has lab cross-channel speed ω·r·sin φ(r)/V_b = 0.28–0.30 from root to tip). We take the \
         lab frame as the paper's and report the screw frame beside it.",
    );
    let name = "screw-section";
    s.runs.push(name.into());
    let v = ctx.case(name, SCREW_SECTION, &section_sets(ctx, &[]))?;
    let f = figures(&v);
    profile_rows(&mut s, &f, "section", false);
    s.notes.push(format!(
        "Fill 0.55 of the channel volume is set by the preset, not found by the flow; the paper's open-discharge channel \
         fills itself from the hopper. Drive torque {} N·m. Velocity samples: {}.",
        opt(f.torque, 4),
        opt(num(&v, "velocity.samples"), 0)
    ));
    s.notes.push(
        "The two frames differ by the screw's own motion: screw-frame down-channel = lab-frame down-channel + \
         ω·r·cos φ(r)/V_b (≈ 0.74 at mid-depth), cross-channel screw = lab − ω·r·sin φ(r)/V_b; so a shape that is \
         positive at one face and negative at the other can appear in at most one of them."
            .into(),
    );
    profile_figures(ctx, &mut s, &v, "section", "periodic section");
    Ok(s)
}

fn check_numerics(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "numerics",
        "Numerical quality: halved time step and another seed",
        "The periodic section of the previous check run again with the time step halved (2.36e-5 s, about 13 steps \
         per pellet–pellet contact instead of 6.7) and with another seed (a different random fill). A figure is \
         converged in the time step when halving dt moves it by no more than twice what changing the seed moves it \
         (the statistical noise of the run), or by less than 5 % of its value.",
    );
    let base = ctx.case("screw-section", SCREW_SECTION, &section_sets(ctx, &[]))?;
    let half = ctx.case("screw-section-dt-half", SCREW_SECTION, &section_sets(ctx, &["time.dt=2.36e-5"]))?;
    let seed = ctx.case("screw-section-seed-4", SCREW_SECTION, &section_sets(ctx, &["seed=4"]))?;
    s.runs = vec!["screw-section".into(), "screw-section-dt-half".into(), "screw-section-seed-4".into()];
    let (fb, fh, fs) = (figures(&base), figures(&half), figures(&seed));
    let items: [(&str, Getter, f64); 7] = [
        ("cross-channel V_x/V_b (lab, mean)", |f| f.cross_lab, 0.01),
        ("down-channel V_z/V_b at the advancing face (lab)", |f| f.down_adv_lab, 0.01),
        ("down-channel V_z/V_b at the retreating face (lab)", |f| f.down_ret_lab, 0.01),
        ("down-channel V_z/V_b mid-channel (screw)", |f| f.down_mid_screw, 0.01),
        ("mean coordination (with walls)", |f| f.coordination, 0.05),
        ("fraction with more than 8 contacts", |f| f.above_8, 0.002),
        ("drive torque (N·m)", |f| f.torque, 1e-4),
    ];
    let mut table = String::from(
        "| figure | dt 4.72e-5, seed 3 | dt 2.36e-5 | Δ (dt/2) | seed 4 | Δ (seed) |\n|---|---|---|---|---|---|\n",
    );
    for (label, get, floor) in items {
        let (b, h, sd) = (get(&fb), get(&fh), get(&fs));
        let row = Row::new(format!("{label}: halving dt"), "converged: |Δdt| ≤ max(2|Δseed|, 5 %)", "this suite");
        let _ = writeln!(
            table,
            "| {label} | {} | {} | {} | {} | {} |",
            opt(b, 4),
            opt(h, 4),
            opt(h.zip(b).map(|(h, b)| h - b), 4),
            opt(sd, 4),
            opt(sd.zip(b).map(|(x, b)| x - b), 4)
        );
        s.rows.push(match (b, h, sd) {
            (Some(b), Some(h), Some(sd)) => {
                let (dh, ds) = ((h - b).abs(), (sd - b).abs());
                let allowed = (2.0 * ds).max(0.05 * b.abs()).max(floor);
                row.ours(format!("base {b:.4}, dt/2 {h:.4}, seed 4 {sd:.4}"))
                    .diff(format!("Δdt {:+.4}, Δseed {:+.4}", h - b, sd - b))
                    .tol(format!("|Δdt| ≤ {allowed:.4}"))
                    .verdict(Verdict::of(dh <= allowed))
            }
            _ => row,
        });
    }
    s.notes.push(format!("All three runs, side by side:\n\n{table}"));
    Ok(s)
}

// ---------------------------------------------------------------------------------------------
// Full-suite checks (the paper's whole machine)

/// Time step for a screw speed: the paper's below 200 rpm, scaled down with the flight speed above.
fn dt_for(rpm: f64) -> f64 {
    if rpm <= 200.0 { PAPER_DT } else { PAPER_DT * 200.0 / rpm }
}

/// Duration of a whole-machine case: 20 s as in the paper, 30 s at 50 rpm (so that the tracers
/// tagged at 6 s reach 4 D), 10 s above 200 rpm (still over 60 revolutions; the time step is smaller).
fn duration_for(rpm: f64) -> f64 {
    if rpm < 75.0 {
        30.0
    } else if rpm > 200.0 {
        10.0
    } else {
        20.0
    }
}

/// Runs (once) the paper's machine with `exit` ("open" or "restricted") at `rpm`; `tag` and
/// `extra` make variants. Returns (case name, summary).
fn paper_case(ctx: &mut Ctx, exit: &str, rpm: f64, tag: &str, extra: &[String]) -> Result<(String, Value), String> {
    let name = format!("{exit}-{rpm}{}{tag}", if tag.is_empty() { "" } else { "-" });
    let base = if exit == "open" { OPEN } else { RESTRICTED };
    let duration = duration_for(rpm);
    let from = (duration * 0.3).min(6.0);
    let mut sets = vec![
        format!("operation.screw_rpm={rpm}"),
        format!("time.dt={:e}", dt_for(rpm)),
        format!("time.duration={duration}"),
        format!("probes.average_from={from}"),
        format!("probes.rtd.inject_at={from}"),
    ];
    sets.extend(extra.iter().cloned());
    let v = ctx.case(&name, base, &sets)?;
    Ok((name, v))
}

const PAPER_SPEEDS: [f64; 4] = [50.0, 75.0, 100.0, 125.0];

fn histogram_curve(v: &Value, name: &str) -> Curve {
    let pts = nums(v, "coordination.histogram_with_walls")
        .into_iter()
        .enumerate()
        .map(|(k, h)| (k as f64, h.unwrap_or(f64::NAN)))
        .collect();
    Curve::new(name, pts)
}

fn check_coordination(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "coordination",
        "Coordination number, open and restricted, 100 rpm (paper Fig. 6)",
        "Simultaneous contacts per pellet (pellets and walls together, the paper's \"total number of simultaneous \
         contacts\") over s = 2–4 D of the whole machine, averaged over the steady window.",
    );
    let (open_name, open) = paper_case(ctx, "open", 100.0, "", &[])?;
    let (res_name, res) = paper_case(ctx, "restricted", 100.0, "", &[])?;
    s.runs = vec![open_name, res_name];
    let (fo, fr) = (figures(&open), figures(&res));
    let source = "Moysey & Thompson 2005, §3.2, Fig. 6";
    for (label, f, target) in [("open", &fo, 4.0), ("restricted", &fr, 5.0)] {
        let row = Row::new(format!("{label}: mean coordination"), format!("≈ {target}"), source).tol("±1");
        s.rows.push(match f.coordination {
            Some(c) => row
                .ours(format!("{c:.2} (pellet–pellet {})", opt(f.coordination_pp, 2)))
                .diff(format!("{:+.2}", c - target))
                .verdict(Verdict::of((c - target).abs() <= 1.0)),
            None => row,
        });
    }
    let row = Row::new("open: fraction with more than 8 contacts", "virtually none", source).tol("< 2 %");
    s.rows.push(match fo.above_8 {
        Some(a) => row.ours(format!("{:.2} %", 100.0 * a)).verdict(Verdict::of(a < 0.02)),
        None => row,
    });
    let hist = nums(&res, "coordination.histogram_with_walls");
    let largest = hist.iter().enumerate().filter(|(_, h)| h.unwrap_or(0.0) >= 0.01).map(|(k, _)| k).max();
    let row =
        Row::new("restricted: largest count held by ≥ 1 % of pellets", "\"a significant portion … up to ten\"", source)
            .tol("9–11");
    s.rows.push(match largest {
        Some(k) => {
            row.ours(format!("{k}")).diff(format!("{:+}", k as i64 - 10)).verdict(Verdict::of((9..=11).contains(&k)))
        }
        None => row,
    });
    let row = Row::new("restricted − open mean", "≈ +1 (compaction adds contacts)", source).tol("> 0");
    s.rows.push(match (fo.coordination, fr.coordination) {
        (Some(o), Some(r)) => row.ours(format!("{:+.2}", r - o)).verdict(Verdict::of(r > o)),
        _ => row,
    });
    let mut plot =
        LinePlot::new("Coordination number, 100 rpm", "contacts per pellet (pellets and walls)", "fraction of pellets");
    plot.curves = vec![histogram_curve(&open, "open"), histogram_curve(&res, "restricted")];
    if let Some(f) = ctx.figure("coordination_100rpm", &plot) {
        s.figures
            .push((f, "Distribution of contacts per pellet at 100 rpm, open and restricted (paper Fig. 6).".into()));
    }
    Ok(s)
}

fn check_coordination_speed(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "coordination-speed",
        "Coordination shift with screw speed, open discharge (paper Fig. 7)",
        "The open machine at 50, 100, 200, 400, 700 and 1120 rpm. Above 200 rpm the time step shrinks in proportion \
         to the speed (4.72e-5·200/N s: the flight moves the same distance per step as at 200 rpm) and the run lasts \
         10 s (over 60 revolutions).",
    );
    let mut means = Vec::new();
    let mut plot = LinePlot::new(
        "Coordination number against screw speed, open",
        "contacts per pellet (pellets and walls)",
        "fraction of pellets",
    );
    for rpm in [50.0, 100.0, 200.0, 400.0, 700.0, 1120.0] {
        match paper_case(ctx, "open", rpm, "", &[]) {
            Ok((name, v)) => {
                s.runs.push(name);
                let f = figures(&v);
                plot.curves.push(histogram_curve(&v, &format!("{rpm} rpm")));
                means.push((rpm, f.coordination, nums(&v, "coordination.histogram_with_walls")));
            }
            Err(e) => s.notes.push(format!("{rpm} rpm: {e}")),
        }
    }
    let source = "Moysey & Thompson 2005, §3.2, Fig. 7";
    let text: Vec<String> = means.iter().map(|(r, c, _)| format!("{r}: {}", opt(*c, 2))).collect();
    let series: Vec<f64> = means.iter().filter_map(|m| m.1).collect();
    let monotone = series.len() >= 3 && series.windows(2).all(|w| w[1] <= w[0] + 0.1);
    s.rows.push(
        Row::new("mean coordination against speed", "shifts to fewer contacts as speed rises", source)
            .ours(text.join(", "))
            .tol("each speed ≤ the slower one + 0.1")
            .verdict(if series.len() >= 3 { Verdict::of(monotone) } else { Verdict::NotMeasured }),
    );
    let row = Row::new("1120 rpm: most common contact count", "1 (\"binary collisions\")", source).tol("1");
    s.rows.push(match means.iter().find(|m| m.0 == 1120.0) {
        Some((_, _, h)) if !h.is_empty() => {
            let mode = h
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.unwrap_or(0.0).total_cmp(&b.1.unwrap_or(0.0)))
                .map_or(0, |m| m.0);
            row.ours(format!("{mode}")).verdict(Verdict::of(mode == 1))
        }
        _ => row,
    });
    if let Some(f) = ctx.figure("coordination_speed", &plot) {
        s.figures.push((f, "Distribution of contacts per pellet at each speed (paper Fig. 7).".into()));
    }
    Ok(s)
}

fn check_velocity(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "velocity",
        "Velocity profiles at 2.5 D, whole machine (paper Fig. 8)",
        "Mixing-cup cross- and down-channel velocity at s = 2.5 D over V_b, open and restricted at 100 rpm, and the \
         cross-channel ratio across 50–125 rpm (open). Frames as in the `screw-section` check (the paper's is the lab frame).",
    );
    for exit in ["open", "restricted"] {
        let (name, v) = paper_case(ctx, exit, 100.0, "", &[])?;
        s.runs.push(name);
        let f = figures(&v);
        profile_rows(&mut s, &f, &format!("{exit} 100 rpm"), exit == "restricted");
        s.rows.retain(|r| !r.quantity.contains("coordination") && !r.quantity.contains("contacts"));
        profile_figures(ctx, &mut s, &v, &format!("velocity_{exit}"), &format!("{exit}, 100 rpm, 2.5 D"));
    }
    let mut ratios = Vec::new();
    for rpm in PAPER_SPEEDS {
        if let Ok((name, v)) = paper_case(ctx, "open", rpm, "", &[]) {
            if !s.runs.contains(&name) {
                s.runs.push(name);
            }
            if let Some(c) = figures(&v).cross_lab {
                ratios.push((rpm, c));
            }
        }
    }
    let values: Vec<f64> = ratios.iter().map(|r| r.1).collect();
    let spread =
        values.iter().copied().fold(f64::NEG_INFINITY, f64::max) - values.iter().copied().fold(f64::INFINITY, f64::min);
    s.rows.push(
        Row::new(
            "open: cross-channel ratio against speed, 50–125 rpm",
            "0.28 at every speed",
            "Moysey & Thompson 2005, §3.3",
        )
        .ours(ratios.iter().map(|(r, c)| format!("{r}: {c:.3}")).collect::<Vec<_>>().join(", "))
        .diff(format!("spread {spread:.3}"))
        .tol("spread ≤ 0.05")
        .verdict(if values.len() >= 3 { Verdict::of(spread <= 0.05) } else { Verdict::NotMeasured }),
    );
    Ok(s)
}

fn check_throughput(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "throughput",
        "Throughput against Darnell–Mol, 50–125 rpm",
        "Steady discharge rate of the whole machine (second part of the run) against the Darnell–Mol plug-flow \
         prediction for the same geometry and friction at ρ_b = 0.55 × 945 kg/m³ (REFERENCES.md §C). Plug flow \
         assumes a full, compacted channel and a rigid plug; a gravity-fed DEM channel is looser, so we expect to be \
         below it (Brüning & Schöppner, Polymers 14 (2022) 256). Plug theory and the paper (§3.3) predict a constant \
         specific throughput G/N.",
    );
    let mut plot = LinePlot::new("Specific throughput", "screw speed (rpm)", "G/N (kg/h per rpm)");
    for exit in ["open", "restricted"] {
        let mut points = Vec::new();
        let mut errors = Vec::new();
        let mut dm = Vec::new();
        for rpm in PAPER_SPEEDS {
            let Ok((name, v)) = paper_case(ctx, exit, rpm, "", &[]) else { continue };
            s.runs.push(name);
            let (g, sd, plug) = (
                num(&v, "throughput.kg_per_h.mean"),
                num(&v, "throughput.kg_per_h.std"),
                num(&v, "throughput.darnell_mol_kg_per_h"),
            );
            if let (Some(g), Some(p)) = (g, plug) {
                points.push((rpm, g / rpm));
                errors.push(sd.unwrap_or(0.0) / rpm);
                dm.push((rpm, p / rpm));
                s.rows.push(
                    Row::new(
                        format!("{exit} {rpm} rpm: G"),
                        format!("below Darnell–Mol {p:.1} kg/h"),
                        "Darnell & Mol 1956 (Tadmor–Klein form)",
                    )
                    .ours(format!("{g:.1} ± {} kg/h", opt(sd, 1)))
                    .diff(pct(g, p))
                    .tol("G < G_DM")
                    .verdict(Verdict::of(g < p)),
                );
            } else {
                s.rows.push(
                    Row::new(format!("{exit} {rpm} rpm: G"), "below Darnell–Mol", "Darnell & Mol 1956")
                        .ours("not measured: no steady discharge (see the run's warnings)"),
                );
            }
        }
        let sp: Vec<f64> = points.iter().filter(|p| p.0 <= 100.0).map(|p| p.1).collect();
        if let Some(m) = mean(&sp).filter(|_| sp.len() >= 2) {
            let spread = (sp.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - sp.iter().copied().fold(f64::INFINITY, f64::min))
                / m;
            s.rows.push(
                Row::new(
                    format!("{exit}: specific throughput over 50–100 rpm"),
                    "constant",
                    "Darnell & Mol 1956; Moysey & Thompson 2005 §3.3",
                )
                .ours(points.iter().map(|(r, g)| format!("{r}: {g:.3}")).collect::<Vec<_>>().join(", "))
                .diff(format!("(max − min)/mean {:.1} %", 100.0 * spread))
                .tol("≤ 15 %")
                .verdict(Verdict::of(spread <= 0.15)),
            );
        }
        plot.curves.push(Curve::new(format!("screwdem, {exit}"), points).with_errors(errors));
        if exit == "open" {
            plot.curves.push(Curve::new("Darnell–Mol (ρ_b = 520)", dm).styled(Style::Dashed));
        }
    }
    if let Some(f) = ctx.figure("specific_throughput", &plot) {
        s.figures.push((
            f,
            "Specific throughput G/N against speed; error bars: the standard deviation of the discharge rate.".into(),
        ));
    }
    Ok(s)
}

/// (plane s/D, bins x*, mean kPa) of each pressure profile.
fn pressure_profiles(v: &Value) -> Vec<(f64, Vec<(f64, f64)>)> {
    at(v, "pressure_kpa")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .map(|p| {
                    let x = nums(p, "x_bins");
                    let m = nums(p, "mean");
                    let pts = x.iter().zip(m).filter_map(|(x, m)| Some(((*x)?, m?))).collect();
                    (num(p, "plane_s_d").unwrap_or(f64::NAN), pts)
                })
                .collect()
        })
        .unwrap_or_default()
}

fn check_pressure(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "pressure",
        "Pressure along the barrel (paper Fig. 5)",
        "Barrel-top transducer (6 mm face, our choice) at s = 3, 4, 5 D, sampled 10 times per revolution and binned \
         by the cross-channel position of the channel under it, 100 rpm. The torpedo gap (4.5 mm) is our choice: the \
         paper sized it for about 15 kPa without giving it (see the `sensitivity` check).",
    );
    let (rn, res) = paper_case(ctx, "restricted", 100.0, "", &[])?;
    let (on, open) = paper_case(ctx, "open", 100.0, "", &[])?;
    s.runs = vec![rn, on];
    let source = "Moysey & Thompson 2005, §3.1, Fig. 5";
    let peak = |pts: &[(f64, f64)]| pts.iter().map(|p| p.1).fold(f64::NAN, f64::max);
    let rp = pressure_profiles(&res);
    // Planes without samples (no pellets under the transducer yet) are left out.
    let peaks: Vec<(f64, f64)> = rp.iter().map(|(z, p)| (*z, peak(p))).filter(|p| p.1.is_finite()).collect();
    let text = peaks.iter().map(|(z, p)| format!("{z} D: {p:.1} kPa")).collect::<Vec<_>>().join(", ");
    let last = peaks.last().filter(|p| rp.last().is_some_and(|q| q.0 == p.0)).map(|p| p.1);
    s.rows.push(
        Row::new("restricted: mid-channel pressure at 5 D", "order 15 kPa", source)
            .ours(text.clone())
            .diff(last.map_or("—".into(), |p| pct(p, 15.0)))
            .tol("5–50 kPa (order of magnitude)")
            .verdict(last.map_or(Verdict::NotMeasured, |p| Verdict::of((5.0..=50.0).contains(&p)))),
    );
    let rising = peaks.len() >= 3 && peaks.windows(2).all(|w| w[1].1 > w[0].1);
    s.rows.push(
        Row::new("restricted: rising along z", "rises exponentially toward the exit", source)
            .ours(text)
            .tol("p(3 D) < p(4 D) < p(5 D)")
            .verdict(if peaks.len() >= 3 { Verdict::of(rising) } else { Verdict::NotMeasured }),
    );
    if peaks.len() >= 3 && rising {
        let (r1, r2) = (peaks[1].1 / peaks[0].1, peaks[2].1 / peaks[1].1);
        s.rows.push(
            Row::new("restricted: exponential (equal ratios per D)", "p(4)/p(3) ≈ p(5)/p(4) > 1", source)
                .ours(format!("{r1:.2}, {r2:.2}"))
                .diff(format!("ratio of ratios {:.2}", r2 / r1))
                .tol("both > 1, within a factor 2 of each other")
                .verdict(Verdict::of(r1 > 1.0 && r2 > 1.0 && (r2 / r1) < 2.0 && (r1 / r2) < 2.0)),
        );
    }
    for (z, pts) in &rp {
        if pts.len() < 4 {
            continue;
        }
        let edge = 0.5 * (pts[0].1 + pts[pts.len() - 1].1);
        let max = peak(pts);
        s.rows.push(
            Row::new(
                format!("restricted {z} D: pressure near the flights"),
                "close to zero, maximal mid-channel",
                source,
            )
            .ours(format!("edges {edge:.2} kPa, peak {max:.2} kPa"))
            .diff(format!("edge/peak {:.2}", edge / max))
            .tol("edge/peak ≤ 0.3")
            .verdict(Verdict::of(edge <= 0.3 * max)),
        );
    }
    let op = pressure_profiles(&open);
    let open_peak = op.iter().map(|(_, p)| peak(p)).fold(f64::NAN, f64::max);
    s.rows.push(
        Row::new("open: pressure", "very close to zero", source)
            .ours(format!("largest bin {open_peak:.2} kPa"))
            .tol("< 25 % of the restricted peak")
            .verdict(match last {
                Some(r) if open_peak.is_finite() => Verdict::of(open_peak < 0.25 * r),
                _ => Verdict::NotMeasured,
            }),
    );
    let mut plot =
        LinePlot::new("Barrel-top pressure, 100 rpm", "x* of the channel under the transducer", "pressure (kPa)");
    for (label, profiles) in [("restricted", &rp), ("open", &op)] {
        for (z, pts) in profiles.iter() {
            let mut c = Curve::new(format!("{label} {z} D"), pts.clone());
            if label == "open" {
                c = c.styled(Style::Dashed);
            }
            plot.curves.push(c);
        }
    }
    if let Some(f) = ctx.figure("pressure", &plot) {
        s.figures.push((f, "Cross-channel pressure profiles at 3, 4 and 5 D (paper Fig. 5).".into()));
    }
    Ok(s)
}

/// The RTD of one injection at one plane, rebuilt from the summary.
fn rtd_of(v: &Value, injection: &str, plane: f64) -> Option<Rtd> {
    let list = at(v, "rtd")?.as_array()?;
    let e = list.iter().find(|e| {
        e.get("injection").and_then(Value::as_str) == Some(injection)
            && num(e, "plane_s_d").is_some_and(|p| (p - plane).abs() < 1e-6)
    })?;
    let mean = num(e, "mean_residence_time_s")?;
    let lambda: Vec<f64> = nums(e, "lambda").into_iter().flatten().collect();
    let cumulative: Vec<f64> = nums(e, "F").into_iter().flatten().collect();
    (!lambda.is_empty() && lambda.len() == cumulative.len()).then(|| Rtd {
        mean,
        times: lambda.iter().map(|l| l * mean).collect(),
        lambda,
        cumulative,
    })
}

fn check_rtd(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "rtd",
        "Residence time distributions (paper Figs. 9–10)",
        "Cumulative RTD F(λ) of tracers tagged at 6 s (a layer in the feed throat, and the pellets in the channel just \
         beyond the opening), at the planes s = 0–4 D. Mixedness is measured by the Kolmogorov–Smirnov distance to the \
         perfectly mixed F = 1 − e^{−λ} (`screwdem::measure::rtd::distance_to`): smaller is more mixed.",
    );
    let source9 = "Moysey & Thompson 2005, §3.4, Fig. 9";
    let source10 = "Moysey & Thompson 2005, §3.4, Fig. 10";
    let (rn, res) = paper_case(ctx, "restricted", 100.0, "", &[])?;
    s.runs.push(rn);
    let ks: Vec<(f64, f64)> = (0..=4)
        .filter_map(|p| rtd_of(&res, "feed_throat", p as f64).map(|r| (p as f64, distance_to(&r, perfect_mixing))))
        .collect();
    let row = Row::new(
        "restricted 100 rpm, feed-throat tracer: KS distance to perfect mixing at 0 → 4 D",
        "falls downstream (more mixed)",
        source9,
    )
    .tol("KS(4 D) < KS(0 D)");
    s.rows.push(match (ks.first(), ks.last()) {
        (Some(a), Some(b)) if ks.len() >= 2 => row
            .ours(ks.iter().map(|(p, k)| format!("{p} D: {k:.3}")).collect::<Vec<_>>().join(", "))
            .diff(format!("{:+.3}", b.1 - a.1))
            .verdict(Verdict::of(b.1 < a.1)),
        _ => row,
    });
    let mut plot = LinePlot::new("Cumulative RTD, restricted, 100 rpm, feed-throat tracer", "λ = t/t̄", "F(λ)");
    plot.legend = SeriesLabelPosition::LowerRight;
    plot.x_range = Some(0.0..2.5);
    for p in 0..=4 {
        if let Some(r) = rtd_of(&res, "feed_throat", p as f64) {
            plot.curves.push(
                Curve::new(format!("{p} D"), r.lambda.iter().copied().zip(r.cumulative.iter().copied()).collect())
                    .styled(Style::Line),
            );
        }
    }
    plot.curves.push(
        Curve::new("perfect mixing", (0..=50).map(|k| k as f64 * 0.05).map(|l| (l, perfect_mixing(l))).collect())
            .styled(Style::Dashed),
    );
    plot.curves
        .push(Curve::new("plug flow", vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (2.5, 1.0)]).styled(Style::Dashed));
    if let Some(f) = ctx.figure("rtd_restricted_100", &plot) {
        s.figures.push((f, "F(λ) at 0–4 D for the feed-throat tracer, restricted, 100 rpm (paper Fig. 9).".into()));
    }
    for exit in ["open", "restricted"] {
        for rpm in [50.0, 100.0] {
            let Ok((name, v)) = paper_case(ctx, exit, rpm, "", &[]) else { continue };
            if !s.runs.contains(&name) {
                s.runs.push(name);
            }
            let ft = rtd_of(&v, "feed_throat", 4.0).map(|r| distance_to(&r, perfect_mixing));
            let sc = rtd_of(&v, "screw_channel", 4.0).map(|r| distance_to(&r, perfect_mixing));
            let row = Row::new(
                format!("{exit} {rpm} rpm at 4 D: feed-throat vs screw-channel tracer"),
                "feed-throat tracer more mixed",
                source10,
            )
            .tol("KS(feed throat) < KS(channel)");
            s.rows.push(match (ft, sc) {
                (Some(a), Some(b)) => {
                    row.ours(format!("KS {a:.3} vs {b:.3}")).diff(format!("{:+.3}", a - b)).verdict(Verdict::of(a < b))
                }
                _ => row,
            });
        }
    }
    Ok(s)
}

fn check_temperature(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "temperature",
        "Cross-channel temperature at 4 D (paper Figs. 11–12)",
        "Mean pellet temperature in the channel core (x*, y* in 0.25–0.75) against the rest of the cross-section \
         (near the barrel, root and flights); walls at 80 °C, pellets fed at 25 °C; k = 0.44 W/(m·K), c_p = 1900 J/(kg·K) \
         (not in the paper).",
    );
    let source = "Moysey & Thompson 2005, §3.5, Figs. 11–12";
    let mut cores = Vec::new();
    for (exit, rpm) in [("open", 100.0), ("restricted", 100.0), ("open", 50.0), ("open", 125.0)] {
        let Ok((name, v)) = paper_case(ctx, exit, rpm, "", &[]) else { continue };
        s.runs.push(name);
        let (core, wall) = (num(&v, "temperature_c.core_mean"), num(&v, "temperature_c.wall_mean"));
        cores.push((exit, rpm, core));
        if rpm == 100.0 {
            let row =
                Row::new(format!("{exit} {rpm} rpm: wall − core temperature"), "several degrees (core colder)", source)
                    .tol("≥ 2 °C");
            s.rows.push(match (core, wall) {
                (Some(c), Some(w)) => row
                    .ours(format!("core {c:.2} °C, near walls {w:.2} °C"))
                    .diff(format!("{:+.2} °C", w - c))
                    .verdict(Verdict::of(w - c >= 2.0)),
                _ => row,
            });
        }
    }
    let at_speed = |rpm: f64| cores.iter().find(|c| c.0 == "open" && c.1 == rpm).and_then(|c| c.2);
    let row = Row::new("open: core temperature at 125 vs 50 rpm", "colder at higher speed (shorter residence)", source)
        .tol("T(125) < T(50)");
    s.rows.push(match (at_speed(50.0), at_speed(125.0)) {
        (Some(a), Some(b)) => row
            .ours(format!("{a:.2} °C at 50, {b:.2} °C at 125"))
            .diff(format!("{:+.2} °C", b - a))
            .verdict(Verdict::of(b < a)),
        _ => row,
    });
    Ok(s)
}

fn check_pulsing(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "pulsing",
        "Solids pulsing: discharge spectrum peak at the screw frequency",
        "Dominant frequency of the discharge rate (stats rows over the steady window) against the screw frequency N/60.",
    );
    for exit in ["open", "restricted"] {
        for rpm in PAPER_SPEEDS {
            let Ok((name, v)) = paper_case(ctx, exit, rpm, "", &[]) else { continue };
            s.runs.push(name);
            let f = rpm / 60.0;
            let row = Row::new(
                format!("{exit} {rpm} rpm: spectrum peak"),
                format!("{f:.3} Hz"),
                "Moysey & Thompson 2005, §3.1",
            )
            .tol("±10 %");
            s.rows.push(match num(&v, "throughput.spectrum_peak_hz") {
                Some(p) => {
                    row.ours(format!("{p:.3} Hz")).diff(pct(p, f)).verdict(Verdict::of((p / f - 1.0).abs() <= 0.1))
                }
                None => row,
            });
        }
    }
    Ok(s)
}

/// Barrel radius of the paper's machine (m).
const BARREL_RADIUS: f64 = 0.0254;

/// Mean vertical velocity (m/s) of the throat mid-plane bins above the barrel top (y > R_b)
/// behind (z < 0) and ahead of (z > 0) the opening's centre, with the fraction of upward bins
/// in each half, from `profiles/throat_velocity.csv`.
fn throat_halves(dir: &Path) -> Result<[(f64, f64); 2], String> {
    let (header, rows) = read_csv(&dir.join("profiles/throat_velocity.csv"))?;
    let (z, y, vy) = (column(&header, "z_m")?, column(&header, "y_m")?, column(&header, "vy_m_s")?);
    let half = |front: bool| -> Result<(f64, f64), String> {
        let v: Vec<f64> =
            rows.iter().filter(|r| r[y] > BARREL_RADIUS && (r[z] > 0.0) == front).map(|r| r[vy]).collect();
        let m = mean(&v).ok_or("no throat bin above the barrel in this half")?;
        Ok((m, v.iter().filter(|&&x| x > 0.0).count() as f64 / v.len() as f64))
    };
    Ok([half(false)?, half(true)?])
}

fn check_feed(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "feed",
        "Solids inflow: the screw fills from the hopper; recirculation in the feed opening",
        "Fill degree of the channel beyond the opening (s = 0–4 D) over the averaging window, and the mean vertical velocity of the feed throat's mid-plane bins (profiles/throat_velocity.csv) behind and ahead of the opening's centre.",
    );
    for rpm in [75.0, 100.0] {
        let Ok((name, v)) = paper_case(ctx, "open", rpm, "", &[]) else { continue };
        s.runs.push(name.clone());
        let (s_d, fraction) = (nums(&v, "fill_degree.s_d"), nums(&v, "fill_degree.fraction"));
        let conveying: Vec<f64> = s_d
            .iter()
            .zip(&fraction)
            .filter_map(|(a, f)| Some((a.as_ref()?, f.as_ref()?)))
            .filter(|(a, _)| (0.0..=4.0).contains(*a))
            .map(|(_, f)| *f)
            .collect();
        let row = Row::new(
            format!("open {rpm} rpm: fill degree over s = 0–4 D"),
            "filled from the hopper (flood feeding) within 2–5 s",
            "Moysey & Thompson 2005, Fig. 3 and §3.1",
        )
        .tol("≥ 0.3 (a loose packing fills 0.55–0.6)");
        s.rows.push(match mean(&conveying) {
            Some(f) => row.ours(format!("{f:.3}")).verdict(Verdict::of(f >= 0.3)),
            None => row,
        });
        let row = Row::new(
            format!("open {rpm} rpm: recirculation in the feed opening"),
            "pellets at the back drawn down into the screw, pushed up at the front",
            "Moysey & Thompson 2005, Fig. 3 and §3.1",
        )
        .tol(
            "back half moving down (mean v_y < 0) and a larger share of upward bins ahead of the centre than behind it",
        );
        s.rows.push(match throat_halves(&ctx.run_dir(&name)) {
            Ok([(back, up_back), (front, up_front)]) => row
                .ours(format!(
                    "mean v_y back {back:.4} m/s ({:.0} % bins up), front {front:.4} m/s ({:.0} % up)",
                    100.0 * up_back,
                    100.0 * up_front
                ))
                .verdict(Verdict::of(back < 0.0 && up_front > up_back)),
            Err(e) => {
                s.notes.push(format!("{name}: {e}"));
                row
            }
        });
    }
    Ok(s)
}

fn check_seeds(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "seeds",
        "Error bars from three seeds, open 100 rpm",
        "The open machine at 100 rpm with three seeds (the preset's and two others): mean ± standard deviation over \
         the seeds of the key figures.",
    );
    let mut all = Vec::new();
    for (tag, extra) in
        [("", vec![]), ("seed-101", vec!["seed=101".to_string()]), ("seed-102", vec!["seed=102".to_string()])]
    {
        if let Ok((name, v)) = paper_case(ctx, "open", 100.0, tag, &extra) {
            s.runs.push(name);
            all.push(figures(&v));
        }
    }
    let items: [(&str, Getter); 5] = [
        ("throughput (kg/h)", |f| f.throughput),
        ("mean coordination", |f| f.coordination),
        ("cross-channel V_x/V_b (lab)", |f| f.cross_lab),
        ("down-channel V_z/V_b mid-channel (screw)", |f| f.down_mid_screw),
        ("drive torque (N·m)", |f| f.torque),
    ];
    for (label, get) in items {
        let v: Vec<f64> = all.iter().filter_map(get).collect();
        let row = Row::new(format!("{label}: seed-to-seed"), "—", "this suite")
            .tol(if label.starts_with("throughput") { "CV ≤ 10 %" } else { "—" });
        s.rows.push(match (mean(&v), std_dev(&v)) {
            (Some(m), Some(sd)) => {
                let r = row
                    .ours(format!("{m:.4} ± {sd:.4} ({} seeds)", v.len()))
                    .diff(format!("CV {:.1} %", 100.0 * sd / m.abs()));
                if label.starts_with("throughput") {
                    r.verdict(Verdict::of(sd / m.abs() <= 0.1))
                } else {
                    r.verdict(Verdict::Info)
                }
            }
            _ => row,
        });
    }
    Ok(s)
}

fn check_sensitivity(ctx: &mut Ctx) -> Result<Section, String> {
    let mut s = Section::new(
        "sensitivity",
        "Parameters the paper leaves out",
        "Restricted 100 rpm with the torpedo gap at 3.5, 4.5 (default) and 5.5 mm and the transducer face at 4, 6 \
         (default) and 10 mm; open 100 rpm with the hopper 0.25 D, 0.5 D (default) and 1 D tall. Reported, not judged.",
    );
    let p5 = |v: &Value| pressure_profiles(v).last().map(|(_, p)| p.iter().map(|q| q.1).fold(f64::NAN, f64::max));
    let variants: Vec<(&str, &str, Vec<String>)> = vec![
        ("restricted", "", vec![]),
        ("restricted", "gap-3.5mm", vec!["operation.torpedo.gap=0.0035".into()]),
        ("restricted", "gap-5.5mm", vec!["operation.torpedo.gap=0.0055".into()]),
        ("restricted", "transducer-4mm", vec!["probes.pressure.diameter=0.004".into()]),
        ("restricted", "transducer-10mm", vec!["probes.pressure.diameter=0.010".into()]),
        ("open", "", vec![]),
        ("open", "hopper-0.25D", vec!["extruder.hopper_height=0.0127".into()]),
        ("open", "hopper-1D", vec!["extruder.hopper_height=0.0508".into()]),
    ];
    for (exit, tag, extra) in variants {
        let Ok((name, v)) = paper_case(ctx, exit, 100.0, tag, &extra) else { continue };
        s.runs.push(name.clone());
        let f = figures(&v);
        s.rows.push(
            Row::new(name.clone(), if tag.is_empty() { "default" } else { "variant" }, "this suite")
                .ours(format!(
                    "G {} kg/h, peak p(5 D) {} kPa, coordination {}",
                    opt(f.throughput, 1),
                    opt(p5(&v).flatten_nan(), 2),
                    opt(f.coordination, 2)
                ))
                .tol("— (sensitivity)")
                .verdict(Verdict::Info),
        );
    }
    Ok(s)
}

trait FlattenNan {
    fn flatten_nan(self) -> Option<f64>;
}

impl FlattenNan for Option<f64> {
    fn flatten_nan(self) -> Option<f64> {
        self.filter(|x| x.is_finite())
    }
}

// ---------------------------------------------------------------------------------------------
// The report

struct Report<'a> {
    quick: bool,
    date: &'a str,
    wall_s: f64,
    threads: usize,
    sections: &'a [Section],
    ctx: &'a Ctx,
}

impl Report<'_> {
    fn counts(&self) -> BTreeMap<&'static str, usize> {
        let mut m = BTreeMap::new();
        for r in self.sections.iter().flat_map(|s| &s.rows) {
            *m.entry(r.verdict.word()).or_insert(0) += 1;
        }
        m
    }

    fn headline(&self) -> String {
        let c = self.counts();
        let get = |k: &str| c.get(k).copied().unwrap_or(0);
        let failed_runs = self.ctx.cases.iter().filter(|c| c.error.is_some()).count();
        format!(
            "{} pass, {} fail, {} not measured, {} info; {} of {} runs failed",
            get("pass"),
            get("fail"),
            get("not-measured"),
            get("info"),
            failed_runs,
            self.ctx.cases.len()
        )
    }

    fn markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# screwdem validation report\n");
        let _ = writeln!(
            md,
            "Suite: **{}** · date {} · screwdem {} · {} thread(s) · wall time {:.0} s\n",
            if self.quick { "quick" } else { "full" },
            self.date,
            env!("CARGO_PKG_VERSION"),
            self.threads,
            self.wall_s
        );
        let _ = writeln!(md, "**Result: {}.**\n", self.headline());
        if !self.ctx.sets.is_empty() {
            let _ = writeln!(
                md,
                "**Smoke test:** every case ran with the overrides `{}`; its verdicts do not validate anything.\n",
                self.ctx.sets.join(" ")
            );
        }
        let _ = writeln!(
            md,
            "Verdicts: *pass* / *fail* against the stated tolerance; *not-measured* when the run could not give the figure; *info* for a measured figure with no criterion.\n"
        );
        let _ = writeln!(md, "## Summary\n\n| check | quantity | verdict |\n|---|---|---|");
        for s in self.sections {
            for r in &s.rows {
                let _ = writeln!(md, "| {} | {} | **{}** |", s.name, cell(&r.quantity), r.verdict.word());
            }
        }
        for s in self.sections {
            let _ = writeln!(md, "\n## `{}`: {}\n\n{}\n", s.name, s.title, s.what);
            let _ = writeln!(
                md,
                "| quantity | reference | source | ours | difference | tolerance | verdict |\n|---|---|---|---|---|---|---|"
            );
            for r in &s.rows {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {} | **{}** |",
                    cell(&r.quantity),
                    cell(&r.reference),
                    cell(&r.source),
                    cell(&r.ours),
                    cell(&r.difference),
                    cell(&r.tolerance),
                    r.verdict.word()
                );
            }
            for n in &s.notes {
                let _ = writeln!(md, "\n{n}");
            }
            for (f, caption) in &s.figures {
                let _ = writeln!(md, "\n![{caption}]({f})\n\n*{caption}*");
            }
            if !s.runs.is_empty() {
                let _ = writeln!(
                    md,
                    "\nRuns: {}",
                    s.runs.iter().map(|r| format!("`runs/{r}`")).collect::<Vec<_>>().join(", ")
                );
            }
        }
        let _ = writeln!(
            md,
            "\n## Runs\n\n| case | overrides | wall (s) | particle-steps/s | outcome |\n|---|---|---|---|---|"
        );
        for c in &self.ctx.cases {
            let rate = c.summary.as_ref().and_then(|v| num(v, "particle_steps_per_second"));
            let _ = writeln!(
                md,
                "| `runs/{}` | {} | {:.1} | {} | {} |",
                c.name,
                cell(&c.sets.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(" ")),
                c.wall_s,
                rate.map_or("—".into(), |r| format!("{r:.2e}")),
                c.error.as_ref().map_or("ok".to_string(), |e| format!("FAILED: {}", cell(e)))
            );
        }
        md
    }

    fn html(&self) -> String {
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>screwdem validation</title>\n<style>\
             body{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}}\
             table{{border-collapse:collapse;margin:1em 0;font-size:14px}}td,th{{border:1px solid #bbb;padding:4px 8px;vertical-align:top}}\
             th{{background:#eee}}.pass{{background:#d7f5d7}}.fail{{background:#f8d0d0}}.not-measured{{background:#eee}}.info{{background:#dde8f8}}\
             img{{max-width:100%;border:1px solid #ccc}}figure{{margin:1em 0}}code{{background:#f4f4f4}}</style></head><body>\n"
        );
        let _ = writeln!(h, "<h1>screwdem validation report</h1>");
        let _ = writeln!(
            h,
            "<p>Suite: <b>{}</b> · date {} · screwdem {} · {} thread(s) · wall time {:.0} s</p><p><b>Result: {}.</b></p>",
            if self.quick { "quick" } else { "full" },
            self.date,
            env!("CARGO_PKG_VERSION"),
            self.threads,
            self.wall_s,
            esc(&self.headline())
        );
        if !self.ctx.sets.is_empty() {
            let _ = writeln!(
                h,
                "<p><b>Smoke test:</b> every case ran with the overrides <code>{}</code>; its verdicts do not validate anything.</p>",
                esc(&self.ctx.sets.join(" "))
            );
        }
        for s in self.sections {
            let _ = writeln!(h, "<h2><code>{}</code>: {}</h2><p>{}</p>", esc(s.name), esc(&s.title), esc(&s.what));
            let _ = writeln!(
                h,
                "<table><tr><th>quantity</th><th>reference</th><th>source</th><th>ours</th><th>difference</th><th>tolerance</th><th>verdict</th></tr>"
            );
            for r in &s.rows {
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"{}\"><b>{}</b></td></tr>",
                    esc(&r.quantity),
                    esc(&r.reference),
                    esc(&r.source),
                    esc(&r.ours),
                    esc(&r.difference),
                    esc(&r.tolerance),
                    r.verdict.word(),
                    r.verdict.word()
                );
            }
            let _ = writeln!(h, "</table>");
            for n in &s.notes {
                let _ = writeln!(h, "{}", markdown_block(n));
            }
            for (f, caption) in &s.figures {
                match std::fs::read(self.ctx.out.join(f)) {
                    Ok(bytes) => {
                        let _ = writeln!(
                            h,
                            "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>",
                            esc(caption),
                            base64(&bytes),
                            esc(caption)
                        );
                    }
                    Err(e) => {
                        let _ = writeln!(h, "<p>(figure {} missing: {})</p>", esc(f), esc(&e.to_string()));
                    }
                }
            }
            if !s.runs.is_empty() {
                let _ = writeln!(
                    h,
                    "<p>Runs: {}</p>",
                    s.runs.iter().map(|r| format!("<code>runs/{}</code>", esc(r))).collect::<Vec<_>>().join(", ")
                );
            }
        }
        let _ = writeln!(
            h,
            "<h2>Runs</h2><table><tr><th>case</th><th>overrides</th><th>wall (s)</th><th>particle-steps/s</th><th>outcome</th></tr>"
        );
        for c in &self.ctx.cases {
            let rate = c.summary.as_ref().and_then(|v| num(v, "particle_steps_per_second"));
            let _ = writeln!(
                h,
                "<tr><td><code>runs/{}</code></td><td><code>{}</code></td><td>{:.1}</td><td>{}</td><td>{}</td></tr>",
                esc(&c.name),
                esc(&c.sets.join(" ")),
                c.wall_s,
                rate.map_or("—".into(), |r| format!("{r:.2e}")),
                esc(c.error.as_deref().unwrap_or("ok"))
            );
        }
        let _ = writeln!(h, "</table></body></html>");
        h
    }
}

/// Text safe in a Markdown table cell.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A note as HTML: a Markdown table becomes an HTML table, other text a paragraph.
fn markdown_block(text: &str) -> String {
    let mut out = String::new();
    let mut in_table = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('|') {
            if t.starts_with("|---") {
                continue;
            }
            if !in_table {
                out.push_str("<table>");
                in_table = true;
            }
            let cells: Vec<&str> = t.trim_matches('|').split('|').map(str::trim).collect();
            out.push_str("<tr>");
            for c in cells {
                let _ = write!(out, "<td>{}</td>", esc(c));
            }
            out.push_str("</tr>");
        } else {
            if in_table {
                out.push_str("</table>");
                in_table = false;
            }
            if !t.is_empty() {
                let _ = write!(out, "<p>{}</p>", esc(t));
            }
        }
    }
    if in_table {
        out.push_str("</table>");
    }
    out
}

/// Standard base64 (RFC 4648) with padding.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        s.push(A[(n >> 18) as usize & 63] as char);
        s.push(A[(n >> 12) as usize & 63] as char);
        s.push(if chunk.len() > 1 { A[(n >> 6) as usize & 63] as char } else { '=' });
        s.push(if chunk.len() > 2 { A[n as usize & 63] as char } else { '=' });
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, expected) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foobar", "Zm9vYmFy")] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }

    #[test]
    fn line_fit_and_beverloo() {
        let (a, b) = fit_line(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).unwrap();
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12);
        // W = 0.58·ρ·√g·(D − k d)^2.5 by hand for ρ = 600, D = 21 mm, k = 1.5, d = 3 mm.
        let w = beverloo(0.58, 600.0, 0.021, 1.5, 0.003);
        assert!((w - 0.58 * 600.0 * 9.81f64.sqrt() * 0.0165f64.powf(2.5)).abs() < 1e-12);
    }

    #[test]
    fn time_steps_shrink_above_200_rpm() {
        assert_eq!(dt_for(100.0), PAPER_DT);
        assert!((dt_for(1120.0) - PAPER_DT * 200.0 / 1120.0).abs() < 1e-18);
    }
}
