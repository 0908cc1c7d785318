//! Elastic Hertz impacts against Hertz's closed forms (Johnson, *Contact Mechanics*, §11.4).
//!
//! Head-on impact at approach speed v, reduced mass m*, reduced radius R*, effective modulus E*:
//! α_max = (15·m*·v²/(16·E*·√R*))^{2/5}, F_max = 4/3·E*·√R*·α_max^{3/2},
//! t_c = 2.9432·α_max/v (= 2·α_max/v·∫₀¹ dx/√(1 − x^{5/2})), rebound speed v.

use crate::common::*;
use screwdem::DVec3;
use screwdem::contact::{ContactLaw, NormalModel, TangentialModel, damping_beta};
use screwdem::domain::Domain;

/// HDPE-like Young's modulus (Pa).
const YOUNG: f64 = 1.0e9;

/// E* for two bodies of the same material: 1/E* = 2(1 − ν²)/E.
fn effective_modulus() -> f64 {
    YOUNG / (2.0 * (1.0 - POISSON * POISSON))
}

/// The elastic Hertz law (restitution 1 ⇒ β = 0).
fn elastic_hertz(effective_modulus: f64) -> ContactLaw {
    let beta = damping_beta(1.0);
    assert_eq!(beta, 0.0, "restitution 1 must give no damping");
    ContactLaw { normal: NormalModel::Hertz { effective_modulus, beta }, tangential: TangentialModel::None }
}

/// 2·∫₀¹ dx/√(1 − x^{5/2}) by Simpson's rule after x = 1 − u² (which removes the end singularity).
fn hertz_duration_factor() -> f64 {
    let n = 2000;
    let f = |u: f64| {
        if u == 0.0 { 2.0 / 2.5f64.sqrt() } else { 2.0 * u / (1.0 - (1.0 - u * u).powf(2.5)).sqrt() }
    };
    let h = 1.0 / n as f64;
    let mut sum = f(0.0) + f(1.0);
    for k in 1..n {
        sum += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
    }
    2.0 * sum * h / 3.0
}

struct Expected {
    max_overlap: f64,
    max_force: f64,
    duration: f64,
}

fn expected(e_star: f64, m_eff: f64, r_eff: f64, v: f64) -> Expected {
    let max_overlap = (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4);
    Expected {
        max_overlap,
        max_force: 4.0 / 3.0 * e_star * r_eff.sqrt() * max_overlap.powf(1.5),
        duration: hertz_duration_factor() * max_overlap / v,
    }
}

/// The duration constant: 2·∫₀¹ dx/√(1 − x^{5/2}) = 2.9432 (Johnson's value, to 1e-4).
#[test]
fn hertz_duration_factor_is_johnsons() {
    let factor = hertz_duration_factor();
    assert!((factor - 2.9432).abs() < 1e-4, "factor {factor}");
}

fn check(label: &str, c: &Collision, rebound: f64, v: f64, dt: f64, x: &Expected) {
    let duration = c.overlap_steps as f64 * dt;
    eprintln!(
        "{label}: α_max err {:.2e}, F_max err {:.2e}, t_c err {:.2e}, rebound err {:.2e}",
        rel_err(c.max_overlap, x.max_overlap),
        rel_err(c.max_force, x.max_force),
        rel_err(duration, x.duration),
        rel_err(rebound, v)
    );
    assert!(rel_err(c.max_overlap, x.max_overlap) < 0.01, "{label}: α_max {:e} vs {:e}", c.max_overlap, x.max_overlap);
    assert!(rel_err(c.max_force, x.max_force) < 0.01, "{label}: F_max {:e} vs {:e}", c.max_force, x.max_force);
    assert!(rel_err(duration, x.duration) < 0.01, "{label}: t_c {duration:e} vs {:e}", x.duration);
    assert!(c.force_steps == c.overlap_steps, "{label}: an elastic contact pushes exactly while it overlaps");
    assert!(rel_err(rebound, v) < 1e-3, "{label}: rebound speed {rebound} vs {v}");
}

/// Pellet–pellet (radii 1.5 and 2 mm) at 0.5 and 2 m/s: contact time 2.9432·α_max/v,
/// α_max = (15m*v²/(16E*√R*))^{2/5}, F_max = 4/3·E*·√R*·α_max^{3/2}, each within 1 %, and an
/// elastic rebound (speed v within 0.1 %).
#[test]
fn hertz_pair_impact_matches_closed_form() {
    let e_star = effective_modulus();
    let (r1, r2) = (RADIUS, 2.0e-3);
    let m_eff = reduced_mass(r1, r2);
    let r_eff = r1 * r2 / (r1 + r2);
    for v in [0.5, 2.0] {
        let x = expected(e_star, m_eff, r_eff, v);
        let dt = x.duration / 200.3;
        let pair = head_on_pair(r1, r2, v, 3.3 * v * dt);
        let mut sim = simulation(settings(dt, 0.1 * r1, Domain::default()), elastic_hertz(e_star), vec![], &pair);
        let c = record_collision(&mut sim, pair_overlap, 10_000);
        let p = &sim.particles.velocity;
        check(&format!("pair v = {v}"), &c, p[1].x - p[0].x, v, dt, &x);
    }
}

/// Pellet on a plane of the same material (m* = m, R* = R): the same closed forms within 1 %.
#[test]
fn hertz_wall_impact_matches_closed_form() {
    let e_star = effective_modulus();
    let m = mass(RADIUS);
    for v in [0.5, 2.0] {
        let x = expected(e_star, m, RADIUS, v);
        let dt = x.duration / 200.3;
        let ball = sphere(DVec3::new(0.0, RADIUS + 3.3 * v * dt, 0.0), DVec3::new(0.0, -v, 0.0), RADIUS);
        let mut sim =
            simulation(settings(dt, 0.1 * RADIUS, Domain::default()), elastic_hertz(e_star), vec![floor()], &[ball]);
        let c = record_collision(&mut sim, floor_overlap, 10_000);
        check(&format!("wall v = {v}"), &c, sim.particles.velocity[0].y, v, dt, &x);
    }
}
