//! Infinite one-sided plane.

use super::{ContactBuf, SurfaceContact, WallGeometry};
use glam::DVec3;

/// The infinite plane through `point` with unit `normal`; particles live on the +normal side.
/// A centre that crosses to the other side is pushed back (negative distance), never released.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub point: DVec3,
    pub normal: DVec3,
}

impl Plane {
    /// A plane through `point` with normal `normal` (normalised here; must be non-zero).
    pub fn new(point: DVec3, normal: DVec3) -> Self {
        Self { point, normal: normal.normalize() }
    }
}

impl WallGeometry for Plane {
    #[inline]
    fn contacts(&self, p: DVec3, reach: f64, out: &mut ContactBuf) {
        let distance = (p - self.point).dot(self.normal);
        if distance < reach {
            out.push(SurfaceContact { feature: 0, distance, normal: self.normal });
        }
    }

    fn sweep_speed(&self, _origin: DVec3, axis: DVec3, rate: f64) -> Option<f64> {
        // Invariant only when spinning about its own normal; otherwise it sweeps without bound.
        let aligned = axis.cross(self.normal).length() < 1e-12;
        (rate == 0.0 || aligned).then_some(0.0)
    }

    fn kind(&self) -> &'static str {
        "plane"
    }
}
