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

//!
//! The replay is a pipeline of stages, each one job in its own file:
//! `input` (reading, checks, samples), `estimation`, `prediction`
//! (the open-loop model), `render` (with `scoring` and the `scene`)
//! and `sink` (writing), spread over [`ReplaySettings::threads`] threads
//! (`pipeline`); the output's bytes do not depend on the number of
//! threads.

mod chain;
mod diagnostic;
mod estimation;
mod input;
mod item;
mod model_choice;
mod options;
mod pipeline;
mod prediction;
mod render;
mod scene;
mod scoring;
mod sink;

pub use diagnostic::{Diagnostic, DiagnosticKind};
pub use options::ReplaySettings;

use crate::error::ReplayError;
use crate::reader::{read_attachment, read_summary, LogReader};
use crate::schema::*;
use crate::summary::{fmt_time, ReplaySummary};
use crate::writer::LogWriter;
use model_choice::{layout_mismatch, model_from_bytes, model_from_options};
use softskin_files::check_output;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Replays `input` into `output` (see the module docs). `on_progress` gets
/// the bytes read so far now and then; `on_diagnostic` every bad record
/// (both on the calling thread).
///
/// Returns the summary also when the input could not be read to its end
/// (`complete = false`: the output is finished and holds everything up to
/// there). Errors: the input cannot be opened or is not MCAP at all, no
/// model, an invalid model, the output cannot be written.
pub fn replay(
    input: &Path,
    output: &Path,
    opts: &ReplaySettings,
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
    let mut attached_bytes = None;
    {
        let mut f = File::open(input).map_err(ReplayError::io(input))?;
        if let Ok(Some(sum)) = read_summary(&mut f) {
            if let Some(ix) = sum
                .attachment_indexes
                .iter()
                .find(|a| a.name == ATTACHMENT_MODEL)
            {
                if let Ok(bytes) = read_attachment(&mut f, ix) {
                    attached_bytes = Some(bytes);
                }
            }
        }
    }
    if attached_bytes.is_none() && opts.model.is_none() {
        attached_bytes = model_choice::streamed_attachment(input);
    }
    // a chain (given, or the log's): the chain's replay
    if let Some((chain, source)) =
        model_choice::chain_of(opts.model.as_deref(), attached_bytes.as_deref())?
    {
        return chain::replay_chain(
            input,
            output,
            opts,
            chain,
            source,
            on_progress,
            on_diagnostic,
            started,
        );
    }
    let attached = attached_bytes.map(|b| model_from_bytes(&b));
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
    let out = render::Outputs {
        state: w.proto_channel(TOPIC_STATE, SCHEMA_ESTIMATE)?,
        predicted: w.proto_channel(TOPIC_PREDICTED, SCHEMA_PREDICTION)?,
        tip: w.foxglove_channel::<fox::PoseInFrame>(TOPIC_TIP)?,
        body: w.foxglove_channel::<fox::SceneUpdate>(TOPIC_BODY)?,
        tf: w.foxglove_channel::<fox::FrameTransforms>(TOPIC_TF)?,
        log: w.foxglove_channel::<fox::Log>(TOPIC_LOG)?,
    };
    let mut sink = sink::Sink::new(w, out.log, on_progress, on_diagnostic);
    if let Some(why) = mismatch {
        sink.diagnostic(&Diagnostic {
            topic: String::new(),
            log_time: None,
            kind: DiagnosticKind::ModelMismatch,
            message: why,
        });
    }
    let stages = pipeline::Stages {
        input: input::Input::new(opts, input.into(), reader, first, model, model_source),
        estimation: estimation::Estimation::default(),
        prediction: prediction::Prediction::default(),
        render: render::Render::new(out, opts.body_rate),
    };
    let st = pipeline::run(stages, &mut sink, opts.threads)?;
    let mut model_source = st.input.model_source.clone();
    if st.input.model.is_none() && st.input.tally.samples == 0 {
        // nothing to estimate; still say where a model would have come from
        model_source = "none".into();
    }
    let summary = summary(input, output, &st, &sink.tally, model_source, opts, started);
    let model_toml = st
        .input
        .model
        .as_ref()
        .and_then(|m| m.to_toml_string().ok());
    let estimator = serde_json::to_string(&summary.estimator).ok();
    let meta = replay_metadata(&summary, model_toml, estimator);
    sink.w.metadata(METADATA_REPLAY, meta)?;
    sink.w.finish()?;
    Ok(summary)
}

/// The `softskin.replay` metadata of a replay's output: the input, the
/// model (and its TOML), the estimator's settings (JSON), the counts, and
/// whether the input was read whole (a segment's replay and a chain's).
pub(super) fn replay_metadata(
    s: &ReplaySummary,
    model_toml: Option<String>,
    estimator: Option<String>,
) -> BTreeMap<String, String> {
    let mut meta = BTreeMap::new();
    meta.insert("input".into(), s.input.clone());
    meta.insert("model".into(), s.model.clone());
    if let Some(t) = model_toml {
        meta.insert("model_toml".into(), t);
    }
    if let Some(t) = estimator {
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
    meta
}

/// The closing account, from the stages' counts.
fn summary(
    input: &Path,
    output: &Path,
    st: &pipeline::Stages<'_>,
    sink: &sink::SinkTally,
    model_source: String,
    opts: &ReplaySettings,
    started: Instant,
) -> ReplaySummary {
    let i = &st.input.tally;
    let e = &st.estimation.tally;
    let p = &st.prediction.tally;
    let mut s = ReplaySummary {
        input: input.display().to_string(),
        output: output.display().to_string(),
        complete: i.complete,
        error: i.error.clone(),
        model: model_source,
        // the model does not change once the estimator is built: these are
        // the settings it was built with
        estimator: opts.estimator_settings(st.input.model.as_ref()).1,
        records: i.records.clone(),
        markers: st.render.scoring.markers(),
        truth: st.render.scoring.truth(),
        diagnostics: sink.diagnostics,
        ..ReplaySummary::default()
    };
    s.records.copied = sink.copied;
    s.samples.input = i.samples;
    s.samples.missing = i.missing;
    s.samples.rejected = sink.rejected;
    s.samples.rejected_by_reason = sink.rejected_by_reason.clone();
    s.samples.output = e.estimated;
    s.samples.invalid_readings = e.invalid_readings;
    let out_n = e.estimated.max(1) as f64;
    s.solver.mean_iterations = e.iterations as f64 / out_n;
    s.solver.mean_evaluations = e.evaluations as f64 / out_n;
    s.solver.max_iterations = e.max_iterations;
    s.solver.non_converged = e.non_converged;
    s.solver.prediction_failed = p.failed;
    s.solver.prediction_mean_evaluations = p.evaluations as f64 / (p.predicted as f64).max(1.0);
    s.wall_time = started.elapsed().as_secs_f64();
    s
}

/// The default output path of a replay: `NAME.replay.mcap` beside the input.
pub fn default_output(input: &Path) -> PathBuf {
    let stem = input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    input.with_file_name(format!("{stem}.replay.mcap"))
}
