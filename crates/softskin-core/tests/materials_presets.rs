//! The presets against the materials table of `shared/spec/parameters.md`,
//! selection by name, and Drucker stability (tangent > 0) over their range.

use softskin_core::materials::{presets, Hyperelastic, Material, MaterialError, Mode, PRESETS};

#[test]
fn names_select_the_table_values() {
    let names = [
        "ecoflex0050",
        "dragonskin10",
        "dragonskin30",
        "dragonskin30-sorotoki",
        "smoothsil936",
    ];
    for (p, n) in PRESETS.iter().zip(names) {
        assert_eq!(p.name, n);
        assert_eq!(Material::preset(n).unwrap(), p.material);
    }
}

#[test]
fn yeoh_e0_is_6_c1_and_matches_the_table() {
    // (name, C1 in Pa, E0 of the table in Pa, tolerance in Pa)
    let table = [
        ("ecoflex0050", 14.5e3, 87e3, 1.0),
        ("dragonskin10", 36e3, 216e3, 1.0),
        ("dragonskin30", 114.88e3, 689e3, 500.0), // 689.28 kPa, printed 689
        ("dragonskin30-sorotoki", 153.6e3, 921.6e3, 1.0),
    ];
    for (name, c1, e0, tol) in table {
        let m = Material::preset(name).unwrap();
        let Material::Yeoh(y) = m else {
            panic!("{name} is not Yeoh")
        };
        assert_eq!(y.c1, c1);
        assert!((m.e0() - 6.0 * c1).abs() < 1e-6, "{name}");
        assert!((m.e0() - e0).abs() <= tol, "{name}: {}", m.e0());
    }
}

#[test]
fn smooth_sil_936_is_an_estimated_neo_hookean() {
    let p = presets::find("smoothsil936").unwrap();
    assert!(p.estimate);
    assert!(matches!(p.material, Material::NeoHookean(_)));
    assert!((p.material.e0() - 1.2e6).abs() < 1e-6);
    assert!(PRESETS.iter().filter(|p| p.estimate).count() == 1);
}

#[test]
fn unknown_names_are_typed_errors() {
    let e = Material::preset("dragonskin20").unwrap_err();
    assert!(matches!(e, MaterialError::UnknownPreset { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("\"dragonskin20\"") && msg.contains("dragonskin10"),
        "{msg}"
    );
    let long = "x".repeat(100);
    let msg = Material::preset(&long).unwrap_err().to_string();
    assert!(msg.contains("..."), "{msg}");
    // multibyte names are cut at a character boundary
    let msg = Material::preset(&"é".repeat(40)).unwrap_err().to_string();
    assert!(msg.contains(&format!("\"{}\"...", "é".repeat(16))), "{msg}");
}

#[test]
fn drucker_stable_and_monotone_over_the_range() {
    for p in &PRESETS {
        let m = p.material;
        let [lo, hi] = p.stretch_range;
        assert!(lo < 1.0 && hi > 1.0);
        for mode in Mode::ALL {
            let mut prev = f64::NEG_INFINITY;
            // the documented range and well beyond it
            for i in 0..=400 {
                let l = 0.2 + (8.0 - 0.2) * i as f64 / 400.0;
                let t = m.tangent(mode, l).unwrap();
                assert!(t > 0.0, "{} {:?} l = {l}: tangent {t}", p.name, mode);
                let s = m.nominal_stress(mode, l).unwrap();
                assert!(s > prev, "{} {:?} l = {l}", p.name, mode);
                assert_eq!(s > 0.0, l > 1.0, "{} {:?} l = {l}", p.name, mode);
                prev = s;
            }
        }
    }
}

#[test]
fn stiffness_order_follows_shore_hardness() {
    let e = |n: &str| Material::preset(n).unwrap().e0();
    assert!(e("ecoflex0050") < e("dragonskin10"));
    assert!(e("dragonskin10") < e("dragonskin30"));
    assert!(e("dragonskin30") < e("smoothsil936"));
}
