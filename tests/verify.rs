//! `landing-fsi verify`: whole archives pass (ours, and the same run
//! rewritten by the stock `mcap` writer, as format 1, 2, 3 and 4); each kind of
//! damage is found and named with where; files that are not landing-fsi
//! archives are refused with exit 2. Interrupted and killed runs are in
//! tests/archive.rs beside the tests that make them.

mod common;

use common::{bin, small, temp_path};
use landing_fsi::archive::{verify, ArchiveOptions, ArchiveReader, ArchiveWriter, Verdict};
use landing_fsi::{Model, Simulation};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn temp(name: &str) -> PathBuf {
    temp_path("verify", name)
}

/// The small case (51 steps, 5 chunks) archived once.
fn good() -> &'static (PathBuf, Vec<u8>) {
    static GOOD: std::sync::OnceLock<(PathBuf, Vec<u8>)> = std::sync::OnceLock::new();
    GOOD.get_or_init(|| {
        let path = temp("good.mcap");
        let model = Model::new(&small()).unwrap();
        let mut w = ArchiveWriter::create(&path, &model, &ArchiveOptions::default(), true).unwrap();
        Simulation::new(&model)
            .run(&mut w, &AtomicBool::new(false))
            .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        (path, bytes)
    })
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = temp(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Offsets and opcodes of the top-level records.
fn records(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() - 8 {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, bytes[at], len));
        at += 9 + len;
    }
    out
}

/// Recompute the data section CRC after a change before the DataEnd record.
fn fix_data_crc(bytes: &mut [u8]) {
    let (at, _, _) = *records(bytes).iter().find(|r| r.1 == 0x0f).unwrap();
    let crc = crc32fast::hash(&bytes[..at]);
    bytes[at + 9..at + 13].copy_from_slice(&crc.to_le_bytes());
}

fn problems(path: &Path) -> String {
    let v = verify(path);
    assert_eq!(v.verdict, Verdict::Problems, "{v}");
    v.problems
        .iter()
        .map(|p| p.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_whole_archive_is_whole() {
    let (path, _) = good();
    let v = verify(path);
    assert_eq!(v.verdict, Verdict::Whole, "{v}");
    assert!(v.finished);
    assert_eq!(v.steps_readable, 51);
    assert_eq!(v.messages["/gear"], 51);
    assert_eq!(v.messages["/mesh"], 1);
    assert_eq!(v.run_end.as_deref(), Some("completed"));
    assert_eq!(v.format_version, Some(landing_fsi::archive::FORMAT_VERSION));
    let o = bin().arg("verify").arg(path).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("whole"));
    let o = bin().args(["verify", "--json"]).arg(path).output().unwrap();
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["verdict"], "whole");
    assert_eq!(j["steps_readable"], 51);
}

/// The same messages written again by the stock `mcap` writer (its own
/// chunking, indexes and statistics) verify whole: verify checks the
/// format, not our writer's habits. With the metadata and /mesh saying
/// the version named, the file is read as that version.
#[test]
fn the_stock_writers_copy_verifies_whole_in_both_format_versions() {
    let (path, bytes) = good();
    for version in ["1", "2", "3", "4"] {
        let out = temp(&format!("stock-v{version}.mcap"));
        common::rewrite_with_stock_writer(bytes, &out, version);
        let v = verify(&out);
        assert_eq!(v.verdict, Verdict::Whole, "v{version}: {v}");
        assert_eq!(v.format_version, Some(version.parse().unwrap()));
        assert_eq!(v.steps_readable, 51);
        let r = ArchiveReader::open(&out).expect("readable");
        assert_eq!(r.format_version().to_string(), version);
        assert_eq!(
            r.messages().count(),
            verify(path).messages.values().sum::<u64>() as usize
        );
    }
    let out = temp("stock-v5.mcap");
    common::rewrite_with_stock_writer(bytes, &out, "5");
    assert!(problems(&out).contains("format version 5; this build reads 1, 2, 3 and 4"));
    let e = ArchiveReader::open(&out).err().unwrap().to_string();
    assert!(
        e.contains("incompatible") && e.contains("format version 5"),
        "{e}"
    );
}

#[test]
fn each_kind_of_damage_is_named_with_where() {
    let (_, bytes) = good();
    let recs = records(bytes);
    let chunk = recs.iter().find(|r| r.1 == 0x06).unwrap().0;

    // A chunk's CRC.
    let mut b = bytes.clone();
    b[chunk + 9 + 24] ^= 1;
    let p = problems(&write("chunk-crc.mcap", &b));
    assert!(
        p.contains(&format!("chunk 1 (byte {})", chunk + 9 + 36 + 8))
            && p.contains("fails its CRC"),
        "{p}"
    );

    // A byte of compressed data: the data section CRC and the chunk.
    let mut b = bytes.clone();
    b[chunk + 200] ^= 0x10;
    let p = problems(&write("chunk-byte.mcap", &b));
    assert!(
        p.contains("chunk 1") && p.contains("data section fails its CRC"),
        "{p}"
    );

    // The summary CRC.
    let mut b = bytes.clone();
    let n = b.len();
    b[n - 12] ^= 1;
    let p = problems(&write("summary-crc.mcap", &b));
    assert!(
        p.contains("Footer record") && p.contains("summary section fails its CRC"),
        "{p}"
    );

    // A statistic, with the summary CRC made right again.
    let mut b = bytes.clone();
    let (stats, _, _) = *recs.iter().find(|r| r.1 == 0x0b).unwrap();
    b[stats + 9] += 1; // message count
    let footer = n - 8 - 29;
    let start = u64::from_le_bytes(b[footer + 9..footer + 17].try_into().unwrap()) as usize;
    let crc = crc32fast::hash(&b[start..footer + 25]);
    b[footer + 25..footer + 29].copy_from_slice(&crc.to_le_bytes());
    let p = problems(&write("stats.mcap", &b));
    assert!(
        p.contains("Statistics record: message count 411, found 410"),
        "{p}"
    );

    // The configuration changed after the run (attachment CRC made right,
    // data CRC too): its SHA-256 no longer matches the metadata's.
    let mut b = bytes.clone();
    let (att, _, len) = *recs.iter().find(|r| r.1 == 0x09).unwrap();
    let body = &mut b[att + 9..att + 9 + len];
    let k = body.windows(6).position(|w| w == b"\"step\"").unwrap();
    body[k + 1] = b'S';
    let crc = crc32fast::hash(&body[..len - 4]);
    body[len - 4..].copy_from_slice(&crc.to_le_bytes());
    fix_data_crc(&mut b);
    let p = problems(&write("config.mcap", &b));
    assert!(
        p.contains(&format!("config.json (byte {att}): its SHA-256 is")),
        "{p}"
    );

    // A message that breaks its schema, in a chunk re-compressed with a
    // right CRC (and the file's CRCs made right): found by the schema check.
    let b = recompress_first_chunk(bytes, |records| {
        // t = 0.005 s as a string: a number in its schema.
        let k = records
            .windows(10)
            .position(|w| w == b"\"t\":0.005,")
            .expect("t = 0.005");
        records[k + 4..k + 9].copy_from_slice(b"\"005\"");
    });
    let p = problems(&write("schema.mcap", &b));
    assert!(p.contains("not valid against its schema: /t:"), "{p}");

    // Cut inside the last chunk of steps: cut off, with what is readable.
    let chunks: Vec<usize> = recs.iter().filter(|r| r.1 == 0x06).map(|r| r.0).collect();
    let cut = write(
        "cut-in-last-chunk.mcap",
        &bytes[..chunks[chunks.len() - 2] + 100],
    );
    let v = verify(&cut);
    assert_eq!(v.verdict, Verdict::Problems);
    assert!(!v.finished);
    let gear = landing_fsi::archive::ArchiveStream::open(&cut)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|m| m.topic == "/gear")
        .count() as u64;
    assert!(gear > 10 && gear < 51, "{gear}");
    assert_eq!(v.steps_readable, gear, "{v}");
    assert!(v.to_string().contains("cut off"), "{v}");
    let o = bin().arg("verify").arg(&cut).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
}

/// What the damage test above does not reach: the checks of the indexes,
/// the decompressed size, log times, and what a landing-fsi archive must
/// hold (metadata, config.json, /summary). Each copy is otherwise whole
/// (written by the stock writer, or its CRCs made right), so the problem
/// named is the one made.
#[test]
fn indexes_sizes_times_and_required_parts_are_checked() {
    let (_, bytes) = good();
    let stock = |name: &str, edit: &mut common::StockEdit<'_>| {
        let p = temp(name);
        common::rewrite_edited(bytes, &p, "3", edit);
        problems(&p)
    };
    let p = stock(
        "no-metadata.mcap",
        &mut common::StockEdit {
            drop_metadata: true,
            ..Default::default()
        },
    );
    assert!(p.contains("no \"landing-fsi\" metadata record"), "{p}");
    let p = stock(
        "no-config.mcap",
        &mut common::StockEdit {
            drop_config: true,
            ..Default::default()
        },
    );
    assert!(p.contains("config.json: no such attachment"), "{p}");
    let p = stock(
        "no-summary.mcap",
        &mut common::StockEdit {
            drop_summary: true,
            ..Default::default()
        },
    );
    assert!(
        p.contains("/summary: a finished file without a /summary message"),
        "{p}"
    );
    // The 10th /gear message logged 1 ns after its step: not step × Δt;
    // the 20th logged at 0: time goes back.
    let mut n = 0;
    let mut shift = |topic: &str, h: &mut mcap::records::MessageHeader| {
        if topic == "/gear" {
            n += 1;
            if n == 10 {
                h.log_time += 1;
            } else if n == 20 {
                h.log_time = 0;
            }
        }
    };
    let p = stock(
        "times.mcap",
        &mut common::StockEdit {
            header: Some(&mut shift),
            ..Default::default()
        },
    );
    assert!(
        p.contains("log time is not step") && p.contains("log time goes back"),
        "{p}"
    );

    let recs = records(bytes);
    let n = bytes.len();
    let footer = n - 8 - 29;
    let fix_summary_crc = |b: &mut [u8]| {
        let start = u64::from_le_bytes(b[footer + 9..footer + 17].try_into().unwrap()) as usize;
        let crc = crc32fast::hash(&b[start..footer + 25]);
        b[footer + 25..footer + 29].copy_from_slice(&crc.to_le_bytes());
    };
    // A message index entry's offset moved (data CRC made right).
    let (mi, _, _) = *recs.iter().find(|r| r.1 == 0x07).unwrap();
    let mut b = bytes.clone();
    // body: channel id (2), entries length (4), then (log time 8, offset 8).
    b[mi + 9 + 2 + 4 + 8] ^= 1;
    fix_data_crc(&mut b);
    let p = problems(&write("message-index.mcap", &b));
    assert!(
        p.contains("message index of channel") && p.contains("does not match the chunk"),
        "{p}"
    );
    // A chunk index's end time changed (summary CRC made right).
    let (ci, _, _) = *recs.iter().find(|r| r.1 == 0x08).unwrap();
    let mut b = bytes.clone();
    b[ci + 9 + 8] ^= 1; // message end time
    fix_summary_crc(&mut b);
    let p = problems(&write("chunk-index.mcap", &b));
    assert!(
        p.contains("chunk index 1") && p.contains("does not match its chunk"),
        "{p}"
    );
    // A chunk's declared uncompressed size one more (data CRC made right).
    let chunk = recs.iter().find(|r| r.1 == 0x06).unwrap().0;
    let mut b = bytes.clone();
    b[chunk + 9 + 16] = b[chunk + 9 + 16].wrapping_add(1);
    fix_data_crc(&mut b);
    let p = problems(&write("chunk-size.mcap", &b));
    assert!(p.contains("chunk 1") && p.contains("header says"), "{p}");
}

/// The stock writer's copy of `bytes` with its first chunk's records
/// changed by `f` (same length), compressed again to the same compressed
/// length (padded with a skippable zstd frame) and the chunk CRC and data
/// CRC made right: every index, size and CRC holds, so only the checks of
/// the messages themselves can object.
fn recompress_first_chunk(bytes: &[u8], f: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let out = temp("recompress.mcap");
    common::rewrite_with_stock_writer(bytes, &out, "1");
    let stock = std::fs::read(&out).unwrap();
    let recs = records(&stock);
    let (at, _, _) = *recs.iter().find(|r| r.1 == 0x06).unwrap();
    let body = at + 9;
    let clen = u64::from_le_bytes(stock[at + 1..at + 9].try_into().unwrap()) as usize;
    let comp_len = u32::from_le_bytes(stock[body + 28..body + 32].try_into().unwrap()) as usize;
    let data_at = body + 32 + comp_len;
    let n = u64::from_le_bytes(stock[data_at..data_at + 8].try_into().unwrap()) as usize;
    let mut inner = zstd::decode_all(&stock[data_at + 8..data_at + 8 + n]).unwrap();
    f(&mut inner);
    let crc = crc32fast::hash(&inner);
    // Store the changed records with the same compressed length: compress,
    // and pad with a skippable zstd frame to the old length.
    let mut compressed = zstd::encode_all(&inner[..], 19).unwrap();
    assert!(
        compressed.len() + 8 <= n,
        "the changed chunk compresses no longer"
    );
    let pad = n - compressed.len() - 8;
    compressed.extend_from_slice(&0x184D_2A50u32.to_le_bytes());
    compressed.extend_from_slice(&(pad as u32).to_le_bytes());
    compressed.extend(std::iter::repeat_n(0u8, pad));
    let mut b = stock.clone();
    b[body + 24..body + 28].copy_from_slice(&crc.to_le_bytes());
    b[data_at + 8..data_at + 8 + n].copy_from_slice(&compressed);
    assert_eq!(clen, b.len().min(clen));
    fix_data_crc(&mut b);
    b
}

#[test]
fn what_is_not_a_landing_fsi_archive_is_refused_with_exit_2() {
    let (path, _) = good();
    let dir = path.parent().unwrap().to_path_buf();
    for (bad, words) in common::unreadable_archives(path, |n| dir.join(n)) {
        let v = verify(&bad);
        let o = bin().arg("verify").arg(&bad).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        if words == "truncated" {
            // A cut landing-fsi archive is one, with a problem.
            assert_eq!(v.verdict, Verdict::Problems, "{v}");
            assert_eq!(o.status.code(), Some(1));
            continue;
        }
        assert_eq!(v.verdict, Verdict::NotAnArchive, "{}: {v}", bad.display());
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains(&*bad.to_string_lossy()) && stderr.contains(words),
            "{stderr}"
        );
    }
}

/// A finished file (footer and magic at its end) whose second chunk claims
/// 2^62 bytes: the streaming readers call it damaged, not cut short by a
/// killed run (diff once refused it as "truncated"), and verify names the
/// framing alone, not the /mesh and /summary it could not reach.
#[test]
fn a_finished_file_with_a_broken_length_is_damaged_not_cut() {
    let (path, bytes) = good();
    let recs = records(bytes);
    let (second, _, _) = *recs.iter().filter(|r| r.1 == 0x06).nth(1).unwrap();
    let mut b = bytes.clone();
    b[second + 1..second + 9].copy_from_slice(&(1u64 << 62).to_le_bytes());
    let bad = write("broken-length.mcap", &b);
    let err = ArchiveReader::open(&bad)
        .expect("its summary is whole")
        .messages()
        .find_map(Result::err)
        .expect("an error");
    let text = err.to_string();
    assert!(
        matches!(err, landing_fsi::archive::ArchiveError::Corrupt(..))
            && text.contains("claims 4611686018427387904 bytes")
            && text.contains("damaged, not cut"),
        "{text}"
    );
    let streamed = landing_fsi::archive::ArchiveStream::open(&bad)
        .unwrap()
        .find_map(Result::err)
        .unwrap();
    assert!(
        matches!(streamed, landing_fsi::archive::ArchiveError::Corrupt(..)),
        "{streamed}"
    );
    let o = bin().arg("diff").arg(path).arg(&bad).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.lines().count() == 1 && stderr.contains("damaged") && !stderr.contains("truncated"),
        "{stderr}"
    );
    let v = verify(&bad);
    assert_eq!(v.problem_count, 1, "{v}");
    assert!(v.problems[0].place == "record framing", "{v}");
}
