//! A gravity pour of 5,000 pellets into a box settles to a random packing.
//!
//! Frictional monodisperse spheres poured under gravity pack between random loose packing
//! (≈ 0.55–0.58 at high friction) and random close packing (≈ 0.64): with μ = 0.3 a poured bed
//! sits near 0.59–0.62 (e.g. Silbert et al., Phys. Rev. E 65 (2002) 031304). The test requires
//! 0.58–0.64 in a sub-volume at least four diameters from every wall and from the free surface,
//! and that no pellet escapes the box.
//!
//! The law is the linear spring–dashpot with a tangential history spring at the paper's
//! stiffness, 375 N/m: static overlaps stay below 1.2 % of R. The Walton–Braun law is not used
//! here on purpose: at this soft K1 the impacts of the pour reach overlaps of ~10 % of R, and
//! the latching spring keeps the force-free dent α0 = α_max(1 − e²) for as long as the contact
//! lasts, so the settled bed is interpenetrated (mean overlap 2 % of R, up to 12 %) and its
//! centre density (φ ≈ 0.635 measured) is no longer a packing of hard spheres.

use crate::common::*;
use screwdem::domain::Domain;
use screwdem::insert::{Obstacles, SizeDistribution, pour};
use screwdem::region::Region;
use screwdem::walls::{Plane, Wall};
use screwdem::{DVec3, Settings};
use std::collections::HashMap;
use std::f64::consts::PI;

const COUNT: usize = 5000;
/// Box edge in x and z (m): 20 pellet diameters.
const WIDTH: f64 = 0.06;
/// Top of the insertion region (m).
const FILL_TOP: f64 = 0.12;
/// The paper's pellet stiffness (N/m), used as the linear k_n.
const KN: f64 = 375.0;
const RESTITUTION: f64 = 0.3;
const FRICTION: f64 = 0.3;

/// The open-topped box 0 ≤ x, z ≤ WIDTH, y ≥ 0 made of five planes.
fn box_walls() -> Vec<Wall> {
    let plane = |name: &str, point: DVec3, normal: DVec3| Wall::fixed(name, Box::new(Plane::new(point, normal)), 0);
    vec![
        plane("floor", DVec3::ZERO, DVec3::Y),
        plane("x-", DVec3::ZERO, DVec3::X),
        plane("x+", DVec3::new(WIDTH, 0.0, 0.0), -DVec3::X),
        plane("z-", DVec3::ZERO, DVec3::Z),
        plane("z+", DVec3::new(0.0, 0.0, WIDTH), -DVec3::Z),
    ]
}

/// Volume fraction of `region` (a box) covered by the spheres, by sampling a grid of points with
/// pitch `pitch` (m).
fn covered_fraction(centres: &[DVec3], radius: f64, min: DVec3, max: DVec3, pitch: f64) -> f64 {
    let cell = 2.0 * radius;
    let key = |x: DVec3| ((x.x / cell).floor() as i64, (x.y / cell).floor() as i64, (x.z / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64, i64), Vec<DVec3>> = HashMap::new();
    for &c in centres {
        grid.entry(key(c)).or_default().push(c);
    }
    let n = ((max - min) / pitch).floor();
    let (nx, ny, nz) = (n.x as usize, n.y as usize, n.z as usize);
    let (mut inside, mut total) = (0usize, 0usize);
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                let p = min + pitch * DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
                let (kx, ky, kz) = key(p);
                let mut hit = false;
                'search: for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            if let Some(list) = grid.get(&(kx + dx, ky + dy, kz + dz))
                                && list.iter().any(|c| (p - *c).length_squared() < radius * radius)
                            {
                                hit = true;
                                break 'search;
                            }
                        }
                    }
                }
                inside += hit as usize;
                total += 1;
            }
        }
    }
    inside as f64 / total as f64
}

/// 5,000 pellets (R = 1.5 mm; linear spring k_n = 375 N/m with e = 0.3 between pellets,
/// history spring k_t = 2/7·k_n, μ = 0.3; Δt = t_c/20) inserted without overlap in the column
/// 0 < y < 0.12 m of a 60 × 60 mm box and poured under gravity until at rest (largest speed
/// below 1 cm/s): the packing fraction in the bed's core (≥ 4 d from the side walls, the floor
/// and the free surface, measured by point sampling) lies in 0.58–0.64; the bed-height estimate
/// N·V/(W²·h) lies between 0.5 and the core value (walls and the surface loosen the bed); and
/// `counts.lost` is 0 with the domain bounds hugging the box.
#[test]
fn pour_settles_to_random_packing() {
    let walls = box_walls();
    let m_eff = 0.5 * mass(RADIUS);
    let law = hooke_history_law(KN, m_eff, RESTITUTION, FRICTION);
    let gamma = linear_damping(KN, m_eff, RESTITUTION);
    let t_c = PI / (KN / m_eff - 0.25 * gamma * gamma).sqrt();
    let margin = 2.0 * RADIUS;
    let domain = Domain {
        bounds: Some((DVec3::splat(-margin), DVec3::new(WIDTH + margin, FILL_TOP + 0.05, WIDTH + margin))),
        periodic: [false; 3],
    };
    let settings =
        Settings { dt: t_c / 20.0, gravity: DVec3::new(0.0, -9.81, 0.0), skin: 0.3 * RADIUS, domain, resort_every: 20 };
    let mut sim = simulation(settings, law, walls, &[]);

    let region = Region::Box { min: DVec3::ZERO, max: DVec3::new(WIDTH, FILL_TOP, WIDTH) };
    let poses = sim.wall_poses();
    let placed = {
        let with_poses: Vec<_> = sim.walls.iter().zip(poses).collect();
        let mut obstacles = Obstacles::new(2.0 * RADIUS, &sim.settings.domain, &with_poses);
        pour(&region, COUNT, &SizeDistribution::Fixed(RADIUS), &mut obstacles, &mut sim.rng, 1000)
            .expect("room to pour")
    };
    for (x, r) in placed {
        sim.insert(sphere(x, DVec3::ZERO, r));
    }
    assert_eq!(sim.particles.len(), COUNT);

    // Pour, then wait until the bed is at rest (largest speed below 1 cm/s).
    let max_time = 1.0;
    let mut settled = false;
    while sim.time < max_time {
        for _ in 0..200 {
            sim.step().expect("stable step");
        }
        let v_max = sim.particles.velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
        if sim.time > 0.2 && v_max < 0.01 {
            settled = true;
            break;
        }
    }
    let p = &sim.particles;
    assert_eq!(sim.counts.lost, 0, "pellets escaped the box");
    assert_eq!(p.len(), COUNT, "every pellet must still be in the box");
    assert!(settled, "the bed did not come to rest within {max_time} s");

    let d = 2.0 * RADIUS;
    // Free surface: the mean of the highest centre in each of 6 × 6 columns of the core.
    let (lo, hi) = (4.0 * d, WIDTH - 4.0 * d);
    let columns = 6;
    let mut tops = vec![f64::NEG_INFINITY; columns * columns];
    for x in &p.position {
        if x.x > lo && x.x < hi && x.z > lo && x.z < hi {
            let cx = (((x.x - lo) / (hi - lo)) * columns as f64) as usize;
            let cz = (((x.z - lo) / (hi - lo)) * columns as f64) as usize;
            let t = &mut tops[cz.min(columns - 1) * columns + cx.min(columns - 1)];
            *t = t.max(x.y);
        }
    }
    let surface = tops.iter().sum::<f64>() / tops.len() as f64 + RADIUS;
    let core_min = DVec3::new(lo, 4.0 * d, lo);
    let core_max = DVec3::new(hi, surface - 4.0 * d, hi);
    assert!(core_max.y - core_min.y > 3.0 * d, "bed too shallow for a core: surface at {surface} m");
    let core = covered_fraction(&p.position, RADIUS, core_min, core_max, 0.2e-3);
    let volume: f64 = p.radius.iter().map(|r| 4.0 / 3.0 * PI * r.powi(3)).sum();
    let bulk = volume / (WIDTH * WIDTH * surface);
    let (pairs, wall_contacts) = sim.contact_counts();
    eprintln!(
        "pour: settled at t = {:.3} s in {} steps, surface {:.1} mm, core φ = {core:.4}, bulk φ = {bulk:.4}, \
         coordination {:.2}, wall contacts {wall_contacts}",
        sim.time,
        sim.steps,
        surface * 1e3,
        2.0 * pairs as f64 / COUNT as f64
    );
    assert!((0.58..=0.64).contains(&core), "core packing fraction {core}");
    // Walls and the rough surface only loosen the bed: the whole-box estimate sits below the core.
    assert!(bulk > 0.5 && bulk < core, "bulk packing fraction from the bed height {bulk} (core {core})");
}
