//! The host's nonlinear elasticity: strain stiffening (issue 8; the
//! `strain_stiffening` feature of [`Features`](crate::Features)).
//!
//! The paper's segment is linear elastic: `M = K_b kappa`, `F = K_a
//! (lambda - 1)` (seed 000 eq. 17). With strain stiffening on, the host's
//! resultants follow its hyperelastic law (seed 001's Yeoh model, or any
//! [`Material`]) instead:
//!
//! - bending: the moment-curvature law of the circular section,
//!   `M(kappa) = int sigma(1 + kappa y) y dA`, each fibre at distance `y`
//!   from the centerline (on the bending plane's normal) in uniaxial
//!   tension or compression at stretch `1 + kappa y`, the neutral axis at
//!   the centerline;
//! - axial: `F(lambda) = A sigma(lambda)`, the uniaxial law (only with C);
//! - twist stays linear (`K_t`).
//!
//! `sigma` is the law's uniaxial nominal stress, scaled so that its
//! small-strain modulus is the body's: `sigma(l) = E P(l) / E0_law`, so
//! the law sets only the *shape* of the nonlinearity, `K_b` and `K_a`
//! (with their overrides) its small-strain scale, and the model reduces to
//! the linear one as the strains go to zero.
//!
//! # The correction
//!
//! The linear state map gives the state the resultants demand, `g(q)`
//! (spec section 5); equilibrium is `q = g(q)`. With the host's law it is
//! `q + Delta(q) = g(q)`, with
//!
//! - `Delta_b = h(kappa) (kx, ky)`, `h(kappa) = M(kappa) / (K_b kappa) - 1`,
//!   `kappa = |(kx, ky)|`;
//! - `Delta_lambda = P(lambda) / E0_law - (lambda - 1)`.
//!
//! With `y = r sin(theta)` the section integral is smooth in `theta`:
//!
//! `h(kappa) = 8 / (pi r kappa) int_0^(pi/2) [s(1 + x) - s(1 - x) - 2 x]
//! sin(theta) cos^2(theta) dtheta`, `x = kappa r sin(theta)`,
//! `s = P / E0_law`,
//!
//! (the `- 2 x` term is the linear law's own moment, subtracted inside the
//! integral so that `h` has no cancellation at small curvature), evaluated
//! by 16-point Gauss-Legendre on `[0, pi/2]` (the integrand is a smooth
//! function of `sin(theta)`; the linear part `int sin^2 cos^2 = pi / 16` is
//! exact). Fibres are kept at stretches `>= MIN_FIBRE_STRETCH`
//! ([`Correction::in_range`] false where a fibre would be compressed past
//! it, `kappa r > 1 - MIN_FIBRE_STRETCH`).

use crate::dual::Dual;
use crate::materials::{Hyperelastic, Material, Mode};
use crate::quadrature::NODES;
use crate::real::Real;
use crate::segment::Segment;
use crate::state::State;

/// Smallest fibre stretch the section integral evaluates (dimensionless);
/// fibres compressed further are held at it.
pub const MIN_FIBRE_STRETCH: f64 = 0.05;

/// `Delta(q)` and its Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Correction {
    /// `Delta(q)` in state units `(1/m, 1/m, -, rad)`; the twist entry is 0.
    pub delta: [f64; 4],
    /// `d Delta_i / d q_j` (zero when not requested).
    pub jacobian: [[f64; 4]; 4],
    /// False when a fibre or the centerline left the law's domain
    /// (stretch below [`MIN_FIBRE_STRETCH`]) and was held at its edge.
    pub in_range: bool,
}

/// Nodes `sin(theta_i)` and weights `w_i (pi/4) sin(theta_i) cos^2(theta_i)`
/// of the section integral on `[0, pi/2]`.
pub(crate) fn section_rule(x: &[f64; NODES], w: &[f64; NODES]) -> [[f64; 2]; NODES] {
    let mut out = [[0.0; 2]; NODES];
    for i in 0..NODES {
        let th = core::f64::consts::FRAC_PI_4 * (x[i] + 1.0);
        let (s, c) = (crate::math::sin(th), crate::math::cos(th));
        out[i] = [s, w[i] * core::f64::consts::FRAC_PI_4 * s * c * c];
    }
    out
}

/// `P(l) / E0_law` (dimensionless), over duals; `l` held at
/// [`MIN_FIBRE_STRETCH`] from below.
fn shape(law: &Material, e0: f64, l: Dual<1>) -> (Dual<1>, bool) {
    let (l, ok) = if l.v < MIN_FIBRE_STRETCH {
        (Dual::cst(MIN_FIBRE_STRETCH), false)
    } else {
        (l, true)
    };
    match law.nominal_stress_real(Mode::Uniaxial, l) {
        Ok(p) => (p * (1.0 / e0), ok),
        Err(_) => (Dual::cst(0.0), false),
    }
}

/// `h(kappa)` and `dh/dkappa` for a section of radius `r` (m).
fn bending_factor(seg: &Segment, kappa: f64) -> (f64, f64, bool) {
    let law = seg.host_law();
    let e0 = law.e0();
    let r = seg.body().radius;
    let k = Dual::<1>::var(kappa, 0);
    let mut sum = Dual::<1>::cst(0.0);
    let mut ok = true;
    for &[s, w] in seg.section_rule() {
        let x = k * (r * s);
        let (up, ok1) = shape(&law, e0, x + 1.0);
        let (down, ok2) = shape(&law, e0, Dual::cst(1.0) - x);
        ok &= ok1 && ok2;
        sum = sum + (up - down - x * 2.0) * w;
    }
    let h = sum * (8.0 / (core::f64::consts::PI * r)) / k;
    (h.v, h.d[0], ok)
}

/// `Delta(q)` of the host's law, and its Jacobian when asked (module docs).
/// Zero when the segment's `strain_stiffening` feature is off.
pub fn correction(seg: &Segment, q: &State, jacobian: bool) -> Correction {
    let mut out = Correction {
        delta: [0.0; 4],
        jacobian: [[0.0; 4]; 4],
        in_range: true,
    };
    let f = seg.features();
    if !f.strain_stiffening {
        return out;
    }
    let (kx, ky) = (q.kx, q.ky);
    let kappa = crate::math::sqrt(kx * kx + ky * ky);
    // below this the correction is O(kappa^3 r^2) ~ 1e-20 1/m: zero
    if kappa > 1e-9 {
        let (h, dh, ok) = bending_factor(seg, kappa);
        out.in_range &= ok;
        out.delta[0] = h * kx;
        out.delta[1] = h * ky;
        if jacobian {
            let k = [kx, ky];
            for i in 0..2 {
                for j in 0..2 {
                    let diag = if i == j { h } else { 0.0 };
                    out.jacobian[i][j] = diag + k[i] * k[j] * dh / kappa;
                }
            }
        }
    }
    // a pinned stretch (Features::free) has no nonlinear part either
    if f.free()[2] {
        let law = seg.host_law();
        let (p, ok) = shape(&law, law.e0(), Dual::var(q.lambda, 0));
        out.in_range &= ok;
        out.delta[2] = p.v - (q.lambda - 1.0);
        if jacobian {
            out.jacobian[2][2] = p.d[0] - 1.0;
        }
    }
    out
}
