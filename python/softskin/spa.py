"""Seed 001's actuator study: a PneuNet bending actuator solved with FElupe,
and a reduced-order bending model (Rust, ``softskin-spa``).

Seed 001 compares Dragon Skin 10 and 30 in a PneuNet bending actuator under
0-30 kPa with gravity (Yeoh laws, finite elements). This module builds that
study on a real FEM engine, FElupe (an optional extra: ``pip install
"softskin[spa]"``; imported on first use, so the reduced-order model works
without it):

- :class:`PneuNetGeometry` -- the actuator's dimensions (m): seed 001
  Table 1 (length 120 mm, height 19 mm) and documented assumptions where the
  seed is silent;
- :class:`FemSettings` -- mesh density, formulation, loads, Newton settings;
- :func:`mesh` -- the hexahedral mesh with its rectangular chambers;
- :func:`solve` -- a pressure sweep for any material preset, as a
  :class:`PneuNetResult` (tip displacement, bending angle, peak principal
  strain and von Mises stress per pressure, with the solver's status);
- :func:`compare` -- seed 001 Table 4 for our run beside the printed values
  (which cannot hold as printed: ``shared/spec/parameters.md``);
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
actuator bends toward ``-z``. Gravity acts along ``-z`` by default (seed 001
section III.B: "9.806 m/s^2 in the negative Y direction", its Y read as our
height axis). A positive bending angle is a curl toward the base.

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
  force ``rho g``. Gravity is applied first (ramped), then the pressure,
  with automatic cutbacks when Newton's method fails.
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
    "plot_deformation",
    "fit_calibration",
    "plot_deformation_vs_pressure",
    "plot_strain_vs_pressure",
    "plot_stress_strain",
    "plot_stress_vs_pressure",
    "reduced_order",
    "solve",
    "DENSITY",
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
    gravity: Tuple[float, float, float] = (0.0, 0.0, -9.806)
    """Gravitational acceleration (m/s^2); seed 001 section III.B (9.806 m/s^2
    along its -Y, our -z). ``(0, 0, 0)`` switches gravity off."""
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
        g = np.asarray(self.gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"settings.gravity: must be 3 finite numbers, got {self.gravity!r}")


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
) -> PneuNetResult:
    """Solves the PneuNet of ``geometry`` in ``material`` (a Yeoh preset of
    :func:`softskin.materials.names`) at each cavity pressure (Pa, ascending
    from >= 0; default 0-30 kPa in 5 kPa steps), under gravity.

    Each pressure is reached from the previous one in one increment, halved
    on a failed Newton solve up to ``settings.max_cutbacks`` times; if that
    is not enough the sweep stops and the result says so (``status``,
    ``converged``). ``keep_field`` keeps the deformed mesh of the last
    pressure (for :func:`plot_deformation`).
    """
    t_start = time.perf_counter()
    g = geometry or PneuNetGeometry()
    s = settings or FemSettings()
    P = np.linspace(0.0, 30e3, 7) if pressures is None else np.asarray(pressures, dtype=float).ravel()
    if P.size == 0 or not np.all(np.isfinite(P)) or np.any(P < 0) or np.any(np.diff(P) < 0):
        raise ValueError("pressures: must be finite, >= 0 and ascending")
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
    gvec = np.asarray(s.gravity, dtype=float)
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
    status = "converged"
    try:
        if np.any(gvec != 0):
            for k in range(1, s.gravity_steps + 1):
                it, inc = advance(0.0, k / s.gravity_steps)
                iters[0] += it
                incs[0] += inc
        else:
            state["g"] = 1.0
        for i, p in enumerate(P):
            it, inc = advance(float(p), 1.0)
            iters[i] += it
            incs[i] += inc
            u = field[0].values
            conv[i] = True
            tipv[i] = u[m.tip].mean(axis=0)
            out["tip_displacement"][i] = float(np.linalg.norm(tipv[i]))
            out["max_displacement"][i] = float(np.linalg.norm(u, axis=1).max())
            out["bending_angle"][i] = _end_rotation(m.points[m.tip], m.points[m.tip] + u[m.tip])
            F = field[0].extract()
            with np.errstate(all="ignore"):
                C = np.einsum("kiqc,kjqc->qcij", F, F)
                lam = np.sqrt(np.linalg.eigvalsh(C)[..., -1])
                Pk = umat.gradient([F, np.zeros(0)])[0]
                J = np.linalg.det(np.moveaxis(F, (0, 1), (-2, -1)))
                sig = np.einsum("iKqc,jKqc->qcij", Pk, F) / J[..., None, None]
                dev = sig - np.trace(sig, axis1=-2, axis2=-1)[..., None, None] / 3 * np.eye(3)
                vm = np.sqrt(1.5 * np.einsum("qcij,qcij->qc", dev, dev))
            strains.append(lam - 1.0)
            vms.append(vm)
            out["peak_principal_strain"][i] = float(np.max(lam) - 1.0)
            out["peak_von_mises"][i] = float(np.max(vm))
            out["residual"][i] = state["residual"]
    except RuntimeError as e:
        status = str(e)
    if vms:
        peak = np.unravel_index(int(np.argmax(vms[-1])), vms[-1].shape)
        for i in range(len(vms)):
            out["ss_strain"][i] = float(strains[i][peak])
            out["ss_stress"][i] = float(vms[i][peak])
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


def compare(results: Sequence[PneuNetResult], pressure: float = 30e3) -> List[Dict[str, Any]]:
    """Seed 001 Table 4 (at 30 kPa) for our runs beside the printed values
    (``fixtures/paper/seed001_table4_bending_stress.csv``).

    One row per quantity and material: ``material``, ``quantity``
    (``max_deformation`` m, ``max_strain``, ``max_von_mises`` Pa,
    ``bending_angle`` degrees, as the table), ``paper``, ``model``,
    ``ratio`` (model / paper), ``units``, ``note``. The printed table cannot
    hold (``shared/spec/parameters.md``, known slips: a 120 mm actuator bent
    36 degrees moves its tip about 37 mm, not 0.161 m; equal peak stresses
    with unequal strains point to a linear analysis): compare trends, not
    digits. ``results`` are :func:`solve` runs of ``dragonskin10`` and / or
    ``dragonskin30``.
    """
    from . import paper

    t = paper.load("seed001_table4_bending_stress")
    note = "seed 001 Table 4 cannot hold as printed (shared/spec/parameters.md): compare trends, not digits"
    names = {"Dragon Skin 10": "dragonskin10", "Dragon Skin 30": "dragonskin30"}
    by_material = {r.material: r for r in results}
    rows: List[Dict[str, Any]] = []
    for i, label in enumerate(t["material"]):
        r = by_material.get(names.get(str(label), ""))
        if r is None:
            continue
        k = int(np.argmin(np.abs(r.pressure - pressure)))
        if not (r.converged[k] and abs(r.pressure[k] - pressure) <= 1e-9 * max(1.0, pressure)):
            raise ValueError(f"results: {r.material} has no converged solution at {pressure} Pa")
        ours = {
            "max_deformation": (float(r.max_displacement[k]), "m"),
            "max_strain": (float(r.peak_principal_strain[k]), "m/m"),
            "max_von_mises": (float(r.peak_von_mises[k]), "Pa"),
            "bending_angle": (float(np.degrees(r.bending_angle[k])), "deg"),
        }
        for q, (model, units) in ours.items():
            printed = float(np.asarray(t[q], dtype=float)[i])
            rows.append(
                {"material": r.material, "quantity": q, "paper": printed, "model": model,
                 "ratio": model / printed, "units": units, "note": note}
            )
    return rows


def paper_rows(results: Optional[Sequence[PneuNetResult]] = None) -> List[Any]:
    """Seed 001 numbers our models predict, as
    :class:`softskin.paper.Comparison` rows (quantity, case, paper, model,
    ratio, units, source), for ``softskin.paper.compare()``.

    Always: the reduced-order model's bending angle at 30 kPa for Dragon
    Skin 10 and 30 against Table 4's angles, and the ratio of the two
    materials' tip displacements against the text's "75 percent greater"
    (section V). With FEM ``results`` (:func:`solve` runs at 30 kPa): Table
    4's deformation, strain and stress too (:func:`compare`). Table 4 cannot
    hold as printed; the rows carry the source so a reader can check.
    """
    from . import paper

    t4 = paper.load("seed001_table4_bending_stress")
    src4 = paper._source(t4, "Table 4, section IV")
    cannot = "Table 4 cannot hold as printed (shared/spec/parameters.md): read the trend, not the digits"
    # the reduced-order rows: the Rust comparison (softskin paper --seed 001)
    out: List[Any] = paper.compare(seeds=("001",))
    for row in compare(results or [], 30e3) if results else []:
        out.append(paper._row(f"{row['quantity']}_30kPa_fem", row["material"], row["paper"],
                              row["model"], row["units"], src4, tolerance=0.20, relative=True,
                              note=cannot + "; 20 % of the printed value"))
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
    ax.set_title(f"{result.material}, {result.pressure[k] / 1e3:.0f} kPa")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_aspect("equal")
    return fig


def _vs_pressure(results: Sequence[PneuNetResult], attr: str, ylabel: str, scale: float, ax: Any) -> Any:
    fig, ax = _axes(ax)
    for r in results:
        ok = r.converged
        ax.plot(r.pressure[ok] / 1e3, getattr(r, attr)[ok] * scale, "o-", label=r.material)
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def plot_deformation_vs_pressure(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 9-10: the largest nodal displacement (mm) vs pressure (kPa),
    one line per run."""
    return _vs_pressure(results, "max_displacement", "max deformation (mm)", 1e3, ax)


def plot_stress_vs_pressure(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 11-12: the peak von Mises stress (kPa) vs pressure (kPa)."""
    return _vs_pressure(results, "peak_von_mises", "peak von Mises stress (kPa)", 1e-3, ax)


def plot_strain_vs_pressure(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 13-14 as captioned ("strain vs. pressure"): the peak principal
    strain vs pressure (kPa)."""
    return _vs_pressure(results, "peak_principal_strain", "peak principal strain", 1.0, ax)


def plot_stress_strain(results: Sequence[PneuNetResult], ax: Any = None) -> Any:
    """Figs. 13-14 as described in the text: von Mises stress (kPa) vs
    principal strain at the point of peak stress (at the last pressure),
    traced over the sweep."""
    fig, ax = _axes(ax)
    for r in results:
        ok = r.converged
        ax.plot(r.stress_strain_strain[ok], r.stress_strain_stress[ok] * 1e-3, "o-", label=r.material)
    ax.set_xlabel("principal strain")
    ax.set_ylabel("von Mises stress (kPa)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig
