//! The seed papers' published numbers, and this project's models beside
//! them.
//!
//! - [`tables`]: every table and reported number of the three seeds,
//!   transcribed in `fixtures/paper/*.csv` and embedded;
//! - [`compare`]: each paper number a model of this project predicts, with
//!   the model's value, the signed difference, a tolerance and whether it
//!   passes ([`Comparison`]; the rule is [`Judge::row`], the tolerances
//!   [`TOLERANCES`]); [`text_table`] prints them (`softskin paper` on the
//!   command line, `softskin.paper.compare()` / `table()` in Python).
//!
//! Units: each row's `units` (mm, deg, bar, MPa, %, -).

pub mod comparison;
mod error;
pub mod seed000;
pub mod seed001;
pub mod seed002;
pub mod tables;

pub use comparison::{text_table, tolerance_of, Comparison, Judge, Kind, Values, TOLERANCES};
pub use error::PaperError;

/// A seed paper [`compare`] knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seed {
    /// Seed 000: the robotic-skin segment model.
    S000,
    /// Seed 001: the PneuNet and the Yeoh silicones.
    S001,
    /// Seed 002: the Wren rotary actuator.
    S002,
}

impl Seed {
    /// All three, in order.
    pub const ALL: [Seed; 3] = [Seed::S000, Seed::S001, Seed::S002];

    /// Parses `000`, `001`, `002` (or `0`, `1`, `2`).
    pub fn parse(s: &str) -> Result<Seed, PaperError> {
        match s.trim() {
            "000" | "0" => Ok(Seed::S000),
            "001" | "1" => Ok(Seed::S001),
            "002" | "2" => Ok(Seed::S002),
            other => Err(PaperError::UnknownSeed {
                seed: other.to_string(),
            }),
        }
    }

    /// `000`, `001` or `002`.
    pub fn as_str(self) -> &'static str {
        match self {
            Seed::S000 => "000",
            Seed::S001 => "001",
            Seed::S002 => "002",
        }
    }
}

/// What [`compare`] runs.
#[derive(Debug, Clone)]
pub struct CompareSettings {
    /// The papers, in this order (default all three).
    pub seeds: Vec<Seed>,
    /// Seed 000: only these presets (default: every preset the paper
    /// gives `l_max` for).
    pub presets: Option<Vec<String>>,
    /// Seed 000: pressure steps per actuator sweep (default 10, >= 1).
    pub steps: usize,
    /// Seed 002: the shell model's reading of eqs. 9-10 (default
    /// `printed`, the one that reproduces the paper's reported results).
    pub reading: softskin_wren::shell::Reading,
}

impl Default for CompareSettings {
    fn default() -> Self {
        CompareSettings {
            seeds: Seed::ALL.to_vec(),
            presets: None,
            steps: 10,
            reading: softskin_wren::shell::Reading::default(),
        }
    }
}

/// Each paper number a model of this project predicts (see the crate's
/// docs); the rows of seed 000 (`l_max` per preset), 001 (the reduced-order
/// PneuNet) and 002 (the Wren actuator) in `options.seeds`' order.
pub fn compare(options: &CompareSettings) -> Result<Vec<Comparison>, PaperError> {
    let mut out = Vec::new();
    for seed in &options.seeds {
        match seed {
            Seed::S000 => out.extend(seed000::rows(options.presets.as_deref(), options.steps)?),
            Seed::S001 => out.extend(seed001::rows()?),
            Seed::S002 => out.extend(seed002::rows(&options.reading.settings())?),
        }
    }
    Ok(out)
}
