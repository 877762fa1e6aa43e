//! Can this dataset identify these parameters? Seed 002's section IV.B
//! carried over to the segment model.
//!
//! The whitened Jacobian `J = d r / d z` of a calibration (rows divided by
//! the measurement noise, `dm` of seed 002 eq. 15) has its columns scaled
//! by each parameter's *target accuracy* `dxi_j` (relative, default 5 % of
//! the value): `G_s = J diag(dxi_j / (dv_j/dz_j))`, so that column `j` is
//! the change of the measurements, in noise units, that an error of one
//! target accuracy in parameter `j` causes.
//!
//! - Condition (15), per calibration pose (here: per sample `p`): the
//!   parameters' effect must exceed the noise, `dm < |G_p,xi| dxi`. We
//!   count, for each parameter, the samples whose rows see a change of one
//!   target accuracy above one noise unit (RMS over the sample's rows > 1),
//!   the informative samples.
//! - Jointly: the singular values `sigma_i` of `G_s`; the set is
//!   identifiable when the smallest exceeds 1 (an error of one target
//!   accuracy along any direction is seen above the noise, the sum over the
//!   poses of condition 15). Where it is not, the parameter with the
//!   largest component of the weakest singular vector is declared
//!   unidentifiable and removed, and the test repeated (as in robot
//!   calibration; `softskin_wren::identify` does the same for seed 002).
//! - The observability index `O1` of Borm and Menq (seed 002 ref. 31),
//!   `(prod sigma_i)^(1/L) / sqrt(m)` over the `L` identifiable columns and
//!   `m` rows, for ranking datasets or experiments.
//!
//! Condition (14) of seed 002 bounds the model's accuracy over a design
//! workspace given the uncontrolled inputs; here the pressures are the only
//! inputs and are taken as exact, so only (15) applies.

use crate::params::Coordinates;
use crate::subject::FitParam;
use nalgebra::DMatrix;

/// Default relative target accuracy of a parameter (5 %).
pub const TARGET_ACCURACY: f64 = 0.05;

/// The identifiability of a parameter set on a dataset.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Identifiability {
    /// Parameter names, in order.
    pub names: Vec<String>,
    /// Target accuracy of each (its units).
    pub target: Vec<f64>,
    /// Singular values of the accuracy-scaled, whitened Jacobian, largest
    /// first (dimensionless: noise units per target accuracy).
    pub singular_values: Vec<f64>,
    /// Which parameters are identifiable together.
    pub identifiable: Vec<bool>,
    /// Per parameter, the samples that satisfy condition (15) alone.
    pub informative_samples: Vec<usize>,
    /// Observability index `O1` of the identifiable columns.
    pub observability_o1: f64,
    /// For each unidentifiable parameter, what would make it identifiable.
    pub advice: Vec<String>,
}

impl Identifiability {
    /// All parameters identifiable.
    pub fn all_identifiable(&self) -> bool {
        self.identifiable.iter().all(|&b| b)
    }
}

/// Singular values of `m`, largest first, and the right singular vector
/// of the smallest.
fn svd(m: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    if m.ncols() == 0 || m.nrows() == 0 {
        return (Vec::new(), Vec::new());
    }
    // through the small normal matrix: columns are few
    let g = m.transpose() * m;
    let eig = g.symmetric_eigen();
    let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let sv = idx
        .iter()
        .map(|&i| eig.eigenvalues[i].max(0.0).sqrt())
        .collect();
    let weakest = idx
        .last()
        .map(|&i| eig.eigenvectors.column(i).iter().copied().collect())
        .unwrap_or_default();
    (sv, weakest)
}

/// The identifiability of `params` from the whitened Jacobian `jacobian`
/// (`d r / d z`, rows of `rows_per_sample` per sample) at coordinates `z`.
pub fn identifiability<P: FitParam>(
    jacobian: &DMatrix<f64>,
    coords: &Coordinates<P>,
    z: &[f64],
    rows_per_sample: usize,
    relative_accuracy: f64,
) -> Identifiability {
    let p = coords.params.len();
    let mut target = Vec::with_capacity(p);
    let mut gs = jacobian.clone();
    for j in 0..p {
        let v = coords.value(j, z[j]);
        let dv = coords.derivative(j, z[j]);
        // the accuracy of a Yeoh constant is relative to C1 (it may be 0)
        let t = if coords.params[j].logarithmic() {
            relative_accuracy * v.abs()
        } else {
            relative_accuracy * coords.scale[j].abs()
        };
        target.push(t);
        let s = if dv != 0.0 { t / dv } else { 0.0 };
        for i in 0..gs.nrows() {
            gs[(i, j)] *= s;
        }
    }
    // condition (15) per sample and parameter
    let n_samples = gs.nrows().checked_div(rows_per_sample).unwrap_or(0);
    let informative_samples = (0..p)
        .map(|j| {
            (0..n_samples)
                .filter(|&s| {
                    let rows = s * rows_per_sample..(s + 1) * rows_per_sample;
                    let ss: f64 = rows.map(|i| gs[(i, j)].powi(2)).sum();
                    (ss / rows_per_sample.max(1) as f64).sqrt() > 1.0
                })
                .count()
        })
        .collect::<Vec<_>>();
    let mut identifiable = vec![true; p];
    let mut advice = Vec::new();
    loop {
        let cols: Vec<usize> = (0..p).filter(|&j| identifiable[j]).collect();
        if cols.is_empty() {
            break;
        }
        let sub = gs.select_columns(&cols);
        let (sv, weakest) = svd(&sub);
        let smallest = sv.last().copied().unwrap_or(0.0);
        if smallest > 1.0 {
            break;
        }
        let (k, _) = weakest.iter().enumerate().fold((0, -1.0), |a, (i, &x)| {
            if x.abs() > a.1 {
                (i, x.abs())
            } else {
                a
            }
        });
        let j = cols[k];
        identifiable[j] = false;
        let prm: P = coords.params[j];
        advice.push(format!(
            "{}: not identifiable from this data ({} of {} samples see a {:.0} % change above the noise); \
             it is excited by {}",
            prm.name(),
            informative_samples[j],
            n_samples,
            relative_accuracy * 100.0,
            prm.excited_by()
        ));
    }
    let (singular_values, _) = svd(&gs);
    let cols: Vec<usize> = (0..p).filter(|&j| identifiable[j]).collect();
    let observability_o1 = if cols.is_empty() || gs.nrows() == 0 {
        0.0
    } else {
        let (sv, _) = svd(&gs.select_columns(&cols));
        let l = sv.len() as f64;
        // (prod sigma)^(1/L) as exp(mean ln sigma), no overflow
        (sv.iter().map(|s| s.max(1e-300).ln()).sum::<f64>() / l).exp() / (gs.nrows() as f64).sqrt()
    };
    Identifiability {
        names: coords.params.iter().map(|p| p.name()).collect(),
        target,
        singular_values,
        identifiable,
        informative_samples,
        observability_o1,
        advice,
    }
}
