//! `[[wall]]` tables: shapes, rotation, temperature and activity window.

use super::error::{KeyPath, ScenarioError};
use super::messages::did_you_mean;
use super::raw::*;
use super::resolve::{CELSIUS_TO_KELVIN, Ctx, WallShape, WallSpec};
use screwdem::DVec3;
use screwdem::particles::MaterialId;
use screwdem::walls::{Plane, Polygon, Revolution, Rotation, Side, Translation};
use std::f64::consts::PI;

fn side(ctx: &Ctx, path: &KeyPath, s: &str) -> Result<Side, ScenarioError> {
    match s {
        "inside" => Ok(Side::Inside),
        "outside" => Ok(Side::Outside),
        other => Err(ctx.err(
            path,
            format!(
                "got \"{other}\"; valid: \"inside\" (particles toward the axis) or \"outside\"{}",
                did_you_mean(other, ["inside", "outside"])
            ),
        )),
    }
}

pub(super) fn wall(
    ctx: &Ctx,
    p: &KeyPath,
    w: &RawWall,
    material_id: &dyn Fn(&KeyPath, &str) -> Result<MaterialId, ScenarioError>,
) -> Result<WallSpec, ScenarioError> {
    let material = material_id(&p.key("material"), &w.material)?;
    let given =
        [w.plane.is_some(), w.polygon.is_some(), w.cylinder.is_some(), w.cone.is_some()].iter().filter(|&&b| b).count();
    if given != 1 {
        return Err(ctx.err(
            p,
            format!(
                "wall `{}` gives {given} shapes; give exactly one of `plane`, `polygon`, `cylinder`, `cone`",
                w.name
            ),
        ));
    }
    let shape = if let Some(pl) = &w.plane {
        let q = p.key("plane");
        WallShape::Plane(Plane::new(
            ctx.finite3(&q.key("point"), pl.point)?,
            ctx.direction(&q.key("normal"), pl.normal)?,
        ))
    } else if let Some(pg) = &w.polygon {
        let q = p.key("polygon");
        let vertices: Vec<DVec3> = pg
            .vertices
            .iter()
            .enumerate()
            .map(|(k, v)| ctx.finite3(&q.key("vertices").index(k), *v))
            .collect::<Result<_, _>>()?;
        WallShape::Polygon(Polygon::new(&vertices).map_err(|e| ctx.err(&q.key("vertices"), e.to_string()))?)
    } else if let Some(c) = &w.cylinder {
        let q = p.key("cylinder");
        let radius = ctx.positive(&q.key("radius"), c.radius, "m")?;
        let side = side(ctx, &q.key("side"), &c.side)?;
        let r = Revolution::cylinder(
            ctx.finite3(&q.key("center"), c.center)?,
            ctx.direction(&q.key("axis"), c.axis)?,
            radius,
            c.start,
            c.end,
            side,
        )
        .map_err(|e| ctx.err(&q.key("end"), e.to_string()))?;
        WallShape::Revolution(r)
    } else {
        let c = w.cone.as_ref().expect("exactly one shape checked above");
        let q = p.key("cone");
        ctx.non_negative(&q.key("radius_start"), c.radius_start, "a radius")?;
        ctx.non_negative(&q.key("radius_end"), c.radius_end, "a radius")?;
        let side = side(ctx, &q.key("side"), &c.side)?;
        let r = Revolution::frustum(
            ctx.finite3(&q.key("center"), c.center)?,
            ctx.direction(&q.key("axis"), c.axis)?,
            c.start,
            c.radius_start,
            c.end,
            c.radius_end,
            side,
        )
        .map_err(|e| ctx.err(&q.key("end"), e.to_string()))?;
        WallShape::Revolution(r)
    };
    let rotation = match &w.rotation {
        None => None,
        Some(r) => {
            let q = p.key("rotation");
            let rate = match (r.rpm, r.rate) {
                (Some(rpm), None) if rpm.is_finite() => rpm * 2.0 * PI / 60.0,
                (None, Some(rate)) if rate.is_finite() => rate,
                _ => return Err(ctx.err(&q, "give exactly one finite `rpm` (rev/min) or `rate` (rad/s)")),
            };
            Some(Rotation {
                origin: ctx.finite3(&q.key("origin"), r.origin)?,
                axis: ctx.direction(&q.key("axis"), r.axis)?,
                rate,
            })
        }
    };
    let translation = match &w.translation {
        None => None,
        Some(m) => {
            let q = p.key("translation");
            let from = m.from.unwrap_or(0.0);
            let until = m.until.unwrap_or(f64::INFINITY);
            if !from.is_finite() || !(from < until) {
                return Err(ctx.err(
                    &q.key("until"),
                    format!("got from {from} s, until {until} s; the motion needs a finite `from` below `until`"),
                ));
            }
            Some(Translation { velocity: ctx.finite3(&q.key("velocity"), m.velocity)?, from, until })
        }
    };
    let temperature = match w.temperature {
        Some(t) if t > -CELSIUS_TO_KELVIN && t.is_finite() => Some(t + CELSIUS_TO_KELVIN),
        Some(t) => {
            return Err(ctx.err(&p.key("temperature"), format!("got {t} °C; must be above absolute zero (−273.15 °C)")));
        }
        None => None,
    };
    let active_from = w.active_from.unwrap_or(f64::NEG_INFINITY);
    let active_until = w.active_until.unwrap_or(f64::INFINITY);
    if !(active_from < active_until) {
        return Err(ctx.err(
            &p.key("active_until"),
            format!("got active_until {active_until} s ≤ active_from {active_from} s; the wall would never act"),
        ));
    }
    let spec = WallSpec {
        name: w.name.clone(),
        material,
        shape,
        rotation,
        translation,
        temperature,
        active_from,
        active_until,
    };
    if spec.build().sweep_speed().is_none() {
        return Err(ctx.err(
            &p.key("rotation"),
            "an infinite plane may only rotate about its own normal; use a polygon for a turning flat wall",
        ));
    }
    Ok(spec)
}
