"""softskin.replay (issue 18): one log or many at once, with the GIL released."""
import shutil
import sys
import threading
import time

import pytest

import softskin

FIXTURES = [
    "parallel-dragonskin10-sweep.mcap",
    "parallel-dragonskin10-spiral.mcap",
    "twisting-dragonskin10-sweep.mcap",
]


@pytest.fixture
def logs(root, tmp_path):
    """The fixture logs copied into a fresh folder."""
    out = []
    for name in FIXTURES:
        p = tmp_path / name
        shutil.copy(root / "fixtures" / "logs" / name, p)
        out.append(p)
    return out


def reconciles(s):
    c = s["samples"]
    assert c["input"] == c["output"] + c["rejected"], c
    assert sum(c["rejected_by_reason"].values()) == c["rejected"]
    assert c["output"] > 0


def test_one_log(logs, tmp_path):
    s = softskin.replay(logs[0], output_dir=tmp_path / "new" / "folder")
    assert isinstance(s, dict)
    reconciles(s)
    assert s["complete"] is True and s["error"] is None
    out = tmp_path / "new" / "folder" / "parallel-dragonskin10-sweep.replay.mcap"
    assert s["output"] == str(out) and out.is_file()
    assert s["input"] == str(logs[0])
    # eq. 20 on a 0.1 mm-noise sweep: a few percent at most
    assert 0 < s["markers"]["estimate"]["overall"] < 0.05
    # the output is a log read_log reads back, with an estimate per sample
    back = softskin.read_log(out)
    assert len(back["/softskin/state"]["state"]) == s["samples"]["output"]
    # again: the output exists
    with pytest.raises(FileExistsError, match="--force"):
        softskin.replay(logs[0], output_dir=tmp_path / "new" / "folder")
    again = softskin.replay(logs[0], outputs=out, force=True)
    assert again["samples"] == s["samples"]


def test_a_list_keeps_its_order_and_a_bad_file_fails_alone(logs, tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an MCAP file")
    missing = tmp_path / "missing.mcap"
    paths = [logs[1], junk, logs[0], missing, logs[2]]
    r = softskin.replay(paths, output_dir=tmp_path / "out", threads=2)
    assert isinstance(r, list) and len(r) == 5
    assert [e["input"] for e in r] == [str(p) for p in paths]
    for k in (0, 2, 4):
        reconciles(r[k])
        assert "failed" not in r[k]
    assert r[1]["failed"] is True and r[1]["complete"] is False
    assert "not a readable MCAP file" in r[1]["error"]
    assert isinstance(r[1]["exception"], ValueError)
    assert isinstance(r[3]["exception"], FileNotFoundError)
    assert not (tmp_path / "out" / "junk.replay.mcap").exists()
    # the same counts as one call per file
    single = softskin.replay(logs[1], outputs=tmp_path / "single.mcap")
    assert single["samples"] == r[0]["samples"]
    assert single["markers"] == r[0]["markers"]


def test_the_gil_is_released(root, tmp_path):
    # enough work to last well past the interpreter's switch interval
    paths = []
    for k in range(4):
        p = tmp_path / f"spiral-{k}.mcap"
        shutil.copy(root / "fixtures" / "logs" / "parallel-dragonskin10-spiral.mcap", p)
        paths.append(p)
    stamps = []
    stop = threading.Event()

    def tick():
        # each stamp needs the GIL: none can be taken while a call holds it
        while not stop.is_set():
            stamps.append(time.perf_counter())
            time.sleep(0.0005)

    t = threading.Thread(target=tick)
    t.start()
    try:
        time.sleep(0.05)
        t0 = time.perf_counter()
        r = softskin.replay(paths, output_dir=tmp_path / "out", threads=1)
        t1 = time.perf_counter()
    finally:
        stop.set()
        t.join()
    assert all(not e.get("failed") for e in r)
    T = t1 - t0
    switch = sys.getswitchinterval()
    assert T > 8 * switch, f"the replay took {T:.3f} s: too short to tell"
    # stamps in the middle half of the call: a call that held the GIL
    # would leave none there
    middle = [s for s in stamps if t0 + T / 4 < s < t1 - T / 4]
    assert len(middle) >= 10, f"{len(middle)} ticks in the middle {T / 2:.3f} s of the call"


def test_bad_arguments_name_themselves(logs, tmp_path):
    with pytest.raises(ValueError, match="paths: no input"):
        softskin.replay([])
    with pytest.raises(ValueError, match="paths: expected a path or a list of paths"):
        softskin.replay(42)
    with pytest.raises(ValueError, match="paths: expected"):
        softskin.replay([logs[0], 3.5])
    with pytest.raises(ValueError, match="threads: must be >= 0"):
        softskin.replay(logs[0], threads=-1)
    with pytest.raises(ValueError, match="outputs and output_dir"):
        softskin.replay(logs[0], outputs=tmp_path / "a.mcap", output_dir=tmp_path)
    with pytest.raises(ValueError, match="outputs: 1 outputs for 2 inputs"):
        softskin.replay(logs[:2], outputs=[tmp_path / "a.mcap"])
    with pytest.raises(ValueError, match="compression: unknown compression"):
        softskin.replay(logs[0], compression="gzip")
    with pytest.raises(ValueError, match="start: must be"):
        softskin.replay(logs[0], start=-1.0)
    with pytest.raises(ValueError, match="end: is before start"):
        softskin.replay(logs[0], start=2.0, end=1.0)
    with pytest.raises(ValueError, match="body_rate: must be"):
        softskin.replay(logs[0], body_rate=float("nan"))
    with pytest.raises(ValueError, match="no-such-preset"):
        softskin.replay(logs[0], model="no-such-preset")
    with pytest.raises(FileNotFoundError, match="missing.mcap"):
        softskin.replay(tmp_path / "missing.mcap")
    # two inputs of one name from two folders into one folder: refused, naming both
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a, b = tmp_path / "a" / "x.mcap", tmp_path / "b" / "x.mcap"
    shutil.copy(logs[0], a)
    shutil.copy(logs[2], b)
    with pytest.raises(ValueError) as e:
        softskin.replay([a, b], output_dir=tmp_path / "out")
    assert str(a) in str(e.value) and str(b) in str(e.value)
    assert not (tmp_path / "out").exists()
    # an output that is another input
    with pytest.raises(ValueError, match="is the input"):
        softskin.replay([a, b], outputs=[b, tmp_path / "o.mcap"])
    assert b.read_bytes() == logs[2].read_bytes()


def test_estimator_keys_win_over_the_models_section(logs, tmp_path):
    """replay(estimator={...}, tracking=...): the keys given are the ones
    used (the summary says so, source "option"), they change the
    estimate, the rest stay the model's or the default; tracking=False is
    reported; an unknown key or a bad value is a ValueError naming it,
    before any output is written."""
    base = softskin.replay(logs[0], outputs=tmp_path / "a.mcap")
    s = softskin.replay(
        logs[0],
        outputs=tmp_path / "b.mcap",
        estimator={"sensor_noise": 3e-5, "model_error": [0.2, 0.2, 0.002, 0.01]},
        tracking=False,
    )
    e = s["estimator"]
    assert e["sensor_noise"] == {"source": "option", "value": 3e-5}, e["sensor_noise"]
    assert e["model_error"]["value"] == [0.2, 0.2, 0.002, 0.01]
    assert e["model_error"]["source"] == "option"
    assert e["fault_chi2"] == base["estimator"]["fault_chi2"]
    assert e["tracking"]["value"] is False
    assert s["markers"]["estimate"]["overall"] != base["markers"]["estimate"]["overall"]
    for bad, name in (
        ({"sensor_nose": 1e-4}, "sensor_nose"),
        ({"sensor_noise": -1.0}, "sensor_noise"),
        ({"model_error": [0.1, 0.1]}, "model_error"),
    ):
        out = tmp_path / f"bad-{name}.mcap"
        with pytest.raises(ValueError, match=name):
            softskin.replay(logs[0], outputs=out, estimator=bad)
        assert not out.exists()
