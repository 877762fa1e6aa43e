//! The samples of a simulated robot's log: what `softskin simulate` and
//! `softskin loop` write per sample (docs/log-format.md), in one place.

use crate::error::ReplayError;
use crate::schema::*;
use crate::writer::{ChannelId, LogWriter};
use softskin_core::State;

/// The channels of the measurement topics and the truth.
pub(crate) struct SampleChannels {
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
    /// topics.
    pub fn open(w: &mut LogWriter) -> Result<Self, ReplayError> {
        Ok(SampleChannels {
            truth: w.channel(TOPIC_TRUTH, SCHEMA_TRUTH)?,
            pressures: w.channel(TOPIC_PRESSURES, SCHEMA_PRESSURES)?,
            sensors: w.channel(TOPIC_SENSORS, SCHEMA_SENSORS)?,
            markers: w.channel(TOPIC_MARKERS, SCHEMA_MARKERS)?,
        })
    }

    /// Writes `s` at log time `t` (ns).
    pub fn write(&self, w: &mut LogWriter, t: u64, s: Sample<'_>) -> Result<(), ReplayError> {
        let timestamp = Time::from_ns(t);
        w.write_json(
            self.truth,
            t,
            &TruthMsg {
                timestamp,
                state: s.state.into(),
            },
        )?;
        w.write_json(
            self.pressures,
            t,
            &PressuresMsg {
                timestamp,
                pressures: s.pressures,
            },
        )?;
        w.write_json(
            self.sensors,
            t,
            &SensorsMsg {
                timestamp,
                lengths: s.lengths,
                valid: None,
            },
        )?;
        w.write_json(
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
