//! Problems with an ensemble file, a shard request or a set of shards to merge, a member
//! whose study failed, and what the layers below raise while an ensemble is read, run and
//! written. Every message is one line naming the file (and line, column, field where there
//! is one) and what was expected.

use std::path::PathBuf;

use crate::experiment::ExperimentError;
use crate::pipeline::PipelineError;
use crate::simulate::SimulateError;
use crate::study::StudyError;
use crate::tables::TablesError;

#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("{}: ensemble file not found", path.display())]
    MissingFile { path: PathBuf },

    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },

    #[error("{}: line {line}, column {column}: {message}", file.display())]
    Toml { file: PathBuf, line: usize, column: usize, message: String },

    #[error("{}: line {line}, column {column}: `{field}`: {message}", file.display())]
    Invalid { file: PathBuf, line: usize, column: usize, field: String, message: String },

    #[error("--shard {given}: expected K/N with whole numbers 1 <= K <= N")]
    BadShard { given: String },

    #[error("{}: {message}", dir.display())]
    BadShardDir { dir: PathBuf, message: String },

    #[error("cannot merge: {message}")]
    Merge { message: String },

    /// A member whose simulation or study failed, with what it was.
    #[error("member {member} (seed {seed}{parameters}): {source}")]
    Member { member: u64, seed: u64, parameters: String, source: Box<StudyError> },

    #[error("{context}: {message}")]
    Table { context: String, message: String },

    #[error("{}: cannot {action}: {source}", path.display())]
    Io { path: PathBuf, action: &'static str, source: std::io::Error },

    /// The testbed file the ensemble names.
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    /// The experiment file the ensemble names.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// The paper's numbers the experiment names.
    #[error(transparent)]
    Tables(#[from] TablesError),
    /// The output folder, staged and moved into place.
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// The worker threads the members are computed on.
    #[error(transparent)]
    Study(#[from] StudyError),
}

impl EnsembleError {
    /// Bad input (exit 2) rather than a failure of the machine (exit 1).
    pub fn is_input_error(&self) -> bool {
        match self {
            EnsembleError::Read { source, .. } => source.kind() == std::io::ErrorKind::NotFound,
            EnsembleError::Member { source, .. } => source.is_input_error(),
            EnsembleError::Table { .. } | EnsembleError::Io { .. } => false,
            EnsembleError::Simulate(e) => e.is_input_error(),
            EnsembleError::Experiment(e) => e.is_input_error(),
            EnsembleError::Tables(e) => e.is_input_error(),
            EnsembleError::Pipeline(e) => e.is_input_error(),
            EnsembleError::Study(e) => e.is_input_error(),
            EnsembleError::MissingFile { .. }
            | EnsembleError::Toml { .. }
            | EnsembleError::Invalid { .. }
            | EnsembleError::BadShard { .. }
            | EnsembleError::BadShardDir { .. }
            | EnsembleError::Merge { .. } => true,
        }
    }

    /// The pipeline's own error, when this is one: its exit code is its own (a signal's
    /// 130 or 143). A member's failure is not looked into: it ends the run as the member's
    /// bad input or as a failure.
    pub fn pipeline_error(&self) -> Option<&PipelineError> {
        match self {
            EnsembleError::Pipeline(e) => Some(e),
            EnsembleError::Study(e) => e.pipeline_error(),
            _ => None,
        }
    }

    pub(crate) fn table(context: impl Into<String>) -> impl FnOnce(polars::error::PolarsError) -> EnsembleError {
        let context = context.into();
        move |e| EnsembleError::Table { context, message: e.to_string().replace('\n', " ") }
    }

    pub(crate) fn io(path: &std::path::Path, action: &'static str) -> impl FnOnce(std::io::Error) -> EnsembleError {
        let path = path.to_path_buf();
        move |source| EnsembleError::Io { path, action, source }
    }
}
