//! `softskin mechanics` on an arm of several segments (issue 21): a chain
//! preset or chain file; the pressures are every segment's actuators in
//! order (segment 1's, then segment 2's, ...); prints each segment's state
//! and the tip's pose.

use crate::mechanics::{check_limits, parse_pressures, Args, PoseOut};
use crate::CliError;
use serde::Serialize;
use softskin_core::chain::ChainError;
use softskin_core::mechanics::EquilibriumSettings;
use softskin_model::ChainModel;

/// The chain `--model` names, when it names one (a chain preset or a file
/// with `[[segments]]`); `None` for a segment's model.
pub fn chain_model(model: &str) -> Result<Option<ChainModel>, CliError> {
    if !softskin_model::names_a_chain(model) {
        return Ok(None);
    }
    softskin_model::load_chain(model)
        .map(Some)
        .map_err(|e| CliError::Input(format!("--model {model}: {e}")))
}

/// One segment's result.
#[derive(Serialize, Debug)]
struct SegmentOut {
    name: String,
    /// Pa, its actuators in path order
    pressures: Vec<f64>,
    /// [kx (1/m), ky (1/m), lambda (-), alpha_max (rad)]
    state: [f64; 4],
    /// m, sensors in path order
    sensor_lengths: Vec<f64>,
    /// N, per path
    tensions: Vec<f64>,
    /// its mount (frame 0) in the chain's base frame
    mount: PoseOut,
}

/// The JSON result on a chain.
#[derive(Serialize, Debug)]
struct ChainOutput {
    model: String,
    segments: Vec<SegmentOut>,
    /// the last top cap's top plane in the chain's base frame
    tip: PoseOut,
    converged: bool,
    iterations: u32,
    residual: f64,
}

fn pose(p: &nalgebra::Isometry3<f64>) -> PoseOut {
    let (t, r) = (p.translation.vector, p.rotation);
    PoseOut {
        position: [t.x, t.y, t.z],
        orientation: [r.i, r.j, r.k, r.w],
    }
}

/// Runs `softskin mechanics` on `chain`.
pub fn run(args: &Args, chain: &ChainModel) -> Result<String, CliError> {
    let c = &chain.chain;
    let counts: Vec<usize> = c.links().iter().map(|l| l.segment.n_actuators()).collect();
    let total: usize = counts.iter().sum();
    let flat = if args.pressures.is_empty() {
        vec![0.0; total]
    } else {
        parse_pressures(&args.pressures)?
    };
    if flat.len() != total {
        return Err(CliError::Input(format!(
            "--pressures: expected {total} values (every segment's actuators in order: {}), got {}",
            counts
                .iter()
                .enumerate()
                .map(|(i, n)| format!("segment {} has {n}", i + 1))
                .collect::<Vec<_>>()
                .join(", "),
            flat.len()
        )));
    }
    let mut per = Vec::new();
    let mut at = 0;
    for (i, (link, n)) in c.links().iter().zip(counts.iter()).enumerate() {
        let p = &flat[at..at + n];
        let names: Vec<String> = chain.models[i]
            .paths
            .iter()
            .map(|p| p.name.clone())
            .collect();
        check_limits(&link.segment, &names, p)
            .map_err(|e| CliError::Input(format!("segment {}: {e}", i + 1)))?;
        per.push(p);
        at += n;
    }
    let memory: Vec<_> = c
        .links()
        .iter()
        .map(|l| l.segment.initial_memory())
        .collect();
    let eq = c
        .solve(&per, &memory, None, &EquilibriumSettings::default())
        .map_err(|e| match e {
            ChainError::NotConverged { .. } => CliError::Failed(e.to_string()),
            e => CliError::Input(format!("--pressures: {e}")),
        })?;
    let states = eq.states();
    let mut segments = Vec::new();
    for (i, link) in c.links().iter().enumerate() {
        let seg = &link.segment;
        let paths = &eq.paths[i];
        segments.push(SegmentOut {
            name: chain.models[i].name.clone(),
            pressures: per[i].to_vec(),
            state: states[i].to_array(),
            sensor_lengths: {
                let mut l = [0.0; softskin_core::segment::MAX_PATHS];
                let n = eq.sensor_lengths(c, i, &mut l);
                l[..n].to_vec()
            },
            tensions: paths[..seg.n_paths()].iter().map(|s| s.tension).collect(),
            mount: pose(&c.mount_pose(states, i)),
        });
    }
    let out = ChainOutput {
        model: args.model.clone(),
        segments,
        tip: pose(&c.tip_pose(states)),
        converged: eq.report.converged(),
        iterations: eq.report.iterations,
        residual: eq.report.residual,
    };
    if args.json {
        return serde_json::to_string_pretty(&out).map_err(|e| CliError::Failed(e.to_string()));
    }
    Ok(text(&out))
}

fn text(o: &ChainOutput) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "model      {} ({} segments)", o.model, o.segments.len());
    for (i, g) in o.segments.iter().enumerate() {
        let p: Vec<String> = g
            .pressures
            .iter()
            .map(|p| format!("{:.1}", p / 1e3))
            .collect();
        let [kx, ky, lam, al] = g.state;
        let _ = writeln!(
            s,
            "segment {} ({}), pressures [{}] kPa",
            i + 1,
            g.name,
            p.join(", ")
        );
        let _ = writeln!(
            s,
            "  state    kx = {kx:.6} 1/m, ky = {ky:.6} 1/m, lambda = {lam:.6}, alpha_max = {al:.6} rad"
        );
    }
    let _ = writeln!(
        s,
        "solve      converged in {} iterations, residual {:.2e}",
        o.iterations, o.residual
    );
    let _ = writeln!(s, "tip        {}", o.tip.text());
    s.trim_end().to_string()
}
