//! The same bits whatever CPU the build is for. The project builds for the CPU of the machine
//! that builds it (`.cargo/config.toml`: AVX-512 where there is one); Rust neither fuses a
//! multiply and an add nor reorders a sum unless told to, so the wider instructions must compute
//! the same operations and give the same results to the bit as a build for the x86-64 baseline.
//! These runs end in exactly the states recorded from such a baseline build
//! (`RUSTFLAGS="-C target-cpu=x86-64"`). They use only +, −, ×, ÷ and √ (no library function such
//! as `sin` or `ln`, whose last bit may depend on the CPU it runs on), and exercise both contact
//! kernels the presets and benchmarks use (Walton–Braun with Walton's friction; a linear spring
//! with a history spring), a wall, gravity and a periodic axis.
//!
//! A change of the physics or of the order of a sum changes these fingerprints as well: rerun the
//! test with a baseline build and record the new ones it prints.

use crate::common::*;
use screwdem::contact::{ContactLaw, NormalModel, SpringDamping, SpringStiffness, TangentialModel};
use screwdem::domain::Domain;
use screwdem::{DVec3, Settings};

/// FNV-1a (64 bit) over the bits of every particle's position, velocity and spin, in slot order.
fn fingerprint(p: &screwdem::particles::Particles) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for s in 0..p.len() {
        for v in [p.position[s], p.velocity[s], p.angular_velocity[s]] {
            for x in v.to_array() {
                for byte in x.to_bits().to_le_bytes() {
                    hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
    }
    hash
}

/// The fingerprint of 1,000 pellets (radii 1.4–1.6 mm) in a jittered lattice of pitch 3.2 mm,
/// standing on the floor y = 0 of a box periodic in x and z, with random velocities and spins,
/// after `steps` steps of 10 µs on `threads` threads with `law`.
fn bed_fingerprint(law: ContactLaw, steps: usize, threads: usize) -> u64 {
    let mut rng = SplitMix64(32);
    let pitch = 3.2e-3;
    let side = 10;
    let spheres: Vec<_> = (0..side * side * side)
        .map(|k| {
            let site = DVec3::new((k % side) as f64, (k / (side * side)) as f64, ((k / side) % side) as f64);
            let mut s = sphere((site + 0.5) * pitch + rng.vector(0.1e-3), rng.vector(0.3), rng.range(1.4e-3, 1.6e-3));
            s.angular_velocity = rng.vector(100.0);
            s
        })
        .collect();
    let edge = side as f64 * pitch;
    let domain = Domain {
        bounds: Some((DVec3::new(0.0, -0.01, 0.0), DVec3::new(edge, 0.1, edge))),
        periodic: [true, false, true],
    };
    let settings = Settings { dt: 1e-5, gravity: DVec3::new(0.0, -9.81, 0.0), skin: 0.5e-3, domain, resort_every: 4 };
    let mut sim = simulation(settings, law, vec![floor()], &spheres);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a thread pool");
    pool.install(|| {
        for _ in 0..steps {
            sim.step().expect("a stable bed");
        }
    });
    let (pairs, walls) = sim.contact_counts();
    assert!(pairs > 300 && walls > 30, "the bed should be touching: {pairs} pairs, {walls} wall contacts");
    fingerprint(&sim.particles)
}

/// Walton–Braun (K1 = 375 N/m, K2 = K1/e², e = 0.5) with Walton's friction (μ = 0.29): the
/// paper's law, as the presets run it.
#[test]
fn the_paper_kernel_gives_the_baseline_bits() {
    let law = walton_law(375.0, 0.5, 0.29);
    let expected = 0x7c16_7722_6e82_653f;
    for threads in [1, 2] {
        let got = bed_fingerprint(law, 3000, threads);
        assert_eq!(got, expected, "{threads} thread(s): fingerprint {got:#018x}, baseline {expected:#018x}");
    }
}

/// A linear spring (k_n = 375 N/m) with a mass-proportional dashpot and a history spring
/// (k_t = 2/7 k_n, μ = 0.5): the kernel of the chute and periodic-screw benchmarks. The damping
/// rates are given as numbers, not worked out with `ln`.
#[test]
fn the_linear_kernel_gives_the_baseline_bits() {
    let law = ContactLaw {
        normal: NormalModel::Linear { kn: 375.0, damping: 2500.0 },
        tangential: TangentialModel::History {
            stiffness: SpringStiffness::Constant { kt: 375.0 * 2.0 / 7.0 },
            damping: SpringDamping::Mass { gamma: 1250.0 },
            friction: 0.5,
        },
    };
    let expected = 0xab29_7ca1_3001_ce57;
    for threads in [1, 2] {
        let got = bed_fingerprint(law, 3000, threads);
        assert_eq!(got, expected, "{threads} thread(s): fingerprint {got:#018x}, baseline {expected:#018x}");
    }
}
