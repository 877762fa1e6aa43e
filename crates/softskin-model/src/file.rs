//! The model file's structure (`shared/spec/model-file.md`): plain serde
//! structs whose field names are the file's keys. Unknown keys are refused.
//!
//! These structs hold what the file says, unchecked; [`ModelFile::to_segment`]
//! turns it into a core [`Segment`](softskin_core::Segment), which is the
//! check ([`ModelFile::validate`] calls it). Lists whose length matters
//! (gravity, coefficients, Ogden terms) are `Vec`s so that a wrong length is
//! reported with the field's name, not by the parser. `[features]` is the
//! core's [`Features`] itself.

use crate::error::ModelError;
use serde::{Deserialize, Serialize};
use softskin_core::materials::{Hyperelastic, Material, Yeoh, PRESETS};
use softskin_core::segment::{PAPER_MAX_PRESSURE, STANDARD_GRAVITY};
use softskin_core::Features;

/// One model file: a segment (host cylinder and skin) and its model
/// features. SI units throughout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Short name of the model, e.g. `"parallel-dragonskin10"`.
    pub name: String,
    /// Free text: what the model is and where its values come from.
    #[serde(default)]
    pub description: String,
    /// The host cylinder.
    pub body: BodyFile,
    /// The surroundings (gravity).
    #[serde(default)]
    pub environment: EnvironmentFile,
    /// `[features]`: which model effects are on, read straight into the
    /// core's switches (every one optional, default [`Features::ALL`]: all
    /// on except `strain_stiffening`; an unknown key is refused).
    #[serde(default)]
    pub features: Features,
    /// Actuation limits.
    #[serde(default)]
    pub limits: LimitsFile,
    /// The skin paths, 1 to 8, in order (actuator and sensor numbering
    /// follow this order).
    #[serde(default)]
    pub paths: Vec<PathFile>,
    /// The state estimator's settings for this robot, if calibrated
    /// (`softskin calibrate`); absent: the estimator's defaults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<crate::estimator::EstimatorFile>,
}

/// `[body]`: the soft host cylinder and its rigid end caps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    /// Length of the deformable cylinder `l_cyl` (m).
    pub length: f64,
    /// Radius of the cylinder (m).
    pub radius: f64,
    /// Length of each rigid end cap `l_cap` (m).
    pub cap_length: f64,
    /// Mass of the whole segment (kg).
    pub mass: f64,
    /// Host material: the name of a softskin-core preset
    /// ([`softskin_core::materials::PRESETS`]: `ecoflex0050`, `dragonskin10`,
    /// `dragonskin30`, `dragonskin30-sorotoki`, `smoothsil936`; ASCII case
    /// ignored). Optional.
    ///
    /// When `youngs_modulus` is absent, the preset's small-strain modulus
    /// `E0` is used (e.g. `dragonskin10`: `6 x 36 kPa = 216 kPa`). When both
    /// are given, the explicit `youngs_modulus` wins and the preset only
    /// names the material. An unknown name is a validation error
    /// (`body.material: unknown material "x"; known: ...`).
    ///
    /// The preset's nonlinear (hyperelastic) law is the host law of the
    /// `features.strain_stiffening` effect (unless `yeoh` gives one). The
    /// name is kept when a file is written back (TOML and JSON round trips
    /// preserve it), but [`ModelFile::from_segment`] cannot know it (a core
    /// segment holds the law, not its name) and writes a Yeoh law as `yeoh`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// The host's Yeoh constants `[C1, C2, C3]` (Pa), seed 001 (the
    /// `I1`-only form): the host law of `features.strain_stiffening`, in
    /// place of `material`'s. Only the shape matters (`C2/C1`, `C3/C1`): the
    /// law's small-strain modulus is rescaled to the body's `E`. Absent, and
    /// no `material`: the neo-Hookean solid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yeoh: Option<[f64; 3]>,
    /// Young's modulus of the host material (Pa). Required unless `material`
    /// is given; when both are given this value wins over the preset's `E0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// Poisson ratio of the host material (-), in (-1, 0.5].
    pub poisson_ratio: f64,
    /// Bending stiffness `K_b` (N m^2); replaces `E I` when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bending_stiffness: Option<f64>,
    /// Axial stiffness `K_a` (N); replaces `E A` when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial_stiffness: Option<f64>,
    /// Torsional stiffness `K_t` (N m^2); replaces `G J` when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsional_stiffness: Option<f64>,
}

impl BodyFile {
    /// The host material law named by `material`, if any.
    ///
    /// An unknown name is an error naming `body.material` and listing the
    /// known presets. The law is not used by the mechanics yet (see
    /// [`BodyFile::material`]).
    pub fn material_law(&self) -> Result<Option<Material>, ModelError> {
        match &self.material {
            None => Ok(None),
            Some(name) => Material::preset(name).map(Some).map_err(|_| {
                let known: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
                ModelError::invalid(
                    "body.material",
                    format!("unknown material {name:?}; known: {}", known.join(", ")),
                )
            }),
        }
    }

    /// The host law the segment's `strain_stiffening` feature uses: `yeoh`
    /// when given, else `material`'s law, else `None` (the core's
    /// neo-Hookean default).
    pub fn host_law(&self) -> Result<Option<Material>, ModelError> {
        if let Some([c1, c2, c3]) = self.yeoh {
            return Ok(Some(Material::Yeoh(Yeoh { c1, c2, c3 })));
        }
        self.material_law()
    }

    /// The Young's modulus (Pa) the segment uses: `youngs_modulus` when
    /// given (it wins over the material), else the `E0` of the `material`
    /// preset. Neither given is an error naming `body.youngs_modulus`.
    ///
    /// The value itself is not range-checked here; the core's
    /// [`Body::validate`](softskin_core::body::Body::validate) does that.
    pub fn resolved_youngs_modulus(&self) -> Result<f64, ModelError> {
        let law = self.material_law()?;
        match (self.youngs_modulus, law) {
            (Some(e), _) => Ok(e),
            (None, Some(law)) => Ok(law.e0()),
            (None, None) => Err(ModelError::invalid(
                "body.youngs_modulus",
                "required unless body.material names a material preset",
            )),
        }
    }
}

/// `[environment]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentFile {
    /// Gravity in frame 1 (m/s^2), three components; default
    /// `[0, 0, -9.81]` (the segment stands upright).
    #[serde(default = "standard_gravity")]
    pub gravity: Vec<f64>,
}

impl Default for EnvironmentFile {
    fn default() -> Self {
        EnvironmentFile {
            gravity: standard_gravity(),
        }
    }
}

/// `[limits]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsFile {
    /// Largest actuator gauge pressure `P_max` (Pa); default 172 375 Pa
    /// (25 psi, the paper's limit).
    #[serde(default = "paper_max_pressure")]
    pub max_pressure: f64,
}

impl Default for LimitsFile {
    fn default() -> Self {
        LimitsFile {
            max_pressure: PAPER_MAX_PRESSURE,
        }
    }
}

/// One `[[paths]]` entry: a helical path on the skin and what it carries.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathFile {
    /// Name of the path (unique in the file), e.g. `"1"`.
    pub name: String,
    /// Azimuth rate `beta0` (rad/m); 0 for a parallel skin.
    pub beta0: f64,
    /// Azimuth at the base `beta1` (rad).
    pub beta1: f64,
    /// Path radius (m); defaults to `body.radius`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Interface spring stiffness `k_int` (N/m); absent: rigid interface.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface_stiffness: Option<f64>,
    /// The actuator on this path, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorFile>,
    /// The sensor on this path, if any (under the actuator when both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<SensorFile>,
}

/// `[paths.actuator]`: a pneumatic actuator following eq. 10.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorFile {
    /// `c0..c4` of `F = c0 + c1 P + c2 l + c3 P l + c4 l^2`, exactly five,
    /// in N, N/Pa, N/m, N/(Pa m), N/m^2 (F in N, P in Pa, l in m). The
    /// pressure terms `c1`, `c3` must not both be 0 (the force would not
    /// depend on the pressure).
    pub coefficients: Vec<f64>,
}

/// `[paths.sensor]`: a stretchable strain sensor (eqs. 11-12).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorFile {
    /// Width `w` (m).
    pub width: f64,
    /// Thickness `t` (m).
    pub thickness: f64,
    /// Initial (designed) length `l_s,init` (m).
    pub initial_length: f64,
    /// Largest length seen before use (m), where the plastic memory starts;
    /// absent: a new sensor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_length: Option<f64>,
    /// Ogden moduli `mu_i` (Pa), 1 to 4 terms. With the exponents they
    /// must make a stable law: a small-strain modulus
    /// `E0 = sum(mu_i (gamma_i + 1)) > 0` (eq. 12; the paper's: 239 kPa).
    pub ogden_mu: Vec<f64>,
    /// Ogden exponents `gamma_i` (-), as many as `ogden_mu`, not all 0.
    pub ogden_alpha: Vec<f64>,
    /// Poisson ratio of the sensor material (-), in (-1, 0.5].
    pub poisson_ratio: f64,
    /// Plastic fit slope `d0` (-), eq. 11b.
    pub plastic_d0: f64,
    /// Plastic fit offset `d1` (-), eq. 11b.
    pub plastic_d1: f64,
}

fn standard_gravity() -> Vec<f64> {
    STANDARD_GRAVITY.to_vec()
}

fn paper_max_pressure() -> f64 {
    PAPER_MAX_PRESSURE
}
