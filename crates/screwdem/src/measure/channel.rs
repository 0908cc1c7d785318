//! Channel coordinates of a pellet in a screw channel (SPEC §3).
//!
//! The screw turns about the world z axis through the origin; at rotation angle ϕ its body
//! frame is the world frame turned by ϕ about +z. For a point at radius r and world angle θ,
//! with C = L_s/(2π):
//! - down-channel unit vector (along the helix toward the exit):
//!   d = (−r sin θ, r cos θ, C)/√(r² + C²);
//! - cross-channel unit vector (normal to the flanks, from the advancing toward the retreating
//!   face): n = (C sin θ, −C cos θ, r)/√(r² + C²);
//! - x* ∈ [0, 1]: axial position across the channel from the advancing face, at the point's
//!   angle ([`Screw::cross_channel`]); y* = (r − R_s)/(R_f − R_s) from root to flight tip.
//!
//! Velocities are resolved in the lab frame (barrel at rest) and in the screw frame, where the
//! screw is at rest: v_screw = v − ω ẑ × x.

use crate::walls::Screw;
use glam::DVec3;

/// The screw channel at one instant.
#[derive(Clone, Copy, Debug)]
pub struct ChannelFrame {
    screw: Screw,
    /// Rotation angle ϕ of the body frame about +z (rad).
    angle: f64,
    /// Rotation rate ω about +z (rad/s).
    rate: f64,
}

/// Where a pellet is in the channel and how it moves there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelPoint {
    /// Cross-channel position x* ∈ [0, 1] from the advancing face.
    pub x_star: f64,
    /// Depth position y* from root (0) to flight tip (1); above 1 in a flight clearance.
    pub y_star: f64,
    /// Velocity components in the lab frame (m/s): (cross-channel, down-channel).
    pub lab: (f64, f64),
    /// The same in the screw frame.
    pub screw: (f64, f64),
}

impl ChannelFrame {
    /// The channel of `screw` turned by `angle` (rad) about +z, turning at `rate` (rad/s).
    pub fn new(screw: Screw, angle: f64, rate: f64) -> Self {
        Self { screw, angle, rate }
    }

    /// Down- and cross-channel unit vectors at world point `x` (see the module docs).
    pub fn directions(&self, x: DVec3) -> (DVec3, DVec3) {
        let c = self.screw.helix_constant();
        let r = x.truncate().length();
        let (s, co) = (x.y / r, x.x / r);
        let norm = (r * r + c * c).sqrt();
        let down = DVec3::new(-r * s, r * co, c) / norm;
        let cross = DVec3::new(c * s, -c * co, r) / norm;
        (down, cross)
    }

    /// x* of world point `x`, `None` over a flight or on the axis.
    pub fn cross_channel(&self, x: DVec3) -> Option<f64> {
        if x.truncate().length() == 0.0 {
            return None;
        }
        let (s, c) = (-self.angle).sin_cos();
        let body = DVec3::new(c * x.x - s * x.y, s * x.x + c * x.y, x.z);
        self.screw.cross_channel(body)
    }

    /// Channel coordinates and velocity components of a pellet at `x` moving at `v`; `None`
    /// over a flight, on the axis, or outside the screw's axial range.
    pub fn locate(&self, x: DVec3, v: DVec3) -> Option<ChannelPoint> {
        let dims = self.screw.dimensions();
        if x.z < dims.start || x.z > dims.end {
            return None;
        }
        let x_star = self.cross_channel(x)?;
        let r = x.truncate().length();
        let y_star = (r - dims.root_radius) / (dims.flight_radius - dims.root_radius);
        let (down, cross) = self.directions(x);
        let v_screw = v - DVec3::new(-self.rate * x.y, self.rate * x.x, 0.0);
        Some(ChannelPoint {
            x_star,
            y_star,
            lab: (v.dot(cross), v.dot(down)),
            screw: (v_screw.dot(cross), v_screw.dot(down)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walls::ScrewDimensions;
    use std::f64::consts::PI;

    fn paper_screw() -> Screw {
        Screw::new(ScrewDimensions {
            root_radius: 0.0254 - 0.01016,
            flight_radius: 0.0254,
            lead: 0.0508,
            axial_flight_width: 0.00508 / (0.0508 / (PI * 0.0508)).atan().cos(),
            starts: 1,
            phase_offset: 0.0,
            start: -0.0508,
            end: 0.3,
        })
        .unwrap()
    }

    /// A pellet carried round with the screw has no screw-frame velocity; in the lab frame its
    /// cross-channel speed is ω·r·sin φ(r) and its down-channel speed −ω·r·cos φ(r) for the
    /// conveying (clockwise, ω < 0) sense.
    #[test]
    fn co_rotating_pellet_is_at_rest_in_the_screw_frame() {
        let omega = -2.0 * PI * 100.0 / 60.0;
        let frame = ChannelFrame::new(paper_screw(), 0.7, omega);
        let c = 0.0508 / (2.0 * PI);
        let mut located = 0;
        for k in 0..40 {
            let (theta, z, r) = (0.37 * k as f64 - 7.0, 0.003 * k as f64, 0.016 + 0.0002 * k as f64);
            let x = DVec3::new(r * f64::cos(theta), r * f64::sin(theta), z);
            let v = DVec3::new(-omega * x.y, omega * x.x, 0.0);
            let Some(p) = frame.locate(x, v) else { continue };
            located += 1;
            assert!(p.screw.0.abs() < 1e-14 && p.screw.1.abs() < 1e-14, "{p:?}");
            let phi = (c / r).atan();
            assert!((p.lab.0 - (-omega) * r * phi.sin()).abs() < 1e-12, "{p:?}");
            assert!((p.lab.1 - omega * r * phi.cos()).abs() < 1e-12, "{p:?}");
            assert!((p.y_star - (r - 0.01524) / 0.01016).abs() < 1e-12);
        }
        assert!(located > 30, "most points lie in the channel: {located}");
    }

    /// The directions are orthonormal, the cross direction is the flank normal, and the down
    /// direction follows the helix toward +z.
    #[test]
    fn directions_follow_the_helix() {
        let frame = ChannelFrame::new(paper_screw(), 0.0, 0.0);
        let c = 0.0508 / (2.0 * PI);
        for theta in [0.0, 1.0, 2.5, -1.2] {
            let r = 0.022;
            let x = DVec3::new(r * f64::cos(theta), r * f64::sin(theta), 0.03);
            let (d, n) = frame.directions(x);
            assert!((d.length() - 1.0).abs() < 1e-14 && (n.length() - 1.0).abs() < 1e-14);
            assert!(d.dot(n).abs() < 1e-14 && d.z > 0.0 && n.z > 0.0);
            // A small step along the helix z = Cθ + const at radius r is parallel to d.
            let h = 1e-6;
            let step = DVec3::new(r * f64::cos(theta + h), r * f64::sin(theta + h), 0.03 + c * h) - x;
            assert!(step.normalize().dot(d) > 1.0 - 1e-9);
        }
    }

    /// x* rises from the advancing face to the retreating face along z at a fixed angle, and a
    /// point fixed in the turning body keeps its x* whatever the angle.
    #[test]
    fn cross_channel_position_moves_with_the_screw() {
        let screw = paper_screw();
        let c = screw.helix_constant();
        let b = screw.dimensions().axial_flight_width;
        let width = 0.0508 - b;
        let at_rest = ChannelFrame::new(screw, 0.0, 0.0);
        // Flight 0's centre helix is z = Cθ at the body angle θ; its advancing face is b/2 above.
        let theta: f64 = 0.4;
        let point = |z: f64| DVec3::new(0.02 * theta.cos(), 0.02 * theta.sin(), z);
        for frac in [0.1, 0.5, 0.9] {
            let z = c * theta + 0.5 * b + frac * width;
            assert!((at_rest.cross_channel(point(z)).unwrap() - frac).abs() < 1e-9);
        }
        assert_eq!(at_rest.cross_channel(point(c * theta)), None, "over the flight");
        let angle = 1.1;
        let turned = ChannelFrame::new(screw, angle, 0.0);
        let (s, co) = angle.sin_cos();
        let body = point(c * theta + 0.5 * b + 0.3 * width);
        let world = DVec3::new(co * body.x - s * body.y, s * body.x + co * body.y, body.z);
        assert!((turned.cross_channel(world).unwrap() - 0.3).abs() < 1e-9);
    }
}
