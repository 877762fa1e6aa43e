//! Covariance at the solution: closed forms and rank deficiency.

use nalgebra::{SMatrix, SVector, Vector3};
use softskin_core::solver::{
    covariance::covariance, information_matrix, LeastSquaresProblem, LevenbergMarquardt, Loss,
    SolverSettings, DEFAULT_RANK_TOLERANCE,
};

/// `r = A x - b`.
struct Linear {
    a: SMatrix<f64, 6, 3>,
    b: SVector<f64, 6>,
}

impl LeastSquaresProblem<3, 6> for Linear {
    fn evaluate(
        &mut self,
        x: &Vector3<f64>,
        r: &mut SVector<f64, 6>,
        j: Option<&mut SMatrix<f64, 6, 3>>,
    ) -> bool {
        *r = self.a * x - self.b;
        if let Some(j) = j {
            *j = self.a;
        }
        true
    }
}

fn design() -> SMatrix<f64, 6, 3> {
    SMatrix::<f64, 6, 3>::from_row_slice(&[
        1.0, 0.0, 0.5, //
        1.0, 1.0, -0.3, //
        1.0, 2.0, 0.8, //
        1.0, 3.0, 0.1, //
        1.0, 4.0, -1.2, //
        1.0, 5.0, 0.4,
    ])
}

#[test]
fn linear_covariance_is_the_closed_form() {
    let a = design();
    let b = SVector::<f64, 6>::from_row_slice(&[1.0, 2.5, 2.9, 4.2, 4.8, 6.1]);
    let mut solver = LevenbergMarquardt::<3, 6>::default();
    let mut x = Vector3::zeros();
    let report = solver.solve(&mut Linear { a, b }, &mut x);
    assert!(report.converged(), "{report:?}");
    let expected = (a.transpose() * a).try_inverse().unwrap();
    let cov = solver.covariance().unwrap();
    assert!(
        (cov - expected).amax() < 1e-12 * expected.amax(),
        "{cov} vs {expected}"
    );
    // The solution is the normal-equations one.
    let xs = expected * a.transpose() * b;
    assert!((x - xs).amax() < 1e-10);
    let analysis = solver.covariance_analysis(DEFAULT_RANK_TOLERANCE).unwrap();
    assert!(analysis.is_full_rank());
    assert_eq!(analysis.unconstrained_directions().count(), 0);
    assert!((analysis.pseudo_inverse - expected).amax() < 1e-12 * expected.amax());
}

#[test]
fn robust_covariance_uses_the_final_weights() {
    let a = design();
    let mut b = a * Vector3::new(1.0, 1.0, 0.5);
    b[2] += 10.0;
    let mut solver = LevenbergMarquardt::<3, 6>::new(SolverSettings::with_loss(Loss::Huber(0.1)));
    let mut x = Vector3::zeros();
    let report = solver.solve(&mut Linear { a, b }, &mut x);
    assert!(report.converged(), "{report:?}");
    let w = *solver.weights().unwrap();
    assert!(w[2] < 0.05);
    let info = information_matrix(&a, &w);
    assert!((info - solver.information().unwrap()).amax() < 1e-12);
    let expected = (a.transpose() * SMatrix::<f64, 6, 6>::from_diagonal(&w) * a)
        .try_inverse()
        .unwrap();
    let cov = solver.covariance().unwrap();
    assert!((cov - expected).amax() < 1e-10 * expected.amax());
    assert_eq!(covariance(&info), Some(cov));
}

#[test]
fn rank_deficient_problem_is_reported() {
    // Columns 0 and 1 are identical: x0 - x1 is not determined.
    let mut a = design();
    for i in 0..6 {
        a[(i, 1)] = a[(i, 0)];
    }
    let b = SVector::<f64, 6>::from_row_slice(&[1.0, 2.5, 2.9, 4.2, 4.8, 6.1]);
    let mut solver = LevenbergMarquardt::<3, 6>::default();
    let mut x = Vector3::zeros();
    let report = solver.solve(&mut Linear { a, b }, &mut x);
    assert!(report.converged(), "{report:?}");
    assert!(solver.covariance().is_none());
    let analysis = solver.covariance_analysis(DEFAULT_RANK_TOLERANCE).unwrap();
    assert_eq!(analysis.rank, 2);
    assert!(!analysis.is_full_rank());
    assert!(analysis.covariance().is_none());
    let dirs: Vec<_> = analysis.unconstrained_directions().collect();
    assert_eq!(dirs.len(), 1);
    let d = dirs[0];
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (d[0].abs() - s).abs() < 1e-10 && (d[0] + d[1]).abs() < 1e-10 && d[2].abs() < 1e-10,
        "{d}"
    );
    // The pseudo-inverse is finite and inverts JᵀJ on the constrained
    // subspace: P = H H^+ is the projector onto it.
    assert!(analysis.pseudo_inverse.iter().all(|v| v.is_finite()));
    let h = a.transpose() * a;
    let p = h * analysis.pseudo_inverse;
    let projector = SMatrix::<f64, 3, 3>::identity() - d * d.transpose();
    assert!((p - projector).amax() < 1e-9, "{p}");
    assert!(analysis.eigenvalues[2].abs() <= analysis.threshold);
}
