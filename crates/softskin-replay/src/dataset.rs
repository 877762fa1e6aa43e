//! A log as a [`softskin_fit::Dataset`]: the samples of `/skin/sensors`,
//! each with the pressures last logged at or before it and the markers
//! logged at the same time (within half a sensor period), for the offline
//! fits (`softskin diagnose`, `softskin factorial`).

use crate::error::ReplayError;
use crate::log::Log;
use softskin_fit::{Dataset, Noise, Sample};

/// The noise a simulated log records in its `softskin.truth` metadata
/// (`sensor_noise_m`, `marker_noise_m`, else `noise_m`), if it does.
pub fn recorded_noise(log: &Log) -> Option<Noise> {
    let meta = log.metadata.get(crate::schema::METADATA_TRUTH)?;
    let get = |k: &str| meta.get(k).and_then(|v| v.parse::<f64>().ok());
    let both = get("noise_m");
    let sensor = get("sensor_noise_m").or(both)?;
    let marker = get("marker_noise_m").or(both)?;
    Some(Noise { marker, sensor })
}

/// The dataset of `log` with noise `noise`. Sensor rows before the first
/// pressure message are dropped (no command known); a missing or invalid
/// sensor reading is NaN, a marker not seen is NaN. Errors: no sensor
/// rows with pressures, or a log whose markers' references change.
pub fn to_dataset(log: &Log, noise: Noise) -> Result<Dataset, ReplayError> {
    let s = &log.sensors;
    let p = &log.pressures;
    let m = &log.markers;
    let refs = m.reference.clone();
    let period = if s.time_ns.len() >= 2 {
        (s.time_ns[s.time_ns.len() - 1] - s.time_ns[0]) / (s.time_ns.len() as u64 - 1)
    } else {
        0
    };
    let (mut ip, mut im) = (0usize, 0usize);
    let mut samples = Vec::with_capacity(s.len());
    for (i, &t) in s.time_ns.iter().enumerate() {
        while ip + 1 < p.len() && p.time_ns[ip + 1] <= t {
            ip += 1;
        }
        if p.is_empty() || p.time_ns[ip] > t {
            continue;
        }
        while im < m.len() && m.time_ns[im] + period / 2 < t {
            im += 1;
        }
        let markers = if im < m.len() && m.time_ns[im] <= t + period / 2 {
            m.positions[im].clone()
        } else {
            vec![[f64::NAN; 3]; refs.len()]
        };
        let sensors = s.lengths[i]
            .iter()
            .zip(s.valid[i].iter())
            .map(|(&l, &ok)| if ok { l } else { f64::NAN })
            .collect();
        samples.push(Sample {
            time_ns: t,
            pressures: p.pressures[ip].clone(),
            sensors,
            markers,
        });
    }
    Dataset::new(refs, samples, noise)
        .map_err(|e| ReplayError::Options(format!("log as a dataset: {e}")))
}
