//! Walton–Braun normal impacts against their closed forms (REFERENCES.md §A.1).
//!
//! For a head-on collision without gravity, reduced mass m*, approach speed v0:
//! α_max = v0·√(m*/K1), t_c = (π/2)·(√(m*/K1) + √(m*/K2)), rebound speed e·v0 with e = √(K1/K2).

use crate::common::*;
use screwdem::contact::{ContactLaw, NormalModel, TangentialModel, Unloading};
use screwdem::domain::Domain;
use screwdem::particles::Particles;
use screwdem::walls::{Plane, Wall};
use screwdem::{DVec3, Simulation};
use std::f64::consts::PI;

const K1: f64 = 1.0e5;
const RESTITUTION: f64 = 0.5;
const V0: f64 = 1.0;
/// Steps per closed-form contact duration: Δt = t_c/100.3 (≤ t_c/50, t_c off the time grid).
///
/// The rebound error is O(Δt²) but depends on where the peak falls between two steps: the
/// unloading line starts from the largest *sampled* overlap, where the pellets still move, and
/// that kinetic energy escapes the K1 → K2 switch, giving e² + δ(1 − e²) instead of e² with
/// δ ≤ (ω1·Δt/2)². Scanning 200 phases, the worst rebound error is 1.0e-3 at Δt = t_c/50.7
/// (the tolerance itself) and 1.1e-4 at t_c/100.3.
const STEPS_PER_CONTACT: f64 = 100.3;

/// Fractions of a step by which the first contact is offset, so the kinks of the force law fall
/// at different phases of the time grid.
fn phases() -> impl Iterator<Item = f64> {
    (0..16).map(|k| (k as f64 + 0.37) / 16.0)
}

/// Closed-form Walton–Braun collision duration (s).
fn duration(m_eff: f64, k1: f64, k2: f64) -> f64 {
    0.5 * PI * ((m_eff / k1).sqrt() + (m_eff / k2).sqrt())
}

/// Pellet–pellet (radii 1.5 and 2 mm, so m* ≠ m/2): rebound e = √(K1/K2) within 0.1 %,
/// α_max = v0·√(m*/K1) within 0.5 %, contact duration (π/2)(√(m*/K1) + √(m*/K2)) within one
/// step, at Δt = t_c/100.3, for 16 phases of the first contact within a step.
#[test]
fn walton_braun_pair_impact_matches_closed_form() {
    let (r1, r2) = (RADIUS, 2.0e-3);
    let m_eff = reduced_mass(r1, r2);
    let k2 = K1 / (RESTITUTION * RESTITUTION);
    let t_c = duration(m_eff, K1, k2);
    let dt = t_c / STEPS_PER_CONTACT;
    let max_overlap = V0 * (m_eff / K1).sqrt();
    for phase in phases() {
        let gap = (3.0 + phase) * V0 * dt;
        let pair = head_on_pair(r1, r2, V0, gap);
        let mut sim = simulation(
            settings(dt, 0.1 * r1, Domain::default()),
            walton_braun_frictionless(K1, RESTITUTION),
            vec![],
            &pair,
        );
        let c = record_collision(&mut sim, pair_overlap, 2000);
        let v = &sim.particles.velocity;
        let e = (v[1].x - v[0].x) / V0;
        assert!(rel_err(e, RESTITUTION) < 1e-3, "phase {phase}: e = {e}, expected {RESTITUTION}");
        assert!(
            rel_err(c.max_overlap, max_overlap) < 5e-3,
            "phase {phase}: α_max = {:e}, expected {max_overlap:e}",
            c.max_overlap
        );
        let measured = c.force_steps as f64 * dt;
        assert!((measured - t_c).abs() <= dt, "phase {phase}: t_c = {measured:e} s, expected {t_c:e} s (Δt {dt:e})");
        eprintln!(
            "phase {phase}: e err {:.2e}, α_max err {:.2e}, t_c err {:.2} Δt",
            rel_err(e, RESTITUTION),
            rel_err(c.max_overlap, max_overlap),
            (measured - t_c) / dt
        );
        // Momentum is exchanged, never created: the centre of mass stays at rest.
        let p = sim.particles.linear_momentum();
        assert!(p.length() < 1e-12 * mass(r1) * V0, "momentum {p}");
    }
}

/// Pellet on a plane (m* = m): rebound e = √(K1/K2) within 0.1 %, α_max = v0·√(m/K1) within
/// 0.5 %, contact duration (π/2)(√(m/K1) + √(m/K2)) within one step, at Δt = t_c/100.3, for 16
/// phases of the first contact within a step.
#[test]
fn walton_braun_wall_impact_matches_closed_form() {
    let m = mass(RADIUS);
    let k2 = K1 / (RESTITUTION * RESTITUTION);
    let t_c = duration(m, K1, k2);
    let dt = t_c / STEPS_PER_CONTACT;
    let max_overlap = V0 * (m / K1).sqrt();
    for phase in phases() {
        let y0 = RADIUS + (3.0 + phase) * V0 * dt;
        let ball = sphere(DVec3::new(0.0, y0, 0.0), DVec3::new(0.0, -V0, 0.0), RADIUS);
        let mut sim = simulation(
            settings(dt, 0.1 * RADIUS, Domain::default()),
            walton_braun_frictionless(K1, RESTITUTION),
            vec![floor()],
            &[ball],
        );
        let c = record_collision(&mut sim, floor_overlap, 2000);
        let v = sim.particles.velocity[0];
        let e = v.y / V0;
        assert!(rel_err(e, RESTITUTION) < 1e-3, "phase {phase}: e = {e}, expected {RESTITUTION}");
        assert!(v.x == 0.0 && v.z == 0.0, "a head-on impact stays head-on: {v}");
        assert!(
            rel_err(c.max_overlap, max_overlap) < 5e-3,
            "phase {phase}: α_max = {:e}, expected {max_overlap:e}",
            c.max_overlap
        );
        let measured = c.force_steps as f64 * dt;
        assert!((measured - t_c).abs() <= dt, "phase {phase}: t_c = {measured:e} s, expected {t_c:e} s (Δt {dt:e})");
        eprintln!(
            "phase {phase}: e err {:.2e}, α_max err {:.2e}, t_c err {:.2} Δt",
            rel_err(e, RESTITUTION),
            rel_err(c.max_overlap, max_overlap),
            (measured - t_c) / dt
        );
    }
}

/// A prescribed overlap path (load, partial unload, reload past the old maximum, unload into
/// the force-free band, reload, full unload) through `NormalModel::force` follows
/// F = min(K1·α, max(0, K2·(α − α0))), α0 = α_max·(1 − K1/K2), α_max the running maximum, to 1e-9
/// of the largest force; evaluated here as the branch-wise rule (loading on K1 at a new maximum,
/// otherwise the K2 line through α0, zero below α0).
#[test]
fn walton_braun_load_unload_reload_path() {
    let k2 = K1 / (RESTITUTION * RESTITUTION);
    let model = NormalModel::WaltonBraun { k1: K1, unloading: Unloading::Constant { k2 } };
    // Piecewise-linear overlap path through these turning points (m).
    let turns = [0.0, 10e-6, 6e-6, 8e-6, 14e-6, 9e-6, 12e-6, 14e-6, 16e-6, 2e-6, 11e-6, 0.0];
    let mut path = Vec::new();
    for w in turns.windows(2) {
        for k in 0..400 {
            path.push(w[0] + (w[1] - w[0]) * k as f64 / 400.0);
        }
    }
    path.push(0.0);
    let f_scale = K1 * 16e-6;
    let mut history = 0.0;
    let mut running_max: f64 = 0.0;
    let mut worst: f64 = 0.0;
    let mut saw_free_band = false;
    for &alpha in &path {
        let f = model.force(alpha, 0.0, &mut history, 1e-5, 1e-3);
        let expected = if alpha >= running_max {
            running_max = alpha;
            K1 * alpha
        } else {
            let alpha0 = running_max * (1.0 - K1 / k2);
            if alpha > alpha0 { k2 * (alpha - alpha0) } else { 0.0 }
        };
        saw_free_band |= expected == 0.0 && alpha > 0.0;
        worst = worst.max((f - expected).abs() / f_scale);
        assert!(history == running_max, "α_max history {history:e} vs {running_max:e}");
    }
    assert!(saw_free_band, "the path must visit the force-free band α0 > α > 0");
    eprintln!("load–unload–reload: largest deviation {worst:.2e} of K1·α_max");
    assert!(worst < 1e-9, "largest deviation from the analytic path: {worst:e} of K1·α_max");
}

/// Force-dependent unloading K2 = K1 + S·F_max (F_max = K1·α_max): rebound e = (1 + S·α_max)^(−1/2)
/// with α_max = v0·√(m*/K1), within 0.1 %, for impacts on a plane at three speeds.
#[test]
fn walton_braun_force_dependent_restitution() {
    let s = 2.0e4;
    let law = ContactLaw {
        normal: NormalModel::WaltonBraun { k1: K1, unloading: Unloading::ForceDependent { s } },
        tangential: TangentialModel::None,
    };
    let m = mass(RADIUS);
    let mut restitutions = Vec::new();
    for v0 in [0.3, 1.0, 3.0] {
        let max_overlap = v0 * (m / K1).sqrt();
        let expected = (1.0 + s * max_overlap).powf(-0.5);
        let k2 = K1 + s * K1 * max_overlap;
        let dt = duration(m, K1, k2) / STEPS_PER_CONTACT;
        let ball = sphere(DVec3::new(0.0, RADIUS + 3.4 * v0 * dt, 0.0), DVec3::new(0.0, -v0, 0.0), RADIUS);
        let mut sim = simulation(settings(dt, 0.1 * RADIUS, Domain::default()), law, vec![floor()], &[ball]);
        record_collision(&mut sim, floor_overlap, 2000);
        let e = sim.particles.velocity[0].y / v0;
        assert!(rel_err(e, expected) < 1e-3, "v0 = {v0}: e = {e}, expected {expected}");
        eprintln!("v0 = {v0}: e = {e:.6}, expected {expected:.6}, err {:.2e}", rel_err(e, expected));
        restitutions.push(e);
    }
    assert!(restitutions.windows(2).all(|w| w[1] < w[0]), "e must fall with speed: {restitutions:?}");
}

/// Regression guard for the contact history: α_max must be forgotten when a contact ends, or
/// the next collision of the same pair (or pellet and wall) starts inside a stale force-free
/// band. Without gravity, with a skin so wide that the neighbour list is never rebuilt (so only
/// the kernels' own end-of-contact resets are exercised): a pellet bouncing between a floor and
/// a ceiling, and two pellets (1.5 and 2 mm) rattling between two walls, rebound with
/// e = √(K1/K2) within 0.1 % and reach α_max = u·√(m*/K1) within 0.5 % (u the approach speed) in
/// each of their first four collisions.
#[test]
fn walton_braun_history_resets_between_collisions() {
    let law = walton_braun_frictionless(K1, RESTITUTION);
    let skin = 0.02;
    let wall = |name: &str, x: DVec3, n: DVec3| Wall::fixed(name, Box::new(Plane::new(x, n)), 0);

    // Pellet between two planes y = 0 and y = 2R + 0.2 mm.
    let m = mass(RADIUS);
    let dt = duration(m, K1, K1 / (RESTITUTION * RESTITUTION)) / STEPS_PER_CONTACT;
    let height = 2.0 * RADIUS + 0.2e-3;
    let walls = vec![floor(), wall("ceiling", DVec3::new(0.0, height, 0.0), -DVec3::Y)];
    let ball = sphere(DVec3::new(0.0, 0.5 * height, 0.0), DVec3::new(0.0, -V0, 0.0), RADIUS);
    let mut sim = simulation(settings(dt, skin, Domain::default()), law, walls, &[ball]);
    // Approach speed and overlap against the nearer plane.
    let kinematics = |p: &Particles| {
        let y = p.position[0].y;
        let (overlap, approach) =
            if y < 0.5 * height { (RADIUS - y, -p.velocity[0].y) } else { (RADIUS - (height - y), p.velocity[0].y) };
        (overlap, approach)
    };
    check_collisions("floor/ceiling", &mut sim, m, kinematics);

    // Two pellets between the planes x = 0 and x = 2(r1 + r2) + 0.15 mm; the light one is thrown
    // at the heavy one, and they keep meeting between wall bounces.
    let (r1, r2) = (RADIUS, 2.0e-3);
    let m_eff = reduced_mass(r1, r2);
    let dt = duration(m_eff, K1, K1 / (RESTITUTION * RESTITUTION)) / STEPS_PER_CONTACT;
    let gap = 0.05e-3;
    let width = 2.0 * (r1 + r2) + 3.0 * gap;
    let walls = vec![wall("x-", DVec3::ZERO, DVec3::X), wall("x+", DVec3::new(width, 0.0, 0.0), -DVec3::X)];
    let pellets = [
        sphere(DVec3::new(r1 + gap, 0.0, 0.0), DVec3::new(V0, 0.0, 0.0), r1),
        sphere(DVec3::new(2.0 * r1 + r2 + 2.0 * gap, 0.0, 0.0), DVec3::ZERO, r2),
    ];
    let mut sim = simulation(settings(dt, skin, Domain::default()), law, walls, &pellets);
    let kinematics = |p: &Particles| (pair_overlap(p), p.velocity[0].x - p.velocity[1].x);
    check_collisions("pair between walls", &mut sim, m_eff, kinematics);
    assert_eq!(sim.timers.rebuilds, 1, "the neighbour list must never be rebuilt");
}

/// Steps `sim` through four collisions seen by `kinematics` (overlap, approach speed along the
/// normal) and checks each against the closed forms for reduced mass `m_eff`.
fn check_collisions(label: &str, sim: &mut Simulation, m_eff: f64, kinematics: impl Fn(&Particles) -> (f64, f64)) {
    let mut collisions = 0;
    let mut approach = None;
    let mut max_overlap: f64 = 0.0;
    for _ in 0..2_000_000 {
        let (overlap, speed) = kinematics(&sim.particles);
        match approach {
            None if overlap > 0.0 => {
                approach = Some(speed);
                max_overlap = overlap;
            }
            Some(_) if overlap > 0.0 => max_overlap = max_overlap.max(overlap),
            Some(u) => {
                let e = -speed / u;
                let expected = u * (m_eff / K1).sqrt();
                eprintln!(
                    "{label}: collision {collisions} at {u:.3} m/s: e err {:.2e}, α_max err {:.2e}",
                    rel_err(e, RESTITUTION),
                    rel_err(max_overlap, expected)
                );
                assert!(rel_err(e, RESTITUTION) < 1e-3, "{label}: collision {collisions} rebounds with e = {e}");
                assert!(
                    rel_err(max_overlap, expected) < 5e-3,
                    "{label}: collision {collisions} reaches α_max = {max_overlap:e}, expected {expected:e}"
                );
                collisions += 1;
                if collisions == 4 {
                    return;
                }
                approach = None;
            }
            None => {}
        }
        sim.step().expect("stable step");
    }
    panic!("{label}: only {collisions} collisions happened");
}
