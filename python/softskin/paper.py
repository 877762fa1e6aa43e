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
  with the model's value and their ratio;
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
    "text",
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
    """One paper number beside the model's prediction of it."""

    quantity: str
    """What is compared, e.g. ``max_travel``."""
    case: str
    """The experiment, as the preset that models it."""
    paper: float
    """The paper's value, in ``units``."""
    model: float
    """The model's value, in ``units``."""
    ratio: float
    """``model / paper``."""
    units: str
    """Units of ``paper`` and ``model``."""
    source: str
    """Where the paper's value is (seed file and table)."""


def compare(presets: Optional[Iterable[str]] = None, steps: int = 10) -> List[Comparison]:
    """Each paper number a model of this project predicts, with the model's
    value and the ratio model / paper.

    Today: the maximum travel of the tracked points (seed 000, section 4.1.1
    and 4.4) under the paper's sweep protocol, for each of the five presets
    (or those in ``presets``).
    """
    t = load("seed000_max_travel")
    wanted = None if presets is None else set(presets)
    out: List[Comparison] = []
    for preset, value in zip(t["preset"], t["max_travel"]):
        if wanted is not None and preset not in wanted:
            continue
        model_mm = max_travel(str(preset), steps=steps) * 1e3
        paper_mm = float(value)
        out.append(
            Comparison(
                quantity="max_travel",
                case=str(preset),
                paper=paper_mm,
                model=model_mm,
                ratio=model_mm / paper_mm,
                units="mm",
                source=f"{t.seed}: {t.table}",
            )
        )
    if wanted is not None:
        unknown = wanted - {str(p) for p in t["preset"]}
        if unknown:
            raise ValueError(f"no paper number for {sorted(unknown)}; the cases are {list(t['preset'])}")
    return out
