//! The chain estimator's small dense solvers (issue 21), on the leading
//! `n x n` block of fixed `NX x NX` arrays so that a tick touches only the
//! blocks of its own size: Cholesky, its solves and inverse, the
//! equality-constrained step (held bounds and kinks, by the Schur
//! complement) and a small LU. Allocation-free and `no_std`.

#![allow(clippy::needless_range_loop)]

use super::{Kink, Square, Stacked, Vector, Workspace, CHAIN_DIM, MAX_LATENT, NX};

/// Cholesky factor (lower, in place) of the leading `n x n` block of `a`;
/// false when it is not positive definite (or not finite).
pub(super) fn cholesky(a: &mut Square, n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = crate::math::sqrt(d);
        a[j][j] = d;
        for i in j + 1..n {
            let mut v = a[i][j];
            for k in 0..j {
                v -= a[i][k] * a[j][k];
            }
            a[i][j] = v / d;
        }
        for i in 0..j {
            a[i][j] = 0.0;
        }
    }
    true
}

/// Solves `L L^T x = b` in place over the leading `n` entries.
pub(super) fn cholesky_solve(l: &Square, n: usize, b: &mut Vector) {
    for i in 0..n {
        let mut v = b[i];
        for k in 0..i {
            v -= l[i][k] * b[k];
        }
        b[i] = v / l[i][i];
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for k in i + 1..n {
            v -= l[k][i] * b[k];
        }
        b[i] = v / l[i][i];
    }
}

/// `L^-1` (lower) of a lower-triangular factor over the leading `n x n`
/// block (`(L L^T)^-1 = L^-T L^-1`).
pub(super) fn lower_inverse(l: &Square, n: usize, out: &mut Square) {
    for j in 0..n {
        out[j] = [0.0; NX];
    }
    for j in 0..n {
        out[j][j] = 1.0 / l[j][j];
        for i in j + 1..n {
            let mut v = 0.0;
            for k in j..i {
                v -= l[i][k] * out[k][j];
            }
            out[i][j] = v / l[i][i];
        }
    }
}

/// The Gauss-Newton step: `h` minimising `g.h + h^T H h / 2` (`H` the
/// workspace's `h`) with the `fixed` components' steps prescribed and the
/// linear constraints `c + a.h = 0` of the workspace's kinks marked
/// `active`; false where the reduced matrix or the constraints' Schur
/// complement is not positive definite. Only the leading blocks of the
/// workspace's scratch are used.
pub(super) fn constrained_step(
    ws: &mut Workspace,
    g: &Vector,
    fixed: &[Option<f64>; NX],
    n: usize,
    active: &[bool],
    step: &mut Vector,
) -> bool {
    let Workspace {
        h,
        factor,
        reduced,
        schur: s,
        columns: z,
        kinks,
        ..
    } = ws;
    let mut which = [0usize; MAX_LATENT];
    let mut nc = 0;
    for (q, on) in active.iter().enumerate().take(MAX_LATENT) {
        if *on {
            which[nc] = q;
            nc += 1;
        }
    }
    let mut map = [0usize; NX];
    let mut m = 0;
    *step = [0.0; NX];
    for k in 0..n {
        match fixed[k] {
            Some(d) => step[k] = d,
            None => {
                map[m] = k;
                m += 1;
            }
        }
    }
    let mut y = [0.0; NX];
    for p in 0..m {
        let mut rhs = -g[map[p]];
        for k in 0..n {
            if fixed[k].is_some() {
                rhs -= h[map[p]][k] * step[k];
            }
        }
        y[p] = rhs;
    }
    // (nothing held: the normal matrix's own factor)
    let a: &Square = if m == n {
        factor
    } else {
        for p in 0..m {
            for q in 0..m {
                reduced[p][q] = h[map[p]][map[q]];
            }
        }
        if !cholesky(reduced, m) {
            return false;
        }
        reduced
    };
    cholesky_solve(a, m, &mut y);
    if nc > 0 {
        // h = y - Z mu, Z = H^-1 A^T, (A Z) mu = A y - b, b = -c - a_fixed.d
        let mut r = [0.0; NX];
        for i in 0..nc {
            let Kink { c, grad, .. } = &kinks[which[i]];
            for p in 0..m {
                z[i][p] = grad[map[p]];
            }
            cholesky_solve(a, m, &mut z[i]);
            let mut b = -c;
            for k in 0..n {
                if fixed[k].is_some() {
                    b -= grad[k] * step[k];
                }
            }
            let mut ay = 0.0;
            for p in 0..m {
                ay += grad[map[p]] * y[p];
            }
            r[i] = ay - b;
        }
        for i in 0..nc {
            for j in 0..nc {
                let mut v = 0.0;
                for p in 0..m {
                    v += kinks[which[i]].grad[map[p]] * z[j][p];
                }
                s[i][j] = v;
            }
        }
        if !cholesky(s, nc) {
            return false;
        }
        cholesky_solve(s, nc, &mut r);
        for i in 0..nc {
            for p in 0..m {
                y[p] -= z[i][p] * r[i];
            }
        }
    }
    for p in 0..m {
        step[map[p]] = y[p];
    }
    step[..n].iter().all(|v| v.is_finite())
}

/// Solves `A X = B` in place (`B` becomes `X`) over the leading `m x m`
/// block of `A` and the first `k` columns of `B`, by Gaussian elimination
/// with partial pivoting; false where `A` is singular.
pub(super) fn lu_solve<const K: usize>(
    a: &mut Stacked,
    m: usize,
    b: &mut [[f64; K]; CHAIN_DIM],
    k: usize,
) -> bool {
    for col in 0..m {
        let mut p = col;
        for r in col + 1..m {
            if a[r][col].abs() > a[p][col].abs() {
                p = r;
            }
        }
        if !(a[p][col].abs() > 0.0 && a[p][col].is_finite()) {
            return false;
        }
        a.swap(p, col);
        b.swap(p, col);
        let d = a[col][col];
        for r in col + 1..m {
            let f = a[r][col] / d;
            if f == 0.0 {
                continue;
            }
            for c in col..m {
                a[r][c] -= f * a[col][c];
            }
            for c in 0..k {
                b[r][c] -= f * b[col][c];
            }
        }
    }
    for col in (0..m).rev() {
        let d = a[col][col];
        for c in 0..k {
            let mut v = b[col][c];
            for r in col + 1..m {
                v -= a[col][r] * b[r][c];
            }
            b[col][c] = v / d;
        }
    }
    b[..m]
        .iter()
        .all(|row| row[..k].iter().all(|v| v.is_finite()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    #[test]
    fn the_small_solvers_agree_with_nalgebra() {
        let mut h: Square = [[0.0; NX]; NX];
        let n = 5;
        for a in 0..n {
            for b in 0..n {
                h[a][b] = 1.0 / (1.0 + (a + b) as f64) + if a == b { 1.0 } else { 0.0 };
            }
        }
        let m = SMatrix::<f64, 5, 5>::from_fn(|a, b| h[a][b]);
        let mut l = h;
        assert!(cholesky(&mut l, n));
        let mut li: Square = [[0.0; NX]; NX];
        lower_inverse(&l, n, &mut li);
        let reference = m.try_inverse().unwrap();
        for a in 0..n {
            for b in 0..n {
                let v: f64 = (0..n).map(|k| li[k][a] * li[k][b]).sum();
                assert!((v - reference[(a, b)]).abs() < 1e-12);
            }
        }
        let mut rhs = [0.0; NX];
        for a in 0..n {
            rhs[a] = a as f64;
        }
        cholesky_solve(&l, n, &mut rhs);
        let x = reference * nalgebra::SVector::<f64, 5>::from_fn(|r, _| r as f64);
        for a in 0..n {
            assert!((rhs[a] - x[a]).abs() < 1e-12);
        }
        let mut a: Stacked = [[0.0; CHAIN_DIM]; CHAIN_DIM];
        let mut b = [[0.0; 1]; CHAIN_DIM];
        for r in 0..n {
            for c in 0..n {
                a[r][c] = libm::sin(r as f64 - 2.0 * c as f64) + if r == c { 3.0 } else { 0.0 };
            }
            b[r][0] = r as f64;
        }
        let am = SMatrix::<f64, 5, 5>::from_fn(|r, c| a[r][c]);
        let x = am
            .lu()
            .solve(&nalgebra::SVector::<f64, 5>::from_fn(|r, _| r as f64))
            .unwrap();
        assert!(lu_solve(&mut a, n, &mut b, 1));
        for r in 0..n {
            assert!((b[r][0] - x[r]).abs() < 1e-12);
        }
    }
}
