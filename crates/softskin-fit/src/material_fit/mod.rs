//! Fits of incompressible hyperelastic laws to stress-stretch curves
//! (issue 8, "Fitting"): neo-Hookean, Mooney-Rivlin, Yeoh and Ogden (1 to
//! 4 terms, either convention) to any mix of uniaxial, equibiaxial and
//! planar tension data, with parameter uncertainty, a Drucker stability
//! check over the fitted range and extrapolation warnings.
//!
//! The laws and their nominal stresses are those of
//! `softskin_core::materials` (Yeoh in its `I1`-only form: seed 001 eq. 4
//! as corrected in `shared/spec/parameters.md`; Ogden as documented in
//! `softskin_core::materials::ogden`).
//!
//! Method (weighted least squares, `min sum ((P(l_k) - y_k) / sigma_k)^2`,
//! unit weights without sigma):
//!
//! - neo-Hookean, Mooney-Rivlin and Yeoh stresses are linear in their
//!   constants, so their fit is a linear least squares: solved directly
//!   (SVD of the column-normalised weighted design matrix), the exact
//!   optimum; argmin is not used for them.
//! - Ogden is linear in `mu_i` for fixed `alpha_i`: a grid search over the
//!   exponents with the moduli solved linearly gives the starts; argmin's
//!   Gauss-Newton with a backtracking Armijo line search refines all
//!   parameters (scaled by their start values, exact Jacobian) from the
//!   best [`FitSettings::ogden_starts`] starts; the converged run of lowest
//!   cost is kept, and [`SolverReport::converged`] says whether it
//!   converged.
//! - Covariance `(J^T W J)^-1` at the optimum (`W = diag(1/sigma^2)`);
//!   without sigma it is scaled by the residual variance `SSR / (N - p)`.
//!
//! One idea a file: [`curve`] (data and checks), [`law`] (which law,
//! parameter names), `linear` (the SVD solve), `ogden_fit` (the argmin
//! fit), `stats` (goodness of fit, covariance), [`checks`] (Drucker,
//! ranges), [`report`] (result types), [`error`].

pub mod checks;
pub mod curve;
pub mod error;
pub mod law;
mod linear;
mod ogden_fit;
pub mod report;
mod stats;

pub use checks::{drucker_check, DruckerCheck, FittedRange, UnstablePoint};
pub use curve::Curve;
pub use error::MaterialFitError;
pub use law::Law;
pub use linear::RANK_THRESHOLD;
pub use report::{Parameter, SolverReport};

use nalgebra::{DMatrix, DVector};
use softskin_core::materials::{Hyperelastic, Material, MaterialError, Mode, OgdenConvention};

/// The fit's settings; [`FitSettings::default`] suits laboratory curves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitSettings {
    /// Largest number of Gauss-Newton iterations of one Ogden run (`>= 1`).
    pub max_iters: u64,
    /// argmin's stopping tolerance on the change of the residual norm,
    /// relative to the start's (dimensionless, `> 0`).
    pub cost_tolerance: f64,
    /// Largest remaining Gauss-Newton step (scaled parameters,
    /// dimensionless, `> 0`) for a run to count as converged.
    pub step_tolerance: f64,
    /// Grid stretches per mode of the Drucker check (`>= 2`).
    pub drucker_points: usize,
    /// Ogden: the best exponent sets of the grid search refined by
    /// Gauss-Newton (`>= 1`).
    pub ogden_starts: usize,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            max_iters: 200,
            cost_tolerance: 1e-14,
            step_tolerance: 1e-6,
            drucker_points: 401,
            ogden_starts: 4,
        }
    }
}

impl FitSettings {
    /// Checks the settings; the error names the first bad field.
    pub fn validate(&self) -> Result<(), MaterialFitError> {
        let bad = |field: &str, expected, value| MaterialFitError::BadSetting {
            field: format!("settings.{field}"),
            expected,
            value,
        };
        if self.max_iters == 0 {
            return Err(bad("max_iters", "at least 1", 0.0));
        }
        if !(self.cost_tolerance.is_finite() && self.cost_tolerance > 0.0) {
            return Err(bad("cost_tolerance", "finite and > 0", self.cost_tolerance));
        }
        if !(self.step_tolerance.is_finite() && self.step_tolerance > 0.0) {
            return Err(bad("step_tolerance", "finite and > 0", self.step_tolerance));
        }
        if self.drucker_points < 2 {
            return Err(bad(
                "drucker_points",
                "at least 2",
                self.drucker_points as f64,
            ));
        }
        if self.ogden_starts == 0 {
            return Err(bad("ogden_starts", "at least 1", 0.0));
        }
        Ok(())
    }
}

/// A fitted law with its uncertainty, goodness of fit, solver report and
/// checks.
#[derive(Clone, Debug)]
pub struct FitResult {
    /// The law fitted.
    pub law: Law,
    /// The fitted law, usable like a preset (constants in Pa).
    pub material: Material,
    /// The fitted parameters, in [`Law::parameter_names`] order.
    pub parameters: Vec<Parameter>,
    /// Covariance of the parameters (products of their units, e.g. Pa^2),
    /// in the same order; NaN when the data do not determine them.
    pub covariance: DMatrix<f64>,
    /// Number of data points.
    pub points: usize,
    /// True when the curves gave sigma (covariance absolute), false when
    /// it is scaled by the residual variance.
    pub sigma_given: bool,
    /// Reduced chi-square (dimensionless) with sigma, or the residual
    /// variance `SSR / (N - p)` (Pa^2) without.
    pub residual_variance: f64,
    /// RMS of the residuals `P(l_k) - y_k` (Pa), unweighted.
    pub rms: f64,
    /// Coefficient of determination (weighted when sigma is given;
    /// dimensionless); NaN when the stresses have no spread.
    pub r2: f64,
    /// How the optimum was found.
    pub solver: SolverReport,
    /// Drucker stability over the fitted stretch range, every mode.
    pub drucker: DruckerCheck,
    /// The fitted stretch range of each mode with data.
    pub ranges: Vec<FittedRange>,
    /// Why the fitted constants fail the law's own validation (e.g. a
    /// negative Yeoh `C1`), or `None` when they pass.
    pub inadmissible: Option<MaterialError>,
    /// Everything the user should know before trusting the fit (not
    /// converged, inadmissible, unstable, parameters within 2 std of zero,
    /// modes without data).
    pub warnings: Vec<String>,
}

impl FitResult {
    /// The fitted values, in [`Law::parameter_names`] order (Pa or -).
    pub fn values(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value).collect()
    }

    /// The standard deviations, in the same order (Pa or -).
    pub fn std(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.std).collect()
    }

    /// The parameter called `name` (`"yeoh.c2"`), if the law has it.
    pub fn parameter(&self, name: &str) -> Option<&Parameter> {
        self.parameters.iter().find(|p| p.name == name)
    }

    /// `Ok` when stretch `l` (dimensionless) of `mode` lies inside the
    /// fitted data's range of that mode ([`FittedRange`], `l = 1`
    /// included); [`MaterialFitError::Extrapolation`] outside it,
    /// [`MaterialFitError::UnfittedMode`] for a mode without data.
    pub fn check_range(&self, mode: Mode, l: f64) -> Result<(), MaterialFitError> {
        checks::check_range(&self.ranges, mode, l)
    }

    /// The extrapolation warning for using the law at stretch `l` of
    /// `mode`, or `None` inside the fitted range.
    pub fn extrapolation_warning(&self, mode: Mode, l: f64) -> Option<String> {
        self.check_range(mode, l).err().map(|e| e.to_string())
    }

    /// The fitted law's nominal stress (Pa) of `mode` at stretch `l`, with
    /// its extrapolation warning (if any).
    pub fn stress(&self, mode: Mode, l: f64) -> Result<(f64, Option<String>), MaterialFitError> {
        let p = self.material.nominal_stress(mode, l)?;
        Ok((p, self.extrapolation_warning(mode, l)))
    }
}

/// The name of the linear solve in the [`SolverReport`].
const LINEAR_METHOD: &str = "linear least squares (SVD)";

/// Fits `law` to `curves` with the default settings.
pub fn fit_curves(law: Law, curves: &[Curve]) -> Result<FitResult, MaterialFitError> {
    fit(law, curves, &FitSettings::default())
}

/// Fits `law` to `curves` (see the module docs for the method). Bad input
/// (an empty list, mismatched lengths, a non-finite or non-positive
/// stretch or sigma, a non-finite stress, too few points, all stresses
/// zero, a bad setting) is an error naming the field; a singular design
/// of a linear law is [`MaterialFitError::NotIdentifiable`]. A fit that
/// did not converge, or whose law is inadmissible or unstable, is
/// returned with the fact in [`FitResult::solver`] and
/// [`FitResult::warnings`].
pub fn fit(
    law: Law,
    curves: &[Curve],
    settings: &FitSettings,
) -> Result<FitResult, MaterialFitError> {
    law.validate()?;
    settings.validate()?;
    let p = law.parameter_count();
    let pts = curve::points(curves, p)?;
    let n = pts.len();
    let (theta, solver, jw, internal) = match law {
        Law::Ogden { terms, .. } => {
            let (theta, report) = ogden_fit::fit(&pts, terms, settings);
            let jw = ogden_fit::jacobian(&pts, terms, &theta);
            let internal = Law::Ogden {
                terms,
                convention: OgdenConvention::Classic,
            };
            (theta, report, jw, internal)
        }
        _ => {
            let mut a = DMatrix::zeros(n, p);
            for k in 0..n {
                for j in 0..p {
                    let c = law::linear_column(law, j, pts.mode[k], pts.l[k]).unwrap_or(f64::NAN);
                    a[(k, j)] = pts.w[k] * c;
                }
            }
            let fac = linear::Factored::new(&a);
            if !fac.full_rank() {
                return Err(MaterialFitError::NotIdentifiable {
                    field: law.parameter_names().join(", "),
                    ratio: fac.ratio,
                    threshold: RANK_THRESHOLD,
                });
            }
            let b = DVector::from_iterator(n, (0..n).map(|k| pts.w[k] * pts.y[k]));
            let theta = fac.solve(&b).as_slice().to_vec();
            let report = SolverReport {
                method: LINEAR_METHOD,
                status: "exact optimum of the linear least squares".into(),
                converged: true,
                iterations: 0,
                cost: f64::NAN,
                final_step: 0.0,
                starts: 1,
            };
            (theta, report, a, law)
        }
    };
    let internal_material = internal.material(&theta);
    let f: Vec<f64> = (0..n)
        .map(|k| {
            internal_material
                .nominal_stress(pts.mode[k], pts.l[k])
                .unwrap_or(f64::NAN)
        })
        .collect();
    let st = stats::stats(&pts, &f, &jw);
    let mut solver = solver;
    solver.cost = st.cost;
    // Ogden in the Abaqus convention: mu_abq = mu_classic alpha / 2
    // (softskin_core::materials::ogden), covariance by the Jacobian of that map
    let (theta, covariance) = match law {
        Law::Ogden {
            terms,
            convention: OgdenConvention::Abaqus,
        } => {
            let mut t = DMatrix::identity(p, p);
            let mut out = theta.clone();
            for i in 0..terms {
                let (mu, a) = (theta[i], theta[terms + i]);
                out[i] = mu * a / 2.0;
                t[(i, i)] = a / 2.0;
                t[(i, terms + i)] = mu / 2.0;
            }
            let cov = &t * &st.covariance * t.transpose();
            (out, cov)
        }
        _ => (theta, st.covariance.clone()),
    };
    let material = law.material(&theta);
    let inadmissible = material.validate().err();
    let (lo, hi) = pts
        .l
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &l| (a.min(l), b.max(l)));
    let drucker = drucker_check(&material, [lo, hi], settings.drucker_points)?;
    let ranges = checks::fitted_ranges(curves);
    let parameters: Vec<Parameter> = law
        .parameter_names()
        .into_iter()
        .zip(law.parameter_units())
        .enumerate()
        .map(|(j, (name, unit))| Parameter {
            name,
            unit,
            value: theta[j],
            std: covariance[(j, j)].sqrt(),
        })
        .collect();
    let mut warnings = Vec::new();
    if !solver.converged {
        warnings.push(format!(
            "solver did not converge: {} after {} iterations (remaining step {:e})",
            solver.status, solver.iterations, solver.final_step
        ));
    }
    if let Some(e) = &inadmissible {
        warnings.push(format!("fitted constants are not admissible: {e}"));
    }
    for u in &drucker.unstable {
        warnings.push(format!(
            "Drucker unstable: {} tangent dP/dl = {:e} Pa <= 0 at stretch {} (checked {} to {})",
            u.mode.name(),
            u.tangent,
            u.stretch,
            drucker.range[0],
            drucker.range[1]
        ));
    }
    if !st.identifiable {
        warnings.push("the data do not determine every parameter: covariance is NaN".into());
    }
    for q in &parameters {
        if q.std.is_finite() && q.value.abs() < 2.0 * q.std {
            warnings.push(format!(
                "{} = {:e} {} is within 2 std ({:e}) of zero",
                q.name, q.value, q.unit, q.std
            ));
        }
    }
    for mode in Mode::ALL {
        if !ranges.iter().any(|r| r.mode == mode) {
            warnings.push(format!(
                "no {0} curve fitted: {0} stresses are predictions",
                mode.name()
            ));
        }
    }
    Ok(FitResult {
        law,
        material,
        parameters,
        covariance,
        points: n,
        sigma_given: pts.sigma_given,
        residual_variance: st.residual_variance,
        rms: st.rms,
        r2: st.r2,
        solver,
        drucker,
        ranges,
        inadmissible,
        warnings,
    })
}
