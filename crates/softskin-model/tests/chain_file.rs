//! Chain files (issue 21): the presets, a model file as a chain of one,
//! inline segments and their round trip, files on disk, bad files naming
//! their field.

use softskin_core::chain::{Chain, Link, Payload};
use softskin_core::mechanics::EquilibriumSettings;
use softskin_model::{chain_preset_names, load_chain, ChainFile, ModelError, SegmentEntry};

fn field(e: ModelError) -> String {
    match e {
        ModelError::Invalid { field, .. } => field,
        e => panic!("not an Invalid error: {e}"),
    }
}

#[test]
fn the_chain_presets_load_and_hang_in_equilibrium() {
    let s = EquilibriumSettings::default();
    for (name, n) in chain_preset_names().iter().zip([2, 3]) {
        let c = load_chain(name).unwrap();
        assert_eq!(c.file.name, *name);
        assert_eq!(c.chain.len(), n);
        assert_eq!(c.models.len(), n);
        assert_eq!(c.chain.gravity(), [0.0, 0.0, 9.81], "{name}: hanging");
        let mem: Vec<_> = c
            .chain
            .links()
            .iter()
            .map(|l| l.segment.initial_memory())
            .collect();
        let p: Vec<Vec<f64>> = c
            .chain
            .links()
            .iter()
            .map(|l| {
                let mut v = vec![0.0; l.segment.n_actuators()];
                v[0] = 0.5 * l.segment.max_pressure();
                v
            })
            .collect();
        let pr: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
        let e = c.chain.solve(&pr, &mem, None, &s).unwrap();
        assert!(e.report.residual <= s.tolerance, "{name}");
    }
}

#[test]
fn a_model_file_is_a_chain_of_one() {
    let c = load_chain("parallel-dragonskin10").unwrap();
    let seg = softskin_model::preset("parallel-dragonskin10")
        .unwrap()
        .to_segment()
        .unwrap();
    assert_eq!(
        c.chain,
        Chain::new(&[Link::new(seg)], Payload::default()).unwrap()
    );
    assert_eq!(c.chain, Chain::single(seg));
    // and from a model file on disk
    let d = std::env::temp_dir().join(format!("softskin-chainfile-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let path = d.join("one.toml");
    std::fs::write(
        &path,
        softskin_model::preset_source("twisting-dragonskin10").unwrap(),
    )
    .unwrap();
    let one = load_chain(path.to_str().unwrap()).unwrap();
    assert_eq!(one.chain.len(), 1);
    assert_eq!(one.file.name, "twisting-dragonskin10");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn inline_segments_round_trip_through_toml_and_files() {
    let par = softskin_model::preset("parallel-dragonskin10").unwrap();
    let tw = softskin_model::preset("twisting-dragonskin10").unwrap();
    let file = ChainFile {
        name: "arm-inline".into(),
        description: "two inline segments".into(),
        environment: softskin_model::EnvironmentFile {
            gravity: vec![0.0, 1.0, 9.7],
        },
        payload: softskin_model::PayloadFile {
            mass: 0.05,
            force: vec![0.1, 0.0, -0.2],
        },
        segments: vec![
            SegmentEntry {
                preset: None,
                model: Some(par),
                top_cap_mass: 0.01,
            },
            SegmentEntry {
                preset: None,
                model: Some(tw),
                top_cap_mass: 0.02,
            },
        ],
    };
    let built = file.build().unwrap();
    let text = toml::to_string(&file).unwrap();
    let back = ChainFile::from_toml_str(&text).unwrap();
    assert_eq!(back.file, file);
    assert_eq!(back.chain, built.chain);
    assert_eq!(built.chain.payload().force, [0.1, 0.0, -0.2]);
    assert_eq!(built.chain.links()[1].top_cap_mass, 0.02);
    let d = std::env::temp_dir().join(format!("softskin-chainfile2-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let path = d.join("arm.toml");
    std::fs::write(&path, &text).unwrap();
    assert_eq!(
        load_chain(path.to_str().unwrap()).unwrap().chain,
        built.chain
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_chain_files_name_their_field() {
    let preset = |extra: &str| {
        format!("name = \"x\"\n{extra}\n[[segments]]\npreset = \"parallel-dragonskin10\"\n")
    };
    let bad = |text: &str| ChainFile::from_toml_str(text).unwrap_err();
    assert_eq!(field(bad("name = \"x\"\nsegments = []\n")), "segments");
    let five = "name = \"x\"\n".to_string()
        + &"[[segments]]\npreset = \"parallel-dragonskin10\"\n".repeat(5);
    assert_eq!(field(bad(&five)), "segments");
    assert_eq!(
        field(bad("name = \"x\"\n[[segments]]\ntop_cap_mass = 0.1\n")),
        "segments[0]"
    );
    assert_eq!(
        field(bad("name = \"x\"\n[[segments]]\npreset = \"nope\"\n")),
        "segments[0].preset"
    );
    assert_eq!(
        field(bad(
            "name = \"x\"\n[[segments]]\npreset = \"parallel-dragonskin10\"\ntop_cap_mass = -1.0\n"
        )),
        "segments[0].top_cap_mass"
    );
    assert_eq!(
        field(bad(&preset("[payload]\nforce = [1.0, 2.0]"))),
        "payload.force"
    );
    assert_eq!(
        field(bad(&preset("[payload]\nmass = -0.1"))),
        "payload.mass"
    );
    assert_eq!(
        field(bad(&preset("[environment]\ngravity = [0.0, 0.0]"))),
        "environment.gravity"
    );
    // a bad value inside an inline model names its path in the chain
    let mut text = softskin_model::preset_source("parallel-dragonskin10")
        .unwrap()
        .replace("length = 0.100", "length = -0.100");
    text = text.replace("[body]", "[segments.model.body]");
    let inline = |t: &str| {
        // the preset's tables moved under [[segments]] / [segments.model]
        let mut out = String::from("name = \"x\"\n[[segments]]\n[segments.model]\n");
        for line in t.lines() {
            let l = line.trim_start();
            if l.starts_with("[[paths]]") {
                out.push_str("[[segments.model.paths]]\n");
            } else if l.starts_with("[paths.") {
                out.push_str(&l.replace("[paths.", "[segments.model.paths."));
                out.push('\n');
            } else if l.starts_with('[') && !l.starts_with("[segments") {
                out.push_str(&l.replace('[', "[segments.model."));
                out.push('\n');
            } else {
                out.push_str(line);
                out.push('\n');
            }
        }
        out
    };
    let e = bad(&inline(&text));
    assert_eq!(field(e), "segments[0].model.body.length");
    // unknown keys are refused
    assert!(matches!(
        bad(&preset("colour = \"red\"")),
        ModelError::Parse { .. }
    ));
    assert!(matches!(
        load_chain("no-such-arm"),
        Err(ModelError::NoSuchModel { .. })
    ));
}

#[test]
fn a_chain_inlined_reads_back_equal_and_set_changes_one_field() {
    for name in chain_preset_names() {
        let c = load_chain(name).unwrap();
        let text = c.to_toml_string().unwrap();
        assert!(!text.contains("preset"), "{name}: every model inline");
        let back = ChainFile::from_toml_str(&text).unwrap();
        assert_eq!(back.models, c.models, "{name}");
        assert_eq!(back.chain, c.chain, "{name}: the same core chain");

        let heavy = c.with_set("payload.mass=0.05").unwrap();
        assert_eq!(heavy.chain.payload().mass, 0.05);
        assert_eq!(heavy.models, c.models, "{name}: the segments unchanged");
        let stiff = c
            .with_set("segments[1].model.body.torsional_stiffness=0.002")
            .unwrap();
        assert_eq!(stiff.models[1].body.torsional_stiffness, Some(0.002));
        assert_eq!(stiff.models[0], c.models[0], "{name}: only segment 1");
        let all = c
            .with_set("segments[*].model.features.gravity=false")
            .unwrap();
        assert!(all.models.iter().all(|m| !m.features.gravity));
        assert_eq!(all.from_chain_file, c.from_chain_file);
    }
    let c = load_chain("arm2-dragonskin10").unwrap();
    for (a, key) in [
        ("payload.mass=-1", "payload.mass"),
        ("segments[5].top_cap_mass=1", "segments[5].top_cap_mass"),
        ("segments[0].model.body.mass=-2", "body.mass"),
        ("nothing", "--set"),
    ] {
        let e = c.with_set(a).unwrap_err().to_string();
        assert!(e.contains(key), "{a}: {e}");
    }
}
