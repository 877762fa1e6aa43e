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
    /// [`SolveStatus::EvaluationFailed`](super::SolveStatus::EvaluationFailed).
    /// Non-finite outputs are treated the same way at trial points and as
    /// [`SolveStatus::NonFinite`](super::SolveStatus::NonFinite) at accepted points.
    fn evaluate(
        &mut self,
        x: &SVector<f64, N>,
        residuals: &mut SVector<f64, M>,
        jacobian: Option<&mut SMatrix<f64, M, N>>,
    ) -> bool;

    /// For a piecewise-smooth problem, whose residuals are continuous but
    /// whose Jacobian jumps across surfaces `c(x) = 0` (kinks): when a
    /// Levenberg-Marquardt step from `x` to `candidate` (both evaluated, `x`
    /// with its Jacobian) did poorly and crosses such surfaces (or starts
    /// on one), their linearisations at `x`, `(c(x), grad c(x))`. The
    /// solver then tries the step that stops on all of them, so that a
    /// minimum lying on a kink, or where kinks meet, is reached in a few
    /// steps instead of by ever smaller one-sided ones. Default: no kinks.
    fn kinks(&mut self, _x: &SVector<f64, N>, _candidate: &SVector<f64, N>) -> Kinks<N> {
        Kinks::NONE
    }
}

/// Most kinks one step stops on at once.
pub const MAX_KINKS: usize = 4;

/// The kinks a step crosses, each linearised at the step's start (see
/// [`LeastSquaresProblem::kinks`]): the step `h` stops on kink `i` where
/// `c[i] + grad[i] . h = 0`. The first `len` entries are used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinks<const N: usize> {
    /// Number of kinks.
    pub len: usize,
    /// `c_i(x)`, in the problem's units of `c`.
    pub c: [f64; MAX_KINKS],
    /// `grad c_i(x)` (units of `c` per unit of `x`).
    pub grad: [SVector<f64, N>; MAX_KINKS],
}

impl<const N: usize> Kinks<N> {
    /// No kink.
    pub const NONE: Self = Self {
        len: 0,
        c: [0.0; MAX_KINKS],
        grad: [SVector::from_array_storage(nalgebra::ArrayStorage([[0.0; N]; 1])); MAX_KINKS],
    };

    /// Adds a kink; false (and nothing added) when [`MAX_KINKS`] are held
    /// or `grad` is zero or not finite, or `c` is not finite.
    pub fn push(&mut self, c: f64, grad: SVector<f64, N>) -> bool {
        let usable =
            c.is_finite() && grad.iter().all(|v| v.is_finite()) && grad.iter().any(|v| *v != 0.0);
        if self.len >= MAX_KINKS || !usable {
            return false;
        }
        self.c[self.len] = c;
        self.grad[self.len] = grad;
        self.len += 1;
        true
    }

    /// True when there is no kink.
    pub fn is_empty(&self) -> bool {
        self.len == 0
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
