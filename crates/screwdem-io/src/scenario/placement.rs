//! Particle groups: how `[[particles]]` are validated and where their particles are placed.

use super::error::{KeyPath, ScenarioError};
use super::raw::{RawParticles, RawRegion, RawSize};
use super::resolve::{CELSIUS_TO_KELVIN, Ctx, MAX_PARTICLES, Scenario};
use rand::seq::SliceRandom;
use screwdem::DVec3;
use screwdem::insert::{Obstacles, SizeDistribution, cubic_lattice, pour};
use screwdem::particles::{MaterialId, NewParticle};
use screwdem::region::Region;
use screwdem::simulation::Simulation;
use screwdem::walls::{Wall, WallPose};
use std::f64::consts::PI;

/// How a particle group is placed.
#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// Given one by one: (position, velocity, angular velocity, radius).
    Explicit(Vec<(DVec3, DVec3, DVec3, f64)>),
    Lattice {
        min: DVec3,
        max: DVec3,
        spacing: f64,
        count: Option<usize>,
    },
    Pour {
        region: Region,
        count: usize,
        max_attempts: usize,
    },
    /// `count` sites drawn at random from a face-centred cubic lattice (neighbours 2·R_max·1.01
    /// apart) filling `region` clear of every wall (dense fills that random placement cannot
    /// reach).
    Fill {
        region: Region,
        count: usize,
    },
}

/// A validated particle group.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleGroup {
    pub material: MaterialId,
    pub placement: Placement,
    pub sizes: SizeDistribution,
    pub velocity: DVec3,
    pub angular_velocity: DVec3,
    /// Temperature (K).
    pub temperature: f64,
    pub tracer: u32,
    pub frozen: bool,
    pub(super) path: KeyPath,
}

/// The particles of `group`, placed clear of the walls (at their `poses`) and of the particles
/// already in `sim`; pours and fills draw from the run's random stream.
pub(super) fn place(
    scenario: &Scenario,
    group: &ParticleGroup,
    ctx: &Ctx,
    sim: &mut Simulation,
    poses: &[WallPose],
) -> Result<Vec<NewParticle>, ScenarioError> {
    let density = scenario.materials[group.material as usize].density;
    let make = |position: DVec3, velocity: DVec3, angular_velocity: DVec3, radius: f64| NewParticle {
        position,
        velocity,
        angular_velocity,
        radius,
        density,
        material: group.material,
        temperature: group.temperature,
        tracer: group.tracer,
        frozen: group.frozen,
    };
    Ok(match &group.placement {
        Placement::Explicit(list) => list.iter().map(|&(x, v, w, r)| make(x, v, w, r)).collect(),
        Placement::Lattice { min, max, spacing, count } => {
            let r_max = group.sizes.bounds().1;
            let points = cubic_lattice(*min, *max, *spacing, r_max, *count);
            if points.is_empty() {
                return Err(ctx.err(
                    &group.path.key("lattice"),
                    "the lattice box holds no site: make it larger than one particle diameter",
                ));
            }
            points
                .into_iter()
                .map(|x| make(x, group.velocity, group.angular_velocity, group.sizes.sample(&mut sim.rng)))
                .collect()
        }
        Placement::Pour { region, count, max_attempts } => {
            let r_max = scenario.groups.iter().map(|g| g.sizes.bounds().1).fold(0.0, f64::max);
            let wall_poses: Vec<(&Wall, WallPose)> = sim.walls.iter().zip(poses.iter().copied()).collect();
            let mut obstacles = Obstacles::new(2.0 * r_max, &scenario.settings.domain, &wall_poses);
            for (x, r) in sim.particles.position.iter().zip(&sim.particles.radius) {
                obstacles.add(*x, *r);
            }
            let mut rng = sim.rng.clone();
            let spots = pour(region, *count, &group.sizes, &mut obstacles, &mut rng, *max_attempts)
                .map_err(|e| ctx.err(&group.path.key("pour"), e.to_string()))?;
            drop(obstacles);
            drop(wall_poses);
            sim.rng = rng;
            spots.into_iter().map(|(x, r)| make(x, group.velocity, group.angular_velocity, r)).collect()
        }
        Placement::Fill { region, count } => {
            let r_max = group.sizes.bounds().1;
            // Face-centred cubic sites 1 % further apart than touching spheres.
            let pitch = 2.0 * r_max * std::f64::consts::SQRT_2 * 1.01;
            let (lo, hi) = region_bounds(region);
            let wall_poses: Vec<(&Wall, WallPose)> = sim.walls.iter().zip(poses.iter().copied()).collect();
            let mut obstacles = Obstacles::new(2.0 * r_max, &scenario.settings.domain, &wall_poses);
            let basis = [DVec3::ZERO, DVec3::new(0.5, 0.5, 0.0), DVec3::new(0.5, 0.0, 0.5), DVec3::new(0.0, 0.5, 0.5)];
            let mut candidates: Vec<DVec3> = cubic_lattice(lo, hi, pitch, 0.0, None)
                .into_iter()
                .flat_map(|corner| basis.map(|b| corner + pitch * b))
                .filter(|x| region.contains(*x) && obstacles.is_free(*x, r_max))
                .collect();
            // Random sites, each clear of those already taken (across periodic faces too:
            // the lattice need not tile the periodic box).
            candidates.shuffle(&mut sim.rng);
            let mut sites = Vec::with_capacity(*count);
            for x in candidates {
                if sites.len() == *count {
                    break;
                }
                if obstacles.is_free(x, r_max) {
                    obstacles.add(x, r_max);
                    sites.push(x);
                }
            }
            drop(obstacles);
            drop(wall_poses);
            if sites.len() < *count {
                return Err(ctx.err(
                    &group.path,
                    format!(
                        "the channel holds only {} lattice sites for {count} pellets: lower the fill degree",
                        sites.len()
                    ),
                ));
            }
            sites.sort_by(|a, b| a.z.total_cmp(&b.z).then(a.y.total_cmp(&b.y)).then(a.x.total_cmp(&b.x)));
            sites
                .into_iter()
                .map(|x| make(x, group.velocity, group.angular_velocity, group.sizes.sample(&mut sim.rng)))
                .collect()
        }
    })
}

/// Axis-aligned bounds of a region.
fn region_bounds(region: &Region) -> (DVec3, DVec3) {
    match *region {
        Region::Box { min, max } => (min, max),
        Region::Cylinder { center, axis, radius, start, end } => {
            let (a, b) = (center + start * axis, center + end * axis);
            (a.min(b) - DVec3::splat(radius), a.max(b) + DVec3::splat(radius))
        }
    }
}

pub(super) fn region(ctx: &Ctx, path: &KeyPath, raw: &RawRegion) -> Result<Region, ScenarioError> {
    match (&raw.box_, &raw.cylinder) {
        (Some(b), None) => {
            let p = path.key("box");
            let (min, max) = (ctx.finite3(&p.key("min"), b.min)?, ctx.finite3(&p.key("max"), b.max)?);
            if !min.cmplt(max).all() {
                return Err(ctx.err(
                    &p.key("max"),
                    format!("got max {:?} with min {:?}; max must exceed min on every axis", b.max, b.min),
                ));
            }
            Ok(Region::Box { min, max })
        }
        (None, Some(c)) => {
            let p = path.key("cylinder");
            let radius = ctx.positive(&p.key("radius"), c.radius, "m")?;
            if !(c.start < c.end) {
                return Err(
                    ctx.err(&p.key("end"), format!("got start {} and end {}; end must exceed start", c.start, c.end))
                );
            }
            Ok(Region::Cylinder {
                center: ctx.finite3(&p.key("center"), c.center)?,
                axis: ctx.direction(&p.key("axis"), c.axis)?,
                radius,
                start: c.start,
                end: c.end,
            })
        }
        _ => Err(ctx.err(
            path,
            "give exactly one of `box = { min, max }` or `cylinder = { center, axis, radius, start, end }`",
        )),
    }
}

pub(super) fn particle_group(
    ctx: &Ctx,
    p: &KeyPath,
    g: &RawParticles,
    material_id: &dyn Fn(&KeyPath, &str) -> Result<MaterialId, ScenarioError>,
) -> Result<ParticleGroup, ScenarioError> {
    let material = material_id(&p.key("material"), &g.material)?;
    let sizes = match (&g.radius, &g.size) {
        (Some(r), None) => Some(SizeDistribution::Fixed(ctx.positive(&p.key("radius"), *r, "m")?)),
        (None, Some(s)) => Some(size_distribution(ctx, &p.key("size"), s)?),
        (None, None) => None,
        (Some(_), Some(_)) => return Err(ctx.err(&p.key("size"), "give either `radius` or `size`, not both")),
    };
    let velocity = g.velocity.map(|v| ctx.finite3(&p.key("velocity"), v)).transpose()?.unwrap_or(DVec3::ZERO);
    let angular_velocity =
        g.angular_velocity.map(|v| ctx.finite3(&p.key("angular_velocity"), v)).transpose()?.unwrap_or(DVec3::ZERO);
    let temperature_c = g.temperature.unwrap_or(25.0);
    if !(temperature_c > -CELSIUS_TO_KELVIN && temperature_c.is_finite()) {
        return Err(
            ctx.err(&p.key("temperature"), format!("got {temperature_c} °C; must be above absolute zero (−273.15 °C)"))
        );
    }
    let (placement, sizes) = match (&g.explicit, &g.lattice, &g.pour) {
        (Some(list), None, None) => {
            if list.is_empty() {
                return Err(ctx.err(
                    &p.key("explicit"),
                    "the list is empty; give at least one { position = [x, y, z], radius = r }",
                ));
            }
            let mut items = Vec::new();
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for (k, e) in list.iter().enumerate() {
                let q = p.key("explicit").index(k);
                let r = match (e.radius, &sizes) {
                    (Some(r), _) => ctx.positive(&q.key("radius"), r, "m")?,
                    (None, Some(SizeDistribution::Fixed(r))) => *r,
                    _ => {
                        return Err(ctx.err(
                            &q,
                            "this particle has no `radius`, and the group gives no fixed `radius` to fall back on",
                        ));
                    }
                };
                lo = lo.min(r);
                hi = hi.max(r);
                items.push((
                    ctx.finite3(&q.key("position"), e.position)?,
                    e.velocity.map(|v| ctx.finite3(&q.key("velocity"), v)).transpose()?.unwrap_or(velocity),
                    e.angular_velocity
                        .map(|v| ctx.finite3(&q.key("angular_velocity"), v))
                        .transpose()?
                        .unwrap_or(angular_velocity),
                    r,
                ));
            }
            let sizes =
                if lo == hi { SizeDistribution::Fixed(lo) } else { SizeDistribution::Uniform { min: lo, max: hi } };
            (Placement::Explicit(items), sizes)
        }
        (None, Some(l), None) => {
            let q = p.key("lattice");
            let sizes = sizes.ok_or_else(|| ctx.err(p, "a lattice needs `radius = r` or a `size` distribution"))?;
            let (min, max) = (ctx.finite3(&q.key("min"), l.min)?, ctx.finite3(&q.key("max"), l.max)?);
            if !min.cmplt(max).all() {
                return Err(ctx.err(
                    &q.key("max"),
                    format!("got max {:?} with min {:?}; max must exceed min on every axis", l.max, l.min),
                ));
            }
            let spacing = ctx.positive(&q.key("spacing"), l.spacing, "m")?;
            let d_max = 2.0 * sizes.bounds().1;
            if spacing < d_max {
                return Err(ctx.err(&q.key("spacing"), format!("got {spacing} m; the pitch must be at least the largest diameter {d_max} m so neighbours do not overlap")));
            }
            if l.count == Some(0) || l.count.is_some_and(|c| c > MAX_PARTICLES) {
                return Err(ctx.err(
                    &q.key("count"),
                    format!(
                        "got {}; give a count between 1 and {MAX_PARTICLES}, or leave it out to fill the box",
                        l.count.unwrap_or(0)
                    ),
                ));
            }
            let sites = ((max - min) / spacing).floor() + DVec3::ONE;
            if l.count.is_none() && !(sites.element_product() <= MAX_PARTICLES as f64) {
                return Err(ctx.err(&q.key("max"), format!("the box holds {:.3e} lattice sites; at most {MAX_PARTICLES} are supported: shrink the box or give `count`", sites.element_product())));
            }
            (Placement::Lattice { min, max, spacing, count: l.count }, sizes)
        }
        (None, None, Some(pr)) => {
            let q = p.key("pour");
            let sizes = sizes.ok_or_else(|| ctx.err(p, "a pour needs `radius = r` or a `size` distribution"))?;
            if pr.count == 0 || pr.count > MAX_PARTICLES {
                return Err(ctx.err(
                    &q.key("count"),
                    format!("got {}; a pour needs between 1 and {MAX_PARTICLES} particles", pr.count),
                ));
            }
            let region = region(ctx, &q.key("region"), &pr.region)?;
            let r_max = sizes.bounds().1;
            let solid = pr.count as f64 * 4.0 / 3.0 * PI * r_max.powi(3);
            if solid > 0.45 * region.volume() {
                return Err(ctx.err(&q.key("count"), format!(
                    "{} particles of radius up to {r_max} m would fill {:.0} % of the region; random placement needs below about 45 %: enlarge the region or pour fewer",
                    pr.count, 100.0 * solid / region.volume()
                )));
            }
            let max_attempts = pr.max_attempts.unwrap_or(1000).max(1);
            (Placement::Pour { region, count: pr.count, max_attempts }, sizes)
        }
        _ => {
            return Err(
                ctx.err(p, "give exactly one placement: `explicit = [...]`, `lattice = { ... }` or `pour = { ... }`")
            );
        }
    };
    Ok(ParticleGroup {
        material,
        placement,
        sizes,
        velocity,
        angular_velocity,
        temperature: temperature_c + CELSIUS_TO_KELVIN,
        tracer: g.tracer.unwrap_or(0),
        frozen: g.frozen.unwrap_or(false),
        path: p.clone(),
    })
}

pub(super) fn size_distribution(ctx: &Ctx, p: &KeyPath, s: &RawSize) -> Result<SizeDistribution, ScenarioError> {
    Ok(match s {
        RawSize::Uniform { min, max } => {
            let min = ctx.positive(&p.key("min"), *min, "m")?;
            if !(*max >= min && max.is_finite()) {
                return Err(ctx.err(&p.key("max"), format!("got {max} m; must be ≥ min = {min} m")));
            }
            SizeDistribution::Uniform { min, max: *max }
        }
        RawSize::Normal { mean, std, min, max } => {
            let mean = ctx.positive(&p.key("mean"), *mean, "m")?;
            let std = ctx.non_negative(&p.key("std"), *std, "the standard deviation")?;
            let lo = min.unwrap_or(mean - 3.0 * std);
            let hi = max.unwrap_or(mean + 3.0 * std);
            if !(lo > 0.0) {
                return Err(ctx.err(&p.key(if min.is_some() { "min" } else { "std" }), format!("the smallest radius would be {lo} m; give `min` > 0 or a smaller std (default truncation is mean ± 3 std)")));
            }
            if !(hi >= lo && lo <= mean + 3.0 * std && hi >= mean - 3.0 * std) {
                return Err(ctx.err(
                    &p.key("max"),
                    format!("the truncation range [{lo}, {hi}] m must be non-empty and overlap mean ± 3 std"),
                ));
            }
            SizeDistribution::Normal { mean, std, min: lo, max: hi }
        }
        RawSize::Discrete { radii, fractions } => {
            if radii.is_empty() || radii.len() != fractions.len() {
                return Err(ctx.err(
                    &p.key("fractions"),
                    format!(
                        "got {} radii and {} fractions; give one fraction per radius (at least one)",
                        radii.len(),
                        fractions.len()
                    ),
                ));
            }
            for (k, r) in radii.iter().enumerate() {
                ctx.positive(&p.key("radii").index(k), *r, "m")?;
            }
            for (k, f) in fractions.iter().enumerate() {
                ctx.non_negative(&p.key("fractions").index(k), *f, "a fraction")?;
            }
            let sum: f64 = fractions.iter().sum();
            if (sum - 1.0).abs() > 1e-6 {
                return Err(
                    ctx.err(&p.key("fractions"), format!("the fractions sum to {sum}; number fractions must sum to 1"))
                );
            }
            SizeDistribution::Discrete { radii: radii.clone(), fractions: fractions.clone() }
        }
    })
}
