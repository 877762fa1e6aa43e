//! Estimate the state from a sensor log, tick by tick, and score it against
//! the tracked markers by seed 000 eq. 20, beside the open-loop prediction.
//! The Rust twin of `python/examples/02_estimate.py` (which does the same
//! on numpy arrays).
//!
//! Reads a bundled MCAP log (default: `fixtures/logs/parallel-dragonskin10-sweep.mcap`,
//! made by `softskin simulate` with 0.1 mm of noise) with its own model.
//!
//! Run: `cargo run --release --example estimate [log.mcap]`

use nalgebra::Point3;
use softskin::core::estimate::{Estimator, EstimatorSettings, Measurement};
use softskin::core::kinematics::{top_points, TrackingError};
use softskin::core::mechanics::{solve, EquilibriumSettings, Start};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("fixtures/logs/parallel-dragonskin10-sweep.mcap")
        });
    let log = softskin::replay::read_log(&path)?;
    let model = log
        .model
        .as_ref()
        .ok_or("the log has no model attachment")?;
    let seg = model.to_segment()?;
    let (sensors, pressures, markers) = (&log.sensors, &log.pressures, &log.markers);
    println!(
        "{}: {} samples of {} sensors ({})",
        path.display(),
        sensors.time_ns.len(),
        seg.n_sensors(),
        model.name
    );
    let mut est = Estimator::new(seg, EstimatorSettings::default())?;
    // the prediction's sensor strain memory, moved by its own equilibria
    let mut memory = seg.initial_memory();
    let (mut err_est, mut err_pred) = (TrackingError::default(), TrackingError::default());
    let (mut failed, mut l_max) = (0, 0.0f64);
    let mut rest: Vec<Option<Point3<f64>>> = vec![None; markers.reference.len()];
    let mut warm = None;
    let mut model_pts = vec![Point3::origin(); markers.reference.len()];
    for (i, &t) in sensors.time_ns.iter().enumerate() {
        // the pressures logged last at or before the sample (zero-order hold)
        let held = pressures.time_ns.partition_point(|&tp| tp <= t);
        let p = held
            .checked_sub(1)
            .map(|k| pressures.pressures[k].as_slice());
        let m = Measurement {
            lengths: &sensors.lengths[i],
            valid: Some(&sensors.valid[i]),
            pressures: p,
        };
        // one tick: no allocation, sub-millisecond (BENCHMARKS.md)
        let Ok(e) = est.estimate(&m) else {
            failed += 1;
            continue;
        };
        let predicted = p.and_then(|p| {
            solve(
                &seg,
                p,
                &memory,
                Start::from(warm.as_ref()),
                &EquilibriumSettings::default(),
            )
            .ok()
        });
        if let Some(eq) = &predicted {
            memory = eq.commit(&seg, &memory);
        }
        warm = predicted.map(|eq| eq.state);
        // the markers logged at this time: eq. 20 over the visible ones
        let Ok(k) = markers.time_ns.binary_search(&t) else {
            continue;
        };
        let (mut refs, mut seen) = (Vec::new(), Vec::new());
        for (j, x) in markers.positions[k].iter().enumerate() {
            if x.iter().all(|c| c.is_finite()) {
                let x = Point3::new(x[0], x[1], x[2]);
                let r = *rest[j].get_or_insert(x);
                l_max = l_max.max((x - r).norm());
                refs.push(markers.reference[j]);
                seen.push(x);
            }
        }
        let pts = &mut model_pts[..refs.len()];
        top_points(&seg, &e.state, &refs, pts);
        err_est.add(pts, &seen);
        if let Some(eq) = &predicted {
            top_points(&seg, &eq.state, &refs, pts);
            err_pred.add(pts, &seen);
        }
    }
    let pct = |e: &TrackingError| {
        e.error(l_max)
            .map_or("-".into(), |v| format!("{:.2} %", v * 100.0))
    };
    println!(
        "{} ticks estimated, {failed} failed; l_max {:.1} mm",
        sensors.time_ns.len() - failed,
        l_max * 1e3
    );
    println!(
        "eq. 20: estimate {}, open-loop prediction {}",
        pct(&err_est),
        pct(&err_pred)
    );
    Ok(())
}
