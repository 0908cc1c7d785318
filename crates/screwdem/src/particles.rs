//! Particle storage: a structure of arrays with stable ids.
//!
//! Every per-particle quantity lives in its own `Vec`, indexed by the particle's current slot.
//! Slots change when particles are removed or re-sorted for memory locality; the `id` of a particle
//! never changes and is never reused, so anything that must survive re-ordering (contact history,
//! tracked trajectories, tracers) is keyed by id.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Index into the material table.
pub type MaterialId = u16;

/// Stable particle identifier, unique over a whole run (never reused after removal).
pub type ParticleId = u64;

/// Everything needed to create one particle; mass and inertia are derived from radius and density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewParticle {
    /// Centre position (m).
    pub position: DVec3,
    /// Velocity (m/s).
    pub velocity: DVec3,
    /// Angular velocity (rad/s).
    pub angular_velocity: DVec3,
    /// Radius (m).
    pub radius: f64,
    /// Material density (kg/m³).
    pub density: f64,
    /// Material index into the contact-law table.
    pub material: MaterialId,
    /// Temperature (K).
    pub temperature: f64,
    /// Tracer tag (0 = untagged).
    pub tracer: u32,
    /// A frozen particle never moves (it still exerts contact forces), like LAMMPS's frozen groups.
    pub frozen: bool,
}

/// Structure-of-arrays particle storage, SI units throughout.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Particles {
    /// Stable id of the particle in each slot.
    pub id: Vec<ParticleId>,
    /// Radius R (m).
    pub radius: Vec<f64>,
    /// Mass m = 4/3·π·R³·ρ (kg).
    pub mass: Vec<f64>,
    /// Moment of inertia of a solid sphere, I = 2/5·m·R² (kg·m²).
    pub inertia: Vec<f64>,
    /// Centre position (m). Between neighbour rebuilds positions are not wrapped into a
    /// periodic box, so they may lie up to one skin outside it.
    pub position: Vec<DVec3>,
    /// Velocity (m/s) at the leapfrog half step t − Δt/2 before a step, t + Δt/2 after it.
    pub velocity: Vec<DVec3>,
    /// Angular velocity (rad/s), staggered like `velocity`.
    pub angular_velocity: Vec<DVec3>,
    /// Temperature (K).
    pub temperature: Vec<f64>,
    /// Material index.
    pub material: Vec<MaterialId>,
    /// Tracer tag (0 = untagged).
    pub tracer: Vec<u32>,
    /// Frozen particles keep their position and zero velocity.
    pub frozen: Vec<bool>,
    next_id: ParticleId,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// The id the next inserted particle will get.
    pub fn next_id(&self) -> ParticleId {
        self.next_id
    }

    /// Appends a particle and returns its new stable id.
    pub fn push(&mut self, p: NewParticle) -> ParticleId {
        let id = self.next_id;
        self.next_id += 1;
        let mass = sphere_mass(p.radius, p.density);
        self.id.push(id);
        self.radius.push(p.radius);
        self.mass.push(mass);
        self.inertia.push(0.4 * mass * p.radius * p.radius);
        self.position.push(p.position);
        self.velocity.push(if p.frozen { DVec3::ZERO } else { p.velocity });
        self.angular_velocity.push(if p.frozen { DVec3::ZERO } else { p.angular_velocity });
        self.temperature.push(p.temperature);
        self.material.push(p.material);
        self.tracer.push(p.tracer);
        self.frozen.push(p.frozen);
        id
    }

    /// Keeps the particles for which `keep[slot]` is true, preserving their relative order.
    pub fn retain_slots(&mut self, keep: &[bool]) {
        assert_eq!(keep.len(), self.len(), "mask length must equal particle count");
        fn retain<T>(v: &mut Vec<T>, keep: &[bool]) {
            let mut slot = 0;
            v.retain(|_| {
                let k = keep[slot];
                slot += 1;
                k
            });
        }
        retain(&mut self.id, keep);
        retain(&mut self.radius, keep);
        retain(&mut self.mass, keep);
        retain(&mut self.inertia, keep);
        retain(&mut self.position, keep);
        retain(&mut self.velocity, keep);
        retain(&mut self.angular_velocity, keep);
        retain(&mut self.temperature, keep);
        retain(&mut self.material, keep);
        retain(&mut self.tracer, keep);
        retain(&mut self.frozen, keep);
    }

    /// Re-orders the particles so that new slot `k` holds the particle that was in slot `order[k]`.
    /// `order` must be a permutation of `0..len`.
    pub fn permute(&mut self, order: &[u32]) {
        assert_eq!(order.len(), self.len(), "permutation length must equal particle count");
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let permuted: Vec<T> = order.iter().map(|&k| v[k as usize]).collect();
            *v = permuted;
        }
        apply(&mut self.id, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inertia, order);
        apply(&mut self.position, order);
        apply(&mut self.velocity, order);
        apply(&mut self.angular_velocity, order);
        apply(&mut self.temperature, order);
        apply(&mut self.material, order);
        apply(&mut self.tracer, order);
        apply(&mut self.frozen, order);
    }

    /// Slot of the particle with the given id, if it is still present (linear scan).
    pub fn slot_of(&self, id: ParticleId) -> Option<usize> {
        self.id.iter().position(|&x| x == id)
    }

    /// Translational kinetic energy Σ ½·m·v² (J), from the stored (half-step) velocities.
    pub fn translational_kinetic_energy(&self) -> f64 {
        self.mass.iter().zip(&self.velocity).map(|(m, v)| 0.5 * m * v.length_squared()).sum()
    }

    /// Rotational kinetic energy Σ ½·I·ω² (J).
    pub fn rotational_kinetic_energy(&self) -> f64 {
        self.inertia.iter().zip(&self.angular_velocity).map(|(i, w)| 0.5 * i * w.length_squared()).sum()
    }

    /// Total linear momentum Σ m·v (kg·m/s).
    pub fn linear_momentum(&self) -> DVec3 {
        self.mass.iter().zip(&self.velocity).map(|(m, v)| *m * *v).sum()
    }

    /// Total angular momentum about the origin, Σ (x × m·v + I·ω) (kg·m²/s).
    pub fn angular_momentum(&self) -> DVec3 {
        (0..self.len())
            .map(|k| {
                self.position[k].cross(self.mass[k] * self.velocity[k]) + self.inertia[k] * self.angular_velocity[k]
            })
            .sum()
    }
}

/// Mass of a solid sphere, m = 4/3·π·R³·ρ (kg).
pub fn sphere_mass(radius: f64, density: f64) -> f64 {
    4.0 / 3.0 * PI * radius.powi(3) * density
}
