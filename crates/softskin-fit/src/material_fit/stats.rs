//! Goodness of fit and parameter uncertainty from the weighted residuals
//! and Jacobian at the optimum.

use super::curve::Points;
use super::linear::Factored;
use nalgebra::DMatrix;

/// Goodness of fit and the parameters' covariance.
#[derive(Clone, Debug)]
pub(crate) struct Stats {
    /// RMS of the unweighted residuals (Pa).
    pub rms: f64,
    /// Weighted coefficient of determination (dimensionless).
    pub r2: f64,
    /// Final cost: `sum ((f - y)/sigma)^2` with sigma, `sum (f - y)^2`
    /// (Pa^2) without.
    pub cost: f64,
    /// Reduced chi-square (with sigma, dimensionless) or `SSR/(N - p)`
    /// (Pa^2) without.
    pub residual_variance: f64,
    /// Covariance of the parameters (their units squared).
    pub covariance: DMatrix<f64>,
    /// True when the Jacobian determines every parameter.
    pub identifiable: bool,
}

/// The statistics of model values `f` at the points, with `jw` the
/// Jacobian of the weighted residuals `w (f - y)` in the parameters
/// (`N x p`).
///
/// Covariance: `(J^T W J)^-1` with `W = diag(1/sigma^2)` when sigma is
/// given, else scaled by the residual variance `SSR / (N - p)` (ordinary
/// least-squares estimate). Not identifiable: covariance NaN, flagged.
pub(crate) fn stats(pts: &Points, f: &[f64], jw: &DMatrix<f64>) -> Stats {
    let n = pts.len();
    let p = jw.ncols();
    let dof = n.saturating_sub(p).max(1) as f64;
    let mut ssr = 0.0;
    let mut ssr_w = 0.0;
    let mut sw = 0.0;
    let mut swy = 0.0;
    for ((fi, yi), wi) in f.iter().zip(&pts.y).zip(&pts.w) {
        let r = fi - yi;
        let w2 = wi * wi;
        ssr += r * r;
        ssr_w += w2 * r * r;
        sw += w2;
        swy += w2 * yi;
    }
    let ybar = swy / sw;
    let sst_w: f64 = (0..n)
        .map(|i| pts.w[i] * pts.w[i] * (pts.y[i] - ybar).powi(2))
        .sum();
    let r2 = if sst_w > 0.0 {
        1.0 - ssr_w / sst_w
    } else {
        f64::NAN
    };
    let (cost, residual_variance, factor) = if pts.sigma_given {
        (ssr_w, ssr_w / dof, 1.0)
    } else {
        // weights are 1/scale: ssr_w / dof is the residual variance in
        // units of scale^2, the factor that (J^T W J)^-1 needs.
        (ssr, ssr / dof, ssr_w / dof)
    };
    let fac = Factored::new(jw);
    let identifiable = fac.full_rank();
    let covariance = if identifiable {
        fac.normal_inverse() * factor
    } else {
        DMatrix::from_element(p, p, f64::NAN)
    };
    Stats {
        rms: (ssr / n as f64).sqrt(),
        r2,
        cost,
        residual_variance,
        covariance,
        identifiable,
    }
}
