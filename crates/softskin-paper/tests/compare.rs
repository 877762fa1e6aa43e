//! The comparison with the papers: the tables parse, the verdict rule keeps
//! signs and never judges what the paper does not give, and the default
//! comparison covers all three seeds with a verdict on every reported row.

use softskin_paper::tables::{load, names, parse, text};
use softskin_paper::{compare, text_table, CompareSettings, Judge, Kind, PaperError, Seed, Values};

fn values(paper: f64, model: f64) -> Values<'static> {
    Values {
        quantity: "max_travel",
        case: "test",
        paper,
        model,
        units: "mm",
        source: "test",
    }
}

#[test]
fn every_shipped_table_parses_with_its_header() {
    assert_eq!(names().len(), 17);
    for name in names() {
        let t = load(name).expect(name);
        assert!(!t.seed.is_empty(), "{name}: no seed line");
        assert!(!t.header.is_empty() && !t.rows.is_empty(), "{name}: empty");
    }
    let t = load("seed002_results").expect("results");
    assert_eq!(t.quantity("pure_rotation_theta0").expect("row"), 55.0);
    assert_eq!(
        t.cell("pure_rotation_theta0", "section").expect("cell"),
        "III.C"
    );
    assert!(text("seed000_max_travel.csv").is_ok());
}

#[test]
fn bad_tables_and_names_are_errors_that_say_what_is_wrong() {
    let e = load("no_such_table").expect_err("unknown");
    assert!(matches!(e, PaperError::UnknownTable { .. }), "{e}");
    let e = parse("t", "# seed: s\na,b\n1,2,3\n").expect_err("ragged");
    assert!(e.to_string().contains("line 3"), "{e}");
    let e = parse("t", "# seed: s\n").expect_err("no header");
    assert!(e.to_string().contains("no header"), "{e}");
    let e = parse("t", "a,b\n\"1,2\n").expect_err("open quote");
    assert!(e.to_string().contains("quoted"), "{e}");
    let t = parse("t", "a,b\n\"x, \"\"y\"\"\",\n").expect("quotes");
    assert_eq!(t.rows[0], vec!["x, \"y\"".to_string(), String::new()]);
    assert!(t.numbers("a").is_err());
    assert!(t.numbers("b").expect("empty cell")[0].is_nan());
    assert!(Seed::parse("003").is_err());
}

#[test]
fn the_verdict_keeps_signs_and_misses_are_misses() {
    let j = Judge {
        tolerance: Some(0.1),
        relative: true,
        ..Judge::default()
    };
    let r = j.row(values(67.0, 33.0)).expect("row");
    assert_eq!(r.passes, Some(false));
    assert!((r.difference + 34.0).abs() < 1e-12);
    assert!((r.tolerance - 6.7).abs() < 1e-12);
    assert_eq!(j.row(values(67.0, 70.0)).expect("row").passes, Some(true));
    // a magnitude: judged by size, the model's sign kept
    let m = Judge {
        tolerance: Some(0.3),
        magnitude: true,
        ..Judge::default()
    };
    let r = m.row(values(0.33, -0.4)).expect("row");
    assert_eq!((r.model, r.passes), (-0.4, Some(true)));
    assert!((r.difference - 0.07).abs() < 1e-12);
    // a bound: at least the paper's value; -75.7 against 75 is a miss
    let b = Judge {
        tolerance: Some(0.0),
        at_least: true,
        ..Judge::default()
    };
    let r = b.row(values(75.0, -75.7)).expect("row");
    assert_eq!(r.passes, Some(false));
    assert!(r.ratio < 0.0);
    assert_eq!(b.row(values(75.0, 80.0)).expect("row").passes, Some(true));
    // no model value: a miss; no paper value or an axis extent: nothing to meet
    assert_eq!(
        j.row(values(67.0, f64::NAN)).expect("row").passes,
        Some(false)
    );
    assert_eq!(j.row(values(f64::NAN, 1.0)).expect("row").passes, None);
    let axis = Judge {
        kind: Kind::AxisExtent,
        ..Judge::default()
    };
    let r = axis.row(values(4.0, 3.5)).expect("row");
    assert!(r.passes.is_none() && r.tolerance.is_nan());
    // a quantity without a tolerance is an error, not a pass
    let r = Judge::default().row(Values {
        quantity: "unknown",
        ..values(1.0, 1.0)
    });
    assert!(matches!(r, Err(PaperError::NoTolerance { .. })));
}

#[test]
fn the_default_comparison_covers_all_three_seeds_with_a_verdict_per_reported_row() {
    let rows = compare(&CompareSettings::default()).expect("compare");
    assert!(rows.len() >= 29, "{} rows", rows.len());
    for seed in ["seed000", "seed001", "seed002"] {
        assert!(
            rows.iter().any(|r| r.source.starts_with(seed)),
            "no {seed} row"
        );
    }
    for r in &rows {
        match r.kind {
            Kind::AxisExtent | Kind::NotReported => {
                assert!(r.passes.is_none() && r.tolerance.is_nan(), "{r:?}")
            }
            _ if r.paper.is_nan() => assert!(r.passes.is_none(), "{r:?}"),
            _ => assert!(r.passes.is_some() && r.tolerance >= 0.0, "{r:?}"),
        }
        // every source names a shipped table and a section
        let file = r.source.split(".csv").next().expect("source");
        assert!(names().contains(&file), "{}", r.source);
        // the difference keeps its sign
        if !r.paper.is_nan() && !r.model.is_nan() && !r.note.contains("magnitude") {
            assert!((r.difference - (r.model - r.paper)).abs() < 1e-9, "{r:?}");
        }
    }
    let table = text_table(&rows);
    assert!(table.lines().count() == rows.len() + 2);
    assert!(table.ends_with("with nothing to meet"));
}

#[test]
fn presets_select_seed_000_rows_and_unknown_ones_are_named() {
    let only = CompareSettings {
        seeds: vec![Seed::S000],
        presets: Some(vec!["parallel-dragonskin10".to_string()]),
        steps: 4,
        ..CompareSettings::default()
    };
    let rows = compare(&only).expect("one preset");
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0].case, "parallel-dragonskin10");
    assert!(rows[0].model > 0.0);
    let bad = CompareSettings {
        presets: Some(vec!["nope".to_string()]),
        ..only.clone()
    };
    let e = compare(&bad).expect_err("unknown preset");
    assert!(e.to_string().contains("nope"), "{e}");
    let zero = CompareSettings { steps: 0, ..only };
    assert!(matches!(
        compare(&zero),
        Err(PaperError::Setting { field: "steps", .. })
    ));
}
