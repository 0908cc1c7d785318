//! Contact heat conduction (Vargas & McCarthy 2001; the paper's §2.4): heat flows only through
//! contacts, q = H·(T_j − T_i) into body i, with conductance H = 2·k·a for a contact of radius a
//! between bodies of conductivity k (for two conductivities, k is their harmonic mean
//! 2·k₁·k₂/(k₁ + k₂)). A sphere on a wall at fixed temperature uses the sphere's own k.
//! Each particle's temperature is uniform: m·c_p·dT/dt = Σ q.
//!
//! Heat may be conducted every few steps only ([`HeatModel::interval`]): the flows of one such
//! step stand for the whole interval, T += Σq·(interval·Δt)/(m·c_p). The contacts' motion does
//! not depend on the temperatures, so the trajectories stay the same bit for bit; the
//! temperatures differ by the sampling of contacts shorter than the interval (unbiased: a
//! contact is seen with odds of its duration over the interval, and then counts for the whole
//! interval) and by O(interval·Δt/τ) in the explicit step, τ = m·c_p/H being hundreds of seconds
//! for polymer pellets (REFERENCES.md §B).

use serde::{Deserialize, Serialize};
use std::num::NonZeroU64;

/// How the contact radius a is computed from the overlap α.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactRadius {
    /// The paper's eq. 24, a = √(2·α·R − α²), with R the sphere radius against a wall and
    /// R = 2·R* (the radius, for equal spheres) between two spheres.
    Paper,
    /// The exact radius of the circle where the two spheres (or sphere and plane) intersect.
    Intersection,
}

/// Thermal properties of a material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Thermal {
    /// Thermal conductivity k (W/(m·K)).
    pub conductivity: f64,
    /// Specific heat capacity c_p (J/(kg·K)).
    pub heat_capacity: f64,
}

/// Heat conduction settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeatModel {
    pub contact_radius: ContactRadius,
    /// Thermal properties per material index.
    pub materials: Vec<Thermal>,
    /// Heat is conducted at the steps whose number is a multiple of this (1: every step), each
    /// standing for `interval` steps.
    pub interval: NonZeroU64,
}

impl HeatModel {
    /// Whether heat is conducted at step number `step` (a multiple of the interval).
    #[inline]
    pub fn conducts_at(&self, step: u64) -> bool {
        step.is_multiple_of(self.interval.get())
    }

    /// The time (s) that one conducting step stands for: the interval times the step `dt` (s).
    #[inline]
    pub fn interval_time(&self, dt: f64) -> f64 {
        self.interval.get() as f64 * dt
    }

    /// Conductance H = 2·k·a (W/K) of a pair of materials `a`, `b` touching with radius `radius`.
    #[inline]
    pub fn pair_conductance(&self, a: u16, b: u16, radius: f64) -> f64 {
        let (ka, kb) = (self.materials[a as usize].conductivity, self.materials[b as usize].conductivity);
        // The harmonic mean of one conductivity is that conductivity: no division.
        let k = if ka == kb {
            ka
        } else if ka + kb > 0.0 {
            2.0 * ka * kb / (ka + kb)
        } else {
            0.0
        };
        2.0 * k * radius
    }

    /// Conductance H = 2·k·a (W/K) of a particle of material `a` on a wall.
    #[inline]
    pub fn wall_conductance(&self, a: u16, radius: f64) -> f64 {
        2.0 * self.materials[a as usize].conductivity * radius
    }

    /// Contact radius (m) of two spheres of radii `ri`, `rj` at centre distance `d` (overlap
    /// α = ri + rj − d).
    #[inline]
    pub fn pair_radius(&self, ri: f64, rj: f64, d: f64) -> f64 {
        let overlap = ri + rj - d;
        match self.contact_radius {
            ContactRadius::Paper => {
                // R = 2·R*, which for equal spheres is their radius (no division).
                let r = if ri == rj { ri } else { 2.0 * ri * rj / (ri + rj) };
                (2.0 * overlap * r - overlap * overlap).max(0.0).sqrt()
            }
            ContactRadius::Intersection => {
                // Distance from centre i to the plane of the intersection circle.
                let x = (d * d + ri * ri - rj * rj) / (2.0 * d);
                (ri * ri - x * x).max(0.0).sqrt()
            }
        }
    }

    /// Contact radius (m) of a sphere of radius `r` overlapping a wall by `overlap`: the
    /// sphere–plane circle √(2αR − α²) in both modes.
    #[inline]
    pub fn wall_radius(&self, r: f64, overlap: f64) -> f64 {
        (2.0 * overlap * r - overlap * overlap).max(0.0).sqrt()
    }
}
