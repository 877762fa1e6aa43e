"""A chain's log (issue 21; docs/log-format.md, "Chains"): read_log gives the
chain and every segment's truth, replay puts it through the chain
estimator, and the estimator run by hand on the log's rows gives the
replay's states."""

import shutil

import numpy as np
import pytest

import softskin

FIXTURE = "arm2-dragonskin10-sweep.mcap"


def test_read_log_gives_the_chain_and_each_segments_truth(root):
    log = softskin.read_log(root / "fixtures" / "logs" / FIXTURE)
    assert log["complete"] and log["problems"] == []
    assert log["model"] is None
    chain = log["chain"]
    assert isinstance(chain, softskin.Chain)
    assert chain.n_segments == 2 and chain.name == "arm2-dragonskin10"
    n = len(log["/skin/sensors"]["time"])
    assert n == sum(chain.n_actuators) * 11  # each actuator alone, 10 steps
    assert log["/skin/sensors"]["lengths"].shape == (n, 8)  # 4 + 4 sensors, base first
    assert log["/skin/pressures"]["pressures"].shape == (n, 8)
    truth = log["/truth/states"]["states"]
    assert truth.shape == (n, 2, 4)
    assert "/truth/state" not in log
    # the base's first actuator is swept first, alone: the base bends, and
    # the unactuated top segment of the hanging arm bends back towards the
    # vertical under its own weight, less than the base
    first = slice(0, 11)
    assert np.all(log["/skin/pressures"]["pressures"][first, 1:] == 0)
    base, top = truth[10, 0, 0], truth[10, 1, 0]
    assert base > 0 > top and abs(top) < abs(base)


def test_replay_of_a_chain_log_is_the_chain_estimator_on_its_rows(root, tmp_path):
    src = tmp_path / FIXTURE
    shutil.copy(root / "fixtures" / "logs" / FIXTURE, src)
    s = softskin.replay(src, output_dir=tmp_path)
    c = s["samples"]
    assert c["input"] == c["output"] + c["rejected"] == 88 and c["rejected"] == 0
    assert s["chain"]["segments"] == 2
    out = softskin.read_log(tmp_path / "arm2-dragonskin10-sweep.replay.mcap")
    est = [out[f"/softskin/segments/{i}/state"]["state"] for i in range(2)]
    pred = [out[f"/softskin/segments/{i}/predicted"]["state"] for i in range(2)]
    assert est[0].shape == (88, 4) and pred[1].shape == (88, 4)
    truth = out["/truth/states"]["states"]
    # the model is right and the pressures exact: the prediction is the truth
    for i in range(2):
        assert np.allclose(pred[i], truth[:, i], rtol=0, atol=1e-9)
    # the same estimator, run here on the log's rows, gives the same states
    log = softskin.read_log(src)
    e = softskin.ChainEstimator(log["chain"])
    lengths = log["/skin/sensors"]["lengths"]
    pressures = log["/skin/pressures"]["pressures"]
    by_hand = np.array([e.estimate(lengths[k], pressures=pressures[k])["states"] for k in range(88)])
    for i in range(2):
        assert np.allclose(by_hand[:, i], est[i], rtol=0, atol=1e-12)
    # and the summary's per-segment RMS errors are those of these states
    rms = np.sqrt(((by_hand - truth) ** 2).mean(axis=0))
    assert np.allclose(rms, np.array(s["chain"]["estimate_rms_error"]), rtol=1e-9, atol=0)


def test_the_fits_say_a_chains_log_is_not_theirs(root):
    path = root / "fixtures" / "logs" / FIXTURE
    for fit in (softskin.diagnose, softskin.factorial):
        with pytest.raises(ValueError, match=r"a chain's log \(2 segments, arm2-dragonskin10\)"):
            fit(path)
