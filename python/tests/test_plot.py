"""softskin.plot: every figure renders to PNG."""
import numpy as np
import pytest

pytest.importorskip("matplotlib")

import softskin
from softskin import plot
from matplotlib.figure import Figure


@pytest.fixture(scope="module")
def data(model):
    runs = [softskin.sweep(model, a, steps=8) for a in range(model.n_actuators)]
    c = model.with_features(gravity=False, sensor_forces=False, interface=False, sensor_plasticity=False)
    rng = np.random.default_rng(0)
    tracked = runs[0]["points"] + rng.normal(0, 1e-3, runs[0]["points"].shape)
    model_c = c.top_points(c.mechanics_batch(runs[0]["pressures"]))
    return runs, tracked, model_c


def png(fig, path):
    assert isinstance(fig, Figure)
    fig.savefig(path, format="png", dpi=60)
    assert path.stat().st_size > 1000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_top_view(data, model, tmp_path):
    runs, tracked, model_c = data
    fig = plot.top_view(tracked, {"C/G/F/I": runs[0]["points"], "C": model_c}, radius=model.radius, title="Fig. 9a")
    png(fig, tmp_path / "9a.png")


def test_errors(data, tmp_path):
    runs, tracked, model_c = data
    l_max = 0.067
    e_full = softskin.tracking_error(runs[0]["points"], tracked, l_max)
    e_c = softskin.tracking_error(model_c, tracked, l_max)
    assert e_full.shape == (runs[0]["points"].shape[0],)
    p = runs[0]["pressures"][:, 0]
    png(plot.error_vs_pressure(p, {"C/G/F/I": e_full, "C": e_c}), tmp_path / "9b.png")
    png(plot.error_histogram({"C/G/F/I": e_full, "C": e_c}, bins=10), tmp_path / "9c.png")
    png(
        plot.error_by_combination(
            {"previous": {"Dragon Skin 10": 0.2, "EcoFlex 00-50": 0.25}, "C": {"Dragon Skin 10": 0.1}, "C/G/F/I": {"Dragon Skin 10": 0.08}}
        ),
        tmp_path / "9d.png",
    )
    png(plot.error_by_combination({"C": 0.1, "C/I": 0.07}), tmp_path / "9d-flat.png")


def test_traces_and_controller(model, tmp_path):
    t = np.linspace(0, 2 * np.pi, 25)
    P = np.stack([80e3 + 60e3 * np.clip(np.cos(t), 0, None), 80e3 + 60e3 * np.clip(np.sin(t), 0, None),
                  80e3 + 60e3 * np.clip(-np.cos(t), 0, None), 80e3 + 60e3 * np.clip(-np.sin(t), 0, None)], axis=1)
    S = model.mechanics_batch(P)
    tip = model.top_points(S, [[0.0, 0.0]])[:, 0, :]
    png(plot.traces({"C/G/F/I": tip}, reference=tip + 1e-3, radius=model.radius), tmp_path / "10.png")
    ctl = softskin.Controller(model)
    p_ctl, _, ok = ctl.solve_batch(S, weights=[1, 1, 0, 0])
    fig = plot.controller_pressures({"applied": P, "controller": p_ctl}, along=t, max_pressure=model.max_pressure,
                                    labels={"A": 0.0, "B": np.pi})
    png(fig, tmp_path / "11.png")


def test_ax_argument_and_shape_errors(tmp_path):
    fig = Figure()
    ax = fig.add_subplot()
    assert plot.top_view(np.zeros((3, 2)), ax=ax) is fig
    with pytest.raises(ValueError, match="tracked: expected points"):
        plot.top_view(np.zeros(3))
    with pytest.raises(ValueError, match="errors"):
        plot.error_vs_pressure([1, 2, 3], {"x": [1, 2]})
    with pytest.raises(ValueError, match="pressures"):
        plot.controller_pressures({})
