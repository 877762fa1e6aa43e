"""softskin.plot: every figure renders to PNG, with the titles, units and
legends a reader of seed 000 expects, and the paper's reported values drawn
(l_max, Fig. 9b's 10 % and 90 kPa, the error levels of Figs. 9c / 14c,
Fig. 11's pressure limit and force threshold) from softskin.paper's tables."""
import numpy as np
import pytest

pytest.importorskip("matplotlib")

import softskin
from softskin import paper, plot
from matplotlib.figure import Figure


def l_max_mm(preset):
    t = paper.load("seed000_max_travel")
    return float(t["max_travel"][list(t["preset"]).index(preset)])


REPORTED = paper.quantities("seed000_reported")
LIMITS = paper.quantities("seed000_pressure_limit")


@pytest.fixture(scope="module")
def data(model):
    runs = [softskin.sweep(model, a, steps=8) for a in range(model.n_actuators)]
    c = model.with_features(gravity=False, sensor_forces=False, interface=False, sensor_plasticity=False)
    rng = np.random.default_rng(0)
    tracked = [r["points"] + rng.normal(0, 1e-3, r["points"].shape) for r in runs]
    model_c = [c.top_points(c.mechanics_batch(r["pressures"])) for r in runs]
    return runs, tracked, model_c


def png(fig, path):
    assert isinstance(fig, Figure)
    fig.savefig(path, format="png", dpi=60)
    assert path.stat().st_size > 1000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def labels(fig):
    """Every legend entry of the figure (axes' and figure's legends)."""
    out = []
    for leg in [ax.get_legend() for ax in fig.axes] + list(fig.legends):
        if leg is not None:
            out += [t.get_text() for t in leg.get_texts()]
    return out


def paper_labels(fig):
    return [s for s in labels(fig) if s.startswith("paper:")]


def const(values):
    v = np.asarray(values, dtype=float)
    return float(v[0]) if v.size and np.allclose(v, v[0]) else None


def hlines(ax, value):
    """Lines at y = value across the axes (axhline), labelled."""
    return [ln for ln in ax.get_lines() if const(ln.get_ydata()) == pytest.approx(value)
            and const(ln.get_xdata()) is None and not ln.get_label().startswith("_")]


def vlines(ax, value):
    return [ln for ln in ax.get_lines() if const(ln.get_xdata()) == pytest.approx(value)
            and const(ln.get_ydata()) is None and not ln.get_label().startswith("_")]


def scale_bars(ax, length):
    """Horizontal segments `length` long (the l_max scale bar, mm)."""
    out = []
    for ln in ax.get_lines():
        x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
        if x.size == 2 and const(y) is not None and abs(x[1] - x[0]) == pytest.approx(length):
            out.append(ln)
    return out


def secondary_labels(ax):
    """Labels of the secondary axes (the distance axis at the paper's l_max)."""
    return [c.get_ylabel() + c.get_xlabel() for c in ax.child_axes]


def test_paper_l_max_is_the_papers():
    # seed 000 section 4.1.1: "78, 67, and 49 mm"; section 4.4: "74 and 66 mm"
    assert plot.paper_l_max() == pytest.approx(0.067)
    for preset, mm in [("parallel-ecoflex0050", 78), ("parallel-smoothsil936", 49),
                       ("twisting-ecoflex0050", 74), ("twisting-dragonskin10", 66)]:
        assert plot.paper_l_max(preset) == pytest.approx(mm * 1e-3)
        assert l_max_mm(preset) == mm
    with pytest.raises(ValueError, match="preset: no seed 000 experiment 'nope'"):
        plot.paper_l_max("nope")


def test_top_view(data, model, tmp_path):
    runs, tracked, model_c = data
    series = {"C/G/F/I": runs[0]["points"], "C": model_c[0]}
    fig = plot.top_view(tracked[0], series, radius=model.radius)
    png(fig, tmp_path / "9a.png")
    ax = fig.axes[0]
    assert "Fig. 9a" in ax.get_title() and "Dragon Skin 10" in ax.get_title()
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("e1 (mm)", "e2 (mm)")
    assert {"tracked", "C/G/F/I", "C", "undeformed segment"} <= set(labels(fig))
    assert paper_labels(fig) == ["paper: l_max = 67 mm (Dragon Skin 10, §4.1.1)"]
    assert len(scale_bars(ax, l_max_mm("parallel-dragonskin10"))) == 1
    # the bar lies under the data: nothing drawn is covered by it
    bar_y = const(scale_bars(ax, 67.0)[0].get_ydata())
    assert bar_y < np.nanmin(tracked[0][..., 1]) * 1e3

    bare = plot.top_view(tracked[0], series, radius=model.radius, paper=False, title="")
    assert paper_labels(bare) == [] and scale_bars(bare.axes[0], 67.0) == []
    assert bare.axes[0].get_title() == ""

    tw = plot.top_view(tracked[0], series, preset="twisting-dragonskin10", title="mine")
    assert tw.axes[0].get_title() == "mine"
    assert len(scale_bars(tw.axes[0], 66.0)) == 1 and "§4.4" in paper_labels(tw)[0]
    png(tw, tmp_path / "14a.png")


def test_error_vs_pressure(data, tmp_path):
    runs, tracked, model_c = data
    l_max = plot.paper_l_max()
    p = runs[0]["pressures"][:, 0]
    # averaged for each pressure across all four actuators (Fig. 9b)
    e_full = np.mean([softskin.tracking_error(r["points"], t, l_max)[1] for r, t in zip(runs, tracked)], axis=0)
    e_c = np.mean([softskin.tracking_error(c, t, l_max)[1] for c, t in zip(model_c, tracked)], axis=0)
    assert e_full.shape == p.shape
    fig = plot.error_vs_pressure(p, {"C/G/F/I": e_full, "C": e_c})
    png(fig, tmp_path / "9b.png")
    ax = fig.axes[0]
    assert "Fig. 9b" in ax.get_title()
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("pressure (kPa)", "error, eq. 20 (%)")
    mean_max = REPORTED["parallel_mean_error_max_C_CGFI"]
    crossover = REPORTED["parallel_new_beats_previous_above"]
    assert (mean_max, crossover) == (10, 90)  # section 4.1.1: "at or below 10%", "above 90 kPa"
    assert len(hlines(ax, mean_max)) == 1 and "10 %" in hlines(ax, mean_max)[0].get_label()
    assert len(vlines(ax, crossover)) == 1 and "90 kPa" in vlines(ax, crossover)[0].get_label()
    assert len(paper_labels(fig)) == 2
    assert any("l_max = 67 mm" in s and "(mm)" in s for s in secondary_labels(ax))

    bare = plot.error_vs_pressure(p, {"C": e_c}, paper=False)
    assert paper_labels(bare) == [] and hlines(bare.axes[0], mean_max) == [] and secondary_labels(bare.axes[0]) == []

    # Fig. 14b: the text gives no number, only the twisting skin's l_max
    tw = plot.error_vs_pressure(p, {"C": e_c}, preset="twisting-dragonskin10")
    assert "Fig. 14b" in tw.axes[0].get_title() and paper_labels(tw) == []
    assert hlines(tw.axes[0], mean_max) == [] and vlines(tw.axes[0], crossover) == []
    assert any("l_max = 66 mm" in s for s in secondary_labels(tw.axes[0]))
    png(tw, tmp_path / "14b.png")


def test_error_histogram(data, tmp_path):
    runs, tracked, model_c = data
    l_max = plot.paper_l_max()
    # per tracked point, all pressures and actuators (Fig. 9c)
    per_point = {
        "C/G/F/I": np.concatenate([np.linalg.norm(r["points"] - t, axis=-1).ravel() for r, t in zip(runs, tracked)]) / l_max,
        "C": np.concatenate([np.linalg.norm(c - t, axis=-1).ravel() for c, t in zip(model_c, tracked)]) / l_max,
    }
    fig = plot.error_histogram(per_point, bins=10)
    png(fig, tmp_path / "9c.png")
    ax = fig.axes[0]
    assert "Fig. 9c" in ax.get_title()
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("error, eq. 20 (%)", "count")
    for q, pct in [("parallel_CGFI_error_mostly_below", 10), ("parallel_CGFI_error_max", 15), ("parallel_C_error_max", 18)]:
        assert REPORTED[q] == pct
        assert len(vlines(ax, pct)) == 1, q
    assert any("33 % of points above" in s for s in paper_labels(fig))  # the previous model's third above 15 %
    assert any("l_max = 67 mm" in s for s in secondary_labels(ax))

    bare = plot.error_histogram(per_point, bins=10, paper=False)
    assert paper_labels(bare) == [] and vlines(bare.axes[0], 18) == []

    tw = plot.error_histogram(per_point, bins=10, preset="twisting-dragonskin10")
    png(tw, tmp_path / "14c.png")
    assert "Fig. 14c" in tw.axes[0].get_title()
    for q, pct in [("twisting_CGFI_error_mode_below", 10), ("twisting_C_error_max", 46)]:
        assert REPORTED[q] == pct
        assert len(vlines(tw.axes[0], pct)) == 1, q
    assert vlines(tw.axes[0], 18) == []
    assert tw.axes[0].get_xlim()[1] > 46  # the paper's 46 % in view


def test_error_by_combination(tmp_path):
    errs = {
        "previous": {"Dragon Skin 10": 0.2, "EcoFlex 00-50": 0.25, "Smooth-Sil 936": 0.18},
        "C": {"Dragon Skin 10": 0.1, "Eco-Flex 00–50": 0.12},
        "C/G/F/I": {"Dragon Skin 10": 0.08},
    }
    fig = plot.error_by_combination(errs)
    png(fig, tmp_path / "9d.png")
    ax = fig.axes[0]
    assert "Fig. 9d" in ax.get_title() and "Parallel Skin 1" in ax.get_title()
    assert ax.get_ylabel() == "error, eq. 20 (%)"
    got = labels(fig)
    for mat, preset in [("Dragon Skin 10", "parallel-dragonskin10"), ("EcoFlex 00-50", "parallel-ecoflex0050"),
                        ("Smooth-Sil 936", "parallel-smoothsil936")]:
        assert f"{mat} (paper: l_max = {l_max_mm(preset):g} mm, §4.1.1)" in got
    # the paper's spelling "Eco-Flex 00–50" is the same material
    assert "Eco-Flex 00–50 (paper: l_max = 78 mm, §4.1.1)" in got

    flat = plot.error_by_combination({"C": 0.1, "C/I": 0.07}, preset="twisting-dragonskin10")
    png(flat, tmp_path / "14d-flat.png")
    assert "Fig. 14d" in flat.axes[0].get_title()
    assert labels(flat) == ["Dragon Skin 10 (paper: l_max = 66 mm, §4.4)"]
    assert plot.error_by_combination({"C": 0.1, "C/I": 0.07}, paper=False).axes[0].get_legend() is None
    # Smooth-Sil 936 has no twisting-skin experiment: its label stays bare
    tw = plot.error_by_combination({"C": {"Smooth-Sil 936": 0.1, "EcoFlex 00-50": 0.2}}, preset="twisting-ecoflex0050")
    assert labels(tw) == ["Smooth-Sil 936", "EcoFlex 00-50 (paper: l_max = 74 mm, §4.4)"]


def spiral(model):
    t = np.linspace(0, 2 * np.pi, 25)
    P = np.stack([80e3 + 60e3 * np.clip(np.cos(t), 0, None), 80e3 + 60e3 * np.clip(np.sin(t), 0, None),
                  80e3 + 60e3 * np.clip(-np.cos(t), 0, None), 80e3 + 60e3 * np.clip(-np.sin(t), 0, None)], axis=1)
    return t, P, model.mechanics_batch(P)


def test_traces(model, tmp_path):
    t, P, S = spiral(model)
    tip = model.top_points(S, [[0.0, 0.0]])[:, 0, :]
    fig = plot.traces({"C/G/F/I": tip}, reference=tip + 1e-3, radius=model.radius)
    png(fig, tmp_path / "10.png")
    ax = fig.axes[0]
    assert "Fig. 10" in ax.get_title()
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("e1 (mm)", "e2 (mm)")
    assert {"measured", "C/G/F/I"} <= set(labels(fig))
    assert paper_labels(fig) == ["paper: l_max = 67 mm (Dragon Skin 10, §4.1.1)"]
    assert len(scale_bars(ax, 67.0)) == 1
    bare = plot.traces({"C/G/F/I": tip}, paper=False)
    assert paper_labels(bare) == [] and scale_bars(bare.axes[0], 67.0) == []
    smooth = plot.traces({"C/G/F/I": tip}, preset="parallel-smoothsil936")
    assert len(scale_bars(smooth.axes[0], 49.0)) == 1 and "Smooth-Sil 936" in smooth.axes[0].get_title()


def test_controller_pressures(model, tmp_path):
    t, P, S = spiral(model)
    ctl = softskin.Controller(model)
    p_ctl, _, ok = ctl.solve_batch(S, weights=[1, 1, 0, 0])
    fig = plot.controller_pressures({"applied": P, "controller": p_ctl}, along=t, max_pressure=model.max_pressure,
                                    labels={"A": 0.0, "B": np.pi})
    png(fig, tmp_path / "11.png")
    assert "Fig. 11" in fig.get_suptitle()
    assert len(fig.axes) == model.n_actuators
    limit, threshold = LIMITS["max_pressure"], LIMITS["actuator_force_threshold"]
    assert (limit, threshold) == (172, 50)  # sections 3.2.2 and 4.2
    for i, ax in enumerate(fig.axes):
        assert ax.get_ylabel() == f"P{i + 1} (kPa)"
        assert len(hlines(ax, limit)) == 1 and len(hlines(ax, threshold)) == 1
        assert len(hlines(ax, model.max_pressure / 1e3)) == 1  # the model's own limit, 172.4 kPa
        # the key points' letters sit above the paper's limit, not under it
        assert all(txt.get_position()[1] >= limit for txt in ax.texts)
    assert fig.axes[-1].get_xlabel() == "position along the trace"
    got = labels(fig)
    assert {"applied", "controller"} <= set(got)
    assert "paper: actuator limit 172 kPa (§3.2.2)" in got
    assert "paper: no noticeable actuator force below 50 kPa (§4.2)" in got

    bare = plot.controller_pressures({"applied": P}, paper=False, title="")
    assert paper_labels(bare) == [] and hlines(bare.axes[0], limit) == [] and bare.get_suptitle() == ""


def test_ax_argument_and_bad_input(tmp_path):
    fig = Figure()
    ax = fig.add_subplot()
    assert plot.top_view(np.zeros((3, 2)), ax=ax) is fig
    fig2 = Figure()
    ax2 = fig2.add_subplot()
    assert plot.error_vs_pressure([1e3, 2e3], {"x": [0.1, 0.2]}, ax=ax2) is fig2
    with pytest.raises(ValueError, match="tracked: expected points"):
        plot.top_view(np.zeros(3))
    with pytest.raises(ValueError, match="errors"):
        plot.error_vs_pressure([1, 2, 3], {"x": [1, 2]})
    with pytest.raises(ValueError, match="pressures"):
        plot.controller_pressures({})
    for f in (lambda: plot.top_view(preset="parallel-xyz"), lambda: plot.traces({}, preset="x"),
              lambda: plot.error_histogram({"C": [0.1]}, preset="x"),
              lambda: plot.error_by_combination({"C": 0.1}, preset="x"),
              lambda: plot.error_vs_pressure([1.0], {"C": [0.1]}, preset="x"),
              lambda: plot.controller_pressures({"a": np.zeros((2, 4))}, preset="x")):
        with pytest.raises(ValueError, match="preset"):
            f()


def test_an_arms_shape(tmp_path):
    arm = softskin.Chain.load("arm3-mixed")
    r = arm.mechanics(np.array([90e3, 0, 0, 0, 0, 60e3, 0, 0, 0, 0, 40e3, 0]))
    fig = plot.arm(arm, r["states"])
    ax = fig.axes[0]
    # two views per segment and per gap between them (the caps), in mm,
    # the top of the last cylinder marked
    n = arm.n_segments
    assert len(ax.lines) == 2 * n + 2 * (n - 1)
    last = [l for l in ax.lines if l.get_label() == "segment 2 (parallel-ecoflex0050)"]
    assert len(last) == 1
    np.testing.assert_allclose(last[0].get_ydata()[-1], arm.centerline(r["states"])[-1, -1, 2] * 1e3)
    assert ax.get_ylabel() == "e3 (mm)" and "arm3-mixed" in ax.get_title()
    png(fig, tmp_path / "arm.png")
