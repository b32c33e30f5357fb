//! `landing-fsi diff`: identical runs, a changed stiffness found where and
//! when it first shows, different Δt and mesh sizes, an interrupted run,
//! unreadable inputs, the tolerance rule, the streaming reader, and peak
//! memory on long archives; in `diff/`: format versions (`formats.rs`),
//! units and /summary entries named (`names.rs`), round-off, peak
//! tolerances and resolved configurations (`roundoff.rs`), and what one
//! archive's options left out (`left_out.rs`).
mod common;

use landing_fsi::archive::{
    ArchiveError, ArchiveOptions, ArchiveReader, ArchiveStream, ArchiveWriter, Topic,
};
use landing_fsi::{Config, Model, Simulation};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::AtomicBool;

use common::{bin, small};

#[path = "diff/formats.rs"]
mod formats;
#[path = "diff/left_out.rs"]
mod left_out;
#[path = "diff/names.rs"]
mod names;
#[path = "diff/roundoff.rs"]
mod roundoff;

fn temp(name: &str) -> PathBuf {
    common::temp_path("diff", name)
}

fn write_config(c: &Config, name: &str) -> PathBuf {
    let p = temp(name);
    std::fs::write(&p, serde_json::to_string_pretty(c).expect("json")).expect("write");
    p
}

/// Run `c` in-process into `name`.
fn archive_with(c: &Config, name: &str, options: &ArchiveOptions) -> PathBuf {
    let path = temp(name);
    let model = Model::new(c).expect("model");
    let mut w = ArchiveWriter::create(&path, &model, options, true).expect("create");
    Simulation::new(&model)
        .run(&mut w, &AtomicBool::new(false))
        .expect("run");
    path
}

fn archive(c: &Config, name: &str) -> PathBuf {
    archive_with(c, name, &ArchiveOptions::default())
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// `landing-fsi diff A B ARGS…`: the process output.
fn diff(a: &Path, b: &Path, args: &[&str]) -> Output {
    bin()
        .arg("diff")
        .args([s(a), s(b)])
        .args(args)
        .output()
        .expect("diff runs")
}

/// `diff --json`: exit code and report.
fn diff_json(a: &Path, b: &Path, args: &[&str]) -> (i32, Value) {
    let o = bin()
        .arg("diff")
        .args([s(a), s(b), "--json"])
        .args(args)
        .output()
        .expect("diff runs");
    let code = o.status.code().expect("exit code, not a signal");
    let v = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    });
    (code, v)
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The report's entry for `topic`.
fn topic<'r>(report: &'r Value, topic: &str) -> &'r Value {
    report["topics"]
        .as_array()
        .expect("topics")
        .iter()
        .find(|t| t["topic"] == topic)
        .unwrap_or_else(|| panic!("{topic} not in the report"))
}

fn verdict_line(out: &str) -> &str {
    let last = out.trim_end().lines().last().expect("a report");
    assert!(last.starts_with("verdict   "), "verdict last: {out}");
    last
}

/// Messages by topic: (log time, JSON).
fn by_topic(path: &Path) -> BTreeMap<String, Vec<(u64, Value)>> {
    let r = ArchiveReader::open(path).expect("archive");
    let mut out: BTreeMap<String, Vec<(u64, Value)>> = BTreeMap::new();
    for m in r.messages() {
        let m = m.expect("message");
        out.entry(m.topic)
            .or_default()
            .push((m.log_time, serde_json::from_slice(&m.data).expect("json")));
    }
    out
}

/// A run against itself, and against `reproduce` of itself: exit 0, every
/// topic identical with every message compared, the verdict says so.
#[test]
fn a_run_is_identical_to_itself_and_its_reproduction() {
    let cfg = write_config(&small(), "same.json");
    let a = temp("same.mcap");
    assert!(bin()
        .args(["run", s(&cfg), "-o", s(&a), "-q"])
        .status()
        .unwrap()
        .success());
    let b = temp("same-again.mcap");
    assert!(bin()
        .args(["reproduce", s(&a), "-o", s(&b), "-q"])
        .status()
        .unwrap()
        .success());
    for other in [&a, &b] {
        let o = diff(&a, other, &[]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let out = text(&o);
        assert!(
            verdict_line(&out).starts_with("verdict   identical: 410 messages on 10 topics"),
            "{out}"
        );
        assert!(out.contains("build     same") && out.contains("config    same"));
        let (code, r) = diff_json(&a, other, &[]);
        assert_eq!(code, 0);
        assert_eq!(r["outcome"], "identical");
        assert_eq!(r["config"].as_array().unwrap().len(), 0);
        assert_eq!(r["build"].as_array().unwrap().len(), 0);
        assert_eq!(r["times"]["common"], 51);
        assert_eq!(r["topics"].as_array().unwrap().len(), 10);
        for t in r["topics"].as_array().unwrap() {
            assert_eq!(t["outcome"], "identical", "{t}");
            let n = match t["topic"].as_str().unwrap() {
                "/mesh" | "/summary" => 1,
                _ => 51,
            };
            assert_eq!(t["compared"], n, "{}", t["topic"]);
            assert!(t["max_abs"].is_null() && t["first_over"].is_null());
        }
    }
}

/// E_fI_f × 1.001: exit 1; the config key with both values; nothing
/// differs at t = 0 and every per-step topic first exceeds at t = Δt; the
/// worst field is named; the largest |a − b| on /gear is the one found
/// here independently; `--json` carries the same verdict.
#[test]
fn a_stiffer_floating_beam_is_found_where_and_when() {
    let a = archive(&small(), "stiff-a.mcap");
    let mut c = small();
    c.floating_beam.bending_stiffness *= 1.001;
    let stiffer = c.floating_beam.bending_stiffness;
    let b = archive(&c, "stiff-b.mcap");

    let o = diff(&a, &b, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let out = text(&o);
    let key_line = format!("floating_beam.bending_stiffness: A 2000.0, B {stiffer:?}");
    assert!(out.contains(&key_line), "{key_line} not in\n{out}");

    let (code, r) = diff_json(&a, &b, &[]);
    assert_eq!(code, 1);
    assert_eq!(r["outcome"], "different");
    let config = r["config"].as_array().unwrap();
    assert_eq!(config.len(), 1, "{config:?}");
    assert_eq!(config[0]["key"], "floating_beam.bending_stiffness");
    assert_eq!(config[0]["a"], 2000.0);
    assert_eq!(config[0]["b"].as_f64(), Some(stiffer));

    let dt = 0.005;
    assert_eq!(r["first_over"]["t"], dt, "{}", r["first_over"]);
    for name in Topic::per_step().map(Topic::path) {
        let t = topic(&r, &name);
        assert_eq!(t["outcome"], "different", "{name}");
        assert_eq!(t["first_over"]["t"], dt, "{name} first over at Δt");
        assert_eq!(t["compared"], 51);
        assert_eq!(t["messages_over"], 50, "{name}: all but t = 0");
        assert!(t["first_over"]["field"]
            .as_str()
            .unwrap()
            .starts_with(&format!("{name}.")));
    }
    assert_eq!(topic(&r, "/mesh")["outcome"], "identical");

    let worst = r["worst"]["field"].as_str().expect("a worst field");
    assert!(worst.starts_with('/') && worst.contains('.'), "{worst}");
    let line = verdict_line(&out);
    assert_eq!(line.trim_start_matches("verdict").trim(), r["verdict"]);
    assert!(
        line.contains(&format!("worst {worst}")) && line.contains("first at t = 0.005 s"),
        "{line}"
    );

    // The largest |a − b| on /gear, found independently.
    let diffs = gear_differences(&a, &b);
    let best = diffs.iter().map(|d| d.0).fold(0.0, f64::max);
    let gear = &topic(&r, "/gear")["max_abs"];
    assert!(best > 0.0);
    assert_eq!(gear["value"].as_f64(), Some(best), "{gear}");
    // The place reported holds that difference (the per-unit arrays may
    // repeat a scalar's: the first in message order is named).
    let t_ns = (gear["t"].as_f64().unwrap() * 1e9).round() as u64;
    assert!(
        diffs
            .iter()
            .any(|d| d.0 == best && d.1 == gear["field"].as_str().unwrap() && d.2 == t_ns),
        "{gear}"
    );
}

/// Every number of /gear that differs between two archives of one mesh:
/// (|a − b|, field path with its index, log time in ns).
fn gear_differences(a: &Path, b: &Path) -> Vec<(f64, String, u64)> {
    let (ma, mb) = (by_topic(a), by_topic(b));
    let mut out = Vec::new();
    for ((ta, x), (tb, y)) in ma["/gear"].iter().zip(&mb["/gear"]) {
        assert_eq!(ta, tb);
        for (k, v) in x.as_object().unwrap() {
            if k == "t" || k == "step" {
                continue;
            }
            let pairs: Vec<(String, &Value, &Value)> = match v.as_array() {
                Some(arr) => arr
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (format!("/gear.{k}[{i}]"), p, &y[k][i]))
                    .collect(),
                None => vec![(format!("/gear.{k}"), v, &y[k])],
            };
            for (field, p, q) in pairs {
                if let (Some(p), Some(q)) = (p.as_f64(), q.as_f64()) {
                    if p != q {
                        out.push(((p - q).abs(), field, *ta));
                    }
                }
            }
        }
    }
    out
}

/// The tolerance rule |a − b| > atol + rtol·|b|: an atol equal to the
/// largest difference passes, the next float below fails; a per-topic
/// override tightens one topic only; a bad tolerance is refused (exit 2).
#[test]
fn tolerances_decide_the_outcome() {
    let a = archive(&small(), "tol-a.mcap");
    let mut c = small();
    c.floating_beam.bending_stiffness *= 1.001;
    let b = archive(&c, "tol-b.mcap");
    let (_, r) = diff_json(&a, &b, &["--topics", "gear"]);
    let d = topic(&r, "/gear")["max_abs"]["value"].as_f64().unwrap();
    let at = format!("{d:?}");
    let below = format!("{:?}", f64::from_bits(d.to_bits() - 1));
    let (code, r) = diff_json(&a, &b, &["--topics", "gear", "--atol", &at]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "equal");
    assert!(r["verdict"]
        .as_str()
        .unwrap()
        .starts_with("equal within tolerance"));
    let (code, r) = diff_json(&a, &b, &["--topics", "gear", "--atol", &below]);
    assert_eq!(code, 1);
    // Every number at the largest difference (with one unit, a scalar and
    // its unit_*[0] are one number twice).
    let at_max = gear_differences(&a, &b).iter().filter(|x| x.0 == d).count();
    assert!(at_max >= 1);
    assert_eq!(topic(&r, "/gear")["values_over"], at_max as u64);

    // Loose everywhere, then tight on /pressure alone.
    let (code, r) = diff_json(&a, &b, &["--atol", "1"]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    let (code, r) = diff_json(&a, &b, &["--atol", "1", "--tol", "/pressure=0:1e-3"]);
    assert_eq!(code, 1);
    let over: Vec<&str> = r["topics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["outcome"] == "different")
        .map(|t| t["topic"].as_str().unwrap())
        .collect();
    assert_eq!(over, ["/pressure"]);
    assert_eq!(topic(&r, "/pressure")["tolerance"]["atol"], 1e-3);
    // rtol alone: the excess |a − b| / (rtol·|b|) scales as 1/rtol, so an
    // rtol 1 % above 1e-6 × /gear's worst excess at rtol 1e-6 passes, and
    // one 1 % below fails.
    let (code, r) = diff_json(&a, &b, &["--topics", "gear", "--rtol", "1e-6"]);
    assert_eq!(code, 1);
    let worst = &topic(&r, "/gear")["worst"];
    assert_eq!(worst["measure"], "excess", "{worst}");
    let excess = worst["value"].as_f64().unwrap();
    assert!(excess > 1.0, "{worst}");
    for (factor, expect) in [(1.01, 0), (0.99, 1)] {
        let rtol = format!("{:?}", 1e-6 * excess * factor);
        let (code, _) = diff_json(&a, &b, &["--topics", "gear", "--rtol", &rtol]);
        assert_eq!(code, expect, "rtol {rtol}");
    }

    for bad in [
        vec!["--rtol=-1"],
        vec!["--atol", "nan"],
        vec!["--tol", "/gears=1"],
        vec!["--tol", "/gear"],
        vec!["--topics", "gear,nope"],
    ] {
        let o = diff(&a, &b, &bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
}

/// Δt halved: the 51 common log times are compared and the count stated;
/// B's 50 other steps are only in B.
#[test]
fn a_halved_step_is_compared_at_the_common_times() {
    let a = archive(&small(), "dt-a.mcap");
    let mut c = small();
    c.time.step /= 2.0;
    let b = archive(&c, "dt-b.mcap");
    let o = diff(&a, &b, &[]);
    assert_eq!(o.status.code(), Some(1));
    let out = text(&o);
    assert!(
        out.contains("Δt differs (A 0.005 s, B 0.0025 s): compared at the common log times; 51 common log times compared"),
        "{out}"
    );
    assert!(out.contains("time.step: A 0.005, B 0.0025"), "{out}");
    // Times to the finer Δt's decimals, as info and the CSV print them.
    assert!(out.contains("(t = 0.0000 … 0.2500 s)"), "{out}");
    assert!(out.contains("only in B (t = 0.0025 … 0.2475 s)"), "{out}");
    let (_, r) = diff_json(&a, &b, &[]);
    assert_eq!(r["times"]["common"], 51);
    assert_eq!(r["times"]["only_in_a"], 0);
    assert_eq!(r["times"]["only_in_b"], 50);
    assert_eq!(r["times"]["dt_differs"], true);
    for name in Topic::per_step().map(Topic::path) {
        let t = topic(&r, &name);
        assert_eq!(t["compared"], 51, "{name}");
        assert_eq!(t["only_in_b"]["messages"], 50, "{name}");
        assert_eq!(t["only_in_b"]["first"], 0.0025);
        assert_eq!(t["only_in_a"]["messages"], 0);
    }
    // The runs end at the same time: their summaries are compared.
    assert_eq!(topic(&r, "/summary")["compared"], 1);
}

/// N_S doubled: each array sized by the interface is reported as a shape
/// change (40 → 80) and not compared element by element; everything else
/// is still compared. No panic: exit 1.
#[test]
fn doubled_interface_elements_are_a_shape_change() {
    let a = archive(&small(), "ns-a.mcap");
    let mut c = small();
    c.water.interface_elements *= 2;
    let b = archive(&c, "ns-b.mcap");
    let o = diff(&a, &b, &[]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = text(&o);
    assert!(
        out.contains(
            "shape    /pressure.total: 40 values in A, 80 in B (51 messages from t = 0.000 s)"
        ),
        "{out}"
    );
    let (_, r) = diff_json(&a, &b, &[]);
    let shapes = |t: &str| -> Vec<(String, u64, u64, u64)> {
        topic(&r, t)["shape_changes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                (
                    s["field"].as_str().unwrap().to_string(),
                    s["a"].as_u64().unwrap(),
                    s["b"].as_u64().unwrap(),
                    s["messages"].as_u64().unwrap(),
                )
            })
            .collect()
    };
    let p = |f: &str, n| (f.to_string(), 40, 80, n);
    assert_eq!(
        shapes("/pressure"),
        [
            p("/pressure.hydrodynamic", 51),
            p("/pressure.hydrostatic", 51),
            p("/pressure.total", 51)
        ]
    );
    assert_eq!(
        shapes("/floating_beam"),
        [
            p("/floating_beam.moment_centres", 51),
            p("/floating_beam.shear_centres", 51),
            p("/floating_beam.w_centres", 51),
            p("/floating_beam.w_ddot_centres", 51),
            p("/floating_beam.w_dot_centres", 51)
        ]
    );
    assert!(shapes("/mesh").contains(&p("/mesh.interface", 1)));
    assert!(shapes("/gear").is_empty() && shapes("/free_surface").is_empty());
    // The same-sized fields are still compared.
    assert!(topic(&r, "/pressure")["max_abs"]["field"] == "/pressure.mid");
    assert!(
        topic(&r, "/free_surface")["values_compared"]
            .as_u64()
            .unwrap()
            > 0
    );
    assert!(r["verdict"]
        .as_str()
        .unwrap()
        .contains("shapes differ on /mesh, /floating_beam, /pressure"));
}

/// An interrupted (SIGINT) run against the complete run of the same
/// configuration: every common message equal, the rest only in the
/// complete run, /summary's `end` and `steps_done` differ; exit 1.
#[test]
fn an_interrupted_run_against_a_complete_one() {
    let mut c = small();
    // 60 000 steps: seconds, not milliseconds. The default kernel length:
    // with the paper's R0 = 1 m this short surface grows a spurious mode
    // (D11) that bottoms the gear at 48 s.
    c.time.end = 300.0;
    c.water.log_kernel_length = None;
    let cfg = write_config(&c, "int.json");
    let (a, b) = (temp("int-a.mcap"), temp("int-b.mcap"));
    let run = |out: &Path| {
        bin()
            .args(["run", s(&cfg), "-o", s(out), "-q", "--every", "100"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn")
    };
    let complete = run(&b);
    let child = run(&a);
    let start = std::time::Instant::now();
    // The Ctrl-C handler is installed before the archive is created.
    while !a.exists() {
        assert!(start.elapsed().as_secs() < 60, "run did not start");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(complete.wait_with_output().unwrap().status.success());

    let (code, r) = diff_json(&a, &b, &[]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    assert_eq!(r["a"]["end"], "interrupted");
    assert_eq!(r["b"]["end"], "completed");
    let done = r["a"]["steps_done"].as_u64().unwrap();
    assert!(done < 60_000, "interrupted at {done}");
    let archived = done / 100 + 1;
    for name in Topic::per_step().map(Topic::path) {
        let t = topic(&r, &name);
        assert_eq!(t["compared"], archived, "{name}");
        assert_eq!(t["messages_over"], 0, "{name}: the common steps are equal");
        assert_eq!(t["only_in_a"]["messages"], 0);
        assert_eq!(t["only_in_b"]["messages"], 601 - archived, "{name}");
    }
    let summary = topic(&r, "/summary");
    assert_eq!(summary["compared"], 1);
    let changes = summary["value_changes"].as_array().unwrap();
    assert!(changes
        .iter()
        .any(|c| c["field"] == "/summary.end" && c["a"] == "interrupted" && c["b"] == "completed"));
    let o = diff(&a, &b, &[]);
    let out = text(&o);
    assert!(
        out.contains("interrupted after") && verdict_line(&out).contains("A interrupted"),
        "{out}"
    );
}

/// Truncated, random bytes, a foreign MCAP, a missing file, on either
/// side: exit 2 and one line naming the file and what is wrong.
#[test]
fn unreadable_inputs_exit_2_naming_the_file() {
    let good = archive(&small(), "good.mcap");
    for (file, what) in common::unreadable_archives(&good, temp) {
        let file = &file;
        for (a, b) in [(file, &good), (&good, file)] {
            let o = diff(a, b, &[]);
            assert_eq!(o.status.code(), Some(2), "{what}");
            let e = String::from_utf8_lossy(&o.stderr);
            assert!(
                e.contains(file.file_name().unwrap().to_str().unwrap()) && e.contains(what),
                "{what}: {e}"
            );
            assert!(!e.contains("good.mcap"), "names the bad file only: {e}");
            assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
            assert!(o.stdout.is_empty(), "no report");
        }
    }
}

/// The streaming reader yields exactly the mapped reader's messages, in
/// order; on a file cut short it yields a prefix, then a truncation error
/// naming the file.
#[test]
fn the_stream_reads_what_the_mapped_reader_reads() {
    let path = archive(&small(), "stream.mcap");
    let mapped: Vec<_> = ArchiveReader::open(&path)
        .unwrap()
        .messages()
        .map(|m| m.unwrap())
        .collect();
    let streamed: Vec<_> = ArchiveStream::open(&path)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(streamed.len(), 410);
    assert!(streamed == mapped);
    assert!(streamed.windows(2).all(|w| w[0].log_time <= w[1].log_time));

    let bytes = std::fs::read(&path).unwrap();
    let cut = &bytes[..bytes.len() / 2];
    let mut got = Vec::new();
    let mut end = None;
    for m in ArchiveStream::new(cut, Path::new("half.mcap")) {
        match m {
            Ok(m) => got.push(m),
            Err(e) => end = Some(e),
        }
    }
    assert!(got.len() < mapped.len() && mapped.starts_with(&got));
    match end {
        Some(ArchiveError::Truncated { path, messages }) => {
            assert_eq!(path, Path::new("half.mcap"));
            assert_eq!(messages, got.len());
        }
        other => panic!("expected truncated, got {other:?}"),
    }
}

/// Peak resident memory (KiB) of `landing-fsi diff a b ARGS…` in a child process.
fn peak_kib(a: &Path, b: &Path, args: &[&str]) -> (u64, i32) {
    let o = Command::new("/usr/bin/time")
        .arg("-v")
        .arg(env!("CARGO_BIN_EXE_landing-fsi"))
        .args(["diff", s(a), s(b)])
        .args(args)
        .stdout(Stdio::null())
        .output()
        .expect("/usr/bin/time -v");
    let err = String::from_utf8_lossy(&o.stderr);
    let kib = err
        .lines()
        .find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):"))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("no peak in {err}"));
    (kib, o.status.code().unwrap_or(-1))
}

/// Peak memory with /proc when /usr/bin/time is not installed: VmHWM of
/// the child, read until it exits (the peak is reached long before).
fn peak_kib_proc(a: &Path, b: &Path, args: &[&str]) -> (u64, i32) {
    let mut child = bin()
        .args(["diff", s(a), s(b)])
        .args(args)
        .stdout(Stdio::null())
        .spawn()
        .expect("spawn");
    let status = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(st) = std::fs::read_to_string(&status) {
            if let Some(kib) = st
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak = peak.max(kib);
            }
        }
        if let Some(s) = child.try_wait().unwrap() {
            return (peak, s.code().unwrap_or(-1));
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Peak memory is bounded independently of the file length: diffing two
/// 20 000-step archives (every topic, free surface on: ≈ 170 MB each, every
/// message parsed since the runs differ) stays below 32 MiB and within
/// 8 MiB of diffing two 50-step archives, with `--roundoff` (two passes)
/// too.
///
/// The bound: the diff holds, per file, a 64 KiB read buffer and mcap's
/// streaming window of the current chunk (compressed input and decompressed
/// records not yet handed out; zstd decodes incrementally), one step's
/// messages and their parsed JSON (≈ 50 KB here) and the report (bounded
/// per topic); with the binary and its libraries resident that measured
/// ≈ 7 MiB for both lengths. 32 MiB would still hold a reader that kept
/// each file's whole current chunk (the writer's 8 MiB target, plus its
/// compressed bytes), bounded too; it is under a fifth of one file, so a
/// reader that loaded, or mapped and touched, a whole file fails it.
#[test]
fn peak_memory_is_bounded_independently_of_the_length() {
    let mut c = small();
    c.time.end = 100.0; // 20 000 steps
    c.water.log_kernel_length = None; // no spurious growth (D11), no bottoming
    let a = archive(&c, "long-a.mcap");
    c.floating_beam.bending_stiffness *= 1.001;
    let b = archive(&c, "long-b.mcap");
    let (sa, sb) = (archive(&small(), "short-a.mcap"), {
        let mut c = small();
        c.floating_beam.bending_stiffness *= 1.001;
        archive(&c, "short-b.mcap")
    });
    let bytes = std::fs::metadata(&a).unwrap().len() + std::fs::metadata(&b).unwrap().len();
    let measure = if Path::new("/usr/bin/time").exists() {
        peak_kib
    } else {
        peak_kib_proc
    };
    let (long, code) = measure(&a, &b, &[]);
    assert_eq!(code, 1, "the runs differ");
    let (short, code) = measure(&sa, &sb, &[]);
    assert_eq!(code, 1);
    // A tolerance on the fields' peaks reads both files twice, holding
    // only the peaks between the passes.
    let (long_peaks, code) = measure(&a, &b, &["--roundoff"]);
    assert_eq!(code, 1, "the runs differ beyond round-off");
    eprintln!("peak with --roundoff: {long_peaks} KiB");
    assert!(
        long_peaks < short + 8 * 1024,
        "peak {long_peaks} KiB with --roundoff vs {short} KiB on 50 steps"
    );
    eprintln!(
        "peak: {long} KiB diffing {:.0} MB of archives, {short} KiB on 50 steps",
        bytes as f64 / 1e6
    );
    assert!(bytes > 200_000_000, "long archives: {bytes} bytes");
    assert!(long < 32 * 1024, "peak {long} KiB ≥ 32 MiB");
    assert!(
        long < short + 8 * 1024,
        "peak {long} KiB vs {short} KiB on 50 steps"
    );
    // It did read everything.
    let (_, r) = diff_json(&a, &b, &["--topics", "gear"]);
    assert_eq!(topic(&r, "/gear")["compared"], 20_001);
    for p in [&a, &b, &sa, &sb] {
        let _ = std::fs::remove_file(p);
    }
}

/// Where the runs differ most, with a tolerance (`--atol 10 --tol
/// /pressure=0.05:10`, the case of issue #17) and exactly: the report's
/// worst is over its tolerance by its excess |a − b| / (atol + rtol·|b|);
/// exact comparison ranks /gear's fields by max |a − b| over the field's
/// peak max(|a|, |b|) (over the messages compared value by value), found
/// here independently; beam and free-surface fields carry X in metres,
/// the interface element centres of /mesh.
#[test]
fn the_worst_difference_is_over_its_tolerance_and_placed() {
    let a = archive(&small(), "worst-a.mcap");
    let mut c = small();
    c.gear.single_mut().unwrap().damping *= 1.1;
    let b = archive(&c, "worst-b.mcap");
    let (code, r) = diff_json(&a, &b, &["--atol", "10", "--tol", "/pressure=0.05:10"]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    let w = &r["worst"];
    let topic_of = |field: &str| field.split('.').next().unwrap().to_string();
    let tol = &topic(&r, &topic_of(w["field"].as_str().unwrap()))["tolerance"];
    let (wa, wb) = (w["a"].as_f64().unwrap(), w["b"].as_f64().unwrap());
    let allowed = tol["atol"].as_f64().unwrap() + tol["rtol"].as_f64().unwrap() * wb.abs();
    assert_eq!(w["measure"], "excess", "{w}");
    assert!((wa - wb).abs() > allowed, "worst within its tolerance: {w}");
    assert!(
        (w["value"].as_f64().unwrap() - (wa - wb).abs() / allowed).abs()
            < 1e-12 * w["value"].as_f64().unwrap()
    );
    for t in r["topics"].as_array().unwrap() {
        if let Some(x) = t["worst"]["value"].as_f64() {
            assert!(x <= w["value"].as_f64().unwrap(), "{t}");
        }
    }

    // Exact: /gear by peak-scaled difference, found independently.
    let (code, r) = diff_json(&a, &b, &["--topics", "gear"]);
    assert_eq!(code, 1);
    let (ma, mb) = (by_topic(&a), by_topic(&b));
    let mut fields: BTreeMap<String, (f64, f64)> = BTreeMap::new(); // peak, max |a − b|
    for ((_, x), (_, y)) in ma["/gear"].iter().zip(&mb["/gear"]) {
        if x == y {
            continue;
        }
        for (k, v) in x.as_object().unwrap() {
            if k == "t" || k == "step" {
                continue;
            }
            // A field is a key: an array's elements share its peak.
            let pairs: Vec<(&Value, &Value)> = match v.as_array() {
                Some(arr) => arr.iter().zip(y[k].as_array().unwrap()).collect(),
                None => vec![(v, &y[k])],
            };
            for (p, q) in pairs {
                let (Some(p), Some(q)) = (p.as_f64(), q.as_f64()) else {
                    continue; // unit_in_contact
                };
                let e = fields.entry(k.clone()).or_default();
                e.0 = e.0.max(p.abs()).max(q.abs());
                e.1 = e.1.max((p - q).abs());
            }
        }
    }
    let (name, (peak, d)) = fields
        .iter()
        .max_by(|x, y| (x.1 .1 / x.1 .0).total_cmp(&(y.1 .1 / y.1 .0)))
        .unwrap();
    let w = &r["worst"];
    assert_eq!(w["measure"], "peak_scaled");
    let wf = w["field"].as_str().unwrap();
    assert_eq!(
        wf.split('[').next().unwrap(),
        format!("/gear.{name}"),
        "{w}"
    );
    assert_eq!(w["peak"].as_f64(), Some(*peak));
    assert_eq!(w["value"].as_f64(), Some(d / peak));
    let line = verdict_line(&text(&diff(&a, &b, &["--topics", "gear"]))).to_string();
    assert!(
        line.contains("of the field's peak") && line.contains("exact comparison"),
        "{line}"
    );

    // Positions: /pressure's extremes at interface element centres.
    let (_, r) = diff_json(&a, &b, &["--topics", "pressure"]);
    let mesh = &mb["/mesh"][0].1;
    let p = &topic(&r, "/pressure")["max_abs"];
    let field = p["field"].as_str().unwrap();
    let i: usize = field
        .rsplit_once('[')
        .and_then(|(_, i)| i.strip_suffix(']'))
        .expect("an array element")
        .parse()
        .unwrap();
    let e = mesh["interface"][i].as_u64().unwrap() as usize;
    let x = 0.5 * (mesh["start_x"][e].as_f64().unwrap() + mesh["end_x"][e].as_f64().unwrap());
    assert_eq!(p["position"]["axis"], "X");
    assert_eq!(p["position"]["m"].as_f64(), Some(x));
    let out = text(&diff(&a, &b, &["--topics", "pressure"]));
    assert!(out.contains(&format!("{field} (X = ")), "{out}");
}
