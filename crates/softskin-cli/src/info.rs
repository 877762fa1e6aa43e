//! `softskin info`: what a log holds (like `mcap info`).

use crate::simulate::input_error;
use crate::CliError;
use softskin_replay::input_summary;
use std::path::PathBuf;

/// Arguments of `softskin info`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP log.
    pub input: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    softskin_files::check_input(&args.input).map_err(|e| CliError::Input(e.to_string()))?;
    let s = input_summary(&args.input).map_err(input_error)?;
    if args.json {
        return serde_json::to_string_pretty(&s).map_err(|e| CliError::Failed(e.to_string()));
    }
    Ok(s.to_string())
}
