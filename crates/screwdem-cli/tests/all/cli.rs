//! The command line end to end: exit codes, error messages, output safety, determinism.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn screwdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_screwdem")).args(args).output().expect("screwdem runs")
}

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write_scenario(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Every preset validates.
#[test]
fn every_preset_checks() {
    let list = screwdem(&["presets"]);
    assert!(list.status.success());
    let names: Vec<String> = String::from_utf8_lossy(&list.stdout)
        .lines()
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect();
    assert!(names.len() >= 3, "presets: {names:?}");
    for name in names {
        let shown = screwdem(&["preset", &name]);
        assert!(shown.status.success());
        let dir = tempfile::tempdir().unwrap();
        let file = write_scenario(dir.path(), "p.toml", &String::from_utf8_lossy(&shown.stdout));
        let check = screwdem(&["check", file.to_str().unwrap()]);
        assert!(check.status.success(), "preset {name}: {}", stderr(&check));
        assert!(String::from_utf8_lossy(&check.stdout).contains("steps"), "check prints derived quantities");
    }
}

/// A bad value exits 2 naming the key, its line and the valid range.
#[test]
fn bad_restitution_names_key_line_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenarios().join("oblique-impact.toml")).unwrap();
    let bad = text.replacen("restitution = 0.5", "restitution = 1.5", 1);
    let line = bad.lines().position(|l| l.contains("restitution = 1.5")).unwrap() + 1;
    let file = write_scenario(dir.path(), "bad.toml", &bad);
    let out = screwdem(&["check", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("contact[0].normal.restitution"), "{err}");
    assert!(err.contains(&format!("bad.toml:{line}:")), "line {line} in: {err}");
    assert!(err.contains("0 < e ≤ 1"), "{err}");
}

/// An unknown key exits 2 with a did-you-mean hint.
#[test]
fn unknown_key_suggests_the_right_one() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenarios().join("oblique-impact.toml")).unwrap();
    let file = write_scenario(dir.path(), "bad.toml", &text.replacen("duration =", "durration =", 1));
    let out = screwdem(&["check", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("durration") && err.contains("did you mean `duration`"), "{err}");
}

/// A time step above the stability limit is refused, a `--set` override is validated like the file.
#[test]
fn unstable_time_step_is_refused_also_via_set() {
    let file = scenarios().join("oblique-impact.toml");
    let out = screwdem(&["check", file.to_str().unwrap(), "--set", "time.dt=1e-3"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("time.dt") && err.contains("stability limit"), "{err}");
}

/// `run` refuses to overwrite an existing folder without `--force`.
#[test]
fn run_refuses_existing_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let file = scenarios().join("oblique-impact.toml");
    let args =
        ["run", file.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--quiet", "--set", "time.duration=1e-4"];
    let out = screwdem(&args);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--force"));
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(screwdem(&forced).status.success());
    assert!(out_dir.join("summary.json").exists());
}

/// The same scenario and seed give bit-identical outputs with 1 and 2 threads.
#[test]
fn results_do_not_depend_on_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let file = scenarios().join("hopper-discharge.toml");
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out_dir = dir.path().join(format!("t{threads}"));
        let o = screwdem(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--quiet",
            "--threads",
            threads,
            "--set",
            "time.duration=0.15",
            "--set",
            "particles.0.pour.count=600",
            "--set",
            "output.trajectory={ ids = [0, 17, 599], interval = 1e-3 }",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        outputs.push((
            std::fs::read(out_dir.join("stats.csv")).unwrap(),
            std::fs::read(out_dir.join("trajectory.csv")).unwrap(),
            std::fs::read(out_dir.join("vtk/particles_00007.vtp")).unwrap(),
        ));
    }
    assert!(outputs[0] == outputs[1], "outputs differ between 1 and 2 threads");
}

/// The same scenario, seed and thread count give the same summary.json, timings aside.
#[test]
fn summary_is_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    let mut summaries = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("r{k}"));
        let mut args = short_hopper(&out, "0.1");
        args.extend(["--threads".to_string(), "2".to_string()]);
        let o = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(&args).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let mut s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        for timing in ["wall_time_s", "particle_steps_per_second", "stages_s", "memory"] {
            s.as_object_mut().unwrap().remove(timing);
        }
        summaries.push(s);
    }
    assert_eq!(summaries[0], summaries[1]);
    assert!(summaries[0]["kinetic_energy_j"].as_f64().unwrap() > 0.0);
}

/// Arguments of a short hopper run writing to `out` for `duration` seconds.
fn short_hopper(out: &Path, duration: &str) -> Vec<String> {
    let file = scenarios().join("hopper-discharge.toml");
    [
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        &format!("time.duration={duration}"),
        "--set",
        "particles.0.pour.count=400",
        "--set",
        "output.trajectory={ ids = [3, 200], interval = 1e-3 }",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn outputs(dir: &Path) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    let last = std::fs::read_dir(dir.join("vtk")).unwrap().flatten().map(|e| e.path()).max().unwrap();
    (
        std::fs::read(dir.join("stats.csv")).unwrap(),
        std::fs::read(dir.join("trajectory.csv")).unwrap(),
        std::fs::read(last).unwrap(),
    )
}

/// A run of 2T in one go, a run of T resumed to 2T, and a run interrupted by SIGINT at an
/// arbitrary moment and resumed give byte-identical outputs (stats, trajectories, last frame:
/// positions, velocities, spins, forces at full precision).
#[test]
fn resume_continues_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(short_hopper(&whole, "0.5")).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));

    let halves = dir.path().join("halves");
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(short_hopper(&halves, "0.25")).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = screwdem(&["resume", halves.to_str().unwrap(), "--duration", "0.5", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(outputs(&whole) == outputs(&halves), "T + resumed T differs from 2T");
    // The resumed summary's stage timers cover every segment: as many neighbour rebuilds as the
    // straight run, and a finished run resumed with nothing left to run keeps its timers.
    let summary = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
    };
    let rebuilds = |dir: &Path| summary(dir)["stages_s"]["rebuilds"].as_u64().unwrap();
    let (straight, resumed) = (rebuilds(&whole), rebuilds(&halves));
    assert_eq!(resumed, straight, "neighbour rebuilds of the straight and the resumed run");
    // The discharge's fastest pellets get the wider skin at some rebuilds, so the lists rebuilt
    // on resume depend on the saved skin classes too.
    let fast = summary(&whole)["stages_s"]["fast_skin_rebuilds"].as_u64().unwrap();
    assert!(fast > 0 && fast < straight, "{fast} of {straight} rebuilds with fast skins");
    let first = dir.path().join("first");
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(short_hopper(&first, "0.25")).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let timers = summary(&first)["stages_s"].clone();
    assert!(timers["pair_forces"].as_f64().unwrap() > 0.0);
    let o = screwdem(&["resume", first.to_str().unwrap(), "--duration", "0.25", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(summary(&first)["resumed"], 1);
    assert_eq!(summary(&first)["stages_s"], timers, "stage timers after a resume with nothing to run");

    let interrupted = dir.path().join("interrupted");
    let mut child = Command::new(env!("CARGO_BIN_EXE_screwdem"))
        .args(short_hopper(&interrupted, "0.5"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    let status = child.wait().unwrap();
    if status.code() == Some(130) {
        let o = screwdem(&["resume", interrupted.to_str().unwrap(), "--quiet"]);
        assert!(o.status.success(), "{}", stderr(&o));
    } else {
        // The run finished before the signal arrived (a very fast machine): nothing to resume.
        assert!(status.success());
    }
    assert!(outputs(&whole) == outputs(&interrupted), "interrupted and resumed run differs");
}

/// A truncated newest checkpoint is reported and the previous one is used.
#[test]
fn corrupt_checkpoint_falls_back_to_previous() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(short_hopper(&run_dir, "0.05")).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let mut files: Vec<_> =
        std::fs::read_dir(run_dir.join("checkpoints")).unwrap().flatten().map(|e| e.path()).collect();
    files.sort();
    assert_eq!(files.len(), 2, "the last two checkpoints are kept: {files:?}");
    let newest = files.last().unwrap();
    let bytes = std::fs::read(newest).unwrap();
    std::fs::write(newest, &bytes[..bytes.len() / 2]).unwrap();
    let o = screwdem(&["resume", run_dir.to_str().unwrap(), "--duration", "0.06", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("truncated"), "{}", stderr(&o));
    for f in std::fs::read_dir(run_dir.join("checkpoints")).unwrap().flatten() {
        std::fs::write(f.path(), b"garbage").unwrap();
    }
    let o = screwdem(&["resume", run_dir.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no usable checkpoint"), "{}", stderr(&o));
}

/// The periodic screw section (turning screw, barrel, pre-filled channel, heat on) gives
/// bit-identical outputs with 1 and 2 threads, positions and temperatures included.
#[test]
fn screw_section_does_not_depend_on_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let file = scenarios().join("screw-section.toml");
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out_dir = dir.path().join(format!("t{threads}"));
        let o = screwdem(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--quiet",
            "--threads",
            threads,
            "--set",
            "time.duration=0.04",
            "--set",
            "output.interval=0.005",
            "--set",
            "output.vtk={ interval = 0.04 }",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        outputs.push((
            std::fs::read(out_dir.join("stats.csv")).unwrap(),
            std::fs::read(out_dir.join("vtk/particles_00001.vtp")).unwrap(),
        ));
    }
    assert!(outputs[0] == outputs[1], "outputs differ between 1 and 2 threads");
}

/// A sweep runs the product of its lists; an invalid case (a time step too large for the
/// flight speed) is reported and skipped while the others run; the table and charts list
/// every case.
#[test]
fn sweep_runs_the_product_and_survives_a_bad_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let o = screwdem(&[
        "sweep",
        "--preset",
        "screw-section",
        "--set",
        "operation.screw_rpm=50,100",
        "--set",
        "time.dt=4.72e-5,1e-3",
        "--set",
        "time.duration=0.02",
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 of 4 cases failed"), "{}", stderr(&o));
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows.len(), 5, "{table}");
    assert!(rows[1].starts_with("case-000,50,4.72e-5,0.02,ok,50,"), "{table}");
    assert!(rows[2].contains("invalid"), "{table}");
    assert!(rows[3].starts_with("case-002,100,4.72e-5,0.02,ok,100,"), "{table}");
    for name in ["throughput", "specific-throughput", "torque", "power", "coordination"] {
        let png = std::fs::read(out.join(format!("sweep-{name}.png"))).unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
        assert!(out.join(format!("sweep-{name}.svg")).exists());
    }
    assert!(out.join("case-002/summary.json").exists() && !out.join("case-001").exists());
}

/// `report DIR` rebuilds report.html and its charts from a finished run's files alone; the
/// page embeds the charts and shows the summary; a folder that is no run is bad input.
#[test]
fn report_regenerates_from_run_files() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(short_hopper(&run_dir, "0.05")).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(run_dir.join("report.html")).unwrap();
    std::fs::remove_dir_all(run_dir.join("plots")).unwrap();
    let o = screwdem(&["report", run_dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(run_dir.join("report.html")).unwrap();
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 4, "four embedded charts");
    assert!(html.contains("<th>pellets inserted</th><td>400</td>"), "summary table: {}", &html[..html.len().min(2000)]);
    for stem in ["throughput", "torque", "particles", "kinetic-energy"] {
        assert_eq!(&std::fs::read(run_dir.join(format!("plots/{stem}.png"))).unwrap()[..4], b"\x89PNG");
    }
    let o = screwdem(&["report", dir.path().join("nothing").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// `walls.csv` holds the load on each wall per stats row, `summary.json` `walls` the last
/// step's: 300 pellets settled in the Janssen tube (scenarios/validation/janssen.toml) and at
/// rest again after the floor was lowered push on the tube and the floor with their whole
/// weight: averaged over the last 0.25 s (the latching contacts keep the bed ringing by about
/// 1 %), Σ F_y = −M·g to 0.5 % (static equilibrium: the pair forces cancel), with no net
/// sideways force (≤ 1 % of M·g). The summary names the walls in the columns' order, with the
/// last step's floor load within the ringing of the late mean. Each wall's summed normal force:
/// the flat floor's is its whole vertical load (to round-off), and the tube's friction stays
/// within μ = 0.28 of the tube's.
#[test]
fn wall_loads_balance_the_weight_of_a_settled_column() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("janssen");
    let scenario = scenarios().join("validation/janssen.toml");
    let run = screwdem(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "particles.0.pour.count=300",
        "--set",
        "output.interval=0.01",
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let weight = 300.0 * 945.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.0015f64.powi(3) * 9.81;
    let mut csv = csv::Reader::from_path(out.join("walls.csv")).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header.len(), 1 + 7 * 2, "time and seven columns for the tube and the floor");
    let rows: Vec<Vec<f64>> =
        csv.records().map(|r| r.unwrap().iter().map(|x| x.parse::<f64>().unwrap()).collect()).collect();
    let late: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] >= 1.35 - 1e-9).collect();
    assert!(late.len() >= 24, "{} rows after 1.35 s", late.len());
    let sum = |suffix: &str| {
        let columns: Vec<usize> = (0..header.len()).filter(|&c| header[c].ends_with(suffix)).collect();
        assert_eq!(columns.len(), 2, "{suffix}");
        late.iter().map(|r| columns.iter().map(|&c| r[c]).sum::<f64>()).sum::<f64>() / late.len() as f64
    };
    let (fx, fy, fz) = (sum("_fx_n"), sum("_fy_n"), sum("_fz_n"));
    eprintln!("mean Σ F = [{fx}, {fy}, {fz}] N over {} rows, weight {weight} N", late.len());
    assert!((fy + weight).abs() < 0.005 * weight, "Σ F_y = {fy} N against −M·g = {} N", -weight);
    assert!(fx.hypot(fz) < 0.01 * weight, "sideways [{fx}, {fz}] N");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let names: Vec<&str> = summary["walls"].as_array().unwrap().iter().map(|w| w["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["tube", "floor"]);
    for (k, name) in names.iter().enumerate() {
        assert_eq!(header[1 + 7 * k], format!("{name}_fx_n"), "walls in scenario order");
        assert_eq!(header[7 + 7 * k], format!("{name}_normal_n"));
    }
    // The floor is horizontal, so its contacts' normal forces make all of its vertical load;
    // on the tube every contact's friction is capped by μ = 0.28 times its normal force.
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (floor_fy, floor_n) = (column("floor_fy_n"), column("floor_normal_n"));
    let (tube_fy, tube_n) = (column("tube_fy_n"), column("tube_normal_n"));
    for r in &late {
        assert!(
            (r[floor_fy] + r[floor_n]).abs() <= 1e-9 * r[floor_n],
            "floor: F_y {} N, ΣN {} N",
            r[floor_fy],
            r[floor_n]
        );
        assert!(
            r[tube_n] > 0.0 && r[tube_fy].abs() <= 0.28 * r[tube_n] * (1.0 + 1e-9),
            "tube: F_y {}, ΣN {}",
            r[tube_fy],
            r[tube_n]
        );
    }
    let (floor_load, floor_normal) =
        (summary["walls"][1]["force_n"][1].as_f64().unwrap(), summary["walls"][1]["normal_n"].as_f64().unwrap());
    assert!((floor_load + floor_normal).abs() <= 1e-9 * floor_normal, "summary: {floor_load} N, ΣN {floor_normal} N");
    let floor = summary["walls"][1]["force_n"][1].as_f64().unwrap();
    let column = header.iter().position(|h| h == "floor_fy_n").unwrap();
    let mean = late.iter().map(|r| r[column]).sum::<f64>() / late.len() as f64;
    assert!((floor / mean - 1.0).abs() < 0.05, "the last step's floor load {floor} N, the late mean {mean} N");
}
