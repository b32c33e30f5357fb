//! Streaming an archive's messages from any [`std::io::Read`] source, in
//! file (= time) order, one chunk at a time.
//!
//! [`ArchiveReader`](super::ArchiveReader) memory-maps the file, and every
//! page a pass over its messages touches counts in the process's resident
//! memory until the map is dropped. [`ArchiveStream`] pulls the records
//! through a reader instead: what it holds at any moment is one record's
//! bytes (a chunk, compressed) and that chunk's decompressed records,
//! whatever the length of the file. No length in the file is trusted (see
//! [`mcap_read`](super::mcap_read)): buffers grow with the bytes that
//! really arrive.
//!
//! It does not check that the file is a finished landing-fsi archive (it
//! reads whatever whole chunks a killed run left); open the file with
//! [`ArchiveReader::open`](super::ArchiveReader::open) first for that, which
//! reads only the summary section.

use super::error::ArchiveError;
use super::error::ArchivedMessage;
use super::mcap_read::{self as mr, McapDamage, RawRecord, Records, MAGIC, RECORD_HEAD};
use mcap::records::op;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

/// Read-buffer size of [`ArchiveStream::open`].
const READ_BUFFER: usize = 1 << 16;

/// The messages of an archive, streamed in file order (see the module
/// documentation). Chunk sizes and CRCs are checked. The iterator ends
/// after the first error.
pub struct ArchiveStream<R: Read> {
    path: PathBuf,
    source: R,
    /// File offset of the next record.
    position: u64,
    started: bool,
    /// Channel id → topic.
    topics: BTreeMap<u16, String>,
    /// The record being read (a chunk, compressed).
    body: Vec<u8>,
    /// The current chunk's records and where the next one starts.
    chunk: Vec<u8>,
    chunk_pos: usize,
    /// File offset of the current chunk's compressed records.
    chunk_at: u64,
    /// A message outside any chunk, read and not yet yielded.
    pending: Option<ArchivedMessage>,
    messages: usize,
    done: bool,
    /// The source ends with a footer and the magic: a record running past
    /// its end is damage, not a cut.
    finished: bool,
}

/// Whether the last bytes of a file are a Footer record and the magic.
pub(crate) fn ends_with_footer(tail: &[u8]) -> bool {
    const FOOTER: usize = RECORD_HEAD + 20;
    let n = tail.len();
    n >= FOOTER + MAGIC.len()
        && &tail[n - MAGIC.len()..] == MAGIC
        && tail[n - MAGIC.len() - FOOTER] == op::FOOTER
        && tail[n - MAGIC.len() - FOOTER + 1..n - MAGIC.len() - FOOTER + RECORD_HEAD]
            == 20u64.to_le_bytes()
}

impl ArchiveStream<BufReader<File>> {
    /// Stream the file at `path`.
    pub fn open(path: &Path) -> Result<Self, ArchiveError> {
        use std::io::{Seek, SeekFrom};
        let unreadable = |e| ArchiveError::Unreadable(path.to_path_buf(), e);
        let mut file = File::open(path).map_err(unreadable)?;
        let size = file.metadata().map_err(unreadable)?.len();
        let tail_len = (RECORD_HEAD + 20 + MAGIC.len()) as u64;
        let mut tail = Vec::new();
        if size >= tail_len {
            file.seek(SeekFrom::Start(size - tail_len))
                .map_err(unreadable)?;
            (&mut file)
                .take(tail_len)
                .read_to_end(&mut tail)
                .map_err(unreadable)?;
            file.seek(SeekFrom::Start(0)).map_err(unreadable)?;
        }
        Ok(
            ArchiveStream::new(BufReader::with_capacity(READ_BUFFER, file), path)
                .finished(ends_with_footer(&tail)),
        )
    }
}

impl<R: Read> ArchiveStream<R> {
    /// Stream `source`; `path` names it in errors.
    pub fn new(source: R, path: &Path) -> Self {
        ArchiveStream {
            path: path.to_path_buf(),
            source,
            position: 0,
            started: false,
            topics: BTreeMap::new(),
            body: Vec::new(),
            chunk: Vec::new(),
            chunk_pos: 0,
            chunk_at: 0,
            pending: None,
            messages: 0,
            done: false,
            finished: false,
        }
    }

    /// Say whether the source ends with its footer (a finished file): then
    /// a record that runs past the end is reported as damage, not as the
    /// cut of a killed run.
    pub fn finished(mut self, finished: bool) -> Self {
        self.finished = finished;
        self
    }

    /// The file (or the name given to the source).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Messages yielded so far.
    pub fn messages_read(&self) -> usize {
        self.messages
    }

    fn corrupt(&self, d: McapDamage) -> ArchiveError {
        ArchiveError::Corrupt(self.path.clone(), d.to_string())
    }

    /// The source ended inside the record at `at` (or before a record):
    /// the cut of a killed run, or damage in a finished file.
    fn truncated(&self, at: u64, what: String) -> ArchiveError {
        if self.finished {
            return self.corrupt(McapDamage::new(
                at,
                format!("{what}, though the file ends with its footer: damaged, not cut"),
            ));
        }
        ArchiveError::Truncated {
            path: self.path.clone(),
            messages: self.messages,
        }
    }

    fn io(&self, e: std::io::Error) -> ArchiveError {
        ArchiveError::Unreadable(self.path.clone(), e)
    }

    /// Fill `buf` exactly; false when the source ends first.
    fn read_exact_or_end(&mut self, buf: &mut [u8]) -> Result<bool, ArchiveError> {
        let mut got = 0;
        while got < buf.len() {
            match self.source.read(&mut buf[got..]) {
                Ok(0) => return Ok(false),
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.io(e)),
            }
        }
        self.position += buf.len() as u64;
        Ok(true)
    }

    /// The next message of the current chunk, if any is left.
    fn next_in_chunk(&mut self) -> Result<Option<ArchivedMessage>, ArchiveError> {
        while self.chunk_pos < self.chunk.len() {
            let mut records = Records::new(&self.chunk[self.chunk_pos..], self.chunk_pos as u64);
            let taken = match records.next() {
                Some(Ok(r)) => {
                    self.chunk_pos = r.end() as usize;
                    take(&mut self.topics, &r)
                }
                Some(Err(d)) => Err(d),
                None => break,
            };
            match taken {
                Ok(Some(m)) => return Ok(Some(m)),
                Ok(None) => {}
                Err(d) => {
                    self.chunk.clear();
                    return Err(self.in_chunk(d));
                }
            }
        }
        Ok(None)
    }

    fn in_chunk(&self, d: McapDamage) -> ArchiveError {
        self.corrupt(McapDamage::new(
            self.chunk_at,
            format!(
                "in the chunk at byte {}, at byte {} of its records: {}",
                self.chunk_at, d.at, d.what
            ),
        ))
    }

    fn advance(&mut self) -> Result<Option<ArchivedMessage>, ArchiveError> {
        if !self.started {
            self.started = true;
            let mut magic = [0u8; 8];
            if !self.read_exact_or_end(&mut magic)? || magic != MAGIC {
                return Err(ArchiveError::NotMcap(self.path.clone()));
            }
        }
        loop {
            if let Some(m) = self.next_in_chunk()? {
                return Ok(Some(m));
            }
            let at = self.position;
            let mut head = [0u8; RECORD_HEAD];
            if !self.read_exact_or_end(&mut head)? {
                // A finished file ends with its footer; anything else was cut.
                return Err(self.truncated(at, "the records run to the end of the file".into()));
            }
            let opcode = head[0];
            let len = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
            let mut body = std::mem::take(&mut self.body);
            let got = mr::read_body(&mut self.source, len, &mut body).map_err(|e| self.io(e))?;
            self.position += got;
            if got < len {
                self.body = body;
                return Err(self.truncated(
                    at,
                    format!(
                        "{} record claims {len} bytes, only {got} remain",
                        mr::op_name(opcode)
                    ),
                ));
            }
            let r = RawRecord {
                offset: at,
                opcode,
                body: &body,
            };
            let result = match opcode {
                op::CHUNK => mr::chunk(&r).and_then(|c| {
                    self.chunk_at = c.records_at;
                    self.chunk_pos = 0;
                    mr::decompress(&c, &mut self.chunk)
                }),
                // Data end: what follows is the summary, no messages.
                op::DATA_END | op::FOOTER => {
                    self.body = body;
                    return Ok(None);
                }
                _ => take(&mut self.topics, &r).map(|m| {
                    if let Some(m) = m {
                        self.chunk.clear();
                        self.chunk_pos = 0;
                        // A message outside chunks: yield it next.
                        self.pending = Some(m);
                    }
                }),
            };
            self.body = body;
            if let Err(d) = result {
                self.chunk.clear();
                return Err(self.corrupt(d));
            }
            if let Some(m) = self.pending.take() {
                return Ok(Some(m));
            }
        }
    }
}

impl<R: Read> Iterator for ArchiveStream<R> {
    type Item = Result<ArchivedMessage, ArchiveError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.advance() {
            Ok(Some(m)) => {
                self.messages += 1;
                Some(Ok(m))
            }
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

/// Schemas, channels and messages (in a chunk or not).
fn take(
    topics: &mut BTreeMap<u16, String>,
    r: &RawRecord<'_>,
) -> Result<Option<ArchivedMessage>, McapDamage> {
    match r.opcode {
        op::CHANNEL => {
            let c = mr::channel(r)?;
            topics.insert(c.id, c.topic);
        }
        op::MESSAGE => {
            let m = mr::message(r)?;
            let topic = topics.get(&m.channel_id).ok_or_else(|| {
                McapDamage::new(
                    r.offset,
                    format!(
                        "message on channel {}, which no Channel record defines",
                        m.channel_id
                    ),
                )
            })?;
            return Ok(Some(ArchivedMessage {
                topic: topic.clone(),
                log_time: m.log_time,
                data: m.data.to_vec(),
            }));
        }
        _ => {}
    }
    Ok(None)
}
