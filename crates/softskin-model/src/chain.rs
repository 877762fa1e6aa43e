//! Chain files (issue 21): an arm of several segments stacked end to end,
//! `[[segments]]`, each a segment as a model file describes it (a preset
//! by name, or the model file's tables inline under `[segments.model]`)
//! with the mass of its top cap, the chain's gravity in its base frame
//! (`[environment]`) and a tip load (`[payload]`); SI units. A one-segment
//! model file is a chain of one ([`load_chain`]).
//!
//! ```toml
//! name = "arm2-dragonskin10"
//! [environment]
//! gravity = [0.0, 0.0, 9.81]     # m/s^2, base frame: hanging
//! [payload]
//! mass = 0.0                     # kg, at the tip (the last cap's top plane)
//! force = [0.0, 0.0, 0.0]        # N, base frame, at the tip
//! [[segments]]
//! preset = "parallel-dragonskin10"
//! top_cap_mass = 0.02            # kg, at the cap's centroid
//! [[segments]]
//! preset = "parallel-dragonskin10"
//! ```
//!
//! A segment's own `[environment]` is not used: each segment's gravity
//! follows from the chain's and the segments below
//! ([`softskin_core::chain`]).

use crate::error::ModelError;
use crate::file::{EnvironmentFile, ModelFile};
use crate::validate::three_components;
use serde::{Deserialize, Serialize};
use softskin_core::chain::{Chain, Link, Payload, MAX_SEGMENTS};

/// A chain file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainFile {
    /// Short name, e.g. `"arm2-dragonskin10"`.
    pub name: String,
    /// Free text: what the arm is and where its values come from.
    #[serde(default)]
    pub description: String,
    /// The chain's gravity in its base frame (the first segment's frame 1,
    /// m/s^2); default upright, `[0, 0, -9.81]`.
    #[serde(default)]
    pub environment: EnvironmentFile,
    /// The tip load.
    #[serde(default)]
    pub payload: PayloadFile,
    /// The segments, base first (1 to [`MAX_SEGMENTS`]).
    pub segments: Vec<SegmentEntry>,
}

/// `[payload]`: a load at the chain's tip, the top plane of the last top
/// cap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadFile {
    /// A mass at the tip (kg, >= 0).
    #[serde(default)]
    pub mass: f64,
    /// A force at the tip (N, base frame), three components.
    #[serde(default = "no_force")]
    pub force: Vec<f64>,
}

fn no_force() -> Vec<f64> {
    vec![0.0; 3]
}

impl Default for PayloadFile {
    /// No payload.
    fn default() -> Self {
        PayloadFile {
            mass: 0.0,
            force: no_force(),
        }
    }
}

/// One `[[segments]]` entry: a segment and its top cap's mass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentEntry {
    /// A preset's name ([`crate::preset_names`]); or give `model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// The segment's model file, inline; or give `preset`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelFile>,
    /// Mass of the segment's top cap (kg, >= 0), at the cap's centroid.
    #[serde(default)]
    pub top_cap_mass: f64,
}

impl SegmentEntry {
    /// The entry's model file (the preset's, or the inline one); `field`
    /// names the entry in errors (`segments[1]`).
    fn model_file(&self, field: &str) -> Result<ModelFile, ModelError> {
        match (&self.preset, &self.model) {
            (Some(name), None) => crate::preset(name).map_err(|e| match e {
                ModelError::UnknownPreset(_) => ModelError::invalid(
                    format!("{field}.preset"),
                    format!(
                        "unknown preset {name:?}; the presets are {}",
                        crate::preset_list()
                    ),
                ),
                e => e,
            }),
            (None, Some(m)) => Ok(m.clone()),
            (Some(_), Some(_)) => Err(ModelError::invalid(
                field,
                "give either preset or model, not both",
            )),
            (None, None) => Err(ModelError::invalid(
                field,
                "give a preset (preset = \"...\") or an inline [segments.model]",
            )),
        }
    }
}

/// A chain file as the core's [`Chain`] wants it: per segment its model
/// file and link.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainModel {
    /// The file (or the chain of one a model file means).
    pub file: ChainFile,
    /// Per segment, its model file.
    pub models: Vec<ModelFile>,
    /// The core chain.
    pub chain: Chain,
    /// Whether it came from a chain file or chain preset (`false`: a
    /// segment's model file or preset, a chain of one).
    pub from_chain_file: bool,
}

impl ChainModel {
    /// The chain file with every segment's model inline (no `preset`
    /// entries): self-describing, as a log's attachment must be, and the
    /// file `--set` keys address (`segments[1].model.body.mass`).
    pub fn inlined(&self) -> ChainFile {
        let mut file = self.file.clone();
        for (entry, model) in file.segments.iter_mut().zip(self.models.iter()) {
            entry.preset = None;
            entry.model = Some(model.clone());
        }
        file
    }

    /// [`ChainModel::inlined`] as TOML text (it reads back to an equal
    /// chain).
    pub fn to_toml_string(&self) -> Result<String, ModelError> {
        toml::to_string(&self.inlined()).map_err(|e| ModelError::Serialize {
            format: "TOML",
            message: e.to_string(),
        })
    }
}

impl ChainFile {
    /// The chain of one segment a model file means: its gravity, no top cap
    /// mass, no payload.
    pub fn of_segment(model: &ModelFile) -> ChainFile {
        ChainFile {
            name: model.name.clone(),
            description: model.description.clone(),
            environment: model.environment.clone(),
            payload: PayloadFile::default(),
            segments: vec![SegmentEntry {
                preset: None,
                model: Some(model.clone()),
                top_cap_mass: 0.0,
            }],
        }
    }

    /// Parses and builds a TOML chain file.
    pub fn from_toml_str(text: &str) -> Result<ChainModel, ModelError> {
        let file: ChainFile = toml::from_str(text).map_err(|e| ModelError::Parse {
            format: "TOML",
            message: e.to_string(),
        })?;
        file.build()
    }

    /// The segments' model files and the core chain; every value checked,
    /// the error naming its field (`segments[1].model.body.length: ...`,
    /// `payload.force[2]: ...`).
    pub fn build(&self) -> Result<ChainModel, ModelError> {
        let n = self.segments.len();
        if !(1..=MAX_SEGMENTS).contains(&n) {
            return Err(ModelError::invalid(
                "segments",
                format!("a chain has 1 to {MAX_SEGMENTS} segments, got {n}"),
            ));
        }
        let gravity = three("environment.gravity", &self.environment.gravity)?;
        let mut models = Vec::with_capacity(n);
        let mut links = Vec::with_capacity(n);
        for (i, entry) in self.segments.iter().enumerate() {
            let field = format!("segments[{i}]");
            let m = entry.model_file(&field)?;
            let prefix = if entry.preset.is_some() {
                field.clone()
            } else {
                format!("{field}.model")
            };
            let seg = m
                .to_segment()
                .map_err(|e| prefixed(e, &prefix))?
                .with_gravity(gravity)
                .map_err(|e| ModelError::invalid("environment.gravity", e.to_string()))?;
            let mass = entry.top_cap_mass;
            if !(mass >= 0.0 && mass.is_finite()) {
                return Err(ModelError::invalid(
                    format!("{field}.top_cap_mass"),
                    format!("must be finite and >= 0 kg, got {mass}"),
                ));
            }
            models.push(m);
            links.push(Link {
                segment: seg,
                top_cap_mass: mass,
            });
        }
        let p = &self.payload;
        if !(p.mass >= 0.0 && p.mass.is_finite()) {
            return Err(ModelError::invalid(
                "payload.mass",
                format!("must be finite and >= 0 kg, got {}", p.mass),
            ));
        }
        let force = three("payload.force", &p.force)?;
        let chain = Chain::new(
            &links,
            Payload {
                mass: p.mass,
                force,
            },
        )
        .map_err(|e| ModelError::invalid("segments", e.to_string()))?;
        Ok(ChainModel {
            file: self.clone(),
            models,
            chain,
            from_chain_file: true,
        })
    }
}

/// The three finite components of `v`, or an error naming `field` (its
/// length, [`three_components`]) or `field[i]` (a non-finite one).
fn three(field: &str, v: &[f64]) -> Result<[f64; 3], ModelError> {
    let a = three_components(field, v)?;
    if let Some(i) = a.iter().position(|x| !x.is_finite()) {
        return Err(ModelError::invalid(
            format!("{field}[{i}]"),
            format!("must be finite, got {}", a[i]),
        ));
    }
    Ok(a)
}

/// `e` with its field under `prefix` (`segments[1].model.body.length`).
fn prefixed(e: ModelError, prefix: &str) -> ModelError {
    match e {
        ModelError::Invalid { field, message } => ModelError::Invalid {
            field: format!("{prefix}.{field}"),
            message,
        },
        e => ModelError::invalid(prefix, e.to_string()),
    }
}

/// The embedded chain presets, from `fixtures/chains/<name>.toml`.
const CHAIN_PRESETS: [(&str, &str); 2] = [
    (
        "arm2-dragonskin10",
        include_str!("../../../fixtures/chains/arm2-dragonskin10.toml"),
    ),
    (
        "arm3-mixed",
        include_str!("../../../fixtures/chains/arm3-mixed.toml"),
    ),
];

/// The chain presets' names.
pub fn chain_preset_names() -> [&'static str; 2] {
    CHAIN_PRESETS.map(|(n, _)| n)
}

/// A chain by chain preset name, by segment preset name (a chain of one),
/// or from a file: a chain file (it has `segments`) or a model file (a
/// chain of one).
pub fn load_chain(name_or_path: &str) -> Result<ChainModel, ModelError> {
    if let Some((_, text)) = CHAIN_PRESETS.iter().find(|(n, _)| *n == name_or_path) {
        return ChainFile::from_toml_str(text);
    }
    if crate::preset_names().contains(&name_or_path) {
        return of_segment(&crate::preset(name_or_path)?);
    }
    let text = std::fs::read_to_string(name_or_path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            ModelError::NoSuchModel {
                name: name_or_path.to_string(),
                source,
            }
        } else {
            ModelError::Io {
                path: name_or_path.to_string(),
                source,
            }
        }
    })?;
    if is_chain_text(&text) {
        ChainFile::from_toml_str(&text)
    } else {
        of_segment(&crate::load_file(name_or_path)?)
    }
}

/// Whether a model file's text is a chain file (it has `segments`).
pub fn is_chain_text(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("segments"))
}

/// Whether `name_or_path` names a chain of several segments: a chain
/// preset, or a file that is a chain file (it has `[[segments]]`); a
/// segment's preset or model file does not.
pub fn names_a_chain(name_or_path: &str) -> bool {
    if chain_preset_names().contains(&name_or_path) {
        return true;
    }
    std::fs::read_to_string(name_or_path).is_ok_and(|t| is_chain_text(&t))
}

/// A segment's model file as a chain of one.
fn of_segment(model: &ModelFile) -> Result<ChainModel, ModelError> {
    let mut c = ChainFile::of_segment(model).build()?;
    c.from_chain_file = false;
    Ok(c)
}
