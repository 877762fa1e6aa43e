//! Seed 002 section IV.B: the identification Jacobian `G_xi` of the
//! measurements `m_p = (u_z, phi_z)` with respect to the material
//! parameters `xi = (E_vw, E_tb, G_vw, G_tb, nu_vw, nu_tb)`, its scaled
//! singular values, and which parameters they make identifiable.
//!
//! # Jacobian
//!
//! [`jacobian`] differentiates [`simulate`] numerically: for parameter `j`
//! the step is `h_j = rel_step |xi_j|` (`rel_step` if `xi_j = 0`), default
//! [`DEFAULT_REL_STEP`] `= 1e-4`, and the derivative is the central
//! difference `(m(xi + h e_j) - m(xi - h e_j)) / (2 h)`, truncation error
//! `O(h^2)`. Where `xi + h e_j` leaves the parameters' domain (Table I's
//! `nu_tb = 0.5` is the upper limit of Poisson's ratio) the second-order
//! backward formula `(3 m(xi) - 4 m(xi - h e_j) + m(xi - 2 h e_j)) / (2 h)`
//! is used instead (and the forward one if `xi - 2h e_j` is outside).
//! Each pressure `P` is a separate run of [`simulate`] ramping to `P` with
//! the given [`ShellSettings`] (its `pressure` field is overridden), so the
//! measurements are exactly the model's outputs at `P`.
//!
//! Rows are measurements, in the order `u_z(P_1), phi_z(P_1), u_z(P_2),
//! phi_z(P_2), ...` (m and rad), columns the six parameters (Pa, Pa, Pa,
//! Pa, -, -).
//!
//! # Scaling (the paper's ref. 29)
//!
//! The scaled Jacobian is `G_s = diag(1/dm) G_xi diag(s)`: measurement rows
//! divided by the measurement accuracies (eq. 17: `du_z = 20 um`,
//! `dphi_z = 0.5 deg`), parameter columns multiplied by scales `s`
//! ([`Scaling::nominal`]: the nominal values, so a column is the effect,
//! in accuracy units, of a 100 % change of that parameter;
//! [`Scaling::paper`]: eq. 19's target accuracies `dxi` with
//! `dE = 75 MPa`, `dnu = 0.1`, so a column is the effect of one `dxi_j`).
//!
//! # Identifiability threshold
//!
//! A direction `v` (unit, in scaled parameters) changes the measurements by
//! `|G_s v|` accuracy units. With nominal scaling and a relative target
//! accuracy `delta` (e.g. 10 %) the change `delta v` is detectable above
//! the measurement noise when `sigma > 1/delta`; with [`Scaling::paper`]
//! that is `sigma > 1`, i.e. eq. 15 without the design-uncertainty term.
//! The `threshold` argument of [`identifiability`] is that bound.
//!
//! Which *parameters* are identifiable is decided by the usual elimination
//! (as in robot calibration): while the smallest singular value of the
//! scaled columns still in play is below the threshold, the parameter with
//! the largest component in that singular value's right singular vector is
//! declared unidentifiable (fixed at its nominal value) and its column
//! removed; the parameters left are identifiable together.
//!
//! # Observability index O1
//!
//! The seed (section IV.B, after its ref. 31, Borm and Menq) defines O1 as
//! "the product of the singular values of the identification matrix", and
//! uses it to choose a single calibration pose (two measurements) for the
//! two identifiable parameters. With six columns and fewer than six
//! measurements the product over all six is zero, so
//! [`ShellIdentifiability::observability_index_o1`] is the product of the
//! singular values of the scaled Jacobian *restricted to the identifiable
//! columns* (the matrix that is actually inverted in the calibration);
//! [`ShellIdentifiability::o1_all`] is the product over all six columns, and
//! [`ShellIdentifiability::o1_borm_menq`] Borm and Menq's own normalisation
//! `(prod sigma_j)^(1/L) / sqrt(m)` of the restricted one (`L` identifiable
//! parameters, `m` measurements). For a fixed set of measurements and
//! parameters all rank poses the same way.

use crate::chamber::{Design, Materials};
use crate::shell::{simulate, ShellSettings};
use crate::WrenError;

/// Number of identification parameters `xi`.
pub const NXI: usize = 6;

/// Names of the parameters in `xi` order.
pub const XI_NAMES: [&str; NXI] = ["E_vw", "E_tb", "G_vw", "G_tb", "nu_vw", "nu_tb"];

/// Accuracy of the laser displacement sensor, eq. 17: `du_z = 20 um` (m).
pub const DU_Z: f64 = 20e-6;

/// Accuracy of the vision-marker rotation, eq. 17: `dphi_z = 0.5 deg` (rad).
pub const DPHI_Z: f64 = 0.5 * core::f64::consts::PI / 180.0;

/// Default relative finite-difference step of [`jacobian`].
pub const DEFAULT_REL_STEP: f64 = 1e-4;

/// Derivatives of the measurements with respect to `xi` at one design.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Jacobian {
    /// The pressures (Pa), one pair of rows each.
    pub pressures: Vec<f64>,
    /// The nominal measurements, `u_z(P_1), phi_z(P_1), ...` (m, rad).
    pub measurements: Vec<f64>,
    /// `rows[2k]` = d u_z(P_k) / d xi, `rows[2k+1]` = d phi_z(P_k) / d xi.
    pub rows: Vec<[f64; NXI]>,
}

/// Scales of the parameters and accuracies of the measurements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaling {
    /// Column scales, `xi` order (units of `xi`).
    pub params: [f64; NXI],
    /// Accuracy of `u_z` (m).
    pub du_z: f64,
    /// Accuracy of `phi_z` (rad).
    pub dphi_z: f64,
}

impl Scaling {
    /// Parameters scaled by their nominal values, eq. 17's accuracies.
    pub fn nominal(materials: &Materials) -> Self {
        Self {
            params: materials.to_array(),
            du_z: DU_Z,
            dphi_z: DPHI_Z,
        }
    }

    /// Parameters scaled by eq. 19's accuracies `dxi = (dE, dE/1000, dE/3,
    /// dE/3000, dnu, dnu)` with the paper's `dE = 75 MPa`, `dnu = 0.1`;
    /// eq. 17's measurement accuracies.
    pub fn paper() -> Self {
        let (de, dnu) = (75e6, 0.1);
        Self {
            params: [de, de / 1000.0, de / 3.0, de / 3000.0, dnu, dnu],
            du_z: DU_Z,
            dphi_z: DPHI_Z,
        }
    }

    fn validate(&self) -> Result<(), WrenError> {
        for (field, v) in [("du_z", self.du_z), ("dphi_z", self.dphi_z)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(WrenError::Invalid {
                    field,
                    value: v,
                    reason: "measurement accuracy must be positive and finite",
                });
            }
        }
        for &s in &self.params {
            if !(s.is_finite() && s > 0.0) {
                return Err(WrenError::Invalid {
                    field: "scaling.params",
                    value: s,
                    reason: "parameter scales must be positive and finite",
                });
            }
        }
        Ok(())
    }
}

/// Singular values (descending) and right singular vectors of a matrix
/// with six columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Svd6 {
    /// `sigma_1 >= ... >= sigma_6 >= 0`.
    pub singular_values: [f64; NXI],
    /// `right_singular_vectors[k]` is the unit vector `v_k` of `sigma_k`
    /// (components in `xi` order).
    pub right_singular_vectors: [[f64; NXI]; NXI],
}

/// Result of [`identifiability`].
#[derive(Clone, Debug, PartialEq)]
pub struct ShellIdentifiability {
    /// Singular values of the scaled Jacobian, descending.
    pub singular_values: [f64; NXI],
    /// `right_singular_vectors[k]` belongs to `singular_values[k]`.
    pub right_singular_vectors: [[f64; NXI]; NXI],
    /// Which parameters are identifiable (module docs, elimination).
    pub identifiable: [bool; NXI],
    /// The order in which parameters were eliminated (indices into `xi`).
    pub eliminated: Vec<usize>,
    /// The seed's O1: the product of the scaled singular values of the
    /// identifiable columns (module docs); 0 if none is identifiable.
    pub observability_index_o1: f64,
    /// The product of all six scaled singular values.
    pub o1_all: f64,
    /// Borm and Menq's O1 of the identifiable columns,
    /// `(prod sigma)^(1/L) / sqrt(m)`; 0 if none is identifiable.
    pub o1_borm_menq: f64,
    /// The threshold used.
    pub threshold: f64,
    /// Number of measurement rows.
    pub measurements: usize,
}

/// [`jacobian_with_step`] with [`DEFAULT_REL_STEP`].
pub fn jacobian(
    design: &Design,
    materials: &Materials,
    settings: &ShellSettings,
    pressures: &[f64],
) -> Result<Jacobian, WrenError> {
    jacobian_with_step(design, materials, settings, pressures, DEFAULT_REL_STEP)
}

fn outputs(
    design: &Design,
    xi: [f64; NXI],
    settings: &ShellSettings,
    pressures: &[f64],
) -> Result<Vec<f64>, WrenError> {
    let materials = Materials::from_array(xi);
    let mut out = Vec::with_capacity(2 * pressures.len());
    for &p in pressures {
        let s = ShellSettings {
            pressure: p,
            ..*settings
        };
        let sim = simulate(design, &materials, &s)?;
        out.push(sim.final_u_z());
        out.push(sim.final_phi_z());
    }
    Ok(out)
}

/// The identification Jacobian at one design (module docs for the
/// difference formulas); `rel_step` must lie in `(0, 0.1]`.
pub fn jacobian_with_step(
    design: &Design,
    materials: &Materials,
    settings: &ShellSettings,
    pressures: &[f64],
    rel_step: f64,
) -> Result<Jacobian, WrenError> {
    if pressures.is_empty() {
        return Err(WrenError::Invalid {
            field: "pressures",
            value: 0.0,
            reason: "at least one pressure is needed",
        });
    }
    for &p in pressures {
        if !(p.is_finite() && p > 0.0) {
            return Err(WrenError::Invalid {
                field: "pressures",
                value: p,
                reason: "pressures must be positive and finite",
            });
        }
    }
    if !(rel_step.is_finite() && rel_step > 0.0 && rel_step <= 0.1) {
        return Err(WrenError::Invalid {
            field: "rel_step",
            value: rel_step,
            reason: "relative step must lie in (0, 0.1]",
        });
    }
    materials.validate()?;
    let xi0 = materials.to_array();
    let m0 = outputs(design, xi0, settings, pressures)?;
    let nm = m0.len();
    let mut rows = vec![[0.0; NXI]; nm];
    for j in 0..NXI {
        let h = if xi0[j] == 0.0 {
            rel_step
        } else {
            rel_step * xi0[j].abs()
        };
        let at = |k: f64| {
            let mut xi = xi0;
            xi[j] += k * h;
            xi
        };
        let ok = |xi: [f64; NXI]| Materials::from_array(xi).validate().is_ok();
        let col: Vec<f64> = if ok(at(1.0)) && ok(at(-1.0)) {
            let fp = outputs(design, at(1.0), settings, pressures)?;
            let fm = outputs(design, at(-1.0), settings, pressures)?;
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        } else if ok(at(-2.0)) {
            let f1 = outputs(design, at(-1.0), settings, pressures)?;
            let f2 = outputs(design, at(-2.0), settings, pressures)?;
            (0..nm)
                .map(|i| (3.0 * m0[i] - 4.0 * f1[i] + f2[i]) / (2.0 * h))
                .collect()
        } else if ok(at(2.0)) {
            let f1 = outputs(design, at(1.0), settings, pressures)?;
            let f2 = outputs(design, at(2.0), settings, pressures)?;
            (0..nm)
                .map(|i| (-3.0 * m0[i] + 4.0 * f1[i] - f2[i]) / (2.0 * h))
                .collect()
        } else {
            return Err(WrenError::Invalid {
                field: XI_NAMES[j],
                value: xi0[j],
                reason: "no finite-difference stencil stays inside the parameter domain",
            });
        };
        for (row, d) in rows.iter_mut().zip(col) {
            row[j] = d;
        }
    }
    Ok(Jacobian {
        pressures: pressures.to_vec(),
        measurements: m0,
        rows,
    })
}

/// The scaled Jacobian `diag(1/dm) G diag(s)` of one design.
pub fn scaled(jacobian: &Jacobian, scaling: &Scaling) -> Result<Vec<[f64; NXI]>, WrenError> {
    scaling.validate()?;
    Ok(jacobian
        .rows
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let dm = if i % 2 == 0 {
                scaling.du_z
            } else {
                scaling.dphi_z
            };
            let mut r = [0.0; NXI];
            for j in 0..NXI {
                r[j] = row[j] * scaling.params[j] / dm;
            }
            r
        })
        .collect())
}

/// Singular values and right singular vectors of an `m x 6` matrix (rows
/// given) by one-sided (Hestenes) Jacobi rotations of its columns; any `m`
/// (for `m < 6` the trailing singular values are zero).
pub fn svd6(rows: &[[f64; NXI]]) -> Svd6 {
    let mask = [true; NXI];
    svd_masked(rows, &mask)
}

/// Plane rotation of columns `p < q`: `(x, y) -> (c x - s y, s x + c y)`.
fn rotate<T: AsMut<[f64]>>(cols: &mut [T], p: usize, q: usize, c: f64, s: f64) {
    let (lo, hi) = cols.split_at_mut(q);
    if let (Some(cp), Some(cq)) = (lo.get_mut(p), hi.first_mut()) {
        for (x, y) in cp.as_mut().iter_mut().zip(cq.as_mut().iter_mut()) {
            let (a, b) = (*x, *y);
            *x = c * a - s * b;
            *y = s * a + c * b;
        }
    }
}

/// SVD of the columns selected by `mask` (the others are treated as zero
/// and their singular values reported as 0, at the end).
fn svd_masked(rows: &[[f64; NXI]], mask: &[bool; NXI]) -> Svd6 {
    // columns of A
    let mut a: Vec<Vec<f64>> = (0..NXI)
        .map(|j| {
            rows.iter()
                .map(|r| if mask[j] { r[j] } else { 0.0 })
                .collect()
        })
        .collect();
    let mut v = [[0.0; NXI]; NXI]; // v[j] = column j of V
    for (j, vj) in v.iter_mut().enumerate() {
        vj[j] = 1.0;
    }
    for _sweep in 0..60 {
        let mut rotated = false;
        for p in 0..NXI {
            for q in (p + 1)..NXI {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for (x, y) in a[p].iter().zip(&a[q]) {
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma == 0.0 || gamma.abs() <= 1e-15 * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                rotate(&mut a, p, q, c, s);
                rotate(&mut v, p, q, c, s);
            }
        }
        if !rotated {
            break;
        }
    }
    let norms: Vec<f64> = a
        .iter()
        .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt())
        .collect();
    let mut order: Vec<usize> = (0..NXI).collect();
    order.sort_by(|&x, &y| norms[y].total_cmp(&norms[x]));
    let mut out = Svd6 {
        singular_values: [0.0; NXI],
        right_singular_vectors: [[0.0; NXI]; NXI],
    };
    for (k, &j) in order.iter().enumerate() {
        out.singular_values[k] = norms[j];
        out.right_singular_vectors[k] = v[j];
    }
    out
}

/// Scaled singular values and identifiable parameters of the stacked
/// Jacobians of several designs (poses); `threshold` as in the module docs
/// (`1/delta` for [`Scaling::nominal`] and relative target accuracy
/// `delta`, `1` for [`Scaling::paper`]).
pub fn identifiability(
    jacobians: &[Jacobian],
    scaling: &Scaling,
    threshold: f64,
) -> Result<ShellIdentifiability, WrenError> {
    if !(threshold.is_finite() && threshold > 0.0) {
        return Err(WrenError::Invalid {
            field: "threshold",
            value: threshold,
            reason: "threshold must be positive and finite",
        });
    }
    let mut rows = Vec::new();
    for jac in jacobians {
        rows.extend(scaled(jac, scaling)?);
    }
    if rows.is_empty() {
        return Err(WrenError::Invalid {
            field: "jacobians",
            value: 0.0,
            reason: "at least one measurement is needed",
        });
    }
    if rows.iter().flatten().any(|x| !x.is_finite()) {
        return Err(WrenError::Invalid {
            field: "jacobians",
            value: f64::NAN,
            reason: "non-finite Jacobian entry",
        });
    }
    let full = svd6(&rows);
    let mut active = [true; NXI];
    let mut eliminated = Vec::new();
    loop {
        let n_active = active.iter().filter(|&&b| b).count();
        if n_active == 0 {
            break;
        }
        let svd = svd_masked(&rows, &active);
        let k = n_active - 1; // smallest singular value among active columns
        if svd.singular_values[k] >= threshold {
            break;
        }
        let v = svd.right_singular_vectors[k];
        let mut worst = None;
        let mut best = -1.0;
        for j in 0..NXI {
            if active[j] && v[j].abs() > best {
                best = v[j].abs();
                worst = Some(j);
            }
        }
        match worst {
            Some(j) => {
                active[j] = false;
                eliminated.push(j);
            }
            None => break,
        }
    }
    let n_id = active.iter().filter(|&&b| b).count();
    let (o1, o1_bm) = if n_id == 0 {
        (0.0, 0.0)
    } else {
        let reduced = svd_masked(&rows, &active);
        let o1: f64 = reduced.singular_values[..n_id].iter().product();
        (o1, o1.powf(1.0 / n_id as f64) / (rows.len() as f64).sqrt())
    };
    Ok(ShellIdentifiability {
        singular_values: full.singular_values,
        right_singular_vectors: full.right_singular_vectors,
        identifiable: active,
        eliminated,
        observability_index_o1: o1,
        o1_all: full.singular_values.iter().product(),
        o1_borm_menq: o1_bm,
        threshold,
        measurements: rows.len(),
    })
}
