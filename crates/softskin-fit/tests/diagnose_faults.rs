//! Issue 15: sensor faults in the diagnose loop, on logs made by
//! `simulate` (sweep, 0.1 mm sensors, 0.2 mm markers) from a model that is
//! the truth, with one sensor's readings damaged afterwards: offset 1 mm,
//! gain 5 % (of its stretch from its unstretched length), stuck from a
//! third of the log on, dead (no readings). From the paper's previous
//! model (C, G, F, I off) and from the full model: the fault is named with
//! the right sensor, no physical effect is named, and the host modulus
//! calibrated with the fault is within 5 % of the truth's.

use softskin_fit::log_dataset::{recorded_noise, to_dataset};
use softskin_fit::{diagnose, DiagnoseSettings, Diagnosis, FaultKind, Param};
use softskin_model::ModelFile;
use softskin_replay::{read_log, simulate, Protocol, SimulateSettings};

#[derive(Clone, Copy, Debug)]
enum Damage {
    Offset,
    Gain,
    Stuck,
    Dead,
}

/// The previous model (C, G, F, I off) or the full preset. (On the
/// twisting skin's previous model the mechanics finds no equilibrium past
/// ~157 kPa on one actuator, where the segment has curled past 110 deg;
/// whether one exists there is open. Its logs stop at 140 kPa.)
fn start(preset: &str, previous: bool) -> ModelFile {
    let mut m = softskin_model::load(preset).unwrap();
    if previous {
        m.features.compressibility = false;
        m.features.gravity = false;
        m.features.sensor_forces = false;
        m.features.interface = false;
        if preset.starts_with("twisting") {
            m = m.with_set("limits.max_pressure=140e3").unwrap();
        }
    }
    m
}

fn dataset(model: &ModelFile, protocol: Protocol, seed: u64, tag: &str) -> softskin_fit::Dataset {
    let dir = std::env::temp_dir().join(format!("softskin-faults-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join(format!("{tag}.mcap"));
    let o = SimulateSettings {
        protocol,
        steps: 16,
        samples: 90,
        sensor_noise: Some(0.1e-3),
        marker_noise: Some(0.2e-3),
        seed,
        ..SimulateSettings::default()
    };
    simulate(model, tag, &o, &out).unwrap();
    let log = read_log(&out).unwrap();
    let data = to_dataset(&log, recorded_noise(&log).unwrap()).unwrap();
    std::fs::remove_file(&out).ok();
    data
}

fn damage(model: &ModelFile, data: &mut softskin_fit::Dataset, k: usize, d: Damage) {
    let l0 = model
        .paths
        .iter()
        .filter_map(|p| p.sensor.as_ref())
        .nth(k)
        .unwrap()
        .initial_length;
    let n = data.samples.len();
    let frozen = data.samples[n / 3].sensors[k];
    for (i, s) in data.samples.iter_mut().enumerate() {
        let y = &mut s.sensors[k];
        match d {
            Damage::Offset => *y += 1e-3,
            Damage::Gain => *y = l0 + 1.05 * (*y - l0),
            Damage::Stuck if i >= n / 3 => *y = frozen,
            Damage::Stuck => {}
            Damage::Dead => *y = f64::NAN,
        }
    }
}

fn run(
    preset: &str,
    previous: bool,
    protocol: Protocol,
    k: usize,
    d: Damage,
    seed: u64,
) -> (ModelFile, Diagnosis) {
    let m = start(preset, previous);
    let mut data = dataset(
        &m,
        protocol,
        seed,
        &format!("{preset}-{previous}-{k}-{d:?}-{}", protocol.name()),
    );
    damage(&m, &mut data, k, d);
    let dg = diagnose(&m, &data, &DiagnoseSettings::default()).unwrap();
    (m, dg)
}

/// Checks a damaged log's diagnosis: the fault named with its sensor (a
/// dead sensor: nothing named, the sensor reported dead), nothing physical
/// named, and every parameter the final step fitted within 5 % of its
/// value in the truth. The misses, as text.
fn check(
    preset: &str,
    previous: bool,
    protocol: Protocol,
    k: usize,
    d: Damage,
    seed: u64,
) -> Option<String> {
    let (truth, dg) = run(preset, previous, protocol, k, d, seed);
    let tag = format!(
        "{preset} {} {} sensor {} {d:?}",
        if previous { "previous" } else { "full" },
        protocol.name(),
        k + 1
    );
    let kind = match d {
        Damage::Offset => Some(FaultKind::Offset),
        Damage::Gain => Some(FaultKind::Gain),
        Damage::Stuck => Some(FaultKind::Stuck),
        Damage::Dead => None,
    };
    let want: Vec<String> = kind
        .map(|kind| softskin_fit::SensorFault { sensor: k, kind }.name())
        .into_iter()
        .collect();
    let mut bad = Vec::new();
    if dg.named != want {
        bad.push(format!("named {:?}, want {want:?}", dg.named));
    }
    if matches!(d, Damage::Dead) && dg.dead_sensors != [k] {
        bad.push(format!("dead sensors {:?}", dg.dead_sensors));
    }
    let last = dg.steps.last().expect("a step");
    for f in last
        .fitted
        .iter()
        .filter(|f| !f.name.starts_with("sensors["))
    {
        let p = Param::parse(&f.name).expect("a model parameter");
        let t = p.get(&truth).unwrap();
        if (f.value - t).abs() > 0.05 * t.abs() {
            bad.push(format!(
                "{} = {:.4e} against the truth's {t:.4e}",
                f.name, f.value
            ));
        }
    }
    (!bad.is_empty()).then(|| format!("{tag}: {}\n{}", bad.join("; "), dg.to_text()))
}

/// Each fault on a different sensor, from both starting points, on the
/// parallel skin's sweep and the twisting skin's spiral.
#[test]
fn each_sensor_fault_is_named_with_its_sensor_and_nothing_physical() {
    let damages = [Damage::Offset, Damage::Gain, Damage::Stuck, Damage::Dead];
    let mut misses = Vec::new();
    let mut seed = 50;
    for (preset, protocols) in [
        ("parallel-dragonskin10", [Protocol::Sweep, Protocol::Sweep]),
        ("twisting-dragonskin10", [Protocol::Sweep, Protocol::Spiral]),
    ] {
        for (previous, protocol) in [(true, protocols[0]), (false, protocols[1])] {
            for (k, d) in damages.iter().enumerate() {
                seed += 1;
                misses.extend(check(preset, previous, protocol, k, *d, seed));
            }
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

/// A misfit no effect of the catalog describes: the tracking frame turned
/// by 5 deg about the axis against the model's (the markers' places
/// misregistered). Nothing is named, and the report says that the misfit
/// remains and where it sits.
#[test]
fn a_misfit_outside_the_catalog_is_reported_and_nothing_is_named() {
    for (preset, seed) in [("parallel-dragonskin10", 61), ("parallel-ecoflex0050", 62)] {
        let m = start(preset, false);
        let mut data = dataset(&m, Protocol::Sweep, seed, &format!("outside-{preset}"));
        let (c, s) = (5f64.to_radians().cos(), 5f64.to_radians().sin());
        for r in data.marker_refs.iter_mut() {
            *r = [c * r[0] - s * r[1], s * r[0] + c * r[1]];
        }
        let dg = diagnose(&m, &data, &DiagnoseSettings::default()).unwrap();
        let text = dg.to_text();
        assert!(dg.named.is_empty(), "{preset}: {text}");
        assert!(dg.misfit > 1.5, "{preset}: {text}");
        assert!(
            dg.conclusion.contains("something outside the catalog"),
            "{preset}: {text}"
        );
        assert!(
            dg.conclusion
                .contains("concentrates in twist about the axis"),
            "{preset}: {text}"
        );
    }
}
