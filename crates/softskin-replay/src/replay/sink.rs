//! The replay's last stage: the batches written to the output in order
//! (copies of the input's records, the encoded outputs, a `/softskin/log`
//! line per diagnostic), on the caller's thread, where the diagnostics and
//! the progress are reported.

use super::diagnostic::Diagnostic;
use super::item::{Batch, Item};
use crate::error::ReplayError;
use crate::reader::RawMessage;
use crate::schema::{fox, Time};
use crate::writer::{ChannelId, LogWriter};
use std::collections::{BTreeMap, HashMap};

/// `foxglove.Log` levels used by the replay.
const LOG_WARNING: fox::log::Level = fox::log::Level::Warning;
const LOG_ERROR: fox::log::Level = fox::log::Level::Error;

/// What the sink counted.
#[derive(Clone, Debug, Default)]
pub(super) struct SinkTally {
    /// Diagnostics reported.
    pub diagnostics: u64,
    /// Samples rejected, and by reason.
    pub rejected: u64,
    /// Rejections by [`DiagnosticKind::key`](super::DiagnosticKind::key).
    pub rejected_by_reason: BTreeMap<String, u64>,
    /// Input records copied.
    pub copied: u64,
}

/// The sink.
pub(super) struct Sink<'a> {
    /// The output.
    pub w: LogWriter,
    log: ChannelId,
    copies: HashMap<u16, ChannelId>,
    on_progress: &'a mut dyn FnMut(u64),
    on_diag: &'a mut dyn FnMut(&Diagnostic),
    /// The counts.
    pub tally: SinkTally,
}

impl<'a> Sink<'a> {
    /// The sink writing `w`, with its log lines on `log`.
    pub fn new(
        w: LogWriter,
        log: ChannelId,
        on_progress: &'a mut dyn FnMut(u64),
        on_diag: &'a mut dyn FnMut(&Diagnostic),
    ) -> Self {
        Self {
            w,
            log,
            copies: HashMap::new(),
            on_progress,
            on_diag,
            tally: SinkTally::default(),
        }
    }

    /// Writes a batch; an error ends the replay (a [`Item::Fatal`] too).
    pub fn write(&mut self, batch: Batch) -> Result<(), ReplayError> {
        for item in batch.items {
            match item {
                Item::Encoded {
                    channel,
                    time,
                    start,
                    end,
                } => {
                    let data = batch.bytes.get(start..end).unwrap_or_default();
                    self.w.write_raw(channel, time, time, data)?;
                }
                Item::Copy(m) => self.copy(&m)?,
                Item::Attachment {
                    name,
                    media_type,
                    log_time,
                    data,
                } => self.w.attach(&name, &media_type, log_time, &data)?,
                Item::Metadata { name, entries } => self.w.metadata(&name, entries)?,
                Item::Diagnostic(d) => self.diagnostic(&d),
                Item::Reject(d) => {
                    self.tally.rejected += 1;
                    *self
                        .tally
                        .rejected_by_reason
                        .entry(d.kind.key().into())
                        .or_default() += 1;
                    self.diagnostic(&d);
                }
                Item::Error { time, message } => self.log_line(time, LOG_ERROR, &message),
                Item::Progress(offset) => (self.on_progress)(offset),
                Item::Fatal(e) => return Err(e),
                Item::Setup(_) | Item::Sample(_) => {}
            }
        }
        Ok(())
    }

    /// Reports a diagnostic: the callback, the count, a log line.
    pub fn diagnostic(&mut self, d: &Diagnostic) {
        (self.on_diag)(d);
        self.tally.diagnostics += 1;
        self.log_line(d.log_time.unwrap_or(0), LOG_WARNING, &d.to_string());
    }

    /// A `foxglove.Log` line on `/softskin/log` at log time `t` (ns).
    fn log_line(&mut self, t: u64, level: fox::log::Level, message: &str) {
        let _ = self.w.write_foxglove(
            self.log,
            t,
            &fox::Log {
                timestamp: Some(Time::from_ns(t).into()),
                level: level as i32,
                message: message.into(),
                name: "softskin replay".into(),
                file: String::new(),
                line: 0,
            },
        );
    }

    fn copy(&mut self, m: &RawMessage) -> Result<(), ReplayError> {
        let id = match self.copies.get(&m.channel.id) {
            Some(id) => *id,
            None => {
                let c = &m.channel;
                let schema = c
                    .schema
                    .as_ref()
                    .map(|s| (s.name.as_str(), s.encoding.as_str(), s.data.as_slice()));
                let id = self
                    .w
                    .raw_channel(&c.topic, schema, &c.message_encoding, &c.metadata)?;
                self.copies.insert(c.id, id);
                id
            }
        };
        self.w
            .write_with_sequence(id, m.sequence, m.log_time, m.publish_time, &m.data)?;
        self.tally.copied += 1;
        Ok(())
    }
}
