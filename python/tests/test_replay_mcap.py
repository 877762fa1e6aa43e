"""`softskin replay` output read back with the Python `mcap` package
(issue 4): channels, schemas, encodings and message counts.

Needs the `softskin` binary: $SOFTSKIN_BIN, or target/release/softskin
(built here with cargo when missing), and `pip install mcap`.
"""

import json
import subprocess
from pathlib import Path

import pytest
from conftest import find_softskin_bin

mcap_reader = pytest.importorskip("mcap.reader")

ROOT = Path(__file__).resolve().parents[2]




@pytest.fixture(scope="module")
def replayed(tmp_path_factory):
    d = tmp_path_factory.mktemp("replay")
    log, out = d / "sweep.mcap", d / "out.mcap"
    exe = find_softskin_bin()
    subprocess.run(
        [exe, "simulate", "--model", "parallel-dragonskin10", "--protocol", "sweep",
         "--noise", "0.1", "-o", str(log)],
        check=True, capture_output=True,
    )
    r = subprocess.run(
        [exe, "replay", str(log), "-o", str(out), "--json"],
        check=True, capture_output=True, text=True,
    )
    return out, json.loads(r.stdout)


EXPECTED = {
    # topic: (schema name, messages)
    "/skin/sensors": ("softskin.SensorLengths", 44),
    "/skin/pressures": ("softskin.Pressures", 44),
    "/mocap/markers": ("softskin.Markers", 44),
    "/truth/state": ("softskin.State", 44),
    "/softskin/state": ("softskin.Estimate", 44),
    "/softskin/predicted": ("softskin.Prediction", 44),
    "/softskin/tip": ("foxglove.PoseInFrame", 44),
    "/tf": ("foxglove.FrameTransforms", 44),
    "/softskin/body": ("foxglove.SceneUpdate", 44),  # 30 Hz log, 30 Hz scene updates
}


def test_channels_schemas_and_counts(replayed):
    out, summary = replayed
    with open(out, "rb") as f:
        reader = mcap_reader.make_reader(f)
        s = reader.get_summary()
        assert s is not None and s.statistics is not None
        by_topic = {c.topic: c for c in s.channels.values()}
        for topic, (schema, count) in EXPECTED.items():
            ch = by_topic[topic]
            sc = s.schemas[ch.schema_id]
            assert (sc.name, sc.encoding, ch.message_encoding) == (schema, "jsonschema", "json")
            assert json.loads(sc.data)["title"] == schema
            assert s.statistics.channel_message_counts[ch.id] == count, topic
        counts = {}
        for _schema, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            json.loads(message.data)
        for topic, (_schema, count) in EXPECTED.items():
            assert counts[topic] == count, topic
        names = [m.name for m in reader.iter_metadata()]
        assert "softskin.replay" in names and "softskin.truth" in names
        assert [a.name for a in reader.iter_attachments()] == ["model.toml"]
    samples = summary["samples"]
    assert samples["input"] == samples["output"] + samples["rejected"] == 44
    assert summary["complete"] is True


def test_foxglove_field_names(replayed):
    out, _ = replayed
    with open(out, "rb") as f:
        reader = mcap_reader.make_reader(f)
        seen = set()
        for _schema, channel, message in reader.iter_messages(
            topics=["/softskin/tip", "/tf", "/softskin/body"]
        ):
            if channel.topic in seen:
                continue
            seen.add(channel.topic)
            m = json.loads(message.data)
            if channel.topic == "/softskin/tip":
                assert set(m) >= {"timestamp", "frame_id", "pose"}
                assert set(m["pose"]["orientation"]) == {"x", "y", "z", "w"}
                assert set(m["timestamp"]) == {"sec", "nsec"}
            elif channel.topic == "/tf":
                t = m["transforms"][0]
                assert set(t) == {"timestamp", "parent_frame_id", "child_frame_id",
                                  "translation", "rotation"}
            else:
                e = m["entities"][0]
                assert {"timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata",
                        "arrows", "cubes", "spheres", "cylinders", "lines", "triangles",
                        "texts", "models"} <= set(e)
                line = e["lines"][0]
                assert set(line) == {"type", "pose", "thickness", "scale_invariant", "points",
                                     "color", "colors", "indices"}
                assert line["type"] == 0 and len(line["points"]) == 11
        assert seen == {"/softskin/tip", "/tf", "/softskin/body"}
