"""Seed 002's rotary soft actuator (``softskin-wren``): a chamber reinforced
by a compliant Wren mechanism.

- :func:`simulate` -- the incremental finite-difference shell model
  (eqs. 5-11, Table I materials): the top's axial displacement and rotation
  over a pressure ramp;
- :func:`fig3` -- the unwrapped mechanism's output paths (eqs. 1-4, Fig. 3);
- :func:`identify` -- which parameters the calibration actuators C1-C3
  identify (scaled singular values, O1) and condition (15);
- :func:`accuracy` -- condition (14) over Table II's workspace: the
  admissible ``dE``, ``dnu`` (Fig. 6) and the worst-case corner;
- :func:`calibrate` -- Levenberg-Marquardt calibration of the identifiable
  parameters (synthetic or given measurements);
- :func:`design_search` -- the search for rotary designs (section V);
- :func:`plot_fig3`, :func:`plot_fig5`, :func:`plot_fig6`,
  :func:`plot_fig10` -- the paper's Figs. 3, 5, 6 and 10 from the model,
  with the paper's reported values drawn on them (matplotlib; each returns
  a :class:`matplotlib.figure.Figure`, made without pyplot).

Every function that runs the shell model takes ``reading=``, the reading of
the garbled eqs. 9-10 (:data:`READINGS`): ``"printed"`` (the default: eqs.
9-10 as printed, the reading that reproduces the paper's reported results:
Fig. 5's zero translation near 55 deg, section IV.B's largest displacement
at 70 deg, R2's 13 deg / 0.33 mm at 0.92 bar within the paper's 5 deg /
0.3 mm) or ``"consistent"`` (the arc-length meridian and integrated twist:
the nearer right mechanics, whose zero translation is at 43 deg); each
result dict names it under ``reading``. docs/wren.md, "The two readings
against the paper", has both against every claim. Another value is a
``ValueError`` naming ``reading``, the value and the choices.

Units are SI: Pa, m, rad (the leg angle arguments are in degrees, as in the
paper, and must lie strictly between 0 and 180 deg). ``theta0`` is measured
from the circumferential direction (90 deg = axial legs).

Sizes that set the work of a call have documented caps (the ``MAX_*``
constants of ``softskin-wren``, about 100 times the defaults, keeping memory
well under 1 GiB and the time within minutes); a size above its cap is a
``ValueError`` naming the argument, its value and the cap, raised before
anything is computed:

- :func:`simulate`: ``load_steps`` <= 20000, ``nodes`` <= 2100;
- :func:`fig3`: ``points`` <= 4100, curves x points <= 36900;
- :func:`accuracy`: ``theta0_levels`` <= 1000, ``levels`` <= 20,
  ``theta0_levels * levels**4`` <= 16000 designs, <= 400 pressures,
  <= 400 ``dnu`` values;
- :func:`design_search`: each of ``levels`` <= 1000, their product <= 216000
  designs, ``refine`` <= 500.
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ._softskin import (
    wren_accuracy,
    wren_calibrate,
    wren_design_search,
    wren_fig3,
    wren_identify,
    wren_simulate,
)

__all__ = [
    "CALIBRATED",
    "DESIGN_FIELDS",
    "MATERIAL_FIELDS",
    "READINGS",
    "accuracy",
    "calibrate",
    "design_search",
    "fig3",
    "identify",
    "plot_fig10",
    "plot_fig3",
    "plot_fig5",
    "plot_fig6",
    "simulate",
]

#: The fields of a design dict (SI): leg count, leg width and thickness (m),
#: leg angle (rad), chamber mid radius, wall thickness, length (m).
DESIGN_FIELDS = ("n", "w_vw", "t_vw", "theta0", "r0", "t0", "l0")

#: The fields of a materials dict (Pa, -), the parameters xi of section IV.
MATERIAL_FIELDS = ("e_vw", "e_tb", "g_vw", "g_tb", "nu_vw", "nu_tb")

#: The paper's identified TangoBlackPlus moduli (section IV.C), Pa.
CALIBRATED = {"e_tb": 1.05e6, "g_tb": 0.47e6}

#: The readings of eqs. 9-10 a ``reading=`` argument takes, the default
#: first (``softskin_wren::shell::Reading``).
READINGS = ("printed", "consistent")


def simulate(
    theta0_deg: float = 55.0,
    pressure: float = 1e5,
    load_steps: int = 200,
    nodes: int = 21,
    design: Optional[Mapping[str, float]] = None,
    materials: Optional[Mapping[str, float]] = None,
    reading: str = "printed",
) -> Dict[str, Any]:
    """The top's motion over the ramp ``0 -> pressure`` (Pa) in ``load_steps`` steps.

    The design is Table I (``t0 = 3 mm, R0 = 12 mm, L0 = 40 mm, t_vw = 1 mm,
    w_vw = 2.5 mm, n = 12``) at leg angle ``theta0_deg``; ``design`` replaces
    any of :data:`DESIGN_FIELDS` (SI; its ``theta0`` in rad wins over
    ``theta0_deg``); ``materials`` replaces any of :data:`MATERIAL_FIELDS`
    of Table I (e.g. :data:`CALIBRATED`). Returns ``pressure`` (Pa), ``u_z`` (m), ``phi_z`` (rad),
    each ``(load_steps + 1,)`` starting at zero pressure, and ``reading``. A bad design or
    setting is a ``ValueError`` (``theta0_deg`` outside (0, 180) deg, and
    ``load_steps`` above 20000 or ``nodes`` above 2100, included); a
    diverged run a ``ConvergenceError``.

    ``reading`` (:data:`READINGS`): ``"printed"`` (the default; with
    Table I ``|u_z(55 deg)| <= 0.36 mm`` from 0.2 to 1 bar, near Fig. 5's
    zero, which drifts from 49.8 to 63.8 deg) or ``"consistent"`` (strain
    along the deformed meridian, rotation integrated along it: the zero is
    at about 43 deg at every pressure, not Fig. 5's ~55 deg).
    """
    d = None if design is None else dict(design)
    m = None if materials is None else dict(materials)
    out = wren_simulate(theta0_deg, pressure, load_steps, nodes, d, m, reading)
    return {k: out[k] for k in ("pressure", "u_z", "phi_z", "reading")}


def fig3(
    theta0_deg: Optional[Sequence[float]] = None,
    length: float = 0.040,
    radius: float = 0.012,
    phi_end_deg: float = -40.0,
    points: int = 41,
) -> Dict[str, np.ndarray]:
    """Fig. 3's family: ``u_z(phi_z)`` of eq. 4 with ``L_B = L / sin(theta0)``.

    Defaults are the figure's: ``theta0 = 5, 15, ..., 85`` deg, ``L = 40 mm``,
    ``R = 12 mm``, ``phi_z`` from 0 to -40 deg in ``points`` points. Returns
    ``theta0`` ``(K,)`` (rad), ``beam_length`` ``(K,)`` (m), ``phi_z`` and
    ``u_z`` ``(K, points)`` (rad, m; NaN where a branch ends early).
    """
    t = None if theta0_deg is None else [float(x) for x in theta0_deg]
    return dict(wren_fig3(t, length, radius, phi_end_deg, points))


def identify(
    scaling: str = "paper",
    threshold: float = 1.0,
    de: float = 75e6,
    dnu: float = 0.1,
    reading: str = "printed",
) -> Dict[str, Any]:
    """Identifiability on the calibration actuators C1-C3 (Tables III-IV).

    The identification Jacobian of all their measurements at Table I's
    values, scaled (``"paper"``: eq. 19's ``dxi`` with ``dE = 75 MPa``,
    ``dnu = 0.1``; ``"nominal"``: Table I's values) and reduced with
    ``threshold``. Returns ``names`` (the six parameters), ``singular_values``,
    ``identifiable`` (bool array), ``observability_index_o1`` and
    ``actuators``: per actuator ``name``, ``o1`` and the lowest pressure
    (Pa, or None) from which condition (15) holds with ``dE``, ``dnu``
    (``condition15_min_pressure``: both rows; ``_u_z``, ``_phi_z``: each row),
    and ``reading`` (:data:`READINGS`, the model's reading of eqs. 9-10).
    """
    return dict(wren_identify(scaling, threshold, de, dnu, reading))


def accuracy(
    theta0_levels: int = 10,
    levels: int = 2,
    pressures: Optional[Sequence[float]] = None,
    dnu: Optional[Sequence[float]] = None,
    reference_dnu: float = 0.1,
    theta0_min_deg: float = 40.0,
    theta0_max_deg: float = 85.0,
    reading: str = "printed",
) -> Dict[str, Any]:
    """Condition (14) over Table II's workspace (Fig. 6).

    ``theta0`` on ``theta0_levels`` values, ``t0, t_vw, w_vw, n`` on
    ``levels`` values each (2: the corners), ``pressures`` (Pa; default
    0.25, 0.5, 0.75, 1 bar), ``dnu`` (default 0, 0.05, ..., 0.4). Returns
    ``theta0`` (rad), ``dnu``, the admissible ``dE`` (Pa) per row
    ``de_max_u_z``, ``de_max_phi_z`` and jointly ``de_max_joint``, each
    ``(len(theta0), len(dnu))``; the worst sample ``worst`` and
    ``worst_per_theta0`` (dicts: ``pressure`` Pa, ``design`` SI); and
    ``reduced_de_max``, the joint admissible ``dE`` at ``reference_dnu`` for
    ``theta0`` in [70, 85] deg (the paper sets 75 MPa), and ``reading``
    (:data:`READINGS`, the model's reading of eqs. 9-10).
    """
    p = None if pressures is None else [float(x) for x in pressures]
    d = None if dnu is None else [float(x) for x in dnu]
    return dict(
        wren_accuracy(
            theta0_levels, levels, p, d, reference_dnu, theta0_min_deg, theta0_max_deg, reading
        )
    )


def calibrate(
    measurements: Optional[Sequence[Mapping[str, Any]]] = None,
    truth: Optional[Mapping[str, float]] = None,
    noise: bool = True,
    seed: int = 1,
    reading: str = "printed",
) -> Dict[str, Any]:
    """Levenberg-Marquardt calibration of the identifiable parameters,
    starting from Table I.

    ``measurements``: a list of dicts ``name``, ``design`` (SI dict over
    Table I, see :data:`DESIGN_FIELDS`), ``pressure`` (Pa), ``u_z`` (m),
    ``phi_z`` (rad). Without it, synthetic measurements of C1-C3 from the
    model at ``truth`` (a materials dict over Table I; default
    :data:`CALIBRATED`), with Gaussian noise of 20 um / 0.5 deg (the paper's
    accuracies) unless ``noise=False``, seeded by ``seed``; the
    ``verification`` list then holds the maximum errors (m, rad) on V1-V7
    before and after.

    Returns ``estimate`` and ``nominal`` (materials dicts), ``names``,
    ``fitted`` (bool array: the identifiable parameters; the others stay at
    Table I), ``std_dev`` (NaN for the unfitted), ``covariance`` (6, 6),
    ``singular_values``, the solver's ``status``, ``converged``,
    ``iterations``, ``initial_cost``, ``final_cost``, ``reduced_chi2``,
    ``residuals``, and ``reading`` (:data:`READINGS`: the model's reading of
    eqs. 9-10, for the synthetic measurements and the fit alike).
    """
    m: Optional[List[Dict[str, Any]]] = None
    if measurements is not None:
        m = []
        for x in measurements:
            item: Dict[str, Any] = {}
            for key, value in x.items():
                if key in ("pressure", "u_z", "phi_z"):
                    item[key] = np.asarray(value, dtype=float)
                elif key == "design":
                    item[key] = dict(value)
                else:
                    item[key] = value
            m.append(item)
    t = None if truth is None else dict(truth)
    return dict(wren_calibrate(m, t, noise, seed, reading))


def design_search(
    levels: Tuple[int, int, int, int, int] = (3, 10, 3, 3, 8),
    refine: int = 5,
    keep: int = 10,
    materials: Optional[Mapping[str, float]] = None,
    min_rotation_deg: float = 15.0,
    max_translation: float = 1e-4,
    pressure: float = 1e5,
    reading: str = "printed",
) -> Dict[str, Any]:
    """Search Table II's workspace for rotary actuators (section V):
    ``max |phi_z| > min_rotation_deg`` and ``max |u_z| < max_translation``
    (m) over ``[0, pressure]`` (Pa), with :data:`CALIBRATED` materials
    (``materials`` replaces fields).

    A grid of ``levels`` values of ``t0, theta0, t_vw, w_vw, n``, then a
    compass search from the ``refine`` best. Returns ``best`` (a list of
    dicts: ``design`` SI, ``max_abs_u_z`` m, ``max_abs_phi_z`` rad, ``u_z``,
    ``phi_z`` at ``pressure``, ``score`` (> 1 iff the goal is met),
    ``feasible``), and the counts ``grid_evaluated``, ``grid_feasible``,
    ``skipped``, ``refine_evaluated``, ``diverged``, and ``reading``
    (:data:`READINGS`, the model's reading of eqs. 9-10).
    """
    mat = None if materials is None else dict(materials)
    lv = tuple(int(x) for x in levels)
    if len(lv) != 5:
        raise ValueError(f"levels: expected 5 counts (t0, theta0, t_vw, w_vw, n), got {len(lv)}")
    return dict(
        wren_design_search(
            (lv[0], lv[1], lv[2], lv[3], lv[4]),
            refine,
            keep,
            mat,
            min_rotation_deg,
            max_translation,
            pressure,
            reading,
        )
    )


# --------------------------------------------------------------------------
# seed 002's figures


def _axes(ax: Any, figsize: Tuple[float, float] = (5.0, 4.0)) -> Tuple[Any, Any]:
    if ax is not None:
        return ax.figure, ax
    fig = _figure(figsize)
    return fig, fig.add_subplot()


def _figure(figsize: Tuple[float, float]) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover
        raise ImportError('the wren plots need matplotlib: pip install "softskin[plot]"') from None
    return Figure(figsize=figsize, layout="constrained")


def _axes_pair(ax: Any, figsize: Tuple[float, float]) -> Tuple[Any, Any, Any]:
    """A figure with two panels side by side, or the figure of ``ax``, a
    pair of axes."""
    if ax is not None:
        a, b = ax
        return a.figure, a, b
    fig = _figure(figsize)
    a, b = fig.subplots(1, 2)
    return fig, a, b


def _check_reading(reading: str) -> str:
    # the Rust side checks it too; this names it before any work is done
    if reading not in READINGS:
        raise ValueError(f"reading: unknown reading {reading!r}: expected one of {', '.join(READINGS)}")
    return reading


def _model_label(reading: str) -> str:
    return f"model ({reading} reading)"


def plot_fig3(theta0_deg: Optional[Sequence[float]] = None, ax: Any = None) -> Any:
    """Fig. 3: the unwrapped Wren mechanism's output paths (eqs. 1-4,
    ``L = 40 mm``, ``R = 12 mm``), the top's translation ``u_z`` (mm) against
    its rotation ``phi_z`` (deg), one curve per leg angle (default the
    figure's 5, 15, ..., 85 deg). Pure kinematics: no shell model runs, so
    there is no ``reading``."""
    f = fig3(theta0_deg)
    fig, ax = _axes(ax, (6.0, 4.5))
    for k, t in enumerate(np.degrees(f["theta0"])):
        ax.plot(np.degrees(f["phi_z"][k]), f["u_z"][k] * 1e3, label=f"θ0 = {t:.0f}°")
    ax.set_title("Seed 002 Fig. 3: output paths of the\nunwrapped Wren mechanism (eqs. 1-4)")
    ax.set_xlabel("rotation φz (deg)")
    ax.set_ylabel("translation uz (mm)")
    ax.grid(True, alpha=0.3)
    ax.legend(title="model (eq. 4, L = 40 mm, R = 12 mm)", fontsize="small", ncol=2)
    return fig


# Fig. 5's pressures (bar)
_FIG5_PRESSURES_BAR = (0.2, 0.4, 0.6, 0.8, 1.0)


def plot_fig5(
    pressures_bar: Sequence[float] = _FIG5_PRESSURES_BAR,
    theta0_deg: Optional[Sequence[float]] = None,
    reading: str = "printed",
    ax: Any = None,
) -> Any:
    """Fig. 5: the top's translation ``u_z`` (mm, left panel) and rotation
    ``phi_z`` (deg, right panel) of Table I's actuator against the leg angle
    ``theta0`` (default 40-85 deg every 1 deg, the design workspace), one
    curve per pressure (default the figure's 0.2-1 bar), under ``reading``.
    The paper's claim is drawn on the translation panel: ``u_z ~ 0`` at
    ``theta0 ~ 55 deg`` for any pressure (section III.C). ``ax``: a pair of
    axes ``(u_z, phi_z)`` to draw into."""
    _check_reading(reading)
    th = np.arange(40.0, 85.5, 1.0) if theta0_deg is None else np.asarray(theta0_deg, dtype=float)
    fig, a, b = _axes_pair(ax, (10.0, 4.4))
    for bar in pressures_bar:
        runs = [simulate(float(t), pressure=float(bar) * 1e5, reading=reading) for t in th]
        label = f"{_model_label(reading)}, {bar:g} bar"
        a.plot(th, [r["u_z"][-1] * 1e3 for r in runs], label=label)
        b.plot(th, [np.degrees(r["phi_z"][-1]) for r in runs], label=label)
    a.axhline(0.0, color="0.5", lw=0.8)
    a.axhspan(-0.5, 0.5, color="0.85", alpha=0.5, label="|uz| <= 0.5 mm (our tolerance)")
    a.axvline(55.0, color="k", ls="--", lw=1.2,
              label="paper (seed 002 Fig. 5): uz ≈ 0 at θ0 ≈ 55°\nfor any pressure")
    a.plot([55.0], [0.0], "k*", ms=12)
    a.set_title(f"Seed 002 Fig. 5: translation, Table I ({reading} reading)")
    a.set_ylabel("translation uz (mm)")
    b.set_title(f"Seed 002 Fig. 5: rotation, Table I ({reading} reading)")
    b.set_ylabel("rotation φz (deg)")
    for x in (a, b):
        x.set_xlabel("leg angle θ0 (deg)")
        x.grid(True, alpha=0.3)
    # the paper's claim on the translation panel, the pressures (same
    # colours in both panels) on the rotation panel
    paper = [h for h in a.get_lines() + a.patches if not h.get_label().startswith(("model", "_"))]
    a.legend(handles=paper, fontsize="small", loc="upper right")
    b.legend(fontsize="small", loc="lower right")
    return fig


def plot_fig6(
    dnu: float = 0.1,
    theta0_levels: int = 10,
    reading: str = "printed",
    ax: Any = None,
) -> Any:
    """Fig. 6 at one ``dnu``: condition (14)'s admissible ``dE`` (MPa) over
    the leg angle ``theta0`` (``theta0_levels`` values over 40-85 deg, the
    other design parameters at Table II's corners), per row (translation,
    rotation), under ``reading``. Drawn as the paper's: ``dE ~ 0`` at
    ``theta0 ~ 40 deg`` and the ``dE = 75 MPa`` it sets for the reduced
    workspace ``theta0`` in [70, 85] deg (section IV.B)."""
    _check_reading(reading)
    acc = accuracy(theta0_levels=theta0_levels, dnu=[0.0, float(dnu)], reference_dnu=float(dnu), reading=reading)
    th = np.degrees(acc["theta0"])
    fig, ax = _axes(ax, (6.0, 4.2))
    m = _model_label(reading)
    ax.plot(th, acc["de_max_u_z"][:, 1] / 1e6, "o-", label=f"{m}: uz row")
    ax.plot(th, acc["de_max_phi_z"][:, 1] / 1e6, "s-", label=f"{m}: φz row")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.plot([70.0, 85.0], [75.0, 75.0], color="C3", ls="--", lw=1.5,
            label="paper (seed 002 section IV.B): dE = 75 MPa set for θ0 in [70, 85]°")
    ax.axvspan(70.0, 85.0, color="C3", alpha=0.08, label="reduced workspace θ0 in [70, 85]° (section IV.B)")
    ax.plot([40.0], [0.0], "k*", ms=12, label="paper (seed 002 Fig. 6): dE ≈ 0 at θ0 ≈ 40°")
    ax.set_title(f"Seed 002 Fig. 6: condition (14) at Δν = {dnu:g} ({reading} reading)")
    ax.set_xlabel("leg angle θ0 (deg)")
    ax.set_ylabel("admissible ΔE (MPa)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def plot_fig10(reading: str = "printed", ax: Any = None) -> Any:
    """Fig. 10's comparison at 0.92 bar: the rotation ``|phi_z|`` (deg, left
    panel) and translation ``|u_z|`` (mm, right panel) of Table V's R1-R3
    with the paper's calibrated moduli (:data:`CALIBRATED`), under
    ``reading``, as bars; R2's measured 13 deg / 0.33 mm (section V) drawn
    as the paper's values, with the paper's targeted accuracy 5 deg /
    0.3 mm (eq. 18) as error bars. Magnitudes: the paper gives no signs
    (the model's signs are in the bar labels). ``ax``: a pair of axes."""
    from . import paper

    _check_reading(reading)
    t5 = paper.load("seed002_table5_rotary_actuators")
    res = paper.quantities("seed002_results")
    p = res["R2_pressure"] * 1e5
    names: List[str] = []
    rot: List[float] = []
    trans: List[float] = []
    for i, name in enumerate(t5["actuator"]):
        design = {
            "t0": float(t5["t0"][i]) * 1e-3,
            "theta0": float(np.radians(float(t5["theta0"][i]))),
            "t_vw": float(t5["t_vw"][i]) * 1e-3,
            "w_vw": float(t5["w_vw"][i]) * 1e-3,
            "n": int(t5["n"][i]),
        }
        sim = simulate(pressure=p, design=design, materials=CALIBRATED, reading=reading)
        names.append(str(name))
        rot.append(float(np.degrees(sim["phi_z"][-1])))
        trans.append(float(sim["u_z"][-1] * 1e3))
    fig, a, b = _axes_pair(ax, (10.0, 4.8))
    x = np.arange(len(names))
    r2 = names.index("R2")
    m = f"{_model_label(reading)}, calibrated"
    for panel, vals, paper_val, tol, unit, what in (
        (a, rot, res["R2_rotation"], res["desired_accuracy_rotation"], "deg", "rotation |φz|"),
        (b, trans, res["R2_translation"], res["desired_accuracy_translation"], "mm", "translation |uz|"),
    ):
        bars = panel.bar(x, np.abs(vals), width=0.6, color="C0", label=m)
        panel.bar_label(bars, labels=[f"{v:+.2f}" for v in vals], fontsize="small")
        panel.errorbar([x[r2]], [paper_val], yerr=[tol], fmt="r*", ms=14, capsize=6,
                       label=f"paper (seed 002 section V): R2 measured {paper_val:g} {unit}\n"
                       f"(± {tol:g} {unit}: the accuracy targeted, eq. 18)")
        panel.set_xticks(x, names)
        panel.set_xlabel("actuator (Table V)")
        panel.set_ylabel(f"{what} ({unit})")
        panel.set_title(f"Seed 002 Fig. 10: {what.split()[0]} at {p / 1e5:g} bar\n({reading} reading)")
        panel.grid(True, axis="y", alpha=0.3)
        panel.set_ylim(0, max(max(np.abs(vals)), paper_val + tol) * 1.55)
        panel.legend(fontsize="small", loc="upper left")
    return fig
