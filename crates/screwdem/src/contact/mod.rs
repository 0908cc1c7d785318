//! Contact laws: a normal and a tangential sub-model per material pair, the same law for
//! pellet–pellet and pellet–wall contacts, with the per-contact history they need.

pub mod heat;
pub mod normal;
pub mod tangential;

pub use normal::{NormalModel, Unloading, damping_beta};
pub use tangential::{SpringDamping, SpringStiffness, TangentialHistory, TangentialInput, TangentialModel};

use crate::particles::MaterialId;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The contact law of one material pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    pub normal: NormalModel,
    pub tangential: TangentialModel,
}

/// History carried by one contact from step to step, dropped when the contact ends. Of a
/// particle pair it is seen from body i: the tangential vector is a force or displacement of
/// body i relative to body j.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactHistory {
    /// Largest overlap reached in this contact, α_max (m).
    pub max_overlap: f64,
    /// Tangential model state.
    pub tangential: TangentialHistory,
}

impl ContactHistory {
    /// The same contact's history seen from its other body: the tangential vector changes
    /// sign; α_max, the turning-point ratio (signed along the vector) and the loading flag do
    /// not.
    #[must_use]
    pub fn seen_from_other_body(self) -> Self {
        let mut h = self;
        h.tangential.vector = -h.tangential.vector;
        h
    }
}

/// Geometry and kinematics of one contact, as seen from body i.
#[derive(Clone, Copy, Debug)]
pub struct ContactPoint {
    /// Unit normal from body j (or the wall) toward body i.
    pub normal: DVec3,
    /// Overlap α (m), positive in contact.
    pub overlap: f64,
    /// Velocity of body i relative to body j at the contact point (m/s).
    pub relative_velocity: DVec3,
    /// Reduced mass m* (kg).
    pub m_eff: f64,
    /// Reduced radius R* (m).
    pub r_eff: f64,
}

/// Result of a contact evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Normal force magnitude N (N), positive = repulsive.
    pub normal: f64,
    /// Tangential force on body i (N).
    pub tangential: DVec3,
}

impl ContactForce {
    /// Total force on body i (N).
    #[inline]
    pub fn total(&self, normal: DVec3) -> DVec3 {
        self.normal * normal + self.tangential
    }
}

impl ContactLaw {
    /// Evaluates the contact force on body i and advances the history by one step of `dt` (s).
    ///
    /// The tangential model first rotates its stored vector into the current tangent plane
    /// keeping its length; the slip increment is the tangential relative velocity times `dt`.
    #[inline(always)]
    pub fn evaluate(&self, c: &ContactPoint, history: &mut ContactHistory, dt: f64) -> ContactForce {
        let n = c.normal;
        let approach_speed = -c.relative_velocity.dot(n);
        let normal = self.normal.force(c.overlap, approach_speed, &mut history.max_overlap, c.m_eff, c.r_eff);
        if matches!(self.tangential, TangentialModel::None) {
            return ContactForce { normal, tangential: DVec3::ZERO };
        }
        let v_t = c.relative_velocity + approach_speed * n;
        let input = TangentialInput {
            normal: n,
            slip: v_t * dt,
            velocity: v_t,
            normal_force: normal,
            overlap: c.overlap,
            m_eff: c.m_eff,
            r_eff: c.r_eff,
        };
        let tangential = self.tangential.force(&mut history.tangential, &input);
        ContactForce { normal, tangential }
    }

    /// Duration (s) of a head-on collision at approach speed `speed` (m/s) between bodies of
    /// reduced mass `m_eff` and radius `r_eff`, ignoring gravity.
    ///
    /// Walton–Braun: (π/2)(√(m*/K1) + √(m*/K2)); linear spring: π/√(k/m* − γ²/4);
    /// Hertz: 2.9432·α_max/v with α_max = (15·m*·v²/(16·E*·√R*))^{2/5} (elastic value).
    pub fn contact_duration(&self, m_eff: f64, r_eff: f64, speed: f64) -> f64 {
        match self.normal {
            NormalModel::WaltonBraun { k1, unloading } => {
                let max_overlap = speed * (m_eff / k1).sqrt();
                let k2 = unloading.k2(k1, max_overlap);
                0.5 * PI * ((m_eff / k1).sqrt() + (m_eff / k2).sqrt())
            }
            NormalModel::Linear { kn, damping } => {
                let omega2 = kn / m_eff - 0.25 * damping * damping;
                if omega2 > 0.0 { PI / omega2.sqrt() } else { f64::INFINITY }
            }
            NormalModel::Hertz { effective_modulus, .. } => {
                let max_overlap = hertz_max_overlap(effective_modulus, m_eff, r_eff, speed);
                HERTZ_DURATION_FACTOR * max_overlap / speed
            }
        }
    }

    /// Largest stable leapfrog step (s) for this law: Δt < 2/ω_max, where ω_max² is the largest
    /// of k_n/m* (normal) and 3.5·k_t/m* (tangential with rolling, 1/m_t = 1/m* + R²/I = 3.5/m*),
    /// at the overlap reached by a head-on impact at `speed` (m/s).
    pub fn stability_limit(&self, m_eff: f64, r_eff: f64, speed: f64) -> f64 {
        let overlap = match self.normal {
            NormalModel::Hertz { effective_modulus, .. } => hertz_max_overlap(effective_modulus, m_eff, r_eff, speed),
            NormalModel::WaltonBraun { k1, .. } => speed * (m_eff / k1).sqrt(),
            NormalModel::Linear { kn, .. } => speed * (m_eff / kn).sqrt(),
        };
        let kn = self.normal.max_stiffness(overlap, r_eff);
        let kt = 3.5 * self.tangential.max_stiffness(overlap, r_eff);
        2.0 * (m_eff / kn.max(kt)).sqrt()
    }
}

/// Hertz contact time t_c = 2.9432·α_max/v for an elastic head-on impact (Johnson 1985, §11.4).
pub const HERTZ_DURATION_FACTOR: f64 = 2.943_21;

/// Maximum Hertz overlap α_max = (15·m*·v²/(16·E*·√R*))^{2/5} (m).
pub fn hertz_max_overlap(effective_modulus: f64, m_eff: f64, r_eff: f64, speed: f64) -> f64 {
    (15.0 * m_eff * speed * speed / (16.0 * effective_modulus * r_eff.sqrt())).powf(0.4)
}

/// Rotates `v` into the plane normal to the unit vector `n`, keeping its length:
/// v ← p·√(|v|²/|p|²) with p = v − (v·n)n, one square root and one division (set to zero when
/// `v` is zero or parallel to `n`).
#[inline]
pub fn rotate_keeping_length(v: &mut DVec3, n: DVec3) {
    let length_sq = v.length_squared();
    if length_sq == 0.0 {
        return;
    }
    let projected = *v - v.dot(n) * n;
    let projected_sq = projected.length_squared();
    *v = if projected_sq > 0.0 { projected * (length_sq / projected_sq).sqrt() } else { DVec3::ZERO };
}

/// The contact laws of every material pair, symmetric in the pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LawTable {
    materials: usize,
    laws: Vec<Option<ContactLaw>>,
}

impl LawTable {
    /// An empty table for `materials` materials.
    pub fn new(materials: usize) -> Self {
        Self { materials, laws: vec![None; materials * materials] }
    }

    /// Number of materials.
    pub fn materials(&self) -> usize {
        self.materials
    }

    /// Sets the law of pair (a, b) and (b, a).
    pub fn set(&mut self, a: MaterialId, b: MaterialId, law: ContactLaw) {
        let (a, b) = (a as usize, b as usize);
        self.laws[a * self.materials + b] = Some(law);
        self.laws[b * self.materials + a] = Some(law);
    }

    /// The law of pair (a, b), if one was set.
    #[inline]
    pub fn get(&self, a: MaterialId, b: MaterialId) -> Option<&ContactLaw> {
        self.laws[a as usize * self.materials + b as usize].as_ref()
    }

    /// The law of pair (a, b); panics if none was set (the scenario validation guarantees one).
    #[inline]
    pub fn law(&self, a: MaterialId, b: MaterialId) -> &ContactLaw {
        self.get(a, b).expect("contact law of a material pair missing after validation")
    }
}

#[cfg(test)]
mod tests {
    use super::rotate_keeping_length;
    use glam::DVec3;

    /// The rotated vector lies in the plane, keeps its length and points along the projection
    /// p = v − (v·n)n (to 1e-15 of its length, against p/|p|·|v| with two roots); a vector along
    /// the normal and the zero vector become zero.
    #[test]
    fn rotating_keeping_length_points_along_the_projection() {
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            let t = k as f64;
            let v = DVec3::new((1.3 * t).sin(), (0.7 * t + 1.0).cos(), (2.9 * t).sin() * 1.7) * (1.0 + t * 1e-3);
            let n = DVec3::new((0.31 * t).cos(), (0.53 * t).sin(), 0.4).normalize();
            let projected = v - v.dot(n) * n;
            let expected = projected / projected.length() * v.length();
            let mut b = v;
            rotate_keeping_length(&mut b, n);
            worst = worst.max((expected - b).length() / v.length());
            assert!(b.dot(n).abs() <= 1e-14 * v.length(), "not in the plane: {b} against {n}");
            assert!((b.length() - v.length()).abs() <= 1e-14 * v.length());
        }
        assert!(worst <= 1e-15, "worst relative difference {worst:e}");
        for v in [DVec3::ZERO, DVec3::new(0.0, 0.0, 2.5)] {
            let mut b = v;
            rotate_keeping_length(&mut b, DVec3::Z);
            assert_eq!(b, DVec3::ZERO);
        }
    }
}
