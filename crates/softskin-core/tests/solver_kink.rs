//! A minimum on a kink of a piecewise-smooth problem (the estimator's case:
//! an actuator at its slack/taut transition, eq. 10's clamp): with the
//! problem's kink hook (`LeastSquaresProblem::kink`) the solver stops on
//! the kink in a few steps; without it, it creeps there by ever smaller
//! one-sided steps.

use nalgebra::{SMatrix, SVector, Vector2};
use softskin_core::solver::{Kinks, LeastSquaresProblem, LevenbergMarquardt, SolverSettings};

/// `r = (x0 - 1, s(x1) + 2, x1 - 1)` with `s = 2 x1` for `x1 > 0`, `0.1 x1`
/// below: the cost's slope in `x1` is +6 right of 0 and -1.6 left of it, so
/// the minimum is `(1, 0)`, on the kink, with cost 2.5.
struct Kinked {
    hook: bool,
}

impl LeastSquaresProblem<2, 3> for Kinked {
    fn evaluate(
        &mut self,
        x: &SVector<f64, 2>,
        r: &mut SVector<f64, 3>,
        j: Option<&mut SMatrix<f64, 3, 2>>,
    ) -> bool {
        let slope = if x[1] > 0.0 { 2.0 } else { 0.1 };
        r[0] = x[0] - 1.0;
        r[1] = slope * x[1] + 2.0;
        r[2] = x[1] - 1.0;
        if let Some(j) = j {
            j.fill(0.0);
            j[(0, 0)] = 1.0;
            j[(1, 1)] = slope;
            j[(2, 1)] = 1.0;
        }
        true
    }

    fn kinks(&mut self, x: &SVector<f64, 2>, candidate: &SVector<f64, 2>) -> Kinks<2> {
        let mut k = Kinks::NONE;
        if self.hook && crosses(x[1], candidate[1]) {
            k.push(x[1], Vector2::new(0.0, 1.0));
        }
        k
    }
}

/// A step from `a` to `b` (a coordinate whose kink is at 0) crosses the
/// kink, or starts on it compared with how far it moves.
fn crosses(a: f64, b: f64) -> bool {
    (a > 0.0) != (b > 0.0) || a.abs() <= 1e-3 * (b - a).abs()
}

fn settings() -> SolverSettings {
    SolverSettings {
        eager_jacobian: true,
        min_predicted_decrease: 1e-12,
        ..SolverSettings::default()
    }
}

#[test]
fn a_minimum_on_a_kink_is_reached_in_a_few_steps() {
    for start in [
        Vector2::new(0.0, 0.7),
        Vector2::new(3.0, -2.0),
        Vector2::new(-1.0, 1e-9),
    ] {
        let mut with = LevenbergMarquardt::<2, 3>::new(settings());
        let mut x = start;
        let r = with.solve(&mut Kinked { hook: true }, &mut x);
        assert!(r.converged(), "{r:?}");
        assert!(
            (x - Vector2::new(1.0, 0.0)).amax() < 1e-9,
            "{x} from {start}"
        );
        assert!((r.final_cost - 2.5).abs() < 1e-9, "{r:?}");
        assert!(r.evaluations <= 8, "{r:?}");

        let mut without = LevenbergMarquardt::<2, 3>::new(settings());
        let mut y = start;
        let s = without.solve(&mut Kinked { hook: false }, &mut y);
        // without the hook: many more evaluations, ending (on the step
        // test) at a point no better, often worse (x0 off by ~4e-5)
        assert!(s.evaluations > 2 * r.evaluations, "{s:?} vs {r:?}");
        assert!(r.final_cost <= s.final_cost + 1e-12, "{r:?} vs {s:?}");
    }
}

#[test]
fn a_smooth_minimum_never_calls_for_a_kink_step() {
    // the same problem with its minimum off the kink (x1 = 0.5 on the
    // smooth side of a kink at x1 = -1): the hook is never taken
    struct Smooth;
    impl LeastSquaresProblem<2, 2> for Smooth {
        fn evaluate(
            &mut self,
            x: &SVector<f64, 2>,
            r: &mut SVector<f64, 2>,
            j: Option<&mut SMatrix<f64, 2, 2>>,
        ) -> bool {
            r[0] = x[0] - 1.0;
            r[1] = x[1] - 0.5;
            if let Some(j) = j {
                *j = SMatrix::identity();
            }
            true
        }
        fn kinks(&mut self, _x: &SVector<f64, 2>, _c: &SVector<f64, 2>) -> Kinks<2> {
            panic!("no step does poorly on a linear problem")
        }
    }
    let mut lm = LevenbergMarquardt::<2, 2>::new(settings());
    let mut x = Vector2::new(4.0, -3.0);
    let r = lm.solve(&mut Smooth, &mut x);
    assert!(
        r.converged() && (x - Vector2::new(1.0, 0.5)).amax() < 1e-7,
        "{r:?}"
    );
}

/// `r = (s(x0) + 2, x0 - 1, s(x1) + 2, x1 - 1, x0 - x1)`, each `s` the
/// kinked slope of [`Kinked`] in its own coordinate: the minimum is the
/// origin, where the two kinks meet (the estimator's case of two actuators
/// at their thresholds at once). A step that stops on one kink leaves the
/// other crossed; the solver stops on both.
struct TwoKinks {
    hook: bool,
}

impl LeastSquaresProblem<2, 5> for TwoKinks {
    fn evaluate(
        &mut self,
        x: &SVector<f64, 2>,
        r: &mut SVector<f64, 5>,
        j: Option<&mut SMatrix<f64, 5, 2>>,
    ) -> bool {
        let slope = |v: f64| if v > 0.0 { 2.0 } else { 0.1 };
        let (s0, s1) = (slope(x[0]), slope(x[1]));
        r[0] = s0 * x[0] + 2.0;
        r[1] = x[0] - 1.0;
        r[2] = s1 * x[1] + 2.0;
        r[3] = x[1] - 1.0;
        r[4] = x[0] - x[1];
        if let Some(j) = j {
            j.fill(0.0);
            j[(0, 0)] = s0;
            j[(1, 0)] = 1.0;
            j[(2, 1)] = s1;
            j[(3, 1)] = 1.0;
            j[(4, 0)] = 1.0;
            j[(4, 1)] = -1.0;
        }
        true
    }

    fn kinks(&mut self, x: &SVector<f64, 2>, candidate: &SVector<f64, 2>) -> Kinks<2> {
        let mut k = Kinks::NONE;
        for i in 0..2 {
            if self.hook && crosses(x[i], candidate[i]) {
                let mut g = Vector2::zeros();
                g[i] = 1.0;
                k.push(x[i], g);
            }
        }
        k
    }
}

#[test]
fn a_minimum_where_two_kinks_meet_is_reached_in_a_few_steps() {
    for start in [
        Vector2::new(0.7, -0.4),
        Vector2::new(-2.0, 3.0),
        Vector2::new(1e-9, 0.5),
        Vector2::new(0.3, 0.3),
    ] {
        let mut lm = LevenbergMarquardt::<2, 5>::new(settings());
        let mut x = start;
        let r = lm.solve(&mut TwoKinks { hook: true }, &mut x);
        assert!(r.converged(), "{r:?} from {start}");
        assert!(x.amax() < 1e-9, "{x} from {start}");
        assert!((r.final_cost - 5.0).abs() < 1e-9, "{r:?}");
        assert!(r.evaluations <= 12, "{r:?} from {start}");
    }
}
