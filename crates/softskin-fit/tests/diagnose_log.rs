//! Issue 6's acceptance tests: logs made by `simulate` from a truth model
//! with an effect the estimating (attached) model lacks, marker noise
//! 0.2 mm and sensor noise 0.1 mm; `diagnose` from the attached model must
//! name the hidden effect first, and the model with it added must predict
//! held-out samples about as well as the truth (at most 1.2x its error) and
//! at least twice as well as the starting model.
//!
//! Each effect is hidden where it is large against that noise: the soft
//! EcoFlex 00-50 presets; the twisting skin for the torsion, gravity,
//! plasticity and stiffening effects (the parallel skin barely twists); for
//! plasticity, sensors pre-stretched to 160 mm (the presets' 125 mm leaves
//! a plastic offset within the noise); for stiffening, a strongly
//! stiffening Yeoh law (C2 = 2 C1).

mod common;

use softskin_fit::effects::remove;
use softskin_fit::log_dataset::to_dataset;
use softskin_fit::{assess, diagnose, factorial, DiagnoseSettings, Param};
use softskin_model::ModelFile;
use softskin_replay::schema::METADATA_TRUTH;
use softskin_replay::{read_log, simulate};

struct Case {
    /// The attached (estimating) model.
    start: ModelFile,
    /// What `simulate` sets on it to make the truth.
    set: Vec<String>,
}

fn case(preset: &str, hidden: &str) -> Case {
    let base = softskin_model::load(preset).unwrap();
    let base = if hidden == "plasticity" {
        base.with_set("paths[*].sensor.max_length=0.16").unwrap()
    } else {
        base
    };
    match hidden {
        "torsion" => {
            let k = Param::TorsionalStiffness.get(&base).unwrap();
            Case {
                start: base,
                set: vec![format!("body.torsional_stiffness={}", 0.5 * k)],
            }
        }
        "distributed" => Case {
            start: base,
            set: vec!["features.gravity_model=distributed".into()],
        },
        "stiffening" => Case {
            start: base,
            set: vec![
                "features.strain_stiffening=true".into(),
                "body.yeoh=[14.5e3, 29e3, 0.0]".into(),
            ],
        },
        h => {
            let mut start = base.clone();
            let mut set = Vec::new();
            for e in h.split('+') {
                start = remove(&start, e).unwrap();
                let key = match e {
                    "C" => "compressibility",
                    "G" => "gravity",
                    "F" => "sensor_forces",
                    "I" => "interface",
                    "plasticity" => "sensor_plasticity",
                    other => panic!("no switch for {other}"),
                };
                set.push(format!("features.{key}=true"));
            }
            Case { start, set }
        }
    }
}

/// Simulates the case's sweep, returns (attached model, truth model, dataset).
fn log_of(c: &Case, seed: u64, tag: &str) -> (ModelFile, ModelFile, softskin_fit::Dataset) {
    log_of_steps(c, seed, tag, 16)
}

/// [`log_of`] with `steps` pressure steps per actuator.
fn log_of_steps(
    c: &Case,
    seed: u64,
    tag: &str,
    steps: usize,
) -> (ModelFile, ModelFile, softskin_fit::Dataset) {
    let out = common::log_path("diagnose", tag);
    let o = common::sweep(c.set.clone(), steps, seed);
    simulate(&c.start, tag, &o, &out).unwrap();
    let log = read_log(&out).unwrap();
    let noise = common::checked_noise(&log);
    let truth = ModelFile::from_toml_str(&log.metadata[METADATA_TRUTH]["truth_toml"]).unwrap();
    let attached = log.model.clone().unwrap();
    assert_eq!(attached, c.start, "the log carries the estimating model");
    let data = to_dataset(&log, noise).unwrap();
    std::fs::remove_file(&out).ok();
    (attached, truth, data)
}

fn check_hidden(preset: &str, hidden: &str, seed: u64) {
    let c = case(preset, hidden);
    let (start, truth, data) = log_of(&c, seed, &format!("{preset}-{hidden}"));
    let settings = DiagnoseSettings::default();
    let d = diagnose(&start, &data, &settings).unwrap();
    let text = d.to_text();
    assert_eq!(d.steps[0].effect, None, "{text}");
    assert_eq!(
        d.steps.get(1).and_then(|s| s.effect.as_deref()),
        Some(hidden),
        "{preset}: hidden {hidden} not named first\n{text}"
    );
    let after = d.steps[1].held_out_error;
    let before = d.steps[0].held_out_error;
    let best = assess(&truth, &data, &settings).unwrap().held_out_error;
    assert!(
        after <= 1.2 * best,
        "{preset} {hidden}: {after} % vs truth {best} %\n{text}"
    );
    assert!(
        after <= 0.5 * before,
        "{preset} {hidden}: {after} % vs start {before} %\n{text}"
    );
    // the JSON report: a steps list naming each step's effect
    let json = serde_json::to_value(&d).unwrap();
    assert_eq!(json["steps"][1]["effect"], hidden);
    assert!(json["steps"][0]["effect"].is_null());
}

#[test]
fn compressibility_is_found() {
    check_hidden("parallel-ecoflex0050", "C", 11);
}

#[test]
fn gravity_is_found() {
    check_hidden("twisting-ecoflex0050", "G", 12);
}

#[test]
fn sensor_forces_are_found() {
    check_hidden("parallel-ecoflex0050", "F", 13);
}

#[test]
fn interface_springs_are_found() {
    check_hidden("parallel-ecoflex0050", "I", 14);
}

#[test]
fn sensor_plasticity_is_found() {
    check_hidden("twisting-ecoflex0050", "plasticity", 15);
}

#[test]
fn torsional_stiffness_is_found() {
    check_hidden("twisting-ecoflex0050", "torsion", 16);
}

/// The truth's weight distributed along the body (issue 20), the model's
/// lumped at the midpoint: `distributed` is named.
#[test]
fn distributed_gravity_is_found() {
    check_hidden("twisting-ecoflex0050", "distributed", 18);
}

#[test]
fn strain_stiffening_is_found() {
    check_hidden("twisting-ecoflex0050", "stiffening", 17);
}

#[test]
fn two_hidden_effects_are_both_found() {
    let c = case("twisting-ecoflex0050", "G+I");
    let (start, _, data) = log_of(&c, 21, "two");
    let d = diagnose(&start, &data, &DiagnoseSettings::default()).unwrap();
    let mut named = d.named.clone();
    named.sort();
    assert_eq!(named, ["G", "I"], "{}", d.to_text());
    // the final model has both, with the truth's interface stiffnesses
    assert!(d.model.features.gravity && d.model.features.interface);
    let truth = softskin_model::load("twisting-ecoflex0050").unwrap();
    for (p, q) in d.model.paths.iter().zip(truth.paths.iter()) {
        let (a, b) = (
            p.interface_stiffness.unwrap(),
            q.interface_stiffness.unwrap(),
        );
        assert!((a - b).abs() < 0.05 * b, "{a} vs {b}");
    }
}

#[test]
fn nothing_is_named_when_the_truth_is_the_start() {
    for (preset, seed) in [("parallel-ecoflex0050", 31), ("twisting-dragonskin10", 32)] {
        let mut start = softskin_model::load(preset).unwrap();
        // a start lacking effects that the truth lacks too
        start = remove(&start, "plasticity").unwrap();
        let c = Case { start, set: vec![] };
        let (start, _, data) = log_of(&c, seed, &format!("null-{preset}"));
        let d = diagnose(&start, &data, &DiagnoseSettings::default()).unwrap();
        assert!(d.named.is_empty(), "{preset}: {}", d.to_text());
        // no "where" pattern is read into the noise (issue 15)
        for st in &d.steps {
            assert!(
                st.location.summary.contains("no part stands out")
                    && !st.location.summary.contains("concentrates"),
                "{preset}: {}",
                st.location.summary
            );
        }
        assert!(d.faults.is_empty() && d.misfit < 1.5, "{}", d.to_text());
        assert!(
            d.conclusion
                .starts_with("no effect of the catalog explains the rest"),
            "{}",
            d.conclusion
        );
        // the parallel skin cannot see its torsional stiffness: held, with advice
        if preset.starts_with("parallel") {
            let torsion = d.steps[0]
                .candidates
                .iter()
                .find(|c| c.effect == "torsion")
                .unwrap();
            assert!(
                torsion
                    .advice
                    .iter()
                    .any(|a| a.contains("body.torsional_stiffness") && a.contains("twist")),
                "{:?}",
                torsion.advice
            );
        }
    }
}

#[test]
fn factorial_ranks_cgfi_best_when_the_truth_has_all_four() {
    let truth = softskin_model::load("parallel-ecoflex0050").unwrap();
    let c = Case {
        start: truth,
        set: vec![],
    };
    let (model, _, data) = log_of(&c, 41, "factorial");
    let f = factorial(&model, &data, &DiagnoseSettings::default()).unwrap();
    assert_eq!(f.combinations.len(), 16);
    assert_eq!(f.combinations[0].name, "C/G/F/I", "{}", f.to_text());
    assert!(
        f.combinations.iter().all(|c| c.failure.is_none()),
        "{}",
        f.to_text()
    );
    // the previous model (none of the four) is far worse
    let none = f.combinations.iter().find(|c| c.name == "none").unwrap();
    assert!(none.held_out_error > 5.0 * f.combinations[0].held_out_error);
    // Table 2: the calibrated interface stiffnesses are the truth's
    for (fit, p) in f.combinations[0].fitted.iter().zip(model.paths.iter()) {
        let k = p.interface_stiffness.unwrap();
        assert!((fit.value - k).abs() < 0.05 * k, "{} vs {k}", fit.value);
    }
}

/// Issue 15: every one of C, G, F, I hidden alone and in pairs, on the
/// EcoFlex 00-50 and Dragon Skin 10 parallel presets (sweep): the hidden
/// effects are the first named (in either order), the model with them
/// predicts held-out samples within 1.2 x the truth's error, no run fails,
/// and no sensor fault is named (the sensor faults compete with them).
#[test]
fn every_pair_of_c_g_f_i_is_found_on_both_parallel_presets() {
    let mut seed = 100;
    let mut misses = Vec::new();
    for preset in ["parallel-ecoflex0050", "parallel-dragonskin10"] {
        for hidden in ["C", "G", "F", "I", "C+G", "C+F", "C+I", "G+F", "G+I", "F+I"] {
            seed += 1;
            let c = case(preset, hidden);
            let (start, truth, data) = log_of(&c, seed, &format!("set-{preset}-{hidden}"));
            let settings = DiagnoseSettings::default();
            let d = diagnose(&start, &data, &settings)
                .unwrap_or_else(|e| panic!("{preset} {hidden}: {e}"));
            let mut want: Vec<String> = hidden.split('+').map(String::from).collect();
            want.sort();
            let mut first: Vec<String> = d.named.iter().take(want.len()).cloned().collect();
            first.sort();
            let best = assess(&truth, &data, &settings).unwrap().held_out_error;
            let after = d
                .steps
                .get(want.len())
                .map_or(f64::NAN, |s| s.held_out_error);
            if first != want || after.is_nan() || after > 1.2 * best || !d.faults.is_empty() {
                misses.push(format!(
                    "{preset} {hidden}: named {:?}, held-out {after:.3} % vs truth {best:.3} %\n{}",
                    d.named,
                    d.to_text()
                ));
            }
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

/// Issue 15's crash: compressibility and gravity both hidden on the EcoFlex
/// parallel preset, a 30-step sweep. The start's modulus, fitted to stand
/// in for both, left no equilibrium once gravity was added (and C's
/// equilibria sat at the rounding floor): both candidates failed and
/// nothing was named. Both are named now, and the gap closes.
#[test]
fn compressibility_and_gravity_hidden_together_are_both_named() {
    let c = case("parallel-ecoflex0050", "C+G");
    let (start, truth, data) = log_of_steps(&c, 11, "crash-cg", 30);
    let settings = DiagnoseSettings::default();
    let d = diagnose(&start, &data, &settings).unwrap();
    let mut named = d.named.clone();
    named.sort();
    assert_eq!(named, ["C", "G"], "{}", d.to_text());
    let best = assess(&truth, &data, &settings).unwrap().held_out_error;
    let after = d.steps[2].held_out_error;
    assert!(
        after <= 1.2 * best,
        "{after} % vs {best} %\n{}",
        d.to_text()
    );
}
