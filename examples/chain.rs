//! An arm of two segments (issue 21, docs/chains.md): load the preset
//! `arm2-dragonskin10` (hanging), ramp the lower segment's actuator 1 with
//! the upper one unactuated, and print each segment's state and the tip.
//! Each step starts from the last equilibrium extrapolated by its
//! sensitivity. Then the controller: the pressures of every segment that
//! put the tip where the second step's was, then where the last step's
//! was (from the first command, warm). Last the estimator: each step's
//! sensor lengths alone (the pressures unknown), tick by tick, the lower
//! segment's kx and P1 estimated beside the truth. The Rust twin of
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
    let mut readings = Vec::new();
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
        let lengths: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut l = [0.0; softskin::core::segment::MAX_PATHS];
                let m = e.sensor_lengths(&chain, i, &mut l);
                l[..m].to_vec()
            })
            .collect();
        readings.push((lengths, e.states[0].kx, p[0][0]));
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
    // the estimator: the ramp's sensor lengths alone, tick by tick
    use softskin::core::chain_estimate::{ChainEstimator, ChainMeasurement};
    let mut est = ChainEstimator::new(chain, Default::default())?;
    println!("  estimate from the sensors alone: lower kx (1/m) estimated / true, P1 (kPa) estimated / true");
    for (lengths, kx, p1) in &readings {
        let l: Vec<&[f64]> = lengths.iter().map(|v| &v[..]).collect();
        let e = est.estimate(&ChainMeasurement {
            lengths: &l,
            valid: None,
            pressures: None,
        })?;
        println!(
            "  {:10.4} / {:8.4}   {:7.1} / {:6.1}   ({:?}, {} iterations)",
            e.states[0].kx,
            kx,
            e.pressures[0][0] / 1e3,
            p1 / 1e3,
            e.report.status,
            e.report.iterations
        );
        if (e.states[0].kx - kx).abs() > 0.05 {
            return Err("the estimate is off the truth".into());
        }
    }
    Ok(())
}
