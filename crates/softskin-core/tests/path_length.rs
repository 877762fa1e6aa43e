//! Path lengths by the fixed Gauss-Legendre rule (eq. 13a), over the working
//! range (kappa <= ~20 1/m, twist <= 1.5 rad), against an
//! independent reference: a fine polyline through the deformed path points
//! `r(s) = p(s) + R(s) rho(s)` from the full frame, Richardson-extrapolated.

#![allow(clippy::needless_range_loop)]

mod common;

use nalgebra::Point3;
use proptest::prelude::*;
use softskin_core::frame::centerline;
use softskin_core::resultant::path_lengths;
use softskin_core::{Features, Segment, State};

fn polyline(seg: &Segment, q: &State, k: usize, n: usize) -> f64 {
    let path = seg.path(k).unwrap();
    let l = seg.body().length;
    let point = |s: f64| {
        let (rho, _) = path.offset(s);
        centerline(q, s, l) * Point3::new(rho[0], rho[1], 0.0)
    };
    let mut prev = point(0.0);
    let mut sum = 0.0;
    for i in 1..=n {
        let p = point(l * i as f64 / n as f64);
        sum += (p - prev).norm();
        prev = p;
    }
    sum
}

/// Richardson extrapolation of the polyline (error O(h^2) -> O(h^4)).
fn reference(seg: &Segment, q: &State, k: usize) -> f64 {
    let a = polyline(seg, q, k, 2000);
    let b = polyline(seg, q, k, 4000);
    (4.0 * b - a) / 3.0
}

fn check(seg: &Segment, q: &State) {
    let (l, _) = path_lengths(seg, &q.to_array());
    for k in 0..seg.n_paths() {
        let r = reference(seg, q, k);
        let rel = (l[k] - r).abs() / r;
        assert!(
            rel < 1e-9,
            "path {k} at {q:?}: {} vs {r} (rel {rel:e})",
            l[k]
        );
    }
}

#[test]
fn undeformed_lengths_are_exact() {
    for (_, seg) in common::all_presets(Features::ALL) {
        let (l, _) = path_lengths(&seg, &State::STRAIGHT.to_array());
        for k in 0..4 {
            let exact = seg.path(k).unwrap().rest_length(seg.body().length);
            assert!((l[k] - exact).abs() < 1e-15, "{} vs {exact}", l[k]);
        }
    }
}

#[test]
fn bent_lengths_match_the_arc_formula() {
    // a parallel path at radius r on the bending plane's inner side: lambda l (1 - kappa r)
    let seg = common::ds10();
    let q = State::new(8.0, 0.0, 0.97, 0.0);
    let (l, _) = path_lengths(&seg, &q.to_array());
    let exact = 0.97 * 0.1 * (1.0 - 8.0 * 0.015);
    assert!((l[0] - exact).abs() < 1e-14);
    let outer = 0.97 * 0.1 * (1.0 + 8.0 * 0.015);
    assert!((l[2] - outer).abs() < 1e-14);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn gauss_legendre_matches_fine_polyline(
        kx in -15.0f64..15.0, ky in -15.0f64..15.0,
        lambda in 0.85f64..1.05, alpha in -1.5f64..1.5, twisting in proptest::bool::ANY,
    ) {
        let seg = if twisting { common::twisting(216e3, [1800.0; 4], Features::ALL) } else { common::ds10() };
        check(&seg, &State::new(kx, ky, lambda, alpha));
    }
}

#[test]
fn straight_and_nearly_straight() {
    let seg = common::twisting(216e3, [1800.0; 4], Features::ALL);
    for q in [
        State::new(0.0, 0.0, 1.0, 0.4),
        State::new(1e-12, -1e-12, 0.98, -0.2),
        State::new(1e-6, 0.0, 1.0, 0.0),
    ] {
        check(&seg, &q);
    }
}
