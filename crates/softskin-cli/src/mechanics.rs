//! `softskin mechanics`: pressures -> equilibrium, lengths, tensions and the
//! top-cap pose.

use crate::CliError;
use serde::Serialize;
use softskin_core::kinematics::top_cap_pose;
use softskin_core::mechanics::{solve, EquilibriumSettings, MechanicsError, Start};
use softskin_core::segment::PressureLimitError;
use softskin_core::Segment;

/// Arguments of `softskin mechanics`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A preset name (e.g. parallel-dragonskin10) or a model file (.toml/.json).
    #[arg(long, default_value = "parallel-dragonskin10")]
    pub model: String,
    /// Actuator gauge pressures in Pa, comma-separated, one per actuator (e.g. 100e3,0,0,0), each from 0 to the model's limit (limits.max_pressure; the presets' is 172375 Pa).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        allow_negative_numbers = true
    )]
    pub pressures: Vec<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One path's lengths (m) and tensions (N).
#[derive(Serialize, Debug)]
struct PathOut {
    name: String,
    has_actuator: bool,
    has_sensor: bool,
    path_length: f64,
    component_length: f64,
    tension: f64,
    actuator_tension: f64,
    sensor_tension: f64,
}

/// The pose of the top plane of the top cap in frame 0.
#[derive(Serialize, Debug)]
pub(crate) struct PoseOut {
    /// m
    pub(crate) position: [f64; 3],
    /// unit quaternion [x, y, z, w]
    pub(crate) orientation: [f64; 4],
}

impl PoseOut {
    /// `position (x, y, z) mm, orientation (x .., y .., z .., w ..)`.
    pub(crate) fn text(&self) -> String {
        let [x, y, z] = self.position;
        let [qx, qy, qz, qw] = self.orientation;
        format!(
            "position ({:.3}, {:.3}, {:.3}) mm, orientation (x {qx:.5}, y {qy:.5}, z {qz:.5}, w {qw:.5})",
            x * 1e3,
            y * 1e3,
            z * 1e3
        )
    }
}

/// The JSON result of `softskin mechanics --json`.
#[derive(Serialize, Debug)]
struct Output {
    model: String,
    /// Pa
    pressures: Vec<f64>,
    /// [kx (1/m), ky (1/m), lambda (-), alpha_max (rad)]
    state: [f64; 4],
    converged: bool,
    iterations: u32,
    residual: f64,
    /// m, sensors in path order
    sensor_lengths: Vec<f64>,
    /// m, actuators in path order
    actuator_lengths: Vec<f64>,
    /// N, per path
    tensions: Vec<f64>,
    paths: Vec<PathOut>,
    top_cap: PoseOut,
    warnings: Vec<String>,
}

pub(crate) fn parse_pressures(raw: &[String]) -> Result<Vec<f64>, CliError> {
    raw.iter()
        .enumerate()
        .map(|(i, s)| {
            let v: f64 = s.trim().parse().map_err(|_| {
                CliError::Input(format!(
                    "--pressures: value {} is not a number: {s:?}",
                    i + 1
                ))
            })?;
            if !v.is_finite() {
                return Err(CliError::Input(format!(
                    "--pressures: value {} is not finite: {s}",
                    i + 1
                )));
            }
            Ok(v)
        })
        .collect()
}

/// The pressures (Pa) checked against the model's actuators
/// ([`Segment::check_pressure_limits`]): one per actuator, each in
/// `[0, P_max]`; an offending one is named by its actuator number (1-based,
/// the order of `--pressures`) and its path.
pub(crate) fn check_limits(
    seg: &Segment,
    names: &[String],
    pressures: &[f64],
) -> Result<(), CliError> {
    seg.check_pressure_limits(pressures).map_err(|e| match e {
        PressureLimitError::Count { expected, got } => CliError::Input(format!(
            "--pressures: expected {expected} values (one per actuator), got {got}"
        )),
        PressureLimitError::OutOfRange {
            actuator,
            path,
            value,
            limit,
        } => {
            let name = names
                .get(path)
                .cloned()
                .unwrap_or_else(|| (path + 1).to_string());
            let side = if value < 0.0 {
                "below 0"
            } else {
                "above the model's limit"
            };
            CliError::Input(format!(
                "--pressures: actuator {} (path {name}): {} Pa is {side}; the pressures must lie in [0, {}] Pa (0 to {:.1} kPa, limits.max_pressure of the model)",
                actuator + 1,
                short(value),
                short(limit),
                limit / 1e3
            ))
        }
    })
}

/// A number as typed (`-1`, `200000`), in exponent form when very large or
/// small (`1e300`, not 301 digits).
fn short(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e12).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Loads a preset or model file into a segment, and its names of paths.
pub fn load_segment(model: &str) -> Result<(Segment, Vec<String>), CliError> {
    let file = crate::simulate::load_model(model)?;
    let seg = file
        .to_segment()
        .map_err(|e| CliError::Input(format!("--model {model}: {e}")))?;
    let names = file.paths.iter().map(|p| p.name.clone()).collect();
    Ok((seg, names))
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    if let Some(chain) = crate::chain_mechanics::chain_model(&args.model)? {
        return crate::chain_mechanics::run(args, &chain);
    }
    let (seg, names) = load_segment(&args.model)?;
    let pressures = if args.pressures.is_empty() {
        vec![0.0; seg.n_actuators()]
    } else {
        parse_pressures(&args.pressures)?
    };
    check_limits(&seg, &names, &pressures)?;
    let memory = seg.initial_memory();
    let eq = match solve(
        &seg,
        &pressures,
        &memory,
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    ) {
        Ok(eq) => eq,
        Err(MechanicsError::Input(e)) => return Err(CliError::Input(format!("--pressures: {e}"))),
        Err(e) => return Err(CliError::Failed(e.to_string())),
    };
    let pose = top_cap_pose(&seg, &eq.state);
    let t = pose.translation.vector;
    let r = pose.rotation;
    let mut paths = Vec::new();
    let (mut sensors, mut actuators, mut tensions) = (Vec::new(), Vec::new(), Vec::new());
    let mut warnings = Vec::new();
    for (k, (path, ps)) in seg.paths().zip(eq.paths.iter()).enumerate() {
        let name = names.get(k).cloned().unwrap_or_else(|| (k + 1).to_string());
        if path.sensor.is_some() {
            sensors.push(ps.component_length);
        }
        if path.actuator.is_some() {
            actuators.push(ps.component_length);
        }
        tensions.push(ps.tension);
        for w in eq.validity.path_warnings(k, seg.max_pressure()) {
            warnings.push(format!("path {name}: {w}"));
        }
        paths.push(PathOut {
            name,
            has_actuator: path.actuator.is_some(),
            has_sensor: path.sensor.is_some(),
            path_length: ps.path_length,
            component_length: ps.component_length,
            tension: ps.tension,
            actuator_tension: ps.actuator_tension,
            sensor_tension: ps.sensor_tension,
        });
    }
    let out = Output {
        model: args.model.clone(),
        pressures,
        state: eq.state.to_array(),
        converged: eq.report.converged(),
        iterations: eq.report.iterations,
        residual: eq.report.residual,
        sensor_lengths: sensors,
        actuator_lengths: actuators,
        tensions,
        paths,
        top_cap: PoseOut {
            position: [t.x, t.y, t.z],
            orientation: [r.i, r.j, r.k, r.w],
        },
        warnings,
    };
    if args.json {
        return serde_json::to_string_pretty(&out).map_err(|e| CliError::Failed(e.to_string()));
    }
    Ok(text(&out))
}

fn text(o: &Output) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let [kx, ky, lam, al] = o.state;
    let _ = writeln!(s, "model      {}", o.model);
    let p: Vec<String> = o
        .pressures
        .iter()
        .map(|p| format!("{:.1}", p / 1e3))
        .collect();
    let _ = writeln!(s, "pressures  [{}] kPa", p.join(", "));
    let _ = writeln!(
        s,
        "state      kx = {kx:.6} 1/m, ky = {ky:.6} 1/m, lambda = {lam:.6}, alpha_max = {al:.6} rad"
    );
    let kappa = kx.hypot(ky);
    let _ = writeln!(
        s,
        "           kappa = {kappa:.6} 1/m, phi = {:.2} deg",
        ky.atan2(kx).to_degrees()
    );
    let _ = writeln!(
        s,
        "solve      converged in {} iterations, residual {:.2e}",
        o.iterations, o.residual
    );
    let _ = writeln!(
        s,
        "path  path_len(mm)  comp_len(mm)  tension(N)  actuator(N)  sensor(N)"
    );
    for p in &o.paths {
        let _ = writeln!(
            s,
            "{:<4}  {:>12.4}  {:>12.4}  {:>10.4}  {:>11.4}  {:>9.4}",
            p.name,
            p.path_length * 1e3,
            p.component_length * 1e3,
            p.tension,
            p.actuator_tension,
            p.sensor_tension
        );
    }
    let _ = writeln!(s, "top cap    {}", o.top_cap.text());
    for w in &o.warnings {
        let _ = writeln!(s, "warning    {w}");
    }
    s.trim_end().to_string()
}
