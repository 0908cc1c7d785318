//! The extruder probes on inputs with a known answer: a prescribed velocity field through the
//! mixing-cup bins, a static layer on a transducer patch, and the summary of a short run.

use crate::common::{floor, hooke_history_law, law_table, mass, settings, sphere};
use screwdem::DVec3;
use screwdem::domain::Domain;
use screwdem::measure::pressure::Patch;
use screwdem::particles::Particles;
use screwdem::simulation::Simulation;
use screwdem_io::probes::{ProbeGeometry, ProbeState};
use screwdem_io::scenario::Scenario;
use std::path::PathBuf;
use std::process::Command;

fn preset(name: &str) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(["preset", name]).output().unwrap();
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("screwdem-probes-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The screw-section preset's pellets moved by a prescribed field, solid-body rotation at
/// the rate w plus an axial translation U: v = w ẑ × x + U ẑ. For a pellet at radius r, with
/// C = L/(2π) and ω the screw's rate, the channel components are, in the screw frame
/// (v − ω ẑ × x = (w − ω) ẑ × x + U ẑ):
///   cross = [−(w − ω)·r·C + U·r]/√(r² + C²), down = [(w − ω)·r² + U·C]/√(r² + C²),
/// and in the lab frame the same with ω = 0. Each mixing-cup bin must hold the mean of these
/// over the pellets of the slab whose x* falls in it, divided by V_b.
#[test]
fn mixing_cup_bins_average_a_prescribed_velocity_field() {
    let scenario = Scenario::parse("screw-section", &preset("screw-section")).unwrap();
    let mut sim = scenario.build().unwrap();
    let probes = ProbeGeometry::new(&scenario).expect("an extruder scenario has probes");
    let info = scenario.extruder.as_ref().unwrap();
    let spec = scenario.probes.as_ref().unwrap();
    let omega = -info.screw_rpm * std::f64::consts::TAU / 60.0;
    let c = info.lead / std::f64::consts::TAU;
    let (w, u) = (0.3 * omega, 0.05);
    for k in 0..sim.particles.len() {
        let x = sim.particles.position[k];
        sim.particles.velocity[k] = w * DVec3::new(-x.y, x.x, 0.0) + u * DVec3::Z;
    }
    let mut state: ProbeState = probes.initial_state(&sim);
    probes.sample(&sim, &mut state);

    // Oracle: the closed forms above, binned by x* computed from the flight geometry directly.
    let bins = spec.velocity.x_bins;
    let z_plane = info.opening_end + spec.velocity.plane_s_d * info.barrel_diameter;
    let b = info.axial_flight_width;
    let pitch = info.lead / info.starts as f64;
    let mut expected = vec![[0.0f64; 4]; bins];
    let mut counts = vec![0usize; bins];
    for x in &sim.particles.position {
        let r = x.truncate().length();
        if (x.z - z_plane).abs() > 0.5 * spec.velocity.thickness || r >= 0.5 * info.barrel_diameter {
            continue;
        }
        // The screw is at angle 0 at t = 0: flight 0's centre helix is z = C·θ.
        let theta = x.y.atan2(x.x);
        let from_advancing = (x.z - c * theta - 0.5 * b).rem_euclid(pitch);
        if from_advancing > pitch - b {
            continue;
        }
        let x_star = from_advancing / (pitch - b);
        let bin = ((x_star * bins as f64) as usize).min(bins - 1);
        let norm = (r * r + c * c).sqrt();
        let components = |rel: f64| [(-rel * r * c + u * r) / norm, (rel * r * r + u * c) / norm];
        let [lc, ld] = components(w);
        let [sc, sd] = components(w - omega);
        for (e, v) in expected[bin].iter_mut().zip([lc, ld, sc, sd]) {
            *e += v / info.barrel_speed;
        }
        counts[bin] += 1;
    }
    assert!(counts.iter().filter(|&&n| n > 0).count() >= bins - 1, "the slab spans the channel: {counts:?}");
    for k in 0..bins {
        assert_eq!(state.velocity[k][0].count as usize, counts[k], "bin {k}");
        if counts[k] == 0 {
            continue;
        }
        for (c, (sum, got)) in expected[k].iter().zip(&state.velocity[k]).enumerate() {
            let want = sum / counts[k] as f64;
            assert!((got.mean - want).abs() < 1e-12, "bin {k} component {c}: {} vs {want}", got.mean);
        }
    }
}

/// The depth profile on a prescribed sheared field, v = w(r) ẑ × x + U ẑ with the angular
/// speed w(r) = w₀·(1 − 2(r − R_s)/D): the circumferential speed in the screw's sense of turning
/// is s·w(r)·r (s = sign of the screw's rate), the axial speed U, the angular speed s·w(r). Each
/// y* bin must hold the mean of these over the pellets in the channel whose depth
/// y* = (r − R_s)/(R_f − R_s) falls in it, and the barrel-to-root ratio the outermost bin's
/// mean angular speed over the innermost's.
#[test]
fn depth_bins_average_a_prescribed_velocity_field() {
    let scenario = Scenario::parse("screw-section", &preset("screw-section")).unwrap();
    let mut sim = scenario.build().unwrap();
    let probes = ProbeGeometry::new(&scenario).expect("an extruder scenario has probes");
    let info = scenario.extruder.as_ref().unwrap();
    let omega = -info.screw_rpm * std::f64::consts::TAU / 60.0;
    let (c, rb) = (info.lead / std::f64::consts::TAU, 0.5 * info.barrel_diameter);
    let root = rb - info.channel_depth;
    let (w0, u) = (0.4 * omega, 0.03);
    let w = |r: f64| w0 * (1.0 - 2.0 * (r - root) / info.barrel_diameter);
    for k in 0..sim.particles.len() {
        let x = sim.particles.position[k];
        sim.particles.velocity[k] = w(x.truncate().length()) * DVec3::new(-x.y, x.x, 0.0) + u * DVec3::Z;
    }
    let mut state: ProbeState = probes.initial_state(&sim);
    probes.sample(&sim, &mut state);

    // Oracle: bins by depth from the radius, pellets over a flight left out (as the mixing cup).
    let bins = screwdem_io::probes::DEPTH_BINS;
    let (b, pitch) = (info.axial_flight_width, info.lead / info.starts as f64);
    let sign = omega.signum();
    let mut expected = vec![[0.0f64; 3]; bins];
    let mut counts = vec![0usize; bins];
    for x in &sim.particles.position {
        let r = x.truncate().length();
        let from_advancing = (x.z - c * x.y.atan2(x.x) - 0.5 * b).rem_euclid(pitch);
        if r >= rb || from_advancing > pitch - b {
            continue;
        }
        let y_star = (r - root) / info.channel_depth;
        let bin = ((y_star.clamp(0.0, 1.0) * bins as f64) as usize).min(bins - 1);
        for (e, v) in expected[bin].iter_mut().zip([sign * w(r) * r, u, sign * w(r)]) {
            *e += v;
        }
        counts[bin] += 1;
    }
    let occupied: Vec<usize> = (0..bins).filter(|&k| counts[k] > 0).collect();
    assert!(occupied.len() >= 4, "the pellets span the depth: {counts:?}");
    for k in 0..bins {
        assert_eq!(state.depth[k][0].count as usize, counts[k], "bin {k}");
        for (component, (sum, got)) in expected[k].iter().zip(&state.depth[k]).enumerate() {
            if counts[k] > 0 {
                let want = sum / counts[k] as f64;
                assert!(
                    (got.mean - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "bin {k} component {component}: {} vs {want}",
                    got.mean
                );
            }
        }
    }

    let dir = scratch("depth");
    let figures = probes.finish(&dir, &state, 0.0).unwrap();
    let profile = figures.depth_profile.expect("a depth profile");
    let (inner, outer) = (occupied[0], occupied[occupied.len() - 1]);
    let want = (expected[outer][2] / counts[outer] as f64) / (expected[inner][2] / counts[inner] as f64);
    let ratio = profile.barrel_to_root_angular_speed.unwrap();
    assert!((ratio - want).abs() < 1e-12 && ratio < 0.9, "ratio {ratio} vs {want}");
    // The field's pellets move at atan(U / (w·r)) from the circumferential direction.
    let angle = profile.angle_deg[inner].unwrap();
    let mean = |k: usize, c: usize| expected[k][c] / counts[k] as f64;
    assert!((angle - mean(inner, 1).atan2(mean(inner, 0)).to_degrees()).abs() < 1e-9, "angle {angle}");
    assert!(dir.join("profiles/depth.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A square layer of resting pellets on a floor: a transducer patch in the floor reads the
/// weight of the pellets whose centres it covers over its area, to 0.1 %, through the wall
/// forces the simulation reports (not a synthetic input).
#[test]
fn pressure_patch_reads_a_static_layer() {
    let radius = 1.5e-3;
    let spacing = 4.0 * radius;
    let mut spheres = Vec::new();
    for i in -3..=3 {
        for k in -3..=3 {
            spheres.push(sphere(
                DVec3::new(i as f64 * spacing, radius * 0.999, k as f64 * spacing),
                DVec3::ZERO,
                radius,
            ));
        }
    }
    let mut s = settings(2e-5, 0.5e-3, Domain::default());
    s.gravity = DVec3::new(0.0, -9.81, 0.0);
    let mut particles = Particles::default();
    spheres.iter().for_each(|p| {
        particles.push(*p);
    });
    // A dashpot (restitution 0.3) brings the layer to rest; Walton–Braun would ring elastically
    // on its unloading branch.
    let law = hooke_history_law(375.0, mass(radius), 0.3, 0.29);
    let mut sim = Simulation::new(s, law_table(law), vec![floor()], Vec::new(), particles, 1).unwrap();
    for _ in 0..20_000 {
        sim.step().unwrap();
    }
    let max_speed = sim.particles.velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(max_speed < 1e-6, "the layer is at rest: {max_speed} m/s");
    // A patch of radius 1.5 spacings covers the 3 × 3 centre pellets (the diagonal ones lie
    // √2 spacings out, the next ring 2).
    let patch = Patch { centre: DVec3::ZERO, normal: -DVec3::Y, radius: 1.5 * spacing, depth: 2.0 * radius };
    let covered = sim.particles.position.iter().filter(|x| patch.covers(**x)).count();
    assert_eq!(covered, 9, "the 3 × 3 pellets nearest the centre");
    let p = &sim.particles;
    let loads: Vec<(DVec3, DVec3)> = sim.wall_forces_on_particles(0).map(|(k, f)| (p.position[k], f)).collect();
    assert_eq!(loads.len(), spheres.len(), "every pellet touches the floor");
    let expected = covered as f64 * mass(radius) * 9.81 / patch.area();
    let got = patch.pressure(loads);
    assert!((got / expected - 1.0).abs() < 1e-3, "{got} Pa vs {expected} Pa");
}

/// A short run of the paper's machine fills every probe field of the summary or sets it to
/// null with a warning, and writes the profile files.
#[test]
fn short_extruder_run_reports_every_probe() {
    let dir = scratch("run");
    let out = dir.join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem"))
        .args(["run", "--preset", "screw-section", "--quiet", "--out"])
        .arg(&out)
        .args(["--set", "time.duration=0.06", "--set", "probes.interval=0.006", "--set", "output.interval=0.006"])
        .args(["--set", "probes.pressure.compare_diameters=[0.006, 0.012]"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let velocity = &summary["velocity"];
    assert_eq!(velocity["x_bins"].as_array().unwrap().len(), 10);
    for frame in ["lab", "screw"] {
        for component in ["cross", "down"] {
            let means = velocity[frame][component]["mean"].as_array().unwrap();
            assert!(means.iter().filter(|m| m.is_f64()).count() >= 8, "{frame} {component}: {means:?}");
        }
    }
    let pressure = summary["pressure_kpa"].as_array().expect("pressure profiles");
    assert_eq!(pressure.len(), 1, "a periodic section has one transducer, mid-section");
    // A compared face of the main face's diameter reads the same, bin for bin; a wider face is
    // sampled at the same times and positions (the same counts per bin).
    let faces = summary["pressure_faces_kpa"].as_array().expect("compared faces");
    assert_eq!(faces.len(), 2);
    assert_eq!(faces[0]["diameter_m"].as_f64(), Some(0.006));
    assert_eq!(faces[0]["planes"][0], pressure[0], "the same face twice");
    assert_eq!(faces[1]["diameter_m"].as_f64(), Some(0.012));
    assert_eq!(faces[1]["planes"][0]["samples"], pressure[0]["samples"]);
    let temperature = &summary["temperature_c"];
    assert_eq!(temperature["mean"].as_array().unwrap().len(), 10);
    assert!(temperature["core_mean"].is_f64());
    let fill = &summary["fill_degree"];
    let fractions = fill["fraction"].as_array().unwrap();
    let mean_fill = fractions.iter().map(|f| f.as_f64().unwrap()).sum::<f64>() / fractions.len() as f64;
    // The preset fills the channel to 0.55 of a 0.55 bulk packing: about 0.30 of its volume.
    assert!((mean_fill - 0.30).abs() < 0.05, "mean fill degree {mean_fill}");
    assert!(summary["rtd"].is_null(), "a periodic section has no tracer inflow");
    // Every contact's friction is at most μ·N, so the force-weighted ratio is at most μ (the
    // preset's 0.28 at the barrel, 0.25 at the screw); the pellets do touch and rub both.
    let friction = &summary["wall_friction"];
    assert!(friction["section_s_d"].is_null(), "a periodic section is measured over its length");
    for (surface, mu) in [("barrel", 0.28), ("screw", 0.25)] {
        let r = friction[surface]["mobilised"].as_f64().unwrap_or_else(|| panic!("{surface}: {friction}"));
        assert!(friction[surface]["normal_force_n"].as_f64().is_some_and(|n| n > 0.0), "{surface}: {friction}");
        // The part in one direction is at most the whole.
        let effective = friction[surface]["effective"].as_f64().unwrap();
        assert!(effective.abs() <= r * (1.0 + 1e-12), "{surface}: effective {effective}, mobilised {r}");
        assert!(r > 0.01 && r <= mu * (1.0 + 1e-12), "{surface}: mobilised friction {r}, μ = {mu}");
    }
    let mobilised = summary["throughput"]["darnell_mol_mobilised_kg_per_h"].as_f64().expect("Darnell–Mol at it");
    assert!(mobilised > 0.0 && mobilised.is_finite());
    // The bed turns with the screw (the section's barrel holds it back, so more slowly).
    let depth = &summary["depth_profile"];
    let rate = depth["screw_rate_rad_per_s"].as_f64().unwrap();
    for w in depth["angular_speed_rad_per_s"]["mean"].as_array().unwrap().iter().filter_map(|w| w.as_f64()) {
        assert!(w > 0.0 && w < 1.1 * rate, "angular speed {w} rad/s, screw {rate} rad/s: {depth}");
    }
    assert!(depth["barrel_to_root_angular_speed"].is_f64(), "{depth}");
    for file in ["velocity.csv", "pressure.csv", "temperature.csv", "fill_degree.csv", "depth.csv"] {
        assert!(out.join("profiles").join(file).is_file(), "{file}");
    }
    assert!(out.join("snapshots/index.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The probe accumulators are part of the checkpoint: a run of the paper's machine stopped
/// halfway and resumed gives the same profiles, tracer crossings, throughput series and probe
/// figures as the run in one go.
#[test]
fn probes_resume_bit_for_bit() {
    let dir = scratch("resume");
    let run = |out: &PathBuf, duration: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_screwdem"))
            .args(["run", "--preset", "moysey2005-open", "--quiet", "--out"])
            .arg(out)
            .args(["--set", &format!("time.duration={duration}")])
            .args(["--set", "probes.average_from=0.005", "--set", "probes.interval=0.002"])
            // No hopper and a shallow feed slab, so that pellets are in the throat layer at once.
            .args(["--set", "extruder.hopper_height=0", "--set", "feed.depth=0.015"])
            .args(["--set", "probes.rtd.inject_at=0.012", "--set", "probes.snapshots=[0.01, 0.019]"])
            .args(["--set", "output.interval=0.002"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (whole, halves) = (dir.join("whole"), dir.join("halves"));
    run(&whole, "0.04");
    run(&halves, "0.02");
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem"))
        .args(["resume", halves.to_str().unwrap(), "--duration", "0.04", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for file in [
        "throughput.csv",
        "profiles/fill_degree.csv",
        "profiles/throat_velocity.csv",
        "profiles/rtd_feed_throat.csv",
        "snapshots/index.csv",
        "snapshots/snapshot_001.csv",
    ] {
        let read = |d: &PathBuf| std::fs::read(d.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(read(&whole) == read(&halves), "{file} differs after resuming");
    }
    let summary = |d: &PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    let (a, b) = (summary(&whole), summary(&halves));
    for key in [
        "velocity",
        "pressure_kpa",
        "temperature_c",
        "rtd",
        "fill_degree",
        "wall_friction",
        "depth_profile",
        "throughput",
    ] {
        assert_eq!(a[key], b[key], "summary `{key}` differs after resuming");
    }
    let tracers = a["rtd"].as_array().expect("tracers were tagged")[0]["tracers"].as_u64().unwrap();
    assert!(tracers > 0, "the feed-throat layer holds tracers");
    let _ = std::fs::remove_dir_all(&dir);
}
