//! The homogenised orthotropic chamber wall (seed 002 section III.A, eq. 5).
//!
//! The wall is TangoBlackPlus (`tb`, soft) with `n` VeroWhite (`vw`, stiff)
//! legs embedded in it; the paper replaces it by one orthotropic material with
//! principal direction 1 along the legs (angle `theta` from the
//! circumferential direction) and 2 across them, and takes its constants from
//! the mixture law of eq. 5:
//!
//! ```text
//! E    = c_vw E_vw  + c_tb E_tb        (direction 1, materials in parallel)
//! nu   = c_vw nu_vw + c_tb nu_tb
//! 1/E' = c_vw/E_vw  + c_tb/E_tb        (direction 2, materials in series)
//! 1/G  = c_vw/G_vw  + c_tb/G_tb
//! ```
//!
//! ## The area ratios (derived here; the paper does not give them)
//!
//! Cut the wall by a plane `z = const` (the plane of Fig. 1, right, where the
//! paper draws `w_vw`, `t_vw`, `t0` and `2 R0`). Thin wall: the wall's section
//! is a ring of mid radius `R0` and thickness `t0`, area `2 pi R0 t0`. Each leg
//! crosses the plane in a `w_vw x t_vw` rectangle (`w_vw` measured along the
//! circumference, `t_vw` radially, the leg lying inside the wall so
//! `t_vw <= t0`). The legs are straight helices of constant section, so
//! this area fraction is the same in every plane `z = const` and equals the
//! volume fraction:
//!
//! ```text
//! c_vw = n w_vw t_vw / (2 pi R0 t0),    c_tb = 1 - c_vw.
//! ```
//!
//! It does not depend on `theta0` (with `w_vw` measured in the section). If
//! `w_vw` is instead the width normal to the leg's axis, the circumferential
//! width is `w_vw / sin theta0`: pass that as `w_vw`. Legs may not overlap:
//! `n w_vw <= 2 pi R0` (so `c_vw <= t_vw / t0 <= 1`); violations are errors.
//!
//! Units: Pa, m, rad.

use crate::kinematics::check_positive;
use crate::WrenError;
use std::f64::consts::PI;

/// Design parameters of the actuator (seed 002 Fig. 1, Tables I-III). SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    /// Number of legs of the Wren mechanism.
    pub n: u32,
    /// Leg width in the section `z = const`, along the circumference (m).
    pub w_vw: f64,
    /// Leg thickness, radial (m).
    pub t_vw: f64,
    /// Leg angle from the circumferential direction (rad).
    pub theta0: f64,
    /// Chamber mid-surface radius (m).
    pub r0: f64,
    /// Wall thickness (m).
    pub t0: f64,
    /// Chamber length (m).
    pub l0: f64,
}

impl Design {
    /// Table I: `t0 = 3 mm, R0 = 12 mm, L0 = 40 mm, t_vw = 1 mm,
    /// w_vw = 2.5 mm, n = 12`, with the given leg angle (rad).
    pub fn table1(theta0: f64) -> Self {
        Self {
            n: 12,
            w_vw: 2.5e-3,
            t_vw: 1.0e-3,
            theta0,
            r0: 12e-3,
            t0: 3e-3,
            l0: 40e-3,
        }
    }

    /// Checks every field; the first offending one is named.
    pub fn validate(&self) -> Result<(), WrenError> {
        check_positive("w_vw", self.w_vw)?;
        check_positive("t_vw", self.t_vw)?;
        check_positive("r0", self.r0)?;
        check_positive("t0", self.t0)?;
        check_positive("l0", self.l0)?;
        if !(self.theta0.is_finite() && self.theta0 > 0.0 && self.theta0 < PI) {
            return Err(WrenError::Invalid {
                field: "theta0",
                value: self.theta0,
                reason: "leg angle must lie in (0, pi) rad",
            });
        }
        if self.t_vw > self.t0 {
            return Err(WrenError::Invalid {
                field: "t_vw",
                value: self.t_vw,
                reason: "legs must lie inside the wall (t_vw <= t0)",
            });
        }
        if f64::from(self.n) * self.w_vw > 2.0 * PI * self.r0 {
            return Err(WrenError::Invalid {
                field: "n",
                value: f64::from(self.n),
                reason: "legs overlap (n w_vw > 2 pi R0)",
            });
        }
        Ok(())
    }

    /// Area (= volume) fraction of VeroWhite in the wall, `c_vw`
    /// (see the module docs). `c_tb = 1 - c_vw`.
    pub fn c_vw(&self) -> Result<f64, WrenError> {
        self.validate()?;
        Ok(f64::from(self.n) * self.w_vw * self.t_vw / (2.0 * PI * self.r0 * self.t0))
    }
}

/// The open range of the leg angle in degrees, `(0, 180)` deg, both ends
/// excluded (90 deg = axial legs): the interfaces that take `theta0` in
/// degrees (the CLI's `--theta0`, Python's `theta0_deg`) are checked
/// against it by [`theta0_from_degrees`]. It is [`Design::validate`]'s
/// `(0, pi)` rad.
pub const THETA0_DEG_RANGE: (f64, f64) = (0.0, 180.0);

/// A leg angle given in degrees, checked and converted to rad.
///
/// `theta0_deg` must be finite and lie strictly inside
/// [`THETA0_DEG_RANGE`]; otherwise [`WrenError::Invalid`] names `field`
/// (the caller's name for the angle, e.g. `"theta0_deg"`) with the value
/// in degrees, as given.
pub fn theta0_from_degrees(field: &'static str, theta0_deg: f64) -> Result<f64, WrenError> {
    let (lo, hi) = THETA0_DEG_RANGE;
    let rad = theta0_deg.to_radians();
    // the second test catches a value just below 180 deg that rounds to pi
    if theta0_deg.is_finite() && theta0_deg > lo && theta0_deg < hi && rad > 0.0 && rad < PI {
        Ok(rad)
    } else {
        Err(WrenError::Invalid {
            field,
            value: theta0_deg,
            reason: "the leg angle must lie strictly between 0 and 180 deg",
        })
    }
}

/// The constituents' elastic constants, the identification parameters `xi`
/// of seed 002 section IV (Pa, -).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Materials {
    /// Young's modulus of VeroWhite (Pa).
    pub e_vw: f64,
    /// Young's modulus of TangoBlackPlus (Pa).
    pub e_tb: f64,
    /// Shear modulus of VeroWhite (Pa).
    pub g_vw: f64,
    /// Shear modulus of TangoBlackPlus (Pa).
    pub g_tb: f64,
    /// Poisson's ratio of VeroWhite.
    pub nu_vw: f64,
    /// Poisson's ratio of TangoBlackPlus.
    pub nu_tb: f64,
}

impl Materials {
    /// Table I: `E_vw = 1830 MPa, E_tb = 1 MPa, G_vw = 704 MPa,
    /// G_tb = 0.33 MPa, nu_vw = 0.3, nu_tb = 0.5`.
    pub const TABLE1: Materials = Materials {
        e_vw: 1830e6,
        e_tb: 1e6,
        g_vw: 704e6,
        g_tb: 0.33e6,
        nu_vw: 0.3,
        nu_tb: 0.5,
    };

    /// As an array in the paper's order `xi = (E_vw, E_tb, G_vw, G_tb, nu_vw, nu_tb)`.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.e_vw, self.e_tb, self.g_vw, self.g_tb, self.nu_vw, self.nu_tb,
        ]
    }

    /// From an array in the order of [`Materials::to_array`].
    pub fn from_array(xi: [f64; 6]) -> Self {
        Self {
            e_vw: xi[0],
            e_tb: xi[1],
            g_vw: xi[2],
            g_tb: xi[3],
            nu_vw: xi[4],
            nu_tb: xi[5],
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), WrenError> {
        check_positive("e_vw", self.e_vw)?;
        check_positive("e_tb", self.e_tb)?;
        check_positive("g_vw", self.g_vw)?;
        check_positive("g_tb", self.g_tb)?;
        for (field, nu) in [("nu_vw", self.nu_vw), ("nu_tb", self.nu_tb)] {
            if !(nu.is_finite() && nu > -1.0 && nu <= 0.5) {
                return Err(WrenError::Invalid {
                    field,
                    value: nu,
                    reason: "Poisson's ratio must lie in (-1, 0.5]",
                });
            }
        }
        Ok(())
    }
}

/// The homogenised orthotropic wall material (seed 002 eq. 5), Pa and -.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Orthotropic {
    /// Modulus along the legs, `E` (Pa).
    pub e1: f64,
    /// Modulus across the legs, `E'` (Pa).
    pub e2: f64,
    /// In-plane shear modulus, `G` (Pa).
    pub g: f64,
    /// Poisson's ratio `nu` (strain across per strain along under stress along).
    pub nu: f64,
    /// VeroWhite fraction `c_vw` it was mixed with.
    pub c_vw: f64,
}

impl Orthotropic {
    /// Mixture law of seed 002 eq. 5 with `c_vw` from [`Design::c_vw`].
    pub fn homogenise(design: &Design, materials: &Materials) -> Result<Self, WrenError> {
        materials.validate()?;
        let c_vw = design.c_vw()?;
        Ok(Self::mix(c_vw, materials))
    }

    /// Mixture law of seed 002 eq. 5 for a given fraction `c_vw` in `[0, 1]`.
    pub fn mix(c_vw: f64, m: &Materials) -> Self {
        let c_tb = 1.0 - c_vw;
        Self {
            e1: c_vw * m.e_vw + c_tb * m.e_tb,
            e2: 1.0 / (c_vw / m.e_vw + c_tb / m.e_tb),
            g: 1.0 / (c_vw / m.g_vw + c_tb / m.g_tb),
            nu: c_vw * m.nu_vw + c_tb * m.nu_tb,
            c_vw,
        }
    }

    /// The compliance of seed 002 eqs. 7-8 for legs at angle `theta` (rad)
    /// from the circumferential direction: maps the stress `(s_tt, s_zz)`
    /// (hoop, meridional) to the strains `(e_tt, e_zz, e_rr, gamma_tz)`.
    ///
    /// These are the standard rotated (off-axis) compliances of an
    /// orthotropic lamina, `S11' = S11 c^4 + (2 S12 + S66) c^2 s^2 + S22 s^4`
    /// etc. with `S11 = 1/E, S22 = 1/E', S12 = -nu/E, S66 = 1/G`; they settle
    /// eq. 8's garbled grouping:
    /// `a41 = [2c^2/E - 2s^2/E' + (2 nu/E - 1/G)(c^2 - s^2)] c s`,
    /// `a42 = [2s^2/E - 2c^2/E' - (2 nu/E - 1/G)(c^2 - s^2)] c s`,
    /// and `a12 = (1/E + 1/E' + 2 nu/E - 1/G) c^2 s^2 - nu/E`.
    /// `a31 = a32 = -nu/E` as printed (through-thickness strain).
    pub fn compliance(&self, theta: f64) -> Compliance {
        let (s, c) = theta.sin_cos();
        self.compliance_cs(c, s)
    }

    /// [`Orthotropic::compliance`] from `c = cos theta`, `s = sin theta`.
    #[inline]
    pub fn compliance_cs(&self, c: f64, s: f64) -> Compliance {
        let (c2, s2) = (c * c, s * s);
        let (ie, iep, ig) = (1.0 / self.e1, 1.0 / self.e2, 1.0 / self.g);
        let nue = self.nu * ie;
        let k = 2.0 * nue - ig;
        let cs2 = c2 * s2;
        Compliance {
            a11: c2 * c2 * ie - k * cs2 + s2 * s2 * iep,
            a22: s2 * s2 * ie - k * cs2 + c2 * c2 * iep,
            a12: (ie + iep + k) * cs2 - nue,
            a3: -nue,
            a41: (2.0 * c2 * ie - 2.0 * s2 * iep + k * (c2 - s2)) * c * s,
            a42: (2.0 * s2 * ie - 2.0 * c2 * iep - k * (c2 - s2)) * c * s,
        }
    }
}

/// The non-zero entries of seed 002 eq. 8's matrix `A` (1/Pa).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compliance {
    /// hoop strain per hoop stress
    pub a11: f64,
    /// axial strain per axial stress
    pub a22: f64,
    /// hoop strain per axial stress (= axial per hoop)
    pub a12: f64,
    /// radial strain per hoop or axial stress (`a31 = a32`)
    pub a3: f64,
    /// shear strain per hoop stress
    pub a41: f64,
    /// shear strain per axial stress
    pub a42: f64,
}
