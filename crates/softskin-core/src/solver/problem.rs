//! The interface between a model and the solver: residuals and their
//! Jacobian at a point.

use nalgebra::{SMatrix, SVector};

/// A nonlinear least-squares problem with `N` parameters and `M` residuals:
/// minimise `F(x) = 1/2 sum_i rho(r_i(x)^2)` (see [`Loss`](super::Loss)).
///
/// # Weights and missing residuals
///
/// The solver has no weight vector of its own: the problem returns
/// **already-weighted** residuals `r_i = sqrt(w_i) (y_i - f_i(x))` (for a
/// measurement with standard deviation `sigma_i`, `sqrt(w_i) = 1/sigma_i`)
/// and the Jacobian of those weighted residuals. A residual with weight 0
/// (a missing sensor in an estimator with a fixed maximum of residuals) is
/// written as `0.0` with an all-zero Jacobian row: it then adds nothing to
/// the cost, the gradient or the normal equations, whatever the loss.
/// (Its robust weight, reported by
/// [`LevenbergMarquardt::weights`](super::LevenbergMarquardt::weights), is
/// `rho'(0) = 1`; the caller knows its own mask.)
///
/// # Evaluation protocol
///
/// The solver calls [`evaluate`](Self::evaluate) with `jacobian = None` at
/// trial points and with `Some` at points it has accepted (the initial
/// point and every accepted step; residuals are then recomputed as well).
/// Implementations must overwrite every entry they are given.
///
/// Closures `FnMut(&SVector<f64, N>, &mut SVector<f64, M>, Option<&mut
/// SMatrix<f64, M, N>>) -> bool` implement the trait (annotate the argument
/// types).
pub trait LeastSquaresProblem<const N: usize, const M: usize> {
    /// Writes the residuals at `x` and, when asked, their Jacobian
    /// `jacobian[(i, j)] = d r_i / d x_j`.
    ///
    /// Returns `false` when the model cannot be evaluated at `x` (for
    /// example `x` lies outside its domain). The solver treats that as a
    /// rejected step at a trial point; at the initial point it stops with
    /// [`Status::EvaluationFailed`](super::Status::EvaluationFailed).
    /// Non-finite outputs are treated the same way at trial points and as
    /// [`Status::NonFinite`](super::Status::NonFinite) at accepted points.
    fn evaluate(
        &mut self,
        x: &SVector<f64, N>,
        residuals: &mut SVector<f64, M>,
        jacobian: Option<&mut SMatrix<f64, M, N>>,
    ) -> bool;

    /// For a piecewise-smooth problem, whose residuals are continuous but
    /// whose Jacobian jumps across a surface `c(x) = 0` (a kink): when a
    /// Levenberg-Marquardt step from `x` to `candidate` (both evaluated, `x`
    /// with its Jacobian) was rejected and crosses such a surface, its
    /// linearisation at `x`, `(c(x), grad c(x))`. The solver then tries the
    /// step that stops on the surface, so that a minimum lying on a kink is
    /// reached in a few steps instead of by ever smaller one-sided ones.
    /// Default: no kinks.
    fn kink(
        &mut self,
        _x: &SVector<f64, N>,
        _candidate: &SVector<f64, N>,
    ) -> Option<(f64, SVector<f64, N>)> {
        None
    }
}

impl<F, const N: usize, const M: usize> LeastSquaresProblem<N, M> for F
where
    F: FnMut(&SVector<f64, N>, &mut SVector<f64, M>, Option<&mut SMatrix<f64, M, N>>) -> bool,
{
    #[inline]
    fn evaluate(
        &mut self,
        x: &SVector<f64, N>,
        residuals: &mut SVector<f64, M>,
        jacobian: Option<&mut SMatrix<f64, M, N>>,
    ) -> bool {
        self(x, residuals, jacobian)
    }
}
