//! Oblique sphere-on-plane impact in the gross-sliding regime (Maw, Barber & Fawcett 1976;
//! Thornton's oblique-impact benchmark).
//!
//! If the contact slides throughout, the tangential impulse is μ times the normal impulse
//! m(1 + e)v_n, so Δv_t = μ(1 + e)·v_n and Δω = R·μ·m(1 + e)v_n/I = 2.5·μ(1 + e)·v_n/R
//! (I = 2/5·m·R²). Sliding never stops when v_t > 3.5·μ(1 + e)·v_n: here v_t/v_n = 5, μ = 0.3.

use crate::common::*;
use screwdem::DVec3;
use screwdem::contact::ContactLaw;
use screwdem::domain::Domain;
use std::f64::consts::PI;

const K1: f64 = 1.0e5;
const FRICTION: f64 = 0.3;
const V_N: f64 = 0.5;
const V_T: f64 = 2.5;

/// Runs one impact on the floor and checks Δv_t and Δω_z against the sliding closed forms
/// within 2 %; `restitution` is the law's normal restitution, `duration` its contact time.
fn check_sliding_impact(label: &str, law: ContactLaw, restitution: f64, duration: f64) {
    assert!(V_T > 3.5 * FRICTION * (1.0 + restitution) * V_N, "{label}: not in the sliding regime");
    let dt = duration / 100.3;
    let ball = sphere(DVec3::new(0.0, RADIUS + 3.3 * V_N * dt, 0.0), DVec3::new(V_T, -V_N, 0.0), RADIUS);
    let mut sim = simulation(settings(dt, 0.1 * RADIUS, Domain::default()), law, vec![floor()], &[ball]);
    record_collision(&mut sim, floor_overlap, 100_000);
    let v = sim.particles.velocity[0];
    let w = sim.particles.angular_velocity[0];
    let impulse = FRICTION * (1.0 + restitution) * V_N;
    let dv_t = V_T - v.x;
    // Friction acts along −x below the centre: the ball spins up about −z (toward rolling).
    let dw = -w.z;
    let expected_dw = 2.5 * impulse / RADIUS;
    eprintln!(
        "{label}: e {:.4} (law {restitution:.4}), Δv_t err {:.2e}, Δω err {:.2e}",
        v.y / V_N,
        rel_err(dv_t, impulse),
        rel_err(dw, expected_dw)
    );
    assert!(rel_err(dv_t, impulse) < 0.02, "{label}: Δv_t = {dv_t}, expected μ(1+e)v_n = {impulse}");
    assert!(rel_err(dw, expected_dw) < 0.02, "{label}: Δω = {dw}, expected 2.5μ(1+e)v_n/R = {expected_dw}");
    assert!(w.x == 0.0 && w.y == 0.0 && v.z == 0.0, "{label}: motion must stay in the x–y plane: v {v}, ω {w}");
    assert!(v.x > -w.z * RADIUS, "{label}: the contact point must still slide forward");
}

/// Walton–Braun (e = 0.5) with Walton friction (k_t0 = K1·2(1−ν)/(2−ν)), v_t/v_n = 5, μ = 0.3:
/// Δv_t = μ(1 + e)v_n and Δω = 2.5·μ(1 + e)·v_n/R, each within 2 %.
#[test]
fn oblique_impact_walton_slides_with_coulomb_impulse() {
    let e = 0.5;
    let m = mass(RADIUS);
    let duration = 0.5 * PI * ((m / K1).sqrt() + (m * e * e / K1).sqrt());
    check_sliding_impact("walton-braun + walton", walton_law(K1, e, FRICTION), e, duration);
}

/// Linear spring–dashpot (k_n = 1e5 N/m, γ_n for e = 0.9) with the tangential history spring
/// (k_t = 2/7·k_n, γ_t = γ_n/2), v_t/v_n = 5, μ = 0.3: Δv_t = μ(1 + e)v_n and
/// Δω = 2.5·μ(1 + e)·v_n/R, each within 2 %. (The unclamped dashpot pulls briefly at the end of
/// the contact, where the Coulomb limit is zero, so the friction impulse exceeds μ(1 + e)m·v_n by
/// μ times that tensile impulse: ~0.1 % at e = 0.9, but 3.4 % at e = 0.5.)
#[test]
fn oblique_impact_hooke_history_slides_with_coulomb_impulse() {
    let e = 0.9;
    let m = mass(RADIUS);
    let gamma = linear_damping(K1, m, e);
    let duration = PI / (K1 / m - 0.25 * gamma * gamma).sqrt();
    check_sliding_impact("hooke + history", hooke_history_law(K1, m, e, FRICTION), e, duration);
}
