//! Presets for the host silicones of `shared/spec/parameters.md` ("Host
//! materials"), selectable by name with [`Material::preset`].
//!
//! | name | law | constants | `E0` | source |
//! |---|---|---|---|---|
//! | `ecoflex0050` | Yeoh | `C1, C2, C3 = 14.5, 0.1, 0 kPa` | 87 kPa | SOROTOKI material library |
//! | `dragonskin10` | Yeoh | `36, 0.25, 0.023 kPa` | 216 kPa | seed 001 Table 2 (and SOROTOKI) |
//! | `dragonskin30` | Yeoh | `114.88, 0.126, 0 kPa` | 689.28 kPa | seed 001 Table 2 (prints no `C3`) |
//! | `dragonskin30-sorotoki` | Yeoh | `153.6, 1.6, 0 kPa` | 921.6 kPa | SOROTOKI material library |
//! | `smoothsil936` | neo-Hookean | `mu = 400 kPa` | 1.2 MPa | estimate (no published fit) |
//!
//! For the Yeoh sets `E0 = 6 C1`, which matches the table's `E0` column
//! (87, 216 and 689 kPa). The two Dragon Skin 30 sets disagree by a third
//! in `E0` (689 vs 922 kPa); the table's presets use seed 001's.
//! Smooth-Sil 936 has no published hyperelastic fit that we found: its preset
//! is an estimate, a neo-Hookean solid (no invented nonlinearity) with the
//! table's `E0 = 1.2 MPa`, between Dragon Skin 30 and Smooth-Sil 950;
//! calibrate it before trusting it.

use super::{Material, MaterialError, NeoHookean, PresetName, Yeoh};

/// A named material preset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// The name [`Material::preset`] takes (`"dragonskin10"`, ...).
    pub name: &'static str,
    /// The product's name.
    pub product: &'static str,
    /// The law and its constants (Pa).
    pub material: Material,
    /// Where the constants come from.
    pub source: &'static str,
    /// True when the constants are an estimate, not a published fit.
    pub estimate: bool,
    /// Uniaxial stretches (dimensionless, `[min, max]`) the preset is meant
    /// for. The sources publish no fitting range, so this is this project's
    /// assumption (host strains in a bent segment stay well inside it; seed
    /// 001's largest reported strain is 0.565). All presets have constants
    /// `>= 0` and are stable at every stretch; the tests check `[0.2, 8]`.
    pub stretch_range: [f64; 2],
}

const HOST_RANGE: [f64; 2] = [0.5, 2.0];

/// Every preset, in the order of the materials table.
pub const PRESETS: [Preset; 5] = [
    Preset {
        name: "ecoflex0050",
        product: "Smooth-On EcoFlex 00-50",
        material: Material::Yeoh(Yeoh {
            c1: 14.5e3,
            c2: 0.1e3,
            c3: 0.0,
        }),
        source: "SOROTOKI material library (parameters.md)",
        estimate: false,
        stretch_range: HOST_RANGE,
    },
    Preset {
        name: "dragonskin10",
        product: "Smooth-On Dragon Skin 10",
        material: Material::Yeoh(Yeoh {
            c1: 36.0e3,
            c2: 0.25e3,
            c3: 0.023e3,
        }),
        source: "seed 001 Table 2 (and SOROTOKI)",
        estimate: false,
        stretch_range: HOST_RANGE,
    },
    Preset {
        name: "dragonskin30",
        product: "Smooth-On Dragon Skin 30",
        material: Material::Yeoh(Yeoh {
            c1: 114.88e3,
            c2: 0.126e3,
            c3: 0.0,
        }),
        source: "seed 001 Table 2 (no C3 printed: 0)",
        estimate: false,
        stretch_range: HOST_RANGE,
    },
    Preset {
        name: "dragonskin30-sorotoki",
        product: "Smooth-On Dragon Skin 30",
        material: Material::Yeoh(Yeoh {
            c1: 153.6e3,
            c2: 1.6e3,
            c3: 0.0,
        }),
        source: "SOROTOKI material library (parameters.md)",
        estimate: false,
        stretch_range: HOST_RANGE,
    },
    Preset {
        name: "smoothsil936",
        product: "Smooth-On Smooth-Sil 936",
        material: Material::NeoHookean(NeoHookean { mu: 400.0e3 }),
        source: "estimate: neo-Hookean with E0 = 1.2 MPa (parameters.md), calibrate",
        estimate: true,
        stretch_range: HOST_RANGE,
    },
];

/// The preset called `name` (ASCII case ignored).
pub fn find(name: &str) -> Result<&'static Preset, MaterialError> {
    PRESETS
        .iter()
        .find(|p| p.name.eq_ignore_ascii_case(name))
        .ok_or(MaterialError::UnknownPreset {
            name: PresetName::new(name),
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::Hyperelastic;

    #[test]
    fn names_resolve_and_validate() {
        for p in &PRESETS {
            assert_eq!(find(p.name).unwrap().name, p.name);
            assert!(p.material.validate().is_ok(), "{}", p.name);
        }
        assert_eq!(find("DragonSkin10").unwrap().name, "dragonskin10");
        assert!(find("dragonskin20").is_err());
    }
}
