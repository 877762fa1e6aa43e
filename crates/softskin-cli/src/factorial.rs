//! `softskin factorial`: the paper's factorial study (seed 000 Table 1 and
//! Tables 2-3) on a log: every C/G/F/I combination of the model, the
//! interface stiffnesses calibrated per combination, ranked by held-out
//! error (`softskin_fit::factorial`). Each combination evaluated is a
//! progress line on stderr.

use crate::diagnose::{announce, fit_error, report, with_input, DataArgs};
use crate::CliError;
use softskin_fit::factorial::factorial_with_progress;
use softskin_fit::DiagnoseSettings;

/// Arguments of `softskin factorial`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub data: DataArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    let (inp, model) = args.data.load_segment()?;
    let settings = DiagnoseSettings {
        folds: args.data.folds,
        ..DiagnoseSettings::default()
    };
    announce("factorial", &inp, args.data.folds);
    let f = factorial_with_progress(&model, &inp.data, &settings, &mut report("factorial"))
        .map_err(fit_error)?;
    if args.json {
        let v = with_input(&f, &args.data.log, &inp)?;
        return serde_json::to_string_pretty(&v).map_err(|e| CliError::Failed(e.to_string()));
    }
    let mut text = String::new();
    text.push_str(&format!(
        "log {}; model: {}; {}; {} samples, {}-fold cross-validation, best first\n",
        args.data.log.display(),
        inp.model_source,
        inp.noise_source,
        inp.data.len(),
        args.data.folds
    ));
    text.push_str(f.to_text().trim_end());
    Ok(text)
}
