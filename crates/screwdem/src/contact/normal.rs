//! Normal contact force models.
//!
//! All models take the overlap α (m, > 0 in contact) and the approach speed
//! v_n = −(v_rel · n) (m/s, positive when the bodies move toward each other) and return the
//! magnitude of the normal force on body i along n (N, positive = repulsive).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the Walton–Braun unloading stiffness K2 is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Unloading {
    /// Constant K2 (N/m); K2 = K1/e² gives a constant coefficient of restitution e.
    Constant { k2: f64 },
    /// K2 = K1 + S·F_max, with F_max = K1·α_max the largest force reached in this contact;
    /// S in 1/m. Restitution then falls with impact speed: e = (1 + S·α_max)^(−1/2).
    ForceDependent { s: f64 },
}

/// A normal force law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum NormalModel {
    /// Walton & Braun (1986) partially latching spring:
    /// F = min(K1·α, max(0, K2·(α − α0))), α0 = α_max·(1 − K1/K2).
    /// Loading follows K1; unloading and reloading follow the K2 line through α0.
    WaltonBraun { k1: f64, unloading: Unloading },
    /// Hertz elastic force with the viscous damping used by EDEM and LIGGGHTS:
    /// F = 4/3·E*·√(R*)·α^{3/2} + γ_n·v_n, γ_n = −2·√(5/6)·β·√(S_n·m*),
    /// S_n = 2·E*·√(R*·α), β = ln e / √(ln²e + π²).
    /// `effective_modulus` is E* (Pa) with 1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂.
    Hertz { effective_modulus: f64, beta: f64 },
    /// Linear spring–dashpot (LAMMPS `gran/hooke`): F = k_n·α + m*·γ_n·v_n.
    /// `damping` is γ_n (1/s). As in LAMMPS the force is not clamped, so the dashpot may pull
    /// briefly at the end of a contact.
    Linear { kn: f64, damping: f64 },
}

impl Unloading {
    /// Unloading stiffness K2 (N/m) for a contact that reached `max_overlap` (m).
    pub fn k2(&self, k1: f64, max_overlap: f64) -> f64 {
        match *self {
            Unloading::Constant { k2 } => k2,
            Unloading::ForceDependent { s } => k1 + s * k1 * max_overlap,
        }
    }
}

/// β = ln e / √(ln²e + π²), the damping ratio parameter of a restitution coefficient e ∈ (0, 1].
pub fn damping_beta(restitution: f64) -> f64 {
    let ln_e = restitution.ln();
    ln_e / (ln_e * ln_e + PI * PI).sqrt()
}

impl NormalModel {
    /// Normal force (N) for overlap `overlap` (m) and approach speed `approach_speed` (m/s).
    ///
    /// `max_overlap` is the contact's history: the largest overlap reached so far (used by
    /// Walton–Braun only; updated here). `m_eff` is the reduced mass m* (kg), `r_eff` the reduced
    /// radius R* (m).
    #[inline]
    pub fn force(&self, overlap: f64, approach_speed: f64, max_overlap: &mut f64, m_eff: f64, r_eff: f64) -> f64 {
        match *self {
            NormalModel::WaltonBraun { k1, unloading } => {
                if overlap > *max_overlap {
                    *max_overlap = overlap;
                }
                // K2·(α − α0) written without the division in α0: K2·(α − α_max) + K1·α_max.
                let k2 = unloading.k2(k1, *max_overlap);
                let unloading_force = k2 * (overlap - *max_overlap) + k1 * *max_overlap;
                (k1 * overlap).min(unloading_force.max(0.0))
            }
            NormalModel::Hertz { effective_modulus, beta } => {
                let sqrt_ra = (r_eff * overlap).sqrt();
                let elastic = 4.0 / 3.0 * effective_modulus * sqrt_ra * overlap;
                let stiffness = 2.0 * effective_modulus * sqrt_ra;
                let gamma = -2.0 * (5.0f64 / 6.0).sqrt() * beta * (stiffness * m_eff).sqrt();
                elastic + gamma * approach_speed
            }
            NormalModel::Linear { kn, damping } => kn * overlap + m_eff * damping * approach_speed,
        }
    }

    /// Largest tangent stiffness dF/dα (N/m) the model reaches for a contact of reduced mass and
    /// radius at overlap `overlap`; used for time-step limits.
    pub fn max_stiffness(&self, overlap: f64, r_eff: f64) -> f64 {
        match *self {
            NormalModel::WaltonBraun { k1, unloading } => unloading.k2(k1, overlap),
            NormalModel::Hertz { effective_modulus, .. } => 2.0 * effective_modulus * (r_eff * overlap).sqrt(),
            NormalModel::Linear { kn, .. } => kn,
        }
    }
}
