//! Screw flight contact benchmark: `Screw::contacts` for pellet centres (R = 1.5 mm, reach
//! 1.1·R) on the paper's screw (D = 50.8 mm, H = 10.16 mm, lead 50.8 mm, e = 5.08 mm, one start).
//!
//! Three point sets of 10,000 centres each:
//! - `channel`: uniform through the channel volume (R_s + R ≤ r ≤ R_b − R, any angle, two turns
//!   of z, not over a flight), as in a filled channel: most points are culled, some touch the root
//!   or a flank;
//! - `flanks`: 0.2–1.0 R off either flank, every one a Newton solve for the closest point;
//! - `edges`: 0.2–1.0 R beyond either helical edge (the feed opening), the two-stage Newton path.
//!
//! Run with `cargo bench -p screwdem --bench screw`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use screwdem::walls::{ContactBuf, Screw, ScrewDimensions, WallGeometry};
use std::f64::consts::{PI, TAU};
use std::hint::black_box;

const RADIUS: f64 = 1.5e-3;
const POINTS: usize = 10_000;

fn paper_screw() -> Screw {
    let (barrel, lead, e) = (25.4e-3, 50.8e-3, 5.08e-3);
    let tan_phi_b = lead / (PI * 2.0 * barrel);
    Screw::new(ScrewDimensions {
        root_radius: barrel - 10.16e-3,
        flight_radius: barrel,
        lead,
        axial_flight_width: e * (1.0 + tan_phi_b * tan_phi_b).sqrt(),
        starts: 1,
        phase_offset: 0.0,
        start: -lead,
        end: 4.0 * lead,
    })
    .expect("valid screw")
}

/// The three point sets: (name, centres).
fn point_sets(screw: &Screw) -> Vec<(&'static str, Vec<DVec3>)> {
    let d = *screw.dimensions();
    let c = screw.helix_constant();
    let half = 0.5 * d.axial_flight_width;
    let mut rng = Pcg64::seed_from_u64(2005);
    let mut uniform = move |lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
    let mut channel = Vec::with_capacity(POINTS);
    let mut flanks = Vec::with_capacity(POINTS);
    let mut edges = Vec::with_capacity(POINTS);
    while channel.len() < POINTS {
        let (r, theta) = (uniform(d.root_radius + RADIUS, d.flight_radius - RADIUS), uniform(-PI, PI));
        let p = DVec3::new(r * theta.cos(), r * theta.sin(), uniform(0.0, 2.0 * d.lead));
        if screw.cross_channel(p).is_some() {
            channel.push(p);
        }
    }
    for k in 0..POINTS {
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        let theta = uniform(0.0, 2.0 * TAU);
        let (s, co) = theta.sin_cos();
        let flank_normal = |r: f64| side * DVec3::new(c * s, -c * co, r) / (r * r + c * c).sqrt();
        let on_flank = |r: f64| DVec3::new(r * co, r * s, c * theta + side * half);
        let r = uniform(d.root_radius + RADIUS, d.flight_radius - RADIUS);
        flanks.push(on_flank(r) + uniform(0.2, 1.0) * RADIUS * flank_normal(r));
        let alpha = uniform(0.0, 0.5 * PI);
        let e_r = DVec3::new(co, s, 0.0);
        let tip = d.flight_radius;
        edges.push(on_flank(tip) + uniform(0.2, 1.0) * RADIUS * (alpha.cos() * e_r + alpha.sin() * flank_normal(tip)));
    }
    vec![("channel", channel), ("flanks", flanks), ("edges", edges)]
}

fn screw_contacts(c: &mut Criterion) {
    let screw = paper_screw();
    let reach = 1.1 * RADIUS;
    let mut group = c.benchmark_group("screw_contacts");
    for (name, points) in point_sets(&screw) {
        group.throughput(Throughput::Elements(points.len() as u64));
        group.bench_function(format!("{name} ({} points)", points.len()), |b| {
            b.iter(|| {
                let mut found = 0usize;
                for p in &points {
                    let mut buf = ContactBuf::default();
                    screw.contacts(black_box(*p), reach, &mut buf);
                    found += buf.len();
                }
                black_box(found)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, screw_contacts);
criterion_main!(benches);
