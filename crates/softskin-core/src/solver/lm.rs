//! The solver: projected Levenberg-Marquardt (or Gauss-Newton) with an
//! active set, robust losses by reweighting, and an allocation-free
//! workspace.

use super::bounds::Bounds;
use super::covariance::{self, CovarianceAnalysis};
use super::problem::{Kinks, LeastSquaresProblem, MAX_KINKS};
use super::report::{SolveReport, SolveStatus};
use super::settings::{Method, SolverSettings};
use nalgebra::{Cholesky, SMatrix, SVector};

/// Sufficient-decrease constant of the Gauss-Newton line search.
const ARMIJO: f64 = 1e-4;

/// Gain ratio below which a step that crosses a kink is tried against the
/// step that stops on the kink (see `run_lm`).
const KINK_GAIN: f64 = 0.25;

/// A dense nonlinear least-squares solver for `N` parameters and `M`
/// residuals, with its settings, its bounds and its whole workspace inline:
/// [`solve`](Self::solve) allocates nothing.
///
/// After a solve the workspace describes the returned point (residuals,
/// robust weights, information matrix, gradient), read through the
/// accessors, which return `None` when the solve could not leave a
/// consistent state there (for example when the evaluation failed).
#[derive(Clone, Debug)]
pub struct LevenbergMarquardt<const N: usize, const M: usize> {
    /// Method, loss, tolerances and damping.
    pub settings: SolverSettings,
    /// The box `lower <= x <= upper` (unbounded by default).
    pub bounds: Bounds<N>,
    /// Residuals at `x`, as returned by the problem.
    residuals: SVector<f64, M>,
    /// Robust weights `rho'(r_i^2)` at `x`.
    weights: SVector<f64, M>,
    /// Reweighted residuals `sqrt(w_i) r_i`.
    scaled_residuals: SVector<f64, M>,
    /// Jacobian at `x`; after linearisation, the reweighted one (rows scaled
    /// by `sqrt(w_i)`).
    jacobian: SMatrix<f64, M, N>,
    /// `JᵀWJ`.
    information: SMatrix<f64, N, N>,
    /// Gradient of the robust cost, `JᵀW r`.
    gradient: SVector<f64, N>,
    /// The damped, reduced normal matrix.
    lhs: SMatrix<f64, N, N>,
    /// The step (right-hand side, then solution, then projected step).
    step: SVector<f64, N>,
    /// The trial point.
    candidate: SVector<f64, N>,
    /// Residuals at the trial point.
    candidate_residuals: SVector<f64, M>,
    /// Jacobian at the trial point (with `eager_jacobian`).
    candidate_jacobian: SMatrix<f64, M, N>,
    /// Parameters held fixed in the current step.
    active: [bool; N],
    /// Robust cost at `x`.
    cost: f64,
    /// True when the workspace describes the last returned point.
    valid: bool,
}

impl<const N: usize, const M: usize> Default for LevenbergMarquardt<N, M> {
    fn default() -> Self {
        Self::new(SolverSettings::default())
    }
}

impl<const N: usize, const M: usize> LevenbergMarquardt<N, M> {
    /// A solver with the given settings and no bounds.
    pub fn new(settings: SolverSettings) -> Self {
        Self::with_bounds(settings, Bounds::unbounded())
    }

    /// A solver with the given settings and box.
    pub fn with_bounds(settings: SolverSettings, bounds: Bounds<N>) -> Self {
        Self {
            settings,
            bounds,
            residuals: SVector::zeros(),
            weights: SVector::zeros(),
            scaled_residuals: SVector::zeros(),
            jacobian: SMatrix::zeros(),
            information: SMatrix::zeros(),
            gradient: SVector::zeros(),
            lhs: SMatrix::zeros(),
            step: SVector::zeros(),
            candidate: SVector::zeros(),
            candidate_residuals: SVector::zeros(),
            candidate_jacobian: SMatrix::zeros(),
            active: [false; N],
            cost: f64::NAN,
            valid: false,
        }
    }

    /// Minimises `1/2 sum_i rho(r_i(x)^2)` over the box, starting from `x`
    /// (projected onto the box first, see [`SolveReport::projected_start`]).
    ///
    /// On return `x` holds the solution if [`SolveReport::converged`], else the
    /// best feasible point found (the initial one if nothing was accepted).
    /// Allocates nothing.
    pub fn solve<P>(&mut self, problem: &mut P, x: &mut SVector<f64, N>) -> SolveReport
    where
        P: LeastSquaresProblem<N, M> + ?Sized,
    {
        self.valid = false;
        let mut report = SolveReport::new(SolveStatus::InvalidSettings);
        if self.settings.validate().is_err() {
            return report;
        }
        if !crate::math::all_finite(x) {
            report.status = SolveStatus::NonFinite;
            return report;
        }
        report.projected_start = self.bounds.project(x);
        report.evaluations += 1;
        report.jacobian_evaluations += 1;
        if !problem.evaluate(x, &mut self.residuals, Some(&mut self.jacobian)) {
            report.status = SolveStatus::EvaluationFailed;
            return report;
        }
        if !self.linearize() {
            report.status = SolveStatus::NonFinite;
            return report;
        }
        self.valid = true;
        report.initial_cost = self.cost;
        report.final_cost = self.cost;
        report.gradient_norm = self.projected_gradient_norm(x);
        report.status = match self.settings.method {
            Method::LevenbergMarquardt => self.run_lm(problem, x, &mut report),
            Method::GaussNewton => self.run_gn(problem, x, &mut report),
        };
        report
    }

    /// Levenberg-Marquardt iterations from a linearised `x`.
    fn run_lm<P>(
        &mut self,
        problem: &mut P,
        x: &mut SVector<f64, N>,
        report: &mut SolveReport,
    ) -> SolveStatus
    where
        P: LeastSquaresProblem<N, M> + ?Sized,
    {
        let s = self.settings;
        let mut mu = s.initial_mu;
        let mut nu = 2.0;
        report.mu = mu;
        if let Some(status) = self.converged_here(report) {
            return status;
        }
        loop {
            if report.iterations >= s.max_iterations {
                return SolveStatus::MaxIterations;
            }
            report.iterations += 1;
            // Gain ratio of the step; -inf marks a step that cannot be taken.
            let mut gain = f64::NEG_INFINITY;
            let mut decrease = f64::NAN;
            let mut kinked = false;
            if self.compute_step(x, Some(mu)) {
                let direction = self.step;
                self.project_step(x, 1.0);
                if self.step_is_small(x) {
                    return SolveStatus::StepTolerance;
                }
                let predicted = self.predicted_decrease();
                // The model itself promises less than the smallest decrease
                // worth having (see `SolverSettings::min_predicted_decrease`).
                if s.min_predicted_decrease > 0.0 && predicted <= s.min_predicted_decrease {
                    return SolveStatus::CostChange;
                }
                if let Some(d) = self.evaluate_candidate(problem, report) {
                    decrease = d;
                    if predicted > 0.0 {
                        gain = d / predicted;
                    }
                }
                // A poor step across a kink of the problem (rejected, or
                // accepted on a gain that says the smooth model does not
                // hold across it): try the step that stops on the kink, and
                // keep the better of the two. Its one-sided model may
                // promise nothing (x is off the kink): it is taken on its
                // measured decrease. (Kept only after a rejection, a crawl
                // along a kink's valley took hundreds of tiny one-sided
                // steps, each raising the damping the kink steps lowered.)
                if gain < KINK_GAIN {
                    let kinks = problem.kinks(x, &self.candidate);
                    if !kinks.is_empty() {
                        let plain = (gain > 0.0).then_some((
                            self.candidate,
                            self.step,
                            self.candidate_residuals,
                            self.candidate_jacobian,
                        ));
                        if self.kink_step(x, &direction, &kinks) {
                            // x is on the kink and stationary along it
                            if plain.is_none() && self.step_is_small(x) {
                                return SolveStatus::StepTolerance;
                            }
                            let predicted = self.predicted_decrease();
                            if let Some(d) = self.evaluate_candidate(problem, report) {
                                if d > 0.0 && (plain.is_none() || d > decrease) {
                                    decrease = d;
                                    gain = if predicted > 0.0 { d / predicted } else { 1.0 };
                                    kinked = true;
                                } else if plain.is_none()
                                    && s.min_predicted_decrease > 0.0
                                    && predicted <= s.min_predicted_decrease
                                    && -d <= s.min_predicted_decrease
                                {
                                    // x is on the kink: the one-sided steps
                                    // across it were rejected, and along it
                                    // neither the model nor the cost moves
                                    return SolveStatus::CostChange;
                                }
                            }
                        }
                        if let (false, Some((cand, step, res, jac))) = (kinked, plain) {
                            self.candidate = cand;
                            self.step = step;
                            self.candidate_residuals = res;
                            self.candidate_jacobian = jac;
                        }
                    }
                }
            }
            if gain > 0.0 {
                if let Some(status) = self.accept(problem, x, decrease, report) {
                    return status;
                }
                // along the kink nothing worth having is left
                if kinked && s.min_predicted_decrease > 0.0 && decrease <= s.min_predicted_decrease
                {
                    return SolveStatus::CostChange;
                }
                let t = 2.0 * gain - 1.0;
                mu = (mu * (1.0 / 3.0_f64).max(1.0 - t * t * t)).max(s.min_mu);
                nu = 2.0;
                report.mu = mu;
            } else {
                mu *= nu;
                nu *= 2.0;
                report.mu = mu;
                if mu > s.max_mu {
                    return SolveStatus::NoProgress;
                }
            }
        }
    }

    /// Gauss-Newton iterations with a projected backtracking line search.
    fn run_gn<P>(
        &mut self,
        problem: &mut P,
        x: &mut SVector<f64, N>,
        report: &mut SolveReport,
    ) -> SolveStatus
    where
        P: LeastSquaresProblem<N, M> + ?Sized,
    {
        let s = self.settings;
        report.mu = 0.0;
        if let Some(status) = self.converged_here(report) {
            return status;
        }
        loop {
            if report.iterations >= s.max_iterations {
                return SolveStatus::MaxIterations;
            }
            report.iterations += 1;
            if !self.compute_step(x, None) {
                return SolveStatus::Singular;
            }
            let direction = self.step;
            let mut t = 1.0;
            let mut accepted = None;
            for k in 0..=s.max_backtracks {
                self.step = direction;
                self.project_step(x, t);
                if k == 0 && self.step_is_small(x) {
                    return SolveStatus::StepTolerance;
                }
                let slope = self.gradient.dot(&self.step);
                if let Some(d) = self.evaluate_candidate(problem, report) {
                    if d > 0.0 && d >= -ARMIJO * slope {
                        accepted = Some(d);
                        break;
                    }
                }
                t *= 0.5;
            }
            let Some(decrease) = accepted else {
                return SolveStatus::NoProgress;
            };
            if let Some(status) = self.accept(problem, x, decrease, report) {
                return status;
            }
        }
    }

    /// Moves to the candidate (whose cost is lower by `decrease`),
    /// relinearises there and runs the stopping tests; `Some(status)` ends
    /// the solve.
    fn accept<P>(
        &mut self,
        problem: &mut P,
        x: &mut SVector<f64, N>,
        decrease: f64,
        report: &mut SolveReport,
    ) -> Option<SolveStatus>
    where
        P: LeastSquaresProblem<N, M> + ?Sized,
    {
        let old_cost = self.cost;
        *x = self.candidate;
        report.accepted_steps += 1;
        report.final_cost = old_cost - decrease;
        report.gradient_norm = f64::NAN;
        self.valid = false;
        if self.settings.eager_jacobian {
            self.residuals.copy_from(&self.candidate_residuals);
            self.jacobian.copy_from(&self.candidate_jacobian);
        } else {
            report.evaluations += 1;
            report.jacobian_evaluations += 1;
            if !problem.evaluate(x, &mut self.residuals, Some(&mut self.jacobian)) {
                return Some(SolveStatus::EvaluationFailed);
            }
        }
        if !self.linearize() {
            return Some(SolveStatus::NonFinite);
        }
        self.valid = true;
        report.final_cost = self.cost;
        report.gradient_norm = self.projected_gradient_norm(x);
        if let Some(status) = self.converged_here(report) {
            return Some(status);
        }
        if decrease <= self.settings.cost_change_tolerance * old_cost {
            return Some(SolveStatus::CostChange);
        }
        None
    }

    /// The point tests: cost threshold, then projected gradient.
    #[inline]
    fn converged_here(&self, report: &SolveReport) -> Option<SolveStatus> {
        if self.cost <= self.settings.cost_threshold {
            Some(SolveStatus::CostThreshold)
        } else if report.gradient_norm <= self.settings.gradient_tolerance {
            Some(SolveStatus::GradientTolerance)
        } else {
            None
        }
    }

    /// From raw residuals and Jacobian at `x`: robust weights, cost,
    /// reweighted Jacobian, `JᵀWJ` and the gradient. False if anything is
    /// not finite.
    fn linearize(&mut self) -> bool {
        if !crate::math::all_finite(&self.residuals) || !crate::math::all_finite(&self.jacobian) {
            return false;
        }
        let (loss, robust) = (self.settings.loss, self.settings.robust_residuals);
        let mut sum = 0.0;
        let rows = self
            .residuals
            .as_slice()
            .iter()
            .zip(self.weights.as_mut_slice().iter_mut())
            .zip(self.scaled_residuals.as_mut_slice().iter_mut());
        for (i, ((&r, w), sr)) in rows.enumerate() {
            let l = if i < robust {
                loss
            } else {
                super::Loss::Trivial
            };
            let (rho, weight) = l.evaluate(r * r);
            sum += rho;
            *w = weight;
            let scale = libm::sqrt(weight);
            *sr = scale * r;
            if scale != 1.0 {
                self.jacobian.row_mut(i).scale_mut(scale);
            }
        }
        self.cost = 0.5 * sum;
        self.jacobian
            .tr_mul_to(&self.jacobian, &mut self.information);
        self.jacobian
            .tr_mul_to(&self.scaled_residuals, &mut self.gradient);
        self.cost.is_finite()
            && crate::math::all_finite(&self.information)
            && crate::math::all_finite(&self.gradient)
    }

    /// Solves the reduced (and, with `mu`, damped) normal equations for the
    /// free parameters into `self.step`; held parameters get 0.
    ///
    /// The active set starts as the parameters on a bound whose descent
    /// direction points out of the box (and the fixed ones); a parameter on
    /// a bound whose step component would leave the box is then added and
    /// the system solved again, so the step moves no parameter that sits on
    /// a bound outward. False when the system is not positive definite.
    fn compute_step(&mut self, x: &SVector<f64, N>, mu: Option<f64>) -> bool {
        for (i, (a, (&xi, &gi))) in self
            .active
            .iter_mut()
            .zip(x.iter().zip(self.gradient.iter()))
            .enumerate()
        {
            *a = self.bounds.holds(i, xi, gi);
        }
        for _ in 0..=N {
            self.lhs.copy_from(&self.information);
            if let Some(mu) = mu {
                let (lo, hi) = (self.settings.min_diagonal, self.settings.max_diagonal);
                for i in 0..N {
                    let d = self.information[(i, i)];
                    self.lhs[(i, i)] += mu * d.max(lo).min(hi);
                }
            }
            self.step.copy_from(&self.gradient);
            self.step.neg_mut();
            for (i, &held) in self.active.iter().enumerate() {
                if held {
                    self.lhs.row_mut(i).fill(0.0);
                    self.lhs.column_mut(i).fill(0.0);
                    if let Some(d) = self.lhs.get_mut((i, i)) {
                        *d = 1.0;
                    }
                    if let Some(r) = self.step.get_mut(i) {
                        *r = 0.0;
                    }
                }
            }
            let Some(chol) = Cholesky::new(self.lhs) else {
                return false;
            };
            chol.solve_mut(&mut self.step);
            if !crate::math::all_finite(&self.step) {
                return false;
            }
            let mut grown = false;
            for (i, (a, (&xi, &hi))) in self
                .active
                .iter_mut()
                .zip(x.iter().zip(self.step.iter()))
                .enumerate()
            {
                if !*a && self.bounds.leaves(i, xi, hi) {
                    *a = true;
                    grown = true;
                }
            }
            if !grown {
                break;
            }
        }
        true
    }

    /// The damped step `direction` (from [`Self::compute_step`], whose
    /// reduced matrix `H` is still in `lhs`) corrected to stop on the kinks
    /// `c_i + a_i.h = 0`: `h = d - Y l`, `Y = H^-1 A^T`, `(A Y) l = A d + c`,
    /// the minimiser of the damped model on their intersection (held
    /// parameters stay put), then projected into the box. Where the kinks'
    /// planes are dependent, the first kinks that are not. False when no
    /// usable step results.
    fn kink_step(
        &mut self,
        x: &SVector<f64, N>,
        direction: &SVector<f64, N>,
        kinks: &Kinks<N>,
    ) -> bool {
        let Some(chol) = Cholesky::new(self.lhs) else {
            return false;
        };
        let mut a = [SVector::<f64, N>::zeros(); MAX_KINKS];
        let mut y = [SVector::<f64, N>::zeros(); MAX_KINKS];
        let n = kinks.len.min(MAX_KINKS);
        for i in 0..n {
            a[i] = kinks.grad[i];
            for (ai, &held) in a[i].iter_mut().zip(self.active.iter()) {
                if held {
                    *ai = 0.0;
                }
            }
            y[i] = chol.solve(&a[i]);
        }
        for k in (1..=n).rev() {
            // the first k kinks: (A Y) l = A d + c, padded to MAX_KINKS
            let mut s = SMatrix::<f64, MAX_KINKS, MAX_KINKS>::identity();
            let mut rhs = SVector::<f64, MAX_KINKS>::zeros();
            for i in 0..k {
                for j in 0..k {
                    s[(i, j)] = a[i].dot(&y[j]);
                }
                rhs[i] = a[i].dot(direction) + kinks.c[i];
            }
            let Some(l) = Cholesky::new(s).map(|c| c.solve(&rhs)) else {
                continue;
            };
            if !crate::math::all_finite(&l) {
                continue;
            }
            let mut step = *direction;
            for i in 0..k {
                step -= y[i] * l[i];
            }
            if !crate::math::all_finite(&step) {
                continue;
            }
            self.step = step;
            self.project_step(x, 1.0);
            return true;
        }
        false
    }

    /// `candidate = P(x + t step)`, then `step = candidate - x` (the step
    /// actually taken).
    #[inline]
    fn project_step(&mut self, x: &SVector<f64, N>, t: f64) {
        self.candidate = x + self.step * t;
        self.bounds.project(&mut self.candidate);
        self.step = self.candidate - x;
    }

    /// The step test `|dx| <= tol (|x| + tol)`.
    #[inline]
    fn step_is_small(&self, x: &SVector<f64, N>) -> bool {
        let tol = self.settings.step_tolerance;
        self.step.norm() <= tol * (x.norm() + tol)
    }

    /// Decrease of the robust cost predicted by the (undamped) quadratic
    /// model for `self.step`: `-(gᵀh + 1/2 hᵀ JᵀWJ h)`.
    #[inline]
    fn predicted_decrease(&self) -> f64 {
        let h = &self.step;
        -(self.gradient.dot(h) + 0.5 * h.dot(&(self.information * h)))
    }

    /// Residuals at the candidate and the decrease of the robust cost from
    /// `x` (see [`Loss::decrease`](super::Loss::decrease)); `None` if the
    /// evaluation fails or is not finite.
    fn evaluate_candidate<P>(&mut self, problem: &mut P, report: &mut SolveReport) -> Option<f64>
    where
        P: LeastSquaresProblem<N, M> + ?Sized,
    {
        report.evaluations += 1;
        let jacobian = if self.settings.eager_jacobian {
            report.jacobian_evaluations += 1;
            Some(&mut self.candidate_jacobian)
        } else {
            None
        };
        if !problem.evaluate(&self.candidate, &mut self.candidate_residuals, jacobian)
            || !crate::math::all_finite(&self.candidate_residuals)
        {
            return None;
        }
        let pairs = self.residuals.iter().zip(self.candidate_residuals.iter());
        let decrease = 0.5
            * pairs
                .enumerate()
                .map(|(i, (&r, &rn))| self.loss(i).decrease(r, rn))
                .sum::<f64>();
        decrease.is_finite().then_some(decrease)
    }

    /// The loss of residual `i` (see [`SolverSettings::robust_residuals`]).
    #[inline]
    fn loss(&self, i: usize) -> super::Loss {
        if i < self.settings.robust_residuals {
            self.settings.loss
        } else {
            super::Loss::Trivial
        }
    }

    /// Max-norm of the projected gradient at `x`.
    #[inline]
    fn projected_gradient_norm(&self, x: &SVector<f64, N>) -> f64 {
        self.bounds.projected_gradient(x, &self.gradient).amax()
    }

    /// Residuals at the returned point, as the problem gave them.
    #[inline]
    pub fn residuals(&self) -> Option<&SVector<f64, M>> {
        self.valid.then_some(&self.residuals)
    }

    /// Each residual's final robust weight `rho'(r_i^2)` at the returned
    /// point: 1 for an inlier (and always for [`Loss::Trivial`]), small for
    /// an outlier. A masked residual (0 with a zero Jacobian row) has
    /// weight 1.
    ///
    /// [`Loss::Trivial`]: super::Loss::Trivial
    #[inline]
    pub fn weights(&self) -> Option<&SVector<f64, M>> {
        self.valid.then_some(&self.weights)
    }

    /// The information matrix `JᵀWJ` at the returned point.
    #[inline]
    pub fn information(&self) -> Option<&SMatrix<f64, N, N>> {
        self.valid.then_some(&self.information)
    }

    /// The gradient `JᵀW r` of the robust cost at the returned point (not
    /// projected).
    #[inline]
    pub fn gradient(&self) -> Option<&SVector<f64, N>> {
        self.valid.then_some(&self.gradient)
    }

    /// The robust cost at the returned point.
    #[inline]
    pub fn cost(&self) -> Option<f64> {
        self.valid.then_some(self.cost)
    }

    /// The covariance `(JᵀWJ)^-1` at the returned point (see
    /// [`covariance::covariance`]); `None` if the workspace is not valid or
    /// the matrix is rank-deficient.
    #[inline]
    pub fn covariance(&self) -> Option<SMatrix<f64, N, N>> {
        self.information().and_then(covariance::covariance)
    }

    /// The eigen-analysis of `JᵀWJ` at the returned point (see
    /// [`covariance::covariance_analysis`]).
    #[inline]
    pub fn covariance_analysis(&self, rel_tol: f64) -> Option<CovarianceAnalysis<N>> {
        self.information()
            .and_then(|i| covariance::covariance_analysis(i, rel_tol))
    }
}
