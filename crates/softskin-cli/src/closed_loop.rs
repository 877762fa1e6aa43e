//! `softskin loop`: feedforward and closed-loop control of a plant the
//! model does not match, side by side.

use crate::simulate::{input_error, load_model};
use crate::CliError;
use softskin_replay::closed_loop::{run_loop, LoopRun, LoopSettings, LoopSummary};
use softskin_replay::simulate::Protocol;
use softskin_replay::{Compression, Overwrite, WriterSettings};
use std::path::PathBuf;

/// Arguments of `softskin loop`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A preset name or a model file: the model the controller and the estimator use.
    #[arg(long, default_value = "parallel-dragonskin10")]
    pub model: String,
    /// sweep (each actuator ramped alone, full-state targets), spiral or square (top-cap centre traces of seed 000 Figs. 10-11).
    #[arg(long, default_value = "spiral")]
    pub protocol: Protocol,
    /// An effect the plant has and the model lacks: key=value applied to the plant only (e.g. features.gravity=true, body.youngs_modulus=259e3); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Standard deviation of a sensor reading, in mm.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub sensor_noise: f64,
    /// Tick rate in Hz.
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub rate: f64,
    /// Length of the run in s (rate x duration ticks, at most 1 000 000).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Time constant of the feedback's model-offset filter, in s.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub time_constant: f64,
    /// Largest pressure change per actuator, in kPa/s (default: none).
    #[arg(long, allow_negative_numbers = true)]
    pub max_rate: Option<f64>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object (feedforward and closed_loop blocks).
    #[arg(long)]
    pub json: bool,
    /// Write the closed-loop run as an MCAP log (the input topics of softskin replay, the target on /loop/target).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Replace the output if it exists (a regular file; never a device or a folder).
    #[arg(long)]
    pub force: bool,
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    let model = load_model(&args.model)?;
    let mut opts = LoopSettings {
        protocol: args.protocol,
        set: args.set.clone(),
        sensor_noise: args.sensor_noise * 1e-3,
        rate: args.rate,
        duration: args.duration,
        seed: args.seed,
        estimator: model.estimator_settings(),
        output: args.output.clone(),
        overwrite: Overwrite::when(args.force),
        writer: WriterSettings {
            compression: Compression::Zstd,
            chunk_size: 64 * 1024,
        },
        ..LoopSettings::default()
    };
    opts.feedback.time_constant = args.time_constant;
    if let Some(r) = args.max_rate {
        opts.feedback.max_rate = r * 1e3;
    }
    let s = run_loop(&model, &args.model, &opts).map_err(input_error)?;
    if args.json {
        return serde_json::to_string_pretty(&json(&s))
            .map_err(|e| CliError::Failed(e.to_string()));
    }
    let block = |name: &str, r: &LoopRun| {
        format!(
            "{name:<12} eq. 20 {:6.2} %  worst {:6.2} mm  command variation {:8.1} kPa  tick {:5.1} us median, {:7.1} us max  unreachable {}  failed ticks {} estimator, {} control",
            r.tracking_error * 100.0,
            r.worst_error * 1e3,
            r.command_variation * 1e-3,
            r.tick_us_median,
            r.tick_us_max,
            r.unreachable,
            r.estimator_failures,
            r.control_failures,
        )
    };
    let mut text = format!(
        "loop: {} on {} at {} Hz for {} ticks, sensor noise {} mm, plant = model{}",
        s.protocol,
        args.model,
        s.rate,
        s.ticks,
        args.sensor_noise,
        if s.effects.is_empty() {
            String::new()
        } else {
            format!(" with {}", s.effects.join(", "))
        }
    );
    text.push_str(&format!("\n{}", block("feedforward", &s.feedforward)));
    text.push_str(&format!("\n{}", block("closed loop", &s.closed_loop)));
    text.push_str(&format!(
        "\nclosed loop / feedforward: eq. 20 {:.2} x, command variation {:.2} x (l_max {:.2} mm)",
        s.ratio(),
        s.closed_loop.command_variation / s.feedforward.command_variation,
        s.l_max * 1e3
    ));
    if let Some(o) = &s.output {
        text.push_str(&format!("\nwrote {} (the closed-loop run)", o.display()));
    }
    Ok(text)
}

fn run_json(r: &LoopRun) -> serde_json::Value {
    serde_json::json!({
        "tracking_error_percent": r.tracking_error * 100.0,
        "worst_error": r.worst_error,
        "tick_us": { "median": r.tick_us_median, "max": r.tick_us_max },
        "command_variation": r.command_variation,
        "unreachable": r.unreachable,
        "estimator_failures": r.estimator_failures,
        "control_failures": r.control_failures,
    })
}

fn json(s: &LoopSummary) -> serde_json::Value {
    serde_json::json!({
        "protocol": s.protocol,
        "ticks": s.ticks,
        "rate": s.rate,
        "effects": s.effects,
        "sensor_noise": s.sensor_noise,
        "l_max": s.l_max,
        "units": "tracking_error_percent: eq. 20 in %; worst_error, l_max, sensor_noise: m; command_variation: Pa; tick_us: us; rate: Hz",
        "feedforward": run_json(&s.feedforward),
        "closed_loop": run_json(&s.closed_loop),
        "ratio": s.ratio(),
        "output": s.output.as_ref().map(|p| p.display().to_string()),
    })
}
