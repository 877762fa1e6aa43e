//! The moment balance of a PneuNet chamber section, after Polygerinos et
//! al. 2015 (IEEE T-RO 31(3), section IV: eqs. for the pressure moment on
//! the distal cap and the wall moment from the hyperelastic stress).
//!
//! At a section through a chamber, the cavity pressure `p` pushes the
//! chamber's end walls apart with the force `p A` acting at the cavity's
//! centroid height `z_c` (`A = chamber_width * chamber_height`,
//! [`PneuNet::cavity_area`], [`PneuNet::cavity_centroid`]). About the
//! strain-limiting plane (the bottom face, `z = 0`) its moment is
//!
//! `M_p = c_p p A z_c`                                               (1)
//!
//! and the walls of the section, bent to curvature `kappa` about that plane,
//! stretch as `lambda(z) = 1 + c_s kappa z` and carry the uniaxial nominal
//! stress `sigma(lambda)` of the material law
//! ([`softskin_core::materials::Hyperelastic::uniaxial`]):
//!
//! `M_w(kappa) = sum_bands b int_z0^z1 sigma(1 + c_s kappa z) z dz`     (2)
//!
//! over the base, side walls and roof ([`PneuNet::wall_bands`]). The bending
//! angle is `theta = kappa L_b` with the walls' stretching length
//! `L_b = n chamber_length` ([`PneuNet::bending_length`]). `c_p` and `c_s`
//! are the calibration factors ([`BendingCalibration`]): `c_p` for what the
//! section balance leaves out (ballooning walls, the end walls' own
//! stiffness), `c_s` for the concentration of stretch in the walls (the
//! same-material base is not inextensible). [`BendingCalibration::FEM`] holds the
//! values fitted against `softskin.spa`'s finite-element runs.
//!
//! `M_w` is increasing in `kappa` while the law is stable (tangent > 0), so
//! `M_w(kappa) = M_p` has one root; [`bend`] brackets it and solves it by
//! Newton's method safeguarded by bisection. At small pressure
//! `sigma ~ E0 (lambda - 1)` and (2) is `c_s E0 I kappa` with `I` the second
//! moment about the bottom face ([`PneuNet::second_moment`]): the closed form
//! [`linear_angle`], `theta = L_b c_p p A z_c / (c_s E0 I)`.
//!
//! The tip: the actuator's whole length `L` is drawn as one arc of angle
//! `theta` (curvature `theta / L`), the end face rotated by `theta`; the
//! tip is the end face's centroid at height `H / 2`, as in the FEM.

use softskin_core::materials::{Hyperelastic, Mode};

use crate::geometry::PneuNet;
use crate::{positive, SpaError};

/// The calibration factors of the moment balance (dimensionless).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BendingCalibration {
    /// `c_p`: scales the pressure moment, eq. (1).
    pub pressure_factor: f64,
    /// `c_s`: scales the wall stretch per curvature, eq. (2).
    pub strain_factor: f64,
}

impl BendingCalibration {
    /// No calibration: the bare section balance (`c_p = c_s = 1`).
    pub const NONE: BendingCalibration = BendingCalibration {
        pressure_factor: 1.0,
        strain_factor: 1.0,
    };

    /// Fitted by least squares on the bending angle of the finer FElupe
    /// runs of `docs/spa.md` (default geometry, 3 mm elements, 2 through
    /// each wall, gravity off, Dragon Skin 10 and 30, 0-30 kPa in 5 kPa
    /// steps), with `c_s` held at 1 (the two-factor fit runs to the linear
    /// limit `c_s -> 0`, see `docs/spa.md`): RMS error 6.4 deg, largest
    /// 8.9 deg. The same values are `softskin.spa.CALIBRATION`.
    pub const FEM: BendingCalibration = BendingCalibration {
        pressure_factor: 3.576,
        strain_factor: 1.0,
    };

    /// Checks both factors (finite, `> 0`).
    pub fn validate(&self) -> Result<(), SpaError> {
        positive("calibration.pressure_factor", self.pressure_factor)?;
        positive("calibration.strain_factor", self.strain_factor)
    }
}

impl Default for BendingCalibration {
    /// [`BendingCalibration::FEM`].
    fn default() -> Self {
        BendingCalibration::FEM
    }
}

/// Settings of the root solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BendingSettings {
    /// Converged when `|M_w - M_p| <= rel_tol * M_p`, or when the bracket
    /// has shrunk to a few ulps (then [`Bending::residual`] says how close
    /// the law's rounding let it get).
    pub rel_tol: f64,
    /// Iteration limit (Newton or bisection steps).
    pub max_iter: usize,
    /// Largest curvature (1/m) the bracket search tries.
    pub max_curvature: f64,
}

impl Default for BendingSettings {
    /// `rel_tol = 1e-10`, `max_iter = 100`, `max_curvature = 1e4 1/m`.
    fn default() -> Self {
        BendingSettings {
            rel_tol: 1e-10,
            max_iter: 100,
            max_curvature: 1e4,
        }
    }
}

impl BendingSettings {
    /// Checks the settings; the error names the field.
    pub fn validate(&self) -> Result<(), SpaError> {
        positive("settings.rel_tol", self.rel_tol)?;
        positive("settings.max_curvature", self.max_curvature)?;
        if self.max_iter == 0 {
            return Err(SpaError::Invalid {
                field: "settings.max_iter",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        Ok(())
    }
}

/// The equilibrium of one pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bending {
    /// Cavity pressure (Pa).
    pub pressure: f64,
    /// Curvature of the chamber walls about the bottom face (1/m).
    pub curvature: f64,
    /// Bending angle `theta = kappa L_b` (rad), toward the base.
    pub angle: f64,
    /// Displacement of the end face's centroid `(dx, dz)` (m): `dz < 0`
    /// toward the base.
    pub tip: [f64; 2],
    /// `|tip|` (m).
    pub tip_displacement: f64,
    /// Engineering strain of the roof's top fibre, `c_s kappa H`.
    pub top_strain: f64,
    /// Uniaxial nominal stress (Pa) there.
    pub top_stress: f64,
    /// Pressure moment `M_p` (N m), eq. (1).
    pub pressure_moment: f64,
    /// Wall moment `M_w` (N m) at the solution, eq. (2).
    pub wall_moment: f64,
    /// Root-solve iterations (0 at zero pressure).
    pub iterations: usize,
    /// Final `|M_w - M_p| / M_p` (0 at zero pressure).
    pub residual: f64,
}

/// 8-point Gauss-Legendre nodes on `[-1, 1]` (positive half) and weights.
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// `(M_w, dM_w/dkappa)` of eq. (2) at curvature `kappa >= 0`, by 8-point
/// Gauss-Legendre quadrature per band; errors on an unstable tangent.
fn wall_moment<M: Hyperelastic>(
    g: &PneuNet,
    m: &M,
    cs: f64,
    kappa: f64,
) -> Result<(f64, f64), SpaError> {
    let mut mw = 0.0;
    let mut dmw = 0.0;
    for (z0, z1, b) in g.wall_bands() {
        let half = 0.5 * (z1 - z0);
        let mid = 0.5 * (z1 + z0);
        for (x, w) in GL_X.iter().zip(GL_W.iter()) {
            for z in [mid - half * x, mid + half * x] {
                let l = 1.0 + cs * kappa * z;
                let s = m.nominal_stress(Mode::Uniaxial, l)?;
                let t = m.tangent(Mode::Uniaxial, l)?;
                if t.is_nan() || t <= 0.0 {
                    return Err(SpaError::Unstable {
                        stretch: l,
                        tangent: t,
                    });
                }
                mw += w * half * b * s * z;
                dmw += w * half * b * t * cs * z * z;
            }
        }
    }
    Ok((mw, dmw))
}

fn check_inputs<M: Hyperelastic>(
    g: &PneuNet,
    m: &M,
    pressure: f64,
    cal: &BendingCalibration,
) -> Result<(), SpaError> {
    g.validate()?;
    m.validate()?;
    cal.validate()?;
    if !(pressure.is_finite() && pressure >= 0.0) {
        return Err(SpaError::Invalid {
            field: "pressure",
            value: pressure,
            reason: "must be finite and >= 0 (the model covers inflation only)",
        });
    }
    Ok(())
}

/// The pressure moment `M_p = c_p p A z_c` (N m), eq. (1).
pub fn pressure_moment(g: &PneuNet, pressure: f64, cal: &BendingCalibration) -> f64 {
    cal.pressure_factor * pressure * g.cavity_area() * g.cavity_centroid()
}

/// The linear-elastic closed form of the bending angle (rad),
/// `theta = L_b c_p p A z_c / (c_s E0 I)`: the small-pressure limit of
/// [`bend`] (module docs), with `E0` the law's small-strain Young's modulus.
pub fn linear_angle<M: Hyperelastic>(
    g: &PneuNet,
    m: &M,
    pressure: f64,
    cal: &BendingCalibration,
) -> Result<f64, SpaError> {
    check_inputs(g, m, pressure, cal)?;
    let kappa =
        pressure_moment(g, pressure, cal) / (cal.strain_factor * m.e0() * g.second_moment());
    Ok(kappa * g.bending_length())
}

/// Tip displacement `(dx, dz)` (m) of the end face's centroid for a bending
/// angle `theta` (rad) spread over the whole length as one arc.
fn tip(g: &PneuNet, theta: f64) -> [f64; 2] {
    let l = g.length;
    // bottom point of the end face: L (sin t / t, -(1 - cos t) / t)
    // (1 - cos t) / t as 2 sin^2(t/2) / t: no cancellation at small t
    let (sinc, cosc) = if theta == 0.0 {
        (1.0, 0.0)
    } else {
        let s = (0.5 * theta).sin();
        (theta.sin() / theta, 2.0 * s * s / theta)
    };
    let h = 0.5 * g.height;
    let x = l * sinc + h * theta.sin();
    let z = -l * cosc + h * theta.cos();
    [x - l, z - h]
}

/// Solves the moment balance `M_w(kappa) = M_p` at one cavity pressure
/// (Pa, `>= 0`) for `geometry` in `material`.
///
/// The root is bracketed from the linear estimate (doubling up to
/// `settings.max_curvature`) and found by Newton's method with the exact
/// tangent of the law, falling back to bisection whenever a step leaves the
/// bracket. Returns [`SpaError::NotConverged`] rather than a best guess when
/// `settings.max_iter` is reached.
pub fn bend<M: Hyperelastic>(
    geometry: &PneuNet,
    material: &M,
    pressure: f64,
    calibration: &BendingCalibration,
    settings: &BendingSettings,
) -> Result<Bending, SpaError> {
    check_inputs(geometry, material, pressure, calibration)?;
    settings.validate()?;
    let g = geometry;
    let cs = calibration.strain_factor;
    let mp = pressure_moment(g, pressure, calibration);
    let finish =
        |kappa: f64, mw: f64, iterations: usize, residual: f64| -> Result<Bending, SpaError> {
            let angle = kappa * g.bending_length();
            let t = tip(g, angle);
            let top_strain = cs * kappa * g.height;
            Ok(Bending {
                pressure,
                curvature: kappa,
                angle,
                tip: t,
                tip_displacement: t[0].hypot(t[1]),
                top_strain,
                top_stress: material.nominal_stress(Mode::Uniaxial, 1.0 + top_strain)?,
                pressure_moment: mp,
                wall_moment: mw,
                iterations,
                residual,
            })
        };
    if mp == 0.0 {
        return finish(0.0, 0.0, 0, 0.0);
    }
    let k_lin = mp / (cs * material.e0() * g.second_moment());
    // bracket [lo, hi] with f(lo) < 0 <= f(hi), f = M_w - M_p
    let mut lo = 0.0;
    let mut hi = k_lin.min(settings.max_curvature);
    loop {
        let (mw, _) = wall_moment(g, material, cs, hi)?;
        if mw >= mp {
            break;
        }
        lo = hi;
        if hi >= settings.max_curvature {
            return Err(SpaError::NoBracket {
                pressure_moment: mp,
                curvature: hi,
            });
        }
        hi = (2.0 * hi).min(settings.max_curvature);
    }
    let mut k = 0.5 * (lo + hi);
    if lo == 0.0 {
        k = hi.min(k_lin);
    }
    let mut residual = f64::INFINITY;
    for it in 1..=settings.max_iter {
        let (mw, dmw) = wall_moment(g, material, cs, k)?;
        let f = mw - mp;
        residual = f.abs() / mp;
        if residual <= settings.rel_tol {
            return finish(k, mw, it, residual);
        }
        if f < 0.0 {
            lo = k;
        } else {
            hi = k;
        }
        let newton = k - f / dmw;
        k = if dmw > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= 4.0 * f64::EPSILON * hi {
            // the root is bracketed to machine precision: what is left of
            // the residual is the law's rounding near l = 1; reported as is
            let (mw, _) = wall_moment(g, material, cs, k)?;
            return finish(k, mw, it, (mw - mp).abs() / mp);
        }
    }
    Err(SpaError::NotConverged {
        iterations: settings.max_iter,
        residual,
    })
}

/// [`bend`] at each pressure (Pa); the first error stops the sweep.
pub fn sweep<M: Hyperelastic>(
    geometry: &PneuNet,
    material: &M,
    pressures: &[f64],
    calibration: &BendingCalibration,
    settings: &BendingSettings,
) -> Result<Vec<Bending>, SpaError> {
    pressures
        .iter()
        .map(|&p| bend(geometry, material, p, calibration, settings))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use softskin_core::materials::{NeoHookean, Yeoh};

    #[test]
    fn tip_of_small_and_quarter_turn() {
        let g = PneuNet::default();
        assert_eq!(tip(&g, 0.0), [0.0, 0.0]);
        // a quarter circle: bottom point at (2L/pi, -2L/pi), end face up-vector (1, 0)
        let t = tip(&g, core::f64::consts::FRAC_PI_2);
        let r = 2.0 * g.length / core::f64::consts::PI;
        assert!((t[0] - (r + 0.5 * g.height - g.length)).abs() < 1e-12);
        assert!((t[1] - (-r - 0.5 * g.height)).abs() < 1e-12);
        // small angles, first order: dz = -L t / 2 (the arc), dx = H t / 2
        // (the end face's rotation moves its centroid forward)
        let t = 1e-7;
        let a = tip(&g, t);
        assert!((a[1] / t + 0.5 * g.length).abs() < 1e-6, "{a:?}");
        assert!((a[0] / t - 0.5 * g.height).abs() < 1e-6, "{a:?}");
    }

    #[test]
    fn wall_moment_against_a_midpoint_sum() {
        let g = PneuNet::default();
        let m = Yeoh::new(36e3, 250.0, 23.0).unwrap();
        let (k, cs) = (12.0, 1.3);
        let (mw, dmw) = wall_moment(&g, &m, cs, k).unwrap();
        let n = 20_000;
        let mut sum = 0.0;
        for (z0, z1, b) in g.wall_bands() {
            let dz = (z1 - z0) / n as f64;
            for i in 0..n {
                let z = z0 + (i as f64 + 0.5) * dz;
                sum += b * m.uniaxial(1.0 + cs * k * z).unwrap() * z * dz;
            }
        }
        assert!((mw / sum - 1.0).abs() < 1e-7, "{mw} vs {sum}");
        // the derivative against a central difference
        let h = 1e-4;
        let fd = (wall_moment(&g, &m, cs, k + h).unwrap().0
            - wall_moment(&g, &m, cs, k - h).unwrap().0)
            / (2.0 * h);
        assert!((dmw / fd - 1.0).abs() < 1e-7);
        let _ = NeoHookean::new(1.0);
    }
}
