//! Labelled pictures of a scenario's walls (`screwdem geometry --png`, docs/geometry.md): the
//! extruder's parts named and dimensioned in iso, side, front and top views, or any other
//! scenario's walls in a plain view.

use super::*;

/// The views `screwdem geometry --png` offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PictureView {
    /// Isometric from above, the exit end and the −x side; the housing's −x half cut away.
    Iso,
    /// From −x (z to the right, y up); the housing's −x half cut away.
    Side,
    /// From +z toward the back wall; everything cut at z = 0 (the centre of the feed opening).
    Front,
    /// From −x, framed on the exit; everything cut at x = 0.
    Exit,
}

impl PictureView {
    pub const NAMES: [&'static str; 4] = ["iso", "side", "front", "exit"];

    /// The picture size (pixels) that suits the view of a whole machine.
    pub fn default_size(self) -> (u32, u32) {
        match self {
            Self::Side => (1800, 900),
            Self::Iso | Self::Exit => (1600, 1000),
            Self::Front => (1400, 1100),
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "iso" => Some(Self::Iso),
            "side" => Some(Self::Side),
            "front" => Some(Self::Front),
            "exit" => Some(Self::Exit),
            _ => None,
        }
    }
}

/// Colours of the walls.
const SCREW_COLOUR: Rgb = [84, 126, 190];
const TORPEDO_COLOUR: Rgb = [222, 140, 62];
const HOUSING_COLOUR: Rgb = [206, 204, 198];
const BACK_COLOUR: Rgb = [226, 218, 200];
const PALETTE: [Rgb; 6] =
    [[120, 170, 110], [190, 110, 150], [110, 160, 190], [200, 170, 90], [150, 130, 200], [160, 160, 160]];

/// Membership test of the solid inside a surface of revolution whose particles live outside
/// (a torpedo): within its axial range and radius.
fn revolution_solid(r: &Revolution) -> SolidFn {
    let (centre, axis) = r.axis();
    let (a, b) = r.meridian();
    Arc::new(move |p: DVec3| {
        let rel = p - centre;
        let t = rel.dot(axis);
        if t <= a.x || t >= b.x {
            return false;
        }
        let radius = a.y + (b.y - a.y) * (t - a.x) / (b.x - a.x);
        (rel - t * axis).length() < radius
    })
}

/// A flat disc of radius `radius` centred on `centre`, facing `normal` (90 segments).
fn end_disc(centre: DVec3, normal: DVec3, radius: f64) -> Vec<Triangle> {
    if radius <= 0.0 {
        return Vec::new();
    }
    let (u, v) = screwdem::walls::perpendicular_basis(normal);
    let n = 90;
    let at = |k: usize| {
        let a = 2.0 * PI * k as f64 / n as f64;
        centre + radius * (a.cos() * u + a.sin() * v)
    };
    (0..n).map(|k| [centre, at(k), at(k + 1)]).collect()
}

/// Clips triangles to a box (the scenario's domain, a picture's frame), to bound infinite planes.
pub(crate) fn clip_to_box(triangles: &[Triangle], lo: DVec3, hi: DVec3) -> Vec<Triangle> {
    let mut out = triangles.to_vec();
    for (n, p) in [(DVec3::X, hi), (-DVec3::X, lo), (DVec3::Y, hi), (-DVec3::Y, lo), (DVec3::Z, hi), (-DVec3::Z, lo)] {
        out = out.iter().flat_map(|t| clip_triangle(t, p, n).0).collect();
    }
    out
}

/// Point of a world-frame screw at angle ψ (world), radius r and axial offset `u` from the
/// centre helix of the flight nearest `z_near`.
fn screw_point(screw: &Screw, phase: f64, psi: f64, r: f64, u: f64, z_near: f64) -> DVec3 {
    let d = screw.dimensions();
    let c = screw.helix_constant();
    let pitch = d.lead / d.starts as f64;
    let base = c * (psi - phase) + d.phase_offset;
    let k = ((z_near - u - base) / pitch).round();
    DVec3::new(r * psi.cos(), r * psi.sin(), base + k * pitch + u)
}

/// Formats a length in mm.
fn mm(v: f64) -> String {
    let x = v * 1e3;
    if (x - x.round()).abs() < 5e-3 { format!("{:.0} mm", x) } else { format!("{:.2} mm", x) }
}

/// A station s (in barrel diameters) for a label: whole diameters without decimals ("5 D"),
/// others to two ("7.50 D"), so that a longer torpedo's barrel end is not rounded to a
/// whole diameter.
fn diameters(s: f64) -> String {
    if (s - s.round()).abs() < 5e-3 { format!("{:.0} D", s) } else { format!("{:.2} D", s) }
}

/// The labelled picture of a scenario's walls (meshed by [`crate::geometry::wall_meshes`] at time
/// `time`), `width` × `height` pixels. For an extruder the walls are named and dimensioned and
/// the view is cut as [`PictureView`] says; other scenarios get their walls labelled by name.
pub fn geometry_picture(
    scenario: &Scenario,
    meshes: &[WallMesh],
    view: PictureView,
    time: f64,
    (width, height): (u32, u32),
) -> (Scene, View) {
    let mut scene = Scene { axes: true, ..Scene::default() };
    let spec_of = |name: &str| scenario.walls.iter().find(|w| w.name == name);
    // Infinite planes are drawn within the box of the other walls (padded), else the domain.
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for m in meshes.iter().filter(|m| spec_of(&m.name).is_some_and(|s| !matches!(s.shape, WallShape::Plane(_)))) {
        for v in m.triangles.iter().flatten() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    let plane_box = if lo.x.is_finite() {
        let pad = 0.02 * (hi - lo).max_element();
        Some((lo - pad, hi + pad))
    } else {
        scenario.settings.domain.bounds
    };
    let mut palette = PALETTE.iter().cycle();
    for m in meshes {
        let Some(spec) = spec_of(&m.name) else { continue };
        let mut triangles = m.triangles.clone();
        let (colour, solid, section_lines) = match &spec.shape {
            WallShape::Screw(screw) => {
                // Close the root's ends (the rotation is about the screw's own axis, z).
                let d = screw.dimensions();
                triangles.extend(end_disc(DVec3::new(0.0, 0.0, d.start), -DVec3::Z, d.root_radius));
                triangles.extend(end_disc(DVec3::new(0.0, 0.0, d.end), DVec3::Z, d.root_radius));
                let wall = spec.build();
                let pose = wall.pose(time);
                let solid: SolidFn = Arc::new(move |p| wall.escaped(&pose, p));
                (SCREW_COLOUR, Some(solid), false)
            }
            WallShape::Revolution(r) if r.meridian_normal().y > 0.0 => {
                let (centre, axis) = r.axis();
                let (a, b) = r.meridian();
                triangles.extend(end_disc(centre + a.x * axis, -axis, a.y));
                triangles.extend(end_disc(centre + b.x * axis, axis, b.y));
                let colour =
                    if m.name.starts_with("torpedo") { TORPEDO_COLOUR } else { *palette.next().expect("cycle") };
                (colour, Some(revolution_solid(r)), false)
            }
            WallShape::Revolution(_) | WallShape::Housing(_) => (HOUSING_COLOUR, None, true),
            WallShape::Plane(_) => {
                if let Some((lo, hi)) = plane_box {
                    triangles = clip_to_box(&triangles, lo, hi);
                }
                let colour = if m.name == "back" { BACK_COLOUR } else { *palette.next().expect("cycle") };
                (colour, None, true)
            }
            WallShape::Polygon(_) => (*palette.next().expect("cycle"), None, true),
        };
        scene.meshes.push(Mesh { name: m.name.clone(), colour, triangles, cut: false, section_lines, solid });
    }
    let mut v = match view {
        PictureView::Iso => View::new(DVec3::new(1.0, -0.8, -0.55), DVec3::Y, width, height),
        PictureView::Side | PictureView::Exit => View::new(DVec3::X, DVec3::Y, width, height),
        PictureView::Front => View::new(-DVec3::Z, DVec3::Y, width, height),
    };
    v.margin = [50.0, 150.0, 70.0, 150.0];
    match extruder_parts(scenario) {
        Some(parts) => extruder_picture(&mut scene, &mut v, scenario, &parts, view, time),
        None => {
            scene.title = Some(format!("{}: walls", scenario.name));
            for m in &scene.meshes {
                if let Some(p) = central_vertex(&m.triangles) {
                    scene.labels.push(Label::new(p, m.name.clone()));
                }
            }
        }
    }
    let drawn: Vec<&str> = scene.meshes.iter().map(|m| m.name.as_str()).collect();
    scene.notes.push(format!("walls: {} · rotating walls at t = {time} s", drawn.join(", ")));
    (scene, v)
}

/// The triangle vertex nearest the centre of a mesh's bounding box.
fn central_vertex(triangles: &[Triangle]) -> Option<DVec3> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for v in triangles.iter().flatten() {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    let c = 0.5 * (lo + hi);
    triangles.iter().flatten().copied().min_by(|a, b| a.distance_squared(c).total_cmp(&b.distance_squared(c)))
}

/// The extruder's walls, found by the names the assembly gives them.
struct ExtruderParts {
    screw: Screw,
    housing: Option<Housing>,
    /// (cone start z, cone end z, cylinder end z, gap).
    torpedo: Option<(f64, f64, f64, f64)>,
    barrel_radius: f64,
    barrel_end: f64,
    opening_end: f64,
}

fn extruder_parts(scenario: &Scenario) -> Option<ExtruderParts> {
    let info = scenario.extruder.as_ref()?;
    let find = |name: &str| scenario.walls.iter().find(|w| w.name == name);
    let screw_spec = find("screw")?;
    let WallShape::Screw(screw) = &screw_spec.shape else { return None };
    let housing = find("housing").and_then(|w| match &w.shape {
        WallShape::Housing(h) => Some(h.clone()),
        _ => None,
    });
    let rb = 0.5 * info.barrel_diameter;
    let torpedo = match (find("torpedo-cone").map(|w| &w.shape), find("torpedo").map(|w| &w.shape)) {
        (Some(WallShape::Revolution(c)), Some(WallShape::Revolution(t))) => {
            let (c0, c1) = c.meridian();
            let (_, t1) = t.meridian();
            Some((c0.x, c1.x, t1.x, rb - t1.y))
        }
        _ => None,
    };
    Some(ExtruderParts {
        screw: *screw,
        housing,
        torpedo,
        barrel_radius: rb,
        barrel_end: info.barrel_end,
        opening_end: info.opening_end,
    })
}

/// Labels, cuts and framing of the extruder pictures.
fn extruder_picture(
    scene: &mut Scene,
    v: &mut View,
    scenario: &Scenario,
    parts: &ExtruderParts,
    view: PictureView,
    time: f64,
) {
    let info = scenario.extruder.as_ref().expect("extruder parts imply an extruder");
    let rb = parts.barrel_radius;
    let d = info.barrel_diameter;
    let sd = *parts.screw.dimensions();
    let rs = sd.root_radius;
    let half_b = 0.5 * sd.axial_flight_width;
    let pitch = sd.lead / sd.starts as f64;
    // Rotation angle of the screw about +z at the picture's time.
    let phase =
        scenario.walls.iter().find(|w| w.name == "screw").and_then(|w| w.rotation).map_or(0.0, |r| r.rate * time);
    let s0 = parts.opening_end;
    let at_s = |s: f64| s0 + s * d;
    let sp = |psi_deg: f64, r: f64, u: f64, z: f64| screw_point(&parts.screw, phase, psi_deg.to_radians(), r, u, z);
    let mid_r = 0.5 * (rs + sd.flight_radius);
    let set_cut = |scene: &mut Scene, names: &[&str]| {
        for m in &mut scene.meshes {
            m.cut = names.is_empty() || names.contains(&m.name.as_str());
        }
    };
    let rotation_note = format!(
        "screw: {} rpm, clockwise seen from +z (right-handed flight, conveys toward +z) · V_b = πDN = {:.4} m/s",
        info.screw_rpm, info.barrel_speed
    );
    let frame_note =
        "frame: z = screw axis toward the exit, y up, origin on the axis at the centre of the feed opening";
    let scale = |scene: &mut Scene| scene.scale_bar = Some((d, format!("1 D = {}", mm(d))));
    match view {
        PictureView::Iso | PictureView::Side => {
            set_cut(scene, &["housing", "back", "barrel"]);
            v.cutaway = Some(Cutaway { point: DVec3::ZERO, normal: -DVec3::X, discs: true });
            scene.title = Some(format!(
                "{}: {}",
                scenario.name,
                if info.periodic_leads.is_some() {
                    "periodic screw section, barrel cut at x = 0"
                } else {
                    "the machine, housing cut at x = 0"
                }
            ));
            scene.notes.push(frame_note.into());
            scene.notes.push(rotation_note);
            if view == PictureView::Side && info.periodic_leads.is_none() {
                // An s scale under the barrel (placed first: the other labels keep clear of it).
                let y = -rb - 0.18 * d;
                let n = ((parts.barrel_end - s0) / d).floor() as i32;
                let mut pts = vec![DVec3::new(0.0, y, at_s(0.0)), DVec3::new(0.0, y, at_s(n as f64))];
                scene.lines.push(Polyline::annotation(pts.clone(), [30, 30, 30], 2.0, false));
                for k in 0..=n {
                    let z = at_s(k as f64);
                    pts = vec![DVec3::new(0.0, y + 0.04 * d, z), DVec3::new(0.0, y - 0.04 * d, z)];
                    scene.lines.push(Polyline::annotation(pts, [30, 30, 30], 2.0, false));
                    let text = if k == 0 { "s = 0".to_string() } else { format!("{k} D") };
                    scene.labels.push(Label::new(DVec3::new(0.0, y - 0.04 * d, z), text).toward(0.0, -1.0, 6.0));
                }
                scale(scene);
            }
            // Screw features, on the side facing the viewer.
            // Screw features where they face the viewer: from −x the advancing face shows below
            // the axis and the retreating face above it; from the iso direction (above, −x, +z)
            // only the advancing face shows.
            let side = view == PictureView::Side;
            let psi = if side { 180.0 } else { 150.0 };
            let z_feat = if info.periodic_leads.is_some() { pitch * 1.5 } else { at_s(if side { 1.5 } else { 2.0 }) };
            let e = info.axial_flight_width * info.helix_angle_barrel.cos();
            scene.labels.push(
                Label::new(
                    sp(psi, rs, 0.5 * pitch, z_feat),
                    format!(
                        "screw root, R_s = {}; channel H = {} deep,\nW = {} wide normal to the flight",
                        mm(rs),
                        mm(info.channel_depth),
                        mm(info.channel_width)
                    ),
                )
                .toward(0.2, -1.0, 90.0),
            );
            scene.labels.push(
                Label::new(
                    sp(psi, sd.flight_radius, 0.0, z_feat + pitch),
                    format!("flight land, e = {} (b = e/cos φ_b = {} axially)", mm(e), mm(info.axial_flight_width)),
                )
                .toward(0.3, 1.0, 100.0),
            );
            scene.labels.push(
                Label::new(
                    sp(if side { 215.0 } else { psi }, mid_r, half_b, z_feat + 2.0 * pitch),
                    "advancing face (x* = 0)\npushes the pellets",
                )
                .toward(0.5, -1.0, 110.0),
            );
            if side {
                scene.labels.push(
                    Label::new(sp(145.0, mid_r, pitch - half_b, z_feat + 2.0 * pitch), "retreating face (x* = 1)")
                        .toward(0.6, 1.0, 120.0),
                );
            }
            if let Some(h) = &parts.housing {
                let hd = h.dimensions();
                let (w, yw) = h.rim();
                let yt = hd.throat_top;
                let spread = (hd.hopper_top - yt) * hd.hopper_angle.tan();
                let wt = h.plus_x_wall(yt);
                scene.labels.push(
                    Label::new(
                        DVec3::new(wt + 0.5 * spread, 0.5 * (yt + hd.hopper_top), 0.0),
                        format!("hopper, walls {:.0}° from vertical", hd.hopper_angle.to_degrees()),
                    )
                    .toward(0.3, 1.0, 60.0),
                );
                scene.labels.push(
                    Label::new(
                        DVec3::new(
                            h.plus_x_wall(yt - 0.2 * (yt - yw)),
                            yt - 0.2 * (yt - yw),
                            -0.25 * hd.opening_length,
                        ),
                        format!("throat, +x wall undercut {:.0}°", hd.undercut_angle.to_degrees()),
                    )
                    .toward(-1.0, 0.6, 80.0),
                );
                scene.labels.push(
                    Label::new(
                        DVec3::new(0.2 * w, yt, 0.5 * hd.opening_length),
                        "throat end wall, z = L_feed/2 (s = 0)",
                    )
                    .toward(1.0, 0.6, 80.0),
                );
                let opening =
                    format!("feed opening {} × {} (2 D × 0.98 D)", mm(hd.opening_length), mm(hd.opening_width));
                if view == PictureView::Side {
                    scene.labels.push(
                        Label::new(DVec3::new(0.0, rb, -0.3 * hd.opening_length), opening).toward(0.6, 1.0, 110.0),
                    );
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.5 * rb, 0.866 * rb, at_s(2.5)),
                            format!("barrel, D = {} (near half cut away)", mm(d)),
                        )
                        .toward(0.0, 1.0, 70.0),
                    );
                    scene.labels.push(Label::new(DVec3::ZERO, "origin").toward(-0.5, -1.0, 60.0));
                } else {
                    scene
                        .labels
                        .push(Label::new(DVec3::new(w, yw, 0.25 * hd.opening_length), opening).toward(1.0, -0.3, 90.0));
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, -rb, at_s(3.5)),
                            format!("barrel, D = {} (near half cut away)", mm(d)),
                        )
                        .toward(0.0, -1.0, 60.0),
                    );
                }
                scene.labels.push(
                    Label::new(DVec3::new(0.0, -0.6 * rb, hd.back), "back wall, z = −L_feed/2")
                        .toward(-1.0, -0.5, 60.0),
                );
            }
            match parts.torpedo {
                Some((c0, c1, t1, _)) => {
                    scene.labels.push(
                        Label::new(DVec3::new(0.0, rs + 0.5 * (rb - rs), 0.5 * (c0 + c1)), "torpedo")
                            .toward(0.5, 1.0, 70.0),
                    );
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, 0.0, t1),
                            format!("restricted exit, s = {}", diameters((t1 - s0) / d)),
                        )
                        .toward(1.0, -0.4, 60.0),
                    );
                }
                None if info.periodic_leads.is_none() => {
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, rb, parts.barrel_end),
                            format!("open exit, s = {}", diameters((parts.barrel_end - s0) / d)),
                        )
                        .toward(1.0, 0.5, 60.0),
                    );
                }
                None => {}
            }
            // The flood feeder's insertion slab (from the side: in the iso view it hides the throat).
            for f in scenario.feeders.iter().filter(|_| side) {
                if let screwdem::region::Region::Box { min, max } = f.region {
                    let (r_lo, r_hi) = f.sizes.bounds();
                    let mean_r = 0.5 * (r_lo + r_hi);
                    scene.lines.extend(box_edges(min, max, [30, 140, 60]));
                    scene.labels.push(
                        Label::new(
                            DVec3::new(min.x, max.y, 0.5 * (min.z + max.z)),
                            format!(
                                "flood-feed slab, {} deep: kept at {} pellets\n(solid fraction {:.2})",
                                mm(max.y - min.y),
                                f.target,
                                f.target as f64 * 4.0 / 3.0 * PI * mean_r.powi(3) / (max - min).element_product()
                            ),
                        )
                        .toward(-1.0, 0.4, 60.0),
                    );
                }
            }
            if view == PictureView::Iso {
                let z = parts.barrel_end + 0.3 * d;
                rotation_arrow(scene, z, 0.9 * rb);
                scene
                    .labels
                    .push(Label::new(DVec3::new(0.0, 0.9 * rb, z), "clockwise seen from +z").toward(1.0, 0.6, 50.0));
            }
        }
        PictureView::Front => {
            set_cut(scene, &[]);
            v.cutaway = Some(Cutaway { point: DVec3::ZERO, normal: DVec3::Z, discs: true });
            scene.title =
                Some(format!("{}: cross-section at z = 0 (centre of the feed opening), seen from +z", scenario.name));
            scene.notes.push(frame_note.into());
            scene.notes.push(rotation_note);
            rotation_arrow(scene, 0.0, 0.55 * rs);
            scene.labels.push(
                Label::new(DVec3::new(0.0, 0.55 * rs, 0.0), "rotation: clockwise seen from +z").toward(-0.6, 1.0, 70.0),
            );
            // The flight's section at z = 0: where the centre helix is within b/2 of z = 0.
            let c = parts.screw.helix_constant();
            let psi_flight = phase + (0.0 - sd.phase_offset) / c;
            let psi_flight =
                psi_flight - (psi_flight / (2.0 * PI) * sd.starts as f64).round() * 2.0 * PI / sd.starts as f64;
            let fp = DVec3::new(mid_r * psi_flight.cos(), mid_r * psi_flight.sin(), 0.0);
            scene.labels.push(Label::new(fp, "flight (cut at z = 0)").toward(0.3, -1.0, 120.0));
            let root = DVec3::new(0.0, -0.6 * rs, 0.0);
            scene.labels.push(
                Label::new(root, format!("screw root R_s = {}\n(solid, hatched)", mm(rs))).toward(-0.6, -1.0, 110.0),
            );
            scene.labels.push(
                Label::new(
                    DVec3::new(-rb * FRAC_1_SQRT_2, -rb * FRAC_1_SQRT_2, 0.0),
                    format!("barrel R_b = {}", mm(rb)),
                )
                .toward(-1.0, -0.5, 60.0),
            );
            if let Some(h) = &parts.housing {
                let hd = h.dimensions();
                let (w, yw) = h.rim();
                let yt = hd.throat_top;
                let wt = h.plus_x_wall(yt);
                let nip = yw.atan2(w).to_degrees();
                // The vertical reference at x = w and the undercut wall.
                let dashed = |a: DVec3, b: DVec3| -> Vec<Polyline> {
                    let n = 14;
                    (0..n)
                        .filter(|k| k % 2 == 0)
                        .map(|k| {
                            let (s, e) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                            Polyline::annotation(vec![a.lerp(b, s), a.lerp(b, e)], [200, 30, 30], 2.0, false)
                        })
                        .collect()
                };
                scene.lines.extend(dashed(DVec3::new(w, yw, 0.0), DVec3::new(w, yt, 0.0)));
                scene.labels.push(
                    Label::new(
                        DVec3::new(h.plus_x_wall(0.5 * (yw + yt)), 0.5 * (yw + yt), 0.0),
                        format!(
                            "+x throat wall, undercut β = {:.0}°\n(rolling nip with the flight land\n{:.1}° + β = {:.1}°; vertical: {:.1}°)",
                            hd.undercut_angle.to_degrees(),
                            nip,
                            nip + hd.undercut_angle.to_degrees(),
                            nip
                        ),
                    )
                    .toward(1.0, 0.2, 70.0),
                );
                scene.labels.push(
                    Label::new(DVec3::new(w, 0.5 * (yw + yt), 0.0), "a vertical wall\nwould stand here")
                        .toward(-0.4, 1.0, 150.0),
                );
                scene.labels.push(
                    Label::new(
                        DVec3::new(-w, 0.5 * (yw + yt), 0.0),
                        format!("−x throat wall (vertical), x = −W/2 = −{}", mm(w)),
                    )
                    .toward(-1.0, 0.3, 60.0),
                );
                scene.labels.push(
                    Label::new(
                        DVec3::new(w, yw, 0.0),
                        format!("rim of the opening, y = √(R_b² − (W/2)²) = {}", mm(yw)),
                    )
                    .toward(1.0, -0.6, 90.0),
                );
                let spread = (hd.hopper_top - yt) * hd.hopper_angle.tan();
                scene.labels.push(
                    Label::new(
                        DVec3::new(-w - 0.5 * spread, 0.5 * (yt + hd.hopper_top), 0.0),
                        format!(
                            "hopper, {:.0}° from vertical,\ntop at y = {}",
                            hd.hopper_angle.to_degrees(),
                            mm(hd.hopper_top)
                        ),
                    )
                    .toward(-1.0, 0.3, 60.0),
                );
                scene.labels.push(
                    Label::new(DVec3::new(wt, yt, 0.0), format!("throat top, y = R_b + {} = {}", mm(yt - rb), mm(yt)))
                        .toward(1.0, 0.3, 70.0),
                );
                scene.labels.push(
                    Label::new(DVec3::new(-1.25 * rb, -0.8 * rb, hd.back), "back wall (z = −L_feed/2), behind")
                        .toward(-1.0, -0.7, 60.0),
                );
            }
            scale(scene);
        }
        PictureView::Exit => {
            set_cut(scene, &[]);
            v.cutaway = Some(Cutaway { point: DVec3::ZERO, normal: -DVec3::X, discs: true });
            let flights_end = sd.end;
            let z_end = parts.barrel_end;
            v.frame = Some([
                DVec3::new(-rb, -rb - 0.1 * d, flights_end - 1.2 * d),
                DVec3::new(rb, rb + 0.1 * d, z_end + 0.25 * d),
            ]);
            v.margin = [60.0, 60.0, 90.0, 60.0];
            scene.title = Some(format!("{}: the exit, cut at x = 0, seen from −x", scenario.name));
            scene.notes.push(frame_note.into());
            scene.labels.push(
                Label::new(DVec3::new(0.0, -0.3 * rs, flights_end - 0.8 * d), "screw (cut, hatched)")
                    .toward(-0.5, -1.0, 60.0),
            );
            scene.labels.push(
                Label::new(DVec3::new(0.0, rb, flights_end - 0.7 * d), format!("barrel, D = {}", mm(d)))
                    .toward(0.0, 1.0, 40.0),
            );
            scene.labels.push(
                Label::new(
                    DVec3::new(0.0, rs, flights_end),
                    format!("end of the flights, s = {}", diameters((flights_end - s0) / d)),
                )
                .toward(-0.4, 1.0, 90.0),
            );
            match parts.torpedo {
                Some((c0, c1, t1, gap)) => {
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, -0.5 * (rs + rb - gap), 0.5 * (c0 + c1)),
                            format!("torpedo cone, {} long\n(root radius → R_b − g)", mm(c1 - c0)),
                        )
                        .toward(0.0, -1.0, 70.0),
                    );
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, -0.5 * (rb - gap), 0.5 * (c1 + t1)),
                            format!("torpedo cylinder, {} long,\nradius {}", mm(t1 - c1), mm(rb - gap)),
                        )
                        .toward(0.3, -1.0, 70.0),
                    );
                    // Dimension arrows across the gap.
                    let zg = c1 + 0.3 * (t1 - c1);
                    let mid = DVec3::new(0.0, rb - 0.5 * gap, zg);
                    for y in [rb, rb - gap] {
                        scene.lines.push(Polyline::annotation(
                            vec![mid, DVec3::new(0.0, y, zg)],
                            [200, 30, 30],
                            2.0,
                            true,
                        ));
                    }
                    scene.labels.push(Label::new(mid, format!("annular gap g = {}", mm(gap))).toward(-0.3, 1.0, 60.0));
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, 0.0, t1),
                            format!("barrel end, s = {}:\npellets leave through the gap", diameters((t1 - s0) / d)),
                        )
                        .toward(1.0, 0.3, 60.0),
                    );
                }
                None => {
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, 0.0, z_end),
                            format!("open exit, s = {}", diameters((z_end - s0) / d)),
                        )
                        .toward(1.0, 0.3, 60.0),
                    );
                }
            }
            scale(scene);
        }
    }
}

/// The twelve edges of a box, as annotation lines.
fn box_edges(lo: DVec3, hi: DVec3, colour: Rgb) -> Vec<Polyline> {
    let corner = |k: usize| {
        DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let mut lines = Vec::new();
    for a in 0..8 {
        for bit in [1, 2, 4] {
            if a & bit == 0 {
                lines.push(Polyline::annotation(vec![corner(a), corner(a | bit)], colour, 2.0, false));
            }
        }
    }
    lines
}

/// A clockwise (seen from +z) arc with an arrow head around the axis at axial position `z`.
fn rotation_arrow(scene: &mut Scene, z: f64, radius: f64) {
    let points = (0..=24)
        .map(|k| {
            let a = (140.0 - 100.0 * k as f64 / 24.0).to_radians();
            DVec3::new(radius * a.cos(), radius * a.sin(), z)
        })
        .collect();
    scene.lines.push(Polyline::annotation(points, [200, 30, 30], 3.0, true));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stations keep their fraction: a 2 D torpedo's barrel end reads 7.50 D, not 8 D.
    #[test]
    fn station_labels_round_only_whole_diameters() {
        assert_eq!(diameters(5.0), "5 D");
        assert_eq!(diameters(6.0 + 1e-12), "6 D");
        assert_eq!(diameters(7.5), "7.50 D");
        assert_eq!(diameters(5.25), "5.25 D");
    }

    #[test]
    fn the_feed_section_of_the_paper_machine_shows_the_hatched_screw() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/moysey2005-open.toml");
        let text = std::fs::read_to_string(path).expect("preset file");
        let scenario = Scenario::parse("moysey2005-open.toml", &text).expect("valid preset");
        let resolution = screwdem::walls::mesh::Resolution::new(6f64.to_radians(), 8e-3);
        let meshes = crate::geometry::wall_meshes(&scenario, 0.0, &resolution, 0.2);
        let (mut scene, view) = geometry_picture(&scenario, &meshes, PictureView::Front, 0.0, (800, 640));
        assert!(view.cutaway.is_some() && scene.labels.len() > 5);
        scene.labels.clear();
        let image = render(&scene, &view).expect("renders");
        // The hatched cap of the screw (a light tint of its blue, hatched darker) covers the
        // root's disc, R_s = 15.24 mm, about 90 px across here.
        let near_cap = (0..image.height)
            .flat_map(|y| (0..image.width).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let [r, _, b] = image.pixel(x, y).map(i32::from);
                r > 110 && b > r + 25
            })
            .count();
        assert!(near_cap > 3000, "only {near_cap} pixels of the screw's cap");
    }
}
