//! Diagnose on an arm's log (issue 21, "Arms of several segments":
//! effects per segment): logs made by `simulate_chain` from a truth chain,
//! marker noise 0.2 mm and sensor noise 0.1 mm, diagnosed from the
//! attached chain file; the effects and parameters are named per segment.

use softskin_fit::log_dataset::{log_subject, recorded_noise, to_dataset, LogModel};
use softskin_fit::{assess, diagnose, DiagnoseSettings, Noise};
use softskin_model::{ChainFile, ChainModel};
use softskin_replay::schema::METADATA_TRUTH;
use softskin_replay::{read_log, simulate_chain, Protocol, SimulateSettings};
use std::time::Instant;

/// Simulates `model` (a chain) under a sweep of `steps` steps per actuator
/// with `set` applied to the truth; (attached chain file, truth chain
/// file, dataset).
fn chain_log(
    model: &ChainModel,
    set: &[&str],
    steps: usize,
    seed: u64,
    tag: &str,
) -> (ChainFile, ChainFile, softskin_fit::Dataset) {
    let dir = std::env::temp_dir().join(format!("softskin-diagnose-chain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join(format!("{tag}.mcap"));
    let o = SimulateSettings {
        protocol: Protocol::Sweep,
        steps,
        sensor_noise: Some(0.1e-3),
        marker_noise: Some(0.2e-3),
        set: set.iter().map(|s| s.to_string()).collect(),
        seed,
        ..SimulateSettings::default()
    };
    simulate_chain(model, tag, &o, &out).unwrap();
    let log = read_log(&out).unwrap();
    let noise = recorded_noise(&log).unwrap();
    assert_eq!(
        noise,
        Noise {
            marker: 0.2e-3,
            sensor: 0.1e-3
        }
    );
    let truth = ChainFile::from_toml_str(&log.metadata[METADATA_TRUTH]["truth_toml"])
        .unwrap()
        .inlined();
    let (subject, _) = log_subject(&log, &out).unwrap();
    let LogModel::Chain(attached) = subject else {
        panic!("a chain's log gives a chain file")
    };
    assert_eq!(
        attached,
        model.inlined(),
        "the log carries the estimating chain"
    );
    let data = to_dataset(&log, noise).unwrap();
    std::fs::remove_file(&out).ok();
    (attached, truth, data)
}

fn arm2_without(set: &str) -> ChainModel {
    softskin_model::load_chain("arm2-dragonskin10")
        .unwrap()
        .with_set(set)
        .unwrap()
}

#[test]
fn gravity_of_one_segment_is_named_on_that_segment() {
    let t0 = Instant::now();
    let start = arm2_without("segments[1].model.features.gravity=false");
    let (start, truth, data) = chain_log(
        &start,
        &["segments[1].model.features.gravity=true"],
        3,
        41,
        "arm2-g1",
    );
    let settings = DiagnoseSettings::default();
    let d = diagnose(&start, &data, &settings).unwrap();
    let text = d.to_text();
    eprintln!("{text}\n{:.1} s", t0.elapsed().as_secs_f64());
    let best = assess(&truth, &data, &settings).unwrap().held_out_error;
    eprintln!("truth {best}");
    assert_eq!(
        d.named.first().map(String::as_str),
        Some("segments[1]: G"),
        "{text}"
    );
}
