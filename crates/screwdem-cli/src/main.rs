//! The `screwdem` command line.

mod presets;
mod sweep;
mod validate;

use clap::{Parser, Subcommand};
use screwdem_io::run::{Progress, RunError, RunOptions, run};
use screwdem_io::scenario::{Placement, Scenario, ScenarioError, apply_overrides};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// DEM simulation of the solids conveying zone of single-screw extruders.
#[derive(Parser)]
#[command(name = "screwdem", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Which scenario: a file, a preset, or (for `run` only) the default preset; with overrides.
#[derive(clap::Args)]
struct Source {
    /// Scenario file (TOML). Without it, `--preset`; without either, the default preset
    /// `moysey2005-open`.
    scenario: Option<PathBuf>,
    /// Use a built-in preset instead of a file (see `screwdem presets`).
    #[arg(long, conflicts_with = "scenario")]
    preset: Option<String>,
    /// Override a scenario key, e.g. --set time.duration=0.5 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (a file, a preset, or the built-in default) and write an output folder.
    ///
    /// Example: screwdem run scenarios/oblique-impact.toml --out runs/impact --set time.duration=0.01
    Run {
        #[command(flatten)]
        source: Source,
        /// Output folder (default: runs/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar: plain progress lines (at most every 10 s), as in a log.
        #[arg(long)]
        quiet: bool,
        /// Overwrite an existing output folder.
        #[arg(long)]
        force: bool,
    },
    /// Validate a scenario and print its derived quantities (masses, contact durations,
    /// stability limit, steps per contact) without running it.
    ///
    /// Example: screwdem check scenarios/hopper-discharge.toml --set time.dt=1e-5
    Check {
        #[command(flatten)]
        source: Source,
    },
    /// Write the scenario's walls triangulated: STL (for other DEM codes), VTK PolyData (for
    /// ParaView, with a `wall` cell field) and/or a labelled PNG picture, with rotating walls at
    /// their angle at `--time`.
    ///
    /// Example: screwdem geometry --preset moysey2005-open --stl screw.stl --vtp machine.vtp
    /// --png machine.png --view side
    Geometry {
        #[command(flatten)]
        source: Source,
        /// Binary STL output file (all walls in one solid, metres).
        #[arg(long)]
        stl: Option<PathBuf>,
        /// VTK PolyData output file.
        #[arg(long)]
        vtp: Option<PathBuf>,
        /// Only these walls (by name, repeatable); default all.
        #[arg(long = "wall")]
        walls: Vec<String>,
        /// Time (s) at which rotating walls are drawn.
        #[arg(long, default_value_t = 0.0)]
        time: f64,
        /// Largest triangle edge (m).
        #[arg(long, default_value_t = 5e-3)]
        max_edge: f64,
        /// Largest angular step (degrees).
        #[arg(long, default_value_t = 4.0)]
        max_angle: f64,
        /// PNG picture of the walls, labelled (an extruder's parts named and dimensioned).
        #[arg(long)]
        png: Option<PathBuf>,
        /// View of the picture: `iso` (housing cut away), `side` (half-section from −x, with an s
        /// scale), `front` (cross-section at the centre of the feed opening, from +z), `exit`
        /// (half-section of the exit and torpedo).
        #[arg(long, default_value = "iso", value_parser = screwdem_io::render::PictureView::NAMES)]
        view: String,
    },
    /// Run every combination of `--set key=v1,v2,…` lists, one folder per case, then write
    /// `sweep.csv` and charts (PNG, SVG) of throughput, specific throughput, torque, power and
    /// mean coordination number against screw speed. A failed case does not stop the others.
    ///
    /// Example: screwdem sweep --preset moysey2005-open --set operation.screw_rpm=50,75,100 --set operation.exit=open,restricted --out runs/sweep --jobs 2
    Sweep {
        /// Scenario file (TOML).
        scenario: Option<PathBuf>,
        /// Use a built-in preset instead of a file.
        #[arg(long, conflicts_with = "scenario")]
        preset: Option<String>,
        /// A key and its values, `key=v1,v2,…` (repeatable; a single value is fixed for all cases).
        #[arg(long = "set", value_name = "KEY=V1,V2,…")]
        sets: Vec<String>,
        /// Output folder of the sweep.
        #[arg(long)]
        out: PathBuf,
        /// Cases run at the same time.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Worker threads per case (default: all cores divided by --jobs).
        #[arg(long)]
        threads: Option<usize>,
        /// Do not list the cases as they start.
        #[arg(long)]
        quiet: bool,
        /// Overwrite an existing sweep folder.
        #[arg(long)]
        force: bool,
    },
    /// Continue an interrupted or finished run from its newest checkpoint, bit for bit.
    ///
    /// Example: screwdem resume runs/moysey2005-open --duration 30
    Resume {
        /// The run's output folder.
        dir: PathBuf,
        /// New planned total simulated time (s); default: the duration it was started with.
        #[arg(long)]
        duration: Option<f64>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar: plain progress lines (at most every 10 s), as in a log.
        #[arg(long)]
        quiet: bool,
    },
    /// Regenerate the charts (plots/*.png, *.svg) and report.html of a finished run from its
    /// stats.csv and summary.json, without re-running it.
    ///
    /// Example: screwdem report runs/moysey2005-open
    Report {
        /// The run's output folder.
        dir: PathBuf,
    },
    /// Run the validation suite against the paper and classical references and write
    /// `validation.md` and `validation.html` (plots embedded), with every case's run folder under
    /// `runs/`. Exit 0 when the suite completed (failed verdicts included: see the report), 1 when
    /// a run failed. `--quick` is the CI subset (a few minutes); the full suite takes many hours.
    ///
    /// Example: screwdem validate --quick --out runs/validation
    Validate {
        /// The quick subset: small cases only (Darnell–Mol, Beverloo, angle of repose, periodic
        /// screw section, time step and seed).
        #[arg(long)]
        quick: bool,
        /// Report folder (created; existing runs of the same cases are replaced).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Run only these checks (repeatable or comma-separated), e.g. --only darnell-mol,beverloo.
        #[arg(long = "only", value_name = "CHECK", value_delimiter = ',')]
        only: Vec<String>,
        /// Override a key in every case after the suite's own settings, e.g. --set
        /// time.duration=0.05 for a smoke test of the suite (its verdicts then mean little).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Reuse cases that an earlier invocation finished in the same --out with the same version
        /// and overrides, or that were finished by hand with `screwdem resume` to the case's
        /// duration (to run the long suite in pieces, or to redo the report); resume unfinished
        /// ones from their last checkpoint.
        #[arg(long)]
        reuse: bool,
        /// Run nothing: write the report from the cases already finished in --out (implies
        /// --reuse); checks whose cases have not run are reported as not measured.
        #[arg(long)]
        report_only: bool,
        /// Run only these cases (run-folder names under --out/runs, repeatable or
        /// comma-separated), e.g. --only sensitivity --case restricted-100-gap-3.5mm; the selected
        /// checks take their other cases from earlier invocations (implies --reuse) or report them
        /// as not measured.
        #[arg(long = "case", value_name = "CASE", value_delimiter = ',')]
        cases: Vec<String>,
    },
    /// List the built-in presets.
    Presets,
    /// Print a preset's TOML (a starting point for your own scenario).
    ///
    /// Example: screwdem preset hopper-discharge > my.toml
    Preset {
        /// Preset name (see `screwdem presets`).
        name: String,
    },
}

/// Exit codes: 0 success, 1 run failure, 2 bad input or usage, 130 interrupted.
const EXIT_RUN_FAILURE: u8 = 1;
const EXIT_BAD_INPUT: u8 = 2;
const EXIT_INTERRUPTED: u8 = 130;

fn main() -> ExitCode {
    restore_default_sigpipe();
    map_large_blocks();
    let cli = Cli::parse();
    match cli.command {
        Command::Run { source: Source { scenario, preset, sets }, out, threads, quiet, force } => {
            let scenario = match load(scenario, preset, &sets) {
                Ok(s) => s,
                Err(code) => return code,
            };
            run_command(&scenario, out, threads, quiet, force)
        }
        Command::Check { source: Source { scenario, preset, sets } } => match load(scenario, preset, &sets) {
            Ok(s) => {
                print_check(&s);
                // Placing the particles catches what only placement can tell (a pour too full
                // for random placement, an empty lattice, unknown trajectory ids).
                match s.build() {
                    Ok(sim) => {
                        println!("  placed {} particles at t = 0", sim.particles.len());
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        report_scenario_error(&e);
                        ExitCode::from(EXIT_BAD_INPUT)
                    }
                }
            }
            Err(code) => code,
        },
        Command::Geometry {
            source: Source { scenario, preset, sets },
            stl,
            vtp,
            walls,
            time,
            max_edge,
            max_angle,
            png,
            view,
        } => {
            let scenario = match load(scenario, preset, &sets) {
                Ok(s) => s,
                Err(code) => return code,
            };
            geometry_command(&scenario, stl, vtp, png.map(|p| (p, view)), &walls, time, (max_edge, max_angle))
        }
        Command::Sweep { scenario, preset, sets, out, jobs, threads, quiet, force } => {
            sweep_command(scenario, preset, &sets, &out, jobs, threads, quiet, force)
        }
        Command::Resume { dir, duration, threads, quiet } => resume_command(&dir, duration, threads, quiet),
        Command::Report { dir } => match screwdem_io::report::write_report(&dir) {
            Ok(()) => {
                println!("wrote {}", dir.join("report.html").display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(if matches!(e, screwdem_io::report::ReportError::Read { .. }) {
                    EXIT_BAD_INPUT
                } else {
                    EXIT_RUN_FAILURE
                })
            }
        },
        Command::Validate { quick, out, threads, only, sets, reuse, report_only, cases } => validate_command(
            validate::Options {
                quick,
                out,
                threads: 0, // the pool's size, set by validate_command once the pool is started
                only,
                sets,
                reuse,
                report_only,
                cases,
                interrupt: Some(interrupt_flag()),
            },
            threads,
        ),
        Command::Presets => {
            for p in presets::PRESETS {
                println!("{:<24} {}", p.name, p.description);
            }
            ExitCode::SUCCESS
        }
        Command::Preset { name } => match presets::find(&name) {
            Some(p) => {
                print!("{}", p.toml);
                ExitCode::SUCCESS
            }
            None => {
                eprintln!("error: unknown preset `{name}`; available: {}", presets::names().join(", "));
                ExitCode::from(EXIT_BAD_INPUT)
            }
        },
    }
}

/// Lets a closed pipe end the program quietly (`screwdem check … | head`), as Unix tools do,
/// instead of a panic in `println!`.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to the default action has no preconditions; it is
    // done before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Makes the allocator map every block of 1 MiB or more on its own and unmap it when freed.
///
/// glibc otherwise raises its mmap threshold to the size of each large block freed (up to
/// 32 MiB) and keeps later blocks below it in its heap, where freed memory stays resident: the
/// temporaries of each neighbour rebuild (the saved contact histories, the new candidate and
/// wall-entry lists, several hundred bytes per pellet together) would stay held between
/// rebuilds. The cost is a fresh mapping for each large temporary (about 2 % of the paper case's
/// loop on 2 threads, all of it in the rebuild); see docs/performance.md.
fn map_large_blocks() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes the allocator's tuning, and is called before any other
    // thread exists or any large block is allocated.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 1 << 20);
    }
}

/// Reads, overrides and validates the scenario; on failure prints the error and returns the
/// exit code.
fn load(file: Option<PathBuf>, preset: Option<String>, sets: &[String]) -> Result<Scenario, ExitCode> {
    let (name, text) = match (file, preset) {
        (Some(path), _) => match std::fs::read_to_string(&path) {
            Ok(t) => (path.display().to_string(), t),
            Err(e) => {
                eprintln!("error: cannot read scenario {}: {e}", path.display());
                return Err(ExitCode::from(EXIT_BAD_INPUT));
            }
        },
        (None, preset) => {
            let name = preset.unwrap_or_else(|| presets::DEFAULT.to_string());
            match presets::find(&name) {
                Some(p) => (format!("preset:{}", p.name), p.toml.to_string()),
                None => {
                    eprintln!("error: unknown preset `{name}`; available: {}", presets::names().join(", "));
                    return Err(ExitCode::from(EXIT_BAD_INPUT));
                }
            }
        }
    };
    let parsed = apply_overrides(&name, &text, sets).and_then(|t| Scenario::parse(&name, &t));
    parsed.map_err(|mut e| {
        // With overrides, line numbers refer to the rewritten text that the diagnostic shows.
        if !sets.is_empty() && e.span.is_some() {
            e.file = format!("{} (after --set)", e.file);
        }
        report_scenario_error(&e);
        ExitCode::from(EXIT_BAD_INPUT)
    })
}

fn report_scenario_error(e: &ScenarioError) {
    let report = miette::Report::new(Diagnostic::from(e.clone()))
        .with_source_code(miette::NamedSource::new(e.file.clone(), e.source_text.clone()));
    eprintln!("{report:?}");
    eprintln!("error: {e}");
}

/// A scenario error as a miette diagnostic (label at the key).
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
struct Diagnostic {
    message: String,
    span: Option<miette::SourceSpan>,
}

impl miette::Diagnostic for Diagnostic {
    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let span = self.span?;
        Some(Box::new(std::iter::once(miette::LabeledSpan::new_with_span(Some("here".into()), span))))
    }
}

impl From<ScenarioError> for Diagnostic {
    fn from(e: ScenarioError) -> Self {
        Self { message: format!("`{}`: {}", e.key, e.message), span: e.span.map(|r| (r.start, r.end - r.start).into()) }
    }
}

/// Starts the worker pool; `None` when the thread count is unusable (message printed).
fn start_threads(threads: Option<usize>) -> Result<usize, ExitCode> {
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 {
        eprintln!("error: --threads must be at least 1");
        return Err(ExitCode::from(EXIT_BAD_INPUT));
    }
    if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(threads).build_global() {
        eprintln!("error: cannot start {threads} worker threads: {e}");
        return Err(ExitCode::from(EXIT_RUN_FAILURE));
    }
    Ok(threads)
}

/// A flag set by SIGINT/SIGTERM: the run writes a checkpoint and stops.
fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler_flag = flag.clone();
    if let Err(e) = ctrlc::set_handler(move || handler_flag.store(true, Ordering::SeqCst)) {
        eprintln!("warning: cannot catch Ctrl-C ({e}); an interrupted run will not write a checkpoint");
    }
    flag
}

/// Progress: a bar on a terminal; plain periodic lines (at most every 10 s of wall time) when
/// not on a terminal or with `--quiet`.
fn progress_printer(quiet: bool) -> impl FnMut(&Progress) {
    use std::io::IsTerminal;
    let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% ETA {eta:>5} {msg}")
                .expect("valid progress template"),
        );
        bar
    });
    let mut last_line = std::time::Instant::now() - std::time::Duration::from_secs(3600);
    move |p: &Progress| {
        let message = format!(
            "t = {:.3}/{:.3} s, {} pellets, {:.2} kg/h out, {:.2e} particle-steps/s{}",
            p.time,
            p.duration,
            p.particles,
            p.throughput_kg_per_h,
            p.particle_steps_per_second,
            if p.lost > 0 { format!(", LOST {}", p.lost) } else { String::new() }
        );
        if let Some(bar) = &bar {
            bar.set_position((1000.0 * p.time / p.duration).round() as u64);
            bar.set_message(message);
            if p.time >= p.duration {
                bar.finish();
            }
        } else if last_line.elapsed().as_secs_f64() >= 10.0 || p.time >= p.duration {
            // Plain lines at most every 10 s of wall time, for logs.
            eprintln!("{:5.1} % {message}", 100.0 * p.time / p.duration);
            last_line = std::time::Instant::now();
        }
    }
}

fn run_command(
    scenario: &Scenario,
    out: Option<PathBuf>,
    threads: Option<usize>,
    quiet: bool,
    force: bool,
) -> ExitCode {
    let threads = match start_threads(threads) {
        Ok(t) => t,
        Err(code) => return code,
    };
    for w in &scenario.warnings {
        eprintln!("warning: {w}");
    }
    let out_dir = out.unwrap_or_else(|| PathBuf::from("runs").join(&scenario.name));
    let opts = RunOptions { out_dir: out_dir.clone(), force, threads, interrupt: Some(interrupt_flag()) };
    finish(run(scenario, &opts, progress_printer(quiet)), &out_dir)
}

#[allow(clippy::too_many_arguments)]
fn sweep_command(
    file: Option<PathBuf>,
    preset: Option<String>,
    sets: &[String],
    out: &std::path::Path,
    jobs: usize,
    threads: Option<usize>,
    quiet: bool,
    force: bool,
) -> ExitCode {
    let axes: Vec<sweep::Axis> = match sets.iter().map(|s| sweep::parse_axis(s)).collect() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let cases = sweep::cases(&axes);
    // Validate every case first: an invalid case is reported and skipped, the others run.
    let mut invalid = vec![false; cases.len()];
    for (k, case) in cases.iter().enumerate() {
        let overrides: Vec<String> = case.iter().map(|(k, v)| format!("{k}={v}")).collect();
        if load(file.clone(), preset.clone(), &overrides).is_err() {
            eprintln!("error: case {k} ({}) is invalid (see above); it is skipped", overrides.join(" "));
            invalid[k] = true;
        }
    }
    if out.exists() {
        if !force {
            eprintln!("error: sweep folder {} already exists; choose another --out or pass --force", out.display());
            return ExitCode::from(EXIT_BAD_INPUT);
        }
        if let Err(e) = std::fs::remove_dir_all(out) {
            eprintln!("error: cannot remove {}: {e}", out.display());
            return ExitCode::from(EXIT_RUN_FAILURE);
        }
    }
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("error: cannot create {}: {e}", out.display());
        return ExitCode::from(EXIT_RUN_FAILURE);
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.unwrap_or((cores / jobs.max(1)).max(1));
    let base: Vec<String> = match (&file, &preset) {
        (Some(f), _) => vec![f.display().to_string()],
        (None, Some(p)) => vec!["--preset".into(), p.clone()],
        (None, None) => vec![],
    };
    let codes = match sweep::run_cases(&base, &cases, &invalid, out, jobs, threads, quiet) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: cannot start the cases: {e}");
            return ExitCode::from(EXIT_RUN_FAILURE);
        }
    };
    match sweep::report(out, &axes, &cases, &codes) {
        Ok(0) => {
            println!("sweep done: {} cases; table {}", cases.len(), out.join("sweep.csv").display());
            ExitCode::SUCCESS
        }
        Ok(failed) => {
            eprintln!("error: {failed} of {} cases failed (see their case-NNN.log in {})", cases.len(), out.display());
            ExitCode::from(EXIT_RUN_FAILURE)
        }
        Err(e) => {
            eprintln!("error: cannot write the sweep report: {e}");
            ExitCode::from(EXIT_RUN_FAILURE)
        }
    }
}

fn resume_command(dir: &std::path::Path, duration: Option<f64>, threads: Option<usize>, quiet: bool) -> ExitCode {
    if duration.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
        eprintln!("error: --duration must be a positive number of seconds");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    if !dir.is_dir() {
        eprintln!("error: {} is not a run folder", dir.display());
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let threads = match start_threads(threads) {
        Ok(t) => t,
        Err(code) => return code,
    };
    let opts = RunOptions { out_dir: dir.to_path_buf(), force: false, threads, interrupt: Some(interrupt_flag()) };
    let mut notes = Vec::new();
    let result = screwdem_io::run::resume(dir, duration, &opts, &mut notes, progress_printer(quiet));
    for n in notes {
        eprintln!("warning: {n}");
    }
    finish(result, dir)
}

/// Prints the outcome of a run and maps it to the exit code.
fn finish(result: Result<screwdem_io::run::Summary, RunError>, out_dir: &std::path::Path) -> ExitCode {
    match result {
        Ok(summary) => {
            let c = &summary.particles;
            println!(
                "done: {} steps, {:.4} s simulated in {:.2} s wall, {:.3e} particle-steps/s; particles inserted {}, removed {}, in system {}, lost {}; output in {}",
                summary.steps,
                summary.simulated_time_s,
                summary.wall_time_s,
                summary.particle_steps_per_second,
                c.inserted,
                c.removed,
                c.in_system,
                c.lost,
                out_dir.display()
            );
            if c.lost > 0 {
                eprintln!(
                    "error: {} particles escaped their containers (lost; see `escapes` in summary.json): the geometry leaks, the time step is too large, or the pellets are pressed so hard that they overlap a wall by more than their radius (a jammed exit)",
                    c.lost
                );
                return ExitCode::from(EXIT_RUN_FAILURE);
            }
            ExitCode::SUCCESS
        }
        Err(RunError::Scenario(e)) => {
            report_scenario_error(&e);
            ExitCode::from(EXIT_BAD_INPUT)
        }
        Err(e @ (RunError::OutputExists(_) | RunError::DurationTooShort { .. })) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
        Err(e @ RunError::Interrupted { .. }) => {
            eprintln!("{e}");
            ExitCode::from(EXIT_INTERRUPTED)
        }
        Err(
            e @ RunError::Checkpoint(
                screwdem_io::checkpoint::CheckpointError::None(_)
                | screwdem_io::checkpoint::CheckpointError::AllCorrupt { .. }
                | screwdem_io::checkpoint::CheckpointError::Version { .. },
            ),
        ) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_RUN_FAILURE)
        }
    }
}

/// `screwdem validate`: runs the suite, writes the report, maps the outcome to the exit code.
fn validate_command(mut opts: validate::Options, threads: Option<usize>) -> ExitCode {
    let unknown: Vec<&String> = opts.only.iter().filter(|n| !validate::check_names().contains(&n.as_str())).collect();
    if !unknown.is_empty() {
        eprintln!(
            "error: unknown check {}; checks: {}",
            unknown.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", "),
            validate::check_names().join(", ")
        );
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    opts.threads = match start_threads(threads) {
        Ok(t) => t,
        Err(code) => return code,
    };
    if let Some(bad) = opts.sets.iter().find(|s| !s.contains('=')) {
        eprintln!("error: --set `{bad}`: expected KEY=VALUE");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let out = opts.out.clone();
    let report = out.join("validation.md");
    match validate::validate(&opts) {
        Ok(validate::Outcome::Completed { failed, not_measured, total }) => {
            println!("report: {} and {}", report.display(), out.join("validation.html").display());
            if failed == 0 {
                println!("validation completed: {total} verdicts, none failed ({not_measured} not measured)");
            } else {
                println!(
                    "validation completed WITH {failed} FAILED VERDICT(S) of {total} ({not_measured} not measured): see {}",
                    report.display()
                );
            }
            ExitCode::SUCCESS
        }
        Ok(validate::Outcome::RunFailed(runs)) => {
            for r in &runs {
                eprintln!("error: run failed: {r}");
            }
            println!("validation INCOMPLETE: {} run(s) failed; partial report in {}", runs.len(), report.display());
            ExitCode::from(EXIT_RUN_FAILURE)
        }
        Ok(validate::Outcome::Interrupted) => {
            println!("validation interrupted; partial report in {}", report.display());
            ExitCode::from(EXIT_INTERRUPTED)
        }
        Ok(validate::Outcome::UnknownCases(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_RUN_FAILURE)
        }
    }
}

/// `screwdem geometry`: STL, VTP and/or a PNG picture (file, view name) of the walls; the
/// resolution is (largest edge m, largest angular step °).
fn geometry_command(
    scenario: &Scenario,
    stl: Option<PathBuf>,
    vtp: Option<PathBuf>,
    png: Option<(PathBuf, String)>,
    only: &[String],
    time: f64,
    (max_edge, max_angle): (f64, f64),
) -> ExitCode {
    use screwdem_io::geometry::{stl_bytes, vtp_bytes, wall_meshes};
    use screwdem_io::render::{PictureView, geometry_picture, render_png};
    if stl.is_none() && vtp.is_none() && png.is_none() {
        eprintln!("error: give --stl FILE, --vtp FILE and/or --png FILE");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    if !(max_edge > 0.0 && max_edge.is_finite() && max_angle > 0.0 && max_angle.is_finite() && time.is_finite()) {
        eprintln!("error: --max-edge and --max-angle must be positive, --time finite");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    for name in only {
        if !scenario.walls.iter().any(|w| &w.name == name) {
            let names: Vec<&str> = scenario.walls.iter().map(|w| w.name.as_str()).collect();
            eprintln!("error: no wall `{name}`; walls: {}", names.join(", "));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    }
    let resolution = screwdem::walls::mesh::Resolution::new(max_angle.to_radians(), max_edge);
    let extent = scenario.settings.domain.lengths().max_element().max(0.1);
    let meshes: Vec<_> = wall_meshes(scenario, time, &resolution, 0.5 * extent)
        .into_iter()
        .filter(|m| only.is_empty() || only.contains(&m.name))
        .collect();
    let triangles: usize = meshes.iter().map(|m| m.triangles.len()).sum();
    for (path, bytes) in
        [(stl, stl_bytes as fn(&[_]) -> Vec<u8>), (vtp, vtp_bytes)].into_iter().filter_map(|(p, f)| p.map(|p| (p, f)))
    {
        if let Err(e) = screwdem_io::output::write_atomic(&path, &bytes(&meshes)) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(EXIT_RUN_FAILURE);
        }
        println!("wrote {} ({} walls, {triangles} triangles)", path.display(), meshes.len());
    }
    if let Some((path, view)) = png {
        let Some(view) = PictureView::parse(&view) else {
            eprintln!("error: unknown view `{view}`; views: {}", PictureView::NAMES.join(", "));
            return ExitCode::from(EXIT_BAD_INPUT);
        };
        let (picture, camera) = geometry_picture(scenario, &meshes, view, time, view.default_size());
        if let Err(e) = render_png(&picture, &camera, &path) {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_RUN_FAILURE);
        }
        println!("wrote {} ({} walls, {triangles} triangles)", path.display(), meshes.len());
    }
    ExitCode::SUCCESS
}

fn print_check(s: &Scenario) {
    println!("scenario `{}` ({}) is valid", s.name, s.file);
    println!(
        "  time step {:.4e} s, duration {} s, {} steps",
        s.settings.dt,
        s.duration,
        screwdem_io::run::step_count(s.duration, s.settings.dt)
    );
    println!("  skin {:.4e} m, gravity {:?} m/s²", s.settings.skin, s.settings.gravity.to_array());
    for (k, g) in s.groups.iter().enumerate() {
        let m = &s.materials[g.material as usize];
        let (r_lo, r_hi) = g.sizes.bounds();
        let mass = |r: f64| screwdem::particles::sphere_mass(r, m.density);
        let count = match &g.placement {
            Placement::Explicit(l) => format!("{} explicit", l.len()),
            Placement::Lattice { count, .. } => {
                count.map_or("lattice (fills box)".to_string(), |c| format!("up to {c} on a lattice"))
            }
            Placement::Pour { count, .. } => format!("{count} poured"),
            Placement::Fill { count, .. } => format!("{count} filled into the channel"),
        };
        println!(
            "  particles[{k}]: {count}, material {}, radius {r_lo:.4e}–{r_hi:.4e} m, mass {:.4e}–{:.4e} kg",
            m.name,
            mass(r_lo),
            mass(r_hi)
        );
    }
    if let Some(e) = &s.extruder {
        println!(
            "  extruder: D = {} m, H = {} m, lead {} m, {} start(s), helix angle at barrel {:.2}°, axial flight width {:.4e} m, channel width {:.4e} m",
            e.barrel_diameter,
            e.channel_depth,
            e.lead,
            e.starts,
            e.helix_angle_barrel.to_degrees(),
            e.axial_flight_width,
            e.channel_width
        );
        println!(
            "  operation: {} rpm, V_b = πDN = {:.4} m/s, flight tip speed {:.4} m/s, exit {}{}",
            e.screw_rpm,
            e.barrel_speed,
            e.tip_speed,
            e.exit,
            e.periodic_leads.map_or(String::new(), |l| format!(", periodic section of {l} leads"))
        );
        for f in &s.feeders {
            println!("  feeder: keeps {} pellets in its slab, checked every {} steps", f.target, f.interval);
        }
    }
    println!("  contacts at impact speed {} m/s (smallest particles):", s.reference_speed);
    println!("    {:<40} {:>12} {:>14} {:>16} {:>10}", "pair", "m* (kg)", "duration (s)", "dt limit (s)", "steps");
    for t in &s.timings {
        println!(
            "    {:<40} {:>12.4e} {:>14.4e} {:>16.4e} {:>10.1}",
            t.pair, t.m_eff, t.duration, t.stability_limit, t.steps_per_contact
        );
    }
    for w in &s.warnings {
        println!("  warning: {w}");
    }
}
