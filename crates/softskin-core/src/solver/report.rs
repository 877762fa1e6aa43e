//! The outcome of a solve.

/// How a solve ended. The first four are convergence; the others are not,
/// and then `x` holds the best (lowest-cost, feasible) point found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum SolveStatus {
    /// Converged: the max-norm of the projected gradient fell to
    /// `gradient_tolerance`.
    GradientTolerance,
    /// Converged: the proposed step was shorter than
    /// `step_tolerance (|x| + step_tolerance)`.
    StepTolerance,
    /// Converged: an accepted step changed the cost by at most
    /// `cost_change_tolerance * cost`.
    CostChange,
    /// Converged: the cost fell to `cost_threshold`.
    CostThreshold,
    /// Not converged: the iteration budget ran out.
    MaxIterations,
    /// Not converged: the problem could not be evaluated at the initial
    /// (projected) point, or its Jacobian could not be evaluated at an
    /// accepted point (`x` is then that point; its cost is known, its
    /// gradient is not).
    EvaluationFailed,
    /// Not converged: the initial point, or the residuals, Jacobian, cost
    /// or normal equations at an accepted point, are not finite.
    NonFinite,
    /// Not converged: Gauss-Newton met a normal matrix (reduced to the free
    /// parameters) that is not positive definite.
    Singular,
    /// Not converged: no acceptable step could be found (Levenberg-Marquardt:
    /// `mu` exceeded `max_mu`; Gauss-Newton: the line search ran out of
    /// halvings).
    NoProgress,
    /// Not converged: [`SolverSettings::validate`](super::SolverSettings::validate)
    /// failed; nothing was evaluated.
    InvalidSettings,
}

impl SolveStatus {
    /// True for the four convergence tests.
    #[inline]
    pub fn is_converged(self) -> bool {
        matches!(
            self,
            SolveStatus::GradientTolerance
                | SolveStatus::StepTolerance
                | SolveStatus::CostChange
                | SolveStatus::CostThreshold
        )
    }
}

/// The account of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SolveReport {
    /// How it ended.
    pub status: SolveStatus,
    /// Steps computed (Levenberg-Marquardt: accepted or rejected;
    /// Gauss-Newton: search directions).
    pub iterations: u32,
    /// Steps accepted.
    pub accepted_steps: u32,
    /// Calls to [`evaluate`](super::LeastSquaresProblem::evaluate) (each
    /// computes residuals).
    pub evaluations: u32,
    /// Those of the calls that also computed the Jacobian.
    pub jacobian_evaluations: u32,
    /// Robust cost `1/2 sum rho(r_i^2)` at the initial (projected) point;
    /// NaN if it could not be evaluated.
    pub initial_cost: f64,
    /// Robust cost at the returned point; NaN if unknown.
    pub final_cost: f64,
    /// Max-norm of the projected gradient of the robust cost at the
    /// returned point; NaN if unknown.
    pub gradient_norm: f64,
    /// Final damping `mu` (0 for Gauss-Newton).
    pub mu: f64,
    /// True when the initial point lay outside the bounds and was projected
    /// onto them before the first evaluation.
    pub projected_start: bool,
}

impl SolveReport {
    /// A report of a solve that has not started.
    #[inline]
    pub(crate) fn new(status: SolveStatus) -> Self {
        Self {
            status,
            iterations: 0,
            accepted_steps: 0,
            evaluations: 0,
            jacobian_evaluations: 0,
            initial_cost: f64::NAN,
            final_cost: f64::NAN,
            gradient_norm: f64::NAN,
            mu: f64::NAN,
            projected_start: false,
        }
    }

    /// True when the solve converged (on any of the four tests).
    #[inline]
    pub fn converged(&self) -> bool {
        self.status.is_converged()
    }
}
