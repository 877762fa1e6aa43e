//! Robust losses: fits with gross outliers.

use nalgebra::{SMatrix, SVector, Vector2};
use softskin_core::solver::{
    Bounds, LeastSquaresProblem, LevenbergMarquardt, Loss, Method, SolverSettings,
};

const M: usize = 20;
const OUTLIERS: [(usize, f64); 3] = [(3, 25.0), (11, -30.0), (17, 40.0)];

fn is_outlier(i: usize) -> bool {
    OUTLIERS.iter().any(|&(k, _)| k == i)
}

/// `y = a + b t` at `t = 0, 0.5, ..., 9.5`, exact data `a = 1`, `b = 2`
/// except for three gross outliers.
struct Line {
    y: [f64; M],
}

impl Line {
    fn new() -> Self {
        let mut y = [0.0; M];
        for (i, v) in y.iter_mut().enumerate() {
            *v = 1.0 + 2.0 * (0.5 * i as f64);
        }
        for (k, d) in OUTLIERS {
            y[k] += d;
        }
        Self { y }
    }
}

impl LeastSquaresProblem<2, M> for Line {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut SVector<f64, M>,
        mut j: Option<&mut SMatrix<f64, M, 2>>,
    ) -> bool {
        for (i, y) in self.y.iter().enumerate() {
            let t = 0.5 * i as f64;
            r[i] = x[0] + x[1] * t - y;
            if let Some(j) = j.as_deref_mut() {
                j[(i, 0)] = 1.0;
                j[(i, 1)] = t;
            }
        }
        true
    }
}

fn fit(loss: Loss, method: Method, start: Vector2<f64>) -> (Vector2<f64>, SVector<f64, M>) {
    let settings = SolverSettings {
        loss,
        method,
        ..SolverSettings::default()
    };
    let mut solver = LevenbergMarquardt::<2, M>::new(settings);
    let mut x = start;
    let report = solver.solve(&mut Line::new(), &mut x);
    println!("{loss:?} {method:?}: {x} {report:?}");
    assert!(report.converged(), "{loss:?}: {report:?}");
    // The report's costs are robust costs.
    let mut r = SVector::<f64, M>::zeros();
    Line::new().evaluate(&x, &mut r, None);
    assert!((report.final_cost - loss.cost(&r)).abs() <= 1e-12 * (1.0 + report.final_cost));
    let w = *solver.weights().unwrap();
    (x, w)
}

#[test]
fn plain_least_squares_is_pulled_off() {
    let (x, w) = fit(Loss::Trivial, Method::LevenbergMarquardt, Vector2::zeros());
    assert!((x - Vector2::new(1.0, 2.0)).amax() > 0.2, "{x}");
    assert!(w.iter().all(|&w| w == 1.0));
}

#[test]
fn huber_recovers_the_line() {
    // With exact inliers the outliers still pull with force a each: the
    // shift is of order a * 3 / 17.
    let a = 0.01;
    for method in [Method::LevenbergMarquardt, Method::GaussNewton] {
        let (x, w) = fit(Loss::Huber(a), method, Vector2::zeros());
        assert!((x - Vector2::new(1.0, 2.0)).amax() < 5e-3, "{x}");
        for (i, &wi) in w.iter().enumerate() {
            if is_outlier(i) {
                assert!(wi < 1e-3, "outlier {i}: weight {wi}");
            } else {
                assert!(wi > 0.5, "inlier {i}: weight {wi}");
            }
        }
    }
}

#[test]
fn cauchy_recovers_the_line() {
    // Influence c^2 / r of each outlier: tiny.
    for start in [Vector2::zeros(), Vector2::new(5.0, 1.0)] {
        let (x, w) = fit(Loss::Cauchy(0.1), Method::LevenbergMarquardt, start);
        assert!((x - Vector2::new(1.0, 2.0)).amax() < 1e-4, "{x}");
        for (i, &wi) in w.iter().enumerate() {
            if is_outlier(i) {
                assert!(wi < 1e-4, "outlier {i}: weight {wi}");
            } else {
                assert!(wi > 0.999, "inlier {i}: weight {wi}");
            }
        }
    }
}

/// `y = a exp(-b t)` (a decay), with outliers, fitted with `b` bounded and
/// the Jacobian by the crate's dual numbers.
struct Decay {
    y: [f64; M],
}

impl LeastSquaresProblem<2, M> for Decay {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut SVector<f64, M>,
        mut j: Option<&mut SMatrix<f64, M, 2>>,
    ) -> bool {
        use softskin_core::dual::Dual;
        use softskin_core::real::Real;
        let [a, b] = Dual::<2>::vars([x[0], x[1]]);
        for (i, y) in self.y.iter().enumerate() {
            let u = b * (-0.25 * i as f64);
            let e = u.chain(u.v.exp(), u.v.exp());
            let ri = a * e - *y;
            r[i] = ri.v;
            if let Some(j) = j.as_deref_mut() {
                j[(i, 0)] = ri.d[0];
                j[(i, 1)] = ri.d[1];
            }
        }
        true
    }
}

#[test]
fn decay_with_outliers_and_bounds() {
    let mut y = [0.0; M];
    for (i, v) in y.iter_mut().enumerate() {
        *v = 3.0 * (-0.7 * 0.25 * i as f64).exp();
    }
    y[2] += 4.0;
    y[9] -= 2.5;
    y[15] += 6.0;
    let bounds = Bounds::new(Vector2::new(0.0, 0.0), Vector2::new(10.0, 5.0)).unwrap();
    let settings = SolverSettings::with_loss(Loss::Cauchy(0.05));
    let mut solver = LevenbergMarquardt::<2, M>::with_bounds(settings, bounds);
    let mut x = Vector2::new(1.0, 0.1);
    let report = solver.solve(&mut Decay { y }, &mut x);
    println!("{x} {report:?}");
    assert!(report.converged(), "{report:?}");
    assert!((x - Vector2::new(3.0, 0.7)).amax() < 5e-4, "{x}");
    let w = solver.weights().unwrap();
    for i in [2, 9, 15] {
        assert!(w[i] < 1e-3);
    }
    // Plain least squares is dragged off.
    let mut solver = LevenbergMarquardt::<2, M>::with_bounds(SolverSettings::default(), bounds);
    let mut x = Vector2::new(1.0, 0.1);
    let report = solver.solve(&mut Decay { y }, &mut x);
    assert!(report.converged(), "{report:?}");
    assert!((x - Vector2::new(3.0, 0.7)).amax() > 0.1, "{x}");
}
