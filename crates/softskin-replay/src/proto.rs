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

use crate::schema::{EstimateMsg, PredictionMsg, SolverMsg, StateMsg, Time};
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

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

/// One field of the descriptor: name, number, type, repeated, message type.
type Field = (&'static str, i32, Type, bool, &'static str);

/// The fields of each message, in the order of the prost types above (a
/// test holds the two to each other by decoding with the descriptor).
const MESSAGES: [(&str, &[Field]); 4] = [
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
/// outputs: the schema data of both channels.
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
}
