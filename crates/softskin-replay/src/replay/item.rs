//! What flows through the replay's pipeline: batches of items in output
//! order, each stage filling in or replacing what is its job.

use super::diagnostic::Diagnostic;
use crate::error::ReplayError;
use crate::reader::RawMessage;
use crate::schema::MarkersMsg;
use crate::writer::ChannelId;
use softskin_core::estimate::{Estimate, EstimatorSettings};
use softskin_core::mechanics::EquilibriumSettings;
use softskin_core::{Segment, State, MAX_PATHS};
use std::collections::BTreeMap;

/// What the stages after the input need to know of the model, sent once
/// before the first sample.
#[derive(Clone, Debug)]
pub(super) struct Setup {
    /// The segment replayed.
    pub seg: Segment,
    /// The actuated paths' names, in actuator order.
    pub actuators: Vec<String>,
    /// The estimator's settings (checked).
    pub estimator: EstimatorSettings,
    /// The prediction's equilibrium settings.
    pub mechanics: EquilibriumSettings,
}

/// One sample: a `/skin/sensors` message and what was logged with it,
/// checked by the input; then its estimate and its open-loop prediction.
#[derive(Clone, Debug)]
pub(super) struct Sample {
    /// Log time (ns).
    pub time: u64,
    /// Number of sensor lengths (the model's number of sensors).
    pub n: usize,
    /// Sensor lengths (m; 0 where not valid).
    pub lengths: [f64; MAX_PATHS],
    /// Which lengths are valid readings.
    pub valid: [bool; MAX_PATHS],
    /// Number of invalid readings.
    pub invalid: u64,
    /// The pressures held at this time (Pa), when known and plausible.
    pub pressures: Option<Vec<f64>>,
    /// Markers logged at this time, when plausible.
    pub markers: Option<MarkersMsg>,
    /// The logged truth at this time.
    pub truth: Option<State>,
    /// The estimate (set by the estimation stage; a sample it cannot
    /// estimate becomes a [`Item::Reject`]).
    pub estimate: Option<Estimate>,
    /// The open-loop prediction from the pressures (set by the prediction stage).
    pub predicted: Option<State>,
}

/// One thing for the output, in order.
#[derive(Debug)]
pub(super) enum Item {
    /// The model is known: sent before the first sample.
    Setup(Box<Setup>),
    /// A sample on its way.
    Sample(Box<Sample>),
    /// An input record copied to the output as it is.
    Copy(RawMessage),
    /// An input attachment, copied.
    Attachment {
        name: String,
        media_type: String,
        log_time: u64,
        data: Vec<u8>,
    },
    /// An input metadata record, copied.
    Metadata {
        name: String,
        entries: BTreeMap<String, String>,
    },
    /// A bad record, reported and counted.
    Diagnostic(Diagnostic),
    /// A bad sample, rejected: reported and counted as rejected.
    Reject(Diagnostic),
    /// A `/softskin/log` line at an error level (ns, text).
    Error { time: u64, message: String },
    /// Bytes of the input read so far.
    Progress(u64),
    /// An output message encoded in the batch's bytes: channel, log time
    /// (ns) and the byte range.
    Encoded {
        channel: ChannelId,
        time: u64,
        start: usize,
        end: usize,
    },
    /// The replay cannot go on (the summary is not written).
    Fatal(ReplayError),
}

/// A batch of items and the bytes of its encoded messages.
#[derive(Debug, Default)]
pub(super) struct Batch {
    /// The items, in output order.
    pub items: Vec<Item>,
    /// The encoded messages' bytes ([`Item::Encoded`] ranges).
    pub bytes: Vec<u8>,
}

impl Batch {
    /// Number of samples a batch holds at most (the pipeline's grain: large
    /// enough that a channel hand-over costs little, small enough that the
    /// stages overlap on short logs).
    pub const SAMPLES: usize = 128;
}
