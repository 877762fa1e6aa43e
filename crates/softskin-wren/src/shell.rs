//! The incremental finite-difference model of the pressurised orthotropic
//! chamber (seed 002 section III.B, eqs. 6-11, after Orgill and Wilson).
//!
//! The wall is a membrane of revolution, nodes `j = 1..J` at
//! `z = (j-1) L0/(J-1)` (undeformed), the base (`j = 1`) clamped, the top
//! (`j = J`) a rigid disc: no radial displacement there, free to translate
//! (`u_z`) and turn (`phi_z`). The pressure rises to `P` in `I` equal steps
//! `dP = P/I`. Each step uses the geometry of the previous one (radius `R`,
//! thickness `t`, segment lengths `dz`, fibre angle `theta`, meridian slope
//! `alpha` and curvature radius `rho`) and then updates it (eq. 10).
//!
//! # Readings of the garbled equations (and why)
//!
//! **Eq. 6, stresses.** Read against membrane theory of shells of
//! revolution: with second principal radius `r2 = R / cos(alpha)` (normal
//! to the axis) and meridional curvature `kappa = u_r'' cos^3(alpha) = 1/rho`
//! (`rho` as printed in eq. 10, `rho = (1 + tan^2 alpha)^{3/2} / u_r''`),
//! axial equilibrium of the part above a section and the normal equilibrium
//! `N_phi/r1 + N_theta/r2 = P` give
//!
//! ```text
//! d_sigma_zz = dP r2 / (2 t)               = dP R / (2 t cos(alpha))
//! d_sigma_tt = dP r2 / t (1 + r2/(2 rho))  = dP R / (t cos(alpha)) (1 + R/(2 rho cos(alpha)))
//! ```
//!
//! The printed `1 - R/(2 rho)` has the wrong sign for the printed `rho`: a
//! bulge (`u_r'' < 0`, `rho < 0`) must *relieve* the hoop stress (it is
//! sphere-like), the printed sign raises it. That is anti-diffusion in the
//! load "time" and the scheme blows up (before 1 bar for `theta0 >= 25 deg`,
//! see `shared/spec/parameters.md`); the sign used here makes the curvature
//! term a diffusion, stable under the explicit-step limit below. The printed
//! `cos 2(alpha)` is read as the membrane value `1/cos(alpha)`; `cos^2` or
//! `cos(2 alpha)` readings differ from it at order `alpha^2` only, and
//! `cos(2 alpha)` has no membrane-theory meaning. At `alpha = 0` all
//! readings coincide with the cylinder's `PR/t` and `PR/(2t)`.
//!
//! **Eq. 8, compliances.** The standard rotated compliance of an
//! orthotropic lamina, see [`Orthotropic::compliance`]; this settles the
//! grouping of `a12`, `a41`, `a42`.
//!
//! **Eq. 10, fibre angle.** A material fibre with components
//! `(cos theta, sin theta)` (hoop, axial) maps under the increment to
//! `((1 + e_tt) cos theta + gamma sin theta, (1 + e_zz) sin theta)`, so
//! `tan theta_i = (1 + e_zz) / ((1 + e_tt) cot theta_{i-1} + gamma)`.
//! The extraction printed the factors without their grouping; this exact
//! kinematic form agrees with any first-order reading of it.
//!
//! **Eq. 10, radius.** `R_ij = R0 prod (1 + e_tt)` equals `R0 + u_r` at the
//! interior nodes (`du_r = R de_tt`, eq. 9); at the end nodes, where eq. 9's
//! boundary conditions force `du_r = 0`, the code uses `R0 + u_r = R0`.
//!
//! **End nodes.** Their hoop strain is zero (rigid base and top rings), so
//! instead of eq. 6's hoop stress (which needs a curvature the end node
//! does not have) they carry the hoop stress that keeps `d_e_tt = 0`:
//! `d_sigma_tt = -a12/a11 d_sigma_zz`. Their slope `alpha` (for eq. 6's
//! `cos alpha`) is the one-sided slope of the quadratic through the three
//! end nodes.
//!
//! **Eq. 9, integration; eq. 11, derivatives.** The increments of `u_z` and
//! `u_theta` over a segment use the mean of its two nodes' strains
//! (trapezoid; the print uses node `j` alone, first order). The derivatives
//! of eq. 11 are the three-point formulas exact for quadratics on the
//! current (non-uniform) node positions; on a uniform grid the second
//! derivative is eq. 11's and the first differs from it at order `dz`.
//!
//! # The consistent reading (Fig. 5)
//!
//! Orgill and Wilson's scheme is an updated-Lagrangian rate form: every
//! increment is a small strain on the geometry of step `i-1`. Read that
//! way, eq. 7's `d_e_zz` is the strain along the *current meridian*
//! (it is conjugate to eq. 6's meridional stress `P r2/(2t)`), and
//!
//! - **eq. 9, meridian** ([`Meridian::ArcLength`]): a segment of arc
//!   `ds^2 = dz^2 + dr^2` becomes `ds (1 + d_e_zz)`, its radial rise
//!   becomes `dr + d(du_r)` (eq. 9's `du_r = R d_e_tt`), so its axial
//!   projection is `dz' = sqrt(ds^2 (1 + d_e_zz)^2 - (dr + d(du_r))^2)`.
//!   Linearised: `d(dz) = d_e_zz ds^2/dz - dr d(du_r)/dz`, i.e. eq. 9
//!   as printed (`d_e_zz dz`, [`Meridian::Projected`]) drops two terms
//!   that are first order in the increment as soon as the wall has a
//!   slope. Summed over the ramp they are the shortening of a meridian
//!   bent into a bulge, about `1/2 int u_r'^2 dz`;
//! - **eq. 10, rotation** ([`Twist::Integrated`]): the shear strain of a
//!   twisted tube is `gamma = R d(phi)/ds`, so the top turns by
//!   `int d_gamma / R ds`, not by `u_theta / R0`;
//! - **eq. 10, fibre angle**: the exact fibre kinematics above already
//!   uses the full increment (`d_e_zz` along the meridian);
//! - **eq. 6, stresses**: the membrane stresses are statically
//!   determinate, so "stresses from the current geometry"
//!   ([`StressUpdate::Current`]) adds `P d(r2/t)` to each increment. With
//!   a linear compliance this is the inflation limit point of a linear
//!   membrane under true stress (`ln(R/R0) = a11 P R/t` has no root past
//!   `a11 P R0/t = 1/e`; Table I: 0.35 at 1 bar), and the scheme diverges
//!   before 1 bar near the clamps for `theta0 >= 45 deg`. It is kept as a
//!   setting, not used.
//!
//! [`ShellSettings::consistent`] ([`Reading::Consistent`]) combines the first
//! two. It is the nearer right mechanics: it keeps the second-order
//! shortening of the bulging meridian that printed eq. 9 drops, and its
//! zero-translation angle is (nearly) independent of the pressure, as
//! Fig. 5's text says ("for any pressure"). But with Table I it puts that
//! zero at 44.6 deg at 0.2 bar and 42.5 deg at 1 bar, **not at Fig. 5's
//! ~55 deg** (`u_z(55 deg) = -1.98 mm` at 1 bar), gives `u_z(85 deg) =
//! -3.57 mm` at 1 bar, moves the largest `|u_z|` over 70-85 deg from 70 to
//! 85 deg as the pressure rises, and with the calibrated moduli shortens
//! R2 by 1.30 mm at 0.92 bar (measured: 0.33 mm). No geometric reading can
//! put the zero at 55 deg: as `P -> 0` every reading gives the same linear
//! model, whose zero is at 46.9 deg (Table I), and the readings only add
//! `O(P^2)` terms to `u_z`.
//!
//! **The default ([`ShellSettings::default`], [`Reading::Printed`]) is eqs. 9-10
//! as printed** ([`ShellSettings::printed`]: [`Meridian::Projected`],
//! [`Twist::Node`]), because it is the reading that reproduces the paper's
//! reported results, which is what a replication of seed 002 must do:
//! with Table I, `|u_z(55 deg)| <= 0.36 mm` at every pressure from 0.2 to
//! 1 bar (Fig. 5's "close to zero for any pressure", although its exact
//! zero drifts from 49.8 deg at 0.2 bar to 63.8 deg at 1 bar), `u_z < 0`
//! over 65-85 deg, the largest `|u_z|` over 70-85 deg at 70 deg on the
//! paper's 5 deg grid (section IV.B; on a 1 deg grid at 72 deg at 1 bar),
//! and, with the calibrated moduli, R2 at 0.92 bar turns by 16.7 deg and
//! translates by 0.16 mm (measured 13 deg, 0.33 mm: within the paper's
//! 5 deg / 0.3 mm). It misses R1-R3's design goal `|u_z| < 0.1 mm` over
//! 0-1 bar (0.18 mm). docs/wren.md ("The two readings against the paper")
//! tabulates both readings against each claim, and the downstream
//! consequences (conditions (14)-(15), Fig. 6, design search).
//!
//! # Stability
//!
//! Per step the interior radial displacement moves by
//! `dP R^2 a11 / t (1 + R u_r''/2 + ...)`: an explicit Euler step of a
//! diffusion with coefficient `D = R^3 a11 / (2 t)` per Pa. It is stable
//! while `dP D 4/dz^2 <= 2`, i.e. `I >= 2 P D / dz^2`, which grows with
//! `(J-1)^2`. [`Simulation::stability_number`] reports
//! `max_j 2 dP D_j / dz_j^2` (must stay `<= 1`); the run stops with
//! [`WrenError::Diverged`] when the state turns non-finite or unphysical.
//!
//! Units: Pa, m, rad.

use crate::chamber::{Design, Materials, Orthotropic};
use crate::WrenError;

/// Largest number of load steps `I` a run accepts (a count): 100 times the
/// paper's `I = 200`. A run's series hold `3 (I + 1)` f64 (0.5 MB at the
/// cap); with `J = 21` nodes a run at the cap takes about 0.1 s.
pub const MAX_LOAD_STEPS: usize = 20_000;

/// Largest number of nodes `J` along the wall a run accepts (a count): 100
/// times the paper's `J = 21`. The wall's state is about 20 `J` f64 (0.3 MB
/// at the cap); a run costs `I J` node updates, about 4e7 (seconds) at
/// both caps.
pub const MAX_NODES: usize = 2_100;

/// Settings of the incremental scheme (seed 002 section III.B: `I = 200`,
/// `J = 21`). [`ShellSettings::validate`] checks them (also against
/// [`MAX_LOAD_STEPS`] and [`MAX_NODES`]); [`simulate`] calls it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellSettings {
    /// Number of load steps `I` (1 to [`MAX_LOAD_STEPS`]).
    pub load_steps: usize,
    /// Number of nodes `J` along the wall (3 to [`MAX_NODES`]).
    pub nodes: usize,
    /// Final gauge pressure `P` (Pa).
    pub pressure: f64,
    /// How a segment's meridional strain moves the nodes axially.
    pub meridian: Meridian,
    /// Sign of eq. 6's curvature term in the hoop stress.
    pub hoop: HoopTerm,
    /// How eq. 6's stress increments follow the geometry.
    pub stress: StressUpdate,
    /// How eq. 10's rotation is read off the shear.
    pub twist: Twist,
}

/// How the stress increments of eq. 6 follow the changing geometry.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StressUpdate {
    /// Eq. 6 as printed (Orgill and Wilson): `dP` times the stress per
    /// pascal of the frozen geometry of step `i-1`; the geometry change at
    /// constant pressure adds no stress.
    #[default]
    Increment,
    /// Stresses of the current geometry: the statically determinate
    /// membrane parts `P r2/(2t)` and `P r2/t` are re-evaluated at the new
    /// pressure on the geometry of step `i-1` and the increment is their
    /// change since the previous step (`P d(r2/t)` included); the curvature
    /// part of the hoop stress stays incremental (evaluated in total it
    /// feeds back `P` times the curvature change, a step amplification of
    /// `~P R^3 a11/(2 t) 4/dz^2 ~ 25` at 1 bar: unconditionally unstable).
    /// With Table I it diverges before 1 bar for `theta0 >= 45 deg` (at
    /// about 0.58 bar for 85 deg, converged in `I`): the linear material
    /// under Cauchy stress reaches the inflation limit point.
    Current,
}

/// How eq. 10's rotation is read off the shear strain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Twist {
    /// Eq. 10 as printed: `d_phi_z(j) = d_u_theta(j) / R(j)` with
    /// `d_u_theta(j) = sum d_gamma dz` (the top divides by `R0`); part of
    /// [`ShellSettings::printed`], the default.
    #[default]
    Node,
    /// The shear strain of a twisted tube is `gamma = R d(phi)/ds`, so
    /// `d_phi_z(j) = sum over segments of ds mean(d_gamma / R)` (trapezoid,
    /// `ds` the segment length used for `u_theta`): a bulged wall turns the
    /// top less than the printed reading says (about 5 deg less at 55 deg).
    /// Part of [`ShellSettings::consistent`].
    Integrated,
}

/// Eq. 6's hoop stress `dP R/(t cos alpha) (1 + s R/(2 rho cos alpha))`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HoopTerm {
    /// `s = +1`, membrane theory with the printed `rho` (a bulge relieves
    /// the hoop stress).
    #[default]
    Membrane,
    /// `s = -1`, eq. 6 as printed; kept to reproduce its divergence.
    Printed,
}

/// How the meridional strain of eq. 7 becomes axial displacement (eq. 9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Meridian {
    /// Eq. 9 as printed: `du_z(j) - du_z(j-1) = dz e_zz` (the strain acts
    /// on the axial projection; exact only for a straight wall); part of
    /// [`ShellSettings::printed`], the default. With Table I its
    /// zero-translation angle drifts with the pressure (49.8 deg at 0.2 bar,
    /// 63.8 deg at 1 bar), `|u_z(55 deg)| <= 0.36 mm` from 0.2 to 1 bar, and
    /// `u_z` at 85 deg is -0.01 mm.
    #[default]
    Projected,
    /// The strain stretches the segment's arc `sqrt(dz^2 + dr^2)`, the new
    /// radial offsets fix the new arc's axial projection (geometrically
    /// exact for the membrane; bulging shortens the chamber, see the module
    /// docs); part of [`ShellSettings::consistent`]. With Table I the
    /// zero-translation angle is 44.6 deg at 0.2 bar and 42.5 deg at 1 bar,
    /// and `u_z` at 85 deg is -3.57 mm.
    ArcLength,
}

impl Default for ShellSettings {
    /// Eqs. 9-10 as printed ([`ShellSettings::printed`], [`Reading::Printed`]),
    /// the reading that reproduces seed 002's reported results (module
    /// docs): `I = 200`, `J = 21`, `P = 1 bar`, [`Meridian::Projected`],
    /// [`HoopTerm::Membrane`], [`StressUpdate::Increment`], [`Twist::Node`].
    fn default() -> Self {
        Self {
            load_steps: 200,
            nodes: 21,
            pressure: 1e5,
            meridian: Meridian::default(),
            hoop: HoopTerm::default(),
            stress: StressUpdate::default(),
            twist: Twist::default(),
        }
    }
}

impl ShellSettings {
    /// Checks the counts and the pressure: `1 <= load_steps <=`
    /// [`MAX_LOAD_STEPS`], `3 <= nodes <=` [`MAX_NODES`] and a finite
    /// `pressure`; the first offending field is named
    /// ([`WrenError::Invalid`], or [`WrenError::TooLarge`] with the cap).
    pub fn validate(&self) -> Result<(), WrenError> {
        if self.load_steps < 1 {
            return Err(WrenError::Invalid {
                field: "load_steps",
                value: self.load_steps as f64,
                reason: "need at least one load step",
            });
        }
        check_cap("load_steps", self.load_steps, MAX_LOAD_STEPS)?;
        if self.nodes < 3 {
            return Err(WrenError::Invalid {
                field: "nodes",
                value: self.nodes as f64,
                reason: "need at least three nodes",
            });
        }
        check_cap("nodes", self.nodes, MAX_NODES)?;
        if !self.pressure.is_finite() {
            return Err(WrenError::Invalid {
                field: "pressure",
                value: self.pressure,
                reason: "must be finite",
            });
        }
        Ok(())
    }

    /// The consistent reading of the module docs ("The consistent
    /// reading"): the strain along the deformed meridian
    /// ([`Meridian::ArcLength`]) and the rotation integrated along it
    /// ([`Twist::Integrated`]), stresses as eq. 6
    /// ([`StressUpdate::Increment`]); `I = 200`, `J = 21`, 1 bar
    /// ([`Reading::Consistent`]). The nearer right mechanics, but its
    /// zero-translation angle is 43 deg, not Fig. 5's 55 deg (module docs).
    pub fn consistent() -> Self {
        Self {
            meridian: Meridian::ArcLength,
            twist: Twist::Integrated,
            ..Self::default()
        }
    }

    /// Eqs. 9 and 10 as printed: the strain on the axial projection
    /// ([`Meridian::Projected`]) and the top's rotation `u_theta / R0`
    /// ([`Twist::Node`]), stresses as eq. 6; `I = 200`, `J = 21`, 1 bar
    /// ([`Reading::Printed`]). The same as [`ShellSettings::default`], named for
    /// the readers of the tests: it reproduces the paper's reported results
    /// (module docs), although its zero-translation angle drifts from 49.8
    /// to 63.8 deg between 0.2 and 1 bar.
    pub fn printed() -> Self {
        Self {
            meridian: Meridian::Projected,
            twist: Twist::Node,
            ..Self::default()
        }
    }
}

/// The two readings of the garbled eqs. 9-10 (module docs): which
/// [`ShellSettings`] a run starts from. Parsed from and shown as its name,
/// `printed` or `consistent` ([`Reading::name`]); the default is
/// [`Reading::Printed`], the one that reproduces seed 002's reported
/// results.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Reading {
    /// Eqs. 9-10 as printed, [`ShellSettings::printed`] (the default).
    #[default]
    Printed,
    /// The updated-Lagrangian reading, [`ShellSettings::consistent`].
    Consistent,
}

impl Reading {
    /// Both readings, the default first.
    pub const ALL: [Reading; 2] = [Reading::Printed, Reading::Consistent];

    /// The reading's name: `printed` or `consistent`.
    pub fn name(self) -> &'static str {
        match self {
            Reading::Printed => "printed",
            Reading::Consistent => "consistent",
        }
    }

    /// The reading's settings (`I = 200`, `J = 21`, 1 bar):
    /// [`ShellSettings::printed`] or [`ShellSettings::consistent`].
    pub fn settings(self) -> ShellSettings {
        match self {
            Reading::Printed => ShellSettings::printed(),
            Reading::Consistent => ShellSettings::consistent(),
        }
    }
}

impl std::fmt::Display for Reading {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not a [`Reading`]'s.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown reading {value:?}: expected one of printed, consistent")]
pub struct ParseReadingError {
    /// The name given.
    pub value: String,
}

impl std::str::FromStr for Reading {
    type Err = ParseReadingError;
    /// `printed` or `consistent` (exactly, as [`Reading::name`] shows them).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Reading::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| ParseReadingError {
                value: s.to_string(),
            })
    }
}

/// The wall's state at the end of the run, one entry per node `j = 1..J`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Wall {
    /// Undeformed axial position (m).
    pub z0: Vec<f64>,
    /// Radial displacement `u_r` (m).
    pub u_r: Vec<f64>,
    /// Axial displacement `u_z` (m).
    pub u_z: Vec<f64>,
    /// Circumferential displacement `u_theta` (m).
    pub u_theta: Vec<f64>,
    /// Rotation about the axis, `phi_z` (rad), eq. 10.
    pub phi_z: Vec<f64>,
    /// Mid-surface radius `R` (m).
    pub radius: Vec<f64>,
    /// Wall thickness `t` (m).
    pub thickness: Vec<f64>,
    /// Fibre (leg) angle `theta` from the circumferential direction (rad).
    pub theta: Vec<f64>,
}

/// Result of [`simulate`]: the top's motion at every load step and the
/// final wall.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Simulation {
    /// Pressure after each step, `0, dP, ..., P` (Pa); `I + 1` entries.
    pub pressure: Vec<f64>,
    /// Axial displacement of the top (m), per entry of `pressure`.
    pub u_z: Vec<f64>,
    /// Rotation of the top (rad, right-handed about +z), per entry of `pressure`.
    pub phi_z: Vec<f64>,
    /// The wall at the final pressure.
    pub wall: Wall,
    /// The homogenised material used (eq. 5).
    pub material: Orthotropic,
    /// `max` over steps and nodes of `2 dP D / dz^2` (see the module docs):
    /// the explicit scheme is stable while it stays `<= 1`.
    pub stability_number: f64,
}

impl Simulation {
    /// Top axial displacement at the final pressure (m).
    pub fn final_u_z(&self) -> f64 {
        self.u_z.last().copied().unwrap_or(0.0)
    }
    /// Top rotation at the final pressure (rad).
    pub fn final_phi_z(&self) -> f64 {
        self.phi_z.last().copied().unwrap_or(0.0)
    }
}

/// Runs seed 002's incremental finite-difference model (eqs. 5-11) for one
/// design, one material set and one pressure ramp.
///
/// Errors: an invalid design or material set, settings that fail
/// [`ShellSettings::validate`] (counts beyond their caps included), and
/// [`WrenError::Diverged`].
pub fn simulate(
    design: &Design,
    materials: &Materials,
    settings: &ShellSettings,
) -> Result<Simulation, WrenError> {
    let material = Orthotropic::homogenise(design, materials)?;
    settings.validate()?;
    let (ni, nj) = (settings.load_steps, settings.nodes);
    let dp = settings.pressure / ni as f64;
    let dz0 = design.l0 / (nj - 1) as f64;
    let r0 = design.r0;
    let hoop_sign = match settings.hoop {
        HoopTerm::Membrane => 1.0,
        HoopTerm::Printed => -1.0,
    };

    let z0: Vec<f64> = (0..nj).map(|j| j as f64 * dz0).collect();
    let mut u_r = vec![0.0; nj];
    let mut u_z = vec![0.0; nj];
    let mut u_t = vec![0.0; nj];
    let mut phi = vec![0.0; nj];
    let mut radius = vec![r0; nj];
    let mut thick = vec![design.t0; nj];
    // fibre direction (cos theta, sin theta), kept as a unit vector
    let mut fib_c = vec![design.theta0.cos(); nj];
    let mut fib_s = vec![design.theta0.sin(); nj];
    // per-step scratch: strain increments (hoop, axial, radial, shear)
    let mut e_tt = vec![0.0; nj];
    let mut e_zz = vec![0.0; nj];
    let mut e_rr = vec![0.0; nj];
    let mut g_tz = vec![0.0; nj];
    let mut du_r = vec![0.0; nj];
    let mut du_z = vec![0.0; nj];
    let mut du_t = vec![0.0; nj];
    let mut dphi = vec![0.0; nj];
    // StressUpdate::Current: the membrane stresses P r2/t, P r2/(2t) of the
    // previous step
    let mut m_tt = vec![0.0; nj];
    let mut m_zz = vec![0.0; nj];

    let mut out = Simulation {
        pressure: Vec::with_capacity(ni + 1),
        u_z: Vec::with_capacity(ni + 1),
        phi_z: Vec::with_capacity(ni + 1),
        material,
        ..Default::default()
    };
    out.pressure.push(0.0);
    out.u_z.push(0.0);
    out.phi_z.push(0.0);
    let mut stability: f64 = 0.0;

    for i in 1..=ni {
        // --- stresses and strains from the geometry of step i-1 (eqs. 6-8, 11)
        for j in 0..nj {
            let a = material.compliance_cs(fib_c[j], fib_s[j]);
            let (slope, curv) = derivatives(&z0, &u_z, &u_r, j);
            let cos_a = 1.0 / (1.0 + slope * slope).sqrt();
            let r2 = radius[j] / cos_a;
            // s_geo: hoop stress from the geometry change at constant pressure
            let (s_zz, s_geo) = match settings.stress {
                StressUpdate::Increment => (dp * r2 / (2.0 * thick[j]), 0.0),
                StressUpdate::Current => {
                    let p_now = dp * i as f64;
                    let tz = p_now * r2 / (2.0 * thick[j]);
                    let tt = p_now * r2 / thick[j];
                    let ds = (tz - m_zz[j], tt - m_tt[j] - dp * r2 / thick[j]);
                    m_zz[j] = tz;
                    m_tt[j] = tt;
                    ds
                }
            };
            let s_tt = if j == 0 || j == nj - 1 {
                // rigid end ring: the hoop stress that keeps d_e_tt = 0
                -a.a12 / a.a11 * s_zz
            } else {
                // 1/rho = u_r'' cos^3(alpha); r2/rho = R u_r'' cos^2(alpha)
                let r2_over_rho = radius[j] * curv * cos_a * cos_a;
                let h0 = z0[j] + u_z[j] - z0[j - 1] - u_z[j - 1];
                let h1 = z0[j + 1] + u_z[j + 1] - z0[j] - u_z[j];
                let h = h0.min(h1);
                // diffusion coefficient of u_r per Pa: R^2 a11 / t * R/2
                let d = radius[j] * radius[j] * a.a11 / thick[j] * radius[j] / 2.0;
                stability = stability.max(2.0 * dp.abs() * d / (h * h));
                dp * r2 / thick[j] * (1.0 + hoop_sign * 0.5 * r2_over_rho) + s_geo
            };
            e_tt[j] = a.a11 * s_tt + a.a12 * s_zz;
            du_r[j] = if j == 0 || j == nj - 1 {
                0.0
            } else {
                radius[j] * e_tt[j]
            };
            e_zz[j] = a.a12 * s_tt + a.a22 * s_zz;
            e_rr[j] = a.a3 * (s_tt + s_zz);
            g_tz[j] = a.a41 * s_tt + a.a42 * s_zz;
        }
        // --- displacement increments (eq. 9), on the geometry of step i-1
        du_z[0] = 0.0;
        du_t[0] = 0.0;
        for j in 1..nj {
            // segment length of step i-1 (eq. 10: dz0 + u_z(j+1) - u_z(j))
            let dz = dz0 + u_z[j] - u_z[j - 1];
            let e_mean = 0.5 * (e_zz[j - 1] + e_zz[j]);
            let g_mean = 0.5 * (g_tz[j - 1] + g_tz[j]);
            // segment length the shear acts on (eq. 9: dz; arc reading: the arc)
            let len = match settings.meridian {
                Meridian::Projected => {
                    du_z[j] = du_z[j - 1] + dz * e_mean;
                    dz
                }
                Meridian::ArcLength => {
                    let dr = u_r[j] - u_r[j - 1];
                    let arc = dz.hypot(dr);
                    let arc_new = arc * (1.0 + e_mean);
                    let dr_new = dr + du_r[j] - du_r[j - 1];
                    let h2 = arc_new * arc_new - dr_new * dr_new;
                    if h2.is_nan() || h2 <= 0.0 {
                        return Err(WrenError::Diverged {
                            step: i,
                            node: j + 1,
                            pressure: dp * i as f64,
                        });
                    }
                    du_z[j] = du_z[j - 1] + h2.sqrt() - dz;
                    arc
                }
            };
            du_t[j] = du_t[j - 1] + len * g_mean;
            dphi[j] = dphi[j - 1] + len * 0.5 * (g_tz[j - 1] / radius[j - 1] + g_tz[j] / radius[j]);
        }
        // --- updates (eq. 10)
        for j in 0..nj {
            let du_r = du_r[j];
            // rotation with the radius of step i-1
            phi[j] += match settings.twist {
                Twist::Node => du_t[j] / radius[j],
                Twist::Integrated => dphi[j],
            };
            u_t[j] += du_t[j];
            u_z[j] += du_z[j];
            u_r[j] += du_r;
            radius[j] = r0 + u_r[j];
            // fibre angle (exact fibre kinematics, see the module docs)
            let (c, s) = (fib_c[j], fib_s[j]);
            let (cn, sn) = (c * (1.0 + e_tt[j]) + g_tz[j] * s, s * (1.0 + e_zz[j]));
            let norm = cn.hypot(sn);
            fib_c[j] = cn / norm;
            fib_s[j] = sn / norm;
            thick[j] *= 1.0 + e_rr[j];
            let bad = !(u_r[j].is_finite() && u_z[j].is_finite() && phi[j].is_finite())
                || radius[j] <= 0.0
                || radius[j] > 10.0 * r0
                || thick[j] <= 0.0
                || fib_s[j].is_nan()
                || fib_s[j] <= 0.0;
            if bad {
                return Err(WrenError::Diverged {
                    step: i,
                    node: j + 1,
                    pressure: dp * i as f64,
                });
            }
        }
        out.pressure.push(dp * i as f64);
        out.u_z.push(u_z[nj - 1]);
        out.phi_z.push(phi[nj - 1]);
    }
    out.stability_number = stability;
    out.wall = Wall {
        z0,
        u_r,
        u_z,
        u_theta: u_t,
        phi_z: phi,
        radius,
        thickness: thick,
        theta: fib_s.iter().zip(&fib_c).map(|(s, c)| s.atan2(*c)).collect(),
    };
    Ok(out)
}

/// `value <= cap`, else [`WrenError::TooLarge`] naming `field`.
pub(crate) fn check_cap(field: &'static str, value: usize, cap: usize) -> Result<(), WrenError> {
    if value <= cap {
        Ok(())
    } else {
        Err(WrenError::TooLarge { field, value, cap })
    }
}

/// Slope and second derivative of `u_r(z)` at node `j` on the current node
/// positions `z = z0 + u_z`: the quadratic through `j` and its neighbours
/// (interior) or through the three end nodes (ends: slope at the end node,
/// curvature unused).
fn derivatives(z0: &[f64], u_z: &[f64], u_r: &[f64], j: usize) -> (f64, f64) {
    let n = z0.len();
    let c = j.clamp(1, n - 2);
    let z = |k: usize| z0[k] + u_z[k];
    let (za, zb, zc) = (z(c - 1), z(c), z(c + 1));
    let (ua, ub, uc) = (u_r[c - 1], u_r[c], u_r[c + 1]);
    let h0 = zb - za;
    let h1 = zc - zb;
    let second = 2.0 * (ua / (h0 * (h0 + h1)) - ub / (h0 * h1) + uc / (h1 * (h0 + h1)));
    // first derivative of the quadratic at x = z(j)
    let x = z(j);
    let da = (2.0 * x - zb - zc) / ((za - zb) * (za - zc));
    let db = (2.0 * x - za - zc) / ((zb - za) * (zb - zc));
    let dc = (2.0 * x - za - zb) / ((zc - za) * (zc - zb));
    (ua * da + ub * db + uc * dc, second)
}
