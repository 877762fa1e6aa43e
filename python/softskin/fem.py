"""A finite-element reference for seed 000's segment model: the host
cylinder as a hyperelastic solid (FElupe), bent by constant-tension cables
along the model file's skin paths (issue 20).

The segment model (``softskin.Model``; ``shared/spec/segment-model.md``)
reduces the host to a constant-curvature rod. This module solves the same
host as a 3-D solid so that the model has an independent reference:

- :class:`MeshSettings` -- the divisions of the cylinder's hexahedral mesh
  (around, radially, along it, through the cap);
- :class:`FemSolverSettings` -- the formulation (bulk and cap stiffness
  ratios) and Newton's method (tolerance, iterations, cutbacks);
- :class:`Host` / :func:`host` -- what the FEM takes from a model file or
  preset: length, radius, cap length, mass, the host law, the paths;
- :func:`mesh` -- the mesh (:class:`SegmentMesh`);
- :func:`solve` -- a tension ramp on the paths with gravity in any mount
  orientation and a tip force, as a :class:`FemResult`: per load step the
  cap's pose, each path's deformed length and the rim markers, with the
  solver's status;
- :func:`tension_model` / :func:`model_states` / :func:`model_solutions` --
  the segment model made like-for-like (host only, the tension of one path,
  or of several, given directly);
- :func:`compare` -- the FEM beside the model: rows of FEM value, model
  value, difference, tolerance and verdict (:class:`softskin.paper.Comparison`).

FElupe is an optional dependency (the ``spa`` extra: ``pip install
"softskin[spa]"``); it is imported on first use. Units are SI throughout
(m, N, Pa, kg, rad, m/s^2).

Frames (as the model's, ``shared/spec/segment-model.md`` section 2): frame
1 at the centre of the cylinder's base, ``e3`` along its axis; the
cylinder spans ``0 <= z <= L`` (``L = body.length``); frame 0 (the mount)
is ``cap_length`` below frame 1. Cap poses and path lengths are in frame 1,
rim markers in frame 0 (as ``Model.top_points``).

The finite-element model (choices, and their checks, in ``docs/fem.md``):

- Linear hexahedra on an O-grid section (a square core and rings out to
  the surface), extruded along the axis, the section scaled so that its
  polygon has the circle's second moment of area; the cylinder's base
  (``z = 0``) clamped (every node).
- The host: FElupe's :class:`~felupe.SolidBodyNearlyIncompressible` (a
  ``u/p/J`` three-field formulation, ``p`` and ``J`` constant per cell) with
  an isochoric Yeoh energy (:class:`softskin.spa`'s; neo-Hookean when
  ``C2 = C3 = 0``) and bulk modulus ``K = bulk_ratio * mu0``. The law is the
  model's (:func:`host`): ``body.yeoh``, else ``body.material``'s Yeoh
  preset, each scaled to the file's small-strain modulus ``E = 6 C1`` (as
  the model's ``strain_stiffening`` feature does), else the neo-Hookean
  solid ``mu = E / 3`` (the model's default host law).
- The rigid top cap (seed 000 eq. 5): the cap itself is meshed
  (``cap_length`` long, the cylinder's section) in a neo-Hookean solid
  ``cap_ratio`` times stiffer than the host (300 by default), so every
  top-face node of the cylinder moves with one nearly rigid body at finite
  rotations. The cap's pose is the least-squares rigid motion of its nodes
  (Kabsch).
- A path's actuator (its tension ``T``, N): a string of constant tension
  through points on the surface along the path (seed 000 eq. 8, ``psi(s) =
  beta0 s + beta1``), each point an affine combination of the surface
  nodes around it (a line, or a strip ``cable_width`` wide) and the
  section's centre node (:meth:`SegmentMesh.path_points`), at radius ``R``
  exactly. The potential is ``T *
  length`` (the actuator's work ``T dl``, seed 000 eqs. 5-9 and spec
  section 4): at each interior point the force ``T (t_out - t_in)`` (unit
  tangents of the deformed chords), at the cap end ``-T t_last``, the base
  end anchored (on clamped nodes); its consistent stiffness is
  ``T (I - t t^T) / l`` per chord.
- Gravity: a body force ``rho g`` with ``rho`` the model's mass over the
  meshed cylinder's volume (the model puts the whole segment's mass on the
  cylinder, at its deformed midpoint: spec section 5), or a part
  ``cap_mass`` of it in the top cap instead. A tip force: a dead load
  shared equally by the nodes of the cap's top face (its resultant acts at
  the face's centre, the model's top-cap plane).
- Loads in steps: gravity and the tip force ramped first (the rest state),
  then each tension row of the ramp from the previous one, halving a
  failed increment up to ``max_cutbacks`` times. A step not reached is
  reported as not converged (NaN values, the reason in ``status``), never
  replaced by a guess.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import materials
from ._softskin import MechanicsResult, Model, paper_judge
from .paper import Comparison
from .spa import _felupe, _Yeoh, _yeoh_constants

__all__ = [
    "FemResult",
    "FemSolverSettings",
    "FemState",
    "Host",
    "MeshSettings",
    "Path",
    "SegmentMesh",
    "TENSION_PER_PASCAL",
    "compare",
    "host",
    "mesh",
    "model_solutions",
    "model_states",
    "model_top",
    "rotation_angle",
    "solve",
    "tension_model",
]


# --------------------------------------------------------------------------
# settings


def _positive(prefix: str, obj: Any, names: Sequence[str]) -> None:
    for name in names:
        v = getattr(obj, name)
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{prefix}.{name}: must be finite and > 0, got {v!r}")


def _count(prefix: str, obj: Any, name: str, least: int) -> None:
    v = getattr(obj, name)
    if isinstance(v, bool) or not (isinstance(v, int) and v >= least):
        raise ValueError(f"{prefix}.{name}: must be an int >= {least}, got {v!r}")


@dataclasses.dataclass(frozen=True)
class MeshSettings:
    """Divisions of the segment's hexahedral mesh (:func:`mesh`).

    The section is an O-grid: a square core of half-width ``core * R``
    with ``circumferential / 4`` cells a side, and ``radial`` rings of
    cells from the core out to the surface, ``circumferential`` cells
    around. The default (16 x 2 x 24, 2 through the cap) is the coarse mesh
    of the tests; ``docs/fem.md`` gives its error against finer ones.
    """

    circumferential: int = 16
    """Cells around the circumference; a multiple of 8 (so that the skin
    paths at multiples of 45 degrees and the rim markers lie on nodes)."""
    radial: int = 2
    """Rings of cells between the core and the surface."""
    axial: int = 24
    """Cells along the cylinder."""
    cap_axial: int = 2
    """Cells along the (stiff) top cap."""
    core: float = 0.5
    """Half-width of the square core over the radius, in (0.2, 0.8)."""
    path_points: int = 2
    """Cable points per axial cell along each path (1: one a node level)."""
    order: int = 1
    """Element order: 1 (8-node hexahedra) or 2 (20-node, edge midpoints
    added: no shear locking in bending; the cables stay on the corner
    nodes' facets)."""

    def validate(self) -> None:
        """Raises ``ValueError`` naming the first bad field."""
        _count("mesh", self, "circumferential", 8)
        if self.circumferential % 8:
            raise ValueError(
                f"mesh.circumferential: must be a multiple of 8, got {self.circumferential!r}"
            )
        _count("mesh", self, "radial", 1)
        _count("mesh", self, "axial", 1)
        _count("mesh", self, "cap_axial", 1)
        _count("mesh", self, "path_points", 1)
        if self.order not in (1, 2) or isinstance(self.order, bool):
            raise ValueError(f"mesh.order: must be 1 or 2, got {self.order!r}")
        c = self.core
        if isinstance(c, bool) or not (isinstance(c, (int, float)) and 0.2 <= c <= 0.8):
            raise ValueError(f"mesh.core: must be in [0.2, 0.8], got {c!r}")


@dataclasses.dataclass(frozen=True)
class FemSolverSettings:
    """The formulation and Newton's method of :func:`solve`."""

    bulk_ratio: float = 1000.0
    """Bulk modulus over the host's small-strain shear modulus, ``K / mu0``
    (1000: Poisson's ratio 0.4995, the model's ``nu = 0.5`` host)."""
    cap_ratio: float = 300.0
    """The top cap's shear modulus over the host's ``mu0``: a nearly rigid
    cap (300: the tip rotation within 0.01 deg of a 100 times stiffer cap's
    at 55 deg, ``docs/fem.md``; much stiffer caps slow Newton's method)."""
    cable_width: float = 0.0
    """Width (m) of the strip over which a path's cable presses on the
    surface (:meth:`SegmentMesh.path_points`). 0 (default): a line, the
    model's path, on the surface nodes around it (linear on the facet); its
    tip rotation does not move with the circumferential division (16 or 32
    cells: 0.007 deg apart at 58 deg). A strip bends the segment less:
    -0.7 deg at 10 mm, -1.3 deg at 20 mm (``docs/fem.md``)."""
    rest_steps: int = 2
    """Increments in which gravity and the tip force are ramped before the
    tensions."""
    tol: float = 1e-6
    """Newton tolerance on the residual norm relative to the reactions
    (FElupe's criterion). The round-off floor of the stiff cap is near
    1e-7 under a 0.01 N tip force (docs/fem.md); the displacement error at
    1e-6 is far below the mesh's."""
    maxiter: int = 16
    """Newton iterations per increment before a cutback."""
    max_cutbacks: int = 6
    """Halvings of an increment before the ramp stops as not converged."""

    def validate(self) -> None:
        """Raises ``ValueError`` naming the first bad field."""
        _positive("settings", self, ("bulk_ratio", "cap_ratio", "tol"))
        w = self.cable_width
        if isinstance(w, bool) or not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 0):
            raise ValueError(f"settings.cable_width: must be finite and >= 0 (m), got {w!r}")
        _count("settings", self, "rest_steps", 1)
        _count("settings", self, "maxiter", 1)
        _count("settings", self, "max_cutbacks", 0)


# --------------------------------------------------------------------------
# the host from a model file


@dataclasses.dataclass(frozen=True)
class Path:
    """A skin path (seed 000 eq. 8): azimuth ``psi(s) = beta0 s + beta1``."""

    name: str
    """The model file's path name."""
    beta0: float
    """Twist rate (rad/m)."""
    beta1: float
    """Azimuth at the base (rad)."""
    radius: float
    """Path radius (m)."""


@dataclasses.dataclass(frozen=True)
class Host:
    """What the FEM takes from a model file (all SI)."""

    name: str
    """The model's name."""
    length: float
    """Cylinder length ``L`` (m)."""
    radius: float
    """Cylinder radius ``R`` (m)."""
    cap_length: float
    """Length of each rigid end cap (m)."""
    mass: float
    """The segment's mass (kg): the model's ``body.mass``."""
    youngs_modulus: float
    """Small-strain Young's modulus ``E`` (Pa)."""
    yeoh: Tuple[float, float, float]
    """The host law's Yeoh constants ``C1, C2, C3`` (Pa), ``6 C1 = E``."""
    law: str
    """Where the law comes from, in words."""
    paths: Tuple[Path, ...]
    """The model file's paths."""
    gravity: Tuple[float, float, float]
    """The model file's gravity (m/s^2, frame 1)."""

    @property
    def mu0(self) -> float:
        """Small-strain shear modulus ``2 C1`` (Pa)."""
        return 2.0 * self.yeoh[0]


def _model(model: Union[Model, str, "os.PathLike[str]"]) -> Model:
    """A :class:`softskin.Model`, or one loaded from a preset name or file."""
    if isinstance(model, Model):
        return model
    if isinstance(model, (str, os.PathLike)):
        return Model.load(model)
    raise ValueError(f"model: expected a softskin.Model, a preset name or a file, got {type(model).__name__}")


def host(model: Union[Model, str, "os.PathLike[str]"]) -> Host:
    """The host of ``model`` (a :class:`softskin.Model` or a preset name /
    model file path) for the FEM.

    The law (:class:`Host.law` says which was used): ``body.yeoh`` when the
    file gives it, else the Yeoh preset ``body.material``, each with its
    ``C1`` scaled to the file's modulus (``E = 6 C1``; the shape, ``C2/C1``
    and ``C3/C1``, kept: the model's ``strain_stiffening`` rule, core
    ``body.rs``), else the neo-Hookean solid ``mu = E / 3`` (``C1 = E / 6``,
    the model's default host law). A path whose radius is not the body's
    cannot be put on the solid's surface: ``ValueError`` naming it.
    """
    m = _model(model)
    d: Dict[str, Any] = m.to_dict()
    body: Dict[str, Any] = d["body"]
    E = float(body["youngs_modulus"])
    c1 = E / 6.0
    if body.get("yeoh") is not None:
        y = [float(v) for v in body["yeoh"]]
        shape = (1.0, y[1] / y[0], y[2] / y[0])
        law = f"body.yeoh {tuple(y)} Pa scaled to E = {E:.6g} Pa"
    elif body.get("material") is not None:
        name = str(body["material"])
        pre = materials.preset(name)
        if pre.law != "Yeoh":
            raise ValueError(f"body.material: the FEM needs a Yeoh (or no) host law, {name} is {pre.law}")
        y = list(_yeoh_constants(name))
        shape = (1.0, y[1] / y[0], y[2] / y[0])
        law = f"body.material {name} (Yeoh) scaled to E = {E:.6g} Pa"
    else:
        shape = (1.0, 0.0, 0.0)
        law = f"neo-Hookean, mu = E/3 = {E / 3:.6g} Pa (no body.yeoh or body.material)"
    R = float(body["radius"])
    paths: List[Path] = []
    for k, p in enumerate(d["paths"]):
        r = float(p.get("radius") or R)
        if abs(r - R) > 1e-9 * R:
            raise ValueError(
                f"paths[{k}].radius: the FEM puts a path on the body's surface, "
                f"radius {R} m; got {r} m"
            )
        paths.append(Path(str(p["name"]), float(p["beta0"]), float(p["beta1"]), r))
    env: Dict[str, Any] = d.get("environment") or {}
    g = tuple(float(v) for v in env.get("gravity", (0.0, 0.0, -9.81)))
    return Host(
        name=str(d["name"]),
        length=float(body["length"]),
        radius=R,
        cap_length=float(body["cap_length"]),
        mass=float(body["mass"]),
        youngs_modulus=E,
        yeoh=(c1 * shape[0], c1 * shape[1], c1 * shape[2]),
        law=law,
        paths=tuple(paths),
        gravity=(g[0], g[1], g[2]),
    )


# --------------------------------------------------------------------------
# mesh


@dataclasses.dataclass
class SegmentMesh:
    """The hexahedral mesh of the cylinder and its cap (m, frame 1)."""

    points: np.ndarray
    """Node coordinates ``(n_points, 3)`` (m)."""
    host_cells: np.ndarray
    """The cylinder's hexahedra ``(n, 8)`` or ``(n, 20)`` (FElupe's node
    order)."""
    cap_cells: np.ndarray
    """The top cap's hexahedra, ``L <= z <= L + cap_length``."""
    cell_type: str
    """FElupe's cell type: ``"hexahedron"`` or ``"hexahedron20"``."""
    base: np.ndarray
    """Boolean mask of the clamped nodes (``z = 0``)."""
    cap: np.ndarray
    """Boolean mask of the cap's nodes (``z >= L``, the cylinder's top face
    included)."""
    cap_top: np.ndarray
    """Boolean mask of the nodes of the cap's top face (``z = L + cap_length``)."""
    z_levels: np.ndarray
    """The cylinder's node levels ``(axial + 1,)`` (m)."""
    theta: np.ndarray
    """Azimuths (rad) of the surface nodes, ``(circumferential,)``,
    ascending from ``-pi/4``."""
    surface: np.ndarray
    """Surface node index ``[level, k]``, ``(axial + 1, circumferential)``."""
    axis: np.ndarray
    """The section's centre node at each level, ``(axial + 1,)``."""
    length: float
    """Cylinder length ``L`` (m)."""
    radius: float
    """Cylinder radius (m)."""
    cap_length: float
    """Cap length (m)."""

    @property
    def n_points(self) -> int:
        """Number of nodes."""
        return int(self.points.shape[0])

    @property
    def n_cells(self) -> int:
        """Number of hexahedra (cylinder and cap)."""
        return int(self.host_cells.shape[0] + self.cap_cells.shape[0])

    def path_points(self, path: Path, per_cell: int, width: float) -> Tuple[np.ndarray, np.ndarray]:
        """A path's cable points, each an affine combination of nodes:
        ``(nodes, weights)``, each ``(n_points, m)`` (the point is ``sum_a
        w_a X_a``, zero weights padding). Points at ``z = j L / (axial
        per_cell)`` and azimuth ``psi = beta0 z + beta1`` (seed 000 eq. 8),
        from the base (anchored) to the cap end.

        The cable may be spread over a strip of ``width`` (m): at each node
        level the point is the hat-weighted mean ``Xbar`` of the surface
        nodes within ``psi +- width / (2 R)`` (at least the two around
        ``psi``: width 0 or a coarse mesh, linear interpolation on the
        facet, a line), pushed out radially from the section's
        centre node ``Xc`` onto the surface, ``Xc + (R / |Xbar - Xc|) (Xbar
        - Xc)``, so that its lever arm is the path radius ``R`` exactly;
        between levels, linear in ``z``."""
        nz = self.z_levels.size - 1
        nt = self.theta.size
        dz = self.length / nz
        dth = 2.0 * math.pi / nt
        half = max(width / (2.0 * self.radius), dth)
        z = np.linspace(0.0, self.length, nz * per_cell + 1)
        psi = path.beta0 * z + path.beta1
        lv = np.minimum(np.floor(z / dz + 1e-9).astype(np.int64), nz - 1)
        eta = np.clip(z / dz - lv, 0.0, 1.0)
        rows_n: List[np.ndarray] = []
        rows_w: List[np.ndarray] = []
        for j in range(z.size):
            # signed angular distance of every ring node from psi, in (-pi, pi]
            d = (self.theta - psi[j] + math.pi) % (2.0 * math.pi) - math.pi
            hat = np.clip(1.0 - np.abs(d) / half, 0.0, None)
            ks = np.nonzero(hat > 0)[0]
            w = hat[ks] / hat[ks].sum()
            nodes_j: List[int] = []
            weights_j: List[float] = []
            for level, f in ((lv[j], 1.0 - eta[j]), (lv[j] + 1, eta[j])):
                if f == 0.0:
                    continue
                ring = self.surface[level, ks]
                c = int(self.axis[level])
                xbar = w @ self.points[ring]
                k = self.radius / float(np.hypot(*(xbar[:2] - self.points[c, :2])))
                nodes_j.extend(ring.tolist() + [c])
                weights_j.extend((f * k * w).tolist() + [f * (1.0 - k)])
            rows_n.append(np.array(nodes_j, dtype=np.int64))
            rows_w.append(np.array(weights_j))
        m = max(r.size for r in rows_n)
        nodes = np.zeros((z.size, m), dtype=np.int64)
        weights = np.zeros((z.size, m))
        for j, (a, b) in enumerate(zip(rows_n, rows_w)):
            nodes[j, : a.size] = a
            weights[j, : b.size] = b
        return nodes, weights


def _section(radius: float, s: MeshSettings) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The O-grid section: points ``(n, 2)``, counterclockwise quads ``(m, 4)``
    and the surface ring's node indices ``(circumferential,)`` (azimuths
    ``-pi/4 + 2 pi k / n``). The surface nodes are on a circle slightly
    larger than ``radius``: the polygon they make has the second moment of
    area of the circle of ``radius``."""
    nt = s.circumferential
    nc = nt // 4
    a = s.core * radius
    g = np.linspace(-a, a, nc + 1)
    core = np.array([(x, y) for y in g for x in g])

    def cidx(ix: int, iy: int) -> int:
        return iy * (nc + 1) + ix

    ring0 = []
    for k in range(nt):
        side, j = divmod(k, nc)
        ring0.append(
            [cidx(nc, j), cidx(nc - j, nc), cidx(0, nc - j), cidx(j, 0)][side]
        )
    ring0_idx = np.array(ring0)
    th = -math.pi / 4 + 2 * math.pi * np.arange(nt) / nt
    circle = radius * np.column_stack([np.cos(th), np.sin(th)])
    inner = core[ring0_idx]
    pts = [core]
    rings = [ring0_idx]
    n0 = core.shape[0]
    for i in range(1, s.radial + 1):
        t = i / s.radial
        pts.append((1 - t) * inner + t * circle)
        rings.append(n0 + (i - 1) * nt + np.arange(nt))
    points = np.vstack(pts)
    # the surface is a polygon of chords: scale the section so that its
    # second moment of area is the circle's, pi R^4 / 4 (the bending
    # stiffness E I of spec section 5); its area is then pi R^2 within 0.01 %
    # from 16 sides on (docs/fem.md)
    x, y = circle[:, 0], circle[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y2 - x2 * y
    second_moment = float(np.sum((y * y + y * y2 + y2 * y2) * cross)) / 12.0
    points = points * (math.pi * radius**4 / 4.0 / second_moment) ** 0.25
    quads = [
        [cidx(ix, iy), cidx(ix + 1, iy), cidx(ix + 1, iy + 1), cidx(ix, iy + 1)]
        for iy in range(nc)
        for ix in range(nc)
    ]
    for i in range(s.radial):
        a_, b_ = rings[i], rings[i + 1]
        for k in range(nt):
            k1 = (k + 1) % nt
            quads.append([a_[k], b_[k], b_[k1], a_[k1]])
    q = np.array(quads, dtype=np.int64)
    # every quad counterclockwise (positive area), so the hexahedra have J > 0
    p = points[q]
    area = 0.5 * np.sum(p[:, :, 0] * np.roll(p[:, :, 1], -1, axis=1) - np.roll(p[:, :, 0], -1, axis=1) * p[:, :, 1], axis=1)
    q[area < 0] = q[area < 0][:, ::-1]
    return points, q, rings[-1]


def mesh(length: float, radius: float, cap_length: float, settings: Optional[MeshSettings] = None) -> SegmentMesh:
    """The hexahedral mesh of a cylinder of ``length`` and ``radius`` (m)
    with its top cap of ``cap_length`` (m), at the divisions of ``settings``
    (default :class:`MeshSettings`). Raises ``ValueError`` naming a bad
    argument or field."""
    s = settings or MeshSettings()
    s.validate()
    for name, v in (("length", length), ("radius", radius), ("cap_length", cap_length)):
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be finite and > 0 (m), got {v!r}")
    p2, q2, ring = _section(radius, s)
    centre = int(np.argmin(np.hypot(p2[:, 0], p2[:, 1])))
    n2 = p2.shape[0]
    z_host = np.linspace(0.0, length, s.axial + 1)
    z_cap = np.linspace(length, length + cap_length, s.cap_axial + 1)[1:]
    z = np.concatenate([z_host, z_cap])
    points = np.vstack([np.column_stack([p2, np.full(n2, zz)]) for zz in z])
    hexes = np.array(
        [np.concatenate([q + l * n2, q + (l + 1) * n2]) for l in range(z.size - 1) for q in q2],
        dtype=np.int64,
    )
    n_host = s.axial * q2.shape[0]
    eps = 1e-9 * length
    cell_type = "hexahedron"
    if s.order == 2:
        # edge midpoints appended after the corner nodes (whose indices stay)
        q = _felupe().Mesh(points, hexes, "hexahedron").add_midpoints_edges()
        points, hexes, cell_type = np.asarray(q.points), np.asarray(q.cells), str(q.cell_type)
    return SegmentMesh(
        points=points,
        host_cells=hexes[:n_host],
        cap_cells=hexes[n_host:],
        cell_type=cell_type,
        base=np.abs(points[:, 2]) < eps,
        cap=points[:, 2] > length - eps,
        cap_top=np.abs(points[:, 2] - (length + cap_length)) < eps,
        z_levels=z_host,
        theta=-math.pi / 4 + 2 * math.pi * np.arange(s.circumferential) / s.circumferential,
        surface=np.array([ring + l * n2 for l in range(s.axial + 1)]),
        axis=np.array([centre + l * n2 for l in range(s.axial + 1)]),
        length=float(length),
        radius=float(radius),
        cap_length=float(cap_length),
    )


# --------------------------------------------------------------------------
# the cable: a string of constant tension through points on the surface


class _Cable:
    """A FElupe item: a string of constant tension ``T`` (N) through the
    points ``x_j = sum_a w_ja (X_a + u_a)``; potential ``T sum_j |x_{j+1} -
    x_j|`` (the actuator's work, seed 000 eqs. 5-9), its gradient and
    exact hessian (``T (I - t t^T) / l`` per chord) assembled on the nodes.
    The first point is the anchor at the base (clamped nodes)."""

    def __init__(self, field: Any, nodes: np.ndarray, weights: np.ndarray) -> None:
        fem = _felupe()
        self.field = field
        self.nodes = nodes
        self.weights = weights
        self.tension = 0.0
        self.results = fem.mechanics._helpers.Results()
        self.assemble = fem.mechanics._helpers.Assemble(vector=self._vector, matrix=self._matrix)
        self._X = field[0].region.mesh.points

    def positions(self, u: Optional[np.ndarray] = None) -> np.ndarray:
        """The cable points (m) for nodal displacements ``u`` (default the field's)."""
        u = self.field[0].values if u is None else u
        x = self._X[self.nodes] + u[self.nodes]
        return np.einsum("ja,jad->jd", self.weights, x)

    def length(self, u: Optional[np.ndarray] = None) -> float:
        """The cable's length (m): the sum of its chords."""
        return float(np.sum(np.linalg.norm(np.diff(self.positions(u), axis=0), axis=1)))

    def _size(self) -> int:
        return int(np.sum(self.field.fieldsizes))

    def _vector(self, field: Any = None, parallel: bool = False) -> Any:
        sparse = _sparse()
        if field is not None:
            self.field = field
        n = self._size()
        x = self.positions()
        d = np.diff(x, axis=0)
        t = d / np.linalg.norm(d, axis=1)[:, None]
        # dPi/dx_j = T (t_{j-1} - t_j): the force on point j is T (t_j - t_{j-1})
        g = np.zeros_like(x)
        g[:-1] -= self.tension * t
        g[1:] += self.tension * t
        gn = np.einsum("ja,jd->jad", self.weights, g)
        rows = (3 * self.nodes[:, :, None] + np.arange(3)).ravel()
        v = sparse.csr_matrix((gn.ravel(), (rows, np.zeros_like(rows))), shape=(n, 1))
        self.results.force = v
        return v

    def _matrix(self, field: Any = None, parallel: bool = False) -> Any:
        sparse = _sparse()
        if field is not None:
            self.field = field
        n = self._size()
        x = self.positions()
        d = np.diff(x, axis=0)
        ln = np.linalg.norm(d, axis=1)
        t = d / ln[:, None]
        k = self.tension * (np.eye(3) - np.einsum("ci,cj->cij", t, t)) / ln[:, None, None]
        # chord c joins points c and c+1: [[k, -k], [-k, k]] on (x_c, x_{c+1})
        ends = np.stack([np.arange(len(d)), np.arange(1, len(d) + 1)], axis=1)  # (c, 2)
        sign = np.array([[1.0, -1.0], [-1.0, 1.0]])
        nodes = self.nodes[ends]  # (c, 2, 4)
        w = self.weights[ends]  # (c, 2, 4)
        # K[(p,a,i),(q,b,j)] = sign_pq w_pa w_qb k_ij
        vals = np.einsum("pq,cpa,cqb,cij->cpaiqbj", sign, w, w, k)
        ri = (3 * nodes[:, :, :, None] + np.arange(3))  # (c, 2, 4, 3)
        rows = np.broadcast_to(ri[:, :, :, :, None, None, None], vals.shape)
        cols = np.broadcast_to(ri[:, None, None, None, :, :, :], vals.shape)
        K = sparse.csr_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n))
        self.results.stiffness = K
        return K


def _linear_solve(A: Any, b: np.ndarray) -> np.ndarray:
    """Newton's linear step: SuperLU in symmetric mode with an ``A + A^T``
    ordering (the tangents are symmetric: hyperelastic solids, the cables'
    exact hessian, dead loads), as ``softskin.spa`` solves its tangents."""
    import importlib

    if not (np.all(np.isfinite(A.data)) and np.all(np.isfinite(b))):
        raise FloatingPointError("non-finite tangent or residual")
    splu = importlib.import_module("scipy.sparse.linalg").splu
    lu = splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
              options={"SymmetricMode": True})
    return np.asarray(lu.solve(np.asarray(b).ravel())).reshape(np.shape(b))


def _sparse() -> Any:
    """scipy.sparse (a FElupe dependency), imported on first use."""
    import importlib

    return importlib.import_module("scipy.sparse")


# --------------------------------------------------------------------------
# results


@dataclasses.dataclass
class FemState:
    """One equilibrium of :func:`solve` (a load step, or the rest state).

    When ``converged`` is False the step was not reached and every value is
    NaN (:attr:`FemResult.status` says why)."""

    converged: bool
    """Whether Newton's method converged at this step's loads."""
    tensions: np.ndarray
    """Each path's cable tension (N), ``(n_paths,)``."""
    cap_position: np.ndarray
    """Centre of the cylinder's top face (the cap's base), frame 1 (m), ``(3,)``."""
    cap_rotation: np.ndarray
    """The cap's rotation (frame 1), ``(3, 3)``: the least-squares rigid
    motion of its nodes."""
    top_position: np.ndarray
    """Centre of the cap's top plane (the model's tracked plane), frame 0
    (m), ``(3,)``."""
    path_lengths: np.ndarray
    """Each path's deformed length (m): the sum of its cable's chords, ``(n_paths,)``."""
    rim_markers: np.ndarray
    """The rim markers (``Model.rim_markers``: on the cap's top plane),
    frame 0 (m), ``(k, 3)``."""
    iterations: int
    """Newton iterations spent reaching this step (all its increments)."""
    increments: int
    """Increments (after cutbacks) spent reaching this step."""
    residual: float
    """Final relative residual norm (FElupe's criterion); NaN when not reached."""

    @property
    def bend_angle(self) -> float:
        """Angle (rad) between the cap's axis and ``e3``: the tip rotation
        (the model's ``kappa * lambda * L``)."""
        c = float(np.clip(self.cap_rotation[2, 2], -1.0, 1.0))
        return math.acos(c) if self.converged else math.nan

    @property
    def twist_angle(self) -> float:
        """The cap's twist (rad) about its own axis: the twist part of the
        swing-twist decomposition ``R = swing * Rz(alpha)`` (the model's
        ``R(L) = Rz(alpha_max) R_pcc(L)`` is of that form, with
        ``alpha = alpha_max``: spec section 2)."""
        if not self.converged:
            return math.nan
        R = self.cap_rotation
        # the unit quaternion (w, x, y, z) of R; the twist about e3 is
        # 2 atan2(z, w) (a swing about an axis normal to e3 adds nothing to z)
        w = math.sqrt(max(0.0, 1.0 + float(np.trace(R)))) / 2.0
        if w < 1e-6:
            return math.nan  # a half turn: the split is not defined
        z = (float(R[1, 0]) - float(R[0, 1])) / (4.0 * w)
        return 2.0 * math.atan2(z, w)

    @property
    def bend_direction(self) -> float:
        """Azimuth (rad) toward which the cap's axis leans: ``atan2`` of its
        ``e2`` and ``e1`` components (the model's ``phi``)."""
        a = self.cap_rotation[:, 2]
        return math.atan2(float(a[1]), float(a[0])) if self.converged else math.nan


@dataclasses.dataclass
class FemResult:
    """A load ramp of :func:`solve`: the rest state and one
    :class:`FemState` per tension row."""

    host: Host
    """The segment's host."""
    mesh_settings: MeshSettings
    """The mesh divisions."""
    settings: FemSolverSettings
    """The formulation and solver settings."""
    gravity: np.ndarray
    """Gravitational acceleration (m/s^2, frame 1), ``(3,)``; zero: off."""
    tip_force: np.ndarray
    """The force on the cap's top plane (N, frame 1), ``(3,)``."""
    cap_mass: float
    """The part of the model's mass (kg) put in the top cap."""
    rest: FemState
    """The rest state: gravity and the tip force at zero tension."""
    steps: List[FemState]
    """One state per tension row."""
    status: str
    """``"converged"`` or what stopped the ramp."""
    n_points: int
    """Mesh nodes."""
    n_cells: int
    """Mesh hexahedra (cylinder and cap)."""
    wall_time: float
    """Seconds spent (mesh and solve)."""

    @property
    def converged(self) -> np.ndarray:
        """Whether each tension row converged, ``(n,)``."""
        return np.array([s.converged for s in self.steps], dtype=bool)

    @property
    def all_converged(self) -> bool:
        """Whether the rest state and every row converged."""
        return bool(self.rest.converged and np.all(self.converged))

    @property
    def tensions(self) -> np.ndarray:
        """The tension rows (N), ``(n, n_paths)``."""
        return np.array([s.tensions for s in self.steps])

    @property
    def bend_angle(self) -> np.ndarray:
        """:attr:`FemState.bend_angle` per row (rad)."""
        return np.array([s.bend_angle for s in self.steps])

    @property
    def cap_position(self) -> np.ndarray:
        """:attr:`FemState.cap_position` per row (m), ``(n, 3)``."""
        return np.array([s.cap_position for s in self.steps])

    @property
    def path_lengths(self) -> np.ndarray:
        """:attr:`FemState.path_lengths` per row (m), ``(n, n_paths)``."""
        return np.array([s.path_lengths for s in self.steps])

    @property
    def iterations(self) -> np.ndarray:
        """Newton iterations per row."""
        return np.array([s.iterations for s in self.steps], dtype=np.int64)


@dataclasses.dataclass
class _Loads:
    """Where the ramp stands: the tensions (N), the fraction of the rest
    loads (gravity, tip force) and the last converged residual."""

    T: np.ndarray
    r: float = 0.0
    residual: float = math.nan


def _rigid_fit(X: np.ndarray, x: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rigid motion ``x = R (X - cX) + cx`` closest to the point pairs
    in least squares (Kabsch): ``(R, cX, cx)``."""
    cX, cx = X.mean(axis=0), x.mean(axis=0)
    H = (X - cX).T @ (x - cx)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    return R, cX, cx


def _vector(name: str, v: Optional[npt.ArrayLike]) -> np.ndarray:
    if v is None:
        return np.zeros(3)
    a = np.asarray(v, dtype=float).ravel()
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected 3 finite components, got {v!r}")
    return a


def solve(
    model: Union[Model, str, "os.PathLike[str]"],
    tensions: npt.ArrayLike,
    *,
    gravity: Union[None, str, npt.ArrayLike] = None,
    tip_force: Optional[npt.ArrayLike] = None,
    cap_mass: float = 0.0,
    markers: int = 8,
    mesh_settings: Optional[MeshSettings] = None,
    settings: Optional[FemSolverSettings] = None,
) -> FemResult:
    """Solves the host of ``model`` (a :class:`softskin.Model`, preset name
    or model file) under a ramp of cable tensions on its paths.

    ``tensions`` (N): rows ``(n_steps, n_paths)``, one per load step in
    order (a 1-D row is one step), each ``>= 0`` (a string pulls, never
    pushes). ``gravity``: None (off), ``"model"`` (the file's
    ``environment.gravity``) or a vector (m/s^2, frame 1: ``(0, 0, -9.81)``
    upright, ``(0, 0, 9.81)`` hanging, ``(9.81, 0, 0)`` on its side);
    ``rho = (mass - cap_mass) / volume`` in the cylinder and ``cap_mass``
    (kg, default 0: the model puts all its mass on the cylinder) in the cap.
    ``tip_force`` (N, frame 1): a dead load on the cap's top plane.
    ``markers``: the number of rim markers (``Model.rim_markers``).

    Gravity and the tip force are ramped first (``settings.rest_steps``
    increments: :attr:`FemResult.rest`), then each tension row from the
    previous one, a failed increment halved up to
    ``settings.max_cutbacks`` times; when that is not enough the ramp stops
    there, the rows not reached are NaN with ``converged`` False, and
    ``status`` says where. Bad arguments raise ``ValueError`` naming them.
    """
    t_start = time.perf_counter()
    m = _model(model)
    h = host(m)
    ms = mesh_settings or MeshSettings()
    s = settings or FemSolverSettings()
    ms.validate()
    s.validate()
    n_paths = len(h.paths)
    T = np.asarray(tensions, dtype=float)
    if T.ndim == 1:
        T = T[None, :]
    if T.ndim != 2 or T.shape[1] != n_paths or T.shape[0] == 0:
        raise ValueError(
            f"tensions: expected rows of {n_paths} tensions (one per path), got shape {np.shape(tensions)}"
        )
    if not np.all(np.isfinite(T)) or np.any(T < 0):
        raise ValueError("tensions: must be finite and >= 0 (N): a cable pulls, never pushes")
    if isinstance(gravity, str):
        if gravity != "model":
            raise ValueError(f"gravity: expected None, 'model' or a vector, got {gravity!r}")
        gvec = np.array(h.gravity, dtype=float)
    else:
        gvec = _vector("gravity", gravity)
    fvec = _vector("tip_force", tip_force)
    if isinstance(cap_mass, bool) or not (
        isinstance(cap_mass, (int, float)) and math.isfinite(cap_mass) and 0.0 <= cap_mass < h.mass
    ):
        raise ValueError(f"cap_mass: must be in [0, body.mass = {h.mass} kg), got {cap_mass!r}")
    refs = m.rim_markers(markers)

    sm = mesh(h.length, h.radius, h.cap_length, ms)
    fem = _felupe()
    all_cells = np.vstack([sm.host_cells, sm.cap_cells])
    Region = fem.RegionHexahedron if sm.cell_type == "hexahedron" else fem.RegionQuadraticHexahedron
    field = fem.FieldContainer([fem.Field(Region(fem.Mesh(sm.points, all_cells, sm.cell_type)), dim=3)])
    rh = Region(fem.Mesh(sm.points, sm.host_cells, sm.cell_type))
    rc = Region(fem.Mesh(sm.points, sm.cap_cells, sm.cell_type))
    fh = fem.FieldContainer([fem.Field(rh, dim=3)])
    fc = fem.FieldContainer([fem.Field(rc, dim=3)])
    fh.link(field)
    fc.link(field)
    c1 = h.yeoh[0]
    mu0 = h.mu0
    host_solid = fem.SolidBodyNearlyIncompressible(_Yeoh(*h.yeoh), fh, bulk=s.bulk_ratio * mu0)
    cap_solid = fem.SolidBodyNearlyIncompressible(
        _Yeoh(s.cap_ratio * c1, 0.0, 0.0), fc, bulk=s.bulk_ratio * s.cap_ratio * mu0
    )
    v_host = float(np.sum(rh.dV))
    v_cap = float(np.sum(rc.dV))
    host_weight = fem.SolidBodyForce(fh, values=np.zeros(3), scale=(h.mass - cap_mass) / v_host)
    cap_weight = fem.SolidBodyForce(fc, values=np.zeros(3), scale=cap_mass / v_cap)
    top_nodes = np.where(sm.cap_top)[0]
    tip = fem.PointLoad(field, points=top_nodes, values=np.zeros(3))
    cables = [_Cable(field, *sm.path_points(p, ms.path_points, s.cable_width)) for p in h.paths]
    items: List[Any] = [host_solid, cap_solid, *cables, host_weight, cap_weight, tip]
    bounds = {"base": fem.Boundary(field[0], mask=sm.base)}
    dof0, dof1 = fem.dof.partition(field, bounds)
    ext0 = fem.dof.apply(field, bounds, dof0)
    cap_idx = np.where(sm.cap)[0]
    L, lc = h.length, h.cap_length

    cur = _Loads(np.zeros(n_paths))

    def apply(Tv: np.ndarray, r: float) -> None:
        for c, t in zip(cables, Tv):
            c.tension = float(t)
        host_weight.update(r * gvec)
        cap_weight.update(r * gvec)
        tip.update(r * fvec / len(top_nodes))

    def attempt(Tv: np.ndarray, r: float) -> int:
        apply(Tv, r)
        res = fem.newtonraphson(
            field, items=items, dof1=dof1, dof0=dof0, ext0=ext0, verbose=0,
            tol=s.tol, maxiter=s.maxiter, solver=_linear_solve,
        )
        if not res.success or not np.all(np.isfinite(res.x[0].values)):
            raise RuntimeError("not converged")
        field.link(res.x)
        cur.residual = float(res.fnorms[-1])
        return int(res.iterations)

    def advance(T_to: np.ndarray, r_to: float) -> Tuple[int, int]:
        """Moves the loads to ``(T_to, r_to)`` with cutbacks; returns
        (iterations, increments); RuntimeError when it cannot."""
        iters = incs = 0
        last_error = ""
        while not (np.array_equal(cur.T, T_to) and cur.r == r_to):
            frac, cuts = 1.0, 0
            while True:
                T_try = cur.T + frac * (T_to - cur.T)
                r_try = cur.r + frac * (r_to - cur.r)
                saved = field[0].values.copy()
                cps = (host_solid.checkpoint(), cap_solid.checkpoint())
                try:
                    with np.errstate(all="ignore"):
                        iters += attempt(T_try, r_try)
                    break
                except (RuntimeError, ValueError, FloatingPointError, np.linalg.LinAlgError) as e:
                    last_error = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
                    field[0].values = saved
                    host_solid.restore(cps[0])
                    cap_solid.restore(cps[1])
                    fh.link(field)
                    fc.link(field)
                    cuts += 1
                    if cuts > s.max_cutbacks:
                        raise RuntimeError(
                            f"no convergence toward tensions {np.round(T_to, 6).tolist()} N "
                            f"(rest loads at {r_to:.3g}) after {s.max_cutbacks} cutbacks; "
                            f"last converged: tensions {np.round(cur.T, 6).tolist()} N "
                            f"(last error: {last_error})"
                        ) from None
                    frac *= 0.5
            incs += 1
            if frac == 1.0:
                cur.T, cur.r = T_to.copy(), r_to
            else:
                cur.T, cur.r = T_try, r_try
        return iters, incs

    def measure(iters: int, incs: int) -> FemState:
        u = field[0].values
        X = sm.points[cap_idx]
        R, cX, cx = _rigid_fit(X, X + u[cap_idx])

        def pose(p: np.ndarray) -> np.ndarray:
            return np.asarray(R @ (p - cX) + cx)

        top = pose(np.array([0.0, 0.0, L + lc])) + np.array([0.0, 0.0, lc])
        rim = np.array([pose(np.array([x, y, L + lc])) for x, y in refs]) + np.array([0.0, 0.0, lc])
        return FemState(
            converged=True,
            tensions=cur.T.copy(),
            cap_position=pose(np.array([0.0, 0.0, L])),
            cap_rotation=R,
            top_position=top,
            path_lengths=np.array([c.length() for c in cables]),
            rim_markers=rim.reshape(len(refs), 3),
            iterations=iters,
            increments=incs,
            residual=cur.residual,
        )

    def missing(Tv: np.ndarray, iters: int = 0, incs: int = 0) -> FemState:
        nan3 = np.full(3, np.nan)
        return FemState(False, np.asarray(Tv, dtype=float).copy(), nan3, np.full((3, 3), np.nan), nan3,
                        np.full(n_paths, np.nan), np.full((len(refs), 3), np.nan), iters, incs, math.nan)

    status = "converged"
    rest = missing(np.zeros(n_paths))
    states: List[FemState] = []
    try:
        iters = incs = 0
        if np.any(gvec != 0) or np.any(fvec != 0):
            for k in range(1, s.rest_steps + 1):
                it, inc = advance(np.zeros(n_paths), k / s.rest_steps)
                iters += it
                incs += inc
        else:
            cur.r = 1.0
            iters += attempt(np.zeros(n_paths), 1.0)
            incs += 1
        rest = measure(iters, incs)
        for row in T:
            it, inc = advance(row, 1.0)
            states.append(measure(it, inc))
    except RuntimeError as e:
        status = str(e)
    while len(states) < T.shape[0]:
        states.append(missing(T[len(states)]))
    return FemResult(
        host=h,
        mesh_settings=ms,
        settings=s,
        gravity=gvec,
        tip_force=fvec,
        cap_mass=float(cap_mass),
        rest=rest,
        steps=states,
        status=status,
        n_points=sm.n_points,
        n_cells=sm.n_cells,
        wall_time=time.perf_counter() - t_start,
    )


# --------------------------------------------------------------------------
# the segment model, like-for-like


#: The actuator law :func:`tension_model` gives the chosen path: ``F_a = c1
#: P`` with ``c1`` = this (N/Pa), so a pressure of ``T / c1`` is a tension
#: ``T`` (seed 000 eq. 10 with ``c0 = c2 = c3 = c4 = 0``).
TENSION_PER_PASCAL = 1e-3


def _path_list(path: Union[int, Sequence[int]], n_paths: int) -> List[int]:
    """``path`` (one 0-based path index, or a sequence of distinct ones) as
    a list; ``ValueError`` naming ``path`` when one is out of range, repeated
    or not an int, or the sequence is empty."""
    if isinstance(path, bool):
        raise ValueError(f"path: expected a path index or a sequence of them, got {path!r}")
    if isinstance(path, (int, np.integer)):
        out: List[Any] = [path]
    else:
        try:
            out = list(path)
        except TypeError:
            raise ValueError(f"path: expected a path index or a sequence of them, got {path!r}") from None
    if not out:
        raise ValueError("path: expected at least one path index, got none")
    for k in out:
        if isinstance(k, bool) or not (isinstance(k, (int, np.integer)) and 0 <= k < n_paths):
            raise ValueError(f"path: expected 0 to {n_paths - 1}, got {k!r}")
    if len(set(int(k) for k in out)) != len(out):
        raise ValueError(f"path: each path at most once, got {path!r}")
    return [int(k) for k in out]


def tension_model(
    model: Union[Model, str, "os.PathLike[str]"],
    path: Union[int, Sequence[int]] = 0,
    *,
    compressibility: bool = True,
    gravity: bool = False,
    strain_stiffening: bool = False,
    gravity_model: str = "lumped",
) -> Model:
    """``model`` made like-for-like with the FEM: the host alone (features
    ``sensor_forces``, ``sensor_plasticity`` and ``interface`` off, so a
    path's length is its actuator's and only the tension acts), the
    ``compressibility``, ``gravity`` and ``strain_stiffening`` features as
    given (the rest as in the file), gravity in the form ``gravity_model``
    names (``"lumped"``: seed 000's weight at the midpoint; ``"distributed"``:
    spread along the body by virtual work, issue 20), and path ``path``
    (0-based; or each of a sequence of paths, e.g. ``[0, 2]`` for two
    opposed ones) given an actuator whose tension is ``TENSION_PER_PASCAL *
    P`` (N), so that :func:`model_states` can ask for a tension directly.
    The other paths' actuators stay, at zero pressure (slack)."""
    m = _model(model)
    d: Dict[str, Any] = m.to_dict()
    paths: List[Dict[str, Any]] = d["paths"]
    pulled = _path_list(path, len(paths))
    if gravity_model not in ("lumped", "distributed"):
        raise ValueError(f"gravity_model: expected 'lumped' or 'distributed', got {gravity_model!r}")
    for k in pulled:
        paths[k]["actuator"] = {"coefficients": [0.0, TENSION_PER_PASCAL, 0.0, 0.0, 0.0]}
    features: Dict[str, Any] = dict(d.get("features") or {})
    features.update(
        sensor_forces=False, sensor_plasticity=False, interface=False,
        compressibility=bool(compressibility), gravity=bool(gravity),
        strain_stiffening=bool(strain_stiffening), gravity_model=gravity_model,
    )
    d["features"] = features
    return Model.from_dict(d)


def _actuator_index(model: Model, path: int) -> int:
    """The actuator index of ``path``, which must carry :func:`tension_model`'s
    law (``ValueError`` naming ``path`` otherwise: a pressure of ``T /
    TENSION_PER_PASCAL`` would be no tension ``T`` under the file's law)."""
    d: Dict[str, Any] = model.to_dict()
    paths: List[Dict[str, Any]] = d["paths"]
    if not 0 <= path < len(paths) or paths[path].get("actuator") is None:
        raise ValueError(f"path: path {path} has no actuator in {model.name}")
    law = [float(c) for c in paths[path]["actuator"].get("coefficients", [])]
    if law != [0.0, TENSION_PER_PASCAL, 0.0, 0.0, 0.0]:
        raise ValueError(
            f"path: path {path} of {model.name} does not carry tension_model's actuator "
            f"(coefficients {law}): make the model with tension_model(model, {path}) or with this path listed"
        )
    return sum(1 for p in paths[:path] if p.get("actuator") is not None)


def model_solutions(
    model: Model, path: Union[int, Sequence[int]], tensions: npt.ArrayLike
) -> List[MechanicsResult]:
    """The equilibria of a :func:`tension_model` with path ``path`` (or
    each of a sequence of paths) pulled at each of ``tensions`` (N, in
    order, each solve warm-started from the previous), as
    :class:`softskin.MechanicsResult` (state, path lengths, tensions).
    ``tensions``: ``(n,)``, the same tension on every path named, or ``(n,
    k)``, one column per path of the sequence. Raises
    ``softskin.ConvergenceError`` when the model does not converge (never a
    silent guess), ``ValueError`` for a bad argument."""
    pulled = _path_list(path, model.n_paths)
    T = np.asarray(tensions, dtype=float)
    if T.ndim <= 1:
        T = np.repeat(T.reshape(-1, 1), len(pulled), axis=1)
    elif T.ndim != 2 or T.shape[1] != len(pulled):
        raise ValueError(
            f"tensions: expected (n,) or (n, {len(pulled)}) tensions for paths {pulled}, got shape {T.shape}"
        )
    if not np.all(np.isfinite(T)) or np.any(T < 0):
        raise ValueError("tensions: must be finite and >= 0 (N)")
    ks = [_actuator_index(model, k) for k in pulled]
    P = np.zeros((T.shape[0], model.n_actuators))
    P[:, ks] = T / TENSION_PER_PASCAL
    out: List[MechanicsResult] = []
    warm = None
    for p in P:
        r = model.mechanics(p, warm=warm, strict=True)
        out.append(r)
        warm = r.state
    return out


def model_states(model: Model, path: Union[int, Sequence[int]], tensions: npt.ArrayLike) -> np.ndarray:
    """The equilibrium states ``(n, 4)`` of a :func:`tension_model` with
    path ``path`` (or each of a sequence of paths) pulled at each of
    ``tensions`` (N; as :func:`model_solutions`, whose states these are).
    Raises ``softskin.ConvergenceError`` when the model does not converge
    (never a silent guess), ``ValueError`` for a bad argument."""
    return np.array([r.state for r in model_solutions(model, path, tensions)]).reshape(-1, 4)


def model_top(model: Model, state: npt.ArrayLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The model's ``(cap_position, cap_rotation, top_position)`` at
    ``state``, as :class:`FemState` has them: the cylinder's top centre in
    frame 1 (m; ``Model.centerline``, seed 000 eq. 19), the top cap's
    rotation, and its top plane's centre in frame 0 (m; ``Model.top_points``,
    eq. 18)."""
    q = np.asarray(state, dtype=float).ravel()
    r = 0.01
    p = np.asarray(model.top_points(q, np.array([[0.0, 0.0], [r, 0.0], [0.0, r]])))
    e1 = (p[1] - p[0]) / r
    e2 = (p[2] - p[0]) / r
    R = np.column_stack([e1, e2, np.cross(e1, e2)])
    c = np.asarray(model.centerline(q, 2))[-1] - np.array([0.0, 0.0, model.cap_length])
    return c, R, p[0]


def rotation_angle(R: npt.ArrayLike) -> float:
    """The angle (rad, in ``[0, pi]``) of a rotation matrix ``R`` (3 x 3):
    ``acos((trace R - 1) / 2)``; of ``A^T B`` it is how far two rotations
    are apart. ``ValueError`` naming ``R`` for another shape."""
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"R: expected a 3 x 3 rotation matrix, got shape {R.shape}")
    return math.acos(float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def compare(
    model: Union[Model, str, "os.PathLike[str]"] = "parallel-dragonskin10",
    path: int = 0,
    tensions: Sequence[float] = (2.0, 4.0, 6.0),
    *,
    compressibility: bool = True,
    fem: Optional[FemResult] = None,
    mesh_settings: Optional[MeshSettings] = None,
    settings: Optional[FemSolverSettings] = None,
    rotation_tolerance: float = 1.0,
    position_tolerance: float = 1.0,
) -> List[Comparison]:
    """The segment model beside the FEM for one path of ``model`` pulled
    at each of ``tensions`` (N), host only and without gravity
    (:func:`tension_model` with ``compressibility`` as given): per tension
    the tip rotation (deg: :attr:`FemState.bend_angle` and the model's angle
    of ``e3`` at the top, ``kappa lambda L``), the angle between the two tip
    rotations (deg; 0 when they agree), and the cylinder top centre's
    ``x``, ``y``, ``z`` in frame 1 (mm), as
    :class:`softskin.paper.Comparison` rows (``paper`` holds the FEM's
    value, ``model`` the model's, ``difference`` model minus FEM, signed).
    Tolerances: ``rotation_tolerance`` (deg) and ``position_tolerance``
    (mm). ``fem``: a :func:`solve` result with these tension rows on that
    path (else it is solved here, with ``mesh_settings`` and ``settings``).
    """
    base = _model(model)
    tm = tension_model(base, path, compressibility=compressibility)
    T = np.asarray(tensions, dtype=float).ravel()
    rows = np.zeros((T.size, base.n_paths))
    rows[:, path] = T
    if fem is None:
        fem = solve(base, rows, mesh_settings=mesh_settings, settings=settings)
    elif fem.tensions.shape != rows.shape or not np.allclose(fem.tensions, rows):
        raise ValueError("fem: its tension rows are not those of path and tensions")
    if np.any(fem.gravity != 0) or np.any(fem.tip_force != 0):
        raise ValueError("fem: compare takes a run without gravity or tip force (host and tension only)")
    if not fem.all_converged:
        raise RuntimeError(f"the FEM did not converge, nothing to compare: {fem.status}")
    states = model_states(tm, path, T)
    case_base = f"{base.name} path {base.path_names[path]}, {'C on' if compressibility else 'C off'}"
    source = "softskin.fem (FElupe), docs/fem.md"
    out: List[Comparison] = []

    def row(quantity: str, case: str, f: float, mv: float, units: str, tol: float, note: str = "") -> None:
        d = paper_judge(quantity, case, float(f), float(mv), units, source, kind="reported",
                        tolerance=tol, note=note)
        out.append(Comparison(**d))

    for i, t in enumerate(T):
        st = fem.steps[i]
        c, R, _ = model_top(tm, states[i])
        case = f"{case_base}, T = {t:g} N"
        angle_model = math.degrees(math.acos(float(np.clip(R[2, 2], -1.0, 1.0))))
        row("tip_rotation", case, math.degrees(st.bend_angle), angle_model, "deg", rotation_tolerance)
        rel = rotation_angle(R.T @ st.cap_rotation) if st.converged else math.nan
        row("tip_rotation_mismatch", case, 0.0, math.degrees(rel), "deg", rotation_tolerance,
            note="the angle of R_fem^T R_model: 0 when the tip rotations agree")
        for j, axis in enumerate("xyz"):
            row(f"tip_{axis}", case, 1e3 * st.cap_position[j], 1e3 * c[j], "mm", position_tolerance,
                note="the cylinder's top centre, frame 1")
    return out
