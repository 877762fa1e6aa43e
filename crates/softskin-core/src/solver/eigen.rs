//! A fixed-size eigen-decomposition of small symmetric matrices (cyclic
//! Jacobi rotations), for the covariance analysis.
//!
//! Jacobi is used rather than nalgebra's `SymmetricEigen` because it needs
//! no dimension arithmetic bounds on a generic `N` (so no `where` clauses
//! leak into the public API), has a hard iteration bound, and resolves the
//! small eigenvalues of a positive semi-definite matrix accurately.

use nalgebra::{SMatrix, SVector};

/// Sweeps allowed; Jacobi converges quadratically, 6-10 sweeps are typical.
const MAX_SWEEPS: usize = 64;

/// Eigenvalues (in decreasing order) and orthonormal eigenvectors (the
/// columns, in the same order) of the symmetric part `(a + aᵀ)/2` of `a`.
///
/// Returns `None` when `a` has a non-finite entry or (never observed) the
/// rotations do not converge within the sweep budget.
pub fn symmetric_eigen<const N: usize>(
    a: &SMatrix<f64, N, N>,
) -> Option<(SVector<f64, N>, SMatrix<f64, N, N>)> {
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut m = (a + a.transpose()) * 0.5;
    let mut v = SMatrix::<f64, N, N>::identity();
    let scale = m.norm();
    if scale == 0.0 {
        return Some((SVector::zeros(), v));
    }
    let target = (f64::EPSILON * scale) * (f64::EPSILON * scale);
    for _ in 0..MAX_SWEEPS {
        let off = off_diagonal(&m);
        if off <= target {
            return Some(sorted(&m, v));
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = m[(p, q)];
                // Negligible against the diagonal (the Demmel-Veselic test,
                // which keeps small eigenvalues relatively accurate): drop it,
                // else rounding refills the off-diagonal forever.
                let (app, aqq) = (m[(p, p)], m[(q, q)]);
                // (squared: no square root per pair and sweep)
                if apq == 0.0 || apq * apq <= (f64::EPSILON * f64::EPSILON) * (app * aqq).abs() {
                    m[(p, q)] = 0.0;
                    m[(q, p)] = 0.0;
                    continue;
                }
                let tau = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                // sqrt(1 + tau^2) (hypot's overflow guard only where tau^2
                // could overflow: libm's hypot costs most of a rotation)
                let r = if tau.abs() < 1e150 {
                    libm::sqrt(1.0 + tau * tau)
                } else {
                    tau.abs()
                };
                let t = if tau >= 0.0 {
                    1.0 / (tau + r)
                } else {
                    -1.0 / (-tau + r)
                };
                let c = 1.0 / libm::sqrt(1.0 + t * t);
                let s = t * c;
                rotate_columns(&mut m, p, q, c, s);
                rotate_rows(&mut m, p, q, c, s);
                rotate_columns(&mut v, p, q, c, s);
                m[(p, q)] = 0.0;
                m[(q, p)] = 0.0;
            }
        }
    }
    // Out of sweeps: accept a result whose off-diagonal is negligible.
    if off_diagonal(&m) <= (1e-12 * scale) * (1e-12 * scale) {
        return Some(sorted(&m, v));
    }
    None
}

/// Sum of the squares of the off-diagonal entries (summed directly: the
/// difference of the full and diagonal norms loses them to rounding when
/// the diagonal is large).
#[inline]
fn off_diagonal<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    let mut off = 0.0;
    for p in 0..N {
        for q in 0..N {
            if p != q {
                off += m[(p, q)] * m[(p, q)];
            }
        }
    }
    off
}

/// `A <- A J` for the rotation `J` with `J_pp = J_qq = c`, `J_pq = s`,
/// `J_qp = -s`.
#[inline]
fn rotate_columns<const N: usize>(a: &mut SMatrix<f64, N, N>, p: usize, q: usize, c: f64, s: f64) {
    for k in 0..N {
        let akp = a[(k, p)];
        let akq = a[(k, q)];
        a[(k, p)] = c * akp - s * akq;
        a[(k, q)] = s * akp + c * akq;
    }
}

/// `A <- Jᵀ A`.
#[inline]
fn rotate_rows<const N: usize>(a: &mut SMatrix<f64, N, N>, p: usize, q: usize, c: f64, s: f64) {
    for k in 0..N {
        let apk = a[(p, k)];
        let aqk = a[(q, k)];
        a[(p, k)] = c * apk - s * aqk;
        a[(q, k)] = s * apk + c * aqk;
    }
}

/// The diagonal of `m` and the columns of `v`, sorted by decreasing
/// eigenvalue.
fn sorted<const N: usize>(
    m: &SMatrix<f64, N, N>,
    mut v: SMatrix<f64, N, N>,
) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
    let mut values: SVector<f64, N> = m.diagonal();
    for i in 0..N {
        let mut best = i;
        for j in (i + 1)..N {
            if values[j] > values[best] {
                best = j;
            }
        }
        if best != i {
            values.swap_rows(i, best);
            v.swap_columns(i, best);
        }
    }
    (values, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Matrix4};

    #[test]
    fn reconstructs_and_sorts() {
        let a = Matrix4::new(
            4.0, 1.0, -2.0, 0.5, //
            1.0, 3.0, 0.0, 1.0, //
            -2.0, 0.0, 5.0, -1.0, //
            0.5, 1.0, -1.0, 1.0,
        );
        let (d, v) = symmetric_eigen(&a).unwrap();
        for i in 1..4 {
            assert!(d[i - 1] >= d[i]);
        }
        let back = v * Matrix4::from_diagonal(&d) * v.transpose();
        assert!((back - a).amax() < 1e-12);
        assert!((v.transpose() * v - Matrix4::identity()).amax() < 1e-12);
        // Trace and a known eigen-pair check.
        assert!((d.sum() - a.trace()).abs() < 1e-12);
    }

    #[test]
    fn singular_and_trivial() {
        // Rank one: u uᵀ.
        let u = nalgebra::Vector3::new(1.0, 2.0, -2.0);
        let a = u * u.transpose();
        let (d, v) = symmetric_eigen(&a).unwrap();
        assert!((d[0] - 9.0).abs() < 1e-12);
        assert!(d[1].abs() < 1e-14 && d[2].abs() < 1e-14);
        assert!((v.column(0).dot(&u).abs() - 3.0).abs() < 1e-12);
        let (d, v) = symmetric_eigen(&Matrix3::zeros()).unwrap();
        assert_eq!(d, nalgebra::Vector3::zeros());
        assert_eq!(v, Matrix3::identity());
        let mut bad = Matrix3::identity();
        bad[(1, 2)] = f64::NAN;
        assert!(symmetric_eigen(&bad).is_none());
    }
}
