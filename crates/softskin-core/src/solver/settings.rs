//! Settings of the least-squares solver: method, loss, stopping tests and
//! damping.

use super::loss::Loss;
use crate::error::InvalidSetting;

/// How a step is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// Levenberg-Marquardt: `(JᵀJ + mu D) h = -g` with the per-parameter
    /// damping `D = diag(JᵀJ)` (clamped to
    /// `[min_diagonal, max_diagonal]`), a gain-ratio test and Nielsen's
    /// update of `mu`.
    #[default]
    LevenbergMarquardt,
    /// Gauss-Newton: the undamped step `JᵀJ h = -g`, shortened by halving
    /// until the projected Armijo condition holds. Fast on well-posed,
    /// small-residual problems; stops with
    /// [`SolveStatus::Singular`](super::SolveStatus::Singular) when `JᵀJ` (reduced to
    /// the free parameters) is not positive definite.
    GaussNewton,
}

/// Settings of [`LevenbergMarquardt`](super::LevenbergMarquardt).
///
/// The stopping tests, in the order they are checked:
/// * `cost <= cost_threshold` ([`SolveStatus::CostThreshold`](super::SolveStatus::CostThreshold)),
/// * `max_i |pg_i| <= gradient_tolerance`, `pg` the projected gradient of the
///   robust cost ([`SolveStatus::GradientTolerance`](super::SolveStatus::GradientTolerance)),
///   these two at the start and after every accepted step;
/// * `|dx| <= step_tolerance (|x| + step_tolerance)` (Euclidean norms) for
///   the proposed (projected) step, before it is evaluated
///   ([`SolveStatus::StepTolerance`](super::SolveStatus::StepTolerance));
/// * `|cost_old - cost_new| <= cost_change_tolerance * cost_old` after an
///   accepted step ([`SolveStatus::CostChange`](super::SolveStatus::CostChange));
/// * `max_iterations` steps tried, accepted or not
///   ([`SolveStatus::MaxIterations`](super::SolveStatus::MaxIterations)).
///
/// A tolerance of 0 disables its test.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SolverSettings {
    /// Levenberg-Marquardt or Gauss-Newton.
    pub method: Method,
    /// Robust loss applied to every residual.
    pub loss: Loss,
    /// Iteration budget (steps tried, accepted or rejected).
    pub max_iterations: u32,
    /// Absolute tolerance on the max-norm of the projected gradient (cost
    /// units per parameter unit). `>= 0`.
    pub gradient_tolerance: f64,
    /// Relative tolerance on the step length. `>= 0`.
    pub step_tolerance: f64,
    /// Relative tolerance on the decrease of the cost. `>= 0`.
    pub cost_change_tolerance: f64,
    /// Converged as soon as the cost falls to this value (a perfect fit).
    pub cost_threshold: f64,
    /// Initial damping `mu` (Levenberg-Marquardt), relative to `diag(JᵀJ)`.
    pub initial_mu: f64,
    /// Floor of `mu` (`0 < min_mu <= initial_mu`).
    pub min_mu: f64,
    /// Ceiling of `mu`: when rejections push `mu` above it the solve stops
    /// with [`SolveStatus::NoProgress`](super::SolveStatus::NoProgress).
    pub max_mu: f64,
    /// Floor of the damping diagonal, so that a parameter with a zero
    /// column of `J` is still damped (`> 0`).
    pub min_diagonal: f64,
    /// Ceiling of the damping diagonal (`>= min_diagonal`).
    pub max_diagonal: f64,
    /// Gauss-Newton: step halvings tried before
    /// [`SolveStatus::NoProgress`](super::SolveStatus::NoProgress).
    pub max_backtracks: u32,
    /// The loss applies to residuals `0..robust_residuals`; the others are
    /// plain squares (e.g. the priors of an estimator, behind its robust
    /// measurement rows). Default: all.
    pub robust_residuals: usize,
    /// Evaluate trial points with their Jacobian, so an accepted step needs
    /// no second evaluation. Worth it when the Jacobian costs little more
    /// than the residuals (dual numbers), not when it costs many times more.
    pub eager_jacobian: bool,
    /// Converged (as [`SolveStatus::CostChange`](super::SolveStatus::CostChange)) when the quadratic model
    /// predicts a decrease of the cost below this (absolute, cost units)
    /// for the next step. 0 (default): off. For a cost in units of the
    /// measurement variance (an estimator), 1e-12 says that no step can
    /// move the state by more than ~1e-6 of its uncertainty.
    pub min_predicted_decrease: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            method: Method::LevenbergMarquardt,
            loss: Loss::Trivial,
            max_iterations: 100,
            gradient_tolerance: 1e-10,
            step_tolerance: 1e-10,
            cost_change_tolerance: 1e-12,
            cost_threshold: 1e-30,
            initial_mu: 1e-4,
            min_mu: 1e-20,
            max_mu: 1e32,
            min_diagonal: 1e-6,
            max_diagonal: 1e32,
            max_backtracks: 30,
            robust_residuals: usize::MAX,
            eager_jacobian: false,
            min_predicted_decrease: 0.0,
        }
    }
}

impl SolverSettings {
    /// Settings with everything default but the loss.
    #[inline]
    pub fn with_loss(loss: Loss) -> Self {
        Self {
            loss,
            ..Self::default()
        }
    }

    /// Settings with everything default but the method.
    #[inline]
    pub fn with_method(method: Method) -> Self {
        Self {
            method,
            ..Self::default()
        }
    }

    /// Checks every field: tolerances `>= 0`, threshold not NaN,
    /// `0 < min_mu <= initial_mu <= max_mu` finite,
    /// `0 < min_diagonal <= max_diagonal` finite, a valid loss. The error
    /// names the first field that is not admissible. A solve with invalid
    /// settings returns [`SolveStatus::InvalidSettings`](super::SolveStatus::InvalidSettings)
    /// at once.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        let tolerance = ">= 0 (not NaN)";
        // (admissible, field, requirement), in field order: the first
        // inadmissible one is named
        let checks = [
            (
                self.gradient_tolerance >= 0.0,
                "gradient_tolerance",
                tolerance,
            ),
            (self.step_tolerance >= 0.0, "step_tolerance", tolerance),
            (
                self.cost_change_tolerance >= 0.0,
                "cost_change_tolerance",
                tolerance,
            ),
            (!self.cost_threshold.is_nan(), "cost_threshold", "not NaN"),
            (self.min_mu > 0.0, "min_mu", "> 0"),
            (self.min_mu <= self.initial_mu, "initial_mu", ">= min_mu"),
            (
                self.initial_mu <= self.max_mu && self.max_mu.is_finite(),
                "max_mu",
                "finite and >= initial_mu",
            ),
            (self.min_diagonal > 0.0, "min_diagonal", "> 0"),
            (
                self.min_diagonal <= self.max_diagonal && self.max_diagonal.is_finite(),
                "max_diagonal",
                "finite and >= min_diagonal",
            ),
            (self.loss.is_valid(), "loss", "a finite scale > 0"),
        ];
        for (admissible, field, requirement) in checks {
            if !admissible {
                return Err(InvalidSetting { field, requirement });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid() {
        assert_eq!(SolverSettings::default().validate(), Ok(()));
        assert_eq!(
            SolverSettings::with_loss(Loss::Huber(1.0)).validate(),
            Ok(())
        );
        assert_eq!(
            SolverSettings::with_method(Method::GaussNewton).validate(),
            Ok(())
        );
    }

    #[test]
    fn invalid_fields_are_caught() {
        let d = SolverSettings::default();
        let field = |s: SolverSettings| s.validate().map_err(|e| e.field);
        assert_eq!(
            field(SolverSettings {
                gradient_tolerance: -1.0,
                ..d
            }),
            Err("gradient_tolerance")
        );
        assert_eq!(
            field(SolverSettings {
                step_tolerance: f64::NAN,
                ..d
            }),
            Err("step_tolerance")
        );
        assert_eq!(
            field(SolverSettings {
                cost_threshold: f64::NAN,
                ..d
            }),
            Err("cost_threshold")
        );
        assert_eq!(
            field(SolverSettings {
                initial_mu: 0.0,
                ..d
            }),
            Err("initial_mu")
        );
        assert_eq!(
            field(SolverSettings {
                initial_mu: 1e40,
                ..d
            }),
            Err("max_mu")
        );
        assert_eq!(
            field(SolverSettings {
                min_diagonal: 0.0,
                ..d
            }),
            Err("min_diagonal")
        );
        assert_eq!(
            field(SolverSettings {
                max_diagonal: f64::INFINITY,
                ..d
            }),
            Err("max_diagonal")
        );
        assert_eq!(
            field(SolverSettings {
                loss: Loss::Cauchy(0.0),
                ..d
            }),
            Err("loss")
        );
        let e = SolverSettings { min_mu: -1.0, ..d }.validate().unwrap_err();
        assert_eq!((e.field, e.requirement), ("min_mu", "> 0"));
    }
}
