//! Seed 002 section IV: poses, the measurement model and its sensitivities.
//!
//! A *pose* is `rho = (P, t0, R0, L0, theta0, t_vw, w_vw, n)` (section
//! IV.A); the measurements of a pose are the top's `m = (u_z, phi_z)`.
//! Experiments (section IV.C) raise the pressure of one actuator in 0.1 bar
//! increments, so poses come grouped as an [`MeasuredActuator`]: one design measured
//! at several pressures.
//!
//! # Measurement model
//!
//! [`ramp_outputs`] runs **one** [`simulate`] ramp per actuator, from 0 to
//! the actuator's highest pressure in `settings.load_steps` steps, and reads
//! `u_z(P)`, `phi_z(P)` off it by linear interpolation between load steps
//! (exact at pressures on the step grid, e.g. 0.1 bar multiples with
//! `I = 200` to 1 bar; otherwise an `O(dP^2)` interpolation error, far below
//! the scheme's own `O(dP)` error). This is what the experiments do (one
//! ramp per prototype) and costs one simulation per actuator instead of one
//! per pressure. ([`crate::identify::jacobian`] runs one ramp per pressure;
//! the two differ by the scheme's `O(dP)` step-size error only.)
//!
//! # Sensitivities
//!
//! [`sensitivities`] differentiates the measurements numerically with
//! respect to `xi = (E_vw, E_tb, G_vw, G_tb, nu_vw, nu_tb)` (`J_xi = G_xi`
//! of eqs. 14-15) and to `rho` (`J_rho = G_rho`). Steps are relative,
//! `h = 1e-4 |x|`, central differences `O(h^2)`; where the central stencil
//! leaves the domain (Table I's `nu_tb = 0.5` is Poisson's upper limit, a
//! design whose legs would overlap) the second-order one-sided formula is
//! used. `d/dP` comes from the ramp itself: the central difference of the
//! interpolated outputs at `P +- dP` (`dP` the load step), the one-sided
//! second-order one at the ramp's end. `d/dn` is not computed (`n` is an
//! integer known exactly, `dn = 0` in eq. 16): its column is zero.
//!
//! Units: Pa, m, rad.

use crate::chamber::{Design, Materials};
use crate::identify::{Jacobian, NXI};
use crate::shell::{simulate, ShellSettings};
use crate::WrenError;

/// Number of pose parameters `rho = (P, t0, R0, L0, theta0, t_vw, w_vw, n)`.
pub const NRHO: usize = 8;

/// Names of the pose parameters in `rho` order.
pub const RHO_NAMES: [&str; NRHO] = ["P", "t0", "R0", "L0", "theta0", "t_vw", "w_vw", "n"];

/// Relative finite-difference step of [`sensitivities`].
pub const REL_STEP: f64 = 1e-4;

/// One design measured at several pressures (a prototype under a pressure
/// ramp, seed 002 section IV.C).
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredActuator {
    /// Its name (`C1`, `V4`, ...).
    pub name: String,
    /// Its design (SI).
    pub design: Design,
    /// The measured pressures (Pa), each `>= 0`, at least one `> 0`.
    pub pressures: Vec<f64>,
}

impl MeasuredActuator {
    /// An actuator from the millimetre/degree values of the paper's tables
    /// (`R0 = 12 mm`, `L0 = 40 mm` as in section IV.B) and pressures in bar.
    pub fn from_table(
        name: &str,
        t0_mm: f64,
        theta0_deg: f64,
        t_vw_mm: f64,
        w_vw_mm: f64,
        n: u32,
        pressures_bar: &[f64],
    ) -> Self {
        Self {
            name: name.to_string(),
            design: Design {
                n,
                w_vw: w_vw_mm * 1e-3,
                t_vw: t_vw_mm * 1e-3,
                theta0: theta0_deg.to_radians(),
                r0: 12e-3,
                t0: t0_mm * 1e-3,
                l0: 40e-3,
            },
            pressures: pressures_bar.iter().map(|p| p * 1e5).collect(),
        }
    }

    /// Number of measurements (two per pressure).
    pub fn measurement_count(&self) -> usize {
        2 * self.pressures.len()
    }
}

/// Pressures `from, from + 0.1, ..., to` bar (the experiments' 0.1 bar
/// increments), in bar.
pub fn bar_steps(from: f64, to: f64) -> Vec<f64> {
    let k0 = (from * 10.0).round() as i64;
    let k1 = (to * 10.0).round() as i64;
    (k0..=k1).map(|k| k as f64 / 10.0).collect()
}

/// The paper's calibration measurements (Tables III-IV): C1, C2, C3 from
/// the pressure where condition (15) holds (Table III: 0.5, 0.5, 0.6 bar)
/// up to their `Pmax` (Table IV: 0.7, 1.0, 1.2 bar), every 0.1 bar.
pub fn paper_calibration() -> Vec<MeasuredActuator> {
    vec![
        MeasuredActuator::from_table("C1", 3.0, 70.0, 1.0, 2.5, 10, &bar_steps(0.5, 0.7)),
        MeasuredActuator::from_table("C2", 3.0, 70.0, 1.0, 2.5, 18, &bar_steps(0.5, 1.0)),
        MeasuredActuator::from_table("C3", 3.0, 70.0, 1.0, 2.5, 24, &bar_steps(0.6, 1.2)),
    ]
}

/// The paper's verification measurements (section IV.C, Fig. 8): V1-V3 are
/// C1-C3 below their condition-(15) pressure (0.1-0.4, 0.1-0.4,
/// 0.1-0.5 bar); V4-V7 (Table III) from 0.1 bar to their `Pmax`
/// (Table IV: 0.8, 0.8, 1.5, 1.5 bar), every 0.1 bar. The seed does not
/// print the measured pressures; these are the ones its text implies.
pub fn paper_verification() -> Vec<MeasuredActuator> {
    vec![
        MeasuredActuator::from_table("V1", 3.0, 70.0, 1.0, 2.5, 10, &bar_steps(0.1, 0.4)),
        MeasuredActuator::from_table("V2", 3.0, 70.0, 1.0, 2.5, 18, &bar_steps(0.1, 0.4)),
        MeasuredActuator::from_table("V3", 3.0, 70.0, 1.0, 2.5, 24, &bar_steps(0.1, 0.5)),
        MeasuredActuator::from_table("V4", 3.0, 70.0, 1.0, 2.5, 14, &bar_steps(0.1, 0.8)),
        MeasuredActuator::from_table("V5", 3.0, 75.0, 1.0, 2.5, 14, &bar_steps(0.1, 0.8)),
        MeasuredActuator::from_table("V6", 3.0, 79.0, 2.0, 5.0, 12, &bar_steps(0.1, 1.5)),
        MeasuredActuator::from_table("V7", 3.0, 73.0, 2.0, 3.5, 12, &bar_steps(0.1, 1.5)),
    ]
}

fn check_pressures(pressures: &[f64]) -> Result<f64, WrenError> {
    let mut top: f64 = 0.0;
    for &p in pressures {
        if !(p.is_finite() && p >= 0.0) {
            return Err(WrenError::Invalid {
                field: "pressures",
                value: p,
                reason: "pressures must be finite and >= 0",
            });
        }
        top = top.max(p);
    }
    if top <= 0.0 {
        return Err(WrenError::Invalid {
            field: "pressures",
            value: top,
            reason: "at least one pressure must be > 0",
        });
    }
    Ok(top)
}

/// A simulated ramp and the pressures it can be read at.
#[derive(Clone, Debug, PartialEq)]
pub struct Ramp {
    /// Load step `dP` (Pa).
    pub step: f64,
    /// `u_z` at `0, dP, ..., P_max` (m).
    pub u_z: Vec<f64>,
    /// `phi_z` at `0, dP, ..., P_max` (rad).
    pub phi_z: Vec<f64>,
}

impl Ramp {
    /// Runs one ramp to `p_max` (Pa) with `settings` (its pressure replaced).
    pub fn run(
        design: &Design,
        materials: &Materials,
        settings: &ShellSettings,
        p_max: f64,
    ) -> Result<Self, WrenError> {
        let s = ShellSettings {
            pressure: p_max,
            ..*settings
        };
        let sim = simulate(design, materials, &s)?;
        Ok(Self {
            step: p_max / settings.load_steps.max(1) as f64,
            u_z: sim.u_z,
            phi_z: sim.phi_z,
        })
    }

    /// `(u_z, phi_z)` at pressure `p`, linearly interpolated; clamped to
    /// the ramp's range.
    pub fn at(&self, p: f64) -> (f64, f64) {
        let last = self.u_z.len().saturating_sub(1);
        if last == 0 || self.step <= 0.0 {
            return (
                self.u_z.first().copied().unwrap_or(0.0),
                self.phi_z.first().copied().unwrap_or(0.0),
            );
        }
        let x = (p / self.step).clamp(0.0, last as f64);
        let k = (x.floor() as usize).min(last - 1);
        let f = x - k as f64;
        let lerp = |v: &[f64]| v[k] * (1.0 - f) + v[k + 1] * f;
        (lerp(&self.u_z), lerp(&self.phi_z))
    }

    /// `d(u_z, phi_z)/dP` at `p` (module docs), 1/Pa units of the outputs.
    pub fn slope(&self, p: f64) -> (f64, f64) {
        let h = self.step;
        let top = h * self.u_z.len().saturating_sub(1) as f64;
        if h <= 0.0 {
            return (0.0, 0.0);
        }
        if p + h <= top * (1.0 + 1e-12) && p - h >= -1e-12 * top {
            let (a, b) = (self.at(p + h), self.at(p - h));
            ((a.0 - b.0) / (2.0 * h), (a.1 - b.1) / (2.0 * h))
        } else if p - 2.0 * h >= -1e-12 * top {
            let (x0, x1, x2) = (self.at(p), self.at(p - h), self.at(p - 2.0 * h));
            (
                (3.0 * x0.0 - 4.0 * x1.0 + x2.0) / (2.0 * h),
                (3.0 * x0.1 - 4.0 * x1.1 + x2.1) / (2.0 * h),
            )
        } else {
            let (x0, x1, x2) = (self.at(p), self.at(p + h), self.at(p + 2.0 * h));
            (
                (-3.0 * x0.0 + 4.0 * x1.0 - x2.0) / (2.0 * h),
                (-3.0 * x0.1 + 4.0 * x1.1 - x2.1) / (2.0 * h),
            )
        }
    }
}

/// The model's measurements of a design at `pressures` (Pa): `u_z(P_1),
/// phi_z(P_1), u_z(P_2), ...` (m, rad), from one ramp (module docs).
pub fn ramp_outputs(
    design: &Design,
    materials: &Materials,
    settings: &ShellSettings,
    pressures: &[f64],
) -> Result<Vec<f64>, WrenError> {
    let top = check_pressures(pressures)?;
    let ramp = Ramp::run(design, materials, settings, top)?;
    Ok(pressures
        .iter()
        .flat_map(|&p| {
            let (u, f) = ramp.at(p);
            [u, f]
        })
        .collect())
}

/// The model's measurements of several actuators, concatenated in order.
pub fn actuator_outputs(
    actuators: &[MeasuredActuator],
    materials: &Materials,
    settings: &ShellSettings,
) -> Result<Vec<f64>, WrenError> {
    let mut out = Vec::new();
    for a in actuators {
        out.extend(ramp_outputs(&a.design, materials, settings, &a.pressures)?);
    }
    Ok(out)
}

/// Measurements and their derivatives at one design (module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sensitivity {
    /// The pressures (Pa), one pair of rows each.
    pub pressures: Vec<f64>,
    /// The measurements, `u_z(P_1), phi_z(P_1), ...` (m, rad).
    pub measurements: Vec<f64>,
    /// `d m / d xi` per measurement row (`xi` order; m/Pa, rad/Pa, m, rad).
    pub d_xi: Vec<[f64; NXI]>,
    /// `d m / d rho` per measurement row (`rho` order; per Pa, per m, per
    /// rad; the `n` column is zero).
    pub d_rho: Vec<[f64; NRHO]>,
}

/// One column of a numerical derivative: central if both neighbours are
/// admissible, else second-order one-sided; `None` if no stencil fits.
fn fd_column<F>(x0: f64, admissible: impl Fn(f64) -> bool, mut f: F) -> Result<Vec<f64>, WrenError>
where
    F: FnMut(f64) -> Result<Vec<f64>, WrenError>,
{
    let h = if x0 == 0.0 {
        REL_STEP
    } else {
        REL_STEP * x0.abs()
    };
    if admissible(x0 + h) && admissible(x0 - h) {
        let (a, b) = (f(x0 + h)?, f(x0 - h)?);
        Ok(a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect())
    } else if admissible(x0 - 2.0 * h) {
        let (m0, m1, m2) = (f(x0)?, f(x0 - h)?, f(x0 - 2.0 * h)?);
        Ok((0..m0.len())
            .map(|i| (3.0 * m0[i] - 4.0 * m1[i] + m2[i]) / (2.0 * h))
            .collect())
    } else if admissible(x0 + 2.0 * h) {
        let (m0, m1, m2) = (f(x0)?, f(x0 + h)?, f(x0 + 2.0 * h)?);
        Ok((0..m0.len())
            .map(|i| (-3.0 * m0[i] + 4.0 * m1[i] - m2[i]) / (2.0 * h))
            .collect())
    } else {
        Err(WrenError::Invalid {
            field: "sensitivity",
            value: x0,
            reason: "no finite-difference stencil stays inside the domain",
        })
    }
}

fn xi_rows(
    design: &Design,
    materials: &Materials,
    settings: &ShellSettings,
    pressures: &[f64],
) -> Result<Vec<[f64; NXI]>, WrenError> {
    let mut d_xi = vec![[0.0; NXI]; 2 * pressures.len()];
    let xi0 = materials.to_array();
    for j in 0..NXI {
        let at = |x: f64| {
            let mut xi = xi0;
            xi[j] = x;
            Materials::from_array(xi)
        };
        let col = fd_column(
            xi0[j],
            |x| at(x).validate().is_ok(),
            |x| ramp_outputs(design, &at(x), settings, pressures),
        )?;
        for (row, d) in d_xi.iter_mut().zip(col) {
            row[j] = d;
        }
    }
    Ok(d_xi)
}

/// The identification Jacobian `G_xi` of an actuator on the ramp
/// measurement model (module docs), as [`crate::identify::Jacobian`] for
/// [`crate::identify::identifiability`]: `1 + 2 x 6` ramps.
pub fn xi_jacobian(
    actuator: &MeasuredActuator,
    materials: &Materials,
    settings: &ShellSettings,
) -> Result<Jacobian, WrenError> {
    materials.validate()?;
    actuator.design.validate()?;
    let measurements = ramp_outputs(&actuator.design, materials, settings, &actuator.pressures)?;
    let rows = xi_rows(&actuator.design, materials, settings, &actuator.pressures)?;
    Ok(Jacobian {
        pressures: actuator.pressures.clone(),
        measurements,
        rows,
    })
}

/// Sets field `k` of `rho` (1..=6: t0, R0, L0, theta0, t_vw, w_vw).
fn with_rho(design: &Design, k: usize, x: f64) -> Design {
    let mut d = *design;
    match k {
        1 => d.t0 = x,
        2 => d.r0 = x,
        3 => d.l0 = x,
        4 => d.theta0 = x,
        5 => d.t_vw = x,
        _ => d.w_vw = x,
    }
    d
}

fn rho_value(design: &Design, k: usize) -> f64 {
    match k {
        1 => design.t0,
        2 => design.r0,
        3 => design.l0,
        4 => design.theta0,
        5 => design.t_vw,
        _ => design.w_vw,
    }
}

/// Measurements of `design` at `pressures` (Pa) and their derivatives with
/// respect to `xi` and `rho` (module docs): `1 + 2 x 6 + 2 x 6` ramps.
pub fn sensitivities(
    design: &Design,
    materials: &Materials,
    settings: &ShellSettings,
    pressures: &[f64],
) -> Result<Sensitivity, WrenError> {
    let top = check_pressures(pressures)?;
    materials.validate()?;
    design.validate()?;
    let ramp = Ramp::run(design, materials, settings, top)?;
    let nm = 2 * pressures.len();
    let measurements: Vec<f64> = pressures
        .iter()
        .flat_map(|&p| {
            let (u, f) = ramp.at(p);
            [u, f]
        })
        .collect();
    let d_xi = xi_rows(design, materials, settings, pressures)?;
    let mut d_rho = vec![[0.0; NRHO]; nm];
    for (i, &p) in pressures.iter().enumerate() {
        let (du, dphi) = ramp.slope(p);
        d_rho[2 * i][0] = du;
        d_rho[2 * i + 1][0] = dphi;
    }
    for k in 1..=6 {
        let col = fd_column(
            rho_value(design, k),
            |x| with_rho(design, k, x).validate().is_ok(),
            |x| ramp_outputs(&with_rho(design, k, x), materials, settings, pressures),
        )?;
        for (row, d) in d_rho.iter_mut().zip(col) {
            row[k] = d;
        }
    }
    Ok(Sensitivity {
        pressures: pressures.to_vec(),
        measurements,
        d_xi,
        d_rho,
    })
}
