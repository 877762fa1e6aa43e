//! `softskin wren`: seed 002's rotary Wren actuator (`softskin-wren`).

use crate::CliError;
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::shell::{simulate, Settings};
use softskin_wren::WrenError;

/// Arguments of `softskin wren`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: WrenCommand,
}

/// The subcommands of `softskin wren`.
#[derive(clap::Subcommand, Debug)]
pub enum WrenCommand {
    /// Finite-difference model of the Table I actuator under a pressure ramp: the top's motion.
    Simulate(SimulateArgs),
}

/// Arguments of `softskin wren simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Leg angle from the circumferential direction, in degrees (90 = axial legs).
    #[arg(long, allow_negative_numbers = true)]
    pub theta0: f64,
    /// Final gauge pressure in Pa.
    #[arg(long, default_value_t = 1e5, allow_negative_numbers = true)]
    pub pressure: f64,
    /// Number of load steps I.
    #[arg(long, default_value_t = 200)]
    pub steps: usize,
    /// Number of nodes J along the wall.
    #[arg(long, default_value_t = 21)]
    pub nodes: usize,
    /// Print JSON (final values and the series) instead of text.
    #[arg(long)]
    pub json: bool,
}

fn wren_error(e: WrenError) -> CliError {
    match e {
        WrenError::Diverged { .. } => CliError::Failed(e.to_string()),
        _ => CliError::Input(e.to_string()),
    }
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    match &args.command {
        WrenCommand::Simulate(a) => run_simulate(a),
    }
}

fn run_simulate(a: &SimulateArgs) -> Result<String, CliError> {
    let design = Design::table1(a.theta0.to_radians());
    let settings = Settings {
        load_steps: a.steps,
        nodes: a.nodes,
        pressure: a.pressure,
        ..Settings::default()
    };
    let sim = simulate(&design, &Materials::TABLE1, &settings).map_err(|e| match e {
        WrenError::Invalid {
            field: "theta0", ..
        } => CliError::Input(format!("--theta0 {}: {e}", a.theta0)),
        e => wren_error(e),
    })?;
    let u_z_mm = sim.final_u_z() * 1e3;
    let phi_z_deg = sim.final_phi_z().to_degrees();
    if a.json {
        let v = serde_json::json!({
            "theta0_deg": a.theta0,
            "pressure_pa": a.pressure,
            "load_steps": a.steps,
            "nodes": a.nodes,
            "u_z_mm": u_z_mm,
            "phi_z_deg": phi_z_deg,
            "stability_number": sim.stability_number,
            "series": {
                "pressure_pa": sim.pressure,
                "u_z_mm": sim.u_z.iter().map(|u| u * 1e3).collect::<Vec<_>>(),
                "phi_z_deg": sim.phi_z.iter().map(|p| p.to_degrees()).collect::<Vec<_>>(),
            },
        });
        serde_json::to_string_pretty(&v).map_err(|e| CliError::Failed(e.to_string()))
    } else {
        Ok(format!(
            "wren actuator, Table I, theta0 = {} deg, {} Pa ({} steps, {} nodes)\n\
             top: u_z = {:.4} mm, phi_z = {:.3} deg (stability number {:.3})",
            a.theta0, a.pressure, a.steps, a.nodes, u_z_mm, phi_z_deg, sim.stability_number
        ))
    }
}
