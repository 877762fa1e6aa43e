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
- :func:`design_search` -- the search for rotary designs (section V).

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
    "accuracy",
    "calibrate",
    "design_search",
    "fig3",
    "identify",
    "simulate",
]

#: The fields of a design dict (SI): leg count, leg width and thickness (m),
#: leg angle (rad), chamber mid radius, wall thickness, length (m).
DESIGN_FIELDS = ("n", "w_vw", "t_vw", "theta0", "r0", "t0", "l0")

#: The fields of a materials dict (Pa, -), the parameters xi of section IV.
MATERIAL_FIELDS = ("e_vw", "e_tb", "g_vw", "g_tb", "nu_vw", "nu_tb")

#: The paper's identified TangoBlackPlus moduli (section IV.C), Pa.
CALIBRATED = {"e_tb": 1.05e6, "g_tb": 0.47e6}


def simulate(
    theta0_deg: float = 55.0,
    pressure: float = 1e5,
    load_steps: int = 200,
    nodes: int = 21,
    design: Optional[Mapping[str, float]] = None,
    materials: Optional[Mapping[str, float]] = None,
) -> Dict[str, np.ndarray]:
    """The top's motion over the ramp ``0 -> pressure`` (Pa) in ``load_steps`` steps.

    The design is Table I (``t0 = 3 mm, R0 = 12 mm, L0 = 40 mm, t_vw = 1 mm,
    w_vw = 2.5 mm, n = 12``) at leg angle ``theta0_deg``; ``design`` replaces
    any of :data:`DESIGN_FIELDS` (SI; its ``theta0`` in rad wins over
    ``theta0_deg``); ``materials`` replaces any of :data:`MATERIAL_FIELDS`
    of Table I (e.g. :data:`CALIBRATED`). Returns ``pressure`` (Pa), ``u_z`` (m), ``phi_z`` (rad),
    each ``(load_steps + 1,)`` starting at zero pressure. A bad design or
    setting is a ``ValueError`` (``theta0_deg`` outside (0, 180) deg, and
    ``load_steps`` above 20000 or ``nodes`` above 2100, included); a
    diverged run a ``ConvergenceError``.

    The model is the crate's default reading of eqs. 6-11 (the consistent,
    updated-Lagrangian one: strain along the deformed meridian, rotation
    integrated along it; docs/wren.md): with Table I the translation's zero
    is at about 43 deg at every pressure, not Fig. 5's ~55 deg.
    """
    d = None if design is None else dict(design)
    m = None if materials is None else dict(materials)
    out = wren_simulate(theta0_deg, pressure, load_steps, nodes, d, m)
    return {k: out[k] for k in ("pressure", "u_z", "phi_z")}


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


def identify(scaling: str = "paper", threshold: float = 1.0, de: float = 75e6, dnu: float = 0.1) -> Dict[str, Any]:
    """Identifiability on the calibration actuators C1-C3 (Tables III-IV).

    The identification Jacobian of all their measurements at Table I's
    values, scaled (``"paper"``: eq. 19's ``dxi`` with ``dE = 75 MPa``,
    ``dnu = 0.1``; ``"nominal"``: Table I's values) and reduced with
    ``threshold``. Returns ``names`` (the six parameters), ``singular_values``,
    ``identifiable`` (bool array), ``observability_index_o1`` and
    ``actuators``: per actuator ``name``, ``o1`` and the lowest pressure
    (Pa, or None) from which condition (15) holds with ``dE``, ``dnu``
    (``condition15_min_pressure``: both rows; ``_u_z``, ``_phi_z``: each row).
    """
    return dict(wren_identify(scaling, threshold, de, dnu))


def accuracy(
    theta0_levels: int = 10,
    levels: int = 2,
    pressures: Optional[Sequence[float]] = None,
    dnu: Optional[Sequence[float]] = None,
    reference_dnu: float = 0.1,
    theta0_min_deg: float = 40.0,
    theta0_max_deg: float = 85.0,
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
    ``theta0`` in [70, 85] deg (the paper sets 75 MPa).
    """
    p = None if pressures is None else [float(x) for x in pressures]
    d = None if dnu is None else [float(x) for x in dnu]
    return dict(
        wren_accuracy(theta0_levels, levels, p, d, reference_dnu, theta0_min_deg, theta0_max_deg)
    )


def calibrate(
    measurements: Optional[Sequence[Mapping[str, Any]]] = None,
    truth: Optional[Mapping[str, float]] = None,
    noise: bool = True,
    seed: int = 1,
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
    ``residuals``.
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
    return dict(wren_calibrate(m, t, noise, seed))


def design_search(
    levels: Tuple[int, int, int, int, int] = (3, 10, 3, 3, 8),
    refine: int = 5,
    keep: int = 10,
    materials: Optional[Mapping[str, float]] = None,
    min_rotation_deg: float = 15.0,
    max_translation: float = 1e-4,
    pressure: float = 1e5,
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
    ``skipped``, ``refine_evaluated``, ``diverged``.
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
        )
    )
