//! The analytic screw wall (`walls::screw`) against brute force, and the wall triangulations
//! (`walls::mesh`).
//!
//! The paper's screw (Moysey & Thompson 2005, Table 1): barrel radius R_b = 25.4 mm, channel
//! depth H = 10.16 mm (root radius 15.24 mm), lead 50.8 mm, flight width e = 5.08 mm normal to
//! the flank at the barrel, so axial width b = e / cos φ_b with tan φ_b = L/(π D); flight radius
//! R_b (clearance 0). Pellet radius R_p = 1.5 mm. SPEC §1 asks for distances exact to well under
//! 1 % of R_p; these tests hold them to 10⁻³·R_p and normals to 0.5°.

use crate::common::{RADIUS, SplitMix64};
use screwdem::DVec3;
use screwdem::walls::mesh::{self, Resolution, ScrewWindow, Triangle};
use screwdem::walls::screw::{ADVANCING, END, RETREATING, ROOT};
use screwdem::walls::{
    ContactBuf, Plane, Polygon, Revolution, Screw, ScrewDimensions, Side, SurfaceContact, WallGeometry,
};
use std::f64::consts::{PI, TAU};

/// Barrel radius R_b (m).
const BARREL_RADIUS: f64 = 25.4e-3;
/// Channel depth H (m).
const DEPTH: f64 = 10.16e-3;
/// Lead L_s (m).
const LEAD: f64 = 50.8e-3;
/// Flight width e, normal to the flank at the barrel (m).
const FLIGHT_WIDTH: f64 = 5.08e-3;

/// Distance tolerance: 10⁻³·R_p (m).
const DISTANCE_TOLERANCE: f64 = 1e-3 * RADIUS;
/// Normal tolerance (degrees).
const ANGLE_TOLERANCE_DEG: f64 = 0.5;

/// The paper's screw with `starts` flight starts and flight 0's centre helix at z₀ =
/// `phase_offset` for θ = 0, over z ∈ [−L, 4L].
fn paper_screw(starts: u32, phase_offset: f64) -> Screw {
    let tan_phi_b = LEAD / (PI * 2.0 * BARREL_RADIUS);
    let cos_phi_b = 1.0 / (1.0 + tan_phi_b * tan_phi_b).sqrt();
    Screw::new(ScrewDimensions {
        root_radius: BARREL_RADIUS - DEPTH,
        flight_radius: BARREL_RADIUS,
        lead: LEAD,
        axial_flight_width: FLIGHT_WIDTH / cos_phi_b,
        starts,
        phase_offset,
        start: -LEAD,
        end: 4.0 * LEAD,
    })
    .expect("valid screw")
}

/// The screw's shape numbers used to place test points.
struct Shape {
    c: f64,
    root: f64,
    tip: f64,
    half: f64,
    pitch: f64,
    offset: f64,
    starts: u32,
}

impl Shape {
    fn of(screw: &Screw) -> Self {
        let d = screw.dimensions();
        Self {
            c: screw.helix_constant(),
            root: d.root_radius,
            tip: d.flight_radius,
            half: 0.5 * d.axial_flight_width,
            pitch: d.lead / d.starts as f64,
            offset: d.phase_offset,
            starts: d.starts,
        }
    }

    /// Axial position of flight `k`'s centre helix at unwrapped angle θ.
    fn centre(&self, k: u32, theta: f64) -> f64 {
        self.c * theta + self.offset + k as f64 * self.pitch
    }

    /// Point of flight `k`'s flank (`side` +1: advancing, −1: retreating) at angle θ and radius
    /// r, and the flank's unit normal toward the channel there.
    fn flank(&self, k: u32, side: f64, theta: f64, r: f64) -> (DVec3, DVec3) {
        let (s, co) = theta.sin_cos();
        let q = DVec3::new(r * co, r * s, self.centre(k, theta) + side * self.half);
        let n = side * DVec3::new(self.c * s, -self.c * co, r) / (r * r + self.c * self.c).sqrt();
        (q, n)
    }
}

/// Where a test point was placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Class {
    /// 0.2–1.5 R_p off the advancing flank, on the channel side, anywhere from root to tip.
    Advancing,
    /// The same off the retreating flank.
    Retreating,
    /// 0.2–1.5 R_p radially above the land (as in the feed opening).
    Land,
    /// 0.2–1.5 R_p beyond the advancing helical edge, in the wedge between land and flank normals.
    AdvancingEdge,
    /// The same beyond the retreating edge.
    RetreatingEdge,
    /// 0.2–1.5 R_p above the root, anywhere across the channel (corners included).
    Root,
    /// Inside the flight by 0.05–0.5 R_p, behind either flank, at least 1 mm from root and land.
    Penetrating,
}

const CLASSES: [Class; 7] = [
    Class::Advancing,
    Class::Retreating,
    Class::Land,
    Class::AdvancingEdge,
    Class::RetreatingEdge,
    Class::Root,
    Class::Penetrating,
];

/// A random point of `class`, and its expected sign of distance (−1 inside the flight).
fn sample(shape: &Shape, class: Class, rng: &mut SplitMix64) -> (DVec3, f64) {
    let k = (rng.next_u64() % shape.starts as u64) as u32;
    // Unwrapped angle over three turns: z stays well inside the screw's range [−L, 4L].
    let theta = rng.range(0.0, 3.0 * TAU);
    let e_r = DVec3::new(theta.cos(), theta.sin(), 0.0);
    let gap = rng.range(0.2 * RADIUS, 1.5 * RADIUS);
    let flank_side = |class| if class == Class::Advancing || class == Class::AdvancingEdge { 1.0 } else { -1.0 };
    match class {
        Class::Advancing | Class::Retreating => {
            let (q, n) = shape.flank(k, flank_side(class), theta, rng.range(shape.root, shape.tip));
            (q + gap * n, 1.0)
        }
        Class::Land => {
            let z = shape.centre(k, theta) + rng.range(-shape.half, shape.half);
            ((shape.tip + gap) * e_r + DVec3::new(0.0, 0.0, z), 1.0)
        }
        Class::AdvancingEdge | Class::RetreatingEdge => {
            let (q, n) = shape.flank(k, flank_side(class), theta, shape.tip);
            let alpha = rng.range(0.0, 0.5 * PI);
            (q + gap * (alpha.cos() * e_r + alpha.sin() * n), 1.0)
        }
        Class::Root => {
            let z = shape.centre(k, theta) + rng.range(shape.half, shape.pitch - shape.half);
            ((shape.root + gap) * e_r + DVec3::new(0.0, 0.0, z), 1.0)
        }
        Class::Penetrating => {
            let side = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            let r = rng.range(shape.root + 1e-3, shape.tip - 1e-3);
            let (q, n) = shape.flank(k, side, theta, r);
            (q - rng.range(0.05 * RADIUS, 0.5 * RADIUS) * n, -1.0)
        }
    }
}

/// Closest point of triangle `t` to `p` (Ericson, Real-Time Collision Detection, §5.1.5):
/// exact, by Voronoi regions of the vertices, edges and face.
fn closest_on_triangle(p: DVec3, t: &Triangle) -> DVec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + d1 / (d1 - d3) * ab;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + d2 / (d2 - d6) * ac;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    }
    let denom = 1.0 / (va + vb + vc);
    a + vb * denom * ab + vc * denom * ac
}

/// Closest point of a triangle list to `p`.
fn closest_on_mesh(p: DVec3, triangles: &[Triangle]) -> DVec3 {
    triangles
        .iter()
        .map(|t| closest_on_triangle(p, t))
        .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
        .expect("non-empty mesh")
}

/// The fine local triangulation around `p`: the screw's surfaces within ±0.17 rad of its angle
/// and ±2.6 mm of its z, which holds every surface point within 2.5 mm of p (test points are at
/// most 1.5 R_p = 2.25 mm from the surface, at radii ≥ R_s = 15.24 mm: asin(2.5/15.24) < 0.17).
/// Angular step 10⁻³ rad, cells ≤ 0.1 mm/√2: cylinder sagitta R_b·Δθ²/8 ≈ 3 nm, helicoid
/// twist error C·Δr·Δθ/(4√(r² + C²)) ≈ 10 nm; facet normals follow the surface's to about
/// Δθ/2 = 0.03° around the axis and, across the helicoid's rulings, whose normal turns at
/// C/(r² + C²) ≈ 28 rad/m, to ≈ 0.06°: all well below the tolerances (1.5 µm, 0.5°).
fn local_mesh(screw: &Screw, p: DVec3) -> Vec<Triangle> {
    let psi = p.y.atan2(p.x);
    let window = ScrewWindow { angle: Some([psi - 0.17, psi + 0.17]), axial: Some([p.z - 2.6e-3, p.z + 2.6e-3]) };
    mesh::screw_patch(screw, &Resolution::new(1e-3, 0.1e-3), window)
}

/// The analytic contact with the least signed distance, over all features within `reach`.
fn nearest_contact(screw: &Screw, p: DVec3, reach: f64) -> Option<SurfaceContact> {
    let mut buf = ContactBuf::default();
    screw.contacts(p, reach, &mut buf);
    buf.iter().copied().min_by(|a, b| a.distance.total_cmp(&b.distance))
}

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Compares, for `per_class` random points of every class, the analytic least signed distance
/// and its normal with the brute-force closest point on the fine local triangulation; returns
/// the worst (distance error, normal angle) per class and asserts the tolerances.
fn check_against_brute_force(screw: &Screw, seed: u64, per_class: usize) -> Vec<(Class, f64, f64)> {
    let shape = Shape::of(screw);
    let mut rng = SplitMix64(seed);
    let mut worst = Vec::new();
    for class in CLASSES {
        let (mut max_error, mut max_angle) = (0.0_f64, 0.0_f64);
        for _ in 0..per_class {
            let (p, sign) = sample(&shape, class, &mut rng);
            let analytic = nearest_contact(screw, p, 2.0 * RADIUS)
                .unwrap_or_else(|| panic!("{class:?}: no contact reported at {p:?}"));
            let triangles = local_mesh(screw, p);
            let q = closest_on_mesh(p, &triangles);
            let distance = sign * p.distance(q);
            let normal = sign * (p - q) / p.distance(q);
            let error = (analytic.distance - distance).abs();
            let angle = angle_deg(analytic.normal, normal);
            assert!(
                error < DISTANCE_TOLERANCE && angle < ANGLE_TOLERANCE_DEG,
                "{class:?} at {p:?}: analytic {:.9} m (feature {}), brute force {distance:.9} m; normal off by {angle:.3}°",
                analytic.distance,
                analytic.feature
            );
            // The feature reported must be the one the point was placed by.
            let flank_feature = |side: f64| if side > 0.0 { ADVANCING } else { RETREATING };
            match class {
                Class::Advancing => assert!([ADVANCING, ROOT].contains(&analytic.feature)),
                Class::Retreating => assert!([RETREATING, ROOT].contains(&analytic.feature)),
                Class::Land => assert_ne!(analytic.feature, ROOT),
                Class::AdvancingEdge => assert_eq!(analytic.feature, ADVANCING),
                Class::RetreatingEdge => assert_eq!(analytic.feature, RETREATING),
                Class::Root => {}
                Class::Penetrating => {
                    let side = (p - q).dot(DVec3::Z).signum();
                    assert_eq!(analytic.feature, flank_feature(-side), "penetrating point at {p:?}");
                }
            }
            max_error = max_error.max(error);
            max_angle = max_angle.max(angle);
        }
        worst.push((class, max_error, max_angle));
    }
    for (class, error, angle) in &worst {
        println!(
            "{}-start {class:?}: max |Δd| = {:.2e} R_p ({error:.2e} m), max normal angle {angle:.4}°",
            shape.starts,
            error / RADIUS
        );
    }
    worst
}

/// Single-start paper screw: at 60 random points per class (both flanks, land, both helical
/// edges, root, inside the flight) the analytic least signed distance is within 10⁻³·R_p of the
/// brute-force closest point on a fine triangulation of the same surfaces, and its normal within
/// 0.5°; the feature reported is the one the point was placed by.
#[test]
fn flight_distance_and_normal_match_brute_force_single_start() {
    check_against_brute_force(&paper_screw(1, 0.0), 2005, 60);
}

/// Two-start screw (same lead, flights half a lead apart, z₀ = 3.1 mm): the same comparison.
#[test]
fn flight_distance_and_normal_match_brute_force_two_starts() {
    check_against_brute_force(&paper_screw(2, 3.1e-3), 153, 60);
}

/// `cross_channel` is 0 on the advancing face, 1 on the retreating face of the next flight,
/// ½ mid-channel, and `None` over a flight, for one and two starts, at random angles and radii.
#[test]
fn cross_channel_runs_from_advancing_to_retreating_face() {
    for screw in [paper_screw(1, 0.0), paper_screw(2, 3.1e-3)] {
        let shape = Shape::of(&screw);
        let mut rng = SplitMix64(7);
        for _ in 0..200 {
            let k = (rng.next_u64() % shape.starts as u64) as u32;
            let theta = rng.range(-PI, PI);
            let r = rng.range(shape.root, shape.tip);
            let at = |z: f64| DVec3::new(r * theta.cos(), r * theta.sin(), z);
            let advancing = shape.centre(k, theta) + shape.half;
            let retreating = shape.centre(k, theta) + shape.pitch - shape.half;
            let x_adv = screw.cross_channel(at(advancing)).expect("advancing face is in the channel");
            let x_ret = screw.cross_channel(at(retreating)).expect("retreating face is in the channel");
            let x_mid = screw.cross_channel(at(0.5 * (advancing + retreating))).expect("mid-channel");
            assert!(x_adv.abs() < 1e-9, "advancing face: x* = {x_adv}");
            assert!((x_ret - 1.0).abs() < 1e-9, "retreating face: x* = {x_ret}");
            assert!((x_mid - 0.5).abs() < 1e-9, "mid-channel: x* = {x_mid}");
            assert_eq!(screw.cross_channel(at(shape.centre(k, theta))), None, "over the flight");
        }
    }
}

/// Spinning about its own axis (either direction, any origin on the axis) the screw's surface
/// sweeps at |Ω|·max(L/(2π), R_f): the flight shifts by C·Δθ along z, the root is invariant, and
/// the end face's radial edges cross the end plane at up to the tip speed |Ω|·R_f.
#[test]
fn sweep_speed_about_own_axis_bounds_flights_and_end_face() {
    let screw = paper_screw(1, 0.0);
    let rate = -100.0 * TAU / 60.0;
    let expected = rate.abs() * (LEAD / TAU).max(Shape::of(&screw).tip);
    for (origin, axis) in [(DVec3::ZERO, DVec3::Z), (DVec3::new(0.0, 0.0, 0.1), -DVec3::Z)] {
        let speed = screw.sweep_speed(origin, axis, rate).expect("bounded");
        assert!((speed - expected).abs() < 1e-12 * expected, "sweep speed {speed} m/s, expected {expected} m/s");
    }
}

/// A point on a flank's normal line, h from its foot point q (0.2–1.5 R_p on the channel side,
/// or 0.05–0.5 R_p inside the flight), 2 mm or more from root and tip: the flank contact has
/// distance h and the flank's normal at q to round-off (10⁻¹³ m, 10⁻¹² rad). The closest point
/// comes from a Newton iteration that stops once converged; one step too few leaves the normal
/// off by about 10⁻¹⁰ rad, which this catches and the brute-force tolerances do not.
#[test]
fn flank_contacts_are_exact_to_round_off() {
    for screw in [paper_screw(1, 0.0), paper_screw(2, 3.1e-3)] {
        let shape = Shape::of(&screw);
        let mut rng = SplitMix64(0xF1A4);
        for _ in 0..500 {
            let k = (rng.next_u64() % shape.starts as u64) as u32;
            let side = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            let (feature, h) = (
                if side > 0.0 { ADVANCING } else { RETREATING },
                if rng.uniform() < 0.8 { rng.range(0.2, 1.5) * RADIUS } else { -rng.range(0.05, 0.5) * RADIUS },
            );
            let (theta, r) = (rng.range(0.0, 3.0 * TAU), rng.range(shape.root + 2e-3, shape.tip - 2e-3));
            let (q, n) = shape.flank(k, side, theta, r);
            let p = q + h * n;
            let mut buf = ContactBuf::default();
            screw.contacts(p, 2.0 * RADIUS, &mut buf);
            let c = buf.iter().find(|c| c.feature == feature).unwrap_or_else(|| panic!("{p:?}: no flank contact"));
            assert!((c.distance - h).abs() < 1e-13, "{p:?}: distance {} m, exact {h} m", c.distance);
            assert!((c.normal - n).length() < 1e-12, "{p:?}: normal {:?}, exact {n:?}", c.normal);
        }
    }
}

/// A point more than the reach from every surface gets no contact: mid-channel at mid-depth,
/// high above the channel, above the land, and beyond the screw's ends.
#[test]
fn far_point_reports_nothing() {
    for screw in [paper_screw(1, 0.0), paper_screw(2, 3.1e-3)] {
        let shape = Shape::of(&screw);
        let theta: f64 = 0.7;
        let e_r = DVec3::new(theta.cos(), theta.sin(), 0.0);
        let mid_channel = shape.centre(0, theta) + 0.5 * shape.pitch;
        let points = [
            0.5 * (shape.root + shape.tip) * e_r + DVec3::new(0.0, 0.0, mid_channel),
            3.0 * shape.tip * e_r + DVec3::new(0.0, 0.0, mid_channel),
            (shape.tip + 1.01 * RADIUS) * e_r + DVec3::new(0.0, 0.0, shape.centre(0, theta)),
            0.5 * (shape.root + shape.tip) * e_r + DVec3::new(0.0, 0.0, -LEAD - 1.01 * RADIUS),
            0.5 * (shape.root + shape.tip) * e_r + DVec3::new(0.0, 0.0, 4.0 * LEAD + 1.01 * RADIUS),
        ];
        for p in points {
            let mut buf = ContactBuf::default();
            screw.contacts(p, RADIUS, &mut buf);
            assert!(buf.is_empty(), "{p:?} reported {:?}", buf.iter().collect::<Vec<_>>());
        }
    }
}

/// Longest edge of a triangle list.
fn longest_edge(triangles: &[Triangle]) -> f64 {
    triangles.iter().flat_map(|[a, b, c]| [a.distance(*b), b.distance(*c), c.distance(*a)]).fold(0.0, f64::max)
}

/// Unit right-hand normal of a triangle.
fn unit_normal([a, b, c]: &Triangle) -> DVec3 {
    (*b - *a).cross(*c - *a).normalize()
}

/// The whole-screw triangulation, coarse (0.05 rad, 2 mm): every triangle faces the channel
/// (its normal agrees with the analytic normal just off its centroid), no edge exceeds 2 mm,
/// and the total area matches the exact area of root strip, lands and helicoid flanks over
/// [start, end] plus the end face (root disk πR_s² and one sector ½(b/C)(R_f² − R_s²) per
/// flight) to 10⁻³ (the chord loss is of order Δθ²/6).
#[test]
fn screw_mesh_faces_the_channel_and_has_the_exact_area() {
    let resolution = Resolution::new(0.05, 2e-3);
    for screw in [paper_screw(1, 0.0), paper_screw(2, 3.1e-3)] {
        let shape = Shape::of(&screw);
        let triangles = mesh::screw(&screw, &resolution);
        assert!(longest_edge(&triangles) <= resolution.max_edge * (1.0 + 1e-9));
        for t in &triangles {
            // Just off the centroid, the triangle's own surface is among the features reported
            // (slivers at the trimmed ends lie within microns of a corner, so not always the nearest).
            // A probe off a flank or land sliver at the trim that lands beyond the end plane
            // touches the end face instead.
            let n = unit_normal(t);
            let probe = (t[0] + t[1] + t[2]) / 3.0 + 1e-5 * n;
            if probe.z > screw.dimensions().end && n.z < 0.99 {
                continue;
            }
            let mut buf = ContactBuf::default();
            screw.contacts(probe, 1e-3, &mut buf);
            let normals: Vec<DVec3> = buf.iter().map(|c| c.normal).collect();
            assert!(normals.iter().any(|m| m.dot(n) > 0.99), "triangle {t:?} faces {n:?}, surface normals {normals:?}");
        }
        let length = 5.0 * LEAD;
        let (c, b) = (shape.c, 2.0 * shape.half);
        let helicoid = |r: f64| 0.5 * (r * (r * r + c * c).sqrt() + c * c * (r / c).asinh());
        let flanks = 2.0 * shape.starts as f64 * (length / c) * (helicoid(shape.tip) - helicoid(shape.root));
        let root = TAU * shape.root * length * (shape.pitch - b) / shape.pitch;
        let land = TAU * shape.tip * length * b / shape.pitch;
        let end_face =
            PI * shape.root.powi(2) + shape.starts as f64 * 0.5 * (b / c) * (shape.tip.powi(2) - shape.root.powi(2));
        let exact = flanks + root + land + end_face;
        let area = mesh::area(&triangles);
        assert!((area - exact).abs() < 1e-3 * exact, "mesh area {area} m², exact {exact} m²");
    }
}

/// Cylinder (barrel, particles inside), cone frustum (particles outside), a non-convex
/// L-shaped polygon and a plane patch: areas as expected, edges within the resolution, and
/// every normal toward the particles' side.
#[test]
fn revolution_polygon_and_plane_meshes_face_the_particles() {
    let resolution = Resolution::new(0.02, 3e-3);
    let axis = DVec3::new(0.3, -0.2, 1.0).normalize();
    let centre = DVec3::new(0.01, 0.02, -0.03);
    let barrel = Revolution::cylinder(centre, axis, BARREL_RADIUS, -0.05, 0.1, Side::Inside).expect("cylinder");
    let cone = Revolution::frustum(centre, axis, 0.0, 0.01, 0.02, 0.02, Side::Outside).expect("cone");
    for (surface, exact) in [
        (barrel, TAU * BARREL_RADIUS * 0.15),
        (cone, PI * (0.01 + 0.02) * (0.02_f64.powi(2) + 0.01_f64.powi(2)).sqrt()),
    ] {
        let triangles = mesh::revolution(&surface, &resolution);
        assert!(longest_edge(&triangles) <= resolution.max_edge * (1.0 + 1e-9));
        let area = mesh::area(&triangles);
        assert!((area - exact).abs() < 1e-3 * exact, "{}: area {area} m², exact {exact} m²", surface.kind());
        for t in &triangles {
            let n = unit_normal(t);
            let mut buf = ContactBuf::default();
            surface.contacts((t[0] + t[1] + t[2]) / 3.0 + 1e-5 * n, 1e-3, &mut buf);
            let c = buf.iter().next().expect("contact just off the surface");
            assert!(c.normal.dot(n) > 0.99, "{}: triangle faces {n:?}, surface normal {:?}", surface.kind(), c.normal);
        }
    }

    let l_shape = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)];
    let vertices: Vec<DVec3> = l_shape.iter().map(|&(x, y)| DVec3::new(x, 0.5 * y, y)).collect();
    let polygon = Polygon::new(&vertices).expect("polygon");
    let triangles = mesh::polygon(&polygon);
    assert_eq!(triangles.len(), l_shape.len() - 2);
    let exact = 3.0 * 1.25_f64.sqrt();
    assert!((mesh::area(&triangles) - exact).abs() < 1e-12, "L-shape area {}", mesh::area(&triangles));
    assert!(triangles.iter().all(|t| unit_normal(t).dot(polygon.normal()) > 1.0 - 1e-12));

    let plane = Plane::new(DVec3::new(0.1, 0.2, 0.3), DVec3::new(1.0, 2.0, -0.5));
    let triangles = mesh::plane(&plane, 0.05, &resolution);
    assert!(longest_edge(&triangles) <= resolution.max_edge * (1.0 + 1e-9));
    assert!((mesh::area(&triangles) - 0.01).abs() < 1e-12);
    assert!(triangles.iter().all(|t| unit_normal(t).dot(plane.normal) > 1.0 - 1e-12));
    assert!(triangles.iter().flatten().all(|v| (*v - plane.point).dot(plane.normal).abs() < 1e-15));
}

/// Beyond the screw's end (z > end) a point touches only the end face: the cross-section at
/// z = end, the root disk r ≤ R_s and each flight's sector R_s ≤ r ≤ R_f where the flight
/// crosses the end plane. At 400 random points up to 2.2 mm beyond the end (inside and outside
/// the cross-section, beyond the tip), for one and two starts, the distance is within 2 µm of
/// the brute-force distance to a dense sampling of the cross-section's edges (root circle, tip
/// arcs, radial end edges; about 1 µm apart), the normal within 0.5° where the distance exceeds
/// 0.2 mm, and no flank or root contact appears: before the end face existed, the flights'
/// continuation beyond the end swept through pellets parked against the torpedo and threw them
/// out of the machine.
#[test]
fn beyond_the_end_only_the_end_face_touches() {
    let reach = 2.5e-3;
    for screw in [paper_screw(1, 0.0), paper_screw(2, 3.1e-3)] {
        let shape = Shape::of(&screw);
        let end = screw.dimensions().end;
        // Angular half-width of a flight's sector in the end plane, and the sector centres.
        let half_angle = shape.half / shape.c;
        let centres: Vec<f64> =
            (0..shape.starts).map(|k| (end - shape.offset - k as f64 * shape.pitch) / shape.c).collect();
        let wrap = |a: f64| a - TAU * (a / TAU).round();
        let in_section = |x: f64, y: f64| {
            let r = x.hypot(y);
            r <= shape.root || (r <= shape.tip && centres.iter().any(|&c| wrap(y.atan2(x) - c).abs() <= half_angle))
        };
        let mut edges: Vec<(f64, f64)> = Vec::new();
        let circle_steps = (TAU / 1e-4) as usize;
        edges.extend((0..circle_steps).map(|k| {
            let a = k as f64 * TAU / circle_steps as f64;
            (shape.root * a.cos(), shape.root * a.sin())
        }));
        for &c in &centres {
            let arc_steps = (2.0 * half_angle / 4e-5) as usize;
            edges.extend((0..=arc_steps).map(|k| {
                let a = c - half_angle + 2.0 * half_angle * k as f64 / arc_steps as f64;
                (shape.tip * a.cos(), shape.tip * a.sin())
            }));
            for a in [c - half_angle, c + half_angle] {
                let radial_steps = ((shape.tip - shape.root) / 1e-6) as usize;
                edges.extend((0..=radial_steps).map(|k| {
                    let r = shape.root + (shape.tip - shape.root) * k as f64 / radial_steps as f64;
                    (r * a.cos(), r * a.sin())
                }));
            }
        }
        let mut rng = SplitMix64(29 + shape.starts as u64);
        let mut outside = 0;
        for _ in 0..400 {
            let theta = rng.range(0.0, TAU);
            let rho = rng.range(0.0, shape.tip + 2e-3);
            let p = DVec3::new(rho * theta.cos(), rho * theta.sin(), end + rng.range(1e-6, 2.2e-3));
            let (q, in_plane) = if in_section(p.x, p.y) {
                ((p.x, p.y), 0.0)
            } else {
                outside += 1;
                edges
                    .iter()
                    .map(|&(x, y)| ((x, y), (p.x - x).hypot(p.y - y)))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("edges sampled")
            };
            let expected = (p.z - end).hypot(in_plane);
            let mut buf = ContactBuf::default();
            screw.contacts(p, reach, &mut buf);
            let found: Vec<SurfaceContact> = buf.iter().copied().collect();
            if expected >= reach + 2e-6 {
                assert!(found.is_empty(), "{p:?}: {expected} m from the end face, reported {found:?}");
                continue;
            }
            if expected < reach - 2e-6 {
                assert_eq!(found.len(), 1, "{p:?}: {found:?}");
                let c = found[0];
                assert_eq!(c.feature, END, "{p:?}: {c:?}");
                assert!(
                    (c.distance - expected).abs() < 2e-6,
                    "{p:?}: distance {} m, brute force {expected} m",
                    c.distance
                );
                if expected > 2e-4 {
                    let n = (p - DVec3::new(q.0, q.1, end)).normalize();
                    assert!(
                        angle_deg(c.normal, n) < ANGLE_TOLERANCE_DEG,
                        "{p:?}: normal {:?}, brute force {n:?}",
                        c.normal
                    );
                }
            }
        }
        assert!(outside > 100, "too few points outside the cross-section: {outside}");
    }
}
