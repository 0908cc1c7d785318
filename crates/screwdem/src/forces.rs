//! Force kernels: the pairs, in fixed blocks of body i, and every particle–wall entry are
//! evaluated in parallel, each into its own output slot; particles then gather their slots in a
//! fixed order, so results are bit-identical whatever the thread count.

use crate::contact::heat::HeatModel;
use crate::contact::{ContactPoint, LawTable};
use crate::domain::Domain;
use crate::interactions::{
    ContactPool, FeatureSlot, NO_FEATURE, NOT_TOUCHING, PAIR_BLOCK, PairContacts, PairOutput, PairSum, WallContacts,
    WallOutput, across_blocks, block_pairs,
};
use crate::particles::Particles;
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
    fn of(p: &Particles, s: usize) -> Self {
        Self {
            slot: s,
            position: p.position[s],
            velocity: p.velocity[s],
            angular_velocity: p.angular_velocity[s],
            radius: p.radius[s],
            mass: p.mass[s],
            material: p.material[s],
            frozen: p.frozen[s],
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

/// Evaluates all candidate pairs, updating their histories. The blocks of [`PAIR_BLOCK`]
/// particles (as body i) are evaluated in parallel, each in pair order. Within a block, body
/// i's share and, when body j is in the same block, body j's share are summed into
/// `pairs.block_sums` (a particle's share as body j comes from lower slots, so it is complete
/// before its own pairs are evaluated, and added first); a pair across blocks leaves body j's
/// share in `pairs.output` for j's gather (zeroed when it stops touching). A pair that starts
/// to touch opens a history in its block's [`ContactPool`], empty; one that stops closes it.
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
    let PairContacts { j, first, contact, pools, output, across_first, block_sums, .. } = pairs;
    let n = block_sums.len();
    debug_assert_eq!(pools.len(), n.div_ceil(PAIR_BLOCK), "one pool per block, as built by the rebuild");
    // Blocks of particles with the contiguous ranges of their pairs.
    let mut blocks = Vec::with_capacity(pools.len());
    let (mut contacts, mut out, mut sums) = (&mut contact[..], &mut output[..], &mut block_sums[..]);
    for (b, pool) in pools.iter_mut().enumerate() {
        let (start, end) = (b * PAIR_BLOCK, ((b + 1) * PAIR_BLOCK).min(n));
        let len = block_pairs(first, b).len();
        let (c, c_rest) = std::mem::take(&mut contacts).split_at_mut(len);
        let (o, o_rest) = std::mem::take(&mut out).split_at_mut((across_first[b + 1] - across_first[b]) as usize);
        let (s, s_rest) = std::mem::take(&mut sums).split_at_mut(end - start);
        (contacts, out, sums) = (c_rest, o_rest, s_rest);
        blocks.push((start, pool, c, o, s));
    }
    let (j, first) = (&j[..], &first[..]);
    blocks.into_par_iter().for_each(|(start, pool, contacts, out, sums)| {
        let k0 = first[start] as usize;
        let end = start + sums.len();
        sums.fill(PairSum::default());
        // This block's next pair across blocks, as an index into `out`.
        let mut across = 0;
        for a in start..end {
            let body_i = Body::of(p, a);
            let mut own = PairSum::default();
            let pairs = first[a] as usize..first[a + 1] as usize;
            for (local, &b) in (pairs.start - k0..).zip(&j[pairs]) {
                let b = b as usize;
                let pair_across = across_blocks(a, b);
                let was_touching = contacts[local] != NOT_TOUCHING;
                let evaluated = evaluate_pair(&body_i, p, b, laws, domain, dt, heat, pool, &mut contacts[local]);
                if let Some((o, torque_i)) = evaluated {
                    own.force += o.force;
                    own.torque += torque_i;
                    own.heat += o.heat;
                    if pair_across {
                        out[across] = o;
                    } else {
                        let sum_j = &mut sums[b - start];
                        sum_j.force -= o.force;
                        sum_j.torque -= o.minus_torque_j;
                        sum_j.heat -= o.heat;
                    }
                } else if was_touching && pair_across {
                    out[across] = PairOutput::default();
                }
                across += usize::from(pair_across);
            }
            let sum = &mut sums[a - start];
            sum.force += own.force;
            sum.torque += own.torque;
            sum.heat += own.heat;
        }
    });
}

/// One candidate pair (body i, and slot `b` = j) whose history in `pool` is `contact`
/// ([`NOT_TOUCHING`] if none): `None` when it does not touch (its history is then closed), else
/// body j's output and the torque on i.
#[inline]
#[allow(clippy::too_many_arguments)]
fn evaluate_pair(
    i: &Body,
    p: &Particles,
    b: usize,
    laws: &LawTable,
    domain: &Domain,
    dt: f64,
    heat: Option<&HeatModel>,
    pool: &mut ContactPool,
    contact: &mut u32,
) -> Option<(PairOutput, DVec3)> {
    let d = domain.minimum_image(i.position - p.position[b]);
    let radius_sum = i.radius + p.radius[b];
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
    let j = Body::of(p, b);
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
    let law = laws.law(i.material, j.material);
    let f = law.evaluate(&point, pool.get_mut(*contact), dt);
    let n_cross_ft = n.cross(f.tangential);
    let heat = heat.map_or(0.0, |h| {
        let radius = h.pair_radius(i.radius, j.radius, dist);
        h.pair_conductance(i.material, j.material, radius) * (p.temperature[b] - p.temperature[i.slot])
    });
    Some((PairOutput { force: f.total(n), minus_torque_j: lever_j * n_cross_ft, heat }, -lever_i * n_cross_ft))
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
