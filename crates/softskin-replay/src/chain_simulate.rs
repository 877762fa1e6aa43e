//! Logs of an arm of several segments made from its chain model, with a
//! known truth (`softskin simulate --model arm2-dragonskin10`; issue 21).
//!
//! Each sample is the chain's equilibrium ([`Chain::solve`], every
//! segment carrying the loads above it) of the truth chain under the
//! protocol's pressures, warm from the sample before, with each segment's
//! sensor memory committed sample by sample. The log is a segment's log
//! (docs/log-format.md, "Chains") with its segments' readings side by side:
//!
//! - `/skin/sensors` and `/skin/pressures`: every segment's sensors
//!   (actuators), concatenated base segment first, each segment's in its
//!   path order;
//! - `/mocap/markers`: points on the top plane of the last segment's top
//!   cap (the arm's tip), in the chain's base frame `softskin/mount`;
//! - `/truth/states` (not `/truth/state`): every segment's true state,
//!   base first;
//! - the `model.toml` attachment: the estimating chain file with every
//!   segment's model inline ([`ChainModel::to_toml_string`]), so that the
//!   log describes itself; the `softskin.truth` metadata as a segment's,
//!   its `truth_toml` the truth chain (the attachment changed by every
//!   `--set`, [`ChainModel::with_set`]: `payload.mass=0.05`,
//!   `segments[1].model.body.mass=0.03`).
//!
//! Protocols:
//! - `sweep`: each actuator of each segment alone, `0 -> P_max` in `steps`
//!   equal steps, the rest at zero; eight markers evenly around the tip
//!   cap's rim;
//! - `spiral`: in pressure space (a chain's tip has no planar trace to
//!   follow): over `samples` samples every segment bends towards a
//!   direction that turns three times while its amplitude grows from 0 to
//!   70 % of `P_max`, actuator `a` of a segment at `0.7 s P_max max(0,
//!   cos(theta - phi_a))` with `s` from 0 to 1, `theta = 6 pi s` and
//!   `phi_a` the azimuth of the actuator's path at mid-length; one marker
//!   at the tip's centre.
//! - `square` is a segment's tip trace: not for chains.

use crate::error::ReplayError;
use crate::sample_log::Sample;
use crate::simulate::{
    check_output_beside, checked, start_log, with_each_set, Novelty, Protocol, SimulateSettings,
    SimulateSummary,
};
use crate::writer::LogWriter;
use nalgebra::{Isometry3, Point3};
use softskin_core::chain::{Chain, ChainEquilibrium, ChainError, MAX_SEGMENTS};
use softskin_core::kinematics::{rim_marker, PAPER_MARKERS};
use softskin_core::mechanics::EquilibriumSettings;
use softskin_core::sensor::SensorMemory;
use softskin_core::{State, MAX_PATHS};
use softskin_model::ChainModel;
use std::path::Path;

/// Amplitude of the spiral at its end, as a fraction of `P_max`.
const SPIRAL_AMPLITUDE: f64 = 0.7;
/// Turns of the spiral's bending direction.
const SPIRAL_TURNS: f64 = 3.0;

/// The protocol's pressures (Pa): per sample, per segment, per actuator.
fn plan(
    chain: &Chain,
    protocol: Protocol,
    steps: usize,
    samples: usize,
) -> Result<Vec<Vec<Vec<f64>>>, ReplayError> {
    let zero: Vec<Vec<f64>> = chain
        .links()
        .iter()
        .map(|l| vec![0.0; l.segment.n_actuators()])
        .collect();
    match protocol {
        Protocol::Sweep => {
            let mut v = Vec::new();
            for (i, l) in chain.links().iter().enumerate() {
                for a in 0..l.segment.n_actuators() {
                    for k in 0..=steps {
                        let mut p = zero.clone();
                        p[i][a] = l.segment.max_pressure() * k as f64 / steps as f64;
                        v.push(p);
                    }
                }
            }
            Ok(v)
        }
        Protocol::Spiral => {
            // per segment and actuator, its path's azimuth at mid-length (rad)
            let phi: Vec<Vec<f64>> = chain
                .links()
                .iter()
                .map(|l| {
                    let seg = &l.segment;
                    let mid = 0.5 * seg.body().length;
                    (0..seg.n_actuators())
                        .map(|a| {
                            seg.actuator_path(a)
                                .and_then(|k| seg.path(k))
                                .map_or(0.0, |p| p.azimuth(mid))
                        })
                        .collect()
                })
                .collect();
            Ok((0..samples)
                .map(|k| {
                    let s = k as f64 / (samples - 1) as f64;
                    let theta = 2.0 * std::f64::consts::PI * SPIRAL_TURNS * s;
                    chain
                        .links()
                        .iter()
                        .zip(phi.iter())
                        .map(|(l, phi)| {
                            let amplitude = SPIRAL_AMPLITUDE * s * l.segment.max_pressure();
                            phi.iter()
                                .map(|f| amplitude * (theta - f).cos().max(0.0))
                                .collect()
                        })
                        .collect()
                })
                .collect())
        }
        Protocol::Square => Err(ReplayError::Options(
            "--protocol square traces a segment's tip; a chain's log is a sweep or a spiral".into(),
        )),
    }
}

/// A chain solved sample after sample in time order, as its skin lives
/// through them: each sample's equilibrium ([`Chain::solve`]) warm from
/// the one before (cold again where the warm solve fails), and every
/// segment's sensor memory committed after each sample (seed 000 eq. 11).
/// The one rule for `softskin simulate`'s chain logs ([`simulate_chain`])
/// and the offline fits' chain prediction (`softskin_fit`).
#[derive(Clone, Debug)]
pub struct ChainSequence<'a> {
    chain: &'a Chain,
    memory: [SensorMemory; MAX_SEGMENTS],
    warm: Option<[State; MAX_SEGMENTS]>,
    settings: EquilibriumSettings,
}

/// One sample of a [`ChainSequence`].
#[derive(Clone, Debug)]
pub struct ChainStep {
    /// The chain's equilibrium.
    pub equilibrium: ChainEquilibrium,
    /// Every segment's sensor lengths (m), concatenated base segment
    /// first, each segment's in its path order (as a chain's log holds
    /// them, docs/log-format.md "Chains").
    pub lengths: Vec<f64>,
    /// The tip's pose (the last top cap's top plane) in the chain's base
    /// frame ([`Chain::tip_pose`], seed 000 eq. 5 composed).
    pub tip: Isometry3<f64>,
}

impl<'a> ChainSequence<'a> {
    /// The sequence's start: straight, each segment's initial memory.
    pub fn new(chain: &'a Chain) -> Self {
        ChainSequence {
            chain,
            memory: chain.initial_memory(),
            warm: None,
            settings: EquilibriumSettings::default(),
        }
    }

    /// The next sample under `pressures` (Pa, per segment, per actuator).
    pub fn step(&mut self, pressures: &[&[f64]]) -> Result<ChainStep, ChainError> {
        let chain = self.chain;
        let n = chain.len();
        let memory = &self.memory[..n];
        let warm = self.warm.as_ref().map(|w| &w[..n]);
        let eq = match chain.solve(pressures, memory, warm, &self.settings) {
            Ok(eq) => eq,
            Err(e) if warm.is_none() => return Err(e),
            Err(_) => chain.solve(pressures, memory, None, &self.settings)?,
        };
        let mut buf = [0.0; MAX_PATHS];
        let mut lengths = Vec::new();
        for i in 0..n {
            let m = eq.sensor_lengths(chain, i, &mut buf);
            lengths.extend_from_slice(&buf[..m]);
        }
        for (i, link) in chain.links().iter().enumerate() {
            self.memory[i].commit(&link.segment, &eq.paths[i]);
        }
        self.warm = Some(eq.states);
        Ok(ChainStep {
            equilibrium: eq,
            lengths,
            tip: chain.tip_pose(eq.states()),
        })
    }
}

/// Points on the tip's top plane at `xy` (m, in the tip cap's frame) in
/// the chain's base frame, `tip (x, y, 0)`: where a chain log's markers
/// are (seed 000 eq. 18 on the tip).
pub fn tip_points(tip: &Isometry3<f64>, xy: &[[f64; 2]]) -> Vec<[f64; 3]> {
    xy.iter()
        .map(|m| {
            let x = tip * Point3::new(m[0], m[1], 0.0);
            [x.x, x.y, x.z]
        })
        .collect()
}

/// The truth chain: `model` with each `key=value` of `set` applied; an
/// assignment that changes nothing is an error, as for a segment
/// ([`crate::simulate`]), and so is one that changes the chain's layout
/// (segments, sensors or actuators per segment: the log's readings would
/// not be the attachment's).
fn truth_chain(
    model: &ChainModel,
    model_name: &str,
    set: &[String],
) -> Result<ChainModel, ReplayError> {
    let truth = with_each_set(model, model_name, set, ChainModel::with_set, |a, b| {
        a.inlined() == b.inlined()
    })?;
    let layout = |c: &Chain| -> Vec<(usize, usize)> {
        c.links()
            .iter()
            .map(|l| (l.segment.n_sensors(), l.segment.n_actuators()))
            .collect()
    };
    if layout(&truth.chain) != layout(&model.chain) {
        return Err(ReplayError::Options(format!(
            "--set {}: changes the arm's segments, sensors or actuators; \
             the truth must be the same arm as the model",
            set.join(" --set ")
        )));
    }
    Ok(truth)
}

/// Simulates the chain `model` under `options` into the MCAP file `out`
/// (written through a temporary file and renamed at the end; see the
/// module docs).
pub fn simulate_chain(
    model: &ChainModel,
    model_name: &str,
    options: &SimulateSettings,
    out: &Path,
) -> Result<SimulateSummary, ReplayError> {
    let (sensor_sd, marker_sd) = checked(options)?;
    check_output_beside(out, model_name, options.overwrite)?;
    let toml = |c: &ChainModel| {
        c.to_toml_string().map_err(|error| ReplayError::Model {
            source_name: model_name.into(),
            error,
        })
    };
    let truth = truth_chain(model, model_name, &options.set)?;
    let plan = plan(
        &model.chain,
        options.protocol,
        options.steps,
        options.samples,
    )?;
    let model_toml = toml(model)?;
    let mut w = LogWriter::create(out, options.writer)?;
    let channels = start_log(
        &mut w,
        model_name,
        (model_toml, toml(&truth)?),
        options,
        (sensor_sd, marker_sd),
        true,
    )?;

    let chain = &truth.chain;
    let tip_segment = &chain
        .links()
        .last()
        .ok_or_else(|| ReplayError::Setup("a chain of no segments".into()))?
        .segment;
    let markers: Vec<[f64; 2]> = match options.protocol {
        Protocol::Sweep => (0..PAPER_MARKERS)
            .map(|i| rim_marker(tip_segment, i, PAPER_MARKERS))
            .collect(),
        _ => vec![[0.0, 0.0]],
    };
    let mut noise = Novelty::new(options.seed, sensor_sd);
    let mut mnoise = Novelty::new(options.seed ^ 0x5EED_0F4A_2C3D, marker_sd);
    let mut pnoise = Novelty::new(options.seed ^ 0x9E55_0F1E_7A11, options.pressure_noise);
    let mut sequence = ChainSequence::new(chain);
    let dt = 1e9 / options.rate;
    for (k, p) in plan.iter().enumerate() {
        let t = (k as f64 * dt).round() as u64;
        let rows: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
        let step = sequence
            .step(&rows)
            .map_err(|e| ReplayError::Setup(format!("sample {k}: {e}")))?;
        let lengths = step
            .lengths
            .iter()
            .map(|l| Some(l + noise.draw()))
            .collect();
        let sample = Sample {
            states: step.equilibrium.states(),
            pressures: p.iter().flatten().map(|v| v + pnoise.draw()).collect(),
            lengths,
            reference: &markers,
            positions: tip_points(&step.tip, &markers)
                .into_iter()
                .map(|x| {
                    Some([
                        x[0] + mnoise.draw(),
                        x[1] + mnoise.draw(),
                        x[2] + mnoise.draw(),
                    ])
                })
                .collect(),
        };
        channels.write(&mut w, t, sample)?;
    }
    w.finish()?;
    Ok(SimulateSummary {
        samples: plan.len(),
        unreachable: 0,
        max_tip_deviation: 0.0,
    })
}
