//! The `[extruder]`, `[operation]` and `[feed]` tables: the whole machine (or a periodic
//! section of its conveying zone) assembled from analytic walls, an outlet and a feeder.
//!
//! Placement (SPEC §1): z is the screw axis toward the exit, y up, origin on the axis at the
//! centre of the feed opening; the back wall is the plane z = −L_feed/2; the screw and barrel
//! run `conveying_length` beyond the opening's downstream edge. The screw's flight is a
//! right-handed helix turning clockwise seen from +z (rate −2πN/60 about +z), which conveys
//! toward +z.

use super::error::KeyPath;
use super::placement::size_distribution;
use super::raw::{RawExtruder, RawFeed, RawOperation, RawTorpedo};
use super::resolve::{Ctx, WallShape, WallSpec};
use screwdem::DVec3;
use screwdem::domain::Domain;
use screwdem::feeder::Feeder;
use screwdem::insert::SizeDistribution;
use screwdem::particles::MaterialId;
use screwdem::region::Region;
use screwdem::simulation::Sink;
use screwdem::walls::{Housing, HousingDimensions, Plane, Revolution, Rotation, Screw, ScrewDimensions, Side};
use std::f64::consts::PI;

/// Annular gap of the torpedo when `operation.torpedo` is not given (m).
pub const DEFAULT_TORPEDO_GAP: f64 = 4.5e-3;

/// Derived facts about the extruder, for `check` and the summary.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtruderInfo {
    pub barrel_diameter: f64,
    pub channel_depth: f64,
    pub lead: f64,
    pub starts: u32,
    /// Helix angle at the barrel φ_b (rad), tan φ_b = L_s/(π D).
    pub helix_angle_barrel: f64,
    /// Flight width e normal to the flank at the barrel (m).
    pub flight_width: f64,
    /// Axial flight width b = e / cos φ_b (m).
    pub axial_flight_width: f64,
    /// Channel width normal to the flight at the barrel, W_b = (L_s/p)·cos φ_b − e (m).
    pub channel_width: f64,
    pub screw_rpm: f64,
    /// Barrel velocity relative to the screw V_b = π·D·N (m/s).
    pub barrel_speed: f64,
    /// Flight tip speed (m/s).
    pub tip_speed: f64,
    /// Channel cross-section normal to the axis, π(R_b² − R_s²)(1 − p·b/L_s) (m²).
    pub channel_area: f64,
    pub exit: String,
    pub periodic_leads: Option<u32>,
    /// z of the opening's downstream edge (s = 0).
    pub opening_end: f64,
    /// z of the barrel's end.
    pub barrel_end: f64,
    /// The feed throat above the opening (whole machines; `None` for a periodic section).
    pub feed_throat: Option<FeedThroat>,
}

/// The feed opening and the vertical throat above it, centred on the origin (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeedThroat {
    /// Axial length L_feed (z from −L/2 to L/2).
    pub length: f64,
    /// Width W_feed (x from −W/2 to W/2).
    pub width: f64,
    /// y of the throat's top, where the hopper begins.
    pub top: f64,
}

/// Everything the extruder adds to a scenario.
pub struct ExtruderParts {
    pub walls: Vec<WallSpec>,
    pub sinks: Vec<Sink>,
    pub feeders: Vec<Feeder>,
    pub domain: Domain,
    /// Initial fill of a periodic section: (region, count, sizes, material, temperature K).
    pub initial_fill: Option<(Region, usize, SizeDistribution, MaterialId, f64)>,
    pub info: ExtruderInfo,
}

pub(super) fn extruder(
    ctx: &Ctx,
    ex: &RawExtruder,
    op: Option<&RawOperation>,
    feed: Option<&RawFeed>,
    material_id: &dyn Fn(&KeyPath, &str) -> Result<MaterialId, super::ScenarioError>,
    densities: &[f64],
    dt: f64,
) -> Result<ExtruderParts, super::ScenarioError> {
    let root = KeyPath::root();
    let p = root.key("extruder");
    let d = ctx.positive(&p.key("barrel_diameter"), ex.barrel_diameter, "m")?;
    let rb = 0.5 * d;
    let h = ctx.positive(&p.key("channel_depth"), ex.channel_depth, "m")?;
    if h >= rb {
        return Err(ctx.err(
            &p.key("channel_depth"),
            format!("got {h} m; the channel depth must be below the barrel radius {rb} m"),
        ));
    }
    let lead = ctx.positive(&p.key("lead"), ex.lead, "m")?;
    let e = ctx.positive(&p.key("flight_width"), ex.flight_width, "m")?;
    let starts = ex.starts.unwrap_or(1);
    if starts == 0 {
        return Err(ctx.err(&p.key("starts"), "got 0; a screw needs at least one flight start"));
    }
    let clearance =
        ctx.non_negative(&p.key("flight_clearance"), ex.flight_clearance.unwrap_or(0.0), "the flight clearance")?;
    if clearance >= h {
        return Err(ctx.err(
            &p.key("flight_clearance"),
            format!("got {clearance} m; the clearance must be below the channel depth {h} m"),
        ));
    }
    let helix_b = (lead / (PI * d)).atan();
    let b = e / helix_b.cos();
    let pitch = lead / starts as f64;
    if b >= pitch {
        return Err(ctx.err(&p.key("flight_width"), format!("the axial flight width e/cos φ_b = {b:.4e} m fills the whole pitch L_s/p = {pitch:.4e} m; use a narrower flight")));
    }
    let channel_width = pitch * helix_b.cos() - e;
    let rs = rb - h;
    let channel_area = PI * (rb * rb - rs * rs) * (1.0 - starts as f64 * b / lead);

    // Operation.
    let op_path = root.key("operation");
    let op = op.ok_or_else(|| ctx.err(&root, "an [extruder] needs an [operation] table with at least `screw_rpm`"))?;
    let rpm = op.screw_rpm;
    if !(rpm >= 0.0 && rpm.is_finite()) {
        return Err(ctx.err(
            &op_path.key("screw_rpm"),
            format!("got {rpm}; the screw speed must be ≥ 0 rev/min (it always conveys toward the exit)"),
        ));
    }
    let omega = rpm * 2.0 * PI / 60.0;
    let exit = op.exit.clone().unwrap_or_else(|| "open".into());
    if exit != "open" && exit != "restricted" {
        return Err(ctx.err(
            &op_path.key("exit"),
            format!(
                "got \"{exit}\"; valid: \"open\" (free discharge) or \"restricted\" (torpedo){}",
                super::messages::did_you_mean(&exit, ["open", "restricted"])
            ),
        ));
    }
    let wall_temperature = op.wall_temperature.unwrap_or(80.0);
    if !(wall_temperature > -super::CELSIUS_TO_KELVIN && wall_temperature.is_finite()) {
        return Err(ctx
            .err(&op_path.key("wall_temperature"), format!("got {wall_temperature} °C; must be above absolute zero")));
    }
    let wall_kelvin = wall_temperature + super::CELSIUS_TO_KELVIN;

    // Pellets.
    let fp = root.key("feed");
    let feed = feed.ok_or_else(|| {
        ctx.err(&root, "an [extruder] needs a [feed] table naming the pellet `material` and `radius`")
    })?;
    let pellet_material = material_id(&fp.key("material"), &feed.material)?;
    let sizes = match (&feed.radius, &feed.size) {
        (Some(r), None) => SizeDistribution::Fixed(ctx.positive(&fp.key("radius"), *r, "m")?),
        (None, Some(s)) => size_distribution(ctx, &fp.key("size"), s)?,
        _ => return Err(ctx.err(&fp, "give exactly one of `radius` (m) or `size` (a distribution)")),
    };
    let (r_min, r_max) = sizes.bounds();
    if 2.0 * r_max >= h {
        return Err(ctx.err(&fp.key("radius"), format!("pellets up to {:.4e} m across do not fit the channel depth {h} m; they must be smaller than the channel", 2.0 * r_max)));
    }
    if 2.0 * r_max >= channel_width {
        return Err(ctx.err(
            &fp.key("radius"),
            format!("pellets up to {:.4e} m across do not fit the channel width {channel_width:.4e} m", 2.0 * r_max),
        ));
    }
    let feed_temperature = feed.temperature.unwrap_or(25.0);
    if !(feed_temperature > -super::CELSIUS_TO_KELVIN && feed_temperature.is_finite()) {
        return Err(ctx.err(&fp.key("temperature"), format!("got {feed_temperature} °C; must be above absolute zero")));
    }
    let feed_kelvin = feed_temperature + super::CELSIUS_TO_KELVIN;

    // The flight must not move too far per step.
    let tip_speed = omega * rb;
    if tip_speed * dt > 0.05 * r_min {
        return Err(ctx.err(&root.key("time").key("dt"), format!(
            "got {dt:e} s: the flight tip moves {:.3e} m per step at {rpm} rpm, more than 5 % of the pellet radius; use dt ≤ {:.3e} s",
            tip_speed * dt,
            0.05 * r_min / tip_speed
        )));
    }

    let screw_material = material_id(&p.key("screw_material"), &ex.screw_material)?;
    let barrel_material = material_id(&p.key("barrel_material"), &ex.barrel_material)?;
    let rotation = Some(Rotation { origin: DVec3::ZERO, axis: DVec3::Z, rate: -omega });
    let opening_length = ex.opening_length.map_or(Ok(2.0 * d), |v| ctx.positive(&p.key("opening_length"), v, "m"))?;
    let half_l = 0.5 * opening_length;
    let conveying = ex.conveying_length.map_or(Ok(5.0 * d), |v| ctx.positive(&p.key("conveying_length"), v, "m"))?;
    let mut walls = Vec::new();
    let mut sinks = Vec::new();
    let mut feeders = Vec::new();
    let wall = |name: &str, material, shape, rotation, temperature| WallSpec {
        name: name.into(),
        material,
        shape,
        rotation,
        translation: None,
        temperature,
        active_from: f64::NEG_INFINITY,
        active_until: f64::INFINITY,
    };
    let screw_dims = |start: f64, end: f64| ScrewDimensions {
        root_radius: rs,
        flight_radius: rb - clearance,
        lead,
        axial_flight_width: b,
        starts,
        phase_offset: 0.0,
        start,
        end,
    };
    let margin = 4.0 * r_max;
    let (domain, initial_fill, periodic_leads, barrel_end, opening_end, feed_throat) = if let Some(section) =
        &ex.periodic
    {
        let sp = p.key("periodic");
        if section.leads == 0 {
            return Err(ctx.err(&sp.key("leads"), "got 0; a periodic section spans at least one lead"));
        }
        if !(section.fill > 0.0 && section.fill <= 1.0) {
            return Err(
                ctx.err(&sp.key("fill"), format!("got {}; the fill degree must satisfy 0 < fill ≤ 1", section.fill))
            );
        }
        if exit != "open" {
            return Err(
                ctx.err(&op_path.key("exit"), "a periodic section has no exit: leave `exit` out or set it to \"open\"")
            );
        }
        let length = section.leads as f64 * lead;
        let screw = Screw::new(screw_dims(-margin, length + margin)).map_err(|e| ctx.err(&p, e.to_string()))?;
        walls.push(wall("screw", screw_material, WallShape::Screw(screw), rotation, Some(wall_kelvin)));
        let barrel = Revolution::cylinder(DVec3::ZERO, DVec3::Z, rb, -margin, length + margin, Side::Inside)
            .map_err(|e| ctx.err(&p, e.to_string()))?;
        walls.push(wall("barrel", barrel_material, WallShape::Revolution(barrel), None, Some(wall_kelvin)));
        let extent = rb + margin;
        let domain = Domain {
            bounds: Some((DVec3::new(-extent, -extent, 0.0), DVec3::new(extent, extent, length))),
            periodic: [false, false, true],
        };
        // Bulk solid fraction of a loose pellet packing, 0.55 (520/945 kg/m³ for the paper's HDPE).
        let mean_volume = 4.0 / 3.0 * PI * (0.5 * (r_min + r_max)).powi(3);
        let count = (section.fill * 0.55 * channel_area * length / mean_volume).round() as usize;
        let region = Region::Cylinder { center: DVec3::ZERO, axis: DVec3::Z, radius: rb, start: 0.0, end: length };
        (
            domain,
            Some((region, count.max(1), sizes.clone(), pellet_material, feed_kelvin)),
            Some(section.leads),
            length,
            0.0,
            None,
        )
    } else {
        let throat_height = ex.throat_height.map_or(Ok(0.5 * d), |v| ctx.positive(&p.key("throat_height"), v, "m"))?;
        let hopper_height = ex
            .hopper_height
            .map_or(Ok(0.5 * d), |v| ctx.non_negative(&p.key("hopper_height"), v, "the hopper height"))?;
        let hopper_angle = ex.hopper_angle.unwrap_or(30.0);
        if !(0.0..=60.0).contains(&hopper_angle) {
            return Err(ctx.err(
                &p.key("hopper_angle"),
                format!("got {hopper_angle}°; the hopper wall angle from vertical must be within 0–60°"),
            ));
        }
        let undercut = ex.undercut_angle.unwrap_or(30.0);
        if !(0.0..=60.0).contains(&undercut) {
            return Err(ctx.err(
                &p.key("undercut_angle"),
                format!("got {undercut}°; the undercut angle from vertical must be within 0–60°"),
            ));
        }
        let opening_width = ex.opening_width.map_or(Ok(0.98 * d), |v| ctx.positive(&p.key("opening_width"), v, "m"))?;
        if opening_width >= d {
            return Err(ctx.err(
                &p.key("opening_width"),
                format!("got {opening_width} m; the opening must be narrower than the barrel diameter {d} m"),
            ));
        }
        if 2.0 * r_max >= opening_width.min(opening_length) {
            return Err(ctx.err(&fp.key("radius"), "pellets must be smaller than the feed opening"));
        }
        let back = -half_l;
        let flights_end = half_l + conveying;
        let (barrel_end, torpedo) = if exit == "restricted" {
            let tp = op_path.key("torpedo");
            // Default torpedo: the paper sized its gap for about 15 kPa without giving it; 4.5 mm
            // (1.5 pellet diameters of the paper's pellet) is our choice.
            let default = RawTorpedo { gap: DEFAULT_TORPEDO_GAP, cone_length: None, length: None };
            let t = op.torpedo.as_ref().unwrap_or(&default);
            let gap = ctx.positive(&tp.key("gap"), t.gap, "m")?;
            // Below one pellet diameter every pellet would have to leave squeezed between torpedo
            // and barrel. Tried with the paper's pellets (a 2.5 mm gap, docs/validation.md): no
            // pellet left in 5.7 s, the pressure climbed past 20 kPa and pushed pellets into the
            // screw's solid, so such a gap jams instead of restricting.
            if gap <= 2.0 * r_max {
                return Err(ctx.err(
                    &tp.key("gap"),
                    format!(
                        "got {gap} m; the torpedo gap must be wider than a pellet diameter {:.4e} m, or the pellets \
                         jam in it (a 2.5 mm gap passed no 3 mm pellet and pushed them into the screw)",
                        2.0 * r_max
                    ),
                ));
            }
            if gap >= h {
                return Err(ctx.err(&tp.key("gap"), format!("got {gap} m; the gap must be below the channel depth {h} m (else the torpedo is smaller than the root)")));
            }
            let cone = t.cone_length.map_or(Ok(0.5 * d), |v| ctx.positive(&tp.key("cone_length"), v, "m"))?;
            let length = t.length.map_or(Ok(0.5 * d), |v| ctx.positive(&tp.key("length"), v, "m"))?;
            (flights_end + cone + length, Some((gap, cone, length)))
        } else {
            (flights_end, None)
        };
        let screw = Screw::new(screw_dims(back, flights_end)).map_err(|e| ctx.err(&p, e.to_string()))?;
        walls.push(wall("screw", screw_material, WallShape::Screw(screw), rotation, Some(wall_kelvin)));
        if let Some((gap, cone, length)) = torpedo {
            let c = Revolution::frustum(
                DVec3::ZERO,
                DVec3::Z,
                flights_end,
                rs,
                flights_end + cone,
                rb - gap,
                Side::Outside,
            )
            .map_err(|e| ctx.err(&op_path, e.to_string()))?;
            walls.push(wall("torpedo-cone", screw_material, WallShape::Revolution(c), rotation, Some(wall_kelvin)));
            let cyl = Revolution::cylinder(
                DVec3::ZERO,
                DVec3::Z,
                rb - gap,
                flights_end + cone,
                flights_end + cone + length,
                Side::Outside,
            )
            .map_err(|e| ctx.err(&op_path, e.to_string()))?;
            walls.push(wall("torpedo", screw_material, WallShape::Revolution(cyl), rotation, Some(wall_kelvin)));
        }
        let throat_top = rb + throat_height;
        let hopper_top = throat_top + hopper_height;
        let housing = Housing::new(HousingDimensions {
            barrel_radius: rb,
            back,
            end: barrel_end,
            opening_length,
            opening_width,
            throat_top,
            hopper_top,
            hopper_angle: hopper_angle.to_radians(),
            undercut_angle: undercut.to_radians(),
        })
        .map_err(|e| ctx.err(&p, e.to_string()))?;
        walls.push(wall("housing", barrel_material, WallShape::Housing(housing), None, Some(wall_kelvin)));
        walls.push(wall(
            "back",
            barrel_material,
            WallShape::Plane(Plane::new(DVec3::new(0.0, 0.0, back), DVec3::Z)),
            None,
            None,
        ));
        let spread = hopper_height * hopper_angle.to_radians().tan();
        let extent_x = 0.5 * opening_width + spread + margin + (throat_top + rb) * undercut.to_radians().tan();
        let bounds = (
            DVec3::new(-extent_x.max(rb + margin), -(rb + margin), back - margin),
            DVec3::new(extent_x.max(rb + margin), hopper_top + 4.0 * margin, barrel_end + margin),
        );
        sinks.push(Sink {
            name: "exit".into(),
            region: Region::Box {
                min: DVec3::new(bounds.0.x, bounds.0.y, barrel_end),
                max: DVec3::new(bounds.1.x, bounds.1.y, bounds.1.z),
            },
        });

        // Flood feeding: keep the top slab of the hopper at a set solid fraction.
        let depth = feed
            .depth
            .map_or(Ok((0.5 * d).min(hopper_height + throat_height)), |v| ctx.positive(&fp.key("depth"), v, "m"))?;
        let fraction = feed.volume_fraction.unwrap_or(0.3);
        if !(fraction > 0.0 && fraction <= 0.4) {
            return Err(ctx.err(
                &fp.key("volume_fraction"),
                format!("got {fraction}; random insertion reaches at most about 0.4: use 0 < volume_fraction ≤ 0.4"),
            ));
        }
        let interval = feed.interval.map_or(Ok(0.01), |v| ctx.positive(&fp.key("interval"), v, "s"))?;
        let slab_bottom = hopper_top - depth;
        if slab_bottom < rb + 2.0 * r_max {
            return Err(ctx.err(&fp.key("depth"), format!("got {depth} m; the insertion slab would reach into the barrel: keep it within the throat and hopper (≤ {:.4e} m)", hopper_top - rb - 2.0 * r_max)));
        }
        let spread_bottom = (slab_bottom - throat_top).max(0.0) * hopper_angle.to_radians().tan();
        // The widest box inside the pellet space at the slab's bottom: the +x wall leans by the
        // undercut up to the throat top, then by the hopper angle.
        let w = 0.5 * opening_width;
        let rim_height = (rb * rb - w * w).sqrt();
        let undercut_x = |y: f64| w + (y - rim_height).max(0.0) * undercut.to_radians().tan();
        let plus_x = undercut_x(slab_bottom.min(throat_top)) + spread_bottom;
        let region = Region::Box {
            min: DVec3::new(-(w + spread_bottom), slab_bottom, back),
            max: DVec3::new(plus_x, hopper_top, half_l + spread_bottom),
        };
        let mean_volume = 4.0 / 3.0 * PI * (0.5 * (r_min + r_max)).powi(3);
        let target = (fraction * region.volume() / mean_volume).round() as usize;
        feeders.push(Feeder {
            region,
            material: pellet_material,
            density: densities[pellet_material as usize],
            sizes: sizes.clone(),
            velocity: DVec3::ZERO,
            temperature: feed_kelvin,
            target: target.max(1),
            interval: ((interval / dt).round() as u64).max(1),
            max_attempts: 200,
            until: f64::INFINITY,
        });
        let throat = FeedThroat { length: opening_length, width: opening_width, top: rb + throat_height };
        (Domain { bounds: Some(bounds), periodic: [false; 3] }, None, None, barrel_end, half_l, Some(throat))
    };
    let info = ExtruderInfo {
        barrel_diameter: d,
        channel_depth: h,
        lead,
        starts,
        helix_angle_barrel: helix_b,
        flight_width: e,
        axial_flight_width: b,
        channel_width,
        screw_rpm: rpm,
        barrel_speed: PI * d * rpm / 60.0,
        tip_speed,
        channel_area,
        exit,
        periodic_leads,
        opening_end,
        barrel_end,
        feed_throat,
    };
    Ok(ExtruderParts { walls, sinks, feeders, domain, initial_fill, info })
}
