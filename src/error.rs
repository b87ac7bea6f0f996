//! The errors a command can end with, and the exit code each maps to (README, Usage): 2 for
//! bad input (and for `run --no-wait` when another run holds the lock), 1 for failures of
//! the machine, 130/143 when SIGINT/SIGTERM stopped the run. Each area below says which of
//! its errors are bad input; this only adds the commands' own.

use crate::data::DataError;
use crate::diff::DiffError;
use crate::ensemble::EnsembleError;
use crate::exit::{BAD_INPUT, FAILURE};
use crate::experiment::ExperimentError;
use crate::experiment::draft::DraftError;
use crate::pipeline::PipelineError;
use crate::registration::RegistrationError;
use crate::study::StudyError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The dataset `init` drafts from.
    #[error(transparent)]
    Data(#[from] DataError),
    /// The experiment file `check`, `dag`, `diff` and `verify` read.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// `export --frames`.
    #[error(transparent)]
    Registration(#[from] RegistrationError),
    #[error(transparent)]
    Draft(#[from] DraftError),
    #[error(transparent)]
    Diff(#[from] DiffError),
    // Boxed, these two: each holds any error of the areas below it, and a command's result
    // should not carry that size.
    #[error(transparent)]
    Study(Box<StudyError>),
    #[error(transparent)]
    Ensemble(Box<EnsembleError>),
    /// The run finished but the paper check no longer reproduces the paper.
    #[error("{0}")]
    PaperCheckFailed(String),
    /// A feature that is not available on this machine or in this build.
    #[error("{0}")]
    Unavailable(String),
    #[error("{context}: {source}")]
    Io { context: String, source: std::io::Error },
}

impl From<StudyError> for Error {
    fn from(e: StudyError) -> Error {
        Error::Study(Box::new(e))
    }
}

impl From<EnsembleError> for Error {
    fn from(e: EnsembleError) -> Error {
        Error::Ensemble(Box::new(e))
    }
}

impl Error {
    /// The code the process ends with after this error: [`BAD_INPUT`] when the input is at
    /// fault, else [`FAILURE`] (or the pipeline's own code).
    pub fn exit_code(&self) -> i32 {
        if let Some(pipeline) = self.pipeline_error() {
            return pipeline.exit_code();
        }
        if self.is_input_error() { BAD_INPUT } else { FAILURE }
    }

    fn is_input_error(&self) -> bool {
        match self {
            Error::Data(e) => e.is_input_error(),
            Error::Experiment(e) => e.is_input_error(),
            Error::Registration(e) => e.is_input_error(),
            Error::Draft(e) => e.is_input_error(),
            Error::Diff(e) => e.is_input_error(),
            Error::Study(e) => e.is_input_error(),
            Error::Ensemble(e) => e.is_input_error(),
            Error::PaperCheckFailed(_) | Error::Unavailable(_) | Error::Io { .. } => false,
        }
    }

    fn pipeline_error(&self) -> Option<&PipelineError> {
        match self {
            Error::Study(e) => e.pipeline_error(),
            Error::Ensemble(e) => e.pipeline_error(),
            _ => None,
        }
    }
}
