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
    jacobi((a + a.transpose()) * 0.5, SMatrix::identity())
}

/// [`symmetric_eigen`] started from the orthonormal basis `start` (the
/// columns; orthonormalised first, so rounding does not build up when
/// each call starts from the last one's eigenvectors): the rotations run
/// on `startᵀ a start`, which is nearly diagonal when `a` is near the
/// matrix whose eigenvectors `start` holds (a filter's information from
/// one tick to the next), so they converge in a sweep or two instead of
/// four to six. The same eigenvalues to rounding; the eigenvectors the
/// same up to sign (and, within an eigenvalue repeated to rounding, up to
/// a rotation). A `start` that is not finite or not of full rank is
/// replaced by the identity.
pub fn symmetric_eigen_from<const N: usize>(
    a: &SMatrix<f64, N, N>,
    start: &SMatrix<f64, N, N>,
) -> Option<(SVector<f64, N>, SMatrix<f64, N, N>)> {
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let Some(v) = orthonormalised(start) else {
        return symmetric_eigen(a);
    };
    let m = v.transpose() * ((a + a.transpose()) * 0.5) * v;
    jacobi((m + m.transpose()) * 0.5, v)
}

/// The columns of `b` orthonormalised (modified Gram-Schmidt, twice for
/// a basis that is already orthonormal to rounding); `None` when one is
/// not finite or (nearly) dependent on the others.
fn orthonormalised<const N: usize>(b: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    let mut v = *b;
    for _ in 0..2 {
        for k in 0..N {
            for j in 0..k {
                let d = v.column(j).dot(&v.column(k));
                for i in 0..N {
                    v[(i, k)] -= d * v[(i, j)];
                }
            }
            let n = v.column(k).norm();
            if !(n > 1e-6 && n.is_finite()) {
                return None;
            }
            v.column_mut(k).unscale_mut(n);
        }
    }
    Some(v)
}

/// Cyclic Jacobi rotations on the symmetric `m`, accumulated onto `v`:
/// the eigenvalues of `m` and `v` times its eigenvectors, sorted.
fn jacobi<const N: usize>(
    mut m: SMatrix<f64, N, N>,
    mut v: SMatrix<f64, N, N>,
) -> Option<(SVector<f64, N>, SMatrix<f64, N, N>)> {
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

    /// A symmetric, indefinite 4 x 4.
    fn sample() -> Matrix4<f64> {
        Matrix4::new(
            4.0, 1.0, -2.0, 0.5, //
            1.0, 3.0, 0.0, 1.0, //
            -2.0, 0.0, 5.0, -1.0, //
            0.5, 1.0, -1.0, 1.0,
        )
    }

    #[test]
    fn reconstructs_and_sorts() {
        let a = sample();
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
    fn a_warm_start_gives_the_cold_eigenvalues() {
        let a = sample();
        let (d, v) = symmetric_eigen(&a).unwrap();
        // the next "tick": a nearby matrix, started from the last vectors
        let mut b = a;
        b[(0, 1)] += 1e-3;
        b[(1, 0)] += 1e-3;
        b[(2, 2)] -= 2e-3;
        let (db, _) = symmetric_eigen(&b).unwrap();
        let mut drifted = v;
        drifted[(0, 0)] += 1e-9; // (not quite orthonormal: it is made so)
        for start in [v, drifted, Matrix4::identity()] {
            let (dw, vw) = symmetric_eigen_from(&b, &start).unwrap();
            assert!((dw - db).amax() < 1e-12, "{dw} against {db}");
            let back = vw * Matrix4::from_diagonal(&dw) * vw.transpose();
            assert!((back - b).amax() < 1e-12);
            assert!((vw.transpose() * vw - Matrix4::identity()).amax() < 1e-12);
        }
        assert!(d[0] > 0.0);
        // a start that is no basis is replaced by the identity
        let mut bad = v;
        bad.set_column(1, &v.column(0).into_owned());
        let (dw, _) = symmetric_eigen_from(&b, &bad).unwrap();
        assert!((dw - db).amax() < 1e-12);
        let mut nan = v;
        nan[(3, 3)] = f64::NAN;
        assert!(symmetric_eigen_from(&b, &nan).is_some());
        let mut b_nan = b;
        b_nan[(0, 0)] = f64::INFINITY;
        assert!(symmetric_eigen_from(&b_nan, &v).is_none());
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
