//! `softskin paper` (issue 17 item 4): the table of `softskin.paper.table()`
//! on the command line, `--json` rows with their verdicts, one-line errors.

mod common;
use common::softskin;

#[test]
fn the_default_table_covers_all_three_seeds_with_a_verdict_per_row() {
    let (code, out, err) = softskin(&["paper"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.trim_end().lines().collect();
    assert!(lines[0].starts_with("quantity") && lines[0].contains("verdict"));
    let last = lines.last().copied().unwrap_or_default();
    let n: usize = last.split_whitespace().next().unwrap().parse().unwrap();
    assert!(n >= 29, "{last}");
    assert_eq!(lines.len(), n + 2, "{out}");
    for q in [
        "max_travel",
        "bending_angle_30kPa_reduced_order",
        "zero_translation_theta0",
    ] {
        assert!(out.contains(q), "no {q} row");
    }
    // every row has a verdict column: PASS, MISS or - (nothing to meet)
    for l in &lines[1..=n] {
        assert!(
            l.contains(" PASS ") || l.contains(" MISS ") || l.contains(" -        "),
            "{l}"
        );
    }
}

#[test]
fn json_rows_keep_signs_and_say_what_passes() {
    let (code, out, err) = softskin(&["paper", "--seed", "002", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert!(rows
        .iter()
        .all(|r| r["source"].as_str().unwrap().starts_with("seed002")));
    let (p, m, z) = (
        v["passed"].as_u64().unwrap(),
        v["missed"].as_u64().unwrap(),
        v["nothing_to_meet"].as_u64().unwrap(),
    );
    assert_eq!((p + m + z) as usize, rows.len());
    for r in rows {
        match r["kind"].as_str().unwrap() {
            "axis_extent" | "not_reported" => assert!(r["passes"].is_null(), "{r}"),
            _ => assert!(r["passes"].is_boolean(), "{r}"),
        }
    }
    // the bound row: a negative admissible dE is a miss, its sign kept
    let de = rows
        .iter()
        .find(|r| r["quantity"] == "accuracy_modulus")
        .unwrap();
    if de["model"].as_f64().unwrap() < 75.0 {
        assert_eq!(de["passes"], false, "{de}");
    }
}

#[test]
fn a_preset_selects_its_row() {
    let (code, out, err) = softskin(&[
        "paper",
        "--seed",
        "000",
        "--preset",
        "parallel-dragonskin10",
        "--steps",
        "4",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["case"], "parallel-dragonskin10");
    assert_eq!(rows[0]["paper"], 67.0);
}

#[test]
fn bad_arguments_are_one_line_errors() {
    for (args, want) in [
        (vec!["paper", "--seed", "003"], "003"),
        (vec!["paper", "--seed", "000", "--preset", "nope"], "nope"),
        (vec!["paper", "--seed", "000", "--steps", "0"], "--steps 0"),
    ] {
        let (code, out, err) = softskin(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
