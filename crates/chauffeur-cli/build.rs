//! Records the git commit the program is built from (for the provenance of its outputs), when it
//! is built from a checkout; a build from a packaged crate has none.

fn main() {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    if let Some(c) = commit {
        println!("cargo:rustc-env=CHAUFFEUR_GIT_COMMIT={c}");
    }
    for p in ["../../.git/HEAD", "../../.git/refs/heads", "../../.git/packed-refs"] {
        println!("cargo:rerun-if-changed={p}");
    }
}
