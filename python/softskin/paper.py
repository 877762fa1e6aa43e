"""The seed papers' published numbers, as data.

Every table and reported number of the three seed papers is transcribed in
``fixtures/paper/*.csv`` (one file a table; a header of ``#`` lines names
the seed file, the table and the units, and flags what cannot hold as
printed). The files are embedded in the extension module, so an installed
wheel carries them.

- :func:`names` / :func:`load` / :func:`load_all` -- the tables, each a
  :class:`Table`: a dict of columns (numpy arrays for numeric columns, lists
  of str otherwise) with its header as attributes;
- :func:`quantities` -- a ``quantity,value,...`` table as ``{quantity: value}``;
- :func:`compare` -- each paper number a model of this project predicts,
  with the model's value, the signed difference, a tolerance and whether
  it passes (:func:`table` prints them);
- :func:`max_travel` -- the quantity behind :func:`compare` today.
"""

from __future__ import annotations

import csv
import io
from typing import Dict, Iterable, List, NamedTuple, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._softskin import Model, paper_files

Column = Union[np.ndarray, List[str]]

__all__ = [
    "Comparison",
    "Table",
    "compare",
    "load",
    "load_all",
    "max_travel",
    "names",
    "quantities",
    "table",
    "text",
    "TOLERANCES",
]


class Table(Dict[str, Column]):
    """One transcribed table: ``{column name: values}``.

    Numeric columns are numpy arrays (int64 when every cell is an integer,
    float64 otherwise, empty cells NaN); other columns are lists of str.
    Attributes: ``name`` (the file's stem), ``seed`` (the seed file),
    ``table`` (which table, as the paper names it), ``units``, ``notes``
    (further header lines: caveats, slips found in the seed).
    """

    name: str
    seed: str
    table: str
    units: str
    notes: Tuple[str, ...]

    def __init__(
        self,
        name: str,
        columns: Dict[str, Column],
        seed: str = "",
        table: str = "",
        units: str = "",
        notes: Tuple[str, ...] = (),
    ) -> None:
        super().__init__(columns)
        self.name = name
        self.seed = seed
        self.table = table
        self.units = units
        self.notes = notes

    @property
    def n_rows(self) -> int:
        """Number of data rows."""
        return max((len(v) for v in self.values()), default=0)

    def rows(self) -> List[Dict[str, object]]:
        """The table as a list of ``{column: value}`` rows."""
        keys = list(self)
        return [{k: self[k][i] for k in keys} for i in range(self.n_rows)]

    def __repr__(self) -> str:
        return f"Table({self.name!r}, columns={list(self)}, rows={self.n_rows})"


def _files() -> Dict[str, str]:
    return {name[: -len(".csv")]: body for name, body in paper_files()}


def names() -> List[str]:
    """The tables' names (file stems, e.g. ``seed000_table2_interface_parallel``)."""
    return sorted(_files())


def text(name: str) -> str:
    """The CSV text of table ``name`` (header included)."""
    files = _files()
    key = name[:-4] if name.endswith(".csv") else name
    if key not in files:
        raise KeyError(f"no paper table {name!r}; the tables are {', '.join(sorted(files))}")
    return files[key]


def _column(cells: List[str]) -> Column:
    filled = [c for c in cells if c.strip() != ""]
    try:
        if filled and all(c.strip().lstrip("+-").isdigit() for c in filled) and len(filled) == len(cells):
            return np.array([int(c) for c in cells], dtype=np.int64)
        if filled:
            return np.array([float(c) if c.strip() else np.nan for c in cells], dtype=float)
    except ValueError:
        pass
    return list(cells)


def parse(name: str, body: str) -> Table:
    """Parses the CSV text of a table (``#`` header lines, then a CSV with a header row)."""
    meta: Dict[str, str] = {}
    notes: List[str] = []
    data: List[str] = []
    for line in body.splitlines():
        if line.startswith("#"):
            key, sep, value = line[1:].strip().partition(":")
            if sep and key.strip() in ("seed", "table", "units"):
                meta[key.strip()] = value.strip()
            elif sep and key.strip() == "note":
                notes.append(value.strip())
            else:
                notes.append(line[1:].strip())
        elif line.strip():
            data.append(line)
    rows = list(csv.reader(io.StringIO("\n".join(data))))
    if not rows:
        raise ValueError(f"{name}: no header row")
    header, body_rows = rows[0], rows[1:]
    for i, r in enumerate(body_rows):
        if len(r) != len(header):
            raise ValueError(f"{name}: row {i + 1} has {len(r)} cells, the header {len(header)}")
    columns = {h: _column([r[j] for r in body_rows]) for j, h in enumerate(header)}
    return Table(
        name,
        columns,
        seed=meta.get("seed", ""),
        table=meta.get("table", ""),
        units=meta.get("units", ""),
        notes=tuple(notes),
    )


def load(name: str) -> Table:
    """Table ``name`` (see :func:`names`)."""
    key = name[:-4] if name.endswith(".csv") else name
    return parse(key, text(key))


def load_all() -> Dict[str, Table]:
    """Every table, by name."""
    return {n: load(n) for n in names()}


def quantities(name: str) -> Dict[str, float]:
    """A table with ``quantity`` (or ``parameter``) and ``value`` columns as
    ``{quantity: value}`` (NaN where the value is empty)."""
    t = load(name)
    key = "quantity" if "quantity" in t else "parameter"
    if key not in t or "value" not in t:
        raise KeyError(f"{name}: not a quantity,value table (columns {list(t)})")
    return {str(q): float(v) for q, v in zip(t[key], t["value"])}


def max_travel(
    model: Union[Model, str],
    steps: int = 10,
    points: Optional[npt.ArrayLike] = None,
) -> float:
    """The largest distance (m) any tracked point (default: the eight rim
    markers) travels from its rest position under the paper's sweep
    protocol: each actuator alone, ``0 -> P_max`` in ``steps`` steps, warm
    started along the sweep (as the facade test ``tests/presets.rs``)."""
    from . import sweep

    m = Model.load(model) if isinstance(model, str) else model
    return float(
        max(sweep(m, a, steps=steps, points=points)["travel"].max() for a in range(m.n_actuators))
    )


class Comparison(NamedTuple):
    """One paper number beside the model's prediction of it, and whether
    it meets the paper within a stated tolerance.

    A miss is a miss: ``passes`` is False where ``|model - paper|`` exceeds
    ``tolerance`` (or, for a bound, where the model is on the wrong side),
    and ``difference`` keeps its sign. ``passes`` is None where the paper
    gives no number to meet (an axis extent, a case it does not report)."""

    quantity: str
    """What is compared, e.g. ``max_travel``."""
    case: str
    """The experiment, as the preset or design that models it."""
    paper: float
    """The paper's value, in ``units`` (NaN: the paper reports none for
    this case)."""
    model: float
    """The model's value, in ``units``, signed (NaN: the model has none,
    e.g. a condition that never holds; ``note`` says why)."""
    ratio: float
    """``model / paper`` (NaN where either is missing or the paper's is 0;
    ``|model| / paper`` where the paper gives a magnitude)."""
    units: str
    """Units of ``paper``, ``model``, ``difference`` and ``tolerance``."""
    source: str
    """Where the paper's value is: the table shipped with the package
    (``softskin.paper.text(name)``) and the seed's section."""
    difference: float = float("nan")
    """``model - paper``, with its sign (where the paper gives a magnitude,
    ``|model| - paper``; ``note`` says so)."""
    tolerance: float = float("nan")
    """The largest ``|difference|`` that passes (NaN: nothing to meet)."""
    passes: Optional[bool] = None
    """Whether the model meets the paper's value within ``tolerance``;
    None where the paper gives no number to meet."""
    kind: str = "reported"
    """The paper value's kind: ``reported`` (a number in the text or a
    table), ``read_from_figure`` (approximate), ``axis_extent`` (a figure's
    axis range: never passes or fails), ``not_reported`` (none for this
    case)."""
    note: str = ""
    """What a reader needs to read the row right (a bound, a magnitude,
    a value the paper cannot hold as printed)."""


#: Tolerances per quantity (units of the row), and why.
TOLERANCES: Dict[str, Tuple[float, str]] = {
    "max_travel": (0.10, "10 % of the paper's l_max (issue 17's target for the parallel skins; 15 % on the twisting)"),
    "bending_angle_30kPa_reduced_order": (0.20, "20 % of Table 4's angle"),
    "tip_displacement_gain_ds10_over_ds30_reduced_order": (15.0, "15 percentage points of the text's 75 %"),
    "zero_translation_theta0": (5.0, "5 deg: the text's 'about 55 degrees', Fig. 5's 5-deg grid"),
    "identifiable_parameters": (0.0, "exact"),
    "condition15_min_pressure": (0.1, "0.1 bar: the paper's pressure increment"),
    "fig6_zero_de_theta0": (5.0, "5 deg: read off Fig. 6 ('about 40 degrees')"),
    "accuracy_modulus": (0.0, "a bound: the model's admissible dE must be at least the paper's 75 MPa"),
    "worst_corner_pressure": (0.0, "exact"),
    "worst_corner_t0": (0.0, "exact"),
    "worst_corner_t_vw": (0.0, "exact"),
    "worst_corner_w_vw": (0.0, "exact"),
    "worst_corner_n": (0.0, "exact"),
    "rotation_0.92bar": (5.0, "5 deg: the paper's orientation error after calibration (section IV.C)"),
    "translation_0.92bar": (0.3, "0.3 mm: the paper's translation error after calibration (section IV.C)"),
}


def _row(
    quantity: str,
    case: str,
    paper: float,
    model: float,
    units: str,
    source: str,
    *,
    kind: str = "reported",
    tolerance: Optional[float] = None,
    relative: bool = False,
    at_least: bool = False,
    magnitude: bool = False,
    note: str = "",
) -> Comparison:
    """A row with its verdict: ``tolerance`` (default ``TOLERANCES``),
    relative to the paper's value with ``relative``; ``at_least``: the
    model must not fall below the paper's value (a bound); ``magnitude``:
    the paper gives a magnitude, so the difference and ratio are of the
    model's size, while ``model`` keeps its sign (and the note says so)."""
    paper, model = float(paper), float(model)
    judged = abs(model) if magnitude else model
    ratio = judged / paper if paper != 0 and not (np.isnan(paper) or np.isnan(model)) else float("nan")
    difference = judged - paper
    if kind in ("axis_extent", "not_reported") or np.isnan(paper):
        return Comparison(quantity, case, paper, model, ratio, units, source, difference,
                          float("nan"), None, kind, note)
    tol = TOLERANCES[quantity][0] if tolerance is None else tolerance
    if relative:
        tol = tol * abs(paper)
    if np.isnan(model):
        passes = False
    elif at_least:
        passes = bool(model >= paper - tol)
    else:
        passes = bool(abs(difference) <= tol)
    return Comparison(quantity, case, paper, model, ratio, units, source, difference,
                      float(tol), passes, kind, note)


def _source(table: "Table", section: str) -> str:
    return f"{table.name}.csv (softskin.paper.text({table.name!r})), {section} of {table.seed.split('/')[-1]}"


def _seed000_rows(presets: Optional[Iterable[str]], steps: int) -> List[Comparison]:
    """Seed 000: the maximum travel of the tracked points (sections 4.1.1
    and 4.4) under the paper's sweep protocol, per preset."""
    t = load("seed000_max_travel")
    wanted = None if presets is None else set(presets)
    out: List[Comparison] = []
    for preset, value in zip(t["preset"], t["max_travel"]):
        if wanted is not None and preset not in wanted:
            continue
        model_mm = max_travel(str(preset), steps=steps) * 1e3
        twisting = str(preset).startswith("twisting")
        out.append(
            _row(
                "max_travel",
                str(preset),
                float(value),
                model_mm,
                "mm",
                _source(t, "section 4.4" if twisting else "section 4.1.1"),
                tolerance=0.15 if twisting else 0.10,
                relative=True,
                note="the presets' host moduli, masses and interface constants are not the paper's "
                "(it does not print them); issue 17 calibrates them",
            )
        )
    if wanted is not None:
        unknown = wanted - {str(p) for p in t["preset"]}
        if unknown:
            raise ValueError(f"no paper number for {sorted(unknown)}; the cases are {list(t['preset'])}")
    return out


def _zero_crossing(x: np.ndarray, y: np.ndarray) -> float:
    """The first x where y changes sign (linear interpolation); NaN if none."""
    for i in range(len(x) - 1):
        if y[i] == 0.0:
            return float(x[i])
        if y[i] * y[i + 1] < 0.0:
            return float(x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i]))
    return float("nan")


def _seed002_rows() -> List[Comparison]:
    """Seed 002 (the Wren rotary actuator): Fig. 5's features (Table I
    model), the identifiable set and condition (15) on C1-C3, condition
    (14)'s admissible dE and worst-case corner (Fig. 6), and R1-R3's motion
    at 0.92 bar with the paper's calibrated moduli, against the text."""
    from . import wren

    res_t = load("seed002_results")
    res = quantities("seed002_results")
    section = {str(q): str(sec) for q, sec in zip(res_t["quantity"], res_t["section"])}

    def src(q: str) -> str:
        return _source(res_t, f"row {q}, section {section[q]}")

    out: List[Comparison] = []

    # Fig. 5 (section III.C), Table I at 1 bar, theta0 = 40..85 deg
    thetas = np.arange(40.0, 86.0, 5.0)
    finals = [wren.simulate(float(t)) for t in thetas]
    u1 = np.array([f["u_z"][-1] for f in finals]) * 1e3
    phi1 = np.degrees(np.array([f["phi_z"][-1] for f in finals]))
    out.append(_row("zero_translation_theta0", "Table I, 1 bar", res["pure_rotation_theta0"],
                    _zero_crossing(thetas, u1), "deg", src("pure_rotation_theta0"),
                    note="the default (consistent) reading of eqs. 9-10; the printed reading "
                    "(softskin.wren, docs/wren.md) puts it near 55 deg"))
    out.append(_row("fig5_most_negative_translation", "Table I, 1 bar, theta0 40-85 deg",
                    -res["fig5_translation_axis"], float(u1.min()), "mm", src("fig5_translation_axis"),
                    kind="axis_extent", note="Fig. 5's axis spans -4 to 4 mm: a range, not a result"))
    out.append(_row("fig5_largest_rotation", "Table I, 1 bar, theta0 40-85 deg",
                    res["fig5_rotation_axis"], float(np.abs(phi1).max()), "deg", src("fig5_rotation_axis"),
                    kind="axis_extent", note="Fig. 5's axis spans -40 to 40 deg: a range, not a result"))

    # identifiability and condition (15) on C1-C3 (section IV.B, Table III)
    ident = wren.identify()
    names = [n for n, ok in zip(ident["names"], ident["identifiable"]) if ok]
    out.append(_row("identifiable_parameters", "C1-C3: " + ", ".join(names), res["identifiable_parameters"],
                    float(len(names)), "-", src("identifiable_parameters")))
    t3 = load("seed002_table3_poses")
    for a, name, pmin in zip(ident["actuators"], t3["actuator"], t3["condition_min_pressure"]):
        p = a["condition15_min_pressure"]
        never = p is None
        out.append(_row("condition15_min_pressure", str(name), float(pmin),
                        float("nan") if never else p / 1e5, "bar", _source(t3, "Table III, section IV.B"),
                        note="condition (15) never holds from 0 to 1 bar in the model" if never else ""))

    # condition (14) over Table II (Fig. 6) and the worst-case corner
    acc = wren.accuracy()
    th = np.degrees(acc["theta0"])
    k = int(np.argmin(np.abs(acc["dnu"] - 0.1)))
    for row, key in (("u_z", "de_max_u_z"), ("phi_z", "de_max_phi_z")):
        out.append(_row("fig6_zero_de_theta0", f"{row} row, dnu = 0.1", res["fig6_zero_de_theta0"],
                        _zero_crossing(th, acc[key][:, k]), "deg", src("fig6_zero_de_theta0"),
                        kind="read_from_figure"))
    out.append(_row("accuracy_modulus", "theta0 70-85 deg, dnu = 0.1", res["accuracy_modulus"],
                    acc["reduced_de_max"] / 1e6, "MPa", src("accuracy_modulus"), at_least=True,
                    note="a bound: the paper sets dE = 75 MPa below the admissible value, so the "
                    "model's admissible dE must be at least 75 MPa (negative: none is admissible)"))
    # the reduced workspace's worst sample: the theta0 >= 70 deg with the
    # smallest joint admissible dE at dnu = 0.1
    idx = [i for i, t in enumerate(th) if t >= 70.0 - 1e-9]
    i_worst = min(idx, key=lambda i: float(acc["de_max_joint"][i, k]))
    worst = acc["worst_per_theta0"][i_worst]
    d = worst["design"]
    corner = [
        ("worst_corner_pressure", worst["pressure"] / 1e5, "bar"),
        ("worst_corner_t0", d["t0"] * 1e3, "mm"),
        ("worst_corner_t_vw", d["t_vw"] * 1e3, "mm"),
        ("worst_corner_w_vw", d["w_vw"] * 1e3, "mm"),
        ("worst_corner_n", float(d["n"]), "-"),
    ]
    for q, v, units in corner:
        out.append(_row(q, f"theta0 {th[i_worst]:.0f} deg", res[q], v, units, src(q)))

    # R1-R3 with the calibrated moduli at 0.92 bar (section V: the text
    # gives R2's numbers only)
    t5 = load("seed002_table5_rotary_actuators")
    p = res["R2_pressure"] * 1e5
    for i, actuator in enumerate(t5["actuator"]):
        design = {
            "t0": float(t5["t0"][i]) * 1e-3,
            "theta0": float(np.radians(float(t5["theta0"][i]))),
            "t_vw": float(t5["t_vw"][i]) * 1e-3,
            "w_vw": float(t5["w_vw"][i]) * 1e-3,
            "n": int(t5["n"][i]),
        }
        sim = wren.simulate(pressure=p, design=design, materials=wren.CALIBRATED)
        name = str(actuator)
        r2 = name == "R2"
        rot = float(np.degrees(sim["phi_z"][-1]))
        trans = float(sim["u_z"][-1] * 1e3)
        if r2:
            out.append(_row("rotation_0.92bar", name, res["R2_rotation"], rot, "deg", src("R2_rotation"),
                            magnitude=True, note="the paper gives a magnitude ('up to 13 degrees'); "
                            "the model's rotation is signed and judged by its size"))
            out.append(_row("translation_0.92bar", name, res["R2_translation"], trans, "mm",
                            src("R2_translation"), magnitude=True,
                            note="the paper gives a magnitude ('for 0.33 mm'); the model's translation "
                            "is signed (negative: the cap moves toward the base) and judged by its size"))
        else:
            why = "the paper reports R2 only (section V: R1 and R3 do not reach steady state above 0.6 bar)"
            out.append(_row("rotation_0.92bar", name, float("nan"), rot, "deg", src("R2_rotation"),
                            kind="not_reported", note=why))
            out.append(_row("translation_0.92bar", name, float("nan"), trans, "mm", src("R2_translation"),
                            kind="not_reported", note=why))
    return out


# The seeds compare() knows.
_SEEDS = ("000", "001", "002")


def compare(
    presets: Optional[Iterable[str]] = None,
    steps: int = 10,
    seeds: Iterable[str] = _SEEDS,
) -> List[Comparison]:
    """Each paper number a model of this project predicts: the paper's
    value, the model's, their signed difference and ratio, the tolerance
    and whether the model meets it (:class:`Comparison`; ``passes`` None
    where the paper gives no number to meet). Tolerances and their reasons:
    :data:`TOLERANCES`.

    ``seeds`` selects the papers (default all three):

    - ``"000"``: the maximum travel of the tracked points (seed 000,
      sections 4.1.1 and 4.4) under the paper's sweep protocol, for each of
      the five presets (or those in ``presets``; ``steps`` per sweep);
    - ``"001"``: the PneuNet study: the reduced-order bending model's
      angle at 30 kPa for Dragon Skin 10 and 30 against Table 4 (which
      cannot hold as printed) and the two materials' displacement ratio
      against the text (:func:`softskin.spa.paper_rows`; no FEM run, which
      needs the optional ``felupe``: pass FEM results to
      ``softskin.spa.paper_rows`` for those rows);
    - ``"002"``: the Wren actuator: Fig. 5's zero-translation angle and
      axis extents at 1 bar (Table I), the identifiable set and condition
      (15)'s pressures on C1-C3, condition (14)'s admissible dE and
      worst-case corner (Fig. 6), and R1-R3's signed rotation and
      translation at 0.92 bar with the calibrated moduli (the paper gives
      R2's only).
    """
    chosen = [str(s) for s in seeds]
    unknown = [s for s in chosen if s not in _SEEDS]
    if unknown:
        raise ValueError(f"no comparison for seed(s) {unknown}; the seeds are {list(_SEEDS)}")
    out: List[Comparison] = []
    for seed in chosen:
        if seed == "000":
            out.extend(_seed000_rows(presets, steps))
        elif seed == "001":
            from . import spa

            out.extend(spa.paper_rows())
        elif seed == "002":
            out.extend(_seed002_rows())
    return out


def table(rows: Optional[List[Comparison]] = None) -> str:
    """The comparison as a plain-text table: paper, model, difference,
    tolerance and verdict per row (``PASS``, ``MISS``, ``-`` where there is
    nothing to meet), and the count of each."""
    rows = compare() if rows is None else rows

    def num(v: float) -> str:
        return "-" if np.isnan(v) else f"{v:.4g}"

    lines = [f"{'quantity':50} {'case':34} {'paper':>8} {'model':>9} {'diff':>9} {'tol':>7} {'units':5} verdict  kind"]
    for r in rows:
        verdict = "-" if r.passes is None else ("PASS" if r.passes else "MISS")
        lines.append(
            f"{r.quantity:50} {r.case[:34]:34} {num(r.paper):>8} {num(r.model):>9} {num(r.difference):>9} "
            f"{num(r.tolerance):>7} {r.units:5} {verdict:8} {r.kind}"
        )
    n_pass = sum(r.passes is True for r in rows)
    n_miss = sum(r.passes is False for r in rows)
    lines.append(f"{len(rows)} rows: {n_pass} pass, {n_miss} miss, {len(rows) - n_pass - n_miss} with nothing to meet")
    return "\n".join(lines)
