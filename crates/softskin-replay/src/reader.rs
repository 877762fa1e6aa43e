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
//! - anything that breaks the framing (a truncated file, a bad length, a
//!   missing footer) ends the stream with one [`ReadError`] after every
//!   record before it.

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::io::{Read, Seek, SeekFrom};
use std::sync::Arc;

/// Largest record (chunk or attachment) the reader accepts (bytes): a
/// corrupt length field must not make it allocate gigabytes.
pub const RECORD_LENGTH_LIMIT: usize = 256 << 20;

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
                self.pending.push_back(Event::BadChunk {
                    start_time,
                    end_time,
                    offset: self.record_offset,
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
                        _ => {}
                    }
                }
            }
            Err(e) => self.pending.push_back(Event::BadChunk {
                start_time,
                end_time,
                offset: self.record_offset,
                error: e.to_string(),
            }),
        }
    }
}

/// Largest uncompressed chunk the reader accepts (bytes): writers use
/// hundreds of KB to a few MB; a larger claim is a damaged header.
pub const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// A chunk's records, decompressed (at most its declared uncompressed size)
/// and checked: its CRC when the writer stored one, and that every record's
/// length fits in what is left, so that mcap's record parser never meets a
/// length it would try to reserve memory for. `Err` names what is wrong.
pub fn chunk_records(header: &mcap::records::ChunkHeader, data: &[u8]) -> Result<Vec<u8>, String> {
    let size = header.uncompressed_size;
    if size > MAX_CHUNK_BYTES {
        return Err(format!(
            "chunk declares {size} bytes uncompressed (more than {MAX_CHUNK_BYTES}): damaged header"
        ));
    }
    let plain = match header.compression.as_str() {
        "" => data.to_vec(),
        "zstd" => zstd::bulk::decompress(data, size as usize)
            .map_err(|e| format!("zstd chunk does not decompress: {e}"))?,
        "lz4" => {
            let mut out = Vec::with_capacity(size as usize);
            lz4::Decoder::new(data)
                .and_then(|d| d.take(size + 1).read_to_end(&mut out))
                .map_err(|e| format!("lz4 chunk does not decompress: {e}"))?;
            out
        }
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
    // opcode (1 byte), length (u64 LE), body
    let mut at = 0usize;
    while at < plain.len() {
        let len = plain
            .get(at + 1..at + 9)
            .and_then(|b| <[u8; 8]>::try_from(b).ok())
            .map(u64::from_le_bytes)
            .ok_or_else(|| format!("record header cut at byte {at} of the chunk"))?;
        let end = (at as u64 + 9)
            .checked_add(len)
            .filter(|&e| e <= plain.len() as u64);
        match end {
            Some(e) => at = e as usize,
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
                return None;
            }
            let before = self.offset;
            let event = match self.reader.next_event() {
                None => {
                    self.done = true;
                    return None;
                }
                Some(e) => e,
            };
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let buf = self.reader.insert(need);
                    let read = loop {
                        match self.source.read(buf) {
                            Ok(n) => break n,
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                            Err(e) => {
                                self.done = true;
                                return Some(Err(ReadError {
                                    offset: before,
                                    source: e.into(),
                                }));
                            }
                        }
                    };
                    self.reader.notify_read(read);
                    self.offset += read as u64;
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    match mcap::parse_record(opcode, data) {
                        Ok(r) => {
                            let r = r.into_owned();
                            self.record(r);
                        }
                        Err(e) => {
                            // the record is framed but its body is bad: skip it
                            self.pending.push_back(Event::BadRecord {
                                log_time: None,
                                error: format!("record (opcode {opcode:#04x}): {e}"),
                            });
                        }
                    }
                    self.record_offset = self.offset;
                }
                Err(e) => {
                    self.done = true;
                    return Some(Err(ReadError {
                        offset: self.offset,
                        source: e,
                    }));
                }
            }
        }
    }
}

/// Reads the summary section (schemas, channels, statistics, indexes) of a
/// seekable file; `Ok(None)` when the file has none, `Err` when it cannot be
/// read (e.g. a truncated file has no footer).
pub fn read_summary<R: Read + Seek>(
    source: &mut R,
) -> Result<Option<mcap::Summary>, mcap::McapError> {
    use mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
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

/// Reads the attachment an index points to.
pub fn read_attachment<R: Read + Seek>(
    source: &mut R,
    index: &mcap::records::AttachmentIndex,
) -> Result<Vec<u8>, mcap::McapError> {
    let len = usize::try_from(index.length).map_err(|_| mcap::McapError::BadIndex)?;
    if !(9..=RECORD_LENGTH_LIMIT).contains(&len) {
        return Err(mcap::McapError::BadIndex);
    }
    source.seek(SeekFrom::Start(index.offset))?;
    let mut buf = vec![0u8; len];
    source.read_exact(&mut buf)?;
    match mcap::parse_record(buf[0], &buf[9..])? {
        Record::Attachment { data, .. } => Ok(data.into_owned()),
        _ => Err(mcap::McapError::BadIndex),
    }
}
