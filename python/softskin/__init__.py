"""softskin: shape estimation and control of soft robots driven by robotic skins.

The Rust models (``softskin._softskin``) on numpy arrays:

- :class:`Model` -- a preset or model file; ``mechanics`` (pressures -> equilibrium),
  ``mechanics_batch``, ``sensor_lengths``, ``top_points``;
- :class:`Chain` -- an arm of several segments (``chain_presets()``, a chain
  file); ``mechanics`` -> ``(n_segments, 4)`` states and the tip pose;
  :class:`ChainController` -- a tip position (or pose) or a segment's state
  -> every segment's pressures; :class:`ChainEstimator` -- every segment's
  sensor lengths -> every segment's state;
- :class:`Estimator` / :func:`estimate_batch` -- sensor lengths -> states;
- :class:`Controller` -- a desired state -> pressures;
- :func:`read_log` -- an MCAP log (``docs/log-format.md``) as a dict of
  numpy arrays per topic, with its model;
- :func:`replay` -- logs through the estimator into new MCAP files
  (``softskin replay``), many at once over the cores, without the GIL;
- :func:`diagnose` / :func:`factorial` -- where a model and data (a log or
  arrays) disagree, the missing effect named, added and scored on held-out
  samples; the C/G/F/I factorial study (plot: :func:`softskin.plot.diagnosis`).

Around them: :mod:`softskin.materials` (the host silicones' hyperelastic
laws), :mod:`softskin.fem` (a finite-element reference for the segment's
host bent by the skin's tensions; needs FElupe, imported on first use),
:mod:`softskin.wren` (seed 002's rotary Wren actuator),
:mod:`softskin.paper` (the seed papers' tables and
:func:`softskin.paper.compare`), :mod:`softskin.plot` (their figures; needs
matplotlib), and :func:`sweep` / :func:`tracking_error` (the paper's sweep
protocol and its error metric, eq. 20 over a run: the Rust rule, each
sample's mean over its visible markers, then the mean over samples).

Units are SI: m, Pa, N, rad. A state is ``[kx, ky, lambda, alpha_max]``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, Optional

import numpy as np
import numpy.typing as npt

from ._softskin import (
    Chain,
    ChainController,
    ChainEstimator,
    Command,
    Controller,
    ConvergenceError,
    Estimate,
    Estimator,
    MechanicsResult,
    Model,
    __version__,
    chain_presets,
    closed_loop,
    diagnose,
    estimate_batch,
    factorial,
    preset_source,
    presets,
    read_log,
    replay,
    tracking_error,
)
from . import materials, paper, wren

if TYPE_CHECKING:  # pragma: no cover
    from . import plot as plot

__all__ = [
    "Chain",
    "ChainController",
    "ChainEstimator",
    "Command",
    "Controller",
    "ConvergenceError",
    "Estimate",
    "Estimator",
    "MechanicsResult",
    "Model",
    "__version__",
    "chain_presets",
    "closed_loop",
    "diagnose",
    "estimate_batch",
    "factorial",
    "materials",
    "paper",
    "preset_source",
    "presets",
    "read_log",
    "replay",
    "sweep",
    "tracking_error",
    "wren",
]


def sweep(
    model: Model,
    actuator: int = 0,
    steps: int = 10,
    max_pressure: Optional[float] = None,
    points: Optional[npt.ArrayLike] = None,
) -> Dict[str, np.ndarray]:
    """The paper's sweep protocol for one actuator: it alone, ``0 -> P_max``.

    ``actuator`` is 0-based; ``steps + 1`` pressures evenly spaced from 0 to
    ``max_pressure`` (default: the model's limit), each solve warm-started
    from the previous one. Returns a dict of arrays: ``pressures``
    ``(N, n_actuators)``, ``states`` ``(N, 4)``, ``points`` ``(N, k, 3)``
    (the tracked points, default the eight rim markers), ``sensor_lengths``
    ``(N, n_sensors)``, ``travel`` ``(N, k)`` (each point's distance from
    its position at zero pressure, m).
    """
    na = model.n_actuators
    if not 0 <= actuator < na:
        raise ValueError(f"actuator: expected 0 to {na - 1}, got {actuator}")
    if steps < 1:
        raise ValueError(f"steps: expected >= 1, got {steps}")
    pmax = model.max_pressure if max_pressure is None else float(max_pressure)
    P = np.zeros((steps + 1, na))
    P[:, actuator] = np.linspace(0.0, pmax, steps + 1)
    S = model.mechanics_batch(P, strict=True)
    X = model.top_points(S, points)
    rest = model.top_points(model.mechanics(np.zeros(na)).state, points)
    return {
        "pressures": P,
        "states": S,
        "points": X,
        "sensor_lengths": model.sensor_lengths(S, P),
        "travel": np.linalg.norm(X - rest, axis=-1),
    }


def __getattr__(name: str) -> Any:
    # softskin.plot needs matplotlib (the "plot" extra): imported on first use
    if name == "plot":
        import importlib

        return importlib.import_module(".plot", __name__)
    raise AttributeError(f"module 'softskin' has no attribute {name!r}")
