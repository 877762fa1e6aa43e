//! `softskin wren`: seed 002's rotary Wren actuator (`softskin-wren`).

use crate::CliError;
use softskin_wren::accuracy::{
    condition14, condition15_on_ramp, dxi, Inaccuracies, Sampling, Workspace,
};
use softskin_wren::calibrate::{calibrate, errors, synthesize, Measured, ShellCalibrationSettings};
use softskin_wren::chamber::{theta0_from_degrees, Design, Materials, THETA0_DEG_RANGE};
use softskin_wren::design::{search, SearchSettings, CALIBRATED};
use softskin_wren::identify::{identifiability, Scaling, DPHI_Z, DU_Z, XI_NAMES};
use softskin_wren::measure::{
    paper_calibration, paper_verification, xi_jacobian, MeasuredActuator,
};
use softskin_wren::shell::{simulate, Reading, ShellSettings};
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
    /// Identifiability (scaled singular values, O1) and condition (15) on the calibration actuators C1-C3.
    Identify(IdentifyArgs),
    /// Condition (14) over Table II's workspace: admissible dE, dnu (Fig. 6) and the worst-case corner.
    Accuracy(AccuracyArgs),
    /// Levenberg-Marquardt calibration of the identifiable parameters (synthetic or CSV measurements).
    Calibrate(CalibrateArgs),
    /// Search the workspace for rotary designs (|phi_z| > 15 deg, |u_z| < 0.1 mm over 0-1 bar).
    Design(DesignArgs),
}

/// `--reading`, shared by every `softskin wren` subcommand.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct ReadingArg {
    /// Reading of seed 002's garbled eqs. 9-10: `printed` (as printed; the default: it reproduces the paper's Fig. 5 zero near 55 deg and R2's 13 deg / 0.33 mm) or `consistent` (arc-length meridian and integrated twist; zero translation at 43 deg). See docs/wren.md.
    #[arg(long, default_value_t = Reading::Printed)]
    pub reading: Reading,
}

impl ReadingArg {
    /// The reading's shell settings (`I = 200`, `J = 21`, 1 bar).
    fn settings(self) -> ShellSettings {
        self.reading.settings()
    }
    /// The reading's name, for the outputs.
    fn name(self) -> &'static str {
        self.reading.name()
    }
}

/// Arguments of `softskin wren simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Leg angle from the circumferential direction, in degrees, strictly between 0 and 180 (90 = axial legs).
    #[arg(long, allow_negative_numbers = true)]
    pub theta0: f64,
    /// Final gauge pressure in Pa.
    #[arg(long, default_value_t = 1e5, allow_negative_numbers = true)]
    pub pressure: f64,
    /// Number of load steps I (1 to 20000).
    #[arg(long, default_value_t = 200)]
    pub steps: usize,
    /// Number of nodes J along the wall (3 to 2100).
    #[arg(long, default_value_t = 21)]
    pub nodes: usize,
    #[command(flatten)]
    pub reading: ReadingArg,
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

/// A wren error whose field a flag sets, prefixed with that flag and the
/// value given: `flags` pairs a library field (or the start of one, e.g.
/// `levels` for `levels.t0`) with its flag's `--name VALUE`.
fn flagged(e: WrenError, flags: &[(&str, String)]) -> CliError {
    let field = match &e {
        WrenError::Invalid { field, .. } | WrenError::TooLarge { field, .. } => *field,
        _ => return wren_error(e),
    };
    match flags.iter().find(|(f, _)| {
        field == *f
            || field
                .strip_prefix(f)
                .is_some_and(|r| r.starts_with([' ', '.']))
    }) {
        Some((_, flag)) => CliError::Input(format!("{flag}: {e}")),
        None => wren_error(e),
    }
}

/// `--theta0` (deg) checked against the leg angle's range, in degrees, and
/// converted to rad.
fn theta0_flag(theta0_deg: f64) -> Result<f64, CliError> {
    theta0_from_degrees("theta0", theta0_deg).map_err(|_| {
        let (lo, hi) = THETA0_DEG_RANGE;
        let v = short(theta0_deg);
        CliError::Input(format!(
            "--theta0 {v}: out of range: the leg angle must lie strictly between {lo} and {hi} deg (90 = axial legs), got {v} deg"
        ))
    })
}

/// A number as typed (`200`, `-30`), in exponent form when very large or
/// small (`1e300`, not 301 digits).
fn short(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Runs the command; returns the text to print.
pub fn run(args: &Args) -> Result<String, CliError> {
    match &args.command {
        WrenCommand::Simulate(a) => run_simulate(a),
        WrenCommand::Identify(a) => run_identify(a),
        WrenCommand::Accuracy(a) => run_accuracy(a),
        WrenCommand::Calibrate(a) => run_calibrate(a),
        WrenCommand::Design(a) => run_design(a),
    }
}

fn run_simulate(a: &SimulateArgs) -> Result<String, CliError> {
    let design = Design::table1(theta0_flag(a.theta0)?);
    let settings = ShellSettings {
        load_steps: a.steps,
        nodes: a.nodes,
        pressure: a.pressure,
        ..a.reading.settings()
    };
    let flags = [
        ("load_steps", format!("--steps {}", a.steps)),
        ("nodes", format!("--nodes {}", a.nodes)),
        ("pressure", format!("--pressure {}", a.pressure)),
    ];
    let sim = simulate(&design, &Materials::TABLE1, &settings).map_err(|e| flagged(e, &flags))?;
    let u_z_mm = sim.final_u_z() * 1e3;
    let phi_z_deg = sim.final_phi_z().to_degrees();
    if a.json {
        let v = serde_json::json!({
            "reading": a.reading.name(),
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
            "wren actuator, Table I, theta0 = {} deg, {} Pa ({} steps, {} nodes, {} reading)\n\
             top: u_z = {:.4} mm, phi_z = {:.3} deg (stability number {:.3})",
            a.theta0,
            a.pressure,
            a.steps,
            a.nodes,
            a.reading.name(),
            u_z_mm,
            phi_z_deg,
            sim.stability_number
        ))
    }
}

/// Arguments of `softskin wren identify`.
#[derive(clap::Args, Debug)]
pub struct IdentifyArgs {
    /// Column scaling: `paper` (eq. 19's dxi, dE = 75 MPa, dnu = 0.1) or `nominal` (Table I values).
    #[arg(long, default_value = "paper")]
    pub scaling: String,
    /// Identifiability threshold on the scaled singular values (1 for `paper`, 1/delta for `nominal`).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub threshold: f64,
    #[command(flatten)]
    pub reading: ReadingArg,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `softskin wren accuracy`.
#[derive(clap::Args, Debug)]
pub struct AccuracyArgs {
    /// Number of theta0 values over [40, 85] deg (1 to 1000).
    #[arg(long, default_value_t = 10)]
    pub theta0_levels: usize,
    /// Levels of t0, t_vw, w_vw, n (2 = Table II's corners; 1 to 20, and theta0-levels x levels^4 at most 16000 designs).
    #[arg(long, default_value_t = 2)]
    pub levels: usize,
    /// The dnu at which the worst corner and the reduced workspace's dE are given.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub dnu: f64,
    #[command(flatten)]
    pub reading: ReadingArg,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `softskin wren calibrate`.
#[derive(clap::Args, Debug)]
pub struct CalibrateArgs {
    /// Measurements CSV: `actuator,t0_mm,theta0_deg,t_vw_mm,w_vw_mm,n,pressure_bar,u_z_mm,phi_z_deg`
    /// (`#` comments and a header allowed). Without it: synthetic C1-C3 measurements.
    #[arg(long)]
    pub measurements: Option<std::path::PathBuf>,
    /// Synthetic truth: E_tb in MPa.
    #[arg(long, default_value_t = 1.05, allow_negative_numbers = true)]
    pub true_e_tb: f64,
    /// Synthetic truth: G_tb in MPa.
    #[arg(long, default_value_t = 0.47, allow_negative_numbers = true)]
    pub true_g_tb: f64,
    /// Seed of the synthetic noise (20 um, 0.5 deg standard deviations).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Synthetic measurements without noise.
    #[arg(long)]
    pub noise_free: bool,
    #[command(flatten)]
    pub reading: ReadingArg,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `softskin wren design`.
#[derive(clap::Args, Debug)]
pub struct DesignArgs {
    /// Grid levels of t0, theta0, t_vw, w_vw, n (comma-separated; each 1 to 1000, their product at most 216000 designs).
    #[arg(long, default_value = "3,10,3,3,8", value_delimiter = ',')]
    pub levels: Vec<usize>,
    /// How many of the best grid designs are refined (at most 500).
    #[arg(long, default_value_t = 5)]
    pub refine: usize,
    /// How many designs to print.
    #[arg(long, default_value_t = 5)]
    pub keep: usize,
    /// E_tb in MPa (default: the paper's calibrated 1.05).
    #[arg(long, default_value_t = 1.05, allow_negative_numbers = true)]
    pub e_tb: f64,
    /// G_tb in MPa (default: the paper's calibrated 0.47).
    #[arg(long, default_value_t = 0.47, allow_negative_numbers = true)]
    pub g_tb: f64,
    #[command(flatten)]
    pub reading: ReadingArg,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn json_out(v: &serde_json::Value) -> Result<String, CliError> {
    serde_json::to_string_pretty(v).map_err(|e| CliError::Failed(e.to_string()))
}

fn design_json(d: &Design) -> serde_json::Value {
    serde_json::json!({
        "t0_mm": d.t0 * 1e3, "theta0_deg": d.theta0.to_degrees(), "t_vw_mm": d.t_vw * 1e3,
        "w_vw_mm": d.w_vw * 1e3, "n": d.n, "r0_mm": d.r0 * 1e3, "l0_mm": d.l0 * 1e3,
    })
}

fn design_text(d: &Design) -> String {
    format!(
        "t0 = {:.2} mm, theta0 = {:.1} deg, t_vw = {:.2} mm, w_vw = {:.2} mm, n = {}",
        d.t0 * 1e3,
        d.theta0.to_degrees(),
        d.t_vw * 1e3,
        d.w_vw * 1e3,
        d.n
    )
}

fn run_identify(a: &IdentifyArgs) -> Result<String, CliError> {
    let scaling = match a.scaling.as_str() {
        "paper" => Scaling::paper(),
        "nominal" => Scaling::nominal(&Materials::TABLE1),
        other => {
            return Err(CliError::Input(format!(
                "--scaling {other}: expected `paper` or `nominal`"
            )))
        }
    };
    let m = Materials::TABLE1;
    let s = a.reading.settings();
    let cal = paper_calibration();
    let mut jacs = Vec::new();
    for act in &cal {
        jacs.push(xi_jacobian(act, &m, &s).map_err(wren_error)?);
    }
    let all = identifiability(&jacs, &scaling, a.threshold).map_err(wren_error)?;
    let mut per = Vec::new();
    for (act, j) in cal.iter().zip(&jacs) {
        let one =
            identifiability(std::slice::from_ref(j), &scaling, a.threshold).map_err(wren_error)?;
        let c15 = condition15_on_ramp(act, &m, &dxi(75e6, 0.1), &Inaccuracies::default(), &s)
            .map_err(wren_error)?;
        per.push((
            act.name.clone(),
            one.observability_index_o1,
            c15.min_pressure.map(|p| p / 1e5),
            c15.row_min_pressure(0).map(|p| p / 1e5),
            c15.row_min_pressure(1).map(|p| p / 1e5),
        ));
    }
    let names: Vec<&str> = (0..6)
        .filter(|&j| all.identifiable[j])
        .map(|j| XI_NAMES[j])
        .collect();
    if a.json {
        return json_out(&serde_json::json!({
            "reading": a.reading.name(), "scaling": a.scaling, "threshold": a.threshold,
            "singular_values": all.singular_values, "identifiable": names,
            "observability_index_o1": all.observability_index_o1,
            "actuators": per.iter().map(|(n, o1, p, pu, pp)| serde_json::json!({
                "name": n, "o1": o1, "condition15_min_pressure_bar": p,
                "condition15_u_z_min_pressure_bar": pu, "condition15_phi_z_min_pressure_bar": pp,
            })).collect::<Vec<_>>(),
        }));
    }
    let mut t = format!(
        "identifiability on C1-C3 ({} measurements, {} scaling, threshold {}, {} reading):\n  singular values: {}\n  identifiable: {}\n",
        all.measurements,
        a.scaling,
        a.threshold,
        a.reading.name(),
        all.singular_values.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>().join(" "),
        names.join(", ")
    );
    for (n, o1, p, pu, pp) in &per {
        let f = |x: &Option<f64>| {
            x.map_or("never holds on the ramp".to_string(), |v| {
                format!("holds from {v:.1} bar")
            })
        };
        t.push_str(&format!(
            "  {n}: O1 = {o1:.4e}; condition (15) (dE = 75 MPa, dnu = 0.1) {} (u_z row: {}; phi_z row: {})\n",
            f(p), f(pu), f(pp)
        ));
    }
    Ok(t.trim_end().to_string())
}

fn run_accuracy(a: &AccuracyArgs) -> Result<String, CliError> {
    let sampling = Sampling {
        theta0_levels: a.theta0_levels,
        levels: a.levels,
        reference_dnu: a.dnu,
        dnu: vec![0.0, a.dnu],
        ..Sampling::default()
    };
    let flags = [
        (
            "theta0_levels",
            format!("--theta0-levels {}", a.theta0_levels),
        ),
        ("levels", format!("--levels {}", a.levels)),
        (
            "designs",
            format!("--theta0-levels {} --levels {}", a.theta0_levels, a.levels),
        ),
        ("dnu", format!("--dnu {}", a.dnu)),
    ];
    let c = condition14(
        &Workspace::table2(),
        &sampling,
        &Materials::TABLE1,
        &Inaccuracies::default(),
        &a.reading.settings(),
    )
    .map_err(|e| flagged(e, &flags))?;
    let reduced = c.admissible_de_over(70f64.to_radians(), 85f64.to_radians());
    let worst = c
        .worst
        .ok_or_else(|| CliError::Failed("no sample evaluated".into()))?;
    if a.json {
        return json_out(&serde_json::json!({
            "reading": a.reading.name(),
            "dnu": a.dnu,
            "theta0_deg": c.theta0.iter().map(|t| t.to_degrees()).collect::<Vec<_>>(),
            "de_max_u_z_mpa": c.de_max[0].iter().map(|r| r[1] / 1e6).collect::<Vec<_>>(),
            "de_max_phi_z_mpa": c.de_max[1].iter().map(|r| r[1] / 1e6).collect::<Vec<_>>(),
            "worst_per_theta0": c.worst_per_theta0.iter().map(|w| serde_json::json!({
                "pressure_bar": w.pressure / 1e5, "design": design_json(&w.design)})).collect::<Vec<_>>(),
            "worst": {"pressure_bar": worst.pressure / 1e5, "design": design_json(&worst.design)},
            "reduced_workspace_de_max_mpa": reduced / 1e6,
            "evaluated": c.evaluated, "skipped": c.skipped,
        }));
    }
    let mut t = format!(
        "condition (14) over Table II ({} samples, {} skipped for overlapping legs), dnu = {}, {} reading:\n",
        c.evaluated,
        c.skipped,
        a.dnu,
        a.reading.name()
    );
    for (i, th) in c.theta0.iter().enumerate() {
        let w = &c.worst_per_theta0[i];
        t.push_str(&format!(
            "  theta0 = {:5.1} deg: dE <= {:8.1} MPa (u_z), {:8.1} MPa (phi_z); worst at P = {:.2} bar, {}\n",
            th.to_degrees(),
            c.de_max[0][i][1] / 1e6,
            c.de_max[1][i][1] / 1e6,
            w.pressure / 1e5,
            design_text(&w.design)
        ));
    }
    t.push_str(&format!(
        "  reduced workspace theta0 in [70, 85] deg: dE <= {:.1} MPa (paper sets 75 MPa)",
        reduced / 1e6
    ));
    Ok(t)
}

/// Parses the measurements CSV of `softskin wren calibrate --measurements`.
fn read_measurements(path: &std::path::Path) -> Result<Vec<Measured>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    let mut out: Vec<Measured> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("actuator") {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let bad = |what: &str| CliError::Input(format!("{}:{}: {what}", path.display(), ln + 1));
        if f.len() != 9 {
            return Err(bad("expected 9 fields: actuator,t0_mm,theta0_deg,t_vw_mm,w_vw_mm,n,pressure_bar,u_z_mm,phi_z_deg"));
        }
        let num = |i: usize| -> Result<f64, CliError> {
            f[i].parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    bad(&format!(
                        "field {} ({:?}) is not a finite number",
                        i + 1,
                        f[i]
                    ))
                })
        };
        let n: u32 = f[5]
            .parse()
            .map_err(|_| bad("n must be a non-negative integer"))?;
        let act = MeasuredActuator::from_table(f[0], num(1)?, num(2)?, num(3)?, num(4)?, n, &[]);
        let (p, u, phi) = (num(6)? * 1e5, num(7)? * 1e-3, num(8)?.to_radians());
        match out.iter_mut().find(|m| m.actuator.name == f[0]) {
            Some(m) if m.actuator.design == act.design => {
                m.actuator.pressures.push(p);
                m.values.extend([u, phi]);
            }
            Some(_) => return Err(bad("actuator's design differs from its earlier rows")),
            None => out.push(Measured {
                actuator: MeasuredActuator {
                    pressures: vec![p],
                    ..act
                },
                values: vec![u, phi],
            }),
        }
    }
    if out.is_empty() {
        return Err(CliError::Input(format!(
            "{}: no measurements",
            path.display()
        )));
    }
    Ok(out)
}

fn run_calibrate(a: &CalibrateArgs) -> Result<String, CliError> {
    let s = a.reading.settings();
    let (noise_u, noise_phi) = if a.noise_free {
        (0.0, 0.0)
    } else {
        (DU_Z, DPHI_Z)
    };
    let truth = Materials {
        e_tb: a.true_e_tb * 1e6,
        g_tb: a.true_g_tb * 1e6,
        ..Materials::TABLE1
    };
    let input = |e: WrenError| match e {
        WrenError::Invalid { field: "e_tb", .. } => {
            CliError::Input(format!("--true-e-tb {}: {e}", a.true_e_tb))
        }
        WrenError::Invalid { field: "g_tb", .. } => {
            CliError::Input(format!("--true-g-tb {}: {e}", a.true_g_tb))
        }
        e => wren_error(e),
    };
    let (cal, ver, source) = match &a.measurements {
        Some(path) => (
            read_measurements(path)?,
            Vec::new(),
            path.display().to_string(),
        ),
        None => (
            synthesize(&paper_calibration(), &truth, &s, noise_u, noise_phi, a.seed)
                .map_err(input)?,
            synthesize(
                &paper_verification(),
                &truth,
                &s,
                noise_u,
                noise_phi,
                a.seed.wrapping_add(1),
            )
            .map_err(input)?,
            format!(
                "synthetic C1-C3 (truth E_tb = {} MPa, G_tb = {} MPa, {}, seed {})",
                a.true_e_tb,
                a.true_g_tb,
                if a.noise_free {
                    "no noise"
                } else {
                    "noise 20 um / 0.5 deg"
                },
                a.seed
            ),
        ),
    };
    let settings = ShellCalibrationSettings {
        shell: s,
        ..ShellCalibrationSettings::default()
    };
    let c = calibrate(&cal, &Materials::TABLE1, &settings).map_err(wren_error)?;
    let before = errors(&ver, &Materials::TABLE1, &s).map_err(wren_error)?;
    let after = errors(&ver, &c.estimate, &s).map_err(wren_error)?;
    let est = c.estimate.to_array();
    let params: Vec<serde_json::Value> = (0..6)
        .map(|j| {
            serde_json::json!({
                "name": XI_NAMES[j], "value": est[j], "fitted": c.fitted[j],
                "std_dev": if c.fitted[j] { serde_json::json!(c.std_dev[j]) } else { serde_json::Value::Null },
            })
        })
        .collect();
    let status = format!("{:?}", c.report.status);
    if a.json {
        return json_out(&serde_json::json!({
            "reading": a.reading.name(), "source": source, "status": status, "converged": c.converged(),
            "iterations": c.report.iterations, "initial_cost": c.report.initial_cost,
            "final_cost": c.report.final_cost, "reduced_chi2": c.reduced_chi2,
            "residuals": c.residuals, "parameters": params,
            "singular_values": c.identifiability.singular_values,
            "verification": before.iter().zip(&after).map(|(b, f)| serde_json::json!({
                "name": b.name, "max_u_z_mm_before": b.max_u_z * 1e3, "max_u_z_mm_after": f.max_u_z * 1e3,
                "max_phi_z_deg_before": b.max_phi_z.to_degrees(), "max_phi_z_deg_after": f.max_phi_z.to_degrees(),
            })).collect::<Vec<_>>(),
        }));
    }
    let mut t = format!(
        "calibration on {source}, {} reading: {status} after {} iterations, cost {:.4} -> {:.4} ({} residuals, reduced chi2 {:.3})\n",
        a.reading.name(),
        c.report.iterations, c.report.initial_cost, c.report.final_cost, c.residuals, c.reduced_chi2
    );
    for j in 0..6 {
        if c.fitted[j] {
            t.push_str(&format!(
                "  {:6} = {:.4e} +- {:.2e} (fitted)\n",
                XI_NAMES[j], est[j], c.std_dev[j]
            ));
        } else {
            t.push_str(&format!(
                "  {:6} = {:.4e} (not identifiable: held at Table I)\n",
                XI_NAMES[j], est[j]
            ));
        }
    }
    for (b, f) in before.iter().zip(&after) {
        t.push_str(&format!(
            "  {}: max error u_z {:.3} -> {:.3} mm, phi_z {:.2} -> {:.2} deg\n",
            b.name,
            b.max_u_z * 1e3,
            f.max_u_z * 1e3,
            b.max_phi_z.to_degrees(),
            f.max_phi_z.to_degrees()
        ));
    }
    if !c.converged() {
        return Err(CliError::Failed(format!(
            "calibration did not converge ({status}):\n{}",
            t.trim_end()
        )));
    }
    Ok(t.trim_end().to_string())
}

fn run_design(a: &DesignArgs) -> Result<String, CliError> {
    let levels: [usize; 5] = a.levels.as_slice().try_into().map_err(|_| {
        CliError::Input(format!(
            "--levels: expected 5 comma-separated counts (t0, theta0, t_vw, w_vw, n), got {}",
            a.levels.len()
        ))
    })?;
    let m = Materials {
        e_tb: a.e_tb * 1e6,
        g_tb: a.g_tb * 1e6,
        ..CALIBRATED
    };
    let settings = SearchSettings {
        levels,
        refine: a.refine,
        keep: a.keep,
        shell: a.reading.settings(),
        ..SearchSettings::default()
    };
    let lv = a
        .levels
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let flags = [
        ("e_tb", format!("--e-tb {}", a.e_tb)),
        ("g_tb", format!("--g-tb {}", a.g_tb)),
        ("levels", format!("--levels {lv}")),
        ("refine", format!("--refine {}", a.refine)),
    ];
    let r = search(&m, &settings).map_err(|e| flagged(e, &flags))?;
    if a.json {
        return json_out(&serde_json::json!({
            "reading": a.reading.name(), "grid_evaluated": r.grid_evaluated, "grid_feasible": r.grid_feasible,
            "skipped": r.skipped, "refine_evaluated": r.refine_evaluated, "diverged": r.diverged,
            "best": r.best.iter().map(|b| serde_json::json!({
                "design": design_json(&b.design), "max_abs_u_z_mm": b.max_abs_u_z * 1e3,
                "max_abs_phi_z_deg": b.max_abs_phi_z.to_degrees(), "u_z_mm": b.u_z * 1e3,
                "phi_z_deg": b.phi_z.to_degrees(), "score": b.score, "feasible": b.feasible,
            })).collect::<Vec<_>>(),
        }));
    }
    let mut t = format!(
        "design search (E_tb = {} MPa, G_tb = {} MPa, {} reading): {} grid designs ({} meet the goal, {} skipped for overlapping legs, {} diverged and not ranked), {} refinement runs\n",
        a.e_tb, a.g_tb, a.reading.name(), r.grid_evaluated, r.grid_feasible, r.skipped, r.diverged, r.refine_evaluated
    );
    for b in &r.best {
        t.push_str(&format!(
            "  {}: max|u_z| = {:.3} mm, max|phi_z| = {:.1} deg, score {:.3}{}\n",
            design_text(&b.design),
            b.max_abs_u_z * 1e3,
            b.max_abs_phi_z.to_degrees(),
            b.score,
            if b.feasible { " (meets the goal)" } else { "" }
        ));
    }
    Ok(t.trim_end().to_string())
}
