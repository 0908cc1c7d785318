//! The run driver: steps a scenario to its duration and writes the output folder.
//!
//! Output folder contents:
//! - `scenario.toml`: the scenario as run (after `--set` overrides);
//! - `stats.csv`: one row per output interval (time, counts, energies, contacts);
//! - `walls.csv`: at the same times, the force and torque the particles exert on each wall;
//! - `trajectory.csv`: tracked particles, when `output.trajectory` is set;
//! - `vtk/particles_NNNNN.vtp` and `particles.pvd`: ParaView frames, when `output.vtk` is set;
//! - `summary.json`: counts, timings and particle-steps per second;
//! - `report.html` and `plots/`: the summary table and time-series charts, one page that opens
//!   offline (regenerate with `screwdem report DIR`);
//! - `manifest.json`: version, git commit, scenario as run and its hash, seed, threads, host,
//!   start and end;
//! - `checkpoints/step-NNNNNNNNNNNN.ckpt`: the last two checkpoints (see [`crate::checkpoint`]).
//!
//! A run can be interrupted (the caller sets the `interrupt` flag, e.g. on Ctrl-C): it writes a
//! checkpoint and its outputs so far and stops; [`resume`] continues it bit for bit.

use crate::checkpoint::{self, Checkpoint, DriverState};
use crate::output::vtk::{Field, PointArray, collection, polydata};
use crate::output::{CsvTable, write_atomic};
use crate::scenario::{Scenario, ScenarioError};
use screwdem::Simulation;
use screwdem::simulation::StepError;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    #[error("output folder {0} already exists; choose another --out or pass --force to overwrite")]
    OutputExists(PathBuf),
    #[error("cannot write {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("the run failed at t = {time} s: {source}; last checkpoint: {checkpoint}")]
    Step { time: f64, source: StepError, checkpoint: String },
    #[error(transparent)]
    Checkpoint(#[from] crate::checkpoint::CheckpointError),
    #[error("interrupted at t = {time} s; checkpoint written to {checkpoint}: continue with `screwdem resume {dir}`")]
    Interrupted { time: f64, checkpoint: PathBuf, dir: PathBuf },
    #[error("--duration {requested} s is not after the checkpoint's time {reached} s")]
    DurationTooShort { requested: f64, reached: f64 },
}

/// What a caller wants from a run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    /// Replace an existing output folder.
    pub force: bool,
    /// Worker threads (for the summary; the caller configures the pool).
    pub threads: usize,
    /// Set by the caller (signal handler) to stop the run after the current step.
    pub interrupt: Option<Arc<AtomicBool>>,
}

/// Progress reported after every output interval.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub time: f64,
    pub duration: f64,
    pub particles: usize,
    pub particle_steps_per_second: f64,
    /// Mass flow through all sinks since the previous report (kg/h).
    pub throughput_kg_per_h: f64,
    pub lost: u64,
}

/// Particle counts in the summary.
#[derive(Clone, Debug, Serialize)]
pub struct ParticleCounts {
    pub inserted: u64,
    pub removed: u64,
    pub in_system: u64,
    pub lost: u64,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub version: String,
    pub scenario: String,
    pub seed: u64,
    pub threads: usize,
    pub simulated_time_s: f64,
    pub steps: u64,
    pub dt_s: f64,
    pub wall_time_s: f64,
    pub particle_steps_per_second: f64,
    pub particles: ParticleCounts,
    /// Removed particles per sink name.
    pub sinks: Vec<SinkCount>,
    pub kinetic_energy_j: f64,
    /// The first escaped particles (a correct run has none).
    pub escapes: Vec<screwdem::simulation::Escape>,
    /// Load the particles exert on each wall at the run's last force evaluation.
    pub walls: Vec<WallLoadFigure>,
    /// Wall seconds per stage of the time step, and the number of neighbour-list rebuilds.
    pub stages_s: screwdem::timers::StageTimers,
    pub warnings: Vec<String>,
    /// Times the run was resumed from a checkpoint.
    pub resumed: u32,
    /// Screw speed, drive torque and power (extruder runs; `null` otherwise).
    pub screw: Option<ScrewFigures>,
    /// Discharge through the sinks (extruder runs; `null` otherwise).
    pub throughput: Option<Throughput>,
    /// Contacts per pellet in the monitored section over the steady window (extruder runs).
    pub coordination: Option<Coordination>,
    /// Mixing-cup velocity profiles at the velocity plane (extruder runs; see [`crate::probes`]).
    pub velocity: Option<crate::probes::VelocityFigures>,
    /// Barrel-top transducer profiles, one per plane.
    pub pressure_kpa: Option<Vec<crate::probes::PressureProfile>>,
    /// The same transducers with the compared face diameters (`probes.pressure.compare_diameters`).
    pub pressure_faces_kpa: Option<Vec<crate::probes::FaceProfiles>>,
    /// Cross-channel temperature field at the temperature plane.
    pub temperature_c: Option<crate::probes::TemperatureField>,
    /// Cumulative residence time distributions, per injection and plane.
    pub rtd: Option<Vec<crate::probes::RtdFigure>>,
    /// Channel fill degree along the screw.
    pub fill_degree: Option<crate::probes::FillDegree>,
    /// Friction mobilised at the barrel and the screw in the conveying section.
    pub wall_friction: Option<crate::probes::WallFriction>,
    /// Lab-frame speeds by channel depth in the conveying section.
    pub depth_profile: Option<crate::probes::DepthProfile>,
    /// Resident memory of the process (bytes; `null` where the system does not report it).
    pub memory: crate::memory::Memory,
}

/// `summary.json` `walls`: the total force (N) and torque (N·m, about the wall's rotation
/// origin, the world origin for a static wall) that the particles exert on one wall, the
/// opposite of the wall's forces on them; zero for a wall inactive at the end.
#[derive(Clone, Debug, Serialize)]
pub struct WallLoadFigure {
    pub name: String,
    pub force_n: [f64; 3],
    pub torque_n_m: [f64; 3],
    /// Sum of the normal-force magnitudes of the particles' contacts with the wall (N).
    pub normal_n: f64,
}

/// Header of `walls.csv`: `time_s`, then seven columns per wall in scenario order, the force (N)
/// and the torque (N·m) that the particles exert on it and the sum of their contacts' normal
/// forces (N): `NAME_fx_n` … `NAME_tz_n_m`, `NAME_normal_n`.
fn wall_columns(sim: &Simulation) -> Vec<String> {
    let mut columns = vec!["time_s".to_string()];
    for w in &sim.walls {
        columns.extend(
            ["fx_n", "fy_n", "fz_n", "tx_n_m", "ty_n_m", "tz_n_m", "normal_n"].map(|c| format!("{}_{c}", w.name)),
        );
    }
    columns
}

/// The last force evaluation's load on wall `k` (zero before the first step).
fn wall_load(sim: &Simulation, k: usize) -> screwdem::simulation::WallLoad {
    sim.wall_loads().get(k).copied().unwrap_or_default()
}

/// A `walls.csv` row.
fn wall_row(sim: &Simulation) -> Vec<f64> {
    let mut row = vec![sim.time];
    for k in 0..sim.walls.len() {
        let load = wall_load(sim, k);
        row.extend(load.force.to_array());
        row.extend(load.torque.to_array());
        row.push(load.normal);
    }
    row
}

/// The last step's wall loads, by wall name.
fn wall_load_figures(sim: &Simulation) -> Vec<WallLoadFigure> {
    sim.walls
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let load = wall_load(sim, k);
            WallLoadFigure {
                name: w.name.clone(),
                force_n: load.force.to_array(),
                torque_n_m: load.torque.to_array(),
                normal_n: load.normal,
            }
        })
        .collect()
}

/// Mean and standard deviation over the steady window; `null` when not measurable.
#[derive(Clone, Debug, Serialize)]
pub struct MeanStd {
    pub mean: f64,
    pub std: f64,
}

/// `summary.json` `screw`.
#[derive(Clone, Debug, Serialize)]
pub struct ScrewFigures {
    pub rpm: f64,
    pub frequency_hz: f64,
    pub torque_n_m: Option<MeanStd>,
    pub power_w: Option<MeanStd>,
}

/// `summary.json` `throughput`.
#[derive(Clone, Debug, Serialize)]
pub struct Throughput {
    pub kg_per_h: Option<MeanStd>,
    /// The averaging window [t0, t1] (s): the second half of the run.
    pub steady_window_s: [f64; 2],
    /// Dominant frequency of the discharge rate (Hz); the paper's "solids pulsing" sits at the
    /// screw frequency.
    pub spectrum_peak_hz: Option<f64>,
    /// Darnell–Mol plug-flow prediction for the same geometry and friction, at bulk density
    /// 0.55 × the pellet density (kg/h).
    pub darnell_mol_kg_per_h: Option<f64>,
    /// The solid-nut bound ρ_b·N·L_s·A_channel at the same bulk density (kg/h).
    pub solid_nut_kg_per_h: Option<f64>,
    /// Darnell–Mol with the friction the pellets mobilise at the barrel and the screw
    /// (`wall_friction` `mobilised`) in place of the contact laws' μ (kg/h).
    pub darnell_mol_mobilised_kg_per_h: Option<f64>,
    /// The same with only the part of the friction in plug-flow theory's directions
    /// (`wall_friction` `effective`) (kg/h).
    pub darnell_mol_effective_kg_per_h: Option<f64>,
    /// Net flow through each throughput plane over the same window (`throughput.csv`).
    pub planes: Vec<crate::probes::PlaneThroughput>,
}

/// Removals of one sink.
#[derive(Clone, Debug, Serialize)]
pub struct SinkCount {
    pub name: String,
    pub removed: u64,
    pub removed_mass_kg: f64,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io { path: path.to_path_buf(), source }
}

/// Header of `stats.csv`.
pub const STATS_COLUMNS: [&str; 13] = [
    "time_s",
    "particles",
    "inserted",
    "removed",
    "lost",
    "kinetic_translational_j",
    "kinetic_rotational_j",
    "pair_contacts",
    "wall_contacts",
    "rebuilds",
    "discharged_kg",
    "drive_torque_n_m",
    "mean_temperature_c",
];

/// Header of `trajectory.csv`. Velocities are the leapfrog velocities at t − Δt/2; forces are
/// the totals evaluated at t − Δt (the last force evaluation); temperature in °C.
pub const TRAJECTORY_COLUMNS: [&str; 15] =
    ["t", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz", "temperature_c"];

fn stats_row(sim: &Simulation) -> Vec<f64> {
    let (pairs, walls) = sim.contact_counts();
    let removed: u64 = sim.counts.removed.iter().sum();
    vec![
        sim.time,
        sim.particles.len() as f64,
        sim.counts.inserted as f64,
        removed as f64,
        sim.counts.lost as f64,
        sim.particles.translational_kinetic_energy(),
        sim.particles.rotational_kinetic_energy(),
        pairs as f64,
        walls as f64,
        sim.timers.rebuilds as f64,
        sim.counts.removed_mass.iter().sum(),
        drive_torque(sim),
        mean_temperature_c(sim),
    ]
}

/// Mass-weighted mean pellet temperature (°C), i.e. Σ m·T / Σ m (for one heat capacity, the
/// heat content over the total heat capacity); NaN without particles.
fn mean_temperature_c(sim: &Simulation) -> f64 {
    let p = &sim.particles;
    let mass: f64 = p.mass.iter().sum();
    let weighted: f64 = p.mass.iter().zip(&p.temperature).map(|(m, t)| m * t).sum();
    weighted / mass - crate::scenario::CELSIUS_TO_KELVIN
}

/// Torque (N·m) that the drive must apply to keep the rotating walls turning: the particles'
/// torque on them projected on their rotation, with the sign that makes it positive when the
/// particles resist the motion (power = torque × |Ω|).
fn drive_torque(sim: &Simulation) -> f64 {
    sim.walls
        .iter()
        .zip(sim.wall_loads())
        .filter_map(|(w, load)| {
            w.rotation.filter(|r| r.rate != 0.0).map(|r| -load.torque.dot(r.axis) * r.rate.signum())
        })
        .sum()
}

fn trajectory_rows(sim: &Simulation, ids: &[u64], table: &mut CsvTable) {
    let p = &sim.particles;
    for &id in ids {
        if let Some(s) = p.slot_of(id) {
            let (x, v, w, f) = (p.position[s], p.velocity[s], p.angular_velocity[s], sim.last_force(s));
            let temperature = p.temperature[s] - crate::scenario::CELSIUS_TO_KELVIN;
            table.push(vec![
                sim.time,
                id as f64,
                x.x,
                x.y,
                x.z,
                v.x,
                v.y,
                v.z,
                w.x,
                w.y,
                w.z,
                f.x,
                f.y,
                f.z,
                temperature,
            ]);
        }
    }
}

fn vtk_frame(sim: &Simulation) -> Vec<u8> {
    let p = &sim.particles;
    let (with_particles, with_walls) = sim.coordination();
    let ids: Vec<i64> = p.id.iter().map(|&i| i as i64).collect();
    let coordination: Vec<i64> = with_particles.iter().zip(&with_walls).map(|(a, b)| (*a + *b) as i64).collect();
    let tracer: Vec<i64> = p.tracer.iter().map(|&t| t as i64).collect();
    let force_magnitude: Vec<f64> = (0..p.len()).map(|s| sim.last_force(s).length()).collect();
    let temperature_c: Vec<f64> = p.temperature.iter().map(|t| t - crate::scenario::CELSIUS_TO_KELVIN).collect();
    polydata(
        &p.position,
        &[
            Field { name: "id", data: PointArray::Integers(&ids) },
            Field { name: "radius", data: PointArray::Scalars(&p.radius) },
            Field { name: "velocity", data: PointArray::Vectors(&p.velocity) },
            Field { name: "angular_velocity", data: PointArray::Vectors(&p.angular_velocity) },
            Field { name: "temperature_c", data: PointArray::Scalars(&temperature_c) },
            Field { name: "coordination", data: PointArray::Integers(&coordination) },
            Field { name: "tracer", data: PointArray::Integers(&tracer) },
            Field { name: "force_magnitude", data: PointArray::Scalars(&force_magnitude) },
        ],
    )
}

/// Axial range of the coordination section, s/D: the fully developed part of the conveying
/// zone, clear of the feed opening and the exit (a periodic section uses all its pellets).
pub const COORDINATION_SECTION_S_D: [f64; 2] = [2.0, 4.0];

/// Highest contact count binned separately (more fall into the last bin).
const COORDINATION_BINS: usize = 16;

/// The monitored section [s0, s1] in D of an extruder scenario.
fn coordination_section(scenario: &Scenario) -> Option<[f64; 2]> {
    let ex = scenario.extruder.as_ref()?;
    Some(match ex.periodic_leads {
        Some(leads) => [0.0, leads as f64 * ex.lead / ex.barrel_diameter],
        None => COORDINATION_SECTION_S_D,
    })
}

/// Adds the contact-count histograms of the pellets in the monitored section.
fn sample_coordination(scenario: &Scenario, sim: &Simulation, driver: &mut DriverState) {
    let (Some(ex), Some([a, b])) = (&scenario.extruder, coordination_section(scenario)) else { return };
    let (with_particles, with_walls) = sim.coordination();
    let mut pp = vec![0u32; COORDINATION_BINS];
    let mut all = vec![0u32; COORDINATION_BINS];
    for (k, x) in sim.particles.position.iter().enumerate() {
        let s = (x.z - ex.opening_end) / ex.barrel_diameter;
        if ex.periodic_leads.is_none() && !(a..=b).contains(&s) {
            continue;
        }
        pp[(with_particles[k] as usize).min(COORDINATION_BINS - 1)] += 1;
        all[((with_particles[k] + with_walls[k]) as usize).min(COORDINATION_BINS - 1)] += 1;
    }
    driver.coordination.push((sim.time, pp, all));
}

/// `summary.json` `coordination`.
#[derive(Clone, Debug, Serialize)]
pub struct Coordination {
    /// Mean number of pellet–pellet contacts per pellet in the section.
    pub mean: f64,
    /// Mean number of contacts with pellets and walls together.
    pub mean_with_walls: f64,
    /// Fractions of pellets with 0, 1, 2, … pellet–pellet contacts (the last bin holds 15 or more).
    pub histogram: Vec<f64>,
    /// Fractions with 0, 1, 2, … contacts of both kinds.
    pub histogram_with_walls: Vec<f64>,
    /// The monitored section [s0, s1] in barrel diameters downstream of the feed opening.
    pub region_s_d: [f64; 2],
    /// Pellet samples averaged (pellets × output rows in the window).
    pub samples: u64,
}

/// `profiles/coordination.csv`: contacts, fraction (pellet–pellet), fraction_with_walls.
fn write_coordination_profile(out: &Path, c: &Coordination) -> Result<(), RunError> {
    let mut table = CsvTable::new(&["contacts", "fraction", "fraction_with_walls"]);
    for (k, (a, b)) in c.histogram.iter().zip(&c.histogram_with_walls).enumerate() {
        table.push(vec![k as f64, *a, *b]);
    }
    let dir = out.join("profiles");
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let path = dir.join("coordination.csv");
    table.write(&path).map_err(io_err(&path))
}

/// The coordination figures over the rows from `t0` on.
fn coordination_figures(scenario: &Scenario, driver: &DriverState, t0: f64) -> Option<Coordination> {
    let region = coordination_section(scenario)?;
    let mut pp = vec![0u64; COORDINATION_BINS];
    let mut all = vec![0u64; COORDINATION_BINS];
    for (_, h, w) in driver.coordination.iter().filter(|r| r.0 >= t0) {
        for k in 0..COORDINATION_BINS {
            pp[k] += u64::from(h[k]);
            all[k] += u64::from(w[k]);
        }
    }
    let samples: u64 = pp.iter().sum();
    if samples == 0 {
        return None;
    }
    let mean = |h: &[u64]| h.iter().enumerate().map(|(k, n)| k as f64 * *n as f64).sum::<f64>() / samples as f64;
    let fractions = |h: &[u64]| h.iter().map(|n| *n as f64 / samples as f64).collect();
    Some(Coordination {
        mean: mean(&pp),
        mean_with_walls: mean(&all),
        histogram: fractions(&pp),
        histogram_with_walls: fractions(&all),
        region_s_d: region,
        samples,
    })
}

/// The screw and throughput figures of an extruder run from its `stats.csv` rows, averaged
/// over the second half of the run, with a warning for each figure that cannot be measured.
fn extruder_figures(
    scenario: &Scenario,
    stats: &CsvTable,
    end: f64,
) -> (Option<ScrewFigures>, Option<Throughput>, Vec<String>) {
    use screwdem::measure::signal::{dominant_frequency, mean_std};
    let Some(ex) = &scenario.extruder else { return (None, None, Vec::new()) };
    let mut warnings = Vec::new();
    let column = |name: &str| STATS_COLUMNS.iter().position(|c| *c == name).expect("known column");
    let (t_col, m_col, q_col) = (column("time_s"), column("discharged_kg"), column("drive_torque_n_m"));
    let window = [0.5 * end, end];
    let rows: Vec<&Vec<f64>> = stats.rows().iter().filter(|r| r[t_col] >= window[0]).collect();
    let omega = ex.screw_rpm * 2.0 * std::f64::consts::PI / 60.0;
    let torques: Vec<f64> = rows.iter().map(|r| r[q_col]).collect();
    let torque = mean_std(&torques).map(|(mean, std)| MeanStd { mean, std });
    if torque.is_none() {
        warnings.push("screw torque and power: no output row in the second half of the run; run longer".into());
    }
    let power = torque.as_ref().map(|t| MeanStd { mean: t.mean * omega, std: t.std * omega });
    // Discharge rate between consecutive rows (kg/h).
    let rates: Vec<f64> =
        rows.windows(2).map(|w| (w[1][m_col] - w[0][m_col]) / (w[1][t_col] - w[0][t_col]) * 3600.0).collect();
    let discharged = rows.last().zip(rows.first()).is_some_and(|(b, a)| b[m_col] > a[m_col]);
    let kg_per_h = if discharged {
        mean_std(&rates).map(|(mean, std)| MeanStd { mean, std })
    } else {
        warnings.push(format!(
            "throughput: no pellet left the machine during the averaging window {:.3}–{:.3} s; run longer (the screw fills in a few seconds)",
            window[0], window[1]
        ));
        None
    };
    let spectrum_peak_hz = if discharged { dominant_frequency(&rates, scenario.output.interval) } else { None };
    if discharged && spectrum_peak_hz.is_none() {
        warnings.push("throughput spectrum: fewer than 4 rate samples in the window".into());
    }
    let flight_frequency = f64::from(ex.starts) * ex.screw_rpm / 60.0;
    if let Some(warning) = discharged.then(|| aliasing_warning(flight_frequency, scenario.output.interval)).flatten() {
        warnings.push(warning);
    }
    let friction = |name: &str| -> Option<f64> {
        let wall = scenario.walls.iter().find(|w| w.name == name)?;
        let feed = scenario.feeders.first().map(|f| f.material).or(scenario.groups.first().map(|g| g.material))?;
        scenario
            .laws
            .iter()
            .find(|l| l.materials == [feed, wall.material] || l.materials == [wall.material, feed])
            .map(|l| l.law.tangential.friction())
    };
    let barrel_name = if ex.periodic_leads.is_some() { "barrel" } else { "housing" };
    let plug = match (friction(barrel_name), friction("screw")) {
        (Some(fb), Some(fs)) => plug_flow(scenario, fb, fs),
        _ => None,
    };
    if plug.is_none() {
        warnings.push("darnell_mol_kg_per_h: the plug-flow model predicts no conveying for these frictions".into());
    }
    (
        Some(ScrewFigures { rpm: ex.screw_rpm, frequency_hz: ex.screw_rpm / 60.0, torque_n_m: torque, power_w: power }),
        Some(Throughput {
            kg_per_h,
            steady_window_s: window,
            spectrum_peak_hz,
            darnell_mol_kg_per_h: plug.map(|p| p.throughput * 3600.0),
            solid_nut_kg_per_h: plug.map(|p| p.solid_nut * 3600.0),
            darnell_mol_mobilised_kg_per_h: None,
            darnell_mol_effective_kg_per_h: None,
            planes: Vec::new(),
        }),
        warnings,
    )
}

/// A warning when the flights' passing frequency f = p·N/60 (Hz) is at or above the Nyquist
/// frequency 1/(2Δt) of output rows `interval` = Δt (s) apart: a discharge pulsing at f then
/// shows in the rate spectra (the exit's and the planes') at an alias |f − k/Δt|, not at f.
fn aliasing_warning(flight_frequency: f64, interval: f64) -> Option<String> {
    let nyquist = 0.5 / interval;
    (flight_frequency >= nyquist).then(|| {
        let alias = (flight_frequency - (flight_frequency * interval).round() / interval).abs();
        format!(
            "throughput spectrum: the flights pass at {flight_frequency:.3} Hz, at or above the Nyquist frequency \
             {nyquist:.3} Hz of the output rows (output.interval = {interval} s), so pulses at that frequency \
             show at the alias {alias:.3} Hz; set output.interval below {:.3e} s to resolve them",
            0.5 / flight_frequency
        )
    })
}

/// The Darnell–Mol prediction of an extruder scenario's geometry and speed for barrel and screw
/// frictions `fb` and `fs`, at bulk density 0.55 × the pellet density; `None` without an
/// extruder or pellets, or when the plug does not convey.
fn plug_flow(scenario: &Scenario, fb: f64, fs: f64) -> Option<screwdem::measure::plug_flow::PlugFlow> {
    use screwdem::measure::plug_flow::{PlugFlowInput, darnell_mol};
    let ex = scenario.extruder.as_ref()?;
    let pellet_density = scenario
        .feeders
        .first()
        .map(|f| f.density)
        .or(scenario.groups.first().map(|g| scenario.materials[g.material as usize].density))?;
    darnell_mol(&PlugFlowInput {
        barrel_diameter: ex.barrel_diameter,
        channel_depth: ex.channel_depth,
        lead: ex.lead,
        flight_width: ex.flight_width,
        starts: ex.starts,
        barrel_friction: fb,
        screw_friction: fs,
        bulk_density: 0.55 * pellet_density,
        speed: ex.screw_rpm / 60.0,
    })
}

/// Number of steps that covers `duration` with step `dt` (a final partial step is not taken).
pub fn step_count(duration: f64, dt: f64) -> u64 {
    ((duration / dt) * (1.0 + 1e-12)).floor() as u64
}

fn unix_now() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// Runs `op` on a thread of rayon's pool (the global one unless the caller installed another),
/// at once when the caller is one. The time step's parallel stages are then split from a thread
/// of the pool, which works on them itself and finds the other threads still awake between
/// stages; called from outside, every stage would be handed to the pool while the caller
/// sleeps, two thread wake-ups per stage (docs/performance.md, round 31: the chute port on one
/// thread a median 36 % faster, on two 14 %; results unchanged bit for bit).
pub fn on_pool<R: Send>(op: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| op())
}

/// Runs `scenario` to its duration in a new output folder; `progress` is called after every
/// output interval. The run takes place on a thread of rayon's pool ([`on_pool`]).
pub fn run(
    scenario: &Scenario,
    opts: &RunOptions,
    progress: impl FnMut(&Progress) + Send,
) -> Result<Summary, RunError> {
    on_pool(|| run_on_pool(scenario, opts, progress))
}

fn run_on_pool(scenario: &Scenario, opts: &RunOptions, progress: impl FnMut(&Progress)) -> Result<Summary, RunError> {
    let out = &opts.out_dir;
    if out.exists() {
        if !opts.force {
            return Err(RunError::OutputExists(out.clone()));
        }
        std::fs::remove_dir_all(out).map_err(io_err(out))?;
    }
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let scenario_path = out.join("scenario.toml");
    write_atomic(&scenario_path, scenario.source_text.as_bytes()).map_err(io_err(&scenario_path))?;
    let sim = scenario.build()?;
    let wall_header = wall_columns(&sim);
    let mut driver = DriverState {
        stats: CsvTable::new(&STATS_COLUMNS),
        walls: CsvTable::new(&wall_header.iter().map(String::as_str).collect::<Vec<_>>()),
        trajectory: CsvTable::new(&TRAJECTORY_COLUMNS),
        started_unix: unix_now(),
        ..Default::default()
    };
    driver.stats.push(stats_row(&sim));
    driver.walls.push(wall_row(&sim));
    sample_coordination(scenario, &sim, &mut driver);
    if let Some(probes) = crate::probes::ProbeGeometry::new(scenario) {
        driver.probes = probes.initial_state(&sim);
    }
    if !scenario.output.trajectory_ids.is_empty() {
        trajectory_rows(&sim, &scenario.output.trajectory_ids, &mut driver.trajectory);
    }
    if scenario.output.vtk_interval.is_some() {
        write_frame(out, scenario, &sim, &mut driver.frames)?;
    }
    drive(scenario, sim, driver, scenario.duration, 0, opts, progress)
}

/// Continues the run in `dir` from its newest usable checkpoint, to `duration` (s) if given,
/// else to the duration it was started with. Notes about skipped corrupt checkpoints go to
/// `notes`. The run takes place on a thread of rayon's pool ([`on_pool`]).
pub fn resume(
    dir: &Path,
    duration: Option<f64>,
    opts: &RunOptions,
    notes: &mut Vec<String>,
    progress: impl FnMut(&Progress) + Send,
) -> Result<Summary, RunError> {
    on_pool(|| resume_on_pool(dir, duration, opts, notes, progress))
}

fn resume_on_pool(
    dir: &Path,
    duration: Option<f64>,
    opts: &RunOptions,
    notes: &mut Vec<String>,
    progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let (ckpt, _path, skipped) = checkpoint::load_latest(dir)?;
    notes.extend(skipped);
    let scenario = Scenario::parse(&ckpt.scenario_file, &ckpt.scenario_text)?;
    let duration = duration.unwrap_or(ckpt.duration);
    if step_count(duration, scenario.settings.dt) < ckpt.snapshot.steps {
        return Err(RunError::DurationTooShort { requested: duration, reached: ckpt.snapshot.time });
    }
    let mut sim = scenario.build_empty()?;
    sim.restore(ckpt.snapshot);
    let resumed = read_resumed(dir) + 1;
    let opts = RunOptions { out_dir: dir.to_path_buf(), ..opts.clone() };
    drive(&scenario, sim, ckpt.driver, duration, resumed, &opts, progress)
}

fn read_resumed(dir: &Path) -> u32 {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["resumed"].as_u64())
        .unwrap_or(0) as u32
}

/// Writes ParaView frame `frames.len()`: the particles (`vtk/particles_NNNNN.vtp`) and the walls
/// at their pose at this time (`vtk/geometry_NNNNN.vtp`, the screw at its current angle), and
/// rewrites the two series `particles.pvd` and `geometry.pvd`.
fn write_frame(
    out: &Path,
    scenario: &Scenario,
    sim: &Simulation,
    frames: &mut Vec<(f64, String)>,
) -> Result<(), RunError> {
    let vtk_dir = out.join("vtk");
    std::fs::create_dir_all(&vtk_dir).map_err(io_err(&vtk_dir))?;
    let index = frames.len();
    let name = format!("particles_{index:05}.vtp");
    let path = vtk_dir.join(&name);
    write_atomic(&path, &vtk_frame(sim)).map_err(io_err(&path))?;
    let extent = scenario.settings.domain.lengths().max_element().max(0.1);
    let meshes = crate::geometry::wall_meshes(scenario, sim.time, &frame_resolution(extent), 0.5 * extent);
    let geometry_path = vtk_dir.join(geometry_frame_name(index));
    write_atomic(&geometry_path, &crate::geometry::vtp_bytes(&meshes)).map_err(io_err(&geometry_path))?;
    frames.push((sim.time, format!("vtk/{name}")));
    let pvd = out.join("particles.pvd");
    write_atomic(&pvd, &collection(frames)).map_err(io_err(&pvd))?;
    let geometry: Vec<(f64, String)> =
        frames.iter().enumerate().map(|(k, (t, _))| (*t, format!("vtk/{}", geometry_frame_name(k)))).collect();
    let geometry_pvd = out.join("geometry.pvd");
    write_atomic(&geometry_pvd, &collection(&geometry)).map_err(io_err(&geometry_pvd))
}

fn geometry_frame_name(index: usize) -> String {
    format!("geometry_{index:05}.vtp")
}

/// Meshing of the per-frame geometry for a scenario of size `extent` (m): 5° steps and edges of
/// at most 2.5 % of the extent keep a frame small (about 3 MB for the paper's machine) while the
/// flight still reads as a helix; `screwdem geometry` writes finer meshes. Infinite planes are
/// drawn as squares of half-size extent/2.
fn frame_resolution(extent: f64) -> screwdem::walls::mesh::Resolution {
    screwdem::walls::mesh::Resolution::new(5f64.to_radians(), 0.025 * extent)
}

/// The probes' work after step number `step`: tag the tracers when their time comes, check
/// plane crossings, take a sample in the averaging window, and write due snapshots.
#[allow(clippy::too_many_arguments)]
fn probe_step(
    probes: &crate::probes::ProbeGeometry,
    out: &Path,
    sim: &mut Simulation,
    state: &mut crate::probes::ProbeState,
    step: u64,
    probe_every: u64,
    crossing_every: u64,
    dt: f64,
) -> Result<(), RunError> {
    let spec = probes.spec;
    if let Some(rtd) = &spec.rtd
        && state.injected_at.is_none()
        && sim.time >= rtd.inject_at - 0.5 * dt
    {
        probes.inject(sim, state);
    }
    if step.is_multiple_of(crossing_every) {
        probes.check_crossings(sim, state);
    }
    if step.is_multiple_of(probe_every) && sim.time >= spec.average_from - 0.5 * dt {
        probes.sample(sim, state);
    }
    if spec.snapshots.get(state.snapshots.len()).is_some_and(|&t| sim.time >= t - 0.5 * dt) {
        probes.snapshot(out, sim, state).map_err(io_err(&out.join("snapshots")))?;
    }
    Ok(())
}

/// Steps `sim` to `duration`, writing outputs, periodic checkpoints and the summary.
fn drive(
    scenario: &Scenario,
    mut sim: Simulation,
    mut driver: DriverState,
    duration: f64,
    resumed: u32,
    opts: &RunOptions,
    mut progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let out = &opts.out_dir;
    let dt = scenario.settings.dt;
    let total_steps = step_count(duration, dt);
    let output = &scenario.output;
    let every = |interval: f64| ((interval / dt).round() as u64).max(1);
    let stats_every = every(output.interval);
    let trajectory_every = every(output.trajectory_interval);
    let vtk_every = output.vtk_interval.map(every);
    let checkpoint_every = output.checkpoint_minutes * 60.0;
    let probes = crate::probes::ProbeGeometry::new(scenario);
    let probe_every = probes.as_ref().map_or(u64::MAX, |p| every(p.spec.interval));
    let crossing_every = every(crate::probes::CROSSING_INTERVAL);
    let save = |sim: &Simulation, driver: &DriverState, wall: f64| -> Result<PathBuf, RunError> {
        let mut d = driver.clone();
        d.wall_time += wall;
        Ok(checkpoint::write(
            out,
            &Checkpoint {
                version: env!("CARGO_PKG_VERSION").to_string(),
                scenario_file: scenario.file.clone(),
                scenario_text: scenario.source_text.clone(),
                duration,
                threads: opts.threads,
                snapshot: sim.snapshot(),
                driver: d,
            },
        )?)
    };
    let write_tables = |driver: &DriverState| -> Result<(), RunError> {
        let stats_path = out.join("stats.csv");
        driver.stats.write(&stats_path).map_err(io_err(&stats_path))?;
        let walls_path = out.join("walls.csv");
        driver.walls.write(&walls_path).map_err(io_err(&walls_path))?;
        if !output.trajectory_ids.is_empty() {
            let path = out.join("trajectory.csv");
            driver.trajectory.write(&path).map_err(io_err(&path))?;
        }
        Ok(())
    };

    let started = Instant::now();
    let mut last_checkpoint = Instant::now();
    let mut particle_steps: u64 = 0;
    let mut last_good = save(&sim, &driver, 0.0)?;
    let mut last_report = (sim.time, sim.counts.removed_mass.iter().sum::<f64>());
    while sim.steps < total_steps {
        let n = sim.particles.len() as u64;
        if let Err(e) = sim.step() {
            write_tables(&driver)?;
            return Err(RunError::Step { time: sim.time, source: e, checkpoint: last_good.display().to_string() });
        }
        particle_steps += n;
        let step = sim.steps;
        if let Some(probes) = &probes {
            probe_step(probes, out, &mut sim, &mut driver.probes, step, probe_every, crossing_every, dt)?;
        }
        if !output.trajectory_ids.is_empty() && step.is_multiple_of(trajectory_every) {
            trajectory_rows(&sim, &output.trajectory_ids, &mut driver.trajectory);
        }
        if vtk_every.is_some_and(|k| step.is_multiple_of(k)) {
            write_frame(out, scenario, &sim, &mut driver.frames)?;
        }
        if step.is_multiple_of(stats_every) {
            driver.stats.push(stats_row(&sim));
            driver.walls.push(wall_row(&sim));
            sample_coordination(scenario, &sim, &mut driver);
            if let Some(probes) = &probes {
                probes.record_throughput(&sim, &mut driver.probes);
            }
            let elapsed = started.elapsed().as_secs_f64();
            let removed_mass: f64 = sim.counts.removed_mass.iter().sum();
            let span = sim.time - last_report.0;
            progress(&Progress {
                time: sim.time,
                duration,
                particles: sim.particles.len(),
                particle_steps_per_second: if elapsed > 0.0 { particle_steps as f64 / elapsed } else { 0.0 },
                throughput_kg_per_h: if span > 0.0 { (removed_mass - last_report.1) / span * 3600.0 } else { 0.0 },
                lost: sim.counts.lost,
            });
            last_report = (sim.time, removed_mass);
        }
        let interrupted = opts.interrupt.as_ref().is_some_and(|f| f.load(Ordering::SeqCst));
        if interrupted || last_checkpoint.elapsed().as_secs_f64() >= checkpoint_every {
            let mut d = driver.clone();
            d.particle_steps += particle_steps;
            last_good = save(&sim, &d, started.elapsed().as_secs_f64())?;
            last_checkpoint = Instant::now();
            if interrupted {
                write_tables(&driver)?;
                return Err(RunError::Interrupted { time: sim.time, checkpoint: last_good, dir: out.clone() });
            }
        }
    }
    let wall_time = started.elapsed().as_secs_f64();
    let resident_after_loop = crate::memory::status_bytes("VmRSS");
    write_tables(&driver)?;
    driver.particle_steps += particle_steps;
    save(&sim, &driver, wall_time)?;
    let total_wall = driver.wall_time + wall_time;

    let removed: u64 = sim.counts.removed.iter().sum();
    let (screw, mut throughput, mut figure_warnings) = extruder_figures(scenario, &driver.stats, sim.time);
    let probe_figures = match &probes {
        Some(p) => p.finish(out, &driver.probes, sim.time).map_err(io_err(out))?,
        None => crate::probes::ProbeFigures::default(),
    };
    figure_warnings.extend(probe_figures.warnings);
    if let Some(t) = throughput.as_mut() {
        t.planes = probe_figures.planes;
        if let Some(crate::probes::WallFriction { barrel: Some(b), screw: Some(s), .. }) = &probe_figures.wall_friction
        {
            let kg_per_h = |fb: f64, fs: f64| plug_flow(scenario, fb, fs).map(|p| p.throughput * 3600.0);
            t.darnell_mol_mobilised_kg_per_h = kg_per_h(b.mobilised, s.mobilised);
            t.darnell_mol_effective_kg_per_h = kg_per_h(b.effective, s.effective);
        }
    }
    let coordination = coordination_figures(scenario, &driver, 0.5 * sim.time);
    if let Some(c) = &coordination {
        write_coordination_profile(out, c)?;
    }
    if scenario.extruder.is_some() && coordination.is_none() {
        figure_warnings.push(format!(
            "coordination: no pellet in the section s = {:?} D during the averaging window; run longer",
            coordination_section(scenario).unwrap_or_default()
        ));
    }
    let summary = Summary {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scenario: scenario.name.clone(),
        seed: scenario.seed,
        threads: opts.threads,
        simulated_time_s: sim.time,
        steps: sim.steps,
        dt_s: dt,
        wall_time_s: total_wall,
        particle_steps_per_second: if total_wall > 0.0 { driver.particle_steps as f64 / total_wall } else { 0.0 },
        particles: ParticleCounts {
            inserted: sim.counts.inserted,
            removed,
            in_system: sim.particles.len() as u64,
            lost: sim.counts.lost,
        },
        sinks: sim
            .sinks
            .iter()
            .enumerate()
            .map(|(k, s)| SinkCount {
                name: s.name.clone(),
                removed: sim.counts.removed[k],
                removed_mass_kg: sim.counts.removed_mass[k],
            })
            .collect(),
        escapes: sim.counts.escapes.clone(),
        walls: wall_load_figures(&sim),
        kinetic_energy_j: 0.0
            + sim.particles.translational_kinetic_energy()
            + sim.particles.rotational_kinetic_energy(),
        stages_s: sim.timers,
        warnings: [scenario.warnings.clone(), figure_warnings].concat(),
        resumed,
        screw,
        throughput,
        coordination,
        velocity: probe_figures.velocity,
        pressure_kpa: probe_figures.pressure_kpa,
        pressure_faces_kpa: probe_figures.pressure_faces_kpa,
        temperature_c: probe_figures.temperature_c,
        rtd: probe_figures.rtd,
        fill_degree: probe_figures.fill_degree,
        wall_friction: probe_figures.wall_friction,
        depth_profile: probe_figures.depth_profile,
        memory: crate::memory::Memory {
            resident_bytes_after_loop: resident_after_loop,
            peak_resident_bytes: crate::memory::status_bytes("VmHWM"),
            bytes_per_particle_after_loop: resident_after_loop
                .filter(|_| !sim.particles.is_empty())
                .map(|b| b as f64 / sim.particles.len() as f64),
        },
    };
    let summary_path = out.join("summary.json");
    let json = serde_json::to_vec_pretty(&summary).expect("summary serialises");
    write_atomic(&summary_path, &json).map_err(io_err(&summary_path))?;
    crate::report::write_report(out)
        .map_err(|e| RunError::Io { path: out.join("report.html"), source: std::io::Error::other(e.to_string()) })?;
    let manifest = crate::manifest::Manifest::new(scenario, opts.threads, driver.started_unix, unix_now());
    let manifest_path = out.join("manifest.json");
    write_atomic(&manifest_path, &serde_json::to_vec_pretty(&manifest).expect("manifest serialises"))
        .map_err(io_err(&manifest_path))?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::{aliasing_warning, drive_torque};
    use crate::test_support::{pellet, simulation, walton_laws};
    use screwdem::DVec3;
    use screwdem::walls::{Revolution, Rotation, Side, Wall};

    /// A frozen pellet pressed into a drum that turns at Ω: once sliding, the drum drags it
    /// with μ·N, so the drive must supply torque μ·N·(R + α/2) (the contact point lies at
    /// mid-overlap, between the drum surface and the pellet surface sunk α beyond it), for
    /// either sense of rotation.
    #[test]
    fn drive_torque_is_friction_times_lever() {
        for rate in [3.0, -3.0] {
            let (radius, pellet_radius, overlap, k1, mu) = (0.05, 1.5e-3, 1e-4, 375.0, 0.3);
            let drum = Revolution::cylinder(DVec3::ZERO, DVec3::Z, radius, -0.01, 0.01, Side::Inside).unwrap();
            let mut wall = Wall::fixed("drum", Box::new(drum), 0);
            wall.rotation = Some(Rotation { origin: DVec3::ZERO, axis: DVec3::Z, rate });
            let frozen =
                pellet(DVec3::new(radius - pellet_radius + overlap, 0.0, 0.0), DVec3::ZERO, pellet_radius, true);
            let mut sim = simulation(walton_laws(k1, mu), vec![wall], [frozen]);
            for _ in 0..200 {
                sim.step().unwrap();
            }
            let expected = mu * k1 * overlap * (radius + 0.5 * overlap);
            let got = drive_torque(&sim);
            assert!((got / expected - 1.0).abs() < 1e-9, "rate {rate}: {got} vs {expected}");
        }
    }

    /// Rows 0.05 s apart resolve pulses below 10 Hz: 100 rpm (1.67 Hz) passes quietly, 600 rpm
    /// (10 Hz, the Nyquist frequency itself) and 700 rpm (11.67 Hz, seen at 20 − 11.67 =
    /// 8.33 Hz) are warned of, as is a two-start screw at 400 rpm (13.3 Hz, seen at 6.67 Hz).
    #[test]
    fn pulses_above_the_nyquist_frequency_of_the_output_rows_are_warned_of() {
        assert_eq!(aliasing_warning(100.0 / 60.0, 0.05), None);
        assert_eq!(aliasing_warning(9.99, 0.05), None);
        for (frequency, alias) in [(10.0, "10.000"), (700.0 / 60.0, "8.333"), (2.0 * 400.0 / 60.0, "6.667")] {
            let warning = aliasing_warning(frequency, 0.05).expect("above the Nyquist frequency");
            assert!(warning.contains(&format!("alias {alias} Hz")), "{warning}");
            assert!(warning.contains("output.interval"), "{warning}");
        }
    }
}
