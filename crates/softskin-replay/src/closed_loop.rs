//! A control loop to run the feedback in (issue 16, `softskin loop`): a
//! plant that is the model with hidden effects (`--set`), its sensors read
//! with noise, the estimator and the controller on the unchanged model.
//! The same protocol is run twice, feedforward (seed 000 section 3.2.2:
//! the controller alone) and closed loop ([`softskin_core::feedback`]), and
//! each run's tracking error is scored by eq. 20 between the plant's
//! top-cap centre and the target's.
//!
//! One tick at `rate` Hz: the sensors read the plant as the last pressures
//! left it; the estimator takes them with the pressures applied; the
//! controller (feedforward, or feedback through the estimate) gives the
//! next pressures; the plant settles under them (quasi-static, the model's
//! equilibrium) and is scored against the tick's target.

use crate::error::ReplayError;
use crate::sample_log::{Sample, SampleChannels};
use crate::schema::*;
use crate::simulate::{
    curvature_for_tip, plan, truth_metadata, truth_model, Plan, Protocol, TruthRecord, MAX_SAMPLES,
};
use crate::writer::{LogWriter, WriterSettings};
use nalgebra::Point3;
use softskin_core::control::{ControlSettings, Controller, Target};
use softskin_core::estimate::{Estimator, EstimatorSettings, Measurement};
use softskin_core::feedback::{Feedback, FeedbackSettings};
use softskin_core::kinematics::{top_cap_pose, TrackingError};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::random::SplitMix64;
use softskin_core::{Segment, State, MAX_PATHS};
use softskin_files::Overwrite;
use softskin_model::ModelFile;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of a loop run.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSettings {
    /// The protocol: sweep (each actuator's pressure ramped alone; the
    /// targets are the model's equilibria), spiral or square (top-cap
    /// centre traces of seed 000 Figs. 10-11).
    pub protocol: Protocol,
    /// Assignments `key=value` applied to the plant only (the effects the
    /// controller's and estimator's model lacks).
    pub set: Vec<String>,
    /// Standard deviation of a sensor reading (m).
    pub sensor_noise: f64,
    /// Tick rate (Hz).
    pub rate: f64,
    /// Length of the run (s); `rate * duration` ticks, 2 to
    /// [`MAX_SAMPLES`].
    pub duration: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// The feedback's settings.
    pub feedback: FeedbackSettings,
    /// The estimator's settings (its `sensor_noise` is replaced by the
    /// loop's).
    pub estimator: EstimatorSettings,
    /// Where to write the closed-loop run as an MCAP log, if anywhere.
    pub output: Option<PathBuf>,
    /// Whether an existing output is replaced.
    pub overwrite: Overwrite,
    /// Output chunk compression and size.
    pub writer: WriterSettings,
}

impl Default for LoopSettings {
    fn default() -> Self {
        Self {
            protocol: Protocol::Spiral,
            set: Vec::new(),
            sensor_noise: 0.1e-3,
            rate: 1000.0,
            duration: 10.0,
            seed: 1,
            feedback: FeedbackSettings::default(),
            estimator: EstimatorSettings::default(),
            output: None,
            overwrite: Overwrite::Refuse,
            writer: WriterSettings::default(),
        }
    }
}

/// One run of the protocol (feedforward or closed loop), tick by tick and
/// scored. Arrays hold one row per tick.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopRun {
    /// Eq. 20 between the plant's top-cap centre and the target's over
    /// every tick (-; `l_max` is the target's travel, the same for both
    /// runs).
    pub tracking_error: f64,
    /// The largest distance between the plant's top-cap centre and the
    /// target's on any tick (m).
    pub worst_error: f64,
    /// Time of estimate + control per tick (us): median.
    pub tick_us_median: f64,
    /// Time of estimate + control per tick (us): largest.
    pub tick_us_max: f64,
    /// Total variation of the pressure command, summed over actuators
    /// (Pa): how much the command moved over the run.
    pub command_variation: f64,
    /// Ticks the estimator could not answer.
    pub estimator_failures: usize,
    /// Ticks the controller could not answer (the pressures were held).
    pub control_failures: usize,
    /// Ticks whose (shifted) target the model cannot reach.
    pub unreachable: usize,
    /// The plant's state per tick `(kx, ky, lambda, alpha)`.
    pub plant: Vec<[f64; 4]>,
    /// The estimate per tick (NaN where the estimator failed).
    pub estimate: Vec<[f64; 4]>,
    /// The pressures applied per tick (Pa), one per actuator.
    pub pressures: Vec<Vec<f64>>,
    /// The plant's top-cap centre per tick (m, mount frame).
    pub tip: Vec<[f64; 3]>,
}

/// Both runs of a loop, and what they were scored against.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSummary {
    /// The protocol's name.
    pub protocol: &'static str,
    /// Ticks per run.
    pub ticks: usize,
    /// Tick rate (Hz).
    pub rate: f64,
    /// The effects hidden from the model (`--set`), in order.
    pub effects: Vec<String>,
    /// Sensor noise (m).
    pub sensor_noise: f64,
    /// The target's travel (m): the `l_max` of both runs' eq. 20.
    pub l_max: f64,
    /// Time per tick (s).
    pub dt: f64,
    /// The target state per tick.
    pub target: Vec<[f64; 4]>,
    /// The target's weights (per state component).
    pub target_weights: [f64; 4],
    /// The target's top-cap centre per tick (m, mount frame).
    pub target_tip: Vec<[f64; 3]>,
    /// The controller alone.
    pub feedforward: LoopRun,
    /// The feedback through the estimator.
    pub closed_loop: LoopRun,
    /// Where the closed-loop run was written, if it was.
    pub output: Option<PathBuf>,
}

impl LoopSummary {
    /// The closed loop's eq. 20 over the feedforward's.
    pub fn ratio(&self) -> f64 {
        self.closed_loop.tracking_error / self.feedforward.tracking_error
    }
}

fn setup(e: impl std::fmt::Display) -> ReplayError {
    ReplayError::Setup(e.to_string())
}

/// The ticks of a run: `rate * duration`, checked before anything is
/// allocated.
fn ticks(o: &LoopSettings) -> Result<usize, ReplayError> {
    if !(o.rate.is_finite() && o.rate > 0.0) {
        return Err(ReplayError::Options(format!(
            "--rate must be finite and > 0 Hz, got {}",
            o.rate
        )));
    }
    if !(o.duration.is_finite() && o.duration > 0.0) {
        return Err(ReplayError::Options(format!(
            "--duration must be finite and > 0 s, got {}",
            o.duration
        )));
    }
    if !(o.sensor_noise.is_finite() && o.sensor_noise >= 0.0) {
        return Err(ReplayError::Options(format!(
            "--sensor-noise must be finite and >= 0, got {} mm",
            o.sensor_noise * 1e3
        )));
    }
    let n = (o.rate * o.duration).round();
    if !(2.0..=MAX_SAMPLES as f64).contains(&n) {
        return Err(ReplayError::Options(format!(
            "--rate x --duration must give 2 .. {MAX_SAMPLES} ticks, got {n}"
        )));
    }
    Ok(n as usize)
}

/// The protocol's targets on the model and the target's top-cap centre
/// per tick: a sweep's equilibria; a trace's points (the model's state
/// under the command for the curvature whose top-cap centre lies on the
/// trace, as `softskin simulate` plans them), each weighted as
/// [`tip_target`] says.
fn targets(
    seg: &Segment,
    protocol: Protocol,
    n: usize,
) -> Result<Vec<(Target, [f64; 3])>, ReplayError> {
    let na = seg.n_actuators().max(1);
    let mem = seg.initial_memory();
    let mechanics = EquilibriumSettings::default();
    let centre = |q: &State| {
        let t = top_cap_pose(seg, q).translation.vector;
        [t.x, t.y, t.z]
    };
    match plan(seg, protocol, (n / na).max(2) - 1, n)? {
        Plan::Pressures(v) => {
            let mut out = Vec::with_capacity(v.len());
            let mut warm = None;
            for p in &v {
                let eq =
                    solve(seg, p, &mem, Start::from(warm.as_ref()), &mechanics).map_err(setup)?;
                warm = Some(eq.state);
                out.push((tip_target(seg, eq.state), centre(&eq.state)));
            }
            Ok(out)
        }
        Plan::Tip(v) => {
            // (continuing through targets out of reach, as the runs do)
            let settings = ControlSettings {
                continuation: softskin_core::feedback::CONTINUATION,
                ..ControlSettings::default()
            };
            let mut c = Controller::new(*seg, settings).map_err(setup)?;
            let mut last = State::STRAIGHT;
            let mut out = Vec::with_capacity(v.len());
            for xy in v {
                // (the curvature at the last tick's stretch and twist; the
                // target is the model's state under the command for it: on
                // the trace where the model reaches it, else the nearest
                // the model gets, so that every target is reachable by the
                // model and the runs are scored on what control can do)
                let k = curvature_for_tip(seg, &last, xy);
                let cmd = c.solve(&Target::curvature(k[0], k[1])).map_err(setup)?;
                last = cmd.state;
                out.push((tip_target(seg, cmd.state), centre(&cmd.state)));
            }
            Ok(out)
        }
    }
}

/// The target of a state: its curvature and stretch, weighted by how far
/// each moves the top-cap centre
/// (a curvature `kappa` by about `kappa L^2 / 2`, the stretch by
/// `(lambda - 1) L`: weights 1, 1 and `2 / L`); the twist, which turns the
/// cap about its centre, is free.
fn tip_target(seg: &Segment, q: State) -> Target {
    let l = seg.body().length;
    Target {
        state: q,
        weights: [1.0, 1.0, 2.0 / l, 0.0],
    }
}

/// How a run chooses its pressures.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Feedforward,
    ClosedLoop,
}

/// The controller of a run.
enum Driver {
    Feedforward(Box<Controller>),
    ClosedLoop(Box<Feedback>),
}

/// What a run records for the log.
struct Record {
    time_ns: u64,
    plant: State,
    pressures: Vec<f64>,
    lengths: Vec<f64>,
    tip: [f64; 3],
}

#[allow(clippy::too_many_arguments)]
fn run(
    mode: Mode,
    model: &Segment,
    plant_seg: &Segment,
    targets: &[(Target, [f64; 3])],
    l_max: f64,
    o: &LoopSettings,
    estimator: EstimatorSettings,
    mut records: Option<&mut Vec<Record>>,
) -> Result<LoopRun, ReplayError> {
    let n = targets.len();
    let na = model.n_actuators();
    let ns = plant_seg.n_sensors();
    let dt = 1.0 / o.rate;
    let mechanics = EquilibriumSettings::default();
    let mut est = Estimator::new(*model, estimator).map_err(setup)?;
    let mut driver = match mode {
        Mode::Feedforward => Driver::Feedforward(Box::new(
            Controller::new(*model, o.feedback.control).map_err(setup)?,
        )),
        Mode::ClosedLoop => {
            Driver::ClosedLoop(Box::new(Feedback::new(*model, o.feedback).map_err(setup)?))
        }
    };
    let mut noise = SplitMix64::new(o.seed);
    let mut memory = plant_seg.initial_memory();
    let mut applied = vec![0.0; na];
    // the plant at rest under zero pressure before the first tick
    let mut last =
        solve(plant_seg, &applied, &memory, Start::STRAIGHT, &mechanics).map_err(setup)?;
    let mut lengths = [0.0; MAX_PATHS];
    last.sensor_lengths(plant_seg, &mut lengths);
    let mut out = LoopRun {
        tracking_error: f64::NAN,
        worst_error: 0.0,
        tick_us_median: f64::NAN,
        tick_us_max: f64::NAN,
        command_variation: 0.0,
        estimator_failures: 0,
        control_failures: 0,
        unreachable: 0,
        plant: Vec::with_capacity(n),
        estimate: Vec::with_capacity(n),
        pressures: Vec::with_capacity(n),
        tip: Vec::with_capacity(n),
    };
    let mut times = Vec::with_capacity(n);
    let mut score = TrackingError::default();
    let mut readings = vec![0.0; ns];
    let mut read = |lengths: &[f64; MAX_PATHS], readings: &mut [f64]| {
        for (r, l) in readings.iter_mut().zip(lengths.iter()) {
            *r = l + o.sensor_noise * noise.normal();
        }
    };
    read(&lengths, &mut readings);
    for (k, (target, target_tip)) in targets.iter().enumerate() {
        let start = Instant::now();
        let estimate = est
            .estimate(&Measurement {
                lengths: &readings,
                valid: None,
                pressures: Some(&applied),
            })
            .ok();
        let command = match &mut driver {
            Driver::Feedforward(ff) => {
                if let Some(e) = &estimate {
                    ff.set_memory(e.memory);
                }
                ff.solve(target).map(|c| (c.pressures, c.reachable))
            }
            Driver::ClosedLoop(fb) => {
                if let Some(e) = &estimate {
                    fb.set_memory(e.memory);
                }
                fb.tick(target, estimate.as_ref(), dt, Some(&applied))
                    .map(|a| (a.pressures, a.command.reachable))
            }
        };
        times.push(start.elapsed().as_secs_f64() * 1e6);
        if estimate.is_none() {
            out.estimator_failures += 1;
        }
        match command {
            Ok((p, reachable)) => {
                out.command_variation += applied
                    .iter()
                    .zip(p.iter())
                    .map(|(a, b)| (b - a).abs())
                    .sum::<f64>();
                applied[..na].copy_from_slice(&p[..na]);
                if !reachable {
                    out.unreachable += 1;
                }
            }
            Err(_) => out.control_failures += 1,
        }
        // (started from the last equilibrium moved along its sensitivity)
        let start = last.extrapolate(&applied).unwrap_or(last.state);
        let eq = solve(plant_seg, &applied, &memory, Start::at(&start), &mechanics)
            .map_err(|e| ReplayError::Setup(format!("the plant at tick {k}: {e}")))?;
        memory = eq.commit(plant_seg, &memory);
        eq.sensor_lengths(plant_seg, &mut lengths);
        // what the sensors read of the plant now, for the next tick
        read(&lengths, &mut readings);
        let t = top_cap_pose(plant_seg, &eq.state).translation.vector;
        // eq. 20 of the tick: one point (the top-cap centre) against the
        // target's, so the sample's mean distance is that distance
        if let Some(d) = score.add(&[Point3::from(*target_tip)], &[Point3::from(t)]) {
            out.worst_error = out.worst_error.max(d);
        }
        out.plant.push(eq.state.to_vector().into());
        out.estimate.push(
            estimate
                .as_ref()
                .map_or([f64::NAN; 4], |e| e.state.to_vector().into()),
        );
        out.pressures.push(applied.clone());
        out.tip.push([t.x, t.y, t.z]);
        if let Some(r) = records.as_deref_mut() {
            r.push(Record {
                time_ns: (k as f64 * dt * 1e9).round() as u64,
                plant: eq.state,
                pressures: applied.clone(),
                lengths: readings.clone(),
                tip: [t.x, t.y, t.z],
            });
        }
        last = eq;
    }
    out.tracking_error = score.error(l_max).unwrap_or(f64::NAN);
    times.sort_by(f64::total_cmp);
    if let (Some(&max), false) = (times.last(), times.is_empty()) {
        out.tick_us_median = times[times.len() / 2];
        out.tick_us_max = max;
    }
    Ok(out)
}

/// Runs `model`'s loop under `options`: the targets of the protocol on the
/// model, then the feedforward run and the closed-loop run against the
/// plant (`model` with `options.set`), and, with `options.output`, the
/// closed-loop run written as an MCAP log (the input topics of
/// `softskin replay`, with the target on `/loop/target`).
pub fn run_loop(
    model: &ModelFile,
    model_name: &str,
    options: &LoopSettings,
) -> Result<LoopSummary, ReplayError> {
    let n = ticks(options)?;
    if let Some(out) = &options.output {
        crate::simulate::check_output_beside(out, model_name, options.overwrite)?;
    }
    options
        .feedback
        .validate()
        .map_err(|e| ReplayError::Options(e.to_string()))?;
    let mut estimator = options.estimator;
    estimator.sensor_noise = options.sensor_noise.max(1e-9);
    estimator
        .validate()
        .map_err(|e| ReplayError::Options(e.to_string()))?;
    let seg = model.to_segment().map_err(|error| ReplayError::Model {
        source_name: model_name.into(),
        error,
    })?;
    let truth = truth_model(model, model_name, &options.set)?;
    let plant = truth.to_segment().map_err(|error| ReplayError::Model {
        source_name: format!("{model_name} (plant)"),
        error,
    })?;
    let targets = targets(&seg, options.protocol, n)?;
    let first = targets.first().map_or([0.0; 3], |t| t.1);
    let l_max = targets
        .iter()
        .map(|(_, p)| {
            ((p[0] - first[0]).powi(2) + (p[1] - first[1]).powi(2) + (p[2] - first[2]).powi(2))
                .sqrt()
        })
        .fold(0.0, f64::max);
    if l_max.is_nan() || l_max <= 0.0 {
        return Err(ReplayError::Setup(
            "the protocol's targets do not move the top cap (l_max = 0)".into(),
        ));
    }
    // the two runs are independent: one on each of two cores
    let mut records = options
        .output
        .as_ref()
        .map(|_| Vec::with_capacity(targets.len()));
    let (feedforward, closed_loop) = std::thread::scope(|scope| {
        let ff = scope.spawn(|| {
            run(
                Mode::Feedforward,
                &seg,
                &plant,
                &targets,
                l_max,
                options,
                estimator,
                None,
            )
        });
        let cl = run(
            Mode::ClosedLoop,
            &seg,
            &plant,
            &targets,
            l_max,
            options,
            estimator,
            records.as_mut(),
        );
        let ff = ff
            .join()
            .unwrap_or_else(|_| Err(ReplayError::Setup("the feedforward run panicked".into())));
        (ff, cl)
    });
    let (feedforward, closed_loop) = (feedforward?, closed_loop?);
    if let (Some(out), Some(records)) = (&options.output, &records) {
        write_log(model, model_name, &truth, options, &targets, records, out)?;
    }
    Ok(LoopSummary {
        protocol: options.protocol.name(),
        ticks: targets.len(),
        rate: options.rate,
        effects: options.set.clone(),
        sensor_noise: options.sensor_noise,
        l_max,
        dt: 1.0 / options.rate,
        target: targets
            .iter()
            .map(|(t, _)| t.state.to_vector().into())
            .collect(),
        target_weights: targets.first().map_or([1.0; 4], |t| t.0.weights),
        target_tip: targets.iter().map(|(_, p)| *p).collect(),
        feedforward,
        closed_loop,
        output: options.output.clone(),
    })
}

/// The target's topic in a loop's log (a `softskin.State`).
pub const TOPIC_TARGET: &str = "/loop/target";

fn write_log(
    model: &ModelFile,
    model_name: &str,
    truth: &ModelFile,
    o: &LoopSettings,
    targets: &[(Target, [f64; 3])],
    records: &[Record],
    out: &Path,
) -> Result<(), ReplayError> {
    let toml = model.to_toml_string().map_err(|error| ReplayError::Model {
        source_name: model_name.into(),
        error,
    })?;
    let truth_toml = truth.to_toml_string().map_err(|error| ReplayError::Model {
        source_name: model_name.into(),
        error,
    })?;
    let mut w = LogWriter::create(out, o.writer)?;
    w.attach(ATTACHMENT_MODEL, MEDIA_TYPE_TOML, 0, toml.as_bytes())?;
    let meta = truth_metadata(&TruthRecord {
        generator: format!(
            "softskin-replay {} (loop, closed-loop run)",
            env!("CARGO_PKG_VERSION")
        ),
        model_name,
        model_toml: toml,
        truth_toml,
        protocol: o.protocol,
        noise: None,
        sensor_noise: o.sensor_noise,
        marker_noise: 0.0,
        pressure_noise: 0.0,
        seed: o.seed,
        rate: o.rate,
        set: &o.set,
    });
    w.metadata(METADATA_TRUTH, meta)?;
    let channels = SampleChannels::open(&mut w, crate::schema::InputEncoding::Json, false)?;
    let ch_target = w.channel(TOPIC_TARGET, SCHEMA_TRUTH)?;
    for (r, (target, _)) in records.iter().zip(targets) {
        let t = r.time_ns;
        let sample = Sample {
            states: &[r.plant],
            pressures: r.pressures.clone(),
            lengths: r.lengths.iter().map(|l| Some(*l)).collect(),
            reference: &[[0.0, 0.0]],
            positions: vec![Some(r.tip)],
        };
        channels.write(&mut w, t, sample)?;
        w.write_json(
            ch_target,
            t,
            &TruthMsg {
                timestamp: Time::from_ns(t),
                state: target.state.into(),
            },
        )?;
    }
    w.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use softskin_core::kinematics::tracking_error;

    /// Each run's eq. 20 (the core accumulator over the ticks, one point
    /// per tick) equals the one-sample formula over all ticks' points at
    /// once and the mean of the arrays' distances over `l_max`: with one
    /// point per sample, the per-sample mean is the distance, so the
    /// aggregation cannot change the figure.
    #[test]
    fn the_runs_score_is_the_mean_tick_distance_over_l_max() {
        let model = match softskin_model::load("parallel-dragonskin10") {
            Ok(m) => m,
            Err(e) => panic!("preset: {e}"),
        };
        let mut o = LoopSettings {
            duration: 0.2,
            ..LoopSettings::default()
        };
        let e = model.body.youngs_modulus.unwrap_or(1e5);
        o.set.push(format!("body.youngs_modulus={}", 1.2 * e));
        let s = match run_loop(&model, "parallel-dragonskin10", &o) {
            Ok(s) => s,
            Err(e) => panic!("loop: {e}"),
        };
        let goal: Vec<Point3<f64>> = s.target_tip.iter().map(|p| Point3::from(*p)).collect();
        for run in [&s.feedforward, &s.closed_loop] {
            assert_eq!(run.tip.len(), 200);
            let tip: Vec<Point3<f64>> = run.tip.iter().map(|p| Point3::from(*p)).collect();
            let pooled = tracking_error(&goal, &tip, s.l_max).unwrap_or(f64::NAN);
            let d: Vec<f64> = goal.iter().zip(&tip).map(|(a, b)| (a - b).norm()).collect();
            let mean = d.iter().sum::<f64>() / d.len() as f64 / s.l_max;
            let worst = d.iter().copied().fold(0.0, f64::max);
            assert!(run.tracking_error > 1e-4, "{}", run.tracking_error);
            assert!(
                (run.tracking_error - pooled).abs() <= 1e-15 * pooled,
                "{} vs {pooled}",
                run.tracking_error
            );
            assert!((run.tracking_error - mean).abs() <= 1e-14 * mean);
            assert_eq!(run.worst_error, worst);
        }
    }
}
