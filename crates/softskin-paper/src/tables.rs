//! The seed papers' tables and reported numbers, transcribed in
//! `fixtures/paper/*.csv` and embedded here, so the CLI and the Python wheel
//! carry them.
//!
//! A file is a header of `#` lines (`# seed: ...`, `# table: ...`,
//! `# units: ...`, `# note: ...`; any other `#` line is a note too), then a
//! CSV table with a header row (fields may be quoted, `""` inside quotes
//! is a quote; no field spans lines).

use crate::PaperError;

/// `(file name, CSV text)` of every table of `fixtures/paper`.
pub const FILES: &[(&str, &str)] = &[
    (
        "seed000_max_travel.csv",
        include_str!("../../../fixtures/paper/seed000_max_travel.csv"),
    ),
    (
        "seed000_pressure_limit.csv",
        include_str!("../../../fixtures/paper/seed000_pressure_limit.csv"),
    ),
    (
        "seed000_reported.csv",
        include_str!("../../../fixtures/paper/seed000_reported.csv"),
    ),
    (
        "seed000_sensor_constants.csv",
        include_str!("../../../fixtures/paper/seed000_sensor_constants.csv"),
    ),
    (
        "seed000_table2_interface_parallel.csv",
        include_str!("../../../fixtures/paper/seed000_table2_interface_parallel.csv"),
    ),
    (
        "seed000_table3_interface_twisting.csv",
        include_str!("../../../fixtures/paper/seed000_table3_interface_twisting.csv"),
    ),
    (
        "seed001_reported.csv",
        include_str!("../../../fixtures/paper/seed001_reported.csv"),
    ),
    (
        "seed001_table1_actuator_geometry.csv",
        include_str!("../../../fixtures/paper/seed001_table1_actuator_geometry.csv"),
    ),
    (
        "seed001_table2_yeoh_constants.csv",
        include_str!("../../../fixtures/paper/seed001_table2_yeoh_constants.csv"),
    ),
    (
        "seed001_table3_mesh.csv",
        include_str!("../../../fixtures/paper/seed001_table3_mesh.csv"),
    ),
    (
        "seed001_table4_bending_stress.csv",
        include_str!("../../../fixtures/paper/seed001_table4_bending_stress.csv"),
    ),
    (
        "seed002_results.csv",
        include_str!("../../../fixtures/paper/seed002_results.csv"),
    ),
    (
        "seed002_table1_initial_characteristics.csv",
        include_str!("../../../fixtures/paper/seed002_table1_initial_characteristics.csv"),
    ),
    (
        "seed002_table2_design_workspace.csv",
        include_str!("../../../fixtures/paper/seed002_table2_design_workspace.csv"),
    ),
    (
        "seed002_table3_poses.csv",
        include_str!("../../../fixtures/paper/seed002_table3_poses.csv"),
    ),
    (
        "seed002_table4_pressures.csv",
        include_str!("../../../fixtures/paper/seed002_table4_pressures.csv"),
    ),
    (
        "seed002_table5_rotary_actuators.csv",
        include_str!("../../../fixtures/paper/seed002_table5_rotary_actuators.csv"),
    ),
];

/// One transcribed table: its header lines and its cells as text.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file's stem, e.g. `seed000_max_travel`.
    pub name: String,
    /// The seed file it transcribes (`# seed:`).
    pub seed: String,
    /// Which table or part of the text (`# table:`).
    pub table: String,
    /// The units of its columns (`# units:`).
    pub units: String,
    /// Further header lines: caveats, slips found in the seed.
    pub notes: Vec<String>,
    /// The column names.
    pub header: Vec<String>,
    /// The data rows, each as long as `header`.
    pub rows: Vec<Vec<String>>,
}

/// The tables' names (file stems), sorted.
pub fn names() -> Vec<&'static str> {
    let mut v: Vec<&str> = FILES.iter().map(|(f, _)| stem(f)).collect();
    v.sort_unstable();
    v
}

fn stem(file: &str) -> &str {
    file.strip_suffix(".csv").unwrap_or(file)
}

/// The CSV text of table `name` (a stem, or a file name ending `.csv`).
pub fn text(name: &str) -> Result<&'static str, PaperError> {
    let key = stem(name);
    FILES
        .iter()
        .find(|(f, _)| stem(f) == key)
        .map(|(_, body)| *body)
        .ok_or_else(|| PaperError::UnknownTable {
            name: name.to_string(),
            known: names().join(", "),
        })
}

/// Table `name`, parsed.
pub fn load(name: &str) -> Result<Table, PaperError> {
    parse(stem(name), text(name)?)
}

/// Splits one CSV line into its fields (quotes as RFC 4180, on one line).
fn fields(table: &str, line_no: usize, line: &str) -> Result<Vec<String>, PaperError> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if cur.is_empty() => quoted = true,
            (false, ',') => out.push(core::mem::take(&mut cur)),
            (_, c) => cur.push(c),
        }
    }
    if quoted {
        return Err(PaperError::Table {
            name: table.to_string(),
            line: line_no,
            reason: "a quoted field is not closed on its line".to_string(),
        });
    }
    out.push(cur);
    Ok(out)
}

/// Parses the text of a table: `#` header lines, then a CSV with a header
/// row; every row must have as many cells as the header.
pub fn parse(name: &str, body: &str) -> Result<Table, PaperError> {
    let mut t = Table {
        name: name.to_string(),
        seed: String::new(),
        table: String::new(),
        units: String::new(),
        notes: Vec::new(),
        header: Vec::new(),
        rows: Vec::new(),
    };
    let mut header: Option<Vec<String>> = None;
    for (i, line) in body.lines().enumerate() {
        let line_no = i + 1;
        if let Some(meta) = line.strip_prefix('#') {
            let meta = meta.trim();
            match meta.split_once(':') {
                Some((k, v)) if k.trim() == "seed" => t.seed = v.trim().to_string(),
                Some((k, v)) if k.trim() == "table" => t.table = v.trim().to_string(),
                Some((k, v)) if k.trim() == "units" => t.units = v.trim().to_string(),
                Some((k, v)) if k.trim() == "note" => t.notes.push(v.trim().to_string()),
                _ => t.notes.push(meta.to_string()),
            }
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        let cells = fields(name, line_no, line)?;
        match &header {
            None => header = Some(cells),
            Some(h) if h.len() != cells.len() => {
                return Err(PaperError::Table {
                    name: name.to_string(),
                    line: line_no,
                    reason: format!("{} cells, the header has {}", cells.len(), h.len()),
                })
            }
            Some(_) => t.rows.push(cells),
        }
    }
    t.header = header.ok_or_else(|| PaperError::Table {
        name: name.to_string(),
        line: 0,
        reason: "no header row".to_string(),
    })?;
    Ok(t)
}

impl Table {
    fn index(&self, column: &str) -> Result<usize, PaperError> {
        self.header
            .iter()
            .position(|h| h == column)
            .ok_or_else(|| PaperError::Column {
                table: self.name.clone(),
                column: column.to_string(),
                reason: format!(
                    "no such column (the columns are {})",
                    self.header.join(", ")
                ),
            })
    }

    /// The cells of `column` as text.
    pub fn strings(&self, column: &str) -> Result<Vec<&str>, PaperError> {
        let j = self.index(column)?;
        Ok(self.rows.iter().map(|r| r[j].as_str()).collect())
    }

    /// The cells of `column` as numbers (an empty cell is NaN; any other
    /// cell that is not a number is an error naming it).
    pub fn numbers(&self, column: &str) -> Result<Vec<f64>, PaperError> {
        let j = self.index(column)?;
        self.rows
            .iter()
            .map(|r| {
                let cell = r[j].trim();
                if cell.is_empty() {
                    return Ok(f64::NAN);
                }
                cell.parse::<f64>().map_err(|_| PaperError::Column {
                    table: self.name.clone(),
                    column: column.to_string(),
                    reason: format!("{cell:?} is not a number"),
                })
            })
            .collect()
    }

    /// The value of row `quantity` of a `quantity,value,...` table (or
    /// `parameter,value,...`); NaN where the value is empty.
    pub fn quantity(&self, quantity: &str) -> Result<f64, PaperError> {
        let key = if self.header.iter().any(|h| h == "quantity") {
            "quantity"
        } else {
            "parameter"
        };
        let names = self.strings(key)?;
        let values = self.numbers("value")?;
        names
            .iter()
            .position(|q| *q == quantity)
            .map(|i| values[i])
            .ok_or_else(|| PaperError::Column {
                table: self.name.clone(),
                column: key.to_string(),
                reason: format!("no row {quantity:?}"),
            })
    }

    /// The `(row, column)` cell of a `quantity,...` table as text, e.g. the
    /// `section` of a reported number.
    pub fn cell(&self, quantity: &str, column: &str) -> Result<&str, PaperError> {
        let names = self.strings("quantity")?;
        let cells = self.strings(column)?;
        names
            .iter()
            .position(|q| *q == quantity)
            .map(|i| cells[i])
            .ok_or_else(|| PaperError::Column {
                table: self.name.clone(),
                column: "quantity".to_string(),
                reason: format!("no row {quantity:?}"),
            })
    }

    /// Where a number of this table is: the shipped file (and how Python
    /// prints it) and the seed's section.
    pub fn source(&self, section: &str) -> String {
        let seed = self.seed.rsplit('/').next().unwrap_or(&self.seed);
        format!(
            "{name}.csv (softskin.paper.text('{name}')), {section} of {seed}",
            name = self.name
        )
    }
}
