//! # softskin-replay
//!
//! MCAP logs of a skin-driven segment (`docs/log-format.md`): the message
//! [`schema`]s (the `softskin.*` messages as JSON through serde with JSON
//! Schemas; Foxglove's `foxglove.PoseInFrame`, `foxglove.SceneUpdate`,
//! `foxglove.FrameTransforms` and `foxglove.Log` for what Foxglove draws, as
//! protobuf through the `foxglove` crate's types), a damage-tolerant streaming
//! [`reader`], a [`writer`] that writes to a temporary file and renames at
//! the end, [`simulate()`] (logs from the model with a known truth; a
//! chain's, [`simulate_chain`]) and
//! [`replay()`] (every sample through the estimator and the mechanics
//! prediction, into a new MCAP file), [`many`] logs at once over the cores,
//! with [`summary`]s of both, and [`read_log`]: a whole log as columns per
//! topic ([`log`]).
//!
//! SI units throughout: m, Pa, rad, 1/m; log times in ns.
//!
//! ```no_run
//! use softskin_replay::replay::{replay, ReplaySettings};
//! let s = replay(
//!     "fixtures/logs/parallel-dragonskin10-spiral.mcap".as_ref(),
//!     "out.mcap".as_ref(),
//!     &ReplaySettings::default(),
//!     &mut |_bytes| {},
//!     &mut |d| eprintln!("{d}"),
//! )?;
//! assert_eq!(s.samples.input, s.samples.output + s.samples.rejected);
//! # Ok::<(), softskin_replay::ReplayError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod chain_simulate;
pub mod closed_loop;
pub mod error;
pub mod estimator_calibration;
pub mod log;
pub mod many;
pub mod plausibility;
pub mod proto;
pub mod reader;
pub mod record_bounds;
pub mod replay;
mod sample_log;
pub mod schema;
pub mod simulate;
pub mod summary;
pub mod writer;

/// The `foxglove` crate whose types and schemas the `foxglove.*` outputs
/// use (its `Decode` reads them back).
pub use foxglove;

pub use chain_simulate::simulate_chain;
pub use closed_loop::{run_loop, LoopRun, LoopSettings, LoopSummary};
pub use error::ReplayError;
pub use log::{read_log, Log};
pub use many::{replay_many, BatchError, BatchEvent, Job, Outputs};
pub use replay::{replay, Diagnostic, DiagnosticKind, ReplaySettings};
pub use simulate::{simulate, Protocol, SimulateSettings, SimulateSummary};
pub use softskin_files::Overwrite;
pub use summary::{input_summary, InputSummary, ReplaySummary};
pub use writer::{Compression, LogWriter, WriterSettings};
