//! Tangential (friction) force models.
//!
//! Each model receives the tangential slip increment Δs = v_t·Δt (m) of body i relative to body j
//! at the contact point, already lying in the current tangent plane, rotates its stored vector
//! into that plane, and returns the tangential force on body i (N), which opposes the
//! accumulated slip.

use super::{rotate_into_plane, rotate_keeping_length};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Per-contact tangential history.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TangentialHistory {
    /// Walton: the tangential spring force S (N), the force on body i being −S.
    /// Linear/Mindlin history: the accumulated tangential displacement ξ (m).
    pub vector: DVec3,
    /// Walton: the turning-point force T* (signed along the current direction of `vector`)
    /// relative to the normal force, τ = T*/N. Storing the ratio makes T* = τ·N follow the
    /// normal force as it changes, the model's T* ← T*·N/N_old applied at every step, without
    /// keeping N_old.
    pub turning_ratio: f64,
    /// Walton: whether |S| was growing at the previous step.
    pub loading: bool,
}

/// How the stiffness of a history spring is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum SpringStiffness {
    /// Constant k_t (N/m).
    Constant { kt: f64 },
    /// Mindlin no-slip stiffness k_t = 8·G*·a with a = √(R*·α); `effective_shear_modulus` is G*
    /// (Pa), 1/G* = 2(2−ν₁)(1+ν₁)/E₁ + 2(2−ν₂)(1+ν₂)/E₂.
    Mindlin { effective_shear_modulus: f64 },
}

/// How a history spring is damped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum SpringDamping {
    /// F_d = −m*·γ_t·v_t with γ_t in 1/s (LAMMPS `gammat`).
    Mass { gamma: f64 },
    /// F_d = −γ·v_t with γ = −2·√(5/6)·β·√(k_t·m*), β from the restitution (EDEM/LIGGGHTS).
    Restitution { beta: f64 },
}

/// A tangential force law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum TangentialModel {
    /// No tangential force (frictionless).
    None,
    /// Walton's incremental-slip model (Walton & Braun 1986; Walton 1993), the tangential
    /// analogue of Mindlin–Deresiewicz in the Thornton–Yin form:
    /// k_t = k_t0·(1 − (|S| − T*)/(μN − T*))^{1/3} while |S| grows,
    /// k_t = k_t0·(1 − (T* − |S|)/(μN + T*))^{1/3} while it falls, T* set to |S| at each
    /// reversal; S += k_t·Δs_∥ + k_t0·Δs_⊥; |S| ≤ μN. Under monotonic loading from rest,
    /// S(s) = μN·[1 − (1 − 2·k_t0·s/(3μN))^{3/2}], gross slip at s = 1.5·μN/k_t0.
    Walton { kt0: f64, friction: f64 },
    /// A history spring with Coulomb cap (LAMMPS/LIGGGHTS `tangential_history`):
    /// ξ += Δs, F_t = −(k_t·ξ + damping), |F_t| ≤ μ·N (ξ rescaled to match when sliding).
    History { stiffness: SpringStiffness, damping: SpringDamping, friction: f64 },
}

/// Inputs of a tangential evaluation beyond the history.
#[derive(Clone, Copy, Debug)]
pub struct TangentialInput {
    /// Unit contact normal (from body j or the wall toward body i); the tangent plane is normal
    /// to it.
    pub normal: DVec3,
    /// Slip increment Δs = v_t·Δt in the tangent plane (m).
    pub slip: DVec3,
    /// Tangential relative velocity v_t (m/s).
    pub velocity: DVec3,
    /// Normal force N (N).
    pub normal_force: f64,
    /// Overlap α (m).
    pub overlap: f64,
    /// Reduced mass m* (kg).
    pub m_eff: f64,
    /// Reduced radius R* (m).
    pub r_eff: f64,
}

impl TangentialModel {
    /// Friction coefficient μ.
    pub fn friction(&self) -> f64 {
        match *self {
            TangentialModel::None => 0.0,
            TangentialModel::Walton { friction, .. } | TangentialModel::History { friction, .. } => friction,
        }
    }

    /// Largest tangential stiffness (N/m) at overlap `overlap`, for time-step limits.
    pub fn max_stiffness(&self, overlap: f64, r_eff: f64) -> f64 {
        match *self {
            TangentialModel::None => 0.0,
            TangentialModel::Walton { kt0, .. } => kt0,
            TangentialModel::History { stiffness, .. } => stiffness.at(overlap, r_eff),
        }
    }

    /// Tangential force on body i (N), after rotating `h.vector` into the tangent plane normal
    /// to `input.normal` keeping its length.
    #[inline]
    pub fn force(&self, h: &mut TangentialHistory, input: &TangentialInput) -> DVec3 {
        match *self {
            TangentialModel::None => DVec3::ZERO,
            TangentialModel::Walton { kt0, friction } => {
                let spring = rotate_into_plane(&mut h.vector, input.normal);
                -walton_spring(kt0, friction, input, spring, h)
            }
            TangentialModel::History { stiffness, damping, friction } => {
                rotate_keeping_length(&mut h.vector, input.normal);
                let kt = stiffness.at(input.overlap, input.r_eff);
                h.vector += input.slip;
                let damping_force = match damping {
                    SpringDamping::Mass { gamma } => input.m_eff * gamma * input.velocity,
                    SpringDamping::Restitution { beta } => {
                        -2.0 * (5.0f64 / 6.0).sqrt() * beta * (kt * input.m_eff).sqrt() * input.velocity
                    }
                };
                let mut f = -(kt * h.vector + damping_force);
                let cap = friction * input.normal_force.max(0.0);
                // Compared squared: the square root only for a sliding contact.
                if f.length_squared() > cap * cap {
                    let magnitude = f.length();
                    f = if magnitude > 0.0 { f * (cap / magnitude) } else { DVec3::ZERO };
                    h.vector = if kt > 0.0 { -(f + damping_force) / kt } else { DVec3::ZERO };
                }
                f
            }
        }
    }
}

impl SpringStiffness {
    /// k_t (N/m) at overlap α.
    #[inline]
    pub fn at(&self, overlap: f64, r_eff: f64) -> f64 {
        match *self {
            SpringStiffness::Constant { kt } => kt,
            SpringStiffness::Mindlin { effective_shear_modulus } => {
                8.0 * effective_shear_modulus * (r_eff * overlap.max(0.0)).sqrt()
            }
        }
    }
}

/// One step of Walton's incremental-slip model; returns the updated spring force S (N).
/// `spring` is |S| and the unit direction of S after its rotation into the tangent plane
/// ([`rotate_into_plane`]).
///
/// Steps (SPEC §2): T* follows N (T* = τ·N, [`TangentialHistory::turning_ratio`]); split Δs
/// along and across S; detect a reversal (T* ← |S|); choose k_t on the loading or unloading
/// branch; S += k_t·Δs_∥ + k_t0·Δs_⊥; if S passed through zero its direction flips (T* negated,
/// now loading); cap |S| ≤ μN.
#[inline]
fn walton_spring(
    kt0: f64,
    friction: f64,
    input: &TangentialInput,
    (magnitude, spring_direction): (f64, DVec3),
    h: &mut TangentialHistory,
) -> DVec3 {
    let (normal_force, slip) = (input.normal_force, input.slip);
    let cap = friction * normal_force;
    if cap <= 0.0 {
        *h = TangentialHistory::default();
        return DVec3::ZERO;
    }
    let mut t_star = h.turning_ratio * normal_force;

    let direction = if magnitude > 0.0 {
        spring_direction
    } else {
        let slip_length = slip.length();
        if slip_length == 0.0 {
            return h.vector;
        }
        t_star = 0.0;
        h.loading = true;
        slip * (1.0 / slip_length)
    };
    let slip_along = slip.dot(direction);
    let slip_across = slip - slip_along * direction;

    let loading = slip_along >= 0.0;
    if loading != h.loading {
        t_star = magnitude;
        h.loading = loading;
    }
    let base = if loading {
        let span = cap - t_star;
        if span > 0.0 { 1.0 - (magnitude - t_star) / span } else { 0.0 }
    } else {
        let span = cap + t_star;
        if span > 0.0 { 1.0 - (t_star - magnitude) / span } else { 0.0 }
    };
    // At a reversal (|S| = T*) and from rest the branch starts at full stiffness: no root.
    let kt = if base >= 1.0 { kt0 } else { kt0 * cube_root_unit(base.max(0.0)) };

    let along = magnitude + kt * slip_along;
    if along < 0.0 {
        // The force passed through zero: it now points the other way and grows again.
        t_star = -t_star;
        h.loading = true;
    }
    h.turning_ratio = t_star / normal_force;
    let mut spring = along * direction + kt0 * slip_across;
    // Compared squared: the square root only for a contact at gross slip.
    if spring.length_squared() > cap * cap {
        spring *= cap / spring.length();
    }
    h.vector = spring;
    spring
}

/// ∛x for x ∈ [0, 1] to within 1e-14 relative (a few tens of ulps): a bit-level first guess
/// refined by two Halley steps. Several times faster than `f64::cbrt`'s portable fallback,
/// which dominated the Walton kernel; the stiffness it scales needs nowhere near full
/// precision, and a third step (to the last ulp) would add a division to every sticking
/// contact's chain of dependent operations.
#[inline]
pub fn cube_root_unit(x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    // Dividing the exponent by three gives a guess within a few per cent; Halley's steps
    // y ← y·(y³ + 2x)/(2y³ + x) triple the correct digits each (3.2e-2 → 2.1e-5 → 6e-15 at
    // worst over [0, 1]).
    let bits = x.to_bits();
    let mut y = f64::from_bits(bits / 3 + 0x2A9F_7893_782D_A1CE);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::cube_root_unit;

    /// Agrees with `f64::cbrt` to 1e-14 relative over [0, 1], including tiny values (two
    /// Halley steps reach 6e-15 at worst; one reaches only 2e-5).
    #[test]
    fn cube_root_matches_std() {
        let mut worst: f64 = 0.0;
        for k in 0..=100_000 {
            let x = (k as f64 / 100_000.0).powi(3) * 0.999 + 1e-300 * (k % 7) as f64;
            let exact = x.cbrt();
            let err = if exact > 0.0 { (cube_root_unit(x) - exact).abs() / exact } else { cube_root_unit(x) };
            worst = worst.max(err);
        }
        for x in [1e-12, 1e-30, 1e-200, 0.125, 1.0] {
            assert!((cube_root_unit(x) - f64::cbrt(x)).abs() <= 1e-14 * f64::cbrt(x), "x = {x}");
        }
        assert!(worst < 1e-14, "worst relative error {worst:e}");
    }
}
