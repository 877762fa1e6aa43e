//! `softskin simulate`: a log made from the model, with a known truth.

use crate::CliError;
use softskin_files::FileError;
use softskin_replay::schema::InputEncoding;
use softskin_replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin_replay::simulate_chain;
use softskin_replay::{Compression, Overwrite, ReplayError, WriterSettings};
use std::path::PathBuf;

/// Arguments of `softskin simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A preset name (e.g. parallel-dragonskin10), a chain preset (arm2-dragonskin10, arm3-mixed: an arm's log, sweep or spiral) or a model or chain file (.toml/.json): the estimating model, attached to the log (the truth too, unless --set changes it).
    #[arg(long, default_value = "parallel-dragonskin10")]
    pub model: String,
    /// sweep (each actuator alone, 0 -> P_max, eight rim markers), spiral or square (top-cap centre traces).
    #[arg(long)]
    pub protocol: Protocol,
    /// Standard deviation of the sensor-length and marker noise, in mm.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub noise: f64,
    /// Sensor-length noise in mm, in place of --noise.
    #[arg(long, allow_negative_numbers = true)]
    pub sensor_noise: Option<f64>,
    /// Marker noise per coordinate in mm, in place of --noise.
    #[arg(long, allow_negative_numbers = true)]
    pub marker_noise: Option<f64>,
    /// Noise of the logged pressures in Pa (standard deviation; the truth keeps the commanded pressures).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub pressure_noise: f64,
    /// An effect the estimating model lacks: key=value applied to the truth model only
    /// (e.g. features.gravity=true, body.torsional_stiffness=2e-3, paths[*].interface_stiffness=300); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Sample rate in Hz.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub rate: f64,
    /// sweep: pressure steps per actuator (1 to 100 000).
    #[arg(long, default_value_t = 10)]
    pub steps: usize,
    /// spiral, square: number of samples (2 to 1 000 000).
    #[arg(long, default_value_t = 300)]
    pub samples: usize,
    /// Chunk compression: zstd, lz4 or none.
    #[arg(long, default_value = "zstd")]
    pub compression: Compression,
    /// Encoding of the input messages: json (text, what most loggers
    /// write) or protobuf (smaller, faster to replay); replay reads either.
    #[arg(long, default_value = "json")]
    pub encoding: InputEncoding,
    /// Output MCAP file (never the model file itself).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Replace the output if it exists (a regular file; never a device or a folder).
    #[arg(long)]
    pub force: bool,
}

pub(crate) fn input_error(e: ReplayError) -> CliError {
    match e {
        ReplayError::Io { .. }
        | ReplayError::Write { .. }
        | ReplayError::Setup(_)
        | ReplayError::Output(FileError::Io { .. }) => CliError::Failed(e.to_string()),
        _ => CliError::Input(e.to_string()),
    }
}

/// `--model NAME` loaded (a preset or a model file); the error names the flag
/// once (a name that is neither lists the presets).
pub(crate) fn load_model(name: &str) -> Result<softskin_model::ModelFile, CliError> {
    softskin_model::load(name).map_err(|e| match e {
        softskin_model::ModelError::NoSuchModel { .. } => CliError::Input(format!("--model {e}")),
        _ => CliError::Input(format!("--model {name}: {e}")),
    })
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    let chain = if softskin_model::names_a_chain(&args.model) {
        Some(
            softskin_model::load_chain(&args.model)
                .map_err(|e| CliError::Input(format!("--model {}: {e}", args.model)))?,
        )
    } else {
        None
    };
    let opts = SimulateSettings {
        protocol: args.protocol,
        noise: args.noise * 1e-3,
        sensor_noise: args.sensor_noise.map(|v| v * 1e-3),
        marker_noise: args.marker_noise.map(|v| v * 1e-3),
        pressure_noise: args.pressure_noise,
        set: args.set.clone(),
        seed: args.seed,
        rate: args.rate,
        steps: args.steps,
        samples: args.samples,
        writer: WriterSettings {
            compression: args.compression,
            chunk_size: 64 * 1024,
        },
        encoding: args.encoding,
        overwrite: Overwrite::when(args.force),
    };
    let s = match &chain {
        Some(c) => simulate_chain(c, &args.model, &opts, &args.output),
        None => simulate(&load_model(&args.model)?, &args.model, &opts, &args.output),
    }
    .map_err(input_error)?;
    let mut text = format!(
        "wrote {}{} ({} samples, protocol {}, noise {} mm on the sensors and {} mm on the markers, seed {})",
        args.output.display(),
        chain.as_ref().map_or(String::new(), |c| format!(
            ", an arm of {} segments: sensors and pressures base segment first, truth on /truth/states",
            c.chain.len()
        )),
        s.samples,
        args.protocol.name(),
        args.sensor_noise.unwrap_or(args.noise),
        args.marker_noise.unwrap_or(args.noise),
        args.seed
    );
    if args.pressure_noise > 0.0 {
        text.push_str(&format!(
            "\npressures logged with {} Pa noise (the truth is the commanded pressures' equilibrium)",
            args.pressure_noise
        ));
    }
    if !args.set.is_empty() {
        text.push_str(&format!(
            "\ntruth = model with {} (recorded in the log's softskin.truth metadata)",
            args.set.join(", ")
        ));
    }
    if args.protocol != Protocol::Sweep && chain.is_none() {
        text.push_str(&format!(
            "\ntip within {:.3} mm of the planned trace; {} targets out of reach",
            s.max_tip_deviation * 1e3,
            s.unreachable
        ));
    }
    Ok(text)
}
