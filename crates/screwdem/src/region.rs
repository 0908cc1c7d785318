//! Regions of space used to insert and remove particles.

use glam::DVec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A closed region of space.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Region {
    /// Axis-aligned box between two corners (m).
    Box { min: DVec3, max: DVec3 },
    /// Solid cylinder about the axis through `center` along unit `axis`, radius `radius`,
    /// between axial coordinates `start` and `end` (m, measured from `center`).
    Cylinder { center: DVec3, axis: DVec3, radius: f64, start: f64, end: f64 },
}

impl Region {
    /// True when `p` lies inside (boundary included).
    pub fn contains(&self, p: DVec3) -> bool {
        match *self {
            Region::Box { min, max } => p.cmpge(min).all() && p.cmple(max).all(),
            Region::Cylinder { center, axis, radius, start, end } => {
                let rel = p - center;
                let t = rel.dot(axis);
                (start..=end).contains(&t) && (rel - t * axis).length_squared() <= radius * radius
            }
        }
    }

    /// Volume (m³).
    pub fn volume(&self) -> f64 {
        match *self {
            Region::Box { min, max } => (max - min).max(DVec3::ZERO).element_product(),
            Region::Cylinder { radius, start, end, .. } => PI * radius * radius * (end - start).max(0.0),
        }
    }

    /// The region shrunk by `margin` on every side (so that spheres of that radius centred in it
    /// lie wholly inside), or `None` when nothing is left.
    pub fn shrunk(&self, margin: f64) -> Option<Region> {
        let shrunk = match *self {
            Region::Box { min, max } => Region::Box { min: min + margin, max: max - margin },
            Region::Cylinder { center, axis, radius, start, end } => {
                Region::Cylinder { center, axis, radius: radius - margin, start: start + margin, end: end - margin }
            }
        };
        let ok = match shrunk {
            Region::Box { min, max } => min.cmple(max).all(),
            Region::Cylinder { radius, start, end, .. } => radius >= 0.0 && start <= end,
        };
        ok.then_some(shrunk)
    }

    /// The region grown by `margin` on every side.
    pub fn grown(&self, margin: f64) -> Region {
        match *self {
            Region::Box { min, max } => Region::Box { min: min - margin, max: max + margin },
            Region::Cylinder { center, axis, radius, start, end } => {
                Region::Cylinder { center, axis, radius: radius + margin, start: start - margin, end: end + margin }
            }
        }
    }

    /// A point drawn uniformly from the region.
    pub fn sample(&self, rng: &mut impl rand::Rng) -> DVec3 {
        match *self {
            Region::Box { min, max } => {
                let u = DVec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
                min + u * (max - min)
            }
            Region::Cylinder { center, axis, radius, start, end } => {
                let (e1, e2) = crate::walls::perpendicular_basis(axis);
                let r = radius * rng.random::<f64>().sqrt();
                let phi = 2.0 * PI * rng.random::<f64>();
                let t = start + (end - start) * rng.random::<f64>();
                center + t * axis + r * (phi.cos() * e1 + phi.sin() * e2)
            }
        }
    }
}
