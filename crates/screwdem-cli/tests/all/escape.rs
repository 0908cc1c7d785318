//! Particles that leave the box or whose state stops being finite: the integration pass's scan
//! (`MotionScan`) flags them, the step's bookkeeping acts on it.

use crate::common::*;
use screwdem::domain::Domain;
use screwdem::particles::Particles;
use screwdem::simulation::StepError;
use screwdem::{DVec3, Simulation};

/// A box 0.1 m on a side, periodic along x only, three spheres far apart: one crosses the
/// periodic face x = 0.1 and comes back at x ≈ 0, one falls through the bounded face z = 0
/// and is lost at once (within two steps of crossing it, its escape recorded with its id),
/// one stays put; nothing else is removed.
#[test]
fn a_pellet_through_a_bounded_face_is_lost_and_one_through_a_periodic_face_wraps() {
    let (dt, radius) = (1e-4, 1e-3);
    let domain = Domain { bounds: Some((DVec3::ZERO, DVec3::splat(0.1))), periodic: [true, false, false] };
    let mut particles = Particles::default();
    // 1 m/s: 0.1 mm per step, half the 1 mm skin in 5 steps.
    particles.push(sphere(DVec3::new(0.0995, 0.05, 0.05), DVec3::new(1.0, 0.0, 0.0), radius));
    particles.push(sphere(DVec3::new(0.05, 0.02, 0.0005), DVec3::new(0.0, 0.0, -1.0), radius));
    particles.push(sphere(DVec3::new(0.02, 0.08, 0.05), DVec3::ZERO, radius));
    let (through_x, through_z, resting) = (particles.id[0], particles.id[1], particles.id[2]);
    let mut sim = Simulation::new(
        settings(dt, 1e-3, domain),
        law_table(walton_law(1e4, 0.5, 0.3)),
        Vec::new(),
        Vec::new(),
        particles,
        1,
    )
    .expect("valid set-up");
    let mut crossed_z_at = None;
    for _ in 0..20 {
        sim.step().expect("finite state");
        if let Some(k) = sim.particles.id.iter().position(|&id| id == through_z)
            && sim.particles.position[k].z < 0.0
        {
            crossed_z_at.get_or_insert(sim.steps);
        }
    }
    let crossed = crossed_z_at.expect("the falling pellet crossed z = 0 while still listed");
    assert_eq!(sim.counts.lost, 1, "only the pellet through z = 0 is lost");
    let escape = &sim.counts.escapes[0];
    assert_eq!(escape.id, through_z);
    assert!(escape.time <= (crossed + 1) as f64 * dt + 1e-12, "lost at {} s, crossed at step {crossed}", escape.time);
    assert_eq!(sim.particles.id, vec![through_x, resting]);
    // Moved 2 mm in +x from 0.0995 m: 0.1015 m, wrapped to 0.0015 m by a rebuild since.
    let x = sim.particles.position[0].x;
    assert!((x - 0.0015).abs() < 1e-9 || (x - 0.1015).abs() < 1e-9, "x = {x}");
    assert_eq!(sim.counts.inserted, sim.particles.len() as u64 + sim.counts.lost);
}

/// A non-finite velocity, or only a non-finite spin, stops the step with the particle's id.
#[test]
fn a_non_finite_state_stops_the_run_naming_the_particle() {
    for (velocity, spin) in [(f64::NAN, 0.0), (0.0, f64::INFINITY)] {
        let mut particles = Particles::default();
        for k in 0..3 {
            particles.push(sphere(DVec3::new(0.01 * k as f64, 0.0, 0.0), DVec3::ZERO, 1e-3));
        }
        particles.velocity[1].y = velocity;
        particles.angular_velocity[1].z = spin;
        let bad = particles.id[1];
        let mut sim = Simulation::new(
            settings(1e-5, 1e-3, Domain::default()),
            law_table(walton_law(1e4, 0.5, 0.3)),
            Vec::new(),
            Vec::new(),
            particles,
            1,
        )
        .expect("valid set-up");
        match sim.step() {
            Err(StepError::NonFinite { id, .. }) => assert_eq!(id, bad, "velocity {velocity}, spin {spin}"),
            other => panic!("velocity {velocity}, spin {spin}: {other:?}"),
        }
    }
}
