//! The log format: topics, schema names, the JSON messages and their JSON
//! Schemas (`docs/log-format.md`).
//!
//! Every message is JSON (MCAP message encoding `json`) with a JSON Schema
//! (schema encoding `jsonschema`). Lengths and positions are in m, pressures
//! in Pa (gauge), angles in rad, curvatures in 1/m, times in ns (MCAP log
//! time) or `{sec, nsec}` (the `timestamp` fields, Foxglove's `time`).
//! Positions are in frame 0 (`softskin/mount`: the bottom face of the lower
//! end cap, spec section 1) unless a message says otherwise.

use serde::{Deserialize, Serialize};

/// MCAP message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";
/// MCAP schema encoding of every schema.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// Input: measured sensor lengths.
pub const TOPIC_SENSORS: &str = "/skin/sensors";
/// Input: actuator pressures.
pub const TOPIC_PRESSURES: &str = "/skin/pressures";
/// Input (optional): tracked points on the top cap.
pub const TOPIC_MARKERS: &str = "/mocap/markers";
/// Input (optional, simulated logs): the true state.
pub const TOPIC_TRUTH: &str = "/truth/state";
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

/// `/softskin/state`: one estimate.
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
}

/// `/softskin/predicted`: the mechanics equilibrium under the logged pressures.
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

/// Foxglove `Vector3` / `Point3`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Vec3 {
    /// m
    pub x: f64,
    /// m
    pub y: f64,
    /// m
    pub z: f64,
}

/// Foxglove `Point3` for drawing: single precision (0.02 um at 0.15 m) keeps
/// the scene updates short.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point3f {
    /// m
    pub x: f32,
    /// m
    pub y: f32,
    /// m
    pub z: f32,
}

/// Foxglove `Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quat {
    /// x
    pub x: f64,
    /// y
    pub y: f64,
    /// z
    pub z: f64,
    /// w
    pub w: f64,
}

/// Foxglove `Pose`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// m
    pub position: Vec3,
    /// unit quaternion
    pub orientation: Quat,
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        position: Vec3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        orientation: Quat {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
    };
    /// From an isometry of nalgebra.
    pub fn from_isometry(iso: &nalgebra::Isometry3<f64>) -> Self {
        let t = iso.translation.vector;
        let r = iso.rotation;
        Pose {
            position: Vec3 {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            orientation: Quat {
                x: r.i,
                y: r.j,
                z: r.k,
                w: r.w,
            },
        }
    }
}

/// `foxglove.PoseInFrame`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseInFrame {
    /// Time of the pose.
    pub timestamp: Time,
    /// Frame of the pose.
    pub frame_id: String,
    /// The pose.
    pub pose: Pose,
}

/// `foxglove.FrameTransform`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameTransform {
    /// Time of the transform.
    pub timestamp: Time,
    /// Parent frame.
    pub parent_frame_id: String,
    /// Child frame.
    pub child_frame_id: String,
    /// Child origin in the parent (m).
    pub translation: Vec3,
    /// Child orientation in the parent.
    pub rotation: Quat,
}

/// `foxglove.FrameTransforms`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameTransforms {
    /// The transforms.
    pub transforms: Vec<FrameTransform>,
}

/// Foxglove `Color` (each in `[0, 1]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Color {
    /// red
    pub r: f64,
    /// green
    pub g: f64,
    /// blue
    pub b: f64,
    /// alpha
    pub a: f64,
}

/// Foxglove `duration`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Duration {
    /// s
    pub sec: i32,
    /// ns
    pub nsec: u32,
}

/// `foxglove.LinePrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinePrimitive {
    /// 0 `LINE_STRIP`, 1 `LINE_LOOP`, 2 `LINE_LIST`.
    #[serde(rename = "type")]
    pub kind: u8,
    /// Origin of the points.
    pub pose: Pose,
    /// Line thickness (m unless `scale_invariant`, then px).
    pub thickness: f64,
    /// Thickness in screen pixels.
    pub scale_invariant: bool,
    /// The points.
    pub points: Vec<Point3f>,
    /// Colour of the whole line.
    pub color: Color,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: all in order).
    pub indices: Vec<u32>,
}

/// `foxglove.SpherePrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpherePrimitive {
    /// Centre.
    pub pose: Pose,
    /// Diameters (m).
    pub size: Vec3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.KeyValuePair`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.SceneEntity` (the primitive kinds this crate does not draw stay empty).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneEntity {
    /// Time of the entity.
    pub timestamp: Time,
    /// Frame of reference.
    pub frame_id: String,
    /// Replaces a prior entity of the same id.
    pub id: String,
    /// Zero: until replaced.
    pub lifetime: Duration,
    /// Follow `frame_id`.
    pub frame_locked: bool,
    /// Key-value metadata.
    pub metadata: Vec<KeyValuePair>,
    /// Arrows (unused).
    pub arrows: Vec<serde_json::Value>,
    /// Cubes (unused).
    pub cubes: Vec<serde_json::Value>,
    /// Spheres: tracked points.
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinders (unused).
    pub cylinders: Vec<serde_json::Value>,
    /// Lines: the centerline and the skin paths.
    pub lines: Vec<LinePrimitive>,
    /// Triangles (unused).
    pub triangles: Vec<serde_json::Value>,
    /// Texts (unused).
    pub texts: Vec<serde_json::Value>,
    /// Models (unused).
    pub models: Vec<serde_json::Value>,
}

/// `foxglove.SceneUpdate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneUpdate {
    /// Deletions (unused).
    pub deletions: Vec<serde_json::Value>,
    /// Entities.
    pub entities: Vec<SceneEntity>,
}

/// `foxglove.Log`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogMsg {
    /// Time of the record the line is about.
    pub timestamp: Time,
    /// 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
    pub level: u8,
    /// The message.
    pub message: String,
    /// Process or node name.
    pub name: String,
    /// Source file.
    pub file: String,
    /// Source line.
    pub line: u32,
}

const TIME: &str = r#"{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;
const STATE: &str = r#"{"type":"object","description":"q = (kx 1/m, ky 1/m, lambda -, alpha_max rad)","properties":{"kx":{"type":"number"},"ky":{"type":"number"},"lambda":{"type":"number"},"alpha_max":{"type":"number"}},"required":["kx","ky","lambda","alpha_max"]}"#;
const VEC3: &str = r#"{"title":"foxglove.Vector3","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"]}"#;
const QUAT: &str = r#"{"title":"foxglove.Quaternion","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}},"required":["x","y","z","w"]}"#;
const COLOR: &str = r#"{"title":"foxglove.Color","type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}},"required":["r","g","b","a"]}"#;

fn pose() -> String {
    format!(
        r#"{{"title":"foxglove.Pose","type":"object","properties":{{"position":{VEC3},"orientation":{QUAT}}},"required":["position","orientation"]}}"#
    )
}

/// The JSON Schema text of a schema name of this format, or `None`.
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
        SCHEMA_ESTIMATE => format!(
            r#"{{"title":"{SCHEMA_ESTIMATE}","description":"State estimate: state, std and covariance (state units, row-major 4x4, null = unbounded), per-sensor weights, flags, residuals and modelled lengths (m), solver report, mean marker error (m)","type":"object","properties":{{"timestamp":{TIME},"state":{STATE},"std":{{"type":"array","items":{{"type":["number","null"]}}}},"covariance":{{"type":"array","items":{{"type":["number","null"]}}}},"data_rank":{{"type":"integer"}},"weights":{{"type":"array","items":{{"type":"number"}}}},"flagged":{{"type":"array","items":{{"type":"boolean"}}}},"residuals":{{"type":"array","items":{{"type":["number","null"]}}}},"modelled_lengths":{{"type":"array","items":{{"type":"number"}}}},"solver":{{"type":"object","properties":{{"status":{{"type":"string"}},"converged":{{"type":"boolean"}},"iterations":{{"type":"integer"}},"evaluations":{{"type":"integer"}},"final_cost":{{"type":"number"}}}}}},"marker_error":{{"type":"number"}}}},"required":["timestamp","state","std","covariance","weights","flagged","residuals","modelled_lengths","solver"]}}"#
        ),
        SCHEMA_PREDICTION => format!(
            r#"{{"title":"{SCHEMA_PREDICTION}","description":"Mechanics equilibrium under the logged pressures (Pa); mean marker error (m)","type":"object","properties":{{"timestamp":{TIME},"state":{STATE},"pressures":{{"type":"array","items":{{"type":"number"}}}},"marker_error":{{"type":"number"}}}},"required":["timestamp","state","pressures"]}}"#
        ),
        SCHEMA_POSE_IN_FRAME => format!(
            r#"{{"title":"{SCHEMA_POSE_IN_FRAME}","description":"A timestamped pose for an object or reference frame in 3D space","type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"pose":{}}},"required":["timestamp","frame_id","pose"]}}"#,
            pose()
        ),
        SCHEMA_FRAME_TRANSFORMS => format!(
            r#"{{"title":"{SCHEMA_FRAME_TRANSFORMS}","description":"An array of FrameTransform messages","type":"object","properties":{{"transforms":{{"type":"array","items":{{"title":"foxglove.FrameTransform","type":"object","properties":{{"timestamp":{TIME},"parent_frame_id":{{"type":"string"}},"child_frame_id":{{"type":"string"}},"translation":{VEC3},"rotation":{QUAT}}},"required":["timestamp","parent_frame_id","child_frame_id","translation","rotation"]}}}}}},"required":["transforms"]}}"#
        ),
        SCHEMA_SCENE_UPDATE => {
            let line = format!(
                r#"{{"title":"foxglove.LinePrimitive","type":"object","properties":{{"type":{{"title":"foxglove.LineType","oneOf":[{{"title":"LINE_STRIP","const":0}},{{"title":"LINE_LOOP","const":1}},{{"title":"LINE_LIST","const":2}}]}},"pose":{},"thickness":{{"type":"number"}},"scale_invariant":{{"type":"boolean"}},"points":{{"type":"array","items":{VEC3}}},"color":{COLOR},"colors":{{"type":"array","items":{COLOR}}},"indices":{{"type":"array","items":{{"type":"integer","minimum":0}}}}}},"required":["type","pose","thickness","scale_invariant","points","color","colors","indices"]}}"#,
                pose()
            );
            let sphere = format!(
                r#"{{"title":"foxglove.SpherePrimitive","type":"object","properties":{{"pose":{},"size":{VEC3},"color":{COLOR}}},"required":["pose","size","color"]}}"#,
                pose()
            );
            let any = r#"{"type":"array","items":{"type":"object"}}"#;
            format!(
                r#"{{"title":"{SCHEMA_SCENE_UPDATE}","description":"An update to the entities displayed in a 3D scene","type":"object","properties":{{"deletions":{any},"entities":{{"type":"array","items":{{"title":"foxglove.SceneEntity","type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"id":{{"type":"string"}},"lifetime":{{"type":"object","title":"duration","properties":{{"sec":{{"type":"integer"}},"nsec":{{"type":"integer","minimum":0,"maximum":999999999}}}}}},"frame_locked":{{"type":"boolean"}},"metadata":{{"type":"array","items":{{"title":"foxglove.KeyValuePair","type":"object","properties":{{"key":{{"type":"string"}},"value":{{"type":"string"}}}},"required":["key","value"]}}}},"arrows":{any},"cubes":{any},"spheres":{{"type":"array","items":{sphere}}},"cylinders":{any},"lines":{{"type":"array","items":{line}}},"triangles":{any},"texts":{any},"models":{any}}},"required":["timestamp","frame_id","id","lifetime","frame_locked","metadata","arrows","cubes","spheres","cylinders","lines","triangles","texts","models"]}}}}}},"required":["deletions","entities"]}}"#
            )
        }
        SCHEMA_LOG => format!(
            r#"{{"title":"{SCHEMA_LOG}","description":"A log message","type":"object","properties":{{"timestamp":{TIME},"level":{{"title":"foxglove.LogLevel","oneOf":[{{"title":"UNKNOWN","const":0}},{{"title":"DEBUG","const":1}},{{"title":"INFO","const":2}},{{"title":"WARNING","const":3}},{{"title":"ERROR","const":4}},{{"title":"FATAL","const":5}}]}},"message":{{"type":"string"}},"name":{{"type":"string"}},"file":{{"type":"string"}},"line":{{"type":"integer","minimum":0}}}},"required":["timestamp","level","message","name","file","line"]}}"#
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
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_schema_is_valid_json_with_its_title() {
        for name in [
            SCHEMA_SENSORS,
            SCHEMA_PRESSURES,
            SCHEMA_MARKERS,
            SCHEMA_TRUTH,
            SCHEMA_ESTIMATE,
            SCHEMA_PREDICTION,
            SCHEMA_POSE_IN_FRAME,
            SCHEMA_SCENE_UPDATE,
            SCHEMA_FRAME_TRANSFORMS,
            SCHEMA_LOG,
        ] {
            let text = json_schema(name).unwrap();
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert_eq!(v["title"], name);
        }
        assert!(json_schema("nope").is_none());
    }

    #[test]
    fn time_splits_ns() {
        let t = Time::from_ns(3_000_000_007);
        assert_eq!((t.sec, t.nsec), (3, 7));
        assert_eq!(t.to_ns(), 3_000_000_007);
    }
}
