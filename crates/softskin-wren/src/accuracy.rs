//! Seed 002 section IV.B: the calibration conditions (14) and (15) over the
//! design workspace of Table II, the admissible model inaccuracies
//! `dE`, `dnu` (Fig. 6) and the worst-case corner of the workspace.
//!
//! # Condition (14)
//!
//! `for all rho in W: abs(J_xi) dxi <= dx_f - abs(J_rho) drho`, with
//! eq. 19's `dxi = (dE, dE/1000, dE/3, dE/3000, dnu, dnu)`, eq. 16's
//! `drho = (dP, dd, dd, dd, dtheta0, dd, dd, 0)`,
//! `dtheta0 = atan(dd sin(theta0) / L0)`, eq. 18's `dx_f = (0.3 mm, 5 deg)`.
//! Row `k` (`k = u_z, phi_z`) is linear in the two unknowns:
//!
//! ```text
//! a_k dE + b_k dnu <= c_k,
//! a_k = |J_E_vw| + |J_E_tb|/1000 + |J_G_vw|/3 + |J_G_tb|/3000,
//! b_k = |J_nu_vw| + |J_nu_tb|,    c_k = dx_f,k - sum_l |J_rho,kl| drho_l,
//! ```
//!
//! so the admissible `dE` at a sample and a given `dnu` is
//! `(c_k - b_k dnu) / a_k` (negative: no `dE` works, the design and
//! measurement inaccuracies alone exceed the target). Fig. 6 plots, per
//! row, the equality surface over `(theta0, dnu)` at the workspace's worst
//! case over the other parameters; [`condition14`] returns exactly that:
//! for each `theta0` of the grid and each `dnu`, the minimum over the other
//! samples. Reading chosen where the text is unclear: the minimum is taken
//! **per row** (the paper's two panels) and also jointly (both rows), and
//! the "worst-case corner" is the sample where the joint admissible `dE`
//! is smallest at the reference `dnu` over the grid's `theta0`.
//!
//! # Workspace sampling
//!
//! [`Sampling`]: `theta0` on a uniform grid (default 40, 45, ..., 85 deg),
//! `P` on a uniform grid (default 0.25, 0.5, 0.75, 1 bar; `P = 0` is left
//! out: every output and every derivative but `d/dP` vanish there, so the
//! condition only asks `|du/dP| dP <= dx_f`, which the 0.25 bar row covers
//! with margin), and `t0`, `t_vw`, `w_vw`, `n` at `levels` evenly spaced
//! values each (default 2: the corners of Table II; `n` rounded). `R0 = 12
//! mm`, `L0 = 40 mm` (section IV.B). Samples whose legs overlap
//! (`n w_vw > 2 pi R0`, e.g. `n = 24, w_vw = 5 mm`) are not manufacturable
//! and are skipped (counted in [`Condition14::skipped`]). All pressures of
//! a design come from one ramp ([`crate::measure`]).
//!
//! # Condition (15)
//!
//! `for p = 1..N_p: dm + abs(G_rho) drho < abs(G_xi) dxi`, per row, for a
//! given `dxi` (the paper's `dE = 75 MPa`, `dnu = 0.1`): the effect of the
//! parameter tolerance on a measurement must exceed the measurement and
//! design inaccuracies. Reading chosen: a pose satisfies (15) when **both**
//! rows hold; [`condition15`] evaluates it per pressure of an actuator and
//! reports the lowest pressure from which it holds at every higher one
//! (Table III's `P >= 0.5 bar` for C1).
//!
//! Units: Pa, m, rad.

use crate::chamber::{Design, Materials};
use crate::identify::{DPHI_Z, DU_Z, NXI};
use crate::measure::{sensitivities, MeasuredActuator, Sensitivity, NRHO};
use crate::shell::{check_cap, ShellSettings};
use crate::WrenError;
use std::f64::consts::PI;

/// Pressure sensor accuracy, eq. 16: `dP = 0.06 bar` (Pa).
pub const DP: f64 = 0.06e5;
/// Printing accuracy, eq. 16: `dd = 85 um` (m).
pub const DD: f64 = 85e-6;
/// Desired accuracy of `u_z`, eq. 18: 0.3 mm (m).
pub const TARGET_U_Z: f64 = 0.3e-3;
/// Desired accuracy of `phi_z`, eq. 18: 5 deg (rad).
pub const TARGET_PHI_Z: f64 = 5.0 * PI / 180.0;

/// The inaccuracies of eqs. 16-18.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inaccuracies {
    /// Pressure accuracy `dP` (Pa).
    pub dp: f64,
    /// Printing accuracy `dd` (m), for `t0, R0, L0, t_vw, w_vw` and
    /// through eq. 16 for `theta0`.
    pub dd: f64,
    /// Measurement accuracy of `u_z` (m).
    pub du_z: f64,
    /// Measurement accuracy of `phi_z` (rad).
    pub dphi_z: f64,
    /// Desired accuracy `dx_f` of `u_z` (m).
    pub target_u_z: f64,
    /// Desired accuracy `dx_f` of `phi_z` (rad).
    pub target_phi_z: f64,
}

impl Default for Inaccuracies {
    /// The paper's values (eqs. 16-18).
    fn default() -> Self {
        Self {
            dp: DP,
            dd: DD,
            du_z: DU_Z,
            dphi_z: DPHI_Z,
            target_u_z: TARGET_U_Z,
            target_phi_z: TARGET_PHI_Z,
        }
    }
}

impl Inaccuracies {
    /// Eq. 16's `drho` for a design: `(dP, dd, dd, dd, dtheta0, dd, dd, 0)`
    /// with `dtheta0 = atan(dd sin(theta0) / L0)`.
    pub fn drho(&self, design: &Design) -> [f64; NRHO] {
        let dth = (self.dd * design.theta0.sin() / design.l0).atan();
        [
            self.dp, self.dd, self.dd, self.dd, dth, self.dd, self.dd, 0.0,
        ]
    }

    fn validate(&self) -> Result<(), WrenError> {
        for (field, v) in [
            ("dp", self.dp),
            ("dd", self.dd),
            ("du_z", self.du_z),
            ("dphi_z", self.dphi_z),
            ("target_u_z", self.target_u_z),
            ("target_phi_z", self.target_phi_z),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(WrenError::Invalid {
                    field,
                    value: v,
                    reason: "inaccuracies must be finite and >= 0",
                });
            }
        }
        Ok(())
    }
}

/// Eq. 19: `dxi = (dE, dE/1000, dE/3, dE/3000, dnu, dnu)`.
pub fn dxi(de: f64, dnu: f64) -> [f64; NXI] {
    [de, de / 1000.0, de / 3.0, de / 3000.0, dnu, dnu]
}

/// A closed interval `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
}

impl Range {
    /// `levels` evenly spaced values from `min` to `max` (`min` alone if
    /// `levels <= 1`).
    pub fn grid(&self, levels: usize) -> Vec<f64> {
        if levels <= 1 || self.max == self.min {
            return vec![self.min];
        }
        (0..levels)
            .map(|k| self.min + (self.max - self.min) * k as f64 / (levels - 1) as f64)
            .collect()
    }
}

/// The design workspace `W` (Table II, section IV.B). SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Workspace {
    /// Pressure (Pa).
    pub pressure: Range,
    /// Wall thickness (m).
    pub t0: Range,
    /// Leg angle (rad).
    pub theta0: Range,
    /// Leg thickness (m).
    pub t_vw: Range,
    /// Leg width (m).
    pub w_vw: Range,
    /// Leg count (integers in it).
    pub n: (u32, u32),
    /// Chamber radius, fixed (m).
    pub r0: f64,
    /// Chamber length, fixed (m).
    pub l0: f64,
}

impl Workspace {
    /// Table II: `P in [0, 1] bar, t0 in [3, 4] mm, theta0 in [40, 85] deg,
    /// t_vw in [1, 2] mm, w_vw in [2.5, 5] mm, n in [10, 24]`, `R0 = 12 mm`,
    /// `L0 = 40 mm`.
    pub fn table2() -> Self {
        Self {
            pressure: Range { min: 0.0, max: 1e5 },
            t0: Range {
                min: 3e-3,
                max: 4e-3,
            },
            theta0: Range {
                min: 40f64.to_radians(),
                max: 85f64.to_radians(),
            },
            t_vw: Range {
                min: 1e-3,
                max: 2e-3,
            },
            w_vw: Range {
                min: 2.5e-3,
                max: 5e-3,
            },
            n: (10, 24),
            r0: 12e-3,
            l0: 40e-3,
        }
    }

    /// Table II with `theta0` reduced to `[70, 85] deg` (section IV.B).
    pub fn reduced() -> Self {
        Self {
            theta0: Range {
                min: 70f64.to_radians(),
                max: 85f64.to_radians(),
            },
            ..Self::table2()
        }
    }

    /// `levels` leg counts evenly spread over `n` (rounded, deduplicated).
    pub fn n_grid(&self, levels: usize) -> Vec<u32> {
        let r = Range {
            min: f64::from(self.n.0),
            max: f64::from(self.n.1),
        };
        let mut v: Vec<u32> = r.grid(levels).iter().map(|x| x.round() as u32).collect();
        v.dedup();
        v
    }
}

/// Largest [`Sampling::theta0_levels`] (a count): 100 times the default 10.
pub const MAX_THETA0_LEVELS: usize = 1_000;

/// Largest [`Sampling::levels`] (a count): 10 times the default 2 (the
/// corners); each of `t0, t_vw, w_vw, n` takes that many values, so a
/// `theta0` costs up to `levels^4` designs.
pub const MAX_LEVELS: usize = 20;

/// Largest number of designs condition (14) evaluates,
/// `theta0_levels * levels^4` (a count): 100 times the default 160. Each
/// design costs one sensitivity analysis (about 15 ramps, ~8 ms with the
/// default [`ShellSettings`]): about 2 minutes at the cap.
pub const MAX_DESIGNS: usize = 16_000;

/// Largest number of [`Sampling::pressures`] (a count): 100 times the
/// default 4.
pub const MAX_PRESSURES: usize = 400;

/// Largest number of [`Sampling::dnu`] values (a count): 100 times
/// Fig. 6's 9 is 900; capped at 400 so that the map's cells (`designs *
/// pressures * dnu`) stay within seconds to a minute at the caps.
pub const MAX_DNU: usize = 400;

/// How the workspace is sampled for condition (14) (module docs).
/// [`Sampling::validate`] checks it, the counts against the `MAX_*` caps
/// of this module; [`condition14`] calls it.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampling {
    /// Number of `theta0` values (uniform over the workspace's range), 1 to
    /// [`MAX_THETA0_LEVELS`].
    pub theta0_levels: usize,
    /// The pressures (Pa), each in `(0, P_max]`; 1 to [`MAX_PRESSURES`] of
    /// them.
    pub pressures: Vec<f64>,
    /// Levels of each of `t0`, `t_vw`, `w_vw`, `n` (2 = corners), 1 to
    /// [`MAX_LEVELS`]; with `theta0_levels` at most [`MAX_DESIGNS`]
    /// designs.
    pub levels: usize,
    /// `dnu` values for the map (-), at most [`MAX_DNU`].
    pub dnu: Vec<f64>,
    /// The `dnu` at which the worst-case corner is sought (-).
    pub reference_dnu: f64,
}

impl Default for Sampling {
    /// `theta0` every 5 deg (10 values over Table II), `P = 0.25, 0.5,
    /// 0.75, 1 bar`, corners of `t0, t_vw, w_vw, n`, `dnu = 0, 0.05, ...,
    /// 0.4` (Fig. 6's axis), reference `dnu = 0.1`.
    fn default() -> Self {
        Self {
            theta0_levels: 10,
            pressures: vec![0.25e5, 0.5e5, 0.75e5, 1e5],
            levels: 2,
            dnu: (0..=8).map(|k| 0.05 * k as f64).collect(),
            reference_dnu: 0.1,
        }
    }
}

impl Sampling {
    /// Checks the sampling: `theta0_levels` and `levels` at least 1 and at
    /// most [`MAX_THETA0_LEVELS`], [`MAX_LEVELS`], their designs
    /// `theta0_levels * levels^4` at most [`MAX_DESIGNS`], 1 to
    /// [`MAX_PRESSURES`] positive finite pressures, at most [`MAX_DNU`]
    /// `dnu` values, every `dnu` (and the reference) finite and `>= 0`.
    /// The first offending field is named ([`WrenError::Invalid`], or
    /// [`WrenError::TooLarge`] with the cap).
    pub fn validate(&self) -> Result<(), WrenError> {
        if self.theta0_levels == 0 {
            return Err(WrenError::Invalid {
                field: "theta0_levels",
                value: 0.0,
                reason: "need at least one theta0",
            });
        }
        check_cap("theta0_levels", self.theta0_levels, MAX_THETA0_LEVELS)?;
        if self.levels == 0 {
            return Err(WrenError::Invalid {
                field: "levels",
                value: 0.0,
                reason: "need at least one level",
            });
        }
        check_cap("levels", self.levels, MAX_LEVELS)?;
        let designs = self
            .theta0_levels
            .saturating_mul(self.levels.saturating_pow(4));
        check_cap("designs (theta0_levels * levels^4)", designs, MAX_DESIGNS)?;
        if self.pressures.is_empty() {
            return Err(WrenError::Invalid {
                field: "pressures",
                value: 0.0,
                reason: "need at least one pressure",
            });
        }
        check_cap("pressures", self.pressures.len(), MAX_PRESSURES)?;
        for &p in &self.pressures {
            if !(p.is_finite() && p > 0.0) {
                return Err(WrenError::Invalid {
                    field: "pressures",
                    value: p,
                    reason: "pressures must be positive and finite",
                });
            }
        }
        check_cap("dnu", self.dnu.len(), MAX_DNU)?;
        for &v in self.dnu.iter().chain([&self.reference_dnu]) {
            if !(v.is_finite() && v >= 0.0) {
                return Err(WrenError::Invalid {
                    field: "dnu",
                    value: v,
                    reason: "dnu must be finite and >= 0",
                });
            }
        }
        Ok(())
    }
}

/// One workspace sample's condition (14) coefficients, per row
/// (`[u_z, phi_z]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkspaceSample {
    /// The design.
    pub design: Design,
    /// The pressure (Pa).
    pub pressure: f64,
    /// `a_k` (row units per Pa).
    pub a: [f64; 2],
    /// `b_k` (row units).
    pub b: [f64; 2],
    /// `c_k` (m, rad).
    pub c: [f64; 2],
}

impl WorkspaceSample {
    /// Admissible `dE` (Pa) of row `k` at `dnu`: `(c_k - b_k dnu) / a_k`
    /// (`+inf` if the row does not depend on `dE`).
    pub fn admissible_de(&self, k: usize, dnu: f64) -> f64 {
        let num = self.c[k] - self.b[k] * dnu;
        if self.a[k] > 0.0 {
            num / self.a[k]
        } else if num >= 0.0 {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        }
    }
}

/// Result of [`condition14`].
#[derive(Clone, Debug, PartialEq)]
pub struct Condition14 {
    /// The `theta0` grid (rad).
    pub theta0: Vec<f64>,
    /// The `dnu` grid (-).
    pub dnu: Vec<f64>,
    /// `de_max[k][i][l]`: admissible `dE` (Pa) of row `k` (`u_z`, `phi_z`)
    /// at `theta0[i]`, `dnu[l]`, minimum over the other samples (Fig. 6).
    pub de_max: [Vec<Vec<f64>>; 2],
    /// Both rows: `min(de_max[0], de_max[1])`.
    pub de_max_joint: Vec<Vec<f64>>,
    /// Per `theta0`, the sample where the joint admissible `dE` at the
    /// reference `dnu` is smallest.
    pub worst_per_theta0: Vec<WorkspaceSample>,
    /// The overall worst sample at the reference `dnu` (the worst-case corner).
    pub worst: Option<WorkspaceSample>,
    /// The reference `dnu`.
    pub reference_dnu: f64,
    /// Samples evaluated.
    pub evaluated: usize,
    /// Samples skipped because their legs overlap.
    pub skipped: usize,
}

impl Condition14 {
    /// The joint admissible `dE` (Pa) at the reference `dnu` over the
    /// `theta0` values of the grid inside `[lo, hi]` (rad): the minimum.
    pub fn admissible_de_over(&self, lo: f64, hi: f64) -> f64 {
        self.worst_per_theta0
            .iter()
            .zip(&self.theta0)
            .filter(|(_, &t)| t >= lo - 1e-12 && t <= hi + 1e-12)
            .map(|(s, _)| {
                s.admissible_de(0, self.reference_dnu)
                    .min(s.admissible_de(1, self.reference_dnu))
            })
            .fold(f64::INFINITY, f64::min)
    }
}

fn coefficients(
    sens: &Sensitivity,
    row: usize,
    design: &Design,
    inacc: &Inaccuracies,
) -> (f64, f64, f64) {
    let we = dxi(1.0, 0.0);
    let wn = dxi(0.0, 1.0);
    let jx = &sens.d_xi[row];
    let jr = &sens.d_rho[row];
    let a: f64 = (0..NXI).map(|j| jx[j].abs() * we[j]).sum();
    let b: f64 = (0..NXI).map(|j| jx[j].abs() * wn[j]).sum();
    let drho = inacc.drho(design);
    let design_term: f64 = (0..NRHO).map(|l| jr[l].abs() * drho[l]).sum();
    let target = if row % 2 == 0 {
        inacc.target_u_z
    } else {
        inacc.target_phi_z
    };
    (a, b, target - design_term)
}

/// Condition (14) over the sampled workspace (module docs).
///
/// Errors: invalid inaccuracies, materials, sampling
/// ([`Sampling::validate`], the caps included) or settings
/// ([`ShellSettings::validate`]), a workspace without a manufacturable design,
/// and the simulations' errors.
pub fn condition14(
    workspace: &Workspace,
    sampling: &Sampling,
    materials: &Materials,
    inaccuracies: &Inaccuracies,
    settings: &ShellSettings,
) -> Result<Condition14, WrenError> {
    inaccuracies.validate()?;
    materials.validate()?;
    sampling.validate()?;
    // the ramps run to the highest sampled pressure (settings' own ignored)
    let top = sampling.pressures.iter().fold(0.0_f64, |a, &p| a.max(p));
    ShellSettings {
        pressure: top,
        ..*settings
    }
    .validate()?;
    let thetas = workspace.theta0.grid(sampling.theta0_levels);
    let lv = sampling.levels;
    let (t0s, tvws, wvws, ns) = (
        workspace.t0.grid(lv),
        workspace.t_vw.grid(lv),
        workspace.w_vw.grid(lv),
        workspace.n_grid(lv),
    );
    let nd = sampling.dnu.len();
    let mut out = Condition14 {
        theta0: thetas.clone(),
        dnu: sampling.dnu.clone(),
        de_max: [
            vec![vec![f64::INFINITY; nd]; thetas.len()],
            vec![vec![f64::INFINITY; nd]; thetas.len()],
        ],
        de_max_joint: vec![vec![f64::INFINITY; nd]; thetas.len()],
        worst_per_theta0: Vec::with_capacity(thetas.len()),
        worst: None,
        reference_dnu: sampling.reference_dnu,
        evaluated: 0,
        skipped: 0,
    };
    let joint = |s: &WorkspaceSample| {
        s.admissible_de(0, sampling.reference_dnu)
            .min(s.admissible_de(1, sampling.reference_dnu))
    };
    for (i, &theta0) in thetas.iter().enumerate() {
        let mut worst_here: Option<WorkspaceSample> = None;
        for &t0 in &t0s {
            for &t_vw in &tvws {
                for &w_vw in &wvws {
                    for &n in &ns {
                        let design = Design {
                            n,
                            w_vw,
                            t_vw,
                            theta0,
                            r0: workspace.r0,
                            t0,
                            l0: workspace.l0,
                        };
                        if design.validate().is_err() {
                            out.skipped += sampling.pressures.len();
                            continue;
                        }
                        let sens =
                            sensitivities(&design, materials, settings, &sampling.pressures)?;
                        for (pi, &pressure) in sampling.pressures.iter().enumerate() {
                            let (a0, b0, c0) = coefficients(&sens, 2 * pi, &design, inaccuracies);
                            let (a1, b1, c1) =
                                coefficients(&sens, 2 * pi + 1, &design, inaccuracies);
                            let s = WorkspaceSample {
                                design,
                                pressure,
                                a: [a0, a1],
                                b: [b0, b1],
                                c: [c0, c1],
                            };
                            out.evaluated += 1;
                            for (l, &dnu) in sampling.dnu.iter().enumerate() {
                                for k in 0..2 {
                                    let v = s.admissible_de(k, dnu);
                                    let cell = &mut out.de_max[k][i][l];
                                    *cell = cell.min(v);
                                }
                                let j = &mut out.de_max_joint[i][l];
                                *j = j.min(s.admissible_de(0, dnu).min(s.admissible_de(1, dnu)));
                            }
                            if worst_here.as_ref().is_none_or(|w| joint(&s) < joint(w)) {
                                worst_here = Some(s);
                            }
                        }
                    }
                }
            }
        }
        if let Some(w) = worst_here {
            if out.worst.as_ref().is_none_or(|o| joint(&w) < joint(o)) {
                out.worst = Some(w);
            }
            out.worst_per_theta0.push(w);
        } else {
            return Err(WrenError::Invalid {
                field: "workspace",
                value: theta0,
                reason: "no manufacturable design in the sampled workspace",
            });
        }
    }
    Ok(out)
}

/// Condition (15) at one pressure of an actuator, per row (`[u_z, phi_z]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition15Row {
    /// The pressure (Pa).
    pub pressure: f64,
    /// `dm_k + sum_l |G_rho,kl| drho_l` (m, rad).
    pub noise: [f64; 2],
    /// `sum_j |G_xi,kj| dxi_j` (m, rad).
    pub signal: [f64; 2],
    /// Both rows hold (`noise < signal`).
    pub holds: bool,
}

/// Result of [`condition15`] for one actuator.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition15 {
    /// The actuator's name.
    pub name: String,
    /// One entry per pressure, in the actuator's order.
    pub rows: Vec<Condition15Row>,
    /// The lowest of the actuator's pressures from which (15) holds at
    /// every higher one (Pa); `None` if it fails at the highest.
    pub min_pressure: Option<f64>,
}

/// The pressures over which the identification checks condition (15) on
/// a calibration actuator (section IV.B: 0.1 to 1 bar in the paper's
/// 0.1-bar increments), Pa.
pub fn condition15_ramp() -> Vec<f64> {
    (1..=10).map(|k| f64::from(k) * 1e4).collect()
}

/// Condition (15) for `actuator`'s design over [`condition15_ramp`]
/// (its own pressures ignored), for a given `dxi`.
pub fn condition15_on_ramp(
    actuator: &MeasuredActuator,
    materials: &Materials,
    dxi: &[f64; NXI],
    inaccuracies: &Inaccuracies,
    settings: &ShellSettings,
) -> Result<Condition15, WrenError> {
    let ramp = MeasuredActuator {
        pressures: condition15_ramp(),
        ..actuator.clone()
    };
    condition15(&ramp, materials, dxi, inaccuracies, settings)
}

impl Condition15 {
    /// The lowest pressure (Pa) from which row `k` alone (`0`: `u_z`,
    /// `1`: `phi_z`) satisfies (15) at every higher pressure; `None` if it
    /// fails at the highest (or `k > 1`).
    pub fn row_min_pressure(&self, k: usize) -> Option<f64> {
        if k > 1 {
            return None;
        }
        let mut order: Vec<&Condition15Row> = self.rows.iter().collect();
        order.sort_by(|a, b| a.pressure.total_cmp(&b.pressure));
        let mut p = None;
        for r in order.iter().rev() {
            if r.noise[k] < r.signal[k] {
                p = Some(r.pressure);
            } else {
                break;
            }
        }
        p
    }
}

/// Condition (15) for an actuator at its pressures, for a given `dxi`
/// (e.g. [`dxi`]`(75e6, 0.1)`, the paper's choice).
pub fn condition15(
    actuator: &MeasuredActuator,
    materials: &Materials,
    dxi: &[f64; NXI],
    inaccuracies: &Inaccuracies,
    settings: &ShellSettings,
) -> Result<Condition15, WrenError> {
    inaccuracies.validate()?;
    for &d in dxi {
        if !(d.is_finite() && d >= 0.0) {
            return Err(WrenError::Invalid {
                field: "dxi",
                value: d,
                reason: "parameter accuracies must be finite and >= 0",
            });
        }
    }
    let sens = sensitivities(&actuator.design, materials, settings, &actuator.pressures)?;
    let drho = inaccuracies.drho(&actuator.design);
    let dm = [inaccuracies.du_z, inaccuracies.dphi_z];
    let rows: Vec<Condition15Row> = actuator
        .pressures
        .iter()
        .enumerate()
        .map(|(i, &pressure)| {
            let mut noise = [0.0; 2];
            let mut signal = [0.0; 2];
            for k in 0..2 {
                let r = 2 * i + k;
                noise[k] = dm[k]
                    + (0..NRHO)
                        .map(|l| sens.d_rho[r][l].abs() * drho[l])
                        .sum::<f64>();
                signal[k] = (0..NXI).map(|j| sens.d_xi[r][j].abs() * dxi[j]).sum();
            }
            Condition15Row {
                pressure,
                noise,
                signal,
                holds: noise[0] < signal[0] && noise[1] < signal[1],
            }
        })
        .collect();
    let mut order: Vec<&Condition15Row> = rows.iter().collect();
    order.sort_by(|a, b| a.pressure.total_cmp(&b.pressure));
    let mut min_pressure = None;
    for r in order.iter().rev() {
        if r.holds {
            min_pressure = Some(r.pressure);
        } else {
            break;
        }
    }
    Ok(Condition15 {
        name: actuator.name.clone(),
        rows,
        min_pressure,
    })
}
