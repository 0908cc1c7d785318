//! Small hand-built simulations for the unit tests: one material with the paper's laws, HDPE
//! pellets, no gravity.

use screwdem::DVec3;
use screwdem::contact::{ContactLaw, LawTable, NormalModel, TangentialModel, Unloading};
use screwdem::domain::Domain;
use screwdem::particles::{NewParticle, Particles};
use screwdem::simulation::{Settings, Simulation};
use screwdem::walls::Wall;

/// One material with Walton–Braun (K₁ = `k1` N/m, K₂ = 4·K₁) and Walton's friction law
/// (k_t0 = 250 N/m, μ = `mu`).
pub fn walton_laws(k1: f64, mu: f64) -> LawTable {
    let mut laws = LawTable::new(1);
    laws.set(
        0,
        0,
        ContactLaw {
            normal: NormalModel::WaltonBraun { k1, unloading: Unloading::Constant { k2: 4.0 * k1 } },
            tangential: TangentialModel::Walton { kt0: 250.0, friction: mu },
        },
    );
    laws
}

/// An HDPE pellet (945 kg/m³, 300 K) of material 0, not spinning at the start.
pub fn pellet(position: DVec3, velocity: DVec3, radius: f64, frozen: bool) -> NewParticle {
    NewParticle {
        position,
        velocity,
        angular_velocity: DVec3::ZERO,
        radius,
        density: 945.0,
        material: 0,
        temperature: 300.0,
        tracer: 0,
        frozen,
    }
}

/// A one-thread simulation of `pellets` and `walls` without gravity (Δt = 1e-5 s, 1 mm skin,
/// unbounded domain, no re-sorting).
pub fn simulation(laws: LawTable, walls: Vec<Wall>, pellets: impl IntoIterator<Item = NewParticle>) -> Simulation {
    let mut particles = Particles::default();
    for p in pellets {
        particles.push(p);
    }
    let settings = Settings { dt: 1e-5, gravity: DVec3::ZERO, skin: 1e-3, domain: Domain::default(), resort_every: 0 };
    Simulation::new(settings, laws, walls, Vec::new(), particles, 1).unwrap()
}
