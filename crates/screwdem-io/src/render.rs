//! A small software renderer for pictures of the machine and of particle snapshots.
//!
//! A [`Scene`] holds world-frame triangles (one colour per [`Mesh`]), spheres ([`Disc`]s: a
//! centre, a radius and a colour), 3-D polylines and text [`Label`]s. A [`View`] projects it
//! orthographically along a view direction with an up vector, optionally cut away by a plane
//! ([`Cutaway`]) so that what is inside shows. The picture is rasterised here (no GPU, no system
//! library): a z-buffer at `supersample`² samples per pixel, Lambert shading from each
//! triangle's normal (two-sided: the inside of a barrel is lit like its outside, back faces a
//! little darker), spheres shaded per sample from their exact surface normal and depth, outlines
//! where the depth or the object changes abruptly, hatched caps where the cut plane passes
//! through a solid, and thick section lines where it cuts a thin wall. Labels with leader lines,
//! a title, notes, an x–y–z axis legend and a scale bar are then drawn on the image with
//! `plotters` (its bitmap backend on the image buffer), in DejaVu Sans (embedded, see
//! `assets/fonts/README`), and the PNG is encoded with the `png` crate ([`png_bytes`]).
//!
//! Screen conventions: with view direction f (from the eye into the scene) and up vector u₀, the
//! screen's right is r = f × u₀ (normalised) and its up u = r × f; pixel (0, 0) is the top-left
//! corner. Depth is p·f (larger is farther).
//!
//! [`geometry_picture`] builds the labelled pictures of a scenario's walls that
//! `screwdem geometry --png` writes (docs/geometry.md shows them).

use crate::geometry::WallMesh;
use crate::scenario::{Scenario, WallShape};
use glam::{DVec2, DVec3};
use plotters::backend::DrawingBackend;
use plotters::prelude::*;
use plotters::style::FontStyle;
use screwdem::walls::mesh::Triangle;
use screwdem::walls::{Housing, Revolution, Screw};
use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// DejaVu Sans, embedded so that pictures need no system font.
static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
/// The family name the font is registered under with `plotters`.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the embedded font with `plotters` (once per process).
pub fn ensure_font() -> Result<(), RenderError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok { Ok(()) } else { Err(RenderError::Draw("the embedded font cannot be read".into())) }
}

/// A solid's membership test (world frame): true strictly inside the solid.
pub type SolidFn = Arc<dyn Fn(DVec3) -> bool + Send + Sync>;

/// One coloured triangle mesh.
#[derive(Clone)]
pub struct Mesh {
    pub name: String,
    pub colour: Rgb,
    /// World-frame triangles; the winding gives the normal used for shading.
    pub triangles: Vec<Triangle>,
    /// Whether the view's [`Cutaway`] removes this mesh's part on the removed side.
    pub cut: bool,
    /// Draw where the cut plane meets this mesh as a thick line (thin walls such as a barrel).
    pub section_lines: bool,
    /// For a mesh that bounds a solid: its membership test. Where the cut plane passes through
    /// the solid, the cut face is drawn as a hatched cap.
    pub solid: Option<SolidFn>,
}

impl Mesh {
    /// A mesh that is not cut, without section lines or solid.
    pub fn new(name: impl Into<String>, colour: Rgb, triangles: Vec<Triangle>) -> Self {
        Self { name: name.into(), colour, triangles, cut: false, section_lines: false, solid: None }
    }
}

/// A sphere, drawn as a shaded disc with the sphere's own depth (spheres intersect walls and
/// each other correctly).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    pub centre: DVec3,
    pub radius: f64,
    pub colour: Rgb,
}

/// A 3-D polyline.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    pub points: Vec<DVec3>,
    pub colour: Rgb,
    /// Width in output pixels.
    pub width: f64,
    /// Drawn over everything (an annotation) instead of depth-tested.
    pub on_top: bool,
    /// An arrow head at the last point (only for `on_top` lines).
    pub arrow: bool,
}

impl Polyline {
    /// An annotation line drawn over the picture.
    pub fn annotation(points: Vec<DVec3>, colour: Rgb, width: f64, arrow: bool) -> Self {
        Self { points, colour, width, on_top: true, arrow }
    }
}

/// A text label at a 3-D anchor, joined to it by a leader line.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub anchor: DVec3,
    /// Text; `\n` separates lines.
    pub text: String,
    /// Preferred screen direction from the anchor to the text (x right, y up); `None`: away
    /// from the centre of the picture.
    pub toward: Option<DVec2>,
    /// Leader length (output pixels); the placement lengthens or turns it to avoid overlaps.
    pub distance: f64,
}

impl Label {
    pub fn new(anchor: DVec3, text: impl Into<String>) -> Self {
        Self { anchor, text: text.into(), toward: None, distance: 60.0 }
    }

    /// The same label, placed toward screen direction (x, y) (y up) at `distance` pixels.
    pub fn toward(mut self, x: f64, y: f64, distance: f64) -> Self {
        self.toward = Some(DVec2::new(x, y));
        self.distance = distance;
        self
    }
}

/// Everything to draw.
#[derive(Clone, Default)]
pub struct Scene {
    pub meshes: Vec<Mesh>,
    pub discs: Vec<Disc>,
    pub lines: Vec<Polyline>,
    pub labels: Vec<Label>,
    /// Title, top left.
    pub title: Option<String>,
    /// Lines of smaller text under the title.
    pub notes: Vec<String>,
    /// Draw the x–y–z axis legend (bottom left).
    pub axes: bool,
    /// A scale bar (bottom right): its length (m) and its text. Only true for lengths
    /// perpendicular to the view direction.
    pub scale_bar: Option<(f64, String)>,
}

/// A cut: everything marked `cut` (and discs, with `discs`) on the side `normal` points to,
/// (p − point)·normal > 0, is removed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cutaway {
    pub point: DVec3,
    pub normal: DVec3,
    /// Also remove discs whose centre is on the removed side.
    pub discs: bool,
}

/// An orthographic view.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// Viewing direction, from the eye into the scene.
    pub direction: DVec3,
    /// Up vector (need not be perpendicular to `direction`, must not be parallel to it).
    pub up: DVec3,
    /// Output size in pixels.
    pub width: u32,
    pub height: u32,
    /// Samples per pixel along each axis (anti-aliasing), ≥ 1.
    pub supersample: u32,
    pub cutaway: Option<Cutaway>,
    /// World box to frame; `None`: frame everything drawn.
    pub frame: Option<[DVec3; 2]>,
    /// Direction toward the light in (right, up, toward the viewer) screen coordinates.
    pub light: DVec3,
    pub background: Rgb,
    /// Free space around the framed box (pixels: top, right, bottom, left), below the title.
    pub margin: [f64; 4],
    /// Draw outlines at depth and object discontinuities.
    pub outlines: bool,
}

impl View {
    /// A view along `direction` with `up`, `width` × `height` pixels, defaults otherwise.
    pub fn new(direction: DVec3, up: DVec3, width: u32, height: u32) -> Self {
        Self {
            direction,
            up,
            width,
            height,
            supersample: 3,
            cutaway: None,
            frame: None,
            light: DVec3::new(-0.35, 0.55, 0.76),
            background: [255, 255, 255],
            margin: [40.0; 4],
            outlines: true,
        }
    }
}

/// A rendered RGB image (row-major, 3 bytes per pixel, top row first).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    /// The colour of pixel (x, y), (0, 0) top left.
    pub fn pixel(&self, x: u32, y: u32) -> Rgb {
        let k = 3 * (y as usize * self.width as usize + x as usize);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }
}

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("bad view: {0}")]
    View(String),
    #[error("drawing failed: {0}")]
    Draw(String),
    #[error("cannot write {path}: {source}")]
    Io { path: String, source: std::io::Error },
}

/// The orthographic projection onto the output image.
#[derive(Clone, Copy, Debug)]
struct Projection {
    right: DVec3,
    up: DVec3,
    forward: DVec3,
    /// Output pixels per metre.
    scale: f64,
    /// Screen-plane coordinates (m) of the image centre.
    centre: DVec2,
    width: f64,
    height: f64,
}

impl Projection {
    fn plane(&self, p: DVec3) -> DVec2 {
        DVec2::new(p.dot(self.right), p.dot(self.up))
    }

    /// Output pixel coordinates (x right, y down) of a world point.
    fn screen(&self, p: DVec3) -> DVec2 {
        let q = (self.plane(p) - self.centre) * self.scale;
        DVec2::new(0.5 * self.width + q.x, 0.5 * self.height - q.y)
    }

    fn depth(&self, p: DVec3) -> f64 {
        p.dot(self.forward)
    }

    /// Screen-plane coordinates (m) of output pixel position (x, y).
    fn unproject(&self, x: f64, y: f64) -> DVec2 {
        self.centre + DVec2::new(x - 0.5 * self.width, 0.5 * self.height - y) / self.scale
    }
}

/// A triangle ready to draw.
struct Prepared {
    vertices: [DVec3; 3],
    normal: DVec3,
    mesh: usize,
}

/// Splits a triangle by the plane (p − point)·normal = 0: the part on the kept side
/// ((p − point)·normal ≤ 0) as triangles, and the segment where the plane crosses it.
fn clip_triangle(tri: &Triangle, point: DVec3, normal: DVec3) -> (Vec<Triangle>, Option<[DVec3; 2]>) {
    let s: [f64; 3] = [0, 1, 2].map(|k| (tri[k] - point).dot(normal));
    if s.iter().all(|&v| v <= 0.0) {
        return (vec![*tri], None);
    }
    if s.iter().all(|&v| v > 0.0) {
        return (Vec::new(), None);
    }
    let mut kept: Vec<DVec3> = Vec::with_capacity(4);
    let mut crossings: Vec<DVec3> = Vec::with_capacity(2);
    for k in 0..3 {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        let (sa, sb) = (s[k], s[(k + 1) % 3]);
        if sa <= 0.0 {
            kept.push(a);
        }
        if (sa <= 0.0) != (sb <= 0.0) {
            let t = sa / (sa - sb);
            let x = a + t * (b - a);
            kept.push(x);
            crossings.push(x);
        }
    }
    let triangles = (1..kept.len().saturating_sub(1)).map(|k| [kept[0], kept[k], kept[k + 1]]).collect();
    let segment = (crossings.len() == 2).then(|| [crossings[0], crossings[1]]);
    (triangles, segment)
}

/// The z-buffered, supersampled raster.
struct Raster {
    width: usize,
    height: usize,
    /// Samples per output pixel along each axis.
    ss: f64,
    colour: Vec<[f32; 3]>,
    depth: Vec<f32>,
    /// Object id per sample: 0 background, then meshes, their caps, discs.
    id: Vec<u32>,
}

impl Raster {
    fn new(width: usize, height: usize, ss: f64, background: Rgb) -> Self {
        let bg = background.map(|c| c as f32);
        Self {
            width,
            height,
            ss,
            colour: vec![bg; width * height],
            depth: vec![f32::INFINITY; width * height],
            id: vec![0; width * height],
        }
    }

    /// Sample-space bounding box of points, clamped to the raster.
    fn bounds(&self, lo: DVec2, hi: DVec2) -> Option<(usize, usize, usize, usize)> {
        let x0 = lo.x.floor().max(0.0);
        let y0 = lo.y.floor().max(0.0);
        let x1 = hi.x.ceil().min(self.width as f64 - 1.0);
        let y1 = hi.y.ceil().min(self.height as f64 - 1.0);
        (x0 <= x1 && y0 <= y1).then_some((x0 as usize, y0 as usize, x1 as usize, y1 as usize))
    }

    /// Fills a triangle given in sample coordinates (x, y) with depth z, in one colour.
    fn triangle(&mut self, v: [DVec3; 3], colour: [f32; 3], id: u32) {
        let (a, b, c) = (v[0], v[1], v[2]);
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area.abs() < 1e-12 {
            return;
        }
        let lo = DVec2::new(a.x.min(b.x).min(c.x), a.y.min(b.y).min(c.y));
        let hi = DVec2::new(a.x.max(b.x).max(c.x), a.y.max(b.y).max(c.y));
        let Some((x0, y0, x1, y1)) = self.bounds(lo, hi) else { return };
        let edge = |p: DVec3, q: DVec3, x: f64, y: f64| (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
        for y in y0..=y1 {
            let py = y as f64 + 0.5;
            for x in x0..=x1 {
                let px = x as f64 + 0.5;
                let w0 = edge(b, c, px, py) / area;
                let w1 = edge(c, a, px, py) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9 {
                    continue;
                }
                let z = (w0 * a.z + w1 * b.z + w2 * c.z) as f32;
                let k = y * self.width + x;
                if z < self.depth[k] {
                    self.depth[k] = z;
                    self.colour[k] = colour;
                    self.id[k] = id;
                }
            }
        }
    }

    /// A thick depth-tested segment in sample coordinates (does not write depth).
    fn segment(&mut self, a: DVec3, b: DVec3, half_width: f64, bias: f64, colour: [f32; 3]) {
        let length = DVec2::new(b.x - a.x, b.y - a.y).length();
        let steps = (length / 0.5).ceil().max(1.0) as usize;
        let r = half_width.max(0.5);
        for s in 0..=steps {
            let p = a.lerp(b, s as f64 / steps as f64);
            let Some((x0, y0, x1, y1)) = self.bounds(DVec2::new(p.x - r, p.y - r), DVec2::new(p.x + r, p.y + r)) else {
                continue;
            };
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let d = DVec2::new(x as f64 + 0.5 - p.x, y as f64 + 0.5 - p.y);
                    let k = y * self.width + x;
                    if d.length_squared() <= r * r && (p.z - bias) as f32 <= self.depth[k] {
                        self.colour[k] = colour;
                    }
                }
            }
        }
    }

    /// Darkens samples at depth creases, depth jumps and object boundaries.
    fn outlines(&mut self, crease: f64) {
        let (w, h) = (self.width, self.height);
        let mut edge = vec![false; w * h];
        let d = |k: usize| self.depth[k] as f64;
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let k = y * w + x;
                let id = self.id[k];
                let mut hit = id != self.id[k + 1] || id != self.id[k + w];
                if !hit && id != 0 {
                    for (m, p) in [(k - 1, k + 1), (k - w, k + w)] {
                        let (dm, dk, dp) = (d(m), d(k), d(p));
                        let second = (dm + dp - 2.0 * dk).abs();
                        let slope = (dp - dm).abs();
                        // Creases and jumps, not smooth slopes: the second difference against
                        // a tolerance that grows with the slope (grazing facets).
                        if second > crease + 0.05 * slope {
                            hit = true;
                        }
                    }
                }
                if hit {
                    edge[k] = true;
                    edge[k + 1] = true;
                    edge[k + w] = true;
                }
            }
        }
        for (c, e) in self.colour.iter_mut().zip(&edge) {
            if *e {
                *c = c.map(|v| v * 0.3 + 20.0);
            }
        }
    }

    /// Box-filters the samples down to output pixels.
    fn downsample(&self, width: u32, height: u32) -> Image {
        let s = self.ss as usize;
        let mut rgb = Vec::with_capacity(3 * (width * height) as usize);
        let n = (s * s) as f32;
        for y in 0..height as usize {
            for x in 0..width as usize {
                let mut sum = [0f32; 3];
                for dy in 0..s {
                    for dx in 0..s {
                        let c = self.colour[(y * s + dy) * self.width + x * s + dx];
                        for i in 0..3 {
                            sum[i] += c[i];
                        }
                    }
                }
                rgb.extend(sum.map(|v| (v / n).round().clamp(0.0, 255.0) as u8));
            }
        }
        Image { width, height, rgb }
    }
}

/// Lambert shading from a key light (`light`, weight 0.42) and a head light (along the view,
/// weight 0.33) over an ambient 0.35, in screen coordinates; `dim` for back faces.
fn shade(colour: Rgb, normal_screen: DVec3, light: DVec3, dim: f64) -> [f32; 3] {
    let intensity = (0.35 + 0.42 * normal_screen.dot(light).max(0.0) + 0.33 * normal_screen.z.max(0.0)) * dim;
    colour.map(|c| (c as f64 * intensity).min(255.0) as f32)
}

/// Renders the scene (raster and annotations) into an RGB image.
pub fn render(scene: &Scene, view: &View) -> Result<Image, RenderError> {
    if view.width == 0 || view.height == 0 || view.supersample == 0 {
        return Err(RenderError::View("width, height and supersample must be at least 1".into()));
    }
    let forward = view.direction.normalize_or_zero();
    let right = forward.cross(view.up).normalize_or_zero();
    if forward == DVec3::ZERO || right == DVec3::ZERO || !forward.is_finite() {
        return Err(RenderError::View("the view direction must be non-zero and not parallel to up".into()));
    }
    let up = right.cross(forward);
    let cut = view.cutaway.map(|c| Cutaway { normal: c.normal.normalize_or_zero(), ..c });

    // Cut the meshes; keep the section segments.
    let mut prepared = Vec::new();
    let mut sections: Vec<(usize, [DVec3; 2])> = Vec::new();
    for (m, mesh) in scene.meshes.iter().enumerate() {
        for tri in &mesh.triangles {
            let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
            if normal == DVec3::ZERO {
                continue;
            }
            match cut.filter(|c| mesh.cut && c.normal != DVec3::ZERO) {
                Some(c) => {
                    let (parts, segment) = clip_triangle(tri, c.point, c.normal);
                    prepared.extend(parts.into_iter().map(|vertices| Prepared { vertices, normal, mesh: m }));
                    if let (Some(s), true) = (segment, mesh.section_lines) {
                        sections.push((m, s));
                    }
                }
                None => prepared.push(Prepared { vertices: *tri, normal, mesh: m }),
            }
        }
    }
    let removed = |p: DVec3| cut.is_some_and(|c| c.discs && (p - c.point).dot(c.normal) > 0.0);
    let discs: Vec<&Disc> = scene.discs.iter().filter(|d| !removed(d.centre)).collect();

    // Frame.
    let plane = |p: DVec3| DVec2::new(p.dot(right), p.dot(up));
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    let mut add = |q: DVec2, pad: f64| {
        lo = lo.min(q - pad);
        hi = hi.max(q + pad);
    };
    match view.frame {
        Some([a, b]) => {
            for k in 0..8 {
                let corner = DVec3::new(
                    if k & 1 == 0 { a.x } else { b.x },
                    if k & 2 == 0 { a.y } else { b.y },
                    if k & 4 == 0 { a.z } else { b.z },
                );
                add(plane(corner), 0.0);
            }
        }
        None => {
            for t in &prepared {
                for v in t.vertices {
                    add(plane(v), 0.0);
                }
            }
            for d in &discs {
                add(plane(d.centre), d.radius);
            }
            for l in &scene.lines {
                for p in &l.points {
                    add(plane(*p), 0.0);
                }
            }
        }
    }
    if !(lo.x.is_finite() && hi.x.is_finite()) {
        lo = DVec2::splat(-1.0);
        hi = DVec2::splat(1.0);
    }
    let (w, h) = (view.width as f64, view.height as f64);
    let title_band = title_band(scene);
    let [mt, mr, mb, ml] = view.margin;
    let avail = DVec2::new(w - ml - mr, h - mt - mb - title_band).max(DVec2::splat(1.0));
    let extent = (hi - lo).max(DVec2::splat(1e-12));
    let scale = (avail.x / extent.x).min(avail.y / extent.y);
    // Centre of the free area in pixels → the screen-plane point there.
    let box_centre = 0.5 * (lo + hi);
    let free_centre = DVec2::new(ml + 0.5 * avail.x, mt + title_band + 0.5 * avail.y);
    let centre = box_centre - DVec2::new(free_centre.x - 0.5 * w, 0.5 * h - free_centre.y) / scale;
    let proj = Projection { right, up, forward, scale, centre, width: w, height: h };

    // Raster at supersampled resolution.
    let ss = view.supersample as f64;
    let sproj = Projection { scale: scale * ss, width: w * ss, height: h * ss, ..proj };
    let mut raster = Raster::new((w * ss) as usize, (h * ss) as usize, ss, view.background);
    let light = view.light.normalize_or_zero();
    let to_sample = |p: DVec3| {
        let s = sproj.screen(p);
        DVec3::new(s.x, s.y, sproj.depth(p))
    };
    let screen_normal = |n: DVec3| DVec3::new(n.dot(right), n.dot(up), -n.dot(forward));
    for t in &prepared {
        let mut n = screen_normal(t.normal);
        let mut dim = 1.0;
        if n.z < 0.0 {
            n = -n;
            dim = 0.82;
        }
        let colour = shade(scene.meshes[t.mesh].colour, n, light, dim);
        raster.triangle(t.vertices.map(to_sample), colour, t.mesh as u32 + 1);
    }
    // Caps where the cut plane passes through a solid.
    if let Some(c) = cut.filter(|c| c.normal.dot(forward).abs() > 1e-6) {
        for (m, mesh) in scene.meshes.iter().enumerate() {
            let (Some(solid), true) = (&mesh.solid, mesh.cut) else { continue };
            let (mut slo, mut shi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
            for v in mesh.triangles.iter().flatten() {
                let s = sproj.screen(*v);
                slo = slo.min(s);
                shi = shi.max(s);
            }
            let Some((x0, y0, x1, y1)) = raster.bounds(slo, shi) else { continue };
            // A light tint of the mesh colour with dark 45° hatching, as in a section drawing.
            let fill = mesh.colour.map(|v| 0.45 * v as f32 + 0.55 * 250.0);
            let hatch = mesh.colour.map(|v| v as f32 * 0.45);
            let spacing = 8.0 * ss;
            let cap_id = (scene.meshes.len() + m) as u32 + 1;
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let q = sproj.unproject(x as f64 + 0.5, y as f64 + 0.5);
                    let on_screen = q.x * right + q.y * up;
                    let t = (c.point - on_screen).dot(c.normal) / forward.dot(c.normal);
                    let k = y * raster.width + x;
                    if (t as f32) < raster.depth[k] && solid(on_screen + t * forward) {
                        raster.depth[k] = t as f32;
                        raster.id[k] = cap_id;
                        let diagonal = (x as f64 + y as f64).rem_euclid(spacing);
                        raster.colour[k] = if diagonal < 1.4 * ss { hatch } else { fill };
                    }
                }
            }
        }
    }
    // Spheres.
    let disc_base = 2 * scene.meshes.len() as u32 + 1;
    for (k, d) in discs.iter().enumerate() {
        let c = to_sample(d.centre);
        let rp = d.radius * sproj.scale;
        let Some((x0, y0, x1, y1)) = raster.bounds(DVec2::new(c.x - rp, c.y - rp), DVec2::new(c.x + rp, c.y + rp))
        else {
            continue;
        };
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 + 0.5 - c.x, y as f64 + 0.5 - c.y);
                let q = dx * dx + dy * dy;
                if q > rp * rp {
                    continue;
                }
                let hz = (rp * rp - q).sqrt();
                let z = (c.z - hz / sproj.scale) as f32;
                let i = y * raster.width + x;
                if z < raster.depth[i] {
                    raster.depth[i] = z;
                    raster.id[i] = disc_base + k as u32;
                    raster.colour[i] = shade(d.colour, DVec3::new(dx / rp, -dy / rp, hz / rp), light, 1.0);
                }
            }
        }
    }
    if view.outlines {
        raster.outlines(0.6 / sproj.scale);
    }
    // Section lines and depth-tested polylines.
    let bias = 3.0 / sproj.scale;
    for (m, [a, b]) in &sections {
        let colour = scene.meshes[*m].colour.map(|v| v as f32 * 0.25);
        raster.segment(to_sample(*a), to_sample(*b), 1.3 * ss, bias, colour);
    }
    for l in scene.lines.iter().filter(|l| !l.on_top) {
        let colour = l.colour.map(|v| v as f32);
        for pair in l.points.windows(2) {
            raster.segment(to_sample(pair[0]), to_sample(pair[1]), 0.5 * l.width * ss, bias, colour);
        }
    }
    let mut image = raster.downsample(view.width, view.height);
    annotate(&mut image, scene, &proj)?;
    Ok(image)
}

/// Height of the title and notes band (pixels).
fn title_band(scene: &Scene) -> f64 {
    let title = if scene.title.is_some() { 40.0 } else { 0.0 };
    title + 22.0 * scene.notes.len() as f64
}

/// A pixel rectangle (x0, y0, x1, y1).
type Rect = [f64; 4];

fn overlaps(a: &Rect, b: &Rect) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

const LABEL_SIZE: f64 = 17.0;
const LINE_HEIGHT: f64 = 20.0;

/// Draws lines on top, labels, title, notes, axis legend and scale bar.
fn annotate(image: &mut Image, scene: &Scene, proj: &Projection) -> Result<(), RenderError> {
    ensure_font()?;
    let (w, h) = (image.width, image.height);
    let backend = BitMapBackend::with_buffer(&mut image.rgb, (w, h));
    let area = backend.into_drawing_area();
    let err = |e: DrawingAreaErrorKind<_>| RenderError::Draw(e.to_string());
    let font = |size: f64| (FONT_FAMILY, size).into_font();
    let rgb = |c: Rgb| RGBColor(c[0], c[1], c[2]);
    let ipt = |p: DVec2| (p.x.round() as i32, p.y.round() as i32);
    let text_size = |text: &str, size: f64| -> Result<(f64, f64), RenderError> {
        let (tw, _) = area.estimate_text_size(text, &font(size).into_text_style(&area)).map_err(err)?;
        Ok((tw as f64, size))
    };
    let mut taken: Vec<Rect> = Vec::new();

    // Title and notes.
    let mut y = 10.0;
    if let Some(title) = &scene.title {
        area.draw(&Text::new(title.clone(), (16, y as i32), font(26.0).color(&BLACK))).map_err(err)?;
        let (tw, _) = text_size(title, 26.0)?;
        taken.push([10.0, 4.0, 22.0 + tw, y + 34.0]);
        y += 40.0;
    }
    for note in &scene.notes {
        area.draw(&Text::new(note.clone(), (18, y as i32), font(16.0).color(&RGBColor(60, 60, 60)))).map_err(err)?;
        let (tw, _) = text_size(note, 16.0)?;
        taken.push([10.0, y - 2.0, 24.0 + tw, y + 20.0]);
        y += 22.0;
    }

    // Lines on top.
    for l in scene.lines.iter().filter(|l| l.on_top && l.points.len() >= 2) {
        let pts: Vec<DVec2> = l.points.iter().map(|p| proj.screen(*p)).collect();
        let style = ShapeStyle { color: rgb(l.colour).to_rgba(), filled: false, stroke_width: l.width.round() as u32 };
        area.draw(&PathElement::new(pts.iter().map(|p| ipt(*p)).collect::<Vec<_>>(), style)).map_err(err)?;
        if l.arrow {
            let (a, b) = (pts[pts.len() - 2], pts[pts.len() - 1]);
            arrow_head(&area, a, b, 6.0 + 2.0 * l.width, rgb(l.colour)).map_err(err)?;
        }
    }

    // Axis legend, bottom left.
    if scene.axes {
        let origin = DVec2::new(62.0, h as f64 - 58.0);
        taken.push([origin.x - 55.0, origin.y - 55.0, origin.x + 55.0, origin.y + 55.0]);
        let axes = [
            (DVec3::X, "x", RGBColor(200, 30, 30)),
            (DVec3::Y, "y", RGBColor(20, 150, 40)),
            (DVec3::Z, "z", RGBColor(30, 70, 210)),
        ];
        for (e, name, colour) in axes {
            let v = DVec2::new(e.dot(proj.right), -e.dot(proj.up)) * 40.0;
            let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 2 };
            let tip_text = if v.length() < 8.0 {
                // Along the line of sight: ⊙ toward the viewer, ⊗ away.
                area.draw(&Circle::new(ipt(origin), 7, style)).map_err(err)?;
                if e.dot(proj.forward) < 0.0 {
                    area.draw(&Circle::new(ipt(origin), 2, colour.filled())).map_err(err)?;
                } else {
                    for s in [-1.0, 1.0] {
                        let d = DVec2::new(4.5, 4.5 * s);
                        area.draw(&PathElement::new(vec![ipt(origin - d), ipt(origin + d)], style)).map_err(err)?;
                    }
                }
                origin + DVec2::new(10.0, 6.0)
            } else {
                let tip = origin + v;
                area.draw(&PathElement::new(vec![ipt(origin), ipt(tip)], style)).map_err(err)?;
                arrow_head(&area, origin, tip, 9.0, colour).map_err(err)?;
                tip + v.normalize() * 11.0
            };
            let style = font(17.0).color(&colour);
            area.draw(&Text::new(name, ipt(tip_text - DVec2::new(5.0, 9.0)), style)).map_err(err)?;
        }
    }

    // Scale bar, bottom right.
    if let Some((length, text)) = &scene.scale_bar {
        let px = length * proj.scale;
        let (tw, _) = text_size(text, 15.0)?;
        let right_end = w as f64 - 30.0;
        let y = h as f64 - 28.0;
        let x0 = right_end - px;
        let style = ShapeStyle { color: BLACK.to_rgba(), filled: false, stroke_width: 3 };
        area.draw(&PathElement::new(vec![ipt(DVec2::new(x0, y)), ipt(DVec2::new(right_end, y))], style))
            .map_err(err)?;
        for x in [x0, right_end] {
            let s = ShapeStyle { stroke_width: 2, ..style };
            area.draw(&PathElement::new(vec![ipt(DVec2::new(x, y - 6.0)), ipt(DVec2::new(x, y + 6.0))], s))
                .map_err(err)?;
        }
        let tx = (0.5 * (x0 + right_end) - 0.5 * tw).min(right_end - tw);
        area.draw(&Text::new(text.clone(), ipt(DVec2::new(tx, y - 26.0)), font(15.0).color(&BLACK))).map_err(err)?;
        taken.push([x0.min(tx) - 4.0, y - 30.0, right_end + 4.0, y + 8.0]);
    }

    // Labels: place greedily, each clear of the boxes already taken.
    let image_centre = DVec2::new(0.5 * w as f64, 0.5 * h as f64);
    let mut placed = Vec::new();
    for label in &scene.labels {
        let anchor = proj.screen(label.anchor);
        let lines: Vec<&str> = label.text.split('\n').collect();
        let mut text_w: f64 = 0.0;
        for l in &lines {
            text_w = text_w.max(text_size(l, LABEL_SIZE)?.0);
        }
        let text_h = LINE_HEIGHT * lines.len() as f64;
        let base = match label.toward {
            Some(t) => DVec2::new(t.x, -t.y),
            None => anchor - image_centre,
        };
        let base = if base.length() > 1e-9 { base.normalize() } else { DVec2::new(1.0, -1.0).normalize() };
        let box_at = |dir: DVec2, dist: f64| -> (DVec2, Rect) {
            let end = anchor + dir * dist;
            let x0 = if dir.x > 0.35 {
                end.x + 4.0
            } else if dir.x < -0.35 {
                end.x - 4.0 - text_w
            } else {
                end.x - 0.5 * text_w
            };
            let y0 = if dir.y > 0.35 {
                end.y + 2.0
            } else if dir.y < -0.35 {
                end.y - 2.0 - text_h
            } else {
                end.y - 0.5 * text_h
            };
            (end, [x0 - 3.0, y0 - 2.0, x0 + text_w + 3.0, y0 + text_h + 2.0])
        };
        let inside = |r: &Rect| r[0] >= 2.0 && r[1] >= 2.0 && r[2] <= w as f64 - 2.0 && r[3] <= h as f64 - 2.0;
        let mut choice = None;
        'search: for factor in [1.0, 1.4, 1.9, 2.5, 3.2, 4.0] {
            for turn in [0.0f64, 20.0, -20.0, 40.0, -40.0, 65.0, -65.0, 90.0, -90.0] {
                let dir = DVec2::from_angle(turn.to_radians()).rotate(base);
                let (end, rect) = box_at(dir, label.distance * factor);
                if inside(&rect) && !taken.iter().any(|t| overlaps(t, &rect)) {
                    choice = Some((end, rect));
                    break 'search;
                }
            }
        }
        let (end, rect) = choice.unwrap_or_else(|| box_at(base, label.distance));
        taken.push(rect);
        placed.push((anchor, end, rect, lines));
    }
    for (anchor, end, rect, lines) in &placed {
        let leader = ShapeStyle { color: RGBColor(40, 40, 40).to_rgba(), filled: false, stroke_width: 1 };
        // Leader from the anchor to the nearest point of the text box.
        let target = DVec2::new(end.x.clamp(rect[0], rect[2]), end.y.clamp(rect[1], rect[3]));
        area.draw(&PathElement::new(vec![ipt(*anchor), ipt(target)], leader)).map_err(err)?;
        area.draw(&Circle::new(ipt(*anchor), 3, RGBColor(20, 20, 20).filled())).map_err(err)?;
        area.draw(&Rectangle::new(
            [(rect[0] as i32, rect[1] as i32), (rect[2] as i32, rect[3] as i32)],
            RGBAColor(255, 255, 255, 0.82).filled(),
        ))
        .map_err(err)?;
        for (k, line) in lines.iter().enumerate() {
            let pos = DVec2::new(rect[0] + 3.0, rect[1] + 3.0 + LINE_HEIGHT * k as f64);
            area.draw(&Text::new(line.to_string(), ipt(pos), font(LABEL_SIZE).color(&BLACK))).map_err(err)?;
        }
    }
    area.present().map_err(err)?;
    Ok(())
}

/// A filled arrow head at `tip`, pointing from `from`.
fn arrow_head<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    from: DVec2,
    tip: DVec2,
    size: f64,
    colour: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let d = (tip - from).normalize_or_zero();
    if d == DVec2::ZERO {
        return Ok(());
    }
    let n = d.perp();
    let base = tip - d * size;
    let pts = [tip, base + n * 0.45 * size, base - n * 0.45 * size];
    area.draw(&Polygon::new(pts.map(|p| (p.x.round() as i32, p.y.round() as i32)).to_vec(), colour.filled()))
}

/// The image as PNG bytes (8-bit RGB). Encoded with the `png` crate at its best deflate
/// level: `plotters`' own bitmap encoder (through `image`) always compresses fast, which makes
/// hatched and shaded pictures 5–15 times larger.
pub fn png_bytes(image: &Image) -> Result<Vec<u8>, RenderError> {
    let err = |e: png::EncodingError| RenderError::Draw(format!("PNG encoding: {e}"));
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Best);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header().map_err(err)?;
    writer.write_image_data(&image.rgb).map_err(err)?;
    writer.finish().map_err(err)?;
    Ok(out)
}

/// Writes an image as PNG, atomically (a temporary file beside `path`, then renamed).
pub fn write_png(image: &Image, path: &Path) -> Result<(), RenderError> {
    let bytes = png_bytes(image)?;
    crate::output::write_atomic(path, &bytes)
        .map_err(|source| RenderError::Io { path: path.display().to_string(), source })
}

/// Renders the scene and writes it as PNG.
pub fn render_png(scene: &Scene, view: &View, path: &Path) -> Result<(), RenderError> {
    write_png(&render(scene, view)?, path)
}

// ---------------------------------------------------------------------------------------------
// Pictures of a scenario's walls.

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
                        Label::new(DVec3::new(0.0, 0.0, t1), format!("restricted exit, s = {:.1} D", (t1 - s0) / d))
                            .toward(1.0, -0.4, 60.0),
                    );
                }
                None if info.periodic_leads.is_none() => {
                    scene.labels.push(
                        Label::new(
                            DVec3::new(0.0, rb, parts.barrel_end),
                            format!("open exit, s = {:.0} D", (parts.barrel_end - s0) / d),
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
                    format!("end of the flights, s = {:.0} D", (flights_end - s0) / d),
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
                            format!("barrel end, s = {:.0} D:\npellets leave through the gap", (t1 - s0) / d),
                        )
                        .toward(1.0, 0.3, 60.0),
                    );
                }
                None => {
                    scene.labels.push(
                        Label::new(DVec3::new(0.0, 0.0, z_end), format!("open exit, s = {:.0} D", (z_end - s0) / d))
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

    fn triangle_scene() -> (Scene, View) {
        let tri: Triangle = [DVec3::new(-1.0, -1.0, 0.0), DVec3::new(1.0, -1.0, 0.0), DVec3::new(0.0, 1.0, 0.0)];
        let scene = Scene { meshes: vec![Mesh::new("t", [200, 40, 40], vec![tri])], ..Scene::default() };
        let mut view = View::new(-DVec3::Z, DVec3::Y, 200, 100);
        view.margin = [10.0; 4];
        (scene, view)
    }

    #[test]
    fn a_triangle_covers_its_pixels_and_nothing_else() {
        let (scene, view) = triangle_scene();
        let image = render(&scene, &view).expect("renders");
        assert_eq!((image.width, image.height), (200, 100));
        assert_eq!(image.rgb.len(), 200 * 100 * 3);
        // Framed in 180 × 80 px: 2 m high → 40 px/m, centred at (100, 50).
        let inside = image.pixel(100, 60);
        assert!(inside[0] > inside[1] + 50 && inside[0] > inside[2] + 50, "reddish inside, got {inside:?}");
        assert_eq!(image.pixel(5, 5), [255, 255, 255], "background in the corner");
        assert_eq!(image.pixel(60, 15), [255, 255, 255], "outside the slanted edge");
        assert_eq!(image.pixel(180, 50), [255, 255, 255], "beyond the triangle");
    }

    #[test]
    fn nearer_geometry_hides_farther_and_a_cutaway_removes_it() {
        let square = |z: f64| -> Vec<Triangle> {
            let (a, b, c, d) = (
                DVec3::new(-1.0, -1.0, z),
                DVec3::new(1.0, -1.0, z),
                DVec3::new(1.0, 1.0, z),
                DVec3::new(-1.0, 1.0, z),
            );
            vec![[a, b, c], [a, c, d]]
        };
        let scene = Scene {
            meshes: vec![
                Mesh { cut: true, ..Mesh::new("near", [0, 0, 220], square(1.0)) },
                Mesh::new("far", [0, 220, 0], square(0.0)),
            ],
            ..Scene::default()
        };
        let mut view = View::new(-DVec3::Z, DVec3::Y, 100, 100);
        let centre = render(&scene, &view).expect("renders").pixel(50, 50);
        assert!(centre[2] > 100 && centre[1] < 50, "the near (blue) square in front, got {centre:?}");
        view.cutaway = Some(Cutaway { point: DVec3::new(0.0, 0.0, 0.5), normal: DVec3::Z, discs: false });
        let centre = render(&scene, &view).expect("renders").pixel(50, 50);
        assert!(centre[1] > 100 && centre[2] < 50, "cut away: the far (green) square, got {centre:?}");
    }

    #[test]
    fn a_disc_is_shaded_and_depth_tested() {
        let tri: Triangle = [DVec3::new(-2.0, -2.0, 0.0), DVec3::new(2.0, -2.0, 0.0), DVec3::new(0.0, 2.0, 0.0)];
        let scene = Scene {
            meshes: vec![Mesh::new("t", [200, 200, 200], vec![tri])],
            discs: vec![Disc { centre: DVec3::new(0.0, 0.0, 0.5), radius: 0.5, colour: [10, 10, 10] }],
            ..Scene::default()
        };
        let mut view = View::new(-DVec3::Z, DVec3::Y, 100, 100);
        view.margin = [0.0; 4];
        // 4 m framed in 100 px: the sphere is 25 px across, centred at (50, 50).
        let image = render(&scene, &view).expect("renders");
        let c = image.pixel(50, 52);
        assert!(c[0] < 30, "the dark sphere is in front of the grey triangle, got {c:?}");
    }

    #[test]
    fn clipping_keeps_the_near_side_and_reports_the_section() {
        let tri: Triangle = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0), DVec3::new(0.0, 2.0, 0.0)];
        let (parts, segment) = clip_triangle(&tri, DVec3::new(1.0, 0.0, 0.0), DVec3::X);
        let area: f64 = parts.iter().map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()).sum();
        assert!((area - 1.5).abs() < 1e-12, "kept area {area}");
        let [a, b] = segment.expect("crosses");
        assert!((a.x - 1.0).abs() < 1e-12 && (b.x - 1.0).abs() < 1e-12);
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

    #[test]
    fn the_png_is_written_with_signature_and_size() {
        let (mut scene, view) = triangle_scene();
        scene.title = Some("one triangle".into());
        scene.labels.push(Label::new(DVec3::ZERO, "apex"));
        scene.axes = true;
        let dir = std::env::temp_dir().join(format!("screwdem-render-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("triangle.png");
        render_png(&scene, &view, &path).expect("writes");
        let bytes = std::fs::read(&path).expect("reads back");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&bytes[12..16], b"IHDR");
        let width = u32::from_be_bytes(bytes[16..20].try_into().expect("4 bytes"));
        let height = u32::from_be_bytes(bytes[20..24].try_into().expect("4 bytes"));
        assert_eq!((width, height), (200, 100));
        std::fs::remove_dir_all(&dir).expect("cleans up");
    }
}
