//! The four physics checks of spec section 5, on every preset where they
//! apply, and the direction in which each feature moves the state.

#![allow(clippy::needless_range_loop)]

mod common;

use softskin_core::kinematics::{top_cap_pose, top_point};
use softskin_core::mechanics::{solve, Equilibrium, EquilibriumSettings, Start};
use softskin_core::resultant::path_lengths;
use softskin_core::{Features, Segment, State};
use std::f64::consts::PI;

fn eq(seg: &Segment, p: &[f64]) -> Equilibrium {
    let mem = seg.initial_memory();
    solve(
        seg,
        p,
        &mem,
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    )
    .expect("converges")
}

fn single(k: usize, p: f64) -> [f64; 4] {
    let mut v = [0.0; 4];
    v[k] = p;
    v
}

/// The same segment with one interface stiffness on every path (symmetric).
fn symmetric(seg: Segment, k_int: f64) -> Segment {
    let mut s = seg;
    for k in 0..seg.n_paths() {
        let mut p = *seg.path(k).unwrap();
        p.interface_stiffness = Some(k_int);
        s = s.with_path(k, p).unwrap();
    }
    s
}

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

#[test]
fn check1_one_actuator_bends_toward_its_azimuth_and_compresses() {
    for (name, seg) in common::all_presets(Features::ALL) {
        if name.starts_with("twisting") {
            continue;
        }
        let rest = eq(&seg, &[0.0; 4]);
        let sym = symmetric(seg, 800.0);
        for k in 0..4 {
            let psi = seg.path(k).unwrap().beta1;
            let pmax = seg.max_pressure();
            let e = eq(&seg, &single(k, pmax));
            assert!(e.state.curvature() > 0.5, "{name} actuator {k} bends");
            // the presets' per-actuator interface constants break the symmetry slightly
            assert!(
                angle_diff(e.state.bending_angle(), psi) < 0.02,
                "{name} {k}: phi {}",
                e.state.bending_angle()
            );
            assert!(
                e.state.lambda < 1.0 && e.state.lambda < rest.state.lambda,
                "{name} {k} compresses"
            );
            // with a symmetric skin, phi = psi to rounding
            let es = eq(&sym, &single(k, pmax));
            assert!(
                angle_diff(es.state.bending_angle(), psi) < 1e-9,
                "{name} {k} sym"
            );
            // and the top cap moves toward psi
            let c = top_cap_pose(&sym, &es.state).translation.vector;
            assert!(angle_diff(c.y.atan2(c.x), psi) < 1e-9);
        }
    }
}

#[test]
fn check2_gravity_compresses_and_sags_a_bent_segment_further() {
    for (name, seg) in common::all_presets(Features::ALL) {
        let no_g = seg.with_features(Features {
            gravity: false,
            ..Features::ALL
        });
        let a = eq(&seg, &[0.0; 4]);
        let b = eq(&no_g, &[0.0; 4]);
        assert!(
            a.state.lambda < b.state.lambda,
            "{name}: gravity compresses"
        );
        let p = single(0, 140e3);
        let a = eq(&seg, &p);
        let b = eq(&no_g, &p);
        assert!(
            a.state.curvature() > b.state.curvature(),
            "{name}: gravity sags further"
        );
        // in the same direction (on a twisting skin the twist turns the
        // midpoint, and with it the weight's moment, out of the bending plane)
        if name.starts_with("parallel") {
            let d = angle_diff(a.state.bending_angle(), b.state.bending_angle());
            assert!(d < 0.01, "{name}: direction moved by {d}");
        }
    }
}

#[test]
fn check3_right_handed_helix_unwinds_and_shortens() {
    for (name, seg) in common::all_presets(Features::ALL) {
        if !name.starts_with("twisting") {
            continue;
        }
        for k in 0..4 {
            let path = *seg.path(k).unwrap();
            let rest = eq(&seg, &[0.0; 4]);
            let e = eq(&seg, &single(k, seg.max_pressure()));
            let sign = path.beta0.signum();
            assert!(
                sign * e.state.alpha_max < -0.05,
                "{name} {k}: alpha {}",
                e.state.alpha_max
            );
            assert!(e.paths[k].path_length < rest.paths[k].path_length);
            assert!(e.paths[k].path_length < path.rest_length(seg.body().length));
        }
    }
}

#[test]
fn check4_symmetric_inputs_give_symmetric_states() {
    for (name, seg) in common::all_presets(Features::ALL) {
        let sym = symmetric(seg, 1000.0);
        for &p in &[0.0, 60e3, 120e3, seg.max_pressure()] {
            let e = eq(&sym, &[p; 4]);
            assert!(
                e.state.curvature() < 1e-9,
                "{name} {p}: kappa {}",
                e.state.curvature()
            );
            assert!(
                e.state.alpha_max.abs() < 1e-9,
                "{name} {p}: alpha {}",
                e.state.alpha_max
            );
            assert!(e.state.lambda < 1.0);
            let t = e.paths[0].tension;
            for k in 1..4 {
                assert!((e.paths[k].tension - t).abs() < 1e-9 * (1.0 + t));
            }
        }
    }
}

#[test]
fn compressibility_shortens() {
    let on = common::ds10();
    let off = on.with_features(Features {
        compressibility: false,
        ..Features::ALL
    });
    for p in [0.0, 100e3, 172e3] {
        let a = eq(&on, &single(1, p));
        let b = eq(&off, &single(1, p));
        assert_eq!(b.state.lambda, 1.0);
        assert!(a.state.lambda < 1.0);
        let (la, _) = path_lengths(&on, &a.state.to_array());
        let (lb, _) = path_lengths(&off, &b.state.to_array());
        assert!(la[3] < lb[3], "the opposite path is shorter too");
    }
}

#[test]
fn interface_reduces_bending() {
    let on = common::ds10();
    let off = on.with_features(Features {
        interface: false,
        ..Features::ALL
    });
    for k in 0..4 {
        let a = eq(&on, &single(k, 150e3));
        let b = eq(&off, &single(k, 150e3));
        assert!(a.state.curvature() < b.state.curvature());
        // the spring takes up length: component shorter than path
        assert!(a.paths[k].component_length < a.paths[k].path_length);
        assert_eq!(b.paths[k].component_length, b.paths[k].path_length);
    }
}

#[test]
fn sensor_forces_resist_bending() {
    let on = common::ds10();
    let off = on.with_features(Features {
        sensor_forces: false,
        sensor_plasticity: false,
        ..Features::ALL
    });
    for k in 0..4 {
        let a = eq(&on, &single(k, 150e3));
        let b = eq(&off, &single(k, 150e3));
        assert!(a.state.curvature() < b.state.curvature());
        assert!(b.paths[(k + 2) % 4].sensor_tension == 0.0);
        assert!(a.paths[(k + 2) % 4].sensor_tension > 0.0);
    }
}

#[test]
fn previous_model_is_a_configuration() {
    let prev = common::ds10().with_features(Features::PREVIOUS);
    let e = eq(&prev, &single(0, 150e3));
    assert_eq!(e.state.lambda, 1.0);
    assert_eq!(e.state.alpha_max, 0.0);
    assert!(e.state.kx > 0.0);
    // no interface, no sensor force: component = path, tension = actuator
    assert_eq!(e.paths[0].component_length, e.paths[0].path_length);
    assert_eq!(e.paths[0].tension, e.paths[0].actuator_tension);
    // the paper: the previous model overshoots the deformation of the new one
    let full = eq(&common::ds10(), &single(0, 150e3));
    assert!(e.state.curvature() > full.state.curvature());
}

#[test]
fn top_point_of_straight_segment() {
    let seg = common::ds10();
    let p = top_point(&seg, &State::STRAIGHT, [0.015, 0.0]);
    assert!((p.x - 0.015).abs() < 1e-15 && p.y.abs() < 1e-15);
    assert!((p.z - (0.043 + 0.1 + 0.043)).abs() < 1e-15);
}

/// The equilibrium's sensitivity agrees with the implicit-function-theorem
/// one evaluated at the equilibrium itself, and its first-order prediction
/// of a nearby equilibrium is off by about the square of the change.
#[test]
fn extrapolation_is_first_order_in_the_pressure_change() {
    use softskin_core::mechanics::{sensitivity, solve, EquilibriumSettings};
    let (mut plain_evals, mut pred_evals, mut smooth) = (0, 0, 0);
    for (name, seg) in common::all_presets(Features::ALL) {
        let pm = seg.max_pressure();
        let p0 = [0.5 * pm, 0.3 * pm, 0.4 * pm, 0.35 * pm];
        let mem = seg.initial_memory();
        let e0 = solve(
            &seg,
            &p0,
            &mem,
            Start::STRAIGHT,
            &EquilibriumSettings::default(),
        )
        .unwrap();
        let exact = sensitivity(&seg, &e0.state, &p0, &mem).unwrap();
        let d = e0.sensitivity.unwrap();
        assert!(
            (d - exact).amax() <= 1e-6 * exact.amax(),
            "{name}: {d} vs {exact}"
        );
        assert_eq!(&e0.pressures[..4], &p0);
        let mut errors = Vec::new();
        for h in [0.02, 0.01, 0.005] {
            let p1 = [p0[0] + h * pm, p0[1] - h * pm, p0[2] + h * pm, p0[3]];
            let e1 = solve(
                &seg,
                &p1,
                &mem,
                Start::STRAIGHT,
                &EquilibriumSettings::default(),
            )
            .unwrap();
            let q = e0.extrapolate(&p1).unwrap();
            let miss = (q.to_vector() - e1.state.to_vector()).amax();
            // (across an actuator's slack/taut kink the sensitivity jumps:
            // the prediction is first order only on one side of it)
            let pulling = |e: &Equilibrium| e.paths.map(|p| p.actuator_tension > 0.0);
            if pulling(&e0) != pulling(&e1) {
                continue;
            }
            smooth += 1;
            let plain = (e0.state.to_vector() - e1.state.to_vector()).amax();
            assert!(miss < 0.05 * plain, "{name} h {h}: {miss} vs {plain}");
            errors.push(miss);
        }
        // halving the change quarters the miss (within a margin)
        assert!(errors.len() != 1, "{name}");
        // (a quarter asymptotically; the softest host is not there yet at 2 %)
        for w in errors.windows(2) {
            assert!(w[1] < 0.45 * w[0], "{name}: {errors:?}");
        }
        if let [.., a, b] = errors[..] {
            assert!(b < 0.3 * a, "{name}: {errors:?}");
        }
        // a warm solve from the prediction needs fewer evaluations
        let p1 = [p0[0] + 0.01 * pm, p0[1], p0[2], p0[3]];
        let from_last = solve(
            &seg,
            &p1,
            &mem,
            Start::at(&e0.state),
            &EquilibriumSettings::default(),
        )
        .unwrap();
        let q = e0.extrapolate(&p1).unwrap();
        let from_pred = solve(
            &seg,
            &p1,
            &mem,
            Start::at(&q),
            &EquilibriumSettings::default(),
        )
        .unwrap();
        assert!(
            from_pred.report.evaluations <= from_last.report.evaluations,
            "{name}: {} vs {}",
            from_pred.report.evaluations,
            from_last.report.evaluations
        );
        pred_evals += from_pred.report.evaluations;
        plain_evals += from_last.report.evaluations;
        assert!(e0.extrapolate(&[0.0; 3]).is_none(), "wrong count");
    }
    assert!(pred_evals < plain_evals, "{pred_evals} vs {plain_evals}");
    assert!(smooth >= 9, "{smooth} smooth cases");
}
