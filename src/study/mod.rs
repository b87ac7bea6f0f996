//! The registration study of an experiment plan, as pipeline nodes and their work.

pub mod artifact;
pub mod compute;
pub mod error;
pub mod export;
pub mod fit;
pub mod graph;
pub mod links;
pub mod loso;
pub mod manifest;
pub mod outputs;
pub mod paths;
pub mod report;
pub mod report_ensemble;
pub mod run;
pub mod simulate;
pub mod stamp;
pub mod workspace;

pub use error::StudyError;
pub use run::{RunOptions, RunSummary, run};
