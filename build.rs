//! Capture the build's provenance for the run archive: git commit and
//! dirty flag, rustc version, target triple.
//!
//! The script never changes a file it watches: were it to, the next cargo
//! invocation would run it again and compile the crate a second time (a
//! fresh clone did, issue 30: `git status` refreshed the index's stat cache
//! and rewrote `.git/index`, which was watched). So every git command runs
//! with `GIT_OPTIONAL_LOCKS=0` (git writes nothing it may skip), and the
//! index is not watched at all: what the flag reports, whether a tracked
//! file differs from HEAD, changes with HEAD or with those files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn stdout_of(cmd: &mut Command) -> Option<String> {
    let out = cmd.output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// A git command's output. `GIT_OPTIONAL_LOCKS=0`: `git status` reads the
/// index without writing back the stat information it refreshed.
fn git(args: &[&str]) -> Option<String> {
    stdout_of(
        Command::new("git")
            .env("GIT_OPTIONAL_LOCKS", "0")
            .args(args),
    )
}

/// Where git keeps `name` (`.git/HEAD`, or the common folder's for a
/// linked worktree's branches).
fn git_path(name: &str) -> Option<PathBuf> {
    git(&["rev-parse", "--git-path", name]).map(PathBuf::from)
}

fn watch(p: &Path) {
    println!("cargo:rerun-if-changed={}", p.display());
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    // Dirty = tracked files differ from HEAD (untracked files do not count).
    let dirty = match git(&["status", "--porcelain", "--untracked-files=no"]) {
        Some(s) => (!s.is_empty()).to_string(),
        None => "unknown".into(),
    };
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let rustc_version =
        stdout_of(Command::new(&rustc).arg("--version")).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=LANDING_FSI_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=LANDING_FSI_GIT_DIRTY={dirty}");
    println!("cargo:rustc-env=LANDING_FSI_RUSTC={rustc_version}");
    println!(
        "cargo:rustc-env=LANDING_FSI_TARGET={}",
        std::env::var("TARGET").unwrap_or_default()
    );
    // Re-run when the commit moves: HEAD (a checkout), the branch it names
    // (a commit, a reset), packed-refs (where a clone or `git pack-refs`
    // may keep that branch). A path that does not exist is not declared:
    // cargo would re-run the script at every build.
    let existing = |p: PathBuf| p.exists().then_some(p);
    if let Some(p) = git_path("HEAD").and_then(existing) {
        watch(&p);
    }
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        // A branch only in packed-refs has no file of its own until the
        // next commit writes one: then watch the folder it will be written
        // in (the nearest one that exists, inside refs/).
        if let (Some(mut p), Some(refs)) = (git_path(&branch), git_path("refs")) {
            while !p.exists() && p != refs {
                match p.parent() {
                    Some(up) => p = up.to_path_buf(),
                    None => break,
                }
            }
            if p.exists() && p.starts_with(&refs) {
                watch(&p);
            }
        }
    }
    for name in ["packed-refs", "reftable"] {
        if let Some(p) = git_path(name).and_then(existing) {
            watch(&p);
        }
    }
    // The dirty flag depends on every tracked source file of the build.
    for p in [
        "build.rs",
        "Cargo.toml",
        "Cargo.lock",
        "src",
        "schemas",
        "examples",
    ] {
        watch(Path::new(p));
    }
}
