//! Problems with an experiment file, each naming the file, line, column and field.

use std::path::PathBuf;

use crate::data::DataError;
use crate::registration::scale::ScaleMismatch;

#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("{}: experiment file not found", path.display())]
    MissingFile { path: PathBuf },

    #[error("{}: cannot read: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },

    #[error("{}: line {line}, column {column}: {message}", file.display())]
    Toml { file: PathBuf, line: usize, column: usize, message: String },

    #[error("{}: line {line}, column {column}: `{field}`: {message}", file.display())]
    Invalid { file: PathBuf, line: usize, column: usize, field: String, message: String },

    #[error(transparent)]
    Data(#[from] DataError),

    /// The seatings and the sites look like different units (the unit check); boxed, so
    /// that every result carrying this error stays small.
    #[error(transparent)]
    Scale(Box<ScaleMismatch>),
}

impl From<ScaleMismatch> for ExperimentError {
    fn from(mismatch: ScaleMismatch) -> ExperimentError {
        ExperimentError::Scale(Box::new(mismatch))
    }
}

impl ExperimentError {
    pub fn is_input_error(&self) -> bool {
        match self {
            ExperimentError::Io { .. } => false,
            ExperimentError::Data(e) => e.is_input_error(),
            _ => true,
        }
    }
}
