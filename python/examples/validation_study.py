"""The segment model against the finite-element reference: the validation
study of issue 20 (item 3), written as ``docs/validation.md``.

Run (FElupe needed, the ``spa`` extra; about 5 min on the default mesh, on 2 shared cores):

    python python/examples/validation_study.py -o docs/validation.md
    python python/examples/validation_study.py --mesh fine --cases bending

Every case loads the host of a preset in ``softskin.fem`` (FElupe, the
cylinder as a hyperelastic solid, docs/fem.md) and in the segment model made
like-for-like (``fem.tension_model``: host only, tensions given directly),
in the feature sets that matter for it, and judges each model value against
the FEM's with ``softskin.paper``'s judge (FEM value, model value, signed
difference, tolerance, PASS/MISS; a miss is a miss):

- bending: parallel-dragonskin10, path 1 pulled from 1 N to 14 N (about
  10 to 130 deg of bend): tip rotation (3 % of the FEM's, and 1 deg) and the
  cylinder's top centre (1 mm), compressibility on, off, and on with strain
  stiffening;
- axial: paths 1 and 3 (opposed) at equal tensions, pure compression: the
  cylinder's shortening (3 %, 1 mm);
- twist: twisting-dragonskin10, its path 2 (a half-turn helix, beta0 > 0)
  pulled: twist angle, tip rotation, bend direction, the rotation between
  the two caps, the top centre;
- gravity: path 1 from 0 to 6 N upright, hanging and in two horizontal
  mounts: the model without gravity, with the weight lumped (seed 000) and
  distributed (issue 20): tip rotation, the bend gravity adds, the twist,
  the rotation between the caps, the top centre;
- the range of validity: per case, model and criterion, up to which bend
  (deg) and strain (%) every row is within it.

All SI inside; the tables are in N, deg, mm and per cent (strains: the
FEM's, of the pulled path against its undeformed length, or of the axis).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, cast

import numpy as np

import softskin
from softskin import fem
from softskin._softskin import paper_judge
from softskin.paper import Comparison

PARALLEL = "parallel-dragonskin10"
TWISTING = "twisting-dragonskin10"

#: Tensions (N) of each case's ramp.
BENDING_TENSIONS = tuple(float(t) for t in range(1, 15))
AXIAL_TENSIONS = tuple(float(t) for t in range(1, 9))
TWIST_TENSIONS = (0.5, 1.0, 2.0, 3.0, 4.0)
GRAVITY_TENSIONS = tuple(float(t) for t in range(0, 7))

#: The mounts of the gravity case: (name, gravity in frame 1, m/s^2, what it means).
ORIENTATIONS: Tuple[Tuple[str, Tuple[float, float, float], str], ...] = (
    ("upright", (0.0, 0.0, -9.81), "the base below the top (the presets' mount)"),
    ("hanging", (0.0, 0.0, 9.81), "the top below the base"),
    ("horizontal, against the bend", (-9.81, 0.0, 0.0),
     "the axis horizontal, path 1 (+x) on top: gravity along -x, the cable lifts the segment"),
    ("horizontal, across the bend", (0.0, 9.81, 0.0),
     "the axis horizontal, path 1 at the side: gravity along +y, normal to the cable's bending plane"),
)

#: The meshes of ``--mesh``: the default (the tests', docs/fem.md: -0.64 deg
#: at 57 deg of bend) and 16 x 2 x 48 (within about 0.15 deg of the
#: converged FEM there).
MESHES: Dict[str, fem.MeshSettings] = {
    "default": fem.MeshSettings(),
    "fine": fem.MeshSettings(axial=48),
}

#: The criteria: (name, tolerance, relative to the FEM's value).
RELATIVE = ("3 %", 0.03, True)
ANGLE = ("1 deg", 1.0, False)
POSITION = ("1 mm", 1.0, False)
ADDED = ("1 deg added", 1.0, False)
CRITERIA = (RELATIVE[0], ANGLE[0], POSITION[0], ADDED[0])

SOURCE = "softskin.fem (FElupe), docs/fem.md"

#: The line after which ``-o`` rewrites the page (the text above it is kept).
MARKER = "<!-- Everything below is written by python/examples/validation_study.py: edit the script, not the tables. -->"


# --------------------------------------------------------------------------
# rows and cases


@dataclasses.dataclass(frozen=True)
class Check:
    """One judged quantity of a row under one criterion."""

    criterion: str
    """``"3 %"``, ``"1 deg"``, ``"1 mm"`` or ``"1 deg added"``."""
    row: Comparison
    """The judged row: ``paper`` is the FEM's value, ``model`` the model's,
    ``difference`` model minus FEM (signed), ``passes`` the verdict."""


@dataclasses.dataclass(eq=False)
class Row:
    """One load step of a case under one model variant."""

    variant: str
    """The model's feature set, e.g. ``"C on"``."""
    tension: float
    """The tension (N) on each pulled path."""
    bend: float
    """The FEM's tip rotation (deg): where the row lies in bend."""
    strain: float
    """The FEM's strain (%) of the case's reference (a path or the axis)."""
    checks: List[Check]

    def verdict(self, criterion: str) -> Optional[bool]:
        """Whether every check of ``criterion`` passes (None: the row has none)."""
        got = [c.row.passes for c in self.checks if c.criterion == criterion]
        if not got:
            return None
        return all(bool(p) for p in got)

    def check(self, quantity: str, criterion: str) -> Optional[Check]:
        """The check of ``quantity`` under ``criterion``, if the row has it."""
        for c in self.checks:
            if c.row.quantity == quantity and c.criterion == criterion:
                return c
        return None


@dataclasses.dataclass(frozen=True)
class Column:
    """A group of columns of a case's tables: one or more quantities in the
    same units, their FEM and model values, differences and verdicts."""

    title: str
    quantities: Tuple[str, ...]
    criteria: Tuple[str, ...]
    percent: bool = False
    """Also show the difference in per cent of the FEM's value."""
    show_fem: bool = True
    """Show the FEM's value (False where the row's bend column is it, or
    where it is 0 by definition: the angle between the two caps)."""


@dataclasses.dataclass
class Case:
    """One case of the study: its set-up, rows and tables."""

    key: str
    title: str
    setup: str
    strain_label: str
    columns: List[Column]
    variants: List[str]
    rows: List[Row]
    fem_wall: float
    model_wall: float
    fem_steps: int
    notes: List[str] = dataclasses.field(default_factory=list)
    group: Optional[str] = None
    """A heading shared with the next cases (:data:`GROUPS` holds its text)."""


def _judge(quantity: str, case: str, fem_value: float, model_value: float, units: str,
           criterion: Tuple[str, float, bool], note: str = "") -> Check:
    name, tol, relative = criterion
    d = paper_judge(quantity, case, float(fem_value), float(model_value), units, SOURCE,
                    kind="reported", tolerance=tol, relative=relative, note=note)
    return Check(name, Comparison(**d))


def _deg(x: float) -> float:
    return math.degrees(x)


def _rotation_between(a: np.ndarray, b: np.ndarray) -> float:
    """The angle (deg) of the rotation ``a^T b``: 0 when they agree."""
    return _deg(fem.rotation_angle(a.T @ b))


def _wrapped(reference: float, angle: float) -> float:
    """``angle`` (deg) on the branch nearest ``reference`` (deg)."""
    return reference + (angle - reference + 180.0) % 360.0 - 180.0


@dataclasses.dataclass(frozen=True)
class _Pose:
    """A cap pose in the units of the tables."""

    bend: float  # deg, the cap axis's angle to e3
    direction: float  # deg, the azimuth it leans toward
    twist: float  # deg
    rotation: np.ndarray  # (3, 3)
    tip: np.ndarray  # mm, the cylinder's top centre, frame 1


def _fem_pose(s: fem.FemState) -> _Pose:
    """The FEM's cap pose (:class:`fem.FemState`: the Kabsch fit of the cap's nodes)."""
    return _Pose(_deg(s.bend_angle), _deg(s.bend_direction), _deg(s.twist_angle),
                 s.cap_rotation, 1e3 * s.cap_position)


def _model_pose(model: softskin.Model, q: np.ndarray) -> _Pose:
    """The model's cap pose at state ``q`` (:func:`fem.model_top`: spec
    section 2's frame at ``s = l_cyl``, seed 000 eqs. 4 and 19): the bend is
    the angle of the cap's axis to ``e3`` (``kappa lambda l_cyl``), the
    direction its azimuth, the twist ``alpha_max``."""
    c, R, _ = fem.model_top(model, q)
    axis = R[:, 2]
    return _Pose(_deg(math.acos(float(np.clip(R[2, 2], -1.0, 1.0)))),
                 _deg(math.atan2(float(axis[1]), float(axis[0]))), _deg(float(q[3])), R, 1e3 * c)


#: Judges a FEM state (and its pose) against the model's pose: a case's quantities.
CheckMaker = Callable[[str, fem.FemState, _Pose, _Pose], List[Check]]

_NAN_POSE = _Pose(math.nan, math.nan, math.nan, np.full((3, 3), np.nan), np.full(3, np.nan))


def _model_ramp(model: softskin.Model, paths: Sequence[int],
                tensions: Sequence[float]) -> Tuple[List[Optional[softskin.MechanicsResult]], List[str]]:
    """The model's equilibria along the ramp; a tension where it does not
    converge is None (its rows are judged on NaN: a miss), with a note."""
    try:
        return list(fem.model_solutions(model, list(paths), list(tensions))), []
    except softskin.ConvergenceError:
        pass
    out: List[Optional[softskin.MechanicsResult]] = []
    notes: List[str] = []
    for t in tensions:
        try:
            out.append(fem.model_solutions(model, list(paths), [t])[0])
        except softskin.ConvergenceError as e:
            out.append(None)
            notes.append(f"the model ({model.name}) did not converge at T = {t:g} N: {e}")
    return out, notes


def _tension_rows(n_paths: int, paths: Sequence[int], tensions: Sequence[float]) -> np.ndarray:
    T = np.zeros((len(tensions), n_paths))
    for k in paths:
        T[:, k] = tensions
    return T


def _solve(model: softskin.Model, paths: Sequence[int], tensions: Sequence[float],
           mesh_settings: Optional[fem.MeshSettings], gravity: Optional[Sequence[float]] = None) -> fem.FemResult:
    return fem.solve(model, _tension_rows(model.n_paths, paths, tensions),
                     gravity=None if gravity is None else list(gravity), mesh_settings=mesh_settings)


def _fem_notes(r: fem.FemResult) -> List[str]:
    if r.all_converged:
        return []
    return [f"the FEM stopped: {r.status}; the rows not reached are left out"]


def _ramp_rows(
    case: str,
    model: softskin.Model,
    paths: Sequence[int],
    ref_path: int,
    result: fem.FemResult,
    undeformed: np.ndarray,
    variants: Dict[str, Dict[str, Any]],
    checks: CheckMaker,
) -> Tuple[List[Row], List[str], float]:
    """The rows of a tension ramp, per model variant: ``variants`` maps a
    name to :func:`fem.tension_model`'s keywords; ``checks`` judges one FEM
    state against one model state."""
    rows: List[Row] = []
    notes: List[str] = []
    t0 = time.perf_counter()
    steps = [s for s in result.steps if s.converged]
    tensions = [float(s.tensions[paths[0]]) for s in steps]
    for name, kw in variants.items():
        tm = fem.tension_model(model, list(paths), **kw)
        sols, more = _model_ramp(tm, paths, tensions)
        notes += more
        for s, sol, t in zip(steps, sols, tensions):
            fp = _fem_pose(s)
            mp = _NAN_POSE if sol is None else _model_pose(tm, sol.state)
            strain = 100.0 * (float(s.path_lengths[ref_path]) / float(undeformed[ref_path]) - 1.0)
            label = f"{case}, {name}, T = {t:g} N"
            rows.append(Row(name, t, fp.bend, strain, checks(label, s, fp, mp)))
    return rows, notes, time.perf_counter() - t0


class _TipChecks:
    """Tip rotation (3 %, 1 deg), the top centre's components (1 mm), and
    optionally the twist, the bend direction and the rotation between the
    caps (1 deg)."""

    def __init__(self, axes: str = "xz", twist: bool = False, direction: bool = False,
                 mismatch: bool = False) -> None:
        self.axes, self.twist, self.direction, self.mismatch = axes, twist, direction, mismatch

    def __call__(self, label: str, s: fem.FemState, f: _Pose, m: _Pose) -> List[Check]:
        out: List[Check] = []
        if self.twist:
            out.append(_judge("twist", label, f.twist, m.twist, "deg", RELATIVE))
            out.append(_judge("twist", label, f.twist, m.twist, "deg", ANGLE))
        out.append(_judge("tip_rotation", label, f.bend, m.bend, "deg", RELATIVE))
        out.append(_judge("tip_rotation", label, f.bend, m.bend, "deg", ANGLE))
        if self.direction:
            out.append(_judge("bend_direction", label, f.direction, _wrapped(f.direction, m.direction), "deg",
                              ANGLE, note="the azimuth the cap's axis leans toward"))
        if self.mismatch:
            out.append(_judge("tip_rotation_mismatch", label, 0.0, _rotation_between(f.rotation, m.rotation),
                              "deg", ANGLE, note="the angle of R_fem^T R_model: 0 when the caps agree"))
        for j, axis in enumerate("xyz"):
            if axis in self.axes:
                out.append(_judge(f"tip_{axis}", label, f.tip[j], m.tip[j], "mm", POSITION,
                                  note="the cylinder's top centre, frame 1"))
        return out


def _variant_kw(compressibility: bool = True, strain_stiffening: bool = False) -> Dict[str, Any]:
    return {"compressibility": compressibility, "strain_stiffening": strain_stiffening}


def bending_case(
    mesh_settings: Optional[fem.MeshSettings] = None,
    tensions: Sequence[float] = BENDING_TENSIONS,
) -> Tuple[Case, fem.FemResult]:
    """parallel-dragonskin10's path 1 pulled along ``tensions`` (N), no
    gravity: tip rotation and top centre, compressibility on, off, and on
    with strain stiffening. Returns the case and the FEM's run (the gravity
    cases' reference)."""
    m = softskin.Model.load(PARALLEL)
    t0 = time.perf_counter()
    r = _solve(m, [0], tensions, mesh_settings)
    wall = time.perf_counter() - t0
    variants = {
        "C on": _variant_kw(True),
        "C off": _variant_kw(False),
        "C on, S on": _variant_kw(True, True),
    }
    rows, notes, mwall = _ramp_rows("bending", m, [0], 0, r, r.rest.path_lengths, variants, _TipChecks("xz"))
    case = Case(
        key="bending",
        title="Bending: one path",
        setup=(f"{PARALLEL}, path 1 (+x) pulled at {_tension_list(tensions)} N, no gravity. The model: "
               "compressibility on (the preset's), off, and on with strain stiffening (S: the host's "
               "neo-Hookean law in bending and compression). The tip rotation is judged within 3 % of the "
               "FEM's and within 1 deg, the cylinder's top centre (frame 1) within 1 mm per component."),
        strain_label="path 1 strain",
        columns=[Column("tip rotation (deg)", ("tip_rotation",), ("3 %", "1 deg"), percent=True, show_fem=False),
                 Column("top centre x, z (mm)", ("tip_x", "tip_z"), ("1 mm",))],
        variants=list(variants),
        rows=rows, fem_wall=wall, model_wall=mwall, fem_steps=len(tensions), notes=_fem_notes(r) + notes,
    )
    return case, r


class _AxialChecks:
    def __init__(self, length_mm: float) -> None:
        self.length_mm = length_mm

    def __call__(self, label: str, s: fem.FemState, f: _Pose, m: _Pose) -> List[Check]:
        fs, ms = self.length_mm - f.tip[2], self.length_mm - m.tip[2]
        note = "L - z of the cylinder's top centre"
        return [_judge("shortening", label, fs, ms, "mm", RELATIVE, note=note),
                _judge("shortening", label, fs, ms, "mm", POSITION, note=note)]


def axial_case(
    mesh_settings: Optional[fem.MeshSettings] = None,
    tensions: Sequence[float] = AXIAL_TENSIONS,
) -> Case:
    """parallel-dragonskin10's opposed paths 1 and 3 at equal ``tensions``
    (N each): pure compression, the shortening, compressibility on, on with
    strain stiffening, and off."""
    m = softskin.Model.load(PARALLEL)
    t0 = time.perf_counter()
    r = _solve(m, [0, 2], tensions, mesh_settings)
    wall = time.perf_counter() - t0
    variants = {
        "C on": _variant_kw(True),
        "C on, S on": _variant_kw(True, True),
        "C off": _variant_kw(False),
    }
    L = 1e3 * m.length
    rows, notes, mwall = _ramp_rows("axial", m, [0, 2], 0, r, r.rest.path_lengths, variants, _AxialChecks(L))
    for row in rows:
        # the strain of the axis: the shortening over L
        c = row.check("shortening", "1 mm")
        if c is not None:
            row.strain = -100.0 * c.row.paper / L
    return Case(
        key="axial",
        title="Axial load: two opposed paths",
        setup=(f"{PARALLEL}, paths 1 (+x) and 3 (-x) pulled at {_tension_list(tensions)} N each, no "
               "gravity: pure compression (the FEM does not bend, nor does the model). The shortening "
               "`L - z` of the cylinder's top centre is judged within 3 % of the FEM's and within 1 mm "
               "(the top's height); the model with compressibility on, on with strain stiffening, and "
               "off (which cannot shorten)."),
        strain_label="axial strain",
        columns=[Column("shortening (mm)", ("shortening",), ("3 %", "1 mm"), percent=True)],
        variants=list(variants),
        rows=rows, fem_wall=wall, model_wall=mwall, fem_steps=len(tensions), notes=_fem_notes(r) + notes,
    )


def twist_case(
    mesh_settings: Optional[fem.MeshSettings] = None,
    tensions: Sequence[float] = TWIST_TENSIONS,
) -> Case:
    """twisting-dragonskin10's first helical path with ``beta0 > 0`` pulled
    along ``tensions`` (N): twist, tip rotation, bend direction, the
    rotation between the caps and the top centre."""
    m = softskin.Model.load(TWISTING)
    h = fem.host(m)
    k = next(i for i, p in enumerate(h.paths) if p.beta0 > 0)
    p = h.paths[k]
    t0 = time.perf_counter()
    r = _solve(m, [k], tensions, mesh_settings)
    wall = time.perf_counter() - t0
    variants = {"C on": _variant_kw(True), "C off": _variant_kw(False)}
    checks = _TipChecks("xyz", twist=True, direction=True, mismatch=True)
    rows, notes, mwall = _ramp_rows("twist", m, [k], k, r, r.rest.path_lengths, variants, checks)
    turns = p.beta0 * h.length / (2.0 * math.pi)
    return Case(
        key="twist",
        title="Twist: a helical path",
        setup=(f"{TWISTING}, path {p.name} (beta0 = {p.beta0:.4g} rad/m, beta1 = {p.beta1:.4g} rad: "
               f"{turns:.2g} of a turn, azimuth {math.degrees(p.beta1):.0f} deg at the base and "
               f"{math.degrees(p.beta1 + p.beta0 * h.length) % 360:.0f} deg at the top) pulled at "
               f"{_tension_list(tensions)} N, no gravity. The model's twist is `alpha_max`, the FEM's the "
               "twist of the cap's rotation about its own axis (swing-twist); both are judged within 3 % "
               "and 1 deg, the tip rotation likewise, the bend direction (the azimuth the cap's axis "
               "leans toward) and the angle between the two caps' rotations within 1 deg, the top "
               "centre within 1 mm. Compressibility on and off."),
        strain_label=f"path {p.name} strain",
        columns=[Column("twist (deg)", ("twist",), ("3 %", "1 deg"), percent=True),
                 Column("tip rotation (deg)", ("tip_rotation",), ("3 %", "1 deg"), percent=True, show_fem=False),
                 Column("bend direction (deg)", ("bend_direction",), ("1 deg",)),
                 Column("caps apart (deg)", ("tip_rotation_mismatch",), ("1 deg",), show_fem=False),
                 Column("top centre x, y, z (mm)", ("tip_x", "tip_y", "tip_z"), ("1 mm",))],
        variants=list(variants),
        rows=rows, fem_wall=wall, model_wall=mwall, fem_steps=len(tensions), notes=_fem_notes(r) + notes,
    )


def _with_gravity(model: softskin.Model, g: Sequence[float]) -> softskin.Model:
    """``model`` with its ``environment.gravity`` set to ``g`` (m/s^2, frame 1)."""
    d = model.to_dict()
    env = dict(cast(Dict[str, Any], d.get("environment") or {}))
    env["gravity"] = [float(v) for v in g]
    d["environment"] = env
    return softskin.Model.from_dict(d)


def gravity_case(
    orientation: str,
    mesh_settings: Optional[fem.MeshSettings] = None,
    tensions: Sequence[float] = GRAVITY_TENSIONS,
    reference: Optional[fem.FemResult] = None,
) -> Case:
    """parallel-dragonskin10's path 1 pulled along ``tensions`` (N) in the
    mount ``orientation`` (a name of :data:`ORIENTATIONS`), the FEM under its
    weight against the model without gravity, with the lumped and with the
    distributed weight (compressibility on): tip rotation, the bend gravity
    adds (against ``reference``, a run without gravity on the same mesh
    holding these tensions; solved here when it lacks them), the rotation
    between the caps and the top centre."""
    found = [o for o in ORIENTATIONS if o[0] == orientation]
    if not found:
        raise ValueError(f"orientation: expected one of {[o[0] for o in ORIENTATIONS]}, got {orientation!r}")
    name, g, meaning = found[0]
    m = softskin.Model.load(PARALLEL)
    mg = _with_gravity(m, g)
    t0 = time.perf_counter()
    r = _solve(m, [0], tensions, mesh_settings, gravity=g)
    wall = time.perf_counter() - t0
    ref_bend, ref_wall = _reference(m, tensions, mesh_settings, reference)
    wall += ref_wall
    variants: Dict[str, Dict[str, Any]] = {
        "no G": {"gravity": False},
        "G lumped": {"gravity": True, "gravity_model": "lumped"},
        "G distributed": {"gravity": True, "gravity_model": "distributed"},
    }
    no_g = fem.tension_model(mg, 0, gravity=False)
    steps = [s for s in r.steps if s.converged]
    no_g_sols, _ = _model_ramp(no_g, [0], [float(s.tensions[0]) for s in steps])
    model_ref = {float(s.tensions[0]): (math.nan if q is None else _model_pose(no_g, q.state).bend)
                 for s, q in zip(steps, no_g_sols)}

    def gravity_checks(label: str, s: fem.FemState, f: _Pose, mp: _Pose) -> List[Check]:
        t = float(s.tensions[0])
        out = [_judge("tip_rotation", label, f.bend, mp.bend, "deg", ANGLE),
               _judge("added_bend", label, f.bend - ref_bend[t], mp.bend - model_ref[t], "deg", ADDED,
                      note="the tip rotation under gravity minus that without, each in its own model"),
               _judge("twist", label, f.twist, mp.twist, "deg", ANGLE),
               _judge("tip_rotation_mismatch", label, 0.0, _rotation_between(f.rotation, mp.rotation),
                      "deg", ANGLE, note="the angle of R_fem^T R_model: 0 when the caps agree")]
        for j, axis in enumerate("xyz"):
            out.append(_judge(f"tip_{axis}", label, f.tip[j], mp.tip[j], "mm", POSITION,
                              note="the cylinder's top centre, frame 1"))
        return out

    l0 = np.full(m.n_paths, m.length)  # the straight paths' undeformed length (m)
    rows, notes, mwall = _ramp_rows(f"gravity {name}", mg, [0], 0, r, l0, variants, gravity_checks)
    return Case(
        key=f"gravity {name}",
        title=f"Gravity, {name}",
        setup=(f"Path 1 (+x) pulled at {_tension_list(tensions)} N, {meaning}: gravity "
               f"({g[0]:g}, {g[1]:g}, {g[2]:g}) m/s^2 in frame 1."),
        group="Gravity",
        strain_label="path 1 strain",
        columns=[Column("tip rotation (deg)", ("tip_rotation",), ("1 deg",), show_fem=False),
                 Column("added by gravity (deg)", ("added_bend",), ("1 deg added",)),
                 Column("twist (deg)", ("twist",), ("1 deg",)),
                 Column("caps apart (deg)", ("tip_rotation_mismatch",), ("1 deg",), show_fem=False),
                 Column("top centre x, y, z (mm)", ("tip_x", "tip_y", "tip_z"), ("1 mm",))],
        variants=list(variants),
        rows=rows, fem_wall=wall, model_wall=mwall, fem_steps=len(tensions),
        notes=_fem_notes(r) + notes + _nearer_notes(rows),
    )


def _reference(model: softskin.Model, tensions: Sequence[float], mesh_settings: Optional[fem.MeshSettings],
               reference: Optional[fem.FemResult]) -> Tuple[Dict[float, float], float]:
    """The FEM's tip rotation (deg) without gravity at each tension of path
    1 (0 N: straight), from ``reference`` where it has them (and was run on
    ``mesh_settings`` without gravity), else solved; and the seconds spent."""
    ms = mesh_settings or fem.MeshSettings()
    out: Dict[float, float] = {}
    if reference is not None and reference.mesh_settings == ms and not np.any(reference.gravity != 0):
        for s in reference.steps:
            if s.converged and not np.any(s.tensions[1:]):  # path 1 alone
                out[float(s.tensions[0])] = _deg(s.bend_angle)
    out.setdefault(0.0, 0.0)
    missing = [t for t in tensions if t not in out]
    if not missing:
        return out, 0.0
    t0 = time.perf_counter()
    r = _solve(model, [0], missing, mesh_settings)
    for s in r.steps:
        out[float(s.tensions[0])] = _deg(s.bend_angle) if s.converged else math.nan
    return out, time.perf_counter() - t0


def _nearer_notes(rows: List[Row]) -> List[str]:
    """Where the distributed weight is nearer the FEM than the lumped one:
    the tip rotation, the bend gravity adds, the top centre (distance)."""
    def by(variant: str) -> Dict[float, Row]:
        return {r.tension: r for r in rows if r.variant == variant}

    d, lu = by("G distributed"), by("G lumped")
    loads = [t for t in sorted(d) if t in lu]

    def error(row: Row, what: str) -> float:
        if what == "tip":
            return _tip_distance(row)
        c = row.check(what, "1 deg" if what == "tip_rotation" else "1 deg added")
        return math.nan if c is None else abs(c.row.difference)

    words = []
    for what, name in (("tip_rotation", "tip rotation"), ("added_bend", "added bend"),
                       ("tip", "top centre (distance)")):
        tied = [t for t in loads if abs(error(d[t], what) - error(lu[t], what)) <= 1e-9]
        farther = [t for t in loads if t not in tied and not error(d[t], what) < error(lu[t], what)]
        if not farther and not tied:
            text = f"{name} at every load"
        else:
            text = f"{name} at every load but T = {_tension_list(sorted(farther + tied))} N"
            if tied:
                exact = all(error(d[t], what) <= 1e-9 for t in tied)
                text += f" ({'both exact' if exact else 'as near'} at T = {_tension_list(tied)} N)"
        words.append(text)
    return ["the distributed weight is nearer the FEM than the lumped one in " + "; ".join(words)]


def _tip_distance(row: Row) -> float:
    d = [row.check(f"tip_{a}", "1 mm") for a in "xyz"]
    return math.sqrt(sum(c.row.difference ** 2 for c in d if c is not None))


def _tension_list(tensions: Sequence[float]) -> str:
    return ", ".join(f"{t:g}" for t in tensions)


# --------------------------------------------------------------------------
# the range of validity


@dataclasses.dataclass(frozen=True)
class Validity:
    """How far one model variant stays within one criterion in one case."""

    case: str
    variant: str
    criterion: str
    up_to: Optional[Row]
    """The last row of the unbroken run of passing rows from the first
    load (None: the first row misses)."""
    first_miss: Optional[Row]
    """The first row that misses (None: none does)."""
    passing: List[Row]
    """Every row within the criterion."""
    total: int
    """Rows judged under the criterion."""


def validity(case: Case) -> List[Validity]:
    """Per variant and criterion of ``case``: the range of rows (in order of
    load) within it."""
    out: List[Validity] = []
    for v in case.variants:
        rows = [r for r in case.rows if r.variant == v]
        for c in CRITERIA:
            judged = [r for r in rows if r.verdict(c) is not None]
            if not judged:
                continue
            first_miss = next((r for r in judged if not r.verdict(c)), None)
            before = judged if first_miss is None else judged[: judged.index(first_miss)]
            out.append(Validity(case.key, v, c, before[-1] if before else None, first_miss,
                                [r for r in judged if r.verdict(c)], len(judged)))
    return out


def _where(r: Row, case: Case) -> str:
    bend = f"{r.bend:.1f} deg" if case.key != "axial" else "no bend"
    return f"{bend}, {r.strain:+.1f} % (T = {r.tension:g} N)"


def _bands(rows: List[Row], judged: List[Row]) -> str:
    """The passing rows as runs of consecutive loads, in bend (deg) and strain (%)."""
    if not rows:
        return "none"
    ids = [judged.index(r) for r in rows]
    runs: List[Tuple[int, int]] = []
    for i in ids:
        if runs and runs[-1][1] == i - 1:
            runs[-1] = (runs[-1][0], i)
        else:
            runs.append((i, i))

    def span(a: float, b: float, unit: str, signed: bool) -> str:
        f = "{:+.1f}" if signed else "{:.1f}"
        return f.format(a) + unit if a == b else (f.format(a) + " to " + f.format(b) + unit)

    parts = []
    for a, b in runs:
        ra, rb = judged[a], judged[b]
        parts.append(f"T {span(ra.tension, rb.tension, ' N', False)}: {span(ra.bend, rb.bend, ' deg', False)}, "
                     f"{span(ra.strain, rb.strain, ' %', True)}")
    return "; ".join(parts)


# --------------------------------------------------------------------------
# the page


def _f(v: float, digits: int = 2, signed: bool = False) -> str:
    if not math.isfinite(v):
        return "-"
    return f"{v:+.{digits}f}" if signed else f"{v:.{digits}f}"


def _verdict(p: Optional[bool]) -> str:
    return "-" if p is None else ("PASS" if p else "MISS")


def case_table(case: Case, variant: str) -> str:
    """The markdown table of one variant of ``case``."""
    head = ["T (N)", "FEM bend (deg)", f"FEM {case.strain_label} (%)"]
    for col in case.columns:
        head += ([f"{col.title}: FEM", "model"] if col.show_fem else [f"{col.title}: model"]) + ["difference"]
        if col.percent:
            head.append("difference (% of FEM)")
        for c in col.criteria:
            head.append(f"within {c}" if c != "1 deg added" else "within 1 deg")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in [r for r in case.rows if r.variant == variant]:
        cells = [f"{r.tension:g}", _f(r.bend), _f(r.strain, signed=True)]
        for col in case.columns:
            judged = [r.check(q, col.criteria[0]) for q in col.quantities]
            fv = [c.row.paper for c in judged if c is not None]
            mv = [c.row.model for c in judged if c is not None]
            dv = [c.row.difference for c in judged if c is not None]
            if col.show_fem:
                cells.append(", ".join(_f(v) for v in fv))
            cells += [", ".join(_f(v) for v in mv), ", ".join(_f(v, signed=True) for v in dv)]
            if col.percent:
                cells.append(", ".join(_f(100.0 * d / p, 1, signed=True) if p != 0 else "-" for d, p in zip(dv, fv)))
            for crit in col.criteria:
                vs = [r.check(q, crit) for q in col.quantities]
                cells.append(" / ".join(_verdict(c.row.passes) if c is not None else "-" for c in vs))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def validity_table(cases: List[Case]) -> str:
    """The range of validity of every case, variant and criterion."""
    head = ["case", "model", "criterion", "every row within it from the first up to",
            "first miss", "rows within it (bend, strain)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for case in cases:
        for v in validity(case):
            judged = [r for r in case.rows if r.variant == v.variant and r.verdict(v.criterion) is not None]
            up = "none (the first row misses)" if v.up_to is None else _where(v.up_to, case)
            if v.first_miss is None:
                miss = "none: within it at every load"
            else:
                miss = _where(v.first_miss, case)
            lines.append(f"| {case.title} | {v.variant} | {v.criterion} | {up} | {miss} | "
                         f"{len(v.passing)} of {v.total}: {_bands(v.passing, judged)} |")
    return "\n".join(lines)


def render(cases: List[Case], mesh_name: str, mesh_settings: fem.MeshSettings, n_points: int, n_cells: int,
           wall: float) -> str:
    """The generated part of the page (below :data:`MARKER`)."""
    ms = mesh_settings
    out = [
        f"Generated by `python/examples/validation_study.py --mesh {mesh_name}` with softskin "
        f"{softskin.__version__}: the {mesh_name} mesh, {ms.circumferential} x {ms.radial} x {ms.axial} cells "
        f"(around x rings x along; {n_points} nodes, {n_cells} hexahedra with the cap), {wall:.0f} s in all "
        "on this machine. `difference` is the model's value minus the FEM's, signed; a tolerance in "
        "per cent is of the FEM's value; where a table shows no FEM column for the tip rotation, the "
        "FEM's is the bend column, and the angle between the two caps' rotations is 0 for the FEM by "
        "definition. C: compressibility, S: strain stiffening, G: gravity.",
        "",
        "## Range of validity",
        "",
        "Per case, model and criterion: the last load up to which every row is within the criterion "
        "(its bend and strain, the FEM's), the first row that is not, and every row that is. The "
        "strain is that of the pulled path (the axis in the axial case), negative when it shortens.",
        "",
        validity_table(cases),
        "",
    ]
    group: Optional[str] = None
    for case in cases:
        if case.group is not None and case.group != group:
            out += [f"## {case.group}", "", GROUPS.get(case.group, ""), ""]
        group = case.group
        level = "##" if group is None else "###"
        out += [f"{level} {case.title}", "", case.setup, "",
                f"FEM: {case.fem_steps} load steps in {case.fem_wall:.0f} s; the model's ramps in "
                f"{case.model_wall:.2f} s.", ""]
        for note in case.notes:
            out += [f"- {note[0].upper() + note[1:]}."]
        if case.notes:
            out.append("")
        for v in case.variants:
            out += [f"Model {v}:", "", case_table(case, v), ""]
    return "\n".join(out)


#: The text under a group's heading (:attr:`Case.group`).
GROUPS = {
    "Gravity": (
        f"{PARALLEL}, path 1 pulled from 0 to 6 N in four mounts, under the weight of the whole "
        "segment (0.11 kg; the FEM: a body force over the cylinder, the model file's mass). The "
        "model (compressibility on) without gravity, with the weight lumped at the deformed midpoint "
        "(seed 000, `gravity_model = \"lumped\"`) and distributed along the body (issue 20, "
        "`\"distributed\"`). Judged: the tip rotation and the bend gravity adds (the rotation under "
        "gravity minus that without, the FEM's from a run without gravity on the same mesh, the "
        "model's from the same model without gravity: this difference carries little of the mesh's "
        "own error, nor of the model's error in cable bending) within 1 deg, the twist (the FEM's "
        "swing-twist, the model's `alpha_max`) and the angle between the two caps' rotations within "
        "1 deg, the top centre within 1 mm per component. The FEM's tip rotation is the bend column."
    ),
}


INTRO = """# Validation of the segment model against the FEM

(No introduction yet: write one above the marker line; `-o` keeps it.)
"""


def write_page(path: pathlib.Path, generated: str) -> None:
    """Writes ``generated`` below :data:`MARKER` in ``path``, keeping the
    text above the marker (a new page gets a placeholder introduction)."""
    head = INTRO
    if path.exists():
        text = path.read_text(encoding="utf-8")
        if MARKER in text:
            head = text[: text.index(MARKER)]
    path.write_text(head.rstrip("\n") + "\n\n" + MARKER + "\n\n" + generated.rstrip("\n") + "\n", encoding="utf-8")


CASES = ("bending", "axial", "twist", "gravity")


def run(cases: Sequence[str], mesh_settings: fem.MeshSettings,
        log: Optional[List[str]] = None) -> List[Case]:
    """Runs the ``cases`` (names of :data:`CASES`) on ``mesh_settings``,
    printing each one's time; returns them in order."""
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        raise ValueError(f"cases: expected some of {list(CASES)}, got {unknown}")
    out: List[Case] = []
    reference: Optional[fem.FemResult] = None

    def done(c: Case) -> None:
        line = f"{c.title}: FEM {c.fem_steps} steps in {c.fem_wall:.1f} s, model {c.model_wall:.2f} s"
        print(line, flush=True)
        if log is not None:
            log.append(line)
        out.append(c)

    if "bending" in cases:
        c, reference = bending_case(mesh_settings)
        done(c)
    if "axial" in cases:
        done(axial_case(mesh_settings))
    if "twist" in cases:
        done(twist_case(mesh_settings))
    if "gravity" in cases:
        for name, _, _ in ORIENTATIONS:
            done(gravity_case(name, mesh_settings, reference=reference))
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--mesh", choices=sorted(MESHES), default="default", help="the FEM's mesh (default: default)")
    ap.add_argument("--cases", default=",".join(CASES),
                    help=f"comma-separated, some of {', '.join(CASES)} (default: all)")
    ap.add_argument("-o", "--output", type=pathlib.Path, default=None,
                    help="write the page here (keeping the text above its marker line); default: print it")
    a = ap.parse_args(argv)
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    ms = MESHES[a.mesh]
    h = fem.host(PARALLEL)
    sm = fem.mesh(h.length, h.radius, h.cap_length, ms)
    t0 = time.perf_counter()
    try:
        result = run(cases, ms)
    except (ValueError, ImportError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    print(f"total: {wall:.1f} s", flush=True)
    page = render(result, a.mesh, ms, sm.n_points, sm.n_cells, wall)
    if a.output is None:
        print(page)
    else:
        write_page(a.output, page)
        print(f"wrote {a.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
