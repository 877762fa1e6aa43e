//! # softskin-fit
//!
//! Offline fits of robotic-skin segment models (std): where a model and
//! measured data disagree, which physical effect the model is missing, and
//! how much of the gap adding it closes (issue 6), and fits of hyperelastic
//! material laws to stress-stretch data (issue 8), and the host moduli
//! fitted to the paper's maximum travel (issue 17, [`travel`]); a log
//! read by `softskin-replay` becomes a fit's data in [`log_dataset`]. Every
//! error of eq. 20 here is [`tracking`]'s (seed 000's per-sample mean over
//! the visible markers, then the mean over samples).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod calibrate;
pub mod dataset;
pub mod diagnose;
pub mod effects;
pub mod error;
pub mod factorial;
pub mod identify;
pub mod locate;
pub mod log_dataset;
pub mod material_fit;
pub mod params;
pub mod predict;
pub mod sensor_faults;
pub mod subject;
pub mod tracking;
pub mod travel;

pub use calibrate::{
    calibrate, calibrate_with_faults, Calibration, CalibrationSettings, FitStatus, Fitted,
};
pub use dataset::{Dataset, Noise, Sample};
pub use diagnose::{assess, diagnose, Assessment, DiagnoseSettings, Diagnosis, Step};
pub use effects::{catalog, Effect};
pub use error::FitError;
pub use factorial::{factorial, Combination, Factorial};
pub use params::Param;
pub use predict::{predict, Prediction};
pub use sensor_faults::{FaultKind, FittedFault, SensorFault};
pub use subject::{ChainParam, FitParam, Subject};
pub use travel::{
    fit_modulus_to_travel, max_travel, TravelFit, TravelFitSettings, TravelFitStatus,
};
