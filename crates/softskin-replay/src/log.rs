//! A whole log in memory, as columns per topic: [`read_log`].
//!
//! The high-level reader behind `softskin.read_log` (Python): one pass of
//! the [`LogReader`] over the file, every message of the topics of
//! `docs/log-format.md` decoded with the [`schema`](crate::schema) types
//! into per-topic columns (log times in ns, one row per message), the model
//! from the log's `model.toml` attachment, and every metadata record.
//!
//! Bad records do not fail the read: each is described in
//! [`Log::problems`] (with its topic and log time) and left out. A record
//! is bad when its channel has the wrong schema or encoding (every message
//! of the channel is left out, reported once), its JSON does not decode,
//! its counts differ from the topic's first accepted message (or, for
//! `/mocap/markers`, its frame is not `softskin/mount`), or its log time is
//! not later than the topic's previous accepted message (`out of order`,
//! `duplicate`): each topic's times strictly increase. Skipped chunks and
//! unusable records are listed too; a file unreadable past some byte
//! (truncated, broken framing) keeps everything before it and sets
//! [`Log::complete`] to false. Values are kept as logged (a non-positive
//! length is not judged here; `replay` does).
//!
//! ```no_run
//! let log = softskin_replay::read_log("fixtures/logs/parallel-dragonskin10-sweep.mcap".as_ref())?;
//! println!("{} samples of {} sensors", log.sensors.len(), log.sensors.width);
//! # Ok::<(), softskin_replay::ReplayError>(())
//! ```

use crate::error::ReplayError;
use crate::reader::{ChannelInfo, Event, LogReader, RawMessage};
use crate::schema::*;
use crate::summary::fmt_time;
use softskin_model::{ChainFile, ChainModel, ModelFile};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// Most entries of [`Log::problems`]; the rest are counted in a last line.
pub const MAX_PROBLEMS: usize = 1000;

/// `/skin/sensors`: one row per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorSeries {
    /// Log times (ns).
    pub time_ns: Vec<u64>,
    /// Sensors per row (from the first accepted message).
    pub width: usize,
    /// Lengths (m), sensors in path order; NaN where the message has `null`.
    pub lengths: Vec<Vec<f64>>,
    /// Readings: false where the length is `null` or `valid[j]` is false (a
    /// number logged with `valid[j] = false` stays in `lengths`).
    pub valid: Vec<Vec<bool>>,
}

impl SensorSeries {
    /// Rows.
    pub fn len(&self) -> usize {
        self.time_ns.len()
    }
    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.time_ns.is_empty()
    }
}

/// `/skin/pressures`: one row per message.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PressureSeries {
    /// Log times (ns).
    pub time_ns: Vec<u64>,
    /// Actuators per row.
    pub width: usize,
    /// Gauge pressures (Pa), actuators in path order.
    pub pressures: Vec<Vec<f64>>,
}

impl PressureSeries {
    /// Rows.
    pub fn len(&self) -> usize {
        self.time_ns.len()
    }
    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.time_ns.is_empty()
    }
}

/// `/mocap/markers`: one row per capture.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MarkerSeries {
    /// Log times (ns).
    pub time_ns: Vec<u64>,
    /// Each marker's place `(x, y)` (m) on the top plane of the top cap,
    /// from the first accepted message (a later message with other values
    /// is reported, its positions kept).
    pub reference: Vec<[f64; 2]>,
    /// Tracked positions `(x, y, z)` (m, frame 0) per row and marker; NaN where not seen.
    pub positions: Vec<Vec<[f64; 3]>>,
}

impl MarkerSeries {
    /// Rows.
    pub fn len(&self) -> usize {
        self.time_ns.len()
    }
    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.time_ns.is_empty()
    }
}

/// `/truth/state`: the state a simulated log was made from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateSeries {
    /// Log times (ns).
    pub time_ns: Vec<u64>,
    /// States `(kx, ky, lambda, alpha_max)`.
    pub state: Vec<[f64; 4]>,
}

/// `/truth/states`: every segment's state a simulated chain's log was made
/// from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StatesSeries {
    /// Log times (ns).
    pub time_ns: Vec<u64>,
    /// Per row, per segment (base first), its state `(kx, ky, lambda,
    /// alpha_max)`.
    pub states: Vec<Vec<[f64; 4]>>,
}

/// `/softskin/state` (replay outputs): the estimates.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EstimateSeries {
    /// Log times (ns).
    pub time_ns: Vec<u64>,
    /// Sensors per row.
    pub width: usize,
    /// Estimated states.
    pub state: Vec<[f64; 4]>,
    /// Posterior covariances (state units squared); NaN where unbounded.
    pub covariance: Vec<[[f64; 4]; 4]>,
    /// Rank of the sensors' information.
    pub data_rank: Vec<usize>,
    /// Per sensor: robust weight.
    pub weights: Vec<Vec<f64>>,
    /// Per sensor: flagged.
    pub flagged: Vec<Vec<bool>>,
    /// Per sensor: measured minus modelled length (m); NaN where missing.
    pub residuals: Vec<Vec<f64>>,
    /// Per sensor: modelled length (m).
    pub modelled_lengths: Vec<Vec<f64>>,
    /// The solver converged.
    pub converged: Vec<bool>,
    /// Solver iterations.
    pub iterations: Vec<u32>,
    /// Robust cost at the estimate.
    pub cost: Vec<f64>,
    /// Mean marker distance (m); NaN where no markers.
    pub marker_error: Vec<f64>,
    /// The probability (in [0, 1]) that the model is exact, from the
    /// estimator's test; 0 where not tested, and in outputs written before
    /// the test existed (protobuf's default).
    pub exact_model_probability: Vec<f64>,
}

/// `/softskin/predicted` (replay outputs): the mechanics predictions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictionSeries {
    /// Log times (ns).
    pub time_ns: Vec<u64>,
    /// Actuators per row.
    pub width: usize,
    /// Equilibrium states.
    pub state: Vec<[f64; 4]>,
    /// The pressures solved for (Pa).
    pub pressures: Vec<Vec<f64>>,
    /// Mean marker distance (m); NaN where no markers.
    pub marker_error: Vec<f64>,
}

/// A log read whole (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// The model of the log's `model.toml` attachment (the first one),
    /// validated; else the `model_toml` of its `softskin.replay` or
    /// `softskin.truth` metadata; `None` when there is none, it is invalid
    /// (then in `problems`) or it is a chain's.
    pub model: Option<ModelFile>,
    /// The chain of a chain's log (the model text is a chain file,
    /// `[[segments]]`: its sensors and pressures are the segments',
    /// concatenated base first; docs/log-format.md, "Chains"), validated.
    pub chain: Option<ChainModel>,
    /// Where `model` (or `chain`) came from, e.g. `log attachment model.toml`.
    pub model_source: Option<String>,
    /// `/skin/sensors`.
    pub sensors: SensorSeries,
    /// `/skin/pressures`.
    pub pressures: PressureSeries,
    /// `/mocap/markers`.
    pub markers: MarkerSeries,
    /// `/truth/state`, when the log has accepted messages on it.
    pub truth: Option<StateSeries>,
    /// `/truth/states` (a chain's log), when the log has accepted messages
    /// on it.
    pub truth_states: Option<StatesSeries>,
    /// `/softskin/state`, when the log has accepted messages on it.
    pub estimates: Option<EstimateSeries>,
    /// `/softskin/predicted`, when the log has accepted messages on it.
    pub predicted: Option<PredictionSeries>,
    /// A chain's replay output: per segment `i`, `/softskin/segments/i/state`
    /// (the segment's estimates), for each segment with accepted messages.
    pub segment_estimates: BTreeMap<usize, EstimateSeries>,
    /// The same of `/softskin/segments/i/predicted`.
    pub segment_predictions: BTreeMap<usize, PredictionSeries>,
    /// Messages per topic not read into columns (e.g. `/tf`, `/softskin/body`).
    pub other_topics: BTreeMap<String, u64>,
    /// Metadata records by name (a later record of the same name replaces).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Bad records and damage, one line each (at most [`MAX_PROBLEMS`], then a count).
    pub problems: Vec<String>,
    /// Records left out (bad messages, skipped chunks, unusable records).
    pub rejected: u64,
    /// False when the file could not be read to its end.
    pub complete: bool,
}

/// The noise levels a simulated log records in its `softskin.truth`
/// metadata (m, standard deviations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordedNoise {
    /// Of the markers' positions (m).
    pub marker: f64,
    /// Of the sensors' lengths (m).
    pub sensor: f64,
}

impl Log {
    /// The noise the log records in its `softskin.truth` metadata
    /// (`sensor_noise_m`, `marker_noise_m`, else `noise_m` for both), if it
    /// does.
    pub fn recorded_noise(&self) -> Option<RecordedNoise> {
        let meta = self.metadata.get(crate::schema::METADATA_TRUTH)?;
        let get = |k: &str| meta.get(k).and_then(|v| v.parse::<f64>().ok());
        let both = get("noise_m");
        Some(RecordedNoise {
            sensor: get("sensor_noise_m").or(both)?,
            marker: get("marker_noise_m").or(both)?,
        })
    }
}

/// The topics read into columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Topic {
    Sensors,
    Pressures,
    Markers,
    Truth,
    TruthStates,
    Estimate,
    Prediction,
    /// A chain's segment's estimates and predictions.
    SegmentEstimate(usize),
    SegmentPrediction(usize),
}

fn topic_of(ch: &ChannelInfo) -> Option<(Topic, &'static str)> {
    let t = match ch.topic.as_str() {
        TOPIC_SENSORS => Topic::Sensors,
        TOPIC_PRESSURES => Topic::Pressures,
        TOPIC_MARKERS => Topic::Markers,
        TOPIC_TRUTH => Topic::Truth,
        TOPIC_TRUTH_STATES => Topic::TruthStates,
        TOPIC_STATE => Topic::Estimate,
        TOPIC_PREDICTED => Topic::Prediction,
        other => match parse_segment_topic(other) {
            Some((i, "state")) => Topic::SegmentEstimate(i),
            Some((i, "predicted")) => Topic::SegmentPrediction(i),
            _ => return None,
        },
    };
    let schema = match t {
        Topic::Estimate | Topic::SegmentEstimate(_) => SCHEMA_ESTIMATE,
        Topic::Prediction | Topic::SegmentPrediction(_) => SCHEMA_PREDICTION,
        _ => expected_input_schema(&ch.topic)?,
    };
    Some((t, schema))
}

fn state4(q: &StateMsg) -> [f64; 4] {
    [q.kx, q.ky, q.lambda, q.alpha_max]
}

fn nan(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

struct Reading {
    log: Log,
    /// Per channel id: usable (`None`: wrong schema, reported).
    channels: HashMap<u16, Option<Topic>>,
    last_time: HashMap<Topic, u64>,
    omitted: u64,
    model_problem_seen: bool,
}

impl Reading {
    fn problem(&mut self, text: String) {
        if self.log.problems.len() < MAX_PROBLEMS {
            self.log.problems.push(text);
        } else {
            self.omitted += 1;
        }
    }

    fn reject(&mut self, topic: &str, t: u64, why: String) {
        self.log.rejected += 1;
        self.problem(format!("{topic} at log time {} s: {why}", fmt_time(t)));
    }

    fn message(&mut self, m: RawMessage) {
        let ch = &m.channel;
        let known = match self.channels.get(&ch.id) {
            Some(k) => *k,
            None => {
                let k = match topic_of(ch) {
                    None => None,
                    Some((t, expected)) => {
                        let schema = ch.schema.as_deref();
                        let ok = if matches!(
                            t,
                            Topic::Estimate
                                | Topic::Prediction
                                | Topic::SegmentEstimate(_)
                                | Topic::SegmentPrediction(_)
                        ) {
                            // the outputs are protobuf (JSON before session 9)
                            let (message_encoding, schema_encoding) =
                                if ch.message_encoding == crate::proto::PROTOBUF {
                                    (crate::proto::PROTOBUF, crate::proto::PROTOBUF)
                                } else {
                                    (MESSAGE_ENCODING, SCHEMA_ENCODING)
                                };
                            ch.message_encoding == message_encoding
                                && schema.is_some_and(|s| {
                                    s.name == expected && s.encoding == schema_encoding
                                })
                        } else {
                            // the inputs are either
                            crate::proto::is_input_channel(
                                &ch.topic,
                                &ch.message_encoding,
                                schema.map(|s| (s.name.as_str(), s.encoding.as_str())),
                            )
                        };
                        if ok {
                            Some(t)
                        } else {
                            self.problem(format!(
                                "{}: channel {} has schema {:?} ({}) and message encoding {:?}; expected {expected} ({SCHEMA_ENCODING}), {MESSAGE_ENCODING}: its messages are left out",
                                ch.topic,
                                ch.id,
                                ch.schema_name(),
                                schema.map(|s| s.encoding.as_str()).unwrap_or("none"),
                                ch.message_encoding
                            ));
                            self.channels.insert(ch.id, None);
                            self.log.rejected += 1;
                            return;
                        }
                    }
                };
                self.channels.insert(ch.id, k);
                k
            }
        };
        let Some(topic) = known else {
            if topic_of(ch).is_some() {
                // a channel of wrong schema, already reported
                self.log.rejected += 1;
            } else {
                *self.log.other_topics.entry(ch.topic.clone()).or_default() += 1;
            }
            return;
        };
        let t = m.log_time;
        if let Some(&prev) = self.last_time.get(&topic) {
            if t <= prev {
                let what = if t == prev {
                    "duplicate (a second message at the same log time)".to_string()
                } else {
                    format!("out of order (after log time {} s)", fmt_time(prev))
                };
                self.reject(&ch.topic, t, what);
                return;
            }
        }
        let topic_name = ch.topic.clone();
        let accepted = match topic {
            Topic::Sensors => self.sensors(&ch.message_encoding, &m.data, t),
            Topic::Pressures => self.pressures(&ch.message_encoding, &m.data, t),
            Topic::Markers => self.markers(&ch.message_encoding, &m.data, t),
            Topic::Truth => self.truth(&ch.message_encoding, &m.data, t),
            Topic::TruthStates => self.truth_states(&ch.message_encoding, &m.data, t),
            Topic::Estimate => self.estimate(None, &ch.message_encoding, &m.data, t),
            Topic::Prediction => self.prediction(None, &ch.message_encoding, &m.data, t),
            Topic::SegmentEstimate(i) => self.estimate(Some(i), &ch.message_encoding, &m.data, t),
            Topic::SegmentPrediction(i) => {
                self.prediction(Some(i), &ch.message_encoding, &m.data, t)
            }
        };
        match accepted {
            Ok(()) => {
                self.last_time.insert(topic, t);
            }
            Err(why) => self.reject(&topic_name, t, why),
        }
    }

    fn sensors(&mut self, encoding: &str, data: &[u8], t: u64) -> Result<(), String> {
        let msg: SensorsMsg = decode(encoding, data)?;
        let s = &mut self.log.sensors;
        let n = msg.lengths.len();
        width(&mut s.width, s.time_ns.is_empty(), n, "sensor lengths")?;
        if let Some(v) = &msg.valid {
            if v.len() != n {
                return Err(format!("{} valid flags for {n} lengths", v.len()));
            }
        }
        let valid = (0..n)
            .map(|j| {
                msg.lengths[j].is_some()
                    && msg.valid.as_ref().and_then(|v| v.get(j)).copied() != Some(false)
            })
            .collect();
        s.time_ns.push(t);
        s.lengths.push(msg.lengths.into_iter().map(nan).collect());
        s.valid.push(valid);
        Ok(())
    }

    fn pressures(&mut self, encoding: &str, data: &[u8], t: u64) -> Result<(), String> {
        let msg: PressuresMsg = decode(encoding, data)?;
        let s = &mut self.log.pressures;
        width(
            &mut s.width,
            s.time_ns.is_empty(),
            msg.pressures.len(),
            "pressures",
        )?;
        s.time_ns.push(t);
        s.pressures.push(msg.pressures);
        Ok(())
    }

    fn markers(&mut self, encoding: &str, data: &[u8], t: u64) -> Result<(), String> {
        let msg: MarkersMsg = decode(encoding, data)?;
        if msg.frame_id != FRAME_MOUNT {
            return Err(format!(
                "frame_id {:?}, expected {FRAME_MOUNT:?}",
                msg.frame_id
            ));
        }
        if msg.reference.len() != msg.positions.len() {
            return Err(format!(
                "{} reference points for {} positions",
                msg.reference.len(),
                msg.positions.len()
            ));
        }
        let first = self.log.markers.time_ns.is_empty();
        if first {
            self.log.markers.reference = msg.reference.clone();
        } else {
            let r = &self.log.markers.reference;
            if r.len() != msg.reference.len() {
                return Err(format!(
                    "{} markers, the first message had {}",
                    msg.reference.len(),
                    r.len()
                ));
            }
            if *r != msg.reference {
                self.problem(format!(
                    "{TOPIC_MARKERS} at log time {} s: marker references differ from the first message's (positions kept, references of the first)",
                    fmt_time(t)
                ));
            }
        }
        let s = &mut self.log.markers;
        s.time_ns.push(t);
        s.positions.push(
            msg.positions
                .into_iter()
                .map(|p| p.unwrap_or([f64::NAN; 3]))
                .collect(),
        );
        Ok(())
    }

    fn truth(&mut self, encoding: &str, data: &[u8], t: u64) -> Result<(), String> {
        let msg: TruthMsg = decode(encoding, data)?;
        let s = self.log.truth.get_or_insert_with(StateSeries::default);
        s.time_ns.push(t);
        s.state.push(state4(&msg.state));
        Ok(())
    }

    fn truth_states(&mut self, encoding: &str, data: &[u8], t: u64) -> Result<(), String> {
        let msg: TruthStatesMsg = decode(encoding, data)?;
        let s = self
            .log
            .truth_states
            .get_or_insert_with(StatesSeries::default);
        if let Some(first) = s.states.first() {
            if first.len() != msg.states.len() {
                return Err(format!(
                    "{} segments' states, the first message {}",
                    msg.states.len(),
                    first.len()
                ));
            }
        }
        s.time_ns.push(t);
        s.states.push(msg.states.iter().map(state4).collect());
        Ok(())
    }

    /// The estimates' series: the log's, or a chain's segment's.
    fn estimates(&mut self, segment: Option<usize>) -> &mut EstimateSeries {
        match segment {
            None => self
                .log
                .estimates
                .get_or_insert_with(EstimateSeries::default),
            Some(i) => self.log.segment_estimates.entry(i).or_default(),
        }
    }

    /// The predictions' series: the log's, or a chain's segment's.
    fn predictions(&mut self, segment: Option<usize>) -> &mut PredictionSeries {
        match segment {
            None => self
                .log
                .predicted
                .get_or_insert_with(PredictionSeries::default),
            Some(i) => self.log.segment_predictions.entry(i).or_default(),
        }
    }

    fn estimate(
        &mut self,
        segment: Option<usize>,
        encoding: &str,
        data: &[u8],
        t: u64,
    ) -> Result<(), String> {
        let msg: EstimateMsg = crate::proto::decode_estimate(encoding, data)?;
        if msg.covariance.len() != 16 {
            return Err(format!(
                "{} covariance entries, expected 16",
                msg.covariance.len()
            ));
        }
        let n = msg.weights.len();
        if msg.flagged.len() != n || msg.residuals.len() != n || msg.modelled_lengths.len() != n {
            return Err(format!(
                "per-sensor fields of unequal lengths (weights {n}, flagged {}, residuals {}, modelled_lengths {})",
                msg.flagged.len(),
                msg.residuals.len(),
                msg.modelled_lengths.len()
            ));
        }
        let s = self.estimates(segment);
        let empty = s.time_ns.is_empty();
        width(&mut s.width, empty, n, "sensors")?;
        let mut cov = [[f64::NAN; 4]; 4];
        for (k, c) in msg.covariance.iter().enumerate() {
            cov[k / 4][k % 4] = nan(*c);
        }
        s.time_ns.push(t);
        s.state.push(state4(&msg.state));
        s.covariance.push(cov);
        s.data_rank.push(msg.data_rank);
        s.weights.push(msg.weights);
        s.flagged.push(msg.flagged);
        s.residuals
            .push(msg.residuals.into_iter().map(nan).collect());
        s.modelled_lengths.push(msg.modelled_lengths);
        s.converged.push(msg.solver.converged);
        s.iterations.push(msg.solver.iterations);
        s.cost.push(msg.solver.final_cost);
        s.marker_error.push(nan(msg.marker_error));
        s.exact_model_probability.push(msg.exact_model_probability);
        Ok(())
    }

    fn prediction(
        &mut self,
        segment: Option<usize>,
        encoding: &str,
        data: &[u8],
        t: u64,
    ) -> Result<(), String> {
        let msg: PredictionMsg = crate::proto::decode_prediction(encoding, data)?;
        let s = self.predictions(segment);
        let empty = s.time_ns.is_empty();
        width(&mut s.width, empty, msg.pressures.len(), "pressures")?;
        s.time_ns.push(t);
        s.state.push(state4(&msg.state));
        s.pressures.push(msg.pressures);
        s.marker_error.push(nan(msg.marker_error));
        Ok(())
    }

    fn model_toml(&mut self, bytes: &[u8], source: String) {
        if self.log.model.is_some() || self.log.chain.is_some() {
            return;
        }
        let text = String::from_utf8_lossy(bytes);
        let checked = if softskin_model::is_chain_text(&text) {
            ChainFile::from_toml_str(&text).map(|c| self.log.chain = Some(c))
        } else {
            ModelFile::from_toml_str(&text)
                .and_then(|m| m.to_segment().map(|_| m))
                .map(|m| self.log.model = Some(m))
        };
        match checked {
            Ok(()) => self.log.model_source = Some(source),
            Err(e) => {
                if !self.model_problem_seen {
                    self.model_problem_seen = true;
                    self.problem(format!("model ({source}): {e}"));
                }
            }
        }
    }
}

fn decode<T: crate::proto::InputMessage>(encoding: &str, data: &[u8]) -> Result<T, String> {
    crate::proto::decode_input(encoding, data).map_err(|e| e.to_string())
}

/// Fixes a series' row width on its first row, then holds rows to it.
fn width(w: &mut usize, first: bool, n: usize, what: &str) -> Result<(), String> {
    if first {
        *w = n;
        Ok(())
    } else if n != *w {
        Err(format!("{n} {what}, the first message had {w}"))
    } else {
        Ok(())
    }
}

/// Reads the MCAP log at `path` whole (see the module docs).
///
/// Errors: the file cannot be opened or read ([`ReplayError::Io`]), or it
/// is not an MCAP file ([`ReplayError::NotMcap`]). Damage after the header
/// is not an error: it is in [`Log::problems`].
pub fn read_log(path: &Path) -> Result<Log, ReplayError> {
    crate::error::refuse_non_file(path)?;
    let file = File::open(path).map_err(ReplayError::io(path))?;
    let reader = LogReader::new(BufReader::with_capacity(1 << 16, file));
    let mut r = Reading {
        log: Log {
            complete: true,
            ..Log::default()
        },
        channels: HashMap::new(),
        last_time: HashMap::new(),
        omitted: 0,
        model_problem_seen: false,
    };
    let mut first = true;
    let mut attached = false;
    for ev in reader {
        let ev = match ev {
            Ok(e) => e,
            Err(e) if first => {
                return Err(match e.source {
                    mcap::McapError::Io(source) => ReplayError::Io {
                        path: path.into(),
                        source,
                    },
                    source => ReplayError::NotMcap {
                        path: path.into(),
                        source,
                    },
                });
            }
            Err(e) => {
                r.log.complete = false;
                r.problem(format!(
                    "file unreadable further: {e}; everything before is kept"
                ));
                break;
            }
        };
        first = false;
        match ev {
            Event::Message(m) => r.message(m),
            Event::Attachment { name, data, .. } => {
                if name == ATTACHMENT_MODEL && !attached {
                    attached = true;
                    r.model_toml(&data, format!("log attachment {ATTACHMENT_MODEL}"));
                }
            }
            Event::Metadata { name, entries } => {
                r.log.metadata.insert(name, entries);
            }
            Event::Header { .. } => {}
            Event::BadChunk {
                start_time,
                end_time,
                offset,
                messages,
                error,
            } => {
                r.log.rejected += 1;
                r.problem(crate::reader::bad_chunk_text(
                    offset, start_time, end_time, messages, &error,
                ));
            }
            Event::BadRecord { log_time, error } => {
                r.log.rejected += 1;
                r.problem(match log_time {
                    Some(t) => format!("record at log time {} s: {error}", fmt_time(t)),
                    None => format!("record: {error}"),
                });
            }
        }
    }
    if first {
        // an empty file: not even a header
        return Err(ReplayError::NotMcap {
            path: path.into(),
            source: mcap::McapError::UnexpectedEof,
        });
    }
    if r.log.model.is_none() && r.log.chain.is_none() {
        for name in [METADATA_REPLAY, METADATA_TRUTH] {
            let toml = r
                .log
                .metadata
                .get(name)
                .and_then(|m| m.get("model_toml"))
                .cloned();
            if let Some(toml) = toml {
                r.model_toml(toml.as_bytes(), format!("log metadata {name} model_toml"));
                if r.log.model.is_some() || r.log.chain.is_some() {
                    break;
                }
            }
        }
    }
    let layout = match (&r.log.model, &r.log.chain) {
        (Some(m), _) => m
            .to_segment()
            .ok()
            .map(|s| (s.n_sensors(), s.n_actuators())),
        (None, Some(c)) => Some(c.chain.links().iter().fold((0, 0), |(s, a), l| {
            (s + l.segment.n_sensors(), a + l.segment.n_actuators())
        })),
        (None, None) => None,
    };
    if let Some((sensors, actuators)) = layout {
        let s = &r.log.sensors;
        if !s.is_empty() && s.width != sensors {
            let text = format!(
                "{TOPIC_SENSORS} has {} lengths per sample, the model {sensors} sensors",
                s.width
            );
            r.problem(text);
        }
        let p = &r.log.pressures;
        if !p.is_empty() && p.width != actuators {
            let text = format!(
                "{TOPIC_PRESSURES} has {} pressures per message, the model {actuators} actuators",
                p.width
            );
            r.problem(text);
        }
    }
    if r.omitted > 0 {
        let n = r.omitted;
        r.log.problems.push(format!("... and {n} more problems"));
    }
    Ok(r.log)
}
