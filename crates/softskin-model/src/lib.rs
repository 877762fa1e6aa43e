//! # softskin-model
//!
//! Model files for softskin segments (`shared/spec/model-file.md`): one
//! segment (host cylinder and robotic skin) and its model features, in TOML
//! (the main form) or JSON with the same structure. SI units throughout.
//!
//! - [`file`](mod@file): the serde structs, whose field names are the file's keys
//!   (unknown keys are refused);
//! - [`validate`]: the file's own checks (names, list lengths) and the
//!   mapping of the core's checks onto the file's fields, e.g.
//!   `paths[2].sensor.width: must be > 0, got 0`;
//! - [`convert`]: model file <-> core [`Segment`](softskin_core::Segment)
//!   (building the segment is the validation, run once);
//! - [`io`]: text and files ([`load`], [`load_file`], [`ModelFile::save`]);
//! - [`presets`]: the paper's five experiments, embedded, and their
//!   calibrated twins (`<name>-calibrated`, issue 17);
//! - [`chain`](mod@chain): arms of several segments (`[[segments]]`,
//!   issue 21) and their presets `arm2-dragonskin10`, `arm3-mixed`.
//!
//! ```
//! let file = softskin_model::load("parallel-dragonskin10")?;
//! let segment = file.to_segment()?;
//! assert_eq!(segment.n_actuators(), 4);
//! # Ok::<(), softskin_model::ModelError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod chain;
pub mod convert;
pub mod error;
pub mod estimator;
pub mod file;
pub mod io;
pub mod presets;
pub mod set;
pub mod validate;

pub use chain::{
    chain_preset_names, is_chain_text, load_chain, names_a_chain, ChainFile, ChainModel,
    PayloadFile, SegmentEntry,
};
pub use error::ModelError;
pub use estimator::EstimatorFile;
pub use file::{
    ActuatorFile, BodyFile, EnvironmentFile, LimitsFile, ModelFile, PathFile, SensorFile,
};
pub use io::{load, load_file, Format};
pub use presets::{
    calibrated_preset_names, original_preset_names, preset, preset_list, preset_names,
    preset_source, CALIBRATED_SUFFIX,
};
