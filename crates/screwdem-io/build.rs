//! Records the git commit the crate is built from (for `manifest.json`), when git knows it.
fn main() {
    if let Ok(out) = std::process::Command::new("git").args(["rev-parse", "HEAD"]).output()
        && out.status.success()
    {
        let commit = String::from_utf8_lossy(&out.stdout).trim().to_string();
        println!("cargo:rustc-env=SCREWDEM_GIT_COMMIT={commit}");
    }
    println!("cargo:rerun-if-changed=../../.git/HEAD");
}
