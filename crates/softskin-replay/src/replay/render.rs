//! The replay's messages: each estimated sample scored ([`Scoring`]) and
//! turned into its outputs -- the `softskin.Estimate` and
//! `softskin.Prediction` messages (JSON), the tip's `foxglove.PoseInFrame`
//! and, at the view rate, the `/tf` transforms and the 3-D scene (protobuf)
//! -- encoded into the batch's bytes.

use super::item::{Batch, Item, Sample, Setup};
use super::scene::scene;
use super::scoring::Scoring;
use crate::error::ReplayError;
use crate::proto;
use crate::schema::*;
use crate::writer::ChannelId;
use softskin_core::kinematics::top_cap_pose;

/// The replay's output channels.
#[derive(Clone, Copy, Debug)]
pub(super) struct Outputs {
    pub state: ChannelId,
    pub predicted: ChannelId,
    pub tip: ChannelId,
    pub body: ChannelId,
    pub tf: ChannelId,
    /// `/softskin/log` (written by the sink).
    pub log: ChannelId,
}

/// The render stage.
pub(super) struct Render {
    out: Outputs,
    /// Rate of the 3-D view (Hz of log time; 0: every sample).
    body_rate: f64,
    setup: Option<Setup>,
    next_body: u64,
    /// The scores.
    pub scoring: Scoring,
}

/// Appends an output message (protobuf: the `softskin.*` ones of
/// [`crate::proto`] and Foxglove's, which are prost types too) to `bytes`,
/// as an encoded item (a `Vec` grows: prost's encoding cannot fail on it).
fn encoded<T: prost::Message>(
    items: &mut Vec<Item>,
    bytes: &mut Vec<u8>,
    channel: ChannelId,
    time: u64,
    msg: &T,
) {
    let start = bytes.len();
    msg.encode_raw(bytes);
    items.push(Item::Encoded {
        channel,
        time,
        start,
        end: bytes.len(),
    });
}

impl Render {
    /// The stage writing on `out`, with the 3-D view at `body_rate` (Hz).
    pub fn new(out: Outputs, body_rate: f64) -> Self {
        Self {
            out,
            body_rate,
            setup: None,
            next_body: 0,
            scoring: Scoring::default(),
        }
    }

    /// Scores and encodes the batch's samples.
    pub fn process(&mut self, batch: &mut Batch) -> Result<(), ReplayError> {
        let items = std::mem::take(&mut batch.items);
        let mut out = Vec::with_capacity(items.len() * 4);
        for item in items {
            match item {
                Item::Setup(s) => self.setup = Some(*s),
                Item::Sample(s) => self.sample(&s, &mut out, &mut batch.bytes)?,
                other => out.push(other),
            }
        }
        batch.items = out;
        Ok(())
    }

    fn sample(
        &mut self,
        s: &Sample,
        items: &mut Vec<Item>,
        bytes: &mut Vec<u8>,
    ) -> Result<(), ReplayError> {
        let (Some(setup), Some(e)) = (&self.setup, &s.estimate) else {
            return Ok(());
        };
        let seg = &setup.seg;
        let (err_e, err_p) = self.scoring.add(seg, &setup.actuators, s);
        let t = s.time;
        let ts = Time::from_ns(t);
        let ns = e.n_sensors;
        let cov = e.covariance;
        let nan = |x: f64| if x.is_finite() { x } else { f64::NAN };
        let msg = proto::EstimateProto {
            timestamp: Some(ts.into()),
            state: Some(e.state.into()),
            std: (0..4).map(|i| nan(cov[(i, i)].max(0.0).sqrt())).collect(),
            // row-major: nalgebra stores by column, the covariance is symmetric
            covariance: (0..16).map(|k| nan(cov[(k / 4, k % 4)])).collect(),
            data_rank: e.data_rank as u32,
            weights: e.weights[..ns].to_vec(),
            flagged: (0..ns).map(|j| e.is_flagged(j)).collect(),
            residuals: e.residuals[..ns].iter().map(|&r| nan(r)).collect(),
            modelled_lengths: e.modelled_lengths[..ns].to_vec(),
            solver: Some(proto::Solver {
                status: format!("{:?}", e.report.status),
                converged: e.report.converged(),
                iterations: e.report.iterations,
                evaluations: e.report.evaluations,
                final_cost: e.report.final_cost,
            }),
            marker_error: err_e.unwrap_or(f64::NAN),
            exact_model_probability: e.exact_model_probability,
        };
        encoded(items, bytes, self.out.state, t, &msg);
        if let (Some(q), Some(p)) = (&s.predicted, &s.pressures) {
            let msg = proto::PredictionProto {
                timestamp: Some(ts.into()),
                state: Some((*q).into()),
                pressures: p.clone(),
                marker_error: err_p.unwrap_or(f64::NAN),
            };
            encoded(items, bytes, self.out.predicted, t, &msg);
        }
        let tip = pose(&top_cap_pose(seg, &e.state));
        let msg = fox::PoseInFrame {
            timestamp: Some(ts.into()),
            frame_id: FRAME_MOUNT.into(),
            pose: Some(tip),
        };
        encoded(items, bytes, self.out.tip, t, &msg);
        // the 3-D view (transforms and scene) at the view rate
        if t >= self.next_body {
            let transform = |child: &str, p: fox::Pose| fox::FrameTransform {
                timestamp: Some(ts.into()),
                parent_frame_id: FRAME_MOUNT.into(),
                child_frame_id: child.into(),
                translation: p.position,
                rotation: p.orientation,
            };
            let mut transforms = vec![transform(FRAME_TOP_CAP, tip)];
            if let Some(q) = &s.predicted {
                let pp = pose(&top_cap_pose(seg, q));
                transforms.push(transform(FRAME_TOP_CAP_PREDICTED, pp));
            }
            let msg = fox::FrameTransforms { transforms };
            encoded(items, bytes, self.out.tf, t, &msg);
            let msg = scene(seg, ts, &e.state, s.predicted.as_ref(), s.markers.as_ref());
            encoded(items, bytes, self.out.body, t, &msg);
            self.next_body = if self.body_rate > 0.0 {
                t + (1e9 / self.body_rate) as u64
            } else {
                t
            };
        }
        Ok(())
    }
}
