"""Seed 001's actuator study: a PneuNet bending actuator solved with FElupe,
and a reduced-order bending model (Rust, ``softskin-spa``).

Seed 001 compares Dragon Skin 10 and 30 in a PneuNet bending actuator under
0-30 kPa with gravity (Yeoh laws, finite elements), fixed at one end. This module builds that
study on a real FEM engine, FElupe (an optional extra: ``pip install
"softskin[spa]"``; imported on first use, so the reduced-order model works
without it):

- :class:`PneuNetGeometry` -- the actuator's dimensions (m): seed 001
  Table 1 (length 120 mm, height 19 mm) and documented assumptions where the
  seed is silent;
- :class:`FemSettings` -- mesh density, formulation, density, Newton settings;
- :func:`mesh` -- the hexahedral mesh with its rectangular chambers;
- :func:`solve` -- a pressure sweep for any material preset in seed 001's
  setup (or another orientation, or gravity off), as a
  :class:`PneuNetResult` (the rest state under gravity; tip displacement,
  bending angle from the undeformed shape and from the rest state, peak
  principal strain and von Mises stress per pressure, with the solver's
  status);
- :func:`compare` -- seed 001 Table 4 for our run beside the printed values,
  signed differences, tolerance and verdict (the table cannot hold as
  printed with one reference for its angle and deformation);
- :func:`paper_rows` -- seed 001 numbers our models predict, in the shape of
  :class:`softskin.paper.Comparison`;
- :func:`reduced_order` -- the Rust moment-balance model (Polygerinos et al.
  2015 style), calibrated against the FEM runs
  (:data:`CALIBRATION`), microseconds per design;
- ``plot_*`` -- seed 001 Figs. 3-14 where our run gives the same quantity
  (matplotlib; each returns a :class:`matplotlib.figure.Figure`).

Units are SI throughout (m, Pa, rad, kg/m^3, m/s^2); the plots show mm and
kPa as the seed does.

Coordinates: ``x`` along the length (fixed end at ``x = 0``), ``y`` across
the width, ``z`` up the height; the chambers open upward from the base
(``z = 0`` to ``base``), so the base is the strain-limiting layer and the
actuator bends toward ``-z``. A positive bending angle is a curl toward the
base.

Seed 001's setup (section III.B, :func:`solve`'s defaults): "a fixed support
was applied at one end" (every node of the face ``x = 0``), "pressure of
30 kPa ... into the channels on the inner walls" (every chamber's inner
faces), "standard earth gravity of 9.806 m/s^2 ... in the negative Y
direction", a static nonlinear analysis. Where it is silent we assume
(``docs/spa.md``): its Y is the height axis (a SolidWorks part drawn on its
front or top plane with the chambers built on the base; its Figs. 3-8 show
the length horizontal, fixed end left), so the actuator is a horizontal
cantilever with its chambers up and gravity toward the base
(``orientation="chambers_up"``, gravity ``(0, 0, -9.806)``); the actuator
first rests under gravity (0 kPa, the *rest state*), then the pressure
rises. Table 4's "max deformation" is read as the largest displacement from
the undeformed (CAD) shape (what ANSYS's "total deformation" is, gravity's
droop included) and its bending angle as the bending the pressure adds to
the rest state: the one reading under which both can hold (a 36 deg arc
from the straight shape moves a 120 mm tip 37 mm, not 0.161 m; arithmetic
in ``docs/spa.md``). Both angles are reported (``bending_angle``,
``bending_angle_from_rest``); the other orientations and gravity off are
``solve`` options (:data:`ORIENTATIONS`).

The finite-element model (the choices, documented in ``docs/spa.md``):

- Linear hexahedra on a structured grid; the chambers and the gaps between
  them are cells left out (rectangular chambers, the seed's CAD is not
  published). Every wall is ``wall_elements`` cells thick.
- Nearly incompressible Yeoh solid: FElupe's
  :class:`~felupe.SolidBodyNearlyIncompressible` (a three-field ``u/p/J``
  formulation, ``p`` and ``J`` constant per cell and condensed out, which
  FElupe recommends for hexahedra) with the isochoric Yeoh energy
  ``W = C1 (I1b-3) + C2 (I1b-3)^2 + C3 (I1b-3)^3`` (seed 001 eq. 4 in its
  correct ``I1``-only form, ``shared/spec/parameters.md``) and bulk modulus
  ``K = bulk_ratio * mu0``, ``mu0 = 2 C1`` (default ratio 1000, Poisson's
  ratio 0.4995).
- Cavity pressure as a follower load on the chamber walls
  (:class:`~felupe.SolidBodyPressure`, per deformed area); gravity as a body
  force ``rho g``. Gravity is applied first (ramped: the rest state), then
  the pressure, with automatic cutbacks when Newton's method fails.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from . import materials
from ._softskin import spa_calibration as _spa_calibration

__all__ = [
    "CALIBRATION",
    "FemSettings",
    "PneuNetGeometry",
    "PneuNetMesh",
    "PneuNetResult",
    "ReducedOrderResult",
    "compare",
    "mesh",
    "paper_rows",
    "plot_bending_angle_vs_pressure",
    "plot_deformation",
    "fit_calibration",
    "plot_deformation_vs_pressure",
    "plot_strain_vs_pressure",
    "plot_stress_strain",
    "plot_stress_vs_pressure",
    "reduced_order",
    "solve",
    "DENSITY",
    "FEM_TOLERANCE",
    "GAIN_TOLERANCE",
    "ORIENTATIONS",
    "STANDARD_GRAVITY",
    "gravity_vector",
]

#: Density of cured Dragon Skin 10 / 30 (kg/m^3): Smooth-On's datasheets
#: give a specific gravity of 1.07 (10) and 1.08 (30); 1070 is used for every
#: preset unless :class:`FemSettings` says otherwise.
DENSITY = 1070.0

#: The reduced-order model's calibration factors (Rust
#: ``Calibration::FEM``): ``pressure_factor`` (scales the pressure moment)
#: fitted by least squares on the bending angles of the finer FEM sweeps of
#: ``docs/spa.md`` (gravity off, Dragon Skin 10 and 30, 0-30 kPa) with
#: ``strain_factor`` (the wall stretch per curvature) held at 1; RMS error
#: 6.4 deg, largest 8.9 deg (see :func:`reduced_order`, :func:`fit_calibration`).
CALIBRATION: Dict[str, float] = dict(_spa_calibration())


def _felupe() -> Any:
    try:
        return importlib.import_module("felupe")
    except ImportError:  # pragma: no cover
        raise ImportError(
            'softskin.spa\'s FEM needs FElupe: pip install "softskin[spa]" (or felupe)'
        ) from None


# --------------------------------------------------------------------------
# geometry and mesh


@dataclasses.dataclass(frozen=True)
class PneuNetGeometry:
    """A PneuNet bending actuator with rectangular chambers (all lengths m).

    Seed 001 Table 1 gives the length (120 mm) and height (19 mm); its width
    cell is not legible and its chamber layout is not published, so the rest
    are assumptions in the proportions of the fast PneuNet (Mosadegh et al.
    2014): ``n_chambers`` boxes of wall thickness ``wall`` on a solid
    ``base`` (the strain-limiting layer), separated by open ``gap`` slots
    down to the base, with solid end blocks of length ``end``. The chamber
    length along ``x`` follows from the rest (:attr:`chamber_length`). The
    air pipe (Table 1: 116 mm x 2 mm) is left out: every chamber gets the
    same pressure, which is what a connecting channel gives in statics.
    """

    length: float = 0.120
    """Total length ``L`` (m), seed 001 Table 1."""
    height: float = 0.019
    """Total height ``H`` (m), seed 001 Table 1."""
    width: float = 0.020
    """Total width ``W`` (m); assumption (illegible in seed 001 Table 1)."""
    n_chambers: int = 8
    """Number of chambers; assumption."""
    wall: float = 0.003
    """Thickness (m) of every chamber wall: end walls, side walls, roof;
    assumption."""
    base: float = 0.005
    """Thickness (m) of the solid base under the chambers (the strain-limiting
    layer); assumption."""
    gap: float = 0.002
    """Length (m) of the open slot between neighbouring chambers; assumption."""
    end: float = 0.005
    """Length (m) of the solid block at each end; assumption."""

    def validate(self) -> None:
        """Raises ``ValueError`` naming the first bad field."""
        for name in ("length", "height", "width", "wall", "base", "gap", "end"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"geometry.{name}: must be finite and > 0, got {v!r}")
        if not (isinstance(self.n_chambers, int) and self.n_chambers >= 1):
            raise ValueError(f"geometry.n_chambers: must be an int >= 1, got {self.n_chambers!r}")
        if self.chamber_length <= 0:
            raise ValueError(
                "geometry.n_chambers: the chambers do not fit in the length "
                f"(chamber length {self.chamber_length:.4g} m)"
            )
        if self.chamber_height <= 0:
            raise ValueError(
                f"geometry.height: must exceed base + wall = {self.base + self.wall:.4g} m"
            )
        if self.chamber_width <= 0:
            raise ValueError(f"geometry.width: must exceed 2 wall = {2 * self.wall:.4g} m")

    @property
    def chamber_length(self) -> float:
        """Inner length of one chamber along ``x`` (m)."""
        n = self.n_chambers
        return (self.length - 2 * self.end - (n - 1) * self.gap) / n - 2 * self.wall

    @property
    def chamber_height(self) -> float:
        """Inner height of a chamber (m): ``height - base - wall``."""
        return self.height - self.base - self.wall

    @property
    def chamber_width(self) -> float:
        """Inner width of a chamber (m): ``width - 2 wall``."""
        return self.width - 2 * self.wall

    def chambers(self) -> List[Tuple[float, float]]:
        """The chambers' inner ``(x0, x1)`` spans (m)."""
        out = []
        x = self.end
        for _ in range(self.n_chambers):
            out.append((x + self.wall, x + self.wall + self.chamber_length))
            x += 2 * self.wall + self.chamber_length + self.gap
        return out

    def gaps(self) -> List[Tuple[float, float]]:
        """The open slots' ``(x0, x1)`` spans (m)."""
        pitch = 2 * self.wall + self.chamber_length + self.gap
        x0 = self.end + 2 * self.wall + self.chamber_length
        return [(x0 + i * pitch, x0 + i * pitch + self.gap) for i in range(self.n_chambers - 1)]

    def as_dict(self) -> Dict[str, Any]:
        """The fields as a dict (what the Rust model takes)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclasses.dataclass(frozen=True)
class FemSettings:
    """Mesh density, formulation and solver settings of :func:`solve`."""

    element_size: float = 0.004
    """Largest element edge (m) away from the walls."""
    wall_elements: int = 1
    """Elements through each wall's thickness (the base gets at least as many)."""
    bulk_ratio: float = 1000.0
    """Bulk modulus over small-strain shear modulus, ``K / mu0`` (1000 gives
    Poisson's ratio 0.4995)."""
    density: float = DENSITY
    """Mass density (kg/m^3) for gravity."""
    gravity_steps: int = 4
    """Increments in which gravity is ramped before the pressure."""
    tol: float = 1e-8
    """Newton tolerance on the residual norm relative to the reactions
    (FElupe's criterion)."""
    maxiter: int = 12
    """Newton iterations per increment before a cutback."""
    max_cutbacks: int = 6
    """Halvings of an increment before the sweep stops as not converged."""

    def validate(self) -> None:
        """Raises ``ValueError`` naming the first bad field."""
        for name in ("element_size", "bulk_ratio", "density", "tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"settings.{name}: must be finite and > 0, got {v!r}")
        for name in ("wall_elements", "gravity_steps", "maxiter"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"settings.{name}: must be an int >= 1, got {v!r}")
        if not (isinstance(self.max_cutbacks, int) and self.max_cutbacks >= 0):
            raise ValueError(f"settings.max_cutbacks: must be an int >= 0, got {self.max_cutbacks!r}")


def _subdivide(breaks: Sequence[float], h: float, thin: float, n_thin: int) -> np.ndarray:
    """Grid coordinates through ``breaks``: each interval cut into
    ``ceil(len / h)`` cells, and at least ``n_thin`` when it is no longer
    than ``thin`` (a wall)."""
    out = [breaks[0]]
    for a, b in zip(breaks[:-1], breaks[1:]):
        d = b - a
        n = max(1, int(math.ceil(d / h - 1e-9)))
        if d <= thin * (1 + 1e-9) or n < n_thin:
            n = max(n, n_thin)
        out.extend(np.linspace(a, b, n + 1)[1:])
    return np.array(out)


@dataclasses.dataclass
class PneuNetMesh:
    """The hexahedral mesh of a :class:`PneuNetGeometry` and its point sets."""

    points: np.ndarray
    """Node coordinates ``(n_points, 3)`` (m)."""
    cells: np.ndarray
    """Hexahedra ``(n_cells, 8)``, FElupe's node order."""
    cavity: np.ndarray
    """Boolean mask of the nodes on the chambers' inner surfaces."""
    fixed: np.ndarray
    """Boolean mask of the nodes on the fixed end ``x = 0``."""
    tip: np.ndarray
    """Boolean mask of the nodes on the free end ``x = L``."""

    @property
    def n_points(self) -> int:
        """Number of nodes."""
        return int(self.points.shape[0])

    @property
    def n_cells(self) -> int:
        """Number of hexahedra."""
        return int(self.cells.shape[0])


def mesh(
    geometry: Optional[PneuNetGeometry] = None, settings: Optional[FemSettings] = None
) -> PneuNetMesh:
    """The structured hexahedral mesh of ``geometry`` (default
    :class:`PneuNetGeometry`) at the density of ``settings``: a grid through
    every wall and chamber face, with the chambers' and gaps' cells removed.
    """
    g = geometry or PneuNetGeometry()
    s = settings or FemSettings()
    g.validate()
    s.validate()
    fem = _felupe()
    chambers, gaps = g.chambers(), g.gaps()
    xb = sorted({0.0, g.length, g.end, g.length - g.end, *[v for c in chambers for v in c],
                 *[v for c in gaps for v in c]})
    yb = [0.0, g.wall, g.width - g.wall, g.width]
    zb = [0.0, g.base, g.height - g.wall, g.height]
    n_base = max(s.wall_elements, int(math.ceil(g.base / g.wall * s.wall_elements - 1e-9)))
    x = _subdivide(xb, s.element_size, g.wall, s.wall_elements)
    y = _subdivide(yb, s.element_size, g.wall, s.wall_elements)
    z = np.concatenate(
        [np.linspace(0.0, g.base, n_base + 1)[:-1], _subdivide(zb[1:], s.element_size, g.wall, s.wall_elements)]
    )
    grid = fem.mesh.Grid(x, y, z)
    c = grid.points[grid.cells].mean(axis=1)
    keep = np.ones(len(grid.cells), dtype=bool)
    in_y = (c[:, 1] > g.wall) & (c[:, 1] < g.width - g.wall)
    in_z = (c[:, 2] > g.base) & (c[:, 2] < g.height - g.wall)
    for a, b in chambers:
        keep &= ~((c[:, 0] > a) & (c[:, 0] < b) & in_y & in_z)
    for a, b in gaps:
        keep &= ~((c[:, 0] > a) & (c[:, 0] < b) & (c[:, 2] > g.base))
    cells = grid.cells[keep]
    used = np.unique(cells)
    remap = np.full(len(grid.points), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    p = np.ascontiguousarray(grid.points[used])
    eps = 1e-9
    cav = np.zeros(len(p), dtype=bool)
    for a, b in chambers:
        cav |= (
            (p[:, 0] >= a - eps) & (p[:, 0] <= b + eps)
            & (p[:, 1] >= g.wall - eps) & (p[:, 1] <= g.width - g.wall + eps)
            & (p[:, 2] >= g.base - eps) & (p[:, 2] <= g.height - g.wall + eps)
        )
    return PneuNetMesh(
        points=p,
        cells=remap[cells],
        cavity=cav,
        fixed=np.abs(p[:, 0]) < eps,
        tip=np.abs(p[:, 0] - g.length) < eps,
    )


# --------------------------------------------------------------------------
# material


def _yeoh_constants(material: str) -> Tuple[float, float, float]:
    m = materials.preset(material)
    if m.law != "Yeoh":
        raise ValueError(f"material: softskin.spa needs a Yeoh preset, {m.name} is {m.law}")
    c1 = m.mu0 / 2.0
    # C2, C3 from the law itself: W(I1) along uniaxial tension, see _yeoh_from_preset
    return _yeoh_from_preset(m, c1)


def _yeoh_from_preset(m: Any, c1: float) -> Tuple[float, float, float]:
    """Recovers ``C2``, ``C3`` (Pa) of a Yeoh preset from its uniaxial
    stress: ``P = 2 (l - l^-2) (C1 + 2 C2 x + 3 C3 x^2)``, ``x = I1 - 3``
    (the Yeoh law's nominal stress), solved exactly at two stretches."""
    l = np.array([1.5, 2.5])
    x = (l - 1) ** 2 * (l + 2) / l
    w1 = np.asarray(m.uniaxial_stress(l), dtype=float) / (2 * (l - l**-2)) - c1
    a = np.array([[2 * x[0], 3 * x[0] ** 2], [2 * x[1], 3 * x[1] ** 2]])
    c2, c3 = np.linalg.solve(a, w1)
    return float(c1), float(c2), float(c3)


class _Yeoh:
    """The isochoric Yeoh energy ``W = C1 x + C2 x^2 + C3 x^3``,
    ``x = I1b - 3``, ``I1b = J^-2/3 tr C`` (seed 001 eq. 4, corrected), as a
    FElupe constitutive material (gradient and hessian in closed form).

    With ``G = dI1b/dF = 2 J^-2/3 (F - tr(C)/3 F^-T)`` and ``W1 = dW/dI1b``,
    ``W11 = d2W/dI1b2``: ``P = W1 G`` and ``A = W1 dG/dF + W11 G (x) G``;
    ``W1 dG/dF`` is the neo-Hookean hessian with ``mu = 2 W1``.
    """

    def __init__(self, c1: float, c2: float, c3: float) -> None:
        fem = _felupe()
        self._fem = fem
        self.c = (c1, c2, c3)
        self.kwargs: Dict[str, float] = {}
        self.x = [np.eye(3), np.zeros(0)]

    def _parts(self, F: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        m = self._fem.math
        c1, c2, c3 = self.c
        J = m.det(F)
        Jm23 = J ** (-2.0 / 3.0)
        trC = m.ddot(F, F)
        x = Jm23 * trC - 3.0
        w1 = c1 + (2.0 * c2 + 3.0 * c3 * x) * x
        w11 = 2.0 * c2 + 6.0 * c3 * x
        iFT = m.transpose(m.inv(F, J))
        G = 2.0 * Jm23 * (F - trC / 3.0 * iFT)
        return G, w1, w11

    def gradient(self, x: List[np.ndarray], **kwargs: Any) -> List[np.ndarray]:
        G, w1, _ = self._parts(x[0])
        return [w1 * G, x[-1]]

    def hessian(self, x: List[np.ndarray], **kwargs: Any) -> List[np.ndarray]:
        F = x[0]
        G, w1, w11 = self._parts(F)
        A = self._fem.NeoHooke(mu=2.0 * w1)._hessian([F])[0]
        return [A + w11 * self._fem.math.dya(G, G)]


# --------------------------------------------------------------------------
# solve


@dataclasses.dataclass
class PneuNetResult:
    """A pressure sweep of :func:`solve`: one entry per requested pressure.

    Entries the solver did not reach (``converged`` False) are NaN; ``status``
    says why. Strains are engineering (nominal) strains, stresses Cauchy.
    """

    material: str
    """The material preset."""
    geometry: PneuNetGeometry
    """The actuator."""
    settings: FemSettings
    """The mesh and solver settings."""
    pressure: np.ndarray
    """Cavity pressures (Pa), ``(n,)``."""
    converged: np.ndarray
    """Whether each pressure was reached with a converged Newton solve."""
    tip: np.ndarray
    """Displacement of the free end's centroid (m), ``(n, 3)``."""
    tip_displacement: np.ndarray
    """``|tip|`` (m): the tip's displacement from the undeformed actuator."""
    max_displacement: np.ndarray
    """Largest nodal displacement (m) (seed 001's "total deformation")."""
    bending_angle: np.ndarray
    """Rotation of the free end about ``+y`` (rad), positive toward the base:
    ``atan2(dx/dZ, dz/dZ)`` of its deformed height direction."""
    peak_principal_strain: np.ndarray
    """Largest principal engineering strain ``lambda_max - 1`` over the
    quadrature points."""
    peak_von_mises: np.ndarray
    """Largest von Mises stress (Pa) over the quadrature points (seed 001
    eq. 3), from the deviatoric Cauchy stress."""
    stress_strain_strain: np.ndarray
    """Principal strain at the quadrature point of peak von Mises stress at
    the last pressure, per pressure (seed 001 Figs. 13-14's curve)."""
    stress_strain_stress: np.ndarray
    """Von Mises stress (Pa) there, per pressure."""
    newton_iterations: np.ndarray
    """Newton iterations spent reaching each pressure (all its increments)."""
    increments: np.ndarray
    """Increments (after cutbacks) spent reaching each pressure."""
    residual: np.ndarray
    """Final relative residual norm (FElupe's criterion) at each pressure."""
    status: str
    """``"converged"`` or what stopped the sweep."""
    n_points: int
    """Mesh nodes."""
    n_cells: int
    """Mesh hexahedra."""
    wall_time: float
    """Seconds spent in the solve (mesh and sweep)."""
    orientation: str
    """How the actuator lies relative to gravity (:data:`ORIENTATIONS`)."""
    gravity: np.ndarray
    """Gravitational acceleration (m/s^2) in the actuator's frame, ``(3,)``
    (zero: gravity off)."""
    rest_converged: bool
    """Whether the rest state (0 Pa, gravity on) converged; the ``rest_*``
    values are NaN when it did not."""
    rest_tip: np.ndarray
    """End-face centroid displacement (m) at rest (0 Pa under gravity) from
    the undeformed (CAD) shape, ``(3,)``."""
    rest_max_displacement: float
    """Largest nodal displacement (m) at rest."""
    rest_bending_angle: float
    """End-face rotation (rad) at rest: gravity's droop, positive toward the
    base."""
    rest_peak_principal_strain: float
    """Largest principal engineering strain at rest."""
    rest_peak_von_mises: float
    """Largest von Mises stress (Pa) at rest."""
    rest_stress_strain: Tuple[float, float]
    """``(strain, von Mises stress in Pa)`` at rest at the point of
    :attr:`stress_strain_strain`."""
    deformed_points: Optional[np.ndarray] = None
    """Node positions (m) at the last converged pressure, ``(n_points, 3)``."""
    cells: Optional[np.ndarray] = None
    """The mesh's hexahedra (for plotting)."""
    point_displacement: Optional[np.ndarray] = None
    """Nodal displacement magnitude (m) at the last converged pressure."""
    cell_von_mises: Optional[np.ndarray] = None
    """Von Mises stress (Pa) per cell (mean over its quadrature points) at
    the last converged pressure."""
    cell_strain: Optional[np.ndarray] = None
    """Largest principal engineering strain per cell (mean over its
    quadrature points) at the last converged pressure."""

    @property
    def all_converged(self) -> bool:
        """Whether every pressure converged."""
        return bool(np.all(self.converged))

    @property
    def bending_angle_from_rest(self) -> np.ndarray:
        """The pressure's bending (rad): the end face's rotation from the rest
        state (0 Pa under gravity), :attr:`bending_angle` minus
        :attr:`rest_bending_angle` (both about ``+y``, so they subtract)."""
        return self.bending_angle - self.rest_bending_angle

    @property
    def tip_from_rest(self) -> np.ndarray:
        """End-face centroid displacement (m) from the rest state, ``(n, 3)``."""
        return self.tip - self.rest_tip

    @property
    def tip_displacement_from_rest(self) -> np.ndarray:
        """``|tip_from_rest|`` (m)."""
        return np.asarray(np.linalg.norm(self.tip_from_rest, axis=1))


#: Standard gravity (m/s^2), seed 001 section III.B ("standard earth gravity
#: of 9.806 m/s2 ... in the negative Y direction").
STANDARD_GRAVITY = 9.806

#: How the actuator lies relative to gravity (:func:`solve`'s
#: ``orientation``): the unit vector of gravity in the actuator's frame
#: (``x`` along the length from the fixed end, ``z`` up the height from the
#: base to the roof).
ORIENTATIONS: Dict[str, Tuple[float, float, float]] = {
    # seed 001 III.B: fixed at one end, gravity along the CAD's -Y; the figures
    # show the length horizontal (fixed end left, free end right); Y is the
    # height axis of a SolidWorks part drawn on its front or top plane, the
    # chambers built on the base: a horizontal cantilever, chambers up
    "chambers_up": (0.0, 0.0, -1.0),
    # the same cantilever turned over: pressure bends it up, against gravity
    "chambers_down": (0.0, 0.0, 1.0),
    # hanging from its fixed end, free end down: gravity along the length
    "hanging": (1.0, 0.0, 0.0),
}


def gravity_vector(orientation: str = "chambers_up", gravity: float = STANDARD_GRAVITY) -> np.ndarray:
    """Gravitational acceleration (m/s^2) in the actuator's frame for an
    ``orientation`` of :data:`ORIENTATIONS` and a magnitude ``gravity``
    (m/s^2, ``>= 0``; 0 switches gravity off). Raises ``ValueError`` naming
    the bad argument."""
    if orientation not in ORIENTATIONS:
        raise ValueError(f"orientation: expected one of {sorted(ORIENTATIONS)}, got {orientation!r}")
    if not (isinstance(gravity, (int, float)) and math.isfinite(gravity) and gravity >= 0):
        raise ValueError(f"gravity: must be a finite magnitude >= 0 (m/s^2), got {gravity!r}")
    return float(gravity) * np.asarray(ORIENTATIONS[orientation], dtype=float)


def _end_rotation(ref: np.ndarray, cur: np.ndarray) -> float:
    """Rotation about ``+y`` of the end face: least-squares slope of the
    deformed ``x`` and ``z`` against the reference height ``Z``."""
    a = np.column_stack([np.ones(len(ref)), ref[:, 1], ref[:, 2]])
    coef, *_ = np.linalg.lstsq(a, cur[:, [0, 2]], rcond=None)
    dxdz, dzdz = coef[2]
    return float(math.atan2(dxdz, dzdz))


def solve(
    material: str = "dragonskin10",
    pressures: Optional[npt.ArrayLike] = None,
    geometry: Optional[PneuNetGeometry] = None,
    settings: Optional[FemSettings] = None,
    keep_field: bool = True,
    *,
    orientation: str = "chambers_up",
    gravity: float = STANDARD_GRAVITY,
) -> PneuNetResult:
    """Solves the PneuNet of ``geometry`` in ``material`` (a Yeoh preset of
    :func:`softskin.materials.names`) at each cavity pressure (Pa, ascending
    from >= 0; default 0-30 kPa in 5 kPa steps) in seed 001's setup
    (section III.B) by default: the end ``x = 0`` fixed (every node of that
    face), the pressure on the chambers' inner walls, and gravity.

    ``orientation`` (:data:`ORIENTATIONS`) is how the actuator lies relative
    to gravity: ``"chambers_up"`` (default, our reading of seed 001: a
    horizontal cantilever, chambers up, gravity along ``-z`` toward the
    base, the way the pressure bends it), ``"chambers_down"`` (turned over:
    the pressure bends it up against gravity) or ``"hanging"`` (from its
    fixed end, gravity along the length ``+x``). ``gravity`` is the
    magnitude (m/s^2, default :data:`STANDARD_GRAVITY` = 9.806, seed 001;
    ``0`` switches it off, and then the orientation does not matter).

    The rest state first: gravity ramped in ``settings.gravity_steps`` at
    0 Pa (the actuator as it lies unpressurised; the result's ``rest_*``
    fields, the reference of ``bending_angle_from_rest`` and
    ``tip_from_rest``), then each pressure from the previous one in one
    increment, halved on a failed Newton solve up to
    ``settings.max_cutbacks`` times; if that is not enough the sweep stops
    and the result says so (``status``, ``converged``). ``keep_field`` keeps
    the deformed mesh of the last pressure (for :func:`plot_deformation`).
    Bad arguments are ``ValueError`` naming them.
    """
    t_start = time.perf_counter()
    g = geometry or PneuNetGeometry()
    s = settings or FemSettings()
    P = np.linspace(0.0, 30e3, 7) if pressures is None else np.asarray(pressures, dtype=float).ravel()
    if P.size == 0 or not np.all(np.isfinite(P)) or np.any(P < 0) or np.any(np.diff(P) < 0):
        raise ValueError("pressures: must be finite, >= 0 and ascending")
    gvec = gravity_vector(orientation, gravity)
    c1, c2, c3 = _yeoh_constants(material)
    m = mesh(g, s)
    fem = _felupe()
    fmesh = fem.Mesh(m.points, m.cells, "hexahedron")
    region = fem.RegionHexahedron(fmesh)
    field = fem.FieldContainer([fem.Field(region, dim=3)])
    bregion = fem.RegionHexahedronBoundary(fmesh, mask=m.cavity)
    bfield = fem.FieldContainer([fem.Field(bregion, dim=3)])
    umat = _Yeoh(c1, c2, c3)
    solid = fem.SolidBodyNearlyIncompressible(umat, field, bulk=s.bulk_ratio * 2.0 * c1)
    cavity = fem.SolidBodyPressure(bfield)
    body = fem.SolidBodyForce(field, values=np.zeros(3), scale=s.density)
    bounds = {"fixed": fem.Boundary(field[0], mask=m.fixed)}
    dof0, dof1 = fem.dof.partition(field, bounds)
    ext0 = fem.dof.apply(field, bounds, dof0)
    splu = importlib.import_module("scipy.sparse.linalg").splu

    def linear_solve(A: Any, b: np.ndarray) -> np.ndarray:
        if not (np.all(np.isfinite(A.data)) and np.all(np.isfinite(b))):
            raise FloatingPointError("non-finite tangent or residual")
        # symmetric-mode SuperLU with an A+A^T ordering: ~3x faster than
        # spsolve's default on these (nearly symmetric) tangents
        lu = splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                  options={"SymmetricMode": True})
        return np.asarray(lu.solve(np.asarray(b).ravel())).reshape(np.shape(b))

    items = [solid, cavity, body]
    state = {"p": 0.0, "g": 0.0, "residual": 0.0}

    def attempt(p: float, gs: float) -> int:
        cavity.update(p)
        body.update(gs * gvec)
        res = fem.newtonraphson(
            field, items=items, dof1=dof1, dof0=dof0, ext0=ext0, verbose=0,
            tol=s.tol, maxiter=s.maxiter, solver=linear_solve,
        )
        if not res.success or not np.all(np.isfinite(field[0].values)):
            raise RuntimeError("not converged")
        state["residual"] = float(res.fnorms[-1])
        return int(res.iterations)

    def advance(p_to: float, g_to: float) -> Tuple[int, int]:
        """Moves the state to (p_to, g_to), with cutbacks; returns
        (iterations, increments); raises RuntimeError when it cannot."""
        iters = incs = 0
        while state["p"] != p_to or state["g"] != g_to:
            frac, cuts = 1.0, 0
            while True:
                p_try = state["p"] + frac * (p_to - state["p"])
                g_try = state["g"] + frac * (g_to - state["g"])
                cp = solid.checkpoint()
                try:
                    with np.errstate(all="ignore"):
                        iters += attempt(p_try, g_try)
                    break
                except (RuntimeError, ValueError, FloatingPointError, fem.NewtonConvergenceError):
                    solid.restore(cp)
                    cuts += 1
                    if cuts > s.max_cutbacks:
                        raise RuntimeError(
                            f"no convergence at pressure {p_try:.6g} Pa after {s.max_cutbacks} cutbacks"
                        ) from None
                    frac *= 0.5
            incs += 1
            state["p"], state["g"] = (p_to, g_to) if frac == 1.0 else (p_try, g_try)
        return iters, incs

    def measure() -> Tuple[np.ndarray, float, float, np.ndarray, np.ndarray]:
        """The state's tip (end-face centroid displacement, m), largest
        nodal displacement (m), end-face rotation (rad), principal
        engineering strain and von Mises stress (Pa) per quadrature point."""
        u = field[0].values
        tip = u[m.tip].mean(axis=0)
        angle = _end_rotation(m.points[m.tip], m.points[m.tip] + u[m.tip])
        F = field[0].extract()
        with np.errstate(all="ignore"):
            C = np.einsum("kiqc,kjqc->qcij", F, F)
            lam = np.sqrt(np.linalg.eigvalsh(C)[..., -1])
            Pk = umat.gradient([F, np.zeros(0)])[0]
            J = np.linalg.det(np.moveaxis(F, (0, 1), (-2, -1)))
            sig = np.einsum("iKqc,jKqc->qcij", Pk, F) / J[..., None, None]
            dev = sig - np.trace(sig, axis1=-2, axis2=-1)[..., None, None] / 3 * np.eye(3)
            vm = np.sqrt(1.5 * np.einsum("qcij,qcij->qc", dev, dev))
        return tip, float(np.linalg.norm(u, axis=1).max()), angle, lam - 1.0, vm

    n = P.size
    nan3 = np.full((n, 3), np.nan)
    out: Dict[str, np.ndarray] = {
        k: np.full(n, np.nan)
        for k in ("tip_displacement", "max_displacement", "bending_angle", "peak_principal_strain",
                  "peak_von_mises", "residual", "ss_strain", "ss_stress")
    }
    tipv = nan3.copy()
    iters = np.zeros(n, dtype=np.int64)
    incs = np.zeros(n, dtype=np.int64)
    conv = np.zeros(n, dtype=bool)
    strains: List[np.ndarray] = []
    vms: List[np.ndarray] = []
    rest: Optional[Tuple[np.ndarray, float, float, np.ndarray, np.ndarray]] = None
    status = "converged"
    try:
        if np.any(gvec != 0):
            for k in range(1, s.gravity_steps + 1):
                it, inc = advance(0.0, k / s.gravity_steps)
                iters[0] += it
                incs[0] += inc
        else:
            state["g"] = 1.0
        rest = measure()
        for i, p in enumerate(P):
            it, inc = advance(float(p), 1.0)
            iters[i] += it
            incs[i] += inc
            tip, umax, angle, strain, vm = rest if p == 0.0 else measure()
            conv[i] = True
            tipv[i] = tip
            out["tip_displacement"][i] = float(np.linalg.norm(tip))
            out["max_displacement"][i] = umax
            out["bending_angle"][i] = angle
            strains.append(strain)
            vms.append(vm)
            out["peak_principal_strain"][i] = float(np.max(strain))
            out["peak_von_mises"][i] = float(np.max(vm))
            out["residual"][i] = state["residual"]
    except RuntimeError as e:
        status = str(e)
    rest_ss = (math.nan, math.nan)
    if vms:
        peak = np.unravel_index(int(np.argmax(vms[-1])), vms[-1].shape)
        for i in range(len(vms)):
            out["ss_strain"][i] = float(strains[i][peak])
            out["ss_stress"][i] = float(vms[i][peak])
        if rest is not None:
            rest_ss = (float(rest[3][peak]), float(rest[4][peak]))
    u_last = field[0].values.copy()
    return PneuNetResult(
        material=material,
        geometry=g,
        settings=s,
        pressure=P,
        converged=conv,
        tip=tipv,
        tip_displacement=out["tip_displacement"],
        max_displacement=out["max_displacement"],
        bending_angle=out["bending_angle"],
        peak_principal_strain=out["peak_principal_strain"],
        peak_von_mises=out["peak_von_mises"],
        stress_strain_strain=out["ss_strain"],
        stress_strain_stress=out["ss_stress"],
        newton_iterations=iters,
        increments=incs,
        residual=out["residual"],
        status=status,
        n_points=m.n_points,
        n_cells=m.n_cells,
        wall_time=time.perf_counter() - t_start,
        orientation=orientation,
        gravity=gvec,
        rest_converged=rest is not None,
        rest_tip=rest[0] if rest is not None else np.full(3, np.nan),
        rest_max_displacement=rest[1] if rest is not None else math.nan,
        rest_bending_angle=rest[2] if rest is not None else math.nan,
        rest_peak_principal_strain=float(np.max(rest[3])) if rest is not None else math.nan,
        rest_peak_von_mises=float(np.max(rest[4])) if rest is not None else math.nan,
        rest_stress_strain=rest_ss,
        deformed_points=(m.points + u_last) if keep_field else None,
        cells=m.cells if keep_field else None,
        point_displacement=np.linalg.norm(u_last, axis=1) if keep_field else None,
        cell_von_mises=vms[-1].mean(axis=0) if (keep_field and vms) else None,
        cell_strain=strains[-1].mean(axis=0) if (keep_field and strains) else None,
    )


# --------------------------------------------------------------------------
# the reduced-order model (Rust)


@dataclasses.dataclass
class ReducedOrderResult:
    """The moment balance of ``softskin-spa`` at each pressure (see
    :func:`reduced_order`)."""

    pressure: np.ndarray
    """Cavity pressures (Pa)."""
    bending_angle: np.ndarray
    """Bending angle (rad), toward the base."""
    curvature: np.ndarray
    """Wall curvature about the bottom face (1/m)."""
    tip: np.ndarray
    """End-face centroid displacement ``(n, 2)`` (m): ``dx``, ``dz``."""
    tip_displacement: np.ndarray
    """``|tip|`` (m)."""
    top_strain: np.ndarray
    """Engineering strain of the roof's top fibre."""
    top_stress: np.ndarray
    """Uniaxial nominal stress there (Pa)."""
    linear_angle: np.ndarray
    """The linear-elastic closed form of the angle (rad)."""
    iterations: np.ndarray
    """Root-solve iterations per pressure."""
    residual: np.ndarray
    """Final ``|M_w - M_p| / M_p`` per pressure."""


def reduced_order(
    pressures: npt.ArrayLike,
    material: str = "dragonskin10",
    geometry: Optional[PneuNetGeometry] = None,
    yeoh: Optional[Tuple[float, float, float]] = None,
    calibration: Optional[Dict[str, float]] = None,
) -> ReducedOrderResult:
    """The reduced-order bending model (Rust ``softskin-spa``, after
    Polygerinos et al. 2015): at each pressure (Pa), the moment of the cavity
    pressure on a chamber's end walls about the bottom face,
    ``M_p = c_p p A z_c``, balanced by the moment of the stretched walls from
    the material's uniaxial law, ``M_w = int sigma(1 + c_s kappa z) z dA``;
    ``theta = kappa n l_chamber``. Microseconds per pressure.

    ``material`` is a preset name (or give ``yeoh = (C1, C2, C3)`` in Pa);
    ``calibration`` a dict with ``pressure_factor`` and / or
    ``strain_factor`` (default :data:`CALIBRATION`, fitted against the FEM).
    Bad inputs are ``ValueError``; a solve that does not converge is
    :class:`softskin.ConvergenceError`.
    """
    from ._softskin import spa_bend

    g = geometry or PneuNetGeometry()
    cal = dict(CALIBRATION)
    if calibration is not None:
        unknown = set(calibration) - set(cal)
        if unknown:
            raise ValueError(f"calibration: unknown keys {sorted(unknown)}; expected {sorted(cal)}")
        cal.update({k: float(v) for k, v in calibration.items()})
    d = spa_bend(
        np.atleast_1d(np.asarray(pressures, dtype=float)),
        material=material,
        yeoh=yeoh,
        geometry=g.as_dict(),
        pressure_factor=cal["pressure_factor"],
        strain_factor=cal["strain_factor"],
    )
    return ReducedOrderResult(
        pressure=d["pressure"],
        bending_angle=d["angle"],
        curvature=d["curvature"],
        tip=d["tip"],
        tip_displacement=d["tip_displacement"],
        top_strain=d["top_strain"],
        top_stress=d["top_stress"],
        linear_angle=d["linear_angle"],
        iterations=d["iterations"].astype(np.int64),
        residual=d["residual"],
    )


def fit_calibration(results: Sequence[PneuNetResult]) -> Dict[str, Any]:
    """Least-squares fit of :data:`CALIBRATION`'s two factors to the bending
    angles of FEM sweeps (``scipy.optimize.least_squares`` on the angle
    residuals, radians, over every converged pressure > 0 of every
    result). Returns the factors, the RMS and largest angle error (rad) and
    the optimiser's status."""
    opt = importlib.import_module("scipy.optimize")
    data = []
    for r in results:
        ok = r.converged & (r.pressure > 0)
        data.append((r.material, r.geometry, r.pressure[ok], r.bending_angle[ok]))

    def resid(x: np.ndarray) -> np.ndarray:
        cal = {"pressure_factor": float(np.exp(x[0])), "strain_factor": float(np.exp(x[1]))}
        return np.concatenate(
            [reduced_order(p, m, g, calibration=cal).bending_angle - a for m, g, p, a in data]
        )

    sol = opt.least_squares(resid, np.zeros(2), method="lm", xtol=1e-12, ftol=1e-12)
    e = resid(sol.x)
    return {
        "pressure_factor": float(np.exp(sol.x[0])),
        "strain_factor": float(np.exp(sol.x[1])),
        "rms_error": float(np.sqrt(np.mean(e**2))),
        "max_error": float(np.max(np.abs(e))),
        "success": bool(sol.success),
        "message": str(sol.message),
        "evaluations": int(sol.nfev),
    }


# --------------------------------------------------------------------------
# comparison with seed 001


#: Tolerance of the FEM rows of :func:`compare` and :func:`paper_rows`:
#: 20 % of the printed value. Seed 001 gives only the length and height
#: (Table 1); the width, the chambers and the walls are assumed
#: (:class:`PneuNetGeometry`), and its mesh (quadratic elements, Table 3) is
#: not ours, so closer digits cannot be expected from a faithful setup.
FEM_TOLERANCE = 0.20

#: Tolerance of the "75 percent greater displacement" rows (percentage
#: points), as ``softskin.paper.TOLERANCES`` gives the reduced-order row.
GAIN_TOLERANCE = 15.0

# Table 4's quantities and how we measure each (at the compared pressure);
# "bending_angle" is compared twice, as the two readings of the table
_TABLE4_MEASURES: Dict[str, Tuple[str, str, str]] = {
    # quantity: (Table 4 column, units, how we measure it)
    "max_deformation": ("max_deformation", "m",
                        "largest nodal displacement from the undeformed (CAD) shape, gravity's droop "
                        "included (seed 001's 'total deformation', Figs. 3-4)"),
    "max_strain": ("max_strain", "m/m", "largest principal engineering strain over the quadrature points"),
    "max_von_mises": ("max_von_mises", "Pa", "largest von Mises (Cauchy) stress over the quadrature points"),
    "bending_angle_from_rest": ("bending_angle", "deg",
                                "end-face rotation the pressure adds to the rest state (0 kPa under gravity)"),
    "bending_angle_from_undeformed": ("bending_angle", "deg",
                                      "end-face rotation from the undeformed (CAD) shape, gravity's droop included"),
}


def _at(r: PneuNetResult, pressure: float) -> int:
    k = int(np.argmin(np.abs(r.pressure - pressure)))
    if not (r.converged[k] and abs(r.pressure[k] - pressure) <= 1e-9 * max(1.0, pressure)):
        raise ValueError(f"results: {r.material} has no converged solution at {pressure} Pa")
    return k


def compare(
    results: Sequence[PneuNetResult], pressure: float = 30e3, tolerance: float = FEM_TOLERANCE
) -> List[Dict[str, Any]]:
    """Seed 001 Table 4 (at 30 kPa) for our runs beside the printed values
    (``fixtures/paper/seed001_table4_bending_stress.csv``).

    One row per quantity and material: ``material``, ``quantity``, ``paper``
    (the printed value, in ``units``), ``model`` (ours, signed),
    ``difference`` (``model - paper``, signed), ``tolerance`` (``tolerance``
    times ``|paper|``, default :data:`FEM_TOLERANCE`), ``passes``,
    ``ratio`` (``model / paper``), ``units``, ``measure`` (how we measure
    it) and ``note``. The quantities: ``max_deformation`` (m, from the
    undeformed shape, as ANSYS's total deformation), ``max_strain``,
    ``max_von_mises`` (Pa), and Table 4's bending angle (deg) read two ways,
    ``bending_angle_from_rest`` (the pressure's bending from the rest state
    under gravity: the reading under which Table 4's angle and its
    deformation can both hold) and ``bending_angle_from_undeformed``
    (gravity's droop included). The printed table cannot hold with one
    reference for both (``shared/spec/parameters.md``; the arithmetic in
    ``docs/spa.md``). ``results`` are :func:`solve` runs of
    ``dragonskin10`` and / or ``dragonskin30``; a run without a converged
    solution at ``pressure`` (Pa) is ``ValueError``.
    """
    from . import paper

    if not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance: must be finite and > 0, got {tolerance!r}")
    t = paper.load("seed001_table4_bending_stress")
    note = ("seed 001 Table 4 cannot hold as printed with one reference for angle and deformation "
            "(docs/spa.md); width and chambers assumed")
    names = {"Dragon Skin 10": "dragonskin10", "Dragon Skin 30": "dragonskin30"}
    by_material = {r.material: r for r in results}
    rows: List[Dict[str, Any]] = []
    for i, label in enumerate(t["material"]):
        r = by_material.get(names.get(str(label), ""))
        if r is None:
            continue
        k = _at(r, pressure)
        ours = {
            "max_deformation": float(r.max_displacement[k]),
            "max_strain": float(r.peak_principal_strain[k]),
            "max_von_mises": float(r.peak_von_mises[k]),
            "bending_angle_from_rest": float(np.degrees(r.bending_angle_from_rest[k])),
            "bending_angle_from_undeformed": float(np.degrees(r.bending_angle[k])),
        }
        for q, model in ours.items():
            column, units, measure = _TABLE4_MEASURES[q]
            printed = float(np.asarray(t[column], dtype=float)[i])
            tol = tolerance * abs(printed)
            rows.append(
                {"material": r.material, "quantity": q, "paper": printed, "model": model,
                 "difference": model - printed, "tolerance": tol, "passes": bool(abs(model - printed) <= tol),
                 "ratio": model / printed, "units": units, "measure": measure, "note": note}
            )
    return rows


def paper_rows(results: Optional[Sequence[PneuNetResult]] = None) -> List[Any]:
    """Seed 001 numbers our models predict, as
    :class:`softskin.paper.Comparison` rows (quantity, case, paper, model,
    signed difference, tolerance, passes, source, note), for
    ``softskin.paper.compare()``.

    Always (no FElupe needed): the reduced-order model's bending angle at
    30 kPa for Dragon Skin 10 and 30 against Table 4's angles, and the
    ratio of the two materials' tip displacements against the text's "75
    percent greater" (section V). The reduced-order model has no gravity:
    these rows set a gravity-free angle against the paper's (under gravity),
    and their notes say so.

    With FEM ``results`` (:func:`solve` runs at 30 kPa, in the paper's setup
    by default): :func:`compare`'s rows for each material, as
    ``<quantity>_30kPa_fem`` (``max_deformation``, ``max_strain``,
    ``max_von_mises``, ``bending_angle_from_rest``,
    ``bending_angle_from_undeformed``), tolerance :data:`FEM_TOLERANCE` of
    the printed value; and, with both materials,
    ``max_deformation_gain_ds10_over_ds30_fem`` against the 75 % (tolerance
    :data:`GAIN_TOLERANCE` points).
    """
    from . import paper

    t4 = paper.load("seed001_table4_bending_stress")
    src4 = paper._source(t4, "Table 4, section IV")
    rep = paper.load("seed001_reported")
    gain_src = paper._source(rep, "row displacement_gain_ds10_over_ds30, section V")
    printed = paper.quantities("seed001_reported")["displacement_gain_ds10_over_ds30"]
    # the reduced-order rows: the Rust comparison (`softskin paper --seed 001`)
    out: List[Any] = paper.compare(seeds=("001",))
    if not results:
        return out
    for row in compare(results, 30e3):
        out.append(paper._row(f"{row['quantity']}_30kPa_fem", row["material"], row["paper"],
                              row["model"], row["units"], src4, tolerance=FEM_TOLERANCE, relative=True,
                              note=f"{row['measure']}; {FEM_TOLERANCE:.0%} of the printed value; {row['note']}"))
    by_material = {r.material: r for r in results}
    if "dragonskin10" in by_material and "dragonskin30" in by_material:
        soft, stiff = by_material["dragonskin10"], by_material["dragonskin30"]
        model = 100.0 * (float(soft.max_displacement[_at(soft, 30e3)])
                         / float(stiff.max_displacement[_at(stiff, 30e3)]) - 1.0)
        out.append(paper._row("max_deformation_gain_ds10_over_ds30_fem", "dragonskin10/30", printed, model,
                              "%", gain_src, tolerance=GAIN_TOLERANCE,
                              note=(f"FEM max deformation at 30 kPa (from the undeformed shape), DS10 over DS30; "
                                    f"{GAIN_TOLERANCE:g} percentage points")))
    return out


# --------------------------------------------------------------------------
# seed 001's figures


def _axes(ax: Any, figsize: Tuple[float, float] = (5.0, 4.0)) -> Tuple[Any, Any]:
    if ax is not None:
        return ax.figure, ax
    try:
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover
        raise ImportError('the spa plots need matplotlib: pip install "softskin[plot]"') from None
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


_FIELDS = {
    "displacement": ("total deformation (mm)", 1e3),
    "von_mises": ("von Mises stress (kPa)", 1e-3),
    "strain": ("max principal strain", 1.0),
}


def plot_deformation(result: PneuNetResult, quantity: str = "displacement", ax: Any = None) -> Any:
    """Figs. 3-8: the deformed actuator seen from the side (``x``-``z``,
    mm), coloured by ``quantity``: ``"displacement"`` (Figs. 3-4, total
    deformation), ``"von_mises"`` (Figs. 5-6) or ``"strain"`` (Figs. 7-8,
    max principal strain), at the last converged pressure; the undeformed
    outline in grey. Needs ``solve(..., keep_field=True)``."""
    if quantity not in _FIELDS:
        raise ValueError(f"quantity: expected one of {sorted(_FIELDS)}, got {quantity!r}")
    if result.deformed_points is None or result.cells is None:
        raise ValueError("result: solved with keep_field=False; nothing to draw")
    fig, ax = _axes(ax, (7.0, 3.5))
    label, scale = _FIELDS[quantity]
    x = result.deformed_points
    if quantity == "displacement":
        assert result.point_displacement is not None
        xs, vals = x, result.point_displacement
    else:
        v = result.cell_von_mises if quantity == "von_mises" else result.cell_strain
        assert v is not None
        xs, vals = x[result.cells].mean(axis=1), v
    g = result.geometry
    ax.plot(np.array([0, g.length, g.length, 0, 0]) * 1e3, np.array([0, 0, g.height, g.height, 0]) * 1e3,
            color="0.7", lw=1, label="undeformed")
    sc = ax.scatter(xs[:, 0] * 1e3, xs[:, 2] * 1e3, c=vals * scale, s=4, cmap="jet")
    fig.colorbar(sc, ax=ax, label=label)
    k = int(np.flatnonzero(result.converged)[-1]) if result.converged.any() else 0
    ax.set_title(f"{_setup_label(result)}, {result.pressure[k] / 1e3:.0f} kPa")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_aspect("equal")
    return fig


_TABLE4_NAMES = {"dragonskin10": "Dragon Skin 10", "dragonskin30": "Dragon Skin 30"}
# Table 4's points: a marker per material (DS10's and DS30's stresses coincide)
_TABLE4_MARKERS = {"dragonskin10": ("*", 14), "dragonskin30": ("X", 9)}


def _table4(material: str, column: str) -> Optional[float]:
    """Seed 001 Table 4's printed ``column`` for a preset (None: not in it)."""
    from . import paper

    t = paper.load("seed001_table4_bending_stress")
    for i, label in enumerate(t["material"]):
        if str(label) == _TABLE4_NAMES.get(material):
            return float(np.asarray(t[column], dtype=float)[i])
    return None


def _setup_label(r: PneuNetResult) -> str:
    g = float(np.linalg.norm(r.gravity))
    return f"{r.material} ({r.orientation}, g = {g:.3g} m/s^2)" if g > 0 else f"{r.material} (gravity off)"


def _sweep(r: PneuNetResult, values: np.ndarray, rest: float) -> Tuple[np.ndarray, np.ndarray]:
    """The converged points of a sweep (kPa, values), the rest state (0 kPa)
    first when the sweep does not start there."""
    ok = r.converged
    p, v = r.pressure[ok] / 1e3, np.asarray(values, dtype=float)[ok]
    if r.rest_converged and (p.size == 0 or p[0] > 0):
        p, v = np.concatenate([[0.0], p]), np.concatenate([[rest], v])
    return p, v


def _vs_pressure(
    results: Sequence[PneuNetResult],
    values: Any,
    rest: Any,
    ylabel: str,
    title: str,
    scale: float,
    ax: Any,
    table4: Optional[str] = None,
    table4_scale: Optional[float] = None,
) -> Any:
    """One line per run from its rest state (0 kPa) up the sweep (values
    times ``scale``), and Table 4's printed value at 30 kPa per material
    (``table4``: its column, times ``table4_scale``, default ``scale``)."""
    fig, ax = _axes(ax)
    for r in results:
        p, v = _sweep(r, values(r), rest(r))
        (line,) = ax.plot(p, v * scale, "o-", ms=4, label=_setup_label(r))
        printed = _table4(r.material, table4) if table4 else None
        if printed is not None:
            mk, ms = _TABLE4_MARKERS[r.material]
            ax.plot([30.0], [printed * (scale if table4_scale is None else table4_scale)], mk, ms=ms,
                    color=line.get_color(), mec="k",
                    label=f"paper (seed 001 Table 4), {_TABLE4_NAMES[r.material]}")
    ax.set_xlabel("cavity pressure (kPa)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def plot_bending_angle_vs_pressure(
    results: Sequence[PneuNetResult], reference: str = "rest", ax: Any = None
) -> Any:
    """The bending angle (deg) vs pressure (kPa), from the rest state at
    0 kPa: ``reference="rest"`` (default) the rotation the pressure adds to
    the rest state under gravity (Table 4's angle as we read it), or
    ``"undeformed"`` the end face's rotation from the undeformed (CAD) shape,
    gravity's droop included (the rest state is then its first point);
    Table 4's angles at 30 kPa as "paper (seed 001 Table 4)". Seed 001 has
    no such figure; its Table 4 has the angle at 30 kPa."""
    if reference == "rest":
        values, rest = (lambda r: r.bending_angle_from_rest), (lambda r: 0.0)
        ylabel = "bending angle from the rest state (deg)"
    elif reference == "undeformed":
        values, rest = (lambda r: r.bending_angle), (lambda r: r.rest_bending_angle)
        ylabel = "bending angle from the undeformed shape (deg)"
    else:
        raise ValueError(f"reference: expected 'rest' or 'undeformed', got {reference!r}")
    return _vs_pressure(results, values, rest, ylabel, "Bending angle vs pressure (toward the base)",
                        180.0 / math.pi, ax, table4="bending_angle", table4_scale=1.0)


def plot_deformation_vs_pressure(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 9-10: the largest nodal displacement (mm) from the undeformed
    (CAD) shape vs pressure (kPa), one line per run starting at the rest
    state (0 kPa: gravity's droop), Table 4's max deformation at 30 kPa as
    "paper (seed 001 Table 4)"."""
    return _vs_pressure(results, lambda r: r.max_displacement, lambda r: r.rest_max_displacement,
                        "max deformation from the undeformed shape (mm)", "Figs. 9-10: deformation vs pressure",
                        1e3, ax, table4="max_deformation")


def plot_stress_vs_pressure(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 11-12: the peak von Mises stress (kPa) vs pressure (kPa), from
    the rest state, Table 4's at 30 kPa as "paper (seed 001 Table 4)"."""
    return _vs_pressure(results, lambda r: r.peak_von_mises, lambda r: r.rest_peak_von_mises,
                        "peak von Mises stress (kPa)", "Figs. 11-12: stress vs pressure", 1e-3, ax,
                        table4="max_von_mises")


def plot_strain_vs_pressure(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 13-14 as captioned ("strain vs. pressure"): the peak principal
    strain vs pressure (kPa), from the rest state, Table 4's max strain at
    30 kPa as "paper (seed 001 Table 4)"."""
    return _vs_pressure(results, lambda r: r.peak_principal_strain, lambda r: r.rest_peak_principal_strain,
                        "peak principal strain (m/m)", "Figs. 13-14 (as captioned): strain vs pressure", 1.0, ax,
                        table4="max_strain")


def plot_stress_strain(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 13-14 as described in the text: von Mises stress (kPa) vs
    principal strain at the point of peak stress (at the last pressure),
    traced over the sweep from the rest state; Table 4's (max strain, max
    von Mises) pair per material as "paper (seed 001 Table 4)"."""
    fig, ax = _axes(ax)
    for r in results:
        _, e = _sweep(r, r.stress_strain_strain, r.rest_stress_strain[0])
        _, v = _sweep(r, r.stress_strain_stress, r.rest_stress_strain[1])
        (line,) = ax.plot(e, v * 1e-3, "o-", ms=4, label=_setup_label(r))
        e4, v4 = _table4(r.material, "max_strain"), _table4(r.material, "max_von_mises")
        if e4 is not None and v4 is not None:
            mk, ms = _TABLE4_MARKERS[r.material]
            ax.plot([e4], [v4 * 1e-3], mk, ms=ms, color=line.get_color(), mec="k",
                    label=f"paper (seed 001 Table 4), {_TABLE4_NAMES[r.material]}")
    ax.set_xlabel("principal strain (m/m)")
    ax.set_ylabel("von Mises stress (kPa)")
    ax.set_title("Figs. 13-14: stress vs strain at the peak point")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig
