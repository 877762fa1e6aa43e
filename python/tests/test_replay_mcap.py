"""`softskin replay` output read back with the Python `mcap` package
(issue 4): channels, schemas, encodings and message counts; the
`foxglove.*` outputs and the `softskin.Estimate` / `softskin.Prediction`
ones are protobuf (issue 18), decoded here from the schema the file
carries by `mcap-protobuf-support`'s decoder.

Needs the `softskin` binary: $SOFTSKIN_BIN, or target/release/softskin
(built here with cargo when missing), and `pip install mcap
mcap-protobuf-support`.
"""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import softskin
from conftest import find_softskin_bin

mcap_reader = pytest.importorskip("mcap.reader")
mcap_protobuf = pytest.importorskip("mcap_protobuf.decoder")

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


JSON = ("jsonschema", "json")
PROTOBUF = ("protobuf", "protobuf")
EXPECTED = {
    # topic: (schema name, (schema encoding, message encoding), messages)
    "/skin/sensors": ("softskin.SensorLengths", JSON, 44),
    "/skin/pressures": ("softskin.Pressures", JSON, 44),
    "/mocap/markers": ("softskin.Markers", JSON, 44),
    "/truth/state": ("softskin.State", JSON, 44),
    "/softskin/state": ("softskin.Estimate", PROTOBUF, 44),
    "/softskin/predicted": ("softskin.Prediction", PROTOBUF, 44),
    "/softskin/tip": ("foxglove.PoseInFrame", PROTOBUF, 44),
    "/tf": ("foxglove.FrameTransforms", PROTOBUF, 44),
    # 30 Hz log, 30 Hz scene updates
    "/softskin/body": ("foxglove.SceneUpdate", PROTOBUF, 44),
}


def test_channels_schemas_and_counts(replayed):
    out, summary = replayed
    with open(out, "rb") as f:
        reader = mcap_reader.make_reader(f)
        s = reader.get_summary()
        assert s is not None and s.statistics is not None
        by_topic = {c.topic: c for c in s.channels.values()}
        for topic, (schema, encodings, count) in EXPECTED.items():
            ch = by_topic[topic]
            sc = s.schemas[ch.schema_id]
            assert (sc.name, (sc.encoding, ch.message_encoding)) == (schema, encodings)
            if encodings == JSON:
                assert json.loads(sc.data)["title"] == schema
            assert s.statistics.channel_message_counts[ch.id] == count, topic
        counts = {}
        for _schema, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.message_encoding == "json":
                json.loads(message.data)
        for topic, (_schema, _encodings, count) in EXPECTED.items():
            assert counts[topic] == count, topic
        names = [m.name for m in reader.iter_metadata()]
        assert "softskin.replay" in names and "softskin.truth" in names
        assert [a.name for a in reader.iter_attachments()] == ["model.toml"]
    samples = summary["samples"]
    assert samples["input"] == samples["output"] + samples["rejected"] == 44
    assert summary["complete"] is True


def unit(q):
    return abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1.0) < 1e-9


def test_foxglove_messages_decode_from_their_protobuf_schemas(replayed):
    """Every foxglove.* message decoded by mcap-protobuf-support from the
    FileDescriptorSet in the file (the Foxglove SDK's schemas), with what
    Foxglove needs: frame ids, timestamps equal to the log times, unit
    quaternions, colours in [0, 1]."""
    out, _ = replayed
    with open(out, "rb") as f:
        reader = mcap_reader.make_reader(
            f, decoder_factories=[mcap_protobuf.DecoderFactory()]
        )
        seen = {}
        for schema, channel, message, m in reader.iter_decoded_messages(
            topics=["/softskin/tip", "/tf", "/softskin/body"]
        ):
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
            assert type(m).DESCRIPTOR.full_name == schema.name
            if channel.topic == "/softskin/tip":
                stamps = [m.timestamp]
                assert m.frame_id == "softskin/mount"
                assert unit(m.pose.orientation)
                assert 0.05 < m.pose.position.z < 0.3
            elif channel.topic == "/tf":
                stamps = [t.timestamp for t in m.transforms]
                assert [t.child_frame_id for t in m.transforms] == [
                    "softskin/top_cap", "softskin/top_cap_predicted"]
                for t in m.transforms:
                    assert t.parent_frame_id == "softskin/mount"
                    assert unit(t.rotation)
            else:
                stamps = [e.timestamp for e in m.entities]
                assert [e.id for e in m.entities][:2] == ["estimate", "predicted"]
                e = m.entities[0]
                assert e.frame_id == "softskin/mount"
                # centerline, 4 paths, rim; LINE_STRIP (0) and the rim LINE_LOOP (1)
                assert [line.type for line in e.lines] == [0, 0, 0, 0, 0, 1]
                assert len(e.lines[0].points) == 11
                for line in e.lines:
                    assert unit(line.pose.orientation)
                    c = line.color
                    assert all(0.0 <= x <= 1.0 for x in (c.r, c.g, c.b, c.a))
            for ts in stamps:
                assert ts.seconds * 10**9 + ts.nanos == message.log_time
        assert seen == {"/softskin/tip": 44, "/tf": 44, "/softskin/body": 44}


def test_softskin_outputs_decode_from_their_protobuf_schemas(replayed):
    """softskin.Estimate and softskin.Prediction decoded from the file's own
    FileDescriptorSet alone, and equal to what ``softskin.read_log`` reads
    (the Rust types): the descriptor is the encoding's."""
    out, _ = replayed
    log = softskin.read_log(out)
    est, pred = log["/softskin/state"], log["/softskin/predicted"]
    with open(out, "rb") as f:
        reader = mcap_reader.make_reader(
            f, decoder_factories=[mcap_protobuf.DecoderFactory()]
        )
        i = j = 0
        for schema, channel, message, m in reader.iter_decoded_messages(
            topics=["/softskin/state", "/softskin/predicted"]
        ):
            assert type(m).DESCRIPTOR.full_name == schema.name
            assert m.timestamp.seconds * 10**9 + m.timestamp.nanos == message.log_time
            # `lambda` is a Python keyword: the field is read by name
            state = [m.state.kx, m.state.ky, getattr(m.state, "lambda"), m.state.alpha_max]
            if channel.topic == "/softskin/state":
                assert est["time_ns"][i] == message.log_time
                np.testing.assert_array_equal(state, est["state"][i])
                np.testing.assert_array_equal(
                    np.array(m.covariance).reshape(4, 4), est["covariance"][i])
                np.testing.assert_array_equal(m.weights, est["weights"][i])
                np.testing.assert_array_equal(m.flagged, est["flagged"][i])
                np.testing.assert_array_equal(m.residuals, est["residuals"][i])
                assert m.solver.converged and m.solver.iterations >= 0
                assert m.solver.status
                assert len(m.std) == 4 and m.data_rank <= 4
                np.testing.assert_array_equal(m.marker_error, est["marker_error"][i])
                assert 0.0 <= m.exact_model_probability <= 1.0
                np.testing.assert_array_equal(
                    m.exact_model_probability, est["exact_model_probability"][i])
                i += 1
            else:
                np.testing.assert_array_equal(state, pred["state"][j])
                np.testing.assert_array_equal(m.pressures, pred["pressures"][j])
                j += 1
        assert (i, j) == (44, 44)


def test_protobuf_inputs_decode_from_their_schemas(tmp_path):
    """`softskin simulate --encoding protobuf`: the four input topics as
    protobuf, decoded by mcap-protobuf-support from the file's own
    FileDescriptorSet, equal to what ``softskin.read_log`` reads; the same
    columns as the JSON log of the same seed."""
    exe = find_softskin_bin()
    logs = {}
    for encoding in ("json", "protobuf"):
        logs[encoding] = tmp_path / f"{encoding}.mcap"
        subprocess.run(
            [exe, "simulate", "--protocol", "spiral", "--samples", "50", "--noise", "0.1",
             "--encoding", encoding, "-o", str(logs[encoding])],
            check=True, capture_output=True,
        )
    log = softskin.read_log(logs["protobuf"])
    twin = softskin.read_log(logs["json"])
    for topic in ("/skin/sensors", "/skin/pressures", "/mocap/markers", "/truth/state"):
        for key, value in log[topic].items():
            np.testing.assert_array_equal(value, twin[topic][key], err_msg=f"{topic} {key}")
    names = {
        "/skin/sensors": "softskin.SensorLengths",
        "/skin/pressures": "softskin.Pressures",
        "/mocap/markers": "softskin.Markers",
        "/truth/state": "softskin.TruthState",
    }
    seen = {}
    with open(logs["protobuf"], "rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[mcap_protobuf.DecoderFactory()])
        for schema, channel, message, m in reader.iter_decoded_messages():
            i = seen.get(channel.topic, 0)
            seen[channel.topic] = i + 1
            assert schema.name == names[channel.topic]
            assert channel.message_encoding == "protobuf"
            assert m.timestamp.seconds * 10**9 + m.timestamp.nanos == message.log_time
            if channel.topic == "/skin/sensors":
                np.testing.assert_array_equal(m.lengths, log[channel.topic]["lengths"][i])
            elif channel.topic == "/skin/pressures":
                np.testing.assert_array_equal(m.pressures, log[channel.topic]["pressures"][i])
            elif channel.topic == "/mocap/markers":
                assert m.frame_id == "softskin/mount"
                np.testing.assert_array_equal(
                    np.array(m.positions).reshape(-1, 3), log[channel.topic]["positions"][i])
            else:
                q = [m.state.kx, m.state.ky, getattr(m.state, "lambda"), m.state.alpha_max]
                np.testing.assert_array_equal(q, log[channel.topic]["state"][i])
    assert seen == {topic: 50 for topic in names}
