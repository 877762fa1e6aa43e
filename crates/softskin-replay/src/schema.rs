//! The log format: topics, schema names, the `softskin.*` JSON messages
//! and their JSON Schemas, and the `foxglove.*` outputs (`docs/log-format.md`).
//!
//! The `softskin.*` inputs (sensors, pressures, markers, truth) are JSON
//! (MCAP message encoding `json`) through serde with a JSON Schema (schema
//! encoding `jsonschema`, [`json_schema`]; a test holds each to its type's
//! serde output). Replay's own outputs, `softskin.Estimate` and
//! `softskin.Prediction`, are protobuf ([`crate::proto`]); [`EstimateMsg`]
//! and [`PredictionMsg`] are their JSON forms, as outputs before session 9
//! wrote them and [`crate::read_log`] still reads them. The `foxglove.*` outputs (`foxglove.PoseInFrame`,
//! `foxglove.SceneUpdate`, `foxglove.FrameTransforms`, `foxglove.Log`) are
//! the `foxglove` crate's protobuf types ([`fox`]), written with the
//! crate's schemas (`protobuf`, a `FileDescriptorSet`). Lengths and positions are in m, pressures
//! in Pa (gauge), angles in rad, curvatures in 1/m, times in ns (MCAP log
//! time) or `{sec, nsec}` (the `timestamp` fields, Foxglove's `time`).
//! Positions are in frame 0 (`softskin/mount`: the bottom face of the lower
//! end cap, spec section 1) unless a message says otherwise.

use serde::{Deserialize, Serialize};

/// MCAP message encoding of the `softskin.*` channels (the `foxglove.*` ones
/// are `protobuf`, the `foxglove` crate's).
pub const MESSAGE_ENCODING: &str = "json";
/// MCAP schema encoding of the `softskin.*` schemas.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// How a log's input messages (the four input topics) are encoded, as
/// `softskin simulate` writes them; replay and [`crate::read_log`] read
/// either, channel by channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InputEncoding {
    /// JSON through serde, with JSON Schemas (the default: what a user's
    /// own logger most easily writes, and reads back as text).
    #[default]
    Json,
    /// Protobuf, the messages of [`crate::proto`] (`softskin.SensorLengths`,
    /// ...): smaller and faster to decode and copy.
    Protobuf,
}

impl std::str::FromStr for InputEncoding {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "json" => Ok(Self::Json),
            "protobuf" => Ok(Self::Protobuf),
            _ => Err(format!("unknown input encoding {s:?} (json, protobuf)")),
        }
    }
}

/// Input: measured sensor lengths.
pub const TOPIC_SENSORS: &str = "/skin/sensors";
/// Input: actuator pressures.
pub const TOPIC_PRESSURES: &str = "/skin/pressures";
/// Input (optional): tracked points on the top cap.
pub const TOPIC_MARKERS: &str = "/mocap/markers";
/// Input (optional, simulated logs): the true state.
pub const TOPIC_TRUTH: &str = "/truth/state";
/// Input (optional, simulated logs of a chain): every segment's true
/// state.
pub const TOPIC_TRUTH_STATES: &str = "/truth/states";
/// Output of a chain's replay: segment `i`'s topic `what` (`state`,
/// `predicted`), `/softskin/segments/i/what`.
pub fn segment_topic(i: usize, what: &str) -> String {
    format!("/softskin/segments/{i}/{what}")
}

/// The segment and the topic's last part of a [`segment_topic`]
/// (`(1, "state")` for `/softskin/segments/1/state`), for a segment of a
/// chain (`i < softskin_core::chain::MAX_SEGMENTS`); `None` otherwise.
pub fn parse_segment_topic(topic: &str) -> Option<(usize, &str)> {
    let rest = topic.strip_prefix("/softskin/segments/")?;
    let (i, what) = rest.split_once('/')?;
    let i: usize = i.parse().ok()?;
    (i < softskin_core::chain::MAX_SEGMENTS && i.to_string().len() == rest.len() - what.len() - 1)
        .then_some((i, what))
}

/// Output: the estimate.
pub const TOPIC_STATE: &str = "/softskin/state";
/// Output: the mechanics prediction from the logged pressures.
pub const TOPIC_PREDICTED: &str = "/softskin/predicted";
/// Output: pose of the top plane of the top cap.
pub const TOPIC_TIP: &str = "/softskin/tip";
/// Output: the body drawn as line strips.
pub const TOPIC_BODY: &str = "/softskin/body";
/// Output: frame transforms.
pub const TOPIC_TF: &str = "/tf";
/// Output: one `foxglove.Log` line per rejected record.
pub const TOPIC_LOG: &str = "/softskin/log";

/// Schema of [`SensorsMsg`].
pub const SCHEMA_SENSORS: &str = "softskin.SensorLengths";
/// Schema of [`PressuresMsg`].
pub const SCHEMA_PRESSURES: &str = "softskin.Pressures";
/// Schema of [`MarkersMsg`].
pub const SCHEMA_MARKERS: &str = "softskin.Markers";
/// Schema of [`TruthMsg`].
pub const SCHEMA_TRUTH: &str = "softskin.State";
/// Schema of [`TruthStatesMsg`] (JSON and protobuf alike).
pub const SCHEMA_TRUTH_STATES: &str = "softskin.TruthStates";
/// Schema of [`EstimateMsg`].
pub const SCHEMA_ESTIMATE: &str = "softskin.Estimate";
/// Schema of [`PredictionMsg`].
pub const SCHEMA_PREDICTION: &str = "softskin.Prediction";
/// Foxglove's pose with a frame.
pub const SCHEMA_POSE_IN_FRAME: &str = "foxglove.PoseInFrame";
/// Foxglove's 3-D scene update.
pub const SCHEMA_SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// Foxglove's frame transforms.
pub const SCHEMA_FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
/// Foxglove's log line.
pub const SCHEMA_LOG: &str = "foxglove.Log";

/// Frame 0: the mount, bottom face of the lower end cap.
pub const FRAME_MOUNT: &str = "softskin/mount";
/// The top plane of the top cap (estimate).
pub const FRAME_TOP_CAP: &str = "softskin/top_cap";
/// The top plane of the top cap (mechanics prediction).
pub const FRAME_TOP_CAP_PREDICTED: &str = "softskin/top_cap_predicted";

/// Attachment holding the model file (TOML) the log was made for.
pub const ATTACHMENT_MODEL: &str = "model.toml";
/// Media type of [`ATTACHMENT_MODEL`].
pub const MEDIA_TYPE_TOML: &str = "application/toml";
/// Metadata record written by `simulate`: the truth (model, protocol, noise, seed).
pub const METADATA_TRUTH: &str = "softskin.truth";
/// Metadata record written by `replay`: settings, counts and how the run ended.
pub const METADATA_REPLAY: &str = "softskin.replay";

/// Foxglove's `time`: seconds and nanoseconds since an epoch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub struct Time {
    /// s
    pub sec: u32,
    /// ns, `< 1e9`
    pub nsec: u32,
}

impl Time {
    /// From nanoseconds (saturates at `u32::MAX` s, the year 2106).
    pub fn from_ns(ns: u64) -> Self {
        let sec = (ns / 1_000_000_000).min(u32::MAX as u64) as u32;
        Self {
            sec,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
    /// To nanoseconds.
    pub fn to_ns(self) -> u64 {
        self.sec as u64 * 1_000_000_000 + self.nsec as u64
    }
}

/// `/skin/sensors`: one sample of the sensor lengths (m), sensors in path
/// order; `null` or `valid[j] = false`: sensor `j` has no reading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorsMsg {
    /// Time of the sample.
    pub timestamp: Time,
    /// Sensor lengths (m).
    pub lengths: Vec<Option<f64>>,
    /// Validity flag per sensor; absent: all that are not `null` are valid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub valid: Option<Vec<bool>>,
}

/// `/skin/pressures`: actuator gauge pressures (Pa), actuators in path order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PressuresMsg {
    /// Time the pressures were measured or commanded.
    pub timestamp: Time,
    /// Pa
    pub pressures: Vec<f64>,
}

/// `/mocap/markers`: tracked points on the top plane of the top cap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarkersMsg {
    /// Time of the capture.
    pub timestamp: Time,
    /// Frame of `positions`; must be `softskin/mount` (frame 0).
    pub frame_id: String,
    /// Each marker's place `(x, y)` (m) on the top plane of the top cap, in
    /// the cap's own frame (eq. 18).
    pub reference: Vec<[f64; 2]>,
    /// Each marker's tracked position `(x, y, z)` (m) in frame 0; `null`: not seen.
    pub positions: Vec<Option<[f64; 3]>>,
}

/// A state `q = (kx, ky, lambda, alpha_max)`: 1/m, 1/m, -, rad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateMsg {
    /// 1/m
    pub kx: f64,
    /// 1/m
    pub ky: f64,
    /// -
    pub lambda: f64,
    /// rad
    pub alpha_max: f64,
}

impl From<softskin_core::State> for StateMsg {
    fn from(q: softskin_core::State) -> Self {
        Self {
            kx: q.kx,
            ky: q.ky,
            lambda: q.lambda,
            alpha_max: q.alpha_max,
        }
    }
}

impl From<StateMsg> for softskin_core::State {
    fn from(q: StateMsg) -> Self {
        softskin_core::State::new(q.kx, q.ky, q.lambda, q.alpha_max)
    }
}

/// `/truth/state` (simulated logs): the state the log was made from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthMsg {
    /// Time of the sample.
    pub timestamp: Time,
    /// The true state.
    pub state: StateMsg,
}

/// `/truth/states` (simulated logs of a chain): every segment's true
/// state, base first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthStatesMsg {
    /// Time of the sample.
    pub timestamp: Time,
    /// The segments' true states, the base segment first.
    pub states: Vec<StateMsg>,
}

/// The solver's account, in `/softskin/state`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverMsg {
    /// How the solve ended (the core's `Status`, e.g. `StepTolerance`).
    pub status: String,
    /// Converged.
    pub converged: bool,
    /// Steps computed.
    pub iterations: u32,
    /// Residual evaluations.
    pub evaluations: u32,
    /// Robust cost at the estimate (units of the sensor variance).
    pub final_cost: f64,
}

/// `/softskin/state`: one estimate, in its JSON form (written as
/// [`crate::proto::EstimateProto`]; outputs before session 9 hold this).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EstimateMsg {
    /// The sample's time.
    pub timestamp: Time,
    /// The estimated state.
    pub state: StateMsg,
    /// Standard deviations of the state components (sqrt of the covariance
    /// diagonal; state units); `null` where unbounded.
    pub std: [Option<f64>; 4],
    /// Posterior covariance, row-major 4x4 (state units squared); `null` where unbounded.
    pub covariance: Vec<Option<f64>>,
    /// Rank of the sensors' information about the state.
    pub data_rank: usize,
    /// Per sensor: robust weight (1 inlier, 0 missing).
    pub weights: Vec<f64>,
    /// Per sensor: flagged as unresponsive or faulty.
    pub flagged: Vec<bool>,
    /// Per sensor: measured minus modelled length (m); `null` where missing.
    pub residuals: Vec<Option<f64>>,
    /// Per sensor: modelled length at the estimate (m).
    pub modelled_lengths: Vec<f64>,
    /// The solver's account.
    pub solver: SolverMsg,
    /// Mean distance (m) between the model's and the tracked markers, when
    /// markers were logged at this time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marker_error: Option<f64>,
    /// The probability (in [0, 1]) that the model is exact, from the
    /// estimator's test; 0 where the test is off or the tick is not tested,
    /// and in outputs written before the test existed.
    #[serde(default)]
    pub exact_model_probability: f64,
}

/// `/softskin/predicted`: the mechanics equilibrium under the logged
/// pressures, in its JSON form (written as [`crate::proto::PredictionProto`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictionMsg {
    /// The sample's time.
    pub timestamp: Time,
    /// The equilibrium state.
    pub state: StateMsg,
    /// The pressures it was solved for (Pa).
    pub pressures: Vec<f64>,
    /// Mean marker distance (m), as in [`EstimateMsg::marker_error`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marker_error: Option<f64>,
}

/// Foxglove's message types (the `foxglove` crate's protobuf types, whose
/// schemas and encoding the writer takes from the crate).
pub use foxglove::messages as fox;

impl From<Time> for fox::Timestamp {
    fn from(t: Time) -> Self {
        // `Time::nsec < 1e9` always (`from_ns`); a larger one saturates
        fox::Timestamp::new_checked(t.sec, t.nsec).unwrap_or(fox::Timestamp::MAX)
    }
}

/// The identity orientation.
pub const IDENTITY_ROTATION: fox::Quaternion = fox::Quaternion {
    x: 0.0,
    y: 0.0,
    z: 0.0,
    w: 1.0,
};

/// A point as Foxglove's `Vector3` (m).
pub fn vector3(p: &nalgebra::Point3<f64>) -> fox::Vector3 {
    fox::Vector3 {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// A point as Foxglove's `Point3` (m).
pub fn point3(p: &nalgebra::Point3<f64>) -> fox::Point3 {
    fox::Point3 {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// An isometry of nalgebra as Foxglove's `Pose` (m; unit quaternion).
pub fn pose(iso: &nalgebra::Isometry3<f64>) -> fox::Pose {
    let (t, r) = (iso.translation.vector, iso.rotation);
    fox::Pose {
        position: Some(fox::Vector3 {
            x: t.x,
            y: t.y,
            z: t.z,
        }),
        orientation: Some(fox::Quaternion {
            x: r.i,
            y: r.j,
            z: r.k,
            w: r.w,
        }),
    }
}

/// The identity pose.
pub fn identity_pose() -> fox::Pose {
    fox::Pose {
        position: Some(fox::Vector3::default()),
        orientation: Some(IDENTITY_ROTATION),
    }
}

const TIME: &str = r#"{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;
const STATE: &str = r#"{"type":"object","description":"q = (kx 1/m, ky 1/m, lambda -, alpha_max rad)","properties":{"kx":{"type":"number"},"ky":{"type":"number"},"lambda":{"type":"number"},"alpha_max":{"type":"number"}},"required":["kx","ky","lambda","alpha_max"]}"#;

/// The JSON Schema text of a `softskin.*` schema name, or `None` (the
/// `foxglove.*` schemas are the `foxglove` crate's, protobuf).
pub fn json_schema(name: &str) -> Option<String> {
    let s = match name {
        SCHEMA_SENSORS => format!(
            r#"{{"title":"{SCHEMA_SENSORS}","description":"Measured sensor lengths (m), sensors in path order; null = no reading","type":"object","properties":{{"timestamp":{TIME},"lengths":{{"type":"array","items":{{"type":["number","null"]}}}},"valid":{{"type":"array","items":{{"type":"boolean"}}}}}},"required":["timestamp","lengths"]}}"#
        ),
        SCHEMA_PRESSURES => format!(
            r#"{{"title":"{SCHEMA_PRESSURES}","description":"Actuator gauge pressures (Pa), actuators in path order","type":"object","properties":{{"timestamp":{TIME},"pressures":{{"type":"array","items":{{"type":"number"}}}}}},"required":["timestamp","pressures"]}}"#
        ),
        SCHEMA_MARKERS => format!(
            r#"{{"title":"{SCHEMA_MARKERS}","description":"Tracked points on the top plane of the top cap: reference (x, y) in the cap's frame (m), positions (x, y, z) in frame_id (m), null = not seen","type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"reference":{{"type":"array","items":{{"type":"array","items":{{"type":"number"}},"minItems":2,"maxItems":2}}}},"positions":{{"type":"array","items":{{"type":["array","null"],"items":{{"type":"number"}},"minItems":3,"maxItems":3}}}}}},"required":["timestamp","frame_id","reference","positions"]}}"#
        ),
        SCHEMA_TRUTH => format!(
            r#"{{"title":"{SCHEMA_TRUTH}","description":"The true state of a simulated log","type":"object","properties":{{"timestamp":{TIME},"state":{STATE}}},"required":["timestamp","state"]}}"#
        ),
        SCHEMA_TRUTH_STATES => format!(
            r#"{{"title":"{SCHEMA_TRUTH_STATES}","description":"The true state of each segment of a simulated chain's log, the base segment first","type":"object","properties":{{"timestamp":{TIME},"states":{{"type":"array","items":{STATE}}}}},"required":["timestamp","states"]}}"#
        ),
        _ => return None,
    };
    Some(s)
}

/// The schema name each input topic must have.
pub fn expected_input_schema(topic: &str) -> Option<&'static str> {
    match topic {
        TOPIC_SENSORS => Some(SCHEMA_SENSORS),
        TOPIC_PRESSURES => Some(SCHEMA_PRESSURES),
        TOPIC_MARKERS => Some(SCHEMA_MARKERS),
        TOPIC_TRUTH => Some(SCHEMA_TRUTH),
        TOPIC_TRUTH_STATES => Some(SCHEMA_TRUTH_STATES),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    /// `v` is an instance of `schema` (the keywords these schemas use:
    /// `type`, `properties`, `required`, `items`, `minItems`, `maxItems`,
    /// `minimum`, `maximum`); the first violation's path otherwise.
    fn violation(schema: &Value, v: &Value, at: &str) -> Option<String> {
        let types: Vec<&str> = match &schema["type"] {
            Value::String(t) => vec![t.as_str()],
            Value::Array(t) => t.iter().filter_map(Value::as_str).collect(),
            _ => Vec::new(),
        };
        let kind = match v {
            Value::Null => "null",
            Value::Bool(_) => "boolean",
            Value::Number(n) if n.is_u64() || n.is_i64() => "integer",
            Value::Number(_) => "number",
            Value::String(_) => "string",
            Value::Array(_) => "array",
            Value::Object(_) => "object",
        };
        let fits = types.is_empty()
            || types.contains(&kind)
            || (kind == "integer" && types.contains(&"number"));
        if !fits {
            return Some(format!("{at}: {kind}, the schema says {types:?}"));
        }
        if let Some(n) = v.as_f64() {
            if schema["minimum"].as_f64().is_some_and(|m| n < m)
                || schema["maximum"].as_f64().is_some_and(|m| n > m)
            {
                return Some(format!("{at}: {n} out of range"));
            }
        }
        match v {
            Value::Object(o) => {
                for r in schema["required"].as_array().into_iter().flatten() {
                    let r = r.as_str().unwrap_or_default();
                    if !o.contains_key(r) {
                        return Some(format!("{at}: required {r} missing"));
                    }
                }
                let props = schema["properties"].as_object()?;
                for (k, x) in o {
                    let Some(s) = props.get(k) else {
                        return Some(format!("{at}: key {k} not in the schema"));
                    };
                    if let Some(e) = violation(s, x, &format!("{at}.{k}")) {
                        return Some(e);
                    }
                }
                None
            }
            Value::Array(a) => {
                let n = a.len() as f64;
                if schema["minItems"].as_f64().is_some_and(|m| n < m)
                    || schema["maxItems"].as_f64().is_some_and(|m| n > m)
                {
                    return Some(format!("{at}: {n} items"));
                }
                a.iter()
                    .enumerate()
                    .find_map(|(i, x)| violation(&schema["items"], x, &format!("{at}[{i}]")))
            }
            _ => None,
        }
    }

    fn holds<T: Serialize>(name: &str, m: &T) {
        let text = json_schema(name).unwrap();
        let schema: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(schema["title"], name);
        let v = serde_json::to_value(m).unwrap();
        // every field of the type is in the schema, and the schema asks
        // for no field the type does not write
        assert_eq!(violation(&schema, &v, name), None);
    }

    #[test]
    fn each_json_schema_holds_its_types_serde_output() {
        let ts = Time::from_ns(12_345_678_901);
        let q = StateMsg {
            kx: -3.25e-7,
            ky: 12.5,
            lambda: 0.987654321012345,
            alpha_max: 0.0,
        };
        for valid in [None, Some(vec![true, false])] {
            holds(
                SCHEMA_SENSORS,
                &SensorsMsg {
                    timestamp: ts,
                    lengths: vec![Some(0.1), None],
                    valid,
                },
            );
        }
        holds(
            SCHEMA_PRESSURES,
            &PressuresMsg {
                timestamp: ts,
                pressures: vec![0.0, 1.5e4],
            },
        );
        holds(
            SCHEMA_MARKERS,
            &MarkersMsg {
                timestamp: ts,
                frame_id: FRAME_MOUNT.into(),
                reference: vec![[0.01, 0.0]; 2],
                positions: vec![Some([0.01, 0.0, 0.14]), None],
            },
        );
        holds(
            SCHEMA_TRUTH,
            &TruthMsg {
                timestamp: ts,
                state: q,
            },
        );
        holds(
            SCHEMA_TRUTH_STATES,
            &TruthStatesMsg {
                timestamp: ts,
                states: vec![q, q],
            },
        );
        assert!(json_schema(SCHEMA_POSE_IN_FRAME).is_none());
        assert!(json_schema("nope").is_none());
    }

    #[test]
    fn segment_topics_read_back_and_others_are_not_segments() {
        for i in 0..softskin_core::chain::MAX_SEGMENTS {
            for what in ["state", "predicted"] {
                assert_eq!(
                    parse_segment_topic(&segment_topic(i, what)),
                    Some((i, what))
                );
            }
        }
        for t in [
            "/softskin/segments/4/state",
            "/softskin/segments/01/state",
            "/softskin/segments/+1/state",
            "/softskin/segments/x/state",
            "/softskin/segments/1",
            TOPIC_STATE,
        ] {
            assert_eq!(parse_segment_topic(t), None, "{t}");
        }
    }

    #[test]
    fn a_schema_catches_a_wrong_field() {
        let schema: Value = serde_json::from_str(&json_schema(SCHEMA_PRESSURES).unwrap()).unwrap();
        let bad = serde_json::json!({"timestamp": {"sec": 1, "nsec": 0}, "pressures": ["x"]});
        assert!(violation(&schema, &bad, "p").is_some());
        let extra =
            serde_json::json!({"timestamp": {"sec": 1, "nsec": 0}, "pressures": [], "x": 1});
        assert!(violation(&schema, &extra, "p").is_some());
        let missing = serde_json::json!({"timestamp": {"sec": 1, "nsec": 0}});
        assert!(violation(&schema, &missing, "p").is_some());
    }

    #[test]
    fn foxglove_schema_names_are_the_crates() {
        use foxglove::Encode;
        for (ours, theirs) in [
            (SCHEMA_POSE_IN_FRAME, fox::PoseInFrame::get_schema()),
            (SCHEMA_SCENE_UPDATE, fox::SceneUpdate::get_schema()),
            (SCHEMA_FRAME_TRANSFORMS, fox::FrameTransforms::get_schema()),
            (SCHEMA_LOG, fox::Log::get_schema()),
        ] {
            let s = theirs.unwrap();
            assert_eq!((s.name.as_str(), s.encoding.as_str()), (ours, "protobuf"));
        }
    }

    #[test]
    fn time_splits_ns() {
        let t = Time::from_ns(3_000_000_007);
        assert_eq!((t.sec, t.nsec), (3, 7));
        assert_eq!(t.to_ns(), 3_000_000_007);
        let f: fox::Timestamp = t.into();
        assert_eq!((f.sec(), f.nsec()), (3, 7));
    }
}
