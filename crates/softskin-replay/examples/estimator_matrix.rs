//! The estimator's test matrix (issue 14), measured: on simulated logs where
//! the model is wrong, a sensor is faulty or the pressures are unknown, the
//! eq. 20 error of the estimate beside that of the open-loop mechanics
//! prediction it carries.
//!
//! Cells: presets parallel-dragonskin10 and twisting-dragonskin10, protocols
//! sweep (30 steps per actuator) and spiral (300 samples), sensor noise 0.1
//! and 0.03 mm (markers 0.2 mm), and the cases below. Each log is made by
//! [`simulate`] (the truth is the estimating model with `--set` applied),
//! damaged where the case says so, and replayed with the default settings.
//!
//! Run: `cargo run --release -p softskin-replay --example estimator_matrix
//! [-- OPTIONS]` (prints a Markdown table; about a minute on 2 cores).
//! Options replace the estimator's defaults, to tune them on the matrix:
//! `--model-error kx,ky,lambda,alpha` (1/m, -, rad), `--model-error-ticks`,
//! `--pressure-walk`, `--pressure-noise`, `--model-error-pressure` (Pa),
//! `--exact-model-switch`; and change the logs: `--log-pressure-noise PA`
//! (the logged pressures read with that noise), `--noisy-stuck` (the stuck
//! sensor's reading keeps fresh sensor noise instead of repeating one
//! value), `--only TEXT` (the cells whose label holds it).

use softskin_core::estimate::EstimatorSettings;
use softskin_replay::estimator_calibration::{calibrate_estimator, EstimatorCalibrationSettings};
use softskin_replay::reader::{Event, LogReader};
use softskin_replay::schema::TOPIC_SENSORS;
use softskin_replay::schema::{json_schema, SensorsMsg, MESSAGE_ENCODING, SCHEMA_ENCODING};
use softskin_replay::{
    replay, simulate, LogWriter, Overwrite, Protocol, ReplaySettings, ReplaySummary,
    SimulateSettings, WriterSettings,
};
use std::collections::HashMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

/// How a log departs from the estimating model.
#[derive(Clone, Copy, Debug)]
pub enum Case {
    Exact,
    Hidden(&'static str),
    Modulus(f64),
    StuckSensor,
    DeadSensor,
    SensorsOnly,
}

impl Case {
    pub fn name(self) -> String {
        match self {
            Case::Exact => "truth = model".into(),
            Case::Hidden(f) => format!("{f} hidden"),
            Case::Modulus(k) => format!("host modulus {:+.0} %", (k - 1.0) * 100.0),
            Case::StuckSensor => "sensor 1 stuck from 1/3 on".into(),
            Case::DeadSensor => "sensor 1 dead".into(),
            Case::SensorsOnly => "sensors only".into(),
        }
    }
}

const CASES: [Case; 9] = [
    Case::Exact,
    Case::Hidden("gravity"),
    Case::Hidden("sensor_forces"),
    Case::Hidden("interface"),
    Case::Modulus(1.2),
    Case::Modulus(0.8),
    Case::StuckSensor,
    Case::DeadSensor,
    Case::SensorsOnly,
];

/// Rewrites `src` into `dst` with each sensor message passed through `f`
/// (its index among the sensor messages, the message).
fn rewrite_sensors(src: &Path, dst: &Path, mut f: impl FnMut(usize, &mut SensorsMsg)) {
    let opts = WriterSettings::default();
    let mut w = LogWriter::create(dst, opts).expect("creates the damaged log");
    let mut chans = HashMap::new();
    let mut k = 0;
    let file = File::open(src).expect("opens the log");
    for e in LogReader::new(BufReader::new(file)) {
        match e.expect("a log we wrote ourselves") {
            Event::Message(m) => {
                let topic = m.channel.topic.clone();
                let schema = m.channel.schema_name().to_string();
                let mut data = m.data.clone();
                if topic == TOPIC_SENSORS {
                    let mut s: SensorsMsg = serde_json::from_slice(&data).expect("sensors");
                    f(k, &mut s);
                    k += 1;
                    data = serde_json::to_vec(&s).expect("encodes");
                }
                let ch = *chans
                    .entry((topic.clone(), schema.clone()))
                    .or_insert_with(|| {
                        let text = json_schema(&schema).unwrap_or_else(|| "{}".into());
                        w.raw_channel(
                            &topic,
                            Some((&schema, SCHEMA_ENCODING, text.as_bytes())),
                            MESSAGE_ENCODING,
                            &Default::default(),
                        )
                        .expect("channel")
                    });
                w.write_with_sequence(ch, m.sequence, m.log_time, m.publish_time, &data)
                    .expect("writes");
            }
            Event::Attachment {
                name,
                media_type,
                log_time,
                data,
            } => w
                .attach(&name, &media_type, log_time, &data)
                .expect("attaches"),
            _ => {}
        }
    }
    w.finish().expect("finishes");
}

/// One cell: (estimate, prediction) eq. 20 errors, the failed ticks and
/// the samples (also run by `tests/estimator_targets.rs`). With
/// `calibrated`, the estimator's settings come from `softskin calibrate`'s
/// library on a second log of the same case (another noise seed; for a
/// faulty-sensor case the healthy log, as a user calibrates on healthy
/// data), held-out split at half.
pub fn cell(
    tuning: &Tuning,
    dir: &Path,
    preset: &str,
    protocol: Protocol,
    sensor_mm: f64,
    case: Case,
    calibrated: bool,
) -> (Option<f64>, Option<f64>, u64, u64) {
    let mut model = softskin_model::load(preset).expect("preset");
    let mut set = Vec::new();
    match case {
        Case::Hidden(f) => {
            match f {
                "gravity" => model.features.gravity = false,
                "sensor_forces" => model.features.sensor_forces = false,
                "interface" => model.features.interface = false,
                _ => unreachable!("the cases above"),
            }
            set.push(format!("features.{f}=true"));
        }
        Case::Modulus(k) => {
            let e = model.body.youngs_modulus.expect("the presets give E0");
            set.push(format!("body.youngs_modulus={}", e * k));
        }
        _ => {}
    }
    let tag = tag(preset, protocol, sensor_mm, case);
    let log = dir.join(format!("{tag}.mcap"));
    let opts = SimulateSettings {
        protocol,
        steps: 30,
        samples: 300,
        sensor_noise: Some(sensor_mm * 1e-3),
        marker_noise: Some(0.2e-3),
        set,
        pressure_noise: tuning.log_pressure_noise.unwrap_or(0.0),
        seed: 11,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    simulate(&model, preset, &opts, &log).expect("simulates");
    let sensors_only = matches!(case, Case::SensorsOnly);
    let topics = sensors_only.then(|| {
        ["/skin/sensors", "/mocap/markers", "/truth/state"]
            .map(String::from)
            .to_vec()
    });
    let mut tuned = None;
    if calibrated {
        let training = dir.join(format!("{tag}.training.mcap"));
        let topts = SimulateSettings {
            seed: 12,
            ..opts.clone()
        };
        simulate(&model, preset, &topts, &training).expect("simulates");
        let copts = EstimatorCalibrationSettings {
            base: EstimatorSettings {
                sensor_noise: sensor_mm * 1e-3,
                ..EstimatorSettings::default()
            },
            topics: topics.clone(),
            ..EstimatorCalibrationSettings::default()
        };
        let c = calibrate_estimator(&training, &copts, dir, &mut |_, _| {}).expect("calibrates");
        tuned = Some(c.settings);
    }
    let input: PathBuf = match case {
        Case::StuckSensor | Case::DeadSensor => {
            let bad = dir.join(format!("{tag}.damaged.mcap"));
            let _ = std::fs::remove_file(&bad);
            let n = match protocol {
                Protocol::Sweep => 4 * 31,
                _ => 300,
            };
            let mut stuck = None;
            let mut rng = softskin_core::random::SplitMix64::new(31);
            rewrite_sensors(&log, &bad, |k, s| match case {
                Case::StuckSensor if k >= n / 3 => {
                    let v = *stuck.get_or_insert(s.lengths[0]);
                    let noise = sensor_mm * 1e-3 * rng.normal();
                    s.lengths[0] = v.map(|v| if tuning.noisy_stuck { v + noise } else { v });
                }
                Case::DeadSensor => s.lengths[0] = None,
                _ => {}
            });
            bad
        }
        _ => log,
    };
    let mut ro = ReplaySettings {
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    ro.estimator.sensor_noise = sensor_mm * 1e-3;
    if let Some(t) = tuned {
        ro = ro.with_exact_estimator(t);
    }
    if let Some(v) = tuning.model_error {
        ro.estimator.model_error = v;
    }
    if let Some(v) = tuning.model_error_ticks {
        ro.estimator.model_error_ticks = v;
    }
    if let Some(v) = tuning.pressure_noise {
        ro.estimator.pressure_noise = v;
    }
    if let Some(v) = tuning.model_error_pressure {
        ro.estimator.model_error_pressure = v;
    }
    if let Some(v) = tuning.pressure_walk {
        ro.estimator.pressure_walk = v;
    }
    if let Some(v) = tuning.exact_model_switch {
        ro.estimator.exact_model_switch = v;
    }
    if sensors_only {
        ro.topics = topics;
    }
    let out = replayed(dir, preset, protocol, sensor_mm, case, calibrated);
    let s: ReplaySummary = replay(&input, &out, &ro, &mut |_| {}, &mut |_| {}).expect("replays");
    if s.samples.rejected > 0 {
        eprintln!("{tag}: rejected {:?}", s.samples.rejected_by_reason);
    }
    let m = s.markers.as_ref();
    (
        m.and_then(|m| m.estimate.overall),
        m.and_then(|m| m.predicted.overall),
        s.samples.rejected,
        s.samples.input,
    )
}

/// A cell's file name stem.
fn tag(preset: &str, protocol: Protocol, sensor_mm: f64, case: Case) -> String {
    format!(
        "{preset}-{}-{sensor_mm}-{}",
        protocol.name(),
        case.name().replace([' ', '/', '=', '%', '+'], "_")
    )
}

/// Where [`cell`] writes the replay of a cell.
pub fn replayed(
    dir: &Path,
    preset: &str,
    protocol: Protocol,
    sensor_mm: f64,
    case: Case,
    calibrated: bool,
) -> PathBuf {
    let t = tag(preset, protocol, sensor_mm, case);
    dir.join(format!(
        "{t}{}.replay.mcap",
        if calibrated { ".calibrated" } else { "" }
    ))
}

/// The fraction of a log's ticks on which the estimator (default
/// settings, sensor sigma `sensor_mm`) says the model does not fit
/// (`Estimate::consistency.fits` false), run tick by tick on the log's
/// samples as replay runs them; with `sensors_only`, without the pressures.
pub fn misfit_fraction(log: &Path, sensor_mm: f64, sensors_only: bool) -> Option<f64> {
    use softskin_core::estimate::{Estimator, Measurement};
    let l = softskin_replay::read_log(log).ok()?;
    let seg = l.model.as_ref()?.to_segment().ok()?;
    let settings = EstimatorSettings {
        sensor_noise: sensor_mm * 1e-3,
        ..EstimatorSettings::default()
    };
    let mut est = Estimator::new(seg, settings).ok()?;
    let (mut misfit, mut n) = (0usize, 0usize);
    for (k, t) in l.sensors.time_ns.iter().enumerate() {
        let p = if sensors_only {
            None
        } else {
            let i = l.pressures.time_ns.binary_search(t).ok()?;
            Some(l.pressures.pressures[i].clone())
        };
        let m = Measurement {
            lengths: &l.sensors.lengths[k],
            valid: Some(&l.sensors.valid[k]),
            pressures: p.as_deref(),
        };
        if let Ok(e) = est.estimate(&m) {
            n += 1;
            misfit += usize::from(!e.consistency.fits);
        }
    }
    (n > 0).then(|| misfit as f64 / n as f64)
}

/// The mean NEES of a replay's estimates against the log's truth, over the
/// free state components (a pinned one has zero variance), divided by their
/// number: about 1 when the covariance is honest; `None` without truth.
pub fn mean_nees(replayed: &Path) -> Option<f64> {
    let log = softskin_replay::read_log(replayed).ok()?;
    let (est, truth) = (log.estimates?, log.truth?);
    let (mut sum, mut n, mut dim) = (0.0, 0usize, 0usize);
    for (t, q, c) in est
        .time_ns
        .iter()
        .zip(est.state.iter())
        .zip(est.covariance.iter())
        .map(|((t, q), c)| (t, q, c))
    {
        let Ok(k) = truth.time_ns.binary_search(t) else {
            continue;
        };
        let free: Vec<usize> = (0..4).filter(|&i| c[i][i] > 0.0).collect();
        let m = free.len();
        let cm = nalgebra::DMatrix::from_fn(m, m, |a, b| c[free[a]][free[b]]);
        let d = nalgebra::DVector::from_fn(m, |a, _| q[free[a]] - truth.state[k][free[a]]);
        let Some(inv) = cm.try_inverse() else {
            continue;
        };
        sum += (d.transpose() * inv * &d)[(0, 0)];
        n += 1;
        dim = m;
    }
    (n > 0 && dim > 0).then(|| sum / n as f64 / dim as f64)
}

/// For a stuck-sensor cell written by [`cell`] in `dir`: the first tick on
/// which the stuck reading of sensor 1 (index 0) disagrees with its true
/// length (the model's at the log's truth state and pressures) by more
/// than 5 sigma, the first tick it is flagged in the replay, and whether
/// any other sensor is ever flagged (issue 14's "flagged within 10 ticks").
pub fn stuck_flag_ticks(
    dir: &Path,
    preset: &str,
    protocol: Protocol,
    sensor_mm: f64,
) -> (Option<usize>, Option<usize>, bool) {
    use softskin_core::resultant::evaluate;
    let t = tag(preset, protocol, sensor_mm, Case::StuckSensor);
    let raw = softskin_replay::read_log(&dir.join(format!("{t}.mcap"))).expect("the log");
    let damaged =
        softskin_replay::read_log(&dir.join(format!("{t}.damaged.mcap"))).expect("the damaged log");
    let seg = raw
        .model
        .as_ref()
        .expect("a model")
        .to_segment()
        .expect("a segment");
    let truth = raw.truth.expect("truth");
    let mem = seg.initial_memory();
    let k = seg.sensor_path(0).expect("sensor 1's path");
    let mut disagrees = None;
    for (i, tns) in damaged.sensors.time_ns.iter().enumerate() {
        let (Ok(a), Ok(b)) = (
            truth.time_ns.binary_search(tns),
            raw.pressures.time_ns.binary_search(tns),
        ) else {
            continue;
        };
        let q = truth.state[a];
        let q = softskin_core::State::new(q[0], q[1], q[2], q[3]);
        let e = evaluate(&seg, &q, &raw.pressures.pressures[b], &mem, false, None);
        let read = damaged.sensors.lengths[i][0];
        if damaged.sensors.valid[i][0]
            && (read - e.paths[k].component_length).abs() > 5.0 * sensor_mm * 1e-3
        {
            disagrees = Some(i);
            break;
        }
    }
    let replay = softskin_replay::read_log(&replayed(
        dir,
        preset,
        protocol,
        sensor_mm,
        Case::StuckSensor,
        false,
    ))
    .expect("the replay");
    let flagged = replay.estimates.expect("estimates").flagged;
    let first = flagged.iter().position(|f| f[0]);
    let others = flagged.iter().any(|f| f[1..].iter().any(|&x| x));
    (disagrees, first, others)
}

/// Estimator settings given on the command line in place of the defaults.
#[derive(Default)]
pub struct Tuning {
    model_error: Option<[f64; 4]>,
    model_error_ticks: Option<f64>,
    pressure_walk: Option<f64>,
    pressure_noise: Option<f64>,
    model_error_pressure: Option<f64>,
    exact_model_switch: Option<f64>,
    /// The logs' pressure noise (Pa), in place of none.
    log_pressure_noise: Option<f64>,
    /// A stuck sensor's reading still carries the sensor noise (fresh
    /// each tick) in place of repeating one value: a sensor stuck in the
    /// skin (a snagged strand) rather than in its electronics.
    noisy_stuck: bool,
    only: Option<String>,
}

fn four(v: &str) -> [f64; 4] {
    let x: Vec<f64> = v
        .split(',')
        .map(|p| p.trim().parse().expect("a number"))
        .collect();
    x.try_into().expect("four numbers")
}

fn tuning() -> Tuning {
    let mut t = Tuning::default();
    let args: Vec<String> = std::env::args().skip(1).collect();
    t.noisy_stuck = args.iter().any(|a| a == "--noisy-stuck");
    for w in args.windows(2) {
        match w[0].as_str() {
            "--model-error" => t.model_error = Some(four(&w[1])),
            "--model-error-ticks" => t.model_error_ticks = Some(w[1].parse().expect("a number")),
            "--pressure-walk" => t.pressure_walk = Some(w[1].parse().expect("a number")),
            "--pressure-noise" => t.pressure_noise = Some(w[1].parse().expect("a number")),
            "--model-error-pressure" => {
                t.model_error_pressure = Some(w[1].parse().expect("a number"))
            }
            "--exact-model-switch" => t.exact_model_switch = Some(w[1].parse().expect("a number")),
            "--log-pressure-noise" => t.log_pressure_noise = Some(w[1].parse().expect("a number")),
            "--only" => t.only = Some(w[1].clone()),
            _ => {}
        }
    }
    t
}

fn pct(x: Option<f64>) -> String {
    x.map(|v| format!("{:.2} %", v * 100.0))
        .unwrap_or_else(|| "-".into())
}

fn main() {
    let tuning = tuning();
    let dir = std::env::temp_dir().join(format!("softskin-matrix-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    println!("| preset | protocol | sensor noise | case | prediction eq. 20 | estimate eq. 20 | estimate / prediction | failed ticks | calibrated estimate | calibrated / prediction | failed ticks | NEES / dim, defaults | NEES / dim, calibrated | ticks \"model does not fit\", defaults |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for preset in ["parallel-dragonskin10", "twisting-dragonskin10"] {
        for protocol in [Protocol::Sweep, Protocol::Spiral] {
            for sensor_mm in [0.1, 0.03] {
                for case in CASES {
                    let label = format!("{preset} {} {sensor_mm} {}", protocol.name(), case.name());
                    if tuning
                        .only
                        .as_ref()
                        .is_some_and(|o| !label.contains(o.as_str()))
                    {
                        continue;
                    }
                    let (est, pred, failed, n) =
                        cell(&tuning, &dir, preset, protocol, sensor_mm, case, false);
                    let (cal, _, cal_failed, _) =
                        cell(&tuning, &dir, preset, protocol, sensor_mm, case, true);
                    let input =
                        dir.join(format!("{}.mcap", tag(preset, protocol, sensor_mm, case)));
                    let damaged = input.with_extension("damaged.mcap");
                    let input = if damaged.exists() { damaged } else { input };
                    let misfit =
                        misfit_fraction(&input, sensor_mm, matches!(case, Case::SensorsOnly))
                            .map_or("-".to_string(), |v| format!("{:.0} %", v * 100.0));
                    let nees = |calibrated| {
                        mean_nees(&replayed(
                            &dir, preset, protocol, sensor_mm, case, calibrated,
                        ))
                        .map_or("-".to_string(), |v| format!("{v:.2}"))
                    };
                    let ratio = |e: Option<f64>| match (e, pred) {
                        (Some(e), Some(p)) if p > 0.0 => format!("{:.2}", e / p),
                        _ => "-".into(),
                    };
                    println!(
                        "| {preset} | {} | {sensor_mm} mm | {} | {} | {} | {} | {failed}/{n} | {} | {} | {cal_failed}/{n} | {} | {} | {misfit} |",
                        protocol.name(),
                        case.name(),
                        pct(pred),
                        pct(est),
                        ratio(est),
                        pct(cal),
                        ratio(cal),
                        nees(false),
                        nees(true),
                    );
                }
            }
        }
    }
    if std::env::var_os("SOFTSKIN_KEEP_MATRIX").is_some() {
        eprintln!("logs kept in {}", dir.display());
    } else {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
