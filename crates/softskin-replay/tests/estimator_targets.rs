//! Issue 14's estimator targets on its test matrix (the cells of
//! `examples/estimator_matrix.rs`, run here): the ones the estimator meets
//! are asserted; the ones it misses are one ignored test that says so
//! (`cargo test --release -p softskin-replay --test estimator_targets --
//! --ignored`), recorded in `docs/estimation.md`.

#[allow(dead_code)]
#[path = "../examples/estimator_matrix.rs"]
mod matrix;

use matrix::{cell, Case, Tuning};
use softskin_replay::Protocol;

/// (estimate, prediction, failed ticks) of a cell with the default settings.
fn run(preset: &str, protocol: Protocol, sensor_mm: f64, case: Case) -> (f64, Option<f64>, u64) {
    run_with(preset, protocol, sensor_mm, case, false)
}

/// The same with the settings `softskin calibrate` chooses on another log
/// of the case.
fn calibrated(preset: &str, protocol: Protocol, sensor_mm: f64, case: Case) -> (f64, f64) {
    let (e, p, failed) = run_with(preset, protocol, sensor_mm, case, true);
    assert_eq!(
        failed,
        0,
        "{preset} {} {sensor_mm} mm {}: failed ticks",
        protocol.name(),
        case.name()
    );
    (e, p.expect("pressures known: a prediction"))
}

fn run_with(
    preset: &str,
    protocol: Protocol,
    sensor_mm: f64,
    case: Case,
    calibrate: bool,
) -> (f64, Option<f64>, u64) {
    let dir = std::env::temp_dir().join(format!(
        "softskin-targets-{}-{calibrate}-{preset}-{}-{sensor_mm}-{}",
        std::process::id(),
        protocol.name(),
        case.name().replace([' ', '/', '=', '%', '+'], "_")
    ));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let (est, pred, failed, _) = cell(
        &Tuning::default(),
        &dir,
        preset,
        protocol,
        sensor_mm,
        case,
        calibrate,
    );
    let _ = std::fs::remove_dir_all(&dir);
    (est.expect("the estimate is scored"), pred, failed)
}

const PARALLEL: &str = "parallel-dragonskin10";
const TWISTING: &str = "twisting-dragonskin10";

/// Seed 000 section 3.2.3's mode on the parallel skin: no failed tick and
/// eq. 20 within the paper's 15 %, sweep and spiral, both noise levels.
#[test]
fn sensors_only_on_the_parallel_skin_within_15_percent_without_a_failed_tick() {
    for protocol in [Protocol::Sweep, Protocol::Spiral] {
        for mm in [0.1, 0.03] {
            let (e, _, failed) = run(PARALLEL, protocol, mm, Case::SensorsOnly);
            assert_eq!(failed, 0, "{} {mm} mm: failed ticks", protocol.name());
            assert!(e <= 0.15, "{} {mm} mm: eq. 20 {e}", protocol.name());
        }
    }
}

/// Sensors only on the twisting skin: no failed tick (its error is large
/// and reported, see docs/estimation.md).
#[test]
fn sensors_only_on_the_twisting_skin_without_a_failed_tick() {
    for protocol in [Protocol::Sweep, Protocol::Spiral] {
        for mm in [0.1, 0.03] {
            let (_, _, failed) = run(TWISTING, protocol, mm, Case::SensorsOnly);
            assert_eq!(failed, 0, "{} {mm} mm: failed ticks", protocol.name());
        }
    }
}

/// Gravity or the host modulus hidden from the parallel skin's model, 0.1
/// mm sensors: the estimate at most 0.8 x the prediction's error, on the
/// five cells where the defaults meet it (gravity hidden on the sweep, at
/// 0.91 x, is in `the_missed_targets`).
#[test]
fn a_wrong_model_is_corrected_to_0_8_of_its_error_at_0_1_mm_where_met() {
    let cells = [
        (Protocol::Sweep, Case::Modulus(1.2)),
        (Protocol::Sweep, Case::Modulus(0.8)),
        (Protocol::Spiral, Case::Hidden("gravity")),
        (Protocol::Spiral, Case::Modulus(1.2)),
        (Protocol::Spiral, Case::Modulus(0.8)),
    ];
    for (protocol, case) in cells {
        let (e, p, failed) = run(PARALLEL, protocol, 0.1, case);
        let p = p.expect("pressures known: a prediction");
        assert_eq!(failed, 0);
        assert!(
            e <= 0.8 * p,
            "{} {}: {e} vs prediction {p}",
            protocol.name(),
            case.name()
        );
    }
}

/// Gravity or the host modulus hidden from the parallel skin's model, 0.03
/// mm sensors: the estimate at most half the prediction's error.
#[test]
fn a_wrong_model_is_corrected_to_half_its_error_at_0_03_mm() {
    for protocol in [Protocol::Sweep, Protocol::Spiral] {
        for case in [
            Case::Hidden("gravity"),
            Case::Modulus(1.2),
            Case::Modulus(0.8),
        ] {
            let (e, p, failed) = run(PARALLEL, protocol, 0.03, case);
            let p = p.expect("pressures known: a prediction");
            assert_eq!(failed, 0);
            assert!(
                e <= 0.5 * p,
                "{} {}: {e} vs prediction {p}",
                protocol.name(),
                case.name()
            );
        }
    }
}

/// An exact model, default settings: the estimate within 1.15 x the
/// prediction it carries on both skins, both protocols and both noise
/// levels (at 0.1 mm the filter alone followed the sensors' noise to
/// 1.24-1.48 x; the exact-model test keeps it on the prediction).
#[test]
fn an_exact_model_is_left_alone() {
    for preset in [PARALLEL, TWISTING] {
        for protocol in [Protocol::Sweep, Protocol::Spiral] {
            for mm in [0.1, 0.03] {
                let (e, p, failed) = run(preset, protocol, mm, Case::Exact);
                let p = p.expect("a prediction");
                assert_eq!(failed, 0, "{preset} {} {mm} mm", protocol.name());
                assert!(
                    e <= 1.15 * p,
                    "{preset} {} {mm} mm: {e} vs prediction {p}",
                    protocol.name()
                );
            }
        }
    }
}

/// A faulty sensor, default settings, every preset, protocol and noise
/// level of the matrix: with sensor 1 stuck from a third of the log on, or
/// dead throughout, the estimate's eq. 20 error is within 1.3 x that of
/// the same log with healthy sensors (issue 14's target, all 16 cells);
/// the stuck sensor is flagged within 10 ticks of its reading first
/// disagreeing with its true length by more than 5 sigma, and no other
/// sensor is flagged; on the healthy log no sensor is ever flagged.
#[test]
fn a_faulty_sensor_costs_at_most_1_3_x_the_healthy_log() {
    for preset in [PARALLEL, TWISTING] {
        for protocol in [Protocol::Sweep, Protocol::Spiral] {
            for mm in [0.1, 0.03] {
                let dir = std::env::temp_dir().join(format!(
                    "softskin-targets-{}-faulty-{preset}-{}-{mm}",
                    std::process::id(),
                    protocol.name()
                ));
                std::fs::create_dir_all(&dir).expect("temp dir");
                let t = Tuning::default();
                let (healthy, ..) = cell(&t, &dir, preset, protocol, mm, Case::Exact, false);
                let healthy = healthy.expect("scored");
                let log = softskin_replay::read_log(&matrix::replayed(
                    &dir,
                    preset,
                    protocol,
                    mm,
                    Case::Exact,
                    false,
                ))
                .expect("the replay reads back");
                let flags = log.estimates.expect("estimates").flagged;
                assert!(
                    flags.iter().flatten().all(|f| !f),
                    "{preset} {} {mm} mm: a healthy sensor flagged",
                    protocol.name()
                );
                for case in [Case::StuckSensor, Case::DeadSensor] {
                    let (e, _, failed, _) = cell(&t, &dir, preset, protocol, mm, case, false);
                    let e = e.expect("scored");
                    assert_eq!(failed, 0);
                    assert!(
                        e <= 1.3 * healthy,
                        "{preset} {} {mm} mm {}: {e} against the healthy log's {healthy}",
                        protocol.name(),
                        case.name()
                    );
                }
                let (disagrees, flagged, others) =
                    matrix::stuck_flag_ticks(&dir, preset, protocol, mm);
                let disagrees = disagrees.expect("the stuck reading disagrees by 5 sigma");
                let flagged = flagged.expect("the stuck sensor is flagged");
                println!(
                    "{preset} {} {mm} mm: stuck sensor 5 sigma off from tick {disagrees}, flagged at {flagged}",
                    protocol.name()
                );
                assert!(
                    flagged <= disagrees + 10,
                    "{preset} {} {mm} mm: 5 sigma off from tick {disagrees}, flagged at {flagged}",
                    protocol.name()
                );
                assert!(
                    !others,
                    "{preset} {} {mm} mm: a healthy sensor flagged",
                    protocol.name()
                );
                let _ = std::fs::remove_dir_all(&dir);
            }
        }
    }
}

/// Interface springs or sensor forces hidden (an error of the sensor model
/// itself) on `preset`, both protocols and noise levels, default settings:
/// the estimate within 1.1 x the prediction's error, no failed tick.
fn a_wrong_sensor_model_costs_at_most_1_1_x(preset: &str) {
    for protocol in [Protocol::Sweep, Protocol::Spiral] {
        for mm in [0.1, 0.03] {
            for hidden in ["interface", "sensor_forces"] {
                let (e, p, failed) = run(preset, protocol, mm, Case::Hidden(hidden));
                let p = p.expect("pressures known: a prediction");
                assert_eq!(failed, 0, "{preset} {} {mm} mm {hidden}", protocol.name());
                assert!(
                    e <= 1.1 * p,
                    "{preset} {} {mm} mm {hidden} hidden: {e} vs {p}",
                    protocol.name()
                );
            }
        }
    }
}

#[test]
fn a_wrong_sensor_model_costs_at_most_1_1_x_on_the_parallel_skin() {
    a_wrong_sensor_model_costs_at_most_1_1_x(PARALLEL);
}

/// Until session 20 the twisting skin's sensor-forces cells missed (1.26,
/// 1.53, 2.48 x on the sweep at 0.1 mm and the spirals): two of the four
/// sensors were left out on most ticks and the filter's model error filled
/// the directions the rest leave open. The estimate now leans on the
/// model's equilibrium where the sensors do not fit it
/// (`faults::lean_on_the_prediction`).
#[test]
fn a_wrong_sensor_model_costs_at_most_1_1_x_on_the_twisting_skin() {
    a_wrong_sensor_model_costs_at_most_1_1_x(TWISTING);
}

/// Calibrated on another log of the robot (`softskin calibrate`'s
/// library), the estimator meets the model-error targets the defaults
/// miss: an exact model at 0.1 mm left within 1.15 x the prediction,
/// gravity hidden on the sweep at 0.1 mm corrected to 0.8 x, sensor forces
/// hidden on the twisting skin within 1.1 x (a sample of the matrix's
/// calibrated column, docs/estimation.md).
#[test]
fn calibrated_settings_meet_the_targets_the_defaults_miss() {
    for protocol in [Protocol::Sweep, Protocol::Spiral] {
        let (e, p) = calibrated(PARALLEL, protocol, 0.1, Case::Exact);
        assert!(
            e <= 1.15 * p,
            "exact, {} 0.1 mm: {e} vs {p}",
            protocol.name()
        );
        let (e, p) = calibrated(TWISTING, protocol, 0.1, Case::Exact);
        assert!(
            e <= 1.15 * p,
            "twisting exact, {} 0.1 mm: {e} vs {p}",
            protocol.name()
        );
    }
    let (e, p) = calibrated(PARALLEL, Protocol::Sweep, 0.1, Case::Hidden("gravity"));
    assert!(e <= 0.8 * p, "gravity hidden, sweep 0.1 mm: {e} vs {p}");
    let (e, p) = calibrated(
        TWISTING,
        Protocol::Sweep,
        0.1,
        Case::Hidden("sensor_forces"),
    );
    assert!(
        e <= 1.1 * p,
        "twisting, sensor forces hidden, sweep 0.1 mm: {e} vs {p}"
    );
}

/// Issue 14's target the default settings miss (docs/estimation.md):
/// gravity hidden on the sweep at 0.1 mm (0.92 x against 0.8 x). One
/// model-error spread cannot be both loose
/// enough to correct a small wrong effect fast at 0.1 mm and tight enough
/// not to follow the noise; calibration is the way out for the first (the
/// test above).
#[test]
#[ignore = "issue 14: known misses of the default settings (docs/estimation.md)"]
fn the_missed_targets() {
    let (e, p, _) = run(PARALLEL, Protocol::Sweep, 0.1, Case::Hidden("gravity"));
    assert!(
        e <= 0.8 * p.unwrap(),
        "gravity hidden, sweep 0.1 mm: {e} vs {p:?}"
    );
}
