//! Errors of the offline fits.

/// What went wrong in a fit, named: bad data, a bad model, an unknown
/// effect or parameter, a model that cannot predict the data.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// The dataset is not usable.
    #[error("dataset {field}: {reason}")]
    Data {
        /// The offending field, e.g. `samples[3].pressures`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The model file is not valid (or a parameter set made it invalid).
    #[error("model: {0}")]
    Model(#[from] softskin_model::ModelError),
    /// The model and the dataset do not fit together.
    #[error("model and dataset disagree: {0}")]
    Mismatch(String),
    /// A parameter or effect name that the catalog does not know, or a
    /// parameter that the model does not have.
    #[error("{what} {name:?}: {reason}")]
    Unknown {
        /// `"effect"` or `"parameter"`.
        what: &'static str,
        /// The name given.
        name: String,
        /// Why it cannot be used (and what is known).
        reason: String,
    },
    /// The mechanics has no equilibrium for a sample (the model, not the
    /// data, is at fault: e.g. parameters far out of range).
    #[error("no equilibrium at sample {sample}: {message}")]
    Mechanics {
        /// Index of the sample.
        sample: usize,
        /// The mechanics' message.
        message: String,
    },
    /// A solve of the paper's sweep protocol (each actuator alone,
    /// `0 -> P_max`) did not converge, so `l_max` has no value.
    #[error("sweep: no equilibrium {} at {pressure} Pa: {message}", match actuator { Some(a) => format!("with actuator {} alone", a + 1), None => "at rest".to_string() })]
    Sweep {
        /// The 0-based actuator inflated (`None`: the rest state).
        actuator: Option<usize>,
        /// Its pressure (Pa).
        pressure: f64,
        /// The mechanics' message.
        message: String,
    },
    /// A fit on a log was given no model, and the log has no model of
    /// its own (none attached, or an invalid one); or a fit that takes a
    /// segment's log only (factorial, calibrate) was given a chain's
    /// ([`crate::log_dataset::chains_not_built`]).
    #[error("{log}: {reason}")]
    NoModel {
        /// The log.
        log: String,
        /// Why it has none, and what to do.
        reason: String,
    },
    /// The optimiser failed outright (not a non-converged fit, which is
    /// reported in the fit's status).
    #[error("solver: {0}")]
    Solver(String),
}

impl FitError {
    pub(crate) fn data(field: impl Into<String>, reason: impl Into<String>) -> Self {
        FitError::Data {
            field: field.into(),
            reason: reason.into(),
        }
    }
}
