//! Incompressible isotropic hyperelastic material laws for the host
//! silicones and the strain sensor (first part of issue 8).
//!
//! Every law gives, for an incompressible solid (`l1 l2 l3 = 1`):
//!
//! - the strain energy density `W(l1, l2, l3)` (Pa = J/m^3) of the principal
//!   stretches (dimensionless);
//! - the nominal (first Piola-Kirchhoff) stress, force per undeformed area
//!   (Pa), in the three standard tests of [`Mode`]: uniaxial
//!   `(l, l^-1/2, l^-1/2)`, equibiaxial `(l, l, l^-2)` (stress per loaded
//!   direction) and planar / pure shear `(l, 1, 1/l)`;
//! - the tangent modulus `dP/dl` (Pa), exact (dual numbers, not finite
//!   differences);
//! - the small-strain shear modulus `mu0` (Pa) and Young's modulus
//!   `E0 = 3 mu0` (Pa).
//!
//! With the lateral faces traction-free, the nominal stress of each mode is
//! the derivative of the energy along it: uniaxial `P = dW/dl`, equibiaxial
//! `P = (1/2) dW/dl` (two loaded directions share the work), planar
//! `P = dW/dl`.
//!
//! One file a law: [`neo_hookean`], [`mooney_rivlin`], [`yeoh`], [`ogden`],
//! [`sensor_law`] (seed 000 eq. 12, uniaxial only), and [`presets`] for the
//! materials table of `shared/spec/parameters.md`. The [`Material`] enum
//! selects one at run time (`Material::preset("dragonskin10")`).
//!
//! Laws are plain data with public fields; `new` constructors and
//! [`Hyperelastic::validate`] check the parameters and name the offending
//! field in a [`MaterialError`]. The evaluation methods do not re-check the
//! parameters (they are on the hot path); they check only the stretch.
//! Everything is `no_std` and allocation-free.

pub mod mooney_rivlin;
pub mod neo_hookean;
pub mod ogden;
pub mod presets;
pub mod sensor_law;
pub mod yeoh;

pub use mooney_rivlin::MooneyRivlin;
pub use neo_hookean::NeoHookean;
pub use ogden::{Ogden, OgdenConvention, MAX_OGDEN_TERMS};
pub use presets::{Preset, PRESETS};
pub use sensor_law::SensorLaw;
pub use yeoh::Yeoh;

use crate::dual::Dual;
use crate::real::Real;

/// Largest admissible `|l1 l2 l3 - 1|` for [`Hyperelastic::energy`]: the
/// laws are incompressible, so the principal stretches must multiply to 1
/// (to rounding).
pub const INCOMPRESSIBILITY_TOLERANCE: f64 = 1e-9;

/// A standard homogeneous deformation of an incompressible solid, driven by
/// one stretch `l` (dimensionless, `l > 0`; `l > 1` is tension).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Mode {
    /// Uniaxial tension or compression: principal stretches
    /// `(l, l^-1/2, l^-1/2)`, lateral faces free.
    Uniaxial,
    /// Equibiaxial tension: `(l, l, l^-2)`; the stress is per loaded
    /// direction.
    Equibiaxial,
    /// Planar tension (pure shear): `(l, 1, 1/l)`, the second direction held
    /// at its length.
    Planar,
}

impl Mode {
    /// All three modes.
    pub const ALL: [Mode; 3] = [Mode::Uniaxial, Mode::Equibiaxial, Mode::Planar];

    /// The principal stretches (dimensionless) of this mode at stretch `l`.
    pub fn stretches<T: Real>(self, l: T) -> [T; 3] {
        match self {
            Mode::Uniaxial => {
                let t = l.powf(-0.5);
                [l, t, t]
            }
            Mode::Equibiaxial => [l, l, T::cst(1.0) / (l * l)],
            Mode::Planar => [l, T::cst(1.0), T::cst(1.0) / l],
        }
    }

    /// The factor between `dW/dl` along the mode and the nominal stress of
    /// one loaded direction: 1, 1/2 (two loaded directions), 1.
    pub fn work_factor(self) -> f64 {
        match self {
            Mode::Equibiaxial => 0.5,
            Mode::Uniaxial | Mode::Planar => 1.0,
        }
    }

    /// A short lower-case name (`"uniaxial"`, `"equibiaxial"`, `"planar"`).
    pub fn name(self) -> &'static str {
        match self {
            Mode::Uniaxial => "uniaxial",
            Mode::Equibiaxial => "equibiaxial",
            Mode::Planar => "planar",
        }
    }
}

/// What is wrong with a material law's parameters or with an evaluation
/// request. Parameter errors name the field (`"yeoh.c1"`, `"ogden.alpha[1]"`).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MaterialError {
    /// A parameter that must be finite is not.
    #[error("{field}: must be finite, got {value}")]
    NotFinite {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter (or combination, such as the small-strain shear modulus)
    /// that must be positive is not.
    #[error("{field}: must be > 0, got {value}")]
    NotPositive {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter outside its admissible range.
    #[error("{field}: must lie in {range}, got {value}")]
    OutOfRange {
        /// The parameter.
        field: &'static str,
        /// The admissible range, in words.
        range: &'static str,
        /// Its value.
        value: f64,
    },
    /// A stretch that is not finite or not positive.
    #[error("stretch: must be finite and > 0, got {value}")]
    BadStretch {
        /// The stretch (dimensionless).
        value: f64,
    },
    /// Principal stretches whose product is not 1 (the laws are
    /// incompressible).
    #[error("stretches: incompressible laws need l1 l2 l3 = 1, got {product}")]
    Compressible {
        /// `l1 l2 l3`.
        product: f64,
    },
    /// A law that is defined only in some deformations (the sensor law:
    /// uniaxial only) asked for another.
    #[error("{law}: defined in uniaxial tension only, not in {mode}")]
    UnsupportedMode {
        /// The law.
        law: &'static str,
        /// The requested mode's name ([`Mode::name`]).
        mode: &'static str,
    },
    /// No preset of that name ([`presets::PRESETS`] lists them).
    #[error("unknown material preset {name} (known: ecoflex0050, dragonskin10, dragonskin30, dragonskin30-sorotoki, smoothsil936)")]
    UnknownPreset {
        /// The name asked for (truncated to 32 bytes).
        name: PresetName,
    },
}

/// A copy of a requested preset name that fits in an error without a heap
/// (at most 32 bytes; longer names are cut at a character boundary and shown
/// with a trailing `...`).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct PresetName {
    bytes: [u8; 32],
    len: u8,
    truncated: bool,
}

impl PresetName {
    /// Copies `name`, cutting it to 32 bytes at a character boundary.
    pub fn new(name: &str) -> Self {
        let mut end = name.len().min(32);
        while !name.is_char_boundary(end) {
            end -= 1;
        }
        let mut bytes = [0u8; 32];
        bytes[..end].copy_from_slice(&name.as_bytes()[..end]);
        PresetName {
            bytes,
            len: end as u8,
            truncated: end < name.len(),
        }
    }

    /// The stored (possibly cut) name.
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }
}

impl core::fmt::Debug for PresetName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Display::fmt(self, f)
    }
}

impl core::fmt::Display for PresetName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{:?}", self.as_str())?;
        if self.truncated {
            f.write_str("...")?;
        }
        Ok(())
    }
}

/// An incompressible isotropic hyperelastic law.
///
/// Implementors give the energy and the mode stresses over any [`Real`]
/// scalar; the provided methods check the stretch, evaluate on `f64`, and
/// get the tangent modulus exactly from a [`Dual`] evaluation.
pub trait Hyperelastic {
    /// Short name of the law (`"neo-Hookean"`, ...), for messages.
    fn law(&self) -> &'static str;

    /// Checks the parameters; the error names the first bad field.
    fn validate(&self) -> Result<(), MaterialError>;

    /// Small-strain shear modulus `mu0` (Pa).
    fn mu0(&self) -> f64;

    /// Small-strain Young's modulus `E0 = 3 mu0` (Pa) (incompressible).
    fn e0(&self) -> f64 {
        3.0 * self.mu0()
    }

    /// Strain energy density `W` (Pa) at principal stretches with
    /// `l1 l2 l3 = 1`, over any scalar. The stretches are not checked here;
    /// use [`Hyperelastic::energy`].
    fn energy_real<T: Real>(&self, stretches: [T; 3]) -> Result<T, MaterialError>;

    /// Nominal stress (Pa) of `mode` at stretch `l`, over any scalar (dual
    /// numbers give its derivatives). `l` is not checked here; use
    /// [`Hyperelastic::nominal_stress`].
    fn nominal_stress_real<T: Real>(&self, mode: Mode, l: T) -> Result<T, MaterialError>;

    /// Strain energy density `W` (Pa) at principal stretches
    /// `[l1, l2, l3]` (dimensionless, positive, `l1 l2 l3 = 1` within
    /// [`INCOMPRESSIBILITY_TOLERANCE`]).
    fn energy(&self, stretches: [f64; 3]) -> Result<f64, MaterialError> {
        for &l in &stretches {
            check_stretch(l)?;
        }
        let product = stretches[0] * stretches[1] * stretches[2];
        if (product - 1.0).abs() > INCOMPRESSIBILITY_TOLERANCE {
            return Err(MaterialError::Compressible { product });
        }
        self.energy_real(stretches)
    }

    /// Nominal (first Piola-Kirchhoff) stress (Pa) of `mode` at stretch `l`
    /// (dimensionless, finite, `> 0`).
    fn nominal_stress(&self, mode: Mode, l: f64) -> Result<f64, MaterialError> {
        check_stretch(l)?;
        self.nominal_stress_real(mode, l)
    }

    /// Uniaxial nominal stress (Pa) at stretch `l`.
    fn uniaxial(&self, l: f64) -> Result<f64, MaterialError> {
        self.nominal_stress(Mode::Uniaxial, l)
    }

    /// Equibiaxial nominal stress (Pa) per loaded direction at stretch `l`.
    fn biaxial(&self, l: f64) -> Result<f64, MaterialError> {
        self.nominal_stress(Mode::Equibiaxial, l)
    }

    /// Planar (pure shear) nominal stress (Pa) at stretch `l`.
    fn planar(&self, l: f64) -> Result<f64, MaterialError> {
        self.nominal_stress(Mode::Planar, l)
    }

    /// Tangent modulus `dP/dl` (Pa) of `mode` at stretch `l`, exact to
    /// rounding. Drucker stability in that mode is `tangent > 0`.
    fn tangent(&self, mode: Mode, l: f64) -> Result<f64, MaterialError> {
        check_stretch(l)?;
        Ok(self.nominal_stress_real(mode, Dual::<1>::var(l, 0))?.d[0])
    }
}

/// `Ok` when `l` is a finite positive stretch.
pub(crate) fn check_stretch(l: f64) -> Result<(), MaterialError> {
    if l.is_finite() && l > 0.0 {
        Ok(())
    } else {
        Err(MaterialError::BadStretch { value: l })
    }
}

/// `Ok` when `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), MaterialError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(MaterialError::NotFinite { field, value })
    }
}

/// `Ok` when `value` is finite and positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), MaterialError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(MaterialError::NotPositive { field, value })
    }
}

/// `I1 = l1^2 + l2^2 + l3^2`.
pub(crate) fn first_invariant<T: Real>(s: [T; 3]) -> T {
    s[0] * s[0] + s[1] * s[1] + s[2] * s[2]
}

/// `I2 = l1^2 l2^2 + l2^2 l3^2 + l3^2 l1^2`.
pub(crate) fn second_invariant<T: Real>(s: [T; 3]) -> T {
    let [a, b, c] = [s[0] * s[0], s[1] * s[1], s[2] * s[2]];
    a * b + b * c + c * a
}

/// `I1 - 3` along `mode` at stretch `l`, in factored forms without
/// cancellation near `l = 1`:
/// uniaxial `(l-1)^2 (l+2) / l`, equibiaxial `(l^2-1)^2 (2 l^2+1) / l^4`,
/// planar `(l - 1/l)^2`.
pub(crate) fn i1_minus_3<T: Real>(mode: Mode, l: T) -> T {
    match mode {
        Mode::Uniaxial => {
            let d = l - 1.0;
            d * d * (l + 2.0) / l
        }
        Mode::Equibiaxial => {
            let u = l * l;
            let d = u - 1.0;
            d * d * (u * 2.0 + 1.0) / (u * u)
        }
        Mode::Planar => {
            let d = l - T::cst(1.0) / l;
            d * d
        }
    }
}

/// For `W(I1, I2)` laws: the nominal stress of `mode` at `l` from
/// `W1 = dW/dI1` and `W2 = dW/dI2`:
/// uniaxial `2 (l - l^-2)(W1 + W2 / l)`, equibiaxial
/// `2 (l - l^-5)(W1 + l^2 W2)`, planar `2 (l - l^-3)(W1 + W2)`.
pub(crate) fn invariant_stress<T: Real>(mode: Mode, l: T, w1: T, w2: T) -> T {
    let one = T::cst(1.0);
    match mode {
        Mode::Uniaxial => (l - one / (l * l)) * (w1 + w2 / l) * 2.0,
        Mode::Equibiaxial => {
            let l2 = l * l;
            (l - one / (l2 * l2 * l)) * (w1 + l2 * w2) * 2.0
        }
        Mode::Planar => (l - one / (l * l * l)) * (w1 + w2) * 2.0,
    }
}

/// One of the laws, for presets and run-time selection.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Material {
    /// [`NeoHookean`].
    NeoHookean(NeoHookean),
    /// [`MooneyRivlin`].
    MooneyRivlin(MooneyRivlin),
    /// [`Yeoh`].
    Yeoh(Yeoh),
    /// [`Ogden`].
    Ogden(Ogden),
    /// [`SensorLaw`] (uniaxial only).
    SensorLaw(SensorLaw),
}

impl Material {
    /// The preset material of that name (`ecoflex0050`, `dragonskin10`,
    /// `dragonskin30`, `dragonskin30-sorotoki`, `smoothsil936`; see
    /// [`presets`] for values and sources).
    pub fn preset(name: &str) -> Result<Material, MaterialError> {
        presets::find(name).map(|p| p.material)
    }
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            Material::NeoHookean($m) => $e,
            Material::MooneyRivlin($m) => $e,
            Material::Yeoh($m) => $e,
            Material::Ogden($m) => $e,
            Material::SensorLaw($m) => $e,
        }
    };
}

impl Hyperelastic for Material {
    fn law(&self) -> &'static str {
        dispatch!(self, m => m.law())
    }
    fn validate(&self) -> Result<(), MaterialError> {
        dispatch!(self, m => m.validate())
    }
    fn mu0(&self) -> f64 {
        dispatch!(self, m => m.mu0())
    }
    fn e0(&self) -> f64 {
        dispatch!(self, m => m.e0())
    }
    fn energy_real<T: Real>(&self, stretches: [T; 3]) -> Result<T, MaterialError> {
        dispatch!(self, m => m.energy_real(stretches))
    }
    fn nominal_stress_real<T: Real>(&self, mode: Mode, l: T) -> Result<T, MaterialError> {
        dispatch!(self, m => m.nominal_stress_real(mode, l))
    }
}

impl From<NeoHookean> for Material {
    fn from(m: NeoHookean) -> Self {
        Material::NeoHookean(m)
    }
}
impl From<MooneyRivlin> for Material {
    fn from(m: MooneyRivlin) -> Self {
        Material::MooneyRivlin(m)
    }
}
impl From<Yeoh> for Material {
    fn from(m: Yeoh) -> Self {
        Material::Yeoh(m)
    }
}
impl From<Ogden> for Material {
    fn from(m: Ogden) -> Self {
        Material::Ogden(m)
    }
}
impl From<SensorLaw> for Material {
    fn from(m: SensorLaw) -> Self {
        Material::SensorLaw(m)
    }
}
