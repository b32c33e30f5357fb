//! What a reader hands out: a message of an archive, or why a file cannot
//! be read as one.

use std::fmt;
use std::path::PathBuf;

/// Why a file cannot be used as an archive. Every variant names the file.
#[derive(Debug)]
pub enum ArchiveError {
    /// The file cannot be opened or read.
    Unreadable(PathBuf, std::io::Error),
    /// It does not start with the MCAP magic.
    NotMcap(PathBuf),
    /// It is an MCAP file without its summary and footer: a run killed
    /// before it could finish the file. `messages` can still be streamed.
    Truncated {
        /// The file.
        path: PathBuf,
        /// Messages readable in the complete chunks before the cut.
        messages: usize,
    },
    /// An MCAP file, but not written by landing-fsi.
    Foreign(PathBuf, String),
    /// A landing-fsi archive of another format version.
    Incompatible(PathBuf, String),
    /// A damaged MCAP file.
    Corrupt(PathBuf, String),
}

impl fmt::Display for ArchiveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArchiveError::Unreadable(p, e) => write!(f, "{}: cannot read: {e}", p.display()),
            ArchiveError::NotMcap(p) => write!(f, "{}: not an MCAP file (no MCAP magic at its start)", p.display()),
            ArchiveError::Truncated { path, messages } => write!(
                f,
                "{}: truncated MCAP file (no summary or footer: the writer did not finish); {messages} messages in its complete chunks are readable",
                path.display()
            ),
            ArchiveError::Foreign(p, why) => write!(f, "{}: not a landing-fsi archive ({why})", p.display()),
            ArchiveError::Incompatible(p, why) => write!(f, "{}: incompatible landing-fsi archive ({why})", p.display()),
            ArchiveError::Corrupt(p, why) => write!(f, "{}: damaged MCAP file ({why})", p.display()),
        }
    }
}

impl std::error::Error for ArchiveError {}

/// One message of an archive.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchivedMessage {
    /// MCAP topic, e.g. `/gear`.
    pub topic: String,
    /// Log time (ns): step × Δt.
    pub log_time: u64,
    /// The JSON message.
    pub data: Vec<u8>,
}
