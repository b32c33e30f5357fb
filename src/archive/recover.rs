//! What a truncated archive still holds: a run killed before it could
//! finish the file leaves its head (metadata, the configuration) and its
//! complete chunks readable, but no summary section to index them.
//! [`recover`] reads both in one linear pass, so `info` can say how far
//! the run got and `reproduce` can run its configuration again.

use super::error::ArchiveError;
use super::format::CONFIG_ATTACHMENT;
use super::format::METADATA_NAME;
use super::mcap_read::{self, Records, MAGIC};
use super::read::TopicInfo;
use super::stream::ArchiveStream;
use mcap::records::op;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What `info` of a truncated archive rests on (its `checked` line).
pub const RECOVER_CHECKED: &str =
    "the head and the complete chunks (their sizes and CRCs) only, the file being cut; `landing-fsi verify` checks every record and message";

/// The readable part of a truncated archive.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Recovered {
    /// The file.
    pub path: PathBuf,
    /// Its size (bytes).
    pub bytes: u64,
    /// The metadata record, if the cut came after it.
    pub metadata: Option<BTreeMap<String, String>>,
    /// The attached resolved configuration, if the cut came after it.
    #[serde(skip)]
    pub config_json: Option<Vec<u8>>,
    /// Messages and time range per topic, over the complete chunks.
    pub topics: Vec<TopicInfo>,
    /// Messages in the complete chunks.
    pub messages: u64,
    /// Last log time of a message (ns).
    pub last_time_ns: Option<u64>,
    /// Why reading stopped before the end (the damage at the cut).
    pub stopped: Option<String>,
}

/// Read what `path` holds up to its cut: metadata, configuration and the
/// messages of its complete chunks. For a file that is not an MCAP file at
/// all, the error [`super::ArchiveReader::open`] gives.
pub fn recover(path: &Path) -> Result<Recovered, ArchiveError> {
    let p = path.to_path_buf();
    let buf = std::fs::read(path).map_err(|e| ArchiveError::Unreadable(p.clone(), e))?;
    if !buf.starts_with(MAGIC) {
        return Err(ArchiveError::NotMcap(p));
    }
    let mut out = Recovered {
        path: p.clone(),
        bytes: buf.len() as u64,
        metadata: None,
        config_json: None,
        topics: Vec::new(),
        messages: 0,
        last_time_ns: None,
        stopped: None,
    };
    // The head, read with every length bounded by what holds it (the stock
    // reader sizes a string from its length field: a damaged one asked for
    // gigabytes).
    for r in Records::new(&buf[MAGIC.len()..], MAGIC.len() as u64) {
        let Ok(r) = r else { break };
        match r.opcode {
            op::METADATA => match mcap_read::metadata(&r) {
                Ok(m) if m.name == METADATA_NAME => out.metadata = Some(m.metadata),
                Ok(_) => {}
                Err(_) => break,
            },
            op::ATTACHMENT => match mcap_read::attachment(&r) {
                Ok(a) if a.name == CONFIG_ATTACHMENT => {
                    if a.crc != 0 && a.crc != a.computed_crc {
                        break;
                    }
                    out.config_json = Some(a.data.to_vec())
                }
                Ok(_) => {}
                Err(_) => break,
            },
            // The head comes first; the rest is chunks.
            op::CHUNK if out.metadata.is_some() && out.config_json.is_some() => break,
            op::DATA_END | op::FOOTER => break,
            _ => {}
        }
    }
    // The messages through the same streaming reader every other tool
    // uses, so `info` and [`super::ArchiveReader::open`]'s refusal count
    // the same messages: those of the chunks whole and intact before the cut.
    // In order of first appearance, which is the order of the channels.
    let mut per_topic: Vec<TopicInfo> = Vec::new();
    for m in ArchiveStream::new(buf.as_slice(), path) {
        match m {
            Ok(m) => {
                let t = m.log_time as f64 / 1e9;
                match per_topic.iter_mut().find(|e| e.topic == m.topic) {
                    Some(e) => {
                        e.messages += 1;
                        e.first_time = e.first_time.min(t);
                        e.last_time = e.last_time.max(t);
                    }
                    None => per_topic.push(TopicInfo {
                        topic: m.topic,
                        messages: 1,
                        first_time: t,
                        last_time: t,
                    }),
                }
                out.messages += 1;
                out.last_time_ns = Some(out.last_time_ns.unwrap_or(0).max(m.log_time));
            }
            Err(e) => {
                out.stopped = Some(e.to_string());
                break;
            }
        }
    }
    out.topics = per_topic;
    Ok(out)
}
