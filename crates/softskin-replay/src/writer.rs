//! The MCAP writer: JSON channels with JSON Schemas (`softskin.*`) and
//! protobuf channels with the `foxglove` crate's schemas (`foxglove.*`,
//! [`LogWriter::foxglove_channel`]), written to a temporary
//! file beside the destination ([`softskin_files::OutputFile`]) and renamed
//! onto it only by [`LogWriter::finish`], so that a crash never leaves a
//! file that looks complete. Which destinations may be written at all is
//! [`softskin_files::check_output`]'s rule, applied by the callers that
//! know the inputs (replay, simulate).

use crate::error::ReplayError;
use crate::schema::{json_schema, MESSAGE_ENCODING, SCHEMA_ENCODING};
use mcap::records::MessageHeader;
use serde::Serialize;
use softskin_files::OutputFile;
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

pub use softskin_files::temp_path;

/// Chunk compression of the output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Compression {
    /// No compression.
    None,
    /// zstd (Foxglove's default).
    #[default]
    Zstd,
    /// lz4.
    Lz4,
}

impl std::str::FromStr for Compression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Compression::None),
            "zstd" => Ok(Compression::Zstd),
            "lz4" => Ok(Compression::Lz4),
            _ => Err(format!("unknown compression {s:?} (none, zstd, lz4)")),
        }
    }
}

/// Options of a [`LogWriter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriterSettings {
    /// Chunk compression.
    pub compression: Compression,
    /// Target uncompressed chunk size (bytes).
    pub chunk_size: u64,
}

impl Default for WriterSettings {
    fn default() -> Self {
        Self {
            compression: Compression::Zstd,
            chunk_size: 768 * 1024,
        }
    }
}

/// A channel of a [`LogWriter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ChannelId(u16);

/// An MCAP file being written (to a temporary file until [`finish`](Self::finish)).
pub struct LogWriter {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    output: Option<OutputFile>,
    dest: PathBuf,
    schemas: HashMap<String, u16>,
    sequence: HashMap<u16, u32>,
    buf: Vec<u8>,
}

impl std::fmt::Debug for LogWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogWriter")
            .field("output", &self.output)
            .field("dest", &self.dest)
            .finish_non_exhaustive()
    }
}

impl LogWriter {
    /// Starts writing `dest` (through its temporary file).
    pub fn create(dest: impl AsRef<Path>, options: WriterSettings) -> Result<Self, ReplayError> {
        let dest = dest.as_ref().to_path_buf();
        let (output, file) = OutputFile::create(&dest)?;
        let compression = match options.compression {
            Compression::None => None,
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
        };
        let opts = mcap::WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(options.chunk_size))
            // zstd level 1: the default (3) spent a third of a replay compressing
            .compression_level(1)
            // single-threaded zstd: the replay runs on one core (mcap spawns a
            // worker per physical core otherwise)
            .compression_threads(0)
            .profile("")
            .library(format!(
                "softskin-replay/{} ({})",
                env!("CARGO_PKG_VERSION"),
                mcap::LIBRARY_IDENTIFIER
            ));
        // on an error `output` is dropped here, which removes the temporary
        let writer = opts
            .create(BufWriter::with_capacity(1 << 16, file))
            .map_err(ReplayError::write(&dest))?;
        Ok(Self {
            writer: Some(writer),
            output: Some(output),
            dest,
            schemas: HashMap::new(),
            sequence: HashMap::new(),
            buf: Vec::with_capacity(4096),
        })
    }

    /// The destination path.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    fn w(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>, ReplayError> {
        match self.writer.as_mut() {
            Some(w) => Ok(w),
            None => Err(ReplayError::Write {
                path: self.dest.clone(),
                source: mcap::McapError::AttemptedWriteAfterFailure,
            }),
        }
    }

    /// A channel with one of this format's schemas (JSON messages).
    pub fn channel(&mut self, topic: &str, schema_name: &str) -> Result<ChannelId, ReplayError> {
        let data = json_schema(schema_name)
            .ok_or_else(|| ReplayError::Options(format!("no JSON schema named {schema_name}")))?;
        self.raw_channel(
            topic,
            Some((schema_name, SCHEMA_ENCODING, data.as_bytes())),
            MESSAGE_ENCODING,
            &BTreeMap::new(),
        )
    }

    /// A channel of one of Foxglove's message types (`foxglove.PoseInFrame`,
    /// ...): the schema and message encoding the `foxglove` crate gives the
    /// type (protobuf, its `FileDescriptorSet`).
    pub fn foxglove_channel<T: foxglove::Encode>(
        &mut self,
        topic: &str,
    ) -> Result<ChannelId, ReplayError> {
        let schema = T::get_schema();
        let encoding = T::get_message_encoding();
        self.raw_channel(
            topic,
            schema
                .as_ref()
                .map(|s| (s.name.as_str(), s.encoding.as_str(), &*s.data)),
            &encoding,
            &BTreeMap::new(),
        )
    }

    /// A channel of one of the `softskin.*` protobuf messages
    /// ([`crate::proto`]: `schema_name` is `softskin.Estimate`,
    /// `softskin.Prediction`, or an input's, `softskin.SensorLengths`, ...).
    pub fn proto_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
    ) -> Result<ChannelId, ReplayError> {
        let set = crate::proto::descriptor_set();
        self.raw_channel(
            topic,
            Some((schema_name, crate::proto::PROTOBUF, &set)),
            crate::proto::PROTOBUF,
            &BTreeMap::new(),
        )
    }

    /// A channel with any schema and encoding (copies of input channels).
    pub fn raw_channel(
        &mut self,
        topic: &str,
        schema: Option<(&str, &str, &[u8])>,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<ChannelId, ReplayError> {
        let dest = self.dest.clone();
        let schema_id = match schema {
            None => 0,
            Some((name, encoding, data)) => {
                let key = format!("{name}\u{0}{encoding}\u{0}{}", data.len());
                match self.schemas.get(&key) {
                    Some(&id) => id,
                    None => {
                        let id = self
                            .w()?
                            .add_schema(name, encoding, data)
                            .map_err(ReplayError::write(&dest))?;
                        self.schemas.insert(key, id);
                        id
                    }
                }
            }
        };
        let id = self
            .w()?
            .add_channel(schema_id, topic, message_encoding, metadata)
            .map_err(ReplayError::write(&dest))?;
        Ok(ChannelId(id))
    }

    /// Writes `msg` as JSON on `ch` at `log_time` (ns; also the publish time).
    pub fn write_json<T: Serialize>(
        &mut self,
        ch: ChannelId,
        log_time: u64,
        msg: &T,
    ) -> Result<(), ReplayError> {
        self.write_encoded(ch, log_time, |buf| {
            serde_json::to_writer(buf, msg).map_err(|e| e.to_string())
        })
    }

    /// Writes one of Foxglove's messages on `ch` (a
    /// [`foxglove_channel`](Self::foxglove_channel) of its type) at
    /// `log_time` (ns; also the publish time), encoded by the `foxglove`
    /// crate (protobuf).
    pub fn write_foxglove<T: foxglove::Encode>(
        &mut self,
        ch: ChannelId,
        log_time: u64,
        msg: &T,
    ) -> Result<(), ReplayError> {
        self.write_encoded(ch, log_time, |buf| {
            msg.encode(buf).map_err(|e| e.to_string())
        })
    }

    /// Writes a `softskin.*` protobuf message ([`crate::proto`]) on `ch`
    /// (a [`proto_channel`](Self::proto_channel)) at `log_time` (ns; also
    /// the publish time).
    pub fn write_proto<T: prost::Message>(
        &mut self,
        ch: ChannelId,
        log_time: u64,
        msg: &T,
    ) -> Result<(), ReplayError> {
        self.write_encoded(ch, log_time, |buf| {
            msg.encode(buf).map_err(|e| e.to_string())
        })
    }

    /// Encodes a message by `encode` into the writer's buffer and writes it
    /// on `ch` at `log_time` (ns; also the publish time).
    fn write_encoded(
        &mut self,
        ch: ChannelId,
        log_time: u64,
        encode: impl FnOnce(&mut Vec<u8>) -> Result<(), String>,
    ) -> Result<(), ReplayError> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let r = encode(&mut buf)
            .map_err(|e| ReplayError::Setup(format!("encoding a message: {e}")))
            .and_then(|()| self.write_raw(ch, log_time, log_time, &buf));
        self.buf = buf;
        r
    }

    /// Writes raw message bytes on `ch`, numbered in sequence per channel.
    pub fn write_raw(
        &mut self,
        ch: ChannelId,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), ReplayError> {
        let seq = self.sequence.entry(ch.0).or_insert(0);
        let sequence = *seq;
        *seq = seq.wrapping_add(1);
        self.write_with_sequence(ch, sequence, log_time, publish_time, data)
    }

    /// Writes raw message bytes on `ch` with the given sequence number (copies keep theirs).
    pub fn write_with_sequence(
        &mut self,
        ch: ChannelId,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), ReplayError> {
        let r = self.w()?.write_to_known_channel(
            &MessageHeader {
                channel_id: ch.0,
                sequence,
                log_time,
                publish_time,
            },
            data,
        );
        // the path copied only on an error, not for every message
        r.map_err(|e| ReplayError::write(self.dest.clone())(e))
    }

    /// Writes an attachment.
    pub fn attach(
        &mut self,
        name: &str,
        media_type: &str,
        log_time: u64,
        data: &[u8],
    ) -> Result<(), ReplayError> {
        let dest = self.dest.clone();
        self.w()?
            .attach(&mcap::Attachment {
                log_time,
                create_time: log_time,
                name: name.into(),
                media_type: media_type.into(),
                data: Cow::Borrowed(data),
            })
            .map_err(ReplayError::write(dest))
    }

    /// Writes a metadata record.
    pub fn metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), ReplayError> {
        let dest = self.dest.clone();
        self.w()?
            .write_metadata(&mcap::records::Metadata {
                name: name.into(),
                metadata: entries,
            })
            .map_err(ReplayError::write(dest))
    }

    /// Finishes the MCAP file (summary, footer), syncs it, renames it onto
    /// the destination and syncs the folder ([`OutputFile::commit`]).
    /// Returns the destination.
    pub fn finish(mut self) -> Result<PathBuf, ReplayError> {
        let dest = self.dest.clone();
        let (Some(mut w), Some(output)) = (self.writer.take(), self.output.take()) else {
            return Err(ReplayError::write(&dest)(
                mcap::McapError::AttemptedWriteAfterFailure,
            ));
        };
        w.finish().map_err(ReplayError::write(&dest))?;
        let file = w
            .into_inner()
            .into_inner()
            .map_err(|e| ReplayError::io(&dest)(e.into_error()))?;
        Ok(output.commit(file)?)
    }
}

impl Drop for LogWriter {
    /// An unfinished writer removes its temporary file (the `OutputFile`
    /// does, when dropped uncommitted): only `finish` makes an output.
    fn drop(&mut self) {
        if let Some(w) = self.writer.take() {
            drop(w.into_inner());
        }
    }
}
