//! Our output files opened by real readers, as a user opens them: every VTK file of short runs
//! read by VTK's own `vtkXMLPolyDataReader` (the `vtk` Python package, through
//! `tests/readers/read_vtk.py`) and checked against what the run knows (trajectory.csv, closed
//! forms, stats.csv, the screw's rotation); `report.html` rendered by headless Chromium and its
//! screenshot decoded and checked not blank.
//!
//! A reader missing on a developer's machine: the Python interpreter is `SCREWDEM_PYTHON`, else
//! `target/readers-venv/bin/python` (the venv `.ci/run` makes), else `python3`, if it can
//! `import vtk`; Chromium is `chromium` or `chromium-browser` on the PATH. When one is missing
//! the test fails if `SCREWDEM_REQUIRE_READERS=1` (CI sets it) and otherwise prints
//! "skipped: …" with how to install it to stderr and returns.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// How to get the `vtk` package, for skip and failure messages.
const VTK_INSTALL: &str = "apt-get install python3-venv && python3 -m venv target/readers-venv && \
     target/readers-venv/bin/pip install vtk, or point SCREWDEM_PYTHON at a Python that has `vtk`";
/// How to get Chromium.
const CHROMIUM_INSTALL: &str = "apt-get install chromium";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Fails when readers are required (`SCREWDEM_REQUIRE_READERS=1`, as in CI), else prints why the
/// test is skipped.
fn missing(what: &str, install: &str) {
    if std::env::var("SCREWDEM_REQUIRE_READERS").is_ok_and(|v| v == "1") {
        panic!("SCREWDEM_REQUIRE_READERS=1 but {what} is missing; install with: {install}");
    }
    // Straight to the stderr handle, not eprintln!: the test harness captures the latter and
    // shows it only for failing tests, and a skip must be seen.
    let _ = writeln!(
        std::io::stderr(),
        "skipped: {what} is missing (install with: {install}; set SCREWDEM_REQUIRE_READERS=1 to fail instead)"
    );
}

/// Runs `cmd`, killing it after `limit`; its output, or an error saying it timed out.
fn run_with_timeout(cmd: &mut Command, limit: Duration) -> Result<Output, String> {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
    // Drain the pipes while waiting, so a chatty child never blocks on a full pipe.
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out_reader = std::thread::spawn(move || {
        let mut b = Vec::new();
        std::io::Read::read_to_end(&mut stdout, &mut b).map(|_| b)
    });
    let err_reader = std::thread::spawn(move || {
        let mut b = Vec::new();
        std::io::Read::read_to_end(&mut stderr, &mut b).map(|_| b)
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("{cmd:?} did not finish within {} s", limit.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stdout = out_reader.join().unwrap().map_err(|e| e.to_string())?;
    let stderr = err_reader.join().unwrap().map_err(|e| e.to_string())?;
    Ok(Output { status, stdout, stderr })
}

/// The Python interpreter that can `import vtk`, by the policy of the module doc.
fn vtk_python() -> Option<PathBuf> {
    let candidate = match std::env::var_os("SCREWDEM_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => {
            let venv = workspace().join("target/readers-venv/bin/python");
            if venv.exists() { venv } else { PathBuf::from("python3") }
        }
    };
    let probe = run_with_timeout(
        Command::new(&candidate).args(["-c", "import vtk; print(vtk.vtkVersion.GetVTKVersion())"]),
        Duration::from_secs(120),
    );
    match probe {
        Ok(o) if o.status.success() => Some(candidate),
        _ => None,
    }
}

/// `chromium` or `chromium-browser`, if one on the PATH answers `--version`.
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser"] {
        for dir in std::env::split_paths(&path) {
            let exe = dir.join(name);
            if !exe.is_file() {
                continue;
            }
            let probe = run_with_timeout(Command::new(&exe).arg("--version"), Duration::from_secs(60));
            if probe.is_ok_and(|o| o.status.success()) {
                return Some(exe);
            }
        }
    }
    None
}

fn screwdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_screwdem")).args(args).output().expect("screwdem runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every VTK file of the run folder `dir` as VTK's reader sees it (see read_vtk.py for the
/// layout of the JSON).
fn read_vtk(python: &Path, dir: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/readers/read_vtk.py");
    let o = run_with_timeout(Command::new(python).arg(&script).arg(dir), Duration::from_secs(300)).unwrap();
    assert!(o.status.success(), "VTK's reader failed on {}:\n{}", dir.display(), stderr(&o));
    serde_json::from_slice(&o.stdout).expect("read_vtk.py prints JSON")
}

/// A CSV file of numbers: (header, rows).
fn csv_table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect()).collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// `a` equals `b` to a few units in the last place (the values pass through JSON).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * a.abs().max(b.abs()) + 1e-300
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn vec3s(v: &Value) -> Vec<[f64; 3]> {
    v.as_array().unwrap().iter().map(|t| f64s(t).try_into().unwrap()).collect()
}

fn i64s(v: &Value) -> Vec<i64> {
    v.as_array().unwrap().iter().map(|x| x.as_i64().expect("an integer array holds integers")).collect()
}

/// The point fields every particle frame has: name, number of components, floating point.
const PARTICLE_FIELDS: [(&str, i64, bool); 8] = [
    ("id", 1, false),
    ("radius", 1, true),
    ("velocity", 3, true),
    ("angular_velocity", 3, true),
    ("temperature_c", 1, true),
    ("coordination", 1, false),
    ("tracer", 1, false),
    ("force_magnitude", 1, true),
];

/// Checks the collections against the files: `particles.pvd` and `geometry.pvd` list the same
/// times, every `.vtp` under vtk/ is listed once, and the times are those of stats.csv rows
/// (`frame_times`). Returns the (time, particles file, geometry file) frames.
fn check_collections(vtk: &Value, frame_times: &[f64]) -> Vec<(f64, String, String)> {
    let series = |name: &str| -> Vec<(f64, String)> {
        vtk["collections"][name]
            .as_array()
            .unwrap_or_else(|| panic!("no {name}"))
            .iter()
            .map(|f| (f["timestep"].as_f64().unwrap(), f["file"].as_str().unwrap().to_string()))
            .collect()
    };
    let (particles, geometry) = (series("particles.pvd"), series("geometry.pvd"));
    assert_eq!(
        particles.len(),
        frame_times.len(),
        "particles.pvd frames: {particles:?}, expected times {frame_times:?}"
    );
    assert_eq!(geometry.len(), particles.len(), "geometry.pvd frames: {geometry:?}");
    let mut frames = Vec::new();
    for (k, (((tp, fp), (tg, fg)), t)) in particles.iter().zip(&geometry).zip(frame_times).enumerate() {
        assert!(close(*tp, *t) && close(*tg, *t), "frame {k}: timesteps {tp}, {tg}, expected {t}");
        assert_eq!(fp, &format!("vtk/particles_{k:05}.vtp"));
        assert_eq!(fg, &format!("vtk/geometry_{k:05}.vtp"));
        frames.push((*t, fp.clone(), fg.clone()));
    }
    let listed: BTreeSet<&String> = particles.iter().chain(&geometry).map(|(_, f)| f).collect();
    let read: BTreeSet<&String> = vtk["files"].as_object().unwrap().keys().collect();
    assert_eq!(listed, read, "every .vtp under vtk/ is in a collection, every listed file exists");
    frames
}

/// Checks the structure of a particle frame as read: `n` points drawn as `n` vertices, every
/// field present with the right components and one tuple per point, floats as doubles and
/// integers as 64-bit integers. Returns the point data.
fn check_particle_frame<'a>(file: &'a Value, name: &str, n: usize) -> &'a serde_json::Map<String, Value> {
    assert_eq!(file["points"].as_u64(), Some(n as u64), "{name}: point count");
    assert_eq!(file["verts"].as_u64(), Some(n as u64), "{name}: every point is a vertex cell");
    assert_eq!(file["polys"].as_u64(), Some(0), "{name}");
    assert_eq!(file["points_type"], "double", "{name}: coordinates as Float64");
    let data = file["point_data"].as_object().unwrap();
    let names: BTreeSet<&str> = data.keys().map(String::as_str).collect();
    let expected: BTreeSet<&str> = PARTICLE_FIELDS.iter().map(|f| f.0).collect();
    assert_eq!(names, expected, "{name}: point fields");
    for (field, comps, float) in PARTICLE_FIELDS {
        let a = &data[field];
        assert_eq!(a["components"].as_i64(), Some(comps), "{name}: {field} components");
        assert_eq!(a["tuples"].as_u64(), Some(n as u64), "{name}: {field} tuples");
        assert_eq!(a["type_size"].as_i64(), Some(8), "{name}: {field} is 64-bit");
        assert_eq!(a["type"] == "double", float, "{name}: {field} type {}", a["type"]);
    }
    data
}

/// Checks a geometry frame as read: triangles only, a `wall` cell field with one value per
/// triangle, each value a wall index below `walls`. Returns (wall per triangle, coordinates).
fn check_geometry_frame(file: &Value, name: &str, walls: i64) -> (Vec<i64>, Vec<[f64; 3]>) {
    let cells = file["polys"].as_u64().unwrap() as usize;
    assert!(cells > 0, "{name}: no triangles");
    assert_eq!(file["cells"].as_u64(), Some(cells as u64), "{name}: polygons only");
    assert_eq!(file["points"].as_u64(), Some(3 * cells as u64), "{name}: three points per triangle");
    assert!(i64s(&file["cell_sizes"]).iter().all(|&s| s == 3), "{name}: every polygon is a triangle");
    let wall = &file["cell_data"]["wall"];
    assert_eq!(wall["components"].as_i64(), Some(1), "{name}: cell field `wall`: {}", file["cell_data"]);
    let wall = i64s(&wall["values"]);
    assert_eq!(wall.len(), cells, "{name}: one `wall` value per triangle");
    assert!(wall.iter().all(|&w| (0..walls).contains(&w)), "{name}: wall indices below {walls}");
    let points = vec3s(&file["coordinates"]);
    assert!(points.iter().flatten().all(|x| x.is_finite()), "{name}: finite coordinates");
    (wall, points)
}

/// A drop of known particles: three in free fall (closed forms) and one that lands on the
/// floor, tracked every frame.
const DROP: &str = r#"
version = 1
name = "readers-drop"

[time]
dt = 5e-6
duration = 0.02

[physics]
gravity = [0.0, -9.81, 0.0]

[[material]]
name = "glass"
density = 2500.0

[[material]]
name = "steel"
density = 7800.0

[[contact]]
materials = ["glass", "glass"]
normal = { model = "linear", kn = 2000.0, damping = 1958.0 }
tangential = { model = "history", friction = 0.3 }

[[contact]]
materials = ["glass", "steel"]
normal = { model = "linear", kn = 2000.0, damping = 1958.0 }
tangential = { model = "history", friction = 0.3 }

[[wall]]
name = "floor"
material = "steel"
plane = { point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0] }

[[particles]]
material = "glass"
radius = 0.001
temperature = 80.0
tracer = 3
explicit = [
  { position = [0.0, 0.05, 0.0] },
  { position = [0.01, 0.06, -0.005], radius = 0.002, velocity = [0.1, 0.2, -0.05], angular_velocity = [0.0, 0.0, 50.0] },
  { position = [-0.02, 0.04, 0.01], radius = 0.0015, velocity = [-0.3, 0.0, 0.1], angular_velocity = [5.0, -2.0, 1.0] },
]

[[particles]]
material = "glass"
radius = 0.001
explicit = [{ position = [0.03, 0.001, 0.0] }]

[output]
interval = 0.005
trajectory = { ids = [0, 1, 2, 3], interval = 0.005 }
vtk = { interval = 0.005 }
"#;

/// Initial position, velocity, angular velocity and radius of a particle.
type Start = ([f64; 3], [f64; 3], [f64; 3], f64);

/// How the free particles 0–2 of [`DROP`] start.
const FREE: [Start; 3] = [
    ([0.0, 0.05, 0.0], [0.0; 3], [0.0; 3], 0.001),
    ([0.01, 0.06, -0.005], [0.1, 0.2, -0.05], [0.0, 0.0, 50.0], 0.002),
    ([-0.02, 0.04, 0.01], [-0.3, 0.0, 0.1], [5.0, -2.0, 1.0], 0.0015),
];

/// Every particle frame of the drop, read by VTK, has the four particles with their ids,
/// radii, temperatures and tracers; positions, velocities, spins and force magnitudes equal the
/// trajectory.csv rows of the same time and, for the free particles, the leapfrog closed forms;
/// the landed particle's coordination is 1. The floor frames are triangles of wall 0 in y = 0.
#[test]
fn vtk_frames_of_known_particles_match_the_run() {
    let Some(python) = vtk_python() else {
        return missing("a Python with the `vtk` package", VTK_INSTALL);
    };
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("drop.toml");
    std::fs::write(&scenario, DROP).unwrap();
    let out = dir.path().join("run");
    let o = screwdem(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let vtk = read_vtk(&python, &out);

    let (sh, stats) = csv_table(&out.join("stats.csv"));
    let (th, traj) = csv_table(&out.join("trajectory.csv"));
    let (t_col, count_col, pairs_col, walls_col) =
        (column(&sh, "time_s"), column(&sh, "particles"), column(&sh, "pair_contacts"), column(&sh, "wall_contacts"));
    let times: Vec<f64> = stats.iter().map(|r| r[t_col]).collect();
    assert_eq!(times.len(), 5, "a frame and a stats row every 5 ms from 0 to 20 ms: {times:?}");
    let frames = check_collections(&vtk, &times);

    let dt = 5e-6;
    let g = -9.81;
    for (k, (t, particles_file, geometry_file)) in frames.iter().enumerate() {
        let file = &vtk["files"][particles_file];
        let n = stats[k][count_col] as usize;
        assert_eq!(n, 4);
        let data = check_particle_frame(file, particles_file, n);
        let ids = i64s(&data["id"]["values"]);
        assert_eq!(ids.iter().copied().collect::<BTreeSet<_>>(), (0..4).collect(), "{particles_file}: ids");
        let position = vec3s(&file["coordinates"]);
        let velocity = vec3s(&data["velocity"]["values"]);
        let spin = vec3s(&data["angular_velocity"]["values"]);
        let radius = f64s(&data["radius"]["values"]);
        let temperature = f64s(&data["temperature_c"]["values"]);
        let coordination = i64s(&data["coordination"]["values"]);
        let tracer = i64s(&data["tracer"]["values"]);
        let force = f64s(&data["force_magnitude"]["values"]);
        assert_eq!(
            coordination.iter().sum::<i64>(),
            2 * stats[k][pairs_col] as i64 + stats[k][walls_col] as i64,
            "{particles_file}: Σ coordination = 2·pair contacts + wall contacts of stats.csv"
        );
        let steps = (t / dt).round();
        for (slot, &id) in ids.iter().enumerate() {
            let what = format!("{particles_file} id {id}");
            // The trajectory row of this particle at this time.
            let row = traj
                .iter()
                .find(|r| close(r[column(&th, "t")], *t) && r[column(&th, "id")] == id as f64)
                .unwrap_or_else(|| panic!("{what}: no trajectory row at t = {t}"));
            let at = |name: &str| row[column(&th, name)];
            let xyz = |a: &str, b: &str, c: &str| [at(a), at(b), at(c)];
            let (x, v, w, f) =
                (xyz("x", "y", "z"), xyz("vx", "vy", "vz"), xyz("wx", "wy", "wz"), xyz("fx", "fy", "fz"));
            for c in 0..3 {
                assert!(close(position[slot][c], x[c]), "{what}: position {:?} vs trajectory {x:?}", position[slot]);
                assert!(close(velocity[slot][c], v[c]), "{what}: velocity {:?} vs trajectory {v:?}", velocity[slot]);
                assert!(close(spin[slot][c], w[c]), "{what}: angular velocity {:?} vs trajectory {w:?}", spin[slot]);
            }
            let f_mag = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            assert!(
                (force[slot] - f_mag).abs() <= 1e-12 * f_mag,
                "{what}: force magnitude {} vs |f| {f_mag}",
                force[slot]
            );
            if let Some((x0, v0, w0, r)) = FREE.get(id as usize) {
                // Leapfrog from v(−Δt/2) = v0: v_n = v0 + n·g·Δt, x_n = x0 + n·Δt·v0 + g·Δt²·n(n+1)/2.
                let gravity = [0.0, g, 0.0];
                for c in 0..3 {
                    let v_n = v0[c] + steps * gravity[c] * dt;
                    let x_n = x0[c] + steps * dt * v0[c] + gravity[c] * dt * dt * steps * (steps + 1.0) / 2.0;
                    assert!(
                        (velocity[slot][c] - v_n).abs() < 1e-12,
                        "{what}: velocity {:?}, closed form {c}: {v_n}",
                        velocity[slot]
                    );
                    assert!(
                        (position[slot][c] - x_n).abs() < 1e-12,
                        "{what}: position {:?}, closed form {c}: {x_n}",
                        position[slot]
                    );
                    assert_eq!(spin[slot][c], w0[c], "{what}: a free particle keeps its spin");
                }
                assert_eq!(radius[slot], *r, "{what}: radius");
                assert_eq!((temperature[slot], tracer[slot], coordination[slot]), (80.0, 3, 0), "{what}");
                let weight = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * -g;
                let expected = if k == 0 { 0.0 } else { weight };
                assert!(
                    (force[slot] - expected).abs() <= 1e-12 * weight,
                    "{what}: force {} vs m·g {expected}",
                    force[slot]
                );
            } else {
                assert_eq!(radius[slot], 0.001, "{what}: radius");
                assert_eq!((temperature[slot], tracer[slot]), (25.0, 0), "{what}: default temperature and tracer");
                let touching = x[1] < 0.001;
                assert_eq!(coordination[slot], touching as i64, "{what}: coordination with the floor at y = {}", x[1]);
                assert_eq!(touching, k > 0, "{what}: placed touching the floor, it presses into it");
            }
        }

        // The floor: one plane wall, a square patch of triangles in y = 0, the same every frame.
        let geometry = &vtk["files"][geometry_file];
        let (wall, points) = check_geometry_frame(geometry, geometry_file, 1);
        assert!(wall.iter().all(|&w| w == 0), "{geometry_file}: the floor is wall 0");
        assert!(points.iter().all(|p| p[1] == 0.0), "{geometry_file}: the floor lies in y = 0");
        assert_eq!(geometry["coordinates"], vtk["files"][&frames[0].2]["coordinates"], "{geometry_file}: a fixed wall");
    }
}

/// The periodic screw section (a turning screw and a fixed barrel, pre-filled with thousands of
/// pellets), read by VTK: see [`check_turning_screw_run`]; every pellet lies inside the barrel.
#[test]
fn vtk_frames_of_the_screw_section_match_the_run() {
    let Some(python) = vtk_python() else {
        return missing("a Python with the `vtk` package", VTK_INSTALL);
    };
    let frames = check_turning_screw_run(&python, "screw-section", 2);
    assert!(frames.iter().all(|f| f.len() > 1000), "the channel is pre-filled: {:?}", frames.iter().map(Vec::len));
    // The preset's machine (scenarios/screw-section.toml): barrel radius 25.4 mm, pellets 1.5 mm.
    for p in frames.iter().flatten() {
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        assert!(r + 0.0015 < 0.0254 + 1e-4, "a pellet outside the barrel at {p:?}");
    }
}

/// The paper's whole extruder (screw, barrel with hopper, back wall), flood fed from empty, read
/// by VTK: see [`check_turning_screw_run`]; the first frame has no pellet at all (a file of
/// zero points, every field present and empty), the next ones the fed pellets.
#[test]
fn vtk_frames_of_the_extruder_match_the_run() {
    let Some(python) = vtk_python() else {
        return missing("a Python with the `vtk` package", VTK_INSTALL);
    };
    let frames = check_turning_screw_run(&python, "moysey2005-open", 3);
    assert!(frames[0].is_empty() && frames[1..].iter().all(|f| f.len() > 100), "{:?}", frames.iter().map(Vec::len));
}

/// Runs `preset` for 10 ms with a frame every 5 ms and reads every file with VTK: each particle
/// frame has as many pellets as stats.csv counts at that time, with every field, unique ids,
/// the feed radius, finite values and Σ coordination = 2·pair + wall contacts; each geometry
/// frame is triangles of the `walls` walls, the same triangles every frame, one wall (the screw)
/// turned rigidly about z by −2πN/60·t (clockwise seen from +z) point for point, the others
/// fixed. Returns the pellet centres of each frame.
fn check_turning_screw_run(python: &Path, preset: &str, walls: i64) -> Vec<Vec<[f64; 3]>> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = screwdem(&[
        "run",
        "--preset",
        preset,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.duration=0.0101",
        "--set",
        "output.interval=0.005",
        "--set",
        "output.vtk.interval=0.005",
    ]);
    assert!(o.status.success(), "{preset}: {}", stderr(&o));
    let vtk = read_vtk(python, &out);
    let (sh, stats) = csv_table(&out.join("stats.csv"));
    let t_col = column(&sh, "time_s");
    let times: Vec<f64> = stats.iter().map(|r| r[t_col]).collect();
    assert_eq!(times.len(), 3, "{preset}: frames and stats rows at steps 0, 106 and 212: {times:?}");
    let frames = check_collections(&vtk, &times);
    let scenario = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    let setting = |key: &str| -> f64 {
        let line = scenario.lines().find(|l| l.trim_start().starts_with(key)).unwrap_or_else(|| panic!("no {key}"));
        line.split('=').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap()
    };
    let (rpm, pellet_radius) = (setting("screw_rpm"), setting("radius"));

    let mut centres = Vec::new();
    let mut geometry = Vec::new();
    for (k, (t, particles_file, geometry_file)) in frames.iter().enumerate() {
        let what = format!("{preset} {particles_file}");
        let file = &vtk["files"][particles_file];
        let n = stats[k][column(&sh, "particles")] as usize;
        let data = check_particle_frame(file, &what, n);
        let ids: BTreeSet<i64> = i64s(&data["id"]["values"]).into_iter().collect();
        assert_eq!(ids.len(), n, "{what}: unique ids");
        assert!(f64s(&data["radius"]["values"]).iter().all(|&r| r == pellet_radius), "{what}: radii {pellet_radius}");
        let coordination = i64s(&data["coordination"]["values"]);
        assert!(coordination.iter().all(|&c| c >= 0), "{what}");
        assert_eq!(
            coordination.iter().sum::<i64>(),
            2 * stats[k][column(&sh, "pair_contacts")] as i64 + stats[k][column(&sh, "wall_contacts")] as i64,
            "{what}: Σ coordination = 2·pair contacts + wall contacts of stats.csv"
        );
        for field in ["radius", "temperature_c", "force_magnitude"] {
            assert!(f64s(&data[field]["values"]).iter().all(|x| x.is_finite() && *x >= 0.0), "{what}: {field}");
        }
        for field in ["velocity", "angular_velocity"] {
            assert!(vec3s(&data[field]["values"]).iter().flatten().all(|x| x.is_finite()), "{what}: {field}");
        }
        if k == 0 {
            assert!(vec3s(&data["velocity"]["values"]).iter().flatten().all(|&x| x == 0.0), "{what}: at rest");
        }
        let points = vec3s(&file["coordinates"]);
        assert!(points.iter().flatten().all(|x| x.is_finite()), "{what}: finite centres");
        centres.push(points);
        geometry.push((*t, check_geometry_frame(&vtk["files"][geometry_file], geometry_file, walls)));
    }

    let (_, (wall0, points0)) = &geometry[0];
    let present: BTreeSet<i64> = wall0.iter().copied().collect();
    assert_eq!(present.len() as i64, walls, "{preset}: every wall is drawn");
    let mut turned = BTreeSet::new();
    for (t, (wall, points)) in &geometry[1..] {
        assert_eq!(wall, wall0, "{preset}: the same triangles every frame");
        let angle = -2.0 * std::f64::consts::PI * rpm / 60.0 * t;
        let (sin, cos) = angle.sin_cos();
        let mut moved = BTreeMap::new();
        for (k, (p, q)) in points0.iter().zip(points).enumerate() {
            let w = wall[k / 3];
            let rotated = [cos * p[0] - sin * p[1], sin * p[0] + cos * p[1], p[2]];
            let still = p == q;
            let turned_right = (0..3).all(|c| (rotated[c] - q[c]).abs() < 1e-12);
            assert!(still || turned_right, "{preset} t = {t}: wall {w} point {p:?} went to {q:?}, not {rotated:?}");
            *moved.entry(w).or_insert(0usize) += usize::from(!still);
        }
        for (w, count) in &moved {
            let points_of_wall = 3 * wall.iter().filter(|&&x| x == *w).count();
            // Points on the axis stay put under the turn; a wall either turns (nearly all its
            // points move) or stands still.
            assert!(
                *count == 0 || *count > points_of_wall * 9 / 10,
                "{preset} t = {t}: wall {w} moved {count} of {points_of_wall} points"
            );
            if *count > 0 {
                turned.insert(*w);
            }
        }
    }
    assert_eq!(turned.len(), 1, "{preset}: exactly one wall (the screw) turns: {turned:?}");
    centres
}

/// report.html of a short run, rendered by headless Chromium: the page loads (its DOM has the
/// title and the four embedded charts) and a 1200×2000 screenshot is not blank: a fair share of
/// non-white pixels, many distinct colours, and coloured (chart) pixels.
#[test]
fn report_renders_in_chromium() {
    let Some(chromium) = chromium() else {
        return missing("Chromium (`chromium` or `chromium-browser`)", CHROMIUM_INSTALL);
    };
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("drop.toml");
    std::fs::write(&scenario, DROP).unwrap();
    let out = dir.path().join("run");
    let o = screwdem(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let url = format!("file://{}", out.join("report.html").canonicalize().unwrap().display());
    let browser = |extra: &[&str]| -> Output {
        let profile = tempfile::tempdir().unwrap();
        let mut cmd = Command::new(&chromium);
        // No sandbox (CI runs as root); no background connections (the network is closed).
        cmd.args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run"])
            .args(["--disable-quic", "--disable-background-networking", "--disable-component-update", "--disable-sync"])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .args(extra)
            .arg(&url);
        let o = run_with_timeout(&mut cmd, Duration::from_secs(120)).unwrap();
        assert!(o.status.success(), "chromium failed on {url}: {}", stderr(&o));
        o
    };

    let dom = String::from_utf8_lossy(&browser(&["--dump-dom"]).stdout).into_owned();
    assert!(dom.contains("screwdem report: readers-drop"), "the page did not load: {}", &dom[..dom.len().min(2000)]);
    assert_eq!(dom.matches("src=\"data:image/png;base64,").count(), 4, "four embedded charts");

    let shot = dir.path().join("report.png");
    browser(&[&format!("--screenshot={}", shot.display()), "--window-size=1200,2000"]);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!((info.width, info.height), (1200, 2000), "screenshot size");
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let channels = info.color_type.samples();
    assert!(channels >= 3, "an RGB screenshot: {:?}", info.color_type);
    let (mut non_white, mut coloured) = (0usize, 0usize);
    let mut colours = BTreeSet::new();
    for px in pixels[..info.buffer_size()].chunks_exact(channels) {
        let (r, g, b) = (px[0], px[1], px[2]);
        if r.min(g).min(b) < 240 {
            non_white += 1;
        }
        if r.max(g).max(b) - r.min(g).min(b) > 80 {
            coloured += 1;
        }
        colours.insert((r >> 3, g >> 3, b >> 3));
    }
    let total = (info.width * info.height) as usize;
    let share = non_white as f64 / total as f64;
    assert!(share > 0.03, "screenshot {}: only {:.2} % non-white pixels", shot.display(), 100.0 * share);
    assert!(colours.len() >= 16, "screenshot: only {} distinct colours", colours.len());
    assert!(coloured > total / 2000, "screenshot: {coloured} coloured pixels, the charts did not draw");
}
