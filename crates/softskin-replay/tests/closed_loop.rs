//! Issue 16's loop (`softskin loop`'s library): on the spiral and square
//! traces with gravity hidden from the model or the host modulus 20 % off
//! in the plant, the closed loop at most halves the feedforward error on
//! parallel-dragonskin10 and parallel-ecoflex0050, without oscillation;
//! with truth = model it is the feedforward run; the run's log
//! replays; bad options are typed errors checked before anything is
//! allocated. (The cells of `examples/loop_matrix.rs`, run here over 5 s
//! at 1 kHz.)

#[allow(dead_code)]
#[path = "../examples/loop_matrix.rs"]
mod matrix;

use matrix::{cell, Case};
use softskin_replay::closed_loop::{run_loop, LoopSettings, TOPIC_TARGET};
use softskin_replay::{read_log, replay, Overwrite, Protocol, ReplayError, ReplaySettings};

fn options() -> LoopSettings {
    LoopSettings {
        duration: 5.0,
        ..LoopSettings::default()
    }
}

const PRESETS: [&str; 2] = ["parallel-dragonskin10", "parallel-ecoflex0050"];
const PROTOCOLS: [Protocol; 2] = [Protocol::Spiral, Protocol::Square];

/// Gravity hidden, host modulus +-20 %: closed loop <= 0.5 x the
/// feedforward's eq. 20, the command's total variation <= 1.5 x the
/// feedforward's (no sustained oscillation), no failed tick.
#[test]
fn the_closed_loop_halves_the_feedforward_error_where_the_model_is_wrong() {
    let o = options();
    for preset in PRESETS {
        for protocol in PROTOCOLS {
            for case in [Case::GravityHidden, Case::Modulus(1.2), Case::Modulus(0.8)] {
                let s = cell(preset, protocol, case, &o);
                let (f, c) = (&s.feedforward, &s.closed_loop);
                let label = format!("{preset} {} {}", protocol.name(), case.name());
                assert!(
                    c.tracking_error <= 0.5 * f.tracking_error,
                    "{label}: closed loop {} vs feedforward {}",
                    c.tracking_error,
                    f.tracking_error
                );
                assert!(
                    c.command_variation <= 1.5 * f.command_variation,
                    "{label}: command variation {} vs {}",
                    c.command_variation,
                    f.command_variation
                );
                assert_eq!(c.estimator_failures + c.control_failures, 0, "{label}");
            }
        }
    }
}

/// Truth = model (issue 16: closed loop no worse than 1.1 x feedforward):
/// the feedforward command is exact (quasi-static plant, eq. 20 at
/// rounding's level), and the feedback's misfit gate
/// (`FeedbackSettings::misfit_gate`) takes no offset while the exact model
/// predicts the sensors within their noise, so the closed loop's error and
/// command are the feedforward's (sessions 11-13, without the gate: 0.17-0.21
/// %, the sensors' noise through the estimate).
#[test]
fn truth_equals_model_within_1_1_x_the_feedforward() {
    let o = options();
    for preset in PRESETS {
        for protocol in PROTOCOLS {
            let s = cell(preset, protocol, Case::Exact, &o);
            let (f, c) = (&s.feedforward, &s.closed_loop);
            let label = format!("{preset} {}", protocol.name());
            assert!(f.tracking_error < 1e-9, "{label}: {}", f.tracking_error);
            assert!(
                c.tracking_error <= 1.1 * f.tracking_error,
                "{label}: closed loop {} vs feedforward {}",
                c.tracking_error,
                f.tracking_error
            );
            assert!(
                c.command_variation <= 1.1 * f.command_variation,
                "{label}: {} vs {}",
                c.command_variation,
                f.command_variation
            );
        }
    }
}

/// `-o`: the closed-loop run as a log `softskin replay` reads (its input
/// topics and the target), one sample per tick; an existing file is kept
/// unless replacing is asked for.
#[test]
fn the_run_is_written_as_a_log_that_replays() {
    let dir = std::env::temp_dir().join(format!("softskin-loop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("loop.mcap");
    let model = softskin_model::load("parallel-dragonskin10").unwrap();
    let o = LoopSettings {
        duration: 0.2,
        set: vec!["body.youngs_modulus=250e3".into()],
        output: Some(out.clone()),
        overwrite: Overwrite::Refuse,
        ..LoopSettings::default()
    };
    let s = run_loop(&model, "parallel-dragonskin10", &o).unwrap();
    assert_eq!(s.ticks, 200);
    let log = read_log(&out).unwrap();
    assert!(
        log.complete && log.problems.is_empty(),
        "{:?}",
        log.problems
    );
    assert_eq!(log.sensors.len(), 200);
    assert_eq!(log.pressures.len(), 200);
    assert_eq!(log.markers.len(), 200);
    assert_eq!(log.truth.as_ref().map(|t| t.state.len()), Some(200));
    assert_eq!(log.other_topics.get(TOPIC_TARGET), Some(&200));
    // the plant's pressures and state are the closed-loop run's
    assert_eq!(log.pressures.pressures[199], s.closed_loop.pressures[199]);
    assert_eq!(
        log.truth.as_ref().unwrap().state[199],
        s.closed_loop.plant[199]
    );
    // the same run again refuses to replace it
    let again = run_loop(&model, "parallel-dragonskin10", &o);
    assert!(matches!(again, Err(ReplayError::Output(_))), "{again:?}");
    let replayed = dir.join("loop.replay.mcap");
    let r = replay(
        &out,
        &replayed,
        &ReplaySettings::default(),
        &mut |_| {},
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(r.samples.input, 200);
    assert_eq!(r.samples.rejected, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_options_are_typed_errors() {
    let model = softskin_model::load("parallel-dragonskin10").unwrap();
    let bad = |o: LoopSettings, word: &str| match run_loop(&model, "parallel-dragonskin10", &o) {
        Err(ReplayError::Options(m)) => assert!(m.contains(word), "{m}"),
        other => panic!("{word}: {other:?}"),
    };
    let d = LoopSettings::default;
    bad(LoopSettings { rate: 0.0, ..d() }, "--rate");
    bad(
        LoopSettings {
            rate: f64::NAN,
            ..d()
        },
        "--rate",
    );
    bad(
        LoopSettings {
            duration: -1.0,
            ..d()
        },
        "--duration",
    );
    // 1e7 ticks: refused before anything is allocated
    bad(
        LoopSettings {
            rate: 1e6,
            duration: 10.0,
            ..d()
        },
        "ticks",
    );
    bad(
        LoopSettings {
            sensor_noise: f64::INFINITY,
            ..d()
        },
        "--sensor-noise",
    );
    let mut o = d();
    o.feedback.time_constant = 0.0;
    bad(o, "time_constant");
    // a --set that changes nothing claims an effect that is not there
    let o = LoopSettings {
        set: vec!["features.gravity=true".into()],
        ..d()
    };
    assert!(matches!(
        run_loop(&model, "parallel-dragonskin10", &o),
        Err(ReplayError::Options(_))
    ));
}
