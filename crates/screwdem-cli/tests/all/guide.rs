//! The user guide's commands run as written (with durations cut to a few hundred steps), so
//! docs/user-guide.md stays true.

use std::path::Path;
use std::process::Command;

/// Every `$ ` command of the guide's console blocks, in order.
fn guide_commands() -> Vec<String> {
    let guide =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/user-guide.md")).unwrap();
    let mut commands = Vec::new();
    let mut in_console = false;
    for line in guide.lines() {
        if line.starts_with("```") {
            in_console = line.trim() == "```console";
            continue;
        }
        if in_console && let Some(cmd) = line.strip_prefix("$ ") {
            commands.push(cmd.to_string());
        }
    }
    commands
}

/// Runs the guide's commands in a scratch folder with the built `screwdem` first on PATH; the
/// build and PATH steps are replaced by that. Each command must exit 0.
#[test]
fn the_user_guide_runs() {
    let commands = guide_commands();
    assert!(commands.len() >= 9, "the guide lost its commands: {commands:?}");
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_screwdem")).parent().unwrap().to_path_buf();
    let path = format!("{}:{}", bin_dir.display(), std::env::var("PATH").unwrap_or_default());
    let work = tempfile::tempdir().unwrap();
    for cmd in commands {
        if cmd.starts_with("cargo build") || cmd.starts_with("export PATH") {
            continue;
        }
        let short = cmd.replace("time.duration=2", "time.duration=0.01").replace("--duration 4", "--duration 0.02");
        let o = Command::new("sh").arg("-c").arg(&short).current_dir(work.path()).env("PATH", &path).output().unwrap();
        assert!(
            o.status.success(),
            "`{short}` failed ({:?}):\n{}\n{}",
            o.status.code(),
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(work.path().join("runs/speeds/sweep.csv").exists());
    assert!(work.path().join("runs/paper/machine.vtp").exists());
}
