//! Level-controlled insertion ("flood feeding"): every `interval` steps, a feeder counts the
//! particles whose centres lie in its region and, when fewer than `target`, tops the region up
//! with new particles at random non-overlapping positions (no "popcorn": a new particle touches
//! neither a particle nor a wall). Positions come from the run's seeded random stream.

use crate::domain::Domain;
use crate::insert::{Obstacles, SizeDistribution, pour};
use crate::particles::{MaterialId, NewParticle, Particles};
use crate::region::Region;
use crate::walls::{Wall, WallPose};
use glam::DVec3;

/// A level-controlled feeder.
#[derive(Clone, Debug, PartialEq)]
pub struct Feeder {
    pub region: Region,
    pub material: MaterialId,
    /// Density of the material (kg/m³).
    pub density: f64,
    pub sizes: SizeDistribution,
    /// Initial velocity of new particles (m/s).
    pub velocity: DVec3,
    /// Temperature of new particles (K).
    pub temperature: f64,
    /// Keep at least this many particle centres in the region.
    pub target: usize,
    /// Check every this many steps.
    pub interval: u64,
    /// Placement attempts per particle before the top-up stops for this check.
    pub max_attempts: usize,
    /// Stop feeding at this time (s).
    pub until: f64,
}

impl Feeder {
    /// The particles to add now, or none when the region holds enough.
    pub fn top_up(
        &self,
        particles: &Particles,
        walls: &[(&Wall, WallPose)],
        domain: &Domain,
        rng: &mut impl rand::Rng,
    ) -> Vec<NewParticle> {
        let present = particles.position.iter().filter(|x| self.region.contains(**x)).count();
        if present >= self.target {
            return Vec::new();
        }
        let r_max = self.sizes.bounds().1.max(particles.radius.iter().copied().fold(0.0, f64::max));
        let mut obstacles = Obstacles::new(2.0 * r_max, domain, walls);
        let near = self.region.grown(2.0 * r_max);
        for (x, r) in particles.position.iter().zip(&particles.radius) {
            if near.contains(*x) {
                obstacles.add(*x, *r);
            }
        }
        let wanted = self.target - present;
        let mut placed = Vec::with_capacity(wanted);
        for _ in 0..wanted {
            // One at a time: stop quietly when the region is momentarily too crowded.
            match pour(&self.region, 1, &self.sizes, &mut obstacles, rng, self.max_attempts) {
                Ok(spots) => placed.extend(spots),
                Err(_) => break,
            }
        }
        placed
            .into_iter()
            .map(|(position, radius)| NewParticle {
                position,
                velocity: self.velocity,
                angular_velocity: DVec3::ZERO,
                radius,
                density: self.density,
                material: self.material,
                temperature: self.temperature,
                tracer: 0,
                frozen: false,
            })
            .collect()
    }
}
