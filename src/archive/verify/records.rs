//! The first pass of `verify`: each record of the data section, with no
//! length trusted, and every message against its schema.

use super::pass::{ChannelDef, Pass, SeenChunk};
use super::report::VerifyReport;
use crate::archive::format::METADATA_NAME;
use crate::archive::mcap_read::{self as mr, RawRecord, Records};
use crate::archive::metadata::sha256_hex;
use mcap::records::{op, ChunkIndex, MessageIndexEntry};
use std::collections::BTreeMap;

/// One record of the data section.
pub(super) fn data_record(r: &RawRecord<'_>, pass: &mut Pass, report: &mut VerifyReport) {
    let place = |what: &str| format!("{what} record");
    match r.opcode {
        op::SCHEMA | op::CHANNEL => definition(r, None, pass, report),
        op::METADATA => match mr::metadata(r) {
            Ok(m) => {
                pass.metadata_count += 1;
                pass.metadata_records
                    .push((r.offset, r.end() - r.offset, m.name.clone()));
                if m.name == METADATA_NAME {
                    if pass.metadata.is_some() {
                        report.problem(
                            Some(r.offset),
                            place("Metadata"),
                            "a second landing-fsi metadata record",
                        );
                    }
                    pass.dt_ns = m.metadata.get("dt_ns").and_then(|v| v.parse().ok());
                    pass.metadata = Some(m.metadata);
                }
            }
            Err(d) => report.damage(place("Metadata"), d),
        },
        op::ATTACHMENT => match mr::attachment(r) {
            Ok(a) => {
                if a.crc != 0 && a.crc != a.computed_crc {
                    report.problem(
                        Some(r.offset),
                        format!("attachment {:?}", a.name),
                        format!(
                            "fails its CRC (stored {:08x}, computed {:08x})",
                            a.crc, a.computed_crc
                        ),
                    );
                }
                pass.attachments.push((
                    r.offset,
                    r.end() - r.offset,
                    a.name.clone(),
                    a.data.len() as u64,
                    sha256_hex(a.data),
                ));
            }
            Err(d) => report.damage(place("Attachment"), d),
        },
        op::CHUNK => chunk(r, pass, report),
        op::MESSAGE_INDEX => match mr::message_index(r) {
            Ok((channel, entries)) => match pass.chunks.last_mut() {
                Some(c) if c.index.chunk_start_offset + c.index.chunk_length <= r.offset => {
                    c.indexes.insert(channel, r.offset);
                    if c.readable {
                        let found = c.messages.get(&channel).map(Vec::as_slice).unwrap_or(&[]);
                        if found != entries.as_slice() {
                            report.problem(
                                Some(r.offset),
                                format!("message index of channel {channel}"),
                                format!(
                                    "does not match the chunk at byte {}: {} entries, the chunk has {} messages on the channel (or they differ in time or offset)",
                                    c.index.chunk_start_offset,
                                    entries.len(),
                                    found.len()
                                ),
                            );
                        }
                    }
                }
                _ => report.problem(
                    Some(r.offset),
                    "MessageIndex record",
                    "a message index with no chunk before it",
                ),
            },
            Err(d) => report.damage(place("MessageIndex"), d),
        },
        op::MESSAGE => match mr::message(r) {
            Ok(m) => message(&m, r.offset, "outside chunks", pass, report),
            Err(d) => report.damage(place("Message"), d),
        },
        op::HEADER => report.problem(Some(r.offset), place("Header"), "a second header"),
        op::CHUNK_INDEX
        | op::ATTACHMENT_INDEX
        | op::STATISTICS
        | op::METADATA_INDEX
        | op::SUMMARY_OFFSET => report.problem(
            Some(r.offset),
            place(mr::op_name(r.opcode)),
            "a summary record in the data section",
        ),
        // Records of later MCAP versions: skipped, as the spec says.
        _ => {}
    }
}

/// A Schema or Channel record, in the data section or (with `chunk`) in
/// a chunk's records.
pub(super) fn definition(
    r: &RawRecord<'_>,
    chunk: Option<u64>,
    pass: &mut Pass,
    report: &mut VerifyReport,
) {
    let at = chunk.unwrap_or(r.offset);
    if r.opcode == op::SCHEMA {
        match mr::schema(r) {
            Ok(s) => {
                let validator = if s.encoding == "jsonschema" {
                    serde_json::from_slice::<serde_json::Value>(s.data)
                        .map_err(|e| e.to_string())
                        .and_then(|v| jsonschema::validator_for(&v).map_err(|e| e.to_string()))
                } else {
                    Err(format!("encoding {:?}, not jsonschema", s.encoding))
                };
                if let Err(e) = &validator {
                    report.problem(
                        Some(at),
                        format!("schema {:?}", s.name),
                        format!("unusable: {e}"),
                    );
                }
                let def = (s.name, s.encoding, s.data.to_vec());
                if let Some(old) = pass.schemas.get(&s.id) {
                    if *old != def {
                        report.problem(
                            Some(at),
                            format!("schema {}", s.id),
                            "defined twice, differently",
                        );
                    }
                }
                pass.schemas.insert(s.id, def);
                pass.validators.insert(s.id, validator);
            }
            Err(d) => report.damage("Schema record", d),
        }
    } else {
        match mr::channel(r) {
            Ok(c) => {
                if !pass.schemas.contains_key(&c.schema_id) {
                    report.problem(
                        Some(at),
                        format!("channel {:?}", c.topic),
                        format!("its schema {} is not defined before it", c.schema_id),
                    );
                }
                if c.message_encoding != "json" {
                    report.problem(
                        Some(at),
                        format!("channel {:?}", c.topic),
                        format!("message encoding {:?}, not json", c.message_encoding),
                    );
                }
                pass.channels.insert(
                    c.id,
                    ChannelDef {
                        topic: c.topic,
                        schema_id: c.schema_id,
                    },
                );
            }
            Err(d) => report.damage("Channel record", d),
        }
    }
}

/// A Chunk record: decompress, check, and check each record inside.
pub(super) fn chunk(r: &RawRecord<'_>, pass: &mut Pass, report: &mut VerifyReport) {
    let place = format!("chunk {}", pass.chunks.len() + 1);
    let c = match mr::chunk(r) {
        Ok(c) => c,
        Err(d) => {
            report.damage(place, d);
            return;
        }
    };
    let mut seen = SeenChunk {
        index: ChunkIndex {
            message_start_time: c.message_start_time,
            message_end_time: c.message_end_time,
            chunk_start_offset: r.offset,
            chunk_length: r.end() - r.offset,
            message_index_offsets: BTreeMap::new(),
            message_index_length: 0,
            compression: c.compression.clone(),
            compressed_size: c.records.len() as u64,
            uncompressed_size: c.uncompressed_size,
        },
        messages: BTreeMap::new(),
        indexes: BTreeMap::new(),
        readable: false,
    };
    let mut records = Vec::new();
    match mr::decompress(&c, &mut records) {
        Ok(()) => seen.readable = true,
        Err(d) => report.damage(place.clone(), d),
    }
    if seen.readable {
        let mut times: Option<(u64, u64)> = None;
        for inner in Records::new(&records, 0) {
            let inner = match inner {
                Ok(x) => x,
                Err(d) => {
                    report.problem(
                        Some(r.offset),
                        place.clone(),
                        format!("its records: {} (at byte {} of them)", d.what, d.at),
                    );
                    seen.readable = false;
                    break;
                }
            };
            match inner.opcode {
                op::SCHEMA | op::CHANNEL => definition(&inner, Some(r.offset), pass, report),
                op::MESSAGE => match mr::message(&inner) {
                    Ok(m) => {
                        seen.messages
                            .entry(m.channel_id)
                            .or_default()
                            .push(MessageIndexEntry {
                                log_time: m.log_time,
                                offset: inner.offset,
                            });
                        let (lo, hi) = times.unwrap_or((m.log_time, m.log_time));
                        times = Some((lo.min(m.log_time), hi.max(m.log_time)));
                        message(&m, r.offset, &place, pass, report);
                    }
                    Err(d) => report.problem(Some(r.offset), place.clone(), d.what),
                },
                other => report.problem(
                    Some(r.offset),
                    place.clone(),
                    format!("holds a {} record", mr::op_name(other)),
                ),
            }
        }
        if seen.readable {
            if let Some((lo, hi)) = times {
                if (lo, hi) != (c.message_start_time, c.message_end_time) {
                    report.problem(
                        Some(r.offset),
                        place,
                        format!(
                            "header says messages from {} to {} ns, they run from {lo} to {hi} ns",
                            c.message_start_time, c.message_end_time
                        ),
                    );
                }
            }
        }
    }
    pass.chunks.push(seen);
}

/// One message: its channel, its time, its JSON against its schema.
pub(super) fn message(
    m: &mr::Message<'_>,
    at: u64,
    place: &str,
    pass: &mut Pass,
    report: &mut VerifyReport,
) {
    let Some(ch) = pass.channels.get(&m.channel_id) else {
        report.problem(
            Some(at),
            place,
            format!(
                "a message on channel {}, which no Channel record defines",
                m.channel_id
            ),
        );
        return;
    };
    let topic = ch.topic.clone();
    let when = format!("{topic} message at log time {} ns ({place})", m.log_time);
    *pass.counts.entry(m.channel_id).or_insert(0) += 1;
    let (lo, hi) = pass.times.unwrap_or((m.log_time, m.log_time));
    pass.times = Some((lo.min(m.log_time), hi.max(m.log_time)));
    if let Some((last, _)) = pass.last_time {
        if m.log_time < last {
            report.problem(
                Some(at),
                when.clone(),
                format!("log time goes back (after {last} ns)"),
            );
        }
    }
    pass.last_time = Some((m.log_time, at));
    let value: serde_json::Value = match serde_json::from_slice(m.data) {
        Ok(v) => v,
        Err(e) => {
            report.problem(Some(at), when, format!("not JSON: {e}"));
            return;
        }
    };
    match pass.validators.get(&ch.schema_id) {
        Some(Ok(v)) => {
            if let Err(e) = v.validate(&value) {
                let n = pass.invalid.entry(m.channel_id).or_insert(0);
                *n += 1;
                let path = e.instance_path.to_string();
                report.problem(
                    Some(at),
                    when.clone(),
                    format!(
                        "not valid against its schema: {}{e}",
                        if path.is_empty() {
                            String::new()
                        } else {
                            format!("{path}: ")
                        }
                    ),
                );
            }
        }
        Some(Err(_)) => {} // reported with the schema
        None => report.problem(
            Some(at),
            when.clone(),
            format!("no schema {}", ch.schema_id),
        ),
    }
    if let (Some(step), Some(dt)) = (value.get("step").and_then(|s| s.as_u64()), pass.dt_ns) {
        if step.checked_mul(dt) != Some(m.log_time) {
            report.problem(
                Some(at),
                when.clone(),
                format!(
                    "log time is not step {step} × Δt = {} ns",
                    step.saturating_mul(dt)
                ),
            );
        }
    }
    match topic.as_str() {
        "/mesh" => {
            pass.mesh_seen = true;
            pass.mesh_version = value.get("format_version").cloned();
        }
        "/summary" => pass.summary_messages.push(m.data.to_vec()),
        _ => {
            pass.steps.insert(m.log_time);
        }
    }
}
