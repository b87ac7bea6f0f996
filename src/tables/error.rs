//! Errors of table building: inputs that do not fit together.

use thiserror::Error;

use crate::stats::StatsError;

#[derive(Debug, Error)]
pub enum TablesError {
    #[error("table2_order names variant '{id}', which is not among the variants ({known})")]
    UnknownVariant { id: String, known: String },

    #[error("table2_order lists variant '{0}' twice, expected each variant once")]
    DuplicateVariant(String),

    #[error("variant '{0}' has no errors, expected at least one scored seating")]
    NoErrors(String),

    #[error("peg counts name variant '{0}', which is not among the variants")]
    UnknownPegVariant(String),

    #[error("variant '{0}' has no peg counts (or more than one), expected exactly one entry")]
    PegCountsMissing(String),

    #[error("confidence {0} is outside (0, 1), expected e.g. 0.95")]
    BadConfidence(f64),

    #[error("variant '{variant}': {source}")]
    Stats { variant: String, source: StatsError },

    #[error("published file {path}: {detail}")]
    Published { path: String, detail: String },

    #[error("links of robots {robots}: {source}")]
    LinkStats { robots: String, source: StatsError },

    #[error("sweep '{id}', size {size}: {source}")]
    SweepStats { id: String, size: usize, source: StatsError },

    #[error("sweep '{id}': {source}")]
    SweepFit { id: String, source: crate::registration::RegistrationError },

    #[error("ensemble summary {path}, field `{field}`: {detail}")]
    EnsembleSummary { path: String, field: String, detail: String },

    #[error("ensemble summary {path}, line {line}, column {column}: not valid JSON ({detail})")]
    EnsembleSummaryJson { path: String, line: usize, column: usize, detail: String },

    #[error("ensemble members {path}: {detail}")]
    EnsembleMembers { path: String, detail: String },

    #[error(transparent)]
    Data(crate::data::DataError),

    #[error("could not read published file {path}: {source}")]
    Io { path: String, source: std::io::Error },
}

impl TablesError {
    /// Always bad input (exit 2): the tables' inputs do not fit together, or the file of the
    /// paper's numbers or the ensemble summary they are given cannot be read as expected.
    pub fn is_input_error(&self) -> bool {
        true
    }
}

pub(crate) fn stats_error(variant: &str) -> impl Fn(StatsError) -> TablesError + '_ {
    move |source| TablesError::Stats { variant: variant.to_string(), source }
}
