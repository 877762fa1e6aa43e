//! Weighted linear least squares by the SVD of the column-normalised
//! design matrix: the exact optimum of the laws that are linear in their
//! constants, the Ogden moduli for fixed exponents, and the normal-matrix
//! inverse `(J^T W J)^-1` behind every covariance.

use nalgebra::{DMatrix, DVector};

/// Smallest admissible ratio of the smallest to the largest singular value
/// of the column-normalised design: below it the parameters count as not
/// determined by the data.
pub const RANK_THRESHOLD: f64 = 1e-10;

/// A factored design matrix `A` (rows: weighted residuals, columns:
/// parameters): `A D^-1 = U S V^T` with `D` the column norms.
#[derive(Clone, Debug)]
pub(crate) struct Factored {
    u: DMatrix<f64>,
    s: DVector<f64>,
    v_t: DMatrix<f64>,
    d: DVector<f64>,
    /// Smallest over largest singular value (0 for a zero or singular
    /// matrix).
    pub ratio: f64,
}

impl Factored {
    /// Factors `a` (`n x p`, `n >= p`).
    pub fn new(a: &DMatrix<f64>) -> Factored {
        let p = a.ncols();
        let mut d = DVector::zeros(p);
        let mut scaled = a.clone();
        for j in 0..p {
            let norm = a.column(j).norm();
            let norm = if norm > 0.0 && norm.is_finite() {
                norm
            } else {
                1.0
            };
            d[j] = norm;
            scaled.column_mut(j).unscale_mut(norm);
        }
        // a non-finite entry (an overflowing stress) or an SVD that does not
        // converge counts as singular
        let svd = if scaled.iter().all(|x| x.is_finite()) {
            scaled.try_svd(true, true, f64::EPSILON, 10_000)
        } else {
            None
        };
        let Some(svd) = svd else {
            return Factored {
                u: DMatrix::zeros(a.nrows(), 0),
                s: DVector::zeros(0),
                v_t: DMatrix::zeros(0, p),
                d,
                ratio: 0.0,
            };
        };
        let s = svd.singular_values.clone();
        let (smax, smin) = s.iter().fold((0.0f64, f64::INFINITY), |(hi, lo), &x| {
            (hi.max(x), lo.min(x))
        });
        let ratio = if smax > 0.0 && smin.is_finite() && s.len() == p {
            smin / smax
        } else {
            0.0
        };
        Factored {
            u: svd.u.unwrap_or_else(|| DMatrix::zeros(a.nrows(), 0)),
            s,
            v_t: svd.v_t.unwrap_or_else(|| DMatrix::zeros(0, p)),
            d,
            ratio,
        }
    }

    /// True when the design determines every parameter
    /// ([`RANK_THRESHOLD`]).
    pub fn full_rank(&self) -> bool {
        self.ratio >= RANK_THRESHOLD && self.u.ncols() == self.s.len()
    }

    /// The least-squares solution `x` of `A x = b` (only meaningful when
    /// [`Factored::full_rank`]).
    pub fn solve(&self, b: &DVector<f64>) -> DVector<f64> {
        let utb = self.u.transpose() * b;
        let z = utb.component_div(&self.s);
        let x = self.v_t.transpose() * z;
        x.component_div(&self.d)
    }

    /// `(A^T A)^-1 = D^-1 V S^-2 V^T D^-1`.
    pub fn normal_inverse(&self) -> DMatrix<f64> {
        let v = self.v_t.transpose();
        let mut vs = v.clone();
        for (j, &sj) in self.s.iter().enumerate() {
            vs.column_mut(j).unscale_mut(sj * sj);
        }
        let mut m = vs * v.transpose();
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                m[(i, j)] /= self.d[i] * self.d[j];
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_inverts_like_the_normal_equations() {
        let a = DMatrix::from_row_slice(4, 2, &[1.0, 1e3, 2.0, 3e3, 3.0, 2e3, 4.0, 5e3]);
        let b = DVector::from_vec(vec![1.0, 2.0, 2.5, 4.5]);
        let f = Factored::new(&a);
        assert!(f.full_rank());
        let ata = a.transpose() * &a;
        let inv = ata.clone().try_inverse().unwrap();
        let x = &inv * (a.transpose() * &b);
        let y = f.solve(&b);
        assert!((x - &y).norm() <= 1e-10 * y.norm());
        let m = f.normal_inverse();
        assert!((m - &inv).norm() <= 1e-9 * inv.norm());
        let singular = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 2.0, 4.0, 3.0, 6.0]);
        assert!(!Factored::new(&singular).full_rank());
        let inf = DMatrix::from_row_slice(2, 1, &[1.0, f64::INFINITY]);
        assert!(!Factored::new(&inf).full_rank());
    }
}
