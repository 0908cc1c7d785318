//! Sinks: a particle whose centre enters a sink region is removed within
//! `SINK_REMOVAL_EVERY` steps (by the next neighbour rebuild, forced once the list is that old),
//! never before it enters, and the mass balance holds at every step.

use crate::common::*;
use screwdem::particles::Particles;
use screwdem::region::Region;
use screwdem::simulation::SINK_REMOVAL_EVERY;
use screwdem::{DVec3, Simulation, Sink};
use std::collections::BTreeMap;

/// Forty spheres side by side (never touching) sink slowly at 0.01 m/s into a region below
/// y = 0, their heights staggered so that they enter it at forty different steps, while moving
/// far too little to trigger a neighbour rebuild by displacement. Each leaves the simulation
/// within `SINK_REMOVAL_EVERY` steps of its centre entering the region and never while outside
/// it; the removals are batched into fewer rebuilds than there are entry steps; the removed
/// count and mass add up, and the mass balance holds at every step.
#[test]
fn sink_removes_particles_within_the_removal_window() {
    let radius = 1e-3;
    let speed = 0.01;
    let dt = 1e-5;
    let spheres: Vec<_> = (0..40)
        .map(|k| {
            let height = 1e-4 + k as f64 * 5.0 * speed * dt;
            sphere(DVec3::new(2.5e-3 * k as f64, height, 0.0), DVec3::new(0.0, -speed, 0.0), radius)
        })
        .collect();
    let s = settings(dt, 1e-3, screwdem::domain::Domain::default());
    let mut particles = Particles::default();
    for p in &spheres {
        particles.push(*p);
    }
    let region = Region::Box { min: DVec3::splat(-1.0), max: DVec3::new(1.0, 0.0, 1.0) };
    let sink = Sink { name: "below".into(), region };
    let mut sim = Simulation::new(s, law_table(walton_law(1e4, 0.5, 0.3)), Vec::new(), vec![sink], particles, 1)
        .expect("valid set-up");
    let total_mass: f64 = sim.particles.mass.iter().sum();
    let mut entered: BTreeMap<u64, u64> = BTreeMap::new();
    let rebuilds_before = sim.timers.rebuilds;
    while !sim.particles.is_empty() {
        let before: Vec<(u64, bool)> = (0..sim.particles.len())
            .map(|k| (sim.particles.id[k], region.contains(sim.particles.position[k])))
            .collect();
        sim.step().unwrap();
        assert!(sim.steps < 20_000, "the column never emptied");
        let present: Vec<u64> = sim.particles.id.clone();
        for (id, inside_before) in before {
            if !present.contains(&id) {
                assert!(inside_before || entered.contains_key(&id), "particle {id} removed outside the sink");
            }
        }
        for k in 0..sim.particles.len() {
            if region.contains(sim.particles.position[k]) {
                entered.entry(sim.particles.id[k]).or_insert(sim.steps);
            }
        }
        for (&id, &at) in &entered {
            if present.contains(&id) {
                assert!(
                    sim.steps - at <= SINK_REMOVAL_EVERY,
                    "particle {id} still present {} steps after entering the sink",
                    sim.steps - at
                );
            }
        }
        let c = &sim.counts;
        assert_eq!(
            c.inserted,
            sim.particles.len() as u64 + c.removed[0] + c.lost,
            "mass balance at step {}",
            sim.steps
        );
    }
    assert_eq!(sim.counts.removed[0], 40);
    assert_eq!(sim.counts.lost, 0);
    assert!(rel_err(sim.counts.removed_mass[0], total_mass) < 1e-12);
    let entry_steps: std::collections::BTreeSet<u64> = entered.values().copied().collect();
    let rebuilds = sim.timers.rebuilds - rebuilds_before;
    assert!(
        rebuilds < entry_steps.len() as u64,
        "{rebuilds} rebuilds for {} distinct entry steps: removals were not batched",
        entry_steps.len()
    );
}
