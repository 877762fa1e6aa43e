//! `softskin loop` (issue 16 item 3): feedforward and closed-loop blocks
//! side by side (text and `--json`), the closed-loop run written with `-o`
//! and a user's file never replaced without `--force`, one-line errors.

use std::path::PathBuf;

mod common;
use common::softskin;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-cli-loop-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn json_gives_both_blocks_and_the_closed_loop_beats_a_wrong_model() {
    let (code, out, err) = softskin(&[
        "loop",
        "--set",
        "body.youngs_modulus=259.2e3",
        "--duration",
        "3",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for block in ["feedforward", "closed_loop"] {
        let b = &v[block];
        for key in ["tracking_error_percent", "worst_error", "command_variation"] {
            assert!(
                b[key].as_f64().is_some_and(f64::is_finite),
                "{block}.{key}: {b}"
            );
        }
        assert!(b["tick_us"]["median"].as_f64().is_some_and(|t| t > 0.0));
        assert!(b["tick_us"]["max"].as_f64() >= b["tick_us"]["median"].as_f64());
    }
    assert_eq!(v["ticks"], 3000);
    let (f, c) = (
        v["feedforward"]["tracking_error_percent"].as_f64().unwrap(),
        v["closed_loop"]["tracking_error_percent"].as_f64().unwrap(),
    );
    assert!(c < 0.6 * f, "closed loop {c} % vs feedforward {f} %");
    assert!((v["ratio"].as_f64().unwrap() - c / f).abs() < 1e-12);
}

#[test]
fn text_names_both_runs() {
    let (code, out, err) = softskin(&["loop", "--protocol", "square", "--duration", "0.3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("feedforward") && out.contains("closed loop"),
        "{out}"
    );
    assert!(out.contains("eq. 20") && out.contains("us median"), "{out}");
}

#[test]
fn the_output_is_written_and_never_replaced_without_force() {
    let d = dir("out");
    let out = d.join("run.mcap");
    std::fs::write(&out, b"a user's file").unwrap();
    let args = ["loop", "--duration", "0.1", "-o", out.to_str().unwrap()];
    let (code, _, err) = softskin(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.starts_with("softskin: error:") && err.trim().lines().count() == 1,
        "{err}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"a user's file");
    let mut forced = args.to_vec();
    forced.push("--force");
    let (code, text, err) = softskin(&forced);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("wrote"), "{text}");
    let (code, info, err) = softskin(&["info", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(info.contains("/loop/target"), "{info}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_arguments_are_one_line_errors() {
    for args in [
        vec!["loop", "--rate", "0"],
        vec!["loop", "--duration", "nan"],
        vec!["loop", "--rate", "1e6", "--duration", "10"],
        vec!["loop", "--time-constant", "-1"],
        vec!["loop", "--max-rate", "0"],
        vec!["loop", "--set", "features.gravity=true"],
        vec!["loop", "--model", "no-such-preset"],
        vec!["loop", "--protocol", "circle"],
    ] {
        let (code, _, err) = softskin(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.starts_with("softskin: error:") && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}
