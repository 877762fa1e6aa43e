//! The interface split (eqs. 7, 14) against an independent root: bisection
//! to rounding on `h(l_x) = l_k - l_x - T(l_x) / k_int`, with the presets'
//! own tension laws (eq. 10 actuator over the eq. 12 sensor), cold and
//! from a guess. Newton's last step is taken to first order when it is
//! below 1e-8 l_k (`interface::split` from a guess); this checks that it costs
//! nothing beyond rounding.

mod common;

use proptest::prelude::*;
use softskin_core::dual::Dual;
use softskin_core::interface::split;
use softskin_core::real::Real;
use softskin_core::sensor::Sensor;

/// The path law `T = F_a(P, l) + F_s(l)` (N) and its slope (N/m).
fn law(p: f64, memory: f64) -> impl Fn(f64) -> (f64, f64) {
    move |l: f64| {
        let x = Dual::<1>::var(l, 0);
        let t = common::ACT.tension(Dual::cst(p), x) + Sensor::PAPER.tension(x, memory, true);
        (t.value(), t.d[0])
    }
}

/// The root by bisection, 200 halvings (to rounding).
fn bisect(lk: f64, k: f64, t: &impl Fn(f64) -> (f64, f64)) -> f64 {
    let (mut lo, mut hi) = (lk - t(lk).0 / k, lk);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if lk - mid - t(mid).0 / k > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn split_matches_bisection(
        lk in 0.085f64..0.125, p in 0.0f64..172e3, k in 80.0f64..1300.0,
        off in -2e-3f64..2e-3,
    ) {
        let t = law(p, Sensor::PAPER.initial_memory());
        let reference = bisect(lk, k, &t);
        for s in [split(lk, Some(k), &t, None), split(lk, Some(k), &t, Some(reference + off))] {
            prop_assert!(s.converged);
            let l = s.component_length;
            let (t_at, dt_at) = t(l);
            // eq. 10's terms are ~100 N and cancel: the law's rounding is
            // ~1e-14 N, which makes the root itself uncertain by that over
            // (k + T') (the split's own tolerance is 1e-15 l_k on the step)
            let [c0, c1, c2, c3, c4] = common::ACT.coefficients;
            let terms = c0.abs() + (c1 * p).abs() + (c2 * l).abs() + (c3 * p * l).abs() + c4 * l * l;
            let rounding = 8.0 * f64::EPSILON * terms + 1e-14 * t_at;
            prop_assert!(
                (l - reference).abs() <= 2e-15 * lk + rounding / (k + dt_at.max(0.0)),
                "l_x {} vs {}", l, reference
            );
            // the reported tension is the law's at the reported length to
            // the law's rounding (a first-order step costs ~T'' step^2 / 2,
            // ~1e-18 N) ...
            prop_assert!(
                (s.tension - t_at).abs() <= rounding,
                "T {} vs the law's {} (rounding {:e})", s.tension, t_at, rounding
            );
            // ... and the pair satisfies eq. 14 to the split's tolerance on
            // the Newton step, 1e-15 l_k (a residual h is a step h / (1 + T'/k))
            let h = lk - l - s.tension / k;
            prop_assert!(h.abs() <= 1e-15 * lk * (1.0 + dt_at / k), "eq. 14 residual {}", h);
        }
    }
}
