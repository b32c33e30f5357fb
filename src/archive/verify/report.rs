//! What `verify` found: the verdict, the counts and the problems, each
//! with its offset and place.

use crate::archive::mcap_read::McapDamage;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

/// Problems listed in full; beyond this they are counted.
pub(super) const MAX_LISTED: usize = 100;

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
    pub(super) fn problem(
        &mut self,
        at: Option<u64>,
        place: impl Into<String>,
        what: impl Into<String>,
    ) {
        self.problem_count += 1;
        if self.problems.len() < MAX_LISTED {
            self.problems.push(Problem {
                at,
                place: place.into(),
                what: what.into(),
            });
        }
    }

    pub(super) fn damage(&mut self, place: impl Into<String>, d: McapDamage) {
        self.problem(Some(d.at), place, d.what);
    }

    pub(super) fn refuse(mut self, why: impl Into<String>) -> VerifyReport {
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
