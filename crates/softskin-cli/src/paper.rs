//! `softskin paper`: each paper number a model of this project predicts,
//! beside the model's value, with the signed difference, the tolerance and
//! the verdict (the table of `softskin.paper.table()` in Python).

use crate::CliError;
use softskin_paper::{compare, text_table, CompareSettings, PaperError, Seed};

/// Arguments of `softskin paper`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Only this seed paper: 000, 001 or 002 (repeat for several; default all three).
    #[arg(long = "seed", value_name = "SEED")]
    pub seeds: Vec<String>,
    /// Seed 000: only this preset (repeat for several; default every preset the paper gives l_max for).
    #[arg(long = "preset", value_name = "PRESET")]
    pub presets: Vec<String>,
    /// Seed 000: pressure steps per actuator sweep (0 -> P_max).
    #[arg(long, default_value_t = 10)]
    pub steps: usize,
    /// Seed 002's reading of eqs. 9-10 (as `softskin wren --reading`).
    #[command(flatten)]
    pub reading: crate::wren::ReadingArg,
    /// Print one JSON object (`reading`, `rows`, `passed`, `missed`, `nothing_to_meet`) instead of the table.
    #[arg(long)]
    pub json: bool,
}

fn paper_error(e: PaperError) -> CliError {
    match e {
        PaperError::UnknownSeed { .. }
        | PaperError::UnknownCase { .. }
        | PaperError::Setting { .. } => CliError::Input(e.to_string()),
        _ => CliError::Failed(e.to_string()),
    }
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    let mut options = CompareSettings {
        steps: args.steps,
        reading: args.reading.reading,
        ..CompareSettings::default()
    };
    if !args.seeds.is_empty() {
        options.seeds = args
            .seeds
            .iter()
            .map(|s| Seed::parse(s).map_err(|e| CliError::Input(format!("--seed: {e}"))))
            .collect::<Result<_, _>>()?;
    }
    if !args.presets.is_empty() {
        options.presets = Some(args.presets.clone());
    }
    if args.steps < 1 {
        return Err(CliError::Input(format!(
            "--steps {}: expected at least 1 step per sweep",
            args.steps
        )));
    }
    let rows = compare(&options).map_err(paper_error)?;
    if !args.json {
        return Ok(text_table(&rows));
    }
    let passed = rows.iter().filter(|r| r.passes == Some(true)).count();
    let missed = rows.iter().filter(|r| r.passes == Some(false)).count();
    let v = serde_json::json!({
        "reading": args.reading.reading.name(),
        "rows": rows,
        "passed": passed,
        "missed": missed,
        "nothing_to_meet": rows.len() - passed - missed,
    });
    serde_json::to_string_pretty(&v).map_err(|e| CliError::Failed(e.to_string()))
}
