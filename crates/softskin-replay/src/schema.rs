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

/// JSON encoding written by hand for the replay's output messages: the same
/// bytes as `serde_json::to_writer` of the derived `Serialize` (same key
/// order, numbers by serde_json's own formatter, non-finite numbers as
/// `null`), without its per-field machinery. A replay writes several such
/// messages per sample; the tests check the bytes against serde_json.
pub trait EncodeJson {
    /// Appends the message's JSON to `out`.
    fn encode_json(&self, out: &mut Vec<u8>);
}

/// The pieces of [`EncodeJson`].
pub mod json {
    use serde_json::ser::{CompactFormatter, Formatter};

    /// Raw bytes (keys and punctuation).
    #[inline]
    pub fn raw(out: &mut Vec<u8>, s: &str) {
        out.extend_from_slice(s.as_bytes());
    }
    /// A number as serde_json writes an `f64` (`null` when not finite).
    #[inline]
    pub fn f64(out: &mut Vec<u8>, v: f64) {
        if v.is_finite() {
            // writing into a Vec cannot fail
            let _ = CompactFormatter.write_f64(out, v);
        } else {
            raw(out, "null");
        }
    }
    /// A number as serde_json writes an `f32` (`null` when not finite).
    #[inline]
    pub fn f32(out: &mut Vec<u8>, v: f32) {
        if v.is_finite() {
            let _ = CompactFormatter.write_f32(out, v);
        } else {
            raw(out, "null");
        }
    }
    /// An `Option<f64>`.
    #[inline]
    pub fn opt_f64(out: &mut Vec<u8>, v: Option<f64>) {
        match v {
            Some(v) => f64(out, v),
            None => raw(out, "null"),
        }
    }
    /// An unsigned integer.
    #[inline]
    pub fn uint(out: &mut Vec<u8>, v: u64) {
        let _ = CompactFormatter.write_u64(out, v);
    }
    /// A signed integer.
    #[inline]
    pub fn int(out: &mut Vec<u8>, v: i64) {
        let _ = CompactFormatter.write_i64(out, v);
    }
    /// A boolean.
    #[inline]
    pub fn boolean(out: &mut Vec<u8>, v: bool) {
        raw(out, if v { "true" } else { "false" });
    }
    /// A string, escaped as serde_json escapes it.
    #[inline]
    pub fn string(out: &mut Vec<u8>, s: &str) {
        if s.bytes().all(|b| b >= 0x20 && b != b'"' && b != b'\\') {
            out.push(b'"');
            raw(out, s);
            out.push(b'"');
        } else {
            let _ = serde_json::to_writer(&mut *out, s);
        }
    }
    /// A JSON array of the items, each written by `f`.
    #[inline]
    pub fn array<T>(out: &mut Vec<u8>, items: &[T], mut f: impl FnMut(&mut Vec<u8>, &T)) {
        out.push(b'[');
        for (i, x) in items.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            f(out, x);
        }
        out.push(b']');
    }
    /// Any serialisable value through serde_json (rare fields).
    pub fn serde<T: serde::Serialize + ?Sized>(out: &mut Vec<u8>, v: &T) {
        let _ = serde_json::to_writer(&mut *out, v);
    }
}

impl EncodeJson for Time {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"sec\":");
        json::uint(out, self.sec as u64);
        json::raw(out, ",\"nsec\":");
        json::uint(out, self.nsec as u64);
        out.push(b'}');
    }
}

impl EncodeJson for Duration {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"sec\":");
        json::int(out, self.sec as i64);
        json::raw(out, ",\"nsec\":");
        json::uint(out, self.nsec as u64);
        out.push(b'}');
    }
}

impl EncodeJson for StateMsg {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"kx\":");
        json::f64(out, self.kx);
        json::raw(out, ",\"ky\":");
        json::f64(out, self.ky);
        json::raw(out, ",\"lambda\":");
        json::f64(out, self.lambda);
        json::raw(out, ",\"alpha_max\":");
        json::f64(out, self.alpha_max);
        out.push(b'}');
    }
}

impl EncodeJson for Vec3 {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"x\":");
        json::f64(out, self.x);
        json::raw(out, ",\"y\":");
        json::f64(out, self.y);
        json::raw(out, ",\"z\":");
        json::f64(out, self.z);
        out.push(b'}');
    }
}

impl EncodeJson for Point3f {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"x\":");
        json::f32(out, self.x);
        json::raw(out, ",\"y\":");
        json::f32(out, self.y);
        json::raw(out, ",\"z\":");
        json::f32(out, self.z);
        out.push(b'}');
    }
}

impl EncodeJson for Quat {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"x\":");
        json::f64(out, self.x);
        json::raw(out, ",\"y\":");
        json::f64(out, self.y);
        json::raw(out, ",\"z\":");
        json::f64(out, self.z);
        json::raw(out, ",\"w\":");
        json::f64(out, self.w);
        out.push(b'}');
    }
}

impl EncodeJson for Pose {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"position\":");
        self.position.encode_json(out);
        json::raw(out, ",\"orientation\":");
        self.orientation.encode_json(out);
        out.push(b'}');
    }
}

impl EncodeJson for Color {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"r\":");
        json::f64(out, self.r);
        json::raw(out, ",\"g\":");
        json::f64(out, self.g);
        json::raw(out, ",\"b\":");
        json::f64(out, self.b);
        json::raw(out, ",\"a\":");
        json::f64(out, self.a);
        out.push(b'}');
    }
}

impl EncodeJson for PoseInFrame {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"timestamp\":");
        self.timestamp.encode_json(out);
        json::raw(out, ",\"frame_id\":");
        json::string(out, &self.frame_id);
        json::raw(out, ",\"pose\":");
        self.pose.encode_json(out);
        out.push(b'}');
    }
}

impl EncodeJson for FrameTransform {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"timestamp\":");
        self.timestamp.encode_json(out);
        json::raw(out, ",\"parent_frame_id\":");
        json::string(out, &self.parent_frame_id);
        json::raw(out, ",\"child_frame_id\":");
        json::string(out, &self.child_frame_id);
        json::raw(out, ",\"translation\":");
        self.translation.encode_json(out);
        json::raw(out, ",\"rotation\":");
        self.rotation.encode_json(out);
        out.push(b'}');
    }
}

impl EncodeJson for FrameTransforms {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"transforms\":");
        json::array(out, &self.transforms, |o, t| t.encode_json(o));
        out.push(b'}');
    }
}

impl EncodeJson for SolverMsg {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"status\":");
        json::string(out, &self.status);
        json::raw(out, ",\"converged\":");
        json::boolean(out, self.converged);
        json::raw(out, ",\"iterations\":");
        json::uint(out, self.iterations as u64);
        json::raw(out, ",\"evaluations\":");
        json::uint(out, self.evaluations as u64);
        json::raw(out, ",\"final_cost\":");
        json::f64(out, self.final_cost);
        out.push(b'}');
    }
}

impl EncodeJson for EstimateMsg {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"timestamp\":");
        self.timestamp.encode_json(out);
        json::raw(out, ",\"state\":");
        self.state.encode_json(out);
        json::raw(out, ",\"std\":");
        json::array(out, &self.std, |o, v| json::opt_f64(o, *v));
        json::raw(out, ",\"covariance\":");
        json::array(out, &self.covariance, |o, v| json::opt_f64(o, *v));
        json::raw(out, ",\"data_rank\":");
        json::uint(out, self.data_rank as u64);
        json::raw(out, ",\"weights\":");
        json::array(out, &self.weights, |o, v| json::f64(o, *v));
        json::raw(out, ",\"flagged\":");
        json::array(out, &self.flagged, |o, v| json::boolean(o, *v));
        json::raw(out, ",\"residuals\":");
        json::array(out, &self.residuals, |o, v| json::opt_f64(o, *v));
        json::raw(out, ",\"modelled_lengths\":");
        json::array(out, &self.modelled_lengths, |o, v| json::f64(o, *v));
        json::raw(out, ",\"solver\":");
        self.solver.encode_json(out);
        if let Some(e) = self.marker_error {
            json::raw(out, ",\"marker_error\":");
            json::f64(out, e);
        }
        out.push(b'}');
    }
}

impl EncodeJson for PredictionMsg {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"timestamp\":");
        self.timestamp.encode_json(out);
        json::raw(out, ",\"state\":");
        self.state.encode_json(out);
        json::raw(out, ",\"pressures\":");
        json::array(out, &self.pressures, |o, v| json::f64(o, *v));
        if let Some(e) = self.marker_error {
            json::raw(out, ",\"marker_error\":");
            json::f64(out, e);
        }
        out.push(b'}');
    }
}

impl EncodeJson for LinePrimitive {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"type\":");
        json::uint(out, self.kind as u64);
        json::raw(out, ",\"pose\":");
        self.pose.encode_json(out);
        json::raw(out, ",\"thickness\":");
        json::f64(out, self.thickness);
        json::raw(out, ",\"scale_invariant\":");
        json::boolean(out, self.scale_invariant);
        json::raw(out, ",\"points\":");
        json::array(out, &self.points, |o, p| p.encode_json(o));
        json::raw(out, ",\"color\":");
        self.color.encode_json(out);
        json::raw(out, ",\"colors\":");
        json::array(out, &self.colors, |o, c| c.encode_json(o));
        json::raw(out, ",\"indices\":");
        json::array(out, &self.indices, |o, i| json::uint(o, *i as u64));
        out.push(b'}');
    }
}

impl EncodeJson for SpherePrimitive {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"pose\":");
        self.pose.encode_json(out);
        json::raw(out, ",\"size\":");
        self.size.encode_json(out);
        json::raw(out, ",\"color\":");
        self.color.encode_json(out);
        out.push(b'}');
    }
}

impl EncodeJson for SceneEntity {
    fn encode_json(&self, out: &mut Vec<u8>) {
        let values = |o: &mut Vec<u8>, v: &serde_json::Value| json::serde(o, v);
        json::raw(out, "{\"timestamp\":");
        self.timestamp.encode_json(out);
        json::raw(out, ",\"frame_id\":");
        json::string(out, &self.frame_id);
        json::raw(out, ",\"id\":");
        json::string(out, &self.id);
        json::raw(out, ",\"lifetime\":");
        self.lifetime.encode_json(out);
        json::raw(out, ",\"frame_locked\":");
        json::boolean(out, self.frame_locked);
        json::raw(out, ",\"metadata\":");
        json::array(out, &self.metadata, |o, kv| {
            json::raw(o, "{\"key\":");
            json::string(o, &kv.key);
            json::raw(o, ",\"value\":");
            json::string(o, &kv.value);
            o.push(b'}');
        });
        json::raw(out, ",\"arrows\":");
        json::array(out, &self.arrows, values);
        json::raw(out, ",\"cubes\":");
        json::array(out, &self.cubes, values);
        json::raw(out, ",\"spheres\":");
        json::array(out, &self.spheres, |o, s| s.encode_json(o));
        json::raw(out, ",\"cylinders\":");
        json::array(out, &self.cylinders, values);
        json::raw(out, ",\"lines\":");
        json::array(out, &self.lines, |o, l| l.encode_json(o));
        json::raw(out, ",\"triangles\":");
        json::array(out, &self.triangles, values);
        json::raw(out, ",\"texts\":");
        json::array(out, &self.texts, values);
        json::raw(out, ",\"models\":");
        json::array(out, &self.models, values);
        out.push(b'}');
    }
}

impl EncodeJson for SceneUpdate {
    fn encode_json(&self, out: &mut Vec<u8>) {
        json::raw(out, "{\"deletions\":");
        json::array(out, &self.deletions, json::serde);
        json::raw(out, ",\"entities\":");
        json::array(out, &self.entities, |o, e| e.encode_json(o));
        out.push(b'}');
    }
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

    fn same_as_serde<T: EncodeJson + Serialize>(m: &T) {
        let mut ours = Vec::new();
        m.encode_json(&mut ours);
        let theirs = serde_json::to_vec(m).unwrap();
        assert_eq!(
            String::from_utf8(ours).unwrap(),
            String::from_utf8(theirs).unwrap()
        );
    }

    #[test]
    fn hand_written_json_is_serde_json_byte_for_byte() {
        let ts = Time::from_ns(12_345_678_901);
        let q = StateMsg {
            kx: -3.25e-7,
            ky: 12.5,
            lambda: 0.987654321012345,
            alpha_max: 0.0,
        };
        for marker_error in [None, Some(1.5e-4)] {
            same_as_serde(&EstimateMsg {
                timestamp: ts,
                state: q,
                std: [Some(0.1), None, Some(1e-300), Some(f64::NAN)],
                covariance: (0..16)
                    .map(|i| {
                        if i == 3 {
                            None
                        } else {
                            Some(i as f64 * 0.3 - 2.0)
                        }
                    })
                    .collect(),
                data_rank: 3,
                weights: vec![1.0, 0.02, 0.0],
                flagged: vec![false, true, false],
                residuals: vec![Some(1e-5), None, Some(f64::INFINITY)],
                modelled_lengths: vec![0.1, 0.10234, 1e21],
                solver: SolverMsg {
                    status: "Step\"Tolerance\n".into(),
                    converged: true,
                    iterations: 4,
                    evaluations: 9,
                    final_cost: 1.25e-3,
                },
                marker_error,
            });
            same_as_serde(&PredictionMsg {
                timestamp: ts,
                state: q,
                pressures: vec![0.0, 12_345.5, 1e5],
                marker_error,
            });
        }
        let pose = Pose {
            position: Vec3 {
                x: 1.0,
                y: -0.0,
                z: 0.143,
            },
            orientation: Quat {
                x: 0.1,
                y: 0.2,
                z: -0.3,
                w: 0.9,
            },
        };
        same_as_serde(&PoseInFrame {
            timestamp: ts,
            frame_id: FRAME_MOUNT.into(),
            pose,
        });
        same_as_serde(&FrameTransforms {
            transforms: vec![
                FrameTransform {
                    timestamp: ts,
                    parent_frame_id: FRAME_MOUNT.into(),
                    child_frame_id: FRAME_TOP_CAP.into(),
                    translation: pose.position,
                    rotation: pose.orientation,
                };
                2
            ],
        });
        let color = Color {
            r: 0.1,
            g: 0.4,
            b: 0.9,
            a: 1.0,
        };
        let line = LinePrimitive {
            kind: 1,
            pose: Pose::IDENTITY,
            thickness: 0.002,
            scale_invariant: false,
            points: vec![
                Point3f {
                    x: 0.015,
                    y: -1.5e-9,
                    z: 0.143_001,
                };
                3
            ],
            color,
            colors: vec![color],
            indices: vec![0, 7],
        };
        let entity = SceneEntity {
            timestamp: ts,
            frame_id: FRAME_MOUNT.into(),
            id: "estimate".into(),
            lifetime: Duration { sec: -1, nsec: 5 },
            frame_locked: true,
            metadata: vec![KeyValuePair {
                key: "k".into(),
                value: "v\\".into(),
            }],
            arrows: vec![serde_json::json!({"a": 1})],
            cubes: Vec::new(),
            spheres: vec![SpherePrimitive {
                pose,
                size: Vec3 {
                    x: 0.003,
                    y: 0.003,
                    z: 0.003,
                },
                color,
            }],
            cylinders: Vec::new(),
            lines: vec![line.clone(), line],
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        };
        same_as_serde(&SceneUpdate {
            deletions: Vec::new(),
            entities: vec![entity.clone(), entity],
        });
    }

    #[test]
    fn time_splits_ns() {
        let t = Time::from_ns(3_000_000_007);
        assert_eq!((t.sec, t.nsec), (3, 7));
        assert_eq!(t.to_ns(), 3_000_000_007);
    }
}
