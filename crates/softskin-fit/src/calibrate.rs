//! Calibration: the parameters of a model that best explain a dataset, by
//! Gauss-Newton with a backtracking (Armijo) line search (argmin), with
//! their covariance and an honest report of how the solve ended.
//!
//! The cost is `chi2 = sum r_i^2` over the whitened residuals of
//! [`crate::predict::residuals`] (markers and sensors divided by their noise):
//! with the right model and noise, `chi2` is about the number of rows. The
//! parameters move in the coordinates of [`Coordinates`] (logarithmic for
//! positive constants), and the Jacobian is by forward differences of
//! whole predictions (every sample re-solved; the columns in parallel).
//! A tiny ridge `(RIDGE z_j)^2` (a prior of 1000 e-folds on each
//! coordinate, negligible beside the data) keeps `JᵀJ` invertible when a
//! parameter is not seen at all; [`identify`](crate::identify) says which
//! are not before a fit is trusted.

use crate::dataset::Dataset;
use crate::error::FitError;
use crate::params::Coordinates;
use crate::predict::{residuals, Prediction};
use crate::sensor_faults::{fit_and_apply, FittedFault, SensorFault};
use crate::subject::{FitParam, Subject};
use argmin::core::{Executor, Jacobian, Operator, State, TerminationReason};
use argmin::solver::gaussnewton::GaussNewtonLS;
use argmin::solver::linesearch::{condition::ArmijoCondition, BacktrackingLineSearch};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use softskin_model::ModelFile;
use std::sync::Mutex;

/// Weight of the ridge rows (per unit of coordinate).
pub const RIDGE: f64 = 1e-3;

/// Whitened residual of a sample the model cannot solve (so that a line
/// search backs off such a step).
const FAILED_ROW: f64 = 1e3;

/// Settings of a calibration.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CalibrationSettings {
    /// Largest number of Gauss-Newton iterations.
    pub max_iterations: u64,
    /// Converged when the cost `|r|` changes by less than this between
    /// iterations (whitened units).
    pub cost_tolerance: f64,
    /// Forward-difference step in the coordinates.
    pub step: f64,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        CalibrationSettings {
            max_iterations: 30,
            cost_tolerance: 1e-4,
            step: 1e-6,
        }
    }
}

/// How a calibration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FitStatus {
    /// The cost stopped changing (argmin's `SolverConverged`).
    Converged,
    /// Nothing to fit: no free parameters; the model was evaluated.
    NothingToFit,
    /// The iteration limit came first: the values are the last iterate, not
    /// a minimum.
    MaxIterations,
    /// The solver stopped for another reason (named in the report).
    Stopped,
}

/// A fitted parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fitted {
    /// Its model-file name ([`FitParam::name`]: `body.youngs_modulus`, a
    /// chain's `segments[1].model.body.youngs_modulus`).
    pub name: String,
    /// Its units.
    pub units: String,
    /// Start value.
    pub start: f64,
    /// Fitted value.
    pub value: f64,
    /// Standard deviation (same units), from the covariance (0 on a bound,
    /// where the fit holds it).
    pub std: f64,
    /// The fit ended on an edge of the parameter's bounds
    /// ([`Param::bounds`](crate::params::Param::bounds)): the data push it
    /// out of its physical range.
    pub at_bound: bool,
}

/// A calibration's result, of a segment's model file (the default) or a
/// chain file ([`Subject`]).
#[derive(Clone, Debug)]
pub struct Calibration<S: Subject = ModelFile> {
    /// The model with the fitted values.
    pub model: S,
    /// The parameters, in order.
    pub params: Vec<S::Param>,
    /// Each parameter's start, value and standard deviation.
    pub fitted: Vec<Fitted>,
    /// How the solve ended.
    pub status: FitStatus,
    /// argmin's termination reason, in words.
    pub reason: String,
    /// Gauss-Newton iterations taken.
    pub iterations: u64,
    /// `chi2` at the start and at the end (whitened, dimensionless).
    pub chi2_start: f64,
    /// `chi2` at the fitted values.
    pub chi2: f64,
    /// Number of residual rows (data only).
    pub rows: usize,
    /// Covariance of the coordinates `z` (scaled by `max(1, chi2 / dof)`,
    /// so that a misfit widens it).
    pub covariance_z: DMatrix<f64>,
    /// The whitened Jacobian `d r / d z` at the fitted values (data rows).
    pub jacobian: DMatrix<f64>,
    /// The prediction at the fitted values, of every sample (with the
    /// faults' readings in place of the faulty sensors' lengths).
    pub prediction: Prediction,
    /// The sensor faults fitted with the model, on the fitted samples
    /// ([`calibrate_with_faults`]; empty otherwise).
    pub faults: Vec<FittedFault>,
}

/// The least-squares problem handed to argmin.
struct Problem<'a, S: Subject> {
    base: &'a S,
    coords: &'a Coordinates<S::Param>,
    faults: &'a [SensorFault],
    data: &'a Dataset,
    mask: Option<&'a [bool]>,
    step: f64,
    /// Factor on every row handed to argmin: `100 / max(100, |r_start|)`.
    /// argmin's Gauss-Newton line search takes `|r|` as the cost but
    /// `Jᵀr` (the gradient of `|r|^2 / 2`) as its slope, which scales the
    /// Armijo constant by `|r|`; capping `|r|` near 100 keeps that factor
    /// (and the cost tolerance, in these units) in range.
    scale: f64,
    cache: Mutex<Vec<(Vec<f64>, Vec<f64>)>>,
}

impl<S: Subject> Problem<'_, S> {
    /// Data residuals at `z`, or `None` where the model has no solution.
    fn data_residuals(&self, z: &[f64]) -> Option<Vec<f64>> {
        if let Ok(c) = self.cache.lock() {
            if let Some((_, r)) = c.iter().find(|(k, _)| k.as_slice() == z) {
                return Some(r.clone());
            }
        }
        let m = self.coords.apply(self.base, z).ok()?;
        let mut pred = m.predict(self.data).ok()?;
        fit_and_apply(self.faults, &m, &mut pred, self.data, self.mask);
        let r = residuals(&pred, self.data, self.mask);
        if let Ok(mut c) = self.cache.lock() {
            if c.len() >= 4 {
                c.remove(0);
            }
            c.push((z.to_vec(), r.clone()));
        }
        Some(r)
    }

    fn rows(&self) -> usize {
        let n = match self.mask {
            Some(m) => m.iter().filter(|&&b| b).count(),
            None => self.data.len(),
        };
        n * crate::predict::rows_per_sample(self.data)
    }

    /// Data rows then ridge rows.
    fn full(&self, z: &[f64]) -> Vec<f64> {
        let mut r = self
            .data_residuals(z)
            .unwrap_or_else(|| vec![FAILED_ROW; self.rows()]);
        // a prediction that came out non-finite (a model pushed past where
        // its numbers hold) is a failed row too, so that Gauss-Newton's
        // normal matrix stays finite and the line search backs off
        for x in &mut r {
            if !x.is_finite() {
                *x = FAILED_ROW;
            }
        }
        r.extend(z.iter().map(|&zj| RIDGE * zj));
        for x in &mut r {
            *x *= self.scale;
        }
        r
    }
}

impl<S: Subject> Operator for Problem<'_, S> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, z: &DVector<f64>) -> Result<DVector<f64>, argmin::core::Error> {
        Ok(DVector::from_vec(self.full(z.as_slice())))
    }
}

impl<S: Subject> Jacobian for Problem<'_, S> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, z: &DVector<f64>) -> Result<DMatrix<f64>, argmin::core::Error> {
        let z0 = z.as_slice().to_vec();
        let r0 = self.full(&z0);
        let cols: Vec<Vec<f64>> = (0..z0.len())
            .into_par_iter()
            .map(|j| {
                // forward difference; where the model has no solution one
                // step ahead (its rows would jump to FAILED_ROW and make a
                // derivative of 1e9, and Gauss-Newton's normal matrix
                // singular: issue 15), the backward one; where neither side
                // solves, no data derivative at all (the ridge row keeps
                // the column invertible)
                let mut ahead = z0.clone();
                ahead[j] += self.step;
                let mut behind = z0.clone();
                behind[j] -= self.step;
                let (a, b) = if self.data_residuals(&ahead).is_some() {
                    (self.full(&ahead), r0.clone())
                } else if self.data_residuals(&behind).is_some() {
                    (r0.clone(), self.full(&behind))
                } else {
                    let mut col = vec![0.0; r0.len()];
                    if let Some(x) = col.get_mut(self.rows() + j) {
                        *x = RIDGE * self.scale;
                    }
                    return col;
                };
                a.iter()
                    .zip(b.iter())
                    .map(|(a, b)| (a - b) / self.step)
                    .collect()
            })
            .collect();
        Ok(DMatrix::from_fn(r0.len(), z0.len(), |i, j| cols[j][i]))
    }
}

/// Fits `params` of `model` to the samples of `data` where `mask` is true
/// (all when `None`), from their values in `model` (a segment's model
/// file or a chain file, [`Subject`]).
///
/// Returns the fitted model, values with standard deviations, the
/// covariance, the whitened Jacobian (for identifiability), and the
/// status: a fit that ran out of iterations says so. With no parameters
/// the model is only evaluated ([`FitStatus::NothingToFit`]). An error
/// where the starting model cannot predict the data at all.
pub fn calibrate<S: Subject>(
    model: &S,
    params: &[S::Param],
    data: &Dataset,
    mask: Option<&[bool]>,
    settings: &CalibrationSettings,
) -> Result<Calibration<S>, FitError> {
    calibrate_with_faults(model, params, &[], data, mask, settings)
}

/// [`calibrate`] with sensor faults: each fault of `faults` is fitted in
/// closed form on the fitted samples at every prediction, so that the
/// model's parameters are fitted to the faulty readings explained
/// ([`crate::sensor_faults`]); the fitted faults are in
/// [`Calibration::faults`].
pub fn calibrate_with_faults<S: Subject>(
    model: &S,
    params: &[S::Param],
    faults: &[SensorFault],
    data: &Dataset,
    mask: Option<&[bool]>,
    settings: &CalibrationSettings,
) -> Result<Calibration<S>, FitError> {
    let coords = Coordinates::new(model, params)?;
    let mut pred0 = model.predict(data)?;
    let faults0 = fit_and_apply(faults, model, &mut pred0, data, mask);
    let r0 = residuals(&pred0, data, mask);
    let chi2_start: f64 = r0.iter().map(|x| x * x).sum();
    let rows = r0.len();
    if params.is_empty() {
        return Ok(Calibration {
            model: model.clone(),
            params: vec![],
            fitted: vec![],
            status: FitStatus::NothingToFit,
            reason: "no free parameters".into(),
            iterations: 0,
            chi2_start,
            chi2: chi2_start,
            rows,
            covariance_z: DMatrix::zeros(0, 0),
            jacobian: DMatrix::zeros(rows, 0),
            prediction: pred0,
            faults: faults0,
        });
    }
    let problem = Problem {
        base: model,
        coords: &coords,
        faults,
        data,
        mask,
        step: settings.step,
        scale: 100.0 / chi2_start.sqrt().max(100.0),
        cache: Mutex::new(Vec::new()),
    };
    let armijo = ArmijoCondition::new(1e-4).map_err(|e| FitError::Solver(e.to_string()))?;
    let search = BacktrackingLineSearch::new(armijo)
        .rho(0.5)
        .map_err(|e| FitError::Solver(e.to_string()))?;
    let solver = GaussNewtonLS::new(search)
        .with_tolerance(settings.cost_tolerance)
        .map_err(|e| FitError::Solver(e.to_string()))?;
    let z0 = DVector::zeros(params.len());
    let res = Executor::new(problem, solver)
        .configure(|s| s.param(z0).max_iters(settings.max_iterations))
        .run()
        .map_err(|e| FitError::Solver(e.to_string()))?;
    let state = res.state();
    let iterations = state.get_iter();
    let (status, reason) = match state.get_termination_reason() {
        Some(TerminationReason::SolverConverged) => (FitStatus::Converged, "cost converged".into()),
        Some(TerminationReason::MaxItersReached) => {
            (FitStatus::MaxIterations, "iteration limit reached".into())
        }
        Some(r) => (FitStatus::Stopped, format!("{r:?}")),
        None => (FitStatus::Stopped, "no termination reason".into()),
    };
    let z = state
        .get_best_param()
        .or(state.get_param())
        .cloned()
        .ok_or_else(|| FitError::Solver("argmin returned no parameters".into()))?;
    let fitted_model = coords.apply(model, z.as_slice())?;
    let mut prediction = fitted_model.predict(data)?;
    let fitted_faults = fit_and_apply(faults, &fitted_model, &mut prediction, data, mask);
    let r = residuals(&prediction, data, mask);
    let chi2: f64 = r.iter().map(|x| x * x).sum();
    let problem = res
        .problem
        .problem
        .as_ref()
        .ok_or_else(|| FitError::Solver("argmin kept the problem".into()))?;
    let j_full = problem
        .jacobian(&z)
        .map_err(|e| FitError::Solver(e.to_string()))?;
    let jacobian = j_full.rows(0, rows).into_owned() / problem.scale;
    let info = jacobian.transpose() * &jacobian;
    let dof = rows.saturating_sub(params.len()).max(1) as f64;
    let inflate = (chi2 / dof).max(1.0);
    let p = params.len();
    let covariance_z =
        match (info.clone() + DMatrix::identity(p, p) * (RIDGE * RIDGE)).try_inverse() {
            Some(c) => c * inflate,
            None => DMatrix::from_element(p, p, f64::INFINITY),
        };
    let fitted = params
        .iter()
        .enumerate()
        .map(|(j, prm)| Fitted {
            name: prm.name(),
            units: prm.units().into(),
            start: coords.start[j],
            value: coords.value(j, z[j]),
            std: coords.derivative(j, z[j]).abs() * covariance_z[(j, j)].max(0.0).sqrt(),
            at_bound: coords.at_bound(j, z[j]),
        })
        .collect();
    Ok(Calibration {
        model: fitted_model,
        params: params.to_vec(),
        fitted,
        status,
        reason,
        iterations,
        chi2_start,
        chi2,
        rows,
        covariance_z,
        jacobian,
        prediction,
        faults: fitted_faults,
    })
}
