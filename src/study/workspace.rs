//! Where a study works: the cache folder of its experiment and the threads that compute
//! its nodes. `run`, `export`, `dag` and the ensemble's members share them.

use std::path::{Path, PathBuf};

use super::error::StudyError;
use crate::experiment::Plan;

/// The cache of an experiment: `.regpipe-cache/<id>/` beside the experiment file.
pub fn cache_dir(plan: &Plan) -> PathBuf {
    cache_dir_of(&plan.file, &plan.id)
}

/// The same, from the experiment file and its id alone (before the plan is resolved).
pub fn cache_dir_of(experiment: &Path, id: &str) -> PathBuf {
    experiment.parent().unwrap_or(Path::new(".")).join(".regpipe-cache").join(id)
}

/// The threads that compute independent nodes: `jobs` of them, or one per core.
pub fn worker_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool, StudyError> {
    rayon::ThreadPoolBuilder::new().num_threads(jobs.unwrap_or(0)).build().map_err(StudyError::WorkerThreads)
}
