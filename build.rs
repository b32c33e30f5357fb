//! Capture the build's provenance for the run archive: git commit and
//! dirty flag, rustc version, target triple.

use std::process::Command;

fn output(cmd: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(cmd).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = output("git", &["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    // Dirty = tracked files differ from HEAD (untracked files do not count).
    let dirty = match output("git", &["status", "--porcelain", "--untracked-files=no"]) {
        Some(s) => (!s.is_empty()).to_string(),
        None => "unknown".into(),
    };
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let rustc_version = output(&rustc, &["--version"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=LANDING_FSI_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=LANDING_FSI_GIT_DIRTY={dirty}");
    println!("cargo:rustc-env=LANDING_FSI_RUSTC={rustc_version}");
    println!(
        "cargo:rustc-env=LANDING_FSI_TARGET={}",
        std::env::var("TARGET").unwrap_or_default()
    );
    // Re-run when HEAD or the index moves.
    for p in [".git/HEAD", ".git/index"] {
        if std::path::Path::new(p).exists() {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    if let Some(r) = output("git", &["symbolic-ref", "-q", "HEAD"]) {
        let p = format!(".git/{r}");
        if std::path::Path::new(&p).exists() {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    // The dirty flag depends on every tracked source file.
    for p in ["build.rs", "Cargo.toml", "src", "schemas", "examples"] {
        println!("cargo:rerun-if-changed={p}");
    }
}
