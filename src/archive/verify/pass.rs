//! What the pass over the data section collects, for the checks of the
//! summary against it.

use mcap::records::{ChunkIndex, MessageIndexEntry};
use std::collections::{BTreeMap, BTreeSet};

/// A channel as the data section defines it.
pub(super) struct ChannelDef {
    pub(super) topic: String,
    pub(super) schema_id: u16,
}

/// A chunk as the pass found it, for the checks against its index.
pub(super) struct SeenChunk {
    pub(super) index: ChunkIndex,
    /// Per channel, (log time, offset in the records) of its messages.
    pub(super) messages: BTreeMap<u16, Vec<MessageIndexEntry>>,
    /// Message indexes met after it, per channel.
    pub(super) indexes: BTreeMap<u16, u64>,
    /// Whether its records could be read.
    pub(super) readable: bool,
}

/// Everything the pass over the data section collects.
#[derive(Default)]
pub(super) struct Pass {
    pub(super) schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    pub(super) validators: BTreeMap<u16, Result<jsonschema::Validator, String>>,
    pub(super) channels: BTreeMap<u16, ChannelDef>,
    pub(super) metadata: Option<BTreeMap<String, String>>,
    pub(super) metadata_count: u32,
    /// (offset, length, name, data size, sha256) of each attachment.
    pub(super) attachments: Vec<(u64, u64, String, u64, String)>,
    /// (offset, length, name) of each metadata record.
    pub(super) metadata_records: Vec<(u64, u64, String)>,
    pub(super) chunks: Vec<SeenChunk>,
    pub(super) counts: BTreeMap<u16, u64>,
    pub(super) times: Option<(u64, u64)>,
    pub(super) last_time: Option<(u64, u64)>,
    pub(super) steps: BTreeSet<u64>,
    pub(super) summary_messages: Vec<Vec<u8>>,
    pub(super) mesh_seen: bool,
    /// The `format_version` the /mesh message states.
    pub(super) mesh_version: Option<serde_json::Value>,
    pub(super) dt_ns: Option<u64>,
    /// Schema failures reported per channel (the rest are counted).
    pub(super) invalid: BTreeMap<u16, u64>,
}
