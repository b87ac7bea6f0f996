//! The errors a command can end with, and the exit code each maps to (README, Usage): 2 for
//! bad input (and for `run --no-wait` when another run holds the lock), 1 for failures of
//! the machine, 130/143 when SIGINT/SIGTERM stopped the run.

use crate::data::DataError;
use crate::diff::DiffError;
use crate::ensemble::EnsembleError;
use crate::experiment::ExperimentError;
use crate::experiment::draft::DraftError;
use crate::pipeline::PipelineError;
use crate::registration::RegistrationError;
use crate::report::ReportError;
use crate::simulate::SimulateError;
use crate::tables::TablesError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Data(#[from] DataError),
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    #[error(transparent)]
    Registration(#[from] RegistrationError),
    #[error(transparent)]
    Tables(#[from] TablesError),
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
    #[error(transparent)]
    Diff(#[from] DiffError),
    #[error(transparent)]
    Draft(#[from] DraftError),
    /// The run finished but the paper check no longer reproduces the paper.
    #[error("{0}")]
    PaperCheckFailed(String),
    /// A feature that is not available on this machine or in this build.
    #[error("{0}")]
    Unavailable(String),
    #[error("{context}: {source}")]
    Io { context: String, source: std::io::Error },
}

impl Error {
    /// The code the process ends with after this error: [`crate::exit::BAD_INPUT`] when the
    /// input is at fault, else [`crate::exit::FAILURE`] (or the pipeline's own code).
    pub fn exit_code(&self) -> i32 {
        if let Error::Pipeline(e) = self {
            return e.exit_code();
        }
        let input = match self {
            Error::Data(e) => e.is_input_error(),
            Error::Ensemble(e) => e.is_input_error(),
            Error::Diff(e) => e.is_input_error(),
            Error::Experiment(e) => e.is_input_error(),
            // Degenerate training data (coincident or collinear sites...) is bad input.
            Error::Registration(_) | Error::Tables(_) => true,
            // Every reason `init` cannot draft is in the dataset or the flags.
            Error::Draft(_) => true,
            Error::Simulate(e) => e.is_input_error(),
            Error::Unavailable(_) | Error::Io { .. } | Error::Pipeline(_) | Error::Report(_) | Error::PaperCheckFailed(_) => false,
        };
        if input { crate::exit::BAD_INPUT } else { crate::exit::FAILURE }
    }
}
