//! The replay's input stage: the log read in file order, each record
//! checked (schema, JSON or protobuf, values, order), grouped by log time into samples
//! (pressures held from one message to the next, markers and truth taken
//! at their own time), and everything else passed on to be copied.
//!
//! Every check of what the log holds is made here; the stages after it get
//! samples that are well formed for the model (the estimator may still
//! fail to estimate one).

use super::diagnostic::{Diagnostic, DiagnosticKind};
use super::item::{Batch, Item, Sample, Setup};
use super::model_choice::model_from_bytes;
use super::options::ReplaySettings;
use crate::error::ReplayError;
use crate::plausibility::{implausible_positions, implausible_pressures};
use crate::proto::{decode_input, InputMessage, Undecodable};
use crate::reader::{bad_chunk_text, ChannelInfo, Event, LogReader, RawMessage};
use crate::schema::*;
use crate::summary::{fmt_time, RecordCounts};
use softskin_core::{Segment, State, MAX_PATHS};
use softskin_model::ModelFile;
use std::collections::HashMap;
use std::fs::File;
use std::io::BufReader;
use std::path::PathBuf;

/// The role of an input channel, checked once per channel.
#[derive(Clone, Debug)]
enum Role {
    Sensors,
    Pressures,
    Markers,
    Truth,
    Unknown,
    Wrong(String),
}

fn role(ch: &ChannelInfo) -> Role {
    let Some(expected) = expected_input_schema(&ch.topic) else {
        return Role::Unknown;
    };
    let schema = ch.schema.as_deref();
    let ok = crate::proto::is_input_channel(
        &ch.topic,
        &ch.message_encoding,
        schema.map(|s| (s.name.as_str(), s.encoding.as_str())),
    );
    if !ok {
        let proto = crate::proto::input_schema(&ch.topic).unwrap_or(expected);
        return Role::Wrong(format!(
            "channel has schema {:?} ({}) and message encoding {:?}; expected {expected} ({SCHEMA_ENCODING}), {MESSAGE_ENCODING}, or {proto} (protobuf), protobuf",
            ch.schema_name(),
            schema.map(|s| s.encoding.as_str()).unwrap_or("none"),
            ch.message_encoding
        ));
    }
    match ch.topic.as_str() {
        TOPIC_SENSORS => Role::Sensors,
        TOPIC_PRESSURES => Role::Pressures,
        TOPIC_MARKERS => Role::Markers,
        TOPIC_TRUTH => Role::Truth,
        _ => Role::Unknown,
    }
}

/// An input message of the channel's encoding (JSON or protobuf), or the
/// diagnostic's kind and words: a non-finite number in JSON is a bad value
/// (JSON has no such numbers: Python's `json` writes them), anything else
/// that does not decode a bad message.
fn decode<T: InputMessage>(encoding: &str, data: &[u8]) -> Result<T, (DiagnosticKind, String)> {
    decode_input::<T>(encoding, data).map_err(|e| match e {
        Undecodable::NonFinite => (DiagnosticKind::BadValue, e.to_string()),
        Undecodable::Bad(why) => (
            DiagnosticKind::BadMessage,
            format!("not a valid message: {why}"),
        ),
    })
}

/// One log time's inputs.
#[derive(Default)]
struct Tick {
    time: u64,
    sensors: Option<SensorsMsg>,
    pressures: Option<Vec<f64>>,
    markers: Option<MarkersMsg>,
    truth: Option<State>,
}

/// What the input stage counted.
#[derive(Clone, Debug, Default)]
pub(super) struct InputTally {
    /// Records read, skipped, by topic, damaged (`copied` is the output's).
    pub records: RecordCounts,
    /// Samples read.
    pub samples: u64,
    /// Samples the sequence numbers say are missing.
    pub missing: u64,
    /// Whether the input was read to its end.
    pub complete: bool,
    /// Why it was not.
    pub error: Option<String>,
}

/// The input stage.
pub(super) struct Input<'a> {
    opts: &'a ReplaySettings,
    path: PathBuf,
    reader: LogReader<BufReader<File>>,
    /// An event read before the stage started (the first one).
    pending: Option<Event>,
    roles: HashMap<u16, Role>,
    /// The model (from the options or an attachment) and where it came from.
    pub model: Option<ModelFile>,
    /// Where [`Self::model`] came from.
    pub model_source: String,
    setup: Option<Setup>,
    held: Option<Vec<f64>>,
    tick: Option<Tick>,
    last_time: Option<u64>,
    last_seq: Option<u32>,
    events: u64,
    done: bool,
    /// The counts.
    pub tally: InputTally,
}

impl<'a> Input<'a> {
    /// The stage over `reader` (`first`: an event already read from it).
    pub fn new(
        opts: &'a ReplaySettings,
        path: PathBuf,
        reader: LogReader<BufReader<File>>,
        first: Option<Event>,
        model: Option<ModelFile>,
        model_source: String,
    ) -> Self {
        Self {
            opts,
            path,
            reader,
            pending: first,
            roles: HashMap::new(),
            model,
            model_source,
            setup: None,
            held: None,
            tick: None,
            last_time: None,
            last_seq: None,
            events: 0,
            done: false,
            tally: InputTally {
                complete: true,
                ..InputTally::default()
            },
        }
    }

    /// The next batch of items, `None` after the last.
    pub fn next_batch(&mut self) -> Option<Batch> {
        if self.done {
            return None;
        }
        let mut out = Vec::with_capacity(4 * Batch::SAMPLES);
        let mut n_samples = 0;
        loop {
            let ev = match self.pending.take() {
                Some(e) => Ok(e),
                None => match self.reader.next() {
                    Some(e) => e,
                    None => {
                        self.end(&mut out);
                        break;
                    }
                },
            };
            self.events += 1;
            if self.events.is_multiple_of(1024) {
                out.push(Item::Progress(self.reader.offset()));
            }
            let before = out.len();
            match ev {
                Ok(Event::Message(m)) => self.message(m, &mut out),
                Ok(Event::Attachment {
                    name,
                    media_type,
                    log_time,
                    data,
                }) => {
                    if name == ATTACHMENT_MODEL && self.model.is_none() {
                        match model_from_bytes(&data) {
                            Ok(m) => {
                                self.model = Some(m);
                                self.model_source = format!("log attachment {ATTACHMENT_MODEL}");
                            }
                            Err(e) => self.fatal(e, &mut out),
                        }
                    }
                    out.push(Item::Attachment {
                        name,
                        media_type,
                        log_time,
                        data,
                    });
                }
                Ok(Event::Metadata { name, entries }) => out.push(Item::Metadata { name, entries }),
                Ok(Event::Header { .. }) => {}
                Ok(Event::BadChunk {
                    start_time,
                    end_time,
                    offset,
                    messages,
                    error,
                }) => {
                    self.tally.records.bad_chunks += 1;
                    let text = bad_chunk_text(offset, start_time, end_time, messages, &error);
                    diag(
                        &mut out,
                        "",
                        Some(start_time),
                        DiagnosticKind::Damaged,
                        text,
                    );
                }
                Ok(Event::BadRecord { log_time, error }) => {
                    self.tally.records.bad_records += 1;
                    diag(&mut out, "", log_time, DiagnosticKind::Damaged, error);
                }
                Err(e) => {
                    let after = self
                        .last_time
                        .map(|t| format!(" (last record read: log time {} s)", fmt_time(t)))
                        .unwrap_or_default();
                    let why = format!(
                        "input {}: {e}{after}; the output holds every result before it",
                        self.path.display()
                    );
                    self.tally.complete = false;
                    self.tally.error = Some(why.clone());
                    self.end(&mut out);
                    // said in the output too, so that Foxglove shows the cut
                    out.push(Item::Error {
                        time: self.last_time.unwrap_or(0),
                        message: why,
                    });
                    break;
                }
            }
            if self.done {
                break;
            }
            n_samples += samples_in(&out[before..]);
            if n_samples >= Batch::SAMPLES || out.len() >= 8 * Batch::SAMPLES {
                break;
            }
        }
        Some(Batch {
            items: out,
            bytes: Vec::new(),
        })
    }

    /// The input's end: the pending tick, and the bytes read.
    fn end(&mut self, out: &mut Vec<Item>) {
        self.flush(out);
        out.push(Item::Progress(self.reader.offset()));
        self.done = true;
    }

    fn fatal(&mut self, e: ReplayError, out: &mut Vec<Item>) {
        out.push(Item::Fatal(e));
        self.done = true;
    }

    fn selected(&self, m: &RawMessage) -> bool {
        if self.opts.start.is_some_and(|s| m.log_time < s)
            || self.opts.end.is_some_and(|e| m.log_time > e)
        {
            return false;
        }
        match &self.opts.topics {
            Some(t) => t.iter().any(|t| *t == m.channel.topic),
            None => true,
        }
    }

    fn message(&mut self, m: RawMessage, out: &mut Vec<Item>) {
        self.tally.records.messages_read += 1;
        if !self.selected(&m) {
            self.tally.records.skipped += 1;
            return;
        }
        self.take(&m, out);
        out.push(Item::Copy(m));
    }

    /// Takes a selected message into the tick (or reports it).
    fn take(&mut self, m: &RawMessage, out: &mut Vec<Item>) {
        let role = match self.roles.get(&m.channel.id) {
            Some(r) => r.clone(),
            None => {
                let r = role(&m.channel);
                if let Role::Unknown = r {
                    diag(
                        out,
                        &m.channel.topic,
                        Some(m.log_time),
                        DiagnosticKind::UnknownTopic,
                        "topic not used by the replay (copied to the output as it is)".into(),
                    );
                }
                self.roles.insert(m.channel.id, r.clone());
                r
            }
        };
        let topic: &str = &m.channel.topic;
        let t = m.log_time;
        // count the record on its topic
        let records = &mut self.tally.records;
        match role {
            Role::Sensors => self.tally.samples += 1,
            Role::Pressures => records.pressures.0 += 1,
            Role::Markers => records.markers.0 += 1,
            Role::Truth => records.truth.0 += 1,
            Role::Unknown => {
                // the topic is copied into the map once, not per message
                match records.unknown_topics.get_mut(topic) {
                    Some(n) => *n += 1,
                    None => {
                        records.unknown_topics.insert(topic.to_owned(), 1);
                    }
                }
                return;
            }
            Role::Wrong(_) => {}
        }
        let is_sensors = topic == TOPIC_SENSORS;
        if let Role::Wrong(why) = &role {
            if is_sensors {
                self.tally.samples += 1;
                reject(out, t, DiagnosticKind::WrongSchema, why.clone());
            } else {
                self.reject_other(out, topic, t, DiagnosticKind::WrongSchema, why.clone());
            }
            return;
        }
        // order
        if let Some(last) = self.last_time {
            if t < last {
                let msg = format!(
                    "log time earlier than the record before ({} s)",
                    fmt_time(last)
                );
                if is_sensors {
                    reject(out, t, DiagnosticKind::OutOfOrder, msg);
                } else {
                    self.reject_other(out, topic, t, DiagnosticKind::OutOfOrder, msg);
                }
                return;
            }
        }
        if self.tick.as_ref().is_some_and(|k| k.time != t) {
            self.flush(out);
            if self.done {
                return;
            }
        }
        self.last_time = Some(t);
        let tick = self.tick.get_or_insert_with(|| Tick {
            time: t,
            ..Tick::default()
        });
        match role {
            Role::Sensors => {
                if let Some(prev) = self.last_seq {
                    if m.sequence > prev.wrapping_add(1) && prev < m.sequence {
                        let gap = (m.sequence - prev - 1) as u64;
                        self.tally.missing += gap;
                        // reported, not rejected: the sample itself is fine
                        diag(
                            out,
                            topic,
                            Some(t),
                            DiagnosticKind::Missing,
                            format!(
                                "{gap} samples missing before this one (sequence {prev} -> {})",
                                m.sequence
                            ),
                        );
                    }
                }
                self.last_seq = Some(m.sequence);
                match sensors(&m.channel.message_encoding, &m.data) {
                    Err((kind, msg)) => reject(out, t, kind, msg),
                    Ok(_) if tick.sensors.is_some() => reject(
                        out,
                        t,
                        DiagnosticKind::Duplicate,
                        "a second sample at the same log time".into(),
                    ),
                    Ok(s) => tick.sensors = Some(s),
                }
            }
            Role::Pressures => match decode::<PressuresMsg>(&m.channel.message_encoding, &m.data) {
                Ok(p) => {
                    if let Some(i) = p.pressures.iter().position(|x| !x.is_finite()) {
                        let msg = format!("pressure {} is not finite", i + 1);
                        self.reject_other(out, topic, t, DiagnosticKind::BadValue, msg);
                    } else {
                        tick.pressures = Some(p.pressures);
                    }
                }
                Err((k, msg)) => self.reject_other(out, topic, t, k, msg),
            },
            Role::Markers => match markers(&m.channel.message_encoding, &m.data) {
                Ok(mk) => tick.markers = Some(mk),
                Err((k, msg)) => self.reject_other(out, topic, t, k, msg),
            },
            Role::Truth => match decode::<TruthMsg>(&m.channel.message_encoding, &m.data) {
                Ok(q) => tick.truth = Some(q.state.into()),
                Err((k, msg)) => self.reject_other(out, topic, t, k, msg),
            },
            Role::Unknown | Role::Wrong(_) => {}
        }
    }

    /// The model's segment, its setup made (and sent on) at the first
    /// sample; `None` after a fatal item.
    fn segment(&mut self, out: &mut Vec<Item>) -> Option<Segment> {
        if let Some(s) = &self.setup {
            return Some(s.seg);
        }
        let made = (|| {
            let Some(model) = &self.model else {
                return Err(ReplayError::NoModel {
                    path: self.path.clone(),
                    attachment: ATTACHMENT_MODEL,
                });
            };
            let seg = model.to_segment().map_err(|error| ReplayError::Model {
                source_name: self.model_source.clone(),
                error,
            })?;
            let actuators = model
                .paths
                .iter()
                .filter(|p| p.actuator.is_some())
                .map(|p| p.name.clone())
                .collect();
            Ok(Setup {
                seg,
                actuators,
                estimator: self.opts.checked_estimator(Some(model))?,
                mechanics: self.opts.estimator.mechanics,
            })
        })();
        match made {
            Ok(s) => {
                let seg = s.seg;
                out.push(Item::Setup(Box::new(s.clone())));
                self.setup = Some(s);
                Some(seg)
            }
            Err(e) => {
                self.fatal(e, out);
                None
            }
        }
    }

    /// The pending tick as a sample, if it has one: its counts and values
    /// checked against the model.
    fn flush(&mut self, out: &mut Vec<Item>) {
        let Some(tick) = self.tick.take() else {
            return;
        };
        if let Some(p) = tick.pressures {
            self.held = Some(p);
        }
        let Some(sensors) = tick.sensors else {
            return;
        };
        let t = tick.time;
        let Some(seg) = self.segment(out) else {
            return;
        };
        let n = sensors.lengths.len();
        if n != seg.n_sensors() {
            let msg = format!("{n} sensor lengths, the model has {}", seg.n_sensors());
            reject(out, t, DiagnosticKind::BadValue, msg);
            return;
        }
        let mut s = Sample {
            time: t,
            n,
            lengths: [0.0; MAX_PATHS],
            valid: [false; MAX_PATHS],
            invalid: 0,
            pressures: None,
            markers: None,
            truth: tick.truth,
            estimate: None,
            predicted: None,
        };
        for (j, l) in sensors.lengths.iter().enumerate() {
            let v = l.is_some() && sensors.valid.as_ref().is_none_or(|f| f[j]);
            s.valid[j] = v;
            s.lengths[j] = if v { l.unwrap_or(0.0) } else { 0.0 };
            if !v {
                s.invalid += 1;
            }
        }
        let mut pressures = self.held.clone();
        if let Some(why) = pressures
            .as_deref()
            .and_then(|p| implausible_pressures(p, seg.max_pressure()))
        {
            let msg = format!("{why}: estimating without pressures");
            self.bad_pressures(out, t, msg);
            pressures = None;
        }
        if let Some(p) = pressures.as_ref().filter(|p| p.len() != seg.n_actuators()) {
            let msg = format!(
                "{} pressures, the model has {} actuators: estimating without pressures",
                p.len(),
                seg.n_actuators()
            );
            self.bad_pressures(out, t, msg);
            pressures = None;
        }
        s.pressures = pressures;
        s.markers = tick.markers;
        if let Some(why) = s
            .markers
            .as_ref()
            .and_then(|mk| implausible_positions(&mk.positions, &seg))
        {
            s.markers = None;
            self.tally.records.markers.1 += 1;
            diag(out, TOPIC_MARKERS, Some(t), DiagnosticKind::BadValue, why);
        }
        out.push(Item::Sample(Box::new(s)));
    }

    /// Held pressures that cannot be used: dropped until the next message.
    fn bad_pressures(&mut self, out: &mut Vec<Item>, t: u64, msg: String) {
        self.held = None;
        self.tally.records.pressures.1 += 1;
        diag(out, TOPIC_PRESSURES, Some(t), DiagnosticKind::BadValue, msg);
    }

    /// Records a bad record of a topic other than the sensors'.
    fn reject_other(
        &mut self,
        out: &mut Vec<Item>,
        topic: &str,
        t: u64,
        kind: DiagnosticKind,
        msg: String,
    ) {
        let r = &mut self.tally.records;
        match expected_input_schema(topic) {
            Some(SCHEMA_PRESSURES) => r.pressures.1 += 1,
            Some(SCHEMA_MARKERS) => r.markers.1 += 1,
            Some(SCHEMA_TRUTH) => r.truth.1 += 1,
            _ => {}
        }
        diag(out, topic, Some(t), kind, msg);
    }
}

/// A diagnostic item.
fn diag(
    out: &mut Vec<Item>,
    topic: &str,
    log_time: Option<u64>,
    kind: DiagnosticKind,
    message: String,
) {
    out.push(Item::Diagnostic(Diagnostic {
        topic: topic.into(),
        log_time,
        kind,
        message,
    }));
}

/// A rejected sample's item.
fn reject(out: &mut Vec<Item>, t: u64, kind: DiagnosticKind, message: String) {
    out.push(Item::Reject(Diagnostic {
        topic: TOPIC_SENSORS.into(),
        log_time: Some(t),
        kind,
        message,
    }));
}

/// A sensors message, checked: validity flags as many as lengths, valid
/// lengths finite and > 0.
fn sensors(encoding: &str, data: &[u8]) -> Result<SensorsMsg, (DiagnosticKind, String)> {
    let s = decode::<SensorsMsg>(encoding, data)?;
    if let Some(v) = &s.valid {
        if v.len() != s.lengths.len() {
            let msg = format!("{} lengths but {} validity flags", s.lengths.len(), v.len());
            return Err((DiagnosticKind::BadValue, msg));
        }
    }
    for (j, l) in s.lengths.iter().enumerate() {
        let valid = s.valid.as_ref().is_none_or(|v| v[j]);
        if let (Some(l), true) = (l, valid) {
            if !(l.is_finite() && *l > 0.0) {
                let msg = format!("sensor {}: length {l} m is not finite and > 0", j + 1);
                return Err((DiagnosticKind::BadValue, msg));
            }
        }
    }
    Ok(s)
}

/// A markers message, checked: in frame 0, a reference per position,
/// finite coordinates.
fn markers(encoding: &str, data: &[u8]) -> Result<MarkersMsg, (DiagnosticKind, String)> {
    let mk = decode::<MarkersMsg>(encoding, data)?;
    let finite = mk.reference.iter().flatten().all(|x| x.is_finite())
        && mk
            .positions
            .iter()
            .flatten()
            .flatten()
            .all(|x| x.is_finite());
    if mk.frame_id != FRAME_MOUNT {
        let msg = format!("frame_id {:?}, expected {FRAME_MOUNT}", mk.frame_id);
        Err((DiagnosticKind::BadValue, msg))
    } else if mk.reference.len() != mk.positions.len() {
        let msg = format!(
            "{} references but {} positions",
            mk.reference.len(),
            mk.positions.len()
        );
        Err((DiagnosticKind::BadValue, msg))
    } else if !finite {
        Err((DiagnosticKind::BadValue, "non-finite coordinate".into()))
    } else {
        Ok(mk)
    }
}

fn samples_in(items: &[Item]) -> usize {
    items
        .iter()
        .filter(|i| matches!(i, Item::Sample(_)))
        .count()
}
