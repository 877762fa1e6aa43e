//! How long a cold call of the feedforward controller takes over random
//! reachable targets (issue 16: <= 200 us at the p90): per preset, 200
//! targets that are the equilibria of random pressures in the box, full
//! state and curvature only, each call timed alone in a release build
//! (`black_box` on its input and output). The same targets as
//! `tests/control_global.rs`, which checks that every one is reached.
//!
//! Run: `cargo run --release --example control_cold`

use softskin::core::control::{ControlSettings, Controller, Target};
use softskin::core::mechanics::{solve, EquilibriumSettings, Start};
use softskin::core::random::SplitMix64;
use std::hint::black_box;
use std::time::Instant;

const PRESETS: [&str; 5] = [
    "parallel-dragonskin10",
    "parallel-ecoflex0050",
    "parallel-smoothsil936",
    "twisting-dragonskin10",
    "twisting-ecoflex0050",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("| preset | target | median (us) | p90 (us) | max (us) | worst weighted error |");
    println!("|---|---|---|---|---|---|");
    for (pi, name) in PRESETS.iter().enumerate() {
        let seg = softskin::model::load(name)?.to_segment()?;
        let n = seg.n_actuators();
        let pm = seg.max_pressure();
        let mut rng = SplitMix64::new(1000 + pi as u64);
        let mut ctl = Controller::new(seg, ControlSettings::default())?;
        let mut times = [Vec::new(), Vec::new()];
        let mut worst = [0.0f64; 2];
        for _ in 0..200 {
            let p: Vec<f64> = (0..n).map(|_| rng.uniform() * pm).collect();
            let memory = seg.initial_memory();
            let settings = EquilibriumSettings::default();
            let q = solve(&seg, &p, &memory, Start::STRAIGHT, &settings)?.state;
            for (k, target) in [Target::state(q), Target::curvature(q.kx, q.ky)]
                .iter()
                .enumerate()
            {
                ctl.reset();
                let t0 = Instant::now();
                let command = black_box(ctl.solve(black_box(target)))?;
                times[k].push(t0.elapsed().as_secs_f64() * 1e6);
                worst[k] = worst[k].max(command.error);
            }
        }
        for (k, kind) in ["full state", "curvature"].iter().enumerate() {
            let t = &mut times[k];
            t.sort_by(f64::total_cmp);
            println!(
                "| {name} | {kind} | {:.0} | {:.0} | {:.0} | {:.1e} |",
                t[t.len() / 2],
                t[t.len() * 9 / 10],
                t[t.len() - 1],
                worst[k]
            );
        }
    }
    Ok(())
}
