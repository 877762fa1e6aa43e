//! Summaries: of an input log (`softskin info`, like `mcap info`) and of a
//! replay (counts, solver statistics, errors of eq. 20), as text and JSON.

use crate::error::ReplayError;
use crate::reader::{bad_chunk_text, read_summary, Event, LogReader};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// One channel of an input log.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelSummary {
    /// Channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Schema name ("" for none).
    pub schema: String,
    /// Schema encoding.
    pub schema_encoding: String,
    /// Message encoding.
    pub message_encoding: String,
    /// Messages.
    pub messages: u64,
}

/// An attachment of an input log.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AttachmentSummary {
    /// Name.
    pub name: String,
    /// Media type.
    pub media_type: String,
    /// Bytes.
    pub size: u64,
}

/// What a log holds (from its summary section, or from a scan when it has none).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InputSummary {
    /// The file.
    pub path: String,
    /// File size (bytes).
    pub size: u64,
    /// Writing library (from the header), when read.
    pub library: Option<String>,
    /// True when the counts come from the summary section; false: from a scan.
    pub indexed: bool,
    /// Messages.
    pub messages: u64,
    /// First log time (ns).
    pub start_time: Option<u64>,
    /// Last log time (ns).
    pub end_time: Option<u64>,
    /// Chunks.
    pub chunks: u64,
    /// Chunk compressions and their counts.
    pub compression: BTreeMap<String, u64>,
    /// Channels.
    pub channels: Vec<ChannelSummary>,
    /// Attachments.
    pub attachments: Vec<AttachmentSummary>,
    /// Metadata record names.
    pub metadata: Vec<String>,
    /// Damage met by the scan (skipped chunks, unreadable tail).
    pub problems: Vec<String>,
}

/// Summarises a log: from its summary section when it has a readable one,
/// otherwise by scanning it (and listing what damage the scan met).
pub fn input_summary(path: &Path) -> Result<InputSummary, ReplayError> {
    crate::error::refuse_non_file(path)?;
    let mut file = File::open(path).map_err(ReplayError::io(path))?;
    let size = file.metadata().map_err(ReplayError::io(path))?.len();
    let library = LogReader::new(BufReader::new(
        File::open(path).map_err(ReplayError::io(path))?,
    ))
    .next()
    .and_then(|e| match e {
        Ok(Event::Header { library, .. }) => Some(library),
        _ => None,
    });
    let mut s = InputSummary {
        path: path.display().to_string(),
        size,
        library,
        indexed: false,
        messages: 0,
        start_time: None,
        end_time: None,
        chunks: 0,
        compression: BTreeMap::new(),
        channels: Vec::new(),
        attachments: Vec::new(),
        metadata: Vec::new(),
        problems: Vec::new(),
    };
    if let Ok(Some(sum)) = read_summary(&mut file) {
        if let Some(st) = &sum.stats {
            s.indexed = true;
            s.messages = st.message_count;
            if st.message_count > 0 {
                s.start_time = Some(st.message_start_time);
                s.end_time = Some(st.message_end_time);
            }
            s.chunks = st.chunk_count as u64;
            for ci in &sum.chunk_indexes {
                *s.compression
                    .entry(compression_name(&ci.compression))
                    .or_default() += 1;
            }
            let mut chans: Vec<_> = sum.channels.values().collect();
            chans.sort_by_key(|c| c.id);
            for c in chans {
                let (schema, enc) = c
                    .schema
                    .as_ref()
                    .map(|s| (s.name.clone(), s.encoding.clone()))
                    .unwrap_or_default();
                s.channels.push(ChannelSummary {
                    id: c.id,
                    topic: c.topic.clone(),
                    schema,
                    schema_encoding: enc,
                    message_encoding: c.message_encoding.clone(),
                    messages: st.channel_message_counts.get(&c.id).copied().unwrap_or(0),
                });
            }
            for a in &sum.attachment_indexes {
                s.attachments.push(AttachmentSummary {
                    name: a.name.clone(),
                    media_type: a.media_type.clone(),
                    size: a.data_size,
                });
            }
            s.metadata = sum
                .metadata_indexes
                .iter()
                .map(|m| m.name.clone())
                .collect();
            return Ok(s);
        }
    }
    // No (usable) summary: scan.
    let reader = LogReader::new(BufReader::new(file_at_start(path)?));
    let mut by_id: BTreeMap<u16, ChannelSummary> = BTreeMap::new();
    let mut first = true;
    for ev in reader {
        match ev {
            Ok(Event::Message(m)) => {
                s.messages += 1;
                s.start_time = Some(s.start_time.map_or(m.log_time, |t| t.min(m.log_time)));
                s.end_time = Some(s.end_time.map_or(m.log_time, |t| t.max(m.log_time)));
                let c = &m.channel;
                by_id
                    .entry(c.id)
                    .or_insert_with(|| ChannelSummary {
                        id: c.id,
                        topic: c.topic.clone(),
                        schema: c.schema_name().into(),
                        schema_encoding: c
                            .schema
                            .as_ref()
                            .map(|s| s.encoding.clone())
                            .unwrap_or_default(),
                        message_encoding: c.message_encoding.clone(),
                        messages: 0,
                    })
                    .messages += 1;
            }
            Ok(Event::Attachment {
                name,
                media_type,
                data,
                ..
            }) => s.attachments.push(AttachmentSummary {
                name,
                media_type,
                size: data.len() as u64,
            }),
            Ok(Event::Metadata { name, .. }) => s.metadata.push(name),
            Ok(Event::BadChunk {
                start_time,
                end_time,
                offset,
                messages,
                error,
            }) => s.problems.push(bad_chunk_text(
                offset, start_time, end_time, messages, &error,
            )),
            Ok(Event::BadRecord { log_time, error }) => s.problems.push(match log_time {
                Some(t) => format!("record at log time {}: {error}", fmt_time(t)),
                None => format!("record: {error}"),
            }),
            Ok(Event::Header { .. }) => {}
            Err(e) => {
                if first {
                    return Err(ReplayError::NotMcap {
                        path: path.into(),
                        source: e.source,
                    });
                }
                s.problems.push(format!("no summary section; {e}"));
                break;
            }
        }
        first = false;
    }
    s.channels = by_id.into_values().collect();
    Ok(s)
}

fn file_at_start(path: &Path) -> Result<File, ReplayError> {
    File::open(path).map_err(ReplayError::io(path))
}

fn compression_name(c: &str) -> String {
    if c.is_empty() {
        "none".into()
    } else {
        c.into()
    }
}

/// A log time (ns) as seconds with nine decimals.
pub fn fmt_time(ns: u64) -> String {
    format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000)
}

impl std::fmt::Display for InputSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = String::new();
        let _ = writeln!(s, "input:       {} ({} bytes)", self.path, self.size);
        if let Some(l) = &self.library {
            let _ = writeln!(s, "library:     {l}");
        }
        let _ = writeln!(
            s,
            "summary:     {}",
            if self.indexed {
                "indexed (summary section)"
            } else {
                "none readable: counted by a scan"
            }
        );
        let _ = writeln!(s, "messages:    {}", self.messages);
        if let (Some(a), Some(b)) = (self.start_time, self.end_time) {
            let _ = writeln!(
                s,
                "duration:    {:.3} s ({} .. {})",
                b.saturating_sub(a) as f64 * 1e-9,
                fmt_time(a),
                fmt_time(b)
            );
        }
        if self.indexed {
            let comp: Vec<String> = self
                .compression
                .iter()
                .map(|(k, v)| format!("{k}: {v}"))
                .collect();
            let _ = writeln!(s, "chunks:      {} [{}]", self.chunks, comp.join(", "));
        }
        let _ = writeln!(s, "channels:");
        let w = self
            .channels
            .iter()
            .map(|c| c.topic.len())
            .max()
            .unwrap_or(0);
        for c in &self.channels {
            let _ = writeln!(
                s,
                "  ({}) {:<w$}  {:>7} msgs  [{}/{}: {}]",
                c.id,
                c.topic,
                c.messages,
                c.message_encoding,
                c.schema_encoding,
                if c.schema.is_empty() { "-" } else { &c.schema },
            );
        }
        let _ = writeln!(s, "attachments: {}", self.attachments.len());
        for a in &self.attachments {
            let _ = writeln!(s, "  {} ({}, {} bytes)", a.name, a.media_type, a.size);
        }
        let _ = writeln!(s, "metadata:    {}", self.metadata.len());
        for m in &self.metadata {
            let _ = writeln!(s, "  {m}");
        }
        for p in &self.problems {
            let _ = writeln!(s, "problem:     {p}");
        }
        f.write_str(s.trim_end())
    }
}

/// Sample counts of a replay: `input = output + rejected`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SampleCounts {
    /// `/skin/sensors` messages read in the selection.
    pub input: u64,
    /// Estimates written.
    pub output: u64,
    /// Samples without an estimate.
    pub rejected: u64,
    /// Why, by reason.
    pub rejected_by_reason: BTreeMap<String, u64>,
    /// Samples the sensors channel's sequence numbers say were never logged.
    pub missing: u64,
    /// Sensor readings marked invalid or `null` in accepted samples.
    pub invalid_readings: u64,
}

/// Counts of the other records.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RecordCounts {
    /// Messages read (all topics, before the selection).
    pub messages_read: u64,
    /// Messages copied to the output.
    pub copied: u64,
    /// Messages left out by `--topics`, `--start`, `--end`.
    pub skipped: u64,
    /// `/skin/pressures`: read, rejected.
    pub pressures: (u64, u64),
    /// `/mocap/markers`: read, rejected.
    pub markers: (u64, u64),
    /// `/truth/state`: read, rejected.
    pub truth: (u64, u64),
    /// Messages on topics the replay does not use (copied as they are), by topic.
    pub unknown_topics: BTreeMap<String, u64>,
    /// Chunks skipped as undecodable.
    pub bad_chunks: u64,
    /// Other unusable records.
    pub bad_records: u64,
}

/// Solver statistics over the estimates written.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolverStats {
    /// Mean iterations per estimate.
    pub mean_iterations: f64,
    /// Most iterations of one estimate.
    pub max_iterations: u32,
    /// Mean residual evaluations per estimate.
    pub mean_evaluations: f64,
    /// Ticks whose estimate did not converge (rejected).
    pub non_converged: u64,
    /// Ticks whose mechanics prediction did not converge (no prediction written).
    pub prediction_failed: u64,
    /// Mean evaluations of `g(q, P)` per mechanics prediction.
    pub prediction_mean_evaluations: f64,
}

/// Errors of eq. 20 for one source (estimate or prediction).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MarkerError {
    /// Samples scored.
    pub samples: u64,
    /// Mean distance (m) between model and tracked markers.
    pub mean_distance: f64,
    /// Eq. 20, `mean distance / l_max` (-), over all scored samples.
    pub overall: Option<f64>,
    /// Eq. 20 per active actuator (the one with the highest pressure;
    /// `rest` when none is pressurised), same `l_max`.
    pub per_actuator: BTreeMap<String, f64>,
}

/// The marker errors of a replay.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MarkerSummary {
    /// Largest distance any tracked point travelled from where it was first seen (m).
    pub l_max: f64,
    /// The estimate's.
    pub estimate: MarkerError,
    /// The mechanics prediction's.
    pub predicted: MarkerError,
}

/// Largest absolute differences from a logged truth (`/truth/state`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TruthSummary {
    /// Samples compared.
    pub samples: u64,
    /// Estimate: max |q - q_true| per component (kx, ky, lambda, alpha_max).
    pub estimate_max_abs_error: [f64; 4],
    /// Prediction: the same.
    pub predicted_max_abs_error: [f64; 4],
}

/// A chain's replay (issue 21): the chain, the chain estimator's settings
/// and, where the log has a truth (`/truth/states`), each segment's RMS
/// differences from it.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ChainSummary {
    /// Segments of the chain.
    pub segments: usize,
    /// The chain estimator's settings
    /// (`softskin_core::chain_estimate::ChainEstimatorSettings`: its
    /// defaults, or the options that have a chain counterpart).
    pub estimator: ChainEstimatorSummary,
    /// Per segment, the estimate's RMS `q - q_true` per component (1/m,
    /// 1/m, -, rad) over the samples with a truth; empty without one.
    pub estimate_rms_error: Vec<[f64; 4]>,
    /// Per segment, the open-loop prediction's, over the samples it was
    /// made for (with pressures).
    pub predicted_rms_error: Vec<[f64; 4]>,
}

/// The chain estimator's settings a replay used, each with its source
/// (the chain estimator's default, or an option).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ChainEstimatorSummary {
    /// Sensor length noise (m).
    pub sensor_noise: Setting<f64>,
    /// Model error spread per component (1/m, 1/m, -, rad; the option
    /// `model_error`).
    pub model_noise: Setting<[f64; 4]>,
    /// The states' random walk per tick, per component (1/m, 1/m, -, rad).
    pub process_noise: Setting<[f64; 4]>,
    /// A latent pressure's random walk per tick (Pa).
    pub pressure_walk: Setting<f64>,
    /// A measured pressure's noise in the exact-model test (Pa).
    pub pressure_noise: Setting<f64>,
    /// The exact-model test's switch probability per tick (0: off).
    pub exact_model_switch: Setting<f64>,
    /// The fault tests' window (ticks).
    pub fault_window: Setting<usize>,
    /// The window's chi-square above which a sensor is flagged.
    pub fault_chi2: Setting<f64>,
    /// The window's chi-square below which a flagged sensor is taken back.
    pub readmit_chi2: Setting<f64>,
}

impl std::fmt::Display for ChainEstimatorSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "sensor_noise {} m ({}), model_noise {:?} ({}), process_noise {:?} ({}), pressure_walk {} Pa ({}), pressure_noise {} Pa ({}), exact_model_switch {} ({}), fault_window {} ({}), fault_chi2 {} ({}), readmit_chi2 {} ({})",
            self.sensor_noise.value,
            self.sensor_noise.source.name(),
            self.model_noise.value,
            self.model_noise.source.name(),
            self.process_noise.value,
            self.process_noise.source.name(),
            self.pressure_walk.value,
            self.pressure_walk.source.name(),
            self.pressure_noise.value,
            self.pressure_noise.source.name(),
            self.exact_model_switch.value,
            self.exact_model_switch.source.name(),
            self.fault_window.value,
            self.fault_window.source.name(),
            self.fault_chi2.value,
            self.fault_chi2.source.name(),
            self.readmit_chi2.value,
            self.readmit_chi2.source.name()
        )
    }
}

/// Where an estimator setting of a replay came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SettingSource {
    /// The estimator's default (`softskin_core::estimate::EstimatorSettings::default()`).
    #[default]
    Default,
    /// The model's `[estimator]` section.
    Model,
    /// The caller: a command-line flag,
    /// [`ReplaySettings::estimator_overrides`](crate::ReplaySettings::estimator_overrides),
    /// or a value of [`ReplaySettings::estimator`](crate::ReplaySettings::estimator)
    /// other than the default that the model's section does not replace.
    Option,
}

impl SettingSource {
    /// `"default"`, `"model"` or `"option"` (as in the JSON summary).
    pub fn name(self) -> &'static str {
        match self {
            SettingSource::Default => "default",
            SettingSource::Model => "model",
            SettingSource::Option => "option",
        }
    }
}

/// One estimator setting of a replay: its value and where it came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Setting<T> {
    /// The value used (SI units: m, Pa, ticks).
    pub value: T,
    /// Where it came from.
    pub source: SettingSource,
}

/// The estimator settings a replay used (the keys of the model file's
/// `[estimator]` section, and `tracking`), each with its source.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct EstimatorSummary {
    /// Standard deviation of a sensor length (m).
    pub sensor_noise: Setting<f64>,
    /// Standard deviation of a logged pressure (Pa).
    pub pressure_noise: Setting<f64>,
    /// Random walk of the pressures that are not logged (Pa per tick).
    pub pressure_walk: Setting<f64>,
    /// Stationary standard deviation of the model's error `(kx, ky, lambda,
    /// alpha_max)` (1/m, 1/m, -, rad).
    pub model_error: Setting<[f64; 4]>,
    /// Correlation time of the model's error (ticks).
    pub model_error_ticks: Setting<f64>,
    /// Correlation length of the model's error in pressure (Pa).
    pub model_error_pressure: Setting<f64>,
    /// Each estimate carried to the next sample (`false`: every sample alone).
    pub tracking: Setting<bool>,
    /// Window of the fault tests (ticks).
    pub fault_window: Setting<usize>,
    /// Short-window chi-square above which a sensor is faulty.
    pub fault_chi2: Setting<f64>,
    /// 16-tick chi-square above which a sensor is faulty.
    pub drift_chi2: Setting<f64>,
    /// Chi-square below which a faulty sensor is taken back.
    pub readmit_chi2: Setting<f64>,
    /// Mean `z^2` per sensor row up to which the model fits.
    pub consistency_limit: Setting<f64>,
    /// Probability per tick that the model switches between exact and in
    /// error, in the test of whether the model is exact (0: the test off).
    pub exact_model_switch: Setting<f64>,
}

impl std::fmt::Display for EstimatorSummary {
    /// Three lines, the first without a label (the summary's goes before).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        fn item<T: std::fmt::Display + Copy>(name: &str, s: &Setting<T>, unit: &str) -> String {
            format!("{name} {}{unit} ({})", s.value, s.source.name())
        }
        let m = &self.model_error;
        let me = format!(
            "model_error [{}] ({})",
            m.value.map(|v| v.to_string()).join(", "),
            m.source.name()
        );
        let lines = [
            vec![
                item("sensor_noise", &self.sensor_noise, " m"),
                item("pressure_noise", &self.pressure_noise, " Pa"),
                item("pressure_walk", &self.pressure_walk, " Pa"),
                item("tracking", &self.tracking, ""),
            ],
            vec![
                me,
                item("model_error_ticks", &self.model_error_ticks, ""),
                item("model_error_pressure", &self.model_error_pressure, " Pa"),
                item("exact_model_switch", &self.exact_model_switch, ""),
            ],
            vec![
                item("fault_window", &self.fault_window, ""),
                item("fault_chi2", &self.fault_chi2, ""),
                item("drift_chi2", &self.drift_chi2, ""),
                item("readmit_chi2", &self.readmit_chi2, ""),
                item("consistency_limit", &self.consistency_limit, ""),
            ],
        ];
        let text: Vec<String> = lines.iter().map(|l| l.join(", ")).collect();
        f.write_str(&text.join("\n             "))
    }
}

/// The closing account of a replay.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ReplaySummary {
    /// Input file.
    pub input: String,
    /// Output file (finished and renamed).
    pub output: String,
    /// Where the model came from.
    pub model: String,
    /// The estimator settings used, each with its source: the default, the
    /// model's `[estimator]` section or an option
    /// ([`ReplaySettings`](crate::ReplaySettings)).
    pub estimator: EstimatorSummary,
    /// False when the input could not be read to its end.
    pub complete: bool,
    /// Why the run ended early.
    pub error: Option<String>,
    /// Samples.
    pub samples: SampleCounts,
    /// Other records.
    pub records: RecordCounts,
    /// Solver statistics.
    pub solver: SolverStats,
    /// Eq. 20 errors, when markers were logged.
    pub markers: Option<MarkerSummary>,
    /// Differences from a logged truth.
    pub truth: Option<TruthSummary>,
    /// A chain's replay: the chain and its estimator (`estimator` above is
    /// then unused, its defaults), per-segment errors. Absent from a
    /// segment's JSON summary.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chain: Option<ChainSummary>,
    /// Bad records reported (each also a `/softskin/log` line in the output).
    pub diagnostics: u64,
    /// Wall-clock time of the replay (s).
    pub wall_time: f64,
}

impl std::fmt::Display for ReplaySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = String::new();
        let c = &self.samples;
        let _ = writeln!(s, "output:      {}", self.output);
        let _ = writeln!(s, "model:       {}", self.model);
        match &self.chain {
            None => {
                let _ = writeln!(s, "estimator:   {}", self.estimator);
            }
            Some(c) => {
                let _ = writeln!(
                    s,
                    "chain:       {} segments; chain estimator: {}",
                    c.segments, c.estimator
                );
            }
        }
        let _ = writeln!(
            s,
            "samples:     in {} = out {} + rejected {}{}",
            c.input,
            c.output,
            c.rejected,
            if c.rejected_by_reason.is_empty() {
                String::new()
            } else {
                let r: Vec<String> = c
                    .rejected_by_reason
                    .iter()
                    .map(|(k, v)| format!("{k}: {v}"))
                    .collect();
                format!(" ({})", r.join(", "))
            }
        );
        if c.missing > 0 || c.invalid_readings > 0 {
            let _ = writeln!(
                s,
                "             {} samples missing from the log, {} invalid sensor readings",
                c.missing, c.invalid_readings
            );
        }
        let r = &self.records;
        let _ = writeln!(
            s,
            "records:     {} read, {} copied, {} skipped by the selection; pressures {} ({} rejected), markers {} ({} rejected)",
            r.messages_read, r.copied, r.skipped, r.pressures.0, r.pressures.1, r.markers.0, r.markers.1
        );
        if r.bad_chunks > 0 || r.bad_records > 0 {
            let _ = writeln!(
                s,
                "damage:      {} chunks skipped, {} bad records",
                r.bad_chunks, r.bad_records
            );
        }
        for (t, n) in &r.unknown_topics {
            let _ = writeln!(s, "unknown:     {t}: {n} messages (copied, not used)");
        }
        let v = &self.solver;
        let _ = writeln!(
            s,
            "solver:      {:.2} iterations / {:.2} evaluations per estimate (max {}), {} not converged; {:.2} evaluations per prediction, {} failed",
            v.mean_iterations,
            v.mean_evaluations,
            v.max_iterations,
            v.non_converged,
            v.prediction_mean_evaluations,
            v.prediction_failed
        );
        if let Some(m) = &self.markers {
            let _ = writeln!(s, "markers:     l_max = {:.2} mm", m.l_max * 1e3);
            for (name, e) in [("estimate", &m.estimate), ("predicted", &m.predicted)] {
                if e.samples == 0 {
                    continue;
                }
                let per: Vec<String> = e
                    .per_actuator
                    .iter()
                    .map(|(k, v)| format!("{k}: {:.2} %", v * 1e2))
                    .collect();
                let _ = writeln!(
                    s,
                    "  {name:<9}  eq. 20 error {} (mean {:.3} mm over {} samples); per actuator [{}]",
                    e.overall
                        .map(|x| format!("{:.2} %", x * 1e2))
                        .unwrap_or_else(|| "-".into()),
                    e.mean_distance * 1e3,
                    e.samples,
                    per.join(", ")
                );
            }
        }
        if let Some(t) = &self.truth {
            let fmt = |a: &[f64; 4]| {
                format!(
                    "kx {:.1e} 1/m, ky {:.1e} 1/m, lambda {:.1e}, alpha_max {:.1e} rad",
                    a[0], a[1], a[2], a[3]
                )
            };
            let _ = writeln!(
                s,
                "truth:       {} samples; estimate max |error| {}",
                t.samples,
                fmt(&t.estimate_max_abs_error)
            );
            let _ = writeln!(
                s,
                "             prediction max |error| {}",
                fmt(&t.predicted_max_abs_error)
            );
        }
        if let Some(c) = self
            .chain
            .as_ref()
            .filter(|c| !c.estimate_rms_error.is_empty())
        {
            for (i, e) in c.estimate_rms_error.iter().enumerate() {
                let p = c.predicted_rms_error.get(i);
                let _ = writeln!(
                    s,
                    "  segment {i}: RMS error of the estimate kx {:.2e} 1/m, ky {:.2e} 1/m, lambda {:.1e}, alpha_max {:.1e} rad; of the prediction {}",
                    e[0],
                    e[1],
                    e[2],
                    e[3],
                    p.map_or("-".into(), |p| format!(
                        "kx {:.2e} 1/m, ky {:.2e} 1/m, lambda {:.1e}, alpha_max {:.1e} rad",
                        p[0], p[1], p[2], p[3]
                    ))
                );
            }
        }
        let rate = if self.wall_time > 0.0 {
            c.input as f64 / self.wall_time
        } else {
            0.0
        };
        let _ = writeln!(
            s,
            "time:        {:.3} s ({:.0} samples/s)",
            self.wall_time, rate
        );
        if let Some(e) = &self.error {
            let _ = writeln!(s, "incomplete:  {e}");
        }
        f.write_str(s.trim_end())
    }
}
