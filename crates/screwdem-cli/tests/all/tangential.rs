//! Walton's incremental-slip tangential model against its closed forms (REFERENCES.md §A.2), and
//! the frame-indifference of stored tangential forces under rigid rotation.

use crate::common::*;
use screwdem::DVec3;
use screwdem::contact::{LawTable, TangentialHistory, TangentialInput, TangentialModel};
use screwdem::domain::Domain;
use screwdem::forces::pair_forces;
use screwdem::interactions::{IdOrder, PairContacts};
use screwdem::particles::Particles;
use std::f64::consts::PI;

const K1: f64 = 1.0e5;
const FRICTION: f64 = 0.3;
/// Constant normal force of the 1-D tests (N).
const NORMAL: f64 = 1.0;

fn walton() -> TangentialModel {
    TangentialModel::Walton { kt0: walton_kt0(K1), friction: FRICTION }
}

/// One Walton step with slip `ds` along x at the constant normal force; returns the spring
/// force S along x (the force on body i is −S).
fn slip(model: &TangentialModel, h: &mut TangentialHistory, ds: f64) -> f64 {
    let input = TangentialInput {
        normal: DVec3::Z,
        slip: DVec3::new(ds, 0.0, 0.0),
        velocity: DVec3::new(ds, 0.0, 0.0),
        normal_force: NORMAL,
        overlap: NORMAL / K1,
        m_eff: 1e-5,
        r_eff: 1e-3,
    };
    let force = model.force(h, &input);
    assert!(force.y == 0.0 && force.z == 0.0, "1-D slip must give a 1-D force: {force}");
    -force.x
}

/// Monotonic loading from rest at constant N in 10⁵ increments up to 1.2·s*:
/// T(s) = μN·[1 − (1 − 2·k_t0·s/(3μN))^{3/2}] within 0.1 % at every increment, gross slip
/// (|T| = μN) first reached at s* = 1.5·μN/k_t0 within 1 %, and |T| = μN thereafter.
#[test]
fn walton_monotonic_loading_follows_mindlin_curve() {
    let model = walton();
    let kt0 = walton_kt0(K1);
    let cap = FRICTION * NORMAL;
    let s_star = 1.5 * cap / kt0;
    let steps = 100_000;
    let ds = s_star / steps as f64;
    let mut h = TangentialHistory::default();
    let mut worst: f64 = 0.0;
    let mut onset = None;
    for k in 1..=(steps * 6 / 5) {
        let s = k as f64 * ds;
        let t = slip(&model, &mut h, ds);
        if s < s_star {
            let exact = cap * (1.0 - (1.0 - 2.0 * kt0 * s / (3.0 * cap)).powf(1.5));
            worst = worst.max(rel_err(t, exact));
        }
        if t >= cap * (1.0 - 1e-12) {
            onset.get_or_insert(s);
        }
        if onset.is_some() {
            assert!(rel_err(t, cap) < 1e-12, "sliding at s = {s:e}: T = {t} must stay at μN = {cap}");
        }
    }
    let onset = onset.expect("gross slip must be reached before 1.2·s*");
    eprintln!("monotonic: worst T(s) error {worst:.2e}, onset error {:.2e}", rel_err(onset, s_star));
    assert!(worst < 1e-3, "largest relative deviation from the loading curve: {worst:e}");
    assert!(rel_err(onset, s_star) < 0.01, "gross slip at s = {onset:e}, expected {s_star:e}");
}

/// Force-controlled cycling between ±A at constant N: the loop dissipates
/// W = (3B/k_t0)·[(3B/5)(1 − r^{5/3}) − A(1 + r^{2/3})], B = μN + A, r = (μN − A)/(μN + A),
/// within 0.1 % for A/μN = 0.2, 0.5, 0.8 (REFERENCES.md §A.2; not Masing's rule: the
/// Mindlin–Deresiewicz loop is smaller).
#[test]
fn walton_force_controlled_loop_energy() {
    let model = walton();
    let kt0 = walton_kt0(K1);
    let cap = FRICTION * NORMAL;
    for x in [0.2, 0.5, 0.8] {
        let a = x * cap;
        let b = cap + a;
        let r = (cap - a) / (cap + a);
        let exact = 3.0 * b / kt0 * (0.6 * b * (1.0 - r.powf(5.0 / 3.0)) - a * (1.0 + r.powf(2.0 / 3.0)));
        // Branch length (3B/(2k_t0))(1 − r^{2/3}); 10⁵ increments per branch.
        let ds = 1.5 * b / kt0 * (1.0 - r.powf(2.0 / 3.0)) / 1e5;
        let mut h = TangentialHistory::default();
        let mut t = 0.0;
        while t < a {
            t = slip(&model, &mut h, ds);
        }
        // One full cycle +A → −A → +A, integrating ∮ T ds by the trapezoidal rule.
        let mut work = 0.0;
        for sign in [-1.0, 1.0] {
            loop {
                let next = slip(&model, &mut h, sign * ds);
                work += 0.5 * (t + next) * sign * ds;
                t = next;
                if sign * t >= a {
                    break;
                }
            }
        }
        eprintln!("loop A/μN = {x}: W = {work:.4e} J, exact {exact:.4e} J, err {:.2e}", rel_err(work, exact));
        assert!(rel_err(work, exact) < 1e-3, "A/μN = {x}: W = {work:e}, expected {exact:e}");
    }
}

/// Two touching pellets (radii 1.5 and 2 mm) along x with overlap `overlap`, listed as a pair.
fn touching_pair(overlap: f64) -> (Particles, PairContacts) {
    touching_pair_in(overlap, 0, 1, 2)
}

/// [`touching_pair`] among `n` slots, the pellets in slots `first` and `second`; the other slots
/// hold spheres far apart, in no pair, so the slots choose the pair's blocks.
fn touching_pair_in(overlap: f64, first: usize, second: usize, n: usize) -> (Particles, PairContacts) {
    let (r1, r2) = (RADIUS, 2.0e-3);
    let mut p = Particles::default();
    for s in 0..n {
        let (x, r) = match s {
            _ if s == first => (DVec3::ZERO, r1),
            _ if s == second => (DVec3::new(r1 + r2 - overlap, 0.0, 0.0), r2),
            _ => (DVec3::new(0.0, 1.0 + s as f64, 0.0), r1),
        };
        p.push(sphere(x, DVec3::ZERO, r));
    }
    let mut pairs = PairContacts::default();
    pairs.rebuild(&[(first as u32, second as u32)], &p.id, &IdOrder::of(&p.id), &[]);
    (p, pairs)
}

/// Walton's law and the linear history spring (hooke/history) for [`touching_pair`]'s two
/// pellets, by name.
fn both_tangential_laws() -> [(&'static str, LawTable); 2] {
    let m_eff = reduced_mass(RADIUS, 2.0e-3);
    [
        ("walton", law_table(walton_law(K1, 0.5, FRICTION))),
        ("hooke/history", law_table(hooke_history_law(K1, m_eff, 0.5, FRICTION))),
    ]
}

/// Rotation of `v` by `angle` about the unit `axis` (Rodrigues' formula).
fn rotate(axis: DVec3, angle: f64, v: DVec3) -> DVec3 {
    let (s, c) = angle.sin_cos();
    v * c + axis.cross(v) * s + axis * axis.dot(v) * (1.0 - c)
}

/// A stuck pair carrying a tangential force of about μN/2, then turned rigidly (positions,
/// velocities v = ω × x and spins ω prescribed exactly, ω oblique to the normal so the normal
/// both tumbles and twists) through one revolution in 2,000 steps of `pair_forces`: the
/// relative velocity at the mid-overlap contact point vanishes, so |T| is kept to 1e-6 relative
/// and T stays in the tangent plane, |T·n| ≤ 1e-9·|T|. Checked for Walton and for the linear
/// history spring (hooke/history).
#[test]
fn stuck_pair_rotated_rigidly_keeps_its_tangential_force() {
    let overlap = 1.0e-5;
    for (name, table) in both_tangential_laws() {
        let domain = Domain::default();
        let (mut p, mut pairs) = touching_pair(overlap);
        let dt = 1e-7;
        // Load tangentially: body 0 slides along z with body 1 at rest.
        let slide = 1e-3;
        p.velocity[0] = DVec3::new(0.0, 0.0, slide);
        let target = 0.5 * FRICTION * K1 * overlap;
        let mut steps = 0;
        loop {
            pair_forces(&mut pairs, &p, &table, &domain, dt, None);
            steps += 1;
            let f = pairs.gather(0).0;
            if (f - f.x * DVec3::X).length() >= target {
                break;
            }
            assert!(steps < 100_000, "{name}: tangential force never built up");
        }
        // Stop sliding (one evaluation at rest, so no dashpot force remains in T).
        p.velocity[0] = DVec3::ZERO;
        pair_forces(&mut pairs, &p, &table, &domain, dt, None);
        // Body frame: centre of mass at the origin.
        let masses = [p.mass[0], p.mass[1]];
        let com = (masses[0] * p.position[0] + masses[1] * p.position[1]) / (masses[0] + masses[1]);
        let body = [p.position[0] - com, p.position[1] - com];
        let axis = DVec3::new(0.3, 1.0, 0.6).normalize();
        let turns = 2000;
        let omega_rate = 2.0 * PI / (turns as f64 * dt);
        let omega = omega_rate * axis;
        let tangential = |pairs: &PairContacts, p: &Particles| {
            let n = (p.position[0] - p.position[1]).normalize();
            let f = pairs.gather(0).0;
            (f - f.dot(n) * n, n)
        };
        let (t0, _) = tangential(&pairs, &p);
        let t0 = t0.length();
        let mut worst_length: f64 = 0.0;
        let mut worst_plane: f64 = 0.0;
        for k in 1..=turns {
            // Rigid placement: x = R·x_body, v = ω × x, spin ω.
            let angle = omega_rate * dt * k as f64;
            for (s, x_body) in body.iter().enumerate() {
                p.position[s] = rotate(axis, angle, *x_body);
                p.velocity[s] = omega.cross(p.position[s]);
                p.angular_velocity[s] = omega;
            }
            pair_forces(&mut pairs, &p, &table, &domain, dt, None);
            let (t, n) = tangential(&pairs, &p);
            let stored = pairs.history_of(0).expect("the pair touches").tangential.vector;
            worst_length = worst_length.max(rel_err(t.length(), t0));
            worst_plane = worst_plane.max(stored.dot(n).abs() / stored.length());
            assert!(pairs.touching(0), "{name}: the pair must stay in contact");
        }
        eprintln!("{name}: |T| drift {worst_length:.2e}, |T·n|/|T| {worst_plane:.2e}");
        assert!(worst_length < 1e-6, "{name}: |T| changed by {worst_length:e} (relative) in one revolution");
        assert!(worst_plane < 1e-9, "{name}: stored tangential force leaves the tangent plane by {worst_plane:e}");
    }
}

/// A pellet sliding on the floor under gravity (Walton–Braun + Walton, μ = 0.3): the wall output
/// reports its normal force (the weight, and the normal component of the contact force) and its
/// friction force (the tangential component, against the slide); while it slides the ratio is
/// μ, once friction has spun it up to rolling (v = 5/7·v₀ after t = 2v₀/(7μg)) it is a small
/// fraction of μ.
#[test]
fn wall_outputs_report_the_friction_a_sliding_pellet_mobilises() {
    let k1 = 375.0;
    let g = 9.81;
    let m = mass(RADIUS);
    let dt = 1e-5;
    let mut settings = settings(dt, 0.5 * RADIUS, Domain::default());
    settings.gravity = DVec3::new(0.0, -g, 0.0);
    // At the static overlap m·g/K1, so the normal force starts at the weight without a bounce.
    let start = sphere(DVec3::new(0.0, RADIUS - m * g / k1, 0.0), DVec3::new(0.1, 0.0, 0.0), RADIUS);
    let mut sim = simulation(settings, walton_law(k1, 0.5, FRICTION), vec![floor()], &[start]);
    let ratio_at = |sim: &screwdem::Simulation| {
        let outputs: Vec<_> = sim.wall_outputs(0).collect();
        assert_eq!(outputs.len(), 1, "one pellet on the floor");
        let o = outputs[0].1;
        assert!(
            rel_err(o.normal_force, o.force.y) < 1e-12,
            "normal force {} against F_y {}",
            o.normal_force,
            o.force.y
        );
        let tangential = DVec3::new(o.force.x, 0.0, o.force.z);
        assert!(
            (o.friction - tangential).length() <= 1e-9 * tangential.length(),
            "friction {} against F_xz {tangential}",
            o.friction
        );
        assert!(rel_err(o.normal_force, m * g) < 0.02, "normal force {} against the weight {}", o.normal_force, m * g);
        o.friction.length() / o.normal_force
    };
    let rolling_at = 2.0 * 0.1 / (7.0 * FRICTION * g);
    let mut sliding = Vec::new();
    while sim.time < 1.5 * rolling_at {
        sim.step().unwrap();
        if (0.2 * rolling_at..0.8 * rolling_at).contains(&sim.time) {
            sliding.push(ratio_at(&sim));
            // The friction opposes the slide along +x.
            let friction = sim.wall_outputs(0).next().unwrap().1.friction;
            assert!(friction.x < 0.0 && friction.z.abs() < 1e-9 * friction.x.abs(), "friction {friction}");
        }
    }
    assert!(sliding.len() > 100);
    for r in &sliding {
        assert!(rel_err(*r, FRICTION) < 1e-9, "sliding: |F_t|/N = {r}, μ = {FRICTION}");
    }
    let mut rolling = Vec::new();
    while sim.time < 3.0 * rolling_at {
        sim.step().unwrap();
        rolling.push(ratio_at(&sim));
    }
    // Rolling, the tangential spring rocks the pellet about its contact, a slowly decaying
    // oscillation of |F_t| between 0 and about μN/4.
    let mean = rolling.iter().sum::<f64>() / rolling.len() as f64;
    assert!(mean < 0.15 * FRICTION, "rolling: mean |F_t|/N = {mean}");
}

/// A contact that ends leaves nothing behind: once the pair separates, its history is closed
/// and both bodies gather zero force, torque and heat from it, and a new contact of the pair
/// starts afresh. Checked for a pair within a block, one across two blocks, and one across the
/// ring's end (body i the last slot, body j in the first block).
#[test]
fn a_pair_that_separates_gathers_nothing() {
    let table = law_table(walton_law(K1, 0.5, FRICTION));
    let domain = Domain::default();
    for (a, b, n, blocks) in
        [(0, 1, 2, "one block"), (200, 400, 1024, "two blocks"), (10, 1000, 1024, "the ring's end")]
    {
        let (mut p, mut pairs) = touching_pair_in(1.0e-5, a, b, n);
        let (i, j) = pairs.ends().map(|(_, i, j)| (i, j)).next().unwrap();
        let (block_i, block_j) = (pairs.block_of(i), pairs.block_of(j));
        let expected = match blocks {
            "one block" => block_i == block_j,
            "two blocks" => block_j == block_i + 1,
            _ => (i, block_j) == (b, 0) && block_i == pairs.block_count() - 1,
        };
        assert!(expected, "{blocks}: pair ({i}, {j}) in blocks {block_i}, {block_j} of {}", pairs.block_count());
        p.velocity[a] = DVec3::new(0.0, 0.0, 1e-3);
        for _ in 0..10 {
            pair_forces(&mut pairs, &p, &table, &domain, 1e-7, None);
        }
        let (f, t, _) = pairs.gather(b);
        assert!(f.x > 0.0 && f.z > 0.0 && t.length() > 0.0, "{blocks}: touching and sheared: force {f}, torque {t}");
        p.position[b].x += 2.0e-5;
        pair_forces(&mut pairs, &p, &table, &domain, 1e-7, None);
        assert!(!pairs.touching(0) && pairs.history_of(0).is_none());
        assert_eq!(pairs.touching_count(), 0);
        for s in [a, b] {
            let (f, t, q) = pairs.gather(s);
            assert!(
                f == DVec3::ZERO && t == DVec3::ZERO && q == 0.0,
                "{blocks}: slot {s}: force {f}, torque {t}, heat {q}"
            );
        }
        // Touching again at half the overlap, at rest: the contact starts afresh (no
        // tangential spring, α_max the new overlap), although the pool reuses the entry the
        // first one freed.
        p.position[b].x -= 1.5e-5;
        p.velocity[a] = DVec3::ZERO;
        pair_forces(&mut pairs, &p, &table, &domain, 1e-7, None);
        let history = pairs.history_of(0).expect("the pair touches again");
        assert_eq!(history.tangential.vector, DVec3::ZERO);
        let overlap = RADIUS + 2.0e-3 - (p.position[b] - p.position[a]).length();
        assert!(rel_err(history.max_overlap, overlap) < 1e-9, "α_max {} against α {overlap}", history.max_overlap);
        assert_eq!(pairs.touching_count(), 1);
        assert_eq!(pairs.gather(b).0, -pairs.gather(a).0, "{blocks}: equal and opposite again");
    }
}

/// A contact's tangential history belongs to the pair, not to its slots: when a re-sort puts
/// the two pellets in each other's slots, body i becomes the other pellet, and the carried
/// spring (a force or displacement of body i relative to body j) must change sign with it, or
/// the friction force on each pellet would reverse at the re-sort. A sheared pair at rest is
/// saved, its slots swapped, rebuilt and evaluated again: each pellet keeps its force, for
/// Walton and for the linear history spring.
#[test]
fn a_pairs_history_follows_its_pellets_when_their_slots_swap() {
    let overlap = 1.0e-5;
    for (name, table) in both_tangential_laws() {
        let domain = Domain::default();
        let (mut p, mut pairs) = touching_pair(overlap);
        p.velocity[0] = DVec3::new(0.0, 0.0, 1e-3);
        for _ in 0..20 {
            pair_forces(&mut pairs, &p, &table, &domain, 1e-7, None);
        }
        // At rest, so the next evaluations add no slip and no dashpot force.
        p.velocity[0] = DVec3::ZERO;
        pair_forces(&mut pairs, &p, &table, &domain, 1e-7, None);
        let before = [pairs.gather(0).0, pairs.gather(1).0];
        assert!(before[0].z < 0.0, "{name}: friction on the sliding pellet opposes its slide: {}", before[0]);
        let saved = pairs.saved(&p.id);
        p.permute(&[1, 0]);
        pairs.rebuild(&[(0, 1)], &p.id, &IdOrder::of(&p.id), &saved);
        pair_forces(&mut pairs, &p, &table, &domain, 1e-7, None);
        let after = [pairs.gather(1).0, pairs.gather(0).0];
        for (pellet, (b, a)) in before.iter().zip(&after).enumerate() {
            assert!(
                (*a - *b).length() <= 1e-12 * b.length(),
                "{name}: pellet {pellet}: force {b} before the swap, {a} after"
            );
        }
        // Saved again from the swapped slots, the history is the one carried in.
        assert_eq!(pairs.saved(&p.id), saved, "{name}");
    }
}
