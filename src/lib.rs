//! # softskin
//!
//! Estimation and control of the shape of soft robots driven by robotic
//! skins. This facade re-exports the workspace's crates:
//!
//! - [`core`]: the `no_std`, allocation-free segment model (seed 000) and its
//!   real-time solvers;
//! - [`model`]: model files (TOML/JSON) with field-named validation, their
//!   conversion to core segments, and the paper's presets;
//! - [`replay`]: MCAP logs: schemas, reader, writer, simulate, replay through
//!   the estimator;
//! - [`wren`]: seed 002's Wren-reinforced rotary actuator: kinematics, the
//!   homogenised orthotropic chamber and its finite-difference shell model;
//! - [`fit`]: offline fits: datasets, calibration, identifiability, the
//!   effect catalog, diagnose, the factorial study, material-law fits;
//! - [`spa`]: seed 001's PneuNet bending actuator: the reduced-order moment
//!   balance of cavity pressure against a hyperelastic wall;
#![forbid(unsafe_code)]

pub use softskin_core as core;
pub use softskin_fit as fit;
pub use softskin_model as model;
pub use softskin_paper as paper;
pub use softskin_replay as replay;
pub use softskin_spa as spa;
pub use softskin_wren as wren;
