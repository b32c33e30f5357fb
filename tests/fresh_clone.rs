//! What a new user does: clone the repository, `cargo build --release`,
//! build again. The second build compiles nothing of `landing-fsi` (issue
//! 30: the build script's `git status` rewrote `.git/index`, which it
//! watched, so the second build ran it again and compiled the crate a
//! second time). And the archive's build metadata stays right: the clone's
//! commit, clean; dirty once a tracked file is edited; clean again once the
//! edit is undone.
//!
//! The clone is of this repository's HEAD (what is committed: uncommitted
//! changes are not in a clone). Its builds go to a target folder of their
//! own, `<target>/tmp/fresh-clone-test`, kept between runs so that only
//! `landing-fsi` is compiled each time, not its dependencies: not this
//! build's target folder, which `cargo test` keeps locked while the tests
//! run (a build into it would wait forever).
//!
//! `--release` because that is the README's build (`cargo run --release`).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A temporary folder removed on drop, also when the test fails.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(cmd: &mut Command) -> std::process::Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed: {}\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn git(dir: &Path) -> Command {
    let mut c = Command::new("git");
    // Read-only queries here must not rewrite this checkout's index either.
    c.current_dir(dir).env("GIT_OPTIONAL_LOCKS", "0");
    c
}

/// One build of the clone, as cargo reports it.
struct Build {
    /// `landing-fsi`'s artifacts (lib, bins, build script): (target name, fresh).
    artifacts: Vec<(String, bool)>,
    stderr: String,
}

impl Build {
    fn compiled(&self) -> Vec<&str> {
        self.artifacts
            .iter()
            .filter(|(_, fresh)| !fresh)
            .map(|(name, _)| name.as_str())
            .collect()
    }
}

fn cargo(clone: &Path, target: &Path) -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| env!("CARGO").into()));
    c.current_dir(clone)
        .env("CARGO_TARGET_DIR", target)
        .env_remove("CARGO_BUILD_TARGET_DIR");
    c
}

fn build(clone: &Path, target: &Path) -> Build {
    let out = run(cargo(clone, target).args([
        "build",
        "--release",
        "--locked",
        "--message-format=json",
    ]));
    let manifest = clone.join("Cargo.toml");
    let artifacts = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact")
        .filter(|m| m["manifest_path"].as_str().map(Path::new) == Some(manifest.as_path()))
        .map(|m| {
            let kind = m["target"]["kind"][0].as_str().unwrap_or("?").to_string();
            let name = m["target"]["name"].as_str().unwrap_or("?").to_string();
            (format!("{name} ({kind})"), m["fresh"] == true)
        })
        .collect();
    Build {
        artifacts,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The build metadata a run of the clone's binary archives: (commit, dirty).
fn archived_build(bin: &Path, config: &Path, dir: &Path) -> (String, String) {
    let archive = dir.join("run.mcap");
    let _ = std::fs::remove_file(&archive);
    run(Command::new(bin).arg("run").arg(config).arg("-o").arg(&archive).arg("-q"));
    let out = run(Command::new(bin).arg("info").arg("--json").arg(&archive));
    let info: Value = serde_json::from_slice(&out.stdout).expect("info --json");
    let m = &info["metadata"];
    let get = |k: &str| m[k].as_str().unwrap_or_else(|| panic!("no {k} in {m}")).to_string();
    (get("git_commit"), get("git_dirty"))
}

#[test]
fn a_fresh_clone_builds_once_and_archives_its_commit_and_dirty_flag() {
    let root = Path::new(ROOT);
    if !root.join(".git").exists() {
        eprintln!("skipped: {ROOT} is not a git repository (no .git), there is nothing to clone");
        return;
    }
    let head = String::from_utf8(run(git(root).args(["rev-parse", "HEAD"])).stdout)
        .expect("utf-8")
        .trim()
        .to_string();
    let committed = git(root)
        .args(["diff", "--quiet", "HEAD", "--", "build.rs", "Cargo.toml"])
        .status()
        .expect("git diff");
    if !committed.success() {
        eprintln!("note: build.rs or Cargo.toml has uncommitted changes; this test builds HEAD ({head})");
    }

    let tmp = TempDir(std::env::temp_dir().join(format!(
        "landing-fsi-fresh-clone-{}",
        std::process::id()
    )));
    let _ = std::fs::remove_dir_all(&tmp.0);
    std::fs::create_dir_all(&tmp.0).expect("temp dir");
    let clone = tmp.0.join("landing-fsi");
    run(Command::new("git")
        .args(["clone", "--quiet", "--no-hardlinks", ROOT])
        .arg(&clone));
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fresh-clone-test");

    let first = build(&clone, &target);
    assert!(
        first.compiled().iter().any(|a| a.starts_with("landing_fsi (lib)")),
        "the first build of a new clone compiles the crate: {:?}\n{}",
        first.artifacts,
        first.stderr
    );
    let second = build(&clone, &target);
    assert!(
        !second.artifacts.is_empty(),
        "cargo reported no landing-fsi artifact\n{}",
        second.stderr
    );
    assert!(
        second.compiled().is_empty() && !second.stderr.contains("Compiling landing-fsi"),
        "the second build of a fresh clone compiled {:?} again\n{}",
        second.compiled(),
        second.stderr
    );

    // The archive's build metadata, as a user of the clone sees it.
    let bin = target.join("release").join("landing-fsi");
    let mut config: Value = serde_json::from_str(
        &std::fs::read_to_string(clone.join("examples/paper-7.2.json")).expect("example"),
    )
    .expect("json");
    config["water"]["free_surface_elements_per_side"] = 100.into();
    config["time"]["end"] = 0.05.into();
    let config_path = tmp.0.join("small.json");
    std::fs::write(&config_path, config.to_string()).expect("config");
    let clean = (head.clone(), "false".to_string());
    assert_eq!(archived_build(&bin, &config_path, &tmp.0), clean, "a fresh clone");

    // Edit a tracked file: dirty. Undo the edit by writing the file back as
    // it was (as an editor does; the index then holds a stale stat of it):
    // clean again.
    let edited = clone.join("src").join("lib.rs");
    let original = std::fs::read(&edited).expect("src/lib.rs");
    let mut changed = original.clone();
    changed.extend_from_slice(b"\n// an edit\n");
    std::fs::write(&edited, &changed).expect("edit");
    let dirty = build(&clone, &target);
    assert!(!dirty.compiled().is_empty(), "an edit is built\n{}", dirty.stderr);
    assert_eq!(
        archived_build(&bin, &config_path, &tmp.0),
        (head.clone(), "true".to_string()),
        "src/lib.rs edited"
    );
    std::fs::write(&edited, &original).expect("undo");
    build(&clone, &target);
    assert_eq!(archived_build(&bin, &config_path, &tmp.0), clean, "the edit undone");
    let again = build(&clone, &target);
    assert!(
        again.compiled().is_empty(),
        "a build after a build compiles nothing: {:?}\n{}",
        again.compiled(),
        again.stderr
    );

    // The artifacts of this clone's crate are not kept (the dependencies are).
    let _ = cargo(&clone, &target)
        .args(["clean", "--release", "--package", "landing-fsi"])
        .output();
}
