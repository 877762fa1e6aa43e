//! Classic test problems (Moré, Garbow & Hillstrom 1981) for the
//! least-squares solver, and the Gauss-Newton convergence rate.

use nalgebra::{SMatrix, SVector, Vector2, Vector3, Vector4};
use softskin_core::solver::{
    LeastSquaresProblem, LevenbergMarquardt, Method, SolveStatus, SolverSettings,
};

mod solver_common;
use solver_common::Rosenbrock;

#[test]
fn rosenbrock_from_the_classic_start() {
    for method in [Method::LevenbergMarquardt, Method::GaussNewton] {
        let mut solver = LevenbergMarquardt::<2, 2>::new(SolverSettings::with_method(method));
        let mut x = Vector2::new(-1.2, 1.0);
        let report = solver.solve(&mut Rosenbrock, &mut x);
        assert!(report.converged(), "{method:?}: {report:?}");
        assert!(
            (x - Vector2::new(1.0, 1.0)).amax() < 1e-8,
            "{method:?}: {x}"
        );
        assert!((report.initial_cost - 12.1).abs() < 1e-12);
        assert!(report.final_cost < 1e-20);
        assert_eq!(report.jacobian_evaluations, report.accepted_steps + 1);
        assert!(report.evaluations > report.jacobian_evaluations);
        assert!(!report.projected_start);
        println!("{method:?}: {report:?}");
    }
}

#[test]
fn rosenbrock_as_a_closure() {
    let mut problem =
        |x: &Vector2<f64>, r: &mut Vector2<f64>, j: Option<&mut SMatrix<f64, 2, 2>>| {
            Rosenbrock.evaluate(x, r, j)
        };
    let mut solver = LevenbergMarquardt::<2, 2>::default();
    let mut x = Vector2::new(-1.2, 1.0);
    let report = solver.solve(&mut problem, &mut x);
    assert!(report.converged());
    assert!((x - Vector2::new(1.0, 1.0)).amax() < 1e-8);
    assert!(report.evaluations <= report.iterations + report.accepted_steps + 1);
}

/// Powell's singular function: the minimum (0, 0, 0, 0) has a singular
/// Jacobian, so convergence is only linear.
struct Powell;

impl LeastSquaresProblem<4, 4> for Powell {
    fn evaluate(
        &mut self,
        x: &Vector4<f64>,
        r: &mut Vector4<f64>,
        j: Option<&mut SMatrix<f64, 4, 4>>,
    ) -> bool {
        let (s5, s10) = (5.0_f64.sqrt(), 10.0_f64.sqrt());
        let a = x[1] - 2.0 * x[2];
        let b = x[0] - x[3];
        *r = Vector4::new(x[0] + 10.0 * x[1], s5 * (x[2] - x[3]), a * a, s10 * b * b);
        if let Some(j) = j {
            *j = SMatrix::<f64, 4, 4>::new(
                1.0,
                10.0,
                0.0,
                0.0,
                0.0,
                0.0,
                s5,
                -s5,
                0.0,
                2.0 * a,
                -4.0 * a,
                0.0,
                2.0 * s10 * b,
                0.0,
                0.0,
                -2.0 * s10 * b,
            );
        }
        true
    }
}

#[test]
fn powell_singular() {
    let settings = SolverSettings {
        max_iterations: 500,
        ..SolverSettings::default()
    };
    let mut solver = LevenbergMarquardt::<4, 4>::new(settings);
    let mut x = Vector4::new(3.0, -1.0, 0.0, 1.0);
    let report = solver.solve(&mut Powell, &mut x);
    println!("{report:?} {x}");
    assert!(report.converged(), "{report:?}");
    assert!((report.initial_cost - 107.5).abs() < 1e-12);
    // The gradient ~ |x|^3 near the minimum: the default absolute gradient
    // tolerance stops at |x| ~ 1e-4.
    assert!(report.final_cost < 1e-12);
    assert!(x.amax() < 1e-3, "{x}");
    // Without the gradient test it goes on, linearly.
    let settings = SolverSettings {
        gradient_tolerance: 0.0,
        ..settings
    };
    let mut solver = LevenbergMarquardt::<4, 4>::new(settings);
    let mut x = Vector4::new(3.0, -1.0, 0.0, 1.0);
    let report = solver.solve(&mut Powell, &mut x);
    println!("{report:?} {x}");
    assert!(report.converged(), "{report:?}");
    assert!(x.amax() < 1e-6, "{x}");
}

/// Bard's problem: 15 residuals, 3 parameters, non-zero residual at the
/// minimum.
struct Bard;

const BARD_Y: [f64; 15] = [
    0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39, 0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39,
];

impl LeastSquaresProblem<3, 15> for Bard {
    fn evaluate(
        &mut self,
        x: &Vector3<f64>,
        r: &mut SVector<f64, 15>,
        mut j: Option<&mut SMatrix<f64, 15, 3>>,
    ) -> bool {
        for (i, y) in BARD_Y.iter().enumerate() {
            let u = (i + 1) as f64;
            let v = 16.0 - u;
            let w = u.min(v);
            let d = x[1] * v + x[2] * w;
            r[i] = y - (x[0] + u / d);
            if let Some(j) = j.as_deref_mut() {
                j[(i, 0)] = -1.0;
                j[(i, 1)] = u * v / (d * d);
                j[(i, 2)] = u * w / (d * d);
            }
        }
        true
    }
}

#[test]
fn bard() {
    let mut solver = LevenbergMarquardt::<3, 15>::default();
    let mut x = Vector3::new(1.0, 1.0, 1.0);
    let report = solver.solve(&mut Bard, &mut x);
    println!("{report:?} {x}");
    assert!(report.converged(), "{report:?}");
    // Sum of squares 8.21487730e-3 at (0.0824106, 1.13304, 2.34370).
    assert!((2.0 * report.final_cost - 8.214877306578e-3).abs() < 1e-12);
    assert!(
        (x - Vector3::new(0.08241056, 1.133036, 2.343695)).amax() < 1e-5,
        "{x}"
    );
    assert!(report.gradient_norm < 1e-9);
}

/// Freudenstein and Roth: a global minimum (5, 4) with zero cost and a
/// local one near (11.41, -0.897) with sum of squares 48.9842.
struct FreudensteinRoth;

impl LeastSquaresProblem<2, 2> for FreudensteinRoth {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut Vector2<f64>,
        j: Option<&mut SMatrix<f64, 2, 2>>,
    ) -> bool {
        let (a, b) = (x[0], x[1]);
        r[0] = -13.0 + a + ((5.0 - b) * b - 2.0) * b;
        r[1] = -29.0 + a + ((b + 1.0) * b - 14.0) * b;
        if let Some(j) = j {
            *j = SMatrix::<f64, 2, 2>::new(
                1.0,
                10.0 * b - 3.0 * b * b - 2.0,
                1.0,
                3.0 * b * b + 2.0 * b - 14.0,
            );
        }
        true
    }
}

#[test]
fn freudenstein_roth_minima() {
    let mut solver = LevenbergMarquardt::<2, 2>::default();
    // From the classic start the solver settles in the local minimum.
    let mut x = Vector2::new(0.5, -2.0);
    let report = solver.solve(&mut FreudensteinRoth, &mut x);
    println!("{report:?} {x}");
    assert!(report.converged(), "{report:?}");
    assert!(
        (2.0 * report.final_cost - 48.98425367924).abs() < 1e-8,
        "{report:?}"
    );
    assert!(
        (x - Vector2::new(11.41277899, -0.89680525)).amax() < 1e-6,
        "{x}"
    );
    // From nearer the global one it finds it.
    let mut x = Vector2::new(6.0, 3.0);
    let report = solver.solve(&mut FreudensteinRoth, &mut x);
    assert!(report.converged(), "{report:?}");
    assert!((x - Vector2::new(5.0, 4.0)).amax() < 1e-9, "{x}");
}

/// A zero-residual exponential fit `y = a exp(b t)`; records every accepted
/// point (the Jacobian is requested exactly there).
struct Exponential {
    accepted: Vec<Vector2<f64>>,
}

const T_EXP: [f64; 10] = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5];

impl LeastSquaresProblem<2, 10> for Exponential {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut SVector<f64, 10>,
        mut j: Option<&mut SMatrix<f64, 10, 2>>,
    ) -> bool {
        if j.is_some() {
            self.accepted.push(*x);
        }
        for (i, &t) in T_EXP.iter().enumerate() {
            let e = (x[1] * t).exp();
            r[i] = x[0] * e - 2.0 * (-0.5 * t).exp();
            if let Some(j) = j.as_deref_mut() {
                j[(i, 0)] = e;
                j[(i, 1)] = x[0] * t * e;
            }
        }
        true
    }
}

#[test]
fn gauss_newton_converges_quadratically_on_a_zero_residual_problem() {
    let truth = Vector2::new(2.0, -0.5);
    let mut problem = Exponential {
        accepted: Vec::new(),
    };
    let mut solver =
        LevenbergMarquardt::<2, 10>::new(SolverSettings::with_method(Method::GaussNewton));
    let mut x = Vector2::new(1.6, -0.4);
    let report = solver.solve(&mut problem, &mut x);
    println!("{report:?}");
    assert!(report.converged(), "{report:?}");
    assert!(report.iterations <= 6, "{report:?}");
    assert_eq!(report.mu, 0.0);
    assert!((x - truth).amax() < 1e-12);
    let errors: Vec<f64> = problem
        .accepted
        .iter()
        .map(|p| (p - truth).norm())
        .collect();
    println!("{errors:?}");
    // Full steps, and e_{k+1} <= C e_k^2 once close.
    assert_eq!(report.evaluations, 2 * report.accepted_steps + 1);
    for w in errors.windows(2) {
        if w[0] < 0.1 && w[1] > 1e-14 {
            assert!(w[1] <= 5.0 * w[0] * w[0], "not quadratic: {errors:?}");
        }
    }
    // Levenberg-Marquardt gets there too, from further away.
    let mut solver = LevenbergMarquardt::<2, 10>::default();
    let mut x = Vector2::new(0.5, 0.5);
    let report = solver.solve(&mut problem, &mut x);
    assert!(report.converged(), "{report:?}");
    assert!((x - truth).amax() < 1e-10);
}

#[test]
fn already_at_the_minimum() {
    let mut solver = LevenbergMarquardt::<2, 2>::default();
    let mut x = Vector2::new(1.0, 1.0);
    let report = solver.solve(&mut Rosenbrock, &mut x);
    assert_eq!(report.status, SolveStatus::CostThreshold);
    assert_eq!(report.iterations, 0);
    assert_eq!(report.evaluations, 1);
    assert_eq!(x, Vector2::new(1.0, 1.0));
}
