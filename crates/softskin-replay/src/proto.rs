//! The replay's own outputs as protobuf: `softskin.Estimate` on
//! `/softskin/state` and `softskin.Prediction` on `/softskin/predicted`
//! (MCAP message encoding `protobuf`, schema encoding `protobuf`: a
//! `FileDescriptorSet` of `softskin/replay.proto` and the
//! `google/protobuf/timestamp.proto` it imports, as Foxglove's own schemas
//! are written). The messages are prost types; the descriptor is built from
//! the same field table ([`descriptor_set`]), and a test decodes the
//! messages with the descriptor alone (Python's `mcap-protobuf-support`).
//!
//! Units as in the JSON forms ([`crate::schema::EstimateMsg`]): m, 1/m,
//! rad, Pa; NaN where the JSON has `null` (an unbounded variance, a missing
//! residual, no markers at that time).
//!
//! The JSON forms stay readable ([`crate::read_log`] reads both).
//!
//! The inputs have a protobuf form too, in the same file descriptor
//! (`softskin.SensorLengths`, `softskin.Pressures`, `softskin.Markers`,
//! `softskin.TruthState`, and a chain's `softskin.TruthStates`): `softskin simulate --encoding protobuf` writes
//! it, and replay, `read_log` and `info` read either form channel by
//! channel ([`decode_input`]). Where the JSON form has `null` (no reading,
//! a marker not seen) the protobuf has NaN; the markers' coordinates are
//! flattened (`x, y` per reference, `x, y, z` per position).

use crate::schema::{
    EstimateMsg, MarkersMsg, PredictionMsg, PressuresMsg, SensorsMsg, SolverMsg, StateMsg, Time,
    TruthMsg, TruthStatesMsg,
};
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};
use serde::de::DeserializeOwned;

/// MCAP message and schema encoding of the protobuf outputs.
pub const PROTOBUF: &str = "protobuf";

/// `google.protobuf.Timestamp` (s and ns since the epoch; here log time).
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Timestamp {
    /// Whole seconds.
    #[prost(int64, tag = "1")]
    pub seconds: i64,
    /// Nanoseconds, in [0, 1e9).
    #[prost(int32, tag = "2")]
    pub nanos: i32,
}

/// `softskin.State`: `q = (kx, ky, lambda, alpha_max)` (1/m, 1/m, -, rad).
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct StateProto {
    /// 1/m
    #[prost(double, tag = "1")]
    pub kx: f64,
    /// 1/m
    #[prost(double, tag = "2")]
    pub ky: f64,
    /// -
    #[prost(double, tag = "3")]
    pub lambda: f64,
    /// rad
    #[prost(double, tag = "4")]
    pub alpha_max: f64,
}

/// `softskin.Solver`: the estimator's solver account.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Solver {
    /// How the solve ended (the core's status, e.g. `StepTolerance`).
    #[prost(string, tag = "1")]
    pub status: String,
    /// Converged.
    #[prost(bool, tag = "2")]
    pub converged: bool,
    /// Steps computed.
    #[prost(uint32, tag = "3")]
    pub iterations: u32,
    /// Residual evaluations.
    #[prost(uint32, tag = "4")]
    pub evaluations: u32,
    /// Robust cost at the estimate (units of the sensor variance).
    #[prost(double, tag = "5")]
    pub final_cost: f64,
}

/// `softskin.Estimate`: one estimate (the fields of [`EstimateMsg`]).
#[derive(Clone, PartialEq, prost::Message)]
pub struct EstimateProto {
    /// The sample's log time.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The estimated state.
    #[prost(message, optional, tag = "2")]
    pub state: Option<StateProto>,
    /// Standard deviations of the state components (state units); NaN: unbounded.
    #[prost(double, repeated, tag = "3")]
    pub std: Vec<f64>,
    /// Posterior covariance, row-major 4x4 (state units squared); NaN: unbounded.
    #[prost(double, repeated, tag = "4")]
    pub covariance: Vec<f64>,
    /// Rank of the sensors' information about the state.
    #[prost(uint32, tag = "5")]
    pub data_rank: u32,
    /// Per sensor: robust weight (1 inlier, 0 missing).
    #[prost(double, repeated, tag = "6")]
    pub weights: Vec<f64>,
    /// Per sensor: flagged as unresponsive or faulty.
    #[prost(bool, repeated, tag = "7")]
    pub flagged: Vec<bool>,
    /// Per sensor: measured minus modelled length (m); NaN: missing.
    #[prost(double, repeated, tag = "8")]
    pub residuals: Vec<f64>,
    /// Per sensor: modelled length at the estimate (m).
    #[prost(double, repeated, tag = "9")]
    pub modelled_lengths: Vec<f64>,
    /// The solver's account.
    #[prost(message, optional, tag = "10")]
    pub solver: Option<Solver>,
    /// Mean distance (m) of the model's markers from the tracked ones; NaN:
    /// no markers at this time.
    #[prost(double, tag = "11")]
    pub marker_error: f64,
    /// The probability (in [0, 1]) that the model is exact, from the
    /// estimator's test (`softskin_core::estimate::Estimate::
    /// exact_model_probability`); 0 where the test is off or the tick is
    /// not tested. Outputs written before it read 0 (protobuf's default).
    #[prost(double, tag = "12")]
    pub exact_model_probability: f64,
}

/// `softskin.Prediction`: the mechanics equilibrium under the logged pressures.
#[derive(Clone, PartialEq, prost::Message)]
pub struct PredictionProto {
    /// The sample's log time.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The equilibrium state.
    #[prost(message, optional, tag = "2")]
    pub state: Option<StateProto>,
    /// The pressures it was solved for (Pa).
    #[prost(double, repeated, tag = "3")]
    pub pressures: Vec<f64>,
    /// Mean marker distance (m), as in [`EstimateProto::marker_error`]; NaN: none.
    #[prost(double, tag = "4")]
    pub marker_error: f64,
}

/// `softskin.SensorLengths` (input `/skin/sensors`): one sample of the
/// sensor lengths (m), sensors in path order; NaN: no reading.
#[derive(Clone, PartialEq, prost::Message)]
pub struct SensorLengthsProto {
    /// The sample's log time.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// m; NaN: no reading.
    #[prost(double, repeated, tag = "2")]
    pub lengths: Vec<f64>,
    /// Validity per sensor; empty: every length that is not NaN is valid.
    #[prost(bool, repeated, tag = "3")]
    pub valid: Vec<bool>,
}

/// `softskin.Pressures` (input `/skin/pressures`): gauge pressures (Pa),
/// actuators in path order.
#[derive(Clone, PartialEq, prost::Message)]
pub struct PressuresProto {
    /// The time the pressures were measured or commanded.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Pa
    #[prost(double, repeated, tag = "2")]
    pub pressures: Vec<f64>,
}

/// `softskin.Markers` (input `/mocap/markers`): tracked points on the top
/// plane of the top cap.
#[derive(Clone, PartialEq, prost::Message)]
pub struct MarkersProto {
    /// The capture's log time.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Frame of `positions`; must be `softskin/mount` (frame 0).
    #[prost(string, tag = "2")]
    pub frame_id: String,
    /// Each marker's place `x, y` (m) on the top cap's plane, flattened.
    #[prost(double, repeated, tag = "3")]
    pub reference: Vec<f64>,
    /// Each marker's tracked position `x, y, z` (m, frame 0), flattened;
    /// NaN: not seen.
    #[prost(double, repeated, tag = "4")]
    pub positions: Vec<f64>,
}

/// `softskin.TruthState` (input `/truth/state`, simulated logs): the state
/// the log was made from.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct TruthStateProto {
    /// The sample's log time.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The true state.
    #[prost(message, optional, tag = "2")]
    pub state: Option<StateProto>,
}

/// `softskin.TruthStates` (input `/truth/states`, simulated logs of a
/// chain): every segment's true state, base first.
#[derive(Clone, PartialEq, prost::Message)]
pub struct TruthStatesProto {
    /// The sample's log time.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The segments' true states, the base segment first.
    #[prost(message, repeated, tag = "2")]
    pub states: Vec<StateProto>,
}

/// One field of the descriptor: name, number, type, repeated, message type.
type Field = (&'static str, i32, Type, bool, &'static str);

/// The fields of each message, in the order of the prost types above (a
/// test holds the two to each other by decoding with the descriptor).
const MESSAGES: [(&str, &[Field]); 9] = [
    (
        "State",
        &[
            ("kx", 1, Type::Double, false, ""),
            ("ky", 2, Type::Double, false, ""),
            ("lambda", 3, Type::Double, false, ""),
            ("alpha_max", 4, Type::Double, false, ""),
        ],
    ),
    (
        "Solver",
        &[
            ("status", 1, Type::String, false, ""),
            ("converged", 2, Type::Bool, false, ""),
            ("iterations", 3, Type::Uint32, false, ""),
            ("evaluations", 4, Type::Uint32, false, ""),
            ("final_cost", 5, Type::Double, false, ""),
        ],
    ),
    (
        "Estimate",
        &[
            (
                "timestamp",
                1,
                Type::Message,
                false,
                ".google.protobuf.Timestamp",
            ),
            ("state", 2, Type::Message, false, ".softskin.State"),
            ("std", 3, Type::Double, true, ""),
            ("covariance", 4, Type::Double, true, ""),
            ("data_rank", 5, Type::Uint32, false, ""),
            ("weights", 6, Type::Double, true, ""),
            ("flagged", 7, Type::Bool, true, ""),
            ("residuals", 8, Type::Double, true, ""),
            ("modelled_lengths", 9, Type::Double, true, ""),
            ("solver", 10, Type::Message, false, ".softskin.Solver"),
            ("marker_error", 11, Type::Double, false, ""),
            ("exact_model_probability", 12, Type::Double, false, ""),
        ],
    ),
    (
        "Prediction",
        &[
            (
                "timestamp",
                1,
                Type::Message,
                false,
                ".google.protobuf.Timestamp",
            ),
            ("state", 2, Type::Message, false, ".softskin.State"),
            ("pressures", 3, Type::Double, true, ""),
            ("marker_error", 4, Type::Double, false, ""),
        ],
    ),
    (
        "SensorLengths",
        &[
            (
                "timestamp",
                1,
                Type::Message,
                false,
                ".google.protobuf.Timestamp",
            ),
            ("lengths", 2, Type::Double, true, ""),
            ("valid", 3, Type::Bool, true, ""),
        ],
    ),
    (
        "Pressures",
        &[
            (
                "timestamp",
                1,
                Type::Message,
                false,
                ".google.protobuf.Timestamp",
            ),
            ("pressures", 2, Type::Double, true, ""),
        ],
    ),
    (
        "Markers",
        &[
            (
                "timestamp",
                1,
                Type::Message,
                false,
                ".google.protobuf.Timestamp",
            ),
            ("frame_id", 2, Type::String, false, ""),
            ("reference", 3, Type::Double, true, ""),
            ("positions", 4, Type::Double, true, ""),
        ],
    ),
    (
        "TruthState",
        &[
            (
                "timestamp",
                1,
                Type::Message,
                false,
                ".google.protobuf.Timestamp",
            ),
            ("state", 2, Type::Message, false, ".softskin.State"),
        ],
    ),
    (
        "TruthStates",
        &[
            (
                "timestamp",
                1,
                Type::Message,
                false,
                ".google.protobuf.Timestamp",
            ),
            ("states", 2, Type::Message, true, ".softskin.State"),
        ],
    ),
];

const TIMESTAMP_PROTO: &str = "google/protobuf/timestamp.proto";

fn field((name, number, ty, repeated, type_name): Field) -> FieldDescriptorProto {
    FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(if repeated {
            Label::Repeated
        } else {
            Label::Optional
        } as i32),
        r#type: Some(ty as i32),
        type_name: (!type_name.is_empty()).then(|| type_name.into()),
        json_name: None,
        ..Default::default()
    }
}

/// `google/protobuf/timestamp.proto`, as the `foxglove` crate's schemas
/// carry it.
fn timestamp_file() -> FileDescriptorProto {
    use prost::Message;
    let from_foxglove = <foxglove::messages::PoseInFrame as foxglove::Encode>::get_schema()
        .and_then(|s| FileDescriptorSet::decode(&*s.data).ok())
        .and_then(|set| {
            set.file
                .into_iter()
                .find(|f| f.name.as_deref() == Some(TIMESTAMP_PROTO))
        });
    from_foxglove.unwrap_or_else(|| FileDescriptorProto {
        name: Some(TIMESTAMP_PROTO.into()),
        package: Some("google.protobuf".into()),
        message_type: vec![DescriptorProto {
            name: Some("Timestamp".into()),
            field: vec![
                field(("seconds", 1, Type::Int64, false, "")),
                field(("nanos", 2, Type::Int32, false, "")),
            ],
            ..Default::default()
        }],
        syntax: Some("proto3".into()),
        ..Default::default()
    })
}

/// The `FileDescriptorSet` (serialised) of the `softskin.*` protobuf
/// messages: the schema data of every such channel (outputs and inputs).
pub fn descriptor_set() -> Vec<u8> {
    use prost::Message;
    let replay = FileDescriptorProto {
        name: Some("softskin/replay.proto".into()),
        package: Some("softskin".into()),
        dependency: vec![TIMESTAMP_PROTO.into()],
        message_type: MESSAGES
            .iter()
            .map(|(name, fields)| DescriptorProto {
                name: Some((*name).into()),
                field: fields.iter().copied().map(field).collect(),
                ..Default::default()
            })
            .collect(),
        syntax: Some("proto3".into()),
        ..Default::default()
    };
    FileDescriptorSet {
        file: vec![timestamp_file(), replay],
    }
    .encode_to_vec()
}

impl From<Time> for Timestamp {
    fn from(t: Time) -> Self {
        Self {
            seconds: i64::from(t.sec),
            nanos: t.nsec as i32,
        }
    }
}

impl From<softskin_core::State> for StateProto {
    fn from(q: softskin_core::State) -> Self {
        Self {
            kx: q.kx,
            ky: q.ky,
            lambda: q.lambda,
            alpha_max: q.alpha_max,
        }
    }
}

fn state_msg(q: Option<StateProto>) -> StateMsg {
    let q = q.unwrap_or(StateProto {
        kx: f64::NAN,
        ky: f64::NAN,
        lambda: f64::NAN,
        alpha_max: f64::NAN,
    });
    StateMsg {
        kx: q.kx,
        ky: q.ky,
        lambda: q.lambda,
        alpha_max: q.alpha_max,
    }
}

fn time(t: Option<Timestamp>) -> Time {
    let t = t.unwrap_or_default();
    Time {
        sec: u32::try_from(t.seconds).unwrap_or(0),
        nsec: u32::try_from(t.nanos).unwrap_or(0),
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The JSON form's fields from the protobuf's (NaN -> `None`), for readers
/// of both.
impl From<EstimateProto> for EstimateMsg {
    fn from(e: EstimateProto) -> Self {
        let mut std = [None; 4];
        for (s, v) in std.iter_mut().zip(e.std.iter()) {
            *s = finite(*v);
        }
        let solver = e.solver.unwrap_or_default();
        Self {
            timestamp: time(e.timestamp),
            state: state_msg(e.state),
            std,
            covariance: e.covariance.into_iter().map(finite).collect(),
            data_rank: e.data_rank as usize,
            weights: e.weights,
            flagged: e.flagged,
            residuals: e.residuals.into_iter().map(finite).collect(),
            modelled_lengths: e.modelled_lengths,
            solver: SolverMsg {
                status: solver.status,
                converged: solver.converged,
                iterations: solver.iterations,
                evaluations: solver.evaluations,
                final_cost: solver.final_cost,
            },
            marker_error: finite(e.marker_error),
            exact_model_probability: e.exact_model_probability,
        }
    }
}

impl From<PredictionProto> for PredictionMsg {
    fn from(p: PredictionProto) -> Self {
        Self {
            timestamp: time(p.timestamp),
            state: state_msg(p.state),
            pressures: p.pressures,
            marker_error: finite(p.marker_error),
        }
    }
}

/// An `/softskin/state` message of either encoding (`protobuf`, or the
/// `json` of outputs written before session 9) as its JSON form.
pub fn decode_estimate(message_encoding: &str, data: &[u8]) -> Result<EstimateMsg, String> {
    use prost::Message;
    if message_encoding == PROTOBUF {
        EstimateProto::decode(data)
            .map(EstimateMsg::from)
            .map_err(|e| format!("bad message: {e}"))
    } else {
        serde_json::from_slice(data).map_err(|e| format!("bad message: {e}"))
    }
}

/// An `/softskin/predicted` message of either encoding, as [`decode_estimate`].
pub fn decode_prediction(message_encoding: &str, data: &[u8]) -> Result<PredictionMsg, String> {
    use prost::Message;
    if message_encoding == PROTOBUF {
        PredictionProto::decode(data)
            .map(PredictionMsg::from)
            .map_err(|e| format!("bad message: {e}"))
    } else {
        serde_json::from_slice(data).map_err(|e| format!("bad message: {e}"))
    }
}

/// The protobuf schema of `/truth/state` (its JSON schema is
/// `softskin.State`, the name the protobuf descriptor gives the bare state).
pub const SCHEMA_TRUTH_PROTO: &str = "softskin.TruthState";

/// The protobuf schema name an input topic's channel must have (`None`:
/// not an input topic).
pub fn input_schema(topic: &str) -> Option<&'static str> {
    use crate::schema::*;
    match topic {
        TOPIC_SENSORS => Some(SCHEMA_SENSORS),
        TOPIC_PRESSURES => Some(SCHEMA_PRESSURES),
        TOPIC_MARKERS => Some(SCHEMA_MARKERS),
        TOPIC_TRUTH => Some(SCHEMA_TRUTH_PROTO),
        TOPIC_TRUTH_STATES => Some(SCHEMA_TRUTH_STATES),
        _ => None,
    }
}

/// Whether an input channel's encodings and schema name are one of the two
/// forms: `json` with a `jsonschema` of the JSON name, or `protobuf` with
/// this file's descriptor naming the protobuf message.
pub fn is_input_channel(topic: &str, message_encoding: &str, schema: Option<(&str, &str)>) -> bool {
    use crate::schema::{expected_input_schema, MESSAGE_ENCODING, SCHEMA_ENCODING};
    let Some((name, encoding)) = schema else {
        return false;
    };
    if message_encoding == PROTOBUF {
        encoding == PROTOBUF && input_schema(topic) == Some(name)
    } else {
        message_encoding == MESSAGE_ENCODING
            && encoding == SCHEMA_ENCODING
            && expected_input_schema(topic) == Some(name)
    }
}

/// The protobuf form of an input message, and back ([`decode_input`]).
pub trait InputMessage: DeserializeOwned + Sized {
    /// The protobuf type.
    type Proto: prost::Message + Default;
    /// To the protobuf form.
    fn to_proto(&self) -> Self::Proto;
    /// From the protobuf form; `Err` names what does not fit the JSON form
    /// (a flattened coordinate list of the wrong length).
    fn from_proto(p: Self::Proto) -> Result<Self, String>;
}

/// Why an input message did not decode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Undecodable {
    /// JSON with NaN or Infinity in it (JSON has no such numbers; Python's
    /// `json` writes them).
    NonFinite,
    /// Not a message of the schema: the decoder's words.
    Bad(String),
}

impl core::fmt::Display for Undecodable {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFinite => f.write_str("non-finite number (NaN or Infinity) in the message"),
            Self::Bad(why) => write!(f, "bad message: {why}"),
        }
    }
}

/// An input message of either encoding (`json` or `protobuf`, the
/// channel's message encoding) as its JSON form.
pub fn decode_input<T: InputMessage>(
    message_encoding: &str,
    data: &[u8],
) -> Result<T, Undecodable> {
    use prost::Message;
    if message_encoding == PROTOBUF {
        let p = T::Proto::decode(data).map_err(|e| Undecodable::Bad(e.to_string()))?;
        T::from_proto(p).map_err(Undecodable::Bad)
    } else {
        serde_json::from_slice(data).map_err(|e| {
            let text = String::from_utf8_lossy(data);
            if text.contains("NaN") || text.contains("Infinity") {
                Undecodable::NonFinite
            } else {
                Undecodable::Bad(e.to_string())
            }
        })
    }
}

/// NaN for `None`.
fn or_nan(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

/// `None` for NaN (a coordinate or length that is not there).
fn not_nan(x: f64) -> Option<f64> {
    (!x.is_nan()).then_some(x)
}

impl InputMessage for SensorsMsg {
    type Proto = SensorLengthsProto;
    fn to_proto(&self) -> SensorLengthsProto {
        SensorLengthsProto {
            timestamp: Some(self.timestamp.into()),
            lengths: self.lengths.iter().copied().map(or_nan).collect(),
            valid: self.valid.clone().unwrap_or_default(),
        }
    }
    fn from_proto(p: SensorLengthsProto) -> Result<Self, String> {
        Ok(Self {
            timestamp: time(p.timestamp),
            lengths: p.lengths.into_iter().map(not_nan).collect(),
            valid: (!p.valid.is_empty()).then_some(p.valid),
        })
    }
}

impl InputMessage for PressuresMsg {
    type Proto = PressuresProto;
    fn to_proto(&self) -> PressuresProto {
        PressuresProto {
            timestamp: Some(self.timestamp.into()),
            pressures: self.pressures.clone(),
        }
    }
    fn from_proto(p: PressuresProto) -> Result<Self, String> {
        Ok(Self {
            timestamp: time(p.timestamp),
            pressures: p.pressures,
        })
    }
}

impl InputMessage for MarkersMsg {
    type Proto = MarkersProto;
    fn to_proto(&self) -> MarkersProto {
        MarkersProto {
            timestamp: Some(self.timestamp.into()),
            frame_id: self.frame_id.clone(),
            reference: self.reference.iter().flatten().copied().collect(),
            positions: self
                .positions
                .iter()
                .flat_map(|p| p.unwrap_or([f64::NAN; 3]))
                .collect(),
        }
    }
    fn from_proto(p: MarkersProto) -> Result<Self, String> {
        if !p.reference.len().is_multiple_of(2) || !p.positions.len().is_multiple_of(3) {
            return Err(format!(
                "{} reference coordinates (x, y pairs) and {} position coordinates (x, y, z triples)",
                p.reference.len(),
                p.positions.len()
            ));
        }
        Ok(Self {
            timestamp: time(p.timestamp),
            frame_id: p.frame_id,
            reference: p.reference.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            positions: p
                .positions
                .chunks_exact(3)
                .map(|c| {
                    let xyz = [c[0], c[1], c[2]];
                    (!xyz.iter().all(|x| x.is_nan())).then_some(xyz)
                })
                .collect(),
        })
    }
}

impl InputMessage for TruthMsg {
    type Proto = TruthStateProto;
    fn to_proto(&self) -> TruthStateProto {
        TruthStateProto {
            timestamp: Some(self.timestamp.into()),
            state: Some(StateProto {
                kx: self.state.kx,
                ky: self.state.ky,
                lambda: self.state.lambda,
                alpha_max: self.state.alpha_max,
            }),
        }
    }
    fn from_proto(p: TruthStateProto) -> Result<Self, String> {
        Ok(Self {
            timestamp: time(p.timestamp),
            state: state_msg(p.state),
        })
    }
}

impl InputMessage for TruthStatesMsg {
    type Proto = TruthStatesProto;
    fn to_proto(&self) -> TruthStatesProto {
        TruthStatesProto {
            timestamp: Some(self.timestamp.into()),
            states: self
                .states
                .iter()
                .map(|q| StateProto {
                    kx: q.kx,
                    ky: q.ky,
                    lambda: q.lambda,
                    alpha_max: q.alpha_max,
                })
                .collect(),
        }
    }
    fn from_proto(p: TruthStatesProto) -> Result<Self, String> {
        Ok(Self {
            timestamp: time(p.timestamp),
            states: p.states.into_iter().map(|q| state_msg(Some(q))).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prost::Message;

    #[test]
    fn the_descriptor_names_every_field_of_the_types() {
        let set = FileDescriptorSet::decode(&*descriptor_set()).unwrap();
        assert_eq!(set.file.len(), 2);
        assert_eq!(set.file[0].name.as_deref(), Some(TIMESTAMP_PROTO));
        let replay = &set.file[1];
        let estimate = replay
            .message_type
            .iter()
            .find(|m| m.name.as_deref() == Some("Estimate"))
            .unwrap();
        assert_eq!(estimate.field.len(), 12);
        // a message with every field set round-trips through prost
        let e = EstimateProto {
            timestamp: Some(Timestamp {
                seconds: 3,
                nanos: 5,
            }),
            state: Some(StateProto {
                kx: 1.0,
                ky: -2.0,
                lambda: 0.97,
                alpha_max: 0.1,
            }),
            std: vec![0.1, f64::NAN, 0.2, 0.3],
            covariance: vec![1.0; 16],
            data_rank: 3,
            weights: vec![1.0, 0.5],
            flagged: vec![false, true],
            residuals: vec![1e-4, f64::NAN],
            modelled_lengths: vec![0.1, 0.2],
            solver: Some(Solver {
                status: "StepTolerance".into(),
                converged: true,
                iterations: 3,
                evaluations: 4,
                final_cost: 0.5,
            }),
            marker_error: f64::NAN,
            exact_model_probability: 0.25,
        };
        let bytes = e.encode_to_vec();
        let back = EstimateProto::decode(&*bytes).unwrap();
        let (a, b) = (EstimateMsg::from(e), EstimateMsg::from(back));
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        assert_eq!(a.std, [Some(0.1), None, Some(0.2), Some(0.3)]);
        assert_eq!(a.residuals, vec![Some(1e-4), None]);
        assert_eq!(a.marker_error, None);
        assert_eq!(a.exact_model_probability, 0.25);
        // a message written before field 12 existed (these bytes without
        // it: prost writes the fields in number order, 12 last, as the key
        // 12 << 3 | 1 (64-bit) and 8 bytes) reads it as 0
        let n = bytes.len();
        assert_eq!(bytes[n - 9], 12 << 3 | 1);
        let older = EstimateProto::decode(&bytes[..n - 9]).unwrap();
        assert_eq!(EstimateMsg::from(older).exact_model_probability, 0.0);
    }

    #[test]
    fn the_inputs_round_trip_through_their_protobuf_form() {
        let t = Time { sec: 2, nsec: 7 };
        let sensors = SensorsMsg {
            timestamp: t,
            lengths: vec![Some(0.09), None, Some(0.1)],
            valid: Some(vec![true, false, true]),
        };
        let markers = MarkersMsg {
            timestamp: t,
            frame_id: "softskin/mount".into(),
            reference: vec![[0.01, 0.0], [0.0, 0.01]],
            positions: vec![Some([0.01, 0.0, 0.1]), None],
        };
        let truth = TruthMsg {
            timestamp: t,
            state: StateMsg {
                kx: 1.0,
                ky: -2.0,
                lambda: 0.95,
                alpha_max: 0.1,
            },
        };
        let pressures = PressuresMsg {
            timestamp: t,
            pressures: vec![1e3, 0.0],
        };
        fn twice<T: InputMessage + std::fmt::Debug>(m: &T) -> String {
            let bytes = m.to_proto().encode_to_vec();
            format!("{:?}", decode_input::<T>(PROTOBUF, &bytes).unwrap())
        }
        assert_eq!(twice(&sensors), format!("{sensors:?}"));
        assert_eq!(twice(&markers), format!("{markers:?}"));
        assert_eq!(twice(&truth), format!("{truth:?}"));
        assert_eq!(twice(&pressures), format!("{pressures:?}"));
        let chain_truth = TruthStatesMsg {
            timestamp: t,
            states: vec![
                truth.state,
                StateMsg {
                    kx: 3.5,
                    ..truth.state
                },
            ],
        };
        assert_eq!(twice(&chain_truth), format!("{chain_truth:?}"));
        // no validity flags stays no flags
        let plain = SensorsMsg {
            valid: None,
            ..sensors
        };
        assert_eq!(twice(&plain), format!("{plain:?}"));
        // JSON: NaN is named; other damage is the decoder's
        assert_eq!(
            decode_input::<PressuresMsg>(
                "json",
                br#"{"timestamp":{"sec":0,"nsec":0},"pressures":[NaN]}"#
            ),
            Err(Undecodable::NonFinite)
        );
        assert!(matches!(
            decode_input::<PressuresMsg>(PROTOBUF, &[0xff; 3]),
            Err(Undecodable::Bad(_))
        ));
    }
}
