//! The samples of a simulated robot's log: what `softskin simulate` and
//! `softskin loop` write per sample (docs/log-format.md), in one place; a
//! chain's log (several segments) writes its truth on `/truth/states`,
//! a segment's on `/truth/state`.

use crate::error::ReplayError;
use crate::proto::InputMessage;
use crate::schema::*;
use crate::writer::{ChannelId, LogWriter};
use softskin_core::State;

/// The channels of the measurement topics and the truth.
pub(crate) struct SampleChannels {
    encoding: InputEncoding,
    truth: ChannelId,
    /// The truth is a chain's (`/truth/states`).
    chain: bool,
    pressures: ChannelId,
    sensors: ChannelId,
    markers: ChannelId,
}

/// One sample: the true state (per segment, base first), the pressures
/// (Pa), the sensor lengths (m; `None`: no reading) and the tracked markers
/// (m, frame 0; `None`: not seen) with their positions in the top-cap plane
/// (m). A chain's pressures and lengths are its segments', concatenated
/// base first.
pub(crate) struct Sample<'a> {
    pub states: &'a [State],
    pub pressures: Vec<f64>,
    pub lengths: Vec<Option<f64>>,
    pub reference: &'a [[f64; 2]],
    pub positions: Vec<Option<[f64; 3]>>,
}

impl SampleChannels {
    /// Opens the channels of the truth (`/truth/state`, or a chain's
    /// `/truth/states`) and the three measurement topics, in `encoding`.
    pub fn open(
        w: &mut LogWriter,
        encoding: InputEncoding,
        chain: bool,
    ) -> Result<Self, ReplayError> {
        let mut open = |topic: &str, json: &str| match encoding {
            InputEncoding::Json => w.channel(topic, json),
            InputEncoding::Protobuf => {
                w.proto_channel(topic, crate::proto::input_schema(topic).unwrap_or(json))
            }
        };
        let truth = if chain {
            open(TOPIC_TRUTH_STATES, SCHEMA_TRUTH_STATES)?
        } else {
            open(TOPIC_TRUTH, SCHEMA_TRUTH)?
        };
        Ok(SampleChannels {
            encoding,
            truth,
            chain,
            pressures: open(TOPIC_PRESSURES, SCHEMA_PRESSURES)?,
            sensors: open(TOPIC_SENSORS, SCHEMA_SENSORS)?,
            markers: open(TOPIC_MARKERS, SCHEMA_MARKERS)?,
        })
    }

    /// Writes one message in the channels' encoding.
    fn put<T: InputMessage + serde::Serialize>(
        &self,
        w: &mut LogWriter,
        ch: ChannelId,
        t: u64,
        msg: &T,
    ) -> Result<(), ReplayError> {
        match self.encoding {
            InputEncoding::Json => w.write_json(ch, t, msg),
            InputEncoding::Protobuf => w.write_proto(ch, t, &msg.to_proto()),
        }
    }

    /// Writes `s` at log time `t` (ns).
    pub fn write(&self, w: &mut LogWriter, t: u64, s: Sample<'_>) -> Result<(), ReplayError> {
        let timestamp = Time::from_ns(t);
        match (self.chain, s.states) {
            (false, [state]) => self.put(
                w,
                self.truth,
                t,
                &TruthMsg {
                    timestamp,
                    state: (*state).into(),
                },
            )?,
            (true, states) => self.put(
                w,
                self.truth,
                t,
                &TruthStatesMsg {
                    timestamp,
                    states: states.iter().map(|q| (*q).into()).collect(),
                },
            )?,
            (false, states) => {
                return Err(ReplayError::Setup(format!(
                    "a segment's log with {} true states",
                    states.len()
                )))
            }
        }
        self.put(
            w,
            self.pressures,
            t,
            &PressuresMsg {
                timestamp,
                pressures: s.pressures,
            },
        )?;
        self.put(
            w,
            self.sensors,
            t,
            &SensorsMsg {
                timestamp,
                lengths: s.lengths,
                valid: None,
            },
        )?;
        self.put(
            w,
            self.markers,
            t,
            &MarkersMsg {
                timestamp,
                frame_id: FRAME_MOUNT.into(),
                reference: s.reference.to_vec(),
                positions: s.positions,
            },
        )
    }
}
