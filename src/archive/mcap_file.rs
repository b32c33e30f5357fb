//! An MCAP writer whose chunks are built and compressed anywhere (on
//! several threads at once) and then written in order.
//!
//! The `mcap` crate's writer compresses each chunk on the thread that
//! writes it (zstd's own worker threads split one chunk at a time and
//! gave no speed on two cores), so on the §7.2 run (147 MB of JSON) zstd
//! alone was the critical path. Here a [`ChunkBuilder`] holds a chunk's message records
//! and index; [`ChunkBuilder::seal`] compresses it into a [`Chunk`], which
//! [`McapFile::chunk`] writes with its message indexes. Every record's body
//! layout comes from `mcap::records` (serialised with `binrw`, as the
//! crate itself does), except the Message record, the one written per
//! message, whose five fixed fields are put in the chunk buffer directly;
//! the framing and the order of the file are written here, after
//! <https://mcap.dev/spec>.
//!
//! The file is: magic, header, schemas, channels, metadata, attachments,
//! then chunks each followed by its message indexes, data end (with the
//! CRC of everything before it), and a summary section that repeats
//! schemas and channels and holds statistics and the chunk, attachment
//! and metadata indexes, with summary offsets and a CRC-checked footer.

use binrw::BinWrite;
use mcap::records::{
    op, AttachmentHeader, AttachmentIndex, Channel, ChunkHeader, ChunkIndex, Header, MessageIndex,
    MessageIndexEntry, Metadata, MetadataIndex, SchemaHeader, Statistics, SummaryOffset,
};
use std::collections::BTreeMap;
use std::io::{self, Cursor, Write};

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Bytes of a Message record before its data: opcode, length, channel id,
/// sequence, log time, publish time.
const MESSAGE_PREFIX: usize = 1 + 8 + 2 + 4 + 8 + 8;

/// The zstd settings of every chunk. The data are mostly decimal digits:
/// LZ matches are rare and short, and nearly all the gain is the entropy
/// coding of the literals. So: a fast level (−4) with literal compression
/// forced back on (fast levels turn it off), a small hash table and
/// matches of at least 7 bytes. On the §7.2 archive this compresses at
/// 600 MB/s to a ratio of 2.81, where plain level 1 gives 400 MB/s and
/// 2.72 (`cargo bench --bench archive` prints both).
/// Literal-mode control is in zstd's "experimental" (static-linking) API;
/// the library is the one bundled with the `zstd` crate, so the bytes of
/// an archive depend only on the build.
pub struct Compressor(zstd::bulk::Compressor<'static>);

impl Compressor {
    /// A compressor with the settings above.
    pub fn new() -> io::Result<Compressor> {
        use zstd::zstd_safe::{CParameter, ParamSwitch};
        let mut c = zstd::bulk::Compressor::new(-4)?;
        c.set_parameter(CParameter::LiteralCompressionMode(ParamSwitch::Enable))?;
        c.set_parameter(CParameter::HashLog(8))?;
        c.set_parameter(CParameter::MinMatch(7))?;
        c.set_parameter(CParameter::ChecksumFlag(false))?;
        Ok(Compressor(c))
    }

    /// One zstd frame of `data`, as a chunk's records are compressed.
    pub fn compress(&mut self, data: &[u8]) -> io::Result<Vec<u8>> {
        self.0.compress(data)
    }
}

/// The uncompressed records of one chunk and their index.
#[derive(Default)]
pub struct ChunkBuilder {
    records: Vec<u8>,
    index: BTreeMap<u16, Vec<MessageIndexEntry>>,
    time: Option<(u64, u64)>,
    /// zstd's output, kept from chunk to chunk.
    compressed: Vec<u8>,
}

impl ChunkBuilder {
    pub fn new() -> ChunkBuilder {
        ChunkBuilder::default()
    }

    /// Append one Message record; `data` writes the payload into the
    /// chunk's buffer directly (no copy of the message).
    pub fn message<E>(
        &mut self,
        channel: u16,
        sequence: u32,
        time_ns: u64,
        data: impl FnOnce(&mut Vec<u8>) -> Result<(), E>,
    ) -> Result<(), E> {
        let start = self.records.len();
        self.records.reserve(MESSAGE_PREFIX);
        self.records.push(op::MESSAGE);
        self.records.extend_from_slice(&[0; 8]); // length, patched below
        self.records.extend_from_slice(&channel.to_le_bytes());
        self.records.extend_from_slice(&sequence.to_le_bytes());
        self.records.extend_from_slice(&time_ns.to_le_bytes()); // log time
        self.records.extend_from_slice(&time_ns.to_le_bytes()); // publish time
        if let Err(e) = data(&mut self.records) {
            self.records.truncate(start);
            return Err(e);
        }
        let len = (self.records.len() - start - 9) as u64;
        self.records[start + 1..start + 9].copy_from_slice(&len.to_le_bytes());
        self.index
            .entry(channel)
            .or_default()
            .push(MessageIndexEntry {
                log_time: time_ns,
                offset: start as u64,
            });
        let (lo, hi) = self.time.unwrap_or((time_ns, time_ns));
        self.time = Some((lo.min(time_ns), hi.max(time_ns)));
        Ok(())
    }

    /// Compress into a chunk record followed by its message-index records,
    /// and empty the builder for the next chunk.
    pub fn seal(&mut self, zstd: &mut Compressor) -> io::Result<Chunk> {
        let (start, end) = self.time.unwrap_or((0, 0));
        let compressed = &mut self.compressed;
        compressed.clear();
        compressed.reserve(zstd::zstd_safe::compress_bound(self.records.len()));
        zstd.0.compress_to_buffer(&self.records[..], compressed)?;

        // The chunk record: its header as `mcap::records` lays it out (it
        // ends with the compressed size), then the compressed records.
        let header = body(&ChunkHeader {
            message_start_time: start,
            message_end_time: end,
            uncompressed_size: self.records.len() as u64,
            uncompressed_crc: crc32fast::hash(&self.records),
            compression: "zstd".into(),
            compressed_size: compressed.len() as u64,
        });
        let mut bytes = Vec::with_capacity(9 + header.len() + compressed.len() + 4096);
        bytes.push(op::CHUNK);
        bytes.extend_from_slice(&((header.len() + compressed.len()) as u64).to_le_bytes());
        bytes.extend_from_slice(&header);
        bytes.extend_from_slice(compressed);
        let chunk_length = bytes.len() as u64;

        let mut index_offsets = BTreeMap::new();
        let mut counts = BTreeMap::new();
        for (channel_id, records) in std::mem::take(&mut self.index) {
            index_offsets.insert(channel_id, bytes.len() as u64);
            counts.insert(channel_id, records.len() as u64);
            let index = body(&MessageIndex {
                channel_id,
                records,
            });
            bytes.push(op::MESSAGE_INDEX);
            bytes.extend_from_slice(&(index.len() as u64).to_le_bytes());
            bytes.extend_from_slice(&index);
        }
        let chunk = Chunk {
            index: ChunkIndex {
                message_start_time: start,
                message_end_time: end,
                chunk_start_offset: 0,
                chunk_length,
                message_index_offsets: index_offsets,
                message_index_length: bytes.len() as u64 - chunk_length,
                compression: "zstd".into(),
                compressed_size: compressed.len() as u64,
                uncompressed_size: self.records.len() as u64,
            },
            counts,
            bytes,
        };
        self.records.clear();
        self.time = None;
        Ok(chunk)
    }
}

/// A compressed chunk and its message indexes, ready to be written; the
/// index's offsets are relative to the chunk's start until it is.
pub struct Chunk {
    bytes: Vec<u8>,
    index: ChunkIndex,
    counts: BTreeMap<u16, u64>,
}

/// A writer that counts and checksums what passes through it.
struct Counting<W> {
    inner: W,
    position: u64,
    crc: crc32fast::Hasher,
}

impl<W: Write> Counting<W> {
    fn put(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.inner.write_all(bytes)?;
        self.position += bytes.len() as u64;
        self.crc.update(bytes);
        Ok(())
    }

    /// Write one record: opcode, body length, body.
    fn record(&mut self, opcode: u8, body: &[u8]) -> io::Result<()> {
        let mut head = [0u8; 9];
        head[0] = opcode;
        head[1..].copy_from_slice(&(body.len() as u64).to_le_bytes());
        self.put(&head)?;
        self.put(body)
    }
}

/// An MCAP file being written: header and definitions first, then chunks
/// in order, then [`McapFile::finish`].
pub struct McapFile<W: Write> {
    out: Counting<W>,
    schemas: Vec<Vec<u8>>,
    channels: Vec<Vec<u8>>,
    chunk_indexes: Vec<ChunkIndex>,
    attachment_indexes: Vec<AttachmentIndex>,
    metadata_indexes: Vec<MetadataIndex>,
    stats: Statistics,
}

impl<W: Write> McapFile<W> {
    /// Start the file: magic and header.
    pub fn create(inner: W, profile: &str, library: &str) -> io::Result<McapFile<W>> {
        let mut out = Counting {
            inner,
            position: 0,
            crc: crc32fast::Hasher::new(),
        };
        out.put(MAGIC)?;
        out.record(
            op::HEADER,
            &body(&Header {
                profile: profile.into(),
                library: library.into(),
            }),
        )?;
        Ok(McapFile {
            out,
            schemas: Vec::new(),
            channels: Vec::new(),
            chunk_indexes: Vec::new(),
            attachment_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
            stats: Statistics::default(),
        })
    }

    /// A schema record (ids from 1).
    pub fn schema(&mut self, id: u16, name: &str, encoding: &str, data: &[u8]) -> io::Result<()> {
        let mut b = body(&SchemaHeader {
            id,
            name: name.into(),
            encoding: encoding.into(),
        });
        b.extend_from_slice(&(data.len() as u32).to_le_bytes());
        b.extend_from_slice(data);
        self.out.record(op::SCHEMA, &b)?;
        self.schemas.push(b);
        self.stats.schema_count += 1;
        Ok(())
    }

    /// A channel record without channel metadata.
    pub fn channel(
        &mut self,
        id: u16,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
    ) -> io::Result<()> {
        let b = body(&Channel {
            id,
            schema_id,
            topic: topic.into(),
            message_encoding: message_encoding.into(),
            metadata: BTreeMap::new(),
        });
        self.out.record(op::CHANNEL, &b)?;
        self.channels.push(b);
        self.stats.channel_count += 1;
        self.stats.channel_message_counts.insert(id, 0);
        Ok(())
    }

    pub fn metadata(&mut self, metadata: &Metadata) -> io::Result<()> {
        let offset = self.out.position;
        let b = body(metadata);
        self.out.record(op::METADATA, &b)?;
        self.metadata_indexes.push(MetadataIndex {
            offset,
            length: self.out.position - offset,
            name: metadata.name.clone(),
        });
        self.stats.metadata_count += 1;
        Ok(())
    }

    /// An attachment at log and create time 0, with its CRC.
    pub fn attachment(&mut self, name: &str, media_type: &str, data: &[u8]) -> io::Result<()> {
        let offset = self.out.position;
        let mut b = body(&AttachmentHeader {
            log_time: 0,
            create_time: 0,
            name: name.into(),
            media_type: media_type.into(),
        });
        b.extend_from_slice(&(data.len() as u64).to_le_bytes());
        b.extend_from_slice(data);
        let crc = crc32fast::hash(&b);
        b.extend_from_slice(&crc.to_le_bytes());
        self.out.record(op::ATTACHMENT, &b)?;
        self.attachment_indexes.push(AttachmentIndex {
            offset,
            length: self.out.position - offset,
            log_time: 0,
            create_time: 0,
            data_size: data.len() as u64,
            name: name.into(),
            media_type: media_type.into(),
        });
        self.stats.attachment_count += 1;
        Ok(())
    }

    /// Write a sealed chunk and its message indexes, and flush, so a
    /// killed process leaves every chunk written so far readable.
    pub fn chunk(&mut self, chunk: Chunk) -> io::Result<()> {
        let Chunk {
            bytes,
            mut index,
            counts,
        } = chunk;
        let at = self.out.position;
        self.out.put(&bytes)?;
        self.out.inner.flush()?;
        index.chunk_start_offset = at;
        for offset in index.message_index_offsets.values_mut() {
            *offset += at;
        }
        let s = &mut self.stats;
        if counts.is_empty() {
            // No messages: no times to take into account.
        } else if s.message_count == 0 {
            s.message_start_time = index.message_start_time;
            s.message_end_time = index.message_end_time;
        } else {
            s.message_start_time = s.message_start_time.min(index.message_start_time);
            s.message_end_time = s.message_end_time.max(index.message_end_time);
        }
        for (channel, n) in counts {
            *s.channel_message_counts.entry(channel).or_insert(0) += n;
            s.message_count += n;
        }
        s.chunk_count += 1;
        self.chunk_indexes.push(index);
        Ok(())
    }

    /// Data end, the summary section, the footer and the closing magic;
    /// returns the inner writer, flushed.
    pub fn finish(mut self) -> io::Result<W> {
        let data_crc = self.out.crc.clone().finalize();
        self.out.record(op::DATA_END, &data_crc.to_le_bytes())?;

        // The summary's CRC runs from here through the footer's offsets.
        self.out.crc = crc32fast::Hasher::new();
        let summary_start = self.out.position;
        let mut offsets = Vec::new();
        let mut group = |out: &mut Counting<W>, opcode: u8, bodies: &[Vec<u8>]| {
            if bodies.is_empty() {
                return Ok(());
            }
            let start = out.position;
            for b in bodies {
                out.record(opcode, b)?;
            }
            offsets.push(SummaryOffset {
                group_opcode: opcode,
                group_start: start,
                group_length: out.position - start,
            });
            io::Result::Ok(())
        };
        group(&mut self.out, op::SCHEMA, &self.schemas)?;
        group(&mut self.out, op::CHANNEL, &self.channels)?;
        group(&mut self.out, op::STATISTICS, &[body(&self.stats)])?;
        group(&mut self.out, op::CHUNK_INDEX, &bodies(&self.chunk_indexes))?;
        group(
            &mut self.out,
            op::ATTACHMENT_INDEX,
            &bodies(&self.attachment_indexes),
        )?;
        group(
            &mut self.out,
            op::METADATA_INDEX,
            &bodies(&self.metadata_indexes),
        )?;

        let summary_offset_start = self.out.position;
        for o in &offsets {
            self.out.record(op::SUMMARY_OFFSET, &body(o))?;
        }
        let mut footer = Vec::with_capacity(20);
        footer.extend_from_slice(&summary_start.to_le_bytes());
        footer.extend_from_slice(&summary_offset_start.to_le_bytes());
        let mut head = [0u8; 9];
        head[0] = op::FOOTER;
        head[1..].copy_from_slice(&20u64.to_le_bytes());
        self.out.put(&head)?;
        self.out.put(&footer)?;
        let summary_crc = self.out.crc.clone().finalize();
        self.out.put(&summary_crc.to_le_bytes())?;
        self.out.put(MAGIC)?;
        self.out.inner.flush()?;
        Ok(self.out.inner)
    }
}

fn bodies<T>(records: &[T]) -> Vec<Vec<u8>>
where
    T: for<'a> BinWrite<Args<'a> = ()>,
{
    records.iter().map(body).collect()
}

/// A record body as `mcap::records` lays it out (little-endian).
fn body<T>(record: &T) -> Vec<u8>
where
    T: for<'a> BinWrite<Args<'a> = ()>,
{
    let mut c = Cursor::new(Vec::new());
    record
        .write_le(&mut c)
        .expect("serialising into memory cannot fail");
    c.into_inner()
}
