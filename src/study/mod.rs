//! The registration study of an experiment plan, as pipeline nodes and their work.

pub mod artifact;
pub mod compute;
pub mod error;
pub mod export;
pub mod fit;
pub mod graph;
pub mod loso;
pub mod manifest;
pub mod outputs;
pub mod paths;
pub mod report;
pub mod report_ensemble;
pub mod run;
pub mod simulate;

use std::path::PathBuf;

use crate::experiment::Plan;

pub use error::StudyError;
pub use run::{RunOptions, RunSummary, run};

/// The cache of an experiment: `.regpipe-cache/<id>/` beside the experiment file.
pub fn cache_dir(plan: &Plan) -> PathBuf {
    plan.file.parent().unwrap_or(std::path::Path::new(".")).join(".regpipe-cache").join(&plan.id)
}

/// The threads that compute independent nodes: `jobs` of them, or one per core.
pub fn worker_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool, StudyError> {
    rayon::ThreadPoolBuilder::new().num_threads(jobs.unwrap_or(0)).build().map_err(StudyError::WorkerThreads)
}
