//! One paper number beside the model's prediction of it, and the rule that
//! says whether the model meets it.
//!
//! A miss is a miss: `passes` is false where `|model - paper|` exceeds the
//! tolerance (or, for a bound, where the model is on the wrong side), the
//! difference keeps its sign, and where the paper gives a magnitude the row
//! says so. `passes` is `None` only where the paper gives no number to meet
//! (an axis extent, a case it does not report).

use crate::PaperError;
use serde::Serialize;

/// What kind of number the paper's value is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A number in the text or a table.
    Reported,
    /// Read off a figure (approximate).
    ReadFromFigure,
    /// A figure's axis range: never passes or fails.
    AxisExtent,
    /// The paper reports none for this case.
    NotReported,
}

impl Kind {
    /// The name used in the table and in Python (`reported`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Reported => "reported",
            Kind::ReadFromFigure => "read_from_figure",
            Kind::AxisExtent => "axis_extent",
            Kind::NotReported => "not_reported",
        }
    }

    /// Parses [`Kind::as_str`]'s names.
    pub fn parse(s: &str) -> Result<Self, PaperError> {
        match s {
            "reported" => Ok(Kind::Reported),
            "read_from_figure" => Ok(Kind::ReadFromFigure),
            "axis_extent" => Ok(Kind::AxisExtent),
            "not_reported" => Ok(Kind::NotReported),
            other => Err(PaperError::Setting {
                field: "kind",
                reason: format!(
                    "expected reported, read_from_figure, axis_extent or not_reported, got {other:?}"
                ),
            }),
        }
    }
}

/// One paper number and the model's value of it (units: [`Comparison::units`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// What is compared, e.g. `max_travel`.
    pub quantity: String,
    /// The experiment, as the preset or design that models it.
    pub case: String,
    /// The paper's value (NaN: the paper reports none for this case).
    pub paper: f64,
    /// The model's value, signed (NaN: the model has none, e.g. a
    /// condition that never holds; `note` says why).
    pub model: f64,
    /// `model / paper` (`|model| / paper` where the paper gives a
    /// magnitude); NaN where either is missing or the paper's is 0.
    pub ratio: f64,
    /// Units of `paper`, `model`, `difference` and `tolerance`.
    pub units: String,
    /// Where the paper's value is: the shipped table and the seed's section.
    pub source: String,
    /// `model - paper` with its sign (`|model| - paper` for a magnitude).
    pub difference: f64,
    /// The largest `|difference|` that passes (NaN: nothing to meet).
    pub tolerance: f64,
    /// Whether the model meets the paper within `tolerance`; `None` where
    /// the paper gives no number to meet.
    pub passes: Option<bool>,
    /// The paper value's kind.
    pub kind: Kind,
    /// What a reader needs to read the row right.
    pub note: String,
}

/// Tolerances per quantity (units of its rows), and why: the one list the
/// CLI, the Rust API and Python (`softskin.paper.TOLERANCES`) use.
pub const TOLERANCES: &[(&str, f64, &str)] = &[
    (
        "max_travel",
        0.10,
        "10 % of the paper's l_max (issue 17's target for the parallel skins; 15 % on the twisting)",
    ),
    (
        "bending_angle_30kPa_reduced_order",
        0.20,
        "20 % of Table 4's angle",
    ),
    (
        "tip_displacement_gain_ds10_over_ds30_reduced_order",
        15.0,
        "15 percentage points of the text's 75 %",
    ),
    (
        "zero_translation_theta0",
        5.0,
        "5 deg: the text's 'about 55 degrees', Fig. 5's 5-deg grid",
    ),
    (
        "translation_at_55deg",
        0.5,
        "0.5 mm: issue 17's reading of the text's 'close to zero' (Fig. 5's axis spans -4 to 4 mm)",
    ),
    ("identifiable_parameters", 0.0, "exact"),
    (
        "condition15_min_pressure",
        0.1,
        "0.1 bar: the paper's pressure increment",
    ),
    (
        "fig6_zero_de_theta0",
        5.0,
        "5 deg: read off Fig. 6 ('about 40 degrees')",
    ),
    (
        "accuracy_modulus",
        0.0,
        "a bound: the model's admissible dE must be at least the paper's 75 MPa",
    ),
    ("worst_corner_pressure", 0.0, "exact"),
    ("worst_corner_t0", 0.0, "exact"),
    ("worst_corner_t_vw", 0.0, "exact"),
    ("worst_corner_w_vw", 0.0, "exact"),
    ("worst_corner_n", 0.0, "exact"),
    (
        "rotation_0.92bar",
        5.0,
        "5 deg: the paper's orientation error after calibration (section IV.C)",
    ),
    (
        "translation_0.92bar",
        0.3,
        "0.3 mm: the paper's translation error after calibration (section IV.C)",
    ),
];

/// The tolerance of `quantity` in [`TOLERANCES`].
pub fn tolerance_of(quantity: &str) -> Result<f64, PaperError> {
    TOLERANCES
        .iter()
        .find(|(q, _, _)| *q == quantity)
        .map(|(_, t, _)| *t)
        .ok_or_else(|| PaperError::NoTolerance {
            quantity: quantity.to_string(),
        })
}

/// How a row is judged: the rule of [`Judge::row`].
#[derive(Debug, Clone, PartialEq)]
pub struct Judge {
    /// The tolerance (default: the quantity's in [`TOLERANCES`]).
    pub tolerance: Option<f64>,
    /// The tolerance is relative to `|paper|`.
    pub relative: bool,
    /// A bound: the model must not fall below `paper - tolerance`.
    pub at_least: bool,
    /// The paper gives a magnitude: the difference and the ratio are of
    /// `|model|` (the row keeps the signed model value).
    pub magnitude: bool,
    /// The paper value's kind.
    pub kind: Kind,
    /// What a reader needs to read the row right.
    pub note: String,
}

impl Default for Judge {
    fn default() -> Self {
        Judge {
            tolerance: None,
            relative: false,
            at_least: false,
            magnitude: false,
            kind: Kind::Reported,
            note: String::new(),
        }
    }
}

/// What a row compares: the quantity, the case, the two values, their
/// units and where the paper's is.
#[derive(Debug, Clone, PartialEq)]
pub struct Values<'a> {
    /// What is compared.
    pub quantity: &'a str,
    /// The experiment.
    pub case: &'a str,
    /// The paper's value.
    pub paper: f64,
    /// The model's value.
    pub model: f64,
    /// Their units.
    pub units: &'a str,
    /// Where the paper's value is.
    pub source: &'a str,
}

impl Judge {
    /// A judge with this note.
    pub fn noted(note: impl Into<String>) -> Self {
        Judge {
            note: note.into(),
            ..Judge::default()
        }
    }

    /// The row with its verdict. Axis extents, cases the paper does not
    /// report and a NaN paper value have no tolerance and `passes: None`;
    /// a NaN model value (the model has none) is a miss.
    pub fn row(&self, v: Values<'_>) -> Result<Comparison, PaperError> {
        let judged = if self.magnitude {
            v.model.abs()
        } else {
            v.model
        };
        let ratio = if v.paper != 0.0 && !v.paper.is_nan() && !v.model.is_nan() {
            judged / v.paper
        } else {
            f64::NAN
        };
        let difference = judged - v.paper;
        let mut out = Comparison {
            quantity: v.quantity.to_string(),
            case: v.case.to_string(),
            paper: v.paper,
            model: v.model,
            ratio,
            units: v.units.to_string(),
            source: v.source.to_string(),
            difference,
            tolerance: f64::NAN,
            passes: None,
            kind: self.kind,
            note: self.note.clone(),
        };
        if matches!(self.kind, Kind::AxisExtent | Kind::NotReported) || v.paper.is_nan() {
            return Ok(out);
        }
        let mut tol = match self.tolerance {
            Some(t) => t,
            None => tolerance_of(v.quantity)?,
        };
        if !(tol >= 0.0 && tol.is_finite()) {
            return Err(PaperError::Setting {
                field: "tolerance",
                reason: format!("expected a finite value >= 0, got {tol}"),
            });
        }
        if self.relative {
            tol *= v.paper.abs();
        }
        out.tolerance = tol;
        out.passes = Some(if v.model.is_nan() {
            false
        } else if self.at_least {
            v.model >= v.paper - tol
        } else {
            difference.abs() <= tol
        });
        Ok(out)
    }
}

/// The rows as a plain-text table: paper, model, difference, tolerance
/// and verdict per row (`PASS`, `MISS`, `-` where there is nothing to
/// meet), and the count of each.
pub fn text_table(rows: &[Comparison]) -> String {
    fn num(v: f64) -> String {
        if v.is_nan() {
            "-".to_string()
        } else {
            short(v)
        }
    }
    let mut out = format!(
        "{:50} {:34} {:>8} {:>9} {:>9} {:>7} {:5} verdict  kind\n",
        "quantity", "case", "paper", "model", "diff", "tol", "units"
    );
    for r in rows {
        let verdict = match r.passes {
            None => "-",
            Some(true) => "PASS",
            Some(false) => "MISS",
        };
        let case: String = r.case.chars().take(34).collect();
        out.push_str(&format!(
            "{:50} {:34} {:>8} {:>9} {:>9} {:>7} {:5} {:8} {}\n",
            r.quantity,
            case,
            num(r.paper),
            num(r.model),
            num(r.difference),
            num(r.tolerance),
            r.units,
            verdict,
            r.kind.as_str()
        ));
    }
    let pass = rows.iter().filter(|r| r.passes == Some(true)).count();
    let miss = rows.iter().filter(|r| r.passes == Some(false)).count();
    out.push_str(&format!(
        "{} rows: {pass} pass, {miss} miss, {} with nothing to meet",
        rows.len(),
        rows.len() - pass - miss
    ));
    out
}

/// Four significant digits, as Python's `{:.4g}`.
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let exp = v.abs().log10().floor() as i32;
    if !(-4..4).contains(&exp) {
        let s = format!("{v:.3e}");
        // Python writes 1.235e+05; trim trailing zeros of the mantissa
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = trim(m);
        let e: i32 = e.parse().unwrap_or(0);
        return format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs());
    }
    let decimals = (3 - exp).max(0) as usize;
    trim(&format!("{v:.decimals$}")).to_string()
}

fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn four_significant_digits_as_python() {
        assert_eq!(short(67.0), "67");
        assert_eq!(short(-75.7123), "-75.71");
        assert_eq!(short(0.123456), "0.1235");
        assert_eq!(short(137000.0), "1.37e+05");
        assert_eq!(short(1234.0), "1234");
        assert_eq!(short(0.000012341), "1.234e-05");
    }
}
