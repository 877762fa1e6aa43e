//! An embedded-style control loop (issue 16, item 4): at a fixed rate,
//! read the sensors, estimate the state, correct the command through the
//! estimate ([`softskin_core::feedback`]), write the pressures to the
//! actuators. The model is the Dragon Skin 10 parallel skin of
//! `shared/spec/parameters.md` (built in code); the plant is the same skin
//! with a host 20 % stiffer than the model says, read with 0.1 mm sensor
//! noise; the target traces a circle of curvature (2 1/m, one turn in 2 s).
//! The feedforward command alone (the controller on the model, computed
//! before the loop for comparison) misses the circle by the model's error;
//! the program checks that the loop at least halves that miss.
//!
//! Everything the loop touches is created before it starts; a counting
//! global allocator checks that the loop itself allocates nothing (as on a
//! microcontroller without a heap), and the program exits non-zero if it
//! did. Run by the test command (`scripts/test-all.sh`):
//! `cargo run --release -p softskin-core --example embedded_loop`.

#[path = "../tests/common/mod.rs"]
mod common;

use softskin_core::control::{ControlSettings, Controller, Target};
use softskin_core::estimate::{Estimator, EstimatorSettings, Measurement};
use softskin_core::feedback::{Feedback, FeedbackSettings};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::segment::MAX_PATHS;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Counts every allocation of the process.
struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Loop rate (Hz) and length (ticks).
const RATE: f64 = 1000.0;
const TICKS: usize = 2000;
/// The target circle's curvature (1/m), within the skin's reach in every direction.
const RADIUS: f64 = 2.0;
/// Sensor noise (m).
const SENSOR_NOISE: f64 = 1e-4;

/// The target at tick `k`.
fn target(k: usize) -> Target {
    let a = std::f64::consts::TAU * 0.5 * k as f64 / RATE;
    Target::curvature(RADIUS * a.cos(), RADIUS * a.sin())
}

/// The curvature error of `q` against `t` (1/m).
fn miss(t: &Target, q: &softskin_core::State) -> f64 {
    (q.kx - t.state.kx).hypot(q.ky - t.state.ky)
}

fn main() {
    // --- set-up: everything the loop uses, allocated here ---
    let seg = common::ds10();
    let plant_seg = common::parallel(216e3 * 1.2, [389.0, 398.0, 819.0, 764.0], seg.features());
    let n = seg.n_actuators();
    let ns = seg.n_sensors();
    let mech = EquilibriumSettings::default();
    let memory = plant_seg.initial_memory();
    let mut estimator = Estimator::new(
        seg,
        EstimatorSettings {
            sensor_noise: SENSOR_NOISE,
            ..EstimatorSettings::default()
        },
    )
    .expect("estimator settings");
    let mut feedback = Feedback::new(seg, FeedbackSettings::default()).expect("feedback");
    // the feedforward command's miss on the plant, tick by tick (for the report)
    let mut feedforward = [0.0; TICKS];
    {
        let mut controller = Controller::new(seg, ControlSettings::default()).expect("controller");
        let mut warm = None;
        for (k, m) in feedforward.iter_mut().enumerate() {
            let c = controller.solve(&target(k)).expect("feedforward");
            let eq = solve(
                &plant_seg,
                c.pressures(),
                &memory,
                Start::from(warm.as_ref()),
                &mech,
            )
            .expect("plant");
            warm = Some(eq.state);
            *m = miss(&target(k), &eq.state);
        }
    }
    let mut noise = softskin_core::random::SplitMix64::new(7);
    let mut command = [0.0; MAX_PATHS];
    let mut plant = None;
    let mut lengths = [0.0; MAX_PATHS];
    let mut tick_us = [0.0; TICKS];
    let mut closed = [0.0; TICKS];
    let (mut worst_state, mut unreached, mut failed) = (0.0f64, 0usize, 0usize);
    let dt = 1.0 / RATE;

    // --- the loop: no allocation from here on ---
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for (k, slot) in tick_us.iter_mut().enumerate() {
        // the plant: the equilibrium under the last command, sensed
        let eq = solve(
            &plant_seg,
            &command[..n],
            &memory,
            Start::from(plant.as_ref()),
            &mech,
        )
        .expect("plant");
        plant = Some(eq.state);
        let ls = eq.sensor_lengths(&plant_seg, &mut lengths);
        for l in lengths.iter_mut().take(ls) {
            *l += SENSOR_NOISE * noise.normal();
        }
        // the controller's tick: estimate, then feedback
        let start = Instant::now();
        let estimate = estimator.estimate(&Measurement {
            lengths: &lengths[..ns],
            valid: None,
            pressures: Some(&command[..n]),
        });
        let t = target(k);
        let act = feedback.tick(&t, estimate.as_ref().ok(), dt, Some(&command[..n]));
        *slot = start.elapsed().as_secs_f64() * 1e6;
        match (estimate, act) {
            (Ok(e), Ok(a)) => {
                worst_state = worst_state.max((e.state.to_vector() - eq.state.to_vector()).amax());
                unreached += usize::from(!a.command.reachable);
                // write the actuators (in [0, P_max] already)
                command[..n].copy_from_slice(a.pressures());
            }
            _ => failed += 1,
        }
        // the plant under the new command, scored against this tick's target
        let next = solve(
            &plant_seg,
            &command[..n],
            &memory,
            Start::from(plant.as_ref()),
            &mech,
        )
        .expect("plant");
        closed[k] = miss(&t, &next.state);
    }
    let allocated = ALLOCATIONS.load(Ordering::Relaxed) - before;

    // --- report ---
    // after the first 0.2 s (the offset filter's start)
    let settled = (0.2 * RATE) as usize;
    let mean = |v: &[f64]| v[settled..].iter().sum::<f64>() / (v.len() - settled) as f64;
    let (ff, cl) = (mean(&feedforward), mean(&closed));
    tick_us.sort_by(f64::total_cmp);
    println!(
        "{TICKS} ticks at {RATE} Hz: estimate + feedback median {:.0} us, p99 {:.0} us, max {:.0} us \
         (budget {:.0} us); curvature miss on the plant (host 20 % stiffer than the model) \
         {cl:.4} 1/m closed loop against {ff:.4} 1/m feedforward ({:.2} x); worst state error of \
         the estimate {worst_state:.2e}; {unreached} shifted targets not reached, {failed} ticks \
         failed; {allocated} allocations in the loop",
        tick_us[TICKS / 2],
        tick_us[TICKS * 99 / 100],
        tick_us[TICKS - 1],
        1e6 / RATE,
        cl / ff
    );
    if allocated != 0 || failed != 0 || unreached != 0 || cl > 0.5 * ff {
        eprintln!(
            "embedded_loop: the loop allocated, failed, missed a target or did not halve the miss"
        );
        std::process::exit(1);
    }
}
