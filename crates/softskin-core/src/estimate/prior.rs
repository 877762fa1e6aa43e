//! The filter over ticks (issue 14): what one tick's estimate says about the
//! next, as a Gaussian prior over `z = (e, p / P_max)`, the equilibrium's
//! residual `e = q - g(q, p)` (the model's error, state units) and the
//! scaled pressures.
//!
//! The model error is a first-order Gauss-Markov process per state
//! component, `e_t = a e_(t-1) + w`, `a = exp(-1 / tau)` with `tau` its
//! correlation time in ticks and `w ~ N(0, (1 - a^2) sigma_e^2)`, so that its
//! stationary spread is `sigma_e`: a model that is wrong in a way the
//! sensors see is corrected over ticks, and a direction the sensors do not
//! see decays back to the model (the open-loop prediction) instead of
//! wandering. Unknown pressures take a random walk of `sigma_w` per tick;
//! a measured pressure is a measurement with its own noise `sigma_p` (and
//! no walk: a command can jump), all in information form (an extended Kalman filter whose update is the
//! tick's iterated MAP solve).

use super::tick::FULL;
use crate::segment::MAX_PATHS;
use nalgebra::{Matrix4, SMatrix, SVector};

/// A Gaussian prior over `z` as residual rows: `L^T (z - mean)` with
/// `L L^T` its information. Components that are held (a pinned state
/// component, an actuator slot the segment does not have) carry no row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Prior<const N: usize> {
    mean: SVector<f64, N>,
    lt: SMatrix<f64, N, N>,
    free: [bool; N],
}

impl<const N: usize> Prior<N> {
    /// The prior over the first `N` components of a full Gaussian
    /// `(mean, cov)` over `z` (their marginal), with `extra` added to the
    /// model error's block (the measured pressures' noise, when the tick
    /// holds them); the held components' rows and columns are ignored.
    /// With `cov = C C^T` (Cholesky), the rows are `C^-1 (z - mean)`:
    /// `L^T = C^-1`. `None` when the covariance is not positive definite
    /// on the free components.
    pub fn new(
        mean: &SVector<f64, FULL>,
        cov: &SMatrix<f64, FULL, FULL>,
        free: &[bool; FULL],
        extra: Option<&Matrix4<f64>>,
    ) -> Option<Self> {
        let mut c = cov.fixed_view::<N, N>(0, 0).into_owned();
        if let Some(e) = extra {
            for a in 0..4 {
                for b in 0..4 {
                    c[(a, b)] += e[(a, b)];
                }
            }
        }
        let mut f = [true; N];
        f.copy_from_slice(&free[..N]);
        let mut c = 0.5 * (c + c.transpose());
        hold(&mut c, &f, 1.0);
        let l = c.cholesky()?.l();
        let lt = l.solve_lower_triangular(&SMatrix::<f64, N, N>::identity())?;
        let mut m = SVector::<f64, N>::zeros();
        m.copy_from(&mean.rows(0, N));
        lt.iter().all(|v| v.is_finite()).then_some(Self {
            mean: m,
            lt,
            free: f,
        })
    }

    /// The rows at `z`.
    pub fn residual(&self, z: &SVector<f64, N>) -> SVector<f64, N> {
        let mut d = z - self.mean;
        for (v, f) in d.iter_mut().zip(self.free.iter()) {
            if !f {
                *v = 0.0;
            }
        }
        self.lt * d
    }

    /// The rows' Jacobian from `dz/dx`.
    pub fn jacobian(&self, dz_dx: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut d = *dz_dx;
        for (i, f) in self.free.iter().enumerate() {
            if !f {
                d.row_mut(i).fill(0.0);
            }
        }
        self.lt * d
    }
}

/// Sets the held components' rows and columns to zero, with `diag` on the
/// diagonal.
pub(super) fn hold<const N: usize>(m: &mut SMatrix<f64, N, N>, free: &[bool; N], diag: f64) {
    for (i, f) in free.iter().enumerate() {
        if !f {
            m.row_mut(i).fill(0.0);
            m.column_mut(i).fill(0.0);
            m[(i, i)] = diag;
        }
    }
}

/// The filter's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Process {
    /// `1 / tau` (per tick).
    pub per_tick: f64,
    /// `1 / l_p`, the model error's correlation length in scaled pressure
    /// (per unit of `P_max`).
    pub per_pressure: f64,
    /// `sigma_e^2` per state component (state units squared).
    pub stationary: [f64; 4],
    /// `sigma_w^2` of the scaled pressures.
    pub pressure_walk: f64,
    /// `sigma_p^2` of a measured scaled pressure.
    pub pressure_noise: f64,
}

impl Process {
    /// The model error's decay over one tick in which the scaled pressures
    /// moved by `dp` (Euclidean norm): `a = exp(-1/tau - |dp| / l_p)`. The
    /// model's error is a smooth function of the operating point, so it
    /// is remembered while the pressures stay near, and forgotten across
    /// a jump (a sweep's switch from one actuator to the next).
    pub fn decay(&self, dp: f64) -> f64 {
        libm::exp(-self.per_tick - dp * self.per_pressure)
    }

    /// The measured pressures' noise seen in the model error
    /// `e = q - g(q, p)` through a linearisation's `dz/dx` (its `de/dp`
    /// block, per unit of scaled pressure): `de/dp sigma_p^2 de/dp^T`, the
    /// spread the equilibrium under noisy pressures has (spec section 7).
    pub fn through_pressures(&self, dz_dx: &SMatrix<f64, FULL, FULL>) -> Matrix4<f64> {
        let de_dp = dz_dx.fixed_view::<4, MAX_PATHS>(0, 4);
        de_dp * de_dp.transpose() * self.pressure_noise
    }
}

/// The next tick's prior over the full `z` as a Gaussian `(mean, cov)`:
/// the posterior `(mean, cov)` over `z` carried one
/// tick forward with the model error's decay `decay` (`None`: a cold start,
/// `e ~ N(0, sigma_e^2)` and the pressures `N(0, 1)` in `P_max` units, all
/// but flat over `[0, P_max]` and leaning to a slack actuator where the
/// sensors cannot tell), with the measured scaled pressures in place of the
/// carried ones.
pub(super) fn next(
    posterior: Option<(SVector<f64, FULL>, SMatrix<f64, FULL, FULL>)>,
    decay: f64,
    process: &Process,
    measured: Option<&[f64]>,
) -> (SVector<f64, FULL>, SMatrix<f64, FULL, FULL>) {
    let (mut mean, mut cov) = match posterior {
        Some((m, c)) => (m, c),
        None => {
            let m = SVector::<f64, FULL>::zeros();
            let mut c = SMatrix::<f64, FULL, FULL>::zeros();
            for i in 0..4 {
                c[(i, i)] = process.stationary[i];
            }
            for i in 4..FULL {
                c[(i, i)] = 1.0;
            }
            (m, c)
        }
    };
    if posterior.is_some() {
        let mut a = SVector::<f64, FULL>::repeat(1.0);
        for v in a.iter_mut().take(4) {
            *v = decay;
        }
        for i in 0..FULL {
            mean[i] *= a[i];
            for k in 0..FULL {
                cov[(i, k)] *= a[i] * a[k];
            }
        }
        for i in 0..4 {
            cov[(i, i)] += (1.0 - decay * decay) * process.stationary[i];
        }
        for i in 4..FULL {
            cov[(i, i)] += process.pressure_walk;
        }
    }
    if let Some(p) = measured {
        // A measured pressure is its measurement: the command of a loop can
        // jump, so the walk (and its pull toward the last tick) is dropped.
        for (i, v) in p.iter().enumerate().take(MAX_PATHS) {
            mean[4 + i] = *v;
            cov.row_mut(4 + i).fill(0.0);
            cov.column_mut(4 + i).fill(0.0);
            cov[(4 + i, 4 + i)] = process.pressure_noise;
        }
    }
    (mean, cov)
}

/// `T C T^T` for the posterior's map to `z`, `T = [[A, B], [0, I]]` (the
/// pressure rows are the identity), equal bit for bit to the dense product:
/// the rows of `T C` past the fourth are `C`'s and the columns of
/// `(T C) T^T` past the fourth are `T C`'s (the dense sums add only exact
/// zeros to them when `C` is finite), and the rest are the same sums in the
/// same order. About a third of the dense product's work; the dense product
/// where `T` or `C` is not of that form.
pub(super) fn congruence(
    t: &SMatrix<f64, FULL, FULL>,
    c: &SMatrix<f64, FULL, FULL>,
) -> SMatrix<f64, FULL, FULL> {
    // (column-major: column k's rows past the fourth are e_k's)
    let mut identity_below = true;
    for (k, column) in t.as_slice().chunks_exact(FULL).enumerate() {
        for (i, &v) in column[4..].iter().enumerate() {
            identity_below &= v == if i + 4 == k { 1.0 } else { 0.0 };
        }
    }
    // (a sum that is finite: every entry is; one that overflows only costs
    // the dense product)
    let finite = c.as_slice().iter().fold(0.0, |a, v| a + v).is_finite();
    if !identity_below || !finite {
        return t * c * t.transpose();
    }
    // (the two products written out over the column-major storage, each
    // sum over `k` in order as nalgebra's, its first term peeled: a
    // fraction of its instructions)
    let (ts, cs) = (t.as_slice(), c.as_slice());
    let tcol = |k: usize| -> [f64; 4] {
        [
            ts[k * FULL],
            ts[k * FULL + 1],
            ts[k * FULL + 2],
            ts[k * FULL + 3],
        ]
    };
    let mut m = *c;
    // rows 0..4 of T C: (T C)(r, j) = sum_k T(r, k) C(k, j)
    for j in 0..FULL {
        let cj = &cs[j * FULL..(j + 1) * FULL];
        let t0 = tcol(0);
        let mut acc = [t0[0] * cj[0], t0[1] * cj[0], t0[2] * cj[0], t0[3] * cj[0]];
        for (k, &ckj) in cj.iter().enumerate().skip(1) {
            let tk = tcol(k);
            for r in 0..4 {
                acc[r] += tk[r] * ckj;
            }
        }
        m.as_mut_slice()[j * FULL..j * FULL + 4].copy_from_slice(&acc);
    }
    // columns 0..4 of (T C) T^T: sum_k (T C)(i, k) T(r, k)
    let ms = m.as_slice();
    let mut left = [[0.0; FULL]; 4];
    let t0 = tcol(0);
    for r in 0..4 {
        for i in 0..FULL {
            left[r][i] = ms[i] * t0[r];
        }
    }
    for k in 1..FULL {
        let mk = &ms[k * FULL..(k + 1) * FULL];
        let tk = tcol(k);
        for r in 0..4 {
            for i in 0..FULL {
                left[r][i] += mk[i] * tk[r];
            }
        }
    }
    for (r, lr) in left.iter().enumerate() {
        m.as_mut_slice()[r * FULL..(r + 1) * FULL].copy_from_slice(lr);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random matrix with the posterior map's zero pattern
    /// (identity pressure rows, `na` actuator columns) and a covariance.
    fn sample(seed: u64, na: usize) -> (SMatrix<f64, FULL, FULL>, SMatrix<f64, FULL, FULL>) {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut t = SMatrix::<f64, FULL, FULL>::zeros();
        for i in 0..4 {
            for k in 0..4 + na {
                t[(i, k)] = next() * 10f64.powi((k as i32 % 5) - 2);
            }
        }
        for i in 4..FULL {
            t[(i, i)] = 1.0;
        }
        let mut a = SMatrix::<f64, FULL, FULL>::zeros();
        a.iter_mut().for_each(|v| *v = next());
        (t, a * a.transpose())
    }

    #[test]
    fn the_sparse_congruence_equals_the_dense_product_bit_for_bit() {
        for seed in 0..200 {
            let (t, c) = sample(seed, (seed % 9) as usize);
            let dense = t * c * t.transpose();
            let sparse = congruence(&t, &c);
            for (a, b) in dense.iter().zip(sparse.iter()) {
                assert_eq!(a.to_bits(), b.to_bits(), "seed {seed}: {a} against {b}");
            }
        }
    }
}
