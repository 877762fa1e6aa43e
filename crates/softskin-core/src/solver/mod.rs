//! A fixed-size, allocation-free dense nonlinear least-squares solver (in
//! the spirit of Ceres' `TinySolver`), for the real-time estimators.
//!
//! Minimise `F(x) = 1/2 sum_i rho(r_i(x)^2)` over `N` parameters and `M`
//! residuals, subject to `lower <= x <= upper`:
//!
//! * the problem ([`LeastSquaresProblem`]) writes the residuals and, when
//!   asked, their Jacobian into fixed-size nalgebra buffers; it returns
//!   `false` where it cannot be evaluated, which the solver treats as a
//!   rejected step. Per-residual weights are folded into the residuals by
//!   the problem, and a missing residual is `0` with a zero Jacobian row;
//! * [`LevenbergMarquardt`] holds its [`SolverSettings`], its [`Bounds`] and its
//!   whole workspace, so [`LevenbergMarquardt::solve`] allocates nothing;
//!   it returns a [`SolveReport`] whose [`SolveStatus`] names the test it converged
//!   on or why it did not.
//!
//! # Algorithm
//!
//! *Steps.* Levenberg-Marquardt solves `(JᵀWJ + mu D) h = -g` by Cholesky,
//! `D = diag(JᵀWJ)` clamped to `[min_diagonal, max_diagonal]` (so a
//! parameter the residuals do not see is still damped). A step is accepted
//! when the gain ratio `rho = (F(x) - F(x + h)) / (L(0) - L(h))` is
//! positive, `L` the undamped quadratic model of the robust cost; then
//! `mu *= max(1/3, 1 - (2 rho - 1)^3)` and `nu = 2`; otherwise
//! `mu *= nu`, `nu *= 2` (Nielsen). The actual decrease is summed per
//! residual from `(r - r_new)(r + r_new)` ([`Loss::decrease`]), so the
//! ratio stays meaningful when a step changes the cost by less than the
//! cost's own rounding error (near a non-zero-residual minimum). [`Method::GaussNewton`] solves the
//! undamped system and halves the step until the projected Armijo
//! condition holds.
//!
//! *Bounds* (active set and projection). A start outside the box is
//! projected onto it (and [`SolveReport::projected_start`] says so). At each
//! step the parameters on a bound whose descent direction `-g_i` points out
//! of the box, and the fixed ones (`lower == upper`), are held; the reduced
//! system is solved for the free ones; a parameter on a bound whose step
//! would leave the box is added to the held set and the system solved
//! again. The trial point is the projection `P(x + h)` of the step onto the
//! box, and the gain ratio uses the projected step. The gradient test uses
//! the projected gradient ([`Bounds::projected_gradient`]), which vanishes
//! exactly at the first-order (KKT) points of the constrained problem.
//!
//! *Robust losses* ([`Loss`]) by iteratively reweighted least squares with
//! the simple `sqrt(rho')` reweighting: at every linearisation residual `i`
//! and its Jacobian row are scaled by `sqrt(rho'(r_i^2))`. This gives the
//! exact gradient `sum_i rho' r_i J_i` of the robust cost and the
//! positive semi-definite Hessian approximation `JᵀWJ`, `W = diag(rho')`.
//! For the losses provided (`rho'' <= 0`) this is what the Triggs
//! correction used by Ceres reduces to, since Ceres drops the curvature
//! term when `rho'' <= 0`. All costs in the report, the gain ratio and the
//! stopping tests use the robust cost. [`LevenbergMarquardt::weights`]
//! returns each residual's final weight, for flagging outliers.
//!
//! *Evaluations.* Trial points are evaluated without the Jacobian; an
//! accepted point is evaluated again with it (as Ceres does), so a rejected
//! step costs one residual evaluation.
//!
//! *Covariance* ([`covariance`](mod@covariance)): `(JᵀWJ)^-1` at the
//! solution, or an eigen-analysis that reports the unconstrained directions
//! and a pseudo-inverse when `JᵀWJ` is rank-deficient.
//!
//! # Example
//!
//! ```
//! use nalgebra::{SMatrix, SVector, Vector2};
//! use softskin_core::solver::{Bounds, LevenbergMarquardt, Loss, SolverSettings};
//!
//! // Fit y = a + b t to five points, one of them an outlier, with b <= 1.9.
//! let t = [0.0, 1.0, 2.0, 3.0, 4.0];
//! let y = [1.0, 3.0, 5.0, 30.0, 9.0];
//! let mut line = |x: &Vector2<f64>, r: &mut SVector<f64, 5>, j: Option<&mut SMatrix<f64, 5, 2>>| {
//!     for i in 0..5 {
//!         r[i] = x[0] + x[1] * t[i] - y[i];
//!     }
//!     if let Some(j) = j {
//!         for i in 0..5 {
//!             j[(i, 0)] = 1.0;
//!             j[(i, 1)] = t[i];
//!         }
//!     }
//!     true
//! };
//! let bounds = Bounds::new(Vector2::new(f64::NEG_INFINITY, 0.0), Vector2::new(f64::INFINITY, 1.9))?;
//! let mut solver = LevenbergMarquardt::<2, 5>::with_bounds(SolverSettings::with_loss(Loss::Cauchy(0.5)), bounds);
//! let mut x = Vector2::zeros();
//! let report = solver.solve(&mut line, &mut x);
//! assert!(report.converged());
//! assert_eq!(x[1], 1.9); // on its bound
//! let weights = solver.weights().ok_or("no weights")?;
//! assert!(weights[3] < 0.01); // the outlier
//! let covariance = solver.covariance().ok_or("rank-deficient")?;
//! # let _ = covariance;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bounds;
pub mod covariance;
pub mod eigen;
pub mod lm;
pub mod loss;
pub mod problem;
pub mod report;
pub mod settings;

pub use bounds::{Bounds, BoundsError};
pub use covariance::{
    covariance_analysis, covariance_analysis_from, information_matrix, CovarianceAnalysis,
    DEFAULT_RANK_TOLERANCE,
};
pub use eigen::{symmetric_eigen, symmetric_eigen_from};
pub use lm::LevenbergMarquardt;
pub use loss::Loss;
pub use problem::{Kinks, LeastSquaresProblem, MAX_KINKS};
pub use report::{SolveReport, SolveStatus};
pub use settings::{Method, SolverSettings};
