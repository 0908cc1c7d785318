//! Contact heat conduction against closed forms (REFERENCES.md §B) and conservation.

use crate::common::{floor, mass, settings, simulation, sphere, walton_law};
use screwdem::DVec3;
use screwdem::contact::heat::{ContactRadius, HeatModel, Thermal};
use screwdem::domain::Domain;
use screwdem::walls::{Plane, Wall};
use std::num::NonZeroU64;

const K: f64 = 0.44;
const CP: f64 = 1900.0;
const R: f64 = 1.5e-3;

fn model(contact_radius: ContactRadius) -> HeatModel {
    HeatModel {
        contact_radius,
        materials: vec![Thermal { conductivity: K, heat_capacity: CP }],
        interval: NonZeroU64::MIN,
    }
}

/// Two frozen spheres overlapping by α exchange heat with H = 2·k·a, a = √(2αR − α²):
/// T₁ − T₂ decays as exp(−t/τ), τ = m·c/(2H) = m·c/(4·k·a), within 0.5 %; their mean stays.
/// The same with heat conducted every tenth step only, each conducting step standing for ten
/// (200 explicit steps per τ: within 0.5 % too; a conducting step that stood for one step
/// would give ten times τ).
#[test]
fn two_touching_spheres_relax_with_the_closed_form_time_constant() {
    for interval in [1, 10] {
        two_touching_spheres_relax(NonZeroU64::new(interval).unwrap());
    }
}

fn two_touching_spheres_relax(interval: NonZeroU64) {
    let overlap = 1e-4;
    let mut a = sphere(DVec3::ZERO, DVec3::ZERO, R);
    let mut b = sphere(DVec3::new(2.0 * R - overlap, 0.0, 0.0), DVec3::ZERO, R);
    a.frozen = true;
    b.frozen = true;
    a.temperature = 353.15;
    b.temperature = 298.15;
    let radius = (2.0 * overlap * R - overlap * overlap).sqrt();
    let tau = mass(R) * CP / (4.0 * K * radius);
    let dt = tau / 2000.0;
    let mut sim = simulation(settings(dt, 0.5e-3, Domain::default()), walton_law(375.0, 0.5, 0.29), vec![], &[a, b]);
    sim.heat = Some(HeatModel { interval, ..model(ContactRadius::Paper) });
    let steps = 2000; // one time constant
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let t = &sim.particles.temperature;
    let ratio = (t[0] - t[1]) / 55.0;
    let measured_tau = -(steps as f64 * dt) / ratio.ln();
    assert!((measured_tau / tau - 1.0).abs() < 5e-3, "interval {interval}: τ = {measured_tau} s, closed form {tau} s");
    assert!((0.5 * (t[0] + t[1]) - 325.65).abs() < 1e-9, "mean temperature drifted: {t:?}");
}

/// The exact intersection radius of two equal spheres overlapping by α is √(Rα − α²/4).
#[test]
fn intersection_radius_of_equal_spheres() {
    let h = model(ContactRadius::Intersection);
    let overlap = 2e-4;
    let exact = (R * overlap - 0.25 * overlap * overlap).sqrt();
    assert!((h.pair_radius(R, R, 2.0 * R - overlap) / exact - 1.0).abs() < 1e-12);
    // Unequal spheres: the circle lies where both spheres' surfaces meet.
    let (ri, rj, d) = (1.5e-3, 1.0e-3, 2.3e-3);
    let a = h.pair_radius(ri, rj, d);
    let x = (ri * ri - a * a).sqrt();
    assert!(((d - x).powi(2) + a * a - rj * rj).abs() < 1e-15);
}

/// A frozen sphere resting on a wall held at T_w relaxes toward T_w with
/// τ = m·c/(2·k·a), a = √(2αR − α²), within 0.5 %.
#[test]
fn sphere_on_an_isothermal_wall_relaxes_with_the_closed_form_time_constant() {
    let overlap = 1e-4;
    let mut s = sphere(DVec3::new(0.0, R - overlap, 0.0), DVec3::ZERO, R);
    s.frozen = true;
    s.temperature = 298.15;
    let mut wall = floor();
    wall.temperature = Some(353.15);
    let radius = (2.0 * overlap * R - overlap * overlap).sqrt();
    let tau = mass(R) * CP / (2.0 * K * radius);
    let dt = tau / 2000.0;
    let mut sim = simulation(settings(dt, 0.5e-3, Domain::default()), walton_law(375.0, 0.5, 0.29), vec![wall], &[s]);
    sim.heat = Some(model(ContactRadius::Paper));
    for _ in 0..2000 {
        sim.step().unwrap();
    }
    let ratio = (sim.particles.temperature[0] - 353.15) / (298.15 - 353.15);
    let measured_tau = -(2000.0 * dt) / ratio.ln();
    assert!((measured_tau / tau - 1.0).abs() < 5e-3, "τ = {measured_tau} s, closed form {tau} s");
}

/// 216 colliding spheres of random temperatures in a closed box of adiabatic walls, conducting
/// heat every `interval` steps with a large `conductivity` (W/(m·K)), so that heat visibly moves
/// within a run.
fn adiabatic_box(conductivity: f64, interval: NonZeroU64) -> screwdem::Simulation {
    let side = 0.03;
    let walls: Vec<Wall> = [
        (DVec3::ZERO, DVec3::X),
        (DVec3::ZERO, DVec3::Y),
        (DVec3::ZERO, DVec3::Z),
        (DVec3::splat(side), -DVec3::X),
        (DVec3::splat(side), -DVec3::Y),
        (DVec3::splat(side), -DVec3::Z),
    ]
    .iter()
    .enumerate()
    .map(|(k, (p, n))| Wall::fixed(format!("w{k}"), Box::new(Plane::new(*p, *n)), 0))
    .collect();
    let mut spheres = Vec::new();
    let mut state = 12345u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % 1_000_000) as f64 / 1e6
    };
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                let mut s = sphere(
                    DVec3::new(2.5e-3 + 4.5e-3 * i as f64, 2.5e-3 + 4.5e-3 * j as f64, 2.5e-3 + 4.5e-3 * k as f64),
                    DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5),
                    R,
                );
                s.temperature = 290.0 + 60.0 * next();
                spheres.push(s);
            }
        }
    }
    let mut sim = simulation(settings(2e-5, 0.5e-3, Domain::default()), walton_law(375.0, 0.5, 0.29), walls, &spheres);
    sim.heat = Some(HeatModel {
        contact_radius: ContactRadius::Paper,
        materials: vec![Thermal { conductivity, heat_capacity: CP }],
        interval,
    });
    sim
}

/// The adiabatic box: the total heat Σ m·c·T stays constant to 1e-10 relative while the
/// temperatures mix.
#[test]
fn adiabatic_box_conserves_heat() {
    let mut sim = adiabatic_box(1e4, NonZeroU64::MIN);
    let total = |sim: &screwdem::Simulation| -> f64 {
        sim.particles.mass.iter().zip(&sim.particles.temperature).map(|(m, t)| m * CP * t).sum()
    };
    let spread = |sim: &screwdem::Simulation| -> f64 {
        let t = &sim.particles.temperature;
        t.iter().copied().fold(f64::NEG_INFINITY, f64::max) - t.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let (q0, spread0) = (total(&sim), spread(&sim));
    for _ in 0..5000 {
        sim.step().unwrap();
        assert!(((total(&sim) - q0) / q0).abs() < 1e-10, "heat not conserved");
    }
    assert!(spread(&sim) < 0.99 * spread0, "no heat was exchanged: spread {} → {}", spread0, spread(&sim));
}

/// The adiabatic box (k = 100 W/(m·K)) with heat every fifth step against every step, over
/// 20,000 steps of collisions: the positions stay the same bit for bit (heat does not act on the
/// motion), the total heat stays, every sphere's temperature change is that of heat at every step
/// within 2 % of the largest change (measured: 0.7 %; the sampling of contacts shorter than the
/// interval, unbiased), and so is the decay of the temperatures' spread (measured: 0.1 %). Five
/// steps of 20 µs are within the scenario check's limit for these spheres (`heat.interval` ≤
/// τ/100, τ = m·c_p/(12·H) at an overlap of R/10: 0.16 ms). A conducting step that stood for
/// one step instead of five would miss by about 80 %.
#[test]
fn heat_every_fifth_step_follows_heat_at_every_step() {
    let mut every = adiabatic_box(100.0, NonZeroU64::MIN);
    let mut fifth = adiabatic_box(100.0, NonZeroU64::new(5).unwrap());
    let start = every.particles.temperature.clone();
    let heat = |sim: &screwdem::Simulation| -> f64 { sim.particles.temperature.iter().map(|t| t * CP).sum() };
    let spread = |t: &[f64]| {
        let mean = t.iter().sum::<f64>() / t.len() as f64;
        (t.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / t.len() as f64).sqrt()
    };
    let q0 = heat(&fifth);
    for _ in 0..20000 {
        every.step().unwrap();
        fifth.step().unwrap();
    }
    assert_eq!(every.particles.position, fifth.particles.position, "the motion depends on the heat interval");
    assert!(((heat(&fifth) - q0) / q0).abs() < 1e-10, "heat not conserved with the interval");
    let change = |sim: &screwdem::Simulation| -> Vec<f64> {
        sim.particles.temperature.iter().zip(&start).map(|(t, t0)| t - t0).collect()
    };
    let (a, b) = (change(&every), change(&fifth));
    let largest = a.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    assert!(largest > 0.1, "too little heat moved to compare: {largest} K");
    let worst = a.iter().zip(&b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(worst > 0.0, "the interval changed nothing: is heat still conducted at every step?");
    assert!(worst < 0.02 * largest, "a sphere's change differs by {worst} K, of at most {largest} K");
    let s0 = spread(&start);
    let (decay_every, decay_fifth) =
        (s0 - spread(&every.particles.temperature), s0 - spread(&fifth.particles.temperature));
    assert!(
        (decay_fifth / decay_every - 1.0).abs() < 0.02,
        "the spread fell by {decay_fifth} K against {decay_every} K at every step"
    );
}
