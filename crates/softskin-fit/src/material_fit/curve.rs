//! Stress-stretch curves, the fit's data, and their checks.

use super::error::MaterialFitError;
use softskin_core::materials::Mode;

/// One measured (or generated) stress-stretch curve of a standard test.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The test: uniaxial, equibiaxial or planar tension.
    pub mode: Mode,
    /// Stretches `l` (dimensionless, finite, `> 0`).
    pub stretch: Vec<f64>,
    /// Nominal (first Piola-Kirchhoff) stress at each stretch (Pa), per
    /// loaded direction for equibiaxial tests.
    pub stress: Vec<f64>,
    /// Standard deviation of each stress (Pa, finite, `> 0`), or `None`
    /// when unknown. Give it for every curve of a fit or for none: with it
    /// the residuals are weighted by `1/sigma` and the covariance is
    /// absolute; without it every point weighs the same and the covariance
    /// is scaled by the residual variance.
    pub sigma: Option<Vec<f64>>,
}

impl Curve {
    /// A curve of `mode` with stretches (dimensionless) and nominal
    /// stresses (Pa), without `sigma`. Checked when fitted.
    pub fn new(mode: Mode, stretch: Vec<f64>, stress: Vec<f64>) -> Self {
        Curve {
            mode,
            stretch,
            stress,
            sigma: None,
        }
    }

    /// The same curve with one standard deviation `sigma` (Pa) for every
    /// point.
    pub fn with_sigma(mut self, sigma: f64) -> Self {
        self.sigma = Some(vec![sigma; self.stress.len()]);
        self
    }

    /// The same curve with a standard deviation (Pa) per point.
    pub fn with_sigmas(mut self, sigma: Vec<f64>) -> Self {
        self.sigma = Some(sigma);
        self
    }
}

/// All curves' points, flattened and checked, with the weight of each
/// residual.
#[derive(Clone, Debug)]
pub(crate) struct Points {
    /// Mode of each point.
    pub mode: Vec<Mode>,
    /// Stretch of each point (dimensionless).
    pub l: Vec<f64>,
    /// Stress of each point (Pa).
    pub y: Vec<f64>,
    /// Weight of each residual (1/Pa): `1/sigma`, or `1/scale` without sigma.
    pub w: Vec<f64>,
    /// True when the curves gave sigma.
    pub sigma_given: bool,
}

impl Points {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.l.len()
    }
}

fn check_finite(field: impl FnOnce() -> String, value: f64) -> Result<(), MaterialFitError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(MaterialFitError::NotFinite {
            field: field(),
            value,
        })
    }
}

fn check_positive(field: impl Fn() -> String, value: f64) -> Result<(), MaterialFitError> {
    check_finite(&field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(MaterialFitError::NotPositive {
            field: field(),
            value,
        })
    }
}

/// Checks the curves (non-empty, equal lengths, finite positive stretches,
/// finite stresses, positive sigmas, sigma for all curves or none, at least
/// `parameters + 1` points, some load) and flattens them.
pub(crate) fn points(curves: &[Curve], parameters: usize) -> Result<Points, MaterialFitError> {
    if curves.is_empty() {
        return Err(MaterialFitError::Empty {
            field: "curves".into(),
        });
    }
    let sigma_given = curves[0].sigma.is_some();
    let mut pts = Points {
        mode: Vec::new(),
        l: Vec::new(),
        y: Vec::new(),
        w: Vec::new(),
        sigma_given,
    };
    for (i, c) in curves.iter().enumerate() {
        if c.stretch.is_empty() {
            return Err(MaterialFitError::Empty {
                field: format!("curves[{i}].stretch"),
            });
        }
        let n = c.stretch.len();
        if c.stress.len() != n {
            return Err(MaterialFitError::LengthMismatch {
                field: format!("curves[{i}].stress"),
                len: c.stress.len(),
                expected: n,
            });
        }
        if c.sigma.is_some() != sigma_given {
            return Err(MaterialFitError::MixedSigma {
                field: "curves.sigma".into(),
                index: i,
            });
        }
        if let Some(s) = &c.sigma {
            if s.len() != n {
                return Err(MaterialFitError::LengthMismatch {
                    field: format!("curves[{i}].sigma"),
                    len: s.len(),
                    expected: n,
                });
            }
        }
        for j in 0..n {
            let l = c.stretch[j];
            check_positive(|| format!("curves[{i}].stretch[{j}]"), l)?;
            let y = c.stress[j];
            check_finite(|| format!("curves[{i}].stress[{j}]"), y)?;
            let w = match &c.sigma {
                Some(s) => {
                    check_positive(|| format!("curves[{i}].sigma[{j}]"), s[j])?;
                    1.0 / s[j]
                }
                None => 1.0,
            };
            pts.mode.push(c.mode);
            pts.l.push(l);
            pts.y.push(y);
            pts.w.push(w);
        }
    }
    let needed = parameters + 1;
    if pts.len() < needed {
        return Err(MaterialFitError::TooFewPoints {
            field: "curves".into(),
            points: pts.len(),
            parameters,
            needed,
        });
    }
    // Without sigma, weigh by the data's RMS stress so that the residuals
    // are dimensionless and O(1); the optimum does not change.
    let rms = (pts.y.iter().map(|y| y * y).sum::<f64>() / pts.len() as f64).sqrt();
    if !rms.is_finite() {
        return Err(MaterialFitError::NotFinite {
            field: "curves.stress (RMS)".into(),
            value: rms,
        });
    }
    if rms == 0.0 {
        return Err(MaterialFitError::NoLoad {
            field: "curves.stress".into(),
        });
    }
    if !sigma_given {
        for w in &mut pts.w {
            *w = 1.0 / rms;
        }
    }
    Ok(pts)
}
