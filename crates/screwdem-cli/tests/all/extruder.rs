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
use screwdem::walls::{HousingDimensions, ScrewDimensions};
use screwdem::{DVec3, Simulation};
use screwdem_io::scenario::{ExtruderInfo, Scenario, ScenarioError, WallShape, apply_overrides};
use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::Instant;

/// Pellet radius of the presets (m).
const PELLET_RADIUS: f64 = 1.5e-3;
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
        let in_hopper = x.y >= h.throat_top
            && x.x >= -w - spread
            && x.x <= plus_x(h.throat_top) + spread
            && x.z <= half_l + spread;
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
                "pellet {} inserted at t = {t} s overlaps pellet {} by {:.3e} m",
                p.id[s],
                p.id[k],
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
        if watch.steps.is_multiple_of(10 * every) || watch.steps == 1 {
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
    watch
}

#[test]
fn probe_section() {
    let sc = scenario("screw-section", &["extruder.periodic.fill=0.55"]);
    let solids = Solids::of(&sc);
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    let n = sim.particles.len();
    let all: Vec<usize> = (0..n).collect();
    let pos = sim.particles.position.clone();
    assert_inserted_apart(&sim, &solids, &pos, 0.0, &all);
    let w = run_checked(&mut sim, &solids, 1, 1, |_| {});
    eprintln!("section: {n} pellets, {w:?}");
    let w = run_checked(&mut sim, &solids, 9, 1, |_| {});
    eprintln!("section: {n} pellets, {w:?}");
    let w = run_checked(&mut sim, &solids, 500, 1, |_| {});
    eprintln!("section: {n} pellets, {w:?}");
}

#[test]
fn probe_machine() {
    let sc = scenario("moysey2005-open", &["extruder.conveying_length=0.0254"]);
    let solids = Solids::of(&sc);
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    for _ in 0..10 {
        let w = run_checked(&mut sim, &solids, 2119, 5, |_| {});
        let inz = sim.particles.position.iter().filter(|x| x.z > 0.0508).count();
        eprintln!(
            "machine t={:.3}: {} pellets, downstream {inz}, removed {:?} {:?} kg, {:.1} s, overlap {:.3e}",
            sim.time,
            sim.particles.len(),
            sim.counts.removed,
            sim.counts.removed_mass,
            w.seconds,
            w.max_wall_overlap
        );
    }
}
