//! Failures of the pipeline machinery itself (cache, lock, output folder).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error("{}: {action}: {source}", path.display())]
    Io { path: PathBuf, action: &'static str, source: std::io::Error },

    #[error("another regpipe run holds {} (pid {pid}); waited {waited_s} s — try again when it has finished", path.display())]
    Locked { path: PathBuf, pid: String, waited_s: u64 },

    #[error("cannot serialise the output of node {node}: {message}")]
    Serialise { node: String, message: String },

    #[error("node {node} failed: its input {dependency} is missing")]
    MissingInput { node: String, dependency: String },

    #[error("the pipeline graph has a cycle through {0}")]
    Cycle(String),
}

impl PipelineError {
    pub fn io(path: impl Into<PathBuf>, action: &'static str) -> impl FnOnce(std::io::Error) -> PipelineError {
        let path = path.into();
        move |source| PipelineError::Io { path, action, source }
    }
}
