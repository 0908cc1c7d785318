//! Kernel benchmarks on a dense random bed of ~20,000 pellets (R = 1.5 mm) in a periodic box:
//! the pair-force kernel (Walton–Braun normal + Walton tangential) and the cell-list neighbour
//! build.
//!
//! The bed is a simple-cubic lattice of pitch 1.98·R (so neighbours overlap by ~1 % of R)
//! with every centre jittered by up to ±0.05·R, random velocities (±0.1 m/s) and spins
//! (±50 rad/s): about six touching pairs per pellet plus the skin candidates, as in a settled bed.
//!
//! Every timed pair evaluation starts from the same histories: those left by one evaluation
//! from rest (about 41,000 of the candidates touch; 87 % of their springs are then below the
//! Coulomb cap, 77 % after the timed call), so the friction law runs its loading branch with
//! the cube root, as in a bed that moves. Evaluating one frozen bed again and again would
//! leave the springs sliding at the cap (52 % still below it after five calls, hardly any after
//! the hundreds a benchmark makes), where the law takes its cheapest path.
//!
//! Run with `cargo bench -p screwdem --bench kernels`.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use screwdem::contact::{ContactLaw, LawTable, NormalModel, TangentialModel, Unloading};
use screwdem::domain::Domain;
use screwdem::forces::pair_forces;
use screwdem::interactions::{IdOrder, PairContacts};
use screwdem::neighbor::{Skins, cell_list_pairs};
use screwdem::particles::{NewParticle, Particles};
use std::hint::black_box;

const RADIUS: f64 = 1.5e-3;
/// Lattice sites per axis: 28 × 28 × 26 = 20,384 pellets.
const SIDES: [usize; 3] = [28, 28, 26];
const SKIN: f64 = 0.1 * RADIUS;

struct Bed {
    particles: Particles,
    domain: Domain,
    laws: LawTable,
    dt: f64,
}

fn bed() -> Bed {
    let mut rng = Pcg64::seed_from_u64(2005);
    let pitch = 1.98 * RADIUS;
    let mut uniform = |a: f64| a * (2.0 * rng.random::<f64>() - 1.0);
    let mut particles = Particles::default();
    for k in 0..SIDES[2] {
        for j in 0..SIDES[1] {
            for i in 0..SIDES[0] {
                let site = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * pitch;
                let jitter = DVec3::new(uniform(0.05), uniform(0.05), uniform(0.05)) * RADIUS;
                particles.push(NewParticle {
                    position: site + jitter,
                    velocity: DVec3::new(uniform(0.1), uniform(0.1), uniform(0.1)),
                    angular_velocity: DVec3::new(uniform(50.0), uniform(50.0), uniform(50.0)),
                    radius: RADIUS,
                    density: 945.0,
                    material: 0,
                    temperature: 298.15,
                    tracer: 0,
                    frozen: false,
                });
            }
        }
    }
    let edges = DVec3::new(SIDES[0] as f64, SIDES[1] as f64, SIDES[2] as f64) * pitch;
    let domain = Domain { bounds: Some((DVec3::ZERO, edges)), periodic: [true; 3] };
    // The paper's law: K1 = 375 N/m, e = 0.5, k_t0 = K1·2(1−ν)/(2−ν) with ν = 0.46, μ = 0.29.
    let k1 = 375.0;
    let law = ContactLaw {
        normal: NormalModel::WaltonBraun { k1, unloading: Unloading::Constant { k2: k1 / 0.25 } },
        tangential: TangentialModel::Walton { kt0: k1 * 2.0 * (1.0 - 0.46) / (2.0 - 0.46), friction: 0.29 },
    };
    let mut laws = LawTable::new(1);
    laws.set(0, 0, law);
    Bed { particles, domain, laws, dt: 4.72e-5 }
}

fn kernels(c: &mut Criterion) {
    let bed = bed();
    let p = &bed.particles;
    let pairs = cell_list_pairs(&p.position, &p.radius, &Skins::uniform(SKIN), &bed.domain);
    let mut contacts = PairContacts::default();
    contacts.rebuild(&pairs, &p.id, &IdOrder::of(&p.id), &[]);
    pair_forces(&mut contacts, p, &bed.laws, &bed.domain, bed.dt, None);

    let mut group = c.benchmark_group("kernels");
    group.throughput(Throughput::Elements(p.len() as u64));
    group.bench_function(
        format!("pair_forces walton-braun+walton ({} pellets, {} pairs)", p.len(), pairs.len()),
        |b| {
            b.iter_batched_ref(
                || contacts.clone(),
                |c| pair_forces(black_box(c), black_box(p), &bed.laws, &bed.domain, bed.dt, None),
                BatchSize::LargeInput,
            )
        },
    );
    group.bench_function(format!("cell_list_pairs ({} pellets)", p.len()), |b| {
        b.iter(|| cell_list_pairs(black_box(&p.position), black_box(&p.radius), &Skins::uniform(SKIN), &bed.domain))
    });
    group.finish();
}

criterion_group!(benches, kernels);
criterion_main!(benches);
