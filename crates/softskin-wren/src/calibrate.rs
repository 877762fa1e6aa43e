//! Seed 002 section IV.C: calibration of the identifiable material
//! parameters by Levenberg-Marquardt, their covariance, and the model's
//! errors on verification measurements.
//!
//! # Procedure
//!
//! 1. **Identifiability** at the nominal parameters (Table I): the
//!    identification Jacobian of all calibration measurements
//!    ([`crate::measure::xi_jacobian`], ramp measurement model), scaled and
//!    reduced by [`crate::identify::identifiability`] (default
//!    [`Scaling::paper`], eq. 19's `dxi` with `dE = 75 MPa`, `dnu = 0.1`,
//!    threshold 1: a parameter is kept when a change of `dxi_j` moves the
//!    measurements by more than one accuracy unit). The paper finds
//!    `E_tb`, `G_tb`; the others are **not fitted**, held at their nominal
//!    values and reported as unidentifiable.
//! 2. **Least squares** on the identifiable parameters:
//!    `min 1/2 sum_i ((m_model,i(xi) - m_i) / sigma_i)^2`, `sigma` the
//!    measurement accuracies of eq. 17 (`20 um`, `0.5 deg`), solved by
//!    [`softskin_core::solver::LevenbergMarquardt`] in the scaled
//!    parameters `x_j = xi_j / xi_nominal_j` (all six; the unidentifiable
//!    ones are held by bounds `lower = upper = 1`, the free ones bounded to
//!    `[0.01, 100]` times nominal, Poisson ratios to `(-1, 0.5]`). The
//!    Jacobian is central differences of the model (step `1e-4` in `x`).
//!    The residual vector has the fixed length [`MAX_RESIDUALS`]; unused
//!    slots are zero with zero Jacobian rows (the solver's convention for
//!    missing residuals).
//! 3. **Covariance** of the fitted parameters: `(J^T J)^-1` of the
//!    whitened Jacobian at the solution restricted to the fitted columns,
//!    mapped back to `xi` units (`Pa^2`, ...). It is the covariance if the
//!    measurement noise has standard deviations `sigma`; with other noise,
//!    scale it by [`ShellCalibration::reduced_chi2`].
//!
//! The solver's [`SolveReport`] (status, iterations, final cost) is returned
//! as is: a run that did not converge says so.
//!
//! # Synthetic measurements
//!
//! [`synthesize`] evaluates the model at given "true" parameters and adds
//! Gaussian noise from a seeded SplitMix64 generator (Box-Muller), so the
//! calibration can be tested where the truth is known.
//!
//! Units: Pa, m, rad.

use crate::chamber::Materials;
use crate::identify::{identifiability, Scaling, ShellIdentifiability, NXI};
use crate::measure::{actuator_outputs, ramp_outputs, xi_jacobian, MeasuredActuator};
use crate::shell::ShellSettings;
use crate::WrenError;
use nalgebra::{SMatrix, SVector};
use softskin_core::random::SplitMix64;
use softskin_core::solver::{self, Bounds, LevenbergMarquardt, SolveReport};

/// The largest number of residuals (two per pressure, all actuators) one
/// calibration takes.
pub const MAX_RESIDUALS: usize = 128;

/// Finite-difference step of the calibration Jacobian, in scaled
/// parameters (relative).
pub const JACOBIAN_STEP: f64 = 1e-4;

/// One actuator's measurements.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The actuator (design and pressures).
    pub actuator: MeasuredActuator,
    /// `u_z(P_1), phi_z(P_1), u_z(P_2), ...` (m, rad), two per pressure.
    pub values: Vec<f64>,
}

/// Settings of [`calibrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellCalibrationSettings {
    /// The finite-difference model's settings (its pressure is ignored),
    /// the reading of eqs. 9-10 included (default the printed one; see
    /// [`crate::shell::Reading::settings`]).
    pub shell: ShellSettings,
    /// Column scales of the identifiability analysis and the measurement
    /// accuracies `sigma` (which also weight the least squares).
    pub scaling: Scaling,
    /// Identifiability threshold on the scaled singular values.
    pub threshold: f64,
    /// The Levenberg-Marquardt settings.
    pub solver: solver::SolverSettings,
}

impl Default for ShellCalibrationSettings {
    /// `I = 200, J = 21`; [`Scaling::paper`], threshold 1; LM with 50
    /// iterations, relative cost change `1e-10`, step `1e-8`, gradient `1e-8`.
    fn default() -> Self {
        Self {
            shell: ShellSettings::default(),
            scaling: Scaling::paper(),
            threshold: 1.0,
            solver: solver::SolverSettings {
                max_iterations: 50,
                cost_change_tolerance: 1e-10,
                step_tolerance: 1e-8,
                gradient_tolerance: 1e-8,
                ..solver::SolverSettings::default()
            },
        }
    }
}

/// Result of [`calibrate`].
#[derive(Clone, Debug, PartialEq)]
pub struct ShellCalibration {
    /// The starting (nominal) parameters.
    pub nominal: Materials,
    /// The calibrated parameters (unfitted ones equal to nominal).
    pub estimate: Materials,
    /// The identifiability analysis at the nominal parameters.
    pub identifiability: ShellIdentifiability,
    /// Which parameters were fitted (`xi` order) = the identifiable ones.
    pub fitted: [bool; NXI],
    /// Standard deviations of the fitted parameters (`xi` units); NaN for
    /// the unfitted ones.
    pub std_dev: [f64; NXI],
    /// Covariance of `xi` (row-major, `xi` units); zero rows and columns
    /// for the unfitted parameters; all NaN if the fitted block is singular.
    pub covariance: [[f64; NXI]; NXI],
    /// The solver's account: status, iterations, initial and final cost
    /// (`1/2 sum (r/sigma)^2`).
    pub report: SolveReport,
    /// Number of residuals used.
    pub residuals: usize,
    /// `2 final_cost / (residuals - fitted)`: about 1 when the noise has
    /// standard deviations `sigma` and the model fits.
    pub reduced_chi2: f64,
}

impl ShellCalibration {
    /// True when the solver converged.
    pub fn converged(&self) -> bool {
        self.report.status.is_converged()
    }
}

fn check_measured(measured: &[Measured]) -> Result<usize, WrenError> {
    if measured.is_empty() {
        return Err(WrenError::Invalid {
            field: "measured",
            value: 0.0,
            reason: "at least one actuator is needed",
        });
    }
    let mut total = 0;
    for m in measured {
        let want = m.actuator.measurement_count();
        if m.values.len() != want {
            return Err(WrenError::Invalid {
                field: "measured.values",
                value: m.values.len() as f64,
                reason: "need two values (u_z, phi_z) per pressure",
            });
        }
        if let Some(v) = m.values.iter().find(|v| !v.is_finite()) {
            return Err(WrenError::Invalid {
                field: "measured.values",
                value: *v,
                reason: "measurements must be finite",
            });
        }
        total += want;
    }
    if total > MAX_RESIDUALS {
        return Err(WrenError::Invalid {
            field: "measured",
            value: total as f64,
            reason: "more residuals than MAX_RESIDUALS (128)",
        });
    }
    Ok(total)
}

/// Inverts a small symmetric positive-definite matrix (Gauss-Jordan with
/// partial pivoting); `None` if singular.
fn invert(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut row = r.clone();
            row.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            row
        })
        .collect();
    let scale = a
        .iter()
        .flatten()
        .fold(0.0_f64, |s, x| s.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    for c in 0..n {
        let p = (c..n).max_by(|&x, &y| m[x][c].abs().total_cmp(&m[y][c].abs()))?;
        if m[p][c].abs() <= 1e-14 * scale {
            return None;
        }
        m.swap(c, p);
        let d = m[c][c];
        for v in m[c].iter_mut() {
            *v /= d;
        }
        let pivot = m[c].clone();
        for (r, row) in m.iter_mut().enumerate() {
            let f = row[c];
            if r != c && f != 0.0 {
                for (x, p) in row.iter_mut().zip(&pivot) {
                    *x -= f * p;
                }
            }
        }
    }
    Some(m.into_iter().map(|r| r[n..].to_vec()).collect())
}

/// Calibrates the identifiable parameters of `nominal` on the measurements
/// (module docs).
pub fn calibrate(
    measured: &[Measured],
    nominal: &Materials,
    settings: &ShellCalibrationSettings,
) -> Result<ShellCalibration, WrenError> {
    let nres = check_measured(measured)?;
    nominal.validate()?;
    let sigma = [settings.scaling.du_z, settings.scaling.dphi_z];
    // 1. identifiability at the nominal parameters
    let mut jacs = Vec::with_capacity(measured.len());
    for m in measured {
        jacs.push(xi_jacobian(&m.actuator, nominal, &settings.shell)?);
    }
    let ident = identifiability(&jacs, &settings.scaling, settings.threshold)?;
    let fitted = ident.identifiable;

    // 2. least squares in x = xi / xi0
    let xi0 = nominal.to_array();
    let mut lower = SVector::<f64, NXI>::repeat(1.0);
    let mut upper = SVector::<f64, NXI>::repeat(1.0);
    for j in 0..NXI {
        if fitted[j] {
            if j >= 4 {
                // Poisson ratio in (-1, 0.5]
                let (lo, hi) = ((-1.0 + 1e-6) / xi0[j], 0.5 / xi0[j]);
                lower[j] = lo.min(hi);
                upper[j] = lo.max(hi);
            } else {
                lower[j] = 0.01;
                upper[j] = 100.0;
            }
        }
    }
    let bounds = Bounds::new(lower, upper).map_err(|_| WrenError::Invalid {
        field: "nominal",
        value: f64::NAN,
        reason: "no admissible parameter box around the nominal values",
    })?;
    let materials_at = |x: &SVector<f64, NXI>| {
        let mut xi = xi0;
        for j in 0..NXI {
            xi[j] *= x[j];
        }
        Materials::from_array(xi)
    };
    let model = |x: &SVector<f64, NXI>| -> Option<Vec<f64>> {
        let m = materials_at(x);
        m.validate().ok()?;
        let mut out = Vec::with_capacity(nres);
        for me in measured {
            let o = ramp_outputs(
                &me.actuator.design,
                &m,
                &settings.shell,
                &me.actuator.pressures,
            )
            .ok()?;
            for (i, (a, b)) in o.iter().zip(&me.values).enumerate() {
                out.push((a - b) / sigma[i % 2]);
            }
        }
        Some(out)
    };
    let mut problem = |x: &SVector<f64, NXI>,
                       r: &mut SVector<f64, MAX_RESIDUALS>,
                       jac: Option<&mut SMatrix<f64, MAX_RESIDUALS, NXI>>|
     -> bool {
        let Some(r0) = model(x) else {
            return false;
        };
        r.fill(0.0);
        for (i, v) in r0.iter().enumerate() {
            r[i] = *v;
        }
        if let Some(jac) = jac {
            jac.fill(0.0);
            for j in 0..NXI {
                if !fitted[j] {
                    continue;
                }
                let h = JACOBIAN_STEP * x[j].abs().max(1e-3);
                let (mut xp, mut xm) = (*x, *x);
                xp[j] += h;
                xm[j] -= h;
                let (Some(fp), Some(fm)) = (model(&xp), model(&xm)) else {
                    return false;
                };
                for i in 0..nres {
                    jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
                }
            }
        }
        true
    };
    let mut lm = LevenbergMarquardt::<NXI, MAX_RESIDUALS>::with_bounds(settings.solver, bounds);
    let mut x = SVector::<f64, NXI>::repeat(1.0);
    let report = lm.solve(&mut problem, &mut x);
    let estimate = materials_at(&x);

    // 3. covariance of the fitted block
    let idx: Vec<usize> = (0..NXI).filter(|&j| fitted[j]).collect();
    let mut covariance = [[0.0; NXI]; NXI];
    let mut std_dev = [f64::NAN; NXI];
    if let Some(info) = lm.information() {
        let block: Vec<Vec<f64>> = idx
            .iter()
            .map(|&a| idx.iter().map(|&b| info[(a, b)]).collect())
            .collect();
        match invert(&block) {
            Some(inv) => {
                for (ia, &a) in idx.iter().enumerate() {
                    for (ib, &b) in idx.iter().enumerate() {
                        covariance[a][b] = 0.5 * (inv[ia][ib] + inv[ib][ia]) * xi0[a] * xi0[b];
                    }
                    std_dev[a] = covariance[a][a].max(0.0).sqrt();
                }
            }
            None if !idx.is_empty() => {
                covariance = [[f64::NAN; NXI]; NXI];
            }
            None => {}
        }
    } else if !idx.is_empty() {
        covariance = [[f64::NAN; NXI]; NXI];
    }
    let dof = nres.saturating_sub(idx.len());
    let reduced_chi2 = if dof > 0 {
        2.0 * report.final_cost / dof as f64
    } else {
        f64::NAN
    };
    Ok(ShellCalibration {
        nominal: *nominal,
        estimate,
        identifiability: ident,
        fitted,
        std_dev,
        covariance,
        report,
        residuals: nres,
        reduced_chi2,
    })
}

/// The model's errors on one actuator's measurements.
#[derive(Clone, Debug, PartialEq)]
pub struct Errors {
    /// The actuator's name.
    pub name: String,
    /// `max |u_z,model - u_z|` (m).
    pub max_u_z: f64,
    /// `max |phi_z,model - phi_z|` (rad).
    pub max_phi_z: f64,
    /// RMS of the `u_z` errors (m).
    pub rms_u_z: f64,
    /// RMS of the `phi_z` errors (rad).
    pub rms_phi_z: f64,
}

/// The model's errors at `materials` on each actuator's measurements (the
/// paper's Fig. 8 plots the maxima).
pub fn errors(
    measured: &[Measured],
    materials: &Materials,
    settings: &ShellSettings,
) -> Result<Vec<Errors>, WrenError> {
    check_measured_lengths(measured)?;
    let mut out = Vec::with_capacity(measured.len());
    for m in measured {
        let model = ramp_outputs(
            &m.actuator.design,
            materials,
            settings,
            &m.actuator.pressures,
        )?;
        let (mut mu, mut mp, mut su, mut sp) = (0.0_f64, 0.0_f64, 0.0, 0.0);
        for (i, (a, b)) in model.iter().zip(&m.values).enumerate() {
            let e = (a - b).abs();
            if i % 2 == 0 {
                mu = mu.max(e);
                su += e * e;
            } else {
                mp = mp.max(e);
                sp += e * e;
            }
        }
        let k = m.actuator.pressures.len().max(1) as f64;
        out.push(Errors {
            name: m.actuator.name.clone(),
            max_u_z: mu,
            max_phi_z: mp,
            rms_u_z: (su / k).sqrt(),
            rms_phi_z: (sp / k).sqrt(),
        });
    }
    Ok(out)
}

fn check_measured_lengths(measured: &[Measured]) -> Result<(), WrenError> {
    for m in measured {
        if m.values.len() != m.actuator.measurement_count() {
            return Err(WrenError::Invalid {
                field: "measured.values",
                value: m.values.len() as f64,
                reason: "need two values (u_z, phi_z) per pressure",
            });
        }
    }
    Ok(())
}

/// Synthetic measurements: the model at `truth` on each actuator, plus
/// Gaussian noise of standard deviations `(noise_u_z, noise_phi_z)` (m,
/// rad; zero for none) from [`SplitMix64`] (the workspace's generator,
/// `softskin_core::random`) seeded with `seed`.
pub fn synthesize(
    actuators: &[MeasuredActuator],
    truth: &Materials,
    settings: &ShellSettings,
    noise_u_z: f64,
    noise_phi_z: f64,
    seed: u64,
) -> Result<Vec<Measured>, WrenError> {
    for (field, v) in [("noise_u_z", noise_u_z), ("noise_phi_z", noise_phi_z)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(WrenError::Invalid {
                field,
                value: v,
                reason: "noise must be finite and >= 0",
            });
        }
    }
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::with_capacity(actuators.len());
    for a in actuators {
        let mut values = actuator_outputs(std::slice::from_ref(a), truth, settings)?;
        for (i, v) in values.iter_mut().enumerate() {
            let s = if i % 2 == 0 { noise_u_z } else { noise_phi_z };
            *v += s * rng.normal();
        }
        out.push(Measured {
            actuator: a.clone(),
            values,
        });
    }
    Ok(out)
}
