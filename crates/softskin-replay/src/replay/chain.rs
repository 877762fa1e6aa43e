//! Replay of a chain's log (issue 21; docs/log-format.md, "Chains"): the
//! samples of an arm of several segments through the chain's estimator
//! ([`ChainEstimator`]) and its open-loop prediction ([`Chain::solve`]
//! under the logged pressures), into a new MCAP file.
//!
//! The log is read whole by [`read_log`] (its rules: each topic's times
//! strictly increase, counts hold to the first message, bad records are
//! left out and reported), then each `/skin/sensors` row is a sample, with
//! the pressures held from the last `/skin/pressures` message at or before
//! it (zero-order hold) and the markers and truth logged at its time, as
//! for a segment. A sample's lengths are split per segment (the segments'
//! sensors concatenated, base first); a reading that is not finite and
//! positive is reported and taken as no reading; pressures out of range,
//! or not one per actuator of the chain, are reported and the sample is
//! estimated without them (the chain estimator takes them as latent
//! unknowns) and not predicted. A tick that does not converge is a
//! rejected sample, reported; it is not the next tick's prior. Without
//! tracking (`--no-tracking`) every sample is a cold tick.
//!
//! Outputs, beside a copy of every selected input record:
//! - per segment `i` (0 = base): `/softskin/segments/i/state`
//!   (`softskin.Estimate`: the segment's state, its block of the
//!   covariance, its sensors' residuals and modelled lengths, which
//!   sensors the fault tests flagged (`weights` 1 for a reading used, 0
//!   otherwise), the tick's solver report, the tip's marker error and the
//!   exact-model test's probability (0 on an untested tick); `data_rank` 0:
//!   the chain estimator has no rank test) and
//!   `/softskin/segments/i/predicted` (`softskin.Prediction`, the segment's
//!   pressures);
//! - `/softskin/tip` (`foxglove.PoseInFrame`): the arm's tip, the last
//!   segment's top plane, in `softskin/mount`;
//! - at `--body-rate`: `/tf` with `softskin/mount -> softskin/segments/0/top_cap
//!   -> softskin/segments/1/top_cap ...` (each the segment's top-cap
//!   transform, seed 000 eq. 5), the predicted chain beside it
//!   (`.../top_cap_predicted`) and `softskin/mount -> softskin/top_cap` (the
//!   tip); `/softskin/body` with every segment's body (`estimate/i`,
//!   `predicted/i`) and the tracked markers;
//! - `/softskin/log` and the `softskin.replay` metadata, as a segment's.
//!
//! It runs on the calling thread (the chain's ticks are sequential; the
//! prediction is cheap beside them).

use super::diagnostic::{Diagnostic, DiagnosticKind};
use super::item::{Batch, Item};
use super::options::ReplaySettings;
use super::scene::chain_scene;
use super::scoring::{group, Scoring};
use super::sink::Sink;
use crate::error::ReplayError;
use crate::log::{read_log, Log};
use crate::plausibility::implausible_pressures;
use crate::proto;
use crate::reader::{Event, LogReader};
use crate::schema::*;
use crate::summary::{ChainEstimatorSummary, ChainSummary, ReplaySummary};
use crate::writer::{ChannelId, LogWriter};
use nalgebra::{Isometry3, Point3};
use softskin_core::chain::{Chain, ChainEquilibrium};
use softskin_core::chain_estimate::{ChainEstimate, ChainEstimator, ChainMeasurement};
use softskin_core::kinematics::top_cap_pose;
use softskin_core::mechanics::EquilibriumSettings;
use softskin_core::State;
use softskin_model::ChainModel;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::time::Instant;

/// Records handed to the sink at a time while copying the input.
const COPY_BATCH: usize = 256;

/// The output channels of a chain's replay.
struct Channels {
    state: Vec<ChannelId>,
    predicted: Vec<ChannelId>,
    tip: ChannelId,
    body: ChannelId,
    tf: ChannelId,
}

/// Segment `i`'s top-cap frame (`suffix` "" or `_predicted`).
fn segment_frame(i: usize, suffix: &str) -> String {
    format!("softskin/segments/{i}/top_cap{suffix}")
}

/// What the run counted.
#[derive(Default)]
struct Tally {
    samples: u64,
    estimated: u64,
    invalid_readings: u64,
    iterations: u64,
    evaluations: u64,
    max_iterations: u32,
    non_converged: u64,
    predicted: u64,
    prediction_failed: u64,
    prediction_evaluations: u64,
    pressures_used: u64,
    pressures_rejected: u64,
    messages_read: u64,
    skipped: u64,
    /// Per segment, the sums of squared truth differences of the estimate
    /// and the prediction, and their counts.
    estimate_sq: Vec<[f64; 4]>,
    estimate_n: u64,
    predicted_sq: Vec<[f64; 4]>,
    predicted_n: u64,
}

/// Replays the chain log `input` into `output` (module docs); `model` is
/// the chain (`--model` or the log's attachment), `model_source` where it
/// came from. Called by [`super::replay`] once the model is known to be a
/// chain's.
#[allow(clippy::too_many_arguments)]
pub(super) fn replay_chain(
    input: &Path,
    output: &Path,
    opts: &ReplaySettings,
    model: ChainModel,
    model_source: String,
    on_progress: &mut dyn FnMut(u64),
    on_diagnostic: &mut dyn FnMut(&Diagnostic),
    started: Instant,
) -> Result<ReplaySummary, ReplayError> {
    let (settings, settings_summary) = opts.chain_estimator_settings()?;
    let chain = &model.chain;
    let mut estimator = ChainEstimator::new(*chain, settings)
        .map_err(|e| ReplayError::Setup(format!("the chain estimator: {e}")))?;
    let log = read_log(input)?;
    let n = chain.len();
    let mut w = LogWriter::create(output, opts.writer)?;
    let mut ch = Channels {
        state: Vec::with_capacity(n),
        predicted: Vec::with_capacity(n),
        tip: w.foxglove_channel::<fox::PoseInFrame>(TOPIC_TIP)?,
        body: w.foxglove_channel::<fox::SceneUpdate>(TOPIC_BODY)?,
        tf: w.foxglove_channel::<fox::FrameTransforms>(TOPIC_TF)?,
    };
    for i in 0..n {
        ch.state
            .push(w.proto_channel(&segment_topic(i, "state"), SCHEMA_ESTIMATE)?);
        ch.predicted
            .push(w.proto_channel(&segment_topic(i, "predicted"), SCHEMA_PREDICTION)?);
    }
    let log_channel = w.foxglove_channel::<fox::Log>(TOPIC_LOG)?;
    let mut sink = Sink::new(w, log_channel, on_progress, on_diagnostic);
    for p in &log.problems {
        sink.diagnostic(&Diagnostic {
            topic: String::new(),
            log_time: None,
            kind: DiagnosticKind::Unread,
            message: p.clone(),
        });
    }
    let mut tally = Tally {
        estimate_sq: vec![[0.0; 4]; n],
        predicted_sq: vec![[0.0; 4]; n],
        ..Tally::default()
    };
    copy_input(input, opts, &mut sink, &mut tally)?;
    let mut run = Run {
        chain: *chain,
        opts,
        ch,
        scoring: Scoring::default(),
        tally,
        next_body: 0,
        actuators: actuator_names(&model.models),
    };
    run.samples(&log, &mut estimator, &mut sink)?;
    if !log.complete {
        let why = log
            .problems
            .last()
            .cloned()
            .unwrap_or_else(|| "the input could not be read to its end".into());
        sink.write(Batch {
            items: vec![Item::Error {
                time: log.sensors.time_ns.last().copied().unwrap_or(0),
                message: format!("the input ends early: {why}"),
            }],
            bytes: Vec::new(),
        })?;
    }
    let summary = run.summary(
        input,
        output,
        &log,
        &sink,
        (model_source, settings_summary),
        started,
    );
    let estimator = summary
        .chain
        .as_ref()
        .and_then(|c| serde_json::to_string(&c.estimator).ok());
    let mut meta = super::replay_metadata(&summary, model.to_toml_string().ok(), estimator);
    meta.insert("segments".into(), n.to_string());
    sink.w.metadata(METADATA_REPLAY, meta)?;
    sink.w.finish()?;
    Ok(summary)
}

/// The actuators' names over the chain, `i:name` (segment `i`), in the
/// order of the logged pressures.
fn actuator_names(models: &[softskin_model::ModelFile]) -> Vec<String> {
    models
        .iter()
        .enumerate()
        .flat_map(|(i, m)| {
            m.paths
                .iter()
                .filter(|p| p.actuator.is_some())
                .map(move |p| format!("{i}:{}", p.name))
        })
        .collect()
}

/// Copies every selected input record (messages, attachments, metadata)
/// to the output, as a segment's replay does.
fn copy_input(
    input: &Path,
    opts: &ReplaySettings,
    sink: &mut Sink<'_>,
    tally: &mut Tally,
) -> Result<(), ReplayError> {
    let file = File::open(input).map_err(ReplayError::io(input))?;
    let mut reader = LogReader::new(BufReader::with_capacity(1 << 16, file));
    let mut items = Vec::with_capacity(COPY_BATCH);
    // a read error ends the copy: read_log has reported it, and the
    // samples are only those before it
    while let Some(Ok(event)) = reader.next() {
        match event {
            Event::Message(m) => {
                tally.messages_read += 1;
                let in_range = !(opts.start.is_some_and(|s| m.log_time < s)
                    || opts.end.is_some_and(|e| m.log_time > e));
                let topic_ok = opts
                    .topics
                    .as_ref()
                    .is_none_or(|t| t.iter().any(|t| *t == m.channel.topic));
                if in_range && topic_ok {
                    items.push(Item::Copy(m));
                } else {
                    tally.skipped += 1;
                }
            }
            Event::Attachment {
                name,
                media_type,
                log_time,
                data,
            } => items.push(Item::Attachment {
                name,
                media_type,
                log_time,
                data,
            }),
            Event::Metadata { name, entries } => items.push(Item::Metadata { name, entries }),
            _ => {}
        }
        if items.len() >= COPY_BATCH {
            items.push(Item::Progress(reader.offset()));
            sink.write(Batch {
                items: std::mem::take(&mut items),
                bytes: Vec::new(),
            })?;
        }
    }
    items.push(Item::Progress(reader.offset()));
    sink.write(Batch {
        items,
        bytes: Vec::new(),
    })
}

/// The sample loop's state.
struct Run<'o> {
    chain: Chain,
    opts: &'o ReplaySettings,
    ch: Channels,
    scoring: Scoring,
    tally: Tally,
    next_body: u64,
    actuators: Vec<String>,
}

/// One report through the sink.
fn report(sink: &mut Sink<'_>, item: Item) -> Result<(), ReplayError> {
    sink.write(Batch {
        items: vec![item],
        bytes: Vec::new(),
    })
}

/// `v` split into the chain's segments' runs of `counts`.
fn split<'a, T>(v: &'a [T], counts: &[usize]) -> Vec<&'a [T]> {
    let mut out = Vec::with_capacity(counts.len());
    let mut at = 0;
    for &c in counts {
        out.push(v.get(at..at + c).unwrap_or_default());
        at += c;
    }
    out
}

impl Run<'_> {
    fn selected(&self, topic: &str, t: u64) -> bool {
        let o = self.opts;
        !(o.start.is_some_and(|s| t < s) || o.end.is_some_and(|e| t > e))
            && o.topics
                .as_ref()
                .is_none_or(|ts| ts.iter().any(|x| x == topic))
    }

    /// Every sample of `log` through the estimator and the prediction.
    fn samples(
        &mut self,
        log: &Log,
        est: &mut ChainEstimator,
        sink: &mut Sink<'_>,
    ) -> Result<(), ReplayError> {
        let chain = self.chain;
        let n = chain.len();
        // (one copy of the chain for the run: the loop borrows `self` mutably)
        let sensors: Vec<usize> = chain
            .links()
            .iter()
            .map(|l| l.segment.n_sensors())
            .collect();
        let actuators: Vec<usize> = chain
            .links()
            .iter()
            .map(|l| l.segment.n_actuators())
            .collect();
        let (n_sensors, n_actuators) = (sensors.iter().sum(), actuators.iter().sum::<usize>());
        let (mut ip, mut im, mut it) = (0, 0, 0);
        let mut held: Option<usize> = None;
        let mut memory = chain.initial_memory();
        // the last prediction: its states extrapolated along its
        // sensitivity to the next pressures start the next solve
        let mut last: Option<ChainEquilibrium> = None;
        let mechanics = EquilibriumSettings::default();
        let s = &log.sensors;
        if !s.is_empty() && s.width != n_sensors {
            report(
                sink,
                Item::Diagnostic(Diagnostic {
                    topic: TOPIC_SENSORS.into(),
                    log_time: s.time_ns.first().copied(),
                    kind: DiagnosticKind::BadValue,
                    message: format!(
                        "{} sensor lengths per sample, the chain has {n_sensors}: no sample can be estimated",
                        s.width
                    ),
                }),
            )?;
        }
        for k in 0..s.len() {
            let t = s.time_ns[k];
            // the pressures held at t, the markers and the truth logged at t
            while ip < log.pressures.len() && log.pressures.time_ns[ip] <= t {
                held = Some(ip);
                ip += 1;
            }
            while im < log.markers.len() && log.markers.time_ns[im] < t {
                im += 1;
            }
            let truth = log.truth_states.as_ref().and_then(|ts| {
                while it < ts.time_ns.len() && ts.time_ns[it] < t {
                    it += 1;
                }
                (ts.time_ns.get(it) == Some(&t)).then(|| &ts.states[it])
            });
            if !self.selected(TOPIC_SENSORS, t) {
                continue;
            }
            self.tally.samples += 1;
            if s.width != n_sensors {
                report(
                    sink,
                    Item::Reject(Diagnostic {
                        topic: TOPIC_SENSORS.into(),
                        log_time: Some(t),
                        kind: DiagnosticKind::BadValue,
                        message: format!("{} lengths, the chain has {n_sensors} sensors", s.width),
                    }),
                )?;
                continue;
            }
            let mut lengths = s.lengths[k].clone();
            let mut valid = s.valid[k].clone();
            for j in 0..n_sensors {
                let l = lengths[j];
                if valid[j] && !(l.is_finite() && l > 0.0) {
                    report(
                        sink,
                        Item::Diagnostic(Diagnostic {
                            topic: TOPIC_SENSORS.into(),
                            log_time: Some(t),
                            kind: DiagnosticKind::BadValue,
                            message: format!("length {j} is {l} m: taken as no reading"),
                        }),
                    )?;
                    valid[j] = false;
                }
                if !valid[j] {
                    lengths[j] = 0.0;
                    self.tally.invalid_readings += 1;
                }
            }
            let pressures = match held.filter(|_| self.selected(TOPIC_PRESSURES, t)) {
                None => None,
                Some(i) => {
                    let p = &log.pressures.pressures[i];
                    let why = if p.len() != n_actuators {
                        Some(format!(
                            "{} pressures, the chain has {n_actuators} actuators",
                            p.len()
                        ))
                    } else {
                        split(p, &actuators)
                            .iter()
                            .zip(chain.links())
                            .enumerate()
                            .find_map(|(i, (p, l))| {
                                implausible_pressures(p, l.segment.max_pressure())
                                    .map(|w| format!("segment {i}: {w}"))
                            })
                    };
                    match why {
                        None => {
                            self.tally.pressures_used += 1;
                            Some(p.as_slice())
                        }
                        Some(w) => {
                            self.tally.pressures_rejected += 1;
                            report(
                                sink,
                                Item::Diagnostic(Diagnostic {
                                    topic: TOPIC_PRESSURES.into(),
                                    log_time: Some(t),
                                    kind: DiagnosticKind::BadValue,
                                    message: format!("{w}: estimating without pressures"),
                                }),
                            )?;
                            None
                        }
                    }
                }
            };
            let markers = (im < log.markers.len()
                && log.markers.time_ns[im] == t
                && self.selected(TOPIC_MARKERS, t))
            .then(|| MarkersMsg {
                timestamp: Time::from_ns(t),
                frame_id: FRAME_MOUNT.into(),
                reference: log.markers.reference.clone(),
                positions: log.markers.positions[im]
                    .iter()
                    .map(|p| (!p.iter().any(|x| x.is_nan())).then_some(*p))
                    .collect(),
            });
            let rows = split(&lengths, &sensors);
            let vrows = split(&valid, &sensors);
            let prows = pressures.map(|p| split(p, &actuators));
            let m = ChainMeasurement {
                lengths: &rows,
                valid: Some(&vrows),
                pressures: prows.as_deref(),
            };
            if !self.opts.estimator.tracking {
                // every sample stands alone, a cold start (`--no-tracking`)
                est.reset();
            }
            let e = match est.estimate(&m) {
                Ok(e) => e,
                Err(err) => {
                    self.tally.non_converged += 1;
                    report(
                        sink,
                        Item::Reject(Diagnostic {
                            topic: TOPIC_SENSORS.into(),
                            log_time: Some(t),
                            kind: DiagnosticKind::Estimator,
                            message: err.to_string(),
                        }),
                    )?;
                    continue;
                }
            };
            self.tally.estimated += 1;
            self.tally.iterations += u64::from(e.report.iterations);
            self.tally.evaluations += u64::from(e.report.evaluations);
            self.tally.max_iterations = self.tally.max_iterations.max(e.report.iterations);
            // the open-loop prediction, warm from the last, its own memory
            let predicted = match &prows {
                None => None,
                Some(p) => {
                    let start = last
                        .as_ref()
                        .map(|eq| eq.extrapolate(p).unwrap_or(eq.states));
                    let start = start.as_ref().map(|s| &s[..n]);
                    match chain.solve(p, &memory[..n], start, &mechanics) {
                        Ok(eq) => {
                            self.tally.predicted += 1;
                            self.tally.prediction_evaluations += u64::from(eq.report.evaluations);
                            for (i, link) in chain.links().iter().enumerate() {
                                memory[i].commit(&link.segment, &eq.paths[i]);
                            }
                            last = Some(eq);
                            Some(eq.states().to_vec())
                        }
                        Err(_) => {
                            self.tally.prediction_failed += 1;
                            None
                        }
                    }
                }
            };
            if let Some(truth) = truth {
                self.add_truth(&e, truth, predicted.as_deref());
            }
            let (err_e, err_p) = match &markers {
                Some(mk) => self.score(mk, &e, predicted.as_deref(), pressures),
                None => (None, None),
            };
            self.write(
                sink,
                t,
                &e,
                &rows,
                &vrows,
                prows.as_deref(),
                predicted.as_deref(),
                markers.as_ref(),
                (err_e, err_p),
            )?;
        }
        Ok(())
    }

    /// The truth differences of the estimate and the prediction.
    fn add_truth(&mut self, e: &ChainEstimate, truth: &[[f64; 4]], predicted: Option<&[State]>) {
        let truth: Vec<State> = truth
            .iter()
            .map(|q| State::new(q[0], q[1], q[2], q[3]))
            .collect();
        self.scoring.add_truth(e.states(), &truth, predicted);
        let t = &mut self.tally;
        t.estimate_n += 1;
        for (i, (q, b)) in e.states().iter().zip(truth.iter()).enumerate() {
            let (a, b) = (q.to_array(), b.to_array());
            for c in 0..4 {
                t.estimate_sq[i][c] += (a[c] - b[c]).powi(2);
            }
        }
        if let Some(p) = predicted {
            t.predicted_n += 1;
            for (i, (q, b)) in p.iter().zip(truth.iter()).enumerate() {
                let (a, b) = (q.to_array(), b.to_array());
                for c in 0..4 {
                    t.predicted_sq[i][c] += (a[c] - b[c]).powi(2);
                }
            }
        }
    }

    /// Eq. 20 of the estimate's and the prediction's tips at the markers.
    fn score(
        &mut self,
        mk: &MarkersMsg,
        e: &ChainEstimate,
        predicted: Option<&[State]>,
        pressures: Option<&[f64]>,
    ) -> (Option<f64>, Option<f64>) {
        let group = group(&self.actuators, pressures).into_owned();
        let at = |tip: Isometry3<f64>, refs: &[[f64; 2]], out: &mut [Point3<f64>]| {
            for (o, r) in out.iter_mut().zip(refs.iter()) {
                *o = tip * Point3::new(r[0], r[1], 0.0);
            }
        };
        let tip_e = self.chain.tip_pose(e.states());
        let mut est = |refs: &[[f64; 2]], out: &mut [Point3<f64>]| at(tip_e, refs, out);
        match predicted {
            Some(p) => {
                let tip_p = self.chain.tip_pose(p);
                let mut pred = |refs: &[[f64; 2]], out: &mut [Point3<f64>]| at(tip_p, refs, out);
                self.scoring
                    .add_markers(mk, &group, &mut est, Some(&mut pred))
            }
            None => self.scoring.add_markers(mk, &group, &mut est, None),
        }
    }

    /// One sample's outputs.
    #[allow(clippy::too_many_arguments)]
    fn write(
        &mut self,
        sink: &mut Sink<'_>,
        t: u64,
        e: &ChainEstimate,
        lengths: &[&[f64]],
        valid: &[&[bool]],
        pressures: Option<&[&[f64]]>,
        predicted: Option<&[State]>,
        markers: Option<&MarkersMsg>,
        (err_e, err_p): (Option<f64>, Option<f64>),
    ) -> Result<(), ReplayError> {
        let chain = &self.chain;
        let ts = Time::from_ns(t);
        let nan = |x: f64| if x.is_finite() { x } else { f64::NAN };
        let cov = e.covariance;
        for (i, link) in chain.links().iter().enumerate() {
            let ns = link.segment.n_sensors();
            let r = &e.residuals[i][..ns];
            let msg = proto::EstimateProto {
                timestamp: Some(ts.into()),
                state: Some(e.states[i].into()),
                std: e.state_std(i).iter().map(|&v| nan(v)).collect(),
                covariance: (0..16)
                    .map(|k| nan(cov[(4 * i + k / 4, 4 * i + k % 4)]))
                    .collect(),
                data_rank: 0,
                weights: (0..ns)
                    .map(|j| {
                        if valid[i][j] && !e.is_flagged(i, j) {
                            1.0
                        } else {
                            0.0
                        }
                    })
                    .collect(),
                flagged: (0..ns).map(|j| e.is_flagged(i, j)).collect(),
                residuals: r.iter().map(|&x| nan(x)).collect(),
                modelled_lengths: (0..ns)
                    .map(|j| {
                        if valid[i][j] {
                            lengths[i][j] - r[j]
                        } else {
                            f64::NAN
                        }
                    })
                    .collect(),
                solver: Some(proto::Solver {
                    status: format!("{:?}", e.report.status),
                    converged: e.report.converged(),
                    iterations: e.report.iterations,
                    evaluations: e.report.evaluations,
                    final_cost: e.report.final_cost,
                }),
                marker_error: err_e.unwrap_or(f64::NAN),
                exact_model_probability: e.exact_model_probability,
            };
            sink.w.write_proto(self.ch.state[i], t, &msg)?;
            if let (Some(q), Some(p)) = (predicted, pressures) {
                let msg = proto::PredictionProto {
                    timestamp: Some(ts.into()),
                    state: Some(q[i].into()),
                    pressures: p[i].to_vec(),
                    marker_error: err_p.unwrap_or(f64::NAN),
                };
                sink.w.write_proto(self.ch.predicted[i], t, &msg)?;
            }
        }
        let tip = pose(&chain.tip_pose(e.states()));
        sink.w.write_foxglove(
            self.ch.tip,
            t,
            &fox::PoseInFrame {
                timestamp: Some(ts.into()),
                frame_id: FRAME_MOUNT.into(),
                pose: Some(tip),
            },
        )?;
        if t < self.next_body {
            return Ok(());
        }
        let transform = |parent: String, child: String, p: fox::Pose| fox::FrameTransform {
            timestamp: Some(ts.into()),
            parent_frame_id: parent,
            child_frame_id: child,
            translation: p.position,
            rotation: p.orientation,
        };
        let mut transforms = vec![transform(FRAME_MOUNT.into(), FRAME_TOP_CAP.into(), tip)];
        let mut segments = |states: &[State], suffix: &str| {
            for (i, (link, q)) in chain.links().iter().zip(states.iter()).enumerate() {
                let parent = match i {
                    0 => FRAME_MOUNT.to_string(),
                    _ => segment_frame(i - 1, suffix),
                };
                let p = pose(&top_cap_pose(&link.segment, q));
                transforms.push(transform(parent, segment_frame(i, suffix), p));
            }
        };
        segments(e.states(), "");
        if let Some(p) = predicted {
            segments(p, "_predicted");
        }
        sink.w
            .write_foxglove(self.ch.tf, t, &fox::FrameTransforms { transforms })?;
        let scene = chain_scene(chain, ts, e.states(), predicted, markers);
        sink.w.write_foxglove(self.ch.body, t, &scene)?;
        self.next_body = if self.opts.body_rate > 0.0 {
            t + (1e9 / self.opts.body_rate) as u64
        } else {
            t
        };
        Ok(())
    }

    /// The closing account.
    fn summary(
        &self,
        input: &Path,
        output: &Path,
        log: &Log,
        sink: &Sink<'_>,
        (model_source, estimator): (String, ChainEstimatorSummary),
        started: Instant,
    ) -> ReplaySummary {
        let t = &self.tally;
        let rms = |sq: &[[f64; 4]], n: u64| -> Vec<[f64; 4]> {
            if n == 0 {
                return Vec::new();
            }
            sq.iter()
                .map(|v| v.map(|x| (x / n as f64).sqrt()))
                .collect()
        };
        let mut out = ReplaySummary {
            input: input.display().to_string(),
            output: output.display().to_string(),
            model: model_source,
            complete: log.complete,
            error: (!log.complete).then(|| {
                log.problems
                    .last()
                    .cloned()
                    .unwrap_or_else(|| "the input could not be read to its end".into())
            }),
            markers: self.scoring.markers(),
            truth: self.scoring.truth(),
            chain: Some(ChainSummary {
                segments: self.chain.len(),
                estimator,
                estimate_rms_error: rms(&t.estimate_sq, t.estimate_n),
                predicted_rms_error: rms(&t.predicted_sq, t.predicted_n),
            }),
            diagnostics: sink.tally.diagnostics,
            ..ReplaySummary::default()
        };
        out.samples.input = t.samples;
        out.samples.output = t.estimated;
        out.samples.rejected = sink.tally.rejected;
        out.samples.rejected_by_reason = sink.tally.rejected_by_reason.clone();
        out.samples.invalid_readings = t.invalid_readings;
        let r = &mut out.records;
        r.messages_read = t.messages_read;
        r.copied = sink.tally.copied;
        r.skipped = t.skipped;
        r.pressures = (t.pressures_used, t.pressures_rejected);
        r.markers = (log.markers.len() as u64, 0);
        r.truth = (
            log.truth_states
                .as_ref()
                .map_or(0, |s| s.time_ns.len() as u64),
            0,
        );
        r.unknown_topics = log.other_topics.clone();
        r.bad_records = log.rejected;
        let v = &mut out.solver;
        let n_out = t.estimated.max(1) as f64;
        v.mean_iterations = t.iterations as f64 / n_out;
        v.mean_evaluations = t.evaluations as f64 / n_out;
        v.max_iterations = t.max_iterations;
        v.non_converged = t.non_converged;
        v.prediction_failed = t.prediction_failed;
        v.prediction_mean_evaluations =
            t.prediction_evaluations as f64 / (t.predicted.max(1) as f64);
        out.wall_time = started.elapsed().as_secs_f64();
        out
    }
}
