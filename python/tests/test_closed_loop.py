"""softskin.closed_loop: `softskin loop` from Python (issue 16)."""
import numpy as np
import pytest

import softskin


def test_the_closed_loop_beats_a_wrong_model_and_reports_both_runs():
    r = softskin.closed_loop(
        "parallel-dragonskin10",
        protocol="square",
        truth_set=["body.youngs_modulus=259.2e3"],
        duration=3.0,
    )
    n = r["ticks"]
    assert n == 3000 and r["time"].shape == (n,) and r["dt"] == pytest.approx(1e-3)
    assert r["target"].shape == (n, 4) and r["target_tip"].shape == (n, 3)
    for name in ("feedforward", "closed_loop"):
        b = r[name]
        assert b["plant"].shape == (n, 4) and b["estimate"].shape == (n, 4)
        assert b["tip"].shape == (n, 3) and b["pressures"].shape == (n, 4)
        assert b["tick_us"]["max"] >= b["tick_us"]["median"] > 0
        assert b["estimator_failures"] == 0 and b["control_failures"] == 0
        # eq. 20 recomputed from the arrays: the mean distance over l_max
        d = np.linalg.norm(b["tip"] - r["target_tip"], axis=1)
        assert b["tracking_error_percent"] == pytest.approx(100 * d.mean() / r["l_max"], rel=1e-9)
        assert b["worst_error"] == pytest.approx(d.max(), rel=1e-12)
        p = b["pressures"]
        assert np.all(p >= 0) and np.all(p <= softskin.Model.load("parallel-dragonskin10").max_pressure)
    ff, cl = r["feedforward"], r["closed_loop"]
    assert cl["tracking_error_percent"] <= 0.5 * ff["tracking_error_percent"]
    assert cl["command_variation"] <= 1.5 * ff["command_variation"]
    assert r["ratio"] == pytest.approx(cl["tracking_error_percent"] / ff["tracking_error_percent"])


def test_an_exact_model_and_a_model_object(tmp_path):
    m = softskin.Model.load("parallel-ecoflex0050")
    out = tmp_path / "run.mcap"
    r = softskin.closed_loop(m, duration=0.5, output=out)
    assert r["feedforward"]["tracking_error_percent"] < 1e-7
    assert r["closed_loop"]["tracking_error_percent"] < 0.6
    assert r["output"] == str(out)
    log = softskin.read_log(out)
    assert log["/skin/pressures"]["pressures"].shape == (500, 4)
    np.testing.assert_array_equal(log["/truth/state"]["state"], r["closed_loop"]["plant"])
    with pytest.raises(FileExistsError):
        softskin.closed_loop(m, duration=0.5, output=out)
    softskin.closed_loop(m, duration=0.5, output=out, overwrite=True)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"rate": 0.0}, "--rate"),
        ({"duration": float("nan")}, "--duration"),
        ({"rate": 1e6, "duration": 10.0}, "ticks"),
        ({"sensor_noise": -1.0}, "--sensor-noise"),
        ({"time_constant": 0.0}, "time_constant"),
        ({"protocol": "circle"}, "protocol"),
        ({"truth_set": ["features.gravity=true"]}, "changes nothing"),
    ],
)
def test_bad_arguments_are_value_errors(kwargs, word):
    with pytest.raises(ValueError, match=word):
        softskin.closed_loop("parallel-dragonskin10", **kwargs)


def test_a_model_that_is_not_one():
    with pytest.raises(ValueError, match="model"):
        softskin.closed_loop(3.5)
