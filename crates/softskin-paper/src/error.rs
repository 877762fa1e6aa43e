//! The one error type of `softskin-paper`; every variant names what is wrong.

use thiserror::Error;

/// What can go wrong reading the papers' tables or comparing with them.
#[derive(Debug, Error)]
pub enum PaperError {
    /// No table of that name is shipped.
    #[error("no paper table {name:?}; the tables are {known}")]
    UnknownTable {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A shipped table does not parse.
    #[error("paper table {name}, line {line}: {reason}")]
    Table {
        /// The table's name.
        name: String,
        /// The line (1-based; 0: the file as a whole).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A column or row of a table is missing or not what it must be.
    #[error("paper table {table}, column {column}: {reason}")]
    Column {
        /// The table's name.
        table: String,
        /// The column.
        column: String,
        /// What is wrong.
        reason: String,
    },
    /// A seed the comparison does not know.
    #[error("no comparison for seed {seed:?}; the seeds are 000, 001, 002")]
    UnknownSeed {
        /// The seed asked for.
        seed: String,
    },
    /// A case (preset) the paper gives no number for.
    #[error("no paper number for {case:?}; the cases are {known}")]
    UnknownCase {
        /// The case asked for.
        case: String,
        /// The cases there are.
        known: String,
    },
    /// A setting of the comparison is out of range.
    #[error("{field}: {reason}")]
    Setting {
        /// The setting.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A quantity without a tolerance in [`crate::TOLERANCES`].
    #[error("no tolerance for quantity {quantity:?}")]
    NoTolerance {
        /// The quantity.
        quantity: String,
    },
    /// A model of seed 000 failed (loading a preset, a solve).
    #[error("seed 000 model {case}: {reason}")]
    Segment {
        /// The preset.
        case: String,
        /// What failed.
        reason: String,
    },
    /// A material preset that does not load.
    #[error("material {name:?}: {reason}")]
    Material {
        /// The preset's name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// The PneuNet model (seed 001) failed.
    #[error("seed 001 model {case}: {source}")]
    Spa {
        /// The material.
        case: String,
        /// The model's error.
        source: softskin_spa::SpaError,
    },
    /// The Wren model (seed 002) failed.
    #[error("seed 002 model {case}: {source}")]
    Wren {
        /// The case.
        case: String,
        /// The model's error.
        source: softskin_wren::WrenError,
    },
}
