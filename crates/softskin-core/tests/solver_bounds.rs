//! Box constraints: projected steps with an active set.

use nalgebra::{SMatrix, SVector, Vector2, Vector3};
use proptest::prelude::*;
use softskin_core::solver::{
    Bounds, LeastSquaresProblem, LevenbergMarquardt, Method, SolverSettings,
};

const INF: f64 = f64::INFINITY;

mod solver_common;
use solver_common::Rosenbrock;

#[test]
fn rosenbrock_with_the_minimum_outside_the_box() {
    // x1 <= 0.5: along the valley x2 = x1^2 the cost (1 - x1)^2 / 2 falls
    // until x1 = 1, so the solution is (0.5, 0.25) with cost 1/8.
    let bounds = Bounds::new(Vector2::new(-2.0, -INF), Vector2::new(0.5, INF)).unwrap();
    for method in [Method::LevenbergMarquardt, Method::GaussNewton] {
        let mut solver =
            LevenbergMarquardt::<2, 2>::with_bounds(SolverSettings::with_method(method), bounds);
        let mut x = Vector2::new(-1.2, 1.0);
        let report = solver.solve(&mut Rosenbrock, &mut x);
        println!("{method:?} {report:?} {x}");
        assert!(report.converged(), "{method:?}: {report:?}");
        assert!((x - Vector2::new(0.5, 0.25)).amax() < 1e-9, "{x}");
        assert_eq!(x[0], 0.5);
        assert!((report.final_cost - 0.125).abs() < 1e-12);
        // The unprojected gradient pushes x1 out through its upper bound.
        let g = solver.gradient().unwrap();
        assert!((g[0] + 0.5).abs() < 1e-8, "{g}");
        assert!(report.gradient_norm < 1e-8);
    }
}

/// `r = A x - b`.
#[derive(Clone, Copy, Debug)]
struct Linear<const N: usize, const M: usize> {
    a: SMatrix<f64, M, N>,
    b: SVector<f64, M>,
}

impl<const N: usize, const M: usize> LeastSquaresProblem<N, M> for Linear<N, M> {
    fn evaluate(
        &mut self,
        x: &SVector<f64, N>,
        r: &mut SVector<f64, M>,
        j: Option<&mut SMatrix<f64, M, N>>,
    ) -> bool {
        *r = self.a * x - self.b;
        if let Some(j) = j {
            *j = self.a;
        }
        true
    }
}

impl<const N: usize, const M: usize> Linear<N, M> {
    fn cost(&self, x: &SVector<f64, N>) -> f64 {
        0.5 * (self.a * x - self.b).norm_squared()
    }

    /// The exact bound-constrained minimum by enumeration of the 3^N
    /// active patterns (free, on lower, on upper): solve each reduced
    /// unconstrained problem and keep the best feasible one.
    fn brute_force(
        &self,
        lower: &SVector<f64, N>,
        upper: &SVector<f64, N>,
    ) -> (SVector<f64, N>, f64) {
        let h = self.a.transpose() * self.a;
        let g = self.a.transpose() * self.b;
        let mut best = (SVector::zeros(), INF);
        for pattern in 0..3usize.pow(N as u32) {
            let mut fixed = SVector::<f64, N>::zeros();
            let mut is_fixed = [false; N];
            let mut ok = true;
            let mut p = pattern;
            for i in 0..N {
                match p % 3 {
                    1 => {
                        fixed[i] = lower[i];
                        is_fixed[i] = true;
                        ok &= lower[i].is_finite();
                    }
                    2 => {
                        fixed[i] = upper[i];
                        is_fixed[i] = true;
                        ok &= upper[i].is_finite();
                    }
                    _ => {}
                }
                p /= 3;
            }
            if !ok {
                continue;
            }
            let mut lhs = h;
            let mut rhs = g - h * fixed;
            for i in 0..N {
                if is_fixed[i] {
                    lhs.row_mut(i).fill(0.0);
                    lhs.column_mut(i).fill(0.0);
                    lhs[(i, i)] = 1.0;
                    rhs[i] = fixed[i];
                }
            }
            let Some(x) = nalgebra::Cholesky::new(lhs).map(|c| c.solve(&rhs)) else {
                continue;
            };
            let feasible = (0..N).all(|i| x[i] >= lower[i] - 1e-12 && x[i] <= upper[i] + 1e-12);
            if feasible {
                let c = self.cost(&x);
                if c < best.1 {
                    best = (x, c);
                }
            }
        }
        best
    }
}

#[test]
fn linear_problem_against_brute_force() {
    let problem = Linear::<2, 4> {
        a: SMatrix::<f64, 4, 2>::new(1.0, 0.5, 0.3, 1.0, -0.4, 0.8, 1.0, 1.0),
        b: SVector::<f64, 4>::new(3.0, 2.0, -1.0, 4.0),
    };
    // The unconstrained minimum (about (2.45, 0.69)) lies outside.
    let lower = Vector2::new(-1.0, 0.0);
    let upper = Vector2::new(1.5, 3.0);
    let (expected, expected_cost) = problem.brute_force(&lower, &upper);
    let bounds = Bounds::new(lower, upper).unwrap();
    let mut solver = LevenbergMarquardt::<2, 4>::with_bounds(SolverSettings::default(), bounds);
    let mut x = Vector2::new(0.0, 0.0);
    let report = solver.solve(&mut problem.clone(), &mut x);
    println!("{report:?} {x} {expected}");
    assert!(report.converged(), "{report:?}");
    assert_eq!(x[0], 1.5);
    assert!((x - expected).amax() < 1e-9);
    assert!((report.final_cost - expected_cost).abs() < 1e-12);
    assert!(solver.gradient().unwrap()[0] < 0.0);
}

#[test]
fn start_outside_the_box_is_projected_and_fixed_parameters_stay() {
    let problem = Linear::<3, 4> {
        a: SMatrix::<f64, 4, 3>::new(1.0, 0.0, 0.2, 0.0, 1.0, 0.1, 0.3, 0.3, 1.0, 1.0, -1.0, 0.0),
        b: SVector::<f64, 4>::new(1.0, 2.0, 3.0, 0.0),
    };
    // x3 fixed at 0.5; x1 only bounded above.
    let lower = Vector3::new(-INF, -1.0, 0.5);
    let upper = Vector3::new(0.2, 1.0, 0.5);
    let (expected, _) = problem.brute_force(&lower, &upper);
    let bounds = Bounds::new(lower, upper).unwrap();
    for method in [Method::LevenbergMarquardt, Method::GaussNewton] {
        let mut solver =
            LevenbergMarquardt::<3, 4>::with_bounds(SolverSettings::with_method(method), bounds);
        let mut x = Vector3::new(5.0, -7.0, 0.0);
        let report = solver.solve(&mut problem.clone(), &mut x);
        assert!(report.projected_start);
        assert!(report.converged(), "{report:?}");
        assert_eq!(x[2], 0.5);
        assert!(bounds.contains(&x));
        assert!((x - expected).amax() < 1e-9, "{x} vs {expected}");
    }
}

fn bound_pair() -> impl Strategy<Value = (f64, f64)> {
    (-1.5..0.5f64, 0.0..2.0f64, 0u8..6).prop_map(|(l, w, kind)| match kind {
        0 => (-INF, INF),
        1 => (-INF, l + w),
        2 => (l, INF),
        3 => (l, l),
        _ => (l, l + w),
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_boxed_linear_problems_satisfy_kkt(
        a in proptest::array::uniform15(-1.0..1.0f64),
        b in proptest::array::uniform5(-3.0..3.0f64),
        bounds in proptest::array::uniform3(bound_pair()),
        x0 in proptest::array::uniform3(-3.0..3.0f64),
        gauss_newton in any::<bool>(),
    ) {
        let problem = Linear::<3, 5> {
            a: SMatrix::<f64, 5, 3>::from_row_slice(&a),
            b: SVector::<f64, 5>::from_row_slice(&b),
        };
        prop_assume!(problem.a.singular_values().min() > 0.05);
        let lower = Vector3::new(bounds[0].0, bounds[1].0, bounds[2].0);
        let upper = Vector3::new(bounds[0].1, bounds[1].1, bounds[2].1);
        let (_, expected_cost) = problem.brute_force(&lower, &upper);
        let method = if gauss_newton { Method::GaussNewton } else { Method::LevenbergMarquardt };
        let box_ = Bounds::new(lower, upper).unwrap();
        let mut solver = LevenbergMarquardt::<3, 5>::with_bounds(SolverSettings::with_method(method), box_);
        let mut x = Vector3::from(x0);
        let report = solver.solve(&mut problem.clone(), &mut x);
        prop_assert!(report.converged(), "{:?}", report);
        prop_assert!(box_.contains(&x));
        // KKT: the projected gradient vanishes.
        let g = problem.a.transpose() * (problem.a * x - problem.b);
        let pg = box_.projected_gradient(&x, &g);
        prop_assert!(pg.amax() < 1e-7, "pg {} at {} ({:?})", pg, x, report);
        prop_assert!((report.gradient_norm - pg.amax()).abs() < 1e-9);
        prop_assert!((report.final_cost - expected_cost).abs() <= 1e-9 * (1.0 + expected_cost),
            "cost {} vs {} ({:?})", report.final_cost, expected_cost, report);
    }
}
