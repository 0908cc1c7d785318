//! Tangential (friction) force models.
//!
//! Each model receives the tangential slip increment Δs = v_t·Δt (m) of body i relative to body j
//! at the contact point, already lying in the current tangent plane, rotates its stored vector
//! into that plane, and returns the tangential force on body i (N), which opposes the
//! accumulated slip.

use super::rotate_keeping_length;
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
    #[inline(always)]
    pub fn force(&self, h: &mut TangentialHistory, input: &TangentialInput) -> DVec3 {
        match *self {
            TangentialModel::None => DVec3::ZERO,
            TangentialModel::Walton { kt0, friction } => -walton_spring(kt0, friction, input, h),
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

/// One step of Walton's incremental-slip model; returns the updated spring force S (N), which
/// it also stores in `h`.
///
/// Steps (SPEC §2): T* follows N (T* = τ·N, [`TangentialHistory::turning_ratio`]); rotate S into
/// the tangent plane keeping |S|; split Δs along and across S; detect a reversal (T* ← |S|);
/// choose k_t on the loading or unloading branch; S += k_t·Δs_∥ + k_t0·Δs_⊥; if S passed through
/// zero its direction flips (T* negated, now loading); cap |S| ≤ μN.
///
/// Written so that the stiffness does not wait for the new direction of S: with p = S − (S·n)n
/// the rotated spring's axis, the branch is the sign of Δs·p, and the stiffness fraction
/// (1 − (|S| − T*)/(μN − T*))^{1/3} = ((μN − |S|)/(μN − T*))^{1/3} while loading,
/// ((μN + |S|)/(μN + T*))^{1/3} while unloading, needs only |S| = √|S|²; the division by |p|
/// runs beside it.
#[inline(always)]
fn walton_spring(kt0: f64, friction: f64, input: &TangentialInput, h: &mut TangentialHistory) -> DVec3 {
    let (normal_force, slip, n) = (input.normal_force, input.slip, input.normal);
    let cap = friction * normal_force;
    if cap <= 0.0 {
        *h = TangentialHistory::default();
        return DVec3::ZERO;
    }
    let mut t_star = h.turning_ratio * normal_force;

    let length_sq = h.vector.length_squared();
    let axis = h.vector - h.vector.dot(n) * n;
    let axis_sq = axis.length_squared();
    // |S|, and the axis of S in the tangent plane with its squared length. A spring at rest,
    // or one left along the normal (dropped), starts along the slip, from T* = 0, loading.
    let (magnitude, axis, axis_sq) = if length_sq > 0.0 && axis_sq > 0.0 {
        (length_sq.sqrt(), axis, axis_sq)
    } else {
        let slip_sq = slip.length_squared();
        if slip_sq == 0.0 {
            h.vector = DVec3::ZERO;
            return DVec3::ZERO;
        }
        t_star = 0.0;
        h.loading = true;
        (0.0, slip, slip_sq)
    };
    let inverse_axis = 1.0 / axis_sq.sqrt();
    let slip_dot_axis = slip.dot(axis);

    let loading = slip_dot_axis >= 0.0;
    if loading != h.loading {
        t_star = magnitude;
        h.loading = loading;
    }
    let sign = if loading { 1.0 } else { -1.0 };
    let kt = kt0 * stiffness_fraction(cap - sign * magnitude, cap - sign * t_star);

    let direction = axis * inverse_axis;
    let slip_along = slip_dot_axis * inverse_axis;
    let slip_across = slip - slip_along * direction;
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

/// Walton's stiffness fraction k_t/k_t0 = (remaining/span)^{1/3}, with remaining = μN ∓ |S| and
/// span = μN ∓ T* (upper signs loading): 1 at a reversal and from rest (remaining ≥ span, no
/// root), 0 at the cap (remaining ≤ 0) or with no span left.
#[inline]
fn stiffness_fraction(remaining: f64, span: f64) -> f64 {
    if span <= 0.0 || remaining <= 0.0 {
        0.0
    } else if remaining >= span {
        1.0
    } else {
        cube_root_unit(remaining / span)
    }
}

/// ∛x for x ∈ [0, 1] to within 1e-14 relative (a few ulps): a bit-level first guess refined by
/// two Halley steps taken with one division. Several times faster than `f64::cbrt`'s portable
/// fallback, which dominated the Walton kernel.
///
/// Dividing the exponent by three gives a guess y₀ within 3.2e-2; Halley's step
/// y ← y·(y³ + 2x)/(2y³ + x) triples the correct digits (→ 2.1e-5 → 6e-15 at worst over
/// [0, 1]). Written y₁ = n/b with n = y₀(y₀³ + 2x), b = 2y₀³ + x, the second step is
/// y₂ = n·(n³ + 2x·b³)/(b·(2n³ + x·b³)): the same two steps, one division. Its terms scale as
/// x^{16/3}, so x below 2⁻¹⁵⁰ is first scaled by 2¹⁵⁰ until it is not (∛ by 2⁵⁰ each time),
/// exactly.
#[inline]
pub fn cube_root_unit(x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let (mut x, mut scale) = (x, 1.0);
    while x < TINY {
        x *= 1.0 / TINY;
        scale *= TINY_CUBE_ROOT;
    }
    let y = f64::from_bits(x.to_bits() / 3 + 0x2A9F_7893_782D_A1CE);
    let y3 = y * y * y;
    let n = y * (y3 + 2.0 * x);
    let b = 2.0 * y3 + x;
    let (n3, b3) = (n * n * n, b * b * b);
    scale * (n * (n3 + 2.0 * x * b3) / (b * (2.0 * n3 + x * b3)))
}

/// 2⁻¹⁵⁰, below which [`cube_root_unit`] scales its argument, and its cube root 2⁻⁵⁰.
const TINY: f64 = f64::from_bits((1023 - 150) << 52);
const TINY_CUBE_ROOT: f64 = f64::from_bits((1023 - 50) << 52);

#[cfg(test)]
mod tests {
    use super::{TangentialHistory, TangentialInput, TangentialModel, cube_root_unit};
    use glam::DVec3;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// Counts of the paths the reference law took, so that a comparison shows what it covered.
    #[derive(Default)]
    struct Paths {
        from_rest: usize,
        reversals: usize,
        flips: usize,
        capped: usize,
        unloading: usize,
    }

    /// Walton's step as SPEC §2 lists it, literally: rotate S keeping |S| (two roots), split the
    /// slip along and across S, reverse, k_t = k_t0·(1 − (|S| − T*)/(μN − T*))^{1/3} loading or
    /// k_t0·(1 − (T* − |S|)/(μN + T*))^{1/3} unloading by `f64::cbrt`, S += k_t·Δs_∥ + k_t0·Δs_⊥,
    /// flip through zero, cap. Returns S and how far k_t·|Δs_∥| may be off by this form's own
    /// rounding: 1 − (|S| − T*)/(μN − T*) loses up to a few ulps of 1 near the cap, which the
    /// cube root there turns into a relative error of k_t far above 1e-12 (the ratio form the
    /// law uses keeps the digits).
    fn reference_step(
        kt0: f64,
        mu: f64,
        input: &TangentialInput,
        h: &mut TangentialHistory,
        paths: &mut Paths,
    ) -> (DVec3, f64) {
        let (n, slip, normal_force) = (input.normal, input.slip, input.normal_force);
        let cap = mu * normal_force;
        if cap <= 0.0 {
            *h = TangentialHistory::default();
            return (DVec3::ZERO, 0.0);
        }
        let mut t_star = h.turning_ratio * normal_force;
        let projected = h.vector - h.vector.dot(n) * n;
        let (magnitude, direction) = if h.vector.length() > 0.0 && projected.length() > 0.0 {
            (h.vector.length(), projected / projected.length())
        } else {
            h.vector = DVec3::ZERO;
            if slip.length() == 0.0 {
                return (DVec3::ZERO, 0.0);
            }
            paths.from_rest += 1;
            t_star = 0.0;
            h.loading = true;
            (0.0, slip / slip.length())
        };
        let slip_along = slip.dot(direction);
        let slip_across = slip - slip_along * direction;
        let loading = slip_along >= 0.0;
        if loading != h.loading {
            paths.reversals += 1;
            t_star = magnitude;
            h.loading = loading;
        }
        let (span, reached) =
            if loading { (cap - t_star, magnitude - t_star) } else { (cap + t_star, t_star - magnitude) };
        paths.unloading += usize::from(!loading);
        let base = if span > 0.0 { 1.0 - reached / span } else { 0.0 };
        let base = base.clamp(0.0, 1.0);
        let kt = kt0 * base.cbrt();
        let rounding = kt0 * slip_along.abs() * ((base + 1e-15).min(1.0).cbrt() - (base - 1e-15).max(0.0).cbrt());
        let along = magnitude + kt * slip_along;
        if along < 0.0 {
            paths.flips += 1;
            t_star = -t_star;
            h.loading = true;
        }
        h.turning_ratio = t_star / normal_force;
        let mut spring = along * direction + kt0 * slip_across;
        if spring.length() > cap {
            paths.capped += 1;
            spring *= cap / spring.length();
        }
        h.vector = spring;
        (spring, rounding)
    }

    /// The Walton law as written for speed takes the step the literal step list takes, from the
    /// same history, to 1e-12 of μN + |S| beyond the literal form's own rounding near the cap
    /// (the turning point and the branch too), at every step of
    /// 200 contacts of 2,000 steps each with a turning normal, a normal force that wanders (and
    /// sometimes vanishes) and slips that keep their direction for a while, reverse, turn and
    /// now and then slide. Step by step, not two trajectories: near the cap the cube root
    /// amplifies a last-digit difference of its argument, so trajectories drift apart by far
    /// more than either step's rounding.
    #[test]
    fn walton_law_follows_the_literal_step_list() {
        let (kt0, mu) = (7.0e4, 0.3);
        let model = TangentialModel::Walton { kt0, friction: mu };
        let mut rng = Pcg64::seed_from_u64(7);
        let mut paths = Paths::default();
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let mut fast = TangentialHistory::default();
            let mut normal = DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 1.0).normalize();
            let mut normal_force: f64 = rng.random_range(0.1..2.0);
            let mut heading = DVec3::X;
            for _ in 0..2000 {
                let turn =
                    DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                normal = (normal + 0.02 * turn).normalize();
                normal_force = if rng.random_bool(0.002) {
                    0.0
                } else {
                    (normal_force.max(0.05) * rng.random_range(0.97..1.03)).min(3.0)
                };
                if rng.random_bool(0.05) {
                    heading = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                }
                let size = mu * normal_force.max(0.05) / kt0 * if rng.random_bool(0.05) { 2.0 } else { 0.05 };
                let raw = heading * size + 0.2 * size * turn;
                let slip = raw - raw.dot(normal) * normal;
                let input = TangentialInput {
                    normal,
                    slip,
                    velocity: slip / 1e-5,
                    normal_force,
                    overlap: 1e-5,
                    m_eff: 1e-5,
                    r_eff: 1e-3,
                };
                let mut reference = fast;
                let (spring, rounding) = reference_step(kt0, mu, &input, &mut reference, &mut paths);
                let expected = -spring;
                let force = model.force(&mut fast, &input);
                let scale = mu * normal_force + expected.length();
                let difference = (force - expected).length();
                assert!(difference <= 1e-12 * scale + rounding, "{difference:e} apart, {rounding:e} from rounding");
                if scale > 0.0 && rounding < 1e-14 * scale {
                    worst = worst.max(difference / scale);
                }
                assert_eq!(fast.loading, reference.loading, "branch differs");
                assert!(
                    (fast.turning_ratio - reference.turning_ratio).abs()
                        <= 1e-12 * (mu + reference.turning_ratio.abs())
                );
                assert_eq!(-force, fast.vector, "the stored spring is the force's opposite");
            }
        }
        assert!(worst <= 1e-14, "worst difference {worst:e} of μN + |S| away from the cap");
        let Paths { from_rest, reversals, flips, capped, unloading } = paths;
        assert!(
            from_rest > 200 && reversals > 1000 && flips > 100 && capped > 1000 && unloading > 10_000,
            "paths covered: {from_rest} from rest, {reversals} reversals, {flips} flips, {capped} capped, {unloading} unloading"
        );
    }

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
