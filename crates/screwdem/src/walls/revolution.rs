//! Surfaces of revolution of a straight meridian segment: finite cylinders, cones and frustums.

use super::{ContactBuf, SurfaceContact, WallGeometry, perpendicular_basis};
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// Which side of a surface of revolution the particles live on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Side {
    /// Particles inside (toward the axis), as in a barrel.
    Inside,
    /// Particles outside, as around a screw root.
    Outside,
}

/// The surface swept by the segment from (axial `start`, radius `radius_start`) to
/// (axial `end`, radius `radius_end`) about the axis through `center` along `axis`.
/// Equal radii give a finite cylinder; different radii a cone frustum. The ends are open; the
/// two rim circles act as edges, so spheres roll over them instead of snagging. A centre more
/// than the contact reach behind the surface does not touch it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Revolution {
    center: DVec3,
    axis: DVec3,
    start: DVec2,
    end: DVec2,
    /// Unit meridian normal (axial, radial) pointing to the particles' side.
    normal: DVec2,
    along: DVec2,
    length: f64,
}

/// Why parameters do not make a surface of revolution.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RevolutionError {
    #[error("the axial range must have start < end (got start {start} m, end {end} m)")]
    EmptyRange { start: f64, end: f64 },
    #[error("radii must be ≥ 0 and not both 0 (got {0} m and {1} m)")]
    BadRadius(f64, f64),
}

impl Revolution {
    /// A finite cylinder of radius `radius` between axial coordinates `start` and `end` (m).
    pub fn cylinder(
        center: DVec3,
        axis: DVec3,
        radius: f64,
        start: f64,
        end: f64,
        side: Side,
    ) -> Result<Self, RevolutionError> {
        Self::frustum(center, axis, start, radius, end, radius, side)
    }

    /// A cone frustum from radius `radius_start` at `start` to `radius_end` at `end`.
    pub fn frustum(
        center: DVec3,
        axis: DVec3,
        start: f64,
        radius_start: f64,
        end: f64,
        radius_end: f64,
        side: Side,
    ) -> Result<Self, RevolutionError> {
        if !(start < end) {
            return Err(RevolutionError::EmptyRange { start, end });
        }
        if !(radius_start >= 0.0 && radius_end >= 0.0) || radius_start + radius_end == 0.0 {
            return Err(RevolutionError::BadRadius(radius_start, radius_end));
        }
        let a = DVec2::new(start, radius_start);
        let b = DVec2::new(end, radius_end);
        let length = (b - a).length();
        let along = (b - a) / length;
        let mut normal = DVec2::new(-along.y, along.x);
        let wants_inward = side == Side::Inside;
        if (normal.y < 0.0) != wants_inward {
            normal = -normal;
        }
        Ok(Self { center, axis: axis.normalize(), start: a, end: b, normal, along, length })
    }

    /// Axis point and unit direction.
    pub fn axis(&self) -> (DVec3, DVec3) {
        (self.center, self.axis)
    }

    /// (axial, radius) of both ends of the meridian segment.
    pub fn meridian(&self) -> (DVec2, DVec2) {
        (self.start, self.end)
    }

    /// Unit normal of the meridian segment (axial, radial), pointing to the particles' side.
    pub fn meridian_normal(&self) -> DVec2 {
        self.normal
    }
}

impl WallGeometry for Revolution {
    #[inline]
    fn contacts(&self, p: DVec3, reach: f64, out: &mut ContactBuf) {
        let rel = p - self.center;
        let t = rel.dot(self.axis);
        let radial = rel - t * self.axis;
        let r = radial.length();
        let e_r = if r > 0.0 { radial / r } else { perpendicular_basis(self.axis).0 };
        let q = DVec2::new(t, r);
        let lambda = (q - self.start).dot(self.along);
        let to_3d = |m: DVec2| m.x * self.axis + m.y * e_r;
        if (0.0..=self.length).contains(&lambda) {
            let distance = (q - self.start).dot(self.normal);
            // More than `reach` behind the surface is not a contact: the centre is elsewhere
            // (outside a barrel, inside a root) and must not be pulled through.
            if distance < reach && distance > -reach {
                out.push(SurfaceContact { feature: 0, distance, normal: to_3d(self.normal) });
            }
            return;
        }
        let rim = if lambda < 0.0 { self.start } else { self.end };
        let offset = q - rim;
        let distance = offset.length();
        if distance < reach && distance > 0.0 {
            out.push(SurfaceContact { feature: 0, distance, normal: to_3d(offset / distance) });
        }
    }

    fn sweep_speed(&self, origin: DVec3, axis: DVec3, rate: f64) -> Option<f64> {
        let rel = self.center - origin;
        let coaxial = axis.cross(self.axis).length() < 1e-12 && rel.cross(axis).length() < 1e-12;
        if coaxial || rate == 0.0 {
            return Some(0.0);
        }
        let reach = [self.start, self.end]
            .iter()
            .map(|m| {
                let c = rel + m.x * self.axis;
                (c - c.dot(axis) * axis).length() + m.y
            })
            .fold(0.0, f64::max);
        Some(rate.abs() * reach)
    }

    /// Within the surface's axial span and on the solid side of it. (The span is axial, not the
    /// slab normal to the meridian: for a nearly flat cone, such as a bin floor around its
    /// orifice, that slab reaches far behind the surface and would flag pellets falling freely
    /// below the orifice.)
    fn escaped(&self, p: DVec3) -> bool {
        let rel = p - self.center;
        let t = rel.dot(self.axis);
        let q = DVec2::new(t, (rel - t * self.axis).length());
        t > self.start.x && t < self.end.x && (q - self.start).dot(self.normal) < 0.0
    }

    fn kind(&self) -> &'static str {
        if self.start.y == self.end.y { "cylinder" } else { "cone" }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Beverloo bin's floor: a nearly flat cone around a 10.5 mm orifice, pellets inside.
    fn floor() -> Revolution {
        Revolution::frustum(DVec3::ZERO, DVec3::Y, 0.0, 0.0105, 0.0043307, 0.06, Side::Inside).unwrap()
    }

    #[test]
    fn a_pellet_falling_below_the_orifice_has_not_escaped() {
        let f = floor();
        // Where pellets falling past the orifice's rim were once flagged as lost (the slab
        // normal to the meridian through the rim leans 5° outward from the axis), and a point
        // 5 mm below the floor: all outside the floor's axial span.
        assert!(!f.escaped(DVec3::new(0.012328509266187814, -0.02089762033559111, -0.00033959287472666626)));
        assert!(!f.escaped(DVec3::new(0.00673600875705689, -0.03872868949155136, -0.012155511737284694)));
        assert!(!f.escaped(DVec3::new(0.03, -0.005, 0.0)));
        // Above the floor, on the pellets' side.
        assert!(!f.escaped(DVec3::new(0.03, 0.004, 0.0)));
    }

    #[test]
    fn a_pellet_behind_the_surface_within_its_span_has_escaped() {
        let f = floor();
        // At y = 2 mm the floor's radius is 0.0105 + 0.002/0.0043307·0.0495 = 33.4 mm.
        assert!(f.escaped(DVec3::new(0.0, 0.002, 0.040)));
        assert!(!f.escaped(DVec3::new(0.0, 0.002, 0.030)));
        let barrel = Revolution::cylinder(DVec3::ZERO, DVec3::Z, 0.02, 0.0, 0.1, Side::Inside).unwrap();
        assert!(barrel.escaped(DVec3::new(0.021, 0.0, 0.05)));
        assert!(!barrel.escaped(DVec3::new(0.019, 0.0, 0.05)));
        assert!(!barrel.escaped(DVec3::new(0.021, 0.0, 0.11)), "beyond the end");
        let root = Revolution::cylinder(DVec3::ZERO, DVec3::Z, 0.01, 0.0, 0.1, Side::Outside).unwrap();
        assert!(root.escaped(DVec3::new(0.009, 0.0, 0.05)));
        assert!(!root.escaped(DVec3::new(0.011, 0.0, 0.05)));
    }
}
