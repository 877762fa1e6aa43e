//! The samples of a simulated robot's log: what `softskin simulate` and
//! `softskin loop` write per sample (docs/log-format.md), in one place.

use crate::error::ReplayError;
use crate::proto::InputMessage;
use crate::schema::*;
use crate::writer::{ChannelId, LogWriter};
use softskin_core::State;

/// The channels of the measurement topics and the truth.
pub(crate) struct SampleChannels {
    encoding: InputEncoding,
    truth: ChannelId,
    pressures: ChannelId,
    sensors: ChannelId,
    markers: ChannelId,
}

/// One sample: the true state, the pressures (Pa), the sensor lengths (m;
/// `None`: no reading) and the tracked markers (m, frame 0; `None`: not
/// seen) with their positions in the top-cap plane (m).
pub(crate) struct Sample<'a> {
    pub state: State,
    pub pressures: Vec<f64>,
    pub lengths: Vec<Option<f64>>,
    pub reference: &'a [[f64; 2]],
    pub positions: Vec<Option<[f64; 3]>>,
}

impl SampleChannels {
    /// Opens the channels of `/truth/state` and the three measurement
    /// topics, in `encoding`.
    pub fn open(w: &mut LogWriter, encoding: InputEncoding) -> Result<Self, ReplayError> {
        let mut open = |topic: &str, json: &str| match encoding {
            InputEncoding::Json => w.channel(topic, json),
            InputEncoding::Protobuf => {
                w.proto_channel(topic, crate::proto::input_schema(topic).unwrap_or(json))
            }
        };
        Ok(SampleChannels {
            encoding,
            truth: open(TOPIC_TRUTH, SCHEMA_TRUTH)?,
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
        self.put(
            w,
            self.truth,
            t,
            &TruthMsg {
                timestamp,
                state: s.state.into(),
            },
        )?;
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
