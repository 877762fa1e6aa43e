//! The replay's `foxglove.*` outputs (issue 18): protobuf with the
//! `foxglove` crate's schemas, every message decoded with the crate's types
//! and held to what Foxglove needs (frame ids, timestamps, unit
//! quaternions, colours in [0, 1], known enum values).

use foxglove::{Decode, Encode};
use softskin_replay::reader::{Event, LogReader, RawMessage};
use softskin_replay::replay::{replay, ReplaySettings};
use softskin_replay::schema::fox;
use softskin_replay::schema::*;
use softskin_replay::Overwrite;
use std::collections::HashMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read_all(path: &Path) -> HashMap<String, Vec<RawMessage>> {
    let mut out: HashMap<String, Vec<RawMessage>> = HashMap::new();
    for e in LogReader::new(BufReader::new(File::open(path).unwrap())) {
        match e.unwrap() {
            Event::Message(m) => out.entry(m.channel.topic.clone()).or_default().push(m),
            Event::BadChunk { error, .. } | Event::BadRecord { error, .. } => panic!("{error}"),
            _ => {}
        }
    }
    out
}

/// The channel has the crate's schema of `T` (name, encoding, bytes) and
/// its message encoding; every message decodes as `T`.
fn decoded<T: Encode + Decode>(msgs: &[RawMessage], name: &str) -> Vec<(u64, T)> {
    let want = T::get_schema().unwrap();
    assert!(!msgs.is_empty(), "{name}: no messages");
    msgs.iter()
        .map(|m| {
            let s = m.channel.schema.as_ref().expect("a schema");
            assert_eq!(s.name, name);
            assert_eq!(s.encoding, "protobuf", "{name}");
            assert_eq!(s.data, &*want.data, "{name}: the crate's FileDescriptorSet");
            assert_eq!(m.channel.message_encoding, "protobuf", "{name}");
            let v = T::decode(&m.data[..]).unwrap_or_else(|e| panic!("{name}: {e}"));
            (m.log_time, v)
        })
        .collect()
}

fn stamp(t: &Option<fox::Timestamp>, log_time: u64, what: &str) {
    let t = t.as_ref().unwrap_or_else(|| panic!("{what}: no timestamp"));
    assert!(t.nsec() < 1_000_000_000, "{what}");
    assert_eq!(
        t.total_nanos(),
        log_time,
        "{what}: timestamp is the log time"
    );
}

fn unit(q: &Option<fox::Quaternion>, what: &str) {
    let q = q
        .as_ref()
        .unwrap_or_else(|| panic!("{what}: no orientation"));
    let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    assert!((n - 1.0).abs() < 1e-9, "{what}: |q| = {n}");
}

fn finite3(v: &Option<fox::Vector3>, what: &str) {
    let v = v.as_ref().unwrap_or_else(|| panic!("{what}: no vector"));
    assert!(
        v.x.is_finite() && v.y.is_finite() && v.z.is_finite(),
        "{what}"
    );
}

fn pose(p: &Option<fox::Pose>, what: &str) {
    let p = p.as_ref().unwrap_or_else(|| panic!("{what}: no pose"));
    finite3(&p.position, what);
    unit(&p.orientation, what);
}

fn colour(c: &Option<fox::Color>, what: &str) {
    let c = c.as_ref().unwrap_or_else(|| panic!("{what}: no colour"));
    for x in [c.r, c.g, c.b, c.a] {
        assert!((0.0..=1.0).contains(&x), "{what}: colour {c:?}");
    }
}

#[test]
fn every_foxglove_message_decodes_with_the_crates_types_and_holds() {
    let dir = std::env::temp_dir().join(format!("softskin-fox-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // the spiral has markers (spheres); a scene and /tf every sample; cut
    // at 70 % so that /softskin/log has the error line too
    let bytes =
        std::fs::read(root().join("fixtures/logs/parallel-dragonskin10-spiral.mcap")).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 7 / 10]).unwrap();
    let out = dir.join("out.mcap");
    let opts = ReplaySettings {
        body_rate: 0.0,
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let s = replay(&cut, &out, &opts, &mut |_| {}, &mut |_| {}).unwrap();
    assert!(!s.complete);
    let msgs = read_all(&out);
    let n = s.samples.output as usize;
    assert!(n > 10, "{n}");

    let tips = decoded::<fox::PoseInFrame>(&msgs[TOPIC_TIP], SCHEMA_POSE_IN_FRAME);
    assert_eq!(tips.len(), n);
    for (t, m) in &tips {
        stamp(&m.timestamp, *t, "tip");
        assert_eq!(m.frame_id, FRAME_MOUNT);
        pose(&m.pose, "tip");
        // the top cap is above the mount, within the body's length
        let z = m.pose.unwrap().position.unwrap().z;
        assert!(z > 0.05 && z < 0.3, "tip z = {z} m");
    }

    let tfs = decoded::<fox::FrameTransforms>(&msgs[TOPIC_TF], SCHEMA_FRAME_TRANSFORMS);
    assert_eq!(tfs.len(), n);
    for (t, m) in &tfs {
        let children: Vec<&str> = m
            .transforms
            .iter()
            .map(|x| x.child_frame_id.as_str())
            .collect();
        assert_eq!(children, [FRAME_TOP_CAP, FRAME_TOP_CAP_PREDICTED]);
        for x in &m.transforms {
            stamp(&x.timestamp, *t, "tf");
            assert_eq!(x.parent_frame_id, FRAME_MOUNT);
            finite3(&x.translation, "tf");
            unit(&x.rotation, "tf");
        }
    }
    // the estimate's transform is the tip pose
    assert_eq!(
        tfs[3].1.transforms[0].translation,
        tips[3].1.pose.unwrap().position
    );

    let scenes = decoded::<fox::SceneUpdate>(&msgs[TOPIC_BODY], SCHEMA_SCENE_UPDATE);
    assert_eq!(scenes.len(), n);
    let mut spheres = 0;
    for (t, m) in &scenes {
        let ids: Vec<&str> = m.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(&ids[..2], ["estimate", "predicted"]);
        for e in &m.entities {
            stamp(&e.timestamp, *t, "entity");
            assert_eq!(e.frame_id, FRAME_MOUNT);
            assert_eq!(e.lifetime, Some(fox::Duration::default()), "until replaced");
            for l in &e.lines {
                assert!(
                    fox::line_primitive::Type::try_from(l.r#type).is_ok(),
                    "line type {}",
                    l.r#type
                );
                pose(&l.pose, "line");
                colour(&l.color, "line");
                assert!(l.thickness > 0.0 && l.thickness < 0.01);
                assert!(l.points.len() >= 11);
                for p in &l.points {
                    assert!(p.x.is_finite() && p.y.is_finite() && p.z.is_finite());
                    assert!(
                        p.x.abs() < 1.0 && p.y.abs() < 1.0 && p.z.abs() < 1.0,
                        "{p:?} m"
                    );
                }
            }
            for sp in &e.spheres {
                pose(&sp.pose, "sphere");
                colour(&sp.color, "sphere");
                finite3(&sp.size, "sphere");
                spheres += 1;
            }
        }
        // centerline, 4 paths, rim
        assert_eq!(m.entities[0].lines.len(), 1 + 4 + 1);
    }
    assert!(spheres > 0, "the tracked markers are drawn");

    let logs = decoded::<fox::Log>(&msgs[TOPIC_LOG], SCHEMA_LOG);
    for (t, m) in &logs {
        stamp(&m.timestamp, *t, "log");
        assert!(
            fox::log::Level::try_from(m.level).is_ok(),
            "level {}",
            m.level
        );
        assert_eq!(m.name, "softskin replay");
    }
    // where the input ended, said on /softskin/log as an error
    let (_, last) = logs.last().expect("a log line");
    assert_eq!(last.level, fox::log::Level::Error as i32);
    assert!(
        last.message.contains("unreadable") && last.message.contains("cut.mcap"),
        "{last:?}"
    );
    assert_eq!(logs.len() as u64, s.diagnostics + 1);
    let _ = std::fs::remove_dir_all(&dir);
}
