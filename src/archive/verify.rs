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

use super::mcap_read::{self as mr, McapDamage, RawRecord, Records, MAGIC};
use super::{check_format_version, sha256_hex, VersionProblem, CONFIG_ATTACHMENT, METADATA_NAME};
use mcap::records::{op, AttachmentIndex, ChunkIndex, MessageIndexEntry, Statistics};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

/// Problems listed in full; beyond this they are counted.
const MAX_LISTED: usize = 100;

/// The MCAP profile landing-fsi writes in its Header record.
pub const PROFILE: &str = "landing-fsi";

/// One thing wrong with the file.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Problem {
    /// Byte offset in the file the problem is at (or the record it is in).
    pub at: Option<u64>,
    /// Where, in words: the record, chunk or message.
    pub place: String,
    /// What is wrong.
    pub what: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Some(at) => write!(f, "{} (byte {at}): {}", self.place, self.what),
            None => write!(f, "{}: {}", self.place, self.what),
        }
    }
}

/// The outcome, and the exit code it maps to.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every check passed (exit 0).
    Whole,
    /// The file is a landing-fsi archive with problems (exit 1).
    Problems,
    /// Not a landing-fsi archive at all, or not readable (exit 2).
    NotAnArchive,
}

impl Verdict {
    /// 0, 1 or 2.
    pub fn exit_code(self) -> u8 {
        match self {
            Verdict::Whole => 0,
            Verdict::Problems => 1,
            Verdict::NotAnArchive => 2,
        }
    }
}

/// What `verify` found.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyReport {
    pub path: PathBuf,
    pub bytes: u64,
    pub verdict: Verdict,
    /// Why the file is not a landing-fsi archive, when it is not.
    pub not_an_archive: Option<String>,
    /// The metadata's format version, when readable.
    pub format_version: Option<u32>,
    /// The file ends with its summary section, footer and magic.
    pub finished: bool,
    /// Chunks in the data section.
    pub chunks: u64,
    /// Of those, the chunks whose records could be read and checked.
    pub chunks_readable: u64,
    /// Messages read (valid or not), per topic.
    pub messages: BTreeMap<String, u64>,
    /// Distinct archived steps whose messages are readable.
    pub steps_readable: u64,
    /// How the run ended, from `/summary` (`completed`, `interrupted`,
    /// `diverged`), when present.
    pub run_end: Option<String>,
    /// Problems found (at most [`MAX_LISTED`]; see `problem_count`).
    pub problems: Vec<Problem>,
    /// All problems found.
    pub problem_count: usize,
}

impl VerifyReport {
    fn problem(&mut self, at: Option<u64>, place: impl Into<String>, what: impl Into<String>) {
        self.problem_count += 1;
        if self.problems.len() < MAX_LISTED {
            self.problems.push(Problem {
                at,
                place: place.into(),
                what: what.into(),
            });
        }
    }

    fn damage(&mut self, place: impl Into<String>, d: McapDamage) {
        self.problem(Some(d.at), place, d.what);
    }

    fn refuse(mut self, why: impl Into<String>) -> VerifyReport {
        self.verdict = Verdict::NotAnArchive;
        self.not_an_archive = Some(why.into());
        self
    }
}

impl fmt::Display for VerifyReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.path.display();
        if let Some(why) = &self.not_an_archive {
            return writeln!(f, "{p}: {why}");
        }
        let total: u64 = self.messages.values().sum();
        let version = self
            .format_version
            .map_or("?".to_string(), |v| v.to_string());
        let chunks = if self.chunks_readable == self.chunks {
            format!("{} chunks", self.chunks)
        } else {
            format!(
                "{} of {} chunks readable",
                self.chunks_readable, self.chunks
            )
        };
        writeln!(
            f,
            "{p}: {} bytes, format version {version}, {chunks}, {total} messages, {} steps readable",
            self.bytes, self.steps_readable
        )?;
        match (&self.run_end, self.finished) {
            (Some(end), true) => writeln!(f, "run       {end} (per its /summary)")?,
            (_, false) => writeln!(
                f,
                "run       cut off: the file ends without its summary and footer (a killed run?); {} steps readable",
                self.steps_readable
            )?,
            (None, true) => {}
        }
        if self.problem_count == 0 {
            writeln!(
                f,
                "whole: framing, chunk sizes and CRCs, data and summary CRCs, indexes, statistics, schemas, log times, metadata and config.json all check"
            )
        } else {
            writeln!(f, "{} problem(s):", self.problem_count)?;
            for x in &self.problems {
                writeln!(f, "  {x}")?;
            }
            if self.problem_count > self.problems.len() {
                writeln!(
                    f,
                    "  … and {} more",
                    self.problem_count - self.problems.len()
                )?;
            }
            Ok(())
        }
    }
}

/// A channel as the data section defines it.
struct ChannelDef {
    topic: String,
    schema_id: u16,
}

/// A chunk as the pass found it, for the checks against its index.
struct SeenChunk {
    index: ChunkIndex,
    /// Per channel, (log time, offset in the records) of its messages.
    messages: BTreeMap<u16, Vec<MessageIndexEntry>>,
    /// Message indexes met after it, per channel.
    indexes: BTreeMap<u16, u64>,
    /// Whether its records could be read.
    readable: bool,
}

/// Everything the pass over the data section collects.
#[derive(Default)]
struct Pass {
    schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    validators: BTreeMap<u16, Result<jsonschema::Validator, String>>,
    channels: BTreeMap<u16, ChannelDef>,
    metadata: Option<BTreeMap<String, String>>,
    metadata_count: u32,
    /// (offset, length, name, data size, sha256) of each attachment.
    attachments: Vec<(u64, u64, String, u64, String)>,
    /// (offset, length, name) of each metadata record.
    metadata_records: Vec<(u64, u64, String)>,
    chunks: Vec<SeenChunk>,
    counts: BTreeMap<u16, u64>,
    times: Option<(u64, u64)>,
    last_time: Option<(u64, u64)>,
    steps: BTreeSet<u64>,
    summary_messages: Vec<Vec<u8>>,
    mesh_seen: bool,
    /// The `format_version` the /mesh message states.
    mesh_version: Option<serde_json::Value>,
    dt_ns: Option<u64>,
    /// Schema failures reported per channel (the rest are counted).
    invalid: BTreeMap<u16, u64>,
}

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

/// One record of the data section.
fn data_record(r: &RawRecord<'_>, pass: &mut Pass, report: &mut VerifyReport) {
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
fn definition(r: &RawRecord<'_>, chunk: Option<u64>, pass: &mut Pass, report: &mut VerifyReport) {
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
fn chunk(r: &RawRecord<'_>, pass: &mut Pass, report: &mut VerifyReport) {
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
fn message(m: &mr::Message<'_>, at: u64, place: &str, pass: &mut Pass, report: &mut VerifyReport) {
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

/// The summary section against the pass, then the footer and the magic.
fn check_summary(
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
fn landing_checks(pass: &Pass, records: bool, messages: bool, report: &mut VerifyReport) {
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
