//! Diff throughput and peak memory on the paper's §7.2 archives
//! (`examples/paper-7.2.json`, every topic at every step): two runs of the
//! same configuration (identical: whole messages compare equal) and a run
//! with E_fI_f × 1.001 (every message parsed and compared number by
//! number). Prints the best time, MB/s of archive (both files) and of JSON
//! messages, and the peak resident memory (VmHWM from /proc/self/status,
//! reset before each case through /proc/self/clear_refs where allowed).
//! The archives are written by the binary, so this process holds nothing
//! but the diff. `cargo bench --bench diff [-- REPEATS]`.

use landing_fsi::archive::ArchiveStream;
use landing_fsi::tools::diff::{diff, DiffOptions};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// A field of /proc/self/status in kB (e.g. `VmHWM`).
fn status_kb(field: &str) -> Option<u64> {
    std::fs::read_to_string("/proc/self/status")
        .ok()?
        .lines()
        .find_map(|l| l.strip_prefix(field)?.strip_prefix(':'))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

/// Reset the peak (VmHWM) to the current resident size, if the kernel allows.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn run(config: &Path, out: &Path) {
    let ok = Command::new(env!("CARGO_BIN_EXE_landing-fsi"))
        .args(["run"])
        .arg(config)
        .arg("-o")
        .arg(out)
        .args(["--force", "-q"])
        .status()
        .expect("landing-fsi run")
        .success();
    assert!(ok, "run {}", config.display());
}

/// Uncompressed bytes of every message.
fn json_bytes(path: &Path) -> u64 {
    ArchiveStream::open(path)
        .expect("archive")
        .map(|m| m.expect("message").data.len() as u64)
        .sum()
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let dir = std::env::temp_dir().join(format!("landing-fsi-bench-diff-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let paper = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/paper-7.2.json"
    ));
    let mut stiff: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&paper).expect("example")).expect("json");
    let k = stiff["floating_beam"]["bending_stiffness"]
        .as_f64()
        .expect("E_fI_f");
    stiff["floating_beam"]["bending_stiffness"] = (k * 1.001).into();
    let stiff_cfg = dir.join("stiff.json");
    std::fs::write(&stiff_cfg, stiff.to_string()).expect("write config");
    let (a, a2, b) = (dir.join("a.mcap"), dir.join("a2.mcap"), dir.join("b.mcap"));
    run(&paper, &a);
    run(&paper, &a2);
    run(&stiff_cfg, &b);
    let size = |p: &Path| std::fs::metadata(p).expect("archive").len();
    let json = json_bytes(&a);
    println!(
        "§7.2 archives, 1000 steps, every topic: {:.1} MB each on disk, {:.1} MB of JSON messages each",
        size(&a) as f64 / 1e6,
        json as f64 / 1e6
    );
    let base = status_kb("VmRSS").unwrap_or(0);
    println!(
        "  this process before diffing: {:.1} MB resident",
        base as f64 / 1024.0
    );
    let options = DiffOptions::default();
    for (name, other) in [
        ("identical (two runs of §7.2)", &a2),
        ("different (E_fI_f × 1.001)", &b),
    ] {
        let reset = reset_peak();
        let mut best = f64::INFINITY;
        let mut outcome = String::new();
        for _ in 0..repeats {
            let t = Instant::now();
            let report = diff(&a, other, &options).expect("diff");
            best = best.min(t.elapsed().as_secs_f64());
            outcome = report.verdict;
        }
        let bytes = (size(&a) + size(other)) as f64;
        let peak = status_kb("VmHWM").unwrap_or(0);
        println!("  {name}: best {best:.3} s of {repeats}");
        println!(
            "    {:.0} MB/s of archive ({:.0} MB read), {:.0} MB/s of JSON; peak memory {:.1} MB (VmHWM{})",
            bytes / 1e6 / best,
            bytes / 1e6,
            2.0 * json as f64 / 1e6 / best,
            peak as f64 / 1024.0,
            if reset {
                ", reset before this case"
            } else {
                " of the whole process"
            }
        );
        println!("    {}", outcome);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
