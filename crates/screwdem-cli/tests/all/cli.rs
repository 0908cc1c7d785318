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
