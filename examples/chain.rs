//! An arm of two segments (issue 21, docs/chains.md): load the preset
//! `arm2-dragonskin10` (hanging), ramp the lower segment's actuator 1 with
//! the upper one unactuated, and print each segment's state and the tip.
//! Each step starts from the last equilibrium extrapolated by its
//! sensitivity. Then the controller: the pressures of every segment that
//! put the tip where the second step's was, then where the last step's
//! was (from the first command, warm). The Rust twin of
//! `python/examples/06_chain.py`.
//!
//! Run: `cargo run --release --example chain [chain preset or file]`

use softskin::core::mechanics::EquilibriumSettings;
use softskin::core::State;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "arm2-dragonskin10".into());
    let arm = softskin::model::load_chain(&name)?;
    let chain = arm.chain;
    let n = chain.len();
    let counts: Vec<usize> = chain
        .links()
        .iter()
        .map(|l| l.segment.n_actuators())
        .collect();
    let memory = chain.initial_memory();
    let p_max = chain.links()[0].segment.max_pressure();
    let settings = EquilibriumSettings::default();
    println!(
        "{name}: {n} segments ({})",
        arm.models
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!("  P1 (kPa)  lower kx (1/m)  upper kx (1/m)  tip x (mm)  tip z (mm)  iterations");
    let mut last: Option<softskin::core::chain::ChainEquilibrium> = None;
    let mut tips = Vec::new();
    for k in 0..=5 {
        let mut p: Vec<Vec<f64>> = counts.iter().map(|&c| vec![0.0; c]).collect();
        p[0][0] = p_max * k as f64 / 5.0;
        let pr: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
        let start: Option<[State; softskin::core::chain::MAX_SEGMENTS]> =
            last.as_ref().and_then(|e| e.extrapolate(&pr));
        let e = chain.solve(
            &pr,
            &memory[..n],
            start.as_ref().map(|s| &s[..n]),
            &settings,
        )?;
        let tip = chain.tip_pose(e.states()).translation.vector;
        println!(
            "  {:8.1}  {:14.4}  {:14.4}  {:10.2}  {:10.2}  {:10}",
            p[0][0] / 1e3,
            e.states[0].kx,
            e.states[n - 1].kx,
            tip.x * 1e3,
            tip.z * 1e3,
            e.report.iterations
        );
        tips.push(tip);
        last = Some(e);
    }
    // the controller: the tip where the second step's was, then the last's
    let mut ctl = softskin::core::chain_control::ChainController::new(chain, Default::default())?;
    for tip in [tips[2], tips[5]] {
        let goal = softskin::core::chain_control::ChainGoal::Tip {
            position: [tip.x, tip.y, tip.z],
        };
        let c = ctl.solve(&goal)?;
        let kpa: Vec<String> = (0..n)
            .map(|i| {
                let p: Vec<String> = c
                    .pressures_of(&chain, i)
                    .iter()
                    .map(|p| format!("{:.1}", p / 1e3))
                    .collect();
                format!("[{}]", p.join(", "))
            })
            .collect();
        println!(
            "  tip at x {:.2} mm, z {:.2} mm: reachable {}, error {:.1e}, {} iterations, pressures (kPa) {}",
            tip.x * 1e3,
            tip.z * 1e3,
            c.reachable,
            c.error,
            c.report.iterations,
            kpa.join(" ")
        );
        if !c.reachable {
            return Err("the controller missed a reachable tip".into());
        }
    }
    Ok(())
}
