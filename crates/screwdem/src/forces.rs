//! Force kernels: the pairs, in blocks of body i evaluated in phases that never write into the
//! same block at once, sum straight into each particle's pair sum; every particle–wall entry is
//! evaluated in parallel into its own output slot, which particles then gather. Every sum is
//! added up in a fixed order, so results are bit-identical whatever the thread count.

use crate::contact::heat::HeatModel;
use crate::contact::{
    ContactLaw, ContactPoint, LawTable, NormalModel, SpringDamping, SpringStiffness, TangentialModel, Unloading,
};
use crate::domain::{Domain, Images, NearestImage, NoImages};
use crate::interactions::{
    ContactPool, FeatureSlot, NO_FEATURE, NOT_TOUCHING, PairContacts, PairSum, WallContacts, WallOutput, block_pieces,
    pair_phases,
};
use crate::particles::{MaterialId, Particles};
use crate::walls::{Wall, WallPose};
use glam::DVec3;
use rayon::prelude::*;

/// What the pair kernel reads of one particle: loaded once for body i of a run of pairs, and for
/// body j only once the pair is found touching. The temperatures are read through `slot` only
/// when heat is conducted.
#[derive(Clone, Copy)]
struct Body {
    slot: usize,
    position: DVec3,
    velocity: DVec3,
    angular_velocity: DVec3,
    radius: f64,
    mass: f64,
    material: u16,
    frozen: bool,
}

impl Body {
    #[inline(always)]
    fn of(c: &Columns, s: usize) -> Self {
        Self {
            slot: s,
            position: c.position[s],
            velocity: c.velocity[s],
            angular_velocity: c.angular_velocity[s],
            radius: c.radius[s],
            mass: c.mass[s],
            material: c.material[s],
            frozen: c.frozen[s],
        }
    }
}

/// The particle arrays the pair kernel reads, each cut to the particle count where a block's
/// evaluation starts ([`Columns::of`]): in the block's code every one has that one length, so a
/// slot's bounds test on one array stands for all of them, instead of one test per array.
#[derive(Clone, Copy)]
struct Columns<'a> {
    position: &'a [DVec3],
    velocity: &'a [DVec3],
    angular_velocity: &'a [DVec3],
    radius: &'a [f64],
    mass: &'a [f64],
    material: &'a [MaterialId],
    frozen: &'a [bool],
    temperature: &'a [f64],
}

impl<'a> Columns<'a> {
    #[inline(always)]
    fn of(p: &'a Particles) -> Self {
        let n = p.len();
        Self {
            position: &p.position[..n],
            velocity: &p.velocity[..n],
            angular_velocity: &p.angular_velocity[..n],
            radius: &p.radius[..n],
            mass: &p.mass[..n],
            material: &p.material[..n],
            frozen: &p.frozen[..n],
            temperature: &p.temperature[..n],
        }
    }
}

/// Reduced mass m* = m_i·m_j/(m_i + m_j); a frozen partner counts as infinitely heavy.
#[inline]
fn reduced_mass(i: &Body, j: &Body) -> f64 {
    match (i.frozen, j.frozen) {
        (false, true) => i.mass,
        (true, false) => j.mass,
        _ => i.mass * j.mass / (i.mass + j.mass),
    }
}

/// One pair's result: the force on body i (on j it is the opposite), the opposite of the torque
/// on body j, and the heat flow into i (j receives the opposite).
struct PairShare {
    /// Force on i (N).
    force: DVec3,
    /// −τ_j, the opposite of the torque on j about its centre (N·m).
    minus_torque_j: DVec3,
    /// Heat flow into i (W).
    heat: f64,
}

/// One block's part of a phase of the pair evaluation: its slots as body i, their pairs'
/// contacts and pool, and the sums it writes into (its own slots', and those of the next block
/// around the ring, which start at slot `next_start`).
struct BlockJob<'a> {
    start: usize,
    pool: &'a mut ContactPool,
    contacts: &'a mut [u32],
    sums: &'a mut [PairSum],
    next: Option<(usize, &'a mut [PairSum])>,
}

/// Evaluates all candidate pairs, updating their histories, and writes both bodies' shares
/// straight into `pairs.sums`. The blocks of [`PairContacts`] are evaluated in the phases of
/// [`pair_phases`], the blocks of one phase in parallel, each in pair order; each block writes
/// into its own slots' sums and the next block's, so every particle's sum is added up in one
/// order for any thread count: by phase, then in pair order. A pair that starts to touch opens
/// a history in its block's [`ContactPool`], empty; one that stops closes it.
///
/// Overlap α = R_i + R_j − |d|, normal n = d/|d| with d the minimum-image x_i − x_j. The contact
/// point lies at mid-overlap, at lever arms l_i = R_i − α/2 and l_j = R_j − α/2 (l_i + l_j = |d|,
/// so angular momentum is conserved exactly). Relative velocity at the contact:
/// v = v_i − v_j − (l_i·ω_i + l_j·ω_j) × n. Torques: τ_i = −l_i·n × F, τ_j = −l_j·n × F.
///
/// With a heat model, also the conducted heat q = H·(T_j − T_i) into i ([`HeatModel`]).
pub fn pair_forces(
    pairs: &mut PairContacts,
    p: &Particles,
    laws: &LawTable,
    domain: &Domain,
    dt: f64,
    heat: Option<&HeatModel>,
) {
    let PairContacts { j, first, contact, block_start, pools, sums, wraps } = pairs;
    let wraps = &wraps[..];
    let count = pools.len();
    debug_assert_eq!(block_start.len(), count + 1, "one pool per block, as built by the rebuild");
    sums.par_chunks_mut(4096).for_each(|chunk| chunk.fill(PairSum::default()));
    // Each block's contacts and sums, taken by the jobs of its phase.
    let mut own: Vec<Option<(&mut ContactPool, &mut [u32])>> = Vec::with_capacity(count);
    let mut block_sums: Vec<&mut [PairSum]> = Vec::with_capacity(count);
    let mut rest = &mut sums[..];
    for (pool, (slots, c)) in pools.iter_mut().zip(block_pieces(block_start, first, contact)) {
        let (s, s_rest) = std::mem::take(&mut rest).split_at_mut(slots.len());
        rest = s_rest;
        own.push(Some((pool, c)));
        block_sums.push(s);
    }
    let (j, first, block_start) = (&j[..], &first[..], &block_start[..]);
    let images = domain.any_periodic().then(|| domain.images());
    let blocks = Blocks { own, block_sums, block_start, images: images.as_ref(), wraps };
    let shared = Shared { p, j, first, dt, heat };
    match one_particle_law(p, laws) {
        Some(ContactLaw {
            normal: NormalModel::WaltonBraun { k1, unloading: Unloading::Constant { k2 } },
            tangential: TangentialModel::Walton { kt0, friction },
        }) => blocks.evaluate(&shared, &WaltonBraunWalton { k1, k2, kt0, friction }),
        Some(ContactLaw {
            normal: NormalModel::Linear { kn, damping },
            tangential:
                TangentialModel::History {
                    stiffness: SpringStiffness::Constant { kt },
                    damping: SpringDamping::Mass { gamma },
                    friction,
                },
        }) => blocks.evaluate(&shared, &LinearHistory { kn, damping, kt, gamma, friction }),
        Some(law) => blocks.evaluate(&shared, &OneLaw(law)),
        None => blocks.evaluate(&shared, laws),
    }
}

/// The law of every particle pair when all particles are of one material; `None` with several
/// materials (each pair then looks its law up), or with no particles.
fn one_particle_law(p: &Particles, laws: &LawTable) -> Option<ContactLaw> {
    let (&material, rest) = p.material.split_first()?;
    rest.iter().all(|&m| m == material).then(|| *laws.law(material, material))
}

/// How the pair kernel finds the contact law of a pair of materials. Besides the law table, one
/// law for every pair ([`OneLaw`]), and the two that the presets use with their variant fixed
/// where the kernel is compiled ([`WaltonBraunWalton`], [`LinearHistory`]): that kernel
/// branches on no variant and keeps the law's constants at hand. Every one is evaluated by
/// [`ContactLaw::evaluate`], so all give the same bits.
trait PairLaw: Sync {
    /// The law between materials `a` and `b`.
    fn pair_law(&self, a: MaterialId, b: MaterialId) -> ContactLaw;
}

impl PairLaw for LawTable {
    #[inline(always)]
    fn pair_law(&self, a: MaterialId, b: MaterialId) -> ContactLaw {
        *self.law(a, b)
    }
}

/// One law for every pair, whatever the materials.
struct OneLaw(ContactLaw);

impl PairLaw for OneLaw {
    #[inline(always)]
    fn pair_law(&self, _: MaterialId, _: MaterialId) -> ContactLaw {
        self.0
    }
}

/// Walton–Braun with a constant unloading stiffness k₂, and Walton's friction law (the paper's
/// pellets).
struct WaltonBraunWalton {
    k1: f64,
    k2: f64,
    kt0: f64,
    friction: f64,
}

impl PairLaw for WaltonBraunWalton {
    #[inline(always)]
    fn pair_law(&self, _: MaterialId, _: MaterialId) -> ContactLaw {
        let Self { k1, k2, kt0, friction } = *self;
        ContactLaw {
            normal: NormalModel::WaltonBraun { k1, unloading: Unloading::Constant { k2 } },
            tangential: TangentialModel::Walton { kt0, friction },
        }
    }
}

/// A linear spring with a mass-proportional dashpot, and a constant-stiffness history spring
/// (LAMMPS's `gran/hooke/history`, LIGGGHTS's `hooke/stiffness`).
struct LinearHistory {
    kn: f64,
    damping: f64,
    kt: f64,
    gamma: f64,
    friction: f64,
}

impl PairLaw for LinearHistory {
    #[inline(always)]
    fn pair_law(&self, _: MaterialId, _: MaterialId) -> ContactLaw {
        let Self { kn, damping, kt, gamma, friction } = *self;
        ContactLaw {
            normal: NormalModel::Linear { kn, damping },
            tangential: TangentialModel::History {
                stiffness: SpringStiffness::Constant { kt },
                damping: SpringDamping::Mass { gamma },
                friction,
            },
        }
    }
}

/// The blocks of one pair evaluation, each with its contacts and sums, ready to be evaluated
/// phase by phase.
struct Blocks<'a, 'i> {
    own: Vec<Option<(&'a mut ContactPool, &'a mut [u32])>>,
    block_sums: Vec<&'a mut [PairSum]>,
    block_start: &'a [u32],
    images: Option<&'i Images>,
    wraps: &'a [bool],
}

impl Blocks<'_, '_> {
    /// Evaluates every block, phase by phase ([`pair_phases`]), the blocks of a phase in
    /// parallel.
    fn evaluate(mut self, shared: &Shared, laws: &impl PairLaw) {
        let count = self.own.len();
        let block_start = self.block_start;
        for phase in pair_phases(count) {
            // Every block of a phase takes its own sums and the next block's: the phases are
            // built so that none is taken twice.
            let mut taken: Vec<Option<&mut [PairSum]>> = self.block_sums.iter_mut().map(|s| Some(&mut **s)).collect();
            let jobs: Vec<BlockJob> = phase
                .iter()
                .map(|&b| {
                    let (pool, contacts) = self.own[b].take().expect("each block is in one phase");
                    let sums = taken[b].take().expect("a block's sums are taken once per phase");
                    let next = (count > 1).then(|| {
                        let n = (b + 1) % count;
                        (block_start[n] as usize, taken[n].take().expect("a block's sums are taken once per phase"))
                    });
                    BlockJob { start: block_start[b] as usize, pool, contacts, sums, next }
                })
                .collect();
            jobs.into_par_iter().for_each(|job| evaluate_block(job, shared, laws, self.images, self.wraps));
        }
    }
}

/// What every block of one pair evaluation reads.
struct Shared<'a> {
    p: &'a Particles,
    j: &'a [u32],
    first: &'a [u32],
    dt: f64,
    heat: Option<&'a HeatModel>,
}

/// The pairs of one block ([`pair_forces`]), in pair order, slot by slot as body i. In a
/// periodic domain (`images`) a slot whose candidates may meet another image than their
/// separation as it is ([`PairContacts::wraps`]; all of them when that is not known) reduces
/// each separation to its nearest image; every other slot, and every slot of a domain without
/// periodic axes, takes the separation as it is, which is then its nearest image bit for bit.
fn evaluate_block(mut job: BlockJob, shared: &Shared, laws: &impl PairLaw, images: Option<&Images>, wraps: &[bool]) {
    let end = job.start + job.sums.len();
    let columns = Columns::of(shared.p);
    for a in job.start..end {
        match images {
            Some(images) if wraps.get(a).copied().unwrap_or(true) => {
                evaluate_slot(a, &mut job, &columns, shared, laws, images)
            }
            _ => evaluate_slot(a, &mut job, &columns, shared, laws, &NoImages),
        }
    }
}

/// The pairs of slot `a` as body i, in pair order: both bodies' shares into the block's sums.
fn evaluate_slot(
    a: usize,
    job: &mut BlockJob,
    c: &Columns,
    shared: &Shared,
    laws: &impl PairLaw,
    images: &impl NearestImage,
) {
    let Shared { j, first, dt, heat, .. } = *shared;
    let BlockJob { start, pool, contacts, sums, next } = job;
    let (start, end) = (*start, *start + sums.len());
    let k0 = first[start] as usize;
    let body_i = Body::of(c, a);
    let mut own = PairSum::default();
    let pairs = first[a] as usize..first[a + 1] as usize;
    for (local, &b) in (pairs.start - k0..).zip(&j[pairs]) {
        let b = b as usize;
        let Some((o, torque_i)) = evaluate_pair(&body_i, c, b, laws, images, dt, heat, pool, &mut contacts[local])
        else {
            continue;
        };
        own.force += o.force;
        own.torque += torque_i;
        own.heat += o.heat;
        let sum_j = match (b >= start && b < end, next.as_mut()) {
            (true, _) => &mut sums[b - start],
            (false, Some((next_start, next_sums))) => &mut next_sums[b - *next_start],
            (false, None) => unreachable!("with one block every partner is in it"),
        };
        sum_j.force -= o.force;
        sum_j.torque -= o.minus_torque_j;
        sum_j.heat -= o.heat;
    }
    let sum = &mut sums[a - start];
    sum.force += own.force;
    sum.torque += own.torque;
    sum.heat += own.heat;
}

/// One candidate pair (body i, and slot `b` = j) whose history in `pool` is `contact`
/// ([`NOT_TOUCHING`] if none): `None` when it does not touch (its history is then closed), else
/// body j's share and the torque on i.
#[inline]
#[allow(clippy::too_many_arguments)]
fn evaluate_pair(
    i: &Body,
    c: &Columns,
    b: usize,
    laws: &impl PairLaw,
    images: &impl NearestImage,
    dt: f64,
    heat: Option<&HeatModel>,
    pool: &mut ContactPool,
    contact: &mut u32,
) -> Option<(PairShare, DVec3)> {
    let d = images.nearest(i.position - c.position[b]);
    let radius_sum = i.radius + c.radius[b];
    let dist_sq = d.length_squared();
    if dist_sq >= radius_sum * radius_sum {
        if *contact != NOT_TOUCHING {
            pool.close(*contact);
            *contact = NOT_TOUCHING;
        }
        return None;
    }
    if *contact == NOT_TOUCHING {
        *contact = pool.open();
    }
    let j = Body::of(c, b);
    let dist = dist_sq.sqrt();
    let n = d * (1.0 / dist);
    let overlap = radius_sum - dist;
    let lever_i = i.radius - 0.5 * overlap;
    let lever_j = j.radius - 0.5 * overlap;
    let relative_velocity =
        i.velocity - j.velocity - (lever_i * i.angular_velocity + lever_j * j.angular_velocity).cross(n);
    let point = ContactPoint {
        normal: n,
        overlap,
        relative_velocity,
        m_eff: reduced_mass(i, &j),
        r_eff: i.radius * j.radius / radius_sum,
    };
    let f = laws.pair_law(i.material, j.material).evaluate(&point, pool.get_mut(*contact), dt);
    let n_cross_ft = n.cross(f.tangential);
    let heat = heat.map_or(0.0, |h| {
        let radius = h.pair_radius(i.radius, j.radius, dist);
        h.pair_conductance(i.material, j.material, radius) * (c.temperature[b] - c.temperature[i.slot])
    });
    Some((PairShare { force: f.total(n), minus_torque_j: lever_j * n_cross_ft, heat }, -lever_i * n_cross_ft))
}

/// Evaluates all particle–wall entries into `contacts.output`, updating feature histories.
///
/// For each feature the wall reports with signed distance δ < R: α = R − δ, lever l = R − α/2,
/// contact point x_c = x − l·n, relative velocity v − l·ω × n − v_wall(x_c). History slots follow
/// features: a feature no longer touching frees its slot.
///
/// With a heat model, a wall at fixed temperature T_w conducts q = H·(T_w − T) into the
/// particle through every heated feature it touches ([`HeatModel`]); other walls are adiabatic.
pub fn wall_forces(
    contacts: &mut WallContacts,
    p: &Particles,
    walls: &[Wall],
    poses: &[WallPose],
    laws: &LawTable,
    dt: f64,
    heat: Option<&HeatModel>,
) {
    let WallContacts { particle, wall, slots, output, .. } = contacts;
    particle
        .par_iter()
        .zip(wall.par_iter())
        .zip(slots.par_iter_mut())
        .zip(output.par_iter_mut())
        .with_min_len(128)
        .for_each(|(((&s, &w), slots), out)| {
            let s = s as usize;
            let wall = &walls[w as usize];
            let pose = &poses[w as usize];
            *out = WallOutput::default();
            if !pose.active {
                *slots = [FeatureSlot::default(); crate::walls::MAX_FEATURES];
                return;
            }
            let mut seen = [NO_FEATURE; crate::walls::MAX_FEATURES];
            let mut seen_len = 0;
            let radius = p.radius[s];
            let x = p.position[s];
            let law = laws.law(p.material[s], wall.material);
            wall.contacts_at(pose, x, radius, 0.0, |c| {
                seen[seen_len] = c.feature;
                seen_len += 1;
                let slot_index = slots
                    .iter()
                    .position(|sl| sl.feature == c.feature)
                    .or_else(|| slots.iter().position(|sl| sl.feature == NO_FEATURE));
                let Some(slot_index) = slot_index else { return };
                let slot = &mut slots[slot_index];
                slot.feature = c.feature;
                let n = c.normal;
                let lever = radius - 0.5 * c.overlap;
                let point = x - lever * n;
                let wall_velocity = pose.velocity_at(point);
                let relative_velocity = p.velocity[s] - lever * p.angular_velocity[s].cross(n) - wall_velocity;
                let contact =
                    ContactPoint { normal: n, overlap: c.overlap, relative_velocity, m_eff: p.mass[s], r_eff: radius };
                let f = law.evaluate(&contact, &mut slot.history, dt);
                let force = f.total(n);
                out.force += force;
                out.torque += -lever * n.cross(f.tangential);
                out.normal_force += f.normal;
                out.friction += f.tangential;
                out.touching += 1;
                if let (Some(h), Some(t_wall)) = (heat, wall.temperature)
                    && wall.geometry.heated(c.feature)
                {
                    let radius = h.wall_radius(p.radius[s], c.overlap);
                    out.heat += h.wall_conductance(p.material[s], radius) * (t_wall - p.temperature[s]);
                }
            });
            for slot in slots.iter_mut() {
                if slot.feature != NO_FEATURE && !seen[..seen_len].contains(&slot.feature) {
                    *slot = FeatureSlot::default();
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Unloading;
    use crate::interactions::{IdOrder, SavedPair};
    use crate::neighbor::{Skins, cell_list_pairs};
    use crate::particles::NewParticle;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    const RADIUS: f64 = 1.5e-3;

    /// A jittered cubic bed of 6 × 6 × 6 pellets (pitch 1.98·R, so neighbours overlap), moving
    /// and spinning at random, slot s of material `material(s)`, one pellet frozen.
    fn bed(material: impl Fn(usize) -> MaterialId) -> Particles {
        let mut rng = Pcg64::seed_from_u64(28);
        let mut uniform = |a: f64| a * (2.0 * rng.random::<f64>() - 1.0);
        let mut p = Particles::default();
        for k in 0..216 {
            let site = DVec3::new((k % 6) as f64, (k / 6 % 6) as f64, (k / 36) as f64) * 1.98 * RADIUS;
            p.push(NewParticle {
                position: site + DVec3::new(uniform(0.05), uniform(0.05), uniform(0.05)) * RADIUS,
                velocity: DVec3::new(uniform(0.1), uniform(0.1), uniform(0.1)),
                angular_velocity: DVec3::new(uniform(50.0), uniform(50.0), uniform(50.0)),
                radius: RADIUS * (1.0 + uniform(0.02)),
                density: 945.0,
                material: material(k),
                temperature: 298.15,
                tracer: 0,
                frozen: k == 100,
            });
        }
        p
    }

    /// The pair sums and saved histories after three evaluations of `law` on [`bed`], the
    /// pellets of one material or of two (every pair of materials with the same law).
    fn three_steps(law: ContactLaw, materials: usize) -> (Vec<[u64; 7]>, Vec<SavedPair>) {
        let p = bed(|s| (s % materials) as MaterialId);
        let mut laws = LawTable::new(materials);
        for a in 0..materials as MaterialId {
            for b in a..materials as MaterialId {
                laws.set(a, b, law);
            }
        }
        let domain = Domain { bounds: None, periodic: [false; 3] };
        let candidates = cell_list_pairs(&p.position, &p.radius, &Skins::uniform(0.1 * RADIUS), &domain);
        let mut pairs = PairContacts::default();
        pairs.rebuild(&candidates, &p.id, &IdOrder::of(&p.id), &[]);
        for _ in 0..3 {
            pair_forces(&mut pairs, &p, &laws, &domain, 4.7e-5, None);
        }
        let sums = pairs
            .sums
            .iter()
            .map(|s| {
                let (f, t) = (s.force, s.torque);
                [f.x, f.y, f.z, t.x, t.y, t.z, s.heat].map(f64::to_bits)
            })
            .collect();
        (sums, pairs.saved(&p.id))
    }

    /// The kernels compiled for one law of a known variant give the bits of the law table's
    /// lookup, for the presets' two laws and for one of another kind.
    #[test]
    fn one_law_gives_the_bits_of_the_law_table() {
        let laws = [
            ContactLaw {
                normal: NormalModel::WaltonBraun { k1: 375.0, unloading: Unloading::Constant { k2: 1500.0 } },
                tangential: TangentialModel::Walton { kt0: 263.0, friction: 0.29 },
            },
            ContactLaw {
                normal: NormalModel::Linear { kn: 375.0, damping: 3229.0 },
                tangential: TangentialModel::History {
                    stiffness: SpringStiffness::Constant { kt: 107.0 },
                    damping: SpringDamping::Mass { gamma: 1500.0 },
                    friction: 0.25,
                },
            },
            ContactLaw {
                normal: NormalModel::WaltonBraun { k1: 375.0, unloading: Unloading::ForceDependent { s: 2.0e3 } },
                tangential: TangentialModel::None,
            },
        ];
        for law in laws {
            let (one_sums, one_saved) = three_steps(law, 1);
            let (table_sums, table_saved) = three_steps(law, 2);
            assert!(one_saved.len() > 300, "the bed should touch: {} histories", one_saved.len());
            assert!(one_sums.iter().any(|s| s[0] != 0), "no force for {law:?}");
            assert_eq!(one_sums, table_sums, "{law:?}");
            assert_eq!(one_saved, table_saved, "{law:?}");
        }
    }
}
