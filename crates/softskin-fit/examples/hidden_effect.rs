//! Simulates a sweep whose truth has one effect the model lacks, then
//! diagnoses it (or, with FACTORIAL=1, runs the factorial study):
//! `cargo run --release -p softskin-fit --example hidden_effect -- <preset> <C|G|F|I|plasticity|torsion|stiffening|none> [steps]`
//! (SET_BOTH=key=value changes truth and model alike; YEOH=body.yeoh=[..] the stiffening truth).
use softskin_fit::effects::remove;
use softskin_fit::log_dataset::to_dataset;
use softskin_fit::{diagnose, DiagnoseSettings, Noise};
use softskin_replay::{read_log, simulate, Overwrite, Protocol, SimulateSettings};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset = args
        .get(1)
        .cloned()
        .unwrap_or("parallel-dragonskin10".into());
    let hidden = args.get(2).cloned().unwrap_or("G".into());
    let steps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(20);
    let mut truth = softskin_model::load(&preset).unwrap();
    if let Ok(a) = std::env::var("SET_BOTH") {
        truth = truth.with_set(&a).unwrap();
    }
    let mut set = vec![];
    let start = match hidden.as_str() {
        "torsion" => {
            let k = softskin_fit::Param::TorsionalStiffness.get(&truth).unwrap();
            set.push(format!("body.torsional_stiffness={}", k * 0.5));
            truth.clone()
        }
        "stiffening" => {
            set.push("features.strain_stiffening=true".into());
            set.push(std::env::var("YEOH").unwrap_or("body.yeoh=[36e3, 7.2e3, 0.0]".into()));
            truth.clone()
        }
        "none" => truth.clone(),
        "previous" => {
            let mut m = truth.clone();
            for e in ["C", "G", "F", "I", "plasticity"] {
                m = remove(&m, e).unwrap();
            }
            m
        }
        h => {
            // truth has it; the attached (estimating) model lacks it
            remove(&truth, h).unwrap()
        }
    };
    // simulate from the truth, attach the start
    let (model_for_sim, sets) = match hidden.as_str() {
        "torsion" | "stiffening" | "none" => (start.clone(), set),
        _ => (truth.clone(), vec![]),
    };
    let out = std::env::temp_dir().join(format!("probe-{hidden}.mcap"));
    let o = SimulateSettings {
        protocol: Protocol::Sweep,
        steps,
        sensor_noise: Some(0.1e-3),
        marker_noise: Some(0.2e-3),
        set: sets,
        seed: 7,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    simulate(&model_for_sim, &preset, &o, &out).unwrap();
    let log = read_log(&out).unwrap();
    let data = to_dataset(&log, Noise::default()).unwrap();
    if std::env::var("FACTORIAL").is_ok() {
        let t0 = std::time::Instant::now();
        let f = softskin_fit::factorial(&start, &data, &DiagnoseSettings::default()).unwrap();
        println!("{}", f.to_text());
        println!("factorial time {:.2} s", t0.elapsed().as_secs_f64());
        return;
    }
    let t0 = std::time::Instant::now();
    let d = diagnose(&start, &data, &DiagnoseSettings::default()).unwrap();
    println!("{}", d.to_text());
    println!("time {:.2} s", t0.elapsed().as_secs_f64());
}
