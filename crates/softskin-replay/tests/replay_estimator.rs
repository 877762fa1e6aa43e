//! The estimator's settings of a replay come from the model's `[estimator]`
//! section (the `--model` file's, or the one embedded in the log), with
//! explicit overrides winning, and the summary says which came from where.

use softskin_core::estimate::EstimatorSettings;
use softskin_model::{EstimatorFile, ModelFile};
use softskin_replay::reader::{Event, LogReader};
use softskin_replay::replay::{replay, ReplaySettings};
use softskin_replay::schema::*;
use softskin_replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin_replay::summary::SettingSource;
use softskin_replay::{read_log, Overwrite, ReplayError, ReplaySummary};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "softskin-replay-estimator-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn preset() -> ModelFile {
    softskin_model::load("parallel-dragonskin10").unwrap()
}

/// The preset with an `[estimator]` section far from the defaults.
fn calibrated() -> ModelFile {
    let mut m = preset();
    m.name = "parallel-dragonskin10-calibrated".into();
    m.estimator = Some(EstimatorFile {
        sensor_noise: Some(1e-3),
        model_error: Some(vec![1.0, 1.0, 0.01, 0.05]),
        model_error_ticks: Some(5.0),
        ..EstimatorFile::default()
    });
    m
}

fn sim(model: &ModelFile, path: &Path) {
    let o = SimulateSettings {
        protocol: Protocol::Spiral,
        noise: 1e-4,
        samples: 40,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    simulate(model, "parallel-dragonskin10", &o, path).unwrap();
}

/// The estimates of a replay: `(log time, state)` per sample.
type States = Vec<(u64, [f64; 4])>;

/// The replay's summary, estimates and the `softskin.replay` metadata of
/// its output.
fn run(
    input: &Path,
    output: &Path,
    opts: &ReplaySettings,
) -> (ReplaySummary, States, BTreeMap<String, String>) {
    let opts = ReplaySettings {
        overwrite: Overwrite::Replace,
        ..opts.clone()
    };
    let s = replay(input, output, &opts, &mut |_| {}, &mut |_| {}).unwrap();
    let (mut states, mut meta) = (Vec::new(), BTreeMap::new());
    for e in LogReader::new(BufReader::new(File::open(output).unwrap())) {
        match e.unwrap() {
            Event::Message(m) if m.channel.topic == TOPIC_STATE => {
                let e: EstimateMsg =
                    softskin_replay::proto::decode_estimate(&m.channel.message_encoding, &m.data)
                        .unwrap();
                let q = e.state;
                states.push((m.log_time, [q.kx, q.ky, q.lambda, q.alpha_max]));
            }
            Event::Metadata { name, entries } if name == METADATA_REPLAY => meta = entries,
            _ => {}
        }
    }
    assert_eq!(states.len() as u64, s.samples.output);
    (s, states, meta)
}

fn max_difference(a: &[(u64, [f64; 4])], b: &[(u64, [f64; 4])]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|((ta, qa), (tb, qb))| {
            assert_eq!(ta, tb);
            qa.iter().zip(qb).map(|(x, y)| (x - y).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_models_section_changes_the_estimate_and_an_override_wins() {
    let d = dir("section");
    let log = d.join("plain.mcap");
    sim(&preset(), &log);
    let file = d.join("calibrated.toml");
    calibrated().save(&file).unwrap();
    let with_file = ReplaySettings {
        model: Some(file.display().to_string()),
        ..ReplaySettings::default()
    };
    let def = EstimatorSettings::default();

    // the log's own model: no section, the defaults
    let (plain, q_plain, _) = run(&log, &d.join("a.mcap"), &ReplaySettings::default());
    assert_eq!(plain.samples.output, 40);
    let e = &plain.estimator;
    for s in [
        e.sensor_noise.source,
        e.model_error.source,
        e.model_error_ticks.source,
        e.model_error_pressure.source,
        e.pressure_noise.source,
        e.tracking.source,
    ] {
        assert_eq!(s, SettingSource::Default, "{e:?}");
    }
    assert_eq!(e.model_error.value, def.model_error);
    assert_eq!(e.sensor_noise.value, def.sensor_noise);

    // the --model file's section: its keys from the model, the rest default
    let (cal, q_cal, meta) = run(&log, &d.join("b.mcap"), &with_file);
    assert_eq!(cal.samples.output, 40);
    let e = &cal.estimator;
    assert_eq!(
        (e.sensor_noise.value, e.sensor_noise.source),
        (1e-3, SettingSource::Model)
    );
    assert_eq!(
        (e.model_error.value, e.model_error.source),
        ([1.0, 1.0, 0.01, 0.05], SettingSource::Model)
    );
    assert_eq!(
        (e.model_error_ticks.value, e.model_error_ticks.source),
        (5.0, SettingSource::Model)
    );
    assert_eq!(
        (e.model_error_pressure.value, e.model_error_pressure.source),
        (def.model_error_pressure, SettingSource::Default)
    );
    assert_eq!(
        (e.pressure_noise.value, e.pressure_noise.source),
        (def.pressure_noise, SettingSource::Default)
    );
    let diff = max_difference(&q_plain, &q_cal);
    assert!(diff > 1e-3, "the section changed nothing: {diff}");
    // said in the text summary, and in the output's metadata
    let text = cal.to_string();
    assert!(
        text.contains("model_error [1, 1, 0.01, 0.05] (model)")
            && text.contains("model_error_pressure 80000 Pa (default)"),
        "{text}"
    );
    let m: serde_json::Value = serde_json::from_str(&meta["estimator"]).unwrap();
    assert_eq!(m["model_error_ticks"]["source"], "model");
    assert_eq!(m["model_error_ticks"]["value"], 5.0);
    let j = serde_json::to_value(&cal).unwrap();
    assert_eq!(j["estimator"]["sensor_noise"]["source"], "model");
    assert_eq!(j["estimator"]["pressure_noise"]["source"], "default");

    // explicit overrides win over the section: back to the defaults, the
    // same estimates as the model without a section
    let mut back = with_file.clone();
    back.estimator_overrides = EstimatorFile {
        sensor_noise: Some(def.sensor_noise),
        model_error: Some(def.model_error.to_vec()),
        model_error_ticks: Some(def.model_error_ticks),
        ..EstimatorFile::default()
    };
    let (over, q_over, _) = run(&log, &d.join("c.mcap"), &back);
    let e = &over.estimator;
    assert_eq!(
        (e.model_error.value, e.model_error.source),
        (def.model_error, SettingSource::Option)
    );
    assert_eq!(e.sensor_noise.source, SettingSource::Option);
    assert_eq!(e.model_error_ticks.source, SettingSource::Option);
    assert_eq!(max_difference(&q_plain, &q_over), 0.0);
    // one override alone: that key from the option, the others still the model's
    let mut one = with_file.clone();
    one.estimator_overrides.model_error_ticks = Some(50.0);
    let (s, _, _) = run(&log, &d.join("d.mcap"), &one);
    let e = &s.estimator;
    assert_eq!(
        (e.model_error_ticks.value, e.model_error_ticks.source),
        (50.0, SettingSource::Option)
    );
    assert_eq!(e.model_error.source, SettingSource::Model);

    // the base (`estimator`) is below the model: the section replaces it,
    // and where the section has no key, a changed base is an option
    let mut base = with_file.clone();
    base.estimator.model_error = [0.5, 0.5, 0.005, 0.02];
    base.estimator.pressure_noise = 500.0;
    base.estimator.tracking = false;
    let (s, _, _) = run(&log, &d.join("e.mcap"), &base);
    let e = &s.estimator;
    assert_eq!(
        (e.model_error.value, e.model_error.source),
        ([1.0, 1.0, 0.01, 0.05], SettingSource::Model)
    );
    assert_eq!(
        (e.pressure_noise.value, e.pressure_noise.source),
        (500.0, SettingSource::Option)
    );
    assert_eq!(
        (e.tracking.value, e.tracking.source),
        (false, SettingSource::Option)
    );
    // exact settings: the section is ignored whole
    let exact = with_file.clone().with_exact_estimator(def);
    let (s, q_exact, _) = run(&log, &d.join("f.mcap"), &exact);
    assert_eq!(s.estimator.model_error.source, SettingSource::Option);
    assert_eq!(max_difference(&q_plain, &q_exact), 0.0);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_section_of_the_model_embedded_in_the_log_is_used() {
    let d = dir("embedded");
    let (plain, cal) = (d.join("plain.mcap"), d.join("calibrated.mcap"));
    sim(&preset(), &plain);
    // the same samples (the section does not change the simulation), the
    // calibrated model attached
    sim(&calibrated(), &cal);
    let file = d.join("calibrated.toml");
    calibrated().save(&file).unwrap();
    let (s, q_embedded, _) = run(&cal, &d.join("a.mcap"), &ReplaySettings::default());
    assert!(s.model.contains("attachment"), "{}", s.model);
    assert_eq!(s.estimator.model_error_ticks.source, SettingSource::Model);
    assert_eq!(s.estimator.model_error_ticks.value, 5.0);
    // as the same model given by --model on the plain log
    let given = ReplaySettings {
        model: Some(file.display().to_string()),
        ..ReplaySettings::default()
    };
    let (_, q_given, _) = run(&plain, &d.join("b.mcap"), &given);
    assert_eq!(max_difference(&q_embedded, &q_given), 0.0);
    // --model wins over the log's model, its section with it: the preset
    // has none, so the defaults
    let preset_file = d.join("preset.toml");
    preset().save(&preset_file).unwrap();
    let over = ReplaySettings {
        model: Some(preset_file.display().to_string()),
        ..ReplaySettings::default()
    };
    let (s, _, _) = run(&cal, &d.join("c.mcap"), &over);
    assert_eq!(s.estimator.model_error_ticks.source, SettingSource::Default);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_overrides_are_refused_before_an_output_is_made() {
    let d = dir("bad");
    let log = d.join("plain.mcap");
    sim(&preset(), &log);
    let out = d.join("o.mcap");
    let mut o = ReplaySettings::default();
    o.estimator_overrides.model_error = Some(vec![1.0, 2.0]);
    let r = replay(&log, &out, &o, &mut |_| {}, &mut |_| {});
    let Err(ReplayError::Options(m)) = r else {
        panic!("{r:?}")
    };
    assert!(m.contains("model_error") && m.contains("4 values"), "{m}");
    let mut o = ReplaySettings::default();
    o.estimator_overrides.pressure_noise = Some(-1.0);
    let r = replay(&log, &out, &o, &mut |_| {}, &mut |_| {});
    let Err(ReplayError::Options(m)) = r else {
        panic!("{r:?}")
    };
    assert!(m.contains("pressure_noise"), "{m}");
    let mut o = ReplaySettings::default();
    o.estimator_overrides.exact_model_switch = Some(0.7);
    let r = replay(&log, &out, &o, &mut |_| {}, &mut |_| {});
    let Err(ReplayError::Options(m)) = r else {
        panic!("{r:?}")
    };
    assert!(
        m.contains("exact_model_switch") && m.contains("[0, 0.5]"),
        "{m}"
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// The exact-model test's probability per sample, as `read_log` reads it
/// from a replay's output.
fn exact_model_probability(output: &Path) -> Vec<f64> {
    let log = read_log(output).unwrap();
    assert!(
        log.complete && log.problems.is_empty(),
        "{:?}",
        log.problems
    );
    log.estimates.unwrap().exact_model_probability
}

#[test]
fn the_exact_model_switch_reaches_the_estimator_and_its_probability_the_output() {
    let d = dir("exact-model");
    let log = d.join("plain.mcap");
    sim(&preset(), &log);
    let def = EstimatorSettings::default();
    // the default: the test on; the log is simulated by the model itself
    // with its pressures logged, so the model is found exact on the
    // tracked samples (the first is a cold start, not tested: 0)
    let (s, q_on, _) = run(&log, &d.join("on.mcap"), &ReplaySettings::default());
    let e = &s.estimator;
    assert_eq!(
        (e.exact_model_switch.value, e.exact_model_switch.source),
        (def.exact_model_switch, SettingSource::Default)
    );
    assert!(
        s.to_string().contains(&format!(
            "exact_model_switch {} (default)",
            def.exact_model_switch
        )),
        "{s}"
    );
    let on = exact_model_probability(&d.join("on.mcap"));
    assert_eq!(on.len(), q_on.len());
    assert!(on.iter().all(|p| (0.0..=1.0).contains(p)), "{on:?}");
    assert_eq!(on[0], 0.0, "{on:?}");
    let mean = on[1..].iter().sum::<f64>() / (on.len() - 1) as f64;
    assert!(
        mean > 0.5,
        "an exact model found exact on {mean} of the ticks: {on:?}"
    );
    // an override of 0: the test off, every probability 0 and the estimate
    // the filter's alone (another one)
    let mut off = ReplaySettings::default();
    off.estimator_overrides.exact_model_switch = Some(0.0);
    let (s, q_off, _) = run(&log, &d.join("off.mcap"), &off);
    assert_eq!(
        (
            s.estimator.exact_model_switch.value,
            s.estimator.exact_model_switch.source
        ),
        (0.0, SettingSource::Option)
    );
    let p_off = exact_model_probability(&d.join("off.mcap"));
    assert!(p_off.iter().all(|&p| p == 0.0), "{p_off:?}");
    let diff = max_difference(&q_on, &q_off);
    assert!(diff > 1e-6, "the test changed no estimate: {diff}");
    // the model's section says the same, and the summary says it came from there
    let mut m = preset();
    m.estimator = Some(EstimatorFile {
        exact_model_switch: Some(0.0),
        ..EstimatorFile::default()
    });
    let file = d.join("off.toml");
    m.save(&file).unwrap();
    let with_file = ReplaySettings {
        model: Some(file.display().to_string()),
        ..ReplaySettings::default()
    };
    let (s, q_model, _) = run(&log, &d.join("model.mcap"), &with_file);
    assert_eq!(s.estimator.exact_model_switch.source, SettingSource::Model);
    assert_eq!(max_difference(&q_off, &q_model), 0.0);
    let _ = std::fs::remove_dir_all(&d);
}
