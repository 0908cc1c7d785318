//! The extruder assembly end to end (SPEC §1): the presets in `scenarios/` built in-process and
//! stepped, with every pellet checked against the machine's solids by an independent geometric
//! test written here, every insertion checked for overlaps by brute force, and the mass balance
//! checked at every sample.
//!
//! Frame: z along the screw axis toward the exit, y up, origin at the centre of the feed opening.
//! The screw turns at rate Ω about +z (Ω < 0: clockwise seen from +z); a world point at angle θ
//! sits at the body angle θ_b = θ − Ω·t of the screw. Flight k's centre helix is
//! z = C·θ_b + z₀ + k·L_s/p with C = L_s/(2π); a pellet centre is inside the flight when its radius
//! ρ is below the flight radius and its helical offset u = z − C·θ_b − z₀, wrapped to the pitch
//! L_s/p, satisfies |u| < b/2 (b the axial flight width); inside the root when ρ < R_s; outside the
//! barrel when ρ > R_b. For the whole machine the pellet space is the union of barrel, feed throat
//! and hopper (see `walls::housing`), re-derived here from the housing's dimensions.

use screwdem::simulation::Escape;
use screwdem::walls::{ContactBuf, HousingDimensions, ScrewDimensions, WallGeometry};
use screwdem::{DVec3, Simulation};
use screwdem_io::scenario::{ExtruderInfo, Scenario, ScenarioError, WallShape, apply_overrides};
use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::Instant;

/// Pellet radius of the presets (m).
const PELLET_RADIUS: f64 = 1.5e-3;
/// Mass of one pellet (HDPE, 945 kg/m³), kg.
const PELLET_MASS: f64 = 4.0 / 3.0 * PI * PELLET_RADIUS * PELLET_RADIUS * PELLET_RADIUS * 945.0;
/// Loose bulk solid fraction of the pellets (520/945 kg/m³, SPEC §3).
const BULK_FRACTION: f64 = 0.55;
/// Overlap below which an inserted pellet counts as touching, not overlapping (m): the
/// round-off of reconstructing the insertion-time positions x(t) = x(t + Δt) − v·Δt.
const TOUCH_TOLERANCE: f64 = 1e-12;

/// The text of preset `name` with `--set` style overrides applied.
fn preset_text(name: &str, sets: &[&str]) -> (String, String) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let file = format!("{name}.toml");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let text = apply_overrides(&file, &text, &sets).unwrap_or_else(|e| panic!("{e}"));
    (file, text)
}

/// Parses preset `name` with overrides.
fn try_scenario(name: &str, sets: &[&str]) -> Result<Scenario, ScenarioError> {
    let (file, text) = preset_text(name, sets);
    Scenario::parse(&file, &text)
}

/// Parses preset `name` with overrides, panicking with the scenario error.
fn scenario(name: &str, sets: &[&str]) -> Scenario {
    try_scenario(name, sets).unwrap_or_else(|e| panic!("{e}"))
}

/// The machine's solids, read from the scenario's wall specifications (dimensions only: the
/// containment tests below are written independently of the engine's).
#[derive(Clone, Debug)]
struct Solids {
    screw: ScrewDimensions,
    /// Rotation rate Ω of the screw about +z (rad/s).
    rate: f64,
    /// C = L_s/(2π).
    c: f64,
    barrel_radius: f64,
    /// The feed housing of the whole machine; `None` for a periodic section (barrel only).
    housing: Option<HousingDimensions>,
    /// Torpedo pieces as meridian segments (z₀, r₀, z₁, r₁): solid for r below the segment.
    torpedo: Vec<(f64, f64, f64, f64)>,
}

impl Solids {
    fn of(scenario: &Scenario) -> Self {
        let info = extruder(scenario);
        let (mut screw, mut housing, mut torpedo) = (None, None, Vec::new());
        for w in &scenario.walls {
            match &w.shape {
                WallShape::Screw(s) => {
                    let r = w.rotation.expect("the screw turns");
                    assert!(r.origin.length() == 0.0 && r.axis == DVec3::Z, "the screw turns about the z axis");
                    screw = Some((*s.dimensions(), r.rate));
                }
                WallShape::Housing(h) => housing = Some(*h.dimensions()),
                WallShape::Revolution(r) if w.name.starts_with("torpedo") => {
                    let ((centre, axis), (a, b)) = (r.axis(), r.meridian());
                    assert!(centre.length() == 0.0 && axis == DVec3::Z, "the torpedo is coaxial");
                    torpedo.push((a.x, a.y, b.x, b.y));
                }
                _ => {}
            }
        }
        let (screw, rate) = screw.expect("an extruder has a screw");
        assert!(
            (rate + info.screw_rpm * 2.0 * PI / 60.0).abs() < 1e-12 * rate.abs().max(1.0),
            "the screw turns clockwise seen from +z at N"
        );
        Solids { screw, rate, c: screw.lead / (2.0 * PI), barrel_radius: 0.5 * info.barrel_diameter, housing, torpedo }
    }

    /// Body angle θ_b and wrapped helical offset u of world point `x` at time `t`.
    fn screw_frame(&self, x: DVec3, t: f64) -> (f64, f64) {
        let theta = x.y.atan2(x.x) - self.rate * t;
        let pitch = self.screw.lead / self.screw.starts as f64;
        let raw = x.z - self.c * theta - self.screw.phase_offset;
        (theta.rem_euclid(2.0 * PI), raw - pitch * (raw / pitch).round())
    }

    /// True when `x` lies in the feed housing's pellet space (barrel, throat, hopper) or beyond
    /// the barrel's end (the exit, where the sink removes it).
    fn in_housing(h: &HousingDimensions, x: DVec3) -> bool {
        let w = 0.5 * h.opening_width;
        let half_l = 0.5 * h.opening_length;
        let rim = (h.barrel_radius * h.barrel_radius - w * w).sqrt();
        if x.z < h.back {
            return false;
        }
        if x.z > h.end {
            return true;
        }
        let in_barrel = x.x.hypot(x.y) <= h.barrel_radius && x.z <= h.end;
        // The throat's +x wall leans outward by the undercut angle from the rim line up.
        let plus_x = |y: f64| w + (y - rim).max(0.0) * h.undercut_angle.tan();
        let in_throat = x.y >= rim && x.y <= h.throat_top && x.x >= -w && x.x <= plus_x(x.y) && x.z <= half_l;
        // The hopper's ±x and +z walls lean outward by the hopper angle (open at the top).
        let spread = (x.y.min(h.hopper_top) - h.throat_top) * h.hopper_angle.tan();
        let in_hopper =
            x.y >= h.throat_top && x.x >= -w - spread && x.x <= plus_x(h.throat_top) + spread && x.z <= half_l + spread;
        in_barrel || in_throat || in_hopper
    }

    /// Which solid the centre `x` lies in at time `t`, if any.
    fn violation(&self, x: DVec3, t: f64) -> Option<&'static str> {
        let s = &self.screw;
        let rho = x.x.hypot(x.y);
        if x.z >= s.start && x.z <= s.end {
            if rho < s.root_radius {
                return Some("the screw root");
            }
            let (_, u) = self.screw_frame(x, t);
            if rho < s.flight_radius && u.abs() < 0.5 * s.axial_flight_width {
                return Some("the flight");
            }
        }
        for &(z0, r0, z1, r1) in &self.torpedo {
            if x.z > z0 && x.z < z1 && rho < r0 + (r1 - r0) * (x.z - z0) / (z1 - z0) {
                return Some("the torpedo");
            }
        }
        match &self.housing {
            Some(h) if !Self::in_housing(h, x) => Some("the housing (barrel wall, throat, hopper or back wall)"),
            None if rho > self.barrel_radius => Some("the barrel wall"),
            _ => None,
        }
    }

    /// A pellet's place in the screw frame, for messages.
    fn describe(&self, x: DVec3, t: f64) -> String {
        let (theta, u) = self.screw_frame(x, t);
        format!(
            "lab ({:.5}, {:.5}, {:.5}) m; screw frame ρ = {:.5} m (root {:.5}, tip {:.5}), θ_b = {:.1}°, z = {:.5} m, \
             helical offset u = {:.5} m (flight half-width {:.5})",
            x.x,
            x.y,
            x.z,
            x.x.hypot(x.y),
            self.screw.root_radius,
            self.screw.flight_radius,
            theta.to_degrees(),
            x.z,
            u,
            0.5 * self.screw.axial_flight_width
        )
    }
}

/// The scenario's extruder facts.
fn extruder(scenario: &Scenario) -> &ExtruderInfo {
    scenario.extruder.as_ref().expect("the preset is an extruder")
}

/// The engine's escape records, in the screw frame, with the engine's wall contacts there.
fn escapes(sim: &Simulation, solids: &Solids) -> String {
    let mut out = String::new();
    for Escape { id, time, position, velocity, wall } in &sim.counts.escapes {
        out += &format!(
            "\n  pellet {id} at t = {time:.5} s through {wall:?}: {}; velocity {velocity:.4?} m/s; contacts:",
            solids.describe(*position, *time)
        );
        for w in &sim.walls {
            w.contacts_at(&w.pose(*time), *position, PELLET_RADIUS, 0.0, |c| {
                out += &format!(" [{} feature {} overlap {:.3e} m]", w.name, c.feature, c.overlap)
            });
        }
    }
    out
}

/// Asserts that the pellets in slots `new`, at positions `positions` (all slots) at time `t`,
/// overlap no other pellet (brute force, minimum image across periodic faces), no wall (the
/// engine's contact query with zero margin: no positive overlap) and lie in no solid.
fn assert_inserted_apart(sim: &Simulation, solids: &Solids, positions: &[DVec3], t: f64, new: &[usize]) {
    let p = &sim.particles;
    let domain = &sim.settings.domain;
    for &s in new {
        for k in (0..p.len()).filter(|&k| k != s) {
            let gap = domain.minimum_image(positions[s] - positions[k]).length() - p.radius[s] - p.radius[k];
            assert!(
                gap > -TOUCH_TOLERANCE,
                "pellet {} inserted at t = {t} s at {:.5?} overlaps pellet {} at {:.5?} by {:.3e} m",
                p.id[s],
                domain.wrap(positions[s]),
                p.id[k],
                domain.wrap(positions[k]),
                -gap
            );
        }
        for w in &sim.walls {
            w.contacts_at(&w.pose(t), positions[s], p.radius[s], 0.0, |c| {
                assert!(
                    c.overlap <= TOUCH_TOLERANCE,
                    "pellet {} inserted at t = {t} s overlaps wall `{}` (feature {}) by {:.3e} m",
                    p.id[s],
                    w.name,
                    c.feature,
                    c.overlap
                )
            });
        }
        let x = domain.wrap(positions[s]);
        if let Some(solid) = solids.violation(x, t) {
            panic!("pellet {} inserted inside {solid}: {}", p.id[s], solids.describe(x, t));
        }
    }
}

/// What one checked run saw.
#[derive(Clone, Debug, Default)]
struct Watch {
    steps: u64,
    /// Pellet positions tested against the solids.
    positions_checked: u64,
    /// Inserted pellets tested for overlaps.
    insertions_checked: u64,
    /// Largest overlap of a pellet with any wall over the sampled steps (m).
    max_wall_overlap: f64,
    /// Where it was.
    worst_overlap: String,
    /// Wall time of the run (s).
    seconds: f64,
}

/// Steps `sim` for `steps` steps. After every step the mass balance
/// inserted = in system + removed + lost holds and nothing is lost; every `every` steps each pellet
/// centre is tested against the solids (and every `10·every` steps the largest wall overlap is
/// recorded); after a step that inserted pellets each new one is tested, at the instant it was
/// inserted, against every other pellet and every wall. `observe` sees the simulation after
/// each step.
fn run_checked(
    sim: &mut Simulation,
    solids: &Solids,
    steps: u64,
    every: u64,
    mut observe: impl FnMut(&Simulation),
) -> Watch {
    let start = Instant::now();
    let mut watch = Watch::default();
    let dt = sim.settings.dt;
    for _ in 0..steps {
        let first_new = sim.particles.next_id();
        let inserted = sim.counts.inserted;
        sim.step().unwrap_or_else(|e| panic!("step failed: {e}"));
        watch.steps += 1;
        let t = sim.time;
        let p = &sim.particles;
        let c = &sim.counts;
        let removed: u64 = c.removed.iter().sum();
        assert_eq!(
            c.inserted,
            p.len() as u64 + removed + c.lost,
            "mass balance at t = {t} s: inserted {} ≠ in system {} + removed {removed} + lost {}",
            c.inserted,
            p.len(),
            c.lost
        );
        assert_eq!(c.lost, 0, "{} pellets lost by t = {t} s:{}", c.lost, escapes(sim, solids));
        let removed_mass: f64 = c.removed_mass.iter().sum();
        assert!(
            (removed_mass - removed as f64 * PELLET_MASS).abs() <= 1e-9 * removed_mass,
            "removed mass {removed_mass} kg ≠ {removed} pellets of {PELLET_MASS} kg"
        );
        if c.inserted > inserted {
            // Positions and wall poses when the feeder placed the pellets, at the start of the
            // step: leapfrog moved every centre by v(t + Δt/2)·Δt since.
            let before: Vec<DVec3> = (0..p.len()).map(|s| p.position[s] - p.velocity[s] * dt).collect();
            let new: Vec<usize> = (0..p.len()).filter(|&s| p.id[s] >= first_new).collect();
            assert_eq!(new.len() as u64, c.inserted - inserted, "every inserted pellet is present");
            assert_inserted_apart(sim, solids, &before, t - dt, &new);
            watch.insertions_checked += new.len() as u64;
        }
        if watch.steps.is_multiple_of(every) {
            for s in 0..p.len() {
                let x = sim.settings.domain.wrap(p.position[s]);
                if let Some(solid) = solids.violation(x, t) {
                    panic!(
                        "pellet {} inside {solid} at t = {t} s: {}; velocity {:.4?} m/s",
                        p.id[s],
                        solids.describe(x, t),
                        p.velocity[s]
                    );
                }
            }
            watch.positions_checked += p.len() as u64;
        }
        if watch.steps.is_multiple_of(10 * every) {
            let poses = sim.wall_poses();
            for s in 0..p.len() {
                for (w, pose) in sim.walls.iter().zip(&poses) {
                    w.contacts_at(pose, p.position[s], p.radius[s], 0.0, |c| {
                        if c.overlap > watch.max_wall_overlap {
                            watch.max_wall_overlap = c.overlap;
                            watch.worst_overlap = format!(
                                "pellet {} on `{}` feature {} at t = {t:.5} s: {}; velocity {:.4?}",
                                p.id[s],
                                w.name,
                                c.feature,
                                solids.describe(p.position[s], t),
                                p.velocity[s]
                            );
                        }
                    });
                }
            }
        }
        observe(sim);
    }
    watch.seconds = start.elapsed().as_secs_f64();
    // A centre a whole radius into any surface has crossed it, even where the solid beyond is
    // thin (an edge): that is a failure too.
    assert!(
        watch.max_wall_overlap < PELLET_RADIUS,
        "a pellet sank a whole radius into a wall: {:.3e} m, {}",
        watch.max_wall_overlap,
        watch.worst_overlap
    );
    watch
}

/// The periodic section's overrides for a short run at `rpm`: one lead (the channel is periodic
/// with one pitch anyway; a third of the preset's pellets, so about a revolution stays cheap),
/// the time step `dt` (s).
fn section_sets(rpm: f64, dt: f64) -> Vec<String> {
    vec!["extruder.periodic.leads=1".into(), format!("operation.screw_rpm={rpm}"), format!("time.dt={dt:e}")]
}

/// What a short run of the periodic section measured.
#[derive(Debug)]
struct SectionRun {
    pellets: usize,
    watch: Watch,
    /// Mean axial velocity of the pellets over the second half of the run, over N·L_s.
    axial_velocity: f64,
}

/// Runs the periodic section (one lead, pre-filled) at `rpm` for `revolutions` turns with time
/// step `dt`, testing every pellet centre against the flight, root and barrel after every step.
fn run_section(rpm: f64, dt: f64, revolutions: f64) -> SectionRun {
    let sets = section_sets(rpm, dt);
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let sc = scenario("screw-section", &sets);
    let info = extruder(&sc).clone();
    let solids = Solids::of(&sc);
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    let pellets = sim.particles.len();
    let steps = (revolutions * 60.0 / rpm / dt).round() as u64;
    let solid_nut = rpm / 60.0 * info.lead;
    let (mut sum, mut samples) = (0.0, 0u64);
    let watch = run_checked(&mut sim, &solids, steps, 1, |sim| {
        if sim.steps > steps / 2 {
            let v = &sim.particles.velocity;
            sum += v.iter().map(|v| v.z).sum::<f64>() / v.len() as f64;
            samples += 1;
        }
    });
    let run = SectionRun { pellets, watch, axial_velocity: sum / samples as f64 / solid_nut };
    eprintln!(
        "screw-section at {rpm} rpm, dt {dt:e} s, {revolutions} rev: {} pellets, {} steps, lost {}, \
         {} centres tested, largest wall overlap {:.3} R_p ({}), mean axial velocity {:.3} N·L_s, {:.1} s",
        run.pellets,
        run.watch.steps,
        sim.counts.lost,
        run.watch.positions_checked,
        run.watch.max_wall_overlap / PELLET_RADIUS,
        run.watch.worst_overlap,
        run.axial_velocity,
        run.watch.seconds
    );
    run
}

/// The flight tip must move under 5 % of a pellet radius per step: at 1120 rpm the tip speed is
/// V_tip = 2π·N·R_b = 2.98 m/s, so the check demands dt ≤ 0.05·R_p/V_tip = 2.52e-5 s and refuses
/// the preset's 4.72e-5 s with a message naming `time.dt`, the flight tip's motion per step at
/// that screw speed and the largest valid step. The bound is exact: 1 % above it is refused, 1 %
/// below accepted.
#[test]
fn section_refuses_the_default_time_step_at_1120_rpm() {
    let rpm = 1120.0;
    let tip_speed = 2.0 * PI * rpm / 60.0 * 0.0254;
    let limit = 0.05 * PELLET_RADIUS / tip_speed;
    let err = try_scenario("screw-section", &["operation.screw_rpm=1120"]).expect_err("4.72e-5 s is too long");
    let text = err.to_string();
    eprintln!("{text}");
    assert_eq!(err.key, "time.dt", "{text}");
    assert!(text.contains("flight tip") && text.contains("1120 rpm"), "{text}");
    assert!(text.contains(&format!("{limit:.3e}")), "the message suggests dt ≤ {limit:.3e} s: {text}");
    let above = format!("time.dt={:e}", 1.01 * limit);
    assert!(try_scenario("screw-section", &["operation.screw_rpm=1120", &above]).is_err(), "{above} is refused");
    let below = format!("time.dt={:e}", 0.99 * limit);
    try_scenario("screw-section", &["operation.screw_rpm=1120", &below]).unwrap_or_else(|e| panic!("{below}: {e}"));
    // At 200 rpm the paper's step is still fine.
    try_scenario("screw-section", &["operation.screw_rpm=200"]).unwrap_or_else(|e| panic!("{e}"));
}

/// The torpedo gap must be wider than a pellet diameter (narrower ones jam, docs/validation.md):
/// 1 % above builds a torpedo whose outermost radius is R_b − g, 1 % below is refused naming
/// `operation.torpedo.gap`.
#[test]
fn torpedo_gap_must_exceed_a_pellet_diameter() {
    let diameter = 0.003;
    let above = 1.01 * diameter;
    let solids = Solids::of(&scenario("moysey2005-restricted", &[&format!("operation.torpedo.gap={above:e}")]));
    let outer = solids.torpedo.iter().map(|&(_, r0, _, r1)| r0.max(r1)).fold(0.0, f64::max);
    assert!((outer - (solids.barrel_radius - above)).abs() < 1e-12, "torpedo radius {outer}");
    let below = format!("operation.torpedo.gap={:e}", 0.99 * diameter);
    let err = try_scenario("moysey2005-restricted", &[&below]).expect_err("below a diameter");
    assert_eq!(err.key, "operation.torpedo.gap", "{err}");
    assert!(err.to_string().contains("wider than a pellet diameter"), "{err}");
}

/// Insertion and the section's pre-fill ask the walls whether a sphere touches them
/// (`Wall::contacts_at` with zero margin), so the screw must report a centre anywhere inside its
/// flight or root as touching, with a negative distance, however deep: 20,000 seeded points
/// inside the flight (up to its mid-plane, 2.67 mm from either flank) and inside the root under
/// it. (The flank cull once dropped points more than about 1.6 mm inside the flight, so the
/// section's lattice fill put 343 pellets in the solid, all lost at the first step.)
#[test]
fn screw_reports_every_centre_inside_its_solid() {
    let sc = scenario("screw-section", &[]);
    let solids = Solids::of(&sc);
    let screw = sc
        .walls
        .iter()
        .find_map(|w| if let WallShape::Screw(s) = &w.shape { Some(*s) } else { None })
        .expect("a screw");
    let d = solids.screw;
    let mut rng = crate::common::SplitMix64(11);
    for k in 0..20_000 {
        let theta = rng.range(0.0, 2.0 * PI);
        let rho = if k % 2 == 0 { rng.range(d.root_radius, d.flight_radius) } else { rng.range(0.0, d.root_radius) };
        let u = rng.range(-0.5, 0.5) * d.axial_flight_width * 0.999;
        let z = solids.c * theta + d.phase_offset + d.lead + u;
        let x = DVec3::new(rho * theta.cos(), rho * theta.sin(), z);
        assert!(solids.violation(x, 0.0).is_some(), "the test point {x:?} lies in the screw");
        let mut buf = ContactBuf::default();
        screw.contacts(x, PELLET_RADIUS, &mut buf);
        assert!(
            buf.iter().any(|c| c.distance < 0.0),
            "no penetrating contact for a centre inside the screw: {}; got {:?}",
            solids.describe(x, 0.0),
            buf.iter().collect::<Vec<_>>()
        );
    }
}

/// The pre-filled periodic section, as the preset builds it (three leads): no pellet overlaps
/// another (minimum image across the periodic faces) or a wall, and none lies in the flight,
/// the root or the barrel wall.
#[test]
fn section_prefill_does_not_overlap() {
    let sc = scenario("screw-section", &[]);
    let solids = Solids::of(&sc);
    let sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    let all: Vec<usize> = (0..sim.particles.len()).collect();
    assert_inserted_apart(&sim, &solids, &sim.particles.position, 0.0, &all);
}

/// Asserts that the section's pellets were conveyed toward the exit at a plausible fraction of
/// the solid-nut speed N·L_s: above half of it (the partly filled channel's pellets lie on the
/// barrel and are pushed by the advancing flank, nearly without turning with the screw; a
/// conveying bug that lets them turn with it or slip along the flight shows as a lower speed)
/// and below it (no wall advances faster than the flight, so a dense pile cannot outrun it).
fn assert_conveyed(run: &SectionRun) {
    assert!(run.axial_velocity > 0.5 && run.axial_velocity < 1.0, "mean axial velocity / N·L_s: {run:?}");
}

/// 50 rpm, half a revolution (0.6 s): no centre in the flight, root or barrel after any step,
/// nothing lost, mass balance at every step, and the pellets are conveyed toward +z.
#[test]
fn section_at_50_rpm_keeps_pellets_in_the_channel() {
    assert_conveyed(&run_section(50.0, 4.72e-5, 0.5));
}

/// 100 rpm (the paper's speed), one revolution (0.6 s): no centre in a solid, nothing lost, and
/// over the second half revolution the pellets move toward the exit at 0.5–1.0 N·L_s
/// (N·L_s = 0.0847 m/s).
#[test]
fn section_at_100_rpm_conveys_toward_the_exit() {
    assert_conveyed(&run_section(100.0, 4.72e-5, 1.0));
}

/// 200 rpm, one revolution (0.3 s) at the paper's step: no centre in a solid, nothing lost,
/// conveyed toward +z.
#[test]
fn section_at_200_rpm_keeps_pellets_in_the_channel() {
    assert_conveyed(&run_section(200.0, 4.72e-5, 1.0));
}

/// 1120 rpm (the paper's top speed, flight tip at 2.98 m/s), two revolutions (0.107 s) at
/// dt = 2.5e-5 s, just inside the flight-speed limit: no centre in a solid, nothing lost,
/// conveyed toward +z.
#[test]
fn section_at_1120_rpm_keeps_pellets_in_the_channel() {
    assert_conveyed(&run_section(1120.0, 2.5e-5, 2.0));
}

/// Pellets in the screw channel downstream of the feed opening (z > L_feed/2, inside the barrel).
fn in_screw_channel(sim: &Simulation, info: &ExtruderInfo) -> usize {
    let rb = 0.5 * info.barrel_diameter;
    sim.particles.position.iter().filter(|x| x.z > info.opening_end && x.x.hypot(x.y) < rb).count()
}

/// What a whole-machine run measured.
#[derive(Debug)]
struct MachineRun {
    info: ExtruderInfo,
    watch: Watch,
    /// (time, pellets in the system, pellets in the channel downstream of the opening, mass
    /// removed at the exit) at each sample.
    samples: Vec<(f64, usize, usize, f64)>,
    /// Solid fraction of the channel under the feed opening at the end.
    fill_under_opening: f64,
}

/// Runs preset `name` with overrides for `duration` s, testing every pellet centre against the
/// housing, flight, root and torpedo every 5 steps, and sampling `samples` times.
fn run_machine(name: &str, sets: &[&str], duration: f64, samples: usize) -> MachineRun {
    let sc = scenario(name, sets);
    let info = extruder(&sc).clone();
    let solids = Solids::of(&sc);
    let h = solids.housing.expect("the whole machine has a feed housing");
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    let steps = (duration / sim.settings.dt).round() as u64;
    let per_sample = steps / samples as u64;
    let mut run =
        MachineRun { info: info.clone(), watch: Watch::default(), samples: Vec::new(), fill_under_opening: 0.0 };
    for _ in 0..samples {
        let w = run_checked(&mut sim, &solids, per_sample, 5, |_| {});
        run.watch.steps += w.steps;
        run.watch.positions_checked += w.positions_checked;
        run.watch.insertions_checked += w.insertions_checked;
        run.watch.seconds += w.seconds;
        if w.max_wall_overlap > run.watch.max_wall_overlap {
            run.watch.max_wall_overlap = w.max_wall_overlap;
            run.watch.worst_overlap = w.worst_overlap;
        }
        let removed = sim.counts.removed_mass.iter().sum();
        run.samples.push((sim.time, sim.particles.len(), in_screw_channel(&sim, &info), removed));
    }
    let under =
        sim.particles.position.iter().filter(|x| x.z < info.opening_end && x.x.hypot(x.y) < h.barrel_radius).count();
    let volume = 4.0 / 3.0 * PI * PELLET_RADIUS.powi(3);
    run.fill_under_opening = under as f64 * volume / (info.channel_area * (info.opening_end - h.back));
    eprintln!(
        "{name} {sets:?}, {duration} s: {} steps, inserted {}, lost {}, {} centres tested, {} insertions tested, \
         largest wall overlap {:.3} R_p ({}), solid fraction under the opening {:.3}, {:.1} s\n  (t, pellets, \
         in channel, removed kg): {:.4?}",
        run.watch.steps,
        sim.counts.inserted,
        sim.counts.lost,
        run.watch.positions_checked,
        run.watch.insertions_checked,
        run.watch.max_wall_overlap / PELLET_RADIUS,
        run.watch.worst_overlap,
        run.fill_under_opening,
        run.watch.seconds,
        run.samples
    );
    run
}

/// Asserts that the screw channel downstream of the opening fills: more pellets there at each of
/// the first `rising` samples than at the one before, and at least `at_least` at the end.
fn assert_channel_fills(run: &MachineRun, rising: usize, at_least: usize) {
    let counts: Vec<usize> = run.samples.iter().map(|s| s.2).collect();
    assert!(counts[..rising].windows(2).all(|w| w[1] > w[0]), "the channel fills: {counts:?}");
    assert!(counts.last().is_some_and(|&n| n >= at_least), "at least {at_least} pellets in the channel: {counts:?}");
}

/// The whole machine with the torpedo (moysey2005-restricted, 100 rpm), 0.3 s from empty: the
/// flood feeder's pellets never overlap anything when inserted, no centre ever lies in the
/// housing's walls, the flight, the root or the torpedo, nothing is lost, the mass balance holds
/// at every step, and pellets fall through the throat into the screw, whose channel downstream
/// of the opening fills.
#[test]
fn restricted_machine_fills_from_the_hopper() {
    let run = run_machine("moysey2005-restricted", &["time.duration=0.3"], 0.3, 3);
    assert_channel_fills(&run, 3, 200);
}

/// The same for open discharge (moysey2005-open, 100 rpm), 0.3 s from empty.
#[test]
fn open_machine_fills_from_the_hopper() {
    let run = run_machine("moysey2005-open", &["time.duration=0.3"], 0.3, 3);
    assert_channel_fills(&run, 3, 200);
}

/// Open discharge through a short machine, so that pellets reach the exit within a second:
/// moysey2005-open with a 1 D opening, one lead (1 D) of conveying zone and a 0.25 D throat
/// without hopper, flood-fed from a 6 mm slab at the throat top. (The preset's 5 D conveying zone
/// takes several seconds to fill; its 2 D opening and tall hopper hold 15,000 pellets, which cost
/// several minutes per simulated second here. A conveying zone shorter than one lead is no
/// test: at half a lead, half the azimuths have no flight between opening and exit and pellets
/// spill out at up to 1.5·N·L_s, above the solid-nut bound.) Over the last 0.3 s of a 1 s run
/// the discharge rate from `removed_mass` is positive and below the solid-nut bound
/// ρ_bulk·N·L_s·A (A the channel cross-section, ρ_bulk the larger of 0.55·945 kg/m³ and the
/// measured fill under the opening), with all the checks of the runs above.
#[test]
fn open_machine_discharges_below_the_solid_nut_bound() {
    let sets = [
        "extruder.opening_length=0.0508",
        "extruder.conveying_length=0.0508",
        "extruder.hopper_height=0",
        "extruder.throat_height=0.0127",
        "feed.depth=0.006",
    ];
    let run = run_machine("moysey2005-open", &sets, 1.0, 10);
    let info = &run.info;
    let (t0, _, _, m0) = run.samples[6];
    let (t1, _, _, m1) = *run.samples.last().expect("samples");
    let rate = (m1 - m0) / (t1 - t0);
    let density = 945.0 * BULK_FRACTION.max(run.fill_under_opening);
    let bound = density * info.screw_rpm / 60.0 * info.lead * info.channel_area;
    eprintln!(
        "discharge {:.4} kg/s = {:.1} kg/h over {t0:.2}–{t1:.2} s; solid-nut bound {:.4} kg/s = {:.1} kg/h (bulk {density:.0} kg/m³); ratio {:.3}",
        rate,
        rate * 3600.0,
        bound,
        bound * 3600.0,
        rate / bound
    );
    assert!(rate > 0.0 && rate < bound, "discharge {rate} kg/s, solid-nut bound {bound} kg/s");
    assert_channel_fills(&run, 6, 500);
}
