//! `softskin factorial`: the paper's factorial study (seed 000 Table 1 and
//! Tables 2-3) on a log: every C/G/F/I combination of the model, the
//! interface stiffnesses calibrated per combination, ranked by held-out
//! error (`softskin_fit::factorial`).

use crate::diagnose::{check_folds, fit_error, inputs, with_input};
use crate::CliError;
use softskin_fit::DiagnoseSettings;
use std::path::PathBuf;

/// Arguments of `softskin factorial`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP log (pressures, sensor lengths, tracked markers).
    pub log: PathBuf,
    /// The model whose features are switched: a preset name or a model file; default the log's attached model.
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
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    let inp = inputs(
        &args.log,
        args.model.as_deref(),
        args.marker_noise,
        args.sensor_noise,
    )?;
    check_folds(args.folds, inp.data.len())?;
    let settings = DiagnoseSettings {
        folds: args.folds,
        ..DiagnoseSettings::default()
    };
    let f = softskin_fit::factorial(&inp.model, &inp.data, &settings).map_err(fit_error)?;
    if args.json {
        let v = with_input(&f, &args.log, &inp)?;
        return serde_json::to_string_pretty(&v).map_err(|e| CliError::Failed(e.to_string()));
    }
    let mut text = String::new();
    for w in &inp.warnings {
        text.push_str(w);
        text.push('\n');
    }
    text.push_str(&format!(
        "log {}; model: {}; {}; {} samples, {}-fold cross-validation, best first\n",
        args.log.display(),
        inp.model_source,
        inp.noise_source,
        inp.data.len(),
        args.folds
    ));
    text.push_str(f.to_text().trim_end());
    Ok(text)
}
