//! `softskin replay`: a log's samples through the estimator into a new MCAP
//! file; several logs at once over the cores (`softskin_replay::many`).

use crate::simulate::input_error;
use crate::{out, CliError};
use indicatif::{ProgressBar, ProgressStyle};
use softskin_core::estimate::{EstimateError, EstimatorSettings};
use softskin_replay::many::{jobs, replay_many, result_json, BatchEvent, Job, Outputs};
use softskin_replay::replay::{default_output, replay, ReplaySettings};
use softskin_replay::{
    input_summary, Compression, InputSummary, Overwrite, ReplayError, ReplaySummary, WriterSettings,
};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `softskin replay`.
#[derive(clap::Args, Debug)]
#[command(after_help = MANY_HELP)]
pub struct Args {
    /// The MCAP log, or several (replayed at once over the cores).
    #[arg(value_name = "INPUT", required = true, num_args = 1..)]
    pub inputs: Vec<PathBuf>,
    /// Output MCAP file (default: INPUT.replay.mcap beside the input). Never the input itself. One input only.
    #[arg(short, long, conflicts_with = "output_dir")]
    pub output: Option<PathBuf>,
    /// Write each output into DIR as NAME.replay.mcap (DIR and its parents are created when missing).
    #[arg(long, value_name = "DIR")]
    pub output_dir: Option<PathBuf>,
    /// Threads in all (0: one per core): several files run at once, each file's pipeline gets the rest.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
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
        &format!("{} mm", EstimatorSettings::default().sensor_noise * 1e3)))]
    pub sensor_noise: Option<f64>,
    #[arg(long, value_name = "KX,KY,LAMBDA,ALPHA", help = from_model(
        "Stationary spread of the model's error e = q - g(q, p), KX,KY,LAMBDA,ALPHA (1/m, 1/m, -, rad)",
        &fours(&EstimatorSettings::default().model_error)))]
    pub model_error: Option<String>,
    #[arg(long, value_name = "N", allow_negative_numbers = true, help = from_model(
        "Correlation time of the model's error, in samples (ticks)",
        &EstimatorSettings::default().model_error_ticks.to_string()))]
    pub model_error_ticks: Option<f64>,
    #[arg(long, value_name = "PA", allow_negative_numbers = true, help = from_model(
        "Correlation length of the model's error in pressure, in Pa",
        &format!("{} Pa", EstimatorSettings::default().model_error_pressure)))]
    pub model_error_pressure: Option<f64>,
    #[arg(long, value_name = "PA", allow_negative_numbers = true, help = from_model(
        "Standard deviation of a logged pressure, in Pa",
        &format!("{} Pa", EstimatorSettings::default().pressure_noise)))]
    pub pressure_noise: Option<f64>,
    #[arg(long, value_name = "PA", allow_negative_numbers = true, help = from_model(
        "Random walk of pressures that are not logged, in Pa per sample",
        &format!("{} Pa", EstimatorSettings::default().pressure_walk)))]
    pub pressure_walk: Option<f64>,
    #[arg(long, value_name = "P", allow_negative_numbers = true, help = from_model(
        "Probability per sample, in [0, 0.5], that the model switches between exact and in error, \
         in the estimator's test of whether the model is exact; 0 turns the test off",
        &EstimatorSettings::default().exact_model_switch.to_string()))]
    pub exact_model_switch: Option<f64>,
    #[arg(long, value_name = "N", help = from_model(
        "Window of the sensor fault tests, in samples (1 to 16)",
        &EstimatorSettings::default().fault_window.to_string()))]
    pub fault_window: Option<usize>,
    #[arg(long, value_name = "CHI2", allow_negative_numbers = true, help = from_model(
        "Window chi-square of a sensor's innovations above which it is flagged faulty and left out",
        &EstimatorSettings::default().fault_chi2.to_string()))]
    pub fault_chi2: Option<f64>,
    #[arg(long, value_name = "CHI2", allow_negative_numbers = true, help = from_model(
        "Window chi-square below which a flagged sensor is taken back",
        &EstimatorSettings::default().readmit_chi2.to_string()))]
    pub readmit_chi2: Option<f64>,
    /// Every sample alone: no estimate carried from one sample to the next (each starts cold).
    #[arg(long)]
    pub no_tracking: bool,
    /// Rate of the 3-D view (/softskin/body scene updates and /tf) in Hz of log time; 0: every sample.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub body_rate: f64,
    /// Chunk compression of the output: zstd, lz4 or none.
    #[arg(long, default_value = "zstd")]
    pub compression: Compression,
    /// Print the closing summary as one JSON object (with the input summary under "log"); several inputs: one JSON array of them.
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

/// `--NAME VALUE` checked by the estimator's own rule for the setting
/// `set` writes (the default settings with `v` in place).
fn setting(name: &str, v: f64, set: impl FnOnce(&mut EstimatorSettings)) -> Result<f64, CliError> {
    let mut s = EstimatorSettings::default();
    set(&mut s);
    match s.validate() {
        Ok(()) => Ok(v),
        Err(EstimateError::Settings(bad)) => Err(CliError::Input(format!(
            "--{name}: must be {}, got {v}",
            bad.requirement
        ))),
        Err(e) => Err(CliError::Input(format!("--{name}: {e}"))),
    }
}

/// The help's closing part: several inputs.
const MANY_HELP: &str = "\
Several inputs: the files are replayed at once (--threads in all), each output beside its input \
or in --output-dir DIR as NAME.replay.mcap (two inputs of the same file name, or an output that \
is another input, are refused before anything runs). One line per file as it ends, then \
\"N replayed, M failed\"; with --json one JSON array of the per-file objects (a file not \
replayed at all: {\"input\", \"output\", \"complete\": false, \"error\", \"failed\": true}). \
Exit 0 when every file was replayed whole, 1 when any failed or was incomplete, 2 when the \
batch was refused (bad arguments, colliding outputs).";

/// The replay's options from the flags (each checked, naming its flag).
fn options(args: &Args) -> Result<ReplaySettings, CliError> {
    let mut opts = ReplaySettings {
        model: args.model.clone(),
        topics: args.topics.clone(),
        start: seconds("start", args.start)?,
        end: seconds("end", args.end)?,
        body_rate: args.body_rate,
        writer: WriterSettings {
            compression: args.compression,
            ..WriterSettings::default()
        },
        overwrite: Overwrite::when(args.force),
        threads: args.threads,
        ..ReplaySettings::default()
    };
    // the flags win over the model's [estimator] section (`ReplaySettings::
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
    o.exact_model_switch = args
        .exact_model_switch
        .map(|p| setting("exact-model-switch", p, |s| s.exact_model_switch = p))
        .transpose()?;
    o.fault_window = args
        .fault_window
        .map(|w| setting("fault-window", w as f64, |s| s.fault_window = w).map(|_| w))
        .transpose()?;
    o.fault_chi2 = args
        .fault_chi2
        .map(|c| setting("fault-chi2", c, |s| s.fault_chi2 = c))
        .transpose()?;
    o.readmit_chi2 = args
        .readmit_chi2
        .map(|c| setting("readmit-chi2", c, |s| s.readmit_chi2 = c))
        .transpose()?;
    // not a key of the section: the base setting
    opts.estimator.tracking = !args.no_tracking;
    Ok(opts)
}

/// A bad `--model` (its `[estimator]` section too) is the whole answer,
/// before anything is printed.
fn check_model(args: &Args, opts: &ReplaySettings) -> Result<(), CliError> {
    if let Some(m) = args
        .model
        .as_ref()
        .filter(|m| !softskin_model::names_a_chain(m))
    {
        // (a chain's settings are checked by its replay, before any output)
        let model = crate::simulate::load_model(m)?;
        // what the flags do not check (the estimator's own rules), with
        // the model's section; a log's own model is checked by the replay
        opts.estimator_settings(Some(&model))
            .0
            .validate()
            .map_err(|err| CliError::Input(err.to_string()))?;
    }
    Ok(())
}

/// A `--topics` entry that is a topic of none of `logs`, refused with the
/// topics they have.
fn check_topics(args: &Args, logs: &[&InputSummary], what: &str) -> Result<(), CliError> {
    let Some(topics) = &args.topics else {
        return Ok(());
    };
    let mut present: Vec<&str> = logs
        .iter()
        .flat_map(|l| l.channels.iter().map(|c| c.topic.as_str()))
        .collect();
    present.sort_unstable();
    present.dedup();
    match topics.iter().find(|t| !present.contains(&t.as_str())) {
        Some(t) => Err(CliError::Input(format!(
            "--topics: {t:?} is not a topic of {what} (it has {})",
            present.join(", ")
        ))),
        None => Ok(()),
    }
}

/// A progress bar on stderr when it is a terminal (else hidden).
fn progress_bar(len: u64, template: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template(template) {
        b.set_style(style.progress_chars("=> "));
    }
    b
}

/// The summary as `--json` prints it: its own keys, the input summary
/// under "log".
fn with_log(mut v: serde_json::Value, log: Option<&InputSummary>) -> serde_json::Value {
    if let (Some(o), Some(Ok(l))) = (v.as_object_mut(), log.map(serde_json::to_value)) {
        o.insert("log".into(), l);
    }
    v
}

fn pretty(v: &serde_json::Value) -> Result<String, CliError> {
    serde_json::to_string_pretty(v).map_err(|e| CliError::Failed(e.to_string()))
}

/// Runs the command; prints as it goes. `Ok` carries the final text.
pub fn run(args: &Args) -> Result<String, CliError> {
    match args.inputs.as_slice() {
        [input] => run_one(args, input),
        _ if args.output.is_some() => Err(CliError::Input(format!(
            "-o/--output: one output for {} inputs; give --output-dir DIR for several",
            args.inputs.len()
        ))),
        _ => run_many(args),
    }
}

/// One input, as `softskin replay` always did: the input summary, a
/// progress bar, the bad records, the closing summary.
fn run_one(args: &Args, input: &PathBuf) -> Result<String, CliError> {
    let opts = options(args)?;
    softskin_files::check_input(input).map_err(|e| CliError::Input(e.to_string()))?;
    check_model(args, &opts)?;
    let output = match (&args.output, &args.output_dir) {
        (Some(o), _) => o.clone(),
        (None, Some(dir)) => {
            jobs(std::slice::from_ref(input), Outputs::Folder(dir))
                .map_err(|e| CliError::Input(e.to_string()))?
                .remove(0)
                .output
        }
        (None, None) => default_output(input),
    };
    // before reading anything: the output may not be written there
    softskin_files::check_output(&output, &[input], opts.overwrite)
        .map_err(|e| CliError::Input(e.to_string()))?;
    let log = input_summary(input).map_err(input_error)?;
    check_topics(args, &[&log], &input.display().to_string())?;
    if !args.json {
        out::say(&format!("{log}\n"));
    }
    let bar = progress_bar(
        log.size,
        "{spinner} replay [{bar:40}] {bytes}/{total_bytes} ({eta})",
    );
    let mut reported = 0u64;
    let max = args.max_reports;
    let result = replay(
        input,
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
    not_shown(reported, max, "the output");
    let summary = result.map_err(input_error)?;
    let text = if args.json {
        let v = serde_json::to_value(&summary).map_err(|e| CliError::Failed(e.to_string()))?;
        pretty(&with_log(v, Some(&log)))?
    } else {
        summary.to_string()
    };
    if let Some(e) = &summary.error {
        out::say(&text);
        return Err(CliError::Failed(e.clone()));
    }
    Ok(text)
}

/// The count of bad records beyond `--max-reports`, said once.
/// `where_` names the output(s) they are written in.
fn not_shown(reported: u64, max: u64, where_: &str) {
    if reported > max {
        out::warn(&format!(
            "{} more bad records not shown (all are /softskin/log lines in {where_})",
            reported - max
        ));
    }
}

/// One file of a batch on one line: counts, eq. 20 and time, or why it failed.
fn line(job: &Job, result: &Result<ReplaySummary, ReplayError>) -> String {
    match result {
        Ok(s) => {
            let c = &s.samples;
            let eq20 = s
                .markers
                .as_ref()
                .and_then(|m| m.estimate.overall)
                .map(|e| format!(", eq. 20 error {:.2} %", e * 100.0))
                .unwrap_or_default();
            let cut = s
                .error
                .as_ref()
                .map(|e| format!("; incomplete: {e}"))
                .unwrap_or_default();
            format!(
                "{} -> {}: in {} = out {} + rejected {}{eq20}, {:.2} s{cut}",
                job.input.display(),
                s.output,
                c.input,
                c.output,
                c.rejected,
                s.wall_time
            )
        }
        Err(e) => format!("{}: failed: {e}", job.input.display()),
    }
}

/// Several inputs: replayed at once (`softskin_replay::many`), one line per
/// file as it ends, then `N replayed, M failed` (or one JSON array).
fn run_many(args: &Args) -> Result<String, CliError> {
    let opts = options(args)?;
    check_model(args, &opts)?;
    let outputs = match &args.output_dir {
        Some(dir) => Outputs::Folder(dir),
        None => Outputs::Beside,
    };
    // the input summaries, for --json's "log" and the --topics check (an
    // input that cannot be read fails in its replay, alone)
    let logs: Vec<Option<InputSummary>> = if args.json || args.topics.is_some() {
        args.inputs.iter().map(|i| input_summary(i).ok()).collect()
    } else {
        args.inputs.iter().map(|_| None).collect()
    };
    let readable: Vec<&InputSummary> = logs.iter().flatten().collect();
    if !readable.is_empty() {
        let what = format!("any of the {} inputs", args.inputs.len());
        check_topics(args, &readable, &what)?;
    }
    let list = jobs(&args.inputs, outputs).map_err(|e| CliError::Input(e.to_string()))?;
    let bar = progress_bar(
        list.len() as u64,
        "{spinner} replay [{bar:40}] {pos}/{len} files ({elapsed})",
    );
    let mut reported = 0u64;
    let max = args.max_reports;
    let results = replay_many(&list, &opts, &mut |e| match e {
        BatchEvent::Diagnostic { job, diagnostic } => {
            reported += 1;
            if reported <= max {
                let name = list.get(job).map(|j| j.input.display().to_string());
                bar.suspend(|| out::warn(&format!("{}: {diagnostic}", name.unwrap_or_default())));
            }
        }
        BatchEvent::Finished { job, result } => {
            if !args.json {
                if let Some(j) = list.get(job) {
                    bar.suspend(|| out::say(&line(j, result)));
                }
            }
            bar.inc(1);
        }
        BatchEvent::Progress { .. } => {}
    })
    .map_err(|e| CliError::Input(e.to_string()))?;
    bar.finish_and_clear();
    not_shown(reported, max, "the outputs");
    let failed: Vec<&Job> = list
        .iter()
        .zip(&results)
        .filter(|(_, r)| r.is_err())
        .map(|(j, _)| j)
        .collect();
    let incomplete = results
        .iter()
        .filter(|r| matches!(r, Ok(s) if s.error.is_some()))
        .count();
    let text = if args.json {
        let all: Vec<serde_json::Value> = list
            .iter()
            .zip(&results)
            .zip(&logs)
            .map(|((j, r), l)| match r {
                Ok(_) => with_log(result_json(j, r), l.as_ref()),
                Err(_) => result_json(j, r),
            })
            .collect();
        pretty(&serde_json::Value::Array(all))?
    } else {
        let cut = if incomplete > 0 {
            format!(" ({incomplete} of them incomplete)")
        } else {
            String::new()
        };
        format!(
            "{} replayed{cut}, {} failed",
            results.len() - failed.len(),
            failed.len()
        )
    };
    if failed.is_empty() && incomplete == 0 {
        return Ok(text);
    }
    out::say(&text);
    let names: Vec<String> = failed
        .iter()
        .map(|j| j.input.display().to_string())
        .collect();
    let mut why = Vec::new();
    if !failed.is_empty() {
        why.push(format!("{} failed ({})", failed.len(), names.join(", ")));
    }
    if incomplete > 0 {
        why.push(format!("{incomplete} incomplete"));
    }
    Err(CliError::Failed(format!(
        "{} of {} logs not replayed whole: {}",
        failed.len() + incomplete,
        list.len(),
        why.join(", ")
    )))
}
