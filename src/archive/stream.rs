//! Streaming an archive's messages from any [`std::io::Read`] source, in
//! file (= time) order, one chunk at a time.
//!
//! [`ArchiveReader`](super::ArchiveReader) memory-maps the file, and every
//! page a pass over its messages touches counts in the process's resident
//! memory until the map is dropped. [`ArchiveStream`] pulls bytes through
//! mcap's sans-io reader instead: what it holds at any moment is the read
//! buffer, the current chunk's compressed bytes and its decompressed
//! records, whatever the length of the file.
//!
//! It does not check that the file is a finished landing-fsi archive (it
//! reads whatever whole chunks a killed run left); open the file with
//! [`ArchiveReader::open`](super::ArchiveReader::open) first for that, which
//! reads only the summary section.

use super::{ArchiveError, ArchivedMessage};
use mcap::sans_io::LinearReaderOptions;
use mcap::McapError;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

/// Read-buffer size of [`ArchiveStream::open`].
const READ_BUFFER: usize = 1 << 16;

/// The messages of an archive, streamed in file order (see the module
/// documentation). Chunk CRCs are checked. The iterator ends after the
/// first error.
pub struct ArchiveStream<R: Read> {
    path: PathBuf,
    inner: mcap::io::MessageReader<R>,
    messages: usize,
    done: bool,
}

impl ArchiveStream<BufReader<File>> {
    /// Stream the file at `path`.
    pub fn open(path: &Path) -> Result<Self, ArchiveError> {
        let file = File::open(path).map_err(|e| ArchiveError::Unreadable(path.to_path_buf(), e))?;
        Ok(ArchiveStream::new(
            BufReader::with_capacity(READ_BUFFER, file),
            path,
        ))
    }
}

impl<R: Read> ArchiveStream<R> {
    /// Stream `source`; `path` names it in errors.
    pub fn new(source: R, path: &Path) -> Self {
        let options = LinearReaderOptions::default().with_validate_chunk_crcs(true);
        ArchiveStream {
            path: path.to_path_buf(),
            inner: mcap::io::MessageReader::new_with_options(source, options),
            messages: 0,
            done: false,
        }
    }

    /// The file (or the name given to the source).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Messages yielded so far.
    pub fn messages_read(&self) -> usize {
        self.messages
    }

    fn error(&self, e: McapError) -> ArchiveError {
        match e {
            McapError::BadMagic => ArchiveError::NotMcap(self.path.clone()),
            McapError::UnexpectedEof => ArchiveError::Truncated {
                path: self.path.clone(),
                messages: self.messages,
            },
            McapError::Io(e) => ArchiveError::Unreadable(self.path.clone(), e),
            e => ArchiveError::Corrupt(self.path.clone(), e.to_string()),
        }
    }
}

impl<R: Read> Iterator for ArchiveStream<R> {
    type Item = Result<ArchivedMessage, ArchiveError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.inner.next() {
            Some(Ok(m)) => {
                self.messages += 1;
                Some(Ok(ArchivedMessage {
                    topic: m.channel.topic.clone(),
                    log_time: m.log_time,
                    data: m.data.into_owned(),
                }))
            }
            Some(Err(e)) => {
                self.done = true;
                Some(Err(self.error(e)))
            }
            None => {
                self.done = true;
                None
            }
        }
    }
}
