//! Plain result types of a material fit: fitted parameters and the
//! solver's report.

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Its name, as the law's validation names it (`"yeoh.c1"`).
    pub name: &'static str,
    /// Its SI unit: `"Pa"` or `"-"` (dimensionless).
    pub unit: &'static str,
    /// The fitted value (in `unit`).
    pub value: f64,
    /// Its standard deviation (in `unit`), the square root of the
    /// covariance's diagonal; NaN when the data do not determine it.
    pub std: f64,
}

/// How the optimum was found, reported as it is.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverReport {
    /// `"linear least squares (SVD)"` for the laws linear in their
    /// constants (the exact optimum, no iterations), or `"Gauss-Newton with
    /// backtracking Armijo line search (argmin)"` for Ogden.
    pub method: &'static str,
    /// What stopped the solver, in words (argmin's termination reason, or
    /// the error that ended the run).
    pub status: String,
    /// True only when the solver's own criterion was met and the
    /// Gauss-Newton step at the final point is below
    /// `FitSettings::step_tolerance` (scaled parameters); always true for
    /// a full-rank linear solve.
    pub converged: bool,
    /// Gauss-Newton iterations of the run kept (0 for a linear solve).
    pub iterations: u64,
    /// Final cost: `sum ((f - y)/sigma)^2` (dimensionless) when the curves
    /// give sigma, else `sum (f - y)^2` (Pa^2).
    pub cost: f64,
    /// Largest Gauss-Newton step component (scaled parameters,
    /// dimensionless) that remained at the final point (0 for a linear
    /// solve).
    pub final_step: f64,
    /// Starting points tried (Ogden: the best exponent sets of a grid
    /// search; 1 for a linear solve).
    pub starts: usize,
}
