//! `softskin replay`: a log's samples through the estimator into a new MCAP file.

use crate::simulate::input_error;
use crate::{out, CliError};
use indicatif::{ProgressBar, ProgressStyle};
use softskin_core::estimate::Settings as EstSettings;
use softskin_replay::replay::{default_output, replay, ReplayOptions};
use softskin_replay::{input_summary, Compression, Overwrite, WriterOptions};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `softskin replay`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP log.
    pub input: PathBuf,
    /// Output MCAP file (default: INPUT.replay.mcap beside the input). Never the input itself.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Replace the output if it exists (a regular file; never the input, a device or a folder).
    #[arg(long)]
    pub force: bool,
    /// A preset name or model file that overrides the log's model attachment.
    #[arg(long)]
    pub model: Option<String>,
    /// Input topics to read, comma-separated (default: all); others are neither used nor copied.
    #[arg(long, value_delimiter = ',')]
    pub topics: Option<Vec<String>>,
    /// First log time to read, in s (inclusive).
    #[arg(long, allow_negative_numbers = true)]
    pub start: Option<f64>,
    /// Last log time to read, in s (inclusive).
    #[arg(long, allow_negative_numbers = true)]
    pub end: Option<f64>,
    // The estimator's flags win over the model's [estimator] section; absent,
    // the section's value is used, else the estimator's default (the help
    // text says so, with the current default from the core).
    #[arg(long, value_name = "MM", allow_negative_numbers = true, help = from_model(
        "Standard deviation of a sensor reading, in mm",
        &format!("{} mm", EstSettings::default().sensor_noise * 1e3)))]
    pub sensor_noise: Option<f64>,
    #[arg(long, value_name = "KX,KY,LAMBDA,ALPHA", help = from_model(
        "Stationary spread of the model's error e = q - g(q, p), KX,KY,LAMBDA,ALPHA (1/m, 1/m, -, rad)",
        &fours(&EstSettings::default().model_error)))]
    pub model_error: Option<String>,
    #[arg(long, value_name = "N", allow_negative_numbers = true, help = from_model(
        "Correlation time of the model's error, in samples (ticks)",
        &EstSettings::default().model_error_ticks.to_string()))]
    pub model_error_ticks: Option<f64>,
    #[arg(long, value_name = "PA", allow_negative_numbers = true, help = from_model(
        "Correlation length of the model's error in pressure, in Pa",
        &format!("{} Pa", EstSettings::default().model_error_pressure)))]
    pub model_error_pressure: Option<f64>,
    #[arg(long, value_name = "PA", allow_negative_numbers = true, help = from_model(
        "Standard deviation of a logged pressure, in Pa",
        &format!("{} Pa", EstSettings::default().pressure_noise)))]
    pub pressure_noise: Option<f64>,
    #[arg(long, value_name = "PA", allow_negative_numbers = true, help = from_model(
        "Random walk of pressures that are not logged, in Pa per sample",
        &format!("{} Pa", EstSettings::default().pressure_walk)))]
    pub pressure_walk: Option<f64>,
    /// Every sample alone: no estimate carried from one sample to the next (each starts cold).
    #[arg(long)]
    pub no_tracking: bool,
    /// Rate of the 3-D view (/softskin/body scene updates and /tf) in Hz of log time; 0: every sample.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub body_rate: f64,
    /// Chunk compression of the output: zstd, lz4 or none.
    #[arg(long, default_value = "zstd")]
    pub compression: Compression,
    /// Print the closing summary as one JSON object (with the input summary under "log").
    #[arg(long)]
    pub json: bool,
    /// Bad records printed on stderr before the rest are only counted.
    #[arg(long, default_value_t = 20)]
    pub max_reports: u64,
}

fn seconds(name: &str, v: Option<f64>) -> Result<Option<u64>, CliError> {
    match v {
        None => Ok(None),
        Some(s) if s.is_finite() && s >= 0.0 => Ok(Some((s * 1e9).round() as u64)),
        Some(s) => Err(CliError::Input(format!(
            "--{name}: must be >= 0 s, got {s}"
        ))),
    }
}

/// The help of an estimator flag: what it is, and that its default is the
/// model's `[estimator]` section, else the estimator's `default`.
fn from_model(what: &str, default: &str) -> String {
    format!("{what} (default: the model's [estimator] section, else {default})")
}

/// `v` as text for `--model-error` (its default in `--help`).
fn fours(v: &[f64; 4]) -> String {
    v.map(|x| x.to_string()).join(",")
}

/// `--NAME KX,KY,LAMBDA,ALPHA`: four finite numbers > 0.
fn four(name: &str, v: &str) -> Result<[f64; 4], CliError> {
    let bad = || {
        CliError::Input(format!(
            "--{name}: expected 4 numbers > 0, KX,KY,LAMBDA,ALPHA (1/m, 1/m, -, rad), got {v:?}"
        ))
    };
    let parts: Vec<f64> = v
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    match <[f64; 4]>::try_from(parts) {
        Ok(a) if a.iter().all(|x| x.is_finite() && *x > 0.0) => Ok(a),
        _ => Err(bad()),
    }
}

/// `--NAME VALUE`: a finite number > 0 (in `unit`).
fn positive(name: &str, v: f64, unit: &str) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::Input(format!(
            "--{name}: must be finite and > 0{unit}, got {v}"
        )))
    }
}

/// Runs the command; prints as it goes. `Ok` carries the final text.
pub fn run(args: &Args) -> Result<String, CliError> {
    let mut opts = ReplayOptions {
        model: args.model.clone(),
        topics: args.topics.clone(),
        start: seconds("start", args.start)?,
        end: seconds("end", args.end)?,
        body_rate: args.body_rate,
        writer: WriterOptions {
            compression: args.compression,
            ..WriterOptions::default()
        },
        overwrite: Overwrite::when(args.force),
        ..ReplayOptions::default()
    };
    // the flags win over the model's [estimator] section (`ReplayOptions::
    // estimator_overrides`); each is checked before the input is read
    let o = &mut opts.estimator_overrides;
    if let Some(mm) = args.sensor_noise {
        if !(mm.is_finite() && mm > 0.0) {
            return Err(CliError::Input(format!(
                "--sensor-noise: must be > 0 mm, got {mm}"
            )));
        }
        o.sensor_noise = Some(mm * 1e-3);
    }
    if let Some(v) = &args.model_error {
        o.model_error = Some(four("model-error", v)?.to_vec());
    }
    let pos =
        |name: &str, v: Option<f64>, unit: &str| v.map(|v| positive(name, v, unit)).transpose();
    o.model_error_ticks = pos("model-error-ticks", args.model_error_ticks, " samples")?;
    o.model_error_pressure = pos("model-error-pressure", args.model_error_pressure, " Pa")?;
    o.pressure_noise = pos("pressure-noise", args.pressure_noise, " Pa")?;
    o.pressure_walk = pos("pressure-walk", args.pressure_walk, " Pa")?;
    // not a key of the section: the base setting
    opts.estimator.tracking = !args.no_tracking;
    softskin_files::check_input(&args.input).map_err(|e| CliError::Input(e.to_string()))?;
    if let Some(m) = &args.model {
        // before anything is printed: a bad --model (its [estimator] section
        // too) is the whole answer
        let model = crate::simulate::load_model(m)?;
        // what the flags above do not check (the estimator's own rules), with
        // the model's section; a log's own model is checked by the replay
        opts.estimator_settings(Some(&model))
            .0
            .validate()
            .map_err(|err| CliError::Input(err.to_string()))?;
    }
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.input));
    // before reading anything: the output may not be written there
    softskin_files::check_output(&output, &[&args.input], opts.overwrite)
        .map_err(|e| CliError::Input(e.to_string()))?;
    let log = input_summary(&args.input).map_err(input_error)?;
    if let Some(topics) = &args.topics {
        let present: Vec<&str> = log.channels.iter().map(|c| c.topic.as_str()).collect();
        if let Some(t) = topics.iter().find(|t| !present.contains(&t.as_str())) {
            return Err(CliError::Input(format!(
                "--topics: {t:?} is not a topic of {} (it has {})",
                args.input.display(),
                present.join(", ")
            )));
        }
    }
    if !args.json {
        out::say(&format!("{log}\n"));
    }
    let terminal = std::io::stderr().is_terminal();
    let bar = if terminal {
        let b = ProgressBar::new(log.size);
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} replay [{bar:40}] {bytes}/{total_bytes} ({eta})",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let mut reported = 0u64;
    let max = args.max_reports;
    let result = replay(
        &args.input,
        &output,
        &opts,
        &mut |bytes| bar.set_position(bytes),
        &mut |d| {
            reported += 1;
            if reported <= max {
                bar.suspend(|| out::warn(&d.to_string()));
            }
        },
    );
    bar.finish_and_clear();
    if reported > max {
        out::warn(&format!(
            "{} more bad records not shown (all are /softskin/log lines in the output)",
            reported - max
        ));
    }
    let summary = result.map_err(input_error)?;
    let text = if args.json {
        let mut v = serde_json::to_value(&summary).map_err(|e| CliError::Failed(e.to_string()))?;
        if let (Some(o), Ok(l)) = (v.as_object_mut(), serde_json::to_value(&log)) {
            o.insert("log".into(), l);
        }
        serde_json::to_string_pretty(&v).map_err(|e| CliError::Failed(e.to_string()))?
    } else {
        summary.to_string()
    };
    if let Some(e) = &summary.error {
        out::say(&text);
        return Err(CliError::Failed(e.clone()));
    }
    Ok(text)
}
