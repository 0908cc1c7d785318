//! Contact heat conduction against closed forms (REFERENCES.md §B) and conservation.

use crate::common::{floor, mass, settings, simulation, sphere, walton_law};
use screwdem::DVec3;
use screwdem::contact::heat::{ContactRadius, HeatModel, Thermal};
use screwdem::domain::Domain;
use screwdem::walls::{Plane, Wall};

const K: f64 = 0.44;
const CP: f64 = 1900.0;
const R: f64 = 1.5e-3;

fn model(contact_radius: ContactRadius) -> HeatModel {
    HeatModel { contact_radius, materials: vec![Thermal { conductivity: K, heat_capacity: CP }] }
}

/// Two frozen spheres overlapping by α exchange heat with H = 2·k·a, a = √(2αR − α²):
/// T₁ − T₂ decays as exp(−t/τ), τ = m·c/(2H) = m·c/(4·k·a), within 0.5 %; their mean stays.
#[test]
fn two_touching_spheres_relax_with_the_closed_form_time_constant() {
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
    sim.heat = Some(model(ContactRadius::Paper));
    let steps = 2000; // one time constant
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let t = &sim.particles.temperature;
    let ratio = (t[0] - t[1]) / 55.0;
    let measured_tau = -(steps as f64 * dt) / ratio.ln();
    assert!((measured_tau / tau - 1.0).abs() < 5e-3, "τ = {measured_tau} s, closed form {tau} s");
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

/// Colliding spheres of random temperatures in a closed box of adiabatic walls: the total heat
/// Σ m·c·T stays constant to 1e-10 relative while the temperatures mix.
#[test]
fn adiabatic_box_conserves_heat() {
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
    // A large conductivity so that heat visibly moves within the run.
    sim.heat = Some(HeatModel {
        contact_radius: ContactRadius::Paper,
        materials: vec![Thermal { conductivity: 1e4, heat_capacity: CP }],
    });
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
