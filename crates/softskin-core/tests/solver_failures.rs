//! Evaluation failures, non-finite values, invalid settings, budgets, masked
//! residuals and the honesty of the report.

use nalgebra::{SMatrix, SVector, Vector1, Vector2};
use softskin_core::solver::{
    Bounds, LeastSquaresProblem, LevenbergMarquardt, Method, SolveStatus, SolverSettings,
};

/// `r = sqrt(x) - 0.1`, defined for `x >= 0` only. From `x = 4` the
/// Gauss-Newton step lands at `x = -3.6`.
struct Sqrt {
    /// Report the domain error by NaN instead of `false`.
    nan: bool,
    failures: u32,
}

impl LeastSquaresProblem<1, 1> for Sqrt {
    fn evaluate(
        &mut self,
        x: &Vector1<f64>,
        r: &mut Vector1<f64>,
        j: Option<&mut SMatrix<f64, 1, 1>>,
    ) -> bool {
        if x[0] < 0.0 {
            self.failures += 1;
            if !self.nan {
                return false;
            }
        }
        let s = x[0].sqrt();
        r[0] = s - 0.1;
        if let Some(j) = j {
            j[(0, 0)] = 0.5 / s;
        }
        true
    }
}

#[test]
fn steps_out_of_the_domain_are_rejected() {
    for method in [Method::LevenbergMarquardt, Method::GaussNewton] {
        for nan in [false, true] {
            let mut problem = Sqrt { nan, failures: 0 };
            let mut solver = LevenbergMarquardt::<1, 1>::new(SolverSettings::with_method(method));
            let mut x = Vector1::new(4.0);
            let report = solver.solve(&mut problem, &mut x);
            println!("{method:?} nan={nan}: {report:?} {x}");
            assert!(report.converged(), "{report:?}");
            assert!(problem.failures > 0);
            assert!((x[0] - 0.01).abs() < 1e-10, "{x}");
        }
    }
}

#[test]
fn failure_at_the_start() {
    let mut solver = LevenbergMarquardt::<1, 1>::default();
    let mut x = Vector1::new(-1.0);
    let report = solver.solve(
        &mut Sqrt {
            nan: false,
            failures: 0,
        },
        &mut x,
    );
    assert_eq!(report.status, SolveStatus::EvaluationFailed);
    assert!(!report.converged());
    assert_eq!(report.evaluations, 1);
    assert!(report.initial_cost.is_nan() && report.final_cost.is_nan());
    assert_eq!(x[0], -1.0);
    assert!(solver.weights().is_none() && solver.covariance().is_none());
    // NaN residuals at the start.
    let report = solver.solve(
        &mut Sqrt {
            nan: true,
            failures: 0,
        },
        &mut x,
    );
    assert_eq!(report.status, SolveStatus::NonFinite);
    // A non-finite start is refused before any evaluation.
    let mut x = Vector1::new(f64::NAN);
    let report = solver.solve(
        &mut Sqrt {
            nan: false,
            failures: 0,
        },
        &mut x,
    );
    assert_eq!(report.status, SolveStatus::NonFinite);
    assert_eq!(report.evaluations, 0);
    // A start projected into the domain works.
    let bounds = Bounds::new(Vector1::new(0.0), Vector1::new(100.0)).unwrap();
    let mut solver = LevenbergMarquardt::<1, 1>::with_bounds(SolverSettings::default(), bounds);
    let mut x = Vector1::new(-1.0);
    // At x = 0 the Jacobian is infinite: refused as non-finite.
    let report = solver.solve(
        &mut Sqrt {
            nan: false,
            failures: 0,
        },
        &mut x,
    );
    assert!(report.projected_start);
    assert_eq!(report.status, SolveStatus::NonFinite);
}

#[test]
fn invalid_settings_are_refused() {
    let settings = SolverSettings {
        initial_mu: -1.0,
        ..SolverSettings::default()
    };
    let mut solver = LevenbergMarquardt::<1, 1>::new(settings);
    let mut x = Vector1::new(4.0);
    let report = solver.solve(
        &mut Sqrt {
            nan: false,
            failures: 0,
        },
        &mut x,
    );
    assert_eq!(report.status, SolveStatus::InvalidSettings);
    assert_eq!(report.evaluations, 0);
    assert_eq!(x[0], 4.0);
}

mod solver_common;
use solver_common::Rosenbrock;

#[test]
fn budget_exhausted_returns_the_best_point_and_says_so() {
    let settings = SolverSettings {
        max_iterations: 5,
        ..SolverSettings::default()
    };
    let mut solver = LevenbergMarquardt::<2, 2>::new(settings);
    let mut x = Vector2::new(-1.2, 1.0);
    let report = solver.solve(&mut Rosenbrock, &mut x);
    assert_eq!(report.status, SolveStatus::MaxIterations);
    assert!(!report.converged());
    assert_eq!(report.iterations, 5);
    assert!(report.accepted_steps > 0);
    assert!(report.final_cost < report.initial_cost);
    let mut r = Vector2::zeros();
    Rosenbrock.evaluate(&x, &mut r, None);
    assert!((0.5 * r.norm_squared() - report.final_cost).abs() < 1e-15);
    assert_eq!(solver.cost(), Some(report.final_cost));
    assert!(report.gradient_norm > 1e-3);
}

/// Residuals are fine everywhere but the Jacobian fails for `x > 1`.
struct JacobianFails;

impl LeastSquaresProblem<1, 1> for JacobianFails {
    fn evaluate(
        &mut self,
        x: &Vector1<f64>,
        r: &mut Vector1<f64>,
        j: Option<&mut SMatrix<f64, 1, 1>>,
    ) -> bool {
        r[0] = x[0] - 3.0;
        match j {
            Some(_) if x[0] > 1.0 => false,
            Some(j) => {
                j[(0, 0)] = 1.0;
                true
            }
            None => true,
        }
    }
}

#[test]
fn jacobian_failure_at_an_accepted_point() {
    let mut solver = LevenbergMarquardt::<1, 1>::default();
    let mut x = Vector1::new(0.0);
    let report = solver.solve(&mut JacobianFails, &mut x);
    assert_eq!(report.status, SolveStatus::EvaluationFailed);
    // x is the better point; its cost is known, its gradient is not.
    assert!(x[0] > 1.0);
    assert!(report.final_cost < report.initial_cost);
    assert!(report.gradient_norm.is_nan());
    assert!(solver.weights().is_none());
}

/// `r = A x - b` with two identical columns: the normal matrix is singular.
struct Collinear;

impl LeastSquaresProblem<2, 3> for Collinear {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut SVector<f64, 3>,
        j: Option<&mut SMatrix<f64, 3, 2>>,
    ) -> bool {
        let a = SMatrix::<f64, 3, 2>::new(1.0, 1.0, 2.0, 2.0, 3.0, 3.0);
        *r = a * x - SVector::<f64, 3>::new(1.0, 2.0, 2.0);
        if let Some(j) = j {
            *j = a;
        }
        true
    }
}

#[test]
fn singular_normal_equations() {
    let mut solver =
        LevenbergMarquardt::<2, 3>::new(SolverSettings::with_method(Method::GaussNewton));
    let mut x = Vector2::new(0.0, 0.0);
    let report = solver.solve(&mut Collinear, &mut x);
    // Exact singularity may survive factorisation as a tiny pivot: then the
    // huge step is cut by the line search. Either way, no crash and an
    // honest status.
    println!("{report:?} {x}");
    assert!(x.iter().all(|v| v.is_finite()));
    if !report.converged() {
        assert!(matches!(
            report.status,
            SolveStatus::Singular | SolveStatus::NoProgress
        ));
    }
    // Levenberg-Marquardt is damped and finds a minimiser.
    let mut solver = LevenbergMarquardt::<2, 3>::default();
    let mut x = Vector2::new(0.0, 0.0);
    let report = solver.solve(&mut Collinear, &mut x);
    assert!(report.converged(), "{report:?}");
    // x1 + x2 = (1 + 4 + 6) / 14.
    assert!((x[0] + x[1] - 11.0 / 14.0).abs() < 1e-8, "{x}");
    let analysis = solver.covariance_analysis(1e-12).unwrap();
    assert_eq!(analysis.rank, 1);
}

/// A line fit where the estimator masks residuals 2 and 5 (missing
/// sensors): residual 0, zero Jacobian row.
struct Masked {
    mask: [bool; 6],
}

impl LeastSquaresProblem<2, 6> for Masked {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut SVector<f64, 6>,
        mut j: Option<&mut SMatrix<f64, 6, 2>>,
    ) -> bool {
        // Measurements; the masked ones are garbage.
        let y = [1.1, 2.9, 1e6, 7.2, 8.8, f64::NAN];
        for i in 0..6 {
            let t = i as f64;
            let w = if self.mask[i] { 0.0 } else { 1.0 };
            r[i] = if self.mask[i] {
                0.0
            } else {
                w * (x[0] + x[1] * t - y[i])
            };
            if let Some(j) = j.as_deref_mut() {
                j[(i, 0)] = w;
                j[(i, 1)] = w * t;
            }
        }
        true
    }
}

#[test]
fn masked_residuals_are_ignored() {
    let mut solver = LevenbergMarquardt::<2, 6>::default();
    let mut x = Vector2::zeros();
    let report = solver.solve(
        &mut Masked {
            mask: [false, false, true, false, false, true],
        },
        &mut x,
    );
    assert!(report.converged(), "{report:?}");
    // Closed form on the four live points t = 0, 1, 3, 4.
    let t = [0.0, 1.0, 3.0, 4.0];
    let y = [1.1, 2.9, 7.2, 8.8];
    let (tm, ym) = (t.iter().sum::<f64>() / 4.0, y.iter().sum::<f64>() / 4.0);
    let b = t
        .iter()
        .zip(&y)
        .map(|(t, y)| (t - tm) * (y - ym))
        .sum::<f64>()
        / t.iter().map(|t| (t - tm) * (t - tm)).sum::<f64>();
    let a = ym - b * tm;
    assert!((x - Vector2::new(a, b)).amax() < 1e-10, "{x} vs {a} {b}");
    let w = solver.weights().unwrap();
    assert_eq!(w[2], 1.0);
    assert_eq!(solver.residuals().unwrap()[5], 0.0);
}
