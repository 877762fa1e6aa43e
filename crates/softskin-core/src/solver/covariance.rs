//! Covariance of the estimate: `(JᵀWJ)^-1` at the solution, and an
//! analysis that reports unconstrained directions instead of inverting a
//! singular matrix.
//!
//! `J` is the Jacobian of the (already weighted, see
//! [`LeastSquaresProblem`](super::LeastSquaresProblem)) residuals and `W`
//! the diagonal of the robust weights `rho'(r_i^2)` at the solution, so
//! `JᵀWJ` is the information (Gauss-Newton Hessian) matrix of the robust
//! cost. Its inverse is the covariance of the parameters when the residuals
//! are whitened (scaled by `1/sigma_i`); otherwise multiply it by an
//! estimate of the residual variance, such as `2 cost / (m - n)`. Bounds
//! are ignored: a parameter held on a bound gets the covariance it would
//! have if it were free.

use super::eigen::{symmetric_eigen, symmetric_eigen_from};
use nalgebra::{SMatrix, SVector};

/// Relative eigenvalue cut-off used by [`covariance`]: an eigenvalue of
/// `JᵀWJ` at most `1e-12` times the largest marks an unconstrained
/// direction (a standard deviation `1e6` times the best-determined one).
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-12;

/// The information matrix `JᵀWJ = sum_i w_i J_iᵀ J_i` (`J_i` the rows of
/// `jacobian`, `w_i` the robust weights).
pub fn information_matrix<const N: usize, const M: usize>(
    jacobian: &SMatrix<f64, M, N>,
    weights: &SVector<f64, M>,
) -> SMatrix<f64, N, N> {
    let mut info = SMatrix::<f64, N, N>::zeros();
    for (row, &w) in jacobian.row_iter().zip(weights.iter()) {
        let r = row.transpose();
        info.ger(w, &r, &r, 1.0);
    }
    info
}

/// The eigen-structure of the information matrix and its pseudo-inverse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CovarianceAnalysis<const N: usize> {
    /// Eigenvalues of `JᵀWJ`, decreasing.
    pub eigenvalues: SVector<f64, N>,
    /// Orthonormal eigenvectors (columns, in the order of `eigenvalues`).
    pub eigenvectors: SMatrix<f64, N, N>,
    /// Eigenvalue cut-off used: `rel_tol * max(largest eigenvalue, 0)`.
    pub threshold: f64,
    /// Number of eigenvalues above `threshold` (the constrained
    /// directions, the first `rank` columns of `eigenvectors`).
    pub rank: usize,
    /// Moore-Penrose pseudo-inverse `sum_{k < rank} v_k v_kᵀ / lambda_k`:
    /// the covariance restricted to the constrained directions (zero along
    /// the unconstrained ones). Equal to `(JᵀWJ)^-1` at full rank.
    pub pseudo_inverse: SMatrix<f64, N, N>,
}

impl<const N: usize> CovarianceAnalysis<N> {
    /// True when every direction is constrained.
    #[inline]
    pub fn is_full_rank(&self) -> bool {
        self.rank == N
    }

    /// The covariance `(JᵀWJ)^-1`, if every direction is constrained.
    #[inline]
    pub fn covariance(&self) -> Option<&SMatrix<f64, N, N>> {
        self.is_full_rank().then_some(&self.pseudo_inverse)
    }

    /// The unconstrained directions (unit vectors in parameter space along
    /// which the cost is flat to first order), weakest last.
    pub fn unconstrained_directions(&self) -> impl Iterator<Item = SVector<f64, N>> + '_ {
        (self.rank..N).map(move |k| self.eigenvectors.column(k).into_owned())
    }
}

/// Eigen-analysis of an information matrix `JᵀWJ` with the relative
/// eigenvalue cut-off `rel_tol` (NaN or negative count as 0). `None` when
/// `information` is not finite.
pub fn covariance_analysis<const N: usize>(
    information: &SMatrix<f64, N, N>,
    rel_tol: f64,
) -> Option<CovarianceAnalysis<N>> {
    let (eigenvalues, eigenvectors) = symmetric_eigen(information)?;
    Some(analysis(eigenvalues, eigenvectors, rel_tol))
}

/// [`covariance_analysis`] with the eigen-decomposition started from the
/// orthonormal basis `start` ([`symmetric_eigen_from`]): the last
/// analysis's eigenvectors, where the information changes little between
/// calls (a filter's ticks), for a fraction of the rotations.
pub fn covariance_analysis_from<const N: usize>(
    information: &SMatrix<f64, N, N>,
    rel_tol: f64,
    start: &SMatrix<f64, N, N>,
) -> Option<CovarianceAnalysis<N>> {
    let (eigenvalues, eigenvectors) = symmetric_eigen_from(information, start)?;
    Some(analysis(eigenvalues, eigenvectors, rel_tol))
}

/// The rank and pseudo-inverse of an eigen-decomposition (eigenvalues
/// decreasing) at the relative cut-off `rel_tol`.
fn analysis<const N: usize>(
    eigenvalues: SVector<f64, N>,
    eigenvectors: SMatrix<f64, N, N>,
    rel_tol: f64,
) -> CovarianceAnalysis<N> {
    let largest = eigenvalues.iter().fold(0.0_f64, |a, &b| a.max(b));
    let threshold = rel_tol.max(0.0) * largest;
    let rank = eigenvalues
        .iter()
        .take_while(|&&l| l > threshold && l > 0.0)
        .count();
    let mut pseudo_inverse = SMatrix::<f64, N, N>::zeros();
    for (k, &lambda) in eigenvalues.iter().enumerate().take(rank) {
        let v = eigenvectors.column(k);
        pseudo_inverse.ger(1.0 / lambda, &v, &v, 1.0);
    }
    CovarianceAnalysis {
        eigenvalues,
        eigenvectors,
        threshold,
        rank,
        pseudo_inverse,
    }
}

/// The covariance `(JᵀWJ)^-1` of an information matrix, or `None` when it
/// is not finite or is rank-deficient at [`DEFAULT_RANK_TOLERANCE`] (use
/// [`covariance_analysis`] to learn which directions are unconstrained).
pub fn covariance<const N: usize>(information: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    let a = covariance_analysis(information, DEFAULT_RANK_TOLERANCE)?;
    a.covariance().copied()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3x2, Vector3};

    #[test]
    fn information_matches_dense_product() {
        let j = Matrix3x2::new(1.0, 2.0, -1.0, 0.5, 3.0, 1.0);
        let w = Vector3::new(1.0, 0.25, 2.0);
        let info = information_matrix(&j, &w);
        let dense = j.transpose() * nalgebra::Matrix3::from_diagonal(&w) * j;
        assert!((info - dense).amax() < 1e-14);
        let cov = covariance(&info).unwrap();
        assert!((cov * info - Matrix2::identity()).amax() < 1e-12);
    }

    #[test]
    fn rank_deficiency_is_reported() {
        // Two identical columns: x1 + x2 is determined, x1 - x2 is not.
        let j = Matrix3x2::new(1.0, 1.0, 2.0, 2.0, -1.0, -1.0);
        let info = information_matrix(&j, &Vector3::repeat(1.0));
        assert!(covariance(&info).is_none());
        let a = covariance_analysis(&info, DEFAULT_RANK_TOLERANCE).unwrap();
        assert_eq!(a.rank, 1);
        assert!(!a.is_full_rank());
        let dirs: std::vec::Vec<_> = a.unconstrained_directions().collect();
        assert_eq!(dirs.len(), 1);
        let s = core::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (dirs[0][0] * dirs[0][1] + 0.5).abs() < 1e-12 && (dirs[0][0].abs() - s).abs() < 1e-12
        );
        // Pseudo-inverse along (1, 1)/sqrt2 with eigenvalue 12.
        assert!((a.pseudo_inverse - Matrix2::repeat(1.0 / 24.0)).amax() < 1e-14);
        assert!(a.pseudo_inverse.iter().all(|v| v.is_finite()));
    }
}
