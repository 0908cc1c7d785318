//! `screwdem validate`: a cheap subset of the suite writes both reports with verdict rows, the
//! run folders and embedded plots; bad arguments exit 2.

use std::process::{Command, Output};

fn screwdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_screwdem")).args(args).output().expect("screwdem runs")
}

/// The Darnell–Mol check (no run) passes every row and writes both reports with the plot
/// embedded in the HTML.
#[test]
fn darnell_mol_check_writes_reports() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o =
        screwdem(&["validate", "--quick", "--only", "darnell-mol", "--out", out.to_str().unwrap(), "--threads", "1"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.trim_end().lines().last().unwrap().contains("none failed"), "{stdout}");
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    assert!(md.contains("| darnell-mol | solids conveying angle θ | **pass** |"), "{md}");
    assert!(md.contains("19.34°") && !md.contains("**fail**"), "{md}");
    let html = std::fs::read_to_string(out.join("validation.html")).unwrap();
    assert!(html.contains("data:image/png;base64,iVBORw0KGgo"), "plot embedded");
    assert!(!html.contains("http://") && !html.contains("https://"), "no external URLs");
    assert!(html.contains("class=\"pass\""));
}

/// One short run through the suite (the periodic section shortened by `--set`): the case's run
/// folder exists, the report lists it and its verdict rows, and says it was a smoke test.
#[test]
fn shortened_screw_section_runs_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    const SHORT: [&str; 6] =
        ["--set", "time.duration=0.04", "--set", "probes.average_from=0.02", "--set", "output.interval=0.005"];
    // `validate --quick --only screw-section --out OUT`, then `extra`.
    let section = |extra: &[&str]| {
        let mut args = vec!["validate", "--quick", "--only", "screw-section", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        screwdem(&args)
    };
    let o = section(&SHORT);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("validation completed"), "{stdout}");
    assert!(out.join("runs/screw-section/summary.json").is_file());
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    assert!(md.contains("Smoke test"), "{md}");
    assert!(md.contains("`runs/screw-section`"), "{md}");
    let rows = md.lines().filter(|l| l.starts_with("| screw-section |")).count();
    assert!(rows >= 6, "verdict rows: {rows}\n{md}");
    assert!(
        md.lines()
            .filter(|l| l.starts_with("| screw-section |"))
            .all(|l| ["**pass**", "**fail**", "**not-measured**"].iter().any(|v| l.ends_with(&format!("{v} |")))),
        "{md}"
    );
    assert!(out.join("figures/section_cross.png").is_file());
    // The same invocation with --reuse takes the finished case instead of running it again.
    let reuse = [&["--reuse"][..], &SHORT].concat();
    let again = section(&reuse);
    assert!(again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("case `screw-section` reused"));
    // Its line in the runs table gives the run's own wall time, not this invocation's zero.
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    let line = md.lines().find(|l| l.starts_with("| `runs/screw-section` |")).unwrap();
    assert!(line.ends_with("| ok (reused) |") && !line.contains("| 0.0 |"), "{line}");
    // A case whose scenario text is not the one the suite would run now is run again.
    let recorded = out.join("runs/screw-section/scenario.toml");
    let text = std::fs::read_to_string(&recorded).unwrap();
    std::fs::write(&recorded, format!("{text}# edited\n")).unwrap();
    let edited = section(&reuse);
    assert!(edited.status.success());
    assert!(!String::from_utf8_lossy(&edited.stderr).contains("reused"), "{}", String::from_utf8_lossy(&edited.stderr));
    assert_eq!(std::fs::read_to_string(&recorded).unwrap(), text, "run again with the suite's scenario");
    assert_eq!(
        std::fs::read_to_string(out.join("validation.md"))
            .unwrap()
            .lines()
            .filter(|l| l.starts_with("| screw-section |"))
            .count(),
        rows
    );
    let summary = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("runs").join(name).join("summary.json")).unwrap())
            .unwrap()
    };
    let finished = summary("screw-section");

    // --report-only with other overrides runs nothing: the case is reported as not run.
    let o = section(&["--report-only", "--set", "time.duration=0.05"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    assert!(md.contains("has not been run (--report-only"), "{md}");
    assert!(!md.contains("**pass**"), "nothing measured: {md}");
    assert_eq!(summary("screw-section")["kinetic_energy_j"], finished["kinetic_energy_j"], "the case was not rerun");

    // An unfinished case (its checkpoints kept, no summary and no completion stamp, as when
    // the suite is killed) is resumed by --reuse, bit for bit: from the final checkpoint there
    // is nothing left to run.
    std::fs::remove_file(out.join("runs/screw-section/validate-case.json")).unwrap();
    std::fs::remove_file(out.join("runs/screw-section/summary.json")).unwrap();
    let again = section(&reuse);
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    assert!(String::from_utf8_lossy(&again.stderr).contains("case `screw-section` resumed from its last checkpoint"));
    let resumed = summary("screw-section");
    assert_eq!(resumed["resumed"], 1);
    for key in ["kinetic_energy_j", "steps", "particles", "coordination", "velocity"] {
        assert_eq!(resumed[key], finished[key], "`{key}` after resuming");
    }
    assert!(out.join("runs/screw-section/validate-case.json").is_file());

    // A case finished by hand (`screwdem resume DIR`, as an interrupted case's message says)
    // has a summary but no completion stamp: it is taken when it ran all the case's steps and
    // lost no pellet, and not when it stopped short (a resume to a shorter --duration) or lost
    // pellets. --report-only runs nothing, so a case not taken reads as not run.
    std::fs::remove_file(out.join("runs/screw-section/validate-case.json")).unwrap();
    let summary_path = out.join("runs/screw-section/summary.json");
    let summary_text = std::fs::read_to_string(&summary_path).unwrap();
    let report_only = [&["--report-only"][..], &SHORT].concat();
    let o = section(&report_only);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("case `screw-section` reused") && stderr.contains("finished outside the suite"),
        "{stderr}"
    );
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    assert_eq!(md.lines().filter(|l| l.starts_with("| screw-section |")).count(), rows, "{md}");
    for (pointer, value) in [("/steps", resumed["steps"].as_u64().unwrap() - 1), ("/particles/lost", 1)] {
        let mut edited = resumed.clone();
        *edited.pointer_mut(pointer).unwrap() = value.into();
        std::fs::write(&summary_path, edited.to_string()).unwrap();
        let o = section(&report_only);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
        assert!(md.contains("case `screw-section` has not been run (--report-only"), "{pointer} = {value}: {md}");
    }
    std::fs::write(&summary_path, summary_text).unwrap();

    // --case runs only the named case: the time-step check takes the finished section, runs the
    // other seed and leaves the halved-dt case not run.
    let numerics = |extra: &[&str]| {
        let mut args = vec!["validate", "--quick", "--only", "numerics", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        args.extend_from_slice(&SHORT);
        screwdem(&args)
    };
    let o = numerics(&["--case", "screw-section-seed-4"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("case `screw-section` reused"), "{stderr}");
    assert!(out.join("runs/screw-section-seed-4/summary.json").is_file());
    assert!(!out.join("runs/screw-section-dt-half").exists());
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    assert!(md.contains("case `screw-section-dt-half` has not been run (not among --case"), "{md}");
    assert_eq!(summary("screw-section")["kinetic_energy_j"], finished["kinetic_energy_j"], "the section was not rerun");
    // A --case that none of the selected checks has is a usage error naming the valid ones.
    let o = numerics(&["--case", "no-such-case"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("`no-such-case`") && stderr.contains("screw-section-dt-half"), "{stderr}");
}

/// A check whose cases have not run gives a not-measured row for each, saying why: the full
/// suite's `sensitivity` check under --report-only with nothing run (seven whole-machine cases
/// and the two tangential-stiffness sections).
#[test]
fn report_only_names_every_case_not_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = screwdem(&["validate", "--only", "sensitivity", "--report-only", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("validation.md")).unwrap();
    let not_run: Vec<&str> = md
        .lines()
        .filter(|l| l.contains("has not been run (--report-only") && l.ends_with("**not-measured** |"))
        .collect();
    assert_eq!(not_run.len(), 9, "{md}");
    for case in ["restricted-100-gap-5.5mm", "open-100-hopper-1D", "screw-section-kt0-107", "screw-section-kt0-375"] {
        assert!(not_run.iter().any(|l| l.starts_with(&format!("| {case}"))), "{case}: {md}");
    }
}

/// An unknown check and a missing --out are usage errors (exit 2).
#[test]
fn bad_arguments_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = screwdem(&["validate", "--only", "no-such-check", "--out", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("darnell-mol"));
    assert_eq!(screwdem(&["validate", "--quick"]).status.code(), Some(2));
}
