"""Seed 002's rotary soft actuator (``softskin-wren``): a chamber reinforced
by a compliant Wren mechanism.

- :func:`simulate` -- the incremental finite-difference shell model
  (eqs. 5-11, Table I materials): the top's axial displacement and rotation
  over a pressure ramp;
- :func:`fig3` -- the unwrapped mechanism's output paths (eqs. 1-4, Fig. 3).

Units are SI: Pa, m, rad (the leg angle arguments are in degrees, as in the
paper). ``theta0`` is measured from the circumferential direction (90 deg =
axial legs).
"""

from __future__ import annotations

from typing import Dict, Mapping, Optional, Sequence

import numpy as np

from ._softskin import wren_fig3, wren_simulate

__all__ = ["DESIGN_FIELDS", "fig3", "simulate"]

#: The fields of a design dict (SI): leg count, leg width and thickness (m),
#: leg angle (rad), chamber mid radius, wall thickness, length (m).
DESIGN_FIELDS = ("n", "w_vw", "t_vw", "theta0", "r0", "t0", "l0")


def simulate(
    theta0_deg: float = 55.0,
    pressure: float = 1e5,
    load_steps: int = 200,
    nodes: int = 21,
    design: Optional[Mapping[str, float]] = None,
) -> Dict[str, np.ndarray]:
    """The top's motion over the ramp ``0 -> pressure`` (Pa) in ``load_steps`` steps.

    The design is Table I (``t0 = 3 mm, R0 = 12 mm, L0 = 40 mm, t_vw = 1 mm,
    w_vw = 2.5 mm, n = 12``) at leg angle ``theta0_deg``; ``design`` replaces
    any of :data:`DESIGN_FIELDS` (SI; its ``theta0`` in rad wins over
    ``theta0_deg``). Returns ``pressure`` (Pa), ``u_z`` (m), ``phi_z`` (rad),
    each ``(load_steps + 1,)`` starting at zero pressure. A bad design or
    setting is a ``ValueError``; a diverged run a ``ConvergenceError``.
    """
    d = None if design is None else dict(design)
    out = wren_simulate(theta0_deg, pressure, load_steps, nodes, d)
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
