//! The screw: root cylinder plus helical flight(s), analytic in the screw's own frame.
//!
//! Frame: the screw axis is the body z axis through the origin. Flight k (of `starts`) has its
//! centre helix z = C·θ + z₀ + k·L/p, C = L/(2π) (a right-handed helix for L > 0); its flanks are
//! the helicoids z = C·θ + z₀ + k·L/p ± b/2 for R_s ≤ r ≤ R_f, where b is the axial flight width,
//! R_s the root radius and R_f = R_b − δ the flight tip radius; the land is the cylinder r = R_f
//! between the flanks, and the two helical edges are where flanks meet the land.
//!
//! A right-handed flight conveys toward +z when the screw turns clockwise seen from +z
//! (negative rate about +z): turning by Δθ is the same as shifting the flight by −C·Δθ along z.
//! The flank on the downstream side of a flight (normal toward +z) pushes the pellets: it is the
//! **advancing** face (feature [`ADVANCING`]); the flank on the upstream side of the next flight
//! is the **retreating** face ([`RETREATING`]).
//!
//! Distances are exact: for a point at radius ρ and axial offset w from a flank (measured at the
//! point's own angle), the closest flank point lies at angle ψ + φ where φ minimises
//! ρ²·sin²φ + (w − Cφ)² (radial lines rule the helicoid, so r = ρ·cos φ); φ comes from a few
//! Newton steps on ½ρ²·sin 2φ + C²φ − Cw = 0. When ρ·cos φ exceeds R_f the closest point is on
//! the helical edge instead (r = R_f, Newton on R_f·ρ·sin φ + C²φ − Cw = 0).
//!
//! The screw ends in a flat face at z = end (feature [`END`]): the cross-section there, the root
//! disk r ≤ R_s and the flight's annular sector R_s ≤ r ≤ R_f, |u(θ, end)| ≤ b/2. A point beyond
//! the end touches only that face or its edges, never the flights' continuation.

use super::{ContactBuf, SurfaceContact, WallGeometry};
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// Feature id of the root cylinder.
pub const ROOT: u32 = 0;
/// Feature id of the advancing flank (downstream face of a flight, with its half of the land and edge).
pub const ADVANCING: u32 = 1;
/// Feature id of the retreating flank (upstream face of a flight, with its half of the land and edge).
pub const RETREATING: u32 = 2;
/// Feature id of the end face: the screw's cross-section (root and flights) at its end z = end,
/// with its edges.
pub const END: u32 = 3;

/// Most Newton iterations for the closest flank point.
const NEWTON_STEPS: usize = 6;
/// A Newton step below this (rad) ends the iteration: near the flank |g''/(2g')| ≤ 1, so the
/// error left is below the step's square, 10⁻¹⁶ rad (10⁻¹⁸ m at the flight radius).
const NEWTON_TOLERANCE: f64 = 1e-8;

/// Newton's method for a root of g from φ₀, with `g_and_slope(φ)` = (g(φ), g′(φ)): at most
/// [`NEWTON_STEPS`] steps, ending after the first below [`NEWTON_TOLERANCE`]. From the
/// linearised start a point within reach of a flank (|φ| ≲ 0.1) takes two or three.
#[inline(always)]
fn newton(mut phi: f64, g_and_slope: impl Fn(f64) -> (f64, f64)) -> f64 {
    for _ in 0..NEWTON_STEPS {
        let (g, slope) = g_and_slope(phi);
        let step = g / slope;
        phi -= step;
        if step.abs() <= NEWTON_TOLERANCE {
            break;
        }
    }
    phi
}

/// Dimensions of a screw (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScrewDimensions {
    /// Root radius R_s = R_b − H.
    pub root_radius: f64,
    /// Flight tip radius R_f = R_b − δ.
    pub flight_radius: f64,
    /// Lead L_s (axial advance of one flight per turn).
    pub lead: f64,
    /// Axial flight width b = e / cos φ_b.
    pub axial_flight_width: f64,
    /// Number of flight starts p.
    pub starts: u32,
    /// Axial offset z₀ of flight 0's centre helix at θ = 0.
    pub phase_offset: f64,
    /// Axial extent of root and flights.
    pub start: f64,
    pub end: f64,
}

/// Why dimensions do not make a screw.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScrewError {
    #[error("root radius {root} m must be positive and below the flight radius {flight} m")]
    Radii { root: f64, flight: f64 },
    #[error("lead must be positive, got {0} m")]
    Lead(f64),
    #[error("the axial flight width {width} m must be positive and below the flight pitch L/p = {pitch} m")]
    Width { width: f64, pitch: f64 },
    #[error("at least one flight start is needed")]
    Starts,
    #[error("the screw's axial range must have start < end (got {0} m and {1} m)")]
    Range(f64, f64),
}

/// The screw geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Screw {
    dims: ScrewDimensions,
    /// C = L/(2π).
    c: f64,
    /// Flight pitch L/p.
    pitch: f64,
    /// R_s/√(R_s² + C²), the axial-gap-to-distance bound of the flanks.
    cull_factor: f64,
}

impl Screw {
    /// Validates the dimensions.
    pub fn new(dims: ScrewDimensions) -> Result<Self, ScrewError> {
        let d = dims;
        if !(d.root_radius > 0.0 && d.root_radius < d.flight_radius) {
            return Err(ScrewError::Radii { root: d.root_radius, flight: d.flight_radius });
        }
        if !(d.lead > 0.0 && d.lead.is_finite()) {
            return Err(ScrewError::Lead(d.lead));
        }
        if d.starts == 0 {
            return Err(ScrewError::Starts);
        }
        let pitch = d.lead / d.starts as f64;
        if !(d.axial_flight_width > 0.0 && d.axial_flight_width < pitch) {
            return Err(ScrewError::Width { width: d.axial_flight_width, pitch });
        }
        if !(d.start < d.end) {
            return Err(ScrewError::Range(d.start, d.end));
        }
        let c = d.lead / (2.0 * PI);
        let cull_factor = d.root_radius / (d.root_radius * d.root_radius + c * c).sqrt();
        Ok(Self { dims, c, pitch, cull_factor })
    }

    /// The dimensions.
    pub fn dimensions(&self) -> &ScrewDimensions {
        &self.dims
    }

    /// C = L/(2π) (m/rad).
    pub fn helix_constant(&self) -> f64 {
        self.c
    }

    /// Axial offset u ∈ [−pitch/2, pitch/2) of the point (angle ψ, axial z) from the centre
    /// helix of the nearest flight, measured along z at the same angle.
    #[inline]
    pub fn axial_offset(&self, psi: f64, z: f64) -> f64 {
        let raw = z - self.c * psi - self.dims.phase_offset;
        raw - self.pitch * (raw / self.pitch).round()
    }

    /// Normalised cross-channel position x* ∈ [0, 1] of a point in the channel, from the
    /// advancing face (0) to the retreating face (1), measured axially at the point's angle;
    /// `None` over a flight.
    pub fn cross_channel(&self, p: DVec3) -> Option<f64> {
        let u = self.axial_offset(p.y.atan2(p.x), p.z);
        let half = 0.5 * self.dims.axial_flight_width;
        let mut from_advancing = (u - half).rem_euclid(self.pitch);
        let width = self.pitch - self.dims.axial_flight_width;
        // Round-off in the offset must not push a point on a face over the flight: a point on
        // the advancing face may wrap to just below the pitch, one on the retreating face land
        // just beyond the width.
        let eps = 1e-12 * self.pitch;
        if from_advancing > self.pitch - eps {
            from_advancing -= self.pitch;
        }
        (-eps..=width + eps).contains(&from_advancing).then(|| (from_advancing / width).clamp(0.0, 1.0))
    }

    /// Distance (m) and outward normal from the end face to a point `p` beyond it (p.z > end).
    ///
    /// The closest point lies in the plane z = end: p's own projection when that lies on the
    /// cross-section (inside the root disk, or on the flight's sector), the flight's tip arc
    /// when p is beyond it at an angle of the sector, else the nearer of the root disk's rim and
    /// the nearer radial end edge of the flight, at angle ψ + (u ∓ b/2)/C where the flank meets
    /// the end plane (u(ψ', end) = u(ψ, end) − C·(ψ' − ψ)).
    fn end_face(&self, p: DVec3) -> (f64, DVec3) {
        let d = &self.dims;
        let xy = p.truncate();
        let rho = xy.length();
        let closest = if rho <= d.root_radius {
            xy
        } else {
            let psi = xy.y.atan2(xy.x);
            let u = self.axial_offset(psi, d.end);
            let half = 0.5 * d.axial_flight_width;
            if u.abs() <= half {
                xy * (rho.min(d.flight_radius) / rho)
            } else {
                let (s, c) = (psi + (u - half.copysign(u)) / self.c).sin_cos();
                let e = DVec2::new(c, s);
                let edge = e * xy.dot(e).clamp(d.root_radius, d.flight_radius);
                let rim = xy * (d.root_radius / rho);
                if xy.distance_squared(edge) < xy.distance_squared(rim) { edge } else { rim }
            }
        };
        let delta = p - closest.extend(d.end);
        let distance = delta.length();
        (distance, delta / distance)
    }

    /// Closest point on the flank or its edge of the nearest flight, for a point at radius
    /// `rho` in the radial direction `e_r` = (cos ψ, sin ψ, 0) with axial offset `w` from the
    /// flank. Returns (signed distance, outward normal) where `side` = +1 for an advancing flank
    /// (solid toward −z), −1 for a retreating one.
    #[inline]
    fn flank(&self, p: DVec3, rho: f64, e_r: DVec3, w: f64, side: f64) -> (f64, DVec3) {
        let c = self.c;
        let c2 = c * c;
        let rho2 = rho * rho;
        // Closest point on the full helicoid (radial line at angle ψ + φ).
        let mut phi = newton(c * w / (rho2 + c2), |phi| {
            let (s2, c2phi) = (2.0 * phi).sin_cos();
            (0.5 * rho2 * s2 + c2 * phi - c * w, rho2 * c2phi + c2)
        });
        let (mut sin_phi, mut cos_phi) = phi.sin_cos();
        let r = rho * cos_phi;
        let (r_edge, on_face) = if r > self.dims.flight_radius {
            (self.dims.flight_radius, false)
        } else if r < self.dims.root_radius {
            (self.dims.root_radius, false)
        } else {
            (r, true)
        };
        if !on_face {
            // Closest point on the helical edge at radius r_edge.
            let k = r_edge * rho;
            phi = newton(c * w / (k + c2), |phi| {
                let (s, co) = phi.sin_cos();
                (k * s + c2 * phi - c * w, k * co + c2)
            });
            (sin_phi, cos_phi) = phi.sin_cos();
        }
        // sin and cos of θ = ψ + φ by the addition formulas.
        let (s, co) = (e_r.y * cos_phi + e_r.x * sin_phi, e_r.x * cos_phi - e_r.y * sin_phi);
        let q = DVec3::new(r_edge * co, r_edge * s, p.z - (w - c * phi));
        if on_face {
            let n = side * DVec3::new(c * s, -c * co, r_edge) / (r_edge * r_edge + c2).sqrt();
            ((p - q).dot(n), n)
        } else {
            let d = p - q;
            let dist = d.length();
            // An edge contact from inside the flight (penetrated) points back out through the flank.
            let n = if dist > 0.0 { d / dist } else { side * DVec3::Z };
            let sign = if w * side >= 0.0 { 1.0 } else { -1.0 };
            (sign * dist, sign * n)
        }
    }
}

impl WallGeometry for Screw {
    fn contacts(&self, p: DVec3, reach: f64, out: &mut ContactBuf) {
        let d = &self.dims;
        if p.z < d.start - reach || p.z > d.end + reach {
            return;
        }
        // Every feature lies within r ≤ R_f, so a centre at radius ρ is at least ρ − R_f from
        // the screw: a pellet in the hopper or the throat is left at once.
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        if rho - d.flight_radius >= reach {
            return;
        }
        if p.z > d.end {
            let (distance, normal) = self.end_face(p);
            if distance < reach {
                out.push(SurfaceContact { feature: END, distance, normal });
            }
            return;
        }
        let psi = p.y.atan2(p.x);
        let u = self.axial_offset(psi, p.z);
        let half = 0.5 * d.axial_flight_width;
        let e_r = if rho > 0.0 { DVec3::new(p.x / rho, p.y / rho, 0.0) } else { DVec3::X };
        if u.abs() > half {
            let root_distance = rho - d.root_radius;
            if root_distance < reach {
                out.push(SurfaceContact { feature: ROOT, distance: root_distance, normal: e_r });
            }
        }
        let (side, feature) = if u >= 0.0 { (1.0, ADVANCING) } else { (-1.0, RETREATING) };
        if u.abs() <= half && rho >= d.flight_radius {
            let land = rho - d.flight_radius;
            if land < reach {
                out.push(SurfaceContact { feature, distance: land, normal: e_r });
            }
            return;
        }
        let w = u - side * half;
        // Cull: the flank z = Cθ + const has slope |∇z| = C/r ≤ C/R_s on R_s ≤ r ≤ R_f, so a point
        // at axial gap w is at least |w|·R_s/√(R_s² + C²) from it. Only a point in the channel
        // (w on the pellet side, w·side > 0) can be culled: one inside the flight has a negative
        // signed distance, below any reach, however deep it is.
        let lower_bound = w.abs() * self.cull_factor;
        if w * side > 0.0 && lower_bound >= reach {
            return;
        }
        let (mut distance, mut normal) = self.flank(p, rho, e_r, w, side);
        if u.abs() <= half && rho - d.flight_radius > distance {
            // Inside the flight: leave through the land when it is nearer than the flank.
            distance = rho - d.flight_radius;
            normal = e_r;
        }
        if distance < reach {
            out.push(SurfaceContact { feature, distance, normal });
        }
    }

    fn sweep_speed(&self, origin: DVec3, axis: DVec3, rate: f64) -> Option<f64> {
        // Turning about its own axis by Δθ shifts the flight by C·Δθ along z; the root is invariant;
        // the end face's radial edges sweep across the end plane at up to R_f per radian.
        let coaxial = axis.cross(DVec3::Z).length() < 1e-12 && origin.truncate().length() < 1e-12;
        if coaxial {
            Some(rate.abs() * self.c.max(self.dims.flight_radius))
        } else {
            Some(
                rate.abs()
                    * (self.dims.flight_radius + origin.length() + self.dims.start.abs().max(self.dims.end.abs())),
            )
        }
    }

    fn kind(&self) -> &'static str {
        "screw"
    }

    fn escaped(&self, p: DVec3) -> bool {
        let d = &self.dims;
        if p.z < d.start || p.z > d.end {
            return false;
        }
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        rho < d.root_radius
            || (rho < d.flight_radius && self.axial_offset(p.y.atan2(p.x), p.z).abs() < 0.5 * d.axial_flight_width)
    }
}
