//! The solver options the estimator relies on: the loss on the first rows
//! only (`robust_residuals`), and trial points evaluated with their
//! Jacobian (`eager_jacobian`).

use nalgebra::{SMatrix, SVector, Vector2};
use softskin_core::solver::{LevenbergMarquardt, Loss, SolverSettings};

mod solver_common;
use solver_common::Rosenbrock;

#[test]
fn eager_jacobian_reaches_the_same_minimum_with_fewer_evaluations() {
    let mut lazy = LevenbergMarquardt::<2, 2>::new(SolverSettings::default());
    let mut eager = LevenbergMarquardt::<2, 2>::new(SolverSettings {
        eager_jacobian: true,
        ..SolverSettings::default()
    });
    let (mut a, mut b) = (Vector2::new(-1.2, 1.0), Vector2::new(-1.2, 1.0));
    let ra = lazy.solve(&mut Rosenbrock, &mut a);
    let rb = eager.solve(&mut Rosenbrock, &mut b);
    assert!(ra.converged() && rb.converged());
    assert!(
        (a - Vector2::new(1.0, 1.0)).amax() < 1e-8 && (b - Vector2::new(1.0, 1.0)).amax() < 1e-8
    );
    // every evaluation of the eager solve carries its Jacobian, none is repeated
    assert_eq!(rb.evaluations, rb.jacobian_evaluations);
    assert!(
        rb.evaluations < ra.evaluations,
        "{} vs {}",
        rb.evaluations,
        ra.evaluations
    );
    assert_eq!(ra.iterations, rb.iterations);
}

/// Fit `y = a + b t` to five points (the last a gross outlier) plus a
/// "prior" row `b - 2` that disagrees with the data.
fn fit(robust_residuals: usize) -> (Vector2<f64>, SVector<f64, 6>) {
    let t = [0.0, 1.0, 2.0, 3.0, 4.0];
    let y = [1.0, 3.0, 5.0, 7.0, 40.0];
    let mut p = |x: &Vector2<f64>, r: &mut SVector<f64, 6>, j: Option<&mut SMatrix<f64, 6, 2>>| {
        for i in 0..5 {
            r[i] = x[0] + x[1] * t[i] - y[i];
        }
        r[5] = 3.0 * (x[1] - 1.0);
        if let Some(j) = j {
            for i in 0..5 {
                j[(i, 0)] = 1.0;
                j[(i, 1)] = t[i];
            }
            j[(5, 0)] = 0.0;
            j[(5, 1)] = 3.0;
        }
        true
    };
    let s = SolverSettings {
        robust_residuals,
        ..SolverSettings::with_loss(Loss::Huber(0.5))
    };
    let mut solver = LevenbergMarquardt::<2, 6>::new(s);
    let mut x = Vector2::new(1.0, 2.0);
    assert!(solver.solve(&mut p, &mut x).converged());
    (x, *solver.weights().unwrap())
}

#[test]
fn the_loss_applies_to_the_first_rows_only() {
    // all rows robust: the prior row, far off, is discounted like an outlier
    let (x_all, w_all) = fit(usize::MAX);
    assert!(w_all[5] < 0.9, "{w_all:?}");
    // the prior row exempt: it keeps weight 1 and pulls the slope toward 1
    let (x_data, w_data) = fit(5);
    assert_eq!(w_data[5], 1.0);
    assert!(
        w_data[4] < 0.1,
        "the data outlier is still discounted: {w_data:?}"
    );

    assert!(x_data[1] < x_all[1] - 0.05, "{x_data:?} vs {x_all:?}");
}
