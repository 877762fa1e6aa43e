//! The exact Jacobians (dual numbers through the path integrals, chain rule
//! through the interface splits) against central differences, over many
//! random states, including the straight state `kappa = 0`.

#![allow(clippy::needless_range_loop)]

mod common;

use proptest::prelude::*;
use softskin_core::resultant::{evaluate, path_lengths};
use softskin_core::{Features, Segment, State};

fn fd_check(seg: &Segment, q: State, p: [f64; 4]) {
    let mem = seg.initial_memory();
    let ev = evaluate(seg, &q, &p, &mem, true, None);
    let base = q.to_array();
    let steps = [1e-6, 1e-6, 1e-7, 1e-7];
    for j in 0..4 {
        let h = steps[j];
        let mut a = base;
        let mut b = base;
        a[j] += h;
        b[j] -= h;
        let ga = evaluate(seg, &State::from_array(a), &p, &mem, false, None);
        let gb = evaluate(seg, &State::from_array(b), &p, &mem, false, None);
        // path lengths are smooth everywhere
        let (la, _) = path_lengths(seg, &a);
        let (lb, _) = path_lengths(seg, &b);
        for k in 0..seg.n_paths() {
            let fd = (la[k] - lb[k]) / (2.0 * h);
            let ad = ev.jacobian.unwrap().dl_dq[k][j];
            assert!(
                (fd - ad).abs() <= 1e-7 * (1.0 + ad.abs()),
                "dl{k}/dq{j} at {q:?}: {fd} vs {ad}"
            );
        }
        // g has kinks where an actuator goes slack: skip columns that cross one
        let kink = (0..seg.n_paths()).any(|k| {
            (ga.paths[k].tension == 0.0) != (gb.paths[k].tension == 0.0)
                || (ga.paths[k].tension == 0.0) != (ev.paths[k].tension == 0.0)
        });
        if kink {
            continue;
        }
        for i in 0..4 {
            let fd = (ga.g[i] - gb.g[i]) / (2.0 * h);
            let ad = ev.jacobian.unwrap().dg_dq[(i, j)];
            assert!(
                (fd - ad).abs() <= 1e-5 * (1.0 + ad.abs()),
                "dg{i}/dq{j} at {q:?} P {p:?}: {fd} vs {ad}"
            );
        }
    }
}

fn segment(i: usize) -> Segment {
    let mut v = common::all_presets(Features::ALL);
    v.swap_remove(i % 5).1
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn jacobian_matches_central_differences(
        which in 0usize..5,
        kx in -25.0f64..25.0, ky in -25.0f64..25.0, lambda in 0.85f64..1.05, alpha in -1.2f64..1.2,
        p0 in 0.0f64..172e3, p1 in 0.0f64..172e3, straight in proptest::bool::ANY,
    ) {
        let seg = segment(which);
        let q = if straight { State::new(0.0, 0.0, lambda, alpha) } else { State::new(kx, ky, lambda, alpha) };
        fd_check(&seg, q, [p0, p1, 0.0, 0.0]);
    }

    #[test]
    fn jacobian_of_every_feature_combination(
        which in 0usize..5, bits in 0u8..16,
        kx in -20.0f64..20.0, ky in -20.0f64..20.0, lambda in 0.9f64..1.0, alpha in -1.0f64..1.0,
        p0 in 0.0f64..172e3,
    ) {
        let f = Features::combination(bits & 1 != 0, bits & 2 != 0, bits & 4 != 0, bits & 8 != 0);
        let seg = segment(which).with_features(f);
        fd_check(&seg, State::new(kx, ky, lambda, alpha), [p0, 0.0, p0 / 2.0, 0.0]);
    }
}

#[test]
fn jacobian_is_continuous_across_straight() {
    let seg = common::twisting(216e3, [1800.0; 4], Features::ALL);
    let mem = seg.initial_memory();
    let p = [120e3, 0.0, 0.0, 0.0];
    let at = |kx: f64| evaluate(&seg, &State::new(kx, -kx, 0.97, 0.1), &p, &mem, true, None);
    let (a, b, c) = (at(-1e-9), at(0.0), at(1e-9));
    assert!((a.jacobian.unwrap().dg_dq - b.jacobian.unwrap().dg_dq).amax() < 1e-6);
    assert!((c.jacobian.unwrap().dg_dq - b.jacobian.unwrap().dg_dq).amax() < 1e-6);
    for k in 0..4 {
        for j in 0..4 {
            assert!(
                (a.jacobian.unwrap().dl_dq[k][j] - c.jacobian.unwrap().dl_dq[k][j]).abs() < 1e-9
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// The estimator's sensor rows: `d l_x / dq = (dl_x/dl_k) (dl_k/dq)`
    /// through the interface split, against central differences of the
    /// component lengths (away from an actuator's slack/taut kink).
    #[test]
    fn component_length_jacobian(
        which in 0usize..5,
        kx in -15.0f64..15.0, ky in -15.0f64..15.0, lambda in 0.9f64..1.02, alpha in -1.0f64..1.0,
        p0 in 0.0f64..172e3, p2 in 0.0f64..172e3, straight in proptest::bool::ANY,
    ) {
        let seg = segment(which);
        let mem = seg.initial_memory();
        let q = if straight { State::new(0.0, 0.0, lambda, alpha) } else { State::new(kx, ky, lambda, alpha) };
        let p = [p0, 0.0, p2, 0.0];
        let ev = evaluate(&seg, &q, &p, &mem, true, None);
        for j in 0..4 {
            let h = if j < 2 { 1e-6 } else { 1e-7 };
            let (mut a, mut b) = (q.to_array(), q.to_array());
            a[j] += h;
            b[j] -= h;
            let ea = evaluate(&seg, &State::from_array(a), &p, &mem, false, None);
            let eb = evaluate(&seg, &State::from_array(b), &p, &mem, false, None);
            for k in 0..seg.n_paths() {
                let kink = (ea.paths[k].actuator_tension > 0.0) != (eb.paths[k].actuator_tension > 0.0);
                if kink {
                    continue;
                }
                let fd = (ea.paths[k].component_length - eb.paths[k].component_length) / (2.0 * h);
                let ad = ev.paths[k].dlx_dlk * ev.jacobian.unwrap().dl_dq[k][j];
                prop_assert!((fd - ad).abs() <= 1e-6 * (1.0 + ad.abs()), "path {} dq{}: {} vs {}", k, j, fd, ad);
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// The specialised path-length gradient equals the `Dual<4>` one to
    /// rounding, on both skins, over the working range and through straight.
    #[test]
    fn path_length_gradient_matches_dual4(
        kx in -20.0f64..20.0, ky in -20.0f64..20.0, lambda in 0.8f64..1.1,
        alpha in -1.5f64..1.5, twisting in proptest::bool::ANY, straight in proptest::bool::ANY,
    ) {
        use softskin_core::dual::Dual;
        use softskin_core::resultant::path_lengths_with_gradient;
        let seg = if twisting {
            common::twisting(216e3, [1800.0; 4], Features::ALL)
        } else {
            common::ds10()
        };
        let q = if straight { [0.0, 0.0, lambda, alpha] } else { [kx, ky, lambda, alpha] };
        let (l, g, m, dm) = path_lengths_with_gradient(&seg, &q);
        let (ld, md) = path_lengths(&seg, &Dual::<4>::vars(q));
        for k in 0..seg.n_paths() {
            proptest::prop_assert!((l[k] - ld[k].v).abs() <= 1e-15 * ld[k].v.abs().max(1.0));
            for j in 0..4 {
                let scale = ld[k].d.iter().fold(1e-3f64, |a, b| a.max(b.abs()));
                proptest::prop_assert!(
                    (g[k][j] - ld[k].d[j]).abs() <= 1e-12 * scale,
                    "path {} d{}: {} vs {}", k, j, g[k][j], ld[k].d[j]
                );
            }
        }
        for i in 0..3 {
            proptest::prop_assert_eq!(m[i], md[i].v);
            proptest::prop_assert_eq!(dm[i], md[i].d);
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
    /// Session 9 (issue 18): the struct-of-arrays path-length gradient
    /// (product rule written out over the nodes) equals the `Dual<4>` one
    /// to 1e-12 of the gradient's scale and the lengths to 1e-15, on every
    /// preset, over and beyond the working range, through straight and on
    /// the series branch of the Rodrigues coefficients (nearly straight);
    /// and `evaluate` carries exactly that gradient.
    #[test]
    fn path_length_gradient_matches_dual4_on_every_preset(
        which in 0usize..5,
        kx in -30.0f64..30.0, ky in -30.0f64..30.0, lambda in 0.8f64..1.1,
        alpha in -1.5f64..1.5, shape in 0u8..3,
    ) {
        use softskin_core::dual::Dual;
        use softskin_core::resultant::path_lengths_with_gradient;
        let seg = segment(which);
        // 0: bent; 1: straight; 2: nearly straight (th^2 < 1e-2 at every node)
        let q = match shape {
            0 => [kx, ky, lambda, alpha],
            1 => [0.0, 0.0, lambda, alpha],
            _ => [kx / 100.0, ky / 100.0, lambda, alpha],
        };
        let (l, g, _, _) = path_lengths_with_gradient(&seg, &q);
        let (ld, _) = path_lengths(&seg, &Dual::<4>::vars(q));
        let mem = seg.initial_memory();
        let ev = evaluate(&seg, &State::from_array(q), &[50e3, 0.0, 80e3, 0.0], &mem, true, None);
        for k in 0..seg.n_paths() {
            proptest::prop_assert!(
                (l[k] - ld[k].v).abs() <= 1e-15 * ld[k].v.abs().max(1.0),
                "path {} length: {} vs {}", k, l[k], ld[k].v
            );
            let scale = ld[k].d.iter().fold(1e-3f64, |a, b| a.max(b.abs()));
            for j in 0..4 {
                proptest::prop_assert!(
                    (g[k][j] - ld[k].d[j]).abs() <= 1e-12 * scale,
                    "path {} d{}: {} vs {}", k, j, g[k][j], ld[k].d[j]
                );
                proptest::prop_assert_eq!(ev.jacobian.unwrap().dl_dq[k][j], g[k][j]);
            }
        }
    }
}
