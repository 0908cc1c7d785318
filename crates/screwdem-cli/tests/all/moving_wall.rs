//! Translating walls (`[[wall]] translation`): a floor lowered at constant speed carries a
//! resting pellet down with it and its weight, and a floor driven up reaches a pellet that
//! was farther away than the neighbour skin (the list trigger counts the wall's sweep).

use crate::common::*;
use screwdem::domain::Domain;
use screwdem::walls::{Plane, Translation, Wall};
use screwdem::{DVec3, Settings};

/// A floor y = 0 translating at `velocity` during [from, until).
fn moving_floor(velocity: DVec3, from: f64, until: f64) -> Wall {
    let mut wall = Wall::fixed("floor", Box::new(Plane::new(DVec3::ZERO, DVec3::Y)), 0);
    wall.translation = Some(Translation { velocity, from, until });
    wall
}

/// A pellet resting on a damped linear spring (k_n = 375 N/m, e = 0.5) sits at
/// y = R − m·g/k_n. The floor then descends at 1 mm/s for 0.3 s: mid-way the pellet moves at
/// the floor's speed (to 1 µm/s) and the floor carries its weight (to 0.1 %), and 0.1 s after
/// the stop it rests 0.3 mm lower than before (to 1 nm).
#[test]
fn a_lowered_floor_carries_a_resting_pellet_down() {
    let (kn, dt, speed) = (375.0, 2e-5, 1e-3);
    let m = mass(RADIUS);
    let law = hooke_history_law(kn, m, 0.5, 0.3);
    let settings = Settings { gravity: DVec3::new(0.0, -9.81, 0.0), ..settings(dt, 1e-3, Domain::default()) };
    let rest = RADIUS - m * 9.81 / kn;
    let floor = moving_floor(DVec3::new(0.0, -speed, 0.0), 0.2, 0.5);
    let mut sim = simulation(settings, law, vec![floor], &[sphere(DVec3::new(0.0, rest, 0.0), DVec3::ZERO, RADIUS)]);
    let steps = |t: f64| (t / dt).round() as u64;
    while sim.steps < steps(0.4) {
        sim.step().unwrap();
    }
    let vy = sim.particles.velocity[0].y;
    assert!((vy + speed).abs() < 1e-6, "mid-way the pellet moves with the floor: v_y = {vy} m/s");
    let load = sim.wall_loads()[0].force.y;
    assert!(
        (load + m * 9.81).abs() < 1e-3 * m * 9.81,
        "the floor carries the weight: {load} N against {} N",
        -m * 9.81
    );
    while sim.steps < steps(0.6) {
        sim.step().unwrap();
    }
    let y = sim.particles.position[0].y;
    let expected = rest - speed * 0.3;
    assert!((y - expected).abs() < 1e-9, "y = {y} m, expected {expected} m");
}

/// Without gravity a pellet floats at rest 10 mm above a floor (skin 1 mm: not in the list).
/// The floor rises at 0.2 m/s for 0.1 s and must reach it at t = (10 mm − R)/0.2 m/s and throw
/// it up: at the end the pellet is above the stopped floor (y = 20 mm) and moving up faster
/// than the floor did. Had the list ignored the wall's sweep, it would never be rebuilt (the
/// pellet does not move) and the floor would pass through the pellet.
#[test]
fn a_rising_floor_reaches_a_pellet_beyond_the_skin() {
    let dt = 2e-5;
    let law = hooke_history_law(375.0, mass(RADIUS), 0.9, 0.3);
    let floor = moving_floor(DVec3::new(0.0, 0.2, 0.0), 0.0, 0.1);
    let mut sim = simulation(
        settings(dt, 1e-3, Domain::default()),
        law,
        vec![floor],
        &[sphere(DVec3::new(0.0, 0.01, 0.0), DVec3::ZERO, RADIUS)],
    );
    while sim.steps < (0.1 / dt).round() as u64 {
        sim.step().unwrap();
    }
    let (y, vy) = (sim.particles.position[0].y, sim.particles.velocity[0].y);
    assert!(y > 0.02 + RADIUS, "the pellet is above the stopped floor: y = {y} m");
    assert!(vy > 0.2, "thrown up faster than the floor moved: v_y = {vy} m/s");
}
