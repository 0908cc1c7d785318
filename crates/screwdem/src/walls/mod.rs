//! Walls: analytic surfaces that particles collide with.
//!
//! A wall is a [`WallGeometry`] defined in its own body frame, plus an optional rigid rotation
//! about a fixed axis. Rotation only advances a phase angle: particle positions are mapped into
//! the body frame, the geometry answers there, and normals and contact points are mapped back.
//! A helical screw flight is just another geometry.

pub mod housing;
pub mod mesh;
mod plane;
mod polygon;
mod revolution;
pub mod screw;

pub use housing::{Housing, HousingDimensions};
pub use plane::Plane;
pub use polygon::Polygon;
pub use revolution::{Revolution, Side};
pub use screw::{Screw, ScrewDimensions};

use crate::particles::MaterialId;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// Largest number of surface features of one wall a single sphere may touch at once
/// (for example a screw's root and flank in the corner between them).
pub const MAX_FEATURES: usize = 3;

/// The closest point of one surface feature of a wall to a sphere centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceContact {
    /// Which feature of the wall (face, edge, …); contact history is kept per feature.
    pub feature: u32,
    /// Signed distance from the sphere centre to the surface along `normal` (m); negative when
    /// the centre has crossed to the wall's solid side.
    pub distance: f64,
    /// Unit normal pointing from the surface toward the sphere centre (the valid side).
    pub normal: DVec3,
}

/// Fixed-capacity list of surface contacts returned by a geometry query.
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactBuf {
    items: [Option<SurfaceContact>; MAX_FEATURES],
    len: usize,
}

impl ContactBuf {
    /// Adds a contact; contacts beyond [`MAX_FEATURES`] keep the closest ones.
    #[inline]
    pub fn push(&mut self, c: SurfaceContact) {
        if self.len < MAX_FEATURES {
            self.items[self.len] = Some(c);
            self.len += 1;
            return;
        }
        let (worst, worst_distance) = self
            .iter()
            .enumerate()
            .map(|(k, s)| (k, s.distance))
            .fold((0, f64::NEG_INFINITY), |acc, x| if x.1 > acc.1 { x } else { acc });
        if c.distance < worst_distance {
            self.items[worst] = Some(c);
        }
    }

    /// Number of contacts held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The contacts held.
    pub fn iter(&self) -> impl Iterator<Item = &SurfaceContact> {
        self.items[..self.len].iter().flatten()
    }
}

/// Surface geometry in the wall's body frame.
pub trait WallGeometry: Send + Sync + std::fmt::Debug {
    /// Appends to `out` every surface feature whose signed distance to `p` is below `reach` (m).
    fn contacts(&self, p: DVec3, reach: f64, out: &mut ContactBuf);

    /// Upper bound of the speed (m/s) at which the surface moves through space when the wall
    /// spins at `rate` (rad/s) about `axis` through `origin`; 0 when the surface is invariant
    /// under that rotation (a cylinder spinning about its own axis). `None` when unbounded.
    fn sweep_speed(&self, origin: DVec3, axis: DVec3, rate: f64) -> Option<f64>;

    /// Short human-readable kind ("plane", "cylinder", …).
    fn kind(&self) -> &'static str;

    /// True when a particle centre at `p` (body frame) has left the space this wall encloses,
    /// or entered the solid it bounds: the particle has escaped and is removed as lost.
    /// Walls that enclose nothing keep the default (never).
    fn escaped(&self, _p: DVec3) -> bool {
        false
    }

    /// Whether `feature` conducts heat at the wall's fixed temperature (all features by
    /// default; the feed housing heats only the barrel, not the throat and hopper).
    fn heated(&self, _feature: u32) -> bool {
        true
    }
}

/// Rigid rotation of a wall about a fixed axis at a constant rate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rotation {
    /// A point on the axis (m).
    pub origin: DVec3,
    /// Unit axis direction; positive rates turn counter-clockwise about it.
    pub axis: DVec3,
    /// Angular rate Ω (rad/s).
    pub rate: f64,
}

/// Rigid translation of a wall at a constant velocity during a time window; the wall stays
/// where the window left it outside it. Displacement d(t) = v·(clamp(t, from, until) − from).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Translation {
    /// Velocity v (m/s) while moving.
    pub velocity: DVec3,
    /// Start of the motion (s).
    pub from: f64,
    /// End of the motion (s), > `from` (may be infinite).
    pub until: f64,
}

impl Translation {
    /// Displacement d(t) (m) from the wall's position as given.
    pub fn displacement(&self, t: f64) -> DVec3 {
        self.velocity * (t.clamp(self.from, self.until) - self.from)
    }

    /// Velocity (m/s) at time `t`: v inside [from, until), zero outside.
    pub fn velocity_at(&self, t: f64) -> DVec3 {
        if t >= self.from && t < self.until { self.velocity } else { DVec3::ZERO }
    }
}

/// A wall: geometry, material, motion, optional fixed temperature and an activity window.
#[derive(Debug)]
pub struct Wall {
    /// Name used in messages and outputs.
    pub name: String,
    pub geometry: Box<dyn WallGeometry>,
    pub material: MaterialId,
    pub rotation: Option<Rotation>,
    /// Translation of the whole wall (rotation axis included), applied after the rotation.
    pub translation: Option<Translation>,
    /// Fixed wall temperature (K), or `None` for adiabatic.
    pub temperature: Option<f64>,
    /// The wall acts from this time (s) …
    pub active_from: f64,
    /// … until this time (s).
    pub active_until: f64,
}

/// Where a wall is at one instant: its rotation angle, its displacement and whether it acts.
/// A body-frame point b is at world point x = o + d + R·(b − o), with o the rotation origin,
/// R the rotation and d the translation's displacement.
#[derive(Clone, Copy, Debug)]
pub struct WallPose {
    /// Rotation taking world vectors into the body frame.
    to_body: DQuat,
    /// Rotation taking body vectors into the world frame.
    to_world: DQuat,
    origin: DVec3,
    omega: DVec3,
    /// Displacement d of the translation so far (m).
    shift: DVec3,
    /// Translation velocity now (m/s).
    velocity: DVec3,
    pub active: bool,
}

impl WallPose {
    /// Velocity of the wall material at world point `x` (m/s): Ω × (x − o − d) + v.
    #[inline]
    pub fn velocity_at(&self, x: DVec3) -> DVec3 {
        self.omega.cross(x - self.origin - self.shift) + self.velocity
    }

    /// The point about which wall torques are reported: the rotation origin (the world origin
    /// for a wall that does not rotate), carried along by the translation.
    pub fn origin(&self) -> DVec3 {
        self.origin + self.shift
    }

    /// The body-frame point under world point `x`: b = o + R⁻¹·(x − o − d).
    #[inline]
    pub fn to_body_point(&self, x: DVec3) -> DVec3 {
        self.origin + self.to_body * (x - self.origin - self.shift)
    }

    /// The world point of body-frame point `b`: x = o + d + R·(b − o).
    pub fn to_world_point(&self, b: DVec3) -> DVec3 {
        self.origin + self.shift + self.to_world * (b - self.origin)
    }
}

/// A wall contact in the world frame.
#[derive(Clone, Copy, Debug)]
pub struct WorldContact {
    pub feature: u32,
    /// Overlap α = R − distance (m).
    pub overlap: f64,
    /// Unit normal from the wall toward the particle.
    pub normal: DVec3,
    /// Closest point on the surface (m).
    pub point: DVec3,
}

impl Wall {
    /// A static wall active for the whole run.
    pub fn fixed(name: impl Into<String>, geometry: Box<dyn WallGeometry>, material: MaterialId) -> Self {
        Self {
            name: name.into(),
            geometry,
            material,
            rotation: None,
            translation: None,
            temperature: None,
            active_from: f64::NEG_INFINITY,
            active_until: f64::INFINITY,
        }
    }

    /// Rotation angle (rad) at time `t` (s).
    pub fn phase(&self, t: f64) -> f64 {
        self.rotation.map_or(0.0, |r| r.rate * t)
    }

    /// The wall's pose at time `t` (s).
    pub fn pose(&self, t: f64) -> WallPose {
        let active = t >= self.active_from && t < self.active_until;
        let (shift, velocity) =
            self.translation.map_or((DVec3::ZERO, DVec3::ZERO), |m| (m.displacement(t), m.velocity_at(t)));
        let (to_world, origin, omega) = match self.rotation {
            Some(r) => (DQuat::from_axis_angle(r.axis, r.rate * t), r.origin, r.axis * r.rate),
            None => (DQuat::IDENTITY, DVec3::ZERO, DVec3::ZERO),
        };
        WallPose { to_body: to_world.inverse(), to_world, origin, omega, shift, velocity, active }
    }

    /// True when a particle centre at world point `p` has escaped through this wall
    /// (see [`WallGeometry::escaped`]).
    pub fn escaped(&self, pose: &WallPose, p: DVec3) -> bool {
        pose.active && self.geometry.escaped(pose.to_body_point(p))
    }

    /// Upper bound of the wall surface's speed (m/s), for the neighbour-list trigger: the
    /// rotation's bound plus the translation speed |v|.
    pub fn sweep_speed(&self) -> Option<f64> {
        let turning = match self.rotation {
            Some(r) => self.geometry.sweep_speed(r.origin, r.axis, r.rate)?,
            None => 0.0,
        };
        Some(turning + self.translation.map_or(0.0, |m| m.velocity.length()))
    }

    /// Contacts of a sphere of radius `radius` centred at `p` (world frame) with surface
    /// features closer than `radius + margin`, in the world frame.
    pub fn contacts_at(&self, pose: &WallPose, p: DVec3, radius: f64, margin: f64, mut each: impl FnMut(WorldContact)) {
        let body = pose.to_body_point(p);
        let mut buf = ContactBuf::default();
        self.geometry.contacts(body, radius + margin, &mut buf);
        for c in buf.iter() {
            let normal = pose.to_world * c.normal;
            each(WorldContact {
                feature: c.feature,
                overlap: radius - c.distance,
                normal,
                point: p - c.distance * normal,
            });
        }
    }
}

/// An orthonormal pair (u, v) perpendicular to the unit vector `n`.
pub fn perpendicular_basis(n: DVec3) -> (DVec3, DVec3) {
    let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = n.cross(helper).normalize();
    (u, n.cross(u))
}
