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
/// the preset's 4.72e-5 s, naming `time.dt`, the tip's motion per step and the speed. The bound is
/// exact: 1 % above it is refused, 1 % below accepted.
#[test]
fn section_refuses_the_default_time_step_at_1120_rpm() {
    let rpm = 1120.0;
    let tip_speed = 2.0 * PI * rpm / 60.0 * 0.0254;
    let limit = 0.05 * PELLET_RADIUS / tip_speed;
    let err = try_scenario("screw-section", &["operation.screw_rpm=1120"]).expect_err("4.72e-5 s is too long");
    let text = err.to_string();
    assert_eq!(err.key, "time.dt", "{text}");
    assert!(text.contains("flight tip") && text.contains("1120 rpm"), "{text}");
    assert!(text.contains(&format!("{limit:.3e}")), "the message suggests dt ≤ {limit:.3e} s: {text}");
    let above = format!("time.dt={:e}", 1.01 * limit);
    assert!(try_scenario("screw-section", &["operation.screw_rpm=1120", &above]).is_err(), "{above} is refused");
    let below = format!("time.dt={:e}", 0.99 * limit);
    try_scenario("screw-section", &["operation.screw_rpm=1120", &below]).unwrap_or_else(|e| panic!("{below}: {e}"));
    // Below 200 rpm the paper's step is fine.
    try_scenario("screw-section", &["operation.screw_rpm=200"]).unwrap_or_else(|e| panic!("{e}"));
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

/// 50 rpm, a quarter revolution (0.3 s): no centre in the flight, root or barrel, nothing lost,
/// mass balance at every step.
#[test]
fn section_at_50_rpm_keeps_pellets_in_the_channel() {
    let run = run_section(50.0, 4.72e-5, 0.25);
    assert!(run.axial_velocity > 0.0, "pellets are conveyed toward +z: {run:?}");
}

/// 100 rpm, half a revolution (0.3 s): no centre in a solid, nothing lost, and once the fill has
/// settled (second half of the run) the pellets move toward the exit at a plausible fraction of
/// the solid-nut speed N·L_s = 0.0847 m/s: more than 10 % (they are conveyed, not merely turned
/// with the screw), less than 100 % (nothing pushes a plug faster than the flight advances).
#[test]
fn section_at_100_rpm_conveys_toward_the_exit() {
    let run = run_section(100.0, 4.72e-5, 0.5);
    assert!(run.axial_velocity > 0.1 && run.axial_velocity < 1.0, "mean axial velocity / N·L_s: {run:?}");
}

/// 200 rpm, one revolution (0.3 s): no centre in a solid, nothing lost.
#[test]
fn section_at_200_rpm_keeps_pellets_in_the_channel() {
    let run = run_section(200.0, 4.72e-5, 1.0);
    assert!(run.axial_velocity > 0.0, "pellets are conveyed toward +z: {run:?}");
}

/// 1120 rpm (the paper's top speed), one revolution (0.054 s) at dt = 2.5e-5 s, just inside
/// the flight-speed limit: no centre in a solid, nothing lost.
#[test]
fn section_at_1120_rpm_keeps_pellets_in_the_channel() {
    run_section(1120.0, 2.5e-5, 1.0);
}

#[test]
fn probe_machine() {
    let sets: Vec<String> =
        std::env::var("PROBE_SETS").unwrap_or_default().split_whitespace().map(String::from).collect();
    let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let sc = scenario("moysey2005-open", &sets);
    let info = extruder(&sc).clone();
    eprintln!("{info:?}");
    let solids = Solids::of(&sc);
    let h = solids.housing.unwrap();
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    let tenths: usize = std::env::var("PROBE_TENTHS").ok().and_then(|s| s.parse().ok()).unwrap_or(10);
    for _ in 0..tenths {
        let w = run_checked(&mut sim, &solids, 2119, 5, |_| {});
        let p = &sim.particles;
        let (mut hop, mut thr, mut under, mut conv) = (0, 0, 0, 0);
        let (mut vz, mut vt, mut vz_under) = (0.0, 0.0, 0.0);
        for s in 0..p.len() {
            let x = p.position[s];
            let v = p.velocity[s];
            let rho = x.x.hypot(x.y);
            if x.y > h.throat_top {
                hop += 1;
            } else if rho > h.barrel_radius {
                thr += 1;
            } else if x.z < info.opening_end {
                under += 1;
                vz_under += v.z;
            } else {
                conv += 1;
                vz += v.z;
                // lab tangential velocity along the screw's rotation sense (clockwise from +z: -e_theta)
                vt += -(x.x * v.y - x.y * v.x) / rho;
            }
        }
        let nls = info.screw_rpm / 60.0 * info.lead;
        let vol = 4.0 / 3.0 * PI * PELLET_RADIUS.powi(3);
        eprintln!(
            "t={:.3}: {} pellets: hopper {hop} throat {thr} under {under} (phi {:.3}, vz/NLs {:.3}) conveying {conv} (phi {:.3}, vz/NLs {:.3}, vt/Vb {:.3}); removed {:?} {:.5} kg, {:.1} s, overlap {:.3e}",
            sim.time,
            p.len(),
            under as f64 * vol / (info.channel_area * (info.opening_end - h.back)),
            vz_under / under.max(1) as f64 / nls,
            conv as f64 * vol / (info.channel_area * (info.barrel_end - info.opening_end)),
            vz / conv.max(1) as f64 / nls,
            vt / conv.max(1) as f64 / info.barrel_speed,
            sim.counts.removed,
            sim.counts.removed_mass[0],
            w.seconds,
            w.max_wall_overlap
        );
    }
}
