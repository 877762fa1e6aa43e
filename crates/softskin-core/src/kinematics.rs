//! The kinematics module: tracked points on the top cap and on the cylinder
//! (seed 000 eqs. 18-19; spec section 7) and the error metric of eq. 20.

use crate::frame::centerline;
use crate::segment::Segment;
use crate::state::State;
use nalgebra::{Isometry3, Point3, Translation3};

/// Number of markers of the paper's motion-tracking experiments (Fig. 7).
pub const PAPER_MARKERS: usize = 8;

/// `0T1 = 2T3`: a rigid end cap, a translation by `l_cap` along its own e3 (eq. 5).
fn cap(seg: &Segment) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, seg.body().cap_length),
        nalgebra::UnitQuaternion::identity(),
    )
}

/// `0T2(s) = 0T1 1T2(s)`: the cylinder's frame at material coordinate `s`
/// (m), in frame 0 (the mount).
pub fn body_frame(seg: &Segment, state: &State, s: f64) -> Isometry3<f64> {
    cap(seg) * centerline(state, s, seg.body().length)
}

/// `0T3 = 0T1 1T2(l_cyl) 2T3`: the pose of the top plane of the top cap in
/// frame 0.
pub fn top_cap_pose(seg: &Segment, state: &State) -> Isometry3<f64> {
    body_frame(seg, state, seg.body().length) * cap(seg)
}

/// A tracked point `(x, y, 0)` on the top plane of the top cap, in frame 0
/// (m), eq. 18.
pub fn top_point(seg: &Segment, state: &State, xy: [f64; 2]) -> Point3<f64> {
    top_cap_pose(seg, state) * Point3::new(xy[0], xy[1], 0.0)
}

/// A point `(x, y, 0)` of the cross-section at material coordinate `s` of the
/// cylinder, in frame 0 (m), eq. 19.
pub fn body_point(seg: &Segment, state: &State, s: f64, xy: [f64; 2]) -> Point3<f64> {
    body_frame(seg, state, s) * Point3::new(xy[0], xy[1], 0.0)
}

/// The reference position `(x, y)` (m) of marker `i` of `n` evenly spaced
/// around the top cap's rim (the paper's eight dots, Fig. 7), starting on +e1.
pub fn rim_marker(seg: &Segment, i: usize, n: usize) -> [f64; 2] {
    let a = 2.0 * core::f64::consts::PI * i as f64 / n.max(1) as f64;
    let r = seg.body().radius;
    [r * crate::math::cos(a), r * crate::math::sin(a)]
}

/// Writes the top points of the references `xy` into `out` (pairs up to the
/// shorter of the two).
pub fn top_points(seg: &Segment, state: &State, xy: &[[f64; 2]], out: &mut [Point3<f64>]) {
    let pose = top_cap_pose(seg, state);
    for (o, p) in out.iter_mut().zip(xy.iter()) {
        *o = pose * Point3::new(p[0], p[1], 0.0);
    }
}

/// Writes `out.len()` centerline points, evenly spaced in `s` from the base
/// to the top of the cylinder, in frame 0 (m).
pub fn centerline_points(seg: &Segment, state: &State, out: &mut [Point3<f64>]) {
    let n = out.len();
    let l = seg.body().length;
    for (i, o) in out.iter_mut().enumerate() {
        let s = if n > 1 {
            l * i as f64 / (n - 1) as f64
        } else {
            l
        };
        *o = body_point(seg, state, s, [0.0, 0.0]);
    }
}

/// The mean distance (m) between the pairs of `model` and `tracked` points
/// (up to the shorter of the two): one sample's numerator of eq. 20 over
/// `N_p`. `None` when there are no pairs.
pub fn mean_distance(model: &[Point3<f64>], tracked: &[Point3<f64>]) -> Option<f64> {
    let n = model.len().min(tracked.len());
    if n == 0 {
        return None;
    }
    let sum: f64 = model
        .iter()
        .zip(tracked.iter())
        .map(|(a, b)| (a - b).norm())
        .sum();
    Some(sum / n as f64)
}

/// The error metric of eq. 20 for one sample:
/// `err = sum_i |p_model,i - p_track,i| / (N_p l_max)` (dimensionless),
/// over the pairs of `model` and `tracked` (`N_p` = number of pairs).
/// Returns `None` when there are no pairs or `l_max <= 0` (or NaN).
/// Over many samples, use [`TrackingError`].
pub fn tracking_error(model: &[Point3<f64>], tracked: &[Point3<f64>], l_max: f64) -> Option<f64> {
    if l_max.is_nan() || l_max <= 0.0 {
        return None;
    }
    mean_distance(model, tracked).map(|d| d / l_max)
}

/// Eq. 20 over a run of samples, with the one aggregation the workspace
/// uses: each sample's mean distance over its visible markers
/// ([`mean_distance`], seed 000 eq. 20 per sample), then the mean over the
/// samples, divided by `l_max`. A sample with few visible markers weighs
/// as much as one with all of them (pooling all marker pairs instead would
/// weigh samples by their marker count, and the two disagree whenever the
/// count changes).
///
/// Fixed size and allocation-free.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingError {
    samples: u64,
    sum: f64,
}

impl TrackingError {
    /// Adds one sample: the pairs of `model` and `tracked` points (m).
    /// Returns the sample's mean distance (m), `None` (and nothing added)
    /// when there are no pairs.
    pub fn add(&mut self, model: &[Point3<f64>], tracked: &[Point3<f64>]) -> Option<f64> {
        let d = mean_distance(model, tracked)?;
        self.add_distance(d);
        Some(d)
    }

    /// Adds one sample by its mean distance (m) over its visible markers.
    /// A non-finite distance is ignored.
    pub fn add_distance(&mut self, mean_distance: f64) {
        if mean_distance.is_finite() {
            self.samples += 1;
            self.sum += mean_distance;
        }
    }

    /// Adds the samples of `other` (an accumulator over other samples).
    pub fn merge(&mut self, other: &TrackingError) {
        self.samples += other.samples;
        self.sum += other.sum;
    }

    /// Number of samples added.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The mean over samples of the per-sample mean distance (m); `None`
    /// without samples.
    pub fn mean_distance(&self) -> Option<f64> {
        (self.samples > 0).then(|| self.sum / self.samples as f64)
    }

    /// Eq. 20 (dimensionless; times 100 for %): [`Self::mean_distance`]
    /// over `l_max` (m). `None` without samples or with `l_max <= 0` (or NaN).
    pub fn error(&self, l_max: f64) -> Option<f64> {
        if l_max.is_nan() || l_max <= 0.0 {
            return None;
        }
        self.mean_distance().map(|d| d / l_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::Actuator;
    use crate::body::Body;
    use crate::path::Path;
    use crate::segment::{PAPER_MAX_PRESSURE, STANDARD_GRAVITY};
    use crate::Features;

    fn seg() -> Segment {
        let body = Body::for_tests();
        let path = Path {
            beta0: 0.0,
            beta1: 0.0,
            radius: 0.015,
            interface_stiffness: None,
            actuator: Some(Actuator {
                coefficients: [0.0, 1e-4, 0.0, 0.0, 0.0],
            }),
            sensor: None,
        };
        Segment::new(
            body,
            &[path],
            Features::ALL,
            STANDARD_GRAVITY,
            PAPER_MAX_PRESSURE,
        )
        .unwrap()
    }

    #[test]
    fn top_point_of_a_pure_bend_follows_the_arc_and_the_cap() {
        // bend about e2 by theta = kappa lambda l: the top frame sits on the arc,
        // the cap extends l_cap along its rotated e3 (eqs. 5 and 18)
        let s = seg();
        let (k, lam) = (6.0, 0.95);
        let q = State::new(k, 0.0, lam, 0.0);
        let th = k * lam * 0.1;
        let c = top_point(&s, &q, [0.0, 0.0]);
        let x = (1.0 - th.cos()) / k + 0.043 * th.sin();
        let z = 0.043 + th.sin() / k + 0.043 * th.cos();
        assert!((c.x - x).abs() < 1e-14 && c.y.abs() < 1e-14 && (c.z - z).abs() < 1e-14);
        // a rim point on +e2 is not moved along e1 by a bend about e2
        let p = top_point(&s, &q, [0.0, 0.015]);
        assert!((p.x - x).abs() < 1e-14 && (p.y - 0.015).abs() < 1e-14);
    }

    #[test]
    fn twist_turns_the_top_about_the_axis() {
        let s = seg();
        let q = State::new(0.0, 0.0, 1.0, 0.3);
        let p = top_point(&s, &q, [0.015, 0.0]);
        assert!((p.x - 0.015 * 0.3f64.cos()).abs() < 1e-15);
        assert!((p.y - 0.015 * 0.3f64.sin()).abs() < 1e-15);
        // half way up the cylinder the twist is half (eqs. 3, 19)
        let m = body_point(&s, &q, 0.05, [0.015, 0.0]);
        assert!((m.y - 0.015 * 0.15f64.sin()).abs() < 1e-15);
        assert!((m.z - (0.043 + 0.05)).abs() < 1e-15);
    }

    #[test]
    fn body_point_at_the_top_is_the_cap_base() {
        let s = seg();
        let q = State::new(3.0, -2.0, 0.97, 0.2);
        let a = body_point(&s, &q, 0.1, [0.01, 0.004]);
        let pose = top_cap_pose(&s, &q);
        let b = pose * Point3::new(0.01, 0.004, -0.043);
        assert!((a - b).norm() < 1e-15);
    }

    #[test]
    fn error_metric_of_eq20() {
        let m = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0)];
        let t = [Point3::new(0.0, 0.003, 0.004), Point3::new(1.0, 0.0, 0.0)];
        // (0.005 + 0) / (2 * 0.05)
        assert!((tracking_error(&m, &t, 0.05).unwrap() - 0.05).abs() < 1e-15);
        assert_eq!(tracking_error(&m, &t, 0.0), None);
        assert_eq!(tracking_error(&[], &t, 1.0), None);
        assert_eq!(tracking_error(&m, &t, f64::NAN), None);
    }

    #[test]
    fn run_error_is_the_mean_of_per_sample_means() {
        // sample 1: two markers 1 mm and 3 mm off (mean 2 mm); sample 2:
        // one marker visible, 8 mm off. Per sample then over samples:
        // (2 + 8) / 2 = 5 mm; pooling the three pairs would give 4 mm.
        let o = Point3::origin();
        let at = |x: f64| Point3::new(x, 0.0, 0.0);
        let mut e = TrackingError::default();
        assert_eq!(e.error(0.1), None);
        assert_eq!(e.add(&[o, o], &[at(1e-3), at(3e-3)]), Some(2e-3));
        assert_eq!(e.add(&[o], &[at(8e-3)]), Some(8e-3));
        assert_eq!(e.add(&[], &[at(1.0)]), None);
        e.add_distance(f64::NAN);
        assert_eq!(e.samples(), 2);
        assert!((e.mean_distance().unwrap() - 5e-3).abs() < 1e-15);
        assert!((e.error(0.05).unwrap() - 0.1).abs() < 1e-14);
        assert_eq!(e.error(0.0), None);
        let mut m = TrackingError::default();
        m.merge(&e);
        m.merge(&e);
        assert_eq!(m.samples(), 4);
        assert!((m.error(0.05).unwrap() - 0.1).abs() < 1e-14);
    }

    #[test]
    fn markers_ring_the_rim() {
        let s = seg();
        for i in 0..8 {
            let [x, y] = rim_marker(&s, i, 8);
            assert!((x.hypot(y) - 0.015).abs() < 1e-15);
        }
        let mut line = [Point3::origin(); 5];
        centerline_points(&s, &State::STRAIGHT, &mut line);
        assert!((line[4].z - 0.143).abs() < 1e-15 && (line[0].z - 0.043).abs() < 1e-15);
    }
}
