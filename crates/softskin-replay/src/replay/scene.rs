//! The replay's 3-D view: the estimated and predicted bodies as line strips
//! (points of seed 000 eq. 19) and the tracked markers as spheres, as one
//! `foxglove.SceneUpdate`.

use crate::schema::*;
use nalgebra::Point3;
use softskin_core::chain::Chain;
use softskin_core::kinematics::{body_frame, top_cap_pose};
use softskin_core::{Segment, State, MAX_PATHS};

const BODY_POINTS: usize = 11;

fn line(
    points: Vec<fox::Point3>,
    color: fox::Color,
    thickness: f64,
    kind: fox::line_primitive::Type,
) -> fox::LinePrimitive {
    fox::LinePrimitive {
        r#type: kind as i32,
        pose: Some(identity_pose()),
        thickness,
        scale_invariant: false,
        points,
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn body_lines(
    seg: &Segment,
    q: &State,
    center: fox::Color,
    skin: fox::Color,
) -> Vec<fox::LinePrimitive> {
    use fox::line_primitive::Type;
    let l = seg.body().length;
    let s_at = |i: usize| l * i as f64 / (BODY_POINTS - 1) as f64;
    let np = seg.n_paths();
    let mut lines = Vec::with_capacity(1 + np + 1);
    let mut center_pts = Vec::with_capacity(BODY_POINTS);
    let mut skin_pts: [Vec<fox::Point3>; MAX_PATHS] = Default::default();
    // one frame per station, shared by the centerline and every path: the
    // points of `body_point` (eq. 19) without building the frame 1 + n times
    for i in 0..BODY_POINTS {
        let s = s_at(i);
        let frame = body_frame(seg, q, s);
        center_pts.push(point3(&(frame * Point3::origin())));
        for (p, pts) in seg.paths().zip(skin_pts.iter_mut()) {
            let a = p.azimuth(s);
            let (sn, cs) = a.sin_cos();
            pts.push(point3(
                &(frame * Point3::new(p.radius * cs, p.radius * sn, 0.0)),
            ));
        }
    }
    lines.push(line(center_pts, center, 0.002, Type::LineStrip));
    for pts in skin_pts.into_iter().take(np) {
        lines.push(line(pts, skin, 0.001, Type::LineStrip));
    }
    // the top cap's rim
    let pose = top_cap_pose(seg, q);
    let r = seg.body().radius;
    let rim: Vec<fox::Point3> = (0..16)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / 16.0;
            point3(&(pose * Point3::new(r * a.cos(), r * a.sin(), 0.0)))
        })
        .collect();
    lines.push(line(rim, center, 0.001, Type::LineLoop));
    lines
}

fn entity(
    ts: Time,
    id: &str,
    lines: Vec<fox::LinePrimitive>,
    spheres: Vec<fox::SpherePrimitive>,
) -> fox::SceneEntity {
    fox::SceneEntity {
        timestamp: Some(ts.into()),
        frame_id: FRAME_MOUNT.into(),
        id: id.into(),
        // zero: until replaced
        lifetime: Some(fox::Duration::default()),
        frame_locked: false,
        spheres,
        lines,
        ..Default::default()
    }
}

/// The scene's colours (RGBA, each in [0, 1]).
const BLUE: fox::Color = fox::Color {
    r: 0.1,
    g: 0.4,
    b: 0.9,
    a: 1.0,
};
const ORANGE: fox::Color = fox::Color {
    r: 0.95,
    g: 0.55,
    b: 0.1,
    a: 1.0,
};
const GREY: fox::Color = fox::Color {
    r: 0.6,
    g: 0.6,
    b: 0.6,
    a: 0.6,
};
const GREEN: fox::Color = fox::Color {
    r: 0.1,
    g: 0.8,
    b: 0.2,
    a: 1.0,
};

pub(super) fn scene(
    seg: &Segment,
    ts: Time,
    q: &State,
    pred: Option<&State>,
    markers: Option<&MarkersMsg>,
) -> fox::SceneUpdate {
    let mut entities = vec![entity(
        ts,
        "estimate",
        body_lines(seg, q, BLUE, ORANGE),
        Vec::new(),
    )];
    if let Some(p) = pred {
        entities.push(entity(
            ts,
            "predicted",
            body_lines(seg, p, GREY, GREY),
            Vec::new(),
        ));
    }
    entities.extend(markers.map(|m| tracked(ts, m)));
    fox::SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// A chain's 3-D view: each segment's body as a segment's (entities
/// `estimate/i`, `predicted/i`), its lines posed at the segment's mount in
/// the chain's base frame ([`Chain::mount_pose`], the composition of the
/// segments below), and the tracked markers.
pub(super) fn chain_scene(
    chain: &Chain,
    ts: Time,
    q: &[State],
    pred: Option<&[State]>,
    markers: Option<&MarkersMsg>,
) -> fox::SceneUpdate {
    let mut entities = Vec::with_capacity(2 * chain.len() + 1);
    let mut bodies = |states: &[State], name: &str, center, skin| {
        for (i, (link, qi)) in chain.links().iter().zip(states.iter()).enumerate() {
            let mount = pose(&chain.mount_pose(states, i));
            let mut lines = body_lines(&link.segment, qi, center, skin);
            for l in &mut lines {
                l.pose = Some(mount);
            }
            entities.push(entity(ts, &format!("{name}/{i}"), lines, Vec::new()));
        }
    };
    bodies(q, "estimate", BLUE, ORANGE);
    if let Some(p) = pred {
        bodies(p, "predicted", GREY, GREY);
    }
    entities.extend(markers.map(|m| tracked(ts, m)));
    fox::SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// The tracked markers as spheres (entity `tracked`).
fn tracked(ts: Time, m: &MarkersMsg) -> fox::SceneEntity {
    let spheres = m
        .positions
        .iter()
        .flatten()
        .map(|p| fox::SpherePrimitive {
            pose: Some(fox::Pose {
                position: Some(fox::Vector3 {
                    x: p[0],
                    y: p[1],
                    z: p[2],
                }),
                orientation: Some(IDENTITY_ROTATION),
            }),
            size: Some(fox::Vector3 {
                x: 0.003,
                y: 0.003,
                z: 0.003,
            }),
            color: Some(GREEN),
        })
        .collect();
    entity(ts, "tracked", Vec::new(), spheres)
}

#[cfg(test)]
mod tests {
    use super::*;
    use softskin_core::kinematics::body_point;

    /// The scene's point is eq. 19's to 1e-12 m (the frame is built once
    /// per station, not once per point).
    fn close(a: &fox::Point3, b: &Point3<f64>) {
        let d = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2) + (a.z - b.z).powi(2)).sqrt();
        assert!(d < 1e-12, "{a:?} vs {b}");
    }

    #[test]
    fn body_lines_are_the_points_of_eq_19() {
        let model = softskin_model::load("twisting-dragonskin10").unwrap();
        let seg = model.to_segment().unwrap();
        let q = State::new(7.0, -3.0, 0.97, 0.4);
        let lines = body_lines(&seg, &q, BLUE, BLUE);
        assert_eq!(lines.len(), seg.n_paths() + 2);
        let l = seg.body().length;
        for i in 0..BODY_POINTS {
            let s = l * i as f64 / (BODY_POINTS - 1) as f64;
            close(&lines[0].points[i], &body_point(&seg, &q, s, [0.0, 0.0]));
            for (k, p) in seg.paths().enumerate() {
                let a = p.azimuth(s);
                let xy = [p.radius * a.cos(), p.radius * a.sin()];
                close(&lines[1 + k].points[i], &body_point(&seg, &q, s, xy));
            }
        }
    }
}
