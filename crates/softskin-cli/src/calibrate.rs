//! `softskin calibrate`: the estimator's settings for a robot, tuned on a
//! log with tracked markers and checked on its held-out part, written as
//! the model file's `[estimator]` section
//! (`softskin_replay::estimator_calibration`; issue 14).

use crate::simulate::input_error;
use crate::{out, CliError};
use softskin_core::estimate::EstimatorSettings;
use softskin_model::{EstimatorFile, Format, ModelFile};
use softskin_replay::estimator_calibration::{calibrate_estimator, EstimatorCalibrationSettings};
use std::path::PathBuf;

/// Arguments of `softskin calibrate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP log (pressures, sensor lengths, tracked markers).
    pub log: PathBuf,
    /// The model the estimator carries: a preset name or a model file; default the log's attached model.
    #[arg(long)]
    pub model: Option<String>,
    /// Write the model with its [estimator] section to this file (JSON for .json, TOML otherwise).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// Fraction of the log's time span that chooses the settings; the rest is held out.
    #[arg(long, default_value_t = 0.5)]
    pub fit_fraction: f64,
    /// Sensor-length noise in mm (default: the log's recorded noise, else the model's [estimator] or the estimator's default).
    #[arg(long, value_name = "MM")]
    pub sensor_noise: Option<f64>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Replace the output if it exists (never the log or the model file).
    #[arg(long)]
    pub force: bool,
}

/// Runs `softskin calibrate`.
pub fn run(args: &Args) -> Result<String, CliError> {
    if !args.log.is_file() {
        return Err(CliError::Input(format!(
            "{}: no such file",
            args.log.display()
        )));
    }
    // the model: given, else the log's
    let (model, source): (ModelFile, String) = match &args.model {
        Some(m) => (crate::simulate::load_model(m)?, format!("--model {m}")),
        None => {
            let l = softskin_replay::read_log(&args.log).map_err(input_error)?;
            softskin_fit::log_dataset::log_model(&l, &args.log)
                .map_err(crate::diagnose::fit_error)?
        }
    };
    let inputs = crate::diagnose::input_paths(&args.log, args.model.as_deref());
    let overwrite = softskin_files::Overwrite::when(args.force);
    softskin_files::check_output(&args.output, &inputs, overwrite)
        .map_err(|e| CliError::Input(format!("--output {e}")))?;
    let mut base: EstimatorSettings = model.estimator_settings();
    let mut forced_noise = false;
    if let Some(mm) = args.sensor_noise {
        if !(mm > 0.0 && mm.is_finite()) {
            return Err(CliError::Input(format!(
                "--sensor-noise: must be > 0 mm, got {mm}"
            )));
        }
        base.sensor_noise = mm * 1e-3;
        forced_noise = true;
    }
    let opts = EstimatorCalibrationSettings {
        model: args.model.clone(),
        base,
        fit_fraction: args.fit_fraction,
        ..EstimatorCalibrationSettings::default()
    };
    let work = std::env::temp_dir().join(format!("softskin-calibrate-{}", std::process::id()));
    std::fs::create_dir_all(&work)
        .map_err(|e| CliError::Failed(format!("{}: {e}", work.display())))?;
    let result = calibrate_estimator(&args.log, &opts, &work, &mut |k, n| {
        out::progress(&format!("candidate {k} of {n}"));
    });
    let _ = std::fs::remove_dir_all(&work);
    let mut c = result.map_err(input_error)?;
    let mut noise_source = c.sensor_noise_source;
    if forced_noise {
        // the flag wins over the log's recorded value
        c.settings.sensor_noise = base.sensor_noise;
        noise_source = "--sensor-noise";
    }
    let mut written = model.clone();
    written.estimator = Some(EstimatorFile::from_settings(&c.settings));
    let format = Format::from_path(&args.output).unwrap_or(Format::Toml);
    let text = written
        .to_string_as(format)
        .map_err(|e| CliError::Failed(format!("--output: {e}")))?;
    softskin_files::write_atomic(&args.output, text.as_bytes())
        .map_err(|e| CliError::Failed(format!("--output {e}")))?;
    let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.2} %", v * 100.0));
    // not searched: the model's [estimator] value, else the default, kept
    let switch_source = if model
        .estimator
        .as_ref()
        .is_some_and(|e| e.exact_model_switch.is_some())
    {
        "the model's [estimator]"
    } else {
        "default"
    };
    if args.json {
        let j = serde_json::json!({
            "log": args.log.display().to_string(),
            "model": source,
            "output": args.output.display().to_string(),
            "sensor_noise": {"value_m": c.settings.sensor_noise, "source": noise_source},
            "exact_model_switch": {"value": c.settings.exact_model_switch, "source": switch_source},
            "chosen": c.candidates[c.best],
            "kept_base": c.kept_base,
            "candidates": c.candidates,
            "held_out": c.held_out,
        });
        return serde_json::to_string_pretty(&j).map_err(|e| CliError::Failed(e.to_string()));
    }
    let b = &c.candidates[c.best];
    let mut t = String::new();
    t.push_str(&format!(
        "log {}; model: {source}; sensor noise {:.3} mm ({noise_source})\n",
        args.log.display(),
        c.settings.sensor_noise * 1e3
    ));
    t.push_str(&format!(
        "chosen of {} candidates on the first {:.0} % of the log: model_error {:?}, model_error_ticks {}, model_error_pressure {} Pa (eq. 20 there {})\n",
        c.candidates.len(),
        args.fit_fraction * 100.0,
        b.model_error,
        b.model_error_ticks,
        b.model_error_pressure,
        pct(b.fit_error)
    ));
    if c.kept_base {
        t.push_str(&format!(
            "kept the settings before calibration: the chosen ones did not beat them on the held-out part by {:.0} %\n",
            softskin_replay::estimator_calibration::MIN_HELD_OUT_GAIN * 100.0
        ));
    }
    t.push_str(&format!(
        "kept (not searched): exact_model_switch {} ({switch_source})\n",
        c.settings.exact_model_switch
    ));
    t.push_str(&format!(
        "held out ({} samples), eq. 20: chosen {}, before calibration {}, open-loop prediction {}\n",
        c.held_out.samples,
        pct(c.held_out.chosen),
        pct(c.held_out.base),
        pct(c.held_out.prediction)
    ));
    t.push_str(&format!(
        "wrote the model with its [estimator] section to {}",
        args.output.display()
    ));
    Ok(t)
}
