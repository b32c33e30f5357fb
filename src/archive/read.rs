//! Reading an archive: what it is, what it holds, and a clear refusal of
//! anything that is not a whole landing-fsi archive.

use super::error::{ArchiveError, ArchivedMessage};
use super::format::CONFIG_ATTACHMENT;
use super::format::METADATA_NAME;
use super::mcap_read::{self as mr, McapDamage, Records, SummaryProblem};
use super::stream::ArchiveStream;
use mcap::records::op;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Message count and time range of one topic.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TopicInfo {
    /// MCAP topic, e.g. `/pressure`.
    pub topic: String,
    /// Messages on it.
    pub messages: u64,
    /// First log time (s).
    pub first_time: f64,
    /// Last log time (s).
    pub last_time: f64,
}

/// What `landing-fsi info` reports.
#[derive(Debug, Clone, Serialize)]
pub struct ArchiveInfo {
    /// The file.
    pub path: PathBuf,
    /// File size (bytes).
    pub bytes: u64,
    /// The metadata record (build, scheme, sizes, config hash).
    pub metadata: BTreeMap<String, String>,
    /// Whether the attached configuration hashes to `config_sha256`.
    pub config_hash_matches: bool,
    /// The resolved configuration.
    pub config: serde_json::Value,
    /// Per topic.
    pub topics: Vec<TopicInfo>,
    /// The /summary message (how the run ended), if present.
    pub summary: Option<serde_json::Value>,
    /// Chunks in the file.
    pub chunks: u64,
    /// What this description rests on: the summary section (its CRC
    /// checked) and the records it points to, not the chunks' messages.
    pub checked: &'static str,
}

/// What [`ArchiveReader::info`] checks, in words.
pub const INFO_CHECKED: &str =
    "summary section only (its CRC, the metadata, config.json and the chunks holding /summary); `landing-fsi verify` checks every chunk and message";

/// The summary section of an archive: schemas, channels, statistics and
/// the chunk, attachment and metadata indexes, as the file states them
/// (offsets are checked when used, not here).
pub type Summary = mr::SummarySection;

/// An open archive (memory-mapped; nothing is read until asked).
///
/// Opening reads only the footer and the summary section (whose CRC is
/// checked) and the metadata record; what it reports from them rests on
/// the summary: `landing-fsi verify` checks the rest of the file.
pub struct ArchiveReader {
    path: PathBuf,
    map: memmap2::Mmap,
    summary: Summary,
    metadata: BTreeMap<String, String>,
}

impl ArchiveReader {
    /// Open `path`, refusing a missing, non-MCAP, truncated, foreign or
    /// incompatible file.
    pub fn open(path: &Path) -> Result<ArchiveReader, ArchiveError> {
        let p = path.to_path_buf();
        let file = std::fs::File::open(path).map_err(|e| ArchiveError::Unreadable(p.clone(), e))?;
        // SAFETY: the archive is only read; a file truncated underneath
        // us would be a concurrent writer's bug, as for any reader.
        let map = unsafe { memmap2::Mmap::map(&file) }
            .map_err(|e| ArchiveError::Unreadable(p.clone(), e))?;
        if map.len() < mr::MAGIC.len() || &map[..mr::MAGIC.len()] != mr::MAGIC {
            return Err(ArchiveError::NotMcap(p));
        }
        let summary = match mr::read_summary(&map) {
            Ok(s) => s,
            Err(SummaryProblem::NoFooter) => {
                return Err(ArchiveError::Truncated {
                    path: p,
                    messages: count_streamable(&map, path),
                })
            }
            Err(SummaryProblem::Damaged(d)) => return Err(ArchiveError::Corrupt(p, d.to_string())),
        };
        if summary.footer.summary_start == 0 {
            return Err(ArchiveError::Foreign(p, "no summary section".into()));
        }
        let index = summary
            .metadata_indexes
            .iter()
            .find(|m| m.name == METADATA_NAME)
            .ok_or_else(|| {
                ArchiveError::Foreign(p.clone(), format!("no \"{METADATA_NAME}\" metadata record"))
            })?;
        let metadata = mr::record_at(&map, index.offset, index.length)
            .and_then(|r| expect_op(&r, op::METADATA).and_then(|()| mr::metadata(&r)))
            .map_err(|d| ArchiveError::Corrupt(p.clone(), d.to_string()))?
            .metadata;
        super::format::check_format_version(metadata.get("format_version").map(String::as_str))
            .map_err(|e| match e {
                super::format::VersionProblem::Missing => {
                    ArchiveError::Foreign(p.clone(), "no format_version in its metadata".into())
                }
                super::format::VersionProblem::Unknown(why) => {
                    ArchiveError::Incompatible(p.clone(), why)
                }
            })?;
        Ok(ArchiveReader {
            path: p,
            map,
            summary,
            metadata,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The raw bytes of the file.
    pub fn bytes(&self) -> &[u8] {
        &self.map
    }

    /// The MCAP summary section.
    pub fn summary(&self) -> &Summary {
        &self.summary
    }

    /// The metadata record.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        &self.metadata
    }

    /// The archive's format version (checked readable at open).
    pub fn format_version(&self) -> u32 {
        self.metadata
            .get("format_version")
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(0)
    }

    /// The attached resolved configuration, as written (its CRC checked).
    pub fn config_json(&self) -> Result<Vec<u8>, ArchiveError> {
        let index = self
            .summary
            .attachment_indexes
            .iter()
            .find(|a| a.name == CONFIG_ATTACHMENT)
            .ok_or_else(|| {
                ArchiveError::Foreign(
                    self.path.clone(),
                    format!("no {CONFIG_ATTACHMENT} attachment"),
                )
            })?;
        let r =
            mr::record_at(&self.map, index.offset, index.length).map_err(|d| self.corrupt(d))?;
        expect_op(&r, op::ATTACHMENT).map_err(|d| self.corrupt(d))?;
        let a = mr::attachment(&r).map_err(|d| self.corrupt(d))?;
        if a.crc != 0 && a.crc != a.computed_crc {
            return Err(self.corrupt(McapDamage::new(
                r.offset,
                format!("the {CONFIG_ATTACHMENT} attachment fails its CRC"),
            )));
        }
        Ok(a.data.to_vec())
    }

    fn corrupt(&self, d: McapDamage) -> ArchiveError {
        ArchiveError::Corrupt(self.path.clone(), d.to_string())
    }

    /// Topic name of a channel id.
    fn topic_of(&self, id: u16) -> Option<&str> {
        self.summary.channels.get(&id).map(|c| c.topic.as_str())
    }

    /// Everything `info` reports.
    pub fn info(&self) -> Result<ArchiveInfo, ArchiveError> {
        let config = self.config_json()?;
        let matches = self.metadata.get("config_sha256").map(String::as_str)
            == Some(&super::metadata::sha256_hex(&config));
        let config: serde_json::Value = serde_json::from_slice(&config)
            .map_err(|e| ArchiveError::Corrupt(self.path.clone(), format!("config.json: {e}")))?;
        let stats = self.summary.stats.clone().unwrap_or_default();
        let mut ids: Vec<u16> = self.summary.channels.keys().copied().collect();
        ids.sort_unstable();
        let mut topics = Vec::new();
        for id in ids {
            let count = stats.channel_message_counts.get(&id).copied().unwrap_or(0);
            let (first, last) = self.time_range(id)?;
            topics.push(TopicInfo {
                topic: self.topic_of(id).unwrap_or("?").to_string(),
                messages: count,
                // Divided, not multiplied by 1e-9: the nearest double to
                // the decimal time (2.525, not 2.5250000000000004).
                first_time: first as f64 / 1e9,
                last_time: last as f64 / 1e9,
            });
        }
        Ok(ArchiveInfo {
            path: self.path.clone(),
            bytes: self.map.len() as u64,
            metadata: self.metadata.clone(),
            config_hash_matches: matches,
            config,
            topics,
            summary: self.run_summary()?,
            chunks: self.summary.chunk_indexes.len() as u64,
            checked: INFO_CHECKED,
        })
    }

    /// The message-index entries of channel `id` in the chunk `c` indexes.
    fn index_entries(
        &self,
        c: &mcap::records::ChunkIndex,
        id: u16,
    ) -> Result<Vec<mcap::records::MessageIndexEntry>, ArchiveError> {
        let Some(&at) = c.message_index_offsets.get(&id) else {
            return Ok(Vec::new());
        };
        // Message indexes lie between the chunk's end and the end of its
        // index block.
        let end = c
            .chunk_start_offset
            .saturating_add(c.chunk_length)
            .saturating_add(c.message_index_length)
            .min(self.map.len() as u64);
        if at >= end {
            return Err(self.corrupt(McapDamage::new(
                at,
                "a chunk index points to a message index outside its chunk's index block",
            )));
        }
        let r = Records::new(&self.map[at as usize..end as usize], at)
            .next()
            .expect("a non-empty slice has a first record")
            .map_err(|d| self.corrupt(d))?;
        expect_op(&r, op::MESSAGE_INDEX).map_err(|d| self.corrupt(d))?;
        let (channel, entries) = mr::message_index(&r).map_err(|d| self.corrupt(d))?;
        if channel != id {
            return Err(self.corrupt(McapDamage::new(
                at,
                format!("the message index for channel {id} is channel {channel}'s"),
            )));
        }
        Ok(entries)
    }

    /// Exact first and last log time (ns) of a channel, from the message
    /// indexes of the first and last chunks that hold it.
    fn time_range(&self, id: u16) -> Result<(u64, u64), ArchiveError> {
        let chunks: Vec<_> = self
            .summary
            .chunk_indexes
            .iter()
            .filter(|c| c.message_index_offsets.contains_key(&id))
            .collect();
        let (Some(first), Some(last)) = (chunks.first(), chunks.last()) else {
            return Ok((0, 0));
        };
        let a = self
            .index_entries(first, id)?
            .iter()
            .map(|m| m.log_time)
            .min();
        let b = self
            .index_entries(last, id)?
            .iter()
            .map(|m| m.log_time)
            .max();
        Ok((a.unwrap_or(0), b.unwrap_or(0)))
    }

    /// The decompressed records of the chunk `c` indexes.
    fn chunk_records(&self, c: &mcap::records::ChunkIndex) -> Result<Vec<u8>, ArchiveError> {
        let r = mr::record_at(&self.map, c.chunk_start_offset, c.chunk_length)
            .map_err(|d| self.corrupt(d))?;
        expect_op(&r, op::CHUNK).map_err(|d| self.corrupt(d))?;
        let chunk = mr::chunk(&r).map_err(|d| self.corrupt(d))?;
        let mut out = Vec::new();
        mr::decompress(&chunk, &mut out).map_err(|d| self.corrupt(d))?;
        Ok(out)
    }

    /// The /summary message, read from the last chunk that holds it.
    pub fn run_summary(&self) -> Result<Option<serde_json::Value>, ArchiveError> {
        let Some((&id, _)) = self
            .summary
            .channels
            .iter()
            .find(|(_, c)| c.topic == "/summary")
        else {
            return Ok(None);
        };
        let Some(chunk) = self
            .summary
            .chunk_indexes
            .iter()
            .rev()
            .find(|c| c.message_index_offsets.contains_key(&id))
        else {
            return Ok(None);
        };
        let records = self.chunk_records(chunk)?;
        for r in Records::new(&records, 0) {
            let r = r.map_err(|d| self.corrupt(d))?;
            if r.opcode != op::MESSAGE {
                continue;
            }
            let m = mr::message(&r).map_err(|d| self.corrupt(d))?;
            if m.channel_id == id {
                return serde_json::from_slice(m.data).map(Some).map_err(|e| {
                    ArchiveError::Corrupt(self.path.clone(), format!("/summary: {e}"))
                });
            }
        }
        Ok(None)
    }

    /// Every message in file (= time) order, chunk CRCs checked.
    /// Streams chunk by chunk; memory stays bounded by one chunk.
    pub fn messages(&self) -> Box<dyn Iterator<Item = Result<ArchivedMessage, ArchiveError>> + '_> {
        // Opened through its summary: the file is finished.
        Box::new(ArchiveStream::new(&self.map[..], &self.path).finished(true))
    }
}

fn expect_op(r: &mr::RawRecord<'_>, opcode: u8) -> Result<(), McapDamage> {
    if r.opcode == opcode {
        Ok(())
    } else {
        Err(McapDamage::new(
            r.offset,
            format!(
                "an index points to a {} record where a {} record should be",
                mr::op_name(r.opcode),
                mr::op_name(opcode)
            ),
        ))
    }
}

/// Messages a streaming reader recovers from a file cut short.
fn count_streamable(map: &[u8], path: &Path) -> usize {
    ArchiveStream::new(map, path)
        .take_while(Result::is_ok)
        .count()
}
