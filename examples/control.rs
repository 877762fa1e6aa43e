//! Drive a segment to a shape: the feedforward controller (seed 000
//! section 3.2.2) finds the pressures whose equilibrium reaches a target,
//! then a closed loop (estimator + feedback, `softskin_core::feedback`)
//! holds it on a plant whose host is 20 % stiffer than the model the
//! controller and the estimator carry.
//!
//! Run: `cargo run --release --example control [preset]`

use softskin::core::control::{ControlSettings, Controller, Target};
use softskin::core::estimate::{Estimator, EstimatorSettings, Measurement};
use softskin::core::feedback::{Feedback, FeedbackSettings};
use softskin::core::mechanics::{solve, EquilibriumSettings, Start};
use softskin::core::MAX_PATHS;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "parallel-dragonskin10".into());
    let model = softskin::model::load(&name)?;
    let seg = model.to_segment()?;
    let n = seg.n_actuators();
    let mech = EquilibriumSettings::default();
    // a reachable target: the equilibrium of some pressures in [0, P_max]
    let mut p_true = vec![0.0; n];
    p_true[0] = 0.8 * seg.max_pressure();
    if n > 1 {
        p_true[1] = 0.3 * seg.max_pressure();
    }
    let goal = solve(&seg, &p_true, &seg.initial_memory(), Start::STRAIGHT, &mech)?.state;
    println!(
        "{name}: target kx {:.3} 1/m, ky {:.3} 1/m, lambda {:.4}",
        goal.kx, goal.ky, goal.lambda
    );

    // feedforward: one call, no allocation after Controller::new
    let mut ctl = Controller::new(seg, ControlSettings::default())?;
    let cmd = ctl.solve(&Target::state(goal))?;
    let kpa: Vec<String> = cmd
        .pressures()
        .iter()
        .map(|p| format!("{:.1}", p / 1e3))
        .collect();
    println!(
        "feedforward: pressures {} kPa, state error {:.1e}, reachable {}, {} iterations",
        kpa.join(", "),
        cmd.error,
        cmd.reachable,
        cmd.report.iterations
    );

    // closed loop on a plant 20 % stiffer than the model
    let e0 = model
        .body
        .youngs_modulus
        .ok_or("the model gives no host modulus")?;
    let plant = model.with_set(&format!("body.youngs_modulus={}", 1.2 * e0))?;
    let plant = plant.to_segment()?;
    let mut est = Estimator::new(seg, EstimatorSettings::default())?;
    let mut fb = Feedback::new(seg, FeedbackSettings::default())?;
    let dt = 0.01;
    let mut applied = cmd.pressures().to_vec();
    let mut lengths = [0.0; MAX_PATHS];
    for tick in 0..=200 {
        let eq = solve(
            &plant,
            &applied,
            &plant.initial_memory(),
            Start::STRAIGHT,
            &mech,
        )?;
        let ns = eq.sensor_lengths(&plant, &mut lengths);
        let e = est.estimate(&Measurement {
            lengths: &lengths[..ns],
            valid: None,
            pressures: Some(&applied),
        });
        let a = fb.tick(&Target::state(goal), e.as_ref().ok(), dt, Some(&applied))?;
        applied = a.pressures().to_vec();
        if tick % 50 == 0 {
            let q = eq.state;
            println!(
                "tick {tick:3}: plant kx {:.3} ky {:.3} 1/m (error {:.3} 1/m)",
                q.kx,
                q.ky,
                ((q.kx - goal.kx).powi(2) + (q.ky - goal.ky).powi(2)).sqrt()
            );
        }
    }
    Ok(())
}
