//! Particle insertion: size distributions, random non-overlapping pours, and lattices.

use crate::domain::Domain;
use crate::region::Region;
use crate::walls::{Wall, WallPose};
use glam::DVec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Distribution of particle radii (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum SizeDistribution {
    /// Every particle has this radius.
    Fixed(f64),
    /// Radius uniform in [min, max].
    Uniform { min: f64, max: f64 },
    /// Normal with `mean` and `std`, truncated to [min, max] by rejection.
    Normal { mean: f64, std: f64, min: f64, max: f64 },
    /// Radius `radii[k]` with probability `fractions[k]` (number fractions summing to 1).
    Discrete { radii: Vec<f64>, fractions: Vec<f64> },
}

impl SizeDistribution {
    /// Draws one radius.
    pub fn sample(&self, rng: &mut impl rand::Rng) -> f64 {
        match self {
            SizeDistribution::Fixed(r) => *r,
            SizeDistribution::Uniform { min, max } => min + (max - min) * rng.random::<f64>(),
            SizeDistribution::Normal { mean, std, min, max } => loop {
                // Box–Muller: one standard normal from two uniforms.
                let u1 = 1.0 - rng.random::<f64>();
                let u2 = rng.random::<f64>();
                let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                let r = mean + std * z;
                if (*min..=*max).contains(&r) {
                    break r;
                }
            },
            SizeDistribution::Discrete { radii, fractions } => {
                let u = rng.random::<f64>();
                let mut cumulative = 0.0;
                for (r, f) in radii.iter().zip(fractions) {
                    cumulative += f;
                    if u < cumulative {
                        return *r;
                    }
                }
                *radii.last().expect("discrete distribution validated non-empty")
            }
        }
    }

    /// Smallest and largest radius the distribution can produce (m).
    pub fn bounds(&self) -> (f64, f64) {
        match self {
            SizeDistribution::Fixed(r) => (*r, *r),
            SizeDistribution::Uniform { min, max } | SizeDistribution::Normal { min, max, .. } => (*min, *max),
            SizeDistribution::Discrete { radii, .. } => {
                (radii.iter().copied().fold(f64::INFINITY, f64::min), radii.iter().copied().fold(0.0, f64::max))
            }
        }
    }
}

/// Why a pour could not place its particles.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InsertError {
    #[error(
        "placed only {placed} of {requested} particles without overlap after {attempts} attempts each: the region is too full; enlarge it or insert fewer"
    )]
    RegionFull { placed: usize, requested: usize, attempts: usize },
    #[error("the region is smaller than one particle of radius {radius} m")]
    RegionTooSmall { radius: f64 },
}

/// Spheres already in space (particles present, earlier placements), hashed for overlap tests.
pub struct Obstacles<'a> {
    cell: f64,
    grid: HashMap<(i64, i64, i64), Vec<(DVec3, f64)>>,
    domain: &'a Domain,
    walls: &'a [(&'a Wall, WallPose)],
}

impl<'a> Obstacles<'a> {
    /// Obstacle set with hash cells of edge `cell` (m, at least the largest diameter).
    pub fn new(cell: f64, domain: &'a Domain, walls: &'a [(&'a Wall, WallPose)]) -> Self {
        Self { cell, grid: HashMap::new(), domain, walls }
    }

    /// Adds a sphere.
    pub fn add(&mut self, p: DVec3, r: f64) {
        let wrapped = self.domain.wrap(p);
        let k = self.raw_key(wrapped);
        self.grid.entry(k).or_default().push((wrapped, r));
    }

    /// True when a sphere at `p` of radius `r` overlaps no obstacle sphere and no active wall,
    /// and its centre is not inside a wall's solid or outside the space a wall encloses.
    pub fn is_free(&self, p: DVec3, r: f64) -> bool {
        let wrapped = self.domain.wrap(p);
        // Images of the centre across nearby periodic faces, so neighbours there are found too.
        let mut images = vec![wrapped];
        if let Some((lo, hi)) = self.domain.bounds {
            for a in 0..3 {
                if !self.domain.periodic[a] {
                    continue;
                }
                let mut shift = DVec3::ZERO;
                if wrapped[a] - lo[a] < self.cell {
                    shift[a] = hi[a] - lo[a];
                } else if hi[a] - wrapped[a] < self.cell {
                    shift[a] = lo[a] - hi[a];
                } else {
                    continue;
                }
                let shifted: Vec<DVec3> = images.iter().map(|q| *q + shift).collect();
                images.extend(shifted);
            }
        }
        for image in images {
            let (kx, ky, kz) = self.raw_key(image);
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let Some(list) = self.grid.get(&(kx + dx, ky + dy, kz + dz)) else { continue };
                        for &(q, s) in list {
                            let d = self.domain.minimum_image(wrapped - q);
                            if d.length_squared() < (r + s) * (r + s) {
                                return false;
                            }
                        }
                    }
                }
            }
        }
        let mut touches_wall = false;
        for (wall, pose) in self.walls {
            if pose.active {
                touches_wall |= wall.escaped(pose, p);
                wall.contacts_at(pose, p, r, 0.0, |c| touches_wall |= c.overlap > 0.0);
            }
        }
        !touches_wall
    }

    fn raw_key(&self, p: DVec3) -> (i64, i64, i64) {
        // Clamped so that neighbouring keys never overflow, however far out a point lies.
        let k = |x: f64| (x / self.cell).floor().clamp(-1e15, 1e15) as i64;
        (k(p.x), k(p.y), k(p.z))
    }
}

/// Places `count` spheres with radii from `sizes` at uniformly random positions inside
/// `region` (each sphere wholly inside), overlapping neither each other nor `obstacles`.
/// Returns (centre, radius) pairs; placed spheres are added to `obstacles`.
pub fn pour(
    region: &Region,
    count: usize,
    sizes: &SizeDistribution,
    obstacles: &mut Obstacles,
    rng: &mut impl rand::Rng,
    max_attempts: usize,
) -> Result<Vec<(DVec3, f64)>, InsertError> {
    let mut placed = Vec::new();
    for _ in 0..count {
        let r = sizes.sample(rng);
        let inner = region.shrunk(r).ok_or(InsertError::RegionTooSmall { radius: r })?;
        let mut found = None;
        for _ in 0..max_attempts {
            let p = inner.sample(rng);
            if obstacles.is_free(p, r) {
                found = Some(p);
                break;
            }
        }
        let Some(p) = found else {
            return Err(InsertError::RegionFull { placed: placed.len(), requested: count, attempts: max_attempts });
        };
        obstacles.add(p, r);
        placed.push((p, r));
    }
    Ok(placed)
}

/// Centres of a simple-cubic lattice of pitch `spacing` (m) filling the box `[min, max]` so
/// that spheres of radius `max_radius` lie inside, x fastest, at most `limit` points.
pub fn cubic_lattice(min: DVec3, max: DVec3, spacing: f64, max_radius: f64, limit: Option<usize>) -> Vec<DVec3> {
    let first = min + DVec3::splat(max_radius);
    let last = max - DVec3::splat(max_radius);
    let n = ((last - first) / spacing).floor();
    if n.min_element() < 0.0 {
        return Vec::new();
    }
    // Capped so that absurd boxes cannot overflow the counts (the loop stops at `limit` anyway).
    let count = |v: f64| v.min(1e9) as usize + 1;
    let (nx, ny, nz) = (count(n.x), count(n.y), count(n.z));
    let mut points = Vec::new();
    let cap = limit.unwrap_or(usize::MAX);
    'fill: for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                if points.len() >= cap {
                    break 'fill;
                }
                points.push(first + spacing * DVec3::new(i as f64, j as f64, k as f64));
            }
        }
    }
    points
}
