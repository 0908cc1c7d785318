//! The LAMMPS chute port (bench/chute/convert.py): the converted scenario, on a subset (the
//! 2,000 lowest moving spheres on the frozen base), runs without losses and gives bit-identical
//! results for 1 and 2 threads.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

#[test]
fn chute_port_runs_and_is_bit_identical_for_1_and_2_threads() {
    let root = repo_root();
    let data = root.join("../shared/bench/data.chute");
    if !data.exists() {
        eprintln!("skipped: {} not found", data.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("chute.toml");
    let converted = Command::new("python3")
        .arg(root.join("bench/chute/convert.py"))
        .arg(&data)
        .args(["--limit", "2000", "--steps", "300", "--stats-every", "50", "--out"])
        .arg(&scenario)
        .output();
    let Ok(converted) = converted else {
        eprintln!("skipped: python3 not available");
        return;
    };
    assert!(converted.status.success(), "convert.py failed: {}", String::from_utf8_lossy(&converted.stderr));
    let text = std::fs::read_to_string(&scenario).unwrap();
    assert!(text.contains("frozen = true") && text.contains(r#"periodic = ["x", "y"]"#));

    let run = |threads: &str| -> (String, serde_json::Value) {
        let out = dir.path().join(format!("run-{threads}"));
        let o = Command::new(env!("CARGO_BIN_EXE_screwdem"))
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(&out)
            .args(["--threads", threads, "--quiet"])
            .output()
            .unwrap();
        assert!(o.status.success(), "run failed: {}", String::from_utf8_lossy(&o.stderr));
        let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        (stats, summary)
    };
    let (stats1, summary1) = run("1");
    let (stats2, summary2) = run("2");
    assert_eq!(summary1["particles"]["in_system"], 2912);
    assert_eq!(summary1["particles"]["lost"], 0);
    // Contacts with the base and within the layer are exercised.
    let last = stats1.lines().last().unwrap().to_string();
    let header: Vec<&str> = stats1.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let fields: Vec<&str> = last.split(',').collect();
    assert!(fields[col("pair_contacts")].parse::<u64>().unwrap() > 300, "{last}");
    assert_eq!(stats1, stats2, "stats.csv differs between 1 and 2 threads");
    assert_eq!(summary1["kinetic_energy_j"], summary2["kinetic_energy_j"]);
}
