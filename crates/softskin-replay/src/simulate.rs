//! Logs made from the model, with a known truth (`softskin simulate`).
//!
//! Each sample is a mechanics equilibrium of the truth model under the
//! protocol's pressures, with the sensors' strain memory committed sample by
//! sample (as a real skin would remember). A sample writes, all at the same
//! log time: `/truth/state`, `/skin/pressures` (exact), `/skin/sensors`
//! (the sensor lengths plus Gaussian noise) and `/mocap/markers` (the
//! tracked points plus Gaussian noise on each coordinate).
//!
//! Protocols:
//! - `sweep` (the paper's): each actuator alone, `0 -> P_max` in `steps`
//!   equal steps, eight markers evenly around the top cap's rim;
//! - `spiral` and `square` (the paper's webcam traces): a planar trajectory
//!   of the top-cap centre (one marker), turned into target curvatures by a
//!   2-D Newton on the centre's `(x, y)` ([`softskin_core::kinematics::top_cap_pose`] at
//!   the last command's stretch and twist), then into pressures by the
//!   feedforward [`Controller`]. The spiral grows from the centre to 70 % of
//!   the reach (the smallest single-actuator tip displacement at `P_max`) in
//!   three turns; the square has a half side of 50 % of the reach and is
//!   entered from the centre.
//!
//! The log's model attachment is the *estimating* model, the model as
//! given. [`SimulateSettings::set`] changes the *truth* only (`--set
//! key=value`, [`ModelFile::with_set`]): an effect the estimating model
//! lacks, e.g. `features.gravity=true` or `body.torsional_stiffness=2e-3`.
//! The `softskin.truth` metadata record holds the truth model whole
//! (`truth_toml`) and the assignments (`effects`); without any, the truth is
//! the attached model and the record says so.

use crate::error::ReplayError;
use crate::sample_log::{Sample, SampleChannels};
use crate::schema::*;
use crate::writer::{Compression, LogWriter, WriterSettings};
use softskin_core::control::{ControlSettings, Controller, Target};
use softskin_core::kinematics::{rim_marker, top_cap_pose, top_points, PAPER_MARKERS};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::random::SplitMix64;
use softskin_core::{Segment, State, MAX_PATHS};
use softskin_files::{check_output, Overwrite};
use softskin_model::ModelFile;
use std::collections::BTreeMap;
use std::path::Path;

/// A simulation protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Protocol {
    /// Each actuator alone, `0 -> P_max` in steps; eight rim markers.
    Sweep,
    /// The top-cap centre spirals out from the middle.
    Spiral,
    /// The top-cap centre traces a square.
    Square,
}

impl std::str::FromStr for Protocol {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "sweep" => Ok(Protocol::Sweep),
            "spiral" => Ok(Protocol::Spiral),
            "square" => Ok(Protocol::Square),
            _ => Err(format!("unknown protocol {s:?} (sweep, spiral, square)")),
        }
    }
}

impl Protocol {
    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Sweep => "sweep",
            Protocol::Spiral => "spiral",
            Protocol::Square => "square",
        }
    }
}

/// Options of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateSettings {
    /// The protocol.
    pub protocol: Protocol,
    /// Standard deviation of the sensor-length and marker noise (m).
    pub noise: f64,
    /// Sensor-length noise (m), in place of `noise` when given.
    pub sensor_noise: Option<f64>,
    /// Marker noise per coordinate (m), in place of `noise` when given.
    pub marker_noise: Option<f64>,
    /// Standard deviation of the logged pressures' noise (Pa): the
    /// truth is the equilibrium of the commanded pressures, the log
    /// records them plus this noise (a pressure transducer's), so that
    /// an estimator that assumes noisy pressures meets them. 0 logs the
    /// commanded pressures exactly.
    pub pressure_noise: f64,
    /// Assignments `key=value` applied to the truth model only.
    pub set: Vec<String>,
    /// Seed of the noise.
    pub seed: u64,
    /// Sample rate (Hz).
    pub rate: f64,
    /// Sweep: pressure steps per actuator (the sweep has `steps + 1` samples each).
    pub steps: usize,
    /// Spiral / square: samples.
    pub samples: usize,
    /// Output chunk compression and size.
    pub writer: WriterSettings,
    /// How the input messages are encoded (JSON, the default, or protobuf).
    pub encoding: InputEncoding,
    /// Whether an existing output is replaced (the CLI's `--force`); the
    /// model file, a device or a folder is never replaced.
    pub overwrite: Overwrite,
}

/// Most samples a spiral or square simulation makes (`samples`): a million
/// samples is about 1 GB of log before compression and a few minutes of
/// solves; the plan itself holds 16 bytes a sample.
pub const MAX_SAMPLES: usize = 1_000_000;

/// Most pressure steps per actuator of a sweep (`steps`): with up to 8
/// actuators, 800 000 samples (the bound of [`MAX_SAMPLES`]).
pub const MAX_STEPS: usize = 100_000;

impl Default for SimulateSettings {
    fn default() -> Self {
        Self {
            protocol: Protocol::Sweep,
            noise: 0.0,
            sensor_noise: None,
            marker_noise: None,
            pressure_noise: 0.0,
            set: Vec::new(),
            seed: 1,
            rate: 30.0,
            steps: 10,
            samples: 300,
            writer: WriterSettings {
                compression: Compression::Zstd,
                chunk_size: 64 * 1024,
            },
            encoding: InputEncoding::Json,
            overwrite: Overwrite::Refuse,
        }
    }
}

/// What a simulation wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateSummary {
    /// Samples written.
    pub samples: usize,
    /// Spiral / square: samples whose target the controller could not reach.
    pub unreachable: usize,
    /// Spiral / square: largest distance (m) between the planned and the
    /// simulated top-cap centre.
    pub max_tip_deviation: f64,
}

/// The planned pressures or tip positions of a protocol.
pub(crate) enum Plan {
    Pressures(Vec<Vec<f64>>),
    Tip(Vec<[f64; 2]>),
}

fn setup(e: impl std::fmt::Display) -> ReplayError {
    ReplayError::Setup(e.to_string())
}

/// The smallest top-cap centre displacement (m) over the actuators, each alone at `P_max`.
fn reach(seg: &Segment) -> Result<f64, ReplayError> {
    let na = seg.n_actuators();
    let mem = seg.initial_memory();
    let mut r = f64::INFINITY;
    for i in 0..na {
        let mut p = vec![0.0; na];
        p[i] = seg.max_pressure();
        let eq = solve(
            seg,
            &p,
            &mem,
            Start::STRAIGHT,
            &EquilibriumSettings::default(),
        )
        .map_err(setup)?;
        let t = top_cap_pose(seg, &eq.state).translation.vector;
        r = r.min(t.x.hypot(t.y));
    }
    if !(r.is_finite() && r > 0.0) {
        return Err(ReplayError::Setup(
            "the model's actuators do not move the top cap".into(),
        ));
    }
    Ok(r)
}

/// The protocol's plan: a sweep's pressures (`steps` per actuator), or a
/// spiral's or square's `samples` top-cap centre positions.
pub(crate) fn plan(
    seg: &Segment,
    protocol: Protocol,
    steps: usize,
    samples: usize,
) -> Result<Plan, ReplayError> {
    let na = seg.n_actuators();
    let pmax = seg.max_pressure();
    match protocol {
        Protocol::Sweep => {
            let mut v = Vec::new();
            for i in 0..na {
                for k in 0..=steps {
                    let mut p = vec![0.0; na];
                    p[i] = pmax * k as f64 / steps as f64;
                    v.push(p);
                }
            }
            Ok(Plan::Pressures(v))
        }
        Protocol::Spiral => {
            let r_max = 0.7 * reach(seg)?;
            let n = samples;
            let turns = 3.0;
            Ok(Plan::Tip(
                (0..n)
                    .map(|i| {
                        let s = i as f64 / (n - 1) as f64;
                        let a = 2.0 * std::f64::consts::PI * turns * s;
                        [r_max * s * a.cos(), r_max * s * a.sin()]
                    })
                    .collect(),
            ))
        }
        Protocol::Square => {
            let a = 0.5 * reach(seg)?;
            // centre -> (a, 0), then the perimeter counter-clockwise back to (a, 0)
            let corners = [
                [0.0, 0.0],
                [a, 0.0],
                [a, a],
                [-a, a],
                [-a, -a],
                [a, -a],
                [a, 0.0],
            ];
            let seg_len: Vec<f64> = corners
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .collect();
            let total: f64 = seg_len.iter().sum();
            let n = samples;
            let mut v = Vec::with_capacity(n);
            for i in 0..n {
                let mut d = total * i as f64 / (n - 1) as f64;
                let mut k = 0;
                while k + 1 < seg_len.len() && d > seg_len[k] {
                    d -= seg_len[k];
                    k += 1;
                }
                let f = if seg_len[k] > 0.0 {
                    (d / seg_len[k]).min(1.0)
                } else {
                    0.0
                };
                let (p, q) = (corners[k], corners[k + 1]);
                v.push([p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]);
            }
            Ok(Plan::Tip(v))
        }
    }
}

/// Curvatures `(kx, ky)` whose top-cap centre lies at `xy` (m), at the
/// stretch and twist of `q`: Newton with a finite-difference Jacobian.
pub fn curvature_for_tip(seg: &Segment, q: &State, xy: [f64; 2]) -> [f64; 2] {
    let tip = |k: [f64; 2]| {
        let t = top_cap_pose(seg, &State::new(k[0], k[1], q.lambda, q.alpha_max))
            .translation
            .vector;
        [t.x, t.y]
    };
    let mut k = [q.kx, q.ky];
    let h = 1e-6;
    for _ in 0..20 {
        let f = tip(k);
        let r = [f[0] - xy[0], f[1] - xy[1]];
        if r[0].hypot(r[1]) < 1e-12 {
            break;
        }
        let fx = tip([k[0] + h, k[1]]);
        let fy = tip([k[0], k[1] + h]);
        let j = [
            [(fx[0] - f[0]) / h, (fy[0] - f[0]) / h],
            [(fx[1] - f[1]) / h, (fy[1] - f[1]) / h],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det.abs() < 1e-18 || !det.is_finite() {
            break;
        }
        let dk0 = (j[1][1] * r[0] - j[0][1] * r[1]) / det;
        let dk1 = (-j[1][0] * r[0] + j[0][0] * r[1]) / det;
        k = [k[0] - dk0, k[1] - dk1];
    }
    k
}

/// The truth: `model` with each `key=value` of `set` applied; an
/// assignment that changes nothing is an error (a log or a loop would
/// claim a hidden effect that is not there).
pub(crate) fn truth_model(
    model: &ModelFile,
    model_name: &str,
    set: &[String],
) -> Result<ModelFile, ReplayError> {
    with_each_set(model, model_name, set, ModelFile::with_set, |a, b| a == b)
}

/// `start` with each assignment of `set` applied by `apply`; one that
/// changes nothing (`same`) is an error naming it (the one rule of a
/// segment's truth and a chain's, [`crate::chain_simulate`]).
pub(crate) fn with_each_set<T: Clone>(
    start: &T,
    model_name: &str,
    set: &[String],
    apply: impl Fn(&T, &str) -> Result<T, softskin_model::ModelError>,
    same: impl Fn(&T, &T) -> bool,
) -> Result<T, ReplayError> {
    let mut truth = start.clone();
    for a in set {
        let next = apply(&truth, a).map_err(|error| ReplayError::Model {
            source_name: format!("{model_name} with --set {a}"),
            error,
        })?;
        if same(&next, &truth) {
            return Err(ReplayError::Options(format!(
                "--set {a}: changes nothing, {model_name} already has that value \
                 (the truth would equal the model)"
            )));
        }
        truth = next;
    }
    Ok(truth)
}

/// Checks that the output `out` of a run from the model `model_name` may
/// be written ([`check_output`]): the model's file, when the name is one,
/// is never replaced.
pub(crate) fn check_output_beside(
    out: &Path,
    model_name: &str,
    overwrite: Overwrite,
) -> Result<(), ReplayError> {
    let model_path = Path::new(model_name);
    let inputs: Vec<&Path> = if model_path.is_file() {
        vec![model_path]
    } else {
        Vec::new()
    };
    check_output(out, &inputs, overwrite)?;
    Ok(())
}

/// The settings' sizes, noise levels and rate checked (each error names
/// its flag); the sensors' and the markers' noise (m).
pub(crate) fn checked(options: &SimulateSettings) -> Result<(f64, f64), ReplayError> {
    match options.protocol {
        Protocol::Sweep if !(1..=MAX_STEPS).contains(&options.steps) => {
            return Err(ReplayError::Options(format!(
                "--steps must be 1 .. {MAX_STEPS} pressure steps per actuator, got {}",
                options.steps
            )));
        }
        Protocol::Spiral | Protocol::Square if !(2..=MAX_SAMPLES).contains(&options.samples) => {
            return Err(ReplayError::Options(format!(
                "--samples must be 2 .. {MAX_SAMPLES} (a trace has a start and an end), got {}",
                options.samples
            )));
        }
        _ => {}
    }
    let sensor_sd = options.sensor_noise.unwrap_or(options.noise);
    let marker_sd = options.marker_noise.unwrap_or(options.noise);
    for (flag, v) in [
        ("--noise", options.noise),
        ("--sensor-noise", sensor_sd),
        ("--marker-noise", marker_sd),
    ] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(ReplayError::Options(format!(
                "{flag} must be finite and >= 0, got {} mm",
                v * 1e3
            )));
        }
    }
    if !(options.pressure_noise >= 0.0 && options.pressure_noise.is_finite()) {
        return Err(ReplayError::Options(format!(
            "--pressure-noise must be finite and >= 0, got {} Pa",
            options.pressure_noise
        )));
    }
    if !(options.rate > 0.0 && options.rate.is_finite()) {
        return Err(ReplayError::Options(format!(
            "--rate must be > 0 Hz, got {}",
            options.rate
        )));
    }
    Ok((sensor_sd, marker_sd))
}

/// Simulates `model` under `options` into the MCAP file `out` (written
/// through a temporary file and renamed at the end).
pub fn simulate(
    model: &ModelFile,
    model_name: &str,
    options: &SimulateSettings,
    out: &Path,
) -> Result<SimulateSummary, ReplayError> {
    let (sensor_sd, marker_sd) = checked(options)?;
    check_output_beside(out, model_name, options.overwrite)?;
    let truth = truth_model(model, model_name, &options.set)?;
    let truth_seg = truth.to_segment().map_err(|error| ReplayError::Model {
        source_name: format!("{model_name} (truth)"),
        error,
    })?;
    let truth_toml = truth.to_toml_string().map_err(|error| ReplayError::Model {
        source_name: model_name.into(),
        error,
    })?;
    let seg = model.to_segment().map_err(|error| ReplayError::Model {
        source_name: model_name.into(),
        error,
    })?;
    let toml = model.to_toml_string().map_err(|error| ReplayError::Model {
        source_name: model_name.into(),
        error,
    })?;
    let plan = plan(&seg, options.protocol, options.steps, options.samples)?;
    let mut w = LogWriter::create(out, options.writer)?;
    let channels = start_log(
        &mut w,
        model_name,
        (toml, truth_toml),
        options,
        (sensor_sd, marker_sd),
        false,
    )?;

    let markers: Vec<[f64; 2]> = match plan {
        Plan::Pressures(_) => (0..PAPER_MARKERS)
            .map(|i| rim_marker(&seg, i, PAPER_MARKERS))
            .collect(),
        Plan::Tip(_) => vec![[0.0, 0.0]],
    };
    let mut controller = match plan {
        Plan::Tip(_) => Some(Controller::new(seg, ControlSettings::default()).map_err(setup)?),
        Plan::Pressures(_) => None,
    };
    let n = match &plan {
        Plan::Pressures(v) => v.len(),
        Plan::Tip(v) => v.len(),
    };
    let mut noise = Novelty::new(options.seed, sensor_sd);
    let mut mnoise = Novelty::new(options.seed ^ 0x5EED_0F4A_2C3D, marker_sd);
    let mut pnoise = Novelty::new(options.seed ^ 0x9E55_0F1E_7A11, options.pressure_noise);
    let mut memory = truth_seg.initial_memory();
    let mut warm: Option<State> = None;
    let mut last_cmd = State::STRAIGHT;
    let mut summary = SimulateSummary {
        samples: 0,
        unreachable: 0,
        max_tip_deviation: 0.0,
    };
    let dt = 1e9 / options.rate;
    let mut pts = vec![nalgebra::Point3::origin(); markers.len()];
    let mut lengths = [0.0; MAX_PATHS];
    for i in 0..n {
        let t = (i as f64 * dt).round() as u64;
        let (pressures, planned_tip) = match (&plan, controller.as_mut()) {
            (Plan::Pressures(v), _) => (v[i].clone(), None),
            (Plan::Tip(v), Some(c)) => {
                c.set_memory(memory);
                let mut k = curvature_for_tip(&seg, &last_cmd, v[i]);
                let mut cmd = c.solve(&Target::curvature(k[0], k[1])).map_err(setup)?;
                // one correction at the stretch and twist the command gave
                let k2 = curvature_for_tip(&seg, &cmd.state, v[i]);
                if (k2[0] - k[0]).hypot(k2[1] - k[1]) > 1e-9 {
                    k = k2;
                    cmd = c.solve(&Target::curvature(k[0], k[1])).map_err(setup)?;
                }
                if !cmd.reachable {
                    summary.unreachable += 1;
                }
                last_cmd = cmd.state;
                (cmd.pressures().to_vec(), Some(v[i]))
            }
            (Plan::Tip(_), None) => {
                return Err(ReplayError::Setup("no controller".into()));
            }
        };
        let eq = solve(
            &truth_seg,
            &pressures,
            &memory,
            Start::from(warm.as_ref()),
            &EquilibriumSettings::default(),
        )
        .map_err(|e| ReplayError::Setup(format!("sample {i}: {e}")))?;
        warm = Some(eq.state);
        memory = eq.commit(&truth_seg, &memory);
        let ns = eq.sensor_lengths(&truth_seg, &mut lengths);
        top_points(&truth_seg, &eq.state, &markers, &mut pts);
        if let Some(xy) = planned_tip {
            let d = (pts[0].x - xy[0]).hypot(pts[0].y - xy[1]);
            summary.max_tip_deviation = summary.max_tip_deviation.max(d);
        }
        let sample = Sample {
            states: &[eq.state],
            pressures: pressures.iter().map(|p| p + pnoise.draw()).collect(),
            lengths: lengths[..ns]
                .iter()
                .map(|l| Some(l + noise.draw()))
                .collect(),
            reference: &markers,
            positions: pts
                .iter()
                .map(|p| {
                    Some([
                        p.x + mnoise.draw(),
                        p.y + mnoise.draw(),
                        p.z + mnoise.draw(),
                    ])
                })
                .collect(),
        };
        channels.write(&mut w, t, sample)?;
        summary.samples += 1;
    }
    w.finish()?;
    Ok(summary)
}

/// The head of a simulated log, a segment's or a chain's: the estimating
/// model attached (`model_toml`), the `softskin.truth` record (with the
/// truth's TOML and the sensors' and markers' noise, m), and the sample
/// channels opened (a chain's truth on `/truth/states`).
pub(crate) fn start_log(
    w: &mut LogWriter,
    model_name: &str,
    (model_toml, truth_toml): (String, String),
    options: &SimulateSettings,
    (sensor_noise, marker_noise): (f64, f64),
    chain: bool,
) -> Result<SampleChannels, ReplayError> {
    w.attach(ATTACHMENT_MODEL, MEDIA_TYPE_TOML, 0, model_toml.as_bytes())?;
    let meta = truth_metadata(&TruthRecord {
        generator: format!("softskin-replay {}", env!("CARGO_PKG_VERSION")),
        model_name,
        model_toml,
        truth_toml,
        protocol: options.protocol,
        noise: Some(options.noise),
        sensor_noise,
        marker_noise,
        pressure_noise: options.pressure_noise,
        seed: options.seed,
        rate: options.rate,
        set: &options.set,
    });
    w.metadata(METADATA_TRUTH, meta)?;
    SampleChannels::open(w, options.encoding, chain)
}

/// Scaled noise; exactly zero (no draw) when the scale is zero, so that a
/// noise-free log is exact.
pub(crate) struct Novelty {
    noise: SplitMix64,
    sd: f64,
}

impl Novelty {
    pub(crate) fn new(seed: u64, sd: f64) -> Self {
        Self {
            noise: SplitMix64::new(seed),
            sd,
        }
    }
    pub(crate) fn draw(&mut self) -> f64 {
        if self.sd == 0.0 {
            0.0
        } else {
            self.sd * self.noise.normal()
        }
    }
}

/// What a log made from a model records of its making (the
/// `softskin.truth` metadata, read back by `Log::recorded_noise`, diagnose
/// and the docs' readers): written by [`simulate`] and by the closed-loop
/// run of `softskin loop`.
pub(crate) struct TruthRecord<'a> {
    /// The program and version (and which run).
    pub generator: String,
    /// The estimating model's name.
    pub model_name: &'a str,
    /// The estimating model, as TOML.
    pub model_toml: String,
    /// The truth (the model with the `set` changes), as TOML.
    pub truth_toml: String,
    /// The protocol.
    pub protocol: Protocol,
    /// One noise level for both (m), where one was given.
    pub noise: Option<f64>,
    /// The sensors' noise (m, standard deviation).
    pub sensor_noise: f64,
    /// The markers' noise (m, standard deviation).
    pub marker_noise: f64,
    /// The logged pressures' noise (Pa, standard deviation).
    pub pressure_noise: f64,
    /// The noise generator's seed.
    pub seed: u64,
    /// The sample rate (Hz).
    pub rate: f64,
    /// The `key=value` changes that make the truth.
    pub set: &'a [String],
}

/// The `softskin.truth` metadata of `r`.
pub(crate) fn truth_metadata(r: &TruthRecord<'_>) -> BTreeMap<String, String> {
    let mut meta = BTreeMap::new();
    meta.insert("generator".into(), r.generator.clone());
    meta.insert("model_name".into(), r.model_name.into());
    meta.insert("model_toml".into(), r.model_toml.clone());
    meta.insert("protocol".into(), r.protocol.name().into());
    if let Some(n) = r.noise {
        meta.insert("noise_m".into(), format!("{n:e}"));
    }
    meta.insert("sensor_noise_m".into(), format!("{:e}", r.sensor_noise));
    meta.insert("marker_noise_m".into(), format!("{:e}", r.marker_noise));
    meta.insert(
        "pressure_noise_pa".into(),
        format!("{:e}", r.pressure_noise),
    );
    meta.insert("truth_toml".into(), r.truth_toml.clone());
    meta.insert("seed".into(), r.seed.to_string());
    meta.insert("rate_hz".into(), r.rate.to_string());
    meta.insert(
        "effects".into(),
        if r.set.is_empty() {
            "none: the attached estimating model is the truth model".into()
        } else {
            r.set.join("; ")
        },
    );
    meta
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newton_puts_the_tip_where_asked() {
        let seg = softskin_model::load("parallel-dragonskin10")
            .unwrap()
            .to_segment()
            .unwrap();
        let q = State::new(0.0, 0.0, 0.98, 0.0);
        let k = curvature_for_tip(&seg, &q, [0.01, -0.005]);
        let t = top_cap_pose(&seg, &State::new(k[0], k[1], 0.98, 0.0))
            .translation
            .vector;
        assert!((t.x - 0.01).abs() < 1e-10 && (t.y + 0.005).abs() < 1e-10);
    }
}
