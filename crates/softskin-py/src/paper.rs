//! `softskin.paper`'s Rust side (`softskin-paper`): the papers' tables
//! embedded, the comparison with them, and the verdict rule, so that
//! Python, the CLI (`softskin paper`) and Rust share one of each.

use crate::errors::ConvergenceError;
use crate::model::Model;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use softskin_paper::tables::{parse, FILES};
use softskin_paper::{compare, CompareSettings, Comparison, Judge, Kind, PaperError, Seed, Values};

fn paper_error(e: PaperError) -> PyErr {
    match e {
        PaperError::Segment { .. } | PaperError::Spa { .. } | PaperError::Wren { .. } => {
            ConvergenceError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// The papers' tables, as `(file name, CSV text)` pairs.
#[pyfunction]
pub fn paper_files() -> Vec<(&'static str, &'static str)> {
    FILES.to_vec()
}

/// Parses a table's text (`#` header lines, then a CSV with a header row):
/// a dict with `seed`, `table`, `units` (str), `notes` (list of str),
/// `header` (list of str) and `rows` (list of lists of str); a bad table
/// is a `ValueError` naming its line.
#[pyfunction]
pub fn paper_parse<'py>(py: Python<'py>, name: &str, body: &str) -> PyResult<Bound<'py, PyDict>> {
    let t = parse(name, body).map_err(paper_error)?;
    let d = PyDict::new(py);
    d.set_item("seed", t.seed)?;
    d.set_item("table", t.table)?;
    d.set_item("units", t.units)?;
    d.set_item("notes", t.notes)?;
    d.set_item("header", t.header)?;
    d.set_item("rows", t.rows)?;
    Ok(d)
}

/// The tolerances per quantity: `(quantity, tolerance, why)` triples
/// (units of the quantity's rows).
#[pyfunction]
pub fn paper_tolerances() -> Vec<(&'static str, f64, &'static str)> {
    softskin_paper::TOLERANCES.to_vec()
}

fn row_dict<'py>(py: Python<'py>, r: &Comparison) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("quantity", &r.quantity)?;
    d.set_item("case", &r.case)?;
    d.set_item("paper", r.paper)?;
    d.set_item("model", r.model)?;
    d.set_item("ratio", r.ratio)?;
    d.set_item("units", &r.units)?;
    d.set_item("source", &r.source)?;
    d.set_item("difference", r.difference)?;
    d.set_item("tolerance", r.tolerance)?;
    d.set_item("passes", r.passes)?;
    d.set_item("kind", r.kind.as_str())?;
    d.set_item("note", &r.note)?;
    Ok(d)
}

/// One row with its verdict (`softskin_paper::Judge::row`): the tolerance
/// (default the quantity's in `paper_tolerances()`), relative to `|paper|`
/// with `relative`; `at_least`: a bound; `magnitude`: the paper gives a
/// magnitude. Returns the row as a dict (the fields of
/// `softskin.paper.Comparison`).
#[pyfunction]
#[pyo3(signature = (quantity, case, paper, model, units, source, kind="reported", tolerance=None, relative=false, at_least=false, magnitude=false, note=""))]
#[allow(clippy::too_many_arguments)]
pub fn paper_judge<'py>(
    py: Python<'py>,
    quantity: &str,
    case: &str,
    paper: f64,
    model: f64,
    units: &str,
    source: &str,
    kind: &str,
    tolerance: Option<f64>,
    relative: bool,
    at_least: bool,
    magnitude: bool,
    note: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let judge = Judge {
        tolerance,
        relative,
        at_least,
        magnitude,
        kind: Kind::parse(kind).map_err(paper_error)?,
        note: note.to_string(),
    };
    let r = judge
        .row(Values {
            quantity,
            case,
            paper,
            model,
            units,
            source,
        })
        .map_err(paper_error)?;
    row_dict(py, &r)
}

/// Each paper number a model of this project predicts, as a list of row
/// dicts (`softskin_paper::compare`): `seeds` (`"000"`, `"001"`, `"002"`;
/// default all), seed 000's `presets` (default all) and `steps` per sweep,
/// seed 002's `reading` (`"printed"` or `"consistent"`).
#[pyfunction]
#[pyo3(signature = (seeds=None, presets=None, steps=10, reading="printed"))]
pub fn paper_compare<'py>(
    py: Python<'py>,
    seeds: Option<Vec<String>>,
    presets: Option<Vec<String>>,
    steps: usize,
    reading: &str,
) -> PyResult<Bound<'py, PyList>> {
    let reading: softskin_wren::shell::Reading = reading
        .parse()
        .map_err(|e| PyValueError::new_err(format!("reading: {e}")))?;
    let mut options = CompareSettings {
        presets,
        steps,
        reading,
        ..CompareSettings::default()
    };
    if let Some(s) = seeds {
        options.seeds = s
            .iter()
            .map(|x| Seed::parse(x))
            .collect::<Result<_, _>>()
            .map_err(paper_error)?;
    }
    let rows = py.detach(|| compare(&options)).map_err(paper_error)?;
    let out = PyList::empty(py);
    for r in &rows {
        out.append(row_dict(py, r)?)?;
    }
    Ok(out)
}

/// Where a number of table `name` is: the shipped file and the seed's
/// `section` (`softskin_paper::tables::Table::source`).
#[pyfunction]
pub fn paper_source(name: &str, section: &str) -> PyResult<String> {
    Ok(softskin_paper::tables::load(name)
        .map_err(paper_error)?
        .source(section))
}

fn row_of(d: &Bound<'_, PyDict>) -> PyResult<Comparison> {
    fn get<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, k: &str) -> PyResult<T> {
        d.get_item(k)?
            .ok_or_else(|| PyValueError::new_err(format!("rows: a row has no {k:?}")))?
            .extract()
            .map_err(|_| PyValueError::new_err(format!("rows: a row's {k:?} has the wrong type")))
    }
    let kind: String = get(d, "kind")?;
    Ok(Comparison {
        quantity: get(d, "quantity")?,
        case: get(d, "case")?,
        paper: get(d, "paper")?,
        model: get(d, "model")?,
        ratio: get(d, "ratio")?,
        units: get(d, "units")?,
        source: get(d, "source")?,
        difference: get(d, "difference")?,
        tolerance: get(d, "tolerance")?,
        passes: get(d, "passes")?,
        kind: Kind::parse(&kind).map_err(paper_error)?,
        note: get(d, "note")?,
    })
}

/// The rows (dicts with the fields of `softskin.paper.Comparison`) as the
/// plain-text table of `softskin paper` (`softskin_paper::text_table`).
#[pyfunction]
pub fn paper_table(rows: Vec<Bound<'_, PyDict>>) -> PyResult<String> {
    let rows = rows.iter().map(row_of).collect::<PyResult<Vec<_>>>()?;
    Ok(softskin_paper::text_table(&rows))
}

/// Seed 000 eq. 20's `l_max` (m) of `model` under the paper's sweep
/// protocol (`softskin_fit::travel::max_travel_of`: each actuator alone,
/// `0 -> P_max` in `steps` steps, the eight rim markers).
#[pyfunction]
#[pyo3(signature = (model, steps=10))]
pub fn paper_max_travel(py: Python<'_>, model: PyRef<'_, Model>, steps: usize) -> PyResult<f64> {
    let seg = model.seg;
    py.detach(|| softskin_fit::travel::max_travel_of(&seg, steps))
        .map_err(crate::fit::fit_error)
}
