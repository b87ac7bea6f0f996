//! What can stop a study: a node of the pipeline failing on its inputs (the dataset, the
//! experiment, a registration, a table, the report), the pipeline machinery itself, the
//! simulator, or the machine lacking what the study needs. Every lower area's message is
//! passed on word for word.

use crate::data::DataError;
use crate::experiment::ExperimentError;
use crate::pipeline::PipelineError;
use crate::registration::RegistrationError;
use crate::report::ReportError;
use crate::simulate::SimulateError;
use crate::tables::TablesError;

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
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
    Report(#[from] ReportError),
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    /// `run --pdf` (or `formats = ["pdf"]`) on a machine without Chromium.
    #[error("a PDF report needs headless Chromium (`chromium` on PATH, e.g. `apt-get install chromium`); none was found, nothing was written")]
    PdfWithoutChromium,
    #[error("cannot start worker threads: {0}")]
    WorkerThreads(#[source] rayon::ThreadPoolBuildError),
}

impl StudyError {
    /// Bad input (exit 2) rather than a failure of the machine (exit 1).
    pub fn is_input_error(&self) -> bool {
        match self {
            StudyError::Data(e) => e.is_input_error(),
            StudyError::Experiment(e) => e.is_input_error(),
            StudyError::Pipeline(e) => e.is_input_error(),
            StudyError::Registration(e) => e.is_input_error(),
            StudyError::Tables(e) => e.is_input_error(),
            StudyError::Report(e) => e.is_input_error(),
            StudyError::Simulate(e) => e.is_input_error(),
            StudyError::PdfWithoutChromium | StudyError::WorkerThreads(_) => false,
        }
    }

    /// The pipeline's own error, when this is one: its exit code is its own (a signal's
    /// 130 or 143), not only bad input or failure.
    pub fn pipeline_error(&self) -> Option<&PipelineError> {
        match self {
            StudyError::Pipeline(e) => Some(e),
            _ => None,
        }
    }
}
