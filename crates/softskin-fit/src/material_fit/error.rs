//! The typed errors of the material fits.

use softskin_core::materials::MaterialError;

/// What is wrong with a material fit's input, settings or an evaluation of
/// its result. Input errors name the field, with indices
/// (`"curves[1].stretch[4]"`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MaterialFitError {
    /// A list that must not be empty is.
    #[error("{field}: must not be empty")]
    Empty {
        /// The list.
        field: String,
    },
    /// A list whose length must match another's does not.
    #[error("{field}: has {len} entries, expected {expected}")]
    LengthMismatch {
        /// The list.
        field: String,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A value that must be finite is not.
    #[error("{field}: must be finite, got {value}")]
    NotFinite {
        /// The value's field.
        field: String,
        /// The value.
        value: f64,
    },
    /// A value that must be positive is not.
    #[error("{field}: must be > 0, got {value}")]
    NotPositive {
        /// The value's field.
        field: String,
        /// The value.
        value: f64,
    },
    /// Fewer data points than the law has parameters plus one (one more
    /// is needed to estimate the residual variance).
    #[error("{field}: {points} points for {parameters} parameters (need at least {needed})")]
    TooFewPoints {
        /// Always `"curves"`: all curves' points together.
        field: String,
        /// The number of points given.
        points: usize,
        /// The law's number of parameters.
        parameters: usize,
        /// The number of points needed (`parameters + 1`).
        needed: usize,
    },
    /// Some curves give `sigma` and others do not: the weighting would be
    /// ambiguous.
    #[error(
        "{field}: give sigma for every curve or for none (curve {index} differs from curve 0)"
    )]
    MixedSigma {
        /// Always `"curves.sigma"`.
        field: String,
        /// The first curve that differs from curve 0.
        index: usize,
    },
    /// Every stress is zero: nothing to fit.
    #[error("{field}: every stress is zero, nothing to fit")]
    NoLoad {
        /// Always `"curves.stress"`.
        field: String,
    },
    /// A setting or law option outside its admissible range.
    #[error("{field}: must be {expected}, got {value}")]
    BadSetting {
        /// The setting (`"settings.max_iters"`, `"law.terms"`, ...).
        field: String,
        /// The admissible values, in words.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// The data do not determine the law's constants (the weighted design
    /// matrix, with normalised columns, is rank deficient).
    #[error("{field}: not determined by the data (singular value ratio {ratio:e} below {threshold:e}); add curves of other modes or a wider stretch range")]
    NotIdentifiable {
        /// The law's parameters (`"yeoh.c1, yeoh.c2, yeoh.c3"`).
        field: String,
        /// Smallest over largest singular value of the normalised design.
        ratio: f64,
        /// The threshold below which the design counts as singular.
        threshold: f64,
    },
    /// A stretch outside the range of the fitted data of its mode.
    #[error("{mode} stretch {stretch}: outside the fitted range [{min}, {max}] (extrapolation)")]
    Extrapolation {
        /// The mode's name.
        mode: &'static str,
        /// The stretch (dimensionless).
        stretch: f64,
        /// Lowest fitted stretch of that mode (dimensionless).
        min: f64,
        /// Highest fitted stretch of that mode (dimensionless).
        max: f64,
    },
    /// A mode of which no curve was fitted.
    #[error("{mode}: no {mode} curve was fitted; the law's {mode} response is a prediction (extrapolation)")]
    UnfittedMode {
        /// The mode's name.
        mode: &'static str,
    },
    /// An error of the material law (a bad stretch in an evaluation).
    #[error(transparent)]
    Material(#[from] MaterialError),
}
