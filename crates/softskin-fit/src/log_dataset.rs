//! A log (read by `softskin-replay`) as a [`Dataset`]: the samples of `/skin/sensors`,
//! each with the pressures last logged at or before it and the markers
//! logged at the same time (within half a sensor period), for the offline
//! fits (`softskin diagnose`, `softskin factorial`).

use crate::error::FitError;
use crate::{Dataset, Noise, Sample};
use softskin_model::{ChainFile, ChainModel, ModelFile};
use softskin_replay::log::Log;

/// The model a fit on a log starts from: a segment's model file, or an
/// arm's chain file with every segment inline (issue 21).
// (one per run: the size difference costs nothing, a box would cost a
// level of indirection at every use)
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum LogModel {
    /// A segment's model file.
    Segment(ModelFile),
    /// A chain file, every segment inline ([`ChainModel::inlined`]).
    Chain(ChainFile),
}

impl LogModel {
    /// A chain model as a fit's subject: its file with every segment
    /// inline.
    pub fn of_chain(chain: &ChainModel) -> LogModel {
        LogModel::Chain(chain.inlined())
    }

    /// The segment's model file; a chain is [`FitError::NoModel`] for
    /// the fits that take a segment's log only (`factorial`, `calibrate`;
    /// [`chains_not_built`]), `log` naming the log in the error.
    pub fn segment(self, log: &std::path::Path) -> Result<ModelFile, FitError> {
        match self {
            LogModel::Segment(m) => Ok(m),
            LogModel::Chain(c) => Err(FitError::NoModel {
                log: log.display().to_string(),
                reason: chains_not_built(c.segments.len(), &c.name),
            }),
        }
    }
}

/// Why factorial and calibrate refuse a chain's log (`n` segments, chain
/// `name`): the one wording for the CLI and Python.
pub fn chains_not_built(n: usize, name: &str) -> String {
    format!(
        "a chain's log ({n} segments, {name}): factorial and calibrate fit one segment's log; \
         for chains they are not built yet (issue 21; diagnose takes a chain's log)"
    )
}

/// The model a fit on `log` (read from `path`) uses when none is given:
/// the log's own (attached, or in its metadata; a chain's log its chain
/// file, every segment inline) with where it came from; else
/// [`FitError::NoModel`]. The one rule for the CLI's `diagnose` and for
/// Python's.
pub fn log_subject(log: &Log, path: &std::path::Path) -> Result<(LogModel, String), FitError> {
    if let Some(c) = &log.chain {
        let source = log.model_source.as_deref().unwrap_or("attached chain file");
        return Ok((LogModel::of_chain(c), format!("the log's ({source})")));
    }
    let (m, source) = log_model(log, path)?;
    Ok((LogModel::Segment(m), source))
}

/// The segment model a fit on `log` (read from `path`) uses when none
/// is given: the log's own (attached, or in its metadata) with where it
/// came from; else [`FitError::NoModel`], which says when the log is a
/// chain's (factorial and calibrate fit a segment's log;
/// [`chains_not_built`]). The one rule for the CLI's `factorial` and
/// `calibrate` and for Python.
pub fn log_model(log: &Log, path: &std::path::Path) -> Result<(ModelFile, String), FitError> {
    if let Some(m) = &log.model {
        let source = log.model_source.as_deref().unwrap_or("attached model");
        return Ok((m.clone(), format!("the log's ({source})")));
    }
    let reason = match &log.chain {
        Some(c) => chains_not_built(c.chain.len(), &c.file.name),
        None => "the log has no (valid) attached model, and none was given: give one (--model; Python: model=)"
            .into(),
    };
    Err(FitError::NoModel {
        log: path.display().to_string(),
        reason,
    })
}

/// The noise a simulated log records in its `softskin.truth` metadata
/// ([`Log::recorded_noise`]), as a fit's [`Noise`].
pub fn recorded_noise(log: &Log) -> Option<Noise> {
    log.recorded_noise().map(|n| Noise {
        marker: n.marker,
        sensor: n.sensor,
    })
}

/// The noise a fit weights its residuals by, and where each level came from.
#[derive(Clone, Debug, PartialEq)]
pub struct ChosenNoise {
    /// The levels (m).
    pub noise: Noise,
    /// Where the marker level came from: the argument's name, `recorded in
    /// the log` or `default`.
    pub marker_source: String,
    /// Where the sensor level came from.
    pub sensor_source: String,
    /// Set when the log records zero noise (a noise-free simulation): the
    /// default stood in for it, and this says so.
    pub warning: Option<String>,
}

/// The noise of a fit on `log` (`None`: arrays, no log), each level the
/// given one (`given`, m, with the names of the arguments that gave them
/// for the sources), else the log's recorded one, else the default
/// ([`Noise::default`]). A recorded zero (a noise-free simulation) cannot
/// whiten residuals: the default stands in for it, with a warning (issue
/// 15). The one rule for the CLI and Python.
pub fn choose_noise(log: Option<&Log>, given: [Option<f64>; 2], names: [&str; 2]) -> ChosenNoise {
    let default = Noise::default();
    let recorded = log.and_then(recorded_noise);
    let positive = |x: f64| (x > 0.0).then_some(x);
    let rec = [
        recorded.and_then(|n| positive(n.marker)),
        recorded.and_then(|n| positive(n.sensor)),
    ];
    let zero = recorded.is_some() && (rec[0].is_none() || rec[1].is_none());
    let pick = |i: usize, def: f64| match (given[i], rec[i]) {
        (Some(v), _) => (v, names[i].to_string()),
        (None, Some(v)) => (v, "recorded in the log".to_string()),
        (None, None) => (def, "default".to_string()),
    };
    let (marker, marker_source) = pick(0, default.marker);
    let (sensor, sensor_source) = pick(1, default.sensor);
    let warning = zero.then(|| {
        format!(
            "the log records zero noise (a noise-free simulation): its residuals are weighted by \
             the default noise instead (markers {:.3} mm, sensors {:.3} mm; {} / {} set them)",
            default.marker * 1e3,
            default.sensor * 1e3,
            names[0],
            names[1]
        )
    });
    ChosenNoise {
        noise: Noise { marker, sensor },
        marker_source,
        sensor_source,
        warning,
    }
}

/// The dataset of `log` with noise `noise`. Sensor rows before the first
/// pressure message are dropped (no command known); a missing or invalid
/// sensor reading is NaN, a marker not seen is NaN. Errors: no sensor
/// rows with pressures, or a log whose markers' references change.
pub fn to_dataset(log: &Log, noise: Noise) -> Result<Dataset, FitError> {
    let s = &log.sensors;
    let p = &log.pressures;
    let m = &log.markers;
    let refs = m.reference.clone();
    let period = if s.time_ns.len() >= 2 {
        (s.time_ns[s.time_ns.len() - 1] - s.time_ns[0]) / (s.time_ns.len() as u64 - 1)
    } else {
        0
    };
    let (mut ip, mut im) = (0usize, 0usize);
    let mut samples = Vec::with_capacity(s.len());
    for (i, &t) in s.time_ns.iter().enumerate() {
        while ip + 1 < p.len() && p.time_ns[ip + 1] <= t {
            ip += 1;
        }
        if p.is_empty() || p.time_ns[ip] > t {
            continue;
        }
        while im < m.len() && m.time_ns[im] + period / 2 < t {
            im += 1;
        }
        let markers = if im < m.len() && m.time_ns[im] <= t + period / 2 {
            m.positions[im].clone()
        } else {
            vec![[f64::NAN; 3]; refs.len()]
        };
        let sensors = s.lengths[i]
            .iter()
            .zip(s.valid[i].iter())
            .map(|(&l, &ok)| if ok { l } else { f64::NAN })
            .collect();
        samples.push(Sample {
            time_ns: t,
            pressures: p.pressures[ip].clone(),
            sensors,
            markers,
        });
    }
    Dataset::new(refs, samples, noise)
}
