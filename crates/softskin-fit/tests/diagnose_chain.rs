//! Diagnose on an arm's log (issue 21, "Arms of several segments":
//! effects per segment): logs made by `simulate_chain` from a truth chain,
//! marker noise 0.2 mm and sensor noise 0.1 mm, diagnosed from the
//! attached chain file; the effects and parameters are named per segment.

mod common;

use softskin_fit::log_dataset::{log_subject, to_dataset, LogModel};
use softskin_fit::{assess, diagnose, DiagnoseSettings, Subject};
use softskin_model::{ChainFile, ChainModel};
use softskin_replay::schema::METADATA_TRUTH;
use softskin_replay::{read_log, simulate_chain};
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
    let out = common::log_path("diagnose-chain", tag);
    let o = common::sweep(set.iter().map(|s| s.to_string()).collect(), steps, seed);
    simulate_chain(model, tag, &o, &out).unwrap();
    let log = read_log(&out).unwrap();
    let noise = common::checked_noise(&log);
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

/// The effects the first step of `d` tried.
fn first_candidates(d: &softskin_fit::Diagnosis<ChainFile>) -> Vec<&str> {
    d.steps[0]
        .candidates
        .iter()
        .map(|c| c.effect.as_str())
        .collect()
}

/// The report's step rows keep to its header's columns (a chain's longer
/// effect names widen the effect column): each row's training error ends
/// where the header's `train %` does.
fn assert_columns_line_up(text: &str) {
    let mut lines = text.lines().skip(1);
    let header = lines.next().unwrap();
    let end = header.find("train %").unwrap() + "train %".len();
    let rows: Vec<&str> = lines
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert!(rows.len() >= 2, "{text}");
    for row in rows {
        let b = row.as_bytes();
        assert!(
            b[end - 1].is_ascii_digit() && &row[end..end + 2] == "  ",
            "a row out of its columns:\n{header}\n{row}"
        );
    }
}

/// Each of `expected` is among `names`.
fn assert_tried(names: &[&str], expected: &[&str]) {
    for c in expected {
        assert!(names.contains(c), "{c} not tried: {names:?}");
    }
}

fn arm2_with(set: &str) -> ChainModel {
    softskin_model::load_chain("arm2-dragonskin10")
        .unwrap()
        .with_set(set)
        .unwrap()
}

#[test]
fn gravity_of_one_segment_is_named_on_that_segment() {
    let t0 = Instant::now();
    let start = arm2_with("segments[1].model.features.gravity=false");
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
    assert_eq!(d.steps[0].effect, None, "{text}");
    assert_eq!(
        d.named.first().map(String::as_str),
        Some("segments[1]: G"),
        "the hidden gravity of segment 1 not named first\n{text}"
    );
    assert_columns_line_up(&text);
    let (before, after) = (d.steps[0].held_out_error, d.steps[1].held_out_error);
    let best = assess(&truth, &data, &settings).unwrap().held_out_error;
    eprintln!(
        "arm2 segments[1]: G hidden: {} samples, held-out eq. 20 {before:.3} % -> {after:.3} % \
         (truth {best:.3} %), {:.1} s",
        data.len(),
        t0.elapsed().as_secs_f64()
    );
    assert!(
        after <= 0.6 * before,
        "{after} % vs start {before} %\n{text}"
    );
    assert!(after <= 1.2 * best, "{after} % vs truth {best} %\n{text}");
    // the parameters are named per segment, the final model is the chain
    // file with gravity switched on where it was missing
    let fitted: Vec<&str> = d.steps[0].fitted.iter().map(|f| f.name.as_str()).collect();
    assert!(
        fitted.contains(&"segments[0].model.body.youngs_modulus")
            && fitted.contains(&"segments[1].model.paths[3].interface_stiffness"),
        "{fitted:?}"
    );
    let m = |i: usize| d.model.segments[i].model.as_ref().unwrap();
    assert!(m(0).features.gravity && m(1).features.gravity);
    assert!(d.model.build().is_ok());
    let json = serde_json::to_value(&d).unwrap();
    assert_eq!(json["steps"][1]["effect"], "segments[1]: G");
    assert_eq!(
        json["model"]["segments"][1]["model"]["features"]["gravity"],
        true
    );
    // the candidates were each effect on each segment
    let names = first_candidates(&d);
    assert_tried(
        &names,
        &[
            "segments[0]: torsion",
            "segments[1]: torsion",
            "segments[1]: distributed",
        ],
    );
    assert!(
        !names.contains(&"segments[0]: G"),
        "segment 0 has gravity: {names:?}"
    );
}

#[test]
fn nothing_is_named_when_the_truth_is_the_chain() {
    let t0 = Instant::now();
    let model = softskin_model::load_chain("arm2-dragonskin10").unwrap();
    let (start, _, data) = chain_log(&model, &[], 3, 42, "arm2-null");
    let d = diagnose(&start, &data, &DiagnoseSettings::default()).unwrap();
    let text = d.to_text();
    eprintln!(
        "arm2 null: {} samples, held-out eq. 20 {:.3} %, misfit {:.2}, {:.1} s",
        data.len(),
        d.steps[0].held_out_error,
        d.misfit,
        t0.elapsed().as_secs_f64()
    );
    assert!(d.named.is_empty(), "{text}");
    assert!(d.faults.is_empty() && d.misfit < 1.5, "{text}");
    assert!(
        d.conclusion
            .starts_with("no effect of the catalog explains the rest"),
        "{text}"
    );
    // the final model switches nothing on: only its values were fitted
    for (a, b) in d.model.segments.iter().zip(start.segments.iter()) {
        let (a, b) = (a.model.as_ref().unwrap(), b.model.as_ref().unwrap());
        assert_eq!(a.features, b.features);
    }
}

#[test]
fn an_arm_of_three_mixed_segments_is_diagnosed() {
    let t0 = Instant::now();
    let model = softskin_model::load_chain("arm3-mixed").unwrap();
    let (start, _, data) = chain_log(&model, &[], 2, 43, "arm3-null");
    let d = diagnose(&start, &data, &DiagnoseSettings::default()).unwrap();
    let text = d.to_text();
    eprintln!(
        "arm3 null: {} samples, held-out eq. 20 {:.3} % -> {:.3} %, misfit {:.2}, named {:?}, {:.1} s\n{text}",
        data.len(),
        d.steps[0].held_out_error,
        d.steps.last().unwrap().held_out_error,
        d.misfit,
        d.named,
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(d.samples, 36);
    assert!(d.steps[0].held_out_error.is_finite(), "{text}");
    // truth = model: nothing named, the misfit that of the noise
    assert!(d.named.is_empty(), "{text}");
    assert!(d.misfit < 1.5, "{text}");
    // every segment's candidates, named by segment
    let names = first_candidates(&d);
    assert_tried(
        &names,
        &[
            "segments[0]: torsion",
            "segments[1]: stiffening",
            "segments[2]: distributed",
        ],
    );
}

#[test]
fn a_payload_the_chain_file_lacks_is_named_and_weighed() {
    let t0 = Instant::now();
    let model = softskin_model::load_chain("arm2-dragonskin10").unwrap();
    let (start, truth, data) = chain_log(&model, &["payload.mass=0.02"], 3, 44, "arm2-payload");
    let settings = DiagnoseSettings::default();
    let d = diagnose(&start, &data, &settings).unwrap();
    let text = d.to_text();
    let (before, after) = (d.steps[0].held_out_error, d.steps[1].held_out_error);
    let best = assess(&truth, &data, &settings).unwrap().held_out_error;
    let mass = d.steps[1]
        .fitted
        .iter()
        .find(|f| f.name == "payload.mass")
        .unwrap_or_else(|| panic!("no payload.mass fitted\n{text}"));
    eprintln!(
        "arm2 payload 0.02 kg hidden: held-out eq. 20 {before:.3} % -> {after:.3} % (truth \
         {best:.3} %), payload.mass = {:.4} +- {:.4} kg, {:.1} s",
        mass.value,
        mass.std,
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(
        d.named.first().map(String::as_str),
        Some("payload"),
        "{text}"
    );
    assert!((mass.value - 0.02).abs() < 0.002, "{text}");
    assert!(
        after <= 0.7 * before,
        "{after} % vs start {before} %\n{text}"
    );
    assert!(after <= 1.2 * best, "{after} % vs truth {best} %\n{text}");
    assert!((d.model.payload.mass - mass.value).abs() < 1e-12);
}

/// arm3-mixed with its tip segment's gravity hidden (slow, about 70 s on
/// 2 cores: `cargo test --release -p softskin-fit --test diagnose_chain --
/// --ignored`): `segments[2]: G` named, and nothing else, ending at the
/// truth's held-out error; docs/chains.md. Before a chain's candidates
/// were assessed from the given values too, this fit stayed at 1.8 % and
/// named a payload and sensor offsets after it.
#[test]
#[ignore]
fn arm3_with_the_tip_segments_gravity_hidden() {
    let t0 = Instant::now();
    let start = softskin_model::load_chain("arm3-mixed")
        .unwrap()
        .with_set("segments[2].model.features.gravity=false")
        .unwrap();
    let (start, truth, data) = chain_log(
        &start,
        &["segments[2].model.features.gravity=true"],
        2,
        43,
        "arm3-g2",
    );
    let settings = DiagnoseSettings::default();
    let d = diagnose(&start, &data, &settings).unwrap();
    let text = d.to_text();
    let best = assess(&truth, &data, &settings).unwrap().held_out_error;
    let errors: Vec<String> = d
        .steps
        .iter()
        .map(|s| format!("{:.3} %", s.held_out_error))
        .collect();
    eprintln!(
        "arm3 segments[2]: G hidden: {} samples, named {:?}, held-out eq. 20 by step {errors:?} \
         (truth {best:.3} %), misfit {:.2}, {:.1} s\n{text}",
        data.len(),
        d.named,
        d.misfit,
        t0.elapsed().as_secs_f64()
    );
    // the same effect added at the given values (not the fitted ones)
    let g = softskin_fit::effects::effect("G").unwrap();
    let given = assess(&start.with_effect(Some(2), g.as_ref()), &data, &settings).unwrap();
    eprintln!(
        "from the given values: held-out {:.3} %, misfit {:.2}, status {:?} after {} iterations",
        given.held_out_error,
        given.misfit(),
        given.calibration.status,
        given.calibration.iterations
    );
    assert_eq!(d.named, ["segments[2]: G"], "{text}");
    let after = d.steps[1].held_out_error;
    assert!(after <= 1.2 * best, "{after} % vs truth {best} %\n{text}");
}
