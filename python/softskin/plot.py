"""The seed 000 paper's figures, drawn from the user's data or simulated runs.

Needs matplotlib (``pip install "softskin[plot]"``). Every function returns
a :class:`matplotlib.figure.Figure` (made without pyplot, so no global state
and no display is needed: ``fig.savefig("fig.png")``); pass ``ax`` to draw
into an existing axes instead (then its figure is returned).

Lengths in are metres; the figures show millimetres, pressures in kPa and
errors in per cent, as the paper does.

- :func:`top_view` -- tracked points vs models, top-down (Fig. 9a / 14a);
- :func:`error_vs_pressure` -- error of each model vs pressure (Fig. 9b / 14b);
- :func:`error_histogram` -- distribution of the errors (Fig. 9c / 14c);
- :func:`error_by_combination` -- error per feature combination (Fig. 9d / 14d);
- :func:`traces` -- top-down traces of complex motions (Fig. 10);
- :func:`controller_pressures` -- pressures along a trace, per actuator (Fig. 11);
- :func:`diagnosis` -- error per step of a :func:`softskin.diagnose` report (issue 6).
"""

from __future__ import annotations

import json
import os
from typing import Dict, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

try:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle
except ImportError:  # pragma: no cover
    raise ImportError(
        'softskin.plot needs matplotlib: pip install "softskin[plot]" (or matplotlib)'
    ) from None

__all__ = [
    "controller_pressures",
    "diagnosis",
    "error_by_combination",
    "error_histogram",
    "error_vs_pressure",
    "top_view",
    "traces",
]

Series = Mapping[str, npt.ArrayLike]


def _axes(ax: Optional[Axes], figsize: "tuple[float, float]" = (5.0, 4.0)) -> "tuple[Figure, Axes]":
    if ax is not None:
        fig = ax.figure
        assert isinstance(fig, Figure)
        return fig, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _points(a: npt.ArrayLike, name: str) -> np.ndarray:
    x = np.asarray(a, dtype=float)
    if x.ndim < 2 or x.shape[-1] not in (2, 3):
        raise ValueError(f"{name}: expected points of shape (..., 2) or (..., 3), got {x.shape}")
    return x.reshape(-1, x.shape[-1])[:, :2]


def top_view(
    tracked: Optional[npt.ArrayLike] = None,
    models: Optional[Series] = None,
    *,
    radius: Optional[float] = None,
    ax: Optional[Axes] = None,
    title: str = "",
) -> Figure:
    """Fig. 9a / 14a: the tracked points seen from above, with each model's
    prediction of them.

    ``tracked``: measured points ``(..., 2 or 3)`` (m, frame 0; NaN = not
    visible); ``models``: ``{label: points}`` of the same kind (e.g.
    ``model.top_points(states)`` for a sweep); ``radius``: draw the
    undeformed segment as a light grey disc.
    """
    fig, ax = _axes(ax, (5.0, 5.0))
    if radius is not None:
        ax.add_patch(Circle((0.0, 0.0), radius * 1e3, color="0.88", zorder=0))
    if tracked is not None:
        t = _points(tracked, "tracked") * 1e3
        ax.scatter(t[:, 0], t[:, 1], s=14, c="k", marker="o", label="tracked", zorder=3)
    for i, (label, pts) in enumerate((models or {}).items()):
        p = _points(pts, f"models[{label!r}]") * 1e3
        ax.scatter(p[:, 0], p[:, 1], s=10, marker="x", color=f"C{i}", label=label, zorder=2)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("e1 (mm)")
    ax.set_ylabel("e2 (mm)")
    if title:
        ax.set_title(title)
    if tracked is not None or models:
        ax.legend(loc="best", fontsize="small")
    return fig


def error_vs_pressure(
    pressures: npt.ArrayLike,
    errors: Series,
    *,
    ax: Optional[Axes] = None,
    title: str = "",
) -> Figure:
    """Fig. 9b / 14b: the error (eq. 20, a fraction) of each model against
    the pressure (Pa), e.g. averaged over the actuators at each pressure.

    ``pressures`` ``(N,)``; ``errors``: ``{label: (N,)}``.
    """
    p = np.asarray(pressures, dtype=float).ravel()
    fig, ax = _axes(ax)
    for i, (label, e) in enumerate(errors.items()):
        e = np.asarray(e, dtype=float).ravel()
        if e.shape != p.shape:
            raise ValueError(f"errors[{label!r}]: expected shape {p.shape}, got {e.shape}")
        ax.plot(p / 1e3, e * 100, marker="o", ms=3, color=f"C{i}", label=label)
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel("error (%)")
    ax.set_ylim(bottom=0)
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    return fig


def error_histogram(
    errors: Series,
    *,
    bins: Union[int, Sequence[float]] = 20,
    ax: Optional[Axes] = None,
    title: str = "",
) -> Figure:
    """Fig. 9c / 14c: the distribution of the errors (fractions) of each
    model over all points, pressures and actuators. ``errors``: ``{label:
    values}`` (any shape; NaN left out)."""
    fig, ax = _axes(ax)
    data = {k: np.asarray(v, dtype=float).ravel() for k, v in errors.items()}
    data = {k: v[np.isfinite(v)] * 100 for k, v in data.items()}
    if isinstance(bins, int):
        hi = max((v.max() for v in data.values() if v.size), default=1.0)
        edges: Sequence[float] = list(np.linspace(0.0, max(hi, 1e-9), bins + 1))
    else:
        edges = [float(b) * 100 for b in bins]
    for i, (label, v) in enumerate(data.items()):
        ax.hist(v, bins=edges, alpha=0.5, color=f"C{i}", label=label)
    ax.set_xlabel("error (%)")
    ax.set_ylabel("count")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    return fig


def error_by_combination(
    errors: Mapping[str, Union[float, Mapping[str, float]]],
    *,
    ax: Optional[Axes] = None,
    title: str = "",
) -> Figure:
    """Fig. 9d / 14d: the overall error (a fraction) of each feature
    combination, grouped by segment material.

    ``errors``: ``{combination: error}`` or ``{combination: {material:
    error}}``, combinations in the order to show (e.g. ``"previous"``,
    ``"C"``, ``"C/G"``, ..., ``"C/G/F/I"``). Combinations are shaded by
    their number of features, as the paper's grey boxes.
    """
    combos = list(errors)
    table: Dict[str, Dict[str, float]] = {}
    for c in combos:
        v = errors[c]
        table[c] = {"": float(v)} if not isinstance(v, Mapping) else {k: float(x) for k, x in v.items()}
    materials: list = []
    for row in table.values():
        for k in row:
            if k not in materials:
                materials.append(k)
    fig, ax = _axes(ax, (max(5.0, 0.7 * len(combos) + 2), 4.0))
    width = 0.8 / max(len(materials), 1)
    x = np.arange(len(combos))
    counts = [0 if c.lower().startswith("prev") else len([s for s in c.split("/") if s]) for c in combos]
    for i, n in enumerate(counts):
        if n % 2 == 1:
            ax.axvspan(i - 0.5, i + 0.5, color="0.93", zorder=0)
    for j, mat in enumerate(materials):
        vals = [table[c].get(mat, np.nan) * 100 for c in combos]
        ax.bar(x - 0.4 + width * (j + 0.5), vals, width, color=f"C{j}", label=mat or None, zorder=2)
    ax.set_xticks(x)
    ax.set_xticklabels(combos, rotation=45, ha="right")
    ax.set_xlim(-0.5, len(combos) - 0.5)
    ax.set_ylabel("error (%)")
    if title:
        ax.set_title(title)
    if any(materials):
        ax.legend(loc="best", fontsize="small")
    return fig


def traces(
    traces: Series,
    reference: Optional[npt.ArrayLike] = None,
    *,
    radius: Optional[float] = None,
    ax: Optional[Axes] = None,
    title: str = "",
) -> Figure:
    """Fig. 10: top-down traces (e1-e2, m) of a point of the segment under a
    complex pressure pattern, e.g. the measured trace as ``reference`` and
    simulations in ``traces`` (``{label: (N, 2 or 3)}``)."""
    fig, ax = _axes(ax, (5.0, 5.0))
    if radius is not None:
        ax.add_patch(Circle((0.0, 0.0), radius * 1e3, color="0.88", zorder=0))
    if reference is not None:
        r = _points(reference, "reference") * 1e3
        ax.plot(r[:, 0], r[:, 1], color="k", lw=1.5, label="measured")
    for i, (label, t) in enumerate(traces.items()):
        p = _points(t, f"traces[{label!r}]") * 1e3
        ax.plot(p[:, 0], p[:, 1], ls="--", color=f"C{i}", lw=1.2, label=label)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("e1 (mm)")
    ax.set_ylabel("e2 (mm)")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    return fig


def controller_pressures(
    pressures: Series,
    along: Optional[npt.ArrayLike] = None,
    *,
    max_pressure: Optional[float] = None,
    labels: Optional[Mapping[str, float]] = None,
    title: str = "",
) -> Figure:
    """Fig. 11 (right): the pressure of each actuator along a trace, one
    panel per actuator (actuator 1 at the top).

    ``pressures``: ``{label: (N, n_actuators)}`` (Pa), e.g. ``"applied"``
    and the controller's ``Controller.solve_batch`` output; ``along``: the
    abscissa ``(N,)`` (default: the sample index); ``labels``: key points
    of the trace ``{"A": position, ...}`` marked on every panel;
    ``max_pressure``: draw the limit.
    """
    arrays = {k: np.asarray(v, dtype=float) for k, v in pressures.items()}
    if not arrays:
        raise ValueError("pressures: expected at least one series")
    shapes = {v.shape for v in arrays.values()}
    if len(shapes) != 1 or len(next(iter(shapes))) != 2:
        raise ValueError(f"pressures: expected series of one shape (N, n_actuators), got {sorted(shapes)}")
    n, na = next(iter(shapes))
    x = np.arange(n) if along is None else np.asarray(along, dtype=float).ravel()
    if x.shape != (n,):
        raise ValueError(f"along: expected shape ({n},), got {x.shape}")
    fig = Figure(figsize=(6.0, 1.6 * na + 0.8), layout="constrained")
    axes = fig.subplots(na, 1, sharex=True, squeeze=False)[:, 0]
    styles = ["-", "--", ":", "-."]
    for i, ax in enumerate(axes):
        for j, (label, p) in enumerate(arrays.items()):
            color = "k" if j == 0 else f"C{j}"
            ax.plot(x, p[:, i] / 1e3, ls=styles[j % len(styles)], color=color, label=label)
        if max_pressure is not None:
            ax.axhline(max_pressure / 1e3, color="0.6", lw=0.8)
        for name, pos in (labels or {}).items():
            ax.axvline(pos, color="0.75", lw=0.8)
            ax.text(pos, ax.get_ylim()[1], name, ha="center", va="bottom", fontsize="small")
        ax.set_ylabel(f"P{i + 1} (kPa)")
    axes[0].legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("sample" if along is None else "position along the trace")
    if title:
        fig.suptitle(title)
    return fig


def diagnosis(
    report: Union[Mapping[str, object], str, "os.PathLike[str]"],
    ax: Optional[Axes] = None,
    *,
    title: str = "",
) -> Figure:
    """The diagnose report (issue 6): training and held-out error (eq. 20,
    %) per step, each step labelled by the effect it added (``"start"`` for
    the starting model), the named effects' gap closing as in Fig. 9d.

    ``report``: the dict of :func:`softskin.diagnose`, or the path of a
    ``softskin diagnose --report`` JSON file.
    """
    if isinstance(report, (str, os.PathLike)):
        with open(report, encoding="utf-8") as f:
            report = json.load(f)
    steps = report.get("steps") if isinstance(report, Mapping) else None
    if not isinstance(steps, Sequence) or isinstance(steps, str) or not steps:
        raise ValueError("report: expected a diagnose report with a non-empty 'steps' list")

    def pct(step: object, key: str) -> float:
        v = step.get(key) if isinstance(step, Mapping) else None
        return np.nan if v is None else float(v)  # type: ignore[arg-type]

    labels = []
    for i, st in enumerate(steps):
        if not isinstance(st, Mapping):
            raise ValueError(f"report: steps[{i}] is not a dict")
        effect = st.get("effect")
        labels.append("start" if effect is None else str(effect))
    train = [pct(st, "training_error") for st in steps]
    held = [pct(st, "held_out_error") for st in steps]
    fig, ax = _axes(ax, (max(4.0, 0.9 * len(steps) + 2), 3.5))
    x = np.arange(len(steps))
    ax.plot(x, train, "o-", color="C0", label="training")
    ax.plot(x, held, "s--", color="C1", label="held-out")
    ax.set_xticks(x)
    ax.set_xticklabels(labels)
    ax.set_xlim(-0.5, len(steps) - 0.5)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("effect added")
    ax.set_ylabel("error (%)")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    return fig
