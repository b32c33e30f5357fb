//! What a new user does: clone the repository, build (`cargo build --release`;
//! here `cargo check`, see below), build again. The second build compiles nothing of `landing-fsi` (issue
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
//! The builds are `cargo check`: it runs the build script and fingerprints
//! the crate exactly as `cargo build --release` does (the fault was the
//! build script's, in every profile), without a second optimised build of
//! every dependency, minutes on a fresh CI machine. The commit and dirty
//! flag are read where the binary gets them: the environment the build
//! script hands the compiler (`build-script-executed`, which cargo reports
//! for a fresh build script too).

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
    /// What the build script put in the compiler's environment.
    stamped: Vec<(String, String)>,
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
    let out = run(cargo(clone, target).args(["check", "--locked", "--message-format=json"]));
    let manifest = clone.join("Cargo.toml");
    let messages: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter(|m| {
            // Artifacts name the manifest; build scripts only the package,
            // whose id holds the clone's path.
            m["manifest_path"].as_str().map(Path::new) == Some(manifest.as_path())
                || m["package_id"]
                    .as_str()
                    .is_some_and(|id| id.contains(&*clone.to_string_lossy()))
        })
        .collect();
    let artifacts = messages
        .iter()
        .filter(|m| m["reason"] == "compiler-artifact")
        .map(|m| {
            let kind = m["target"]["kind"][0].as_str().unwrap_or("?").to_string();
            let name = m["target"]["name"].as_str().unwrap_or("?").to_string();
            (format!("{name} ({kind})"), m["fresh"] == true)
        })
        .collect();
    let stamped = messages
        .iter()
        .filter(|m| m["reason"] == "build-script-executed")
        .flat_map(|m| m["env"].as_array().cloned().unwrap_or_default())
        .filter_map(|kv| Some((kv[0].as_str()?.to_string(), kv[1].as_str()?.to_string())))
        .collect();
    Build {
        artifacts,
        stamped,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The build metadata the clone's binary would archive: (commit, dirty).
fn archived_build(b: &Build) -> (String, String) {
    let get = |k: &str| {
        b.stamped
            .iter()
            .find(|(name, _)| name == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| panic!("the build script set no {k}: {:?}\n{}", b.stamped, b.stderr))
    };
    (get("LANDING_FSI_GIT_COMMIT"), get("LANDING_FSI_GIT_DIRTY"))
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
        eprintln!(
            "note: build.rs or Cargo.toml has uncommitted changes; this test builds HEAD ({head})"
        );
    }

    let tmp = TempDir(
        std::env::temp_dir().join(format!("landing-fsi-fresh-clone-{}", std::process::id())),
    );
    let _ = std::fs::remove_dir_all(&tmp.0);
    std::fs::create_dir_all(&tmp.0).expect("temp dir");
    let clone = tmp.0.join("landing-fsi");
    run(Command::new("git")
        .args(["clone", "--quiet", "--no-hardlinks", ROOT])
        .arg(&clone));
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fresh-clone-test");

    let first = build(&clone, &target);
    assert!(
        first
            .compiled()
            .iter()
            .any(|a| a.starts_with("landing_fsi (lib)")),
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

    // The build metadata, as the clone's binary would archive it.
    let clean = (head.clone(), "false".to_string());
    assert_eq!(archived_build(&second), clean, "a fresh clone");

    // Edit a tracked file: dirty. Undo the edit by writing the file back as
    // it was (as an editor does; the index then holds a stale stat of it):
    // clean again.
    let edited = clone.join("src").join("lib.rs");
    let original = std::fs::read(&edited).expect("src/lib.rs");
    let mut changed = original.clone();
    changed.extend_from_slice(b"\n// an edit\n");
    std::fs::write(&edited, &changed).expect("edit");
    let dirty = build(&clone, &target);
    assert!(
        !dirty.compiled().is_empty(),
        "an edit is built\n{}",
        dirty.stderr
    );
    assert_eq!(
        archived_build(&dirty),
        (head.clone(), "true".to_string()),
        "src/lib.rs edited"
    );
    std::fs::write(&edited, &original).expect("undo");
    let undone = build(&clone, &target);
    assert_eq!(archived_build(&undone), clean, "the edit undone");
    let again = build(&clone, &target);
    assert!(
        again.compiled().is_empty(),
        "a build after a build compiles nothing: {:?}\n{}",
        again.compiled(),
        again.stderr
    );

    // The artifacts of this clone's crate are not kept (the dependencies are).
    let _ = cargo(&clone, &target)
        .args(["clean", "--package", "landing-fsi"])
        .output();
}
