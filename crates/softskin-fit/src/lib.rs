//! # softskin-fit
//!
//! Offline fits of robotic-skin segment models (std): where a model and
//! measured data disagree, which physical effect the model is missing, and
//! how much of the gap adding it closes (issue 6), and fits of hyperelastic
//! material laws to stress-stretch data (issue 8).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod material_fit;
