//! The second pass of `verify`: the summary section against what the
//! records showed, then what a landing-fsi archive must hold besides.

use super::pass::Pass;
use super::report::VerifyReport;
use crate::archive::format::check_format_version;
use crate::archive::format::VersionProblem;
use crate::archive::format::CONFIG_ATTACHMENT;
use crate::archive::format::METADATA_NAME;
use crate::archive::mcap_read::{self as mr, McapDamage, Records, MAGIC};
use mcap::records::{op, AttachmentIndex, ChunkIndex, Statistics};
use std::collections::{BTreeMap, BTreeSet};

/// The summary section against the pass, then the footer and the magic.
pub(super) fn check_summary(
    file: &[u8],
    summary_start: u64,
    records: &mut Records<'_>,
    pass: &Pass,
    report: &mut VerifyReport,
) {
    let mut schemas = BTreeMap::new();
    let mut channels = BTreeMap::new();
    let mut stats: Option<Statistics> = None;
    let mut chunk_indexes: Vec<ChunkIndex> = Vec::new();
    let mut attachment_indexes: Vec<AttachmentIndex> = Vec::new();
    let mut metadata_indexes = Vec::new();
    let mut offsets = Vec::new();
    let mut first_offset: Option<u64> = None;
    let mut groups: Vec<(u8, u64, u64)> = Vec::new(); // (opcode, start, end) runs
    let mut footer = None;
    for r in records.by_ref() {
        let r = match r {
            Ok(r) => r,
            Err(d) => {
                if mr::read_summary(file).is_err() {
                    report.problem(
                        Some(d.at),
                        "end of file",
                        format!("cut off in the summary section: {}", d.what),
                    );
                } else {
                    report.damage("summary section", d);
                }
                return;
            }
        };
        match groups.last_mut() {
            Some(g) if g.0 == r.opcode => g.2 = r.end(),
            _ => groups.push((r.opcode, r.offset, r.end())),
        }
        let d = |report: &mut VerifyReport, x: McapDamage| report.damage("summary section", x);
        match r.opcode {
            op::SCHEMA => match mr::schema(&r) {
                Ok(s) => {
                    schemas.insert(s.id, (s.name, s.encoding, s.data.to_vec()));
                }
                Err(x) => d(report, x),
            },
            op::CHANNEL => match mr::channel(&r) {
                Ok(c) => {
                    channels.insert(c.id, (c.topic, c.schema_id));
                }
                Err(x) => d(report, x),
            },
            op::STATISTICS => match mr::statistics(&r) {
                Ok(s) => stats = Some(s),
                Err(x) => d(report, x),
            },
            op::CHUNK_INDEX => match mr::chunk_index(&r) {
                Ok(c) => chunk_indexes.push(c),
                Err(x) => d(report, x),
            },
            op::ATTACHMENT_INDEX => match mr::attachment_index(&r) {
                Ok(a) => attachment_indexes.push(a),
                Err(x) => d(report, x),
            },
            op::METADATA_INDEX => match mr::metadata_index(&r) {
                Ok(m) => metadata_indexes.push((m.offset, m.length, m.name)),
                Err(x) => d(report, x),
            },
            op::SUMMARY_OFFSET => {
                first_offset.get_or_insert(r.offset);
                match mr::summary_offset(&r) {
                    Ok(o) => offsets.push(o),
                    Err(x) => d(report, x),
                }
            }
            op::FOOTER => {
                footer = Some(r);
                break;
            }
            other => report.problem(
                Some(r.offset),
                "summary section",
                format!("a {} record", mr::op_name(other)),
            ),
        }
    }
    let Some(fr) = footer else {
        report.problem(
            Some(file.len() as u64),
            "end of file",
            "cut off in the summary section: no footer",
        );
        return;
    };
    report.finished = true;
    let rest = &file[fr.end() as usize..];
    if rest != MAGIC {
        report.problem(
            Some(fr.end()),
            "end of file",
            format!(
                "{} bytes after the footer where the closing MCAP magic should be",
                rest.len()
            ),
        );
    }
    match mr::footer(&fr) {
        Ok(f) => {
            if f.summary_start != summary_start {
                report.problem(
                    Some(fr.offset),
                    "Footer record",
                    format!(
                        "summary start {}, the summary begins at byte {summary_start}",
                        f.summary_start
                    ),
                );
            }
            let expect = first_offset.unwrap_or(0);
            if f.summary_offset_start != expect {
                report.problem(
                    Some(fr.offset),
                    "Footer record",
                    format!(
                        "summary offset start {}, the summary offsets begin at byte {expect}",
                        f.summary_offset_start
                    ),
                );
            }
            let crc = crc32fast::hash(&file[summary_start as usize..fr.offset as usize + 9 + 16]);
            if f.summary_crc != 0 && f.summary_crc != crc {
                report.problem(
                    Some(fr.offset),
                    "Footer record",
                    format!(
                        "summary section fails its CRC (stored {:08x}, computed {crc:08x})",
                        f.summary_crc
                    ),
                );
            }
        }
        Err(x) => report.damage("Footer record", x),
    }

    // Schemas and channels: the same as in the data section.
    if schemas != pass.schemas {
        report.problem(
            Some(summary_start),
            "summary section",
            "its schemas differ from the data section's",
        );
    }
    let data_channels: BTreeMap<u16, (String, u16)> = pass
        .channels
        .iter()
        .map(|(id, c)| (*id, (c.topic.clone(), c.schema_id)))
        .collect();
    if channels != data_channels {
        report.problem(
            Some(summary_start),
            "summary section",
            "its channels differ from the data section's",
        );
    }

    // Statistics.
    match stats {
        None => report.problem(
            Some(summary_start),
            "summary section",
            "no Statistics record",
        ),
        Some(s) => {
            let total: u64 = pass.counts.values().sum();
            // Messages in chunks that cannot be read are not counted: the
            // counts are compared only when every chunk could be read.
            let all_read = pass.chunks.iter().all(|c| c.readable);
            let mut wrong = Vec::new();
            let mut check = |name: &str, stated: u64, found: u64| {
                if stated != found {
                    wrong.push(format!("{name} {stated}, found {found}"));
                }
            };
            if all_read {
                check("message count", s.message_count, total);
            }
            check(
                "schema count",
                s.schema_count as u64,
                pass.schemas.len() as u64,
            );
            check(
                "channel count",
                s.channel_count as u64,
                pass.channels.len() as u64,
            );
            check(
                "attachment count",
                s.attachment_count as u64,
                pass.attachments.len() as u64,
            );
            check(
                "metadata count",
                s.metadata_count as u64,
                pass.metadata_count as u64,
            );
            check(
                "chunk count",
                s.chunk_count as u64,
                pass.chunks.len() as u64,
            );
            if let (Some((lo, hi)), true) = (pass.times, all_read) {
                check("message start time", s.message_start_time, lo);
                check("message end time", s.message_end_time, hi);
            }
            for id in pass.channels.keys().filter(|_| all_read) {
                let stated = s.channel_message_counts.get(id).copied().unwrap_or(0);
                let found = pass.counts.get(id).copied().unwrap_or(0);
                let topic = &pass.channels[id].topic;
                check(&format!("{topic} message count"), stated, found);
            }
            for w in wrong {
                report.problem(None, "Statistics record", w);
            }
        }
    }

    // Chunk indexes against the chunks.
    if chunk_indexes.len() != pass.chunks.len() {
        report.problem(
            Some(summary_start),
            "chunk indexes",
            format!(
                "{} chunk indexes for {} chunks",
                chunk_indexes.len(),
                pass.chunks.len()
            ),
        );
    }
    for (i, (ix, c)) in chunk_indexes.iter().zip(&pass.chunks).enumerate() {
        let mut found = c.index.clone();
        found.message_index_offsets = c.indexes.clone();
        found.message_index_length = c
            .indexes
            .values()
            .max()
            .map(|&last| {
                // The index block runs to the end of its last record.
                let rec = Records::new(&file[last as usize..], last).next();
                rec.and_then(Result::ok).map_or(0, |r| r.end())
                    - found.chunk_start_offset
                    - found.chunk_length
            })
            .unwrap_or(0);
        if c.readable {
            let with_messages: BTreeSet<u16> = c.messages.keys().copied().collect();
            let indexed: BTreeSet<u16> = c.indexes.keys().copied().collect();
            if with_messages != indexed {
                report.problem(
                    Some(c.index.chunk_start_offset),
                    format!("chunk {}", i + 1),
                    "its message indexes do not cover exactly the channels it holds",
                );
            }
        }
        if *ix != found {
            report.problem(
                Some(c.index.chunk_start_offset),
                format!("chunk index {}", i + 1),
                "does not match its chunk (offset, length, times, sizes, compression or message index offsets)",
            );
        }
    }

    // Attachment and metadata indexes.
    let found: Vec<(u64, u64, String, u64)> = pass
        .attachments
        .iter()
        .map(|a| (a.0, a.1, a.2.clone(), a.3))
        .collect();
    let stated: Vec<(u64, u64, String, u64)> = attachment_indexes
        .iter()
        .map(|a| (a.offset, a.length, a.name.clone(), a.data_size))
        .collect();
    if found != stated {
        report.problem(
            Some(summary_start),
            "attachment indexes",
            "do not match the attachments",
        );
    }
    if metadata_indexes != pass.metadata_records {
        report.problem(
            Some(summary_start),
            "metadata indexes",
            "do not match the metadata records",
        );
    }

    // Summary offsets: each names a run of records of its opcode.
    for o in &offsets {
        let ok = groups
            .iter()
            .any(|g| g.0 == o.group_opcode && g.1 == o.group_start && g.2 - g.1 == o.group_length);
        if !ok {
            report.problem(
                Some(o.group_start),
                "summary offsets",
                format!(
                    "the {} group it names ({} bytes at byte {}) is not there",
                    mr::op_name(o.group_opcode),
                    o.group_length,
                    o.group_start
                ),
            );
        }
    }
}

/// Metadata, config.json, /mesh, /summary. A record or message not found
/// is a problem only where the pass read everything that could hold it:
/// `records` the data section's records to its end, `messages` every chunk
/// too (otherwise the damage already named is why it was not found).
pub(super) fn landing_checks(
    pass: &Pass,
    records: bool,
    messages: bool,
    report: &mut VerifyReport,
) {
    let Some(meta) = &pass.metadata else {
        if records {
            report.problem(
                None,
                "metadata",
                format!("no \"{METADATA_NAME}\" metadata record"),
            );
        }
        return;
    };
    match check_format_version(meta.get("format_version").map(String::as_str)) {
        Ok(v) => {
            report.format_version = Some(v);
            if let Some(m) = &pass.mesh_version {
                if m.as_u64() != Some(v as u64) {
                    report.problem(
                        None,
                        "/mesh",
                        format!("says format version {m}, the metadata {v}"),
                    );
                }
            }
        }
        Err(VersionProblem::Missing) => report.problem(None, "metadata", "no format_version"),
        Err(VersionProblem::Unknown(why)) => report.problem(None, "metadata", why),
    }
    let configs: Vec<_> = pass
        .attachments
        .iter()
        .filter(|a| a.2 == CONFIG_ATTACHMENT)
        .collect();
    match configs.as_slice() {
        [] if !records => {}
        [] => report.problem(None, CONFIG_ATTACHMENT, "no such attachment"),
        [a] => match meta.get("config_sha256") {
            Some(h) if *h == a.4 => {}
            Some(h) => report.problem(
                Some(a.0),
                CONFIG_ATTACHMENT,
                format!("its SHA-256 is {}, the metadata says {h}", a.4),
            ),
            None => report.problem(None, "metadata", "no config_sha256"),
        },
        _ => report.problem(None, CONFIG_ATTACHMENT, "attached more than once"),
    }
    if !pass.mesh_seen && messages {
        report.problem(None, "/mesh", "no /mesh message");
    }
    match pass.summary_messages.as_slice() {
        [] if report.finished && messages => report.problem(
            None,
            "/summary",
            "a finished file without a /summary message",
        ),
        [] => {}
        [s] => {
            report.run_end = serde_json::from_slice::<serde_json::Value>(s)
                .ok()
                .and_then(|v| v["end"].as_str().map(str::to_string));
        }
        _ => report.problem(None, "/summary", "more than one /summary message"),
    }
}
