//! Shared helpers for the physics tests: contact laws, particles, small simulations, a seeded
//! random stream, and a recorder of single collisions.

use screwdem::contact::{
    ContactLaw, LawTable, NormalModel, SpringDamping, SpringStiffness, TangentialModel, Unloading,
};
use screwdem::domain::Domain;
use screwdem::particles::{NewParticle, Particles, sphere_mass};
use screwdem::walls::{Plane, Wall};
use screwdem::{DVec3, Settings, Simulation};
use std::f64::consts::PI;

/// Pellet radius of the paper (3 mm diameter), m.
pub const RADIUS: f64 = 1.5e-3;
/// HDPE density, kg/m³.
pub const DENSITY: f64 = 945.0;
/// HDPE Poisson ratio (paper, Table 1).
pub const POISSON: f64 = 0.46;

/// Walton's default initial tangential stiffness k_t0 = K1·2(1−ν)/(2−ν) (SPEC §2).
pub fn walton_kt0(k1: f64) -> f64 {
    k1 * 2.0 * (1.0 - POISSON) / (2.0 - POISSON)
}

/// Walton–Braun normal model with constant restitution e: K2 = K1/e².
pub fn walton_braun(k1: f64, restitution: f64) -> NormalModel {
    NormalModel::WaltonBraun { k1, unloading: Unloading::Constant { k2: k1 / (restitution * restitution) } }
}

/// Walton–Braun normal force with Walton's incremental-slip friction (the paper's law).
pub fn walton_law(k1: f64, restitution: f64, friction: f64) -> ContactLaw {
    ContactLaw {
        normal: walton_braun(k1, restitution),
        tangential: TangentialModel::Walton { kt0: walton_kt0(k1), friction },
    }
}

/// Frictionless Walton–Braun law.
pub fn walton_braun_frictionless(k1: f64, restitution: f64) -> ContactLaw {
    ContactLaw { normal: walton_braun(k1, restitution), tangential: TangentialModel::None }
}

/// Damping rate γ_n (1/s) of a linear spring–dashpot m*α'' = −k_n·α − m*·γ_n·α' that gives the
/// restitution e for reduced mass m*: separation at α = 0 after π/ω_d gives
/// e = exp(−γ_n·π/(2ω_d)), ω_d² = k_n/m* − γ_n²/4, so γ_n = −2·ln e·ω_0/√(π² + ln²e).
pub fn linear_damping(kn: f64, m_eff: f64, restitution: f64) -> f64 {
    let ln_e = restitution.ln();
    -2.0 * ln_e * (kn / m_eff).sqrt() / (PI * PI + ln_e * ln_e).sqrt()
}

/// LAMMPS-style `hooke/history`: linear spring–dashpot normal force with restitution `e` for
/// the reduced mass `m_eff`, tangential history spring k_t = 2/7·k_n, damping γ_t = γ_n/2.
pub fn hooke_history_law(kn: f64, m_eff: f64, restitution: f64, friction: f64) -> ContactLaw {
    let damping = linear_damping(kn, m_eff, restitution);
    ContactLaw {
        normal: NormalModel::Linear { kn, damping },
        tangential: TangentialModel::History {
            stiffness: SpringStiffness::Constant { kt: 2.0 / 7.0 * kn },
            damping: SpringDamping::Mass { gamma: 0.5 * damping },
            friction,
        },
    }
}

/// A one-material law table.
pub fn law_table(law: ContactLaw) -> LawTable {
    let mut laws = LawTable::new(1);
    laws.set(0, 0, law);
    laws
}

/// A free sphere of material 0 and density [`DENSITY`].
pub fn sphere(position: DVec3, velocity: DVec3, radius: f64) -> NewParticle {
    NewParticle {
        position,
        velocity,
        angular_velocity: DVec3::ZERO,
        radius,
        density: DENSITY,
        material: 0,
        temperature: 298.15,
        tracer: 0,
        frozen: false,
    }
}

/// Mass of a pellet of radius `radius` and density [`DENSITY`] (kg).
pub fn mass(radius: f64) -> f64 {
    sphere_mass(radius, DENSITY)
}

/// Settings without gravity and without re-sorting, so particle slots stay fixed.
pub fn settings(dt: f64, skin: f64, domain: Domain) -> Settings {
    Settings { dt, gravity: DVec3::ZERO, skin, domain, resort_every: 0 }
}

/// The floor y = 0 (particles above it), material 0.
pub fn floor() -> Wall {
    Wall::fixed("floor", Box::new(Plane::new(DVec3::ZERO, DVec3::Y)), 0)
}

/// A simulation of the given particles, one material, no sinks.
pub fn simulation(settings: Settings, law: ContactLaw, walls: Vec<Wall>, spheres: &[NewParticle]) -> Simulation {
    let mut particles = Particles::default();
    for s in spheres {
        particles.push(*s);
    }
    Simulation::new(settings, law_table(law), walls, Vec::new(), particles, 1).expect("valid test set-up")
}

/// Two spheres approaching head-on along x at relative speed `speed`, with zero total momentum,
/// their surfaces `gap` apart: (left, right) particles.
pub fn head_on_pair(r1: f64, r2: f64, speed: f64, gap: f64) -> [NewParticle; 2] {
    let (m1, m2) = (mass(r1), mass(r2));
    let v1 = speed * m2 / (m1 + m2);
    let v2 = speed * m1 / (m1 + m2);
    [
        sphere(DVec3::new(-r1 - 0.5 * gap, 0.0, 0.0), DVec3::new(v1, 0.0, 0.0), r1),
        sphere(DVec3::new(r2 + 0.5 * gap, 0.0, 0.0), DVec3::new(-v2, 0.0, 0.0), r2),
    ]
}

/// Reduced mass m1·m2/(m1 + m2) of two pellets (kg).
pub fn reduced_mass(r1: f64, r2: f64) -> f64 {
    let (m1, m2) = (mass(r1), mass(r2));
    m1 * m2 / (m1 + m2)
}

/// What one collision looked like, sampled at the step instants t_n (overlap and force both
/// at x(t_n), the force being the one the step applied).
#[derive(Clone, Copy, Debug, Default)]
pub struct Collision {
    /// Largest sampled overlap (m).
    pub max_overlap: f64,
    /// Largest sampled contact force magnitude on particle 0 (N).
    pub max_force: f64,
    /// Number of steps with a non-zero force on particle 0.
    pub force_steps: usize,
    /// Number of steps with a positive overlap.
    pub overlap_steps: usize,
}

/// Steps `sim` (no gravity) until the contact measured by `overlap` has been made and lost, and
/// returns the collision record. Panics if that does not happen within `max_steps`.
pub fn record_collision(sim: &mut Simulation, overlap: impl Fn(&Particles) -> f64, max_steps: usize) -> Collision {
    let mut c = Collision::default();
    for _ in 0..max_steps {
        let alpha = overlap(&sim.particles);
        if alpha <= 0.0 && c.overlap_steps > 0 {
            return c;
        }
        sim.step().expect("stable step");
        let force = sim.last_force(0).length();
        if alpha > 0.0 {
            c.overlap_steps += 1;
            c.max_overlap = c.max_overlap.max(alpha);
        }
        if force > 0.0 {
            c.force_steps += 1;
            c.max_force = c.max_force.max(force);
        }
    }
    panic!("the collision did not end within {max_steps} steps: {c:?}");
}

/// Overlap of particles 0 and 1 (no periodic boundaries).
pub fn pair_overlap(p: &Particles) -> f64 {
    p.radius[0] + p.radius[1] - (p.position[0] - p.position[1]).length()
}

/// Overlap of particle 0 with the floor y = 0.
pub fn floor_overlap(p: &Particles) -> f64 {
    p.radius[0] - p.position[0].y
}

/// Relative error |a − b|/|b|.
pub fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// SplitMix64: a small seeded generator for test set-ups (not for statistics).
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A vector with components uniform in [−a, a).
    pub fn vector(&mut self, a: f64) -> DVec3 {
        DVec3::new(self.range(-a, a), self.range(-a, a), self.range(-a, a))
    }
}
