//! Load a preset and sweep one actuator from 0 to the pressure limit: the
//! equilibrium of seed 000's segment model at each step, warm-started from
//! the last one. The Rust twin of `python/examples/01_sweep.py`.
//!
//! Run: `cargo run --release --example sweep [preset] [actuator (1-based)]`

use softskin::core::mechanics::{solve, EquilibriumSettings, Start};
use softskin::core::State;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let name = args
        .next()
        .unwrap_or_else(|| "parallel-dragonskin10".into());
    let actuator: usize = match args.next() {
        Some(a) => a
            .parse::<usize>()?
            .checked_sub(1)
            .ok_or("actuators count from 1")?,
        None => 0,
    };
    let model = softskin::model::load(&name)?;
    let seg = model.to_segment()?;
    let n = seg.n_actuators();
    if actuator >= n {
        return Err(format!("{name} has {n} actuators").into());
    }
    let p_max = seg.max_pressure();
    println!(
        "{name}: actuator {} of {n}, P_max = {:.0} kPa",
        actuator + 1,
        p_max / 1e3
    );
    println!("  P (kPa)   kx (1/m)   ky (1/m)   lambda   alpha (deg)   iterations");
    let memory = seg.initial_memory();
    let settings = EquilibriumSettings::default();
    let mut warm: Option<State> = None;
    let mut pressures = vec![0.0; n];
    let steps = 10;
    for k in 0..=steps {
        pressures[actuator] = p_max * k as f64 / steps as f64;
        // no allocation inside: the core is no_std and fixed-size
        let eq = solve(
            &seg,
            &pressures,
            &memory,
            Start::from(warm.as_ref()),
            &settings,
        )?;
        let q = eq.state;
        println!(
            "{:9.1} {:10.3} {:10.3} {:8.4} {:12.3} {:12}",
            pressures[actuator] / 1e3,
            q.kx,
            q.ky,
            q.lambda,
            q.alpha_max.to_degrees(),
            eq.report.iterations
        );
        warm = Some(q);
        if k == steps {
            let mut lengths = [0.0; softskin::core::MAX_PATHS];
            let m = eq.sensor_lengths(&seg, &mut lengths);
            let mm: Vec<String> = lengths[..m]
                .iter()
                .map(|l| format!("{:.2}", l * 1e3))
                .collect();
            println!("\nat P_max: sensor lengths (mm) {}", mm.join(", "));
            let tensions: Vec<String> = eq.paths[..eq.n_paths]
                .iter()
                .map(|p| format!("{:.3}", p.tension))
                .collect();
            println!("path tensions (N) {}", tensions.join(", "));
            if !eq.validity.is_clean() {
                println!("warning: {:?}", eq.validity);
            }
        }
    }
    Ok(())
}
