//! Failures of the pipeline machinery itself (cache, lock, output folder).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error("{}: {action}: {source}", path.display())]
    Io { path: PathBuf, action: &'static str, source: std::io::Error },

    /// With `--no-wait` (or after the longest wait asked for), another run holds the lock.
    #[error("another regpipe run of this experiment is in progress ({holder}; lock {}); try again when it has finished", path.display())]
    Locked { path: PathBuf, holder: String },

    /// SIGINT or SIGTERM asked the run to stop; nothing was moved into place.
    #[error("interrupted by {signal}: stopped before the report was replaced, the previous one is unchanged")]
    Interrupted { signal: &'static str, code: i32 },

    #[error("cannot serialise the output of node {node}: {message}")]
    Serialise { node: String, message: String },

    #[error("node {node} failed: its input {dependency} is missing")]
    MissingInput { node: String, dependency: String },

    #[error("the pipeline graph has a cycle through {0}")]
    Cycle(String),
}

impl PipelineError {
    /// The exit code this failure ends the process with: 130 or 143 after a signal, 2 when
    /// another run holds the lock and the user asked not to wait, 1 for the machine's
    /// failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            PipelineError::Interrupted { code, .. } => *code,
            _ if self.is_input_error() => crate::exit::BAD_INPUT,
            _ => crate::exit::FAILURE,
        }
    }

    /// Bad input (exit 2): another run holds the lock, and the user asked not to wait.
    pub fn is_input_error(&self) -> bool {
        matches!(self, PipelineError::Locked { .. })
    }

    pub fn io(path: impl Into<PathBuf>, action: &'static str) -> impl FnOnce(std::io::Error) -> PipelineError {
        let path = path.into();
        move |source| PipelineError::Io { path, action, source }
    }
}
