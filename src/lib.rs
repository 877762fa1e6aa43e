//! # softskin
//!
//! Estimation and control of the shape of soft robots driven by robotic
//! skins. This facade re-exports the workspace's crates:
//!
//! - [`core`]: the `no_std`, allocation-free segment model (seed 000) and its
//!   real-time solvers;
#![forbid(unsafe_code)]

pub use softskin_core as core;
