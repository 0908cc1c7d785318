//! The simulation: saved state, rebuildable workspace, and the time-step pipeline.
//!
//! One step, in order (each stage timed in [`StageTimers`]):
//! 1. **neighbours**: when the list is stale (some particle moved more than half its skin, or
//!    moved plus a wall surface swept more than its skin, or a wall switched on or off, or
//!    particles were added or removed), rebuild it: remove flagged particles, wrap periodic
//!    positions, re-sort particles by cell (every few rebuilds, and after insertions), give
//!    the few fastest particles a wider skin ([`FAST_SKIN_FACTOR`]), list candidate pairs and
//!    particle–wall entries, carry histories over (through each particle's slot in the lists
//!    replaced, or by ids from a checkpoint: [`HistorySource`]), and list each slot's touching
//!    candidates first ([`PairContacts::order_touching_first`]).
//! 2. **pair forces**, block by block in phases, straight into each particle's pair sum
//!    ([`PairContacts`]), and 3. **wall forces**, each entry into its own output slot;
//! 4. **integrate**: every particle adds its pair sum and gathers its wall slots in a fixed
//!    order, adds gravity ([`Loads`]; the sums are used there and not stored, and
//!    [`Simulation::last_force`] adds them up again for the outputs), and takes a
//!    leapfrog step: v(t+Δt/2) = v(t−Δt/2) + F(t)/m·Δt, x(t+Δt) = x(t) + v(t+Δt/2)·Δt, and the
//!    same for ω with torque over I; in the same pass (the particle's state still in cache)
//!    it flags particles in sinks or outside the domain, notes non-finite values and the
//!    largest displacement since the last rebuild ([`MotionScan`]);
//! 5. **bookkeeping**: advance time, stop on non-finite values, decide whether the list is
//!    stale. Particles in a sink are removed by the next rebuild (forced once the list is
//!    [`SINK_REMOVAL_EVERY`] steps old), escaped ones at once.

use crate::contact::LawTable;
use crate::contact::heat::HeatModel;
use crate::domain::{Domain, all_finite};
use crate::feeder::Feeder;
use crate::forces::{pair_forces, wall_forces};
use crate::interactions::{
    IdOrder, NOT_LISTED, PairContacts, PairSum, SavedPair, SavedWallContact, WallContacts, WallOutput,
};
use crate::neighbor::{CellGrid, Skins, cell_list::pairs_from_grid};
use crate::particles::{NewParticle, ParticleId, Particles};
use crate::region::Region;
use crate::timers::{Stage, StageTimers};
use crate::walls::{Wall, WallPose};
use glam::DVec3;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::time::Instant;

/// Global numerical settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Time step Δt (s).
    pub dt: f64,
    /// Gravitational acceleration (m/s²).
    pub gravity: DVec3,
    /// Verlet skin (m): pairs closer than R_i + R_j + skin are listed (a wider one for the few
    /// fastest particles, [`FAST_SKIN_FACTOR`]).
    pub skin: f64,
    pub domain: Domain,
    /// Re-sort particles by cell every this many rebuilds, and at every rebuild after
    /// particles were inserted (0 = never). Inserted particles join the end of the slots, far in
    /// slot order from their neighbours, and the pair kernel's blocks are as long as the pairs
    /// reach in slots ([`PairContacts`]): unsorted, they would leave it one or two blocks.
    pub resort_every: u32,
}

/// A region whose particles are removed and counted (an outlet).
#[derive(Clone, Debug, PartialEq)]
pub struct Sink {
    pub name: String,
    pub region: Region,
}

/// Particle counts for the mass balance: inserted = in system + removed by sinks + lost.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Counts {
    pub inserted: u64,
    /// Particles removed by each sink, in sink order.
    pub removed: Vec<u64>,
    /// Particles whose centre left the domain (escaped): a correct run has none.
    pub lost: u64,
    /// Mass removed by each sink (kg).
    pub removed_mass: Vec<f64>,
    /// The first escapes, for diagnosis (at most [`MAX_ESCAPE_RECORDS`]).
    pub escapes: Vec<Escape>,
}

/// Sink removals wait for the next neighbour rebuild, forced once the list is this many steps
/// old (see `bookkeeping`).
pub const SINK_REMOVAL_EVERY: u64 = 50;

/// Skin of the fast particles as a multiple of [`Settings::skin`]. A list lives until some
/// particle has moved half its skin; in a feeding machine the fastest few (falling from the
/// feeder, leaving through a sink) move about twice as fast as all the others, so doubling their
/// skin about doubles the list's life at the cost of wider searches for them alone.
pub const FAST_SKIN_FACTOR: f64 = 2.0;
/// At a rebuild, the particles faster than this fraction of the fastest one get the fast skin
/// (with twice the skin, they then reach half their skin no sooner than the others)…
const FAST_SPEED_FRACTION: f64 = 0.5;
/// …unless they are more than this fraction of all particles (a whole bed in motion gains little
/// and would pay for the wider searches): then none does.
const MAX_FAST_FRACTION: f64 = 0.1;

/// How many escapes are recorded in detail.
pub const MAX_ESCAPE_RECORDS: usize = 100;

/// Where and when a particle escaped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Escape {
    pub id: ParticleId,
    pub time: f64,
    pub position: DVec3,
    pub velocity: DVec3,
    /// The wall whose solid or enclosure it left, or `None` for the domain bounds.
    pub wall: Option<String>,
}

/// Total force and torque the particles exert on one wall.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallLoad {
    /// Force on the wall (N).
    pub force: DVec3,
    /// Torque on the wall about its rotation origin (world origin if static) (N·m).
    pub torque: DVec3,
    /// Sum of the normal-force magnitudes N of the particles' contacts with the wall (N): what
    /// the friction in `force` is mobilised against (Σ|F_t| ≤ μ·ΣN).
    pub normal: f64,
}

/// Why a simulation cannot be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    #[error("time step must be positive and finite, got {0} s")]
    BadTimeStep(f64),
    #[error("skin must be positive and finite, got {0} m")]
    BadSkin(f64),
    #[error("no contact law for materials {0} and {1}")]
    MissingLaw(u16, u16),
    #[error("a periodic axis needs domain bounds")]
    PeriodicWithoutBounds,
    #[error(
        "periodic length along axis {axis} is {length} m, but must exceed twice the largest pair cutoff ({cutoff} m)"
    )]
    PeriodicTooShort { axis: usize, length: f64, cutoff: f64 },
    #[error(
        "wall `{0}` rotates in a way that sweeps space without bound (an infinite plane turning about an axis other than its normal)"
    )]
    UnboundedSweep(String),
}

/// Why a step failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error(
        "particle {id} has a non-finite position or velocity at t = {time} s (numerical instability: reduce the time step)"
    )]
    NonFinite { id: ParticleId, time: f64 },
}

/// Why a particle is about to be removed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Removal {
    Sink(usize),
    Escaped,
}

/// Rebuildable workspace: nothing here is saved in a checkpoint.
#[derive(Debug, Default)]
struct Workspace {
    reference: Vec<DVec3>,
    built_at: f64,
    needs_rebuild: bool,
    poses: Vec<WallPose>,
    active_at_build: Vec<bool>,
    pending_removal: Vec<(usize, Removal)>,
    sweep_speed: f64,
    rebuilds_since_sort: u32,
    /// Per slot, whether it had the fast skin at the last build (empty: none had).
    fast: Vec<bool>,
    wall_loads: Vec<WallLoad>,
    /// Histories restored from a snapshot taken while a rebuild was due; the next rebuild
    /// carries them over instead of the (empty) lists'.
    carried: Option<(Vec<SavedPair>, Vec<SavedWallContact>)>,
    /// Whether the lists' pair sums and wall outputs hold the evaluation of the last step (not
    /// before the first step, nor from a rebuild or a restore until the next step's).
    loads_evaluated: bool,
}

/// What one particle received at one evaluation, added up as the integration adds it: the pair
/// sum, then the wall entries' sum, then the weight m·g.
struct Loads {
    /// Total force (N).
    force: DVec3,
    /// Total torque about the centre (N·m).
    torque: DVec3,
    /// Total heat flow into the particle (W).
    heat: f64,
}

impl Loads {
    #[inline(always)]
    fn on(pairs: &PairContacts, walls: &WallContacts, s: usize, weight: DVec3) -> Self {
        Self::of(&pairs.sums[s], walls.gather(s), weight)
    }

    /// The loads of a particle whose pair sum is `pair` and whose wall entries sum to `walls`
    /// (force, torque, heat flow: [`WallContacts::sum`]).
    #[inline(always)]
    fn of(pair: &PairSum, (fw, tw, qw): (DVec3, DVec3, f64), weight: DVec3) -> Self {
        Self { force: pair.force + fw + weight, torque: pair.torque + tw, heat: pair.heat + qw }
    }
}

/// Where a rebuild takes the contact histories from.
enum HistorySource<'a> {
    /// Histories keyed by ids, as a checkpoint holds them.
    Saved(&'a [SavedPair], &'a [SavedWallContact]),
    /// The lists being replaced: `previous[s]` is the slot particle s had when they were built
    /// ([`NOT_LISTED`] for one inserted since).
    Previous(&'a [u32]),
}

/// Everything that determines the future of a run, for checkpoints. Restoring it continues the
/// run bit for bit: besides the physical state it holds the neighbour list's reference positions
/// and rebuild bookkeeping, so the restored run rebuilds its lists at the same steps and sums
/// forces in the same order as the uninterrupted one.
///
/// [`Simulation::snapshot`] borrows the simulation's arrays instead of copying them (a
/// checkpoint is serialised straight from the running state, so writing one costs no second
/// copy of the state in memory); a deserialised snapshot owns its data. Both encode the same.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot<'a> {
    pub particles: Cow<'a, Particles>,
    pub pairs: Cow<'a, [SavedPair]>,
    pub wall_contacts: Cow<'a, [SavedWallContact]>,
    pub time: f64,
    pub steps: u64,
    pub counts: Cow<'a, Counts>,
    pub rng: Pcg64,
    /// Wall time per stage and neighbour rebuilds so far (run accounting, not physics: a resumed
    /// run's timers go on from these).
    pub timers: StageTimers,
    /// Positions at the last neighbour-list build (the list is rebuilt from them on restore).
    pub reference: Cow<'a, [DVec3]>,
    pub built_at: f64,
    pub needs_rebuild: bool,
    pub rebuilds_since_sort: u32,
    pub pending_removal: Cow<'a, [(usize, Removal)]>,
    /// Which slots had the fast skin at the last build (empty: none).
    pub fast_at_build: Cow<'a, [bool]>,
}

/// What the integration pass saw of the particles it moved, for the step's bookkeeping.
#[derive(Debug, Default)]
struct MotionScan {
    /// Particles in a sink or outside the domain, in slot order.
    flagged: Vec<(usize, Removal)>,
    /// Largest squared displacement (m²) since the last rebuild of the slow and of the fast
    /// particles; infinite when some particle's position or velocity is no longer finite.
    max_disp_sq: [f64; 2],
}

impl MotionScan {
    /// This scan followed by that of the slots after it.
    fn then(mut self, later: MotionScan) -> MotionScan {
        self.flagged.extend(later.flagged);
        for (d, later) in self.max_disp_sq.iter_mut().zip(later.max_disp_sq) {
            *d = d.max(later);
        }
        self
    }
}

/// A running DEM simulation.
#[derive(Debug)]
pub struct Simulation {
    pub settings: Settings,
    pub laws: LawTable,
    pub walls: Vec<Wall>,
    pub sinks: Vec<Sink>,
    /// Level-controlled inserters, checked in order.
    pub feeders: Vec<Feeder>,
    /// Contact heat conduction; `None` keeps temperatures fixed.
    pub heat: Option<HeatModel>,
    /// The particles, by slot. Between steps their values may be changed in place, but slots
    /// are added only by [`Simulation::insert`] and never removed or re-ordered from outside:
    /// until the next rebuild the contact lists know the particles by slot (the rebuild
    /// carries their histories over through the slots they had).
    pub particles: Particles,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    pub counts: Counts,
    /// The run's random stream (insertion), seeded from the scenario.
    pub rng: Pcg64,
    pub timers: StageTimers,
    pairs: PairContacts,
    wall_contacts: WallContacts,
    ws: Workspace,
}

impl Simulation {
    /// Sets up a simulation. Every material pair that particles and walls can form needs a law.
    pub fn new(
        settings: Settings,
        laws: LawTable,
        walls: Vec<Wall>,
        sinks: Vec<Sink>,
        particles: Particles,
        seed: u64,
    ) -> Result<Self, SetupError> {
        if !(settings.dt > 0.0 && settings.dt.is_finite()) {
            return Err(SetupError::BadTimeStep(settings.dt));
        }
        if !(settings.skin > 0.0 && settings.skin.is_finite()) {
            return Err(SetupError::BadSkin(settings.skin));
        }
        let n_mat = laws.materials() as u16;
        for a in 0..n_mat {
            for b in 0..n_mat {
                if laws.get(a, b).is_none() {
                    return Err(SetupError::MissingLaw(a, b));
                }
            }
        }
        if settings.domain.any_periodic() && settings.domain.bounds.is_none() {
            return Err(SetupError::PeriodicWithoutBounds);
        }
        let mut sweep_speed: f64 = 0.0;
        for w in &walls {
            sweep_speed = sweep_speed.max(w.sweep_speed().ok_or_else(|| SetupError::UnboundedSweep(w.name.clone()))?);
        }
        let n_sinks = sinks.len();
        let inserted = particles.len() as u64;
        let sim = Self {
            settings,
            laws,
            walls,
            sinks,
            feeders: Vec::new(),
            heat: None,
            particles,
            time: 0.0,
            steps: 0,
            counts: Counts {
                inserted,
                removed: vec![0; n_sinks],
                lost: 0,
                removed_mass: vec![0.0; n_sinks],
                escapes: Vec::new(),
            },
            rng: Pcg64::seed_from_u64(seed),
            timers: StageTimers::default(),
            pairs: PairContacts::default(),
            wall_contacts: WallContacts::default(),
            ws: Workspace { needs_rebuild: true, sweep_speed, ..Default::default() },
        };
        sim.check_periodic_lengths()?;
        Ok(sim)
    }

    fn check_periodic_lengths(&self) -> Result<(), SetupError> {
        let r_max = self.particles.radius.iter().copied().fold(0.0, f64::max);
        let cutoff = 2.0 * r_max + self.settings.skin;
        let lengths = self.settings.domain.lengths();
        for axis in 0..3 {
            if self.settings.domain.periodic[axis] && lengths[axis] <= 2.0 * cutoff {
                return Err(SetupError::PeriodicTooShort { axis, length: lengths[axis], cutoff });
            }
        }
        Ok(())
    }

    /// Adds a particle (takes effect at the next step); returns its id.
    pub fn insert(&mut self, p: NewParticle) -> ParticleId {
        self.counts.inserted += 1;
        self.ws.needs_rebuild = true;
        self.particles.push(p)
    }

    /// Poses of all walls at the current time.
    pub fn wall_poses(&self) -> Vec<WallPose> {
        self.walls.iter().map(|w| w.pose(self.time)).collect()
    }

    /// Total force on the particle in slot `s` at the last step (N, gravity included), added up
    /// exactly as the step's integration added it. Zero before its first step and between a
    /// restore and the next step: the forces are recomputed every step, not saved.
    pub fn last_force(&self, s: usize) -> DVec3 {
        if !self.ws.loads_evaluated || s >= self.pairs.sums.len() {
            return DVec3::ZERO;
        }
        let weight = self.particles.mass[s] * self.settings.gravity;
        Loads::on(&self.pairs, &self.wall_contacts, s, weight).force
    }

    /// Forces and torques on each wall from the last step.
    pub fn wall_loads(&self) -> &[WallLoad] {
        &self.ws.wall_loads
    }

    /// Number of touching pairs and touching particle–wall feature contacts at the last step.
    pub fn contact_counts(&self) -> (usize, usize) {
        (self.pairs.touching_count(), self.wall_contacts.touching_count())
    }

    /// Histories of all touching pairs, keyed by particle ids (part of the saved state).
    pub fn saved_pairs(&self) -> Vec<SavedPair> {
        self.pairs.saved(&self.particles.id)
    }

    /// Histories of all touching wall contacts (part of the saved state).
    pub fn saved_wall_contacts(&self) -> Vec<SavedWallContact> {
        self.wall_contacts.saved(&self.particles.id)
    }

    /// Contact counts per particle slot at the last step: (with particles, with walls).
    pub fn coordination(&self) -> (Vec<u32>, Vec<u32>) {
        let n = self.particles.len();
        let mut with_particles = vec![0u32; n];
        for (k, i, j) in self.pairs.ends() {
            if self.pairs.touching(k) {
                with_particles[i] += 1;
                with_particles[j] += 1;
            }
        }
        let mut with_walls = vec![0u32; n];
        for (k, o) in self.wall_contacts.output.iter().enumerate() {
            with_walls[self.wall_contacts.particle[k] as usize] += o.touching as u32;
        }
        (with_particles, with_walls)
    }

    /// Forces of wall `wall` (index into [`Self::walls`]) on the particles it touched at the last
    /// step, as (particle slot, force on the particle in N); the wall receives the opposite.
    pub fn wall_forces_on_particles(&self, wall: usize) -> impl Iterator<Item = (usize, DVec3)> + '_ {
        self.wall_outputs(wall).map(|(s, o)| (s, o.force))
    }

    /// The touching entries of wall `wall` at the last step, as (particle slot, output): the
    /// force, torque and heat on the particle and the normal and friction force magnitudes.
    pub fn wall_outputs(&self, wall: usize) -> impl Iterator<Item = (usize, &WallOutput)> + '_ {
        let wc = &self.wall_contacts;
        (0..wc.output.len())
            .filter(move |&k| wc.wall[k] as usize == wall && wc.output[k].touching > 0)
            .map(move |k| (wc.particle[k] as usize, &wc.output[k]))
    }

    /// Advances the simulation by one time step.
    pub fn step(&mut self) -> Result<(), StepError> {
        let mut t = Instant::now();
        self.ws.poses = self.wall_poses();
        self.feed();
        let activity_changed = self.ws.poses.iter().zip(&self.ws.active_at_build).any(|(p, a)| p.active != *a);
        if self.ws.needs_rebuild || activity_changed || self.ws.active_at_build.len() != self.walls.len() {
            self.rebuild();
        }
        t = self.timers.lap(Stage::Neighbours, t);

        let dt = self.settings.dt;
        // Heat is conducted at the steps that are multiples of the heat model's interval.
        let heat = self.heat.as_ref().filter(|h| h.conducts_at(self.steps));
        // The time the step's heat flows stand for (s), and 1/c_p per material.
        let conduction: Option<(f64, Vec<f64>)> =
            heat.map(|h| (h.interval_time(dt), h.materials.iter().map(|m| 1.0 / m.heat_capacity).collect()));
        pair_forces(&mut self.pairs, &self.particles, &self.laws, &self.settings.domain, dt, heat);
        t = self.timers.lap(Stage::PairForces, t);
        wall_forces(&mut self.wall_contacts, &self.particles, &self.walls, &self.ws.poses, &self.laws, dt, heat);
        self.sum_wall_loads();
        t = self.timers.lap(Stage::WallForces, t);

        let scan = self.gather_and_integrate(conduction);
        self.ws.loads_evaluated = true;
        t = self.timers.lap(Stage::Integrate, t);

        self.steps += 1;
        self.time = self.steps as f64 * dt;
        let result = self.bookkeeping(scan);
        self.timers.lap(Stage::Bookkeeping, t);
        result
    }

    /// Lets every due feeder top up its region (before the neighbour list is checked, so new
    /// particles enter with a rebuild).
    fn feed(&mut self) {
        for k in 0..self.feeders.len() {
            let f = &self.feeders[k];
            if self.time >= f.until || !self.steps.is_multiple_of(f.interval.max(1)) {
                continue;
            }
            let walls: Vec<(&Wall, WallPose)> = self.walls.iter().zip(self.ws.poses.iter().copied()).collect();
            let new = f.top_up(&self.particles, &walls, &self.settings.domain, &mut self.rng);
            drop(walls);
            for p in new {
                self.insert(p);
            }
        }
    }

    /// Sums the loads on each wall: the opposite of the forces on the particles, and their torque
    /// about the wall's rotation origin o. An entry's contacts act at x_c = x − l·n, so their
    /// torque on the wall Σ (x_c − o) × (−F) is −(x − o) × ΣF minus the entry's torque on the
    /// particle, Σ (−l·n) × F.
    fn sum_wall_loads(&mut self) {
        let mut loads = vec![WallLoad::default(); self.walls.len()];
        let WallContacts { particle, wall, output, .. } = &self.wall_contacts;
        for ((o, &w), &s) in output.iter().zip(wall).zip(particle) {
            let load = &mut loads[w as usize];
            let arm = self.particles.position[s as usize] - self.ws.poses[w as usize].origin();
            load.force -= o.force;
            load.torque -= arm.cross(o.force) + o.torque;
            load.normal += o.normal_force;
        }
        self.ws.wall_loads = loads;
    }

    /// Gathers every particle's forces, takes its leapfrog step and scans its new state
    /// ([`MotionScan`]); at a step that conducted heat (`conduction`: the time its flows stand
    /// for, s, and 1/c_p per material) also advances the temperatures over that time.
    fn gather_and_integrate(&mut self, conduction: Option<(f64, Vec<f64>)>) -> MotionScan {
        let dt = self.settings.dt;
        let gravity = self.settings.gravity;
        let pairs = &self.pairs;
        let walls = &self.wall_contacts;
        let domain = &self.settings.domain;
        let interior = domain.interior();
        let sinks = &self.sinks;
        let reference = &self.ws.reference;
        let fast = &self.ws.fast;
        let Particles { mass, inertia, frozen, material, velocity, angular_velocity, position, temperature, .. } =
            &mut self.particles;
        // Pieces of `CHUNK` slots in parallel, each a plain loop (so that the per-particle work
        // is compiled inline into it, whatever the compiler decides for closures), scanned into
        // one `MotionScan` per piece and joined in slot order.
        const CHUNK: usize = 1024;
        velocity
            .par_chunks_mut(CHUNK)
            .zip(angular_velocity.par_chunks_mut(CHUNK))
            .zip(position.par_chunks_mut(CHUNK))
            .zip(temperature.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(chunk, (((velocity, angular_velocity), position), temperature))| {
                let mut scan = MotionScan::default();
                let slots = chunk * CHUNK..chunk * CHUNK + velocity.len();
                let state = velocity
                    .iter_mut()
                    .zip(angular_velocity.iter_mut())
                    .zip(position.iter_mut().zip(temperature.iter_mut()));
                let bodies = mass[slots.clone()].iter().zip(&inertia[slots.clone()]).zip(&frozen[slots.clone()]);
                // Each slot's pair sum and the bounds of its wall entries.
                let sums = pairs.sums[slots.clone()].iter().zip(walls.offsets[slots.start..=slots.end].windows(2));
                for ((s, ((v, w), (x, temp))), (((&mass, &inertia), &frozen), (pair, entries))) in
                    slots.zip(state).zip(bodies.zip(sums))
                {
                    // Used here and gone: the forces are not stored (Self::last_force
                    // recomputes one the same way for the outputs).
                    let wall = WallContacts::sum(&walls.output[entries[0] as usize..entries[1] as usize]);
                    let loads = Loads::of(pair, wall, mass * gravity);
                    let dt_over_mass = dt / mass;
                    if let Some((heat_dt, inv_c)) = &conduction {
                        // m·c_p·dT/dt = Σ q (explicit Euler over the heat interval).
                        *temp += loads.heat * (heat_dt / mass) * inv_c[material[s] as usize];
                    }
                    if !frozen {
                        *v += loads.force * dt_over_mass;
                        *x += *v * dt;
                        *w += loads.torque * (dt / inertia);
                    }
                    if !sinks.is_empty()
                        && let at = domain.wrap(*x)
                        && let Some(k) = sinks.iter().position(|sink| sink.region.contains(at))
                    {
                        scan.flagged.push((s, Removal::Sink(k)));
                    } else if interior.escaped(*x) {
                        scan.flagged.push((s, Removal::Escaped));
                    }
                    if let Some(&start) = reference.get(s) {
                        // One test for all nine: a sum with an infinite or NaN term is not finite.
                        let d = if all_finite(*x + *v + *w) { (*x - start).length_squared() } else { f64::INFINITY };
                        let class = usize::from(fast.get(s).copied().unwrap_or(false));
                        // Never NaN, so a plain compare is `f64::max`.
                        let largest = &mut scan.max_disp_sq[class];
                        if d > *largest {
                            *largest = d;
                        }
                    }
                }
                scan
            })
            .reduce(MotionScan::default, MotionScan::then)
    }

    /// Acts on the integration pass's [`MotionScan`]: stops on a non-finite state, records the
    /// particles to remove and flags the list for a rebuild when it is stale.
    fn bookkeeping(&mut self, scan: MotionScan) -> Result<(), StepError> {
        let p = &self.particles;
        let MotionScan { flagged, max_disp_sq } = scan;
        if max_disp_sq.contains(&f64::INFINITY)
            && let Some(s) = (0..p.len()).find(|&s| {
                !(p.velocity[s].is_finite() && p.angular_velocity[s].is_finite() && p.position[s].is_finite())
            })
        {
            return Err(StepError::NonFinite { id: p.id[s], time: self.time });
        }
        // Particles in a sink have left the machine: they stay in the simulation until the next
        // rebuild removes them, forced once the list is `SINK_REMOVAL_EVERY` steps old, so that
        // a steady discharge neither forces a rebuild every few steps nor breaks the rhythm of
        // the rebuilds the displacements call for (a list that lives longer than that sees no
        // forced rebuild). An escaped particle forces one at once.
        let escaped = flagged.iter().any(|(_, why)| *why == Removal::Escaped);
        let list_age = ((self.time - self.ws.built_at) / self.settings.dt).round() as u64;
        let removal_due = !flagged.is_empty() && (escaped || list_age >= SINK_REMOVAL_EVERY);
        self.ws.pending_removal = flagged;
        if removal_due {
            self.ws.needs_rebuild = true;
            return Ok(());
        }
        let sweep = self.ws.sweep_speed * (self.time - self.ws.built_at);
        let skins = [self.settings.skin, FAST_SKIN_FACTOR * self.settings.skin];
        let stale = max_disp_sq.iter().zip(skins).any(|(&d2, skin)| {
            let disp = d2.sqrt();
            2.0 * disp > skin || disp + sweep > skin
        });
        if stale {
            self.ws.needs_rebuild = true;
        }
        Ok(())
    }

    /// Rebuilds the neighbour list (see the module docs), applying pending removals.
    fn rebuild(&mut self) {
        self.timers.rebuilds += 1;
        self.ws.loads_evaluated = false;
        // Between builds particles are only appended (flagged ones are removed below).
        let listed = self.ws.reference.len();
        let inserted = self.particles.len() > listed;
        let carried = self.ws.carried.take();
        // Each particle's slot in the lists being replaced (built over the first `listed`
        // slots), followed through the removals and the re-sort below.
        let mut previous: Vec<u32> =
            (0..self.particles.len()).map(|s| if s < listed { s as u32 } else { NOT_LISTED }).collect();

        // Particles found inside a wall's solid or outside the space it encloses have escaped.
        let walls = &self.walls;
        let poses = &self.ws.poses;
        let positions = &self.particles.position;
        let pending = &self.ws.pending_removal;
        let escaped: Vec<(usize, Removal)> = (0..positions.len())
            .into_par_iter()
            .with_min_len(1024)
            .filter(|&s| walls.iter().zip(poses).any(|(w, pose)| w.escaped(pose, positions[s])))
            .filter(|s| !pending.iter().any(|(k, _)| k == s))
            .map(|s| (s, Removal::Escaped))
            .collect();
        self.ws.pending_removal.extend(escaped);
        if !self.ws.pending_removal.is_empty() {
            let mut keep = vec![true; self.particles.len()];
            for &(s, why) in &self.ws.pending_removal {
                keep[s] = false;
                match why {
                    Removal::Sink(k) => {
                        self.counts.removed[k] += 1;
                        self.counts.removed_mass[k] += self.particles.mass[s];
                    }
                    Removal::Escaped => {
                        self.counts.lost += 1;
                        if self.counts.escapes.len() < MAX_ESCAPE_RECORDS {
                            let x = self.particles.position[s];
                            let wall = self
                                .walls
                                .iter()
                                .zip(&self.ws.poses)
                                .find(|(w, pose)| w.escaped(pose, x))
                                .map(|(w, _)| w.name.clone());
                            self.counts.escapes.push(Escape {
                                id: self.particles.id[s],
                                time: self.time,
                                position: x,
                                velocity: self.particles.velocity[s],
                                wall,
                            });
                        }
                    }
                }
            }
            self.particles.retain_slots(&keep);
            previous = previous.into_iter().zip(&keep).filter_map(|(p, &k)| k.then_some(p)).collect();
            self.ws.pending_removal.clear();
        }

        let domain = self.settings.domain;
        if domain.any_periodic() {
            for x in &mut self.particles.position {
                *x = domain.wrap(*x);
            }
        }
        let skin = self.settings.skin;
        let r_max = self.particles.radius.iter().copied().fold(0.0, f64::max);
        let mut grid = CellGrid::build(&self.particles.position, 2.0 * r_max + skin, &domain);
        let resort = self.settings.resort_every > 0 && {
            self.ws.rebuilds_since_sort += 1;
            inserted || self.ws.rebuilds_since_sort >= self.settings.resort_every
        };
        if resort {
            self.ws.rebuilds_since_sort = 0;
            self.particles.permute(&grid.order);
            previous = grid.order.iter().map(|&k| previous[k as usize]).collect();
            grid.follow_permutation();
        }
        self.ws.fast = self.fast_classes();
        self.timers.fast_skin_rebuilds += u64::from(!self.ws.fast.is_empty());
        let reference = self.particles.position.clone();
        let source = match &carried {
            Some((pairs, walls)) => HistorySource::Saved(pairs, walls),
            None => HistorySource::Previous(&previous),
        };
        self.build_lists(&grid, &reference, source);
        self.ws.reference = reference;
        self.ws.built_at = self.time;
        self.ws.active_at_build = self.ws.poses.iter().map(|p| p.active).collect();
        self.ws.needs_rebuild = false;
    }

    /// Which particles get the fast skin at this build (empty: none): those faster than
    /// [`FAST_SPEED_FRACTION`] of the fastest, when they are at most [`MAX_FAST_FRACTION`] of all
    /// and every periodic length leaves room for their wider cutoff.
    fn fast_classes(&self) -> Vec<bool> {
        let p = &self.particles;
        let speed_sq: Vec<f64> = p.velocity.par_iter().map(|v| v.length_squared()).collect();
        let threshold = FAST_SPEED_FRACTION * FAST_SPEED_FRACTION * speed_sq.iter().copied().fold(0.0, f64::max);
        let fast: Vec<bool> = speed_sq.iter().map(|&v2| v2 > threshold).collect();
        let count = fast.iter().filter(|&&f| f).count();
        let r_max = p.radius.iter().copied().fold(0.0, f64::max);
        let fast_cutoff = 2.0 * r_max + FAST_SKIN_FACTOR * self.settings.skin;
        let domain = &self.settings.domain;
        let lengths = domain.lengths();
        let room = (0..3).all(|a| !domain.periodic[a] || lengths[a] > 2.0 * fast_cutoff);
        if count == 0 || count as f64 > MAX_FAST_FRACTION * p.len() as f64 || !room {
            return Vec::new();
        }
        fast
    }

    /// Lists candidate pairs and particle–wall entries for particles at `positions` (binned in
    /// `grid`) with the walls at their current poses, carrying over the histories of `source`.
    /// The skins are those of [`Workspace::fast`].
    fn build_lists(&mut self, grid: &CellGrid, positions: &[DVec3], source: HistorySource) {
        let skins =
            Skins { slow: self.settings.skin, fast: FAST_SKIN_FACTOR * self.settings.skin, is_fast: &self.ws.fast };
        let domain = self.settings.domain;
        let p = &self.particles;
        let pairs = pairs_from_grid(grid, positions, &p.radius, &skins, &domain);
        let poses = &self.ws.poses;
        let walls = &self.walls;
        const CHUNK: usize = 1024;
        let entries: Vec<(u32, u16)> = (0..p.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|chunk| {
                let mut local = Vec::new();
                let range = chunk * CHUNK..((chunk + 1) * CHUNK).min(p.len());
                for (s, (x, radius)) in positions[range.clone()].iter().zip(&p.radius[range.clone()]).enumerate() {
                    let s = range.start + s;
                    for (w, (wall, pose)) in walls.iter().zip(poses).enumerate() {
                        if !pose.active {
                            continue;
                        }
                        let mut near = false;
                        wall.contacts_at(pose, *x, *radius, skins.of(s), |_| near = true);
                        if near {
                            local.push((s as u32, w as u16));
                        }
                    }
                }
                local
            })
            .collect::<Vec<_>>()
            .concat();
        match source {
            HistorySource::Saved(saved_pairs, saved_walls) => {
                let order = IdOrder::of(&p.id);
                self.pairs.rebuild(&pairs, &p.id, &order, saved_pairs);
                self.wall_contacts.rebuild(&entries, &p.id, &order, saved_walls);
            }
            HistorySource::Previous(previous) => {
                self.pairs.rebuild_from_previous(&pairs, previous);
                self.wall_contacts.rebuild_from_previous(&entries, previous);
            }
        }
        // Touching first in each slot, as at these centres (a restored run rebuilds from them).
        self.pairs.order_touching_first(positions, &p.radius, &domain);
        self.pairs.mark_wrapping(positions, &domain, skins.fast);
    }

    /// The state that determines the rest of the run (see [`Snapshot`]), borrowed from the
    /// simulation; only the contact histories are gathered into new lists (keyed by ids).
    pub fn snapshot(&self) -> Snapshot<'_> {
        let (pairs, wall_contacts) = match &self.ws.carried {
            Some((p, w)) => (Cow::Borrowed(&p[..]), Cow::Borrowed(&w[..])),
            None => (Cow::Owned(self.saved_pairs()), Cow::Owned(self.saved_wall_contacts())),
        };
        Snapshot {
            particles: Cow::Borrowed(&self.particles),
            pairs,
            wall_contacts,
            time: self.time,
            steps: self.steps,
            counts: Cow::Borrowed(&self.counts),
            rng: self.rng.clone(),
            timers: self.timers,
            reference: Cow::Borrowed(&self.ws.reference),
            built_at: self.ws.built_at,
            needs_rebuild: self.ws.needs_rebuild,
            rebuilds_since_sort: self.ws.rebuilds_since_sort,
            pending_removal: Cow::Borrowed(&self.ws.pending_removal),
            fast_at_build: Cow::Borrowed(&self.ws.fast),
        }
    }

    /// Continues from a snapshot of a simulation set up the same way (same scenario).
    pub fn restore(&mut self, s: Snapshot<'_>) {
        self.particles = s.particles.into_owned();
        self.time = s.time;
        self.steps = s.steps;
        self.counts = s.counts.into_owned();
        self.rng = s.rng;
        self.timers = s.timers;
        self.ws.reference = s.reference.into_owned();
        self.ws.built_at = s.built_at;
        self.ws.needs_rebuild = s.needs_rebuild;
        self.ws.rebuilds_since_sort = s.rebuilds_since_sort;
        self.ws.pending_removal = s.pending_removal.into_owned();
        self.ws.fast = s.fast_at_build.into_owned();
        self.ws.carried = None;
        self.ws.loads_evaluated = false;
        if s.needs_rebuild || self.ws.reference.len() != self.particles.len() {
            self.ws.needs_rebuild = true;
            self.ws.carried = Some((s.pairs.into_owned(), s.wall_contacts.into_owned()));
            return;
        }
        // Rebuild the lists exactly as they were built at `built_at`.
        self.ws.poses = self.walls.iter().map(|w| w.pose(s.built_at)).collect();
        self.ws.active_at_build = self.ws.poses.iter().map(|p| p.active).collect();
        let r_max = self.particles.radius.iter().copied().fold(0.0, f64::max);
        let reference = std::mem::take(&mut self.ws.reference);
        let grid = CellGrid::build(&reference, 2.0 * r_max + self.settings.skin, &self.settings.domain);
        self.build_lists(&grid, &reference, HistorySource::Saved(&s.pairs, &s.wall_contacts));
        self.ws.reference = reference;
        // Which candidate pairs touch is part of the state: exactly those with saved history.
        self.ws.poses = self.wall_poses();
    }
}
