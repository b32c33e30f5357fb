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

/// Both files' messages side by side in time order: at each log time
/// either file has, both files' messages at that time (`ga`, `gb`), paired
/// by topic in order (`pairs`), and those without a partner (`only_a`,
/// `only_b`, indices into `ga` and `gb`).
pub(super) struct Merge<R: Read, S: Read> {
    pub(super) a: Source<R>,
    pub(super) b: Source<S>,
    pub(super) ga: Vec<ArchivedMessage>,
    pub(super) gb: Vec<ArchivedMessage>,
    pub(super) pairs: Vec<(usize, usize)>,
    pub(super) only_a: Vec<usize>,
    pub(super) only_b: Vec<usize>,
    used: Vec<bool>,
}

impl<R: Read, S: Read> Merge<R, S> {
    pub(super) fn new(a: ArchiveStream<R>, b: ArchiveStream<S>) -> Self {
        Merge {
            a: Source::new(a),
            b: Source::new(b),
            ga: Vec::new(),
            gb: Vec::new(),
            pairs: Vec::new(),
            only_a: Vec::new(),
            only_b: Vec::new(),
            used: Vec::new(),
        }
    }

    /// The next log time either file has, with its groups and pairs; `None`
    /// at the end of both (their /summary messages are then in
    /// `a.summary` and `b.summary`).
    pub(super) fn next(&mut self, options: &DiffOptions) -> Result<Option<u64>, ArchiveError> {
        let ta = self.a.peek_time(options)?;
        let tb = self.b.peek_time(options)?;
        let t = match (ta, tb) {
            (None, None) => return Ok(None),
            (Some(x), None) => x,
            (None, Some(y)) => y,
            (Some(x), Some(y)) => x.min(y),
        };
        self.ga.clear();
        self.gb.clear();
        if ta == Some(t) {
            self.a.take_group(t, &mut self.ga, options)?;
        }
        if tb == Some(t) {
            self.b.take_group(t, &mut self.gb, options)?;
        }
        self.used.clear();
        self.used.resize(self.gb.len(), false);
        self.pairs.clear();
        self.only_a.clear();
        self.only_b.clear();
        for (i, ma) in self.ga.iter().enumerate() {
            let used = &self.used;
            let partner = self
                .gb
                .iter()
                .enumerate()
                .position(|(j, mb)| !used[j] && mb.topic == ma.topic);
            match partner {
                Some(j) => {
                    self.used[j] = true;
                    self.pairs.push((i, j));
                }
                None => self.only_a.push(i),
            }
        }
        self.only_b
            .extend((0..self.gb.len()).filter(|&j| !self.used[j]));
        Ok(Some(t))
    }
}
