//! The run archive: every archived step of a run in one MCAP file, JSON
//! messages under the JSON Schemas of `schemas/`, with the resolved
//! configuration and the build that produced it inside.
//!
//! [`ArchiveWriter`] is an [`Observer`](crate::Observer): the solver thread
//! copies each step into a recycled buffer; worker threads encode and
//! compress chunks of steps, and a writer thread puts them in the file in
//! order, so archiving runs beside the solver.

mod encode;
mod error;
mod format;
mod mcap_file;
mod mcap_read;
mod metadata;
mod read;
mod recover;
mod stream;
mod topics;
mod verify;
mod write;

pub use error::{ArchiveError, ArchivedMessage};
pub use format::{
    between_versions, check_format_version, field_added_in, field_grown_in, topic_added_in,
    VersionProblem, ADDED_FIELDS, ADDED_TOPICS, CONFIG_ATTACHMENT, FORMAT_VERSION, GROWN_FIELDS,
    METADATA_NAME, READABLE_FORMAT_VERSIONS,
};
pub use mcap_file::Compressor;
pub use mcap_read::McapDamage;
pub use metadata::{build, metadata, options_dt_ns, sha256_hex, ArchiveOptions, Build};
pub use read::{ArchiveInfo, ArchiveReader, Summary, TopicInfo};
pub use recover::{recover, Recovered, RECOVER_CHECKED};
pub use stream::ArchiveStream;
pub use topics::Topic;
pub use verify::{verify, Problem, Verdict, VerifyReport};
pub use write::ArchiveWriter;
