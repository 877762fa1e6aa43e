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

/// The error metric of eq. 20:
/// `err = sum_i |p_model,i - p_track,i| / (N_p l_max)` (dimensionless),
/// over the pairs of `model` and `tracked` (`N_p` = number of pairs).
/// Returns `None` when there are no pairs or `l_max <= 0`.
pub fn tracking_error(model: &[Point3<f64>], tracked: &[Point3<f64>], l_max: f64) -> Option<f64> {
    let n = model.len().min(tracked.len());
    if n == 0 || l_max.is_nan() || l_max <= 0.0 {
        return None;
    }
    let sum: f64 = model
        .iter()
        .zip(tracked.iter())
        .map(|(a, b)| (a - b).norm())
        .sum();
    Some(sum / (n as f64 * l_max))
}
