"""Hyperelastic laws of the host silicones (``softskin_core::materials``).

>>> import softskin.materials as sm
>>> m = sm.preset("dragonskin10")
>>> m.law, round(m.e0)
('Yeoh', 216000)
>>> m.uniaxial_stress([1.0, 1.5])  # nominal stress, Pa  # doctest: +SKIP

Every law is incompressible and isotropic. The stresses are nominal (first
Piola-Kirchhoff, force per undeformed area, Pa) in the three standard tests:
uniaxial ``(l, l^-1/2, l^-1/2)``, equibiaxial ``(l, l, l^-2)`` (per loaded
direction) and planar / pure shear ``(l, 1, 1/l)``. ``stretch`` is a float
(a float is returned) or anything ``numpy.asarray`` takes (an array of the
same shape is returned). A stretch that is not finite and positive, or an
unknown mode, is a ``ValueError``.

:func:`fit` fits a law (neo-Hookean, Mooney-Rivlin, Yeoh, Ogden) to
stress-stretch curves (``softskin_fit::material_fit``):

>>> import numpy as np
>>> l = np.linspace(1.0, 2.0, 30)
>>> r = sm.fit("yeoh", [("uniaxial", l, m.uniaxial_stress(l))])
>>> [round(c) for c in r.values]  # Pa
[36000, 250, 23]
>>> r.solver["converged"], r.stable
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from ._softskin import Material, material_names, material_preset

__all__ = ["FitResult", "Material", "fit", "names", "preset"]


def preset(name: str) -> Material:
    """The preset material ``name`` (ASCII case ignored; see :func:`names`)."""
    return material_preset(name)


def names() -> List[str]:
    """The material presets' names: ecoflex0050, dragonskin10, ..."""
    return material_names()


#: The modes' canonical names (``"biaxial"`` is accepted as ``"equibiaxial"``).
_MODES = {"uniaxial": "uniaxial", "biaxial": "equibiaxial", "equibiaxial": "equibiaxial", "planar": "planar"}


@dataclass(frozen=True)
class FitResult:
    """A law fitted to stress-stretch curves by :func:`fit`.

    ``material`` is a :class:`Material` (name ``"fit"``) usable like a
    preset. ``names``, ``units`` (``"Pa"`` or ``"-"``), ``values``, ``std``
    (standard deviations) and ``covariance`` (``(p, p)``) are in the law's
    parameter order (Ogden: all ``mu_i``, then all ``alpha_i``, terms in
    increasing ``alpha``). Without ``sigma`` the covariance is scaled by the
    residual variance. ``rms`` (Pa) and ``r2`` measure the fit; ``solver``
    reports ``method``, ``status``, ``converged``, ``iterations``, ``cost``,
    ``final_step`` and ``starts`` as they are; ``stable`` is the Drucker check
    (``dP/dl > 0`` in all three modes over the fitted stretch range), with
    details in ``drucker``; ``ranges`` maps each fitted mode to its stretch
    range ``(min, max)`` (``l = 1`` included); ``warnings`` lists what to know
    before trusting the fit.
    """

    material: Material
    law: str
    convention: Optional[str]
    names: List[str]
    units: List[str]
    values: np.ndarray
    std: np.ndarray
    covariance: np.ndarray
    points: int
    sigma_given: bool
    residual_variance: float
    rms: float
    r2: float
    solver: Dict[str, Any]
    stable: bool
    drucker: Dict[str, Any]
    ranges: Dict[str, Tuple[float, float]]
    inadmissible: Optional[str]
    warnings: List[str]

    @property
    def parameters(self) -> Dict[str, float]:
        """The fitted values by name (Pa or dimensionless)."""
        return {n: float(v) for n, v in zip(self.names, self.values)}

    @property
    def converged(self) -> bool:
        """True when the solver reports convergence."""
        return bool(self.solver["converged"])

    def extrapolation_warning(self, mode: str, stretch: float) -> Optional[str]:
        """The warning for using the law at ``stretch`` of ``mode`` outside the
        fitted data (or in a mode without data), or None inside the range."""
        key = _MODES.get(mode.lower())
        if key is None:
            raise ValueError(f"mode: expected 'uniaxial', 'biaxial' ('equibiaxial') or 'planar', got {mode!r}")
        if not (math.isfinite(stretch) and stretch > 0):
            raise ValueError(f"stretch: must be finite and > 0, got {stretch}")
        if key not in self.ranges:
            return f"{key}: no {key} curve was fitted; the law's {key} response is a prediction (extrapolation)"
        lo, hi = self.ranges[key]
        tol = 1e-12
        if stretch < lo * (1 - tol) or stretch > hi * (1 + tol):
            return f"{key} stretch {stretch}: outside the fitted range [{lo}, {hi}] (extrapolation)"
        return None


def fit(
    law: str,
    curves: Sequence[Any],
    *,
    terms: int = 1,
    convention: str = "classic",
    max_iters: int = 200,
    ogden_starts: int = 4,
) -> FitResult:
    """Fits ``law`` (``"neo-hookean"``, ``"mooney-rivlin"``, ``"yeoh"`` or
    ``"ogden"`` with ``terms`` terms in ``convention`` ``"classic"``
    ``W = sum mu_i/alpha_i (...)`` or ``"abaqus"`` ``2 mu_i/alpha_i^2``) to
    ``curves``: a list of ``(mode, stretch, stress)`` or ``(mode, stretch,
    stress, sigma)`` tuples, or dicts with those keys; ``mode`` is
    ``"uniaxial"``, ``"biaxial"`` or ``"planar"``, ``stress`` nominal (Pa),
    ``sigma`` its standard deviation (Pa; a float or an array; give it for
    every curve or none).

    The laws linear in their constants are solved exactly (linear least
    squares); Ogden by a grid search over the exponents and Gauss-Newton
    (argmin) from the best ``ogden_starts`` starts, at most ``max_iters``
    iterations each. Bad input is a ``ValueError`` naming the field.
    """
    raw = []
    for c in curves:
        if isinstance(c, dict):
            raw.append((c["mode"], c["stretch"], c["stress"], c.get("sigma")))
        else:
            raw.append(tuple(c))
    d = Material.fit(law, raw, terms, convention, max_iters, ogden_starts)
    return FitResult(**d)
