//! From the raw file to a validated scenario with derived quantities, and from there to a
//! ready-to-run [`Simulation`].

use super::error::{KeyPath, ScenarioError, span_of};
use super::extruder::{ExtruderInfo, extruder};
use super::laws::contact_law;
use super::messages::{did_you_mean, improve_serde_message, key_at};
use super::placement::{ParticleGroup, Placement, particle_group, place, region};
use super::raw::*;
use super::walls::wall;
use screwdem::DVec3;
use screwdem::contact::heat::{ContactRadius, HeatModel, Thermal};
use screwdem::contact::{ContactLaw, LawTable, NormalModel, TangentialModel};
use screwdem::domain::Domain;
use screwdem::feeder::Feeder;
use screwdem::insert::SizeDistribution;
use screwdem::particles::{MaterialId, Particles, sphere_mass};
use screwdem::simulation::{Settings, Simulation, Sink};
use screwdem::walls::{Housing, Plane, Polygon, Revolution, Rotation, Screw, Translation, Wall, WallGeometry};
use std::num::NonZeroU64;

/// Most particles one group may create.
pub const MAX_PARTICLES: usize = 100_000_000;

/// Offset between °C (file) and K (engine).
pub const CELSIUS_TO_KELVIN: f64 = 273.15;

/// A material and its properties (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub density: f64,
    pub youngs_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
    pub thermal_conductivity: Option<f64>,
    pub heat_capacity: Option<f64>,
}

/// A validated wall, buildable into an engine [`Wall`] any number of times.
#[derive(Clone, Debug, PartialEq)]
pub struct WallSpec {
    pub name: String,
    pub material: MaterialId,
    pub shape: WallShape,
    pub rotation: Option<Rotation>,
    pub translation: Option<Translation>,
    pub temperature: Option<f64>,
    pub active_from: f64,
    pub active_until: f64,
}

/// The geometry of a [`WallSpec`].
#[derive(Clone, Debug, PartialEq)]
pub enum WallShape {
    Plane(Plane),
    Polygon(Polygon),
    Revolution(Revolution),
    Screw(Screw),
    Housing(Housing),
}

impl WallSpec {
    /// The engine wall.
    pub fn build(&self) -> Wall {
        let geometry: Box<dyn WallGeometry> = match &self.shape {
            WallShape::Plane(p) => Box::new(*p),
            WallShape::Polygon(p) => Box::new(p.clone()),
            WallShape::Revolution(r) => Box::new(*r),
            WallShape::Screw(s) => Box::new(*s),
            WallShape::Housing(h) => Box::new(h.clone()),
        };
        Wall {
            name: self.name.clone(),
            geometry,
            material: self.material,
            rotation: self.rotation,
            translation: self.translation,
            temperature: self.temperature,
            active_from: self.active_from,
            active_until: self.active_until,
        }
    }
}

/// What the run writes.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputSpec {
    /// Interval between rows of `stats.csv` (s).
    pub interval: f64,
    pub trajectory_ids: Vec<u64>,
    /// Interval between trajectory samples (s); 0 = every step.
    pub trajectory_interval: f64,
    /// Interval between VTK frames (s), if any.
    pub vtk_interval: Option<f64>,
    /// Wall-clock minutes between checkpoints.
    pub checkpoint_minutes: f64,
}

/// The contact law of a named material pair, for reports.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedLaw {
    pub materials: [MaterialId; 2],
    pub law: ContactLaw,
}

/// Derived numbers of one contact law for the smallest particles that can form it.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactTiming {
    pub pair: String,
    /// Reduced mass used (kg).
    pub m_eff: f64,
    /// Contact duration at the reference speed (s).
    pub duration: f64,
    /// Stability limit of the time step (s).
    pub stability_limit: f64,
    /// duration / dt.
    pub steps_per_contact: f64,
}

/// A validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub file: String,
    pub source_text: String,
    pub name: String,
    pub seed: u64,
    pub duration: f64,
    pub settings: Settings,
    pub materials: Vec<Material>,
    pub laws: Vec<NamedLaw>,
    pub walls: Vec<WallSpec>,
    pub groups: Vec<ParticleGroup>,
    pub sinks: Vec<Sink>,
    pub output: OutputSpec,
    pub reference_speed: f64,
    pub timings: Vec<ContactTiming>,
    /// Level-controlled feeders (flood feeding of an extruder).
    pub feeders: Vec<Feeder>,
    /// The extruder, when the scenario has one.
    pub extruder: Option<ExtruderInfo>,
    /// Contact heat conduction, when `[heat]` is given.
    pub heat: Option<HeatModel>,
    /// Measurements of an extruder run (`[probes]` with its defaults); `None` without an extruder.
    pub probes: Option<super::probes::ProbeSpec>,
    /// Things that are allowed but probably not meant.
    pub warnings: Vec<String>,
}

pub(super) struct Ctx<'a> {
    pub(super) file: &'a str,
    pub(super) text: &'a str,
    pub(super) doc: Option<toml_edit::Document<String>>,
}

impl Ctx<'_> {
    pub(super) fn err(&self, path: &KeyPath, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.to_string(),
            source_text: self.text.to_string(),
            span: self.doc.as_ref().and_then(|d| span_of(d, path)),
            key: path.to_string(),
            message: message.into(),
        }
    }

    pub(super) fn positive(&self, path: &KeyPath, v: f64, unit: &str) -> Result<f64, ScenarioError> {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(path, format!("got {v} {unit}; must be a positive number of {unit}")))
        }
    }

    pub(super) fn non_negative(&self, path: &KeyPath, v: f64, what: &str) -> Result<f64, ScenarioError> {
        if v >= 0.0 && v.is_finite() { Ok(v) } else { Err(self.err(path, format!("got {v}; {what} must be ≥ 0"))) }
    }

    pub(super) fn finite3(&self, path: &KeyPath, v: Vec3) -> Result<DVec3, ScenarioError> {
        let d = DVec3::from_array(v.0);
        if d.is_finite() {
            Ok(d)
        } else {
            Err(self.err(path, format!("got {v:?}; all three components must be finite numbers")))
        }
    }

    pub(super) fn direction(&self, path: &KeyPath, v: Vec3) -> Result<DVec3, ScenarioError> {
        let d = self.finite3(path, v)?;
        if d.length() > 0.0 {
            Ok(d.normalize())
        } else {
            Err(self.err(path, format!("got {v:?}; a direction must be a non-zero vector")))
        }
    }

    pub(super) fn restitution(&self, path: &KeyPath, e: f64) -> Result<f64, ScenarioError> {
        if e > 0.0 && e <= 1.0 {
            Ok(e)
        } else {
            Err(self.err(path, format!("got {e}; a coefficient of restitution must satisfy 0 < e ≤ 1")))
        }
    }
}

impl Scenario {
    /// Parses and validates a scenario text. `file` names it in messages.
    pub fn parse(file: &str, text: &str) -> Result<Scenario, ScenarioError> {
        let doc = toml_edit::Document::parse(text.to_string()).ok();
        let ctx = Ctx { file, text, doc };
        let raw: RawScenario = toml::from_str(text).map_err(|e| {
            let message = e.message().trim().to_string();
            let message = improve_serde_message(&message);
            ScenarioError {
                file: file.to_string(),
                source_text: text.to_string(),
                span: e.span(),
                key: key_at(text, e.span(), e.message()),
                message,
            }
        })?;
        resolve(&ctx, raw)
    }

    /// The engine simulation with walls, laws, sinks and feeders but no particles yet (the base
    /// a checkpoint is restored into).
    pub fn build_empty(&self) -> Result<Simulation, ScenarioError> {
        let mut table = LawTable::new(self.materials.len());
        for l in &self.laws {
            table.set(l.materials[0], l.materials[1], l.law);
        }
        let walls: Vec<Wall> = self.walls.iter().map(WallSpec::build).collect();
        let mut sim = Simulation::new(self.settings, table, walls, self.sinks.clone(), Particles::default(), self.seed)
            .map_err(|e| ScenarioError {
                file: self.file.clone(),
                source_text: self.source_text.clone(),
                span: None,
                key: "(file)".into(),
                message: e.to_string(),
            })?;
        sim.feeders = self.feeders.clone();
        sim.heat = self.heat.clone();
        Ok(sim)
    }

    /// Builds the engine simulation: walls, sinks, and every particle group placed (pours draw
    /// from the run's seeded random stream, so the same seed gives the same particles).
    pub fn build(&self) -> Result<Simulation, ScenarioError> {
        let ctx = Ctx {
            file: &self.file,
            text: &self.source_text,
            doc: toml_edit::Document::parse(self.source_text.clone()).ok(),
        };
        let mut sim = self.build_empty()?;
        let poses = sim.wall_poses();
        for group in &self.groups {
            for p in place(self, group, &ctx, &mut sim, &poses)? {
                sim.insert(p);
            }
        }
        let total = sim.particles.len() as u64;
        let fed_later = !self.feeders.is_empty();
        if let Some(bad) = self.output.trajectory_ids.iter().find(|&&id| id >= total && !fed_later) {
            return Err(ctx.err(
                &KeyPath::root().key("output").key("trajectory").key("ids"),
                format!(
                    "id {bad} does not exist: the scenario creates {total} particles, ids 0..{}",
                    total.saturating_sub(1)
                ),
            ));
        }
        Ok(sim)
    }
}

fn resolve(ctx: &Ctx, raw: RawScenario) -> Result<Scenario, ScenarioError> {
    let root = KeyPath::root();
    if raw.version != 1 {
        return Err(
            ctx.err(&root.key("version"), format!("got {}; this screwdem reads scenario version 1", raw.version))
        );
    }
    let time = root.key("time");
    let dt = ctx.positive(&time.key("dt"), raw.time.dt, "s")?;
    let duration = ctx.positive(&time.key("duration"), raw.time.duration, "s")?;
    let mut warnings = Vec::new();

    // Materials.
    let mut materials: Vec<Material> = Vec::new();
    for (k, m) in raw.materials.iter().enumerate() {
        let p = root.key("material").index(k);
        if m.name.trim().is_empty() {
            return Err(ctx.err(&p.key("name"), "a material needs a non-empty name"));
        }
        if materials.iter().any(|x| x.name == m.name) {
            return Err(
                ctx.err(&p.key("name"), format!("material `{}` is defined twice; names must be unique", m.name))
            );
        }
        let density = ctx.positive(&p.key("density"), m.density, "kg/m³")?;
        let youngs_modulus = m.youngs_modulus.map(|e| ctx.positive(&p.key("youngs_modulus"), e, "Pa")).transpose()?;
        if let Some(nu) = m.poisson_ratio
            && !(nu > -1.0 && nu < 0.5)
        {
            return Err(
                ctx.err(&p.key("poisson_ratio"), format!("got {nu}; Poisson's ratio must satisfy −1 < ν < 0.5"))
            );
        }
        let thermal_conductivity = m
            .thermal_conductivity
            .map(|k| ctx.non_negative(&p.key("thermal_conductivity"), k, "a thermal conductivity (W/(m·K))"))
            .transpose()?;
        let heat_capacity =
            m.heat_capacity.map(|c| ctx.positive(&p.key("heat_capacity"), c, "J/(kg·K)")).transpose()?;
        materials.push(Material {
            name: m.name.clone(),
            density,
            youngs_modulus,
            poisson_ratio: m.poisson_ratio,
            thermal_conductivity,
            heat_capacity,
        });
    }
    if materials.is_empty() {
        return Err(ctx.err(
            &root,
            "no [[material]] defined: add at least one, e.g. [[material]] name = \"glass\" density = 2500.0",
        ));
    }
    let material_id = |path: &KeyPath, name: &str| -> Result<MaterialId, ScenarioError> {
        materials.iter().position(|m| m.name == name).map(|k| k as MaterialId).ok_or_else(|| {
            let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
            ctx.err(
                path,
                format!(
                    "unknown material `{name}`{}; defined materials: {}",
                    did_you_mean(name, known.iter().copied()),
                    known.join(", ")
                ),
            )
        })
    };

    // Particle groups (sizes first: time-step checks need the smallest particles).
    let mut groups = Vec::new();
    for (k, g) in raw.particles.iter().enumerate() {
        groups.push(particle_group(ctx, &root.key("particles").index(k), g, &material_id)?);
    }

    // Walls.
    let mut walls: Vec<WallSpec> = Vec::new();
    for (k, w) in raw.walls.iter().enumerate() {
        let p = root.key("wall").index(k);
        if walls.iter().any(|x| x.name == w.name) {
            return Err(ctx.err(&p.key("name"), format!("wall `{}` is defined twice; names must be unique", w.name)));
        }
        walls.push(wall(ctx, &p, w, &material_id)?);
    }
    let densities: Vec<f64> = materials.iter().map(|m| m.density).collect();
    let mut sinks: Vec<Sink> = Vec::new();
    let mut feeders = Vec::new();
    let mut extruder_domain = None;
    let mut extruder_info = None;
    let mut feed_sizes = None;
    match (&raw.extruder, &raw.operation, &raw.feed) {
        (Some(ex), op, feed) => {
            if raw.domain.is_some() {
                return Err(
                    ctx.err(&root.key("domain"), "an [extruder] sets its own domain; remove the [domain] table")
                );
            }
            let parts = extruder(ctx, ex, op.as_ref(), feed.as_ref(), &material_id, &densities, dt)?;
            for w in parts.walls {
                if walls.iter().any(|x| x.name == w.name) {
                    return Err(ctx.err(
                        &root.key("wall"),
                        format!("wall name `{}` is used by the extruder; rename your wall", w.name),
                    ));
                }
                walls.push(w);
            }
            sinks.extend(parts.sinks);
            feeders = parts.feeders;
            if let Some((region, count, sizes, material, temperature)) = parts.initial_fill {
                groups.push(ParticleGroup {
                    material,
                    placement: Placement::Fill { region, count },
                    sizes: sizes.clone(),
                    velocity: DVec3::ZERO,
                    angular_velocity: DVec3::ZERO,
                    temperature,
                    tracer: 0,
                    frozen: false,
                    path: root.key("extruder").key("periodic"),
                });
            }
            if let Some(f) = feeders.first() {
                feed_sizes = Some((f.material, f.sizes.clone()));
            }
            extruder_domain = Some(parts.domain);
            extruder_info = Some(parts.info);
        }
        (None, Some(_), _) => {
            return Err(ctx.err(
                &root.key("operation"),
                "[operation] only applies to an [extruder]; add one or remove this table",
            ));
        }
        (None, None, Some(_)) => {
            return Err(ctx
                .err(&root.key("feed"), "[feed] only applies to an [extruder]; use [[particles]] to place particles"));
        }
        (None, None, None) => {}
    }
    if walls.len() > u16::MAX as usize {
        return Err(ctx.err(&root.key("wall"), format!("{} walls; at most {} are supported", walls.len(), u16::MAX)));
    }

    // Contact laws.
    let mut laws: Vec<NamedLaw> = Vec::new();
    for (k, c) in raw.contacts.iter().enumerate() {
        let p = root.key("contact").index(k);
        if c.materials.len() != 2 {
            return Err(ctx.err(
                &p.key("materials"),
                format!("got {} names; give exactly two material names, e.g. [\"hdpe\", \"steel\"]", c.materials.len()),
            ));
        }
        let a = material_id(&p.key("materials").index(0), &c.materials[0])?;
        let b = material_id(&p.key("materials").index(1), &c.materials[1])?;
        if laws.iter().any(|l| (l.materials == [a, b]) || (l.materials == [b, a])) {
            return Err(ctx.err(
                &p.key("materials"),
                format!(
                    "the pair {}–{} already has a contact law; give each pair once",
                    c.materials[0], c.materials[1]
                ),
            ));
        }
        let law = contact_law(ctx, &p, c, &materials[a as usize], &materials[b as usize])?;
        laws.push(NamedLaw { materials: [a, b], law });
    }
    let used_particle_materials: Vec<MaterialId> = {
        let mut v: Vec<MaterialId> =
            groups.iter().map(|g| g.material).chain(feeders.iter().map(|f| f.material)).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let has_law = |a: MaterialId, b: MaterialId| laws.iter().any(|l| l.materials == [a, b] || l.materials == [b, a]);
    for (ia, &a) in used_particle_materials.iter().enumerate() {
        for &b in &used_particle_materials[ia..] {
            if !has_law(a, b) {
                return Err(missing_law(ctx, &materials, a, b));
            }
        }
        for w in &walls {
            if !has_law(a, w.material) {
                return Err(missing_law(ctx, &materials, a, w.material));
            }
        }
    }
    // Pairs no particle can form still need an entry for the engine's complete table: reuse any
    // law (it is never evaluated).
    let mut complete = laws.clone();
    if let Some(any) = laws.first().map(|l| l.law) {
        for a in 0..materials.len() as MaterialId {
            for b in a..materials.len() as MaterialId {
                if !has_law(a, b) {
                    complete.push(NamedLaw { materials: [a, b], law: any });
                }
            }
        }
    } else if !groups.is_empty() || !feeders.is_empty() {
        return Err(ctx.err(&root, "no [[contact]] law defined: particles need one per material pair they can form"));
    } else {
        // No particle can ever touch anything: a placeholder law completes the engine's table
        // (it is never evaluated).
        let placeholder =
            ContactLaw { normal: NormalModel::Linear { kn: 1.0, damping: 0.0 }, tangential: TangentialModel::None };
        for a in 0..materials.len() as MaterialId {
            for b in a..materials.len() as MaterialId {
                complete.push(NamedLaw { materials: [a, b], law: placeholder });
            }
        }
    }

    // Domain.
    let domain = match &raw.domain {
        None => extruder_domain.unwrap_or_default(),
        Some(d) => {
            let p = root.key("domain");
            let (min, max) = (ctx.finite3(&p.key("min"), d.min)?, ctx.finite3(&p.key("max"), d.max)?);
            if !min.cmplt(max).all() {
                return Err(ctx.err(
                    &p.key("max"),
                    format!("got max {:?} with min {:?}; max must exceed min on every axis", d.max, d.min),
                ));
            }
            let mut periodic = [false; 3];
            for (k, axis) in d.periodic.iter().enumerate() {
                let a = match axis.as_str() {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    other => {
                        return Err(ctx.err(
                            &p.key("periodic").index(k),
                            format!("got \"{other}\"; periodic axes are \"x\", \"y\" or \"z\""),
                        ));
                    }
                };
                if periodic[a] {
                    return Err(ctx.err(&p.key("periodic").index(k), format!("axis \"{axis}\" is listed twice")));
                }
                periodic[a] = true;
            }
            Domain { bounds: Some((min, max)), periodic }
        }
    };

    // Physics settings.
    let phys = root.key("physics");
    let gravity = match raw.physics.gravity {
        Some(g) => ctx.finite3(&phys.key("gravity"), g)?,
        None => DVec3::new(0.0, -9.81, 0.0),
    };
    let r_max =
        groups.iter().map(|g| g.sizes.bounds().1).chain(feeders.iter().map(|f| f.sizes.bounds().1)).fold(0.0, f64::max);
    let skin = match raw.physics.skin {
        Some(s) => ctx.positive(&phys.key("skin"), s, "m")?,
        // Two thirds of a radius (docs/performance.md, round 4): against one radius, the same
        // speed on the paper's machine at 20 s, 7 % faster on the periodic screw section, and
        // 30 % fewer candidate pairs (about 180 bytes per pellet less memory); 0.4·R rebuilds
        // every 8 steps and costs more than it saves.
        None if r_max > 0.0 => 2.0 / 3.0 * r_max,
        None => 1e-3,
    };
    let reference_speed = match raw.physics.reference_speed {
        Some(v) => ctx.positive(&phys.key("reference_speed"), v, "m/s")?,
        None => extruder_info.as_ref().map_or(1.0, |e| e.tip_speed.max(1.0)),
    };
    // Re-sorted at every rebuild: the candidate search then skips the stencil's lower cells, about
    // half of what it would test (docs/performance.md, round 27).
    let settings = Settings { dt, gravity, skin, domain, resort_every: 1 };
    if domain.any_periodic() {
        let cutoff = 2.0 * r_max + skin;
        let lengths = domain.lengths();
        for a in 0..3 {
            if domain.periodic[a] && lengths[a] <= 2.0 * cutoff {
                return Err(ctx.err(&root.key("domain").key("max"), format!("the periodic length along {} is {} m; it must exceed twice the pair cutoff 2·R_max + skin = {cutoff} m", ["x", "y", "z"][a], lengths[a])));
            }
        }
    }

    // Sinks.
    for (k, s) in raw.sinks.iter().enumerate() {
        let p = root.key("sink").index(k);
        if sinks.iter().any(|x| x.name == s.name) {
            return Err(ctx.err(&p.key("name"), format!("sink `{}` is defined twice; names must be unique", s.name)));
        }
        sinks.push(Sink { name: s.name.clone(), region: region(ctx, &p.key("region"), &s.region)? });
    }

    // Outputs.
    let out = root.key("output");
    let interval = match raw.output.interval {
        Some(i) => ctx.positive(&out.key("interval"), i, "s")?,
        None => duration / 100.0,
    };
    let (trajectory_ids, trajectory_interval) = match &raw.output.trajectory {
        Some(t) => (
            t.ids.clone(),
            t.interval
                .map(|i| ctx.positive(&out.key("trajectory").key("interval"), i, "s"))
                .transpose()?
                .unwrap_or(0.0),
        ),
        None => (Vec::new(), 0.0),
    };
    let vtk_interval =
        raw.output.vtk.as_ref().map(|v| ctx.positive(&out.key("vtk").key("interval"), v.interval, "s")).transpose()?;
    let checkpoint_minutes = match raw.output.checkpoint_minutes {
        Some(m) => ctx.positive(&out.key("checkpoint_minutes"), m, "minutes")?,
        None => 10.0,
    };
    let output = OutputSpec { interval, trajectory_ids, trajectory_interval, vtk_interval, checkpoint_minutes };

    // Time-step checks for every law particles can form.
    let mut timings = Vec::new();
    let size_sources: Vec<(MaterialId, f64)> = groups
        .iter()
        .map(|g| (g.material, g.sizes.bounds().0))
        .chain(feed_sizes.iter().map(|(m, s): &(MaterialId, SizeDistribution)| (*m, s.bounds().0)))
        .collect();
    let smallest_radius = |m: MaterialId| size_sources.iter().filter(|s| s.0 == m).map(|s| s.1).reduce(f64::min);
    let smallest_mass = |m: MaterialId| smallest_radius(m).map(|r| sphere_mass(r, materials[m as usize].density));
    for (k, l) in laws.iter().enumerate() {
        let [a, b] = l.materials;
        let wall_pair = |m: MaterialId| walls.iter().any(|w| w.material == m);
        let mut cases: Vec<(f64, f64, &str)> = Vec::new();
        if let (Some(ma), Some(mb)) = (smallest_mass(a), smallest_mass(b)) {
            let (ra, rb) = (smallest_radius(a).unwrap_or(0.0), smallest_radius(b).unwrap_or(0.0));
            cases.push((ma * mb / (ma + mb), ra * rb / (ra + rb), "particle–particle"));
        }
        for (pm, wm) in [(a, b), (b, a)] {
            if let Some(m) = smallest_mass(pm)
                && wall_pair(wm)
            {
                cases.push((m, smallest_radius(pm).unwrap_or(0.0), "particle–wall"));
            }
        }
        for (m_eff, r_eff, kind) in cases {
            let duration_c = l.law.contact_duration(m_eff, r_eff, reference_speed);
            let limit = l.law.stability_limit(m_eff, r_eff, reference_speed);
            let pair = format!("{}–{} ({kind})", materials[a as usize].name, materials[b as usize].name);
            if dt >= limit {
                return Err(ctx.err(&time.key("dt"), format!(
                    "got {dt:e} s, above the stability limit {limit:.3e} s of the {pair} contact (2·√(m*/k_max) with the smallest particles); use dt ≤ {:.3e} s (about 1/50 of the contact duration {duration_c:.3e} s)", duration_c / 50.0
                )));
            }
            let steps = duration_c / dt;
            if steps < 10.0 {
                warnings.push(format!("contact [[contact]] #{k} {pair}: only {steps:.1} steps per contact (t_c = {duration_c:.3e} s); results will be inaccurate, use dt ≤ {:.3e} s", duration_c / 50.0));
            }
            timings.push(ContactTiming {
                pair,
                m_eff,
                duration: duration_c,
                stability_limit: limit,
                steps_per_contact: steps,
            });
        }
    }

    let heat = match &raw.heat {
        None => None,
        Some(h) => {
            let hp = root.key("heat");
            let contact_radius = match h.contact_radius.as_deref().unwrap_or("paper") {
                "paper" => ContactRadius::Paper,
                "intersection" => ContactRadius::Intersection,
                other => {
                    return Err(ctx.err(
                        &hp.key("contact_radius"),
                        format!(
                            "got \"{other}\"; valid: \"paper\" (a = √(2αR − α²)) or \"intersection\" (exact circle){}",
                            did_you_mean(other, ["paper", "intersection"])
                        ),
                    ));
                }
            };
            let mut thermal = Vec::new();
            for (k, m) in materials.iter().enumerate() {
                let used = used_particle_materials.contains(&(k as MaterialId));
                match (m.thermal_conductivity, m.heat_capacity) {
                    (Some(conductivity), Some(heat_capacity)) => thermal.push(Thermal { conductivity, heat_capacity }),
                    _ if used => {
                        return Err(ctx.err(
                            &root.key("material").index(k),
                            format!("[heat] needs `thermal_conductivity` (W/(m·K)) and `heat_capacity` (J/(kg·K)) on material `{}`, which particles are made of", m.name),
                        ));
                    }
                    // Walls conduct with the particle's conductivity: wall materials need none.
                    _ => thermal.push(Thermal { conductivity: 0.0, heat_capacity: 1.0 }),
                }
            }
            let interval =
                heat_interval(ctx, &hp.key("interval"), h.interval, dt, &thermal, &groups, &feeders, &densities)?;
            Some(HeatModel { contact_radius, materials: thermal, interval })
        }
    };
    let probes = match &extruder_info {
        Some(info) => Some(super::probes::probes(ctx, raw.probes.as_ref(), info, duration)?),
        None if raw.probes.is_some() => {
            return Err(ctx
                .err(&root.key("probes"), "[probes] measure an extruder run; add an [extruder] or remove this table"));
        }
        None => None,
    };
    let name = raw.name.clone().unwrap_or_else(|| {
        std::path::Path::new(ctx.file).file_stem().map_or("scenario".into(), |s| s.to_string_lossy().into_owned())
    });
    Ok(Scenario {
        file: ctx.file.to_string(),
        source_text: ctx.text.to_string(),
        name,
        seed: raw.seed.unwrap_or(1),
        duration,
        settings,
        materials,
        laws: complete,
        walls,
        groups,
        sinks,
        output,
        reference_speed,
        timings,
        feeders,
        extruder: extruder_info,
        heat,
        probes,
        warnings,
    })
}

fn missing_law(ctx: &Ctx, materials: &[Material], a: MaterialId, b: MaterialId) -> ScenarioError {
    let (na, nb) = (&materials[a as usize].name, &materials[b as usize].name);
    ctx.err(&KeyPath::root().key("contact"), format!(
        "no contact law for the material pair {na}–{nb}, which particles can form; add [[contact]] materials = [\"{na}\", \"{nb}\"] with a normal model"
    ))
}

/// The heat model's interval in time steps: `interval` (s) rounded to a whole number of steps of
/// `dt`, one step without it. Refused below one step, and above a hundredth of the shortest
/// thermal time constant a particle can have, τ = m·c_p/(12·H) with twelve contacts of
/// H = 2·k·a at the overlap α = R/10 (a = √(2αR − α²) = √0.19·R), for the smallest particle of
/// each material: the explicit update then moves a temperature by at most a hundredth of its
/// difference to its neighbours' per conducting step.
#[allow(clippy::too_many_arguments)]
fn heat_interval(
    ctx: &Ctx,
    path: &KeyPath,
    interval: Option<f64>,
    dt: f64,
    thermal: &[Thermal],
    groups: &[ParticleGroup],
    feeders: &[Feeder],
    densities: &[f64],
) -> Result<NonZeroU64, ScenarioError> {
    let Some(interval) = interval else { return Ok(NonZeroU64::MIN) };
    let interval = ctx.positive(path, interval, "s")?;
    let steps = (interval / dt).round();
    if steps < 1.0 {
        return Err(ctx.err(
            path,
            format!(
                "got {interval} s; heat is conducted at most once per time step: use an interval ≥ time.dt = {dt} s"
            ),
        ));
    }
    let smallest = groups
        .iter()
        .map(|g| (g.material, g.sizes.bounds().0))
        .chain(feeders.iter().map(|f| (f.material, f.sizes.bounds().0)));
    let shortest_tau = smallest
        .map(|(m, r)| {
            let Thermal { conductivity, heat_capacity } = thermal[m as usize];
            let capacity = sphere_mass(r, densities[m as usize]) * heat_capacity;
            capacity / (12.0 * 2.0 * conductivity * 0.19f64.sqrt() * r)
        })
        .fold(f64::INFINITY, f64::min);
    let time = steps * dt;
    if time > 0.01 * shortest_tau {
        return Err(ctx.err(path, format!("got {interval} s ({steps} steps); the smallest particles' thermal time constant with twelve contacts is about {shortest_tau:.3e} s, and the explicit heat step needs an interval of at most a hundredth of it: use interval ≤ {:.3e} s", 0.01 * shortest_tau)));
    }
    Ok(NonZeroU64::new(steps as u64).expect("at least one step"))
}
