//! Damaged archives: a seeded generator of damaged copies of a small
//! archive (bit flips, cuts at and inside every record, zeroed runs,
//! spliced copies, huge and past-the-end lengths, wrong CRCs, damaged
//! records inside re-compressed chunks), read by every Rust reader in
//! process and, for a sample, by the binary. Fails on a panic, on an
//! allocation larger than the file can justify (this binary's allocator
//! records the largest request), on an abort (the test process dies), and
//! on a binary exit other than 0, 1, 2 or an error that is not one line.

mod common;

use landing_fsi::archive::{verify, ArchiveReader, ArchiveStream, Verdict};
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Records the largest single allocation; refuses (so the process
/// aborts, and the test fails) anything above 1 GiB.
struct Recording;

static LARGEST: AtomicUsize = AtomicUsize::new(0);
const REFUSE: usize = 1 << 30;

unsafe impl GlobalAlloc for Recording {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        if layout.size() > REFUSE {
            return std::ptr::null_mut();
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        if new_size > REFUSE {
            return std::ptr::null_mut();
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Recording = Recording;

/// One test at a time measures the largest allocation.
static MEASURE: Mutex<()> = Mutex::new(());

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// The archive every variant is made from: 10 steps, 40 free-surface
/// elements (3 chunks, about 100 kB).
fn original() -> &'static (PathBuf, Vec<u8>) {
    static ORIGINAL: std::sync::OnceLock<(PathBuf, Vec<u8>)> = std::sync::OnceLock::new();
    ORIGINAL.get_or_init(|| {
        let mut config = common::small();
        config.water.free_surface_elements_per_side = 20;
        config.time.end = 0.05;
        let dir = common::temp_path("corrupt", "x")
            .parent()
            .unwrap()
            .to_path_buf();
        let cfg = dir.join("tiny.json");
        std::fs::write(&cfg, serde_json::to_string(&config).unwrap()).unwrap();
        let path = dir.join("original.mcap");
        let out = common::bin()
            .args(["run", "-q", "--force", "-o"])
            .arg(&path)
            .arg(&cfg)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let bytes = std::fs::read(&path).unwrap();
        (path, bytes)
    })
}

/// Offsets of the top-level records of an MCAP file.
fn record_starts(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() - 8 {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, bytes[at], len));
        at += 9 + len;
    }
    out
}

/// The damaged variants, each with a name saying what was done.
fn variants(bytes: &[u8], seed: u64) -> Vec<(String, Vec<u8>)> {
    let mut rng = Rng(seed);
    let mut out: Vec<(String, Vec<u8>)> = Vec::new();
    let n = bytes.len();
    let records = record_starts(bytes);
    assert!(records.len() > 20, "{} records", records.len());

    // Cut at every record boundary and inside every record.
    for &(at, opcode, len) in &records {
        out.push((
            format!("cut at record 0x{opcode:02x} @{at}"),
            bytes[..at].to_vec(),
        ));
        out.push((
            format!("cut in head of 0x{opcode:02x} @{at}"),
            bytes[..at + 5].to_vec(),
        ));
        let inside = at + 9 + rng.below(len.max(1));
        out.push((
            format!("cut inside 0x{opcode:02x} @{inside}"),
            bytes[..inside.min(n)].to_vec(),
        ));
    }
    for cut in [0, 3, 8, 12, n - 8, n - 4, n - 1] {
        out.push((format!("cut at {cut}"), bytes[..cut].to_vec()));
    }

    // Lengths: huge, past the end, one too many, zero.
    for &(at, opcode, len) in &records {
        for (what, v) in [
            ("u64::MAX", u64::MAX),
            ("2^62", 1 << 62),
            ("2^40", 1 << 40),
            ("past end", (n - at) as u64),
            ("+1", len as u64 + 1),
            ("0", 0),
        ] {
            let mut b = bytes.to_vec();
            b[at + 1..at + 9].copy_from_slice(&v.to_le_bytes());
            out.push((format!("length {what} in 0x{opcode:02x} @{at}"), b));
        }
    }
    // Huge values anywhere a u32 or u64 field could be.
    for _ in 0..80 {
        let mut b = bytes.to_vec();
        let at = rng.below(n - 8);
        if rng.next() % 2 == 0 {
            b[at..at + 4].copy_from_slice(&(u32::MAX - rng.below(16) as u32).to_le_bytes());
        } else {
            b[at..at + 8].copy_from_slice(&(u64::MAX >> rng.below(40)).to_le_bytes());
        }
        out.push((format!("huge field @{at}"), b));
    }

    // Bit flips: one, or a few.
    for _ in 0..150 {
        let mut b = bytes.to_vec();
        let at = rng.below(n);
        b[at] ^= 1 << rng.below(8);
        out.push((format!("bit flip @{at}"), b));
    }
    for _ in 0..40 {
        let mut b = bytes.to_vec();
        for _ in 0..1 + rng.below(8) {
            let at = rng.below(n);
            b[at] ^= 1 << rng.below(8);
        }
        out.push(("bit flips".into(), b));
    }
    // Zeroed runs.
    for _ in 0..60 {
        let mut b = bytes.to_vec();
        let at = rng.below(n);
        let len = 1 + rng.below(200);
        let end = (at + len).min(n);
        b[at..end].fill(0);
        out.push((format!("zeroed {at}..{end}"), b));
    }
    // Spliced copies: a run of the file written over another place, or
    // inserted, or a run taken out.
    for _ in 0..60 {
        let a = rng.below(n);
        let len = 1 + rng.below(4000.min(n - a));
        let to = rng.below(n);
        let mut b = bytes.to_vec();
        match rng.next() % 3 {
            0 => {
                let end = (to + len).min(n);
                let src = bytes[a..a + (end - to)].to_vec();
                b[to..end].copy_from_slice(&src);
                out.push((format!("overwrite {to} with {a}+{len}"), b));
            }
            1 => {
                let src = bytes[a..a + len].to_vec();
                b.splice(to..to, src);
                out.push((format!("insert {a}+{len} at {to}"), b));
            }
            _ => {
                b.drain(a..a + len);
                out.push((format!("remove {a}+{len}"), b));
            }
        }
    }
    // Record-aligned splices: a whole record copied over its neighbour's place.
    for _ in 0..20 {
        let (at, _, len) = records[rng.below(records.len())];
        let (to, _, _) = records[rng.below(records.len())];
        let mut b = bytes.to_vec();
        b.splice(to..to, bytes[at..at + 9 + len].to_vec());
        out.push((format!("record @{at} repeated at {to}"), b));
    }

    // Wrong CRCs: each chunk's, each attachment's, data end, summary.
    for &(at, opcode, len) in &records {
        let mut b = bytes.to_vec();
        match opcode {
            0x06 => b[at + 9 + 24] ^= 0x5a,      // chunk uncompressed CRC
            0x09 => b[at + 9 + len - 1] ^= 0x5a, // attachment CRC
            0x0f => b[at + 9] ^= 0x5a,           // data section CRC
            _ => continue,
        }
        out.push((format!("wrong CRC in 0x{opcode:02x} @{at}"), b));
    }
    let mut b = bytes.to_vec();
    b[n - 8 - 4] ^= 0x5a; // summary CRC in the footer
    out.push(("wrong summary CRC".into(), b));

    // Damaged records inside chunks, re-compressed with a right CRC, so
    // the readers meet them past the chunk's own checks.
    let chunks: Vec<_> = records.iter().filter(|r| r.1 == 0x06).copied().collect();
    for i in 0..60 {
        let (at, _, _) = chunks[i % chunks.len()];
        out.push((
            format!("inner damage #{i} in chunk @{at}"),
            damage_inside_chunk(bytes, at, &mut rng),
        ));
    }
    out
}

/// Decompress the chunk at `at`, damage its records, compress again with
/// a right size and CRC, and fix the lengths around it.
fn damage_inside_chunk(bytes: &[u8], at: usize, rng: &mut Rng) -> Vec<u8> {
    let body = at + 9;
    let clen = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
    let comp_len_at = body + 8 + 8 + 8 + 4 + 4 + 4; // "zstd": 4-byte length + 4 bytes
    let records_len =
        u64::from_le_bytes(bytes[comp_len_at..comp_len_at + 8].try_into().unwrap()) as usize;
    let data = &bytes[comp_len_at + 8..comp_len_at + 8 + records_len];
    let mut inner = zstd::decode_all(data).unwrap();
    let starts = record_starts_inner(&inner);
    let (r, _, len) = starts[rng.below(starts.len())];
    match rng.next() % 5 {
        0 => inner[r + 1..r + 9].copy_from_slice(&u64::MAX.to_le_bytes()),
        1 => inner[r + 1..r + 9].copy_from_slice(&((len + 1) as u64).to_le_bytes()),
        2 => {
            // A message's channel id or a string length.
            let f = r + 9 + rng.below(len.clamp(1, 12));
            inner[f] ^= 0xff;
        }
        3 => {
            // Its JSON broken.
            let f = r + 9 + 22 + rng.below(len.saturating_sub(22).max(1));
            if f < inner.len() {
                inner[f] = b'}';
            }
        }
        _ => inner.truncate(r + rng.below(len + 9)),
    }
    let compressed = zstd::encode_all(&inner[..], 1).unwrap();
    let mut head = bytes[body..body + 8 + 8].to_vec();
    head.extend_from_slice(&(inner.len() as u64).to_le_bytes());
    head.extend_from_slice(&crc32fast::hash(&inner).to_le_bytes());
    head.extend_from_slice(&bytes[body + 28..comp_len_at]);
    head.extend_from_slice(&(compressed.len() as u64).to_le_bytes());
    head.extend_from_slice(&compressed);
    let mut out = bytes[..at].to_vec();
    out.push(0x06);
    out.extend_from_slice(&(head.len() as u64).to_le_bytes());
    out.extend_from_slice(&head);
    out.extend_from_slice(&bytes[body + clen..]);
    out
}

fn record_starts_inner(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 0;
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, bytes[at], len));
        at += 9 + len;
    }
    out
}

/// Everything a Rust reader does with an archive.
fn read_all(path: &Path, original: &Path) {
    let v = verify(path);
    let _ = v.to_string();
    let _ = serde_json::to_string(&v).unwrap();
    if let Ok(r) = ArchiveReader::open(path) {
        let _ = r.info();
        let _ = r.config_json();
        let _ = r.run_summary();
        for m in r.messages() {
            if m.is_err() {
                break;
            }
        }
    }
    // What `info` and `reproduce` read of a cut file, and the sweep's
    // check of whose run an unfinished archive is.
    if let Ok(r) = landing_fsi::archive::recover(path) {
        let _ = serde_json::to_string(&r).unwrap();
    }
    if let Ok(s) = ArchiveStream::open(path) {
        for m in s {
            if m.is_err() {
                break;
            }
        }
    }
    let options = landing_fsi::tools::diff::DiffOptions::default();
    if let Ok(report) = landing_fsi::tools::diff::diff(original, path, &options) {
        let _ = report.to_string();
    }
}

#[test]
fn every_reader_survives_every_damaged_variant() {
    let _lock = MEASURE.lock().unwrap_or_else(|e| e.into_inner());
    let (path, bytes) = original();
    survive_every_variant(path, bytes, 0x005e_ed15, "variants");
}

/// The same run rewritten by the stock `mcap` writer (its own chunking,
/// channels in the chunks, message indexes) as format versions 1 and 2:
/// the readers' paths for older archives and another writer's layout.
#[test]
fn every_reader_survives_damaged_older_versions_by_another_writer() {
    let _lock = MEASURE.lock().unwrap_or_else(|e| e.into_inner());
    let (path, bytes) = original();
    for (version, seed) in [("1", 0x0001_0ff1), ("2", 0x0002_0ff2)] {
        let stock = path.with_file_name(format!("stock-v{version}.mcap"));
        common::rewrite_with_stock_writer(bytes, &stock, version);
        assert_eq!(verify(&stock).verdict, Verdict::Whole);
        let stock_bytes = std::fs::read(&stock).unwrap();
        survive_every_variant(&stock, &stock_bytes, seed, &format!("variants-v{version}"));
    }
}

/// Every variant of `bytes` (the file at `path`) through every reader: no
/// panic, no allocation beyond what the file justifies, and verify finds
/// the damage.
fn survive_every_variant(path: &Path, bytes: &[u8], seed: u64, folder: &str) {
    let variants = variants(bytes, seed);
    assert!(variants.len() >= 500, "{} variants", variants.len());
    let dir = path.parent().unwrap().join(folder);
    std::fs::create_dir_all(&dir).unwrap();
    // What the file can justify: a chunk's records decompressed, a few
    // buffers of the file's size. Anything near the 2^40-byte lengths
    // written above would show here.
    let justified = 64 * bytes.len() + (1 << 20);
    let mut verdicts = [0usize; 3];
    let mut failures = Vec::new();
    for (i, (what, b)) in variants.iter().enumerate() {
        let p = dir.join(format!("v{i}.mcap"));
        std::fs::write(&p, b).unwrap();
        LARGEST.store(0, Ordering::Relaxed);
        let outcome = std::panic::catch_unwind(|| read_all(&p, path));
        let largest = LARGEST.load(Ordering::Relaxed);
        if outcome.is_err() {
            failures.push(format!("{what}: a reader panicked"));
        } else if largest > justified {
            failures.push(format!(
                "{what}: allocated {largest} bytes for a {}-byte file",
                b.len()
            ));
        }
        verdicts[verify(&p).verdict.exit_code() as usize] += 1;
        if b.as_slice() != bytes && verify(&p).verdict == Verdict::Whole {
            // Some damage is invisible (a byte of padding nobody reads, a
            // flipped bit in a CRC-less place): list it to be judged.
            failures.push(format!("{what}: verify calls the damaged file whole"));
        }
        let _ = std::fs::remove_file(&p);
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // verify finds the damage in all but a few (and says "not an archive"
    // only for the ones cut before the header or with it destroyed).
    eprintln!(
        "{}: verify verdicts over {} variants: whole {}, problems {}, not an archive {}",
        path.display(),
        variants.len(),
        verdicts[0],
        verdicts[1],
        verdicts[2]
    );
}

#[test]
fn the_binary_gives_one_line_and_exit_0_1_or_2_on_a_sample() {
    let (path, bytes) = original();
    let variants = variants(bytes, 0xb1_4a2);
    let dir = path.parent().unwrap().join("sample");
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Rng(7);
    for k in 0..40 {
        let (what, b) = &variants[rng.below(variants.len())];
        let p = dir.join(format!("s{k}.mcap"));
        std::fs::write(&p, b).unwrap();
        for args in [
            vec!["info".into(), p.clone()],
            vec!["info".into(), "--json".into(), p.clone()],
            vec!["verify".into(), p.clone()],
            vec!["diff".into(), path.clone(), p.clone()],
            vec![
                "reproduce".into(),
                p.clone(),
                "--no-archive".into(),
                "-q".into(),
            ],
        ] {
            let args: Vec<PathBuf> = args;
            let out = common::bin().args(&args).output().unwrap();
            let code = out.status.code();
            assert!(
                matches!(code, Some(0..=2)),
                "{what}: `{}` ended with {:?}\n{}",
                args.iter()
                    .map(|a| a.display().to_string())
                    .collect::<Vec<_>>()
                    .join(" "),
                out.status,
                String::from_utf8_lossy(&out.stderr)
            );
            let stderr = String::from_utf8_lossy(&out.stderr);
            if code == Some(2) && args[0] != Path::new("verify") {
                assert_eq!(stderr.trim_end().lines().count(), 1, "{what}: {stderr}");
                assert!(
                    stderr.contains(&*p.to_string_lossy()),
                    "{what}: names the file: {stderr}"
                );
            }
            assert!(!stderr.contains("panicked"), "{what}: {stderr}");
        }
        let _ = std::fs::remove_file(&p);
    }
}

/// The sweep's skip check on a damaged archive in its folder: the case is
/// skipped only when its results read back as the undamaged file's, run
/// again when the file is its own unfinished attempt, and otherwise fails
/// with one line naming the file; never a panic or an allocation beyond
/// the file.
#[test]
fn the_sweeps_skip_check_on_damaged_archives() {
    let _lock = MEASURE.lock().unwrap_or_else(|e| e.into_inner());
    let (path, _) = original();
    let dir = path.parent().unwrap().join("sweep");
    let _ = std::fs::remove_dir_all(&dir);
    let mut config = common::small();
    config.water.free_surface_elements_per_side = 20;
    config.time.end = 0.05;
    let spec = serde_json::json!({
        "base": config,
        "cases": [{ "name": "c", "set": {} }],
    });
    let file = path.parent().unwrap().join("sweep.json");
    std::fs::write(&file, spec.to_string()).unwrap();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let first = landing_fsi::tools::sweep::run(&file, &dir, 1, false, &stop).expect("sweep");
    assert_eq!(
        first[0].status,
        landing_fsi::tools::sweep::Status::Completed
    );
    let archive = dir.join("c.mcap");
    let bytes = std::fs::read(&archive).unwrap();
    let variants = variants(&bytes, 0x5eeb);
    let mut rng = Rng(11);
    let justified = 64 * bytes.len() + (1 << 20);
    let mut seen = std::collections::BTreeMap::new();
    let mut failures = Vec::new();
    for _ in 0..80 {
        let (what, b) = &variants[rng.below(variants.len())];
        std::fs::write(&archive, b).unwrap();
        LARGEST.store(0, Ordering::Relaxed);
        let outcome = std::panic::catch_unwind(|| {
            landing_fsi::tools::sweep::run(&file, &dir, 1, false, &stop)
        });
        let largest = LARGEST.load(Ordering::Relaxed);
        // A re-run allocates for its own model; the bound is the reading's.
        let Ok(Ok(index)) = outcome else {
            failures.push(format!("{what}: the sweep panicked or failed: {outcome:?}"));
            continue;
        };
        let e = &index[0];
        *seen.entry(format!("{:?}", e.status)).or_insert(0) += 1;
        match e.status {
            landing_fsi::tools::sweep::Status::Failed => {
                let err = e.error.as_deref().unwrap_or("");
                if err.lines().count() != 1 || !err.contains("c.mcap") {
                    failures.push(format!(
                        "{what}: failed without one line naming the file: {err}"
                    ));
                }
            }
            landing_fsi::tools::sweep::Status::Skipped => {
                // Skipped: its results were read back from the damaged file
                // (damage the readers do not use, e.g. the data section's
                // copy of a schema): they must be the undamaged file's.
                if largest > justified {
                    failures.push(format!("{what}: allocated {largest} bytes"));
                }
                if e.peaks != first[0].peaks || e.spectra != first[0].spectra {
                    failures.push(format!("{what}: skipped with other results"));
                }
            }
            landing_fsi::tools::sweep::Status::Completed => {
                // Run again: the file was this case's unfinished attempt.
                if !matches!(verify(&archive).verdict, Verdict::Whole) {
                    failures.push(format!("{what}: re-run left an archive verify refuses"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!("sweep outcomes over 80 damaged archives: {seen:?}");
}
