"""A chain's log (issue 21; docs/log-format.md, "Chains"): read_log gives the
chain and every segment's truth, replay puts it through the chain
estimator, and the estimator run by hand on the log's rows gives the
replay's states."""

import shutil
import subprocess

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


def test_factorial_says_a_chains_log_is_not_its_own(root):
    path = root / "fixtures" / "logs" / FIXTURE
    with pytest.raises(
        ValueError,
        match=r"a chain's log \(2 segments, arm2-dragonskin10\): factorial and calibrate .*"
        r"diagnose takes a chain's log",
    ):
        softskin.factorial(path)


def inline_segment(root, preset, edit):
    """A chain file's `[[segments]]` entry holding `preset`'s model file
    inline (every table of the preset moved under `segments.model`), with
    `edit` applied to its text."""
    out = ["[[segments]]", "[segments.model]"]
    for line in (root / "fixtures" / "presets" / f"{preset}.toml").read_text().splitlines():
        head = line.lstrip()
        if head.startswith("[["):
            line = "[[segments.model." + head[2:]
        elif head.startswith("["):
            line = "[segments.model." + head[1:]
        out.append(line)
    return edit("\n".join(out))


def test_diagnose_names_the_effect_a_segment_of_a_chains_log_lacks(root, softskin_exe, tmp_path):
    """arm2-dragonskin10 with its upper segment's gravity off attached, the
    truth with it on (a sweep of 3 steps, 32 samples): diagnose from the
    log's own chain file names `segments[1]: G` first."""
    text = "\n".join([
        'name = "arm2-nogravity1"',
        "[environment]",
        "gravity = [0.0, 0.0, 9.81]",
        "[[segments]]",
        'preset = "parallel-dragonskin10"',
        inline_segment(root, "parallel-dragonskin10",
                       lambda t: t.replace("\ngravity = true", "\ngravity = false")),
    ])
    start = softskin.Chain.from_toml(text)
    assert start.n_segments == 2
    chain_file = tmp_path / "arm2-nogravity1.toml"
    chain_file.write_text(text)
    log = tmp_path / "arm2.mcap"
    subprocess.run(
        [softskin_exe, "simulate", "--model", str(chain_file),
         "--set", "segments[1].model.features.gravity=true", "--protocol", "sweep",
         "--steps", "3", "--sensor-noise", "0.1", "--marker-noise", "0.2", "--seed", "7",
         "-o", str(log)],
        check=True, capture_output=True,
    )
    d = softskin.diagnose(log)
    assert d["named"][0] == "segments[1]: G", d["conclusion"]
    assert d["steps"][0]["effect"] is None and d["steps"][1]["effect"] == "segments[1]: G"
    assert d["steps"][1]["held_out_error"] < 0.6 * d["steps"][0]["held_out_error"]
    assert d["samples"] == 32
    names = [f["name"] for f in d["steps"][0]["fitted"]]
    assert "segments[1].model.body.youngs_modulus" in names, names
    # the final model: the chain file, gravity on in both segments
    assert [s["model"]["features"]["gravity"] for s in d["model"]["segments"]] == [True, True]
    assert d["input"]["model"].startswith("the log's")
    # model= a softskin.Chain (here the truth): nothing of those tried is missing
    d2 = softskin.diagnose(log, model=softskin.Chain.load("arm2-dragonskin10"),
                           effects=["G"], sensor_faults=False)
    assert d2["named"] == [] and d2["input"]["model"] == 'softskin.Chain "arm2-dragonskin10"'
    # a segment's model for an arm's log: named sizes
    with pytest.raises(ValueError, match="actuators"):
        softskin.diagnose(log, model="parallel-dragonskin10")
