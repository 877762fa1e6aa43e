//! `softskin diagnose`: where a model and a log disagree, which effect of
//! the catalog the model is missing, the model with it added, and how much
//! of the gap closed on held-out samples (`softskin_fit::diagnose`).
//!
//! Noise flags are in mm, as in `softskin simulate`; the library and the
//! JSON report are SI (m). A run takes seconds to tens of seconds: each
//! model and candidate assessed is a progress line on stderr.

use crate::simulate::input_error;
use crate::{out, CliError};
use softskin_fit::diagnose::{diagnose_with_progress, Diagnosis, Progress};
use softskin_fit::log_dataset::{choose_noise, to_dataset, LogModel};
use softskin_fit::{Dataset, DiagnoseSettings, FitError, Noise, Subject};
use softskin_model::{ChainFile, Format, ModelFile};
use std::path::{Path, PathBuf};

/// The data arguments `softskin diagnose` and `softskin factorial` share.
#[derive(clap::Args, Debug)]
pub struct DataArgs {
    /// The MCAP log (pressures, sensor lengths, tracked markers).
    pub log: PathBuf,
    /// The starting model: a preset name or a model file (.toml/.json), for a chain's log (diagnose only) a chain preset or chain file; default the log's attached model.
    #[arg(long)]
    pub model: Option<String>,
    /// Cross-validation folds (interleaved samples), >= 2.
    #[arg(long, default_value_t = 3)]
    pub folds: usize,
    /// Marker noise per coordinate in mm (default: the log's recorded noise, else 0.2).
    #[arg(long, value_name = "MM")]
    pub marker_noise: Option<f64>,
    /// Sensor-length noise in mm (default: the log's recorded noise, else 0.1).
    #[arg(long, value_name = "MM")]
    pub sensor_noise: Option<f64>,
}

impl DataArgs {
    /// The log as a dataset with its model and noise ([`inputs`]), `--folds`
    /// checked and the model checked against the log (as many actuators and
    /// sensors) before any work starts.
    pub(crate) fn load(&self) -> Result<Inputs, CliError> {
        let inp = inputs(
            &self.log,
            self.model.as_deref(),
            self.marker_noise,
            self.sensor_noise,
        )?;
        check_folds(self.folds, inp.data.len())?;
        let checked = match &inp.model {
            LogModel::Segment(m) => m.check_compatible(&inp.data),
            LogModel::Chain(c) => c.check_compatible(&inp.data),
        };
        checked.map_err(|e| match e {
            FitError::Model(e) => CliError::Input(format!("the model ({}): {e}", inp.model_source)),
            e => fit_error(e),
        })?;
        Ok(inp)
    }

    /// [`DataArgs::load`] for the fits that take a segment's log only
    /// (`factorial`): a chain's is refused, saying so
    /// ([`LogModel::segment`]).
    pub(crate) fn load_segment(&self) -> Result<(Inputs, ModelFile), CliError> {
        let inp = self.load()?;
        let model = inp.model.clone().segment(&self.log).map_err(fit_error)?;
        Ok((inp, model))
    }
}

/// Arguments of `softskin diagnose`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub data: DataArgs,
    /// Write the report as JSON (pretty) to this file.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Write the final model (the effects named, fitted values) to this file: JSON for .json, TOML otherwise.
    #[arg(long, value_name = "FILE")]
    pub write_model: Option<PathBuf>,
    /// Only these catalog effects are tried, comma separated (C, G, F, I, plasticity, torsion, stiffening, distributed); default all.
    #[arg(long, value_delimiter = ',')]
    pub effects: Vec<String>,
    /// Smallest held-out score improvement (whitened chi2) that names an effect, in units of the current model's misfit (chi2 per row, when above 1).
    #[arg(long, default_value_t = 25.0)]
    pub threshold: f64,
    /// Do not try the sensor faults (an offset, a gain error or a stuck reading of each sensor).
    #[arg(long)]
    pub no_sensor_faults: bool,
    /// Print the JSON report instead of text.
    #[arg(long)]
    pub json: bool,
    /// Replace --report / --write-model files that exist (never the log or the model file).
    #[arg(long)]
    pub force: bool,
}

/// A log read as a dataset, with its starting model and where each came from.
pub(crate) struct Inputs {
    /// The starting model: a segment's, or a chain's (every segment inline).
    pub model: LogModel,
    /// Where the model came from, in words.
    pub model_source: String,
    /// The dataset.
    pub data: Dataset,
    /// Where the noise came from, in words.
    pub noise_source: String,
    /// Damage of the log worth a warning (records left out, unreadable
    /// end), without the `warning:` prefix.
    pub warnings: Vec<String>,
}

/// A positive finite noise flag (mm) in m.
fn noise_flag(v: Option<f64>, flag: &str) -> Result<Option<f64>, CliError> {
    match v {
        None => Ok(None),
        Some(x) if x > 0.0 && x.is_finite() => Ok(Some(x * 1e-3)),
        Some(x) => Err(CliError::Input(format!(
            "{flag}: must be finite and > 0 (mm), got {x}"
        ))),
    }
}

/// Reads `log`, picks the model (`--model`, else the log's) and the noise
/// (the flags, else the log's recorded noise, else the defaults).
pub(crate) fn inputs(
    log: &Path,
    model: Option<&str>,
    marker_noise: Option<f64>,
    sensor_noise: Option<f64>,
) -> Result<Inputs, CliError> {
    let marker_flag = noise_flag(marker_noise, "--marker-noise")?;
    let sensor_flag = noise_flag(sensor_noise, "--sensor-noise")?;
    if !log.is_file() {
        return Err(CliError::Input(format!("{}: no such file", log.display())));
    }
    let given = match model {
        Some(m) if softskin_model::names_a_chain(m) => Some(LogModel::of_chain(
            &softskin_model::load_chain(m)
                .map_err(|e| CliError::Input(format!("--model {m}: {e}")))?,
        )),
        Some(m) => Some(LogModel::Segment(crate::simulate::load_model(m)?)),
        None => None,
    };
    let l = softskin_replay::read_log(log).map_err(input_error)?;
    let (model, model_source) = match (given, model) {
        (Some(g), Some(name)) => (g, format!("--model {name}")),
        _ => softskin_fit::log_dataset::log_subject(&l, log).map_err(fit_error)?,
    };
    let mut warnings = Vec::new();
    let chosen = choose_noise(
        Some(&l),
        [marker_flag, sensor_flag],
        ["--marker-noise", "--sensor-noise"],
    );
    if let Some(w) = &chosen.warning {
        warnings.push(format!("{}: {w}", log.display()));
    }
    let Noise { marker, sensor } = chosen.noise;
    let noise_source = format!(
        "noise: markers {:.3} mm ({}), sensors {:.3} mm ({})",
        marker * 1e3,
        chosen.marker_source,
        sensor * 1e3,
        chosen.sensor_source
    );
    let data = to_dataset(&l, Noise { marker, sensor })
        .map_err(|e| CliError::Input(format!("{}: {e}", log.display())))?;
    if !l.complete || l.rejected > 0 {
        warnings.push(format!(
            "{}: {} records left out{}",
            log.display(),
            l.rejected,
            if l.complete {
                ""
            } else {
                "; the file is unreadable past a point (everything before is used)"
            }
        ));
    }
    Ok(Inputs {
        model,
        model_source,
        data,
        noise_source,
        warnings,
    })
}

/// The effect names checked against the catalog (case as the catalog spells them).
pub(crate) fn effect_names(given: &[String]) -> Result<Vec<String>, CliError> {
    softskin_fit::effects::canonical_names(given).map_err(|e| match e {
        FitError::Unknown { name, reason, .. } => CliError::Input(format!(
            "--effects: unknown effect {name:?} (the catalog has {})",
            reason.trim_start_matches("known: ")
        )),
        other => CliError::Input(format!("--effects: {other}")),
    })
}

/// `--folds` checked: at least 2, at most the number of samples.
pub(crate) fn check_folds(folds: usize, samples: usize) -> Result<(), CliError> {
    if folds < 2 || folds > samples {
        return Err(CliError::Input(format!(
            "--folds: must be between 2 and the number of samples ({samples}), got {folds}"
        )));
    }
    Ok(())
}

/// A fit error: bad data, model or names are input (2); a mechanics or
/// solver failure is a computation that did not succeed (1).
pub(crate) fn fit_error(e: FitError) -> CliError {
    match e {
        FitError::Mechanics { .. } | FitError::Solver(_) => CliError::Failed(e.to_string()),
        _ => CliError::Input(e.to_string()),
    }
}

/// Checks, before the run, that the outputs may be written: neither is the
/// log or the model file, nor each other, nor a device or a folder, and an
/// existing one only with `--force` ([`softskin_files::check_output`]).
fn check_outputs(args: &Args) -> Result<(), CliError> {
    let inputs = input_paths(&args.data.log, args.data.model.as_deref());
    let overwrite = softskin_files::Overwrite::when(args.force);
    let outputs = [
        ("--report", &args.report),
        ("--write-model", &args.write_model),
    ];
    for (flag, p) in outputs {
        if let Some(p) = p {
            softskin_files::check_output(p, &inputs, overwrite)
                .map_err(|e| CliError::Input(format!("{flag} {e}")))?;
        }
    }
    if let (Some(a), Some(b)) = (&args.report, &args.write_model) {
        if a == b {
            return Err(CliError::Input(format!(
                "--report and --write-model are the same file {}",
                a.display()
            )));
        }
    }
    Ok(())
}

/// The files a run reads, which no output may be: the log, and the model
/// when it is a file (not a preset name).
pub(crate) fn input_paths<'a>(log: &'a Path, model: Option<&'a str>) -> Vec<&'a Path> {
    let mut inputs: Vec<&Path> = vec![log];
    if let Some(m) = model.map(Path::new) {
        if m.is_file() {
            inputs.push(m);
        }
    }
    inputs
}

/// Writes `bytes` to `path` whole or not at all ([`softskin_files::write_atomic`]).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8], what: &str) -> Result<(), CliError> {
    softskin_files::write_atomic(path, bytes)
        .map(|_| ())
        .map_err(|e| CliError::Failed(format!("{what} {e}")))
}

/// `value` (a serde report) with an `input` object: the log, where the
/// model and the noise came from, the noise (m), the log's damage.
pub(crate) fn with_input(
    value: impl serde::Serialize,
    log: &Path,
    inputs: &Inputs,
) -> Result<serde_json::Value, CliError> {
    let mut v = serde_json::to_value(value).map_err(|e| CliError::Failed(e.to_string()))?;
    if let serde_json::Value::Object(map) = &mut v {
        map.insert(
            "input".into(),
            serde_json::json!({
                "log": log.display().to_string(),
                "model": inputs.model_source,
                "noise": {
                    "marker": inputs.data.noise.marker,
                    "sensor": inputs.data.noise.sensor,
                    "source": inputs.noise_source,
                },
                "warnings": inputs.warnings,
            }),
        );
    }
    Ok(v)
}

/// Prints the inputs' warnings on stderr and a first progress line (the
/// work starts with the starting model's assessment).
pub(crate) fn announce(command: &str, inp: &Inputs, folds: usize) {
    for w in &inp.warnings {
        out::warn(w);
    }
    out::progress(&format!(
        "{command}: {} samples, {folds}-fold cross-validation; model: {}",
        inp.data.len(),
        inp.model_source
    ));
}

/// A progress event of the fit as a line on stderr, `{command}: {event}`.
pub(crate) fn report(command: &str) -> impl FnMut(Progress) + '_ {
    move |p| out::progress(&format!("{command}: {p}"))
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    if !(args.threshold >= 0.0 && args.threshold.is_finite()) {
        return Err(CliError::Input(format!(
            "--threshold: must be finite and >= 0, got {}",
            args.threshold
        )));
    }
    let effects = effect_names(&args.effects)?;
    check_outputs(args)?;
    let inp = args.data.load()?;
    let settings = DiagnoseSettings {
        folds: args.data.folds,
        threshold: args.threshold,
        effects,
        sensor_faults: !args.no_sensor_faults,
        ..DiagnoseSettings::default()
    };
    announce("diagnose", &inp, args.data.folds);
    match &inp.model {
        LogModel::Segment(m) => finish(args, &inp, run_on(m, &inp, &settings)?, |m, f| {
            m.to_string_as(f).map_err(|e| e.to_string())
        }),
        LogModel::Chain(c) => finish(args, &inp, run_on(c, &inp, &settings)?, chain_text),
    }
}

/// The loop on `model` (a segment's or a chain's) with progress lines.
fn run_on<S: Subject>(
    model: &S,
    inp: &Inputs,
    settings: &DiagnoseSettings,
) -> Result<Diagnosis<S>, CliError> {
    diagnose_with_progress(model, &inp.data, settings, &mut report("diagnose")).map_err(fit_error)
}

/// A chain file as text in `format` (TOML as a chain's log attaches it,
/// every segment inline; JSON).
fn chain_text(c: &ChainFile, format: Format) -> Result<String, String> {
    match format {
        Format::Json => serde_json::to_string_pretty(c).map_err(|e| e.to_string()),
        _ => c
            .build()
            .and_then(|m| m.to_toml_string())
            .map_err(|e| e.to_string()),
    }
}

/// The report of `d`: JSON (`--report`, `--json`), the final model
/// (`--write-model`, written by `text`), the text.
fn finish<S: Subject + serde::Serialize>(
    args: &Args,
    inp: &Inputs,
    d: Diagnosis<S>,
    text: impl Fn(&S, Format) -> Result<String, String>,
) -> Result<String, CliError> {
    let json = with_input(&d, &args.data.log, inp)?;
    let pretty =
        serde_json::to_string_pretty(&json).map_err(|e| CliError::Failed(e.to_string()))?;
    if let Some(p) = &args.report {
        write_atomic(p, pretty.as_bytes(), "--report")?;
    }
    if let Some(p) = &args.write_model {
        let format = Format::from_path(p).unwrap_or(Format::Toml);
        let model = text(&d.model, format)
            .map_err(|e| CliError::Failed(format!("--write-model: the final model: {e}")))?;
        write_atomic(p, model.as_bytes(), "--write-model")?;
    }
    if args.json {
        return Ok(pretty);
    }
    let mut text = String::new();
    text.push_str(&format!(
        "log {}; model: {}; {}\n",
        args.data.log.display(),
        inp.model_source,
        inp.noise_source
    ));
    text.push_str(d.to_text().trim_end());
    if let Some(p) = &args.report {
        text.push_str(&format!("\nwrote the report to {}", p.display()));
    }
    if let Some(p) = &args.write_model {
        text.push_str(&format!("\nwrote the final model to {}", p.display()));
    }
    Ok(text)
}
