//! Errors of the statistics engine: input a test cannot be run on at all.
//!
//! Valid input on which a test is undefined (zero variance, too few points) is not an
//! error: the result then carries `None` values and a `reason`.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum StatsError {
    #[error("{what}: the sample is empty, expected at least {needed} value(s)")]
    EmptySample { what: String, needed: usize },

    #[error("{what}: value #{index} is {value}, expected a finite number")]
    NonFinite { what: String, index: usize, value: f64 },

    #[error("{what}: x has {x_len} values and y has {y_len}, expected the same length")]
    LengthMismatch { what: String, x_len: usize, y_len: usize },

    #[error("{what}: {groups} group(s) given, expected at least {needed}")]
    TooFewGroups { what: String, groups: usize, needed: usize },

    #[error("confidence level {0} is outside (0, 1), expected e.g. 0.95")]
    BadConfidence(f64),

    #[error("{successes} successes in {trials} trials: expected 0 <= successes <= trials and trials >= 1")]
    BadCounts { trials: usize, successes: usize },

    #[error("null distribution: {0}")]
    BadNull(String),

    #[error("sample value {value} (#{index}) is not a support point of the null distribution")]
    OutsideSupport { index: usize, value: f64 },

    #[error("{what} is {value}, expected {expected}")]
    BadParameter { what: String, value: String, expected: String },

    #[error("{what}: numerical evaluation failed ({detail})")]
    Numerical { what: String, detail: String },
}
