//! The feed housing: barrel with its rectangular feed opening, the vertical feed throat above
//! the opening, and the hopper above the throat, as one static wall.
//!
//! Frame (SPEC §1): z is the screw axis (toward the exit), y up, origin on the axis at the centre
//! of the opening. Pellets live inside the union of
//! - the barrel, r < R, z_back ≤ z ≤ z_end;
//! - the throat, −w < x < w + (y − y_w)·tan β, z_back ≤ z ≤ L/2, up to y = y_t (w = W/2, L =
//!   opening length, y_w = √(R² − w²) the height of the opening's long edges). The +x side wall
//!   leans outward by the undercut angle β: it is the side where the flight turns down into the
//!   barrel (clockwise rotation seen from +z). With a vertical wall (β = 0) the wall and the
//!   passing flight land form a nip of angle acos(w/R) (11.5° for W = 0.98 D), below the sum of
//!   the pellet–wall and pellet–screw friction angles (about 30°): pellets there roll into the nip
//!   and are crushed through it, as a rolling-nip (crusher) analysis predicts. Real feed throats
//!   are undercut on that side for the same reason; β = 30° opens the nip to 41.5°;
//! - the hopper, from y_t to y_h, whose +x, −x and +z walls lean outward by the angle α from
//!   vertical (the −z side is the back wall plane z = z_back, a separate wall).
//!
//! The boundary is assembled from pieces: the barrel surface outside the opening, the two side
//! walls (x = ±w) and the downstream end wall (z = L/2, above the barrel) of the throat, and
//! three hopper walls. Where pieces meet at a convex edge (the rim of the opening, where the
//! barrel meets the throat; the throat–hopper junction) a sphere near the edge would otherwise
//! be pushed twice, once by each piece. Each piece therefore reports either a *face* contact (its
//! closest point is inside the piece) or a *boundary* contact tagged with the edge it clamps to;
//! a boundary contact on a shared convex edge is dropped when a piece adjacent to that edge has
//! a face contact, and kept once otherwise. Boundary contacts on edges that are concave corners
//! (between neighbouring throat or hopper walls) or that lie on the barrel are dropped outright:
//! there the neighbouring piece's face or the barrel carries the contact.

use super::{ContactBuf, SurfaceContact, WallGeometry, perpendicular_basis};
use glam::{DVec2, DVec3};

/// Dimensions of the feed housing (m, rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HousingDimensions {
    /// Barrel radius R = D/2.
    pub barrel_radius: f64,
    /// Back wall position (upstream end of barrel, opening and throat).
    pub back: f64,
    /// Downstream end of the barrel.
    pub end: f64,
    /// Opening length L along z (centred on z = 0, so z_back = −L/2 normally).
    pub opening_length: f64,
    /// Opening width W along x (W < 2R).
    pub opening_width: f64,
    /// Height of the throat top above the axis, y_t (> R).
    pub throat_top: f64,
    /// Height of the hopper top above the axis, y_h (≥ y_t).
    pub hopper_top: f64,
    /// Lean of the hopper walls from vertical, α ∈ [0, 60°].
    pub hopper_angle: f64,
    /// Outward lean of the throat's +x side wall from vertical, β ∈ [0, 60°] (undercut).
    pub undercut_angle: f64,
}

/// Why dimensions do not make a housing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HousingError {
    #[error("the opening width {width} m must be positive and below the barrel diameter {diameter} m")]
    Width { width: f64, diameter: f64 },
    #[error("the throat top {top} m must be above the barrel top {radius} m")]
    Throat { top: f64, radius: f64 },
    #[error("the hopper top must be at or above the throat top, and its angle within 0–60°")]
    Hopper,
    #[error("the opening must lie within the barrel: back < L/2 − L < end")]
    Opening,
}

/// What to do with a boundary contact that clamps onto an edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum EdgeRule {
    /// The edge lies on the barrel or is a concave corner: never report.
    Drop,
    /// A convex edge shared by pieces: report unless an adjacent piece has a face contact.
    Shared(usize),
    /// An outer edge (hopper top): report.
    Keep,
}

/// Convex edges shared between pieces.
const RIM_PLUS_X: usize = 0;
const RIM_MINUS_X: usize = 1;
const RIM_ARC: usize = 2;
const TOP_PLUS_X: usize = 3;
const TOP_MINUS_X: usize = 4;
const TOP_PLUS_Z: usize = 5;
/// Pieces adjacent to each shared edge.
const EDGE_PIECES: [[u32; 2]; 6] = [
    [BARREL, SIDE_PLUS],
    [BARREL, SIDE_MINUS],
    [BARREL, END_WALL],
    [SIDE_PLUS, HOPPER_PLUS_X],
    [SIDE_MINUS, HOPPER_MINUS_X],
    [END_WALL, HOPPER_PLUS_Z],
];

/// Feature ids (one per piece).
pub const BARREL: u32 = 0;
pub const SIDE_PLUS: u32 = 1;
pub const SIDE_MINUS: u32 = 2;
pub const END_WALL: u32 = 3;
pub const HOPPER_PLUS_X: u32 = 4;
pub const HOPPER_MINUS_X: u32 = 5;
pub const HOPPER_PLUS_Z: u32 = 6;

/// A planar convex piece with a rule per edge.
#[derive(Clone, Debug, PartialEq)]
struct Piece {
    origin: DVec3,
    /// Unit normal toward the pellets.
    normal: DVec3,
    u: DVec3,
    v: DVec3,
    vertices: Vec<DVec2>,
    corners: Vec<DVec3>,
    /// Rule of edge k (from vertex k to k + 1).
    rules: Vec<EdgeRule>,
}

impl Piece {
    fn new(corners: &[DVec3], toward: DVec3, rules: Vec<EdgeRule>) -> Self {
        let origin = corners[0];
        let mut normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
        if normal.dot(toward) < 0.0 {
            normal = -normal;
        }
        let (u, v) = perpendicular_basis(normal);
        let vertices = corners.iter().map(|c| DVec2::new((*c - origin).dot(u), (*c - origin).dot(v))).collect();
        Self { origin, normal, u, v, vertices, corners: corners.to_vec(), rules }
    }

    /// (signed distance, normal, edge rule if on the boundary); a centre at `reach` or more
    /// from the piece's plane is at least that far from the piece, and reports nothing (an
    /// infinite distance, dropped).
    fn closest(&self, p: DVec3, reach: f64) -> (f64, DVec3, Option<EdgeRule>) {
        let rel = p - self.origin;
        let height = rel.dot(self.normal);
        if height.abs() >= reach {
            return (f64::INFINITY, self.normal, Some(EdgeRule::Drop));
        }
        let q = DVec2::new(rel.dot(self.u), rel.dot(self.v));
        let n = self.vertices.len();
        let orientation = {
            let (a, b, c) = (self.vertices[0], self.vertices[1], self.vertices[2]);
            (b - a).perp_dot(c - a).signum()
        };
        let inside = (0..n).all(|k| {
            let (a, b) = (self.vertices[k], self.vertices[(k + 1) % n]);
            orientation * (b - a).perp_dot(q - a) >= 0.0
        });
        if inside {
            return (height, self.normal, None);
        }
        let mut best = (f64::INFINITY, DVec2::ZERO, 0);
        for k in 0..n {
            let (a, b) = (self.vertices[k], self.vertices[(k + 1) % n]);
            let ab = b - a;
            let t = ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            let c = a + t * ab;
            let d2 = (q - c).length_squared();
            if d2 < best.0 {
                best = (d2, c, k);
            }
        }
        let point = self.origin + best.1.x * self.u + best.1.y * self.v;
        let offset = p - point;
        let distance = offset.length();
        let normal = if distance > 0.0 { offset / distance } else { self.normal };
        (distance, normal, Some(self.rules[best.2]))
    }
}

/// The feed housing geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct Housing {
    dims: HousingDimensions,
    /// Half width w.
    half_width: f64,
    /// Height of the rim lines, y_w = √(R² − w²).
    rim_height: f64,
    /// Angle of the rim lines from +x, θ_w = atan2(y_w, w).
    rim_angle: f64,
    /// Outward spread of the hopper walls per metre of height, tan(hopper angle).
    hopper_slope: f64,
    /// Outward lean of the throat's +x side wall per metre of height, tan(undercut angle).
    undercut_slope: f64,
    pieces: Vec<(u32, Piece)>,
}

impl Housing {
    /// Validates the dimensions and builds the pieces.
    pub fn new(dims: HousingDimensions) -> Result<Self, HousingError> {
        let d = dims;
        let r = d.barrel_radius;
        if !(d.opening_width > 0.0 && d.opening_width < 2.0 * r) {
            return Err(HousingError::Width { width: d.opening_width, diameter: 2.0 * r });
        }
        if !(d.throat_top > r) {
            return Err(HousingError::Throat { top: d.throat_top, radius: r });
        }
        let sixty = 60f64.to_radians();
        if !(d.hopper_top >= d.throat_top
            && (0.0..=sixty).contains(&d.hopper_angle)
            && (0.0..=sixty).contains(&d.undercut_angle))
        {
            return Err(HousingError::Hopper);
        }
        let half_l = 0.5 * d.opening_length;
        if !(d.back <= -half_l + 1e-12 && half_l < d.end && d.opening_length > 0.0) {
            return Err(HousingError::Opening);
        }
        let w = 0.5 * d.opening_width;
        let rim_height = (r * r - w * w).sqrt();
        let (zb, zl, yt, yh) = (d.back, half_l, d.throat_top, d.hopper_top);
        let spread = (yh - yt) * d.hopper_angle.tan();
        // x of the +x side wall at the throat top.
        let wt = w + (yt - rim_height) * d.undercut_angle.tan();
        use EdgeRule::*;
        let mut pieces = vec![
            // Side walls: edges bottom (rim), downstream side, top, upstream side.
            (
                SIDE_PLUS,
                Piece::new(
                    &[
                        DVec3::new(w, rim_height, zb),
                        DVec3::new(w, rim_height, zl),
                        DVec3::new(wt, yt, zl),
                        DVec3::new(wt, yt, zb),
                    ],
                    -DVec3::X,
                    vec![Drop, Drop, Shared(TOP_PLUS_X), Drop],
                ),
            ),
            (
                SIDE_MINUS,
                Piece::new(
                    &[
                        DVec3::new(-w, rim_height, zb),
                        DVec3::new(-w, rim_height, zl),
                        DVec3::new(-w, yt, zl),
                        DVec3::new(-w, yt, zb),
                    ],
                    DVec3::X,
                    vec![Drop, Drop, Shared(TOP_MINUS_X), Drop],
                ),
            ),
        ];
        if yh > yt {
            pieces.push((
                HOPPER_PLUS_X,
                Piece::new(
                    &[
                        DVec3::new(wt, yt, zb),
                        DVec3::new(wt, yt, zl),
                        DVec3::new(wt + spread, yh, zl + spread),
                        DVec3::new(wt + spread, yh, zb),
                    ],
                    DVec3::new(-1.0, 0.0, 0.0),
                    vec![Shared(TOP_PLUS_X), Drop, Keep, Drop],
                ),
            ));
            pieces.push((
                HOPPER_MINUS_X,
                Piece::new(
                    &[
                        DVec3::new(-w, yt, zb),
                        DVec3::new(-w, yt, zl),
                        DVec3::new(-w - spread, yh, zl + spread),
                        DVec3::new(-w - spread, yh, zb),
                    ],
                    DVec3::new(1.0, 0.0, 0.0),
                    vec![Shared(TOP_MINUS_X), Drop, Keep, Drop],
                ),
            ));
            pieces.push((
                HOPPER_PLUS_Z,
                Piece::new(
                    &[
                        DVec3::new(-w, yt, zl),
                        DVec3::new(wt, yt, zl),
                        DVec3::new(wt + spread, yh, zl + spread),
                        DVec3::new(-w - spread, yh, zl + spread),
                    ],
                    DVec3::new(0.0, 0.0, -1.0),
                    vec![Shared(TOP_PLUS_Z), Drop, Keep, Drop],
                ),
            ));
        }
        Ok(Self {
            dims,
            half_width: w,
            rim_height,
            rim_angle: rim_height.atan2(w),
            hopper_slope: d.hopper_angle.tan(),
            undercut_slope: d.undercut_angle.tan(),
            pieces,
        })
    }

    /// The dimensions.
    pub fn dimensions(&self) -> &HousingDimensions {
        &self.dims
    }

    /// Corners of the planar pieces (feature id, corners), for meshing.
    pub fn planar_pieces(&self) -> Vec<(u32, Vec<DVec3>)> {
        self.pieces.iter().map(|(f, p)| (*f, p.corners.clone())).collect()
    }

    /// Half width w and rim height y_w = √(R² − w²) of the opening.
    pub fn rim(&self) -> (f64, f64) {
        (self.half_width, self.rim_height)
    }

    /// True when a centre at `p` lies inside the pellet space (barrel, throat, hopper, or above
    /// the hopper within its top outline).
    pub fn contains(&self, p: DVec3) -> bool {
        let d = &self.dims;
        let (w, half_l) = (self.half_width, 0.5 * d.opening_length);
        if p.z < d.back {
            return false;
        }
        let in_barrel = p.x * p.x + p.y * p.y <= d.barrel_radius * d.barrel_radius && p.z <= d.end;
        let in_throat = p.x >= -w && p.x <= self.plus_x_wall(p.y) && p.y >= 0.0 && p.y <= d.throat_top && p.z <= half_l;
        let in_hopper = p.y >= d.throat_top && {
            let spread = (p.y.min(d.hopper_top) - d.throat_top) * self.hopper_slope;
            p.x >= -w - spread && p.x <= self.plus_x_wall(d.throat_top) + spread && p.z <= half_l + spread
        };
        in_barrel || in_throat || in_hopper
    }

    /// x of the throat's +x side wall at height y (m).
    pub fn plus_x_wall(&self, y: f64) -> f64 {
        self.half_width + (y - self.rim_height).max(0.0) * self.undercut_slope
    }

    /// The barrel piece: face contact, or boundary contact on the rim of the opening; a centre
    /// over the opening that lies higher than `reach` above the barrel's top (every rim point
    /// has y ≤ R) is left at once, without the rim's trigonometry.
    fn barrel(&self, p: DVec3, reach: f64) -> (f64, DVec3, Option<EdgeRule>) {
        let d = &self.dims;
        let r = d.barrel_radius;
        let half_l = 0.5 * d.opening_length;
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        let e_r = if rho > 0.0 { DVec3::new(p.x / rho, p.y / rho, 0.0) } else { DVec3::Y };
        let in_hole = p.y > 0.0 && p.x.abs() * r < self.half_width * rho && p.z < half_l;
        if p.z > d.end {
            // Past the open exit: the end rim circle.
            let c = DVec3::new(r * e_r.x, r * e_r.y, d.end);
            let off = p - c;
            let dist = off.length();
            return (dist, if dist > 0.0 { off / dist } else { -e_r }, Some(EdgeRule::Keep));
        }
        if !in_hole {
            return (r - rho, -e_r, None);
        }
        if p.y - r >= reach {
            return (f64::INFINITY, -e_r, Some(EdgeRule::Drop));
        }
        // Closest point on the rim: two straight lines and the downstream arc.
        let (w, yw) = (self.half_width, self.rim_height);
        let z_line = p.z.clamp(d.back, half_l);
        let candidates = [(DVec3::new(w, yw, z_line), RIM_PLUS_X), (DVec3::new(-w, yw, z_line), RIM_MINUS_X), {
            let angle = p.y.atan2(p.x).clamp(self.rim_angle, std::f64::consts::PI - self.rim_angle);
            (DVec3::new(r * angle.cos(), r * angle.sin(), half_l), RIM_ARC)
        }];
        let (point, edge) = candidates
            .into_iter()
            .min_by(|a, b| (p - a.0).length_squared().total_cmp(&(p - b.0).length_squared()))
            .expect("three candidates");
        let off = p - point;
        let dist = off.length();
        (dist, if dist > 0.0 { off / dist } else { -e_r }, Some(EdgeRule::Shared(edge)))
    }

    /// The downstream end wall of the throat: plane z = L/2 above the barrel, |x| ≤ w, y ≤ y_t.
    fn end_wall(&self, p: DVec3, reach: f64) -> (f64, DVec3, Option<EdgeRule>) {
        let d = &self.dims;
        let half_l = 0.5 * d.opening_length;
        let (x, y) = (p.x, p.y);
        let r = d.barrel_radius;
        let height = half_l - p.z;
        // Every point of the wall lies in the plane z = L/2.
        if height.abs() >= reach {
            return (f64::INFINITY, -DVec3::Z, Some(EdgeRule::Drop));
        }
        let inside =
            x >= -self.half_width && x <= self.plus_x_wall(y) && y <= d.throat_top && y > 0.0 && x * x + y * y >= r * r;
        if inside {
            return (height, -DVec3::Z, None);
        }
        if x >= -self.half_width && x <= self.plus_x_wall(d.throat_top) && y > d.throat_top {
            let point = DVec3::new(x, d.throat_top, half_l);
            let off = p - point;
            let dist = off.length();
            return (dist, if dist > 0.0 { off / dist } else { -DVec3::Z }, Some(EdgeRule::Shared(TOP_PLUS_Z)));
        }
        (f64::INFINITY, -DVec3::Z, Some(EdgeRule::Drop))
    }
}

impl WallGeometry for Housing {
    fn contacts(&self, p: DVec3, reach: f64, out: &mut ContactBuf) {
        let d = &self.dims;
        let mut found: [(u32, f64, DVec3, Option<EdgeRule>); 7] =
            [(0, f64::INFINITY, DVec3::ZERO, Some(EdgeRule::Drop)); 7];
        let mut n = 0;
        // A centre more than `reach` behind a piece is not touching it: it is elsewhere in the
        // housing (a hopper pellet above the barrel's outside) or has escaped (removed as lost).
        let mut add = |feature: u32, c: (f64, DVec3, Option<EdgeRule>)| {
            if c.0 < reach && c.0 > -reach && c.2 != Some(EdgeRule::Drop) {
                found[n] = (feature, c.0, c.1, c.2);
                n += 1;
            }
        };
        add(BARREL, self.barrel(p, reach));
        // Throat and hopper pieces only matter near or above the opening.
        let near_opening = p.y > self.rim_height - reach
            && p.z < 0.5 * d.opening_length + reach + (p.y - d.throat_top).max(0.0) * self.hopper_slope;
        if near_opening {
            add(END_WALL, self.end_wall(p, reach));
            for (feature, piece) in &self.pieces {
                add(*feature, piece.closest(p, reach));
            }
        }
        let found = &found[..n];
        let has_face = |f: u32| found.iter().any(|c| c.0 == f && c.3.is_none());
        let mut seen_edges = [false; EDGE_PIECES.len()];
        for c in found {
            if let Some(EdgeRule::Shared(edge)) = c.3 {
                if EDGE_PIECES[edge].iter().any(|&f| has_face(f)) || seen_edges[edge] {
                    continue;
                }
                seen_edges[edge] = true;
            }
            out.push(SurfaceContact { feature: c.0, distance: c.1, normal: c.2 });
        }
    }

    fn sweep_speed(&self, _origin: DVec3, _axis: DVec3, rate: f64) -> Option<f64> {
        (rate == 0.0).then_some(0.0)
    }

    fn kind(&self) -> &'static str {
        "feed housing"
    }

    fn escaped(&self, p: DVec3) -> bool {
        !self.contains(p)
    }

    fn heated(&self, feature: u32) -> bool {
        feature == BARREL
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_housing() -> Housing {
        let d = 0.0508;
        Housing::new(HousingDimensions {
            barrel_radius: 0.5 * d,
            back: -d,
            end: 6.0 * d,
            opening_length: 2.0 * d,
            opening_width: 0.98 * d,
            throat_top: d,
            hopper_top: 1.5 * d,
            hopper_angle: 30f64.to_radians(),
            undercut_angle: 30f64.to_radians(),
        })
        .unwrap()
    }

    /// The cross-section of the pellet space at z = 0 (mid-opening) as a fine polyline: the bore
    /// from the −x rim down around to the +x rim, then up the (undercut) +x throat wall, and
    /// the vertical −x wall.
    fn cross_section(h: &Housing) -> Vec<Vec<DVec2>> {
        let r = h.dimensions().barrel_radius;
        let (w, yw) = h.rim();
        let theta_w = yw.atan2(w);
        let n = 20_000;
        let bore: Vec<DVec2> = (0..=n)
            .map(|k| {
                let t = std::f64::consts::PI - theta_w
                    + (2.0 * std::f64::consts::PI - (std::f64::consts::PI - 2.0 * theta_w)) * k as f64 / n as f64;
                DVec2::new(r * t.cos(), r * t.sin())
            })
            .collect();
        let top = h.dimensions().throat_top;
        let plus = vec![DVec2::new(w, yw), DVec2::new(h.plus_x_wall(top), top)];
        let minus = vec![DVec2::new(-w, yw), DVec2::new(-w, top)];
        vec![bore, plus, minus]
    }

    fn distance_to_polylines(p: DVec2, lines: &[Vec<DVec2>]) -> f64 {
        let mut best = f64::INFINITY;
        for line in lines {
            for s in line.windows(2) {
                let (a, b) = (s[0], s[1]);
                let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                best = best.min((p - (a + t * (b - a))).length());
            }
        }
        best
    }

    /// Around both rims of the feed opening (where the bore meets the throat walls at a convex
    /// edge), a sphere gets exactly one contact, at the true distance to the boundary: it
    /// neither snags on a second, spurious contact nor is pushed twice. Checked against a
    /// brute-force distance to a fine polyline of the cross-section.
    #[test]
    fn rim_contact_is_single_and_exact() {
        let h = paper_housing();
        let (w, yw) = h.rim();
        let reach = 1.5e-3;
        let boundary = cross_section(&h);
        let mut checked = 0;
        for side in [1.0, -1.0] {
            for i in 0..60 {
                for j in 0..60 {
                    let p = DVec2::new(side * (w - 3e-3 + 4e-3 * i as f64 / 59.0), yw - 3e-3 + 6e-3 * j as f64 / 59.0);
                    let p3 = DVec3::new(p.x, p.y, 0.0);
                    if !h.contains(p3) {
                        continue;
                    }
                    let truth = distance_to_polylines(p, &boundary);
                    if truth >= reach - 1e-6 {
                        continue;
                    }
                    let mut buf = ContactBuf::default();
                    h.contacts(p3, reach, &mut buf);
                    assert_eq!(buf.len(), 1, "at {p:?}: {:?}", buf.iter().collect::<Vec<_>>());
                    let c = buf.iter().next().unwrap();
                    assert!((c.distance - truth).abs() < 2e-7, "at {p:?}: {} vs {truth}", c.distance);
                    checked += 1;
                }
            }
        }
        assert!(checked > 500, "only {checked} points near the rims");
    }

    /// Over the opening the barrel answers only for its rim; a centre higher than `reach`
    /// above the barrel's top is left without the rim's search. Wherever the rim lies within
    /// reach (the search with no such limit finds it), the limited search reports it at the
    /// same distance, and it leaves out only points the rim is out of reach of: on a grid over
    /// the downstream arc's crown, where the rim comes highest.
    #[test]
    fn the_rim_is_left_only_where_it_is_out_of_reach() {
        let h = paper_housing();
        let (r, half_l) = (h.dimensions().barrel_radius, 0.5 * h.dimensions().opening_length);
        let reach = 2.5e-3;
        let (mut within, mut left) = (0, 0);
        for i in 0..41 {
            for j in 0..41 {
                for k in 0..21 {
                    let p = DVec3::new(
                        -6e-3 + 12e-3 * i as f64 / 40.0,
                        r - 2e-3 + 8e-3 * j as f64 / 40.0,
                        half_l - 6e-3 + 5.9e-3 * k as f64 / 20.0,
                    );
                    let (limited, _, _) = h.barrel(p, reach);
                    let (full, _, _) = h.barrel(p, f64::INFINITY);
                    if full < reach {
                        assert_eq!(limited, full, "at {p:?}");
                        within += 1;
                    } else {
                        assert!(limited >= reach, "at {p:?}: {limited} against {full}");
                    }
                    left += usize::from(limited == f64::INFINITY);
                }
            }
        }
        assert!(within > 1000 && left > 1000, "{within} points within reach, {left} left out");
    }

    /// Points in the barrel, the throat and the hopper are inside; points behind the back wall,
    /// outside the barrel below the opening and beside the throat are not.
    #[test]
    fn containment() {
        let h = paper_housing();
        let d = 0.0508;
        for p in [[0.0, 0.0, 0.1], [0.0, 0.03, 0.0], [0.02, 0.06, 0.04]] {
            assert!(h.contains(DVec3::from_array(p)), "{p:?} should be inside");
        }
        for p in [[0.0, 0.0, -d - 1e-4], [0.0, -0.026, 0.0], [0.0, 0.03, 0.06], [-0.026, 0.03, 0.0]] {
            assert!(!h.contains(DVec3::from_array(p)), "{p:?} should be outside");
        }
    }
}
