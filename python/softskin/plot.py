"""The seed 000 paper's figures, drawn from the user's data or simulated runs.

Needs matplotlib (``pip install "softskin[plot]"``). Every function returns
a :class:`matplotlib.figure.Figure` (made without pyplot, so no global state
and no display is needed: ``fig.savefig("fig.png")``); pass ``ax`` to draw
into an existing axes instead (then its figure is returned).

Lengths in are metres; the figures show millimetres, pressures in kPa and
errors in per cent, as the paper does.

Beside the data, each seed 000 figure draws what the paper reports for it
(``paper=True``, the default; ``paper=False`` draws the data alone), taken
from the transcribed tables shipped with the package (:mod:`softskin.paper`:
``seed000_max_travel``, ``seed000_reported``, ``seed000_pressure_limit``),
each labelled ``paper: ...`` with the seed's section: the experiment's
``l_max`` of eq. 20 (a scale bar in the top views; a second axis in mm on
the error figures), the 10 % mean error and the 90 kPa crossover of
Fig. 9b, the error levels the text gives for Figs. 9c and 14c, each
material's ``l_max`` beside its bars (Figs. 9d / 14d) and the actuator
limit and force threshold on Fig. 11. ``preset`` names the experiment
(this project's preset that models it, as in ``seed000_max_travel.csv``;
default ``"parallel-dragonskin10"``, the segment of Fig. 9a-c;
``"twisting-dragonskin10"`` for Fig. 14). Where the paper gives no number
(Figs. 10, 14b) nothing of it is drawn beyond ``l_max``.

- :func:`top_view` -- tracked points vs models, top-down (Fig. 9a / 14a);
- :func:`error_vs_pressure` -- error of each model vs pressure (Fig. 9b / 14b);
- :func:`error_histogram` -- distribution of the errors (Fig. 9c / 14c);
- :func:`error_by_combination` -- error per feature combination (Fig. 9d / 14d);
- :func:`traces` -- top-down traces of complex motions (Fig. 10);
- :func:`controller_pressures` -- pressures along a trace, per actuator (Fig. 11);
- :func:`diagnosis` -- error per step of a :func:`softskin.diagnose` report (issue 6);
- :func:`paper_l_max` -- the paper's ``l_max`` (m) of an experiment, to normalise
  errors by (eq. 20) as the paper does.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple, Union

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

from . import paper as _paper

__all__ = [
    "DEFAULT_PRESET",
    "arm",
    "controller_pressures",
    "diagnosis",
    "error_by_combination",
    "error_histogram",
    "error_vs_pressure",
    "paper_l_max",
    "top_view",
    "traces",
]

Series = Mapping[str, npt.ArrayLike]

#: The experiment the seed 000 figures show by default: Parallel Skin 1 on
#: the Dragon Skin 10 segment (Fig. 9a-c), named by the preset that models
#: it (``fixtures/paper/seed000_max_travel.csv``).
DEFAULT_PRESET = "parallel-dragonskin10"

# How the paper's values are drawn: one colour, a line style per value.
_PAPER_COLOR = "#a0102a"
_PAPER_STYLES = ("--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)))


class _Experiment(NamedTuple):
    """One seed 000 motion-tracking experiment (a row of seed000_max_travel.csv)."""

    preset: str
    skin: str
    material: str
    l_max_mm: float
    section: str
    figure: int


def _experiments() -> List[_Experiment]:
    t = _paper.load("seed000_max_travel")
    out = []
    for preset, skin, material, l_max in zip(t["preset"], t["skin"], t["material"], t["max_travel"]):
        twisting = str(preset).startswith("twisting")
        # l_max: seed 000 section 4.1.1 (parallel skin), section 4.4 (twisting skin);
        # the panels: Fig. 9 (parallel) and Fig. 14 (twisting)
        out.append(_Experiment(str(preset), str(skin), str(material), float(l_max),
                               "4.4" if twisting else "4.1.1", 14 if twisting else 9))
    return out


def _experiment(preset: str) -> _Experiment:
    found = {e.preset: e for e in _experiments()}
    if preset not in found:
        raise ValueError(f"preset: no seed 000 experiment {preset!r}; the paper's are {', '.join(found)}")
    return found[preset]


def paper_l_max(preset: str = DEFAULT_PRESET) -> float:
    """The paper's ``l_max`` (m) of eq. 20 for the experiment ``preset``
    models: the largest distance a tracked point travels (seed 000
    section 4.1.1: 78, 67, 49 mm on Parallel Skin 1; section 4.4: 74, 66 mm
    on Twisting Skin 1), from ``seed000_max_travel.csv``. Normalise errors by
    it (``softskin.tracking_error(..., paper_l_max(preset))``: the run's
    error and the per-sample errors) for the error figures' distance axis
    to hold."""
    return _experiment(preset).l_max_mm * 1e-3


def _key(material: str) -> str:
    """A material's name, compared without case, spaces or dashes ("Eco-Flex 00-50" = "EcoFlex 00-50")."""
    return "".join(ch for ch in material.lower() if ch.isalnum())


def _reported(quantity: str, table: str) -> Tuple[float, str, str]:
    """A number the seed 000 text states: (value, its units, the section)."""
    t = _paper.load(table)
    i = [str(q) for q in t["quantity"]].index(quantity)
    return float(t["value"][i]), str(t["units"][i]), str(t["section"][i])


class _Line(NamedTuple):
    """A value the paper reports for a panel: where its line goes (the
    quantity of ``table``) and what the paper says there (a template over
    the table's quantities)."""

    quantity: str
    says: str
    table: str = "seed000_reported"


# What the text reports on each panel, per experiment (panel, preset); the
# numbers are the rows of seed000_reported.csv, the templates' fields too.
_PANEL_LINES: Dict[Tuple[str, str], Tuple[_Line, ...]] = {
    # Fig. 9b (section 4.1.1): "an average error at or below 10%"; "outperform
    # the previous model when the pressure in actuators is above 90 kPa"
    ("b", "parallel-dragonskin10"): (
        _Line("parallel_mean_error_max_C_CGFI", "C and C/G/F/I mean error at or below {parallel_mean_error_max_C_CGFI:g} %"),
        _Line("parallel_new_beats_previous_above", "C and C/G/F/I beat the previous model above {parallel_new_beats_previous_above:g} kPa"),
    ),
    # Fig. 9c (section 4.1.1)
    ("c", "parallel-dragonskin10"): (
        _Line("parallel_CGFI_error_mostly_below", "C/G/F/I consistently below {parallel_CGFI_error_mostly_below:g} %; "
              "C centred around {parallel_C_error_centre:g} %"),
        _Line("parallel_CGFI_error_max", "C/G/F/I a few as high as {parallel_CGFI_error_max:g} %; "
              "previous: about {parallel_previous_share_above_15:g} % of points above"),
        _Line("parallel_C_error_max", "C a few as high as {parallel_C_error_max:g} %"),
    ),
    # Fig. 14c (section 4.4)
    ("c", "twisting-dragonskin10"): (
        _Line("twisting_CGFI_error_mode_below", "C/G/F/I skewed heavily below {twisting_CGFI_error_mode_below:g} %"),
        _Line("twisting_C_error_max", "C some points as high as {twisting_C_error_max:g} %"),
    ),
    # Fig. 11 (sections 3.2.2 and 4.2), every parallel segment
    ("11", ""): (
        _Line("max_pressure", "actuator limit {max_pressure:g} kPa", "seed000_pressure_limit"),
        _Line("actuator_force_threshold", "no noticeable actuator force below {actuator_force_threshold:g} kPa",
              "seed000_pressure_limit"),
    ),
}


def _panel_lines(panel: str, preset: str) -> List[Tuple[float, str, str]]:
    """(value, units, legend label) of each value the paper reports on
    ``panel`` for ``preset``."""
    out = []
    for line in _PANEL_LINES.get((panel, preset), ()):
        value, units, section = _reported(line.quantity, line.table)
        says = line.says.format(**_paper.quantities(line.table))
        out.append((value, units, f"paper: {says} (§{section})"))
    return out


def _title(ax: Axes, title: Optional[str], default: str) -> None:
    """``title``: None = the default (what the figure shows and its seed 000 figure), "" = none."""
    text = default if title is None else title
    if text:
        ax.set_title(text, fontsize="medium")


def _l_max_axis(ax: Axes, exp: _Experiment, which: str, what: str) -> None:
    """A second axis turning the error (eq. 20, %) into a distance (mm)
    with the paper's l_max: ``which`` "y" (at the right) or "x" (at the top)."""
    l_mm = exp.l_max_mm

    def to_mm(e: Any) -> Any:
        return np.asarray(e) * l_mm / 100.0

    def to_pct(d: Any) -> Any:
        return np.asarray(d) * 100.0 / l_mm

    label = f"{what} (mm) at the paper's l_max = {l_mm:g} mm"
    if which == "y":
        sec = ax.secondary_yaxis("right", functions=(to_mm, to_pct))
        sec.set_ylabel(label, fontsize="small")
    else:
        sec = ax.secondary_xaxis("top", functions=(to_mm, to_pct))
        sec.set_xlabel(label, fontsize="small")


def _l_max_bar(ax: Axes, exp: _Experiment, drawn: Sequence[np.ndarray]) -> None:
    """The paper's l_max as a scale bar (mm) under the drawn points, left-aligned."""
    l_mm = exp.l_max_mm
    pts = [p for p in drawn if p.size]
    if pts:
        allp = np.concatenate(pts)
        allp = allp[np.isfinite(allp).all(axis=1)]
    else:
        allp = np.zeros((0, 2))
    if allp.size:
        lo, hi = allp.min(axis=0), allp.max(axis=0)
    else:
        lo, hi = np.array([-l_mm / 2, 0.0]), np.array([l_mm / 2, 0.0])
    span = max(float((hi - lo).max()), l_mm)
    y = float(lo[1]) - 0.12 * span
    x0 = float(lo[0])
    ax.plot([x0, x0 + l_mm], [y, y], color=_PAPER_COLOR, lw=2.0, marker="|", ms=9, mew=2.0,
            solid_capstyle="butt", label=f"paper: l_max = {l_mm:g} mm ({exp.material}, §{exp.section})", zorder=4)
    ax.annotate(f"l_max = {l_mm:g} mm (paper)", (x0 + l_mm / 2, y), xytext=(0, 4), textcoords="offset points",
                ha="center", va="bottom", fontsize="small", color=_PAPER_COLOR)


def _ncol(labels: Sequence[str]) -> int:
    """Two legend columns where both fit across the figure (the paper's
    labels are long), else one."""
    half = (len(labels) + 1) // 2
    width = max(map(len, labels[:half]), default=0) + max(map(len, labels[half:]), default=0)
    return 2 if len(labels) > 1 and width <= 90 else 1


def _legend(ax: Axes, own: bool) -> None:
    """The legend of what ``ax`` draws (none if nothing is labelled): under
    the axes, clear of the data, on a figure made here (``own``); inside
    the axes (``loc="best"``) on an axes the caller gave."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    if own:
        ncol = _ncol(labels)
        ax.figure.legend(handles, labels, loc="outside lower center", ncol=ncol, fontsize="small")
    else:
        ax.legend(handles, labels, loc="best", fontsize="small")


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
    title: Optional[str] = None,
    paper: bool = True,
    preset: str = DEFAULT_PRESET,
) -> Figure:
    """Fig. 9a / 14a: the tracked points seen from above, with each model's
    prediction of them.

    ``tracked``: measured points ``(..., 2 or 3)`` (m, frame 0; NaN = not
    visible); ``models``: ``{label: points}`` of the same kind (e.g.
    ``model.top_points(states)`` for a sweep); ``radius``: draw the
    undeformed segment as a light grey disc (as the paper does). With
    ``paper``, the paper's ``l_max`` of experiment ``preset`` is drawn as a
    scale bar. ``title``: None for the default, "" for none.
    """
    exp = _experiment(preset)
    own = ax is None
    fig, ax = _axes(ax, (5.5, 6.0))
    drawn: List[np.ndarray] = []
    if radius is not None:
        ax.add_patch(Circle((0.0, 0.0), radius * 1e3, color="0.88", zorder=0, label="undeformed segment"))
        r = radius * 1e3
        drawn.append(np.array([[-r, -r], [r, r]]))
    if tracked is not None:
        t = _points(tracked, "tracked") * 1e3
        drawn.append(t)
        ax.scatter(t[:, 0], t[:, 1], s=14, c="k", marker="o", label="tracked", zorder=3)
    for i, (label, pts) in enumerate((models or {}).items()):
        p = _points(pts, f"models[{label!r}]") * 1e3
        drawn.append(p)
        ax.scatter(p[:, 0], p[:, 1], s=10, marker="x", color=f"C{i}", label=label, zorder=2)
    if paper:
        _l_max_bar(ax, exp, drawn)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("e1 (mm)")
    ax.set_ylabel("e2 (mm)")
    _title(ax, title, f"Top view, {exp.skin} on {exp.material} (seed 000 Fig. {exp.figure}a)")
    _legend(ax, own)
    return fig


def arm(
    chain: Any,
    states: npt.ArrayLike,
    *,
    n: int = 21,
    ax: Optional[Axes] = None,
    title: Optional[str] = None,
) -> Figure:
    """An arm's shape (issue 21): each segment's centerline in the chain's
    base frame (``chain.centerline``), seen along e2 (e1 against e3, solid)
    and along e1 (e2 against e3, dashed), one colour per segment, the top
    of the last cylinder marked. ``chain``: a :class:`softskin.Chain`;
    ``states``: ``(n_segments, 4)``, as ``chain.mechanics(...)["states"]``
    or a chain log's ``/truth/states`` row; ``n`` points per segment. mm.
    The caps between the cylinders are drawn grey. ``title``: None for the
    default, "" for none.
    """
    c = np.asarray(chain.centerline(states, n), dtype=float) * 1e3
    own = ax is None
    fig, ax = _axes(ax, (5.0, 6.0))
    names = list(chain.segment_names)
    for i, pts in enumerate(c):
        ax.plot(pts[:, 0], pts[:, 2], color=f"C{i}", lw=2.0, label=f"segment {i} ({names[i]})")
        ax.plot(pts[:, 1], pts[:, 2], color=f"C{i}", lw=1.2, ls="--")
    # the rigid caps between the cylinders (a top cap and the next bottom cap)
    for i in range(len(c) - 1):
        a, b = c[i, -1], c[i + 1, 0]
        ax.plot([a[0], b[0]], [a[2], b[2]], color="0.6", lw=2.0, label="caps" if i == 0 else None)
        ax.plot([a[1], b[1]], [a[2], b[2]], color="0.6", lw=1.2, ls="--")
    top = c[-1, -1]
    ax.scatter([top[0]], [top[2]], marker="x", color="k", zorder=3, label="top of the last cylinder (e1)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("e1 (solid), e2 (dashed) (mm)")
    ax.set_ylabel("e3 (mm)")
    _title(ax, title, f"Arm {chain.name}: the segments' centerlines in its base frame")
    _legend(ax, own)
    return fig


def error_vs_pressure(
    pressures: npt.ArrayLike,
    errors: Series,
    *,
    ax: Optional[Axes] = None,
    title: Optional[str] = None,
    paper: bool = True,
    preset: str = DEFAULT_PRESET,
) -> Figure:
    """Fig. 9b / 14b: the error (eq. 20, a fraction) of each model against
    the pressure (Pa), e.g. averaged over the actuators at each pressure.

    ``pressures`` ``(N,)``; ``errors``: ``{label: (N,)}``. With ``paper``:
    what the paper reports for the experiment ``preset`` (Parallel Skin 1
    on Dragon Skin 10, section 4.1.1: the C and C/G/F/I mean error at or
    below 10 %, and their crossing below the previous model above 90 kPa;
    the twisting skin's Fig. 14b has no number), and a distance axis (mm)
    at the paper's ``l_max`` (right: errors normalised by
    :func:`paper_l_max`, as the paper's are). ``title``: None for the
    default, "" for none.
    """
    exp = _experiment(preset)
    p = np.asarray(pressures, dtype=float).ravel()
    own = ax is None
    fig, ax = _axes(ax, (6.0, 5.0))
    for i, (label, e) in enumerate(errors.items()):
        e = np.asarray(e, dtype=float).ravel()
        if e.shape != p.shape:
            raise ValueError(f"errors[{label!r}]: expected shape {p.shape}, got {e.shape}")
        ax.plot(p / 1e3, e * 100, marker="o", ms=3, color=f"C{i}", label=label)
    if paper:
        for j, (value, units, label) in enumerate(_panel_lines("b", exp.preset)):
            style = _PAPER_STYLES[j % len(_PAPER_STYLES)]
            # a pressure (kPa) is a vertical line, an error (%) a horizontal one
            line = ax.axvline if units == "kPa" else ax.axhline
            line(value, color=_PAPER_COLOR, ls=style, lw=1.2, label=label, zorder=1)
        _l_max_axis(ax, exp, "y", "mean distance")
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel("error, eq. 20 (%)")
    ax.set_ylim(bottom=0)
    _title(ax, title, f"Error vs pressure, {exp.skin} on {exp.material} (seed 000 Fig. {exp.figure}b)")
    _legend(ax, own)
    return fig


def error_histogram(
    errors: Series,
    *,
    bins: Union[int, Sequence[float]] = 20,
    ax: Optional[Axes] = None,
    title: Optional[str] = None,
    paper: bool = True,
    preset: str = DEFAULT_PRESET,
) -> Figure:
    """Fig. 9c / 14c: the distribution of the errors (fractions) of each
    model over all points, pressures and actuators. ``errors``: ``{label:
    values}`` (any shape; NaN left out).

    With ``paper``: the error levels the text gives for the experiment
    ``preset`` (Dragon Skin 10; section 4.1.1 for Parallel Skin 1: C/G/F/I
    consistently below 10 %, a few as high as 15 %, C as high as 18 %, the
    previous model's third above 15 %; section 4.4 for Twisting Skin 1:
    C/G/F/I skewed below 10 %, C as high as 46 %) and a distance axis (mm)
    at the paper's ``l_max`` (top). ``title``: None for the default, "" for
    none.
    """
    exp = _experiment(preset)
    own = ax is None
    fig, ax = _axes(ax, (6.0, 5.0))
    data = {k: np.asarray(v, dtype=float).ravel() for k, v in errors.items()}
    data = {k: v[np.isfinite(v)] * 100 for k, v in data.items()}
    if isinstance(bins, int):
        hi = max((v.max() for v in data.values() if v.size), default=1.0)
        edges: Sequence[float] = list(np.linspace(0.0, max(hi, 1e-9), bins + 1))
    else:
        edges = [float(b) * 100 for b in bins]
    for i, (label, v) in enumerate(data.items()):
        ax.hist(v, bins=edges, alpha=0.5, color=f"C{i}", label=label)
    if paper:
        for j, (value, _, label) in enumerate(_panel_lines("c", exp.preset)):
            ax.axvline(value, color=_PAPER_COLOR, ls=_PAPER_STYLES[j % len(_PAPER_STYLES)], lw=1.2, label=label)
        ax.set_xlim(left=0)
        _l_max_axis(ax, exp, "x", "distance")
    ax.set_xlabel("error, eq. 20 (%)")
    ax.set_ylabel("count")
    _title(ax, title, f"Error histogram, {exp.skin} on {exp.material} (seed 000 Fig. {exp.figure}c)")
    _legend(ax, own)
    return fig


def error_by_combination(
    errors: Mapping[str, Union[float, Mapping[str, float]]],
    *,
    ax: Optional[Axes] = None,
    title: Optional[str] = None,
    paper: bool = True,
    preset: str = DEFAULT_PRESET,
) -> Figure:
    """Fig. 9d / 14d: the overall error (a fraction) of each feature
    combination, grouped by segment material.

    ``errors``: ``{combination: error}`` or ``{combination: {material:
    error}}``, combinations in the order to show (e.g. ``"previous"``,
    ``"C"``, ``"C/G"``, ..., ``"C/G/F/I"``). Combinations are shaded by
    their number of features, as the paper's grey boxes. The paper gives
    no number for these bars; with ``paper``, each material of the skin of
    ``preset`` (Parallel Skin 1 or Twisting Skin 1) is labelled with the
    paper's ``l_max`` its errors are normalised by (a flat ``errors``: the
    material of ``preset``). ``title``: None for the default, "" for none.
    """
    exp = _experiment(preset)
    l_max = {_key(e.material): e for e in _experiments() if e.skin == exp.skin}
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
    own = ax is None
    fig, ax = _axes(ax, (max(6.0, 0.7 * len(combos) + 2.5), 4.8))
    width = 0.8 / max(len(materials), 1)
    x = np.arange(len(combos))
    counts = [0 if c.lower().startswith("prev") else len([s for s in c.split("/") if s]) for c in combos]
    for i, n in enumerate(counts):
        if n % 2 == 1:
            ax.axvspan(i - 0.5, i + 0.5, color="0.93", zorder=0)
    for j, mat in enumerate(materials):
        vals = [table[c].get(mat, np.nan) * 100 for c in combos]
        label: Optional[str] = mat or None
        if paper:
            e = l_max.get(_key(mat or exp.material))
            if e is not None:
                label = f"{mat or e.material} (paper: l_max = {e.l_max_mm:g} mm, §{e.section})"
        ax.bar(x - 0.4 + width * (j + 0.5), vals, width, color=f"C{j}", label=label, zorder=2)
    ax.set_xticks(x)
    ax.set_xticklabels(combos, rotation=45, ha="right")
    ax.set_xlim(-0.5, len(combos) - 0.5)
    ax.set_xlabel("model combination")
    ax.set_ylabel("error, eq. 20 (%)")
    _title(ax, title, f"Error per model combination, {exp.skin} (seed 000 Fig. {exp.figure}d)")
    _legend(ax, own)
    return fig


def traces(
    traces: Series,
    reference: Optional[npt.ArrayLike] = None,
    *,
    radius: Optional[float] = None,
    ax: Optional[Axes] = None,
    title: Optional[str] = None,
    paper: bool = True,
    preset: str = DEFAULT_PRESET,
) -> Figure:
    """Fig. 10: top-down traces (e1-e2, m) of a point of the segment under a
    complex pressure pattern, e.g. the measured trace as ``reference`` and
    simulations in ``traces`` (``{label: (N, 2 or 3)}``). The paper reports
    no number for Fig. 10; with ``paper``, the paper's ``l_max`` of the
    segment (``preset``) is drawn as a scale bar. ``title``: None for the
    default, "" for none."""
    exp = _experiment(preset)
    own = ax is None
    fig, ax = _axes(ax, (5.5, 6.0))
    drawn: List[np.ndarray] = []
    if radius is not None:
        ax.add_patch(Circle((0.0, 0.0), radius * 1e3, color="0.88", zorder=0, label="undeformed segment"))
        r = radius * 1e3
        drawn.append(np.array([[-r, -r], [r, r]]))
    if reference is not None:
        ref = _points(reference, "reference") * 1e3
        drawn.append(ref)
        ax.plot(ref[:, 0], ref[:, 1], color="k", lw=1.5, label="measured")
    for i, (label, t) in enumerate(traces.items()):
        p = _points(t, f"traces[{label!r}]") * 1e3
        drawn.append(p)
        ax.plot(p[:, 0], p[:, 1], ls="--", color=f"C{i}", lw=1.2, label=label)
    if paper:
        _l_max_bar(ax, exp, drawn)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("e1 (mm)")
    ax.set_ylabel("e2 (mm)")
    _title(ax, title, f"Trace, {exp.skin} on {exp.material} (seed 000 Fig. 10)")
    _legend(ax, own)
    return fig


def controller_pressures(
    pressures: Series,
    along: Optional[npt.ArrayLike] = None,
    *,
    max_pressure: Optional[float] = None,
    labels: Optional[Mapping[str, float]] = None,
    title: Optional[str] = None,
    paper: bool = True,
    preset: str = DEFAULT_PRESET,
) -> Figure:
    """Fig. 11 (right): the pressure of each actuator along a trace, one
    panel per actuator (actuator 1 at the top).

    ``pressures``: ``{label: (N, n_actuators)}`` (Pa), e.g. ``"applied"``
    and the controller's ``Controller.solve_batch`` output (drawn as the
    paper does: the first series black, one named ``previous...`` magenta,
    the others dotted); ``along``: the abscissa ``(N,)`` (default: the
    sample index); ``labels``: key points of the trace ``{"A": position,
    ...}`` marked on every panel; ``max_pressure``: draw the model's limit
    (Pa). With ``paper``: the paper's actuator limit (172 kPa, section
    3.2.2) and the pressure below which it finds no noticeable actuator
    force (50 kPa, section 4.2). ``preset`` names the segment in the
    default title; ``title``: None for the default, "" for none.
    """
    exp = _experiment(preset)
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
    fig = Figure(figsize=(6.5, 1.5 * na + 1.6), layout="constrained")
    axes = fig.subplots(na, 1, sharex=True, squeeze=False)[:, 0]
    reported = _panel_lines("11", "") if paper else []
    for i, ax in enumerate(axes):
        for j, (label, p) in enumerate(arrays.items()):
            # as the paper's Fig. 11: applied black, the previous module magenta, the new dotted
            if j == 0:
                color, ls = "k", "-"
            elif label.lower().startswith("prev"):
                color, ls = "m", "-"
            else:
                color, ls = f"C{j - 1}", ":"
            ax.plot(x, p[:, i] / 1e3, ls=ls, lw=1.5, color=color, label=label)
        if max_pressure is not None:
            ax.axhline(max_pressure / 1e3, color="0.6", lw=0.8, label=f"model's limit {max_pressure / 1e3:.1f} kPa")
        for k, (value, _, label) in enumerate(reported):
            ax.axhline(value, color=_PAPER_COLOR, ls=_PAPER_STYLES[k % len(_PAPER_STYLES)], lw=1.0, label=label)
        for name, pos in (labels or {}).items():
            ax.axvline(pos, color="0.75", lw=0.8)
            ax.text(pos, ax.get_ylim()[1], name, ha="center", va="bottom", fontsize="small")
        ax.set_ylabel(f"P{i + 1} (kPa)")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncol=_ncol(names), fontsize="small")
    axes[-1].set_xlabel("sample" if along is None else "position along the trace")
    text = f"Pressure per actuator, {exp.skin} on {exp.material} (seed 000 Fig. 11, right)" if title is None else title
    if text:
        fig.suptitle(text, fontsize="medium")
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
