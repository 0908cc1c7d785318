//! The pair kernel's blocks and phases (`interactions::PairContacts`): both bodies' shares are
//! written straight into the particles' sums, block by block in phases, so the sums must not
//! depend on how the slots fall into blocks, nor on which slot owns a pair.

use crate::common::*;
use screwdem::DVec3;
use screwdem::domain::Domain;
use screwdem::forces::pair_forces;
use screwdem::interactions::{IdOrder, PairContacts};
use screwdem::neighbor::{Skins, cell_list_pairs};
use screwdem::particles::Particles;

/// `side³` overlapping spheres (radii 1.2–1.8 mm on a jittered lattice of pitch 2.9 mm) filling
/// a fully periodic box, with random velocities and spins, in lattice order.
fn packed_box(rng: &mut SplitMix64, side: usize) -> (Particles, Domain) {
    let pitch = 2.9e-3;
    let mut p = Particles::default();
    for k in 0..side * side * side {
        let site = DVec3::new((k % side) as f64, ((k / side) % side) as f64, (k / (side * side)) as f64);
        let mut s = sphere((site + 0.5) * pitch + rng.vector(0.2e-3), rng.vector(1.0), rng.range(1.2e-3, 1.8e-3));
        s.angular_velocity = rng.vector(500.0);
        p.push(s);
    }
    let edge = side as f64 * pitch;
    (p, Domain { bounds: Some((DVec3::ZERO, DVec3::splat(edge))), periodic: [true; 3] })
}

/// The skin of the candidate lists (m).
const SKIN: f64 = 0.2e-3;

/// The pairs of `p` rebuilt from scratch and evaluated once (Walton–Braun + Walton, μ = 0.3):
/// the list and each slot's (force, torque).
fn evaluate(p: &Particles, domain: &Domain) -> (PairContacts, Vec<(DVec3, DVec3)>) {
    let pairs = cell_list_pairs(&p.position, &p.radius, &Skins::uniform(SKIN), domain);
    let mut contacts = PairContacts::default();
    contacts.rebuild(&pairs, &p.id, &IdOrder::of(&p.id), &[]);
    pair_forces(&mut contacts, p, &law_table(walton_law(1.0e5, 0.5, 0.3)), domain, 1e-6, None);
    let sums = (0..p.len()).map(|s| (contacts.gather(s).0, contacts.gather(s).1)).collect();
    (contacts, sums)
}

/// 2,744 touching spheres in a periodic box, once in lattice order (many blocks, pairs across
/// block boundaries and across the ring's end, where the periodic faces join the first and the
/// last layers) and once in a random slot order (pairs reaching half the ring: one or two
/// blocks): every particle gets the same force and torque to round-off (1e-12 of the largest),
/// and the forces add up to zero.
#[test]
fn pair_sums_do_not_depend_on_the_blocks() {
    let mut rng = SplitMix64(11);
    let (mut p, domain) = packed_box(&mut rng, 14);
    let n = p.len();
    let (lattice, by_slot) = evaluate(&p, &domain);
    let wrapping = lattice.ends().filter(|&(_, i, j)| j < i).count();
    let across = lattice.ends().filter(|&(_, i, j)| lattice.block_of(i) != lattice.block_of(j)).count();
    assert!(lattice.block_count() >= 4, "{} blocks", lattice.block_count());
    assert!(wrapping > 100 && across > 1000, "{wrapping} pairs across the ring's end, {across} across blocks");
    assert!(lattice.touching_count() > n, "{} touching pairs", lattice.touching_count());
    // A random permutation (Fisher–Yates) of the slots.
    let mut order: Vec<u32> = (0..n as u32).collect();
    for k in (1..n).rev() {
        order.swap(k, (rng.next_u64() % (k as u64 + 1)) as usize);
    }
    p.permute(&order);
    let (shuffled, by_new_slot) = evaluate(&p, &domain);
    assert!(shuffled.block_count() <= 2, "{} blocks", shuffled.block_count());
    let scale = by_slot.iter().map(|(f, _)| f.length()).fold(0.0, f64::max);
    let torque_scale = by_slot.iter().map(|(_, t)| t.length()).fold(0.0, f64::max);
    for (new, &old) in order.iter().enumerate() {
        let ((f0, t0), (f1, t1)) = (by_slot[old as usize], by_new_slot[new]);
        assert!((f1 - f0).length() <= 1e-12 * scale, "particle {old}: force {f0} in lattice order, {f1} shuffled");
        assert!((t1 - t0).length() <= 1e-12 * torque_scale, "particle {old}: torque {t0}, then {t1}");
    }
    let total: DVec3 = by_slot.iter().map(|(f, _)| *f).sum();
    assert!(total.length() <= 1e-12 * scale * n as f64, "Σ F = {total}");
}

/// Pairs meet their nearest image, and only where one may be another than the separation
/// itself. The periodic bed moved by half a box (wrapped: the pairs across the faces and those
/// inside trade places) gives every particle the same force and torque to round-off (1e-12 of
/// the largest); with the slots marked whose candidates come near half the box
/// (`PairContacts::mark_wrapping`), only those reduce their separations, and the forces are the
/// same bit for bit; without a periodic axis the candidate search and the pair kernel take each separation as it is, so
/// the same bed in a box that is not periodic and in one periodic along all three axes but
/// three times as wide (no pair near a face) gives the same candidates and every particle's
/// force and torque bit for bit.
#[test]
fn pairs_meet_their_nearest_image_and_only_a_periodic_domain_looks_for_one() {
    let mut rng = SplitMix64(5);
    let (p, periodic) = packed_box(&mut rng, 9);
    let (lo, hi) = periodic.bounds.expect("the box has bounds");
    let (placed, by_slot) = evaluate(&p, &periodic);
    let placed_pairs = cell_list_pairs(&p.position, &p.radius, &Skins::uniform(SKIN), &periodic);
    let mut moved = p.clone();
    for x in &mut moved.position {
        *x = periodic.wrap(*x + 0.5 * (hi - lo));
    }
    let (moved_list, by_slot_moved) = evaluate(&moved, &periodic);
    let across = |list: &PairContacts, q: &Particles| {
        list.ends()
            .filter(|&(k, i, j)| list.touching(k) && (q.position[i] - q.position[j]).length() > 0.5 * (hi - lo).x)
            .count()
    };
    assert!(across(&placed, &p) > 100 && across(&moved_list, &moved) > 100, "touching pairs across the faces");
    let scale = by_slot.iter().map(|(f, _)| f.length()).fold(0.0, f64::max);
    let torque_scale = by_slot.iter().map(|(_, t)| t.length()).fold(0.0, f64::max);
    for (s, ((f0, t0), (f1, t1))) in by_slot.iter().zip(&by_slot_moved).enumerate() {
        assert!((f1 - f0).length() <= 1e-12 * scale, "slot {s}: force {f0} as placed, {f1} moved");
        assert!((t1 - t0).length() <= 1e-12 * torque_scale, "slot {s}: torque {t0}, then {t1}");
    }

    // The slots marked as wrapping (candidates within a skin of half the box) reduce their
    // separations, the others leave the reduction out: the same forces bit for bit.
    let bits = |v: DVec3| v.to_array().map(f64::to_bits);
    let mut marked = PairContacts::default();
    marked.rebuild(&placed_pairs, &p.id, &IdOrder::of(&p.id), &[]);
    marked.mark_wrapping(&p.position, &periodic, SKIN);
    let wrapping = marked.wraps.iter().filter(|&&w| w).count();
    assert!(wrapping > 100 && wrapping < p.len() / 2, "{wrapping} of {} slots wrapping", p.len());
    pair_forces(&mut marked, &p, &law_table(walton_law(1.0e5, 0.5, 0.3)), &periodic, 1e-6, None);
    for (s, (f0, t0)) in by_slot.iter().enumerate() {
        let (f1, t1, _) = marked.gather(s);
        assert_eq!((bits(*f0), bits(*t0)), (bits(f1), bits(t1)), "slot {s}: marks change the forces");
    }

    let wide = Domain { bounds: Some((lo - (hi - lo), hi + (hi - lo))), periodic: [true; 3] };
    let open = Domain { bounds: None, periodic: [false; 3] };
    let (with_images, by_slot_wide) = evaluate(&p, &wide);
    let (without, by_slot_open) = evaluate(&p, &open);
    assert!(with_images.touching_count() > p.len(), "{} touching pairs", with_images.touching_count());
    assert_eq!((&with_images.j, &with_images.first), (&without.j, &without.first), "the same candidates");
    for (s, ((f0, t0), (f1, t1))) in by_slot_wide.iter().zip(&by_slot_open).enumerate() {
        assert_eq!((bits(*f0), bits(*t0)), (bits(*f1), bits(*t1)), "slot {s}");
    }
}

/// Pellets inserted in a random order are sorted in by the next rebuild, although the periodic
/// re-sort (every 4 rebuilds) is not due: in cell order (z slowest) no slot's successor lies
/// more than one cell lower, so the pairs reach a few hundred slots and the pair kernel keeps
/// its blocks. 500 spheres from the start, 500 more inserted after 10 steps.
#[test]
fn inserted_particles_are_sorted_in_by_the_next_rebuild() {
    let mut rng = SplitMix64(3);
    let pitch = 4.0e-3;
    let site = |k: usize| DVec3::new((k % 10) as f64, ((k / 10) % 10) as f64, (k / 100) as f64) * pitch;
    let mut spheres: Vec<_> = (0..1000).map(|k| sphere(site(k), rng.vector(0.01), 1.5e-3)).collect();
    // A random order (Fisher–Yates).
    for k in (1..spheres.len()).rev() {
        spheres.swap(k, (rng.next_u64() % (k as u64 + 1)) as usize);
    }
    let mut s = settings(1e-6, 0.3e-3, Domain::default());
    s.resort_every = 4;
    let mut sim = simulation(s, walton_law(1.0e5, 0.5, 0.3), vec![], &spheres[..500]);
    let cell = 2.0 * 1.5e-3 + 0.3e-3;
    let out_of_order = |sim: &screwdem::Simulation| {
        let z = &sim.particles.position;
        (1..z.len()).filter(|&k| z[k].z < z[k - 1].z - cell).count()
    };
    for _ in 0..10 {
        sim.step().expect("stable step");
    }
    assert_eq!(out_of_order(&sim), 0, "the first build sorts the particles it was given");
    let rebuilds = sim.timers.rebuilds;
    for p in &spheres[500..] {
        sim.insert(*p);
    }
    sim.step().expect("stable step");
    assert_eq!(sim.timers.rebuilds, rebuilds + 1, "one rebuild, the periodic re-sort not due");
    assert_eq!(sim.particles.len(), 1000);
    assert_eq!(out_of_order(&sim), 0, "the inserted particles are sorted in");
}
