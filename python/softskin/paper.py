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

from typing import Dict, Iterable, List, NamedTuple, Optional, Tuple, Union

import numpy as np

from ._softskin import (
    Model,
    paper_compare,
    paper_files,
    paper_judge,
    paper_max_travel,
    paper_parse,
    paper_source,
    paper_table,
    paper_tolerances,
)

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
    """Parses the CSV text of a table (``#`` header lines, then a CSV with a
    header row; the Rust ``softskin-paper`` parser, which the CLI uses too).
    A row with another number of cells than the header is a ``ValueError``
    naming its line."""
    t = paper_parse(name, body)
    header, rows = t["header"], t["rows"]
    columns = {h: _column([r[j] for r in rows]) for j, h in enumerate(header)}
    return Table(
        name,
        columns,
        seed=t["seed"],
        table=t["table"],
        units=t["units"],
        notes=tuple(t["notes"]),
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


def max_travel(model: Union[Model, str], steps: int = 10) -> float:
    """Seed 000 eq. 20's ``l_max`` (m): the largest distance any of the
    eight rim markers travels from its rest position under the paper's
    sweep protocol, each actuator alone ``0 -> P_max`` in ``steps`` steps,
    warm started along the sweep (the Rust ``softskin_fit::travel``, as
    ``softskin paper`` and the calibration use)."""
    m = Model.load(model) if isinstance(model, str) else model
    return float(paper_max_travel(m, steps))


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


#: Tolerances per quantity (units of the row), and why: ``{quantity:
#: (tolerance, reason)}``, the Rust ``softskin_paper::TOLERANCES`` (one list
#: for Python, the CLI's ``softskin paper`` and Rust).
TOLERANCES: Dict[str, Tuple[float, str]] = {q: (t, why) for q, t, why in paper_tolerances()}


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
    """A row with its verdict (the Rust ``softskin_paper::Judge::row``):
    ``tolerance`` (default ``TOLERANCES``), relative to the paper's value
    with ``relative``; ``at_least``: the model must not fall below the
    paper's value (a bound); ``magnitude``: the paper gives a magnitude, so
    the difference and ratio are of the model's size, while ``model`` keeps
    its sign (and the note says so)."""
    d = paper_judge(quantity, case, float(paper), float(model), units, source, kind=kind,
                    tolerance=tolerance, relative=relative, at_least=at_least,
                    magnitude=magnitude, note=note)
    return Comparison(**d)


def _source(table: "Table", section: str) -> str:
    """Where a number of ``table`` is: the shipped file and the seed's section."""
    return paper_source(table.name, section)


# The seeds compare() knows.
_SEEDS = ("000", "001", "002")


def compare(
    presets: Optional[Iterable[str]] = None,
    steps: int = 10,
    seeds: Iterable[str] = _SEEDS,
    reading: str = "printed",
) -> List[Comparison]:
    """Each paper number a model of this project predicts (the Rust
    ``softskin-paper`` comparison, the same as ``softskin paper`` on the
    command line): the paper's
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
      against the text (no FEM run, which needs the optional ``felupe``:
      :func:`softskin.spa.paper_rows` adds the rows of FEM results);
    - ``"002"``: the Wren actuator: Fig. 5's zero-translation angle and
      axis extents at 1 bar (Table I), the identifiable set and condition
      (15)'s pressures on C1-C3, condition (14)'s admissible dE and
      worst-case corner (Fig. 6), and R1-R3's signed rotation and
      translation at 0.92 bar with the calibrated moduli (the paper gives
      R2's only), under the shell model's ``reading`` of eqs. 9-10
      (``"printed"``, the default, or ``"consistent"``: docs/wren.md).
    """
    chosen = [str(s) for s in seeds]
    unknown = [s for s in chosen if s not in _SEEDS]
    if unknown:
        raise ValueError(f"no comparison for seed(s) {unknown}; the seeds are {list(_SEEDS)}")
    wanted = None if presets is None else [str(p) for p in presets]
    return [Comparison(**d) for d in paper_compare(chosen, wanted, steps, reading)]


def table(rows: Optional[List[Comparison]] = None) -> str:
    """The comparison as a plain-text table: paper, model, difference,
    tolerance and verdict per row (``PASS``, ``MISS``, ``-`` where there is
    nothing to meet), and the count of each."""
    rows = compare() if rows is None else rows
    return paper_table([r._asdict() for r in rows])
