//! # softskin-wren
//!
//! Seed 002 (`shared/seeds/002_*.txt`, Gayral, Rubbert and Renaud, IROS
//! 2019): a rotary soft actuator whose chamber is reinforced by a compliant
//! Wren mechanism, modelled as a homogenised orthotropic cylindrical
//! membrane and solved by an incremental finite-difference scheme.
//!
//! - [`kinematics`]: the unwrapped Wren mechanism, eqs. 1-4, Fig. 3;
//! - [`chamber`]: the design and material parameters, the area ratios and
//!   the mixture law (eq. 5), the rotated compliance (eq. 8);
//! - [`shell`]: the incremental finite-difference model (eqs. 6-11), with
//!   the readings chosen where the printed equations are garbled; the two
//!   readings of eqs. 9-10 ([`shell::Reading`]: `printed`, the default, and
//!   `consistent`) are a choice of every function that runs the model,
//!   through its [`shell::ShellSettings`];
//! - [`identify`]: section IV, the identification Jacobian w.r.t.
//!   `xi = (E_vw, E_tb, G_vw, G_tb, nu_vw, nu_tb)`, its scaled singular
//!   values, the identifiable parameters and the observability index O1;
//! - [`measure`]: poses `rho`, actuators (a design under a pressure ramp),
//!   the paper's C1-C3 / V1-V7, the sensitivities `J_xi`, `J_rho`;
//! - [`accuracy`]: conditions (14) and (15) over Table II's workspace, the
//!   admissible `dE`, `dnu` (Fig. 6) and the worst-case corner;
//! - [`calibrate`]: Levenberg-Marquardt calibration of the identifiable
//!   parameters, their covariance, the verification errors;
//! - [`design`]: the search for rotary designs (Table V's goal).
//!
//! Everything is SI: m, Pa, rad. (The paper's tables are in mm, MPa, bar and
//! degrees; [`chamber::Design::table1`] and [`chamber::Materials::TABLE1`]
//! hold its Table I converted; [`chamber::theta0_from_degrees`] checks and
//! converts a leg angle given in degrees, as the CLI and Python take it.)
//!
//! Sizes that set the work of a run (load steps and nodes of [`shell`],
//! the sampling of [`accuracy`], the grid and refinement of [`design`], the
//! points of [`kinematics::fig3_family`]) have documented caps, the `MAX_*`
//! constants next to the settings; the settings' `validate` methods check
//! them before anything is allocated ([`WrenError::TooLarge`] names the
//! field, its value and the cap).
//!
//! ```
//! use softskin_wren::{chamber::{Design, Materials}, shell::{simulate, ShellSettings}};
//! let sim = simulate(&Design::table1(70f64.to_radians()), &Materials::TABLE1, &ShellSettings::default())?;
//! println!("1 bar: u_z = {:.3} mm, phi_z = {:.1} deg",
//!          sim.final_u_z() * 1e3, sim.final_phi_z().to_degrees());
//! # Ok::<(), softskin_wren::WrenError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod accuracy;
pub mod calibrate;
pub mod chamber;
pub mod design;
pub mod identify;
pub mod kinematics;
pub mod measure;
pub mod shell;

pub use identify::{identifiability, jacobian, Jacobian, Scaling, ShellIdentifiability};

/// Errors of this crate: bad inputs (named by field) and failed runs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WrenError {
    /// An input is out of its domain.
    #[error("invalid {field} = {value}: {reason}")]
    Invalid {
        /// The offending field.
        field: &'static str,
        /// Its value (counts converted to f64).
        value: f64,
        /// What is required of it.
        reason: &'static str,
    },
    /// A size (a count of load steps, nodes, grid levels, samples or
    /// points) above its documented cap: the `MAX_*` constants of
    /// [`shell`], [`accuracy`], [`design`] and [`kinematics`]. The caps keep
    /// every run's memory well under 1 GiB and its time within minutes.
    #[error("{field} = {value} is above its cap of {cap}")]
    TooLarge {
        /// The offending field (or product of fields).
        field: &'static str,
        /// Its value (a count; a product saturates at `usize::MAX`).
        value: usize,
        /// The cap (the same count's unit).
        cap: usize,
    },
    /// Eq. 4 has no real solution: the rotation is past the end of the
    /// output path's branch.
    #[error("rotation {phi_z} rad is beyond the branch limit {limit} rad of eq. 4")]
    BeyondBranch {
        /// The requested rotation (rad).
        phi_z: f64,
        /// The branch's end (rad).
        limit: f64,
    },
    /// The incremental scheme produced a non-finite or unphysical state
    /// (too few load steps for the node count, or a pressure the membrane
    /// model cannot carry).
    #[error("finite-difference scheme diverged at load step {step}, node {node} ({pressure} Pa)")]
    Diverged {
        /// Load step `i` (1-based).
        step: usize,
        /// Node `j` (1-based).
        node: usize,
        /// Pressure at that step (Pa).
        pressure: f64,
    },
}
