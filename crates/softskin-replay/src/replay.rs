//! Replay: a log's samples through the estimator (and the mechanics
//! prediction from the logged pressures) into a new MCAP file.
//!
//! Samples: each `/skin/sensors` message is one sample. Messages are taken
//! in file order and grouped by log time: the pressures (`/skin/pressures`)
//! and markers (`/mocap/markers`) logged at the same time as a sample go
//! with it; pressures are held until the next pressures message (zero-order
//! hold); markers count only at the time they were logged.
//!
//! Bad records (bad JSON, wrong schema or encoding, wrong counts, NaN/inf or
//! non-positive lengths, a sample earlier than the one before, a second
//! sample at the same time, an estimate that did not converge) are reported
//! through the `on_diagnostic` callback with their topic and log time,
//! counted, written as `foxglove.Log` lines on `/softskin/log`, and the
//! replay goes on. Samples always reconcile: `input = output + rejected`.
//!
//! A file that cannot be read further (truncated, a broken record frame)
//! ends the run: the output is still finished (summary and footer) and
//! renamed, holds every result up to that point, and the summary says
//! `complete = false` with the reason.

use crate::error::ReplayError;
use crate::plausibility::{implausible_positions, implausible_pressures};
use crate::reader::{
    bad_chunk_text, read_attachment, read_summary, ChannelInfo, Event, LogReader, RawMessage,
};
use crate::schema::*;
use crate::summary::{
    fmt_time, EstimatorSummary, MarkerError, MarkerSummary, ReplaySummary, Setting, SettingSource,
    TruthSummary,
};
use crate::writer::{ChannelId, LogWriter, WriterOptions};
use nalgebra::Point3;
use softskin_core::estimate::{EstimateError, Estimator, Measurement, Settings as EstSettings};
use softskin_core::kinematics::{body_frame, top_cap_pose, top_points};
use softskin_core::mechanics::solve_near;
use softskin_core::{Segment, State, MAX_PATHS};
use softskin_files::{check_output, Overwrite};
use softskin_model::{EstimatorFile, ModelFile};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Options of a replay.
#[derive(Clone, Debug)]
pub struct ReplayOptions {
    /// A model (preset name or file) that overrides the log's.
    pub model: Option<String>,
    /// Input topics to read (`None`: all); others are skipped, not copied.
    pub topics: Option<Vec<String>>,
    /// First log time to read (ns, inclusive).
    pub start: Option<u64>,
    /// Last log time to read (ns, inclusive).
    pub end: Option<u64>,
    /// The estimator's base settings (default: [`EstSettings::default()`]).
    /// The model's `[estimator]` section, when it has one, replaces the
    /// keys it sets; what the section has no key for (`tracking`, `loss`,
    /// `rank_tolerance`, `solver`, `mechanics`) is used as it is here
    /// (`tracking = false` makes every sample stand alone, a cold start).
    /// To win over the model's section, give a value in
    /// [`ReplayOptions::estimator_overrides`] (or use
    /// [`ReplayOptions::with_exact_estimator`]).
    pub estimator: EstSettings,
    /// Explicit estimator values that win over the model's `[estimator]`
    /// section (the CLI's `--sensor-noise`, `--model-error`, ...); `None`
    /// keys leave the model's value, else the base's ([`Self::estimator`]).
    ///
    /// The settings used are therefore, key by key: the override, else the
    /// model's `[estimator]` value, else `estimator`'s (the default unless
    /// the caller changed it); [`ReplayOptions::estimator_settings`]
    /// computes them, and the summary says which was taken
    /// ([`ReplaySummary::estimator`]). The model is the one replay uses:
    /// `model` when given, else the log's `model.toml` attachment.
    pub estimator_overrides: EstimatorFile,
    /// Rate (Hz of log time) of the 3-D view: `/softskin/body` scene
    /// updates and `/tf` transforms (the state, prediction and tip pose are
    /// written for every sample); 0: every sample.
    pub body_rate: f64,
    /// Output compression and chunk size.
    pub writer: WriterOptions,
    /// Whether an existing output is replaced (the CLI's `--force`); the
    /// input itself, a device or a folder is never replaced
    /// ([`softskin_files::check_output`]).
    pub overwrite: Overwrite,
    /// Threads of the replay's pipeline (reading, estimation, prediction,
    /// writing); 0: one per core. The output's bytes do not depend on it.
    pub threads: usize,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        Self {
            model: None,
            topics: None,
            start: None,
            end: None,
            estimator: EstSettings::default(),
            estimator_overrides: EstimatorFile::default(),
            body_rate: 30.0,
            writer: WriterOptions::default(),
            overwrite: Overwrite::Refuse,
            threads: 0,
        }
    }
}

impl ReplayOptions {
    /// These options with the estimator's settings exactly `s`, whatever
    /// the model's `[estimator]` section says (every key of the section
    /// given as an override; the rest of `s` as the base).
    pub fn with_exact_estimator(mut self, s: EstSettings) -> Self {
        self.estimator = s;
        self.estimator_overrides = EstimatorFile::from_settings(&s);
        self
    }

    /// The estimator's settings for a replay with `model` (the model
    /// replay uses, `None` when there is none): key by key, the override
    /// ([`Self::estimator_overrides`]), else the model's `[estimator]`
    /// value, else the base's ([`Self::estimator`]); with where each came
    /// from. Not checked here ([`EstSettings::validate`]).
    pub fn estimator_settings(&self, model: Option<&ModelFile>) -> (EstSettings, EstimatorSummary) {
        let section = model.and_then(|m| m.estimator.as_ref());
        let over = &self.estimator_overrides;
        let base = &self.estimator;
        let mut s = *base;
        if let Some(e) = section {
            s = e.apply(s);
        }
        s = over.apply(s);
        let d = EstSettings::default();
        let in_model = |has: fn(&EstimatorFile) -> bool| section.is_some_and(has);
        fn pick<T: PartialEq + Copy>(
            value: T,
            overridden: bool,
            in_model: bool,
            base: T,
            default: T,
        ) -> Setting<T> {
            let source = if overridden {
                SettingSource::Option
            } else if in_model {
                SettingSource::Model
            } else if base != default {
                SettingSource::Option
            } else {
                SettingSource::Default
            };
            Setting { value, source }
        }
        let four = |m: &Option<Vec<f64>>| m.as_ref().is_some_and(|m| m.len() == 4);
        // a key of the section: overridden, in the model, the base's
        macro_rules! key {
            ($f:ident) => {
                pick(
                    s.$f,
                    over.$f.is_some(),
                    in_model(|e| e.$f.is_some()),
                    base.$f,
                    d.$f,
                )
            };
        }
        let summary = EstimatorSummary {
            sensor_noise: key!(sensor_noise),
            pressure_noise: key!(pressure_noise),
            pressure_walk: key!(pressure_walk),
            model_error: pick(
                s.model_error,
                four(&over.model_error),
                section.is_some_and(|e| four(&e.model_error)),
                base.model_error,
                d.model_error,
            ),
            model_error_ticks: key!(model_error_ticks),
            model_error_pressure: key!(model_error_pressure),
            tracking: pick(s.tracking, false, false, base.tracking, d.tracking),
            fault_window: key!(fault_window),
            fault_chi2: key!(fault_chi2),
            drift_chi2: key!(drift_chi2),
            readmit_chi2: key!(readmit_chi2),
            consistency_limit: key!(consistency_limit),
        };
        (s, summary)
    }

    /// The estimator's settings for `model`, checked: an error names the
    /// field (an override's `model_error` of other than 4 values too).
    fn checked_estimator(&self, model: Option<&ModelFile>) -> Result<EstSettings, ReplayError> {
        if let Some(m) = &self.estimator_overrides.model_error {
            if m.len() != 4 {
                return Err(ReplayError::Options(format!(
                    "estimator override model_error: must have 4 values (kx, ky, lambda, alpha_max), got {}",
                    m.len()
                )));
            }
        }
        let (s, _) = self.estimator_settings(model);
        s.validate()
            .map_err(|e| ReplayError::Options(e.to_string()))?;
        Ok(s)
    }
}

/// What kind of bad record a diagnostic is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub enum DiagnosticKind {
    /// Not valid JSON of the expected message.
    BadMessage,
    /// The channel's schema or encoding is not the format's.
    WrongSchema,
    /// A value out of range (NaN/inf, non-positive length, wrong count).
    BadValue,
    /// Earlier than a record read before it.
    OutOfOrder,
    /// A second sample at the same log time.
    Duplicate,
    /// Samples the sequence numbers say are missing.
    Missing,
    /// A topic the replay does not use.
    UnknownTopic,
    /// The estimator gave no estimate.
    Estimator,
    /// An undecodable chunk or record.
    Damaged,
    /// The model given in place of the log's describes another skin.
    ModelMismatch,
}

impl DiagnosticKind {
    /// The reason's key in the summary.
    pub fn key(self) -> &'static str {
        match self {
            DiagnosticKind::BadMessage => "bad message",
            DiagnosticKind::WrongSchema => "wrong schema",
            DiagnosticKind::BadValue => "bad value",
            DiagnosticKind::OutOfOrder => "out of order",
            DiagnosticKind::Duplicate => "duplicate",
            DiagnosticKind::Missing => "missing",
            DiagnosticKind::UnknownTopic => "unknown topic",
            DiagnosticKind::Estimator => "not converged",
            DiagnosticKind::Damaged => "damaged",
            DiagnosticKind::ModelMismatch => "model mismatch",
        }
    }
}

/// A bad record, reported with its topic and log time.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Diagnostic {
    /// Topic ("" when unknown, e.g. a damaged chunk).
    pub topic: String,
    /// Log time (ns), when known.
    pub log_time: Option<u64>,
    /// The kind.
    pub kind: DiagnosticKind,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self
            .log_time
            .map(|t| format!(" at {} s", fmt_time(t)))
            .unwrap_or_default();
        let topic = if self.topic.is_empty() {
            "(file)"
        } else {
            &self.topic
        };
        write!(f, "{topic}{t}: {}: {}", self.kind.key(), self.message)
    }
}

/// The model to replay with: from `--model`, or the log's attachment.
fn model_from_options(name: &str) -> Result<ModelFile, ReplayError> {
    softskin_model::load(name).map_err(|error| ReplayError::Model {
        source_name: format!("--model {name}"),
        error,
    })
}

/// `foxglove.Log` levels used by the replay.
const LOG_WARNING: fox::log::Level = fox::log::Level::Warning;
const LOG_ERROR: fox::log::Level = fox::log::Level::Error;

/// How two models' skins differ in layout (number of paths, or where a path
/// runs: its azimuth at the base and the top), `None` when they agree. A
/// calibrated model of the same skin agrees; a twisting skin's model for a
/// parallel skin's log does not.
fn layout_mismatch(given: &ModelFile, log: &ModelFile) -> Option<String> {
    let (Ok(a), Ok(b)) = (given.to_segment(), log.to_segment()) else {
        return None;
    };
    if a.n_paths() != b.n_paths() {
        return Some(format!("{} paths, the log's {}", a.n_paths(), b.n_paths()));
    }
    let (la, lb) = (a.body().length, b.body().length);
    for (k, (pa, pb)) in a.paths().zip(b.paths()).enumerate() {
        let ends_a = [pa.azimuth(0.0), pa.azimuth(la)];
        let ends_b = [pb.azimuth(0.0), pb.azimuth(lb)];
        if ends_a
            .iter()
            .zip(ends_b.iter())
            .any(|(x, y)| (x - y).abs() > 1e-3)
        {
            return Some(format!(
                "path {} runs from {:.1} to {:.1} deg, the log's from {:.1} to {:.1} deg",
                k + 1,
                ends_a[0].to_degrees(),
                ends_a[1].to_degrees(),
                ends_b[0].to_degrees(),
                ends_b[1].to_degrees()
            ));
        }
    }
    None
}

fn model_from_bytes(bytes: &[u8]) -> Result<ModelFile, ReplayError> {
    let text = String::from_utf8_lossy(bytes);
    ModelFile::from_toml_str(&text).map_err(|error| ReplayError::Model {
        source_name: format!("attachment {ATTACHMENT_MODEL}"),
        error,
    })
}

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
    let ok = ch.message_encoding == MESSAGE_ENCODING
        && schema.is_some_and(|s| s.name == expected && s.encoding == SCHEMA_ENCODING);
    if !ok {
        return Role::Wrong(format!(
            "channel has schema {:?} ({}) and message encoding {:?}; expected {expected} ({SCHEMA_ENCODING}), {MESSAGE_ENCODING}",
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

/// A parse error of a JSON payload, saying so when the writer put NaN or
/// Infinity in it (JSON has no such numbers: Python's `json` writes them).
fn json_error(data: &[u8], e: serde_json::Error) -> (DiagnosticKind, String) {
    let text = String::from_utf8_lossy(data);
    if text.contains("NaN") || text.contains("Infinity") {
        (
            DiagnosticKind::BadValue,
            "non-finite number (NaN or Infinity) in the message".into(),
        )
    } else {
        (
            DiagnosticKind::BadMessage,
            format!("not a valid message: {e}"),
        )
    }
}

/// One log time's inputs.
#[derive(Default)]
struct Tick {
    time: u64,
    sensors: Option<(SensorsMsg, u64)>,
    pressures: Option<Vec<f64>>,
    markers: Option<MarkersMsg>,
    truth: Option<State>,
}

/// Accumulates eq. 20 per group.
#[derive(Default)]
struct ErrAcc {
    n: u64,
    sum: f64,
    groups: BTreeMap<String, (u64, f64)>,
}

impl ErrAcc {
    fn add(&mut self, group: &str, d: f64) {
        self.n += 1;
        self.sum += d;
        let g = self.groups.entry(group.to_string()).or_default();
        g.0 += 1;
        g.1 += d;
    }
    fn finish(&self, l_max: f64) -> MarkerError {
        let norm = |n: u64, s: f64| {
            if n > 0 && l_max > 0.0 {
                Some(s / n as f64 / l_max)
            } else {
                None
            }
        };
        MarkerError {
            samples: self.n,
            mean_distance: if self.n > 0 {
                self.sum / self.n as f64
            } else {
                0.0
            },
            overall: norm(self.n, self.sum),
            per_actuator: self
                .groups
                .iter()
                .filter_map(|(k, (n, s))| norm(*n, *s).map(|v| (k.clone(), v)))
                .collect(),
        }
    }
}

struct Outputs {
    state: ChannelId,
    predicted: ChannelId,
    tip: ChannelId,
    body: ChannelId,
    tf: ChannelId,
    log: ChannelId,
}

/// The running replay.
struct Run<'a> {
    opts: &'a ReplayOptions,
    w: LogWriter,
    out: Outputs,
    copies: HashMap<u16, ChannelId>,
    roles: HashMap<u16, Role>,
    est: Option<(Estimator, Segment, Vec<String>)>,
    model_source: String,
    model: Option<ModelFile>,
    held: Option<Vec<f64>>,
    tick: Option<Tick>,
    last_time: Option<u64>,
    last_sample_time: Option<u64>,
    last_seq: Option<u32>,
    summary: ReplaySummary,
    iter_sum: u64,
    eval_sum: u64,
    /// Evaluations and count of the mechanics predictions.
    pred_eval_sum: (u64, u64),
    rest: HashMap<usize, Point3<f64>>,
    l_max: f64,
    err_est: ErrAcc,
    err_pred: ErrAcc,
    truth: Option<TruthSummary>,
    next_body: u64,
    /// The last prediction's equilibrium (its state and sensitivity start the next).
    warm_pred: Option<softskin_core::mechanics::Equilibrium>,
    pred_memory: Option<softskin_core::sensor::SensorMemory>,
    pts: Vec<Point3<f64>>,
    on_diag: &'a mut dyn FnMut(&Diagnostic),
    input: PathBuf,
}

impl Run<'_> {
    fn diag(&mut self, topic: &str, log_time: Option<u64>, kind: DiagnosticKind, message: String) {
        let d = Diagnostic {
            topic: topic.into(),
            log_time,
            kind,
            message,
        };
        (self.on_diag)(&d);
        self.summary.diagnostics += 1;
        self.log_line(log_time.unwrap_or(0), LOG_WARNING, &d.to_string());
    }

    /// A `foxglove.Log` line on `/softskin/log` at log time `t` (ns).
    fn log_line(&mut self, t: u64, level: fox::log::Level, message: &str) {
        let _ = self.w.write_foxglove(
            self.out.log,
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

    fn reject_sample(&mut self, t: u64, kind: DiagnosticKind, message: String) {
        self.summary.samples.rejected += 1;
        *self
            .summary
            .samples
            .rejected_by_reason
            .entry(kind.key().into())
            .or_default() += 1;
        self.diag(TOPIC_SENSORS, Some(t), kind, message);
    }

    fn selected(&self, m: &RawMessage) -> bool {
        if let Some(s) = self.opts.start {
            if m.log_time < s {
                return false;
            }
        }
        if let Some(e) = self.opts.end {
            if m.log_time > e {
                return false;
            }
        }
        match &self.opts.topics {
            Some(t) => t.iter().any(|t| *t == m.channel.topic),
            None => true,
        }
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
        self.summary.records.copied += 1;
        Ok(())
    }

    fn ensure_estimator(&mut self) -> Result<(), ReplayError> {
        if self.est.is_some() {
            return Ok(());
        }
        let Some(model) = &self.model else {
            return Err(ReplayError::NoModel {
                path: self.input.clone(),
                attachment: ATTACHMENT_MODEL,
            });
        };
        let seg = model.to_segment().map_err(|error| ReplayError::Model {
            source_name: self.model_source.clone(),
            error,
        })?;
        let names: Vec<String> = model
            .paths
            .iter()
            .filter(|p| p.actuator.is_some())
            .map(|p| p.name.clone())
            .collect();
        let settings = self.opts.checked_estimator(Some(model))?;
        let est = Estimator::new(seg, settings)
            .map_err(|e| ReplayError::Setup(format!("estimator: {e}")))?;
        self.pred_memory = Some(seg.initial_memory());
        self.est = Some((est, seg, names));
        Ok(())
    }

    fn message(&mut self, m: RawMessage) -> Result<(), ReplayError> {
        self.summary.records.messages_read += 1;
        if !self.selected(&m) {
            self.summary.records.skipped += 1;
            return Ok(());
        }
        self.copy(&m)?;
        let role = match self.roles.get(&m.channel.id) {
            Some(r) => r.clone(),
            None => {
                let r = role(&m.channel);
                if let Role::Unknown = r {
                    self.diag(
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
        // the channel outlives `m` (moved into `sensors_msg`): one reference
        // count instead of a copy of the topic per message
        let channel = Arc::clone(&m.channel);
        let topic: &str = &channel.topic;
        let t = m.log_time;
        // count the record on its topic
        match role {
            Role::Sensors => self.summary.samples.input += 1,
            Role::Pressures => self.summary.records.pressures.0 += 1,
            Role::Markers => self.summary.records.markers.0 += 1,
            Role::Truth => self.summary.records.truth.0 += 1,
            Role::Unknown => {
                // the topic is copied into the map once, not per message
                let counts = &mut self.summary.records.unknown_topics;
                match counts.get_mut(topic) {
                    Some(n) => *n += 1,
                    None => {
                        counts.insert(topic.to_owned(), 1);
                    }
                }
                return Ok(());
            }
            Role::Wrong(_) => {}
        }
        let reject_other = |run: &mut Self, kind: DiagnosticKind, msg: String| {
            match expected_input_schema(topic) {
                Some(SCHEMA_PRESSURES) => run.summary.records.pressures.1 += 1,
                Some(SCHEMA_MARKERS) => run.summary.records.markers.1 += 1,
                Some(SCHEMA_TRUTH) => run.summary.records.truth.1 += 1,
                _ => {}
            }
            run.diag(topic, Some(t), kind, msg);
        };
        let is_sensors = topic == TOPIC_SENSORS;
        if let Role::Wrong(why) = &role {
            if is_sensors {
                self.summary.samples.input += 1;
                self.reject_sample(t, DiagnosticKind::WrongSchema, why.clone());
            } else {
                reject_other(self, DiagnosticKind::WrongSchema, why.clone());
            }
            return Ok(());
        }
        // order
        if let Some(last) = self.last_time {
            if t < last {
                let msg = format!(
                    "log time earlier than the record before ({} s)",
                    fmt_time(last)
                );
                if is_sensors {
                    self.reject_sample(t, DiagnosticKind::OutOfOrder, msg);
                } else {
                    reject_other(self, DiagnosticKind::OutOfOrder, msg);
                }
                return Ok(());
            }
        }
        if self.tick.as_ref().is_some_and(|k| k.time != t) {
            self.flush()?;
        }
        self.last_time = Some(t);
        if self.tick.is_none() {
            self.tick = Some(Tick {
                time: t,
                ..Tick::default()
            });
        }
        match role {
            Role::Sensors => {
                if let Some(prev) = self.last_seq {
                    if m.sequence > prev.wrapping_add(1) && prev < m.sequence {
                        let gap = (m.sequence - prev - 1) as u64;
                        self.summary.samples.missing += gap;
                        // reported, not rejected: the sample itself is fine
                        self.diag(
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
                self.sensors_msg(m, t)
            }
            Role::Pressures => {
                match serde_json::from_slice::<PressuresMsg>(&m.data) {
                    Ok(p) => {
                        if let Some(i) = p.pressures.iter().position(|x| !x.is_finite()) {
                            reject_other(
                                self,
                                DiagnosticKind::BadValue,
                                format!("pressure {} is not finite", i + 1),
                            );
                        } else if let Some(k) = self.tick.as_mut() {
                            k.pressures = Some(p.pressures);
                        }
                    }
                    Err(e) => {
                        let (k, msg) = json_error(&m.data, e);
                        reject_other(self, k, msg);
                    }
                }
                Ok(())
            }
            Role::Markers => {
                match serde_json::from_slice::<MarkersMsg>(&m.data) {
                    Ok(mk) => {
                        let finite = mk.reference.iter().flatten().all(|x| x.is_finite())
                            && mk
                                .positions
                                .iter()
                                .flatten()
                                .flatten()
                                .all(|x| x.is_finite());
                        if mk.frame_id != FRAME_MOUNT {
                            let msg = format!("frame_id {:?}, expected {FRAME_MOUNT}", mk.frame_id);
                            reject_other(self, DiagnosticKind::BadValue, msg);
                        } else if mk.reference.len() != mk.positions.len() {
                            let msg = format!(
                                "{} references but {} positions",
                                mk.reference.len(),
                                mk.positions.len()
                            );
                            reject_other(self, DiagnosticKind::BadValue, msg);
                        } else if !finite {
                            reject_other(
                                self,
                                DiagnosticKind::BadValue,
                                "non-finite coordinate".into(),
                            );
                        } else if let Some(k) = self.tick.as_mut() {
                            k.markers = Some(mk);
                        }
                    }
                    Err(e) => {
                        let (k, msg) = json_error(&m.data, e);
                        reject_other(self, k, msg);
                    }
                }
                Ok(())
            }
            Role::Truth => {
                match serde_json::from_slice::<TruthMsg>(&m.data) {
                    Ok(q) => {
                        if let Some(k) = self.tick.as_mut() {
                            k.truth = Some(q.state.into());
                        }
                    }
                    Err(e) => {
                        let (k, msg) = json_error(&m.data, e);
                        reject_other(self, k, msg);
                    }
                }
                Ok(())
            }
            Role::Unknown | Role::Wrong(_) => Ok(()),
        }
    }

    fn sensors_msg(&mut self, m: RawMessage, t: u64) -> Result<(), ReplayError> {
        let parsed = match serde_json::from_slice::<SensorsMsg>(&m.data) {
            Ok(s) => s,
            Err(e) => {
                let (k, msg) = json_error(&m.data, e);
                self.reject_sample(t, k, msg);
                return Ok(());
            }
        };
        if let Some(v) = &parsed.valid {
            if v.len() != parsed.lengths.len() {
                self.reject_sample(
                    t,
                    DiagnosticKind::BadValue,
                    format!(
                        "{} lengths but {} validity flags",
                        parsed.lengths.len(),
                        v.len()
                    ),
                );
                return Ok(());
            }
        }
        for (j, l) in parsed.lengths.iter().enumerate() {
            let valid = parsed.valid.as_ref().is_none_or(|v| v[j]);
            if let (Some(l), true) = (l, valid) {
                if !(l.is_finite() && *l > 0.0) {
                    self.reject_sample(
                        t,
                        DiagnosticKind::BadValue,
                        format!("sensor {}: length {l} m is not finite and > 0", j + 1),
                    );
                    return Ok(());
                }
            }
        }
        let Some(tick) = self.tick.as_mut() else {
            return Ok(());
        };
        if tick.sensors.is_some() {
            self.reject_sample(
                t,
                DiagnosticKind::Duplicate,
                "a second sample at the same log time".into(),
            );
            return Ok(());
        }
        tick.sensors = Some((parsed, t));
        Ok(())
    }

    /// Estimates the pending tick, if it has a sample.
    fn flush(&mut self) -> Result<(), ReplayError> {
        let Some(tick) = self.tick.take() else {
            return Ok(());
        };
        if let Some(p) = tick.pressures {
            self.held = Some(p);
        }
        let Some((sensors, t)) = tick.sensors else {
            return Ok(());
        };
        self.ensure_estimator()?;
        let Some(seg) = self.est.as_ref().map(|e| e.1) else {
            return Ok(());
        };
        let n = sensors.lengths.len();
        let mut lengths = [0.0; MAX_PATHS];
        let mut valid = [false; MAX_PATHS];
        let mut invalid = 0;
        if n <= MAX_PATHS {
            for (j, l) in sensors.lengths.iter().enumerate() {
                let v = l.is_some() && sensors.valid.as_ref().is_none_or(|f| f[j]);
                valid[j] = v;
                lengths[j] = if v { l.unwrap_or(0.0) } else { 0.0 };
                if !v {
                    invalid += 1;
                }
            }
        }
        if n != seg.n_sensors() {
            let msg = format!("{n} sensor lengths, the model has {}", seg.n_sensors());
            self.reject_sample(t, DiagnosticKind::BadValue, msg);
            return Ok(());
        }
        let mut pressures = self.held.clone();
        if let Some(why) = pressures
            .as_deref()
            .and_then(|p| implausible_pressures(p, seg.max_pressure()))
        {
            self.held = None;
            pressures = None;
            self.summary.records.pressures.1 += 1;
            let msg = format!("{why}: estimating without pressures");
            self.diag(TOPIC_PRESSURES, Some(t), DiagnosticKind::BadValue, msg);
        }
        if pressures
            .as_ref()
            .is_some_and(|p| p.len() != seg.n_actuators())
        {
            let msg = format!(
                "{} pressures, the model has {} actuators: estimating without pressures",
                pressures.as_ref().map_or(0, |p| p.len()),
                seg.n_actuators()
            );
            self.held = None;
            pressures = None;
            self.summary.records.pressures.1 += 1;
            self.diag(TOPIC_PRESSURES, Some(t), DiagnosticKind::BadValue, msg);
        }
        let Some((est, _, _)) = self.est.as_mut() else {
            return Ok(());
        };
        let m = Measurement {
            lengths: &lengths[..n],
            valid: Some(&valid[..n]),
            pressures: pressures.as_deref(),
        };
        let e = match est.estimate(&m) {
            Ok(e) => e,
            Err(err) => {
                if matches!(err, EstimateError::NotConverged { .. }) {
                    self.summary.solver.non_converged += 1;
                    // the next tick starts cold rather than from a failed one
                    est.reset();
                }
                self.reject_sample(t, DiagnosticKind::Estimator, err.to_string());
                return Ok(());
            }
        };
        self.summary.samples.invalid_readings += invalid;
        // The mechanics prediction: an open-loop equilibrium under the logged
        // pressures, warm from the last one, with its own sensor memory
        // (committed from its own equilibria). The estimator's prior is not
        // used for it: on warm ticks that is one Newton step, not an equilibrium.
        let mut predicted = None;
        if let Some(p) = &pressures {
            let mem = self.pred_memory.unwrap_or_else(|| seg.initial_memory());
            // warm: the last equilibrium moved to first order in the
            // pressure change (off by its square), or the last one itself
            // after a large change
            let warm = self.warm_pred.as_ref().map(|eq| {
                let dp = p
                    .iter()
                    .zip(eq.pressures.iter())
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                if dp <= EXTRAPOLATION_RANGE * seg.max_pressure() {
                    eq.extrapolate(p).unwrap_or(eq.state)
                } else {
                    eq.state
                }
            });
            let near = self.warm_pred.as_ref().map(|eq| &eq.paths);
            match solve_near(
                &seg,
                p,
                &mem,
                warm.as_ref(),
                near,
                &self.opts.estimator.mechanics,
            ) {
                Ok(eq) => {
                    self.pred_eval_sum.0 += eq.report.evaluations as u64;
                    self.pred_eval_sum.1 += 1;
                    self.pred_memory = Some(eq.commit(&seg, &mem));
                    self.warm_pred = Some(eq);
                    predicted = Some(eq.state);
                }
                Err(_) => self.warm_pred = None,
            }
        }
        if pressures.is_some() && predicted.is_none() {
            self.summary.solver.prediction_failed += 1;
        }
        self.summary.samples.output += 1;
        self.iter_sum += e.report.iterations as u64;
        self.eval_sum += e.report.evaluations as u64;
        self.summary.solver.max_iterations =
            self.summary.solver.max_iterations.max(e.report.iterations);

        // markers: eq. 20
        let group = match &pressures {
            Some(p) => {
                let (i, pm) = p
                    .iter()
                    .enumerate()
                    .fold((0, 0.0), |a, (i, &x)| if x > a.1 { (i, x) } else { a });
                if pm > 0.0 {
                    let names = self.est.as_ref().map(|e| &e.2);
                    names
                        .and_then(|n| n.get(i).cloned())
                        .unwrap_or_else(|| (i + 1).to_string())
                } else {
                    "rest".into()
                }
            }
            None => "unknown".into(),
        };
        let mut err_e = None;
        let mut err_p = None;
        let mut markers = tick.markers;
        if let Some(why) = markers
            .as_ref()
            .and_then(|mk| implausible_positions(&mk.positions, &seg))
        {
            markers = None;
            self.summary.records.markers.1 += 1;
            self.diag(TOPIC_MARKERS, Some(t), DiagnosticKind::BadValue, why);
        }
        if let Some(mk) = &markers {
            let mut tracked = Vec::new();
            let mut refs = Vec::new();
            for (i, (r, p)) in mk.reference.iter().zip(mk.positions.iter()).enumerate() {
                if let Some(p) = p {
                    let p = Point3::new(p[0], p[1], p[2]);
                    let rest = *self.rest.entry(i).or_insert(p);
                    self.l_max = self.l_max.max((p - rest).norm());
                    tracked.push(p);
                    refs.push(*r);
                }
            }
            if !tracked.is_empty() {
                let mean = |q: &State, pts: &mut Vec<Point3<f64>>| {
                    pts.resize(refs.len(), Point3::origin());
                    top_points(&seg, q, &refs, pts);
                    pts.iter()
                        .zip(tracked.iter())
                        .map(|(a, b)| (a - b).norm())
                        .sum::<f64>()
                        / tracked.len() as f64
                };
                let mut pts = std::mem::take(&mut self.pts);
                let d = mean(&e.state, &mut pts);
                self.err_est.add(&group, d);
                err_e = Some(d);
                if let Some(q) = &predicted {
                    let d = mean(q, &mut pts);
                    self.err_pred.add(&group, d);
                    err_p = Some(d);
                }
                self.pts = pts;
            }
        }
        if let Some(truth) = tick.truth {
            let ts = self.truth.get_or_insert_with(TruthSummary::default);
            ts.samples += 1;
            let a = e.state.to_array();
            let b = truth.to_array();
            for i in 0..4 {
                ts.estimate_max_abs_error[i] =
                    ts.estimate_max_abs_error[i].max((a[i] - b[i]).abs());
                if let Some(p) = &predicted {
                    let p = p.to_array();
                    ts.predicted_max_abs_error[i] =
                        ts.predicted_max_abs_error[i].max((p[i] - b[i]).abs());
                }
            }
        }

        // outputs
        let ts = Time::from_ns(t);
        let ns = e.n_sensors;
        let cov = e.covariance;
        let finite = |x: f64| if x.is_finite() { Some(x) } else { None };
        let std = [0, 1, 2, 3].map(|i| finite(cov[(i, i)].max(0.0).sqrt()));
        let mut covariance = Vec::with_capacity(16);
        for r in 0..4 {
            for c in 0..4 {
                covariance.push(finite(cov[(r, c)]));
            }
        }
        let msg = EstimateMsg {
            timestamp: ts,
            state: e.state.into(),
            std,
            covariance,
            data_rank: e.data_rank,
            weights: e.weights[..ns].to_vec(),
            flagged: (0..ns).map(|j| e.is_flagged(j)).collect(),
            residuals: e.residuals[..ns].iter().map(|&r| finite(r)).collect(),
            modelled_lengths: e.modelled_lengths[..ns].to_vec(),
            solver: SolverMsg {
                status: format!("{:?}", e.report.status),
                converged: e.report.converged(),
                iterations: e.report.iterations,
                evaluations: e.report.evaluations,
                final_cost: e.report.final_cost,
            },
            marker_error: err_e,
        };
        self.w.write_json(self.out.state, t, &msg)?;
        let pose = top_cap_pose(&seg, &e.state);
        if let (Some(q), Some(p)) = (&predicted, &pressures) {
            self.w.write_json(
                self.out.predicted,
                t,
                &PredictionMsg {
                    timestamp: ts,
                    state: (*q).into(),
                    pressures: p.clone(),
                    marker_error: err_p,
                },
            )?;
        }
        let tip = crate::schema::pose(&pose);
        self.w.write_foxglove(
            self.out.tip,
            t,
            &fox::PoseInFrame {
                timestamp: Some(ts.into()),
                frame_id: FRAME_MOUNT.into(),
                pose: Some(tip),
            },
        )?;
        // the 3-D view (transforms and scene) at the view rate
        if t >= self.next_body {
            let transform = |child: &str, p: fox::Pose| fox::FrameTransform {
                timestamp: Some(ts.into()),
                parent_frame_id: FRAME_MOUNT.into(),
                child_frame_id: child.into(),
                translation: p.position,
                rotation: p.orientation,
            };
            let mut transforms = vec![transform(FRAME_TOP_CAP, tip)];
            if let Some(q) = &predicted {
                let pp = crate::schema::pose(&top_cap_pose(&seg, q));
                transforms.push(transform(FRAME_TOP_CAP_PREDICTED, pp));
            }
            self.w
                .write_foxglove(self.out.tf, t, &fox::FrameTransforms { transforms })?;
            let scene = scene(&seg, ts, &e.state, predicted.as_ref(), markers.as_ref());
            self.w.write_foxglove(self.out.body, t, &scene)?;
            self.next_body = if self.opts.body_rate > 0.0 {
                t + (1e9 / self.opts.body_rate) as u64
            } else {
                t
            };
        }
        self.last_sample_time = Some(t);
        Ok(())
    }
}

const BODY_POINTS: usize = 11;

/// Largest pressure change between samples, as a fraction of `P_max`, over
/// which the prediction starts from the last equilibrium extrapolated to
/// first order ([`softskin_core::mechanics::Equilibrium::extrapolate`]).
const EXTRAPOLATION_RANGE: f64 = 0.1;

fn line(
    points: Vec<fox::Point3>,
    color: fox::Color,
    thickness: f64,
    kind: fox::line_primitive::Type,
) -> fox::LinePrimitive {
    fox::LinePrimitive {
        r#type: kind as i32,
        pose: Some(identity_pose()),
        thickness,
        scale_invariant: false,
        points,
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn body_lines(
    seg: &Segment,
    q: &State,
    center: fox::Color,
    skin: fox::Color,
) -> Vec<fox::LinePrimitive> {
    use fox::line_primitive::Type;
    let l = seg.body().length;
    let s_at = |i: usize| l * i as f64 / (BODY_POINTS - 1) as f64;
    let np = seg.n_paths();
    let mut lines = Vec::with_capacity(1 + np + 1);
    let mut center_pts = Vec::with_capacity(BODY_POINTS);
    let mut skin_pts: [Vec<fox::Point3>; MAX_PATHS] = Default::default();
    // one frame per station, shared by the centerline and every path: the
    // points of `body_point` (eq. 19) without building the frame 1 + n times
    for i in 0..BODY_POINTS {
        let s = s_at(i);
        let frame = body_frame(seg, q, s);
        center_pts.push(point3(&(frame * Point3::origin())));
        for (p, pts) in seg.paths().zip(skin_pts.iter_mut()) {
            let a = p.azimuth(s);
            let (sn, cs) = a.sin_cos();
            pts.push(point3(
                &(frame * Point3::new(p.radius * cs, p.radius * sn, 0.0)),
            ));
        }
    }
    lines.push(line(center_pts, center, 0.002, Type::LineStrip));
    for pts in skin_pts.into_iter().take(np) {
        lines.push(line(pts, skin, 0.001, Type::LineStrip));
    }
    // the top cap's rim
    let pose = top_cap_pose(seg, q);
    let r = seg.body().radius;
    let rim: Vec<fox::Point3> = (0..16)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / 16.0;
            point3(&(pose * Point3::new(r * a.cos(), r * a.sin(), 0.0)))
        })
        .collect();
    lines.push(line(rim, center, 0.001, Type::LineLoop));
    lines
}

fn entity(
    ts: Time,
    id: &str,
    lines: Vec<fox::LinePrimitive>,
    spheres: Vec<fox::SpherePrimitive>,
) -> fox::SceneEntity {
    fox::SceneEntity {
        timestamp: Some(ts.into()),
        frame_id: FRAME_MOUNT.into(),
        id: id.into(),
        // zero: until replaced
        lifetime: Some(fox::Duration::default()),
        frame_locked: false,
        spheres,
        lines,
        ..Default::default()
    }
}

/// The scene's colours (RGBA, each in [0, 1]).
const BLUE: fox::Color = fox::Color {
    r: 0.1,
    g: 0.4,
    b: 0.9,
    a: 1.0,
};
const ORANGE: fox::Color = fox::Color {
    r: 0.95,
    g: 0.55,
    b: 0.1,
    a: 1.0,
};
const GREY: fox::Color = fox::Color {
    r: 0.6,
    g: 0.6,
    b: 0.6,
    a: 0.6,
};
const GREEN: fox::Color = fox::Color {
    r: 0.1,
    g: 0.8,
    b: 0.2,
    a: 1.0,
};

fn scene(
    seg: &Segment,
    ts: Time,
    q: &State,
    pred: Option<&State>,
    markers: Option<&MarkersMsg>,
) -> fox::SceneUpdate {
    let mut entities = vec![entity(
        ts,
        "estimate",
        body_lines(seg, q, BLUE, ORANGE),
        Vec::new(),
    )];
    if let Some(p) = pred {
        entities.push(entity(
            ts,
            "predicted",
            body_lines(seg, p, GREY, GREY),
            Vec::new(),
        ));
    }
    if let Some(m) = markers {
        let spheres = m
            .positions
            .iter()
            .flatten()
            .map(|p| fox::SpherePrimitive {
                pose: Some(fox::Pose {
                    position: Some(fox::Vector3 {
                        x: p[0],
                        y: p[1],
                        z: p[2],
                    }),
                    orientation: Some(IDENTITY_ROTATION),
                }),
                size: Some(fox::Vector3 {
                    x: 0.003,
                    y: 0.003,
                    z: 0.003,
                }),
                color: Some(GREEN),
            })
            .collect();
        entities.push(entity(ts, "tracked", Vec::new(), spheres));
    }
    fox::SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// Replays `input` into `output` (see the module docs). `on_progress` gets
/// the bytes read so far now and then; `on_diagnostic` every bad record.
///
/// Returns the summary also when the input could not be read to its end
/// (`complete = false`: the output is finished and holds everything up to
/// there). Errors: the input cannot be opened or is not MCAP at all, no
/// model, an invalid model, the output cannot be written.
pub fn replay(
    input: &Path,
    output: &Path,
    opts: &ReplayOptions,
    on_progress: &mut dyn FnMut(u64),
    on_diagnostic: &mut dyn FnMut(&Diagnostic),
) -> Result<ReplaySummary, ReplayError> {
    let started = Instant::now();
    if let (Some(a), Some(b)) = (opts.start, opts.end) {
        if b < a {
            return Err(ReplayError::Options(format!(
                "--end ({} s) is before --start ({} s)",
                fmt_time(b),
                fmt_time(a)
            )));
        }
    }
    if !(opts.body_rate >= 0.0 && opts.body_rate.is_finite()) {
        return Err(ReplayError::Options("--body-rate must be >= 0".into()));
    }
    crate::error::refuse_non_file(input)?;
    check_output(output, &[input], opts.overwrite)?;
    // the model: --model, else the summary's attachment, else the stream's
    let (mut model, mut model_source) = (None, String::new());
    let mut attached = None;
    {
        let mut f = File::open(input).map_err(ReplayError::io(input))?;
        if let Ok(Some(sum)) = read_summary(&mut f) {
            if let Some(ix) = sum
                .attachment_indexes
                .iter()
                .find(|a| a.name == ATTACHMENT_MODEL)
            {
                if let Ok(bytes) = read_attachment(&mut f, ix) {
                    attached = Some(model_from_bytes(&bytes));
                }
            }
        }
    }
    let mut mismatch = None;
    if let Some(name) = &opts.model {
        let given = model_from_options(name)?;
        if let Some(Ok(log_model)) = &attached {
            mismatch = layout_mismatch(&given, log_model).map(|why| {
                format!(
                    "--model {name} describes another skin than the log's model {:?} ({why}): \
                     the estimate is of a different robot",
                    log_model.name
                )
            });
        }
        model = Some(given);
        model_source = format!("--model {name}");
    } else if let Some(m) = attached {
        model = Some(m?);
        model_source = format!("log attachment {ATTACHMENT_MODEL}");
    }
    // the estimator's settings with the model known so far: a bad one is
    // the whole answer, before an output is made
    opts.checked_estimator(model.as_ref())?;
    let file = File::open(input).map_err(ReplayError::io(input))?;
    let mut reader = LogReader::new(BufReader::with_capacity(1 << 16, file));
    // not an MCAP file at all: fail before making an output
    let first = match reader.next() {
        Some(Ok(e)) => Some(e),
        Some(Err(e)) => {
            return Err(ReplayError::NotMcap {
                path: input.into(),
                source: e.source,
            })
        }
        None => None,
    };
    let mut w = LogWriter::create(output, opts.writer)?;
    let out = Outputs {
        state: w.channel(TOPIC_STATE, SCHEMA_ESTIMATE)?,
        predicted: w.channel(TOPIC_PREDICTED, SCHEMA_PREDICTION)?,
        tip: w.foxglove_channel::<fox::PoseInFrame>(TOPIC_TIP)?,
        body: w.foxglove_channel::<fox::SceneUpdate>(TOPIC_BODY)?,
        tf: w.foxglove_channel::<fox::FrameTransforms>(TOPIC_TF)?,
        log: w.foxglove_channel::<fox::Log>(TOPIC_LOG)?,
    };
    let mut run = Run {
        opts,
        w,
        out,
        copies: HashMap::new(),
        roles: HashMap::new(),
        est: None,
        model_source,
        model,
        held: None,
        tick: None,
        last_time: None,
        last_sample_time: None,
        last_seq: None,
        summary: ReplaySummary {
            input: input.display().to_string(),
            output: output.display().to_string(),
            complete: true,
            ..ReplaySummary::default()
        },
        iter_sum: 0,
        eval_sum: 0,
        pred_eval_sum: (0, 0),
        rest: HashMap::new(),
        l_max: 0.0,
        err_est: ErrAcc::default(),
        err_pred: ErrAcc::default(),
        truth: None,
        next_body: 0,
        warm_pred: None,
        pred_memory: None,
        pts: Vec::new(),
        on_diag: on_diagnostic,
        input: input.into(),
    };
    if let Some(why) = mismatch {
        run.diag("", None, DiagnosticKind::ModelMismatch, why);
    }
    let mut events = 0u64;
    let mut pending = first;
    loop {
        let ev = match pending.take() {
            Some(e) => Ok(e),
            None => match reader.next() {
                Some(e) => e,
                None => break,
            },
        };
        events += 1;
        if events.is_multiple_of(1024) {
            on_progress(reader.offset());
        }
        match ev {
            Ok(Event::Message(m)) => run.message(m)?,
            Ok(Event::Attachment {
                name,
                media_type,
                log_time,
                data,
            }) => {
                if name == ATTACHMENT_MODEL && run.model.is_none() {
                    run.model = Some(model_from_bytes(&data)?);
                    run.model_source = format!("log attachment {ATTACHMENT_MODEL}");
                }
                run.w.attach(&name, &media_type, log_time, &data)?;
            }
            Ok(Event::Metadata { name, entries }) => run.w.metadata(&name, entries)?,
            Ok(Event::Header { .. }) => {}
            Ok(Event::BadChunk {
                start_time,
                end_time,
                offset,
                messages,
                error,
            }) => {
                run.summary.records.bad_chunks += 1;
                let text = bad_chunk_text(offset, start_time, end_time, messages, &error);
                run.diag("", Some(start_time), DiagnosticKind::Damaged, text);
            }
            Ok(Event::BadRecord { log_time, error }) => {
                run.summary.records.bad_records += 1;
                run.diag("", log_time, DiagnosticKind::Damaged, error);
            }
            Err(e) => {
                let after = run
                    .last_time
                    .map(|t| format!(" (last record read: log time {} s)", fmt_time(t)))
                    .unwrap_or_default();
                run.summary.complete = false;
                let why = format!(
                    "input {}: {e}{after}; the output holds every result before it",
                    input.display()
                );
                // said in the output too, so that Foxglove shows the cut
                run.log_line(run.last_time.unwrap_or(0), LOG_ERROR, &why);
                run.summary.error = Some(why);
                break;
            }
        }
    }
    on_progress(reader.offset());
    run.flush()?;
    if run.model.is_none() && run.summary.samples.input == 0 {
        // nothing to estimate; still say where a model would have come from
        run.model_source = "none".into();
    }
    // close the summary
    let out_n = run.summary.samples.output.max(1) as f64;
    run.summary.solver.mean_iterations = run.iter_sum as f64 / out_n;
    run.summary.solver.mean_evaluations = run.eval_sum as f64 / out_n;
    run.summary.solver.prediction_mean_evaluations =
        run.pred_eval_sum.0 as f64 / (run.pred_eval_sum.1 as f64).max(1.0);
    if run.err_est.n > 0 {
        run.summary.markers = Some(MarkerSummary {
            l_max: run.l_max,
            estimate: run.err_est.finish(run.l_max),
            predicted: run.err_pred.finish(run.l_max),
        });
    }
    run.summary.truth = run.truth.take();
    run.summary.model = run.model_source.clone();
    // the model does not change once the estimator is built: these are the
    // settings it was built with
    run.summary.estimator = opts.estimator_settings(run.model.as_ref()).1;
    run.summary.wall_time = started.elapsed().as_secs_f64();
    let mut meta = BTreeMap::new();
    let s = &run.summary;
    meta.insert("input".into(), s.input.clone());
    meta.insert("model".into(), s.model.clone());
    if let Some(m) = &run.model {
        if let Ok(t) = m.to_toml_string() {
            meta.insert("model_toml".into(), t);
        }
    }
    if let Ok(t) = serde_json::to_string(&s.estimator) {
        meta.insert("estimator".into(), t);
    }
    meta.insert("complete".into(), s.complete.to_string());
    meta.insert("samples_in".into(), s.samples.input.to_string());
    meta.insert("samples_out".into(), s.samples.output.to_string());
    meta.insert("samples_rejected".into(), s.samples.rejected.to_string());
    if let Some(e) = &s.error {
        meta.insert("error".into(), e.clone());
    }
    meta.insert(
        "generator".into(),
        format!("softskin-replay {}", env!("CARGO_PKG_VERSION")),
    );
    run.w.metadata(METADATA_REPLAY, meta)?;
    let summary = run.summary.clone();
    run.w.finish()?;
    Ok(summary)
}

/// The default output path of a replay: `NAME.replay.mcap` beside the input.
pub fn default_output(input: &Path) -> PathBuf {
    let stem = input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    input.with_file_name(format!("{stem}.replay.mcap"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use softskin_core::kinematics::body_point;

    /// The scene's point is eq. 19's to 1e-12 m (the frame is built once
    /// per station, not once per point).
    fn close(a: &fox::Point3, b: &Point3<f64>) {
        let d = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2) + (a.z - b.z).powi(2)).sqrt();
        assert!(d < 1e-12, "{a:?} vs {b}");
    }

    #[test]
    fn body_lines_are_the_points_of_eq_19() {
        let model = softskin_model::load("twisting-dragonskin10").unwrap();
        let seg = model.to_segment().unwrap();
        let q = State::new(7.0, -3.0, 0.97, 0.4);
        let lines = body_lines(&seg, &q, BLUE, BLUE);
        assert_eq!(lines.len(), seg.n_paths() + 2);
        let l = seg.body().length;
        for i in 0..BODY_POINTS {
            let s = l * i as f64 / (BODY_POINTS - 1) as f64;
            close(&lines[0].points[i], &body_point(&seg, &q, s, [0.0, 0.0]));
            for (k, p) in seg.paths().enumerate() {
                let a = p.azimuth(s);
                let xy = [p.radius * a.cos(), p.radius * a.sin()];
                close(&lines[1 + k].points[i], &body_point(&seg, &q, s, xy));
            }
        }
    }
}
