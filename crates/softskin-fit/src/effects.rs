//! The effect catalog: the physical effects a segment model may lack, each
//! a switch of the model file with the parameters it brings.
//!
//! | name | effect | switch | parameters fitted with it |
//! |---|---|---|---|
//! | `C` | compressibility: the centerline stretch is free (seed 000 eq. 17c) | `features.compressibility` | none |
//! | `G` | gravity: the segment's weight at its deformed midpoint (eqs. 15-16) | `features.gravity` | none (the mass is measured) |
//! | `F` | sensor forces: the sensors' elastic tension acts on the body (eq. 12) | `features.sensor_forces` | none |
//! | `I` | interface springs in series with each path's components (eqs. 6-7, 14) | `features.interface` | `paths[k].interface_stiffness` of every path |
//! | `plasticity` | the sensors' plastic pre-strain memory (eq. 11) | `features.sensor_plasticity` | none |
//! | `torsion` | a torsional stiffness of its own: the paper suspects the Poisson ratio, which sets `K_t = E I / (1 + nu)` alone | `body.torsional_stiffness` | `body.torsional_stiffness` |
//! | `stiffening` | strain stiffening of the host (a Yeoh law, seed 001; `softskin_core::host`) | `features.strain_stiffening` | `body.yeoh[1]` (`C2`) |
//! | `distributed` | gravity distributed along the body by virtual work instead of the midpoint's point weight (issue 20; `softskin_core::gravity`) | `features.gravity` and `features.gravity_model = "distributed"` | none |
//!
//! A new effect implements [`Effect`] and joins [`catalog`]; the diagnose
//! loop and the factorial study use only the trait.

use crate::error::FitError;
use crate::params::{yeoh_of, Param};
use softskin_core::features::GravityModel;
use softskin_model::ModelFile;

/// A physical effect a model may lack.
pub trait Effect: Send + Sync {
    /// The catalog's short name (`C`, `G`, `F`, `I`, `plasticity`,
    /// `torsion`, `stiffening`, `distributed`).
    fn name(&self) -> &'static str;
    /// Its physics, in one sentence with the source.
    fn physics(&self) -> &'static str;
    /// Whether `model` has it.
    fn present(&self, model: &ModelFile) -> bool;
    /// `model` with the effect switched on, its parameters at their start
    /// values.
    fn add(&self, model: &ModelFile) -> ModelFile;
    /// The parameters the effect brings, to fit with the model's own, in a
    /// model that has it.
    fn params(&self, model: &ModelFile) -> Vec<Param>;
}

struct Switch {
    name: &'static str,
    physics: &'static str,
    get: fn(&ModelFile) -> bool,
    set: fn(&mut ModelFile),
}

impl Effect for Switch {
    fn name(&self) -> &'static str {
        self.name
    }
    fn physics(&self) -> &'static str {
        self.physics
    }
    fn present(&self, m: &ModelFile) -> bool {
        (self.get)(m)
    }
    fn add(&self, m: &ModelFile) -> ModelFile {
        let mut m = m.clone();
        (self.set)(&mut m);
        m
    }
    fn params(&self, _: &ModelFile) -> Vec<Param> {
        Vec::new()
    }
}

/// Feature I, with every path's interface stiffness as a parameter.
struct Interface;

/// Start value of an interface stiffness the model file does not give
/// (N/m): the middle of seed 000's Tables 2-3.
pub const INTERFACE_START: f64 = 500.0;

impl Effect for Interface {
    fn name(&self) -> &'static str {
        "I"
    }
    fn physics(&self) -> &'static str {
        "interface springs: a linear spring in series with each path's actuator and sensor \
         (seed 000 eqs. 6-7, 14)"
    }
    fn present(&self, m: &ModelFile) -> bool {
        m.features.interface
    }
    fn add(&self, m: &ModelFile) -> ModelFile {
        let mut m = m.clone();
        m.features.interface = true;
        for p in &mut m.paths {
            p.interface_stiffness.get_or_insert(INTERFACE_START);
        }
        m
    }
    fn params(&self, m: &ModelFile) -> Vec<Param> {
        (0..m.paths.len()).map(Param::InterfaceStiffness).collect()
    }
}

/// A free torsional stiffness.
struct Torsion;

impl Effect for Torsion {
    fn name(&self) -> &'static str {
        "torsion"
    }
    fn physics(&self) -> &'static str {
        "torsional stiffness of its own, K_t free instead of E I / (1 + nu) from the assumed \
         Poisson ratio (seed 000 eq. 17d; the paper suspects nu)"
    }
    fn present(&self, m: &ModelFile) -> bool {
        m.body.torsional_stiffness.is_some()
    }
    fn add(&self, m: &ModelFile) -> ModelFile {
        let mut m = m.clone();
        if let Ok(k) = Param::TorsionalStiffness.get(&m) {
            m.body.torsional_stiffness = Some(k);
        }
        m
    }
    fn params(&self, _: &ModelFile) -> Vec<Param> {
        vec![Param::TorsionalStiffness]
    }
}

/// Strain stiffening of the host.
struct Stiffening;

impl Effect for Stiffening {
    fn name(&self) -> &'static str {
        "stiffening"
    }
    fn physics(&self) -> &'static str {
        "strain stiffening of the host: moment-curvature and force-stretch from a Yeoh law \
         (seed 001) instead of constant E (softskin_core::host)"
    }
    fn present(&self, m: &ModelFile) -> bool {
        m.features.strain_stiffening
    }
    fn add(&self, m: &ModelFile) -> ModelFile {
        let mut m = m.clone();
        m.features.strain_stiffening = true;
        if m.body.yeoh.is_none() {
            m.body.yeoh = yeoh_of(&m).ok();
        }
        m
    }
    fn params(&self, _: &ModelFile) -> Vec<Param> {
        vec![Param::YeohC2]
    }
}

/// Every effect of the catalog, in the order of the module's table.
pub fn catalog() -> Vec<Box<dyn Effect>> {
    vec![
        Box::new(Switch {
            name: "C",
            physics:
                "compressibility: the centerline stretch lambda is free, F.e3 = K_a (lambda - 1) \
                      (seed 000 eq. 17c)",
            get: |m| m.features.compressibility,
            set: |m| m.features.compressibility = true,
        }),
        Box::new(Switch {
            name: "G",
            physics: "gravity: the segment's weight acts at its deformed centerline midpoint \
                      (seed 000 eqs. 15-16)",
            get: |m| m.features.gravity,
            set: |m| m.features.gravity = true,
        }),
        Box::new(Switch {
            name: "F",
            physics: "sensor forces: the sensors' elastic tension (eq. 12) acts on the body \
                      (seed 000 section 3.2)",
            get: |m| m.features.sensor_forces,
            set: |m| m.features.sensor_forces = true,
        }),
        Box::new(Interface),
        Box::new(Switch {
            name: "plasticity",
            physics: "sensor plastic memory: each sensor's rest length grows with the largest \
                      stretch it has seen (seed 000 eq. 11)",
            get: |m| m.features.sensor_plasticity,
            set: |m| m.features.sensor_plasticity = true,
        }),
        Box::new(Torsion),
        Box::new(Stiffening),
        Box::new(Switch {
            name: "distributed",
            physics: "distributed gravity: the weight spread along the body, entering by its \
                      virtual work through the kinematics, instead of the whole weight at the \
                      deformed midpoint (issue 20; softskin_core::gravity)",
            get: |m| m.features.gravity && m.features.gravity_model == GravityModel::Distributed,
            set: |m| {
                m.features.gravity = true;
                m.features.gravity_model = GravityModel::Distributed;
            },
        }),
    ]
}

/// The catalog's effect called `name` (ASCII case ignored).
pub fn effect(name: &str) -> Result<Box<dyn Effect>, FitError> {
    catalog()
        .into_iter()
        .find(|e| e.name().eq_ignore_ascii_case(name.trim()))
        .ok_or_else(|| FitError::Unknown {
            what: "effect",
            name: name.into(),
            reason: format!("known: {}", names().join(", ")),
        })
}

/// The catalog's short names, in order.
pub fn names() -> Vec<&'static str> {
    catalog().iter().map(|e| e.name()).collect()
}

/// `model` without effect `name`: the switch off (and, for `torsion`,
/// the override removed; for `stiffening`, the Yeoh constants kept but
/// unused). For making the starting models of tests and studies.
pub fn remove(model: &ModelFile, name: &str) -> Result<ModelFile, FitError> {
    let e = effect(name)?;
    let mut m = model.clone();
    match e.name() {
        "C" => m.features.compressibility = false,
        "G" => m.features.gravity = false,
        "F" => m.features.sensor_forces = false,
        "I" => m.features.interface = false,
        "plasticity" => m.features.sensor_plasticity = false,
        "torsion" => m.body.torsional_stiffness = None,
        "stiffening" => m.features.strain_stiffening = false,
        "distributed" => m.features.gravity_model = GravityModel::Lumped,
        _ => {}
    }
    Ok(m)
}

/// The free parameters of `model`: the host modulus `E`, and the
/// parameters of every catalog effect it has.
pub fn model_params(model: &ModelFile) -> Vec<Param> {
    let mut v = vec![Param::YoungsModulus];
    for e in catalog() {
        if e.present(model) {
            for p in e.params(model) {
                if !v.contains(&p) {
                    v.push(p);
                }
            }
        }
    }
    v
}

/// `given` names checked against the catalog (ASCII case ignored, blanks
/// skipped), spelled as the catalog spells them; the first unknown name is
/// an error listing the catalog.
pub fn canonical_names(given: &[String]) -> Result<Vec<String>, FitError> {
    given
        .iter()
        .map(|g| g.trim())
        .filter(|g| !g.is_empty())
        .map(|g| effect(g).map(|e| e.name().to_string()))
        .collect()
}
