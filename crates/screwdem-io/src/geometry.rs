//! Triangulated geometry of a scenario's walls, for ParaView (VTP), other DEM codes (STL) and
//! pictures. Walls are meshed in their body frame and placed at their pose at a given time.

use crate::output::vtk::mesh_polydata;
use crate::scenario::{Scenario, WallShape};
use screwdem::DVec3;
use screwdem::walls::mesh::{self, Resolution, Triangle};

/// A wall's triangles in the world frame.
pub struct WallMesh {
    pub name: String,
    pub triangles: Vec<Triangle>,
}

/// Default meshing: 1° steps, edges of at most 2 mm.
pub fn default_resolution() -> Resolution {
    Resolution::new(1f64.to_radians(), 2e-3)
}

/// Meshes every wall of `scenario` at time `t` (s). Infinite planes become square patches of
/// half-size `plane_half_size` (m) around their point.
pub fn wall_meshes(scenario: &Scenario, t: f64, resolution: &Resolution, plane_half_size: f64) -> Vec<WallMesh> {
    scenario
        .walls
        .iter()
        .map(|spec| {
            let body = match &spec.shape {
                WallShape::Plane(p) => mesh::plane(p, plane_half_size, resolution),
                WallShape::Polygon(p) => mesh::polygon(p),
                WallShape::Revolution(r) => mesh::revolution(r, resolution),
                WallShape::Screw(s) => mesh::screw(s, resolution),
                WallShape::Housing(h) => mesh::housing(h, resolution),
            };
            let wall = spec.build();
            let pose = wall.pose(t);
            let place = |p: DVec3| pose.to_world_point(p);
            WallMesh { name: spec.name.clone(), triangles: body.into_iter().map(|tri| tri.map(place)).collect() }
        })
        .collect()
}

/// Binary STL of all meshes (one solid; facet normals from the winding).
pub fn stl_bytes(meshes: &[WallMesh]) -> Vec<u8> {
    let count: usize = meshes.iter().map(|m| m.triangles.len()).sum();
    let mut out = Vec::with_capacity(84 + 50 * count);
    let mut header = [0u8; 80];
    let title = b"screwdem geometry (m)";
    header[..title.len()].copy_from_slice(title);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(count as u32).to_le_bytes());
    for m in meshes {
        for [a, b, c] in &m.triangles {
            let n = (*b - *a).cross(*c - *a).normalize_or_zero();
            for v in [n, *a, *b, *c] {
                for x in [v.x, v.y, v.z] {
                    out.extend_from_slice(&(x as f32).to_le_bytes());
                }
            }
            out.extend_from_slice(&0u16.to_le_bytes());
        }
    }
    out
}

/// VTK PolyData of all meshes with a cell field `wall` (index into the scenario's walls).
pub fn vtp_bytes(meshes: &[WallMesh]) -> Vec<u8> {
    let mut triangles = Vec::new();
    let mut wall = Vec::new();
    for (k, m) in meshes.iter().enumerate() {
        triangles.extend_from_slice(&m.triangles);
        wall.extend(std::iter::repeat_n(k as i64, m.triangles.len()));
    }
    mesh_polydata(&triangles, &wall)
}
