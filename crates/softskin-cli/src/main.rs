//! `softskin`: the command line of the softskin library.
//!
//! Errors become one line on stderr (`softskin: error: ...`, usage errors
//! too) and a non-zero exit: 2 for bad input
//! (model, pressures, arguments, a log that is not MCAP or has no model), 1
//! for a computation that did not succeed (a solve that did not converge, a
//! Wren finite-difference run that diverged, a replay whose input became
//! unreadable part way: its output is finished), 141 when stdout was closed
//! under it (`| head`), 128 + the signal when interrupted (the output being
//! written is dropped, see `interrupt`).
// The arguments' doc comments are clap's help texts: their brackets are
// the model file's TOML sections (`[estimator]`) and paths (`paths[*]`),
// not links.
#![allow(rustdoc::broken_intra_doc_links)]

mod calibrate;
mod chain_mechanics;
mod closed_loop;
mod diagnose;
mod factorial;
mod info;
mod interrupt;
mod mechanics;
mod out;
mod paper;
mod replay;
mod simulate;
mod wren;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Shape estimation and control of soft robots driven by robotic skins.
#[derive(Parser, Debug)]
#[command(name = "softskin", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Equilibrium of a segment under actuator pressures (seed 000 mechanics module).
    Mechanics(mechanics::Args),
    /// Make an MCAP log from the model (sweep, spiral or square), with a known truth.
    Simulate(simulate::Args),
    /// Replay an MCAP sensor log through the estimator into a new MCAP file.
    Replay(replay::Args),
    /// What an MCAP log holds (channels, counts, attachments, damage).
    Info(info::Args),
    /// Seed 002: the rotary soft actuator reinforced by a Wren mechanism.
    Wren(wren::Args),
    /// Where a model and a log disagree: the missing effect named, added and scored.
    Diagnose(diagnose::Args),
    /// Seed 000 Table 1: every C/G/F/I combination of the model on a log, ranked.
    Factorial(factorial::Args),
    /// The estimator's settings tuned on a log with markers, written as the model's [estimator] section.
    Calibrate(calibrate::Args),
    /// Feedforward and closed-loop control of a plant the model does not match, side by side.
    Loop(closed_loop::Args),
    /// The seed papers' numbers beside the models': paper, model, difference, tolerance, pass/miss.
    Paper(paper::Args),
}

/// An error the command reports: its message and exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: model file, pressures, arguments.
    #[error("{0}")]
    Input(String),
    /// The computation did not succeed (e.g. no convergence).
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    fn code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(e),
    };
    interrupt::install();
    let result = match cli.command {
        Command::Mechanics(args) => mechanics::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Replay(args) => replay::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Wren(args) => wren::run(&args),
        Command::Diagnose(args) => diagnose::run(&args),
        Command::Factorial(args) => factorial::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Loop(args) => closed_loop::run(&args),
        Command::Paper(args) => paper::run(&args),
    };
    let code = match result {
        Ok(text) => {
            out::say(&text);
            ExitCode::SUCCESS
        }
        Err(e) => {
            out::error(&e.to_string());
            ExitCode::from(e.code())
        }
    };
    match out::closed_exit_code() {
        Some(c) => ExitCode::from(c),
        None => code,
    }
}

/// Help and version go to stdout as clap prints them; a usage error
/// becomes one `softskin: error:` line (the house style) and exit 2.
fn clap_exit(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            out::say(e.to_string().trim_end());
            ExitCode::from(out::closed_exit_code().unwrap_or(0))
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            out::help_on_stderr(e.to_string().trim_end());
            ExitCode::from(2)
        }
        _ => {
            let text = e.to_string();
            let first = text
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("bad arguments")
                .trim_start_matches("error: ")
                .to_string();
            let usage = text
                .lines()
                .find_map(|l| l.trim().strip_prefix("Usage: "))
                .map(|u| format!(" (usage: {u}; --help for more)"))
                .unwrap_or_default();
            out::error(&format!("{first}{usage}"));
            ExitCode::from(2)
        }
    }
}
