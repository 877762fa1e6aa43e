//! `softskin diagnose | factorial` on small simulated logs: the hidden
//! effect named first and written into the model, nothing named on a log
//! whose truth is the model, the factorial table, one-line errors.

use std::path::{Path, PathBuf};

mod common;
use common::softskin;

const PRESET: &str = "parallel-ecoflex0050";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "softskin-cli-diagnose-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small sweep log simulated from the full preset (the truth is the
/// preset, which is attached), noise 0.1 mm sensors / 0.2 mm markers.
fn full_log(d: &Path) -> PathBuf {
    let log = d.join("full.mcap");
    let (code, _, err) = softskin(&[
        "simulate",
        "--model",
        PRESET,
        "--protocol",
        "sweep",
        "--steps",
        "8",
        "--sensor-noise",
        "0.1",
        "--marker-noise",
        "0.2",
        "--seed",
        "3",
        "-o",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    log
}

/// The preset with `edit` applied, written as TOML into `d`.
fn model_file(d: &Path, name: &str, edit: impl Fn(&mut softskin_model::ModelFile)) -> PathBuf {
    let mut m = softskin_model::preset(PRESET).unwrap();
    edit(&mut m);
    let p = d.join(name);
    std::fs::write(&p, m.to_toml_string().unwrap()).unwrap();
    p
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn one_line_error(code: i32, err: &str, expected_code: i32, needles: &[&str]) {
    assert_eq!(code, expected_code, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.starts_with("softskin: error: "), "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
}

/// The progress lines of `cmd` on stderr (`softskin: {cmd}: ...`), without
/// the prefix; every stderr line must be one.
fn progress_lines<'a>(err: &'a str, cmd: &str) -> Vec<&'a str> {
    let prefix = format!("softskin: {cmd}: ");
    err.lines()
        .map(|l| {
            l.strip_prefix(&prefix)
                .unwrap_or_else(|| panic!("not a progress line of {cmd}: {l:?}\n{err}"))
        })
        .collect()
}

#[test]
fn hidden_gravity_is_named_first_and_the_written_model_has_it() {
    let d = dir("gravity");
    let log = full_log(&d);
    let start = model_file(&d, "nograv.toml", |m| m.features.gravity = false);
    let (report, better) = (d.join("r.json"), d.join("better.toml"));
    let (code, text, err) = softskin(&[
        "diagnose",
        s(&log),
        "--model",
        s(&start),
        "--report",
        s(&report),
        "--write-model",
        s(&better),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("named: G"), "{text}");
    // progress on stderr: the inputs at once, the starting model, every
    // candidate of every step as it finishes, each effect added
    let p = progress_lines(&err, "diagnose");
    assert!(
        p[0].starts_with("36 samples, 3-fold cross-validation; model: --model "),
        "{err}"
    );
    assert!(p[1].starts_with("starting model: train "), "{err}");
    assert!(p[1].contains("held-out ") && p[1].contains(" %"), "{err}");
    let step1: Vec<&&str> = p
        .iter()
        .filter(|l| l.starts_with("step 1: candidate "))
        .collect();
    // the preset lacks G (lumped or distributed), torsion and stiffening,
    // and each of its four sensors may have one of three faults: 16
    // candidates at step 1
    assert_eq!(step1.len(), 16, "{err}");
    for (k, l) in step1.iter().enumerate() {
        assert!(
            l.starts_with(&format!("step 1: candidate {}/16 ", k + 1)),
            "{l}"
        );
        assert!(
            l.contains("held-out ") && l.contains("score improvement"),
            "{l}"
        );
    }
    assert!(
        step1.iter().any(|l| l.contains(" G (gravity): held-out ")),
        "{err}"
    );
    assert!(
        step1
            .iter()
            .any(|l| l.contains(" sensor 3 offset (sensor fault: offset): held-out ")),
        "{err}"
    );
    assert!(
        p.iter().any(|l| l.starts_with("step 1: added G: train ")),
        "{err}"
    );
    assert!(
        !text.contains("candidate 1/"),
        "progress stays off stdout: {text}"
    );
    assert!(
        text.contains("markers 0.200 mm (recorded in the log)"),
        "{text}"
    );
    assert!(text.contains(&format!("--model {}", s(&start))), "{text}");
    let r = json(&std::fs::read_to_string(&report).unwrap());
    let steps = r["steps"].as_array().unwrap();
    assert!(steps[0]["effect"].is_null(), "{}", steps[0]);
    assert_eq!(steps[1]["effect"], "G");
    assert_eq!(r["named"][0], "G");
    let (e0, e1) = (
        steps[0]["held_out_error"].as_f64().unwrap(),
        steps[1]["held_out_error"].as_f64().unwrap(),
    );
    assert!(e1 < 0.8 * e0, "held-out error {e0} % -> {e1} %");
    assert!((r["input"]["noise"]["marker"].as_f64().unwrap() - 0.2e-3).abs() < 1e-12);
    let m = softskin_model::load_file(&better).unwrap();
    assert!(m.features.gravity, "the written model has no gravity");
    assert!(!softskin_model::load_file(&start).unwrap().features.gravity);
    // written through a temporary file: nothing else left beside
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["better.toml", "full.mcap", "nograv.toml", "r.json"],
        "{names:?}"
    );
}

#[test]
fn a_log_whose_truth_is_the_model_names_nothing() {
    let d = dir("null");
    let log = full_log(&d);
    let (code, text, err) = softskin(&["diagnose", s(&log), "--json", "--marker-noise", "0.25"]);
    assert_eq!(code, 0, "{err}");
    let r = json(&text);
    assert_eq!(
        r["named"].as_array().unwrap().len(),
        0,
        "{}",
        r["conclusion"]
    );
    assert_eq!(r["steps"].as_array().unwrap().len(), 1);
    assert!(r["conclusion"]
        .as_str()
        .unwrap()
        .contains("no effect of the catalog"));
    assert!(r["input"]["model"]
        .as_str()
        .unwrap()
        .starts_with("the log's"));
    let src = r["input"]["noise"]["source"].as_str().unwrap();
    assert!(src.contains("0.250 mm (--marker-noise)"), "{src}");
    assert!(src.contains("0.100 mm (recorded in the log)"), "{src}");
}

#[test]
fn bad_inputs_give_one_line_and_a_non_zero_exit() {
    let d = dir("bad");
    let log = full_log(&d);
    let missing = d.join("missing.mcap");
    let (code, _, err) = softskin(&["diagnose", s(&missing)]);
    one_line_error(code, &err, 2, &["missing.mcap", "no such file"]);
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not an mcap file at all").unwrap();
    let (code, _, err) = softskin(&["diagnose", s(&junk)]);
    one_line_error(code, &err, 2, &["junk.mcap", "MCAP"]);
    let (code, _, err) = softskin(&["factorial", s(&junk)]);
    one_line_error(code, &err, 2, &["junk.mcap"]);
    let (code, _, err) = softskin(&["diagnose", s(&log), "--effects", "G,gravity"]);
    one_line_error(code, &err, 2, &["--effects", "\"gravity\"", "stiffening"]);
    let three = model_file(&d, "three.toml", |m| {
        m.paths.pop();
    });
    for cmd in ["diagnose", "factorial"] {
        let (code, _, err) = softskin(&[cmd, s(&log), "--model", s(&three)]);
        one_line_error(code, &err, 2, &["actuator"]);
    }
    let (code, _, err) = softskin(&["diagnose", s(&log), "--model", "no-such-preset"]);
    one_line_error(
        code,
        &err,
        2,
        &["--model \"no-such-preset\"", "the presets are"],
    );
    let (code, _, err) = softskin(&["diagnose", s(&log), "--folds", "1"]);
    one_line_error(code, &err, 2, &["--folds"]);
    let (code, _, err) = softskin(&["diagnose", s(&log), "--sensor-noise=-1"]);
    one_line_error(code, &err, 2, &["--sensor-noise"]);
    // an output that cannot be written: refused before the run, nothing left behind
    let report = d.join("no-such-dir").join("r.json");
    let (code, _, err) = softskin(&["diagnose", s(&log), "--report", s(&report)]);
    one_line_error(code, &err, 2, &["--report", "r.json", "does not exist"]);
    assert!(!d.join("no-such-dir").exists());
}

#[test]
fn factorial_prints_sixteen_rows_and_ranks_all_four_first() {
    let d = dir("factorial");
    let log = full_log(&d);
    let (code, text, err) = softskin(&["factorial", s(&log)]);
    assert_eq!(code, 0, "{err}");
    // one progress line per combination, as each finishes, then nothing else
    let p = progress_lines(&err, "factorial");
    assert_eq!(p.len(), 17, "{err}");
    assert!(
        p[0].starts_with("36 samples, 3-fold cross-validation; model: the log's"),
        "{err}"
    );
    let mut names: Vec<&str> = Vec::new();
    for (k, l) in p[1..].iter().enumerate() {
        let rest = l
            .strip_prefix(&format!("combination {}/16 ", k + 1))
            .unwrap_or_else(|| panic!("{l}"));
        let (name, after) = rest.split_once(": ").unwrap_or_else(|| panic!("{l}"));
        assert!(
            after.starts_with("train ") && after.contains("held-out "),
            "{l}"
        );
        names.push(name);
    }
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), 16, "every combination once: {names:?}");
    let lines: Vec<&str> = text.lines().collect();
    let header = lines
        .iter()
        .position(|l| l.starts_with("combination"))
        .unwrap();
    let rows = &lines[header + 1..];
    assert_eq!(rows.len(), 16, "{text}");
    assert!(rows[0].starts_with("C/G/F/I "), "{text}");
    assert!(rows.iter().any(|r| r.starts_with("none ")), "{text}");
    let (code, text, err) = softskin(&["factorial", s(&log), "--json", "--folds", "2"]);
    assert_eq!(code, 0, "{err}");
    let r = json(&text);
    let c = r["combinations"].as_array().unwrap();
    assert_eq!(c.len(), 16);
    assert_eq!(c[0]["name"], "C/G/F/I");
    assert_eq!(
        c[0]["features"],
        serde_json::json!([true, true, true, true])
    );
    let e: Vec<f64> = c
        .iter()
        .map(|x| x["held_out_error"].as_f64().unwrap())
        .collect();
    assert!(e.windows(2).all(|w| w[0] <= w[1]), "{e:?}");
}

/// Issue 15's crash: compressibility and gravity both hidden on the EcoFlex
/// parallel preset (sweep) ended the run with "solver: Non-invertible
/// matrix": a finite-difference step into a pressure range the model could
/// not solve made a derivative of 1e9 and Gauss-Newton's normal matrix
/// singular. The run now finishes (what it names is issue 15's to settle).
#[test]
fn hidden_compressibility_and_gravity_on_ecoflex_do_not_end_the_run() {
    let d = dir("cg-ecoflex");
    let mut m = softskin_model::preset("parallel-ecoflex0050").unwrap();
    m.features.compressibility = false;
    m.features.gravity = false;
    let model = d.join("eco.toml");
    std::fs::write(&model, m.to_toml_string().unwrap()).unwrap();
    let log = d.join("cg.mcap");
    let (code, _, err) = softskin(&[
        "simulate",
        "--model",
        s(&model),
        "--protocol",
        "sweep",
        "--steps",
        "30",
        "--sensor-noise",
        "0.1",
        "--marker-noise",
        "0.2",
        "--set",
        "features.compressibility=true",
        "--set",
        "features.gravity=true",
        "-o",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = softskin(&["diagnose", s(&log), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert!(
        v["steps"].as_array().is_some_and(|s| !s.is_empty()),
        "{out}"
    );
}

/// Issue 15: a noise-free log (`simulate` without noise records 0) could
/// not be diagnosed ("noise.marker: must be finite and > 0, got 0"); the
/// default noise now weighs its residuals, with a warning that says so.
#[test]
fn a_noise_free_log_is_diagnosed_with_the_default_noise_and_a_warning() {
    let d = dir("noise-free");
    let log = d.join("clean.mcap");
    let (code, _, err) = softskin(&[
        "simulate",
        "--protocol",
        "sweep",
        "--steps",
        "10",
        "-o",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = softskin(&["diagnose", s(&log), "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("softskin: warning:") && l.contains("zero noise")),
        "{err}"
    );
    let v = json(&out);
    assert!(v["named"].as_array().is_some_and(|n| n.is_empty()), "{out}");
}

/// An arm's log (issue 21): `arm2-dragonskin10` without gravity on its
/// upper segment attached, the truth with it (a short sweep, 32 samples).
#[test]
fn a_chain_log_is_diagnosed_per_segment_and_the_written_model_is_a_chain_file() {
    let d = dir("chain");
    let start = softskin_model::load_chain("arm2-dragonskin10")
        .unwrap()
        .with_set("segments[1].model.features.gravity=false")
        .unwrap();
    let start_file = d.join("arm2-nograv1.toml");
    std::fs::write(&start_file, start.to_toml_string().unwrap()).unwrap();
    let log = d.join("arm2.mcap");
    let (code, _, err) = softskin(&[
        "simulate",
        "--model",
        s(&start_file),
        "--set",
        "segments[1].model.features.gravity=true",
        "--protocol",
        "sweep",
        "--steps",
        "3",
        "--sensor-noise",
        "0.1",
        "--marker-noise",
        "0.2",
        "--seed",
        "5",
        "-o",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    // the log's own (attached) chain file
    let (report, better) = (d.join("r.json"), d.join("better.toml"));
    let (code, text, err) = softskin(&[
        "diagnose",
        s(&log),
        "--report",
        s(&report),
        "--write-model",
        s(&better),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("named: segments[1]: G"), "{text}");
    let p = progress_lines(&err, "diagnose");
    assert!(
        p[0].starts_with("32 samples, 3-fold cross-validation; model: the log's"),
        "{err}"
    );
    assert!(
        p.iter()
            .any(|l| l.contains(" segments[1]: G (gravity): held-out ")),
        "{err}"
    );
    let r = json(&std::fs::read_to_string(&report).unwrap());
    assert_eq!(r["named"][0], "segments[1]: G");
    assert_eq!(r["steps"][1]["effect"], "segments[1]: G");
    let fitted = r["steps"][0]["fitted"].as_array().unwrap();
    assert!(
        fitted
            .iter()
            .any(|f| f["name"] == "segments[1].model.body.youngs_modulus"),
        "{fitted:?}"
    );
    let (e0, e1) = (
        r["steps"][0]["held_out_error"].as_f64().unwrap(),
        r["steps"][1]["held_out_error"].as_f64().unwrap(),
    );
    assert!(e1 < 0.8 * e0, "held-out error {e0} % -> {e1} %");
    // the written model is a chain file, gravity now on the upper segment
    let c = softskin_model::load_chain(s(&better)).unwrap();
    assert!(c.from_chain_file && c.models.len() == 2);
    assert!(c.models[0].features.gravity && c.models[1].features.gravity);
    // --model naming a chain preset (here the truth, gravity on both):
    // no effect of those tried is missing
    let (code, text, err) = softskin(&[
        "diagnose",
        s(&log),
        "--model",
        "arm2-dragonskin10",
        "--effects",
        "G",
        "--no-sensor-faults",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("model: --model arm2-dragonskin10"), "{text}");
    assert!(text.contains("named: nothing"), "{text}");
    // a segment's model for an arm's log: one line, the sizes named
    let (code, _, err) = softskin(&["diagnose", s(&log), "--model", PRESET]);
    one_line_error(code, &err, 2, &["actuators"]);
    let _ = std::fs::remove_dir_all(&d);
}
