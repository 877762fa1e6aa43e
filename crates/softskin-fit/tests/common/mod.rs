//! What the diagnose tests' simulated logs share: where a log is written,
//! the sweep they simulate (0.1 mm sensor and 0.2 mm marker noise), and the
//! check that the log records that noise.

use softskin_fit::log_dataset::recorded_noise;
use softskin_fit::Noise;
use softskin_replay::{Log, Protocol, SimulateSettings};
use std::path::PathBuf;

/// The path of the log `tag` in this test process's folder under `group`.
pub fn log_path(group: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softskin-{group}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{tag}.mcap"))
}

/// A sweep of `steps` steps per actuator with `set` applied to the truth.
pub fn sweep(set: Vec<String>, steps: usize, seed: u64) -> SimulateSettings {
    SimulateSettings {
        protocol: Protocol::Sweep,
        steps,
        sensor_noise: Some(0.1e-3),
        marker_noise: Some(0.2e-3),
        set,
        seed,
        ..SimulateSettings::default()
    }
}

/// The noise `log` records, checked to be [`sweep`]'s.
pub fn checked_noise(log: &Log) -> Noise {
    let noise = recorded_noise(log).unwrap();
    assert_eq!(
        noise,
        Noise {
            marker: 0.2e-3,
            sensor: 0.1e-3
        }
    );
    noise
}
