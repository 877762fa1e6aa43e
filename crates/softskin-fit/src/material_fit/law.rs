//! Which law to fit, its parameters' names and units, and the law built
//! from a parameter vector.

use super::error::MaterialFitError;
use softskin_core::materials::{
    Material, Mode, MooneyRivlin, NeoHookean, Ogden, OgdenConvention, Yeoh, MAX_OGDEN_TERMS,
};

/// The law to fit and, for Ogden, its number of terms and convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// Neo-Hookean, parameter `mu` (Pa).
    NeoHookean,
    /// Two-term Mooney-Rivlin, parameters `C10`, `C01` (Pa).
    MooneyRivlin,
    /// Yeoh (the `I1`-only form), parameters `C1`, `C2`, `C3` (Pa).
    Yeoh,
    /// Ogden with `terms` (1 to 4) terms, parameters `mu_i` (Pa, in
    /// `convention`) then `alpha_i` (dimensionless); the fitted terms come
    /// in increasing `alpha_i`.
    Ogden {
        /// Number of terms, 1 to [`MAX_OGDEN_TERMS`].
        terms: usize,
        /// The normalisation of the fitted `mu_i` (see
        /// `softskin_core::materials::ogden`).
        convention: OgdenConvention,
    },
}

const OGDEN_MU: [&str; MAX_OGDEN_TERMS] =
    ["ogden.mu[0]", "ogden.mu[1]", "ogden.mu[2]", "ogden.mu[3]"];
const OGDEN_ALPHA: [&str; MAX_OGDEN_TERMS] = [
    "ogden.alpha[0]",
    "ogden.alpha[1]",
    "ogden.alpha[2]",
    "ogden.alpha[3]",
];

impl Law {
    /// Checks the law's options (Ogden: 1 to 4 terms).
    pub fn validate(&self) -> Result<(), MaterialFitError> {
        match *self {
            Law::Ogden { terms, .. } if terms == 0 || terms > MAX_OGDEN_TERMS => {
                Err(MaterialFitError::BadSetting {
                    field: "law.terms".into(),
                    expected: "1 to 4 Ogden terms",
                    value: terms as f64,
                })
            }
            _ => Ok(()),
        }
    }

    /// Number of parameters.
    pub fn parameter_count(&self) -> usize {
        match *self {
            Law::NeoHookean => 1,
            Law::MooneyRivlin => 2,
            Law::Yeoh => 3,
            Law::Ogden { terms, .. } => 2 * terms.min(MAX_OGDEN_TERMS),
        }
    }

    /// The parameters' names, as the law's validation names its fields
    /// (`"yeoh.c1"`, `"ogden.alpha[0]"`); Ogden: all `mu_i`, then all
    /// `alpha_i`.
    pub fn parameter_names(&self) -> Vec<&'static str> {
        match *self {
            Law::NeoHookean => vec!["neo_hookean.mu"],
            Law::MooneyRivlin => vec!["mooney_rivlin.c10", "mooney_rivlin.c01"],
            Law::Yeoh => vec!["yeoh.c1", "yeoh.c2", "yeoh.c3"],
            Law::Ogden { terms, .. } => {
                let n = terms.min(MAX_OGDEN_TERMS);
                OGDEN_MU[..n]
                    .iter()
                    .chain(OGDEN_ALPHA[..n].iter())
                    .copied()
                    .collect()
            }
        }
    }

    /// The parameters' SI units: `"Pa"` for moduli, `"-"` for exponents.
    pub fn parameter_units(&self) -> Vec<&'static str> {
        match *self {
            Law::Ogden { terms, .. } => {
                let n = terms.min(MAX_OGDEN_TERMS);
                let mut u = vec!["Pa"; n];
                u.extend(std::iter::repeat_n("-", n));
                u
            }
            _ => vec!["Pa"; self.parameter_count()],
        }
    }

    /// True when the nominal stress is linear in the parameters
    /// (neo-Hookean, Mooney-Rivlin, Yeoh): their fit is a linear least
    /// squares, solved directly.
    pub fn is_linear(&self) -> bool {
        !matches!(self, Law::Ogden { .. })
    }

    /// The law with parameter vector `p` (in [`Law::parameter_names`]
    /// order; Ogden `mu_i` in the law's convention). Not validated (a fit
    /// may land outside the admissible set; see `FitResult::inadmissible`).
    /// Missing entries count as 0.
    pub fn material(&self, p: &[f64]) -> Material {
        let at = |i: usize| p.get(i).copied().unwrap_or(0.0);
        match *self {
            Law::NeoHookean => Material::NeoHookean(NeoHookean { mu: at(0) }),
            Law::MooneyRivlin => Material::MooneyRivlin(MooneyRivlin {
                c10: at(0),
                c01: at(1),
            }),
            Law::Yeoh => Material::Yeoh(Yeoh {
                c1: at(0),
                c2: at(1),
                c3: at(2),
            }),
            Law::Ogden { terms, convention } => {
                let n = terms.min(MAX_OGDEN_TERMS);
                let mut m = Ogden {
                    mu: [0.0; MAX_OGDEN_TERMS],
                    alpha: [0.0; MAX_OGDEN_TERMS],
                    terms: n,
                    convention,
                };
                for i in 0..n {
                    m.mu[i] = at(i);
                    m.alpha[i] = at(n + i);
                }
                Material::Ogden(m)
            }
        }
    }
}

/// For the linear laws: the stress (Pa) per unit of parameter `j` at
/// stretch `l` of `mode`, i.e. column `j` of the design matrix, from the
/// core law with that parameter 1 and the others 0 (the stress is linear
/// in the constants: seed 001 eq. 4 in its `I1` form for Yeoh, see
/// `softskin_core::materials`). `None` for Ogden or `j` out of range.
pub(crate) fn linear_column(law: Law, j: usize, mode: Mode, l: f64) -> Option<f64> {
    use softskin_core::materials::Hyperelastic;
    if !law.is_linear() || j >= law.parameter_count() {
        return None;
    }
    let mut unit = vec![0.0; law.parameter_count()];
    unit[j] = 1.0;
    law.material(&unit).nominal_stress(mode, l).ok()
}

/// The Ogden exponent of the lateral term, `P = sum mu_i (l^(a_i - 1) -
/// l^(b_i))` in the classic convention: `b = -a/2 - 1` (uniaxial),
/// `-2a - 1` (equibiaxial), `-a - 1` (planar), and `-db/da`.
pub(crate) fn ogden_lateral(mode: Mode, a: f64) -> (f64, f64) {
    match mode {
        Mode::Uniaxial => (-0.5 * a - 1.0, 0.5),
        Mode::Equibiaxial => (-2.0 * a - 1.0, 2.0),
        Mode::Planar => (-a - 1.0, 1.0),
    }
}
