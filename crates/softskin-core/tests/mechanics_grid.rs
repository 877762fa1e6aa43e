//! The mechanics solve converges on every preset over the pressure box
//! `[0, P_max]^n` (each actuator alone, adjacent pairs, all four), with a
//! residual below 1e-10 at the returned state, checked independently.

#![allow(clippy::needless_range_loop)]

mod common;

use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::resultant::evaluate;
use softskin_core::{Features, Segment};

/// Where an equilibrium may not exist: a helical skin on a soft segment
/// with some features off passes a fold as pressure rises (the actuator's
/// path stops shortening as bending and unwinding grow), beyond which the
/// model has no equilibrium near the physical branch (a snap-through; e.g.
/// about 114 kPa on EcoFlex 00-50 without C and G). The presets themselves
/// (all features) must converge everywhere.
fn may_fold(name: &str, seg: &Segment) -> bool {
    name.starts_with("twisting") && seg.features() != Features::ALL
}

fn check(
    name: &str,
    seg: &Segment,
    p: &[f64; 4],
    warm: Option<&softskin_core::State>,
) -> Option<softskin_core::State> {
    let mem = seg.initial_memory();
    let e = match solve(
        seg,
        p,
        &mem,
        Start::from(warm),
        &EquilibriumSettings::default(),
    ) {
        Ok(e) => e,
        Err(softskin_core::mechanics::MechanicsError::NotConverged { report, .. })
            if may_fold(name, seg) =>
        {
            // honest failure: a clear residual, no state
            assert!(report.residual > 1e-6, "{name} {p:?}: {report:?}");
            return None;
        }
        Err(err) => panic!("{name} {p:?}: {err}"),
    };
    assert!(e.report.converged());
    // residual recomputed from scratch at the returned state
    let ev = evaluate(seg, &e.state, p, &mem, false, None);
    let r = (e.state.to_vector() - ev.g).amax();
    assert!(r < 1e-10, "{name} {p:?}: residual {r}");
    assert!((r - e.report.residual).abs() < 1e-10);
    assert!(e.validity.pressure_out_of_range == 0);
    Some(e.state)
}

fn grid(levels: usize, pmax: f64) -> Vec<f64> {
    (0..levels)
        .map(|i| pmax * i as f64 / (levels - 1) as f64)
        .collect()
}

fn sweep(features: Features, fine: usize, coarse: usize) {
    for (name, seg) in common::all_presets(features) {
        let pmax = seg.max_pressure();
        let g = grid(fine, pmax);
        for k in 0..4 {
            let mut warm = None;
            for &a in &g {
                let mut p = [0.0; 4];
                p[k] = a;
                check(name, &seg, &p, None);
                // and warm-started along the sweep, as a replay would
                warm = check(name, &seg, &p, warm.as_ref());
            }
            for &a in &grid(coarse, pmax) {
                for &b in &grid(coarse, pmax) {
                    let mut p = [0.0; 4];
                    p[k] = a;
                    p[(k + 1) % 4] = b;
                    check(name, &seg, &p, None);
                }
            }
        }
        let c = grid(coarse.min(5), pmax);
        for &a in &c {
            for &b in &c {
                for &d in &c {
                    for &e in &c {
                        check(name, &seg, &[a, b, d, e], None);
                    }
                }
            }
        }
    }
}

#[test]
fn converges_over_the_pressure_box_all_features() {
    sweep(Features::ALL, 41, 29);
}

#[test]
fn converges_over_the_pressure_box_every_combination() {
    for c in [false, true] {
        for g in [false, true] {
            for f in [false, true] {
                for i in [false, true] {
                    sweep(Features::combination(c, g, f, i), 7, 4);
                }
            }
        }
    }
    sweep(Features::PREVIOUS, 7, 4);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
    /// Anywhere in the box, on every preset, cold and warm from a neighbour.
    #[test]
    fn converges_anywhere_in_the_box(which in 0usize..5, p in proptest::array::uniform4(0.0f64..=1.0), d in proptest::array::uniform4(-0.1f64..0.1)) {
        let (name, seg) = common::all_presets(Features::ALL).swap_remove(which);
        let pmax = seg.max_pressure();
        let p = p.map(|x| x * pmax);
        let near = core::array::from_fn::<f64, 4, _>(|i| (p[i] + d[i] * pmax).clamp(0.0, pmax));
        let warm = check(name, &seg, &near, None);
        check(name, &seg, &p, None);
        check(name, &seg, &p, warm.as_ref());
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    use softskin_core::mechanics::MechanicsError;
    use softskin_core::InputError;
    let seg = common::ds10();
    let mem = seg.initial_memory();
    let s = EquilibriumSettings::default();
    assert!(matches!(
        solve(&seg, &[0.0; 3], &mem, Start::STRAIGHT, &s),
        Err(MechanicsError::Input(InputError::PressureCount {
            expected: 4,
            got: 3
        }))
    ));
    assert!(matches!(
        solve(&seg, &[0.0, f64::NAN, 0.0, 0.0], &mem, Start::STRAIGHT, &s),
        Err(MechanicsError::Input(InputError::PressureNotFinite {
            index: 1
        }))
    ));
    let bad = softskin_core::State::new(f64::INFINITY, 0.0, 1.0, 0.0);
    assert!(matches!(
        solve(&seg, &[0.0; 4], &mem, Start::at(&bad), &s),
        Err(MechanicsError::Input(InputError::BadState))
    ));
    // pressures beyond the limit are solved but flagged
    let e = solve(
        &seg,
        &[2.0 * seg.max_pressure(), 0.0, 0.0, 0.0],
        &mem,
        Start::STRAIGHT,
        &s,
    )
    .unwrap();
    assert_eq!(e.validity.pressure_out_of_range, 1);
    // a budget too small to converge is reported, not returned as a state
    let tight = EquilibriumSettings {
        max_iterations: 1,
        ..s
    };
    match solve(&seg, &[170e3, 0.0, 0.0, 0.0], &mem, Start::STRAIGHT, &tight) {
        Err(MechanicsError::NotConverged { report, .. }) => {
            assert_eq!(report.iterations, 1);
            assert!(report.residual > 1e-6);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

/// A pressure at which the straight state has actuator 3 pulling 3 mN, a
/// hair above its slack/taut kink (eq. 10): the interface split's
/// first-order step crossed the kink and reported the taut stiffness at a
/// slack length, and the solve failed its line search (found by the
/// property test above).
#[test]
fn converges_where_a_first_step_sits_on_an_actuators_kink() {
    let seg = common::ds10();
    for p3 in [50368.16136930724, 50368.0, 50368.3] {
        let p = [0.0, 0.0, p3, 0.0];
        let e = check("parallel-dragonskin10", &seg, &p, None).expect("converges");
        // and from its own neighbourhood
        check("parallel-dragonskin10", &seg, &p, Some(&e));
    }
}
