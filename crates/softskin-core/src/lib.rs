//! # softskin-core
//!
//! The quasi-static segment model of robotic skins on soft cylinders
//! (seed 000, read as in `shared/spec/segment-model.md`), in `no_std` and
//! without heap allocation, for embedded control loops.
//!
//! All quantities are SI: metres, newtons, pascals, kilograms, radians.
//!
//! Data flows one way: a [`Segment`] (plain data, fixed
//! capacity, cheap to copy) and the pressures go into
//! [`mechanics::solve`], which returns an
//! [`Equilibrium`](mechanics::Equilibrium): the state, the path, component and
//! sensor lengths, the tensions and an honest convergence report.
//! [`kinematics`] maps a state to tracked points (eqs. 18-19) and scores them
//! (eq. 20).
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(any(feature = "std", test))]
extern crate std;

pub mod actuator;
pub mod body;
pub mod chain;
pub mod chain_control;
pub mod chain_estimate;
pub mod control;
pub mod dual;
pub mod error;
pub mod estimate;
pub mod features;
pub mod feedback;
pub mod frame;
pub mod gravity;
pub mod host;
pub mod hyperdual;
pub mod interface;
pub mod kinematics;
pub mod materials;
pub mod math;
pub mod mechanics;
pub mod path;
pub mod quadrature;
pub mod random;
pub mod real;
pub mod resultant;
pub mod segment;
pub mod sensor;
pub mod solver;
pub mod state;
pub(crate) mod statics_inverse;

pub use error::{InputError, InvalidSetting};
pub use features::Features;
pub use segment::{Segment, MAX_PATHS};
pub use state::State;
