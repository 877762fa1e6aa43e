//! `softskin replay A B C --output-dir DIR` (issue 18): one line per file,
//! the closing count, exit codes, `--json` as one array, and the batches
//! refused before anything runs.

use std::path::{Path, PathBuf};

mod common;
use common::softskin;

const FIXTURES: [&str; 3] = [
    "parallel-dragonskin10-sweep.mcap",
    "parallel-dragonskin10-spiral.mcap",
    "twisting-dragonskin10-sweep.mcap",
];

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-cli-many-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The fixture logs copied into `d`.
fn copies(d: &Path) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/logs");
    FIXTURES
        .iter()
        .map(|n| {
            let p = d.join(n);
            std::fs::copy(root.join(n), &p).unwrap();
            p
        })
        .collect()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn out_name(input: &Path) -> String {
    format!(
        "{}.replay.mcap",
        input.file_stem().unwrap().to_string_lossy()
    )
}

#[test]
fn several_inputs_into_a_new_folder() {
    let d = dir("ok");
    let inputs = copies(&d);
    let out = d.join("replayed/today");
    let mut args = vec!["replay"];
    args.extend(inputs.iter().map(|p| s(p)));
    args.extend(["--output-dir", s(&out), "--threads", "2"]);
    let (code, text, err) = softskin(&args);
    assert_eq!(code, 0, "{text}\n{err}");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    assert_eq!(lines[3], "3 replayed, 0 failed");
    for input in &inputs {
        let o = out.join(out_name(input));
        assert!(o.is_file(), "{}", o.display());
        let l = lines[..3]
            .iter()
            .find(|l| l.starts_with(&format!("{} -> ", input.display())))
            .unwrap_or_else(|| panic!("a line for {}: {text}", input.display()));
        assert!(l.contains(&format!("-> {}:", o.display())), "{l}");
        assert!(l.contains(" = out ") && l.contains("eq. 20 error"), "{l}");
    }
    // again: the outputs exist now, each file fails alone; --force replaces them
    let (code, text, err) = softskin(&args);
    assert_eq!(code, 1, "{text}\n{err}");
    assert_eq!(text.lines().last(), Some("0 replayed, 3 failed"), "{text}");
    assert!(text.contains("exists (--force to overwrite it)"), "{text}");
    args.push("--force");
    let (code, text, err) = softskin(&args);
    assert_eq!(code, 0, "{text}\n{err}");
}

#[test]
fn a_bad_and_a_cut_file_among_good_ones_exit_1() {
    let d = dir("bad");
    let inputs = copies(&d);
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not mcap").unwrap();
    let cut = d.join("cut.mcap");
    let b = std::fs::read(&inputs[1]).unwrap();
    std::fs::write(&cut, &b[..b.len() / 2]).unwrap();
    let out = d.join("out");
    let (code, text, err) = softskin(&[
        "replay",
        s(&inputs[0]),
        s(&junk),
        s(&cut),
        s(&inputs[2]),
        "--output-dir",
        s(&out),
    ]);
    assert_eq!(code, 1, "{text}\n{err}");
    assert_eq!(
        text.lines().last(),
        Some("3 replayed (1 of them incomplete), 1 failed"),
        "{text}"
    );
    assert!(
        text.contains(&format!("{}: failed: ", junk.display()))
            && text.contains("not a readable MCAP file"),
        "{text}"
    );
    assert!(text.contains("; incomplete: input"), "{text}");
    let last = err.trim_end().lines().last().unwrap();
    assert!(
        last.starts_with("softskin: error: 2 of 4 logs not replayed whole")
            && last.contains(&*junk.to_string_lossy()),
        "{err}"
    );
    // the good ones and the cut one (finished up to the cut) were written
    for i in [&inputs[0], &cut, &inputs[2]] {
        assert!(out.join(out_name(i)).is_file(), "{}", i.display());
    }
    assert!(!out.join("junk.replay.mcap").exists());
}

#[test]
fn json_is_one_array_in_input_order() {
    let d = dir("json");
    let inputs = copies(&d);
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not mcap").unwrap();
    let out = d.join("out");
    let (code, text, err) = softskin(&[
        "replay",
        s(&inputs[1]),
        s(&junk),
        s(&inputs[0]),
        "--output-dir",
        s(&out),
        "--json",
    ]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).expect("stdout is one JSON value");
    let a = v.as_array().expect("an array");
    assert_eq!(a.len(), 3);
    for (k, input) in [(0, &inputs[1]), (2, &inputs[0])] {
        let e = &a[k];
        assert_eq!(e["input"], s(input));
        assert_eq!(e["complete"], true);
        let n = e["samples"]["input"].as_u64().unwrap();
        assert!(n > 0);
        assert_eq!(
            n,
            e["samples"]["output"].as_u64().unwrap() + e["samples"]["rejected"].as_u64().unwrap()
        );
        assert!(e["log"]["messages"].as_u64().unwrap() > n, "{e}");
        assert!(e["markers"]["estimate"]["overall"].is_number());
        assert!(e.get("failed").is_none());
    }
    assert_eq!(a[1]["input"], s(&junk));
    assert_eq!(a[1]["failed"], true);
    assert_eq!(a[1]["complete"], false);
    assert!(a[1]["error"]
        .as_str()
        .unwrap()
        .contains("not a readable MCAP file"));
    // a single input keeps its one object
    let (code, text, err) = softskin(&["replay", s(&inputs[2]), "--output-dir", s(&out), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v.is_object() && v["samples"]["input"].as_u64().unwrap() > 0);
    assert!(out.join(out_name(&inputs[2])).is_file());
}

#[test]
fn batches_refused_before_anything_runs_exit_2() {
    let d = dir("refused");
    let inputs = copies(&d);
    // -o with two inputs
    let (code, _, err) = softskin(&[
        "replay",
        s(&inputs[0]),
        s(&inputs[1]),
        "-o",
        s(&d.join("o.mcap")),
    ]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("-o/--output") && err.contains("--output-dir"),
        "{err}"
    );
    assert!(!d.join("o.mcap").exists());
    // the same file name from two folders into one
    let (a, b) = (d.join("a"), d.join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    std::fs::copy(&inputs[0], a.join("x.mcap")).unwrap();
    std::fs::copy(&inputs[2], b.join("x.mcap")).unwrap();
    let out = d.join("out");
    let (code, _, err) = softskin(&[
        "replay",
        s(&a.join("x.mcap")),
        s(&b.join("x.mcap")),
        "--output-dir",
        s(&out),
    ]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains(s(&a.join("x.mcap"))) && err.contains(s(&b.join("x.mcap"))),
        "names both: {err}"
    );
    assert!(!out.exists(), "nothing written, not even the folder");
    // -o and --output-dir together
    let (code, _, err) = softskin(&[
        "replay",
        s(&inputs[0]),
        "-o",
        s(&d.join("o.mcap")),
        "--output-dir",
        s(&out),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--output-dir"), "{err}");
    // a --topics entry no input has
    let (code, _, err) = softskin(&[
        "replay",
        s(&inputs[0]),
        s(&inputs[1]),
        "--output-dir",
        s(&out),
        "--topics",
        "/skin/sensors,/no/such",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("\"/no/such\" is not a topic of any of the 2 inputs"),
        "{err}"
    );
    assert!(!out.exists());
}
