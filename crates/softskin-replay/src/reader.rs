//! The MCAP reader: a stream of records in file order that survives damage.
//!
//! [`LogReader`] reads any [`Read`] source one record at a time (memory
//! scales with the largest chunk, not the file), links messages to their
//! channels and schemas, and turns damage into events where it can:
//!
//! - a chunk whose CRC or compressed data is bad is skipped whole
//!   ([`Event::BadChunk`], with its time range) and reading goes on with the
//!   next record, since the chunk's length field framed it;
//! - a message on a channel never defined is an [`Event::BadRecord`];
//! - every record's lengths are checked against what remains of it before
//!   mcap parses it ([`crate::record_bounds`]: mcap reserves a string's
//!   claimed length first, so a 4 GiB claim in a 75-byte file would abort
//!   the process): a record that fails is an [`Event::BadRecord`], a chunk
//!   holding one an [`Event::BadChunk`], and reading goes on;
//! - a record with an opcode the MCAP spec reserves but does not define
//!   (0x00, 0x10-0x7F) is an [`Event::BadRecord`] (a damaged opcode: its
//!   content is lost, and said so); private records (0x80-0xFF) are
//!   skipped, as the spec allows; inside a chunk, anything but a Schema,
//!   Channel or Message record is an [`Event::BadRecord`];
//! - anything that breaks the framing (a truncated file, a bad length, a
//!   missing footer) ends the stream with one [`ReadError`] after every
//!   record before it.

use crate::record_bounds::{check_record, record_name};
use mcap::records::{op, Record};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::io::{Read, Seek, SeekFrom};
use std::sync::Arc;

/// Largest record (chunk or attachment) the reader accepts (bytes): a
/// corrupt length field must not make it allocate gigabytes.
pub const RECORD_LENGTH_LIMIT: usize = 256 << 20;

/// Most bytes the reader hands mcap's record reader at a time: its buffer
/// then grows with the bytes really read, not with a record's claimed
/// length.
const READ_PIECE: usize = 1 << 20;

/// A schema as read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SchemaInfo {
    /// Schema name, e.g. `softskin.SensorLengths`.
    pub name: String,
    /// Schema encoding, e.g. `jsonschema`.
    pub encoding: String,
    /// Schema text.
    pub data: Vec<u8>,
}

/// A channel as read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Channel id in the input.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Message encoding, e.g. `json`.
    pub message_encoding: String,
    /// Channel metadata.
    pub metadata: BTreeMap<String, String>,
    /// Its schema (`None`: schemaless).
    pub schema: Option<Arc<SchemaInfo>>,
}

impl ChannelInfo {
    /// The schema's name, or "" for none.
    pub fn schema_name(&self) -> &str {
        self.schema.as_ref().map(|s| s.name.as_str()).unwrap_or("")
    }
}

/// One message, owning its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawMessage {
    /// Its channel.
    pub channel: Arc<ChannelInfo>,
    /// Sequence number (writer's).
    pub sequence: u32,
    /// Log time (ns).
    pub log_time: u64,
    /// Publish time (ns).
    pub publish_time: u64,
    /// The payload.
    pub data: Vec<u8>,
}

/// What the reader meets, in file order.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// The header record.
    Header {
        /// Profile.
        profile: String,
        /// Writing library.
        library: String,
    },
    /// A message.
    Message(RawMessage),
    /// An attachment.
    Attachment {
        /// Name.
        name: String,
        /// Media type.
        media_type: String,
        /// Log time (ns).
        log_time: u64,
        /// Bytes.
        data: Vec<u8>,
    },
    /// A metadata record.
    Metadata {
        /// Name.
        name: String,
        /// Entries.
        entries: BTreeMap<String, String>,
    },
    /// A chunk that could not be decoded was skipped.
    BadChunk {
        /// Its first message's log time (ns), from its header.
        start_time: u64,
        /// Its last message's log time (ns).
        end_time: u64,
        /// Byte offset of the chunk record in the file.
        offset: u64,
        /// The messages it held, from the Message Index records that follow
        /// it in the data section (MCAP spec, "Message Index"); `None` when
        /// the writer wrote none.
        messages: Option<u64>,
        /// Why.
        error: String,
    },
    /// A record that could not be used (e.g. a message on an unknown channel).
    BadRecord {
        /// Log time (ns), when known.
        log_time: Option<u64>,
        /// Why.
        error: String,
    },
}

/// Lets a held bad chunk out (before the events of the next record).
fn release_bad_chunk(held: &mut Option<Event>, pending: &mut VecDeque<Event>) {
    if let Some(e) = held.take() {
        pending.push_back(e);
    }
}

/// Counts a Message Index record's entries (16 bytes each: log time,
/// offset) towards the held bad chunk. The body was checked
/// (`check_record`): u16 channel id, u32 byte length, entries.
fn count_index(held: &mut Option<Event>, body: &[u8]) {
    let Some(Event::BadChunk { messages, .. }) = held.as_mut() else {
        return;
    };
    let n = body
        .get(2..6)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(|b| u64::from(u32::from_le_bytes(b)) / 16)
        .unwrap_or(0);
    *messages = Some(messages.unwrap_or(0) + n);
}

/// What a skipped chunk took with it, for a report: "chunk at byte 1234
/// (12 messages, log time 0.5 .. 0.9 s) skipped: why". One wording for the
/// replay, `info` and `read_log`.
pub fn bad_chunk_text(
    offset: u64,
    start_time: u64,
    end_time: u64,
    messages: Option<u64>,
    error: &str,
) -> String {
    let held = match messages {
        Some(n) => format!("{n} messages, "),
        None => String::new(),
    };
    format!(
        "chunk at byte {offset} ({held}log time {} .. {} s) skipped: {error}",
        crate::summary::fmt_time(start_time),
        crate::summary::fmt_time(end_time)
    )
}

/// The file cannot be read past `offset`.
#[derive(Debug, thiserror::Error)]
#[error("unreadable after byte {offset}: {source}")]
pub struct ReadError {
    /// Bytes consumed before the error.
    pub offset: u64,
    /// The cause.
    pub source: mcap::McapError,
}

/// A damage-tolerant, streaming record reader (see the module docs).
pub struct LogReader<R> {
    source: R,
    reader: LinearReader,
    pending: VecDeque<Event>,
    schemas: HashMap<u16, Arc<SchemaInfo>>,
    channels: HashMap<u16, Arc<ChannelInfo>>,
    done: bool,
    offset: u64,
    record_offset: u64,
    /// A bad chunk held back until the Message Index records after it have
    /// told how many messages it took with it.
    held: Option<Event>,
    /// The error that ended the stream, returned after the held events.
    end: Option<ReadError>,
}

impl<R: Read> LogReader<R> {
    /// A reader of `source`, which must start with the MCAP magic.
    pub fn new(source: R) -> Self {
        let options = LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_record_length_limit(RECORD_LENGTH_LIMIT);
        Self {
            source,
            reader: LinearReader::new_with_options(options),
            pending: VecDeque::new(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            done: false,
            offset: 0,
            record_offset: 0,
            held: None,
            end: None,
        }
    }

    /// Bytes consumed so far.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    fn add_schema(&mut self, header: mcap::records::SchemaHeader, data: &[u8]) {
        self.schemas.insert(
            header.id,
            Arc::new(SchemaInfo {
                name: header.name,
                encoding: header.encoding,
                data: data.to_vec(),
            }),
        );
    }

    fn add_channel(&mut self, c: mcap::records::Channel) -> Option<Event> {
        let schema = if c.schema_id == 0 {
            None
        } else {
            match self.schemas.get(&c.schema_id) {
                Some(s) => Some(s.clone()),
                None => {
                    return Some(Event::BadRecord {
                        log_time: None,
                        error: format!(
                        "channel {} ({}) refers to unknown schema {}: its messages are unusable",
                        c.id, c.topic, c.schema_id
                    ),
                    })
                }
            }
        };
        self.channels.insert(
            c.id,
            Arc::new(ChannelInfo {
                id: c.id,
                topic: c.topic,
                message_encoding: c.message_encoding,
                metadata: c.metadata,
                schema,
            }),
        );
        None
    }

    fn message(&self, header: mcap::records::MessageHeader, data: &[u8]) -> Event {
        match self.channels.get(&header.channel_id) {
            Some(ch) => Event::Message(RawMessage {
                channel: ch.clone(),
                sequence: header.sequence,
                log_time: header.log_time,
                publish_time: header.publish_time,
                data: data.to_vec(),
            }),
            None => Event::BadRecord {
                log_time: Some(header.log_time),
                error: format!(
                    "message on unknown channel {} (no channel record before it)",
                    header.channel_id
                ),
            },
        }
    }

    /// Holds a bad chunk back: the Message Index records a writer puts right
    /// after a chunk (MCAP spec, "Data section") say how many messages it
    /// held, and the event carries that count.
    fn hold_bad_chunk(&mut self, e: Event) {
        release_bad_chunk(&mut self.held, &mut self.pending);
        self.held = Some(e);
    }

    /// Handles one top-level record; events go to `pending`.
    fn record(&mut self, record: Record<'_>) {
        match record {
            Record::Header(h) => self.pending.push_back(Event::Header {
                profile: h.profile,
                library: h.library,
            }),
            Record::Schema { header, data } => self.add_schema(header, &data),
            Record::Channel(c) => {
                if let Some(e) = self.add_channel(c) {
                    self.pending.push_back(e);
                }
            }
            Record::Message { header, data } => {
                let e = self.message(header, &data);
                self.pending.push_back(e);
            }
            Record::Chunk { header, data } => self.chunk(header, &data),
            Record::Attachment { header, data, .. } => self.pending.push_back(Event::Attachment {
                name: header.name,
                media_type: header.media_type,
                log_time: header.log_time,
                data: data.into_owned(),
            }),
            Record::Metadata(m) => self.pending.push_back(Event::Metadata {
                name: m.name,
                entries: m.metadata,
            }),
            _ => {}
        }
    }

    /// Decodes a chunk whole (its CRC is checked at its end) before letting
    /// any of its records out: a bad chunk is skipped entire.
    fn chunk(&mut self, header: mcap::records::ChunkHeader, data: &[u8]) {
        let (start_time, end_time) = (header.message_start_time, header.message_end_time);
        let plain = match chunk_records(&header, data) {
            Ok(p) => p,
            Err(error) => {
                self.hold_bad_chunk(Event::BadChunk {
                    start_time,
                    end_time,
                    offset: self.record_offset,
                    messages: None,
                    error,
                });
                return;
            }
        };
        // decompressed and checked: mcap parses it as an uncompressed chunk
        let header = mcap::records::ChunkHeader {
            uncompressed_size: plain.len() as u64,
            uncompressed_crc: 0,
            compression: String::new(),
            compressed_size: plain.len() as u64,
            ..header
        };
        let records: Result<Vec<Record<'_>>, mcap::McapError> =
            match mcap::read::ChunkReader::new(header, &plain) {
                Ok(r) => r.collect(),
                Err(e) => Err(e),
            };
        match records {
            Ok(records) => {
                for r in records {
                    match r {
                        Record::Schema { header, data } => self.add_schema(header, &data),
                        Record::Channel(c) => {
                            if let Some(e) = self.add_channel(c) {
                                self.pending.push_back(e);
                            }
                        }
                        Record::Message { header, data } => {
                            let e = self.message(header, &data);
                            self.pending.push_back(e);
                        }
                        // MCAP spec, "Chunk": its records are Schema,
                        // Channel and Message records; anything else is
                        // damage (e.g. a message whose opcode byte changed)
                        other => self.pending.push_back(Event::BadRecord {
                            log_time: None,
                            error: misplaced_in_chunk(&other, self.record_offset),
                        }),
                    }
                }
            }
            Err(e) => self.hold_bad_chunk(Event::BadChunk {
                start_time,
                end_time,
                offset: self.record_offset,
                messages: None,
                error: error_text(&e),
            }),
        }
    }
}

/// Says what a record that is not a Schema, Channel or Message record (the
/// only ones the MCAP spec allows in a chunk) is doing in the chunk at file
/// offset `chunk`.
fn misplaced_in_chunk(r: &Record<'_>, chunk: u64) -> String {
    match r {
        Record::Unknown { opcode, data } => format!(
            "record with unknown opcode {opcode:#04x} ({} bytes) in the chunk at byte {chunk}: skipped, its content is lost",
            data.len()
        ),
        r => format!(
            "{} record in the chunk at byte {chunk}: a chunk holds only Schema, Channel and Message records (MCAP spec); skipped",
            record_name(r.opcode()).unwrap_or("unknown")
        ),
    }
}

/// Largest uncompressed chunk the reader accepts (bytes), the same as any
/// record ([`RECORD_LENGTH_LIMIT`]): writers use hundreds of KB to a few MB
/// (mcap's default is 768 KiB, Foxglove's 4 MiB); a larger claim is a
/// damaged header.
pub const MAX_CHUNK_BYTES: u64 = RECORD_LENGTH_LIMIT as u64;

/// Bytes a decompressed chunk's buffer starts with: it then grows as the
/// data really arrives, so a header that lies about the size costs nothing.
const CHUNK_START_BYTES: usize = 64 << 10;

/// Reads all of `source` into a buffer that grows with what arrives (each
/// step fallibly: no abort where memory is capped), to at most `size`
/// bytes: more than that is an error.
fn read_at_most(mut source: impl Read, size: u64, hint: usize) -> Result<Vec<u8>, String> {
    let limit = usize::try_from(size)
        .map_err(|_| format!("chunk of {size} bytes uncompressed does not fit in memory"))?;
    let grow = |out: &mut Vec<u8>, by: usize| {
        out.try_reserve_exact(by)
            .map_err(|_| format!("chunk of {size} bytes uncompressed does not fit in memory"))
    };
    let mut out = Vec::new();
    grow(&mut out, hint.max(4096).min(limit))?;
    loop {
        let len = out.len();
        if len >= limit {
            // full: anything more is more than the header declared
            let mut probe = [0u8; 1];
            return match read_retrying(&mut source, &mut probe) {
                Ok(0) => Ok(out),
                Ok(_) => Err(format!(
                    "chunk declares {size} bytes uncompressed, holds more"
                )),
                Err(e) => Err(e.to_string()),
            };
        }
        if len == out.capacity() {
            // double, up to the declared size
            grow(&mut out, len.max(CHUNK_START_BYTES).min(limit - len))?;
        }
        let end = out.capacity().min(limit);
        out.resize(end, 0); // within the capacity: no reallocation
        let n = match out.get_mut(len..) {
            Some(buf) => read_retrying(&mut source, buf).map_err(|e| e.to_string())?,
            None => 0,
        };
        out.truncate(len + n);
        if n == 0 {
            return Ok(out);
        }
    }
}

/// `source.read(buf)`, again after an interruption.
fn read_retrying(source: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    loop {
        match source.read(buf) {
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            r => return r,
        }
    }
}

/// A chunk's records, decompressed (at most its declared uncompressed size)
/// and checked: its CRC when the writer stored one, and that every record's
/// length fits in what is left, and every length inside each record too
/// ([`check_record`]), so that mcap's record parser never meets a length it
/// would try to reserve memory for. `Err` names what is wrong.
pub fn chunk_records(header: &mcap::records::ChunkHeader, data: &[u8]) -> Result<Vec<u8>, String> {
    let size = header.uncompressed_size;
    if size > MAX_CHUNK_BYTES {
        return Err(format!(
            "chunk declares {size} bytes uncompressed (more than {MAX_CHUNK_BYTES}): damaged header"
        ));
    }
    // the buffer grows with the data that really decompresses (a damaged or
    // hostile size must give a bad chunk, not a reservation of the claim),
    // starting from a few times the compressed size
    let hint = data.len().saturating_mul(4);
    let plain = match header.compression.as_str() {
        "" => {
            if data.len() as u64 != size {
                return Err(format!(
                    "chunk declares {size} bytes uncompressed, holds {}",
                    data.len()
                ));
            }
            read_at_most(data, size, data.len())?
        }
        "zstd" => zstd::stream::read::Decoder::with_buffer(data)
            .map_err(|e| e.to_string())
            .and_then(|d| read_at_most(d, size, hint))
            .map_err(|e| format!("zstd chunk does not decompress: {e}"))?,
        "lz4" => lz4::Decoder::new(data)
            .map_err(|e| e.to_string())
            .and_then(|d| read_at_most(d, size, hint))
            .map_err(|e| format!("lz4 chunk does not decompress: {e}"))?,
        other => return Err(format!("unsupported chunk compression {other:?}")),
    };
    if plain.len() as u64 != size {
        return Err(format!(
            "chunk declares {size} bytes uncompressed, holds {}",
            plain.len()
        ));
    }
    if header.uncompressed_crc != 0 {
        let crc = crc32fast::hash(&plain);
        if crc != header.uncompressed_crc {
            return Err(format!(
                "chunk CRC mismatch (stored {:08x}, computed {crc:08x})",
                header.uncompressed_crc
            ));
        }
    }
    // MCAP spec, "Chunk" and "Records": opcode (1 byte), length (u64 LE),
    // body; every body's own lengths are checked too (crate::record_bounds)
    let mut at = 0usize;
    while at < plain.len() {
        let (opcode, len) = match (
            plain.get(at),
            plain
                .get(at + 1..at + 9)
                .and_then(|b| <[u8; 8]>::try_from(b).ok()),
        ) {
            (Some(&op), Some(len)) => (op, u64::from_le_bytes(len)),
            _ => return Err(format!("record header cut at byte {at} of the chunk")),
        };
        let body = usize::try_from(len)
            .ok()
            .and_then(|n| n.checked_add(at + 9))
            .and_then(|end| Some((end, plain.get(at + 9..end)?)));
        match body {
            Some((end, body)) => {
                check_record(opcode, body)
                    .map_err(|e| format!("record at byte {at} of the chunk: {e}"))?;
                at = end;
            }
            None => {
                return Err(format!(
                    "record at byte {at} of the chunk claims {len} bytes, past its end"
                ))
            }
        }
    }
    Ok(plain)
}

impl<R: Read> Iterator for LogReader<R> {
    type Item = Result<Event, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(e) = self.pending.pop_front() {
                return Some(Ok(e));
            }
            if self.done {
                if let Some(e) = self.held.take() {
                    return Some(Ok(e));
                }
                return self.end.take().map(Err);
            }
            let before = self.offset;
            let event = match self.reader.next_event() {
                None => {
                    // a held bad chunk and the ending error come out above
                    self.done = true;
                    continue;
                }
                Some(e) => e,
            };
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    // in pieces: mcap's reader sizes (and zero-fills) its
                    // buffer to what it is given, so asking for a record's
                    // whole claimed length at once would reserve up to
                    // RECORD_LENGTH_LIMIT for a 4-byte lie at the file's end
                    let buf = self.reader.insert(need.min(READ_PIECE));
                    let read = loop {
                        match self.source.read(buf) {
                            Ok(n) => break n,
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                            Err(e) => {
                                self.done = true;
                                self.end = Some(ReadError {
                                    offset: before,
                                    source: e.into(),
                                });
                                break 0;
                            }
                        }
                    };
                    self.reader.notify_read(read);
                    self.offset += read as u64;
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    // the reader asks for exactly the bytes it needs, so the
                    // record (opcode, u64 length, body) ends at `offset`
                    let at = self.offset.saturating_sub(9 + data.len() as u64);
                    self.record_offset = at;
                    // a held bad chunk takes the Message Index records
                    // that follow it; any other record lets it out first
                    let checked = check_record(opcode, data);
                    if opcode == mcap::records::op::MESSAGE_INDEX && checked.is_ok() {
                        count_index(&mut self.held, data);
                    } else {
                        release_bad_chunk(&mut self.held, &mut self.pending);
                    }
                    let bad = match checked {
                        Err(e) => Some(format!("record at byte {at}: {e}; skipped")),
                        // MCAP spec, "Opcodes": 0x01-0x7F are the format's
                        // own; one it does not define is a damaged opcode
                        Ok(()) if opcode < 0x80 && record_name(opcode).is_none() => Some(format!(
                            "record at byte {at} has the reserved opcode {opcode:#04x}, \
                             which the MCAP spec does not define: its {} bytes are skipped",
                            data.len()
                        )),
                        Ok(()) => None,
                    };
                    match bad {
                        Some(error) => self.pending.push_back(Event::BadRecord {
                            log_time: None,
                            error,
                        }),
                        None => match mcap::parse_record(opcode, data) {
                            Ok(r) => {
                                let r = r.into_owned();
                                self.record(r);
                            }
                            Err(e) => {
                                // the record is framed but its body is bad: skip it
                                self.pending.push_back(Event::BadRecord {
                                    log_time: None,
                                    error: format!(
                                        "record at byte {at} (opcode {opcode:#04x}): {}",
                                        error_text(&e)
                                    ),
                                });
                            }
                        },
                    }
                }
                Err(e) => {
                    self.done = true;
                    self.end = Some(ReadError {
                        offset: self.offset,
                        source: e,
                    });
                }
            }
        }
    }
}

/// An error that carries its own text, as mcap's error type has no variant
/// for one: a parse failure at byte `pos` of the file.
fn parse_error(pos: u64, message: String) -> mcap::McapError {
    mcap::McapError::Parse(binrw::Error::AssertFail { pos, message })
}

/// An mcap error with its cause ("Record parse failed: ...").
fn error_text(e: &mcap::McapError) -> String {
    match std::error::Error::source(e) {
        Some(cause) => format!("{e}: {cause}"),
        None => e.to_string(),
    }
}

/// Bytes of the footer record (opcode, u64 length, 20-byte body) and the end
/// magic that close every MCAP file (MCAP spec, "Footer" and "File
/// Structure").
const FOOTER_AND_END_MAGIC: u64 = 1 + 8 + 20 + 8;

/// The MCAP spec's place for each record: the summary section holds Schema,
/// Channel, Chunk Index, Attachment Index, Metadata Index and Statistics
/// records, and the summary offset section after it Summary Offset records
/// (MCAP spec, "Summary Section"). Opcodes it does not define (private
/// records) may be anywhere.
fn allowed_in_summary(opcode: u8) -> bool {
    record_name(opcode).is_none()
        || matches!(
            opcode,
            op::SCHEMA
                | op::CHANNEL
                | op::CHUNK_INDEX
                | op::ATTACHMENT_INDEX
                | op::STATISTICS
                | op::METADATA_INDEX
                | op::SUMMARY_OFFSET
        )
}

/// Checks the summary section of `source` before mcap's summary reader
/// parses it (that reader reserves any string length it meets):
/// `Ok(None)` when the footer says there is no summary, else `Ok(Some(at))`
/// with the section's first byte, once every record between it and the
/// footer has been framed and checked with [`check_record`].
///
/// The footer record and end magic are the file's last 37 bytes; the
/// section lies between the footer's `summary_start` and the footer, and is
/// at most [`RECORD_LENGTH_LIMIT`] bytes (a summary of a quarter GiB is some
/// two million chunk indexes; a larger one is a damaged offset).
fn check_summary<R: Read + Seek>(source: &mut R) -> Result<Option<u64>, mcap::McapError> {
    let size = source.seek(SeekFrom::End(0))?;
    let magic = mcap::MAGIC.len() as u64;
    // start magic, the footer record, end magic
    let footer_at = size
        .checked_sub(FOOTER_AND_END_MAGIC)
        .filter(|&f| f >= magic)
        .ok_or(mcap::McapError::UnexpectedEof)?;
    source.seek(SeekFrom::Start(footer_at))?;
    let mut tail = [0u8; FOOTER_AND_END_MAGIC as usize];
    source.read_exact(&mut tail)?;
    let field = |at: usize| {
        tail.get(at..at + 8)
            .and_then(|b| <[u8; 8]>::try_from(b).ok())
            .map(u64::from_le_bytes)
            .unwrap_or_default()
    };
    if tail.get(FOOTER_AND_END_MAGIC as usize - 8..) != Some(mcap::MAGIC) {
        return Err(mcap::McapError::BadMagic);
    }
    if tail.first() != Some(&op::FOOTER) {
        return Err(mcap::McapError::BadFooter);
    }
    let footer_len = field(1);
    if footer_len != 20 {
        return Err(parse_error(
            footer_at,
            format!("footer record claims {footer_len} bytes; a footer is 20 bytes at the end of the file"),
        ));
    }
    let summary_start = field(9);
    if summary_start == 0 {
        return Ok(None);
    }
    if !(magic..=footer_at).contains(&summary_start) {
        return Err(parse_error(
            footer_at,
            format!(
                "footer: summary_start {summary_start} is not between the start magic and the footer (at byte {footer_at})"
            ),
        ));
    }
    let len = footer_at - summary_start;
    if len > RECORD_LENGTH_LIMIT as u64 {
        return Err(parse_error(
            summary_start,
            format!("summary section of {len} bytes (more than {RECORD_LENGTH_LIMIT}): a damaged summary_start"),
        ));
    }
    let mut section = Vec::new();
    section.try_reserve_exact(len as usize).map_err(|_| {
        parse_error(
            summary_start,
            format!("summary section of {len} bytes does not fit in memory"),
        )
    })?;
    source.seek(SeekFrom::Start(summary_start))?;
    source.by_ref().take(len).read_to_end(&mut section)?;
    if section.len() as u64 != len {
        return Err(mcap::McapError::UnexpectedEof);
    }
    // MCAP spec, "Records": opcode u8, length u64, body; back to back up to
    // the footer
    let mut at = 0usize;
    while at < section.len() {
        let pos = summary_start + at as u64;
        let (opcode, rec_len) = match (
            section.get(at),
            section
                .get(at + 1..at + 9)
                .and_then(|b| <[u8; 8]>::try_from(b).ok()),
        ) {
            (Some(&op), Some(l)) => (op, u64::from_le_bytes(l)),
            _ => {
                return Err(parse_error(
                    pos,
                    format!("summary section: record header at byte {pos} cut by the footer"),
                ))
            }
        };
        let name = record_name(opcode).unwrap_or("unknown");
        let body = usize::try_from(rec_len)
            .ok()
            .and_then(|n| n.checked_add(at + 9))
            .and_then(|end| Some((end, section.get(at + 9..end)?)));
        let Some((end, body)) = body else {
            return Err(parse_error(
                pos,
                format!(
                    "summary section: {name} record (opcode {opcode:#04x}) at byte {pos} claims {rec_len} bytes, {} remain before the footer",
                    section.len() - (at + 9).min(section.len())
                ),
            ));
        };
        if !allowed_in_summary(opcode) {
            return Err(parse_error(
                pos,
                format!("summary section: a {name} record at byte {pos} does not belong there (MCAP spec)"),
            ));
        }
        check_record(opcode, body)
            .map_err(|e| parse_error(pos, format!("summary section, record at byte {pos}: {e}")))?;
        at = end;
    }
    Ok(Some(summary_start))
}

/// Reads the summary section (schemas, channels, statistics, indexes) of a
/// seekable file; `Ok(None)` when the file has none, `Err` when it cannot be
/// read (e.g. a truncated file has no footer) or any of its records claims
/// more bytes than it holds (checked before mcap parses anything: see
/// [`crate::record_bounds`]; the error's source says which record and
/// field).
pub fn read_summary<R: Read + Seek>(
    source: &mut R,
) -> Result<Option<mcap::Summary>, mcap::McapError> {
    use mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
    if check_summary(source)?.is_none() {
        return Ok(None);
    }
    let size = source.seek(SeekFrom::End(0))?;
    let mut reader = SummaryReader::new_with_options(
        SummaryReaderOptions::default()
            .with_file_size(size)
            .with_record_length_limit(RECORD_LENGTH_LIMIT),
    );
    while let Some(event) = reader.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(n) => {
                let read = source.read(reader.insert(n))?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = source.seek(to)?;
                reader.notify_seeked(pos);
            }
        }
    }
    Ok(reader.finish())
}

/// Reads the attachment an index points to: the record at `index.offset`
/// must be an Attachment record of `index.length` bytes (opcode and length
/// prefix included, MCAP spec "Attachment Index") whose lengths fit in it
/// ([`check_record`]).
pub fn read_attachment<R: Read + Seek>(
    source: &mut R,
    index: &mcap::records::AttachmentIndex,
) -> Result<Vec<u8>, mcap::McapError> {
    let len = usize::try_from(index.length).map_err(|_| mcap::McapError::BadIndex)?;
    if !(9..=RECORD_LENGTH_LIMIT).contains(&len) {
        return Err(mcap::McapError::BadIndex);
    }
    // the record must lie inside the file: no reservation for bytes that
    // are not there
    let size = source.seek(SeekFrom::End(0))?;
    if index
        .offset
        .checked_add(index.length)
        .is_none_or(|end| end > size)
    {
        return Err(mcap::McapError::BadIndex);
    }
    let mut buf = Vec::new();
    buf.try_reserve_exact(len).map_err(|_| {
        parse_error(
            index.offset,
            format!("attachment of {len} bytes does not fit in memory"),
        )
    })?;
    source.seek(SeekFrom::Start(index.offset))?;
    source.by_ref().take(len as u64).read_to_end(&mut buf)?;
    if buf.len() != len {
        return Err(mcap::McapError::UnexpectedEof);
    }
    let claimed = buf
        .get(1..9)
        .and_then(|b| <[u8; 8]>::try_from(b).ok())
        .map(u64::from_le_bytes);
    let (Some(&op::ATTACHMENT), Some(body)) = (buf.first(), buf.get(9..)) else {
        return Err(mcap::McapError::BadIndex);
    };
    if claimed != Some(body.len() as u64) {
        return Err(mcap::McapError::BadIndex);
    }
    check_record(op::ATTACHMENT, body).map_err(|e| parse_error(index.offset, e))?;
    match mcap::parse_record(op::ATTACHMENT, body)? {
        Record::Attachment { data, .. } => Ok(data.into_owned()),
        _ => Err(mcap::McapError::BadIndex),
    }
}
