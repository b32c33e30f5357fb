//! One archive's messages in time order, streamed chunk by chunk.

use crate::archive::{ArchiveError, ArchiveStream, ArchivedMessage};
use crate::tools::diff::options::DiffOptions;
use std::io::Read;

/// Seconds of a log time.
pub(super) fn secs(ns: u64) -> f64 {
    ns as f64 / 1e9
}

/// One file's messages in time order: the selected topics only, /summary
/// set aside, one message of look-ahead.
pub(super) struct Source<R: Read> {
    pub(super) stream: ArchiveStream<R>,
    pub(super) peeked: Option<ArchivedMessage>,
    pub(super) last: u64,
    pub(super) summary: Option<ArchivedMessage>,
    /// The /mesh message, whether or not /mesh is compared: positions.
    pub(super) mesh: Option<Vec<u8>>,
}

impl<R: Read> Source<R> {
    pub(super) fn new(stream: ArchiveStream<R>) -> Self {
        Source {
            stream,
            peeked: None,
            last: 0,
            summary: None,
            mesh: None,
        }
    }

    /// Log time of the next message, reading on as needed.
    pub(super) fn peek_time(&mut self, options: &DiffOptions) -> Result<Option<u64>, ArchiveError> {
        while self.peeked.is_none() {
            let Some(m) = self.stream.next() else {
                return Ok(None);
            };
            let m = m?;
            if m.log_time < self.last {
                return Err(ArchiveError::Corrupt(
                    self.stream.path().to_path_buf(),
                    format!(
                        "{} at t = {} s after a message at t = {} s: messages out of time order",
                        m.topic,
                        secs(m.log_time),
                        secs(self.last)
                    ),
                ));
            }
            self.last = m.log_time;
            if m.topic == "/mesh" && self.mesh.is_none() {
                self.mesh = Some(m.data.clone());
            }
            if !options.wants(&m.topic) {
                continue;
            }
            if m.topic == "/summary" {
                self.summary = Some(m);
                continue;
            }
            self.peeked = Some(m);
        }
        Ok(self.peeked.as_ref().map(|m| m.log_time))
    }

    /// Move every message at log time `t` into `out`.
    pub(super) fn take_group(
        &mut self,
        t: u64,
        out: &mut Vec<ArchivedMessage>,
        options: &DiffOptions,
    ) -> Result<(), ArchiveError> {
        while self.peek_time(options)? == Some(t) {
            out.extend(self.peeked.take());
        }
        Ok(())
    }
}
