//! The probes of an extruder run (SPEC §3): what they sample during the run and the figures
//! and profile files they give at its end.
//!
//! Sampling (every `probes.interval`, from `probes.average_from` on):
//! - mixing-cup velocity profile: pellets in a thin slab at the velocity plane, binned by their
//!   cross-channel position x*, down- and cross-channel components in the lab and screw frames
//!   normalised by V_b = π·D·N ([`screwdem::measure::channel`]);
//! - barrel pressure: transducer patches at the top of the barrel, the pellets' normal force
//!   over the patch area ([`screwdem::measure::pressure`]), binned by the cross-channel position
//!   of the channel under the patch centre (axial, as the paper presents its Fig. 5; samples
//!   with the flight under the centre are not binned), for the main face diameter and each
//!   compared one (`pressure.compare_diameters`) at the same samples;
//! - temperature field: the temperature slab binned by x* × y*;
//! - fill degree: the pellet volume inside the barrel bore per axial bin over the bin's channel
//!   volume (the channel cross-section times the bin length);
//! - feed-throat map: mean (v_z, v_y) of pellets near the mid-plane x = 0 in square bins;
//! - wall friction: for the pellets touching the barrel bore and the screw in the conveying
//!   section ([`FRICTION_SECTION_S_D`]), the sums of their normal forces, friction magnitudes
//!   and friction components along the directions plug-flow theory assumes ([`FrictionSums`]):
//!   the friction coefficient the bed actually mobilises at each surface, and where it points
//!   (the Darnell–Mol balance assumes the full μ, in those directions);
//! - depth profile: over the same section, the pellets in the channel binned by their depth y*
//!   ([`DEPTH_BINS`] bins from root to flight tip), their lab-frame circumferential and axial
//!   speeds and their angular speed about the axis (a rigid plug, as plug-flow theory has it,
//!   turns at one rate at every depth).
//!
//! Every stats row adds the cumulative mass that has crossed each throughput plane: the mass now
//! downstream of the plane plus the mass discharged, less the mass downstream at the start (net
//! flow, exact without tracking single pellets). At `rtd.inject_at` the pellets of each injection
//! region are tagged (tracer 1: feed-throat layer, 2: screw channel), and every
//! [`CROSSING_INTERVAL`] the driver records each tracer's first crossing of each plane downstream
//! of where it was tagged. Snapshots (pellet positions and tracer tags) are written at the
//! snapshot times for the pictures of the paper's Figs. 3–4.
//!
//! All accumulators live in [`ProbeState`], part of the checkpoint, so a resumed run measures
//! exactly what an uninterrupted one does.

use crate::output::CsvTable;
use crate::scenario::probes::{Injection, ProbeSpec};
use crate::scenario::{CELSIUS_TO_KELVIN, ExtruderInfo, Scenario, WallShape};
use screwdem::DVec3;
use screwdem::Simulation;
use screwdem::measure::channel::ChannelFrame;
use screwdem::measure::moments::Moments;
use screwdem::measure::pressure::Patch;
use screwdem::measure::rtd::cumulative_rtd;
use screwdem::walls::Screw;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Interval (s) between checks of the tracers' plane crossings: 2 ms, under 0.1 % of the
/// residence times through 1 D at the paper's speeds.
pub const CROSSING_INTERVAL: f64 = 2e-3;

/// Depth (in D) below the barrel top within which pellet centres count for a transducer: 0.1 D
/// (5 mm in the paper's machine, more than a pellet diameter).
const PATCH_DEPTH_D: f64 = 0.1;

/// The conveying section (s/D downstream of the feed opening) over which the wall friction is
/// summed: from the opening to just before the exit region; the whole section of a periodic
/// screw.
pub const FRICTION_SECTION_S_D: [f64; 2] = [0.0, 4.0];

/// Depth bins of the depth profile, of equal width in y* from the root (0) to the flight tip (1).
pub const DEPTH_BINS: usize = 5;

/// Sums over the probe samples of the contact forces at one surface (N).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrictionSums {
    /// Σ N over the touching pellet–surface contacts.
    pub normal: f64,
    /// Σ |F_t| over the same contacts (for a pellet touching two features of the surface at
    /// once, the length of their sum).
    pub tangential: f64,
    /// Σ −F_t·e along two directions e at each pellet: at the barrel the screw's sense of
    /// turning and +z (the barrel holds back pellets that turn with the screw and move toward
    /// the exit); at the screw the down-channel and the cross-channel directions
    /// ([`ChannelFrame::directions`]; the screw holds back pellets that move down the channel
    /// relative to it).
    pub against: [f64; 2],
}

/// One tagged pellet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tracer {
    pub id: u64,
    pub tag: u32,
    /// z when tagged (m).
    pub start_z: f64,
    /// First crossing time of each RTD plane (s), once crossed.
    pub crossed: Vec<Option<f64>>,
}

/// The probes' accumulators (saved state).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ProbeState {
    /// Per x* bin: lab cross, lab down, screw cross, screw down (normalised by V_b).
    pub velocity: Vec<[Moments; 4]>,
    /// Per transducer plane, per x* bin (kPa).
    pub pressure: Vec<Vec<Moments>>,
    /// The same for each compared face diameter (`pressure.compare_diameters`), face-major.
    pub pressure_faces: Vec<Vec<Vec<Moments>>>,
    /// x-major grid of (x*, y*) bins (°C).
    pub temperature: Vec<Moments>,
    /// Per axial bin, the fill fraction of each sample.
    pub fill: Vec<Moments>,
    /// z-major grid of (z, y) bins: v_z, v_y (m/s).
    pub throat: Vec<[Moments; 2]>,
    /// Mobilised friction at the barrel bore and at the screw, in the conveying section.
    pub wall_friction: [FrictionSums; 2],
    /// Per y* bin, in the conveying section, lab frame: circumferential speed in the screw's
    /// sense of turning (m/s), axial speed (m/s), angular speed about the axis (rad/s).
    pub depth: Vec<[Moments; 3]>,
    /// Probe samples taken in the averaging window.
    pub samples: u64,
    /// Tagged pellets, sorted by id; empty until the injection.
    pub tracers: Vec<Tracer>,
    /// Time of the injection (s), once done.
    pub injected_at: Option<f64>,
    /// Rows (time, exit kg, crossed kg per plane) of `throughput.csv`.
    pub throughput: CsvTable,
    /// Mass downstream of each throughput plane at the start (kg).
    pub initial_downstream: Vec<f64>,
    /// Snapshots written: (time, relative file).
    pub snapshots: Vec<(f64, String)>,
}

/// The fixed geometry the probes work with.
pub struct ProbeGeometry<'a> {
    pub spec: &'a ProbeSpec,
    pub info: &'a ExtruderInfo,
    screw: Screw,
    /// Rotation rate of the screw about +z (rad/s).
    rate_z: f64,
    /// Index of the wall that carries the barrel bore ("housing", or "barrel" for a section).
    barrel_wall: Option<usize>,
    /// Index of the screw wall.
    screw_wall: usize,
}

impl<'a> ProbeGeometry<'a> {
    /// The probes of an extruder scenario; `None` without one (or without a screw turning
    /// about the z axis).
    pub fn new(scenario: &'a Scenario) -> Option<Self> {
        let (spec, info) = (scenario.probes.as_ref()?, scenario.extruder.as_ref()?);
        let screw_wall = scenario.walls.iter().position(|w| w.name == "screw")?;
        let screw_spec = &scenario.walls[screw_wall];
        let WallShape::Screw(screw) = &screw_spec.shape else { return None };
        let rate_z = match screw_spec.build().rotation {
            Some(r) if r.axis.truncate().length() < 1e-12 && r.origin.truncate().length() < 1e-12 => r.rate * r.axis.z,
            Some(_) => return None,
            None => 0.0,
        };
        let barrel_wall = scenario.walls.iter().position(|w| w.name == "housing" || w.name == "barrel");
        Some(Self { spec, info, screw: *screw, rate_z, barrel_wall, screw_wall })
    }

    fn frame(&self, t: f64) -> ChannelFrame {
        ChannelFrame::new(self.screw, self.rate_z * t, self.rate_z)
    }

    /// z (m) of the plane at s/D.
    fn z_of(&self, s_d: f64) -> f64 {
        self.info.opening_end + s_d * self.info.barrel_diameter
    }

    /// Axial range (m) of the fill-degree bins: the flights inside the barrel.
    fn fill_range(&self) -> (f64, f64) {
        let d = self.screw.dimensions();
        (d.start.max(-self.info.opening_end), d.end.min(self.info.barrel_end))
    }

    /// Axial range (m) of [`FRICTION_SECTION_S_D`], the whole length of a periodic section.
    fn friction_range(&self) -> (f64, f64) {
        match self.info.periodic_leads {
            Some(_) => (f64::NEG_INFINITY, f64::INFINITY),
            None => (self.z_of(FRICTION_SECTION_S_D[0]), self.z_of(FRICTION_SECTION_S_D[1])),
        }
    }

    fn fill_bins(&self) -> usize {
        let (a, b) = self.fill_range();
        (((b - a) / self.spec.fill_bin).round() as usize).max(1)
    }

    /// (z bins, y bins) of the throat map.
    fn throat_bins(&self) -> Option<(usize, usize)> {
        let t = self.spec.throat.as_ref()?;
        let n = |r: [f64; 2]| (((r[1] - r[0]) / t.bin).ceil() as usize).max(1);
        Some((n(t.z_range), n(t.y_range)))
    }

    /// Empty accumulators sized for this scenario, and the initial downstream masses.
    pub fn initial_state(&self, sim: &Simulation) -> ProbeState {
        let spec = self.spec;
        let mut header = vec!["time_s".to_string(), "exit_kg".to_string()];
        header.extend(spec.throughput_planes_s_d.iter().map(|s| plane_column(*s)));
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut state = ProbeState {
            velocity: vec![[Moments::default(); 4]; spec.velocity.x_bins],
            pressure: vec![vec![Moments::default(); spec.pressure.bins]; spec.pressure.planes_s_d.len()],
            pressure_faces: vec![
                vec![vec![Moments::default(); spec.pressure.bins]; spec.pressure.planes_s_d.len()];
                spec.pressure.compare_diameters.len()
            ],
            temperature: vec![Moments::default(); spec.temperature.x_bins * spec.temperature.y_bins],
            fill: vec![Moments::default(); self.fill_bins()],
            throat: vec![[Moments::default(); 2]; self.throat_bins().map_or(0, |(a, b)| a * b)],
            depth: vec![[Moments::default(); 3]; DEPTH_BINS],
            throughput: CsvTable::new(&header),
            initial_downstream: self.downstream_masses(sim),
            ..Default::default()
        };
        self.record_throughput(sim, &mut state);
        state
    }

    fn downstream_masses(&self, sim: &Simulation) -> Vec<f64> {
        let p = &sim.particles;
        self.spec
            .throughput_planes_s_d
            .iter()
            .map(|&s| {
                let z = self.z_of(s);
                p.position.iter().zip(&p.mass).filter(|(x, _)| x.z > z).map(|(_, m)| m).sum()
            })
            .collect()
    }

    /// Adds a row to the throughput series (call with every stats row).
    pub fn record_throughput(&self, sim: &Simulation, state: &mut ProbeState) {
        let discharged: f64 = sim.counts.removed_mass.iter().sum();
        let mut row = vec![sim.time, discharged];
        let now = self.downstream_masses(sim);
        row.extend(now.iter().zip(&state.initial_downstream).map(|(m, m0)| m - m0 + discharged));
        state.throughput.push(row);
    }

    /// Takes one probe sample (velocity, pressure, temperature, fill, throat map, wall friction,
    /// depth profile).
    pub fn sample(&self, sim: &Simulation, state: &mut ProbeState) {
        let frame = self.frame(sim.time);
        let p = &sim.particles;
        let spec = self.spec;
        let vb = if self.info.barrel_speed > 0.0 { self.info.barrel_speed } else { 1.0 };
        let bin = |x: f64, n: usize| ((x * n as f64) as usize).min(n - 1);
        let rb = 0.5 * self.info.barrel_diameter;

        let (zv, hv) = (self.z_of(spec.velocity.plane_s_d), 0.5 * spec.velocity.thickness);
        let (zt, ht) = (self.z_of(spec.temperature.plane_s_d), 0.5 * spec.temperature.thickness);
        let (ty, tx) = (spec.temperature.y_bins, spec.temperature.x_bins);
        for k in 0..p.len() {
            let x = p.position[k];
            let in_velocity = (x.z - zv).abs() <= hv;
            let in_temperature = (x.z - zt).abs() <= ht;
            if !(in_velocity || in_temperature) || x.truncate().length() >= rb {
                continue;
            }
            let Some(c) = frame.locate(x, p.velocity[k]) else { continue };
            if in_velocity {
                let m = &mut state.velocity[bin(c.x_star, spec.velocity.x_bins)];
                for (acc, v) in m.iter_mut().zip([c.lab.0, c.lab.1, c.screw.0, c.screw.1]) {
                    acc.add(v / vb);
                }
            }
            if in_temperature {
                let j = bin(c.y_star.clamp(0.0, 1.0), ty);
                state.temperature[bin(c.x_star, tx) * ty + j].add(p.temperature[k] - CELSIUS_TO_KELVIN);
            }
        }

        if let Some(wall) = self.barrel_wall {
            let loads: Vec<(DVec3, DVec3)> =
                sim.wall_forces_on_particles(wall).map(|(s, f)| (p.position[s], f)).collect();
            let faces = std::iter::once((spec.pressure.diameter, &mut state.pressure))
                .chain(spec.pressure.compare_diameters.iter().copied().zip(state.pressure_faces.iter_mut()));
            for (diameter, planes) in faces {
                for (k, &s) in spec.pressure.planes_s_d.iter().enumerate() {
                    let centre = DVec3::new(0.0, rb, self.z_of(s));
                    let Some(x_star) = frame.cross_channel(centre) else { continue };
                    // Pellets touching the barrel top have centres a pellet radius below it.
                    let patch = Patch {
                        centre,
                        normal: DVec3::Y,
                        radius: 0.5 * diameter,
                        depth: PATCH_DEPTH_D * self.info.barrel_diameter,
                    };
                    let kpa = patch.pressure(loads.iter().copied()) / 1e3;
                    planes[k][bin(x_star, spec.pressure.bins)].add(kpa);
                }
            }
        }

        let (z0, z1) = self.friction_range();
        let turn = self.rate_z.signum();
        let walls = [self.barrel_wall, Some(self.screw_wall)];
        for (surface, (sums, wall)) in state.wall_friction.iter_mut().zip(walls).enumerate() {
            let Some(wall) = wall else { continue };
            for (slot, o) in sim.wall_outputs(wall) {
                let x = p.position[slot];
                if !(z0..=z1).contains(&x.z) {
                    continue;
                }
                sums.normal += o.normal_force;
                sums.tangential += o.friction.length();
                let (first, second) = if surface == 0 {
                    let r = x.truncate().length();
                    (turn * DVec3::new(-x.y / r, x.x / r, 0.0), DVec3::Z)
                } else {
                    frame.directions(x)
                };
                sums.against[0] -= o.friction.dot(first);
                sums.against[1] -= o.friction.dot(second);
            }
        }
        for k in 0..p.len() {
            let x = p.position[k];
            let r = x.truncate().length();
            if !(z0..=z1).contains(&x.z) || r >= rb {
                continue;
            }
            let Some(c) = frame.locate(x, p.velocity[k]) else { continue };
            let v = p.velocity[k];
            let circumferential = turn * (x.x * v.y - x.y * v.x) / r;
            let acc = &mut state.depth[bin(c.y_star.clamp(0.0, 1.0), DEPTH_BINS)];
            for (m, value) in acc.iter_mut().zip([circumferential, v.z, circumferential / r]) {
                m.add(value);
            }
        }

        let (z0, z1) = self.fill_range();
        let n_fill = state.fill.len();
        let bin_length = (z1 - z0) / n_fill as f64;
        let mut volume = vec![0.0; n_fill];
        for k in 0..p.len() {
            let x = p.position[k];
            if x.z >= z0 && x.z < z1 && x.truncate().length() < rb {
                volume[bin((x.z - z0) / (z1 - z0), n_fill)] += 4.0 / 3.0 * std::f64::consts::PI * p.radius[k].powi(3);
            }
        }
        for (acc, v) in state.fill.iter_mut().zip(volume) {
            acc.add(v / (self.info.channel_area * bin_length));
        }

        if let (Some(t), Some((nz, ny))) = (spec.throat.as_ref(), self.throat_bins()) {
            for k in 0..p.len() {
                let x = p.position[k];
                if x.x.abs() > 0.5 * t.thickness
                    || !(t.z_range[0]..t.z_range[1]).contains(&x.z)
                    || !(t.y_range[0]..t.y_range[1]).contains(&x.y)
                {
                    continue;
                }
                let iz = (((x.z - t.z_range[0]) / t.bin) as usize).min(nz - 1);
                let iy = (((x.y - t.y_range[0]) / t.bin) as usize).min(ny - 1);
                let acc = &mut state.throat[iz * ny + iy];
                acc[0].add(p.velocity[k].z);
                acc[1].add(p.velocity[k].y);
            }
        }
        state.samples += 1;
    }

    /// Tags the pellets of each injection region (once, at `rtd.inject_at`).
    pub fn inject(&self, sim: &mut Simulation, state: &mut ProbeState) {
        let Some(rtd) = self.spec.rtd.as_ref() else { return };
        let rb = 0.5 * self.info.barrel_diameter;
        let throat = self.info.feed_throat;
        let planes = rtd.planes_s_d.len();
        let p = &mut sim.particles;
        for k in 0..p.len() {
            let x = p.position[k];
            let injection = rtd.injections.iter().copied().find(|inj| match inj {
                Injection::FeedThroat => throat.is_some_and(|t| {
                    (rtd.layer[0]..rtd.layer[1]).contains(&x.y)
                        && x.x.abs() < 0.5 * t.width
                        && x.z.abs() < 0.5 * t.length
                }),
                Injection::ScrewChannel => {
                    let s = x.z - self.info.opening_end;
                    (rtd.channel[0]..rtd.channel[1]).contains(&s) && x.truncate().length() < rb
                }
            });
            if let Some(inj) = injection {
                p.tracer[k] = inj.tag();
                state.tracers.push(Tracer { id: p.id[k], tag: inj.tag(), start_z: x.z, crossed: vec![None; planes] });
            }
        }
        state.tracers.sort_by_key(|t| t.id);
        state.injected_at = Some(sim.time);
    }

    /// Records first crossings of the RTD planes by the tracers still in the machine.
    pub fn check_crossings(&self, sim: &Simulation, state: &mut ProbeState) {
        let Some(rtd) = self.spec.rtd.as_ref() else { return };
        if state.tracers.is_empty() {
            return;
        }
        let planes: Vec<f64> = rtd.planes_s_d.iter().map(|&s| self.z_of(s)).collect();
        // First crossing: the plane lies beyond where the tracer was tagged and it is past it now.
        let mark = |tracer: &mut Tracer, z_now: f64| {
            for (crossed, &z) in tracer.crossed.iter_mut().zip(&planes) {
                if crossed.is_none() && tracer.start_z < z && z_now >= z {
                    *crossed = Some(sim.time);
                }
            }
        };
        let p = &sim.particles;
        let mut present = vec![false; state.tracers.len()];
        for k in (0..p.len()).filter(|&k| p.tracer[k] != 0) {
            if let Ok(i) = state.tracers.binary_search_by_key(&p.id[k], |t| t.id) {
                present[i] = true;
                mark(&mut state.tracers[i], p.position[k].z);
            }
        }
        // Pellets are removed only at the exit: a tracer no longer present has crossed every
        // plane it had not yet been seen past.
        for (tracer, _) in state.tracers.iter_mut().zip(&present).filter(|(_, here)| !**here) {
            mark(tracer, f64::INFINITY);
        }
    }

    /// Writes snapshot `state.snapshots.len()` (ids, positions, radii, tracer tags).
    pub fn snapshot(&self, out: &Path, sim: &Simulation, state: &mut ProbeState) -> std::io::Result<()> {
        let dir = out.join("snapshots");
        std::fs::create_dir_all(&dir)?;
        let name = format!("snapshot_{:03}.csv", state.snapshots.len());
        let mut table = CsvTable::new(&["id", "x", "y", "z", "radius", "tracer"]);
        let p = &sim.particles;
        for k in 0..p.len() {
            let x = p.position[k];
            table.push(vec![p.id[k] as f64, x.x, x.y, x.z, p.radius[k], p.tracer[k] as f64]);
        }
        table.write(&dir.join(&name))?;
        state.snapshots.push((sim.time, format!("snapshots/{name}")));
        let mut index = CsvTable::new(&["index", "time_s"]);
        for (k, (t, _)) in state.snapshots.iter().enumerate() {
            index.push(vec![k as f64, *t]);
        }
        index.write(&dir.join("index.csv"))
    }
}

/// Header of the throughput column of the plane at s/D.
pub fn plane_column(s_d: f64) -> String {
    format!("crossed_kg_at_{}D", crate::output::format_number(s_d))
}

/// A bin's mean and standard deviation lists (`null` where empty).
#[derive(Clone, Debug, Serialize)]
pub struct Profile {
    pub mean: Vec<Option<f64>>,
    pub std: Vec<Option<f64>>,
}

impl Profile {
    fn of<'m>(bins: impl Iterator<Item = &'m Moments>) -> Self {
        let (mean, std) = bins.map(|m| (m.mean(), m.std())).unzip();
        Self { mean, std }
    }
}

/// Cross- and down-channel profiles in one frame.
#[derive(Clone, Debug, Serialize)]
pub struct FrameProfiles {
    pub cross: Profile,
    pub down: Profile,
}

/// `summary.json` `velocity`.
#[derive(Clone, Debug, Serialize)]
pub struct VelocityFigures {
    pub plane_s_d: f64,
    pub x_bins: Vec<f64>,
    /// Lab frame (barrel at rest), normalised by V_b.
    pub lab: FrameProfiles,
    /// Screw frame (co-rotating), normalised by V_b.
    pub screw: FrameProfiles,
    /// Pellet samples over all bins.
    pub samples: u64,
}

/// One entry of `summary.json` `pressure_kpa`.
#[derive(Clone, Debug, Serialize)]
pub struct PressureProfile {
    pub plane_s_d: f64,
    pub x_bins: Vec<f64>,
    pub mean: Vec<Option<f64>>,
    pub std: Vec<Option<f64>>,
    pub samples: Vec<u64>,
}

/// One entry of `summary.json` `pressure_faces_kpa`: the transducers with another face diameter,
/// at the same planes and bins as `pressure_kpa`.
#[derive(Clone, Debug, Serialize)]
pub struct FaceProfiles {
    pub diameter_m: f64,
    pub planes: Vec<PressureProfile>,
}

/// `summary.json` `temperature_c`.
#[derive(Clone, Debug, Serialize)]
pub struct TemperatureField {
    pub plane_s_d: f64,
    pub x_bins: Vec<f64>,
    pub y_bins: Vec<f64>,
    /// mean[i][j] at x_bins[i], y_bins[j] (°C).
    pub mean: Vec<Vec<Option<f64>>>,
    /// Mean over pellets in the channel core, x* and y* both within 0.25–0.75 (°C).
    pub core_mean: Option<f64>,
    /// Mean over the other pellets: within a quarter channel of the root, barrel or a flight (°C).
    pub wall_mean: Option<f64>,
}

/// One entry of `summary.json` `rtd`.
#[derive(Clone, Debug, Serialize)]
pub struct RtdFigure {
    pub injection: &'static str,
    pub plane_s_d: f64,
    /// Tracers tagged upstream of the plane.
    pub tracers: u64,
    /// Of those, the ones that crossed it before the end of the run (N_T of F).
    pub crossed: u64,
    pub mean_residence_time_s: Option<f64>,
    pub lambda: Vec<f64>,
    #[serde(rename = "F")]
    pub f: Vec<f64>,
}

/// `summary.json` `fill_degree`.
#[derive(Clone, Debug, Serialize)]
pub struct FillDegree {
    pub s_d: Vec<f64>,
    pub fraction: Vec<f64>,
}

/// Throughput through one plane (`summary.json` `throughput.planes`).
#[derive(Clone, Debug, Serialize)]
pub struct PlaneThroughput {
    pub plane_s_d: f64,
    pub kg_per_h: Option<crate::run::MeanStd>,
    /// Dominant frequency of the rate through the plane (Hz).
    pub spectrum_peak_hz: Option<f64>,
}

/// What the probes add to the summary.
#[derive(Clone, Debug, Default)]
pub struct ProbeFigures {
    pub wall_friction: Option<WallFriction>,
    pub depth_profile: Option<DepthProfile>,
    pub velocity: Option<VelocityFigures>,
    pub pressure_kpa: Option<Vec<PressureProfile>>,
    pub pressure_faces_kpa: Option<Vec<FaceProfiles>>,
    pub temperature_c: Option<TemperatureField>,
    pub rtd: Option<Vec<RtdFigure>>,
    pub fill_degree: Option<FillDegree>,
    pub planes: Vec<PlaneThroughput>,
    pub warnings: Vec<String>,
}

/// `summary.json` `wall_friction`: the friction the pellets mobilise at the walls of the
/// conveying section over the averaging window, Σ|F_t| / ΣN over the touching contacts (a
/// force-weighted mean; at most μ, equal to it where every contact slides).
#[derive(Clone, Debug, Default, Serialize)]
pub struct WallFriction {
    /// The section [s0, s1] (s/D downstream of the feed opening; `null` for a periodic screw,
    /// which is measured over its whole length).
    pub section_s_d: Option<[f64; 2]>,
    /// At the barrel bore.
    pub barrel: Option<SurfaceFriction>,
    /// At the screw (root, flanks and flight tips).
    pub screw: Option<SurfaceFriction>,
}

/// The friction mobilised at one surface.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SurfaceFriction {
    /// Σ|F_t| / ΣN.
    pub mobilised: f64,
    /// The part of it in the direction plug-flow theory puts the friction, over ΣN: at the
    /// barrel the length of the summed friction against the turn and along the axis (the
    /// direction of the pellets' slip on the barrel); at the screw its sum against the
    /// down-channel motion.
    pub effective: f64,
    /// Direction of the summed friction (degrees): at the barrel atan(axial/circumferential),
    /// the angle of the pellets' slip on the barrel, the solids conveying angle θ of plug-flow
    /// theory; at the screw its angle from the up-channel direction toward the cross-channel one.
    pub direction_deg: f64,
    /// Mean over the samples of the total normal force on the surface in the section (N).
    pub normal_force_n: f64,
}

/// `summary.json` `depth_profile`: how the pellets of the conveying section move at each depth
/// of the channel, in the lab frame, over the averaging window. Plug-flow theory treats the
/// channel's contents as a rigid plug: one angular speed at every depth, so a circumferential
/// speed growing with the radius.
#[derive(Clone, Debug, Serialize)]
pub struct DepthProfile {
    /// The section [s0, s1] (s/D; `null` for a periodic screw: its whole length).
    pub section_s_d: Option<[f64; 2]>,
    /// Bin centres y* from the root (0) to the flight tip (1).
    pub y_bins: Vec<f64>,
    /// Circumferential speed v_θ in the screw's sense of turning (m/s).
    pub circumferential_m_per_s: Profile,
    /// Axial speed v_z toward the exit (m/s).
    pub axial_m_per_s: Profile,
    /// Angular speed about the axis v_θ/r (rad/s); the screw turns at `screw_rate_rad_per_s`.
    pub angular_speed_rad_per_s: Profile,
    /// Direction of the mean motion, atan(mean v_z / mean v_θ) (degrees from the
    /// circumferential direction).
    pub angle_deg: Vec<Option<f64>>,
    /// Pellet samples per bin.
    pub samples: Vec<u64>,
    /// |ω| of the screw (rad/s).
    pub screw_rate_rad_per_s: f64,
    /// Mean angular speed of the outermost bin with samples over that of the innermost: 1 for a
    /// rigid plug, below 1 where the bed shears circumferentially, lagging at the barrel.
    pub barrel_to_root_angular_speed: Option<f64>,
}

/// A profile table row: the bin's position, each component's mean and standard deviation, and
/// the samples.
fn moments_row(at: f64, bin: &[Moments]) -> Vec<f64> {
    let mut row = vec![at];
    for m in bin {
        row.extend([m.mean, m.std().unwrap_or(0.0)]);
    }
    row.push(bin[0].count as f64);
    row
}

fn centres(n: usize) -> Vec<f64> {
    (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect()
}

impl ProbeGeometry<'_> {
    /// The figures of a finished run and its profile files (`profiles/*.csv`, `throughput.csv`).
    pub fn finish(&self, out: &Path, state: &ProbeState, end: f64) -> std::io::Result<ProbeFigures> {
        let spec = self.spec;
        let mut fig = ProbeFigures::default();
        let dir = out.join("profiles");
        std::fs::create_dir_all(&dir)?;
        let window = format!("{:.3}–{end:.3} s", spec.average_from);
        if state.samples == 0 {
            fig.warnings.push(format!(
                "velocity, pressure, temperature and fill degree: no probe sample in the averaging window {window}; run longer or lower probes.average_from"
            ));
        }

        let vx = centres(spec.velocity.x_bins);
        let vel_samples: u64 = state.velocity.iter().map(|b| b[0].count).sum();
        let mut table = CsvTable::new(&[
            "x_star",
            "lab_cross_mean",
            "lab_cross_std",
            "lab_down_mean",
            "lab_down_std",
            "screw_cross_mean",
            "screw_cross_std",
            "screw_down_mean",
            "screw_down_std",
            "samples",
        ]);
        for (x, b) in vx.iter().zip(&state.velocity).filter(|(_, b)| b[0].count > 0) {
            table.push(moments_row(*x, b));
        }
        table.write(&dir.join("velocity.csv"))?;
        if vel_samples > 0 {
            let column = |c: usize| Profile::of(state.velocity.iter().map(|b| &b[c]));
            fig.velocity = Some(VelocityFigures {
                plane_s_d: spec.velocity.plane_s_d,
                x_bins: vx,
                lab: FrameProfiles { cross: column(0), down: column(1) },
                screw: FrameProfiles { cross: column(2), down: column(3) },
                samples: vel_samples,
            });
            if self.info.barrel_speed == 0.0 {
                fig.warnings
                    .push("velocity: the screw is at rest, so velocities are in m/s, not normalised by V_b".into());
            }
        } else if state.samples > 0 {
            fig.warnings
                .push(format!("velocity: no pellet in the slab at s = {} D during {window}", spec.velocity.plane_s_d));
        }

        let px = centres(spec.pressure.bins);
        let mut table = CsvTable::new(&["diameter_m", "plane_s_d", "x_star", "mean_kpa", "std_kpa", "samples"]);
        let mut profiles_of = |diameter: f64, planes: &[Vec<Moments>]| -> Vec<PressureProfile> {
            let mut profiles = Vec::new();
            for (&s, bins) in spec.pressure.planes_s_d.iter().zip(planes) {
                for (x, m) in px.iter().zip(bins).filter(|(_, m)| m.count > 0) {
                    table.push(vec![diameter, s, *x, m.mean, m.std().unwrap_or(0.0), m.count as f64]);
                }
                let p = Profile::of(bins.iter());
                profiles.push(PressureProfile {
                    plane_s_d: s,
                    x_bins: px.clone(),
                    mean: p.mean,
                    std: p.std,
                    samples: bins.iter().map(|m| m.count).collect(),
                });
            }
            profiles
        };
        let profiles = profiles_of(spec.pressure.diameter, &state.pressure);
        let faces: Vec<FaceProfiles> = spec
            .pressure
            .compare_diameters
            .iter()
            .zip(&state.pressure_faces)
            .map(|(&diameter_m, planes)| FaceProfiles { diameter_m, planes: profiles_of(diameter_m, planes) })
            .collect();
        table.write(&dir.join("pressure.csv"))?;
        if self.barrel_wall.is_none() {
            fig.warnings.push("pressure_kpa: the scenario has no barrel wall to measure on".into());
        } else if state.pressure.iter().flatten().any(|m| m.count > 0) {
            fig.pressure_kpa = Some(profiles);
            fig.pressure_faces_kpa = (!faces.is_empty()).then_some(faces);
        }

        let (tx, ty) = (spec.temperature.x_bins, spec.temperature.y_bins);
        let (xc, yc) = (centres(tx), centres(ty));
        let mut table = CsvTable::new(&["x_star", "y_star", "mean_c", "std_c", "samples"]);
        let mut mean = vec![vec![None; ty]; tx];
        // (Σ count·mean, Σ count) of the core bins and of the others.
        let (mut core, mut wall) = ((0.0, 0u64), (0.0, 0u64));
        for i in 0..tx {
            for j in 0..ty {
                let m = &state.temperature[i * ty + j];
                if m.count == 0 {
                    continue;
                }
                table.push(vec![xc[i], yc[j], m.mean, m.std().unwrap_or(0.0), m.count as f64]);
                mean[i][j] = Some(m.mean);
                let in_core = (0.25..=0.75).contains(&xc[i]) && (0.25..=0.75).contains(&yc[j]);
                let target = if in_core { &mut core } else { &mut wall };
                target.0 += m.count as f64 * m.mean;
                target.1 += m.count;
            }
        }
        table.write(&dir.join("temperature.csv"))?;
        if state.temperature.iter().any(|m| m.count > 0) {
            fig.temperature_c = Some(TemperatureField {
                plane_s_d: spec.temperature.plane_s_d,
                x_bins: xc,
                y_bins: yc,
                mean,
                core_mean: (core.1 > 0).then(|| core.0 / core.1 as f64),
                wall_mean: (wall.1 > 0).then(|| wall.0 / wall.1 as f64),
            });
        }

        let (z0, z1) = self.fill_range();
        let d = self.info.barrel_diameter;
        let n = state.fill.len();
        let s_d: Vec<f64> =
            (0..n).map(|k| (z0 + (k as f64 + 0.5) * (z1 - z0) / n as f64 - self.info.opening_end) / d).collect();
        let mut table = CsvTable::new(&["s_d", "fraction"]);
        for (s, m) in s_d.iter().zip(&state.fill) {
            table.push(vec![*s, m.mean]);
        }
        table.write(&dir.join("fill_degree.csv"))?;
        if state.samples > 0 {
            fig.fill_degree = Some(FillDegree { s_d, fraction: state.fill.iter().map(|m| m.mean).collect() });
        }

        if let (Some(t), Some((_, ny))) = (spec.throat.as_ref(), self.throat_bins()) {
            let mut table = CsvTable::new(&["z_m", "y_m", "vz_m_s", "vy_m_s", "samples"]);
            for (k, acc) in state.throat.iter().enumerate().filter(|(_, a)| a[0].count > 0) {
                let (iz, iy) = (k / ny, k % ny);
                let z = t.z_range[0] + (iz as f64 + 0.5) * t.bin;
                let y = t.y_range[0] + (iy as f64 + 0.5) * t.bin;
                table.push(vec![z, y, acc[0].mean, acc[1].mean, acc[0].count as f64]);
            }
            table.write(&dir.join("throat_velocity.csv"))?;
        }

        if state.samples > 0 {
            let samples = state.samples as f64;
            let surface = |f: &FrictionSums, barrel: bool| {
                let [a, b] = f.against;
                (f.normal > 0.0).then(|| SurfaceFriction {
                    mobilised: f.tangential / f.normal,
                    effective: if barrel { a.hypot(b) } else { a } / f.normal,
                    direction_deg: b.atan2(a).to_degrees(),
                    normal_force_n: f.normal / samples,
                })
            };
            fig.wall_friction = Some(WallFriction {
                section_s_d: self.info.periodic_leads.is_none().then_some(FRICTION_SECTION_S_D),
                barrel: surface(&state.wall_friction[0], true),
                screw: surface(&state.wall_friction[1], false),
            });
        }

        if state.depth.iter().any(|b| b[0].count > 0) {
            fig.depth_profile = Some(self.depth_profile(&dir, state)?);
        }

        self.rtd_figures(&dir, state, &mut fig)?;
        self.plane_throughputs(state, end, &mut fig);
        state.throughput.write(&out.join("throughput.csv"))?;
        Ok(fig)
    }

    /// The depth profile and its file `profiles/depth.csv`.
    fn depth_profile(&self, dir: &Path, state: &ProbeState) -> std::io::Result<DepthProfile> {
        let y_bins = centres(DEPTH_BINS);
        let mut table = CsvTable::new(&[
            "y_star",
            "circumferential_mean_m_s",
            "circumferential_std_m_s",
            "axial_mean_m_s",
            "axial_std_m_s",
            "angular_speed_mean_rad_s",
            "angular_speed_std_rad_s",
            "samples",
        ]);
        for (y, b) in y_bins.iter().zip(&state.depth).filter(|(_, b)| b[0].count > 0) {
            table.push(moments_row(*y, b));
        }
        table.write(&dir.join("depth.csv"))?;
        let column = |c: usize| Profile::of(state.depth.iter().map(|b| &b[c]));
        let occupied: Vec<&[Moments; 3]> = state.depth.iter().filter(|b| b[0].count > 0).collect();
        let ratio = match (occupied.first(), occupied.last()) {
            (Some(root), Some(barrel)) if occupied.len() >= 2 && root[2].mean != 0.0 => {
                Some(barrel[2].mean / root[2].mean)
            }
            _ => None,
        };
        Ok(DepthProfile {
            section_s_d: self.info.periodic_leads.is_none().then_some(FRICTION_SECTION_S_D),
            y_bins,
            circumferential_m_per_s: column(0),
            axial_m_per_s: column(1),
            angular_speed_rad_per_s: column(2),
            angle_deg: state
                .depth
                .iter()
                .map(|b| (b[0].count > 0).then(|| b[1].mean.atan2(b[0].mean).to_degrees()))
                .collect(),
            samples: state.depth.iter().map(|b| b[0].count).collect(),
            screw_rate_rad_per_s: self.rate_z.abs(),
            barrel_to_root_angular_speed: ratio,
        })
    }

    fn rtd_figures(&self, dir: &Path, state: &ProbeState, fig: &mut ProbeFigures) -> std::io::Result<()> {
        let Some(rtd) = self.spec.rtd.as_ref() else { return Ok(()) };
        let Some(t0) = state.injected_at else {
            fig.warnings.push(format!("rtd: the run ended before the tracers were tagged at {} s", rtd.inject_at));
            return Ok(());
        };
        let mut list = Vec::new();
        for inj in &rtd.injections {
            let mut table = CsvTable::new(&["plane_s_d", "t_s", "lambda", "F"]);
            for (k, &s) in rtd.planes_s_d.iter().enumerate() {
                let z = self.z_of(s);
                let candidates: Vec<&Tracer> =
                    state.tracers.iter().filter(|t| t.tag == inj.tag() && t.start_z < z).collect();
                let times: Vec<f64> = candidates.iter().filter_map(|t| t.crossed[k]).map(|c| c - t0).collect();
                let dist = cumulative_rtd(&times);
                if candidates.is_empty() {
                    continue;
                }
                if times.len() < candidates.len() {
                    fig.warnings.push(format!(
                        "rtd {} at s = {s} D: {} of {} tracers crossed before the end; F and the mean use those that did, run longer for the full distribution",
                        inj.name(),
                        times.len(),
                        candidates.len()
                    ));
                }
                if let Some(d) = &dist {
                    for ((t, l), f) in d.times.iter().zip(&d.lambda).zip(&d.cumulative) {
                        table.push(vec![s, *t, *l, *f]);
                    }
                }
                list.push(RtdFigure {
                    injection: inj.name(),
                    plane_s_d: s,
                    tracers: candidates.len() as u64,
                    crossed: times.len() as u64,
                    mean_residence_time_s: dist.as_ref().map(|d| d.mean),
                    lambda: dist.as_ref().map_or(Vec::new(), |d| d.lambda.clone()),
                    f: dist.map_or(Vec::new(), |d| d.cumulative),
                });
            }
            table.write(&dir.join(format!("rtd_{}.csv", inj.name())))?;
        }
        fig.rtd = Some(list);
        Ok(())
    }

    fn plane_throughputs(&self, state: &ProbeState, end: f64, fig: &mut ProbeFigures) {
        let rows: Vec<&Vec<f64>> = state.throughput.rows().iter().filter(|r| r[0] >= 0.5 * end).collect();
        for (k, &s) in self.spec.throughput_planes_s_d.iter().enumerate() {
            let col = 2 + k;
            let rates: Vec<f64> =
                rows.windows(2).map(|w| (w[1][col] - w[0][col]) / (w[1][0] - w[0][0]) * 3600.0).collect();
            let kg_per_h =
                screwdem::measure::signal::mean_std(&rates).map(|(mean, std)| crate::run::MeanStd { mean, std });
            let interval = rows.windows(2).next().map_or(0.0, |w| w[1][0] - w[0][0]);
            let spectrum_peak_hz = screwdem::measure::signal::dominant_frequency(&rates, interval);
            fig.planes.push(PlaneThroughput { plane_s_d: s, kg_per_h, spectrum_peak_hz });
        }
    }
}
