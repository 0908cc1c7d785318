//! `screwdem validate`: runs a validation suite against the paper (Moysey & Thompson 2005) and
//! classical references (Darnell & Mol 1956, Beverloo et al. 1961, Janssen 1895, the pellets'
//! angle of repose) and writes `validation.md` and `validation.html` (plots embedded) with, per
//! check, the reference, our value, the difference, the tolerance and a verdict, and every
//! case's run folder under `runs/`.
//!
//! `--quick` is the CI subset (small cases, a few minutes on 2 cores); without it the full suite
//! runs the paper's whole-machine cases (many hours; see docs/validation.md).

use screwdem::measure::plug_flow::{PlugFlowInput, darnell_mol};
use screwdem::measure::rtd::{Rtd, distance_to, perfect_mixing};
use screwdem_io::chart::{BarChart, BarGroup, Curve, LinePlot, SeriesLabelPosition, Style, write_png_svg};
use screwdem_io::output::read_numbers;
use screwdem_io::run::{Progress, RunError, RunOptions, resume, run, step_count};
use screwdem_io::scenario::{Scenario, apply_overrides};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

mod janssen;
mod paper;
mod quick;
mod report;
use janssen::*;
use paper::*;
use quick::*;
use report::*;

const SCREW_SECTION: &str = include_str!("../../../../scenarios/screw-section.toml");
const OPEN: &str = include_str!("../../../../scenarios/moysey2005-open.toml");
const RESTRICTED: &str = include_str!("../../../../scenarios/moysey2005-restricted.toml");
const BEVERLOO: &str = include_str!("../../../../scenarios/validation/beverloo.toml");
const REPOSE: &str = include_str!("../../../../scenarios/validation/repose.toml");
const REPOSE_FUNNEL: &str = include_str!("../../../../scenarios/validation/repose-funnel.toml");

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
    /// version and overrides (a long suite run in pieces), and resume the ones it left unfinished
    /// from their last checkpoint.
    pub reuse: bool,
    /// Simulate nothing: report from the cases finished earlier (implies `reuse`); checks whose
    /// cases have not run are reported as not measured.
    pub report_only: bool,
    /// Run only these cases (run-folder names, e.g. `restricted-100-gap-3.5mm`); the selected
    /// checks take their other cases from earlier invocations when those finished, as with
    /// `report_only`, and report them as not measured otherwise. Empty: every case.
    pub cases: Vec<String>,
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
    /// A `--case` named no case of the selected checks (the message lists theirs); nothing of
    /// it ran.
    UnknownCases(String),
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
        summary: "angle of repose of the pellets by column collapse (and, in the full suite, a poured heap)",
        run: check_repose,
    },
    CheckDef {
        name: "janssen",
        quick: true,
        full: true,
        summary: "Janssen's silo: the floor's load saturates with the fill (full suite: also a tube twice as wide)",
        run: check_janssen,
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
        summary: "parameters the paper leaves out: torpedo gap, transducer size, hopper height, tangential stiffness",
        run: check_sensitivity,
    },
];

/// Names of all checks, for `--only`.
pub fn check_names() -> Vec<&'static str> {
    CHECKS.iter().map(|c| c.name).collect()
}

/// A case the suite asked for: run (or resumed) by this invocation, or reused.
struct CaseRecord {
    name: String,
    sets: Vec<String>,
    /// This invocation's wall time for the case (s): zero when reused. The report gives a
    /// finished case's own wall time from its summary instead, all of its pieces included.
    wall_s: f64,
    reused: bool,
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
    /// Reuse finished cases of an earlier invocation with the same overrides, resume unfinished ones.
    reuse: bool,
    /// Use finished cases only; run nothing.
    report_only: bool,
    /// When not empty, the only cases that may run (others: finished ones reused, or not run).
    run_only: Vec<String>,
    /// Every case name the selected checks asked for, in order (to name the valid `--case`s).
    requested: Vec<String>,
    cases: Vec<CaseRecord>,
    interrupted: bool,
}

impl Ctx {
    /// Runs case `name` (once: later calls return the same summary) from `base` with `sets`.
    fn case(&mut self, name: &str, base: &str, sets: &[String]) -> Result<Value, String> {
        if let Some(c) = self.cases.iter().find(|c| c.name == name) {
            return c.summary.clone().ok_or_else(|| c.error.clone().unwrap_or_default());
        }
        if !self.requested.iter().any(|r| r == name) {
            self.requested.push(name.to_string());
        }
        if self.interrupted {
            return Err("the suite was interrupted".into());
        }
        let dir = self.out.join("runs").join(name);
        let sets: Vec<String> = sets.iter().chain(&self.sets).cloned().collect();
        let sets = sets.as_slice();
        let stamp = serde_json::json!({ "version": env!("CARGO_PKG_VERSION"), "case": name, "sets": sets });
        let text = apply_overrides(name, base, sets).map_err(|e| format!("`{}`: {}", e.key, e.message));
        if self.reuse
            && let Ok(text) = &text
            && let Some((v, how)) = reusable(name, &dir, &stamp, text)
        {
            eprintln!("validate: case `{name}` reused from {}{how}", dir.display());
            self.cases.push(CaseRecord {
                name: name.to_string(),
                sets: sets.to_vec(),
                wall_s: 0.0,
                reused: true,
                summary: Some(v.clone()),
                error: None,
            });
            return Ok(v);
        }
        if self.report_only {
            return Err(format!("case `{name}` has not been run (--report-only uses finished cases only)"));
        }
        if !self.run_only.is_empty() && !self.run_only.iter().any(|c| c == name) {
            return Err(format!("case `{name}` has not been run (not among --case {})", self.run_only.join(",")));
        }
        let started = Instant::now();
        eprintln!("validate: case `{name}` {}", sets.join(" "));
        let result = (|| -> Result<Value, String> {
            let text = text?;
            let scenario = Scenario::parse(name, &text).map_err(|e| format!("`{}`: {}", e.key, e.message))?;
            let opts = RunOptions {
                out_dir: dir.clone(),
                force: true,
                threads: self.threads,
                interrupt: self.interrupt.clone(),
            };
            // An unfinished case of an earlier invocation (the same scenario text, checkpoints
            // written, no summary yet) continues bit for bit from its last checkpoint; one that
            // finished and was rejected (lost pellets) runs again.
            let unfinished = self.reuse
                && ran_scenario(&dir, &text)
                && dir.join("checkpoints").is_dir()
                && !dir.join("summary.json").exists();
            let outcome = if unfinished {
                eprintln!("validate: case `{name}` resumed from its last checkpoint in {}", dir.display());
                let mut notes = Vec::new();
                let r = resume(&dir, Some(scenario.duration), &opts, &mut notes, progress_lines(name));
                notes.iter().for_each(|n| eprintln!("validate:   {name}: {n}"));
                r
            } else {
                run(&scenario, &opts, progress_lines(name))
            };
            let summary = match outcome {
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
            reused: false,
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

/// The summary of a finished case `name` in `dir`, for `--reuse`, with how it was found (a
/// note for the log): a run of exactly the scenario `text` (a suite scenario edited within a
/// version is a different case) that either
/// - the suite finished itself, with exactly `stamp` (same version, case and overrides), or
/// - was finished by hand, as an interrupted case's message suggests (`screwdem resume DIR`,
///   which writes no stamp): it is taken when this version wrote it, it ran all the steps of
///   the case's duration (a resume to a shorter `--duration` is not the case) and lost no
///   pellet (a case that lost some is run again, as when the suite finishes it).
fn reusable(name: &str, dir: &Path, stamp: &Value, text: &str) -> Option<(Value, &'static str)> {
    if !ran_scenario(dir, text) {
        return None;
    }
    let read =
        |file: &str| -> Option<Value> { serde_json::from_str(&std::fs::read_to_string(dir.join(file)).ok()?).ok() };
    let summary = read("summary.json")?;
    if let Some(recorded) = read("validate-case.json") {
        return (&recorded == stamp).then_some((summary, ""));
    }
    let scenario = Scenario::parse(name, text).ok()?;
    let version = read("manifest.json")?.get("version")?.as_str()? == env!("CARGO_PKG_VERSION");
    let all_steps = summary.get("steps")?.as_u64()? == step_count(scenario.duration, scenario.settings.dt);
    let none_lost = summary.pointer("/particles/lost")?.as_u64()? == 0;
    (version && all_steps && none_lost).then_some((summary, " (finished outside the suite, by `screwdem resume`)"))
}

/// Whether the run in `dir` was made from exactly the scenario `text` (its `scenario.toml`).
fn ran_scenario(dir: &Path, text: &str) -> bool {
    std::fs::read_to_string(dir.join("scenario.toml")).is_ok_and(|t| t == text)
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
        reuse: opts.reuse || opts.report_only || !opts.cases.is_empty(),
        report_only: opts.report_only,
        run_only: opts.cases.clone(),
        requested: Vec::new(),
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
    let unknown: Vec<&String> = opts.cases.iter().filter(|c| !ctx.requested.contains(c)).collect();
    if !unknown.is_empty() {
        return Ok(Outcome::UnknownCases(format!(
            "--case {}: not a case of the selected checks; their cases: {}",
            unknown.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", "),
            ctx.requested.join(", ")
        )));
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

/// The first and the last of the numbers present in `values`, when there are two or more.
fn first_last(values: &[Option<f64>]) -> Option<(f64, f64)> {
    let mut present = values.iter().flatten();
    let first = *present.next()?;
    present.last().map(|&last| (first, last))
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

/// One trajectory sample (time `t`) of a bed settled about the vertical (y) axis: its pellets'
/// centres, the lowest one and the top of the bed (the 97th percentile of centre heights).
struct SettledBed {
    centres: Vec<[f64; 3]>,
    lowest: f64,
    top: f64,
}

impl SettledBed {
    /// The rows of `trajectory.csv` (`header`, `rows`) at time `t` (s).
    fn at(header: &[String], rows: &[Vec<f64>], t: f64) -> Result<Self, String> {
        let (ct, cx, cy, cz) = (column(header, "t")?, column(header, "x")?, column(header, "y")?, column(header, "z")?);
        let centres: Vec<[f64; 3]> =
            rows.iter().filter(|r| (r[ct] - t).abs() < 1e-9).map(|r| [r[cx], r[cy], r[cz]]).collect();
        let mut heights: Vec<f64> = centres.iter().map(|c| c[1]).collect();
        heights.sort_by(f64::total_cmp);
        let top = heights.get((heights.len() as f64 * 0.97) as usize).copied().ok_or("no trajectory rows")?;
        Ok(Self { lowest: heights[0], top, centres })
    }

    /// Bulk density (kg/m³) of the core: the pellets whose centres lie within `r_core` of the
    /// axis and between `y_lo` and one diameter below the top, over that cylinder's volume;
    /// with the number of those pellets.
    fn core_density(&self, y_lo: f64, r_core: f64) -> (usize, f64) {
        let y_hi = self.top - 2.0 * PELLET_RADIUS;
        let core = self
            .centres
            .iter()
            .filter(|c| c[1] >= y_lo && c[1] < y_hi && (c[0] * c[0] + c[2] * c[2]).sqrt() < r_core)
            .count();
        (core, core as f64 * pellet_mass() / (std::f64::consts::PI * r_core * r_core * (y_hi - y_lo)))
    }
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
    screwdem_io::manifest::utc(secs)[..10].to_string()
}

fn sets(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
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
    fn plane_spectrum_peak_reads_the_named_plane() {
        let v = serde_json::json!({ "throughput": { "planes": [
            { "plane_s_d": 1.0, "spectrum_peak_hz": 1.5 },
            { "plane_s_d": 2.0, "spectrum_peak_hz": 1.7 },
            { "plane_s_d": 3.0, "spectrum_peak_hz": null },
        ] } });
        assert_eq!(plane_spectrum_peak(&v, 2.0), Some(1.7));
        assert_eq!(plane_spectrum_peak(&v, 3.0), None, "not measured");
        assert_eq!(plane_spectrum_peak(&v, 4.0), None, "no such plane");
    }

    #[test]
    fn time_steps_shrink_above_200_rpm() {
        assert_eq!(dt_for(100.0), PAPER_DT);
        assert!((dt_for(1120.0) - PAPER_DT * 200.0 / 1120.0).abs() < 1e-18);
    }
}
