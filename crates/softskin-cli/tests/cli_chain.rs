//! `softskin mechanics` on arms of several segments (issue 21): per-segment
//! states and the tip pose, as text and JSON, from a chain preset and a
//! chain file; one-line errors naming the segment.

mod common;
use common::softskin;

#[test]
fn mechanics_on_a_chain_prints_each_segment_and_the_tip() {
    let (code, out, err) = softskin(&[
        "mechanics",
        "--model",
        "arm2-dragonskin10",
        "--pressures",
        "100e3,0,0,0,0,0,50e3,0",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let segs = v["segments"].as_array().unwrap();
    assert_eq!(segs.len(), 2);
    // the lower segment bends toward actuator 1 (+e1), the upper toward
    // actuator 3 (-e1 of its frame)
    assert!(segs[0]["state"][0].as_f64().unwrap() > 0.0);
    assert!(segs[1]["state"][0].as_f64().unwrap() < 0.0);
    assert_eq!(segs[1]["pressures"][2], 50e3);
    assert_eq!(segs[0]["sensor_lengths"].as_array().unwrap().len(), 4);
    assert_eq!(v["converged"], true);
    // hanging: the tip is along +z of the base frame, past both segments
    let tip = v["tip"]["position"].as_array().unwrap();
    assert!(tip[2].as_f64().unwrap() > 0.3, "{tip:?}");
    let mount = segs[1]["mount"]["position"].as_array().unwrap();
    assert!(
        mount[2].as_f64().unwrap() > 0.15 && mount[2].as_f64().unwrap() < tip[2].as_f64().unwrap()
    );
    let (code, text, err) = softskin(&["mechanics", "--model", "arm3-mixed"]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("(3 segments)") && text.contains("segment 3 (parallel-ecoflex0050)"));
    assert!(text.contains("tip        position"), "{text}");
}

#[test]
fn a_chain_file_on_disk_is_read_and_bad_pressures_name_the_segment() {
    let d = std::env::temp_dir().join(format!("softskin-cli-chain-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let f = d.join("arm.toml");
    std::fs::write(
        &f,
        "name = \"arm\"\n[payload]\nmass = 0.05\n[[segments]]\npreset = \"parallel-dragonskin10\"\n[[segments]]\npreset = \"twisting-dragonskin10\"\ntop_cap_mass = 0.01\n",
    )
    .unwrap();
    let path = f.to_str().unwrap();
    let (code, text, err) = softskin(&["mechanics", "--model", path]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("(2 segments)"), "{text}");
    for (pressures, needle) in [
        ("1,2", "expected 8 values"),
        ("0,0,0,0,0,0,500e3,0", "segment 2: --pressures: actuator 3"),
        ("0,0,0,0,0,0,x,0", "not a number"),
    ] {
        let (code, _, err) = softskin(&["mechanics", "--model", path, "--pressures", pressures]);
        assert_eq!(code, 2, "{pressures}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{pressures}: {err}");
    }
    std::fs::write(&f, "name = \"arm\"\n[[segments]]\npreset = \"nope\"\n").unwrap();
    let (code, _, err) = softskin(&["mechanics", "--model", path]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("segments[0].preset"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn simulate_and_replay_an_arm_and_refuse_what_a_chain_has_not() {
    let d = std::env::temp_dir().join(format!("softskin-cli-chain-log-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let log = d.join("arm3.mcap");
    let log = log.to_str().unwrap();
    let (code, text, err) = softskin(&[
        "simulate",
        "--model",
        "arm3-mixed",
        "--protocol",
        "spiral",
        "--samples",
        "40",
        "--noise",
        "0.1",
        "--set",
        "payload.mass=0.02",
        "-o",
        log,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("an arm of 3 segments") && text.contains("payload.mass=0.02"),
        "{text}"
    );
    let out = d.join("arm3.replay.mcap");
    let (code, text, err) = softskin(&["replay", log, "-o", out.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(v["samples"]["output"], 40);
    // --model naming the chain, a flag with a chain counterpart
    let (code, text2, err) = softskin(&[
        "replay",
        log,
        "--model",
        "arm3-mixed",
        "--sensor-noise",
        "0.2",
        "-o",
        d.join("again.mcap").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v2: serde_json::Value = serde_json::from_str(&text2).expect("json");
    assert_eq!(v2["model"], "--model arm3-mixed");
    assert_eq!(v2["chain"]["estimator"]["sensor_noise"]["value"], 2e-4);
    assert_eq!(v2["chain"]["estimator"]["sensor_noise"]["source"], "option");
    assert_eq!(v["chain"]["segments"], 3);
    assert_eq!(
        v["chain"]["estimate_rms_error"].as_array().unwrap().len(),
        3
    );
    // one clear line and a non-zero exit for what a chain does not have
    for args in [
        vec![
            "simulate",
            "--model",
            "arm2-dragonskin10",
            "--protocol",
            "square",
            "-o",
        ],
        vec!["replay", log, "--model-error-ticks", "10", "--force", "-o"],
    ] {
        let mut args = args;
        let x = d.join("x.mcap");
        args.push(x.to_str().unwrap());
        let (code, _, err) = softskin(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!x.exists());
    }
    // factorial and calibrate take a segment's log, and say so (diagnose
    // takes a chain's: cli_diagnose.rs)
    let x = d.join("x.toml");
    for args in [
        vec!["factorial", log],
        vec!["calibrate", log, "-o", x.to_str().unwrap()],
    ] {
        let (code, _, err) = softskin(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("a chain's log (3 segments, arm3-mixed)")
                && err.contains("factorial and calibrate")
                && err.contains("diagnose takes a chain's log"),
            "{err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!x.exists());
    }
    let _ = std::fs::remove_dir_all(&d);
}
