//! Seed 002 section V: the search of the workspace for rotary actuators,
//! `|phi_z| > 15 deg` and `|u_z| < 0.1 mm` for `P in [0, 1] bar` (the goal
//! of Table V's R1-R3), with the calibrated model.
//!
//! # Objective
//!
//! A design is evaluated by one ramp `0 -> P_max` ([`predict`]): its
//! largest translation `max_P |u_z(P)|` and its largest rotation
//! `max_P |phi_z(P)|` over the ramp's load steps. It meets the goal when
//! `max |phi_z| > phi_min` and `max |u_z| < u_max`. Designs are ranked by
//! the margin score `min(max|phi_z| / phi_min, u_max / max|u_z|)` (> 1
//! exactly when the goal is met; it rewards the balance of both goals
//! rather than either alone).
//!
//! # Search
//!
//! A coarse grid of the workspace ([`SearchSettings::levels`] values of
//! each of `t0, theta0, t_vw, w_vw, n`; designs with overlapping legs are
//! skipped), then a compass (pattern) search from each of the
//! [`SearchSettings::refine`] best distinct grid points on the continuous
//! parameters `t0, theta0, t_vw, w_vw` (`n` kept), starting with half the
//! grid spacing and halving [`SearchSettings::refine_halvings`] times,
//! always inside the workspace. Deterministic; each evaluation is one
//! simulation.
//!
//! Units: Pa, m, rad.

use crate::accuracy::Workspace;
use crate::chamber::{Design, Materials};
use crate::measure::Ramp;
use crate::shell::{check_cap, ShellSettings};
use crate::WrenError;

/// The paper's identified TangoBlackPlus moduli (section IV.C): `E_tb =
/// 1.05 MPa`, `G_tb = 0.47 MPa`, the rest of Table I.
pub const CALIBRATED: Materials = Materials {
    e_tb: 1.05e6,
    g_tb: 0.47e6,
    ..Materials::TABLE1
};

/// The design goal of section V.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Goal {
    /// Minimum rotation to reach, `|phi_z| >` it (rad); paper 15 deg.
    pub min_rotation: f64,
    /// Maximum translation allowed, `|u_z| <` it (m); paper 0.1 mm.
    pub max_translation: f64,
    /// Highest pressure of the range `[0, P]` (Pa); paper 1 bar.
    pub pressure: f64,
}

impl Default for Goal {
    /// `|phi_z| > 15 deg`, `|u_z| < 0.1 mm`, `P in [0, 1] bar`.
    fn default() -> Self {
        Self {
            min_rotation: 15f64.to_radians(),
            max_translation: 0.1e-3,
            pressure: 1e5,
        }
    }
}

/// A design's predicted motion over `[0, P]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// The design.
    pub design: Design,
    /// `max_P |u_z(P)|` (m).
    pub max_abs_u_z: f64,
    /// `max_P |phi_z(P)|` (rad).
    pub max_abs_phi_z: f64,
    /// `u_z` at the top pressure (m).
    pub u_z: f64,
    /// `phi_z` at the top pressure (rad).
    pub phi_z: f64,
    /// The margin score (module docs); `> 1` iff the goal is met.
    pub score: f64,
    /// The goal is met.
    pub feasible: bool,
}

/// Predicts a design's motion over `[0, goal.pressure]` (one ramp).
pub fn predict(
    design: &Design,
    materials: &Materials,
    settings: &ShellSettings,
    goal: &Goal,
) -> Result<Motion, WrenError> {
    validate_goal(goal)?;
    let ramp = Ramp::run(design, materials, settings, goal.pressure)?;
    let mu = ramp.u_z.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let mp = ramp.phi_z.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let score = (mp / goal.min_rotation).min(if mu > 0.0 {
        goal.max_translation / mu
    } else {
        f64::INFINITY
    });
    Ok(Motion {
        design: *design,
        max_abs_u_z: mu,
        max_abs_phi_z: mp,
        u_z: ramp.u_z.last().copied().unwrap_or(0.0),
        phi_z: ramp.phi_z.last().copied().unwrap_or(0.0),
        score,
        feasible: mp > goal.min_rotation && mu < goal.max_translation,
    })
}

fn validate_goal(goal: &Goal) -> Result<(), WrenError> {
    for (field, v) in [
        ("min_rotation", goal.min_rotation),
        ("max_translation", goal.max_translation),
        ("pressure", goal.pressure),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(WrenError::Invalid {
                field,
                value: v,
                reason: "must be positive and finite",
            });
        }
    }
    Ok(())
}

/// Largest coarse-grid level count of any one of `t0, theta0, t_vw, w_vw,
/// n` in [`SearchSettings::levels`] (a count): 100 times the default 10 of
/// `theta0`.
pub const MAX_SEARCH_LEVELS: usize = 1_000;

/// Largest coarse grid, the product of [`SearchSettings::levels`] (a count
/// of designs): 100 times the default `3 x 10 x 3 x 3 x 8 = 2160`. Each
/// grid design is one simulation (~0.3 ms with the default [`ShellSettings`])
/// and is kept for the ranking (~100 bytes): about a minute and 20 MB at
/// the cap.
pub const MAX_GRID_DESIGNS: usize = 216_000;

/// Largest [`SearchSettings::refine`] (a count of compass searches): 100
/// times the default 5; each is some 70 simulations with the defaults.
pub const MAX_REFINE: usize = 500;

/// Largest [`SearchSettings::refine_halvings`] (a count): 5 times the
/// default 4; 20 halvings shrink the compass step to a millionth of the
/// grid spacing, far below the printing accuracy.
pub const MAX_REFINE_HALVINGS: usize = 20;

/// Settings of [`search`]. [`SearchSettings::validate`] checks them, the
/// counts against the `MAX_*` caps of this module; [`search`] calls it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchSettings {
    /// The workspace (its pressure range is ignored: the goal's is used).
    pub workspace: Workspace,
    /// The goal.
    pub goal: Goal,
    /// Coarse-grid levels of `t0, theta0, t_vw, w_vw, n`: each 1 to
    /// [`MAX_SEARCH_LEVELS`], their product at most [`MAX_GRID_DESIGNS`].
    pub levels: [usize; 5],
    /// How many of the best distinct grid designs are refined (at most
    /// [`MAX_REFINE`]).
    pub refine: usize,
    /// Halvings of the compass step (at most [`MAX_REFINE_HALVINGS`]).
    pub refine_halvings: usize,
    /// How many designs to report.
    pub keep: usize,
    /// The finite-difference model's settings (pressure ignored), the
    /// reading of eqs. 9-10 included (default the printed one; see
    /// [`crate::shell::Reading::settings`]).
    pub shell: ShellSettings,
}

impl Default for SearchSettings {
    /// Table II; the paper's goal; grid `3 x 10 x 3 x 3 x 8` (theta0 every
    /// 5 deg, n every 2); 5 refined with 4 halvings; 10 kept.
    fn default() -> Self {
        Self {
            workspace: Workspace::table2(),
            goal: Goal::default(),
            levels: [3, 10, 3, 3, 8],
            refine: 5,
            refine_halvings: 4,
            keep: 10,
            shell: ShellSettings::default(),
        }
    }
}

/// The names of [`SearchSettings::levels`]' entries, in order.
const LEVEL_FIELDS: [&str; 5] = [
    "levels.t0",
    "levels.theta0",
    "levels.t_vw",
    "levels.w_vw",
    "levels.n",
];

impl SearchSettings {
    /// Checks the settings: the goal (positive finite values), every
    /// entry of `levels` 1 to [`MAX_SEARCH_LEVELS`] (named
    /// `levels.t0`, ..., `levels.n`), their product at most
    /// [`MAX_GRID_DESIGNS`], `refine` at most [`MAX_REFINE`],
    /// `refine_halvings` at most [`MAX_REFINE_HALVINGS`], and the shell
    /// settings ([`ShellSettings::validate`], at the goal's pressure). The first
    /// offending field is named ([`WrenError::Invalid`], or
    /// [`WrenError::TooLarge`] with the cap).
    pub fn validate(&self) -> Result<(), WrenError> {
        validate_goal(&self.goal)?;
        for (&l, field) in self.levels.iter().zip(LEVEL_FIELDS) {
            if l == 0 {
                return Err(WrenError::Invalid {
                    field,
                    value: 0.0,
                    reason: "every grid needs at least one level",
                });
            }
            check_cap(field, l, MAX_SEARCH_LEVELS)?;
        }
        let grid = self.levels.iter().fold(1usize, |a, &l| a.saturating_mul(l));
        check_cap("levels (grid designs)", grid, MAX_GRID_DESIGNS)?;
        check_cap("refine", self.refine, MAX_REFINE)?;
        check_cap("refine_halvings", self.refine_halvings, MAX_REFINE_HALVINGS)?;
        ShellSettings {
            pressure: self.goal.pressure,
            ..self.shell
        }
        .validate()
    }
}

/// Result of [`search`].
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    /// The best designs, best first (at most `keep`).
    pub best: Vec<Motion>,
    /// Grid designs evaluated.
    pub grid_evaluated: usize,
    /// Grid designs meeting the goal.
    pub grid_feasible: usize,
    /// Grid designs skipped (overlapping legs).
    pub skipped: usize,
    /// Evaluations of the refinement.
    pub refine_evaluated: usize,
    /// Designs whose simulation diverged (not ranked).
    pub diverged: usize,
}

fn same(a: &Design, b: &Design) -> bool {
    a.n == b.n
        && (a.t0 - b.t0).abs() < 1e-9
        && (a.theta0 - b.theta0).abs() < 1e-9
        && (a.t_vw - b.t_vw).abs() < 1e-9
        && (a.w_vw - b.w_vw).abs() < 1e-9
}

/// Searches the workspace (module docs).
///
/// Errors: invalid materials, settings that fail
/// [`SearchSettings::validate`] (the caps included), and the simulations'
/// errors other than divergence (a diverged design is counted, not ranked).
pub fn search(materials: &Materials, settings: &SearchSettings) -> Result<Search, WrenError> {
    materials.validate()?;
    settings.validate()?;
    let w = &settings.workspace;
    let [l_t0, l_th, l_tvw, l_wvw, l_n] = settings.levels;
    let mut out = Search {
        best: Vec::new(),
        grid_evaluated: 0,
        grid_feasible: 0,
        skipped: 0,
        refine_evaluated: 0,
        diverged: 0,
    };
    let mut all: Vec<Motion> = Vec::new();
    for &t0 in &w.t0.grid(l_t0) {
        for &theta0 in &w.theta0.grid(l_th) {
            for &t_vw in &w.t_vw.grid(l_tvw) {
                for &w_vw in &w.w_vw.grid(l_wvw) {
                    for &n in &w.n_grid(l_n) {
                        let d = Design {
                            n,
                            w_vw,
                            t_vw,
                            theta0,
                            r0: w.r0,
                            t0,
                            l0: w.l0,
                        };
                        if d.validate().is_err() {
                            out.skipped += 1;
                            continue;
                        }
                        match predict(&d, materials, &settings.shell, &settings.goal) {
                            Ok(m) => {
                                out.grid_evaluated += 1;
                                out.grid_feasible += usize::from(m.feasible);
                                all.push(m);
                            }
                            Err(WrenError::Diverged { .. }) => out.diverged += 1,
                            Err(e) => return Err(e),
                        }
                    }
                }
            }
        }
    }
    all.sort_by(|a, b| b.score.total_cmp(&a.score));
    // compass search from the best grid points
    let spacing = |r: &crate::accuracy::Range, l: usize| {
        if l > 1 {
            (r.max - r.min) / (l - 1) as f64
        } else {
            (r.max - r.min) / 2.0
        }
    };
    let steps0 = [
        spacing(&w.t0, l_t0) / 2.0,
        spacing(&w.theta0, l_th) / 2.0,
        spacing(&w.t_vw, l_tvw) / 2.0,
        spacing(&w.w_vw, l_wvw) / 2.0,
    ];
    let ranges = [w.t0, w.theta0, w.t_vw, w.w_vw];
    let mut refined: Vec<Motion> = Vec::new();
    for start in all.iter().take(settings.refine) {
        let mut cur = *start;
        let mut steps = steps0;
        for _ in 0..=settings.refine_halvings {
            let mut improved = true;
            while improved {
                improved = false;
                for k in 0..4 {
                    for sgn in [1.0, -1.0] {
                        if steps[k] <= 0.0 {
                            continue;
                        }
                        let mut d = cur.design;
                        let slot = match k {
                            0 => &mut d.t0,
                            1 => &mut d.theta0,
                            2 => &mut d.t_vw,
                            _ => &mut d.w_vw,
                        };
                        *slot = (*slot + sgn * steps[k]).clamp(ranges[k].min, ranges[k].max);
                        if same(&d, &cur.design) || d.validate().is_err() {
                            continue;
                        }
                        out.refine_evaluated += 1;
                        match predict(&d, materials, &settings.shell, &settings.goal) {
                            Ok(m) if m.score > cur.score => {
                                cur = m;
                                improved = true;
                            }
                            Ok(_) => {}
                            Err(WrenError::Diverged { .. }) => out.diverged += 1,
                            Err(e) => return Err(e),
                        }
                    }
                }
            }
            for s in &mut steps {
                *s /= 2.0;
            }
        }
        refined.push(cur);
    }
    let mut ranked: Vec<Motion> = refined;
    ranked.extend(all);
    ranked.sort_by(|a, b| b.score.total_cmp(&a.score));
    for m in ranked {
        if out.best.len() >= settings.keep {
            break;
        }
        if !out.best.iter().any(|b| same(&b.design, &m.design)) {
            out.best.push(m);
        }
    }
    Ok(out)
}
