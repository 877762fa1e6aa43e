//! Issue 16: the feedforward controller finds the global answer. On every
//! preset, 200 targets that are the equilibria of random pressures in the
//! box are all reached (full state and curvature only), cold; 20 targets
//! beyond the reachable set give the closest state, `reachable = false`.

use softskin::core::control::{ControlSettings, Controller, Target};
use softskin::core::mechanics::{solve, EquilibriumSettings, Start};
use softskin::core::random::SplitMix64;
use softskin::core::{Segment, State};

const PRESETS: [&str; 5] = [
    "parallel-dragonskin10",
    "parallel-ecoflex0050",
    "parallel-smoothsil936",
    "twisting-dragonskin10",
    "twisting-ecoflex0050",
];

fn segment(name: &str) -> Segment {
    softskin::model::load(name)
        .and_then(|f| f.to_segment())
        .expect("preset")
}

fn equilibrium(seg: &Segment, p: &[f64]) -> State {
    solve(
        seg,
        p,
        &seg.initial_memory(),
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    )
    .expect("an equilibrium")
    .state
}

fn weighted(t: &Target, q: &State) -> f64 {
    let (a, b) = (q.to_vector(), t.state.to_vector());
    (0..4)
        .map(|i| (t.weights[i] * (a[i] - b[i])).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The targets missed (as text) and the cold solve times (us), per preset.
fn reachable_run(tolerance: f64) -> (Vec<String>, usize) {
    let mut misses = Vec::new();
    let mut total = 0;
    for (pi, name) in PRESETS.iter().enumerate() {
        let seg = segment(name);
        let n = seg.n_actuators();
        let pm = seg.max_pressure();
        let mut rng = SplitMix64::new(1000 + pi as u64);
        let mut ctl = Controller::new(seg, ControlSettings::default()).expect("controller");
        let mut times = Vec::new();
        for k in 0..200 {
            let p: Vec<f64> = (0..n).map(|_| rng.uniform() * pm).collect();
            let q = equilibrium(&seg, &p);
            for (kind, t) in [
                ("full", Target::state(q)),
                ("curvature", Target::curvature(q.kx, q.ky)),
            ] {
                total += 1;
                ctl.reset();
                let t0 = std::time::Instant::now();
                let r = ctl.solve(&t);
                times.push(t0.elapsed().as_secs_f64() * 1e6);
                match r {
                    Ok(c) if weighted(&t, &c.state) <= tolerance => {}
                    Ok(c) => misses.push(format!(
                        "{name} {kind} #{k}: error {:.3e} from p {:.0?} ({:?}, got p {:.0?})",
                        c.error,
                        p,
                        c.report,
                        c.pressures()
                    )),
                    Err(e) => misses.push(format!("{name} {kind} #{k}: {e}")),
                }
            }
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{name}: cold median {:.0} us, p90 {:.0} us, max {:.0} us (a test build's timing)",
            times[times.len() / 2],
            times[times.len() * 9 / 10],
            times[times.len() - 1]
        );
    }
    (misses, total)
}

/// 200 random reachable targets per preset, full state and curvature
/// only, cold: every one reached to 1e-9 in the weighted state error.
#[test]
fn every_reachable_target_is_reached_cold() {
    let (misses, total) = reachable_run(1e-9);
    assert!(
        misses.is_empty(),
        "{} of {total} missed:\n{}",
        misses.len(),
        misses.join("\n")
    );
}

/// 20 targets per preset beyond the reachable set (curvature three times
/// the largest the pressure box reaches, in 20 directions): not reached,
/// and the state returned is at least as close to the target as the
/// equilibrium of any of 300 random commands in the box (the closest state,
/// as far as a dense sample can tell).
#[test]
fn unreachable_targets_give_the_closest_state() {
    for (pi, name) in PRESETS.iter().enumerate() {
        let seg = segment(name);
        let n = seg.n_actuators();
        let pm = seg.max_pressure();
        let mut rng = SplitMix64::new(2000 + pi as u64);
        let sample: Vec<State> = (0..300)
            .map(|_| {
                let p: Vec<f64> = (0..n).map(|_| rng.uniform() * pm).collect();
                equilibrium(&seg, &p)
            })
            .collect();
        let kmax = sample
            .iter()
            .map(|q| q.kx.hypot(q.ky))
            .fold(0.0f64, f64::max);
        let mut ctl = Controller::new(seg, ControlSettings::default()).expect("controller");
        for k in 0..20 {
            let a = std::f64::consts::TAU * k as f64 / 20.0;
            let t = Target::curvature(3.0 * kmax * a.cos(), 3.0 * kmax * a.sin());
            ctl.reset();
            let c = ctl.solve(&t).unwrap_or_else(|e| panic!("{name} #{k}: {e}"));
            assert!(!c.reachable, "{name} #{k}: {c:?}");
            let best = sample
                .iter()
                .map(|q| weighted(&t, q))
                .fold(f64::INFINITY, f64::min);
            assert!(
                c.error <= best * (1.0 + 1e-9),
                "{name} #{k}: error {} against a sampled command's {best}",
                c.error
            );
            assert!(
                (weighted(&t, &c.state) - c.error).abs() <= 1e-12 * c.error.max(1.0),
                "{name} #{k}: the reported error is the state's"
            );
        }
    }
}
