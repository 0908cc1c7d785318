//! Triangulation of wall geometries, in each geometry's body frame (no I/O).
//!
//! Meshes serve drawing (ParaView geometry), export to mesh-based codes, and brute-force checks
//! of the analytic contact code. Every triangle is wound so that its right-hand normal
//! (b − a) × (c − a) points to the side the particles live on; degenerate (zero-area) triangles
//! are never emitted.
//!
//! A [`Resolution`] bounds the angular step (rad) along every curved direction and the length of
//! every triangle edge (m). Curved surfaces are meshed on a (angle × second parameter) grid whose
//! cells are split along their shorter diagonal; cell sides are kept below `max_edge/√2`, so no
//! edge, diagonals included, exceeds `max_edge`. On a cylinder of radius r the chord error
//! (sagitta) is r·Δθ²/8; on a helicoid, whose angular lines are helices with no curvature along
//! the surface normal, it is about C·Δr·Δθ/(4·√(r² + C²)).
//!
//! A screw's surfaces share one angular grid anchored at θ = 0, so root, flanks and lands meet
//! vertex to vertex (to round-off) along their common helical seams, except where a trim adds a
//! vertex. Polygons are clipped into triangles without new vertices: `max_edge` does not apply.

use super::{Housing, Plane, Polygon, Revolution, Screw, perpendicular_basis};
use glam::{DVec2, DVec3};
use std::f64::consts::{SQRT_2, TAU};

/// One triangle (three vertices, wound counter-clockwise seen from the particle side).
pub type Triangle = [DVec3; 3];

/// How fine a triangulation is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// Largest angular step along curved directions (rad).
    pub max_angle: f64,
    /// Largest triangle edge length (m).
    pub max_edge: f64,
}

impl Resolution {
    /// A resolution with angular step at most `max_angle` (rad) and edges at most `max_edge` (m).
    ///
    /// # Panics
    /// When either bound is not positive and finite.
    pub fn new(max_angle: f64, max_edge: f64) -> Self {
        assert!(max_angle > 0.0 && max_angle.is_finite(), "max_angle must be positive and finite, got {max_angle}");
        assert!(max_edge > 0.0 && max_edge.is_finite(), "max_edge must be positive and finite, got {max_edge}");
        Self { max_angle, max_edge }
    }

    /// Largest side of a grid cell, so that the shorter diagonal stays below `max_edge`.
    fn cell_side(&self) -> f64 {
        self.max_edge / SQRT_2
    }

    /// Angular step for grid lines of length √(r² + slope²) per radian (a helix of radius r and
    /// axial slope `slope` m/rad; slope 0 for a circle).
    fn angle_step(&self, r: f64, slope: f64) -> f64 {
        let per_radian = (r * r + slope * slope).sqrt();
        if per_radian > 0.0 { self.max_angle.min(self.cell_side() / per_radian) } else { self.max_angle }
    }

    /// Number of segments of at most `step` in a span.
    fn segments(span: f64, step: f64) -> usize {
        ((span / step).ceil() as usize).max(1)
    }
}

/// Appends triangle (a, b, c), wound so that its normal agrees with `want`; skips it when its
/// area is negligible against its size.
fn push_oriented(out: &mut Vec<Triangle>, a: DVec3, b: DVec3, c: DVec3, want: DVec3) {
    let n = (b - a).cross(c - a);
    let scale = (b - a).length_squared().max((c - a).length_squared()).max((c - b).length_squared());
    if n.length() <= 1e-9 * scale {
        return;
    }
    if n.dot(want) >= 0.0 { out.push([a, b, c]) } else { out.push([a, c, b]) }
}

/// Triangulates a structured grid of vertices (`columns` × `rows`, column-major: vertex (i, j)
/// at `grid[i * rows + j]`), splitting each cell along its shorter diagonal and orienting each
/// triangle by `want(centroid)`.
fn push_grid(out: &mut Vec<Triangle>, grid: &[DVec3], rows: usize, want: impl Fn(DVec3) -> DVec3) {
    let columns = grid.len() / rows;
    let at = |i: usize, j: usize| grid[i * rows + j];
    let mut tri = |a: DVec3, b: DVec3, c: DVec3| push_oriented(out, a, b, c, want((a + b + c) / 3.0));
    for i in 0..columns.saturating_sub(1) {
        for j in 0..rows - 1 {
            let (p00, p10, p01, p11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
            if p00.distance_squared(p11) <= p10.distance_squared(p01) {
                tri(p00, p10, p11);
                tri(p00, p11, p01);
            } else {
                tri(p00, p10, p01);
                tri(p10, p11, p01);
            }
        }
    }
}

/// Parts of the parameter interval [a, b] (unwrapped angle) whose angle, read modulo 2π, lies
/// in `window` (an angle interval, any real bounds); all of [a, b] without a window.
fn angle_intervals(a: f64, b: f64, window: Option<[f64; 2]>) -> Vec<[f64; 2]> {
    if a >= b {
        return Vec::new();
    }
    let Some([w0, w1]) = window else { return vec![[a, b]] };
    if w1 - w0 >= TAU {
        return vec![[a, b]];
    }
    let first = ((a - w1) / TAU).floor() as i64;
    let last = ((b - w0) / TAU).ceil() as i64;
    (first..=last)
        .filter_map(|m| {
            let shift = TAU * m as f64;
            let (lo, hi) = (a.max(w0 + shift), b.min(w1 + shift));
            (lo < hi).then_some([lo, hi])
        })
        .collect()
}

/// Angular grid over [a, b]: its ends, the multiples of `step` inside it (anchored at angle 0,
/// so that surfaces meshed with the same step share their vertices along common seams) and the
/// `breaks` inside it; points closer than 10⁻⁶·step to a kept one are merged into it.
fn angle_grid(a: f64, b: f64, step: f64, breaks: &[f64]) -> Vec<f64> {
    let first = (a / step).floor() as i64 + 1;
    let last = (b / step).ceil() as i64 - 1;
    let mut grid: Vec<f64> = vec![a, b];
    grid.extend((first..=last).map(|k| k as f64 * step).filter(|&t| t > a && t < b));
    grid.extend(breaks.iter().copied().filter(|&t| t > a && t < b));
    grid.sort_by(f64::total_cmp);
    let tiny = 1e-6 * step;
    let mut kept: Vec<f64> = Vec::with_capacity(grid.len());
    for t in grid {
        match kept.last() {
            Some(&last) if t - last <= tiny => {
                if t == b && kept.len() > 1 {
                    *kept.last_mut().expect("non-empty") = b;
                }
            }
            _ => kept.push(t),
        }
    }
    kept
}

/// The part of a screw's body frame to mesh: an angle interval (read modulo 2π) and an axial
/// interval, both intersected with the screw itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScrewWindow {
    /// Angle interval (rad; any real bounds, an interval of 2π or more is the full turn);
    /// `None` for all angles.
    pub angle: Option<[f64; 2]>,
    /// Axial interval (m); `None` for the screw's whole range [start, end].
    pub axial: Option<[f64; 2]>,
}

/// The whole screw: root cylinder between the flights, both flanks (helicoids from root to
/// flight radius) and the land of every flight start, trimmed at the axial range [start, end],
/// and the end face at z = end (the root disk and each flight's sector, as the contact code
/// has it). The start is left open: in every machine the back wall covers it.
pub fn screw(screw: &Screw, resolution: &Resolution) -> Vec<Triangle> {
    screw_patch(screw, resolution, ScrewWindow { angle: None, axial: None })
}

/// The screw's surfaces inside a window (see [`screw`]); use a small window for a fine local
/// patch around a point.
pub fn screw_patch(screw: &Screw, resolution: &Resolution, window: ScrewWindow) -> Vec<Triangle> {
    let d = screw.dimensions();
    let c = screw.helix_constant();
    let [za, zb] = match window.axial {
        Some([a, b]) => [a.max(d.start), b.min(d.end)],
        None => [d.start, d.end],
    };
    let mut out = Vec::new();
    if za >= zb {
        return out;
    }
    let pitch = d.lead / d.starts as f64;
    let half = 0.5 * d.axial_flight_width;
    // One angular step for every surface (the finest, at the flight radius), so that seams share vertices.
    let step = resolution.angle_step(d.flight_radius, c);
    let context = StripContext { c, za, zb, window: window.angle, step, cell_side: resolution.cell_side() };
    for k in 0..d.starts {
        let centre = d.phase_offset + k as f64 * pitch;
        // Channel downstream of flight k: root between its advancing face and the next flight.
        context.cylinder_strip(&mut out, d.root_radius, centre, [half, pitch - half]);
        context.cylinder_strip(&mut out, d.flight_radius, centre, [-half, half]);
        context.flank(&mut out, d.root_radius, d.flight_radius, centre + half, 1.0);
        context.flank(&mut out, d.root_radius, d.flight_radius, centre - half, -1.0);
    }
    if zb >= d.end {
        end_face(&mut out, screw, &context);
    }
    out
}

/// The screw's end face in the plane z = end, normal +z: the root disk r ≤ R_s and, for each
/// flight k (centre helix z = C·θ + z₀ + k·L/p), the annular sector R_s ≤ r ≤ R_f over the
/// angles θ ∈ [(end − z_k − b/2)/C, (end − z_k + b/2)/C] where the flight cuts the plane.
fn end_face(out: &mut Vec<Triangle>, screw: &Screw, context: &StripContext) {
    let d = screw.dimensions();
    let (c, half, pitch) = (context.c, 0.5 * d.axial_flight_width, d.lead / d.starts as f64);
    let mut polar = |r_in: f64, r_out: f64, a: f64, b: f64| {
        let rows = Resolution::segments(r_out - r_in, context.cell_side) + 1;
        for [lo, hi] in angle_intervals(a, b, context.window) {
            let mut grid = Vec::new();
            for theta in angle_grid(lo, hi, context.step, &[]) {
                let (s, co) = theta.sin_cos();
                grid.extend((0..rows).map(|j| {
                    let r = r_in + (r_out - r_in) * j as f64 / (rows - 1) as f64;
                    DVec3::new(r * co, r * s, d.end)
                }));
            }
            // The disk's centre column is one point: its degenerate triangles are dropped.
            push_grid(out, &grid, rows, |_| DVec3::Z);
        }
    };
    polar(0.0, d.root_radius, 0.0, TAU);
    for k in 0..d.starts {
        let centre = d.end - d.phase_offset - k as f64 * pitch;
        polar(d.root_radius, d.flight_radius, (centre - half) / c, (centre + half) / c);
    }
}

/// What every helical surface of one screw mesh shares.
struct StripContext {
    c: f64,
    za: f64,
    zb: f64,
    window: Option<[f64; 2]>,
    /// Angular step (rad).
    step: f64,
    /// Largest cell side (m).
    cell_side: f64,
}

impl StripContext {
    /// The strip of the cylinder of radius `r` with z = C·θ + `offset` + t, t ∈ `t_range`,
    /// trimmed to za ≤ z ≤ zb; normal outward (+e_r).
    fn cylinder_strip(&self, out: &mut Vec<Triangle>, r: f64, offset: f64, t_range: [f64; 2]) {
        let (c, za, zb) = (self.c, self.za, self.zb);
        let [t0, t1] = t_range;
        // Where the strip meets [za, zb], and the angles where a trim line takes over an edge.
        let (a, b) = ((za - offset - t1) / c, (zb - offset - t0) / c);
        let breaks = [(za - offset - t0) / c, (zb - offset - t1) / c];
        let rows = Resolution::segments((t1 - t0).min(zb - za), self.cell_side) + 1;
        for [lo, hi] in angle_intervals(a, b, self.window) {
            let mut grid = Vec::new();
            for theta in angle_grid(lo, hi, self.step, &breaks) {
                let base = c * theta + offset;
                let (t_lo, t_hi) = (t0.max(za - base), t1.min(zb - base));
                let t_hi = t_hi.max(t_lo);
                let (s, co) = theta.sin_cos();
                grid.extend((0..rows).map(|j| {
                    let t = t_lo + (t_hi - t_lo) * j as f64 / (rows - 1) as f64;
                    DVec3::new(r * co, r * s, base + t)
                }));
            }
            push_grid(out, &grid, rows, |m| DVec3::new(m.x, m.y, 0.0));
        }
    }

    /// The helicoid z = C·θ + `offset` for `r_in` ≤ r ≤ `r_out`, trimmed to za ≤ z ≤ zb, with
    /// normal ∝ side·(C sin θ, −C cos θ, r) (side +1: toward +z).
    fn flank(&self, out: &mut Vec<Triangle>, r_in: f64, r_out: f64, offset: f64, side: f64) {
        let c = self.c;
        let (a, b) = ((self.za - offset) / c, (self.zb - offset) / c);
        let rows = Resolution::segments(r_out - r_in, self.cell_side) + 1;
        for [lo, hi] in angle_intervals(a, b, self.window) {
            let mut grid = Vec::new();
            for theta in angle_grid(lo, hi, self.step, &[]) {
                let (s, co) = theta.sin_cos();
                let z = c * theta + offset;
                grid.extend((0..rows).map(|j| {
                    let r = r_in + (r_out - r_in) * j as f64 / (rows - 1) as f64;
                    DVec3::new(r * co, r * s, z)
                }));
            }
            push_grid(out, &grid, rows, |m| {
                let r = m.truncate().length();
                side * DVec3::new(c * m.y / r, -c * m.x / r, r)
            });
        }
    }
}

/// A surface of revolution (cylinder, cone or frustum) over the full turn, closed around the
/// axis (the seam reuses the same vertices); normals toward the particles' side.
pub fn revolution(surface: &Revolution, resolution: &Resolution) -> Vec<Triangle> {
    let (centre, axis) = surface.axis();
    let (m0, m1) = surface.meridian();
    let mn = surface.meridian_normal();
    let (u, v) = perpendicular_basis(axis);
    let step = resolution.angle_step(m0.y.max(m1.y), 0.0);
    let columns = Resolution::segments(TAU, step);
    let rows = Resolution::segments((m1 - m0).length(), resolution.cell_side()) + 1;
    let mut grid = Vec::with_capacity((columns + 1) * rows);
    for i in 0..=columns {
        let theta = TAU * (i % columns) as f64 / columns as f64;
        let e_r = theta.cos() * u + theta.sin() * v;
        grid.extend((0..rows).map(|j| {
            let m = m0.lerp(m1, j as f64 / (rows - 1) as f64);
            centre + m.x * axis + m.y * e_r
        }));
    }
    let mut out = Vec::new();
    push_grid(&mut out, &grid, rows, |p| {
        let rel = p - centre;
        let radial = rel - rel.dot(axis) * axis;
        mn.x * axis + mn.y * radial.normalize_or_zero()
    });
    out
}

/// A polygon by ear clipping: any simple (not self-intersecting) polygon, convex or not; no
/// vertices are added. Triangles follow the polygon's normal (right-hand rule on its vertex
/// order); the polygon is two-sided, so that is the particle side of its front face.
pub fn polygon(polygon: &Polygon) -> Vec<Triangle> {
    let normal = polygon.normal();
    let vertices = polygon.vertices();
    let (u, v) = perpendicular_basis(normal);
    let flat: Vec<DVec2> = vertices.iter().map(|p| DVec2::new(p.dot(u), p.dot(v))).collect();
    // (u, v, normal) is right-handed, so the vertex order is counter-clockwise in (u, v).
    let cross = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
    let scale = flat.iter().map(|p| (*p - flat[0]).length_squared()).fold(0.0, f64::max);
    let flat_tolerance = 1e-12 * scale;
    let mut left: Vec<usize> = (0..flat.len()).collect();
    let mut out = Vec::new();
    while left.len() > 3 {
        let n = left.len();
        let ear = (0..n).find(|&k| {
            let (a, b, c) = (flat[left[(k + n - 1) % n]], flat[left[k]], flat[left[(k + 1) % n]]);
            cross(a, b, c) > flat_tolerance
                && left.iter().all(|&q| {
                    let p = flat[q];
                    p == a
                        || p == b
                        || p == c
                        || !(cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0)
                })
        });
        match ear {
            Some(k) => {
                let (a, b, c) = (left[(k + n - 1) % n], left[k], left[(k + 1) % n]);
                push_oriented(&mut out, vertices[a], vertices[b], vertices[c], normal);
                left.remove(k);
            }
            None => {
                // No strictly convex ear: drop a collinear vertex if there is one, else
                // (round-off on a degenerate outline) fan what is left.
                let flat_vertex = (0..n).find(|&k| {
                    cross(flat[left[(k + n - 1) % n]], flat[left[k]], flat[left[(k + 1) % n]]).abs() <= flat_tolerance
                });
                match flat_vertex {
                    Some(k) => {
                        left.remove(k);
                    }
                    None => {
                        for k in 1..n - 1 {
                            push_oriented(
                                &mut out,
                                vertices[left[0]],
                                vertices[left[k]],
                                vertices[left[k + 1]],
                                normal,
                            );
                        }
                        return out;
                    }
                }
            }
        }
    }
    if left.len() == 3 {
        push_oriented(&mut out, vertices[left[0]], vertices[left[1]], vertices[left[2]], normal);
    }
    out
}

/// A square patch of an infinite plane: side 2·`half_size`, centred on the plane's point, edges
/// along [`perpendicular_basis`] of its normal; normals along the plane's normal.
pub fn plane(plane: &Plane, half_size: f64, resolution: &Resolution) -> Vec<Triangle> {
    let (u, v) = perpendicular_basis(plane.normal);
    let n = Resolution::segments(2.0 * half_size, resolution.cell_side());
    let rows = n + 1;
    let coordinate = |k: usize| half_size * (2.0 * k as f64 / n as f64 - 1.0);
    let grid: Vec<DVec3> =
        (0..rows).flat_map(|i| (0..rows).map(move |j| plane.point + coordinate(i) * u + coordinate(j) * v)).collect();
    let mut out = Vec::new();
    push_grid(&mut out, &grid, rows, |_| plane.normal);
    out
}

/// Total area of a triangle list (m²).
pub fn area(triangles: &[Triangle]) -> f64 {
    triangles.iter().map(|[a, b, c]| 0.5 * (*b - *a).cross(*c - *a).length()).sum()
}

/// Breakpoints from `a` to `b` (inclusive) with steps of at most `step`.
fn breakpoints(a: f64, b: f64, step: f64) -> Vec<f64> {
    let n = Resolution::segments(b - a, step);
    (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
}

/// The feed housing: the barrel bore with the feed opening cut out (grid lines follow the
/// opening's edges exactly), the throat's side and end walls and the hopper walls; normals
/// toward the pellets.
pub fn housing(h: &Housing, resolution: &Resolution) -> Vec<Triangle> {
    let d = h.dimensions();
    let (w, yw) = h.rim();
    let r = d.barrel_radius;
    let half_l = 0.5 * d.opening_length;
    let theta_w = yw.atan2(w);
    let step = resolution.angle_step(r, 0.0);
    let mut thetas = breakpoints(theta_w, std::f64::consts::PI - theta_w, step);
    thetas.pop();
    thetas.extend(breakpoints(std::f64::consts::PI - theta_w, theta_w + TAU, step));
    let mut zs = breakpoints(d.back, half_l, resolution.cell_side());
    zs.pop();
    zs.extend(breakpoints(half_l, d.end, resolution.cell_side()));
    let at = |theta: f64, z: f64| DVec3::new(r * theta.cos(), r * theta.sin(), z);
    let mut out = Vec::new();
    for i in 0..thetas.len() - 1 {
        let (t0, t1) = (thetas[i], thetas[i + 1]);
        let tc = 0.5 * (t0 + t1);
        for j in 0..zs.len() - 1 {
            let (z0, z1) = (zs[j], zs[j + 1]);
            if tc > theta_w && tc < std::f64::consts::PI - theta_w && 0.5 * (z0 + z1) < half_l {
                continue; // the feed opening
            }
            let inward = -DVec3::new(tc.cos(), tc.sin(), 0.0);
            push_oriented(&mut out, at(t0, z0), at(t1, z0), at(t1, z1), inward);
            push_oriented(&mut out, at(t0, z0), at(t1, z1), at(t0, z1), inward);
        }
    }
    for (_, corners) in h.planar_pieces() {
        if let Ok(p) = Polygon::new(&corners) {
            out.extend(polygon(&p));
        }
    }
    // Downstream end wall of the throat: from the arc over the opening up to the throat top.
    let arc = breakpoints(theta_w, std::f64::consts::PI - theta_w, step);
    let mut outline: Vec<DVec3> = arc.iter().map(|&t| at(t, half_l)).collect();
    outline.push(DVec3::new(-w, d.throat_top, half_l));
    outline.push(DVec3::new(h.plus_x_wall(d.throat_top), d.throat_top, half_l));
    if let Ok(p) = Polygon::new(&outline) {
        out.extend(polygon(&p));
    }
    out
}
