//! The replay's scoring: seed 000 eq. 20 between the tracked markers and
//! the estimated and predicted top caps (one aggregation, the core's
//! [`TrackingError`]: each sample's mean distance over its visible markers,
//! then the mean over samples, over `l_max`), per active actuator too; and
//! the largest differences from a logged truth.
//!
//! `l_max` is the largest distance any marker moved from where it was first
//! seen (the log's own travel, seed 000 section 4.1.1).

use super::item::Sample;
use crate::schema::MarkersMsg;
use crate::summary::{MarkerError, MarkerSummary, TruthSummary};
use nalgebra::Point3;
use softskin_core::kinematics::{top_points, TrackingError};
use softskin_core::{Segment, State};
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};

/// Eq. 20 of one model (estimate or prediction), overall and per group.
#[derive(Clone, Debug, Default)]
struct Groups {
    all: TrackingError,
    by_group: BTreeMap<String, TrackingError>,
}

impl Groups {
    fn add(&mut self, group: &str, d: f64) {
        self.all.add_distance(d);
        match self.by_group.get_mut(group) {
            Some(g) => g.add_distance(d),
            None => {
                let mut g = TrackingError::default();
                g.add_distance(d);
                self.by_group.insert(group.to_owned(), g);
            }
        }
    }

    fn finish(&self, l_max: f64) -> MarkerError {
        MarkerError {
            samples: self.all.samples(),
            mean_distance: self.all.mean_distance().unwrap_or(0.0),
            overall: self.all.error(l_max),
            per_actuator: self
                .by_group
                .iter()
                .filter_map(|(k, g)| g.error(l_max).map(|v| (k.clone(), v)))
                .collect(),
        }
    }
}

/// Writes the points (m, frame 0) a model puts at the given places `(x, y)`
/// (m) on its top plane.
pub(super) type TopPoints<'a> = dyn FnMut(&[[f64; 2]], &mut [Point3<f64>]) + 'a;

/// The running scores.
#[derive(Clone, Debug, Default)]
pub(super) struct Scoring {
    rest: HashMap<usize, Point3<f64>>,
    l_max: f64,
    estimate: Groups,
    predicted: Groups,
    truth: Option<TruthSummary>,
    tracked: Vec<Point3<f64>>,
    refs: Vec<[f64; 2]>,
    pts: Vec<Point3<f64>>,
}

impl Scoring {
    /// Scores one estimated sample: the mean distances (m) of its estimate
    /// and prediction from its visible markers, when it has some.
    /// `actuators` names the actuators, in order.
    pub fn add(
        &mut self,
        seg: &Segment,
        actuators: &[String],
        s: &Sample,
    ) -> (Option<f64>, Option<f64>) {
        let Some(e) = &s.estimate else {
            return (None, None);
        };
        if let Some(truth) = &s.truth {
            let predicted = s.predicted.as_ref().map(std::slice::from_ref);
            self.add_truth(&[e.state], std::slice::from_ref(truth), predicted);
        }
        let Some(mk) = &s.markers else {
            return (None, None);
        };
        let group = group(actuators, s.pressures.as_deref());
        let mut est =
            |refs: &[[f64; 2]], out: &mut [Point3<f64>]| top_points(seg, &e.state, refs, out);
        match &s.predicted {
            Some(q) => {
                let mut pred =
                    |refs: &[[f64; 2]], out: &mut [Point3<f64>]| top_points(seg, q, refs, out);
                self.add_markers(mk, &group, &mut est, Some(&mut pred))
            }
            None => self.add_markers(mk, &group, &mut est, None),
        }
    }

    /// Adds one sample's differences from the logged truth: the estimate's
    /// and the prediction's states (per segment; a segment's log has one).
    pub fn add_truth(&mut self, estimate: &[State], truth: &[State], predicted: Option<&[State]>) {
        let ts = self.truth.get_or_insert_with(TruthSummary::default);
        ts.samples += 1;
        for (k, b) in truth.iter().enumerate() {
            let b = b.to_array();
            for i in 0..4 {
                if let Some(a) = estimate.get(k) {
                    let a = a.to_array();
                    ts.estimate_max_abs_error[i] =
                        ts.estimate_max_abs_error[i].max((a[i] - b[i]).abs());
                }
                if let Some(p) = predicted.and_then(|p| p.get(k)) {
                    let p = p.to_array();
                    ts.predicted_max_abs_error[i] =
                        ts.predicted_max_abs_error[i].max((p[i] - b[i]).abs());
                }
            }
        }
    }

    /// Scores one sample's markers `mk` (in `group`) against the points
    /// the estimate and the prediction put at the markers' places on the
    /// top plane (`estimate(refs, out)` writes them, m, frame 0): the mean
    /// distances (m), when the sample has visible markers.
    pub fn add_markers(
        &mut self,
        mk: &MarkersMsg,
        group: &str,
        estimate: &mut TopPoints<'_>,
        predicted: Option<&mut TopPoints<'_>>,
    ) -> (Option<f64>, Option<f64>) {
        self.tracked.clear();
        self.refs.clear();
        for (i, (r, p)) in mk.reference.iter().zip(mk.positions.iter()).enumerate() {
            if let Some(p) = p {
                let p = Point3::new(p[0], p[1], p[2]);
                let rest = *self.rest.entry(i).or_insert(p);
                self.l_max = self.l_max.max((p - rest).norm());
                self.tracked.push(p);
                self.refs.push(*r);
            }
        }
        if self.tracked.is_empty() {
            return (None, None);
        }
        self.pts.resize(self.refs.len(), Point3::origin());
        estimate(&self.refs, &mut self.pts);
        let de = softskin_core::kinematics::mean_distance(&self.pts, &self.tracked);
        let dp = predicted.and_then(|f| {
            f(&self.refs, &mut self.pts);
            softskin_core::kinematics::mean_distance(&self.pts, &self.tracked)
        });
        if let Some(d) = de {
            self.estimate.add(group, d);
        }
        if let Some(d) = dp {
            self.predicted.add(group, d);
        }
        (de, dp)
    }

    /// The marker summary, when any sample had markers.
    pub fn markers(&self) -> Option<MarkerSummary> {
        (self.estimate.all.samples() > 0).then(|| MarkerSummary {
            l_max: self.l_max,
            estimate: self.estimate.finish(self.l_max),
            predicted: self.predicted.finish(self.l_max),
        })
    }

    /// The truth summary, when the log had a truth.
    pub fn truth(&self) -> Option<TruthSummary> {
        self.truth.clone()
    }
}

/// The group a sample's error counts in: the most pressurised actuator's
/// name, `rest` when none is, `unknown` without pressures.
pub(super) fn group<'a>(actuators: &'a [String], pressures: Option<&[f64]>) -> Cow<'a, str> {
    let Some(p) = pressures else {
        return Cow::Borrowed("unknown");
    };
    let (i, pm) = p
        .iter()
        .enumerate()
        .fold((0, 0.0), |a, (i, &x)| if x > a.1 { (i, x) } else { a });
    if pm > 0.0 {
        match actuators.get(i) {
            Some(name) => Cow::Borrowed(name),
            None => Cow::Owned((i + 1).to_string()),
        }
    } else {
        Cow::Borrowed("rest")
    }
}
