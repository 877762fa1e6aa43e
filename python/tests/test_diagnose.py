"""softskin.diagnose / softskin.factorial / softskin.plot.diagnosis (issue 6)
on small sweep logs made by ``softskin simulate`` (noise 0.1 mm sensors,
0.2 mm markers): the hidden effect named first, nothing named on a log
whose truth is the model, arrays and log paths agreeing, named errors."""
import json
import subprocess

import numpy as np
import pytest

import softskin

PRESET = "parallel-ecoflex0050"


@pytest.fixture(scope="module")
def full_log(softskin_exe, tmp_path_factory):
    """A sweep simulated from the full preset (the truth is the attached model)."""
    out = tmp_path_factory.mktemp("diagnose") / "full.mcap"
    subprocess.run(
        [softskin_exe, "simulate", "--model", PRESET, "--protocol", "sweep", "--steps", "8",
         "--sensor-noise", "0.1", "--marker-noise", "0.2", "--seed", "3", "-o", str(out)],
        check=True, capture_output=True,
    )
    return out


@pytest.fixture(scope="module")
def no_gravity():
    return softskin.Model.load(PRESET).with_features(gravity=False)


@pytest.fixture(scope="module")
def hidden_g(full_log, no_gravity):
    return softskin.diagnose(full_log, model=no_gravity)


def arrays_of(log):
    L = softskin.read_log(log)
    s, p, m = L["/skin/sensors"], L["/skin/pressures"], L["/mocap/markers"]
    assert np.array_equal(s["time_ns"], p["time_ns"]) and np.array_equal(s["time_ns"], m["time_ns"])
    return L["model"], dict(
        pressures=p["pressures"],
        sensors=np.where(s["valid"], s["lengths"], np.nan),
        markers=m["positions"],
        marker_refs=m["reference"],
        times=s["time"],
    )


def test_hidden_gravity_is_named_first(hidden_g):
    r = hidden_g
    assert r["steps"][0]["effect"] is None
    assert r["steps"][1]["effect"] == "G"
    assert r["named"][0] == "G"
    e0, e1 = r["steps"][0]["held_out_error"], r["steps"][1]["held_out_error"]
    assert e1 < 0.8 * e0
    assert r["model"]["features"]["gravity"] is True
    assert softskin.Model.from_dict(r["model"]).features["gravity"] is True
    assert r["input"]["noise"] == pytest.approx({"marker": 0.2e-3, "sensor": 0.1e-3, "source": r["input"]["noise"]["source"]})
    assert "recorded in the log" in r["input"]["noise"]["source"]
    fitted = {f["name"] for f in r["steps"][1]["fitted"]}
    assert "body.youngs_modulus" in fitted


def test_a_log_whose_truth_is_the_model_names_nothing(full_log):
    r = softskin.diagnose(full_log)
    assert r["named"] == []
    assert len(r["steps"]) == 1
    assert "no effect of the catalog" in r["conclusion"]
    assert r["input"]["model"].startswith("the log's")


def test_effects_restrict_the_candidates(full_log, no_gravity):
    r = softskin.diagnose(full_log, model=no_gravity, effects="torsion, Stiffening")
    tried = {c["effect"] for c in r["steps"][0]["candidates"]}
    faults = {f"sensor {k} {kind}" for k in range(1, 5) for kind in ("offset", "gain", "stuck")}
    assert tried == {"torsion", "stiffening"} | faults
    assert "G" not in r["named"]
    r = softskin.diagnose(full_log, model=no_gravity, effects="torsion", sensor_faults=False)
    assert {c["effect"] for c in r["steps"][0]["candidates"]} == {"torsion"}


def test_a_sensor_offset_is_named_as_the_sensors_fault(full_log):
    """Issue 15: a sensor reading 1 mm long is named as its own fault, with
    its sensor and the fitted offset, and nothing physical is named."""
    model, a = arrays_of(full_log)
    sensors = a["sensors"].copy()
    sensors[:, 2] += 1e-3
    r = softskin.diagnose(model=model, marker_noise=0.2e-3, sensor_noise=0.1e-3, **dict(a, sensors=sensors))
    assert r["named"] == ["sensor 3 offset"], r["conclusion"]
    (f,) = r["faults"]
    assert f["fault"] == {"sensor": 2, "kind": "offset"}
    assert f["value"] == pytest.approx(1e-3, abs=5 * f["std"])
    assert r["conclusion"].startswith("sensor 3 reads 1.0")
    assert r["dead_sensors"] == [] and r["misfit"] < 1.5
    # without the faults no physical effect takes its place: the bar is in
    # units of the misfit the offset leaves
    off = softskin.diagnose(model=model, marker_noise=0.2e-3, sensor_noise=0.1e-3,
                            sensor_faults=False, **dict(a, sensors=sensors))
    assert off["faults"] == [] and off["named"] == [], off["conclusion"]
    assert "x the misfit" in off["conclusion"]


def test_arrays_and_log_agree(full_log, hidden_g, no_gravity):
    _, a = arrays_of(full_log)
    r = softskin.diagnose(model=no_gravity, marker_noise=0.2e-3, sensor_noise=0.1e-3, **a)
    assert r["input"]["log"] is None
    assert len(r["steps"]) == len(hidden_g["steps"])
    assert r["named"] == hidden_g["named"]
    assert r["samples"] == hidden_g["samples"] and r["rows"] == hidden_g["rows"]
    for x, y in zip(r["steps"], hidden_g["steps"]):
        assert x["effect"] == y["effect"]
        assert x["training_error"] == pytest.approx(y["training_error"], rel=1e-9)
        assert x["held_out_error"] == pytest.approx(y["held_out_error"], rel=1e-9)
        assert [f["value"] for f in x["fitted"]] == pytest.approx([f["value"] for f in y["fitted"]], rel=1e-9)
    # default noise without a log: 0.2 mm / 0.1 mm, said so
    d = softskin.diagnose(model=no_gravity, effects=["G"], **a)
    assert "default" in d["input"]["noise"]["source"]
    assert d["named"] == ["G"]


def test_factorial_has_sixteen_rows_all_four_first(full_log):
    f = softskin.factorial(full_log)
    c = f["combinations"]
    assert len(c) == 16
    assert c[0]["name"] == "C/G/F/I" and c[0]["features"] == [True] * 4
    assert len({x["name"] for x in c}) == 16
    held = [x["held_out_error"] for x in c]
    assert held == sorted(held)


def test_bad_inputs_raise_naming_the_argument(full_log, no_gravity, tmp_path):
    model, a = arrays_of(full_log)
    with pytest.raises(ValueError, match='effects: unknown effect "gravity"'):
        softskin.diagnose(full_log, effects=["G", "gravity"])
    with pytest.raises(ValueError, match="log: give a log or arrays"):
        softskin.diagnose(full_log, pressures=a["pressures"])
    with pytest.raises(ValueError, match="log: give a log path"):
        softskin.diagnose()
    with pytest.raises(ValueError, match="model: required"):
        softskin.diagnose(**a)
    for name in ("sensors", "markers", "marker_refs"):
        b = dict(a, **{name: None})
        with pytest.raises(ValueError, match=f"^{name}: required"):
            softskin.diagnose(model=model, **b)
    with pytest.raises(ValueError, match=r"pressures: expected shape \(N, 4\)"):
        softskin.diagnose(model=model, **dict(a, pressures=a["pressures"][:, :3]))
    with pytest.raises(ValueError, match="sensors: expected 36 rows"):
        softskin.diagnose(model=model, **dict(a, sensors=a["sensors"][:-1]))
    with pytest.raises(ValueError, match=r"markers: expected shape \(36, 8, 3\)"):
        softskin.diagnose(model=model, **dict(a, markers=a["markers"][:, :, :2]))
    p = a["pressures"].copy()
    p[5, 1] = np.nan
    with pytest.raises(ValueError, match="pressures: row 5"):
        softskin.diagnose(model=model, **dict(a, pressures=p))
    with pytest.raises(ValueError, match="times: row 1 is earlier"):
        softskin.diagnose(model=model, **dict(a, times=a["times"][::-1]))
    with pytest.raises(ValueError, match="marker_noise: must be finite and > 0"):
        softskin.diagnose(full_log, marker_noise=-1.0)
    with pytest.raises(ValueError, match="folds: must be between 2"):
        softskin.diagnose(full_log, folds=1)
    with pytest.raises(ValueError, match="threshold"):
        softskin.diagnose(full_log, threshold=float("nan"))
    with pytest.raises(ValueError, match="model: expected a softskin.Model"):
        softskin.diagnose(full_log, model=3)
    with pytest.raises(FileNotFoundError, match="model: .*no-such-model"):
        softskin.diagnose(full_log, model="no-such-model")
    d = model.to_dict()
    d["paths"].pop()
    three = softskin.Model.from_dict(d)
    with pytest.raises(ValueError, match="3 actuators"):
        softskin.diagnose(full_log, model=three)
    with pytest.raises(ValueError, match="3 actuators"):
        softskin.factorial(full_log, model=three)
    with pytest.raises(FileNotFoundError, match="log: .*missing.mcap"):
        softskin.diagnose(tmp_path / "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file")
    with pytest.raises(ValueError, match="MCAP"):
        softskin.factorial(junk)


def test_plot_diagnosis_draws_the_steps(hidden_g, tmp_path):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from softskin import plot

    fig = plot.diagnosis(hidden_g, title="hidden G")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["start"] + hidden_g["named"] == ["start", "G"]
    train, held = ax.get_lines()[:2]
    assert train.get_ydata() == pytest.approx([s["training_error"] for s in hidden_g["steps"]])
    assert held.get_ydata() == pytest.approx([s["held_out_error"] for s in hidden_g["steps"]])
    fig.savefig(tmp_path / "d.png", dpi=50)
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"
    # from a report file, into given axes
    path = tmp_path / "r.json"
    path.write_text(json.dumps(hidden_g))
    f2 = Figure()
    ax2 = f2.add_subplot()
    assert plot.diagnosis(path, ax2) is f2
    assert [t.get_text() for t in ax2.get_xticklabels()] == ["start", "G"]
    with pytest.raises(ValueError, match="report"):
        plot.diagnosis({"steps": []})


def test_a_noise_free_log_is_weighted_by_the_default_noise_and_says_so(softskin_exe, tmp_path):
    """Issue 15: a noise-free simulation records zero noise, which cannot
    whiten residuals: the default stands in, with a warning (the one rule
    of the CLI and Python)."""
    out = tmp_path / "exact.mcap"
    subprocess.run(
        [softskin_exe, "simulate", "--model", PRESET, "--protocol", "sweep", "--steps", "6", "-o", str(out)],
        check=True, capture_output=True,
    )
    r = softskin.diagnose(out)
    assert r["input"]["noise"]["marker"] == pytest.approx(0.2e-3)
    assert r["input"]["noise"]["sensor"] == pytest.approx(0.1e-3)
    assert "default" in r["input"]["noise"]["source"]
    (w,) = r["input"]["warnings"]
    assert "records zero noise" in w and "marker_noise / sensor_noise set them" in w
    assert r["named"] == []
