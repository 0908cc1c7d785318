//! `[[contact]]` tables: the normal and tangential models of a material pair.

use super::error::{KeyPath, ScenarioError};
use super::raw::*;
use super::resolve::{Ctx, Material};
use screwdem::contact::{
    ContactLaw, NormalModel, SpringDamping, SpringStiffness, TangentialModel, Unloading, damping_beta,
};

pub(super) fn contact_law(
    ctx: &Ctx,
    p: &KeyPath,
    c: &RawContact,
    a: &Material,
    b: &Material,
) -> Result<ContactLaw, ScenarioError> {
    let np = p.key("normal");
    let need = |m: &Material, what: &str, v: Option<f64>| -> Result<f64, ScenarioError> {
        v.ok_or_else(|| {
            ctx.err(
                &np.key("model"),
                format!("this model needs `{what}` on material `{}`; add it to its [[material]] table", m.name),
            )
        })
    };
    let (normal, k1, kn_linear, beta_normal) = match &c.normal {
        RawNormal::WaltonBraun { k1, restitution, k2, s } => {
            let k1 = ctx.positive(&np.key("k1"), *k1, "N/m")?;
            let unloading = match (restitution, k2, s) {
                (Some(e), None, None) => {
                    let e = ctx.restitution(&np.key("restitution"), *e)?;
                    Unloading::Constant { k2: k1 / (e * e) }
                }
                (None, Some(k2), None) => {
                    if !(*k2 >= k1 && k2.is_finite()) {
                        return Err(ctx.err(&np.key("k2"), format!("got {k2} N/m; the unloading stiffness must be ≥ k1 = {k1} N/m")));
                    }
                    Unloading::Constant { k2: *k2 }
                }
                (None, None, Some(s)) => Unloading::ForceDependent { s: ctx.non_negative(&np.key("s"), *s, "S (1/m)")? },
                _ => return Err(ctx.err(&np, "give exactly one of `restitution` (0 < e ≤ 1, K2 = K1/e²), `k2` (N/m, ≥ k1) or `s` (1/m, K2 = K1 + S·F_max)")),
            };
            (NormalModel::WaltonBraun { k1, unloading }, Some(k1), None, 0.0)
        }
        RawNormal::Hertz { restitution } => {
            let (ea, na) = (need(a, "youngs_modulus", a.youngs_modulus)?, need(a, "poisson_ratio", a.poisson_ratio)?);
            let (eb, nb) = (need(b, "youngs_modulus", b.youngs_modulus)?, need(b, "poisson_ratio", b.poisson_ratio)?);
            let e_star = 1.0 / ((1.0 - na * na) / ea + (1.0 - nb * nb) / eb);
            let e = ctx.restitution(&np.key("restitution"), restitution.unwrap_or(1.0))?;
            let beta = damping_beta(e);
            (NormalModel::Hertz { effective_modulus: e_star, beta }, None, None, beta)
        }
        RawNormal::Linear { kn, damping } => {
            let kn = ctx.positive(&np.key("kn"), *kn, "N/m")?;
            let damping = ctx.non_negative(&np.key("damping"), damping.unwrap_or(0.0), "γ_n (1/s)")?;
            (NormalModel::Linear { kn, damping }, None, Some((kn, damping)), 0.0)
        }
    };
    let tp = p.key("tangential");
    let tangential = match &c.tangential {
        None | Some(RawTangential::None {}) => TangentialModel::None,
        Some(RawTangential::Walton { friction, kt0 }) => {
            let friction = ctx.non_negative(&tp.key("friction"), *friction, "friction")?;
            let kt0 = match kt0 {
                Some(k) => ctx.positive(&tp.key("kt0"), *k, "N/m")?,
                None => {
                    let k = k1.or(kn_linear.map(|x| x.0)).ok_or_else(|| {
                        ctx.err(
                            &tp,
                            "give `kt0` (N/m): the default 2(1−ν)/(2−ν)·K1 needs a Walton–Braun or linear normal model",
                        )
                    })?;
                    let nu = match (a.poisson_ratio, b.poisson_ratio) {
                        (Some(x), Some(y)) => 0.5 * (x + y),
                        (Some(x), None) | (None, Some(x)) => x,
                        (None, None) => return Err(ctx.err(&tp, format!("give `kt0` (N/m), or `poisson_ratio` on material `{}` for the default kt0 = 2(1−ν)/(2−ν)·K1", a.name))),
                    };
                    k * 2.0 * (1.0 - nu) / (2.0 - nu)
                }
            };
            TangentialModel::Walton { kt0, friction }
        }
        Some(RawTangential::History { friction, kt, damping }) => {
            let friction = ctx.non_negative(&tp.key("friction"), *friction, "friction")?;
            let kt = match kt {
                Some(k) => ctx.positive(&tp.key("kt"), *k, "N/m")?,
                None => kn_linear.map(|x| 2.0 / 7.0 * x.0).or(k1.map(|k| 2.0 / 7.0 * k)).ok_or_else(|| {
                    ctx.err(&tp, "give `kt` (N/m): the default 2/7·kn needs a linear or Walton–Braun normal model")
                })?,
            };
            let gamma = match damping {
                Some(g) => ctx.non_negative(&tp.key("damping"), *g, "γ_t (1/s)")?,
                None => kn_linear.map_or(0.0, |x| 0.5 * x.1),
            };
            TangentialModel::History {
                stiffness: SpringStiffness::Constant { kt },
                damping: SpringDamping::Mass { gamma },
                friction,
            }
        }
        Some(RawTangential::Mindlin { friction }) => {
            let friction = ctx.non_negative(&tp.key("friction"), *friction, "friction")?;
            let (ea, na) = (need(a, "youngs_modulus", a.youngs_modulus)?, need(a, "poisson_ratio", a.poisson_ratio)?);
            let (eb, nb) = (need(b, "youngs_modulus", b.youngs_modulus)?, need(b, "poisson_ratio", b.poisson_ratio)?);
            let g_star = 1.0 / (2.0 * (2.0 - na) * (1.0 + na) / ea + 2.0 * (2.0 - nb) * (1.0 + nb) / eb);
            TangentialModel::History {
                stiffness: SpringStiffness::Mindlin { effective_shear_modulus: g_star },
                damping: SpringDamping::Restitution { beta: beta_normal },
                friction,
            }
        }
    };
    Ok(ContactLaw { normal, tangential })
}
