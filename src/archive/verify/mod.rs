//! `landing-fsi verify`: check every byte of an archive, as `mcap doctor`
//! does, and what landing-fsi adds on top.
//!
//! One pass over the file, record by record, with no length trusted
//! ([`mcap_read`](super::mcap_read)): the magic at both ends, the framing
//! of every record, each chunk's decompressed size and CRC, the data and
//! summary section CRCs, the message indexes against the messages they
//! index, the chunk and attachment indexes and the statistics against
//! what the pass found, every message against the JSON Schema its channel
//! registers, log times in order (and equal to step × Δt), the metadata
//! record, the `config.json` attachment and its SHA-256, `/mesh` and
//! `/summary`. A file cut short (a killed run) is reported as such, with
//! the steps that can still be read.

use super::mcap_read::{self as mr, McapDamage, Records, MAGIC};
use mcap::records::op;
use std::collections::BTreeMap;
use std::path::Path;

mod pass;
mod records;
mod report;
mod summary;

use pass::Pass;
use records::data_record;
pub use report::{Problem, Verdict, VerifyReport, PROFILE};
use summary::{check_summary, landing_checks};

/// Check the archive at `path` (see the module documentation).
pub fn verify(path: &Path) -> VerifyReport {
    let mut report = VerifyReport {
        path: path.to_path_buf(),
        bytes: 0,
        verdict: Verdict::Whole,
        not_an_archive: None,
        format_version: None,
        finished: false,
        chunks: 0,
        chunks_readable: 0,
        messages: BTreeMap::new(),
        steps_readable: 0,
        run_end: None,
        problems: Vec::new(),
        problem_count: 0,
    };
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) => return report.refuse(format!("cannot read: {e}")),
    };
    // SAFETY: read only; see ArchiveReader::open.
    let map = match unsafe { memmap2::Mmap::map(&file) } {
        Ok(m) => m,
        Err(e) => return report.refuse(format!("cannot read: {e}")),
    };
    let file: &[u8] = &map;
    report.bytes = file.len() as u64;
    if file.len() < MAGIC.len() || &file[..MAGIC.len()] != MAGIC {
        return report.refuse("not an MCAP file (no MCAP magic at its start)");
    }
    let mut records = Records::new(&file[MAGIC.len()..], MAGIC.len() as u64);

    // The header: a landing-fsi file says so.
    match records.next() {
        Some(Ok(r)) if r.opcode == op::HEADER => match mr::header(&r) {
            Ok(h) if h.profile == PROFILE => {}
            Ok(h) => {
                return report.refuse(format!(
                    "not a landing-fsi archive (MCAP profile {:?})",
                    h.profile
                ))
            }
            Err(d) => report.damage("Header record", d),
        },
        Some(Ok(r)) => report.problem(
            Some(r.offset),
            "first record",
            format!(
                "a {} record where the Header should be",
                mr::op_name(r.opcode)
            ),
        ),
        Some(Err(d)) => report.damage("Header record", d),
        None => return report.refuse("an MCAP magic and nothing else"),
    }

    let mut pass = Pass::default();
    let mut data_end: Option<(u64, u64)> = None; // (offset, end) of the DataEnd record
    let mut cut: Option<McapDamage> = None;
    // The data section.
    for r in records.by_ref() {
        let r = match r {
            Ok(r) => r,
            Err(d) => {
                cut = Some(d);
                break;
            }
        };
        if r.opcode == op::DATA_END {
            let stored = mr::data_end(&r);
            let crc = crc32fast::hash(&file[..r.offset as usize]);
            match stored {
                Ok(s) if s != 0 && s != crc => report.problem(
                    Some(r.offset),
                    "DataEnd record",
                    format!("data section fails its CRC (stored {s:08x}, computed {crc:08x})"),
                ),
                Ok(_) => {}
                Err(d) => report.damage("DataEnd record", d),
            }
            data_end = Some((r.offset, r.end()));
            break;
        }
        if r.opcode == op::FOOTER {
            report.problem(
                Some(r.offset),
                "Footer record",
                "a footer with no DataEnd record before it",
            );
            break;
        }
        data_record(&r, &mut pass, &mut report);
    }

    // The summary section, footer and closing magic.
    match (data_end, &cut) {
        (Some((_, summary_start)), _) => {
            check_summary(file, summary_start, &mut records, &pass, &mut report)
        }
        (None, Some(d)) => {
            // Either cut short (a killed run) or damaged framing; a file
            // that still ends in a valid footer was damaged, not cut.
            match mr::read_summary(file) {
                Ok(_) | Err(mr::SummaryProblem::Damaged(_)) => {
                    report.finished = true;
                    report.damage("record framing", d.clone());
                }
                Err(mr::SummaryProblem::NoFooter) => {
                    report.problem(
                        Some(d.at),
                        "end of file",
                        format!("cut off inside a record: {}", d.what),
                    );
                }
            }
        }
        (None, None) => report.problem(
            Some(file.len() as u64),
            "end of file",
            "cut off after a whole record: no DataEnd, summary or footer",
        ),
    }

    // What landing-fsi adds.
    // What is missing can be told only of what was read: past a break in
    // the framing nothing is, and an unreadable chunk hides its messages.
    let read_through = data_end.is_some();
    let all_chunks = pass.chunks.iter().all(|c| c.readable);
    landing_checks(&pass, read_through, read_through && all_chunks, &mut report);
    report.chunks = pass.chunks.len() as u64;
    report.chunks_readable = pass.chunks.iter().filter(|c| c.readable).count() as u64;
    report.steps_readable = pass.steps.len() as u64;
    for (id, n) in &pass.counts {
        let topic = pass
            .channels
            .get(id)
            .map_or(format!("channel {id}"), |c| c.topic.clone());
        report.messages.insert(topic, *n);
    }
    if report.problem_count > 0 {
        report.verdict = Verdict::Problems;
    }
    report
}
