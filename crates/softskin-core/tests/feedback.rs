//! Feedback through the estimator (issue 16 item 2): a constant model
//! offset is removed, an exact model is left exact, the rate limit and
//! the pressure bounds hold, no windup at the bounds, bad input.

mod common;

use softskin_core::control::{ControlError, Target};
use softskin_core::estimate::{Estimator, EstimatorSettings, Measurement};
use softskin_core::feedback::{Feedback, FeedbackSettings};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::{Features, Segment, State};

/// A plant and the loop around it: noise-free sensors, pressures measured.
struct Rig {
    plant: Segment,
    est: Estimator,
    fb: Feedback,
    applied: Vec<f64>,
    state: State,
    lengths: Vec<f64>,
    estimate: State,
}

impl Rig {
    fn new(model: Segment, plant: Segment, settings: FeedbackSettings) -> Self {
        Self::with_estimator(model, plant, settings, EstimatorSettings::default())
    }

    fn with_estimator(
        model: Segment,
        plant: Segment,
        settings: FeedbackSettings,
        estimator: EstimatorSettings,
    ) -> Self {
        let na = model.n_actuators();
        let mut r = Rig {
            plant,
            est: Estimator::new(model, estimator).unwrap(),
            fb: Feedback::new(model, settings).unwrap(),
            applied: vec![0.0; na],
            state: State::STRAIGHT,
            lengths: vec![0.0; plant.n_sensors()],
            estimate: State::STRAIGHT,
        };
        r.settle();
        r
    }

    fn settle(&mut self) {
        let mem = self.plant.initial_memory();
        let eq = solve(
            &self.plant,
            &self.applied,
            &mem,
            Start::at(&self.state),
            &EquilibriumSettings::default(),
        )
        .expect("the plant settles");
        self.state = eq.state;
        eq.sensor_lengths(&self.plant, &mut self.lengths);
    }

    /// One tick at 1 kHz; returns the applied pressures.
    fn tick(&mut self, target: &Target) -> softskin_core::feedback::Actuation {
        let e = self
            .est
            .estimate(&Measurement {
                lengths: &self.lengths,
                valid: None,
                pressures: Some(&self.applied),
            })
            .expect("the estimator answers");
        self.estimate = e.state;
        let a = self
            .fb
            .tick(target, Some(&e), 1e-3, Some(&self.applied))
            .expect("the feedback answers");
        self.applied.copy_from_slice(a.pressures());
        self.settle();
        a
    }
}

/// The tip-weighted target the loop uses (curvature 1, stretch 2 / L).
fn target(seg: &Segment, q: State) -> Target {
    Target {
        state: q,
        weights: [1.0, 1.0, 2.0 / seg.body().length, 0.0],
    }
}

fn weighted(t: &Target, q: &State) -> f64 {
    let (a, b) = (q.to_array(), t.state.to_array());
    (0..4)
        .map(|i| (t.weights[i] * (a[i] - b[i])).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn equilibrium(seg: &Segment, p: &[f64]) -> State {
    solve(
        seg,
        p,
        &seg.initial_memory(),
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    )
    .expect("mechanics")
    .state
}

/// The model's host modulus times `k` as the plant, the plant's own
/// equilibrium under every actuator pulling as the target, and the
/// weighted miss of the model's feedforward command on the plant.
fn stiffer_plant(model: &Segment, k: f64) -> (Segment, Target, f64) {
    let plant = common::parallel(216e3 * k, [389.0, 398.0, 819.0, 764.0], Features::ALL);
    let p = [0.7, 0.35, 0.25, 0.35].map(|u| u * model.max_pressure());
    let t = target(model, equilibrium(&plant, &p));
    let ff_command = softskin_core::control::Controller::new(*model, Default::default())
        .unwrap()
        .solve(&t)
        .unwrap();
    let ff = weighted(&t, &equilibrium(&plant, ff_command.pressures()));
    (plant, t, ff)
}

/// A plant 20 % stiffer or softer than the model, and a target the plant
/// reaches (its own equilibrium, every actuator pulling): the feedforward
/// command misses it by the model's error; the loop drives the estimate to
/// the target (type 1: after 2 s at 1 kHz, 40 time constants, to 1e-3 of
/// the feedforward's miss) and the plant to within the estimator's own
/// error of it (its model-error prior holds the estimate a little toward
/// the model: the plant's remaining error is the estimate's distance from
/// the plant, under 15 % of the feedforward's miss).
#[test]
fn a_constant_model_offset_is_removed() {
    let model = common::ds10();
    for k in [1.2, 0.8] {
        let (plant, t, ff) = stiffer_plant(&model, k);
        // (the sensors are noise-free; the estimator is told they are good
        // to 0.01 mm, so that the model's error is plain beside their
        // noise and the misfit gate opens:
        // `the_misfit_gate_holds_an_error_under_the_noise`)
        let estimator = EstimatorSettings {
            sensor_noise: 1e-5,
            ..EstimatorSettings::default()
        };
        let mut rig = Rig::with_estimator(model, plant, FeedbackSettings::default(), estimator);
        for _ in 0..2000 {
            rig.tick(&t);
        }
        let cl = weighted(&t, &rig.state);
        let to_estimate = weighted(&t, &rig.estimate);
        let estimator_error = weighted(
            &t,
            &State::from_vector(
                &(t.state.to_vector() + rig.state.to_vector() - rig.estimate.to_vector()),
            ),
        );
        assert!(ff > 0.05, "the model error is visible: {ff}");
        assert!(
            to_estimate <= 1e-3 * ff,
            "E x {k}: the estimate {to_estimate} from the target"
        );
        assert!(
            (cl - estimator_error).abs() <= 1e-3 * ff,
            "E x {k}: plant {cl}, the estimate's error {estimator_error}"
        );
        assert!(
            cl <= 0.15 * ff,
            "E x {k}: closed loop {cl} vs feedforward {ff}"
        );
    }
}

/// The misfit gate (`FeedbackSettings::misfit_gate`): the same 20 %
/// stiffer plant, the estimator told the sensors are good to 0.1 mm (the
/// default). The model's error moves each sensor by under its noise (the
/// exact model's misfit stays under the gate's 1.5), so the loop trusts
/// the model and leaves the feedforward command as it is; with the gate
/// open (`[0, 0]`), the same loop removes most of the offset. The gate is
/// what holds it.
#[test]
fn the_misfit_gate_holds_an_error_under_the_noise() {
    let model = common::ds10();
    let (plant, t, ff) = stiffer_plant(&model, 1.2);
    let run = |gate: [f64; 2]| {
        let settings = FeedbackSettings {
            misfit_gate: gate,
            ..FeedbackSettings::default()
        };
        let mut rig = Rig::new(model, plant, settings);
        for _ in 0..2000 {
            rig.tick(&t);
        }
        (weighted(&t, &rig.state), rig.fb.disturbance().amax())
    };
    let (held, held_offset) = run(FeedbackSettings::default().misfit_gate);
    assert!(
        held_offset < 1e-9 && (held - ff).abs() <= 1e-6 * ff,
        "gate shut: offset {held_offset}, plant {held} vs feedforward {ff}"
    );
    let (open, open_offset) = run([0.0, 0.0]);
    assert!(
        open_offset > 1e-3 && open <= 0.5 * ff,
        "gate open: offset {open_offset}, plant {open} vs feedforward {ff}"
    );
}

/// Truth = model and noise-free sensors: the offset stays zero and the
/// loop is the feedforward command.
#[test]
fn an_exact_model_is_left_exact() {
    let model = common::ds10();
    let p = [
        0.3 * model.max_pressure(),
        0.0,
        0.5 * model.max_pressure(),
        0.1 * model.max_pressure(),
    ];
    let t = target(&model, equilibrium(&model, &p));
    let mut rig = Rig::new(model, model, FeedbackSettings::default());
    for _ in 0..200 {
        rig.tick(&t);
    }
    assert!(
        weighted(&t, &rig.state) < 1e-6,
        "{}",
        weighted(&t, &rig.state)
    );
    assert!(
        rig.fb.disturbance().amax() < 1e-6,
        "{:?}",
        rig.fb.disturbance()
    );
}

/// A step in the target under a rate limit of 50 kPa/s: no actuator moves
/// more than 50 Pa per 1 ms tick, every pressure stays in [0, P_max], and
/// the limit is reported while it acts.
#[test]
fn the_rate_limit_and_the_bounds_hold() {
    let model = common::ds10();
    let pmax = model.max_pressure();
    let settings = FeedbackSettings {
        max_rate: 50e3,
        ..FeedbackSettings::default()
    };
    let mut rig = Rig::new(model, model, settings);
    let t = target(&model, equilibrium(&model, &[pmax, 0.0, 0.0, 0.2 * pmax]));
    let mut limited = 0;
    let mut last = rig.applied.clone();
    for _ in 0..3000 {
        let a = rig.tick(&t);
        for (i, p) in a.pressures().iter().enumerate() {
            assert!((0.0..=pmax).contains(p), "{p}");
            assert!(
                (p - last[i]).abs() <= 50.0 * (1.0 + 1e-12),
                "{} -> {p}",
                last[i]
            );
        }
        if a.rate_limited != 0 {
            limited += 1;
        }
        last = a.pressures().to_vec();
    }
    // P_max at 50 kPa/s: 3.4 s, so the limit acts all along
    assert!(limited > 2900, "{limited}");
}

/// A target out of reach for half a second (the command on its bounds),
/// then a reachable one: the model offset does not wind up (it is measured
/// from the plant, not summed from the error) and the loop recovers as a
/// fresh one does.
#[test]
fn no_windup_at_the_pressure_bounds() {
    let model = common::ds10();
    let plant = common::parallel(216e3 * 1.2, [389.0, 398.0, 819.0, 764.0], Features::ALL);
    let pmax = model.max_pressure();
    let far = target(&model, State::new(40.0, 0.0, 0.9, 0.0));
    let near = target(
        &model,
        equilibrium(&model, &[0.5 * pmax, 0.0, 0.1 * pmax, 0.0]),
    );
    let mut rig = Rig::new(model, plant, FeedbackSettings::default());
    let mut worst = 0.0f64;
    for _ in 0..500 {
        let a = rig.tick(&far);
        assert!(!a.command.reachable);
        worst = worst.max(a.disturbance.amax());
    }
    assert!(rig.applied.iter().any(|p| *p == pmax || *p == 0.0));
    // the plant's true offset from the model is a fraction of 1/m here
    assert!(worst < 1.0, "the offset wound up to {worst}");
    let mut fresh = Rig::new(model, plant, FeedbackSettings::default());
    for _ in 0..300 {
        rig.tick(&near);
        fresh.tick(&near);
    }
    let (a, b) = (weighted(&near, &rig.state), weighted(&near, &fresh.state));
    assert!(a <= 2.0 * b + 1e-4, "after the bounds {a}, fresh {b}");
}

#[test]
fn bad_input_is_a_typed_error() {
    let model = common::ds10();
    for (s, field) in [
        (
            FeedbackSettings {
                time_constant: 0.0,
                ..FeedbackSettings::default()
            },
            "time_constant",
        ),
        (
            FeedbackSettings {
                max_rate: f64::NAN,
                ..FeedbackSettings::default()
            },
            "max_rate",
        ),
        (
            FeedbackSettings {
                max_correction: [1.0, -1.0, 0.1, 0.1],
                ..FeedbackSettings::default()
            },
            "max_correction",
        ),
        (
            FeedbackSettings {
                misfit_gate: [3.0, 1.5],
                ..FeedbackSettings::default()
            },
            "misfit_gate",
        ),
        (
            FeedbackSettings {
                misfit_gate: [f64::NAN, 1.5],
                ..FeedbackSettings::default()
            },
            "misfit_gate",
        ),
    ] {
        match Feedback::new(model, s) {
            Err(ControlError::Settings(m)) => assert_eq!(m.field, field, "{m}"),
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut fb = Feedback::new(model, FeedbackSettings::default()).unwrap();
    let t = Target::curvature(1.0, 0.0);
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            fb.tick(&t, None, dt, None),
            Err(ControlError::Tick(_))
        ));
    }
    assert!(matches!(
        fb.tick(&t, None, 1e-3, Some(&[0.0, 0.0])),
        Err(ControlError::Tick(_))
    ));
    assert!(matches!(
        fb.tick(&t, None, 1e-3, Some(&[0.0, 0.0, -1.0, 0.0])),
        Err(ControlError::Tick(_))
    ));
    let nan = Target::curvature(f64::NAN, 0.0);
    assert!(matches!(
        fb.tick(&nan, None, 1e-3, None),
        Err(ControlError::Target(_))
    ));
    // no estimate: the offset is held (zero) and the feedforward command comes back
    let a = fb.tick(&t, None, 1e-3, None).unwrap();
    assert!(a.command.reachable && a.disturbance.amax() == 0.0);
}
