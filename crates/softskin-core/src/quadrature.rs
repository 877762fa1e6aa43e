//! Gauss-Legendre quadrature, the fixed rule for path lengths (spec section 3).

/// Number of Gauss-Legendre nodes used for path lengths (eq. 13a).
///
/// The integrand `|dr_k/ds|` is analytic in `s`, so the rule converges
/// exponentially; 16 nodes keep the relative error below 1e-9 over the
/// presets' working range, curvature up to about 20 1/m (a bending angle of
/// 2 rad on a 0.1 m segment) with twist up to 1.5 rad; well inside it the
/// error is at rounding level (`tests/path_length.rs` checks against an
/// extrapolated fine polyline). At a U-bend (kappa ~ 33 1/m) it is ~3e-9.
pub const NODES: usize = 16;

/// Nodes and weights of the `N`-point Gauss-Legendre rule on `[-1, 1]`,
/// computed by Newton's method on the Legendre polynomial `P_N` (to rounding).
pub fn gauss_legendre<const N: usize>() -> ([f64; N], [f64; N]) {
    let mut x = [0.0; N];
    let mut w = [0.0; N];
    let n = N as f64;
    for i in 0..N {
        // Tricomi's initial guess for the i-th root (descending order).
        let mut z = crate::math::cos(core::f64::consts::PI * (i as f64 + 0.75) / (n + 0.5));
        let mut dp = 1.0;
        for _ in 0..100 {
            // Three-term recurrence for P_N(z) and its derivative.
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=N {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if N == 0 {
                1.0
            } else if N == 1 {
                z
            } else {
                p1
            };
            let pnm1 = if N == 1 { 1.0 } else { p0 };
            dp = n * (z * pn - pnm1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[N - 1 - i] = z;
        w[N - 1 - i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_exactly() {
        let (x, w) = gauss_legendre::<NODES>();
        let sw: f64 = w.iter().sum();
        assert!((sw - 2.0).abs() < 1e-14);
        // degree 2N-1 = 31 is exact: integral of x^30 over [-1,1] = 2/31
        let i30: f64 = x.iter().zip(w.iter()).map(|(x, w)| w * x.powi(30)).sum();
        assert!((i30 - 2.0 / 31.0).abs() < 1e-14);
        assert!(x.windows(2).all(|p| p[0] < p[1]));
    }

    #[test]
    fn small_rules() {
        let (x, w) = gauss_legendre::<2>();
        assert!((x[1] - 1.0 / 3f64.sqrt()).abs() < 1e-15);
        assert!((w[0] - 1.0).abs() < 1e-15);
    }
}
