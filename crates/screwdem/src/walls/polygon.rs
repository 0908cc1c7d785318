//! Bounded planar polygon, two-sided.

use super::{ContactBuf, SurfaceContact, WallGeometry, perpendicular_basis};
use glam::{DVec2, DVec3};

/// A flat polygon (convex or not, not self-intersecting) given by its vertices in order.
/// Both faces act; the rim (edges and corners) acts too, so a sphere sliding off an edge rolls
/// around it. The polygon has no thickness: use it for sheet walls, not as a solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    origin: DVec3,
    normal: DVec3,
    u: DVec3,
    v: DVec3,
    vertices: Vec<DVec2>,
    world_vertices: Vec<DVec3>,
}

/// Why a vertex list does not make a polygon.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolygonError {
    #[error("a polygon needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    #[error("the vertices are collinear or coincide: they span no area")]
    Degenerate,
    #[error("vertex {index} lies {distance:.3e} m off the polygon's plane (tolerance {tolerance:.1e} m)")]
    NotPlanar { index: usize, distance: f64, tolerance: f64 },
}

impl Polygon {
    /// Builds a polygon; the vertices must be coplanar to 1e-9 of the polygon's size.
    pub fn new(vertices: &[DVec3]) -> Result<Self, PolygonError> {
        if vertices.len() < 3 {
            return Err(PolygonError::TooFewVertices(vertices.len()));
        }
        // Newell's method: robust normal of a planar polygon.
        let mut newell = DVec3::ZERO;
        for (k, a) in vertices.iter().enumerate() {
            let b = vertices[(k + 1) % vertices.len()];
            newell += DVec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
        }
        let size = vertices.iter().map(|p| (*p - vertices[0]).length()).fold(0.0, f64::max);
        if newell.length() <= 1e-12 * size * size || size == 0.0 {
            return Err(PolygonError::Degenerate);
        }
        let normal = newell.normalize();
        let origin = vertices[0];
        let tolerance = 1e-9 * size.max(1e-3);
        for (index, p) in vertices.iter().enumerate() {
            let distance = (*p - origin).dot(normal).abs();
            if distance > tolerance {
                return Err(PolygonError::NotPlanar { index, distance, tolerance });
            }
        }
        let (u, v) = perpendicular_basis(normal);
        let flat = vertices.iter().map(|p| DVec2::new((*p - origin).dot(u), (*p - origin).dot(v))).collect();
        Ok(Self { origin, normal, u, v, vertices: flat, world_vertices: vertices.to_vec() })
    }

    /// Unit normal (right-hand rule on the vertex order).
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// Vertices in the body frame.
    pub fn vertices(&self) -> &[DVec3] {
        &self.world_vertices
    }

    fn contains(&self, q: DVec2) -> bool {
        // Even–odd crossing rule.
        let mut inside = false;
        let n = self.vertices.len();
        for k in 0..n {
            let a = self.vertices[k];
            let b = self.vertices[(k + 1) % n];
            if (a.y > q.y) != (b.y > q.y) {
                let x = a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if q.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }
}

impl WallGeometry for Polygon {
    fn contacts(&self, p: DVec3, reach: f64, out: &mut ContactBuf) {
        let rel = p - self.origin;
        let height = rel.dot(self.normal);
        if height.abs() >= reach {
            return;
        }
        let q = DVec2::new(rel.dot(self.u), rel.dot(self.v));
        if self.contains(q) {
            let normal = if height >= 0.0 { self.normal } else { -self.normal };
            out.push(SurfaceContact { feature: 0, distance: height.abs(), normal });
            return;
        }
        // Closest point on the rim.
        let n = self.vertices.len();
        let mut best = (f64::INFINITY, DVec2::ZERO);
        for k in 0..n {
            let a = self.vertices[k];
            let b = self.vertices[(k + 1) % n];
            let ab = b - a;
            let t = ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            let c = a + t * ab;
            let d2 = (q - c).length_squared();
            if d2 < best.0 {
                best = (d2, c);
            }
        }
        let rim = self.origin + best.1.x * self.u + best.1.y * self.v;
        let offset = p - rim;
        let distance = offset.length();
        if distance < reach && distance > 0.0 {
            out.push(SurfaceContact { feature: 0, distance, normal: offset / distance });
        }
    }

    fn sweep_speed(&self, origin: DVec3, axis: DVec3, rate: f64) -> Option<f64> {
        let reach = self
            .world_vertices
            .iter()
            .map(|p| {
                let r = *p - origin;
                (r - r.dot(axis) * axis).length()
            })
            .fold(0.0, f64::max);
        Some(rate.abs() * reach)
    }

    fn kind(&self) -> &'static str {
        "polygon"
    }
}
