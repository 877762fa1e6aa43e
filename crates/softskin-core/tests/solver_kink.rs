//! A minimum on a kink of a piecewise-smooth problem (the estimator's case:
//! an actuator at its slack/taut transition, eq. 10's clamp): with the
//! problem's kink hook (`LeastSquaresProblem::kink`) the solver stops on
//! the kink in a few steps; without it, it creeps there by ever smaller
//! one-sided steps.

use nalgebra::{SMatrix, SVector, Vector2};
use softskin_core::solver::{LeastSquaresProblem, LevenbergMarquardt, Settings};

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

    fn kink(
        &mut self,
        x: &SVector<f64, 2>,
        candidate: &SVector<f64, 2>,
    ) -> Option<(f64, SVector<f64, 2>)> {
        let crosses = (x[1] > 0.0) != (candidate[1] > 0.0)
            || x[1].abs() <= 1e-3 * (candidate[1] - x[1]).abs();
        (self.hook && crosses).then(|| (x[1], Vector2::new(0.0, 1.0)))
    }
}

fn settings() -> Settings {
    Settings {
        eager_jacobian: true,
        min_predicted_decrease: 1e-12,
        ..Settings::default()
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
        fn kink(
            &mut self,
            _x: &SVector<f64, 2>,
            _c: &SVector<f64, 2>,
        ) -> Option<(f64, SVector<f64, 2>)> {
            panic!("no step is rejected on a linear problem")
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
