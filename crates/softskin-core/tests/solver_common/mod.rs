//! Test problems shared by the solver's integration tests.
#![allow(dead_code)]

use nalgebra::{SMatrix, Vector2};
use softskin_core::solver::LeastSquaresProblem;

/// Rosenbrock's function as two residuals, minimum 0 at (1, 1).
pub struct Rosenbrock;

impl LeastSquaresProblem<2, 2> for Rosenbrock {
    fn evaluate(
        &mut self,
        x: &Vector2<f64>,
        r: &mut Vector2<f64>,
        j: Option<&mut SMatrix<f64, 2, 2>>,
    ) -> bool {
        r[0] = 10.0 * (x[1] - x[0] * x[0]);
        r[1] = 1.0 - x[0];
        if let Some(j) = j {
            *j = SMatrix::<f64, 2, 2>::new(-20.0 * x[0], 10.0, -1.0, 0.0);
        }
        true
    }
}
