//! The pair-force stage on a saved state, one difference at a time (docs/performance.md,
//! round 21): what a full machine's pair stage costs per pellet and per touching pair, and how
//! much of that the heat, the particles' order and the motion of the bed account for.
//!
//! Reads the latest checkpoint of a run folder, lists the candidate pairs as the simulation's
//! rebuild does (cell list, the uniform skin of the scenario), carries the saved histories over,
//! and times `pair_forces` (on one thread unless THREADS says otherwise), every
//! evaluation from the same histories, the variants taken in turn so that the machine's changes
//! of speed fall on all of them alike:
//! - `as saved`: the state as it was checkpointed (slots in the order the run left them), each
//!   slot's touching candidates first, as the rebuild orders them;
//! - `partner order`: each slot's candidates in the order of their partners' slots instead (as
//!   before round 30: what the touching-first order saves);
//! - `no heat`: the same without heat conduction;
//! - `half skin`: candidates listed with half the scenario's skin;
//! - `touching only`: only the pairs that touch listed (what the skin's other candidates cost);
//! - `no pairs`: no pair listed (what the pass over the pellets costs by itself);
//! - `frictionless`: every law without its tangential part, and `linear normal`: with a linear
//!   spring (at the normal law's largest stiffness) as its normal law too: the law's share;
//! - `re-sorted`: the slots re-sorted by cell, as the rebuild does every few rebuilds;
//! - `shuffled`: the slots in a random order (what no locality costs);
//! - `at rest`: velocities and spins zeroed (the friction law's branches of a still bed).
//!
//! Run with `cargo run --release -p screwdem-io --example pair_stage -- RUN_DIR [REPEATS]
//! [THREADS]`. `PAIR_STAGE_ONLY=label,label` keeps only the variants named (for example
//! `PAIR_STAGE_ONLY="as saved"` under `valgrind --tool=callgrind`, to count one variant's
//! instructions).

mod stage;

use glam::DVec3;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64;
use screwdem::contact::heat::HeatModel;
use screwdem::contact::{ContactLaw, LawTable, NormalModel, TangentialModel};
use screwdem::forces::pair_forces;
use screwdem::interactions::{IdOrder, PairContacts, SavedPair};
use screwdem::neighbor::{CellGrid, Skins, cell_list_pairs};
use screwdem::particles::{MaterialId, Particles};
use screwdem::simulation::Simulation;
use screwdem_io::run::on_pool;
use stage::{StageRun, stage_run};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let StageRun { repeats, checkpoint: ckpt, path, sim } = stage_run("pair_stage")?;
    let particles = ckpt.snapshot.particles.into_owned();
    let saved = ckpt.snapshot.pairs.into_owned();
    println!(
        "{}: t = {:.3} s, {} pellets, {} saved histories",
        path.display(),
        ckpt.snapshot.time,
        particles.len(),
        saved.len()
    );

    let heat = sim.heat.as_ref();
    let skin = sim.settings.skin;
    let r_max = particles.radius.iter().copied().fold(0.0, f64::max);
    let grid = CellGrid::build(&particles.position, 2.0 * r_max + skin, &sim.settings.domain);
    let mut sorted = particles.clone();
    sorted.permute(&grid.order);
    let mut order: Vec<u32> = (0..particles.len() as u32).collect();
    order.shuffle(&mut Pcg64::seed_from_u64(21));
    let mut shuffled = particles.clone();
    shuffled.permute(&order);
    let mut still = particles.clone();
    still.velocity.fill(DVec3::ZERO);
    still.angular_velocity.fill(DVec3::ZERO);
    // Every material pair's law without its friction, and then with a linear spring for its
    // normal law as well: what the law's arithmetic costs.
    let frictionless = |law: ContactLaw| ContactLaw { tangential: TangentialModel::None, ..law };
    let linear = |law: ContactLaw| ContactLaw {
        normal: NormalModel::Linear { kn: law.normal.max_stiffness(0.0, 0.0), damping: 0.0 },
        tangential: TangentialModel::None,
    };
    let mut variants = vec![
        Variant::new("as saved", &sim, particles.clone(), &saved, heat, Some(skin)),
        Variant::new("partner order", &sim, particles.clone(), &saved, heat, Some(skin)).in_partner_order(&sim, &saved),
        Variant::new("no heat", &sim, particles.clone(), &saved, None, Some(skin)),
        Variant::new("half skin", &sim, particles.clone(), &saved, heat, Some(0.5 * skin)),
        Variant::new("touching only", &sim, particles.clone(), &saved, heat, Some(0.0)),
        Variant::new("no pairs", &sim, particles.clone(), &saved, heat, None),
        Variant::new("frictionless", &sim, particles.clone(), &saved, heat, Some(skin)).with_laws(frictionless),
        Variant::new("linear normal", &sim, particles.clone(), &saved, heat, Some(skin)).with_laws(linear),
        Variant::new("re-sorted", &sim, sorted, &saved, heat, Some(skin)),
        Variant::new("shuffled", &sim, shuffled, &saved, heat, Some(skin)),
        Variant::new("at rest", &sim, still, &saved, heat, Some(skin)),
    ];
    if let Ok(only) = std::env::var("PAIR_STAGE_ONLY") {
        let wanted: Vec<&str> = only.split(',').map(str::trim).collect();
        if let Some(unknown) = wanted.iter().find(|w| !variants.iter().any(|v| v.label == **w)) {
            let known: Vec<&str> = variants.iter().map(|v| v.label).collect();
            return Err(format!("PAIR_STAGE_ONLY names `{unknown}`; the variants are: {}", known.join(", ")).into());
        }
        variants.retain(|v| wanted.contains(&v.label));
    }
    // Round-robin, so that a change in the machine's speed falls on every variant alike; on a
    // thread of the pool, as the run's loop ([`on_pool`]).
    on_pool(|| {
        for _ in 0..repeats {
            for v in &mut variants {
                v.time(&sim);
            }
        }
    });
    for v in &mut variants {
        v.report();
    }
    Ok(())
}

/// One variant of the pair stage: its particles, its candidate list with the carried-over
/// histories, and the seconds of each timed evaluation.
struct Variant<'a> {
    label: &'static str,
    particles: Particles,
    start: PairContacts,
    laws: LawTable,
    heat: Option<&'a HeatModel>,
    candidates: usize,
    touching: usize,
    seconds: Vec<f64>,
}

impl<'a> Variant<'a> {
    /// Lists the candidates within `skin` of touching (0: only the touching pairs; none: no
    /// pairs at all) and carries the saved histories over, as a rebuild does.
    fn new(
        label: &'static str,
        sim: &Simulation,
        particles: Particles,
        saved: &[SavedPair],
        heat: Option<&'a HeatModel>,
        skin: Option<f64>,
    ) -> Self {
        let p = &particles;
        let pairs = match skin {
            Some(skin) => cell_list_pairs(&p.position, &p.radius, &Skins::uniform(skin), &sim.settings.domain),
            None => Vec::new(),
        };
        let mut start = PairContacts::default();
        start.rebuild(&pairs, &p.id, &IdOrder::of(&p.id), saved);
        start.order_touching_first(&p.position, &p.radius, &sim.settings.domain);
        let laws = sim.laws.clone();
        Self { label, candidates: pairs.len(), particles, start, laws, heat, touching: 0, seconds: Vec::new() }
    }

    /// The same with each slot's candidates in the order of their partners' slots.
    fn in_partner_order(mut self, sim: &Simulation, saved: &[SavedPair]) -> Self {
        let p = &self.particles;
        let skin = Skins::uniform(sim.settings.skin);
        let pairs = cell_list_pairs(&p.position, &p.radius, &skin, &sim.settings.domain);
        self.start.rebuild(&pairs, &p.id, &IdOrder::of(&p.id), saved);
        self
    }

    /// The same with every material pair's law changed by `change`.
    fn with_laws(mut self, change: impl Fn(ContactLaw) -> ContactLaw) -> Self {
        let materials = self.laws.materials();
        for a in 0..materials as MaterialId {
            for b in a..materials as MaterialId {
                if let Some(&law) = self.laws.get(a, b) {
                    self.laws.set(a, b, change(law));
                }
            }
        }
        self
    }

    /// Times one evaluation from the carried-over histories.
    fn time(&mut self, sim: &Simulation) {
        let mut contacts = self.start.clone();
        let t = Instant::now();
        pair_forces(&mut contacts, &self.particles, &self.laws, &sim.settings.domain, sim.settings.dt, self.heat);
        self.seconds.push(t.elapsed().as_secs_f64());
        self.touching = contacts.touching_count();
    }

    /// Prints the median and the fastest evaluation per pellet, and the median per touching pair.
    fn report(&mut self) {
        self.seconds.sort_by(f64::total_cmp);
        let (median, best) = (self.seconds[self.seconds.len() / 2], self.seconds[0]);
        let n = self.particles.len() as f64;
        let per_pair = match self.touching {
            0 => String::new(),
            touching => format!(" ({:.0} ns per touching pair)", median / touching as f64 * 1e9),
        };
        println!(
            "{:>13}: {:.2} candidates and {:.2} touching pairs per pellet; median {:.0} ns per pellet{per_pair}, fastest {:.0} ns per pellet",
            self.label,
            self.candidates as f64 / n,
            self.touching as f64 / n,
            median / n * 1e9,
            best / n * 1e9,
        );
    }
}
