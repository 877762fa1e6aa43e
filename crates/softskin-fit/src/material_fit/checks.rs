//! Drucker stability over the fitted range and the range of the data, for
//! the extrapolation warnings.

use super::curve::Curve;
use super::error::MaterialFitError;
use softskin_core::materials::{Hyperelastic, Material, Mode};

/// The first stretch, going out from `l = 1`, at which a mode's tangent
/// modulus is not positive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnstablePoint {
    /// The mode.
    pub mode: Mode,
    /// The stretch (dimensionless).
    pub stretch: f64,
    /// The tangent modulus `dP/dl` there (Pa), `<= 0`.
    pub tangent: f64,
}

/// Drucker stability (a positive tangent modulus `dP/dl`) of a law in the
/// three standard modes on a grid of stretches.
#[derive(Clone, Debug, PartialEq)]
pub struct DruckerCheck {
    /// True when every mode's tangent is `> 0` at every grid stretch.
    pub stable: bool,
    /// The stretches checked, `[min, max]` (dimensionless), the same for
    /// every mode: the fitted data's range, widened to include `l = 1`.
    pub range: [f64; 2],
    /// Grid stretches per mode.
    pub points_per_mode: usize,
    /// For each unstable mode, its unstable stretch nearest to `l = 1` (in
    /// `|ln l|`), in the order of `Mode::ALL`.
    pub unstable: Vec<UnstablePoint>,
}

impl DruckerCheck {
    /// The unstable point nearest to the reference state `l = 1` over all
    /// modes, if any.
    pub fn first_unstable(&self) -> Option<&UnstablePoint> {
        self.unstable
            .iter()
            .min_by(|a, b| a.stretch.ln().abs().total_cmp(&b.stretch.ln().abs()))
    }
}

/// Checks Drucker stability of `material` in uniaxial, equibiaxial and
/// planar tension: `dP/dl > 0` (exact tangent, dual numbers) at `points`
/// (at least 2) evenly spaced stretches spanning `range` (dimensionless,
/// finite, `> 0`, widened to include 1) plus `l = 1`.
pub fn drucker_check(
    material: &Material,
    range: [f64; 2],
    points: usize,
) -> Result<DruckerCheck, MaterialFitError> {
    for (k, &l) in range.iter().enumerate() {
        if !(l.is_finite() && l > 0.0) {
            return Err(MaterialFitError::NotPositive {
                field: format!("range[{k}]"),
                value: l,
            });
        }
    }
    if points < 2 {
        return Err(MaterialFitError::BadSetting {
            field: "points".into(),
            expected: "at least 2",
            value: points as f64,
        });
    }
    let lo = range[0].min(range[1]).min(1.0);
    let hi = range[0].max(range[1]).max(1.0);
    let mut grid: Vec<f64> = (0..points)
        .map(|k| lo + (hi - lo) * k as f64 / (points - 1) as f64)
        .collect();
    grid.push(1.0);
    // scan outward from l = 1: nearest first
    grid.sort_by(|a, b| a.ln().abs().total_cmp(&b.ln().abs()));
    let mut unstable = Vec::new();
    for mode in Mode::ALL {
        for &l in &grid {
            let t = material.tangent(mode, l)?;
            // NaN counts as unstable
            if t.is_nan() || t <= 0.0 {
                unstable.push(UnstablePoint {
                    mode,
                    stretch: l,
                    tangent: t,
                });
                break;
            }
        }
    }
    Ok(DruckerCheck {
        stable: unstable.is_empty(),
        range: [lo, hi],
        points_per_mode: points,
        unstable,
    })
}

/// The stretches of the fitted data of one mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FittedRange {
    /// The mode.
    pub mode: Mode,
    /// Lowest stretch (dimensionless), at most 1: the reference state
    /// `l = 1` (zero stress for every law) counts as fitted.
    pub min: f64,
    /// Highest stretch (dimensionless), at least 1.
    pub max: f64,
}

/// The fitted range of each mode that has data, in the order of
/// `Mode::ALL`.
pub(crate) fn fitted_ranges(curves: &[Curve]) -> Vec<FittedRange> {
    Mode::ALL
        .iter()
        .filter_map(|&mode| {
            let ls = curves
                .iter()
                .filter(|c| c.mode == mode)
                .flat_map(|c| c.stretch.iter().copied());
            let (min, max) = ls.fold((1.0f64, 1.0f64), |(lo, hi), l| (lo.min(l), hi.max(l)));
            curves
                .iter()
                .any(|c| c.mode == mode)
                .then_some(FittedRange { mode, min, max })
        })
        .collect()
}

/// `Ok` when stretch `l` of `mode` lies in its fitted range (to a relative
/// `1e-12`); else the extrapolation error.
pub(crate) fn check_range(
    ranges: &[FittedRange],
    mode: Mode,
    l: f64,
) -> Result<(), MaterialFitError> {
    if !(l.is_finite() && l > 0.0) {
        return Err(MaterialFitError::NotPositive {
            field: "stretch".into(),
            value: l,
        });
    }
    let r = ranges
        .iter()
        .find(|r| r.mode == mode)
        .ok_or(MaterialFitError::UnfittedMode { mode: mode.name() })?;
    let tol = 1e-12;
    if l < r.min * (1.0 - tol) || l > r.max * (1.0 + tol) {
        return Err(MaterialFitError::Extrapolation {
            mode: mode.name(),
            stretch: l,
            min: r.min,
            max: r.max,
        });
    }
    Ok(())
}
