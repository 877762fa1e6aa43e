//! The TOML presets build exactly the segments that softskin-core's tests
//! build in code (`crates/softskin-core/tests/common/mod.rs`), and cite
//! their sources.

// Not formatted from here: the file belongs to softskin-core's tests.
#[path = "../../softskin-core/tests/common/mod.rs"]
#[rustfmt::skip]
mod common;

use softskin_core::Features;
use softskin_model::{original_preset_names, preset, preset_names, preset_source};

#[test]
fn presets_equal_the_core_test_segments() {
    // the originals; their calibrated twins differ in the host modulus
    // alone (src/presets.rs tests that)
    let code = common::all_presets(Features::ALL);
    assert_eq!(code.len(), original_preset_names().len());
    for (name, seg) in code {
        assert!(original_preset_names().contains(&name), "{name}");
        let m = preset(name).unwrap();
        assert_eq!(m.name, name);
        assert_eq!(m.to_segment().unwrap(), seg, "{name}");
    }
}

#[test]
fn presets_have_every_feature_on() {
    for name in preset_names() {
        let seg = preset(name).unwrap().to_segment().unwrap();
        assert_eq!(seg.features(), Features::ALL, "{name}");
        assert_eq!(seg.n_actuators(), 4);
        assert_eq!(seg.n_sensors(), 4);
    }
}

#[test]
fn twisting_sensors_keep_the_parallel_pre_strain() {
    let par = preset("parallel-dragonskin10")
        .unwrap()
        .to_segment()
        .unwrap();
    let tw = preset("twisting-dragonskin10")
        .unwrap()
        .to_segment()
        .unwrap();
    let l = par.body().length;
    for k in 0..4 {
        let (pp, pt) = (par.path(k).unwrap(), tw.path(k).unwrap());
        let (sp, st) = (pp.sensor.unwrap(), pt.sensor.unwrap());
        let ratio_p = sp.initial_length / pp.rest_length(l);
        let ratio_t = st.initial_length / pt.rest_length(l);
        assert!((ratio_p - ratio_t).abs() < 1e-12, "{ratio_p} {ratio_t}");
        assert!((sp.initial_memory() - st.initial_memory()).abs() < 1e-12);
    }
}

#[test]
fn preset_files_cite_their_sources() {
    for name in preset_names() {
        let text = preset_source(name).unwrap();
        assert!(text.starts_with('#'), "{name}");
        assert!(text.contains("seed 000"), "{name}");
        assert!(text.contains("parameters.md"), "{name}");
        assert!(text.contains("Assumptions"), "{name}");
        let table = if name.starts_with("twisting") {
            "Table 3"
        } else {
            "Table 2"
        };
        assert!(text.contains(table), "{name}");
        if name.ends_with(softskin_model::CALIBRATED_SUFFIX) {
            assert!(text.contains("docs/calibration.md"), "{name}");
            assert!(
                text.contains("cargo run --release -p softskin-fit --example calibrate_travel"),
                "{name}"
            );
        }
    }
}

/// Every preset's interface constants are seed 000's, actuator by
/// actuator: Table 2 (parallel skin) or Table 3 (twisting skin), column
/// C/G/F/I, from the shipped tables; the calibrated twins keep them.
#[test]
fn interface_constants_are_the_papers_tables_per_actuator() {
    let table = |text: &str, material: &str| -> Vec<f64> {
        text.lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .filter_map(|l| {
                let c: Vec<&str> = l.split(',').collect();
                (c[0] == material).then(|| c[5].trim().parse::<f64>().unwrap())
            })
            .collect()
    };
    let t2 = include_str!("../../../fixtures/paper/seed000_table2_interface_parallel.csv");
    let t3 = include_str!("../../../fixtures/paper/seed000_table3_interface_twisting.csv");
    for name in preset_names() {
        let material = if name.contains("ecoflex0050") {
            "EcoFlex 00-50"
        } else if name.contains("dragonskin10") {
            "Dragon Skin 10"
        } else {
            "Smooth-Sil 936"
        };
        let want = table(if name.starts_with("twisting") { t3 } else { t2 }, material);
        let got: Vec<f64> = preset(name)
            .unwrap()
            .paths
            .iter()
            .map(|p| p.interface_stiffness.unwrap())
            .collect();
        assert_eq!(got.len(), 4, "{name}");
        assert_eq!(got, want, "{name}");
    }
}
