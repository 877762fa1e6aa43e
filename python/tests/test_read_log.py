"""softskin.read_log: the bundled fixture logs, a replay output, bad files."""
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import find_softskin_bin

import softskin

ROOT = Path(__file__).resolve().parents[2]
LOGS = ROOT / "fixtures" / "logs"


def check_times(d, n):
    t, ns = d["time"], d["time_ns"]
    assert t.shape == ns.shape == (n,)
    assert t.dtype == np.float64 and ns.dtype == np.int64
    assert np.all(np.diff(ns) > 0)
    np.testing.assert_allclose(t, ns * 1e-9)


@pytest.mark.parametrize("name,n,k", [("sweep", 44, 8), ("spiral", None, 1)])
def test_fixture_logs(name, n, k):
    log = softskin.read_log(LOGS / f"parallel-dragonskin10-{name}.mcap")
    assert log["problems"] == [] and log["complete"] is True
    model = log["model"]
    assert isinstance(model, softskin.Model)
    assert log["model_source"] == "log attachment model.toml"
    preset = softskin.Model.load("parallel-dragonskin10")
    assert model.n_sensors == preset.n_sensors and model.n_actuators == preset.n_actuators
    s = log["/skin/sensors"]
    n = n or len(s["time"])
    assert n > 10
    check_times(s, n)
    assert s["lengths"].shape == s["valid"].shape == (n, model.n_sensors)
    assert s["valid"].dtype == np.bool_ and s["valid"].all()
    assert (s["lengths"] > 0).all()
    p = log["/skin/pressures"]
    check_times(p, n)
    assert p["pressures"].shape == (n, model.n_actuators)
    assert (p["pressures"] >= 0).all() and (p["pressures"] <= model.max_pressure * (1 + 1e-12)).all()
    m = log["/mocap/markers"]
    check_times(m, n)
    assert m["positions"].shape == (n, k, 3) and m["reference"].shape == (k, 2)
    t = log["/truth/state"]
    check_times(t, n)
    assert t["state"].shape == (n, 4)
    np.testing.assert_array_equal(t["time_ns"], s["time_ns"])
    assert "/softskin/state" not in log
    assert "softskin.truth" in log["metadata"]
    # the logged lengths are the truth's, plus 0.1 mm of noise
    L = model.sensor_lengths(t["state"], p["pressures"])
    assert np.abs(L - s["lengths"]).max() < 1e-3


def test_path_like_and_str():
    p = LOGS / "twisting-dragonskin10-sweep.mcap"
    a, b = softskin.read_log(p), softskin.read_log(str(p))
    np.testing.assert_array_equal(a["/skin/sensors"]["lengths"], b["/skin/sensors"]["lengths"])
    assert a["model"].name == b["model"].name




def test_replay_output(tmp_path):
    out = tmp_path / "out.mcap"
    subprocess.run(
        [find_softskin_bin(), "replay", str(LOGS / "parallel-dragonskin10-sweep.mcap"), "-o", str(out)],
        check=True, capture_output=True,
    )
    log = softskin.read_log(out)
    assert log["problems"] == [] and log["complete"] is True
    ns = log["model"].n_sensors
    e = log["/softskin/state"]
    n = len(e["time"])
    assert n == 44
    check_times(e, n)
    assert e["state"].shape == (n, 4) and e["covariance"].shape == (n, 4, 4)
    assert e["weights"].shape == e["flagged"].shape == (n, ns)
    assert e["flagged"].dtype == np.bool_ and e["converged"].dtype == np.bool_
    assert e["converged"].all()
    assert np.isfinite(e["marker_error"]).all()
    # the exact-model test: per sample, in [0, 1], 0 on the cold first one;
    # the fixture is the model's own simulation with its pressures logged
    pe = e["exact_model_probability"]
    assert pe.shape == (n,) and np.all((pe >= 0.0) & (pe <= 1.0))
    assert pe[0] == 0.0 and pe[1:].mean() > 0.5, pe
    p = log["/softskin/predicted"]
    assert p["state"].shape == (len(p["time"]), 4)
    assert "softskin.replay" in log["metadata"]
    # the estimate stays near the truth it was simulated from (0.1 mm noise)
    t = log["/truth/state"]["state"]
    assert np.abs(e["state"][:, 2] - t[:, 2]).max() < 0.05


def test_truncated_file_keeps_what_came_before(tmp_path):
    data = (LOGS / "parallel-dragonskin10-spiral.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 6 // 10])
    log = softskin.read_log(cut)
    assert log["complete"] is False
    assert any("unreadable" in p for p in log["problems"])
    whole = softskin.read_log(LOGS / "parallel-dragonskin10-spiral.mcap")
    n = len(log.get("/skin/sensors", {"time": []})["time"])
    assert n < len(whole["/skin/sensors"]["time"])
    if n:
        np.testing.assert_array_equal(log["/skin/sensors"]["lengths"], whole["/skin/sensors"]["lengths"][:n])


def test_missing_file_is_oserror(tmp_path):
    with pytest.raises(FileNotFoundError):
        softskin.read_log(tmp_path / "nope.mcap")
    with pytest.raises(OSError):
        softskin.read_log(tmp_path)  # a directory


def test_not_mcap_is_valueerror(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_text("this is not an MCAP file")
    with pytest.raises(ValueError, match="not a readable MCAP file"):
        softskin.read_log(bad)
    (tmp_path / "empty.mcap").write_bytes(b"")
    with pytest.raises(ValueError):
        softskin.read_log(tmp_path / "empty.mcap")
