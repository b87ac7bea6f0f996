//! `regpipe run` as a cached, parallel, reproducible graph of nodes.

pub mod cache;
pub mod dag;
pub mod error;
pub mod executor;
pub mod hash;
pub mod interrupt;
pub mod lock;
pub mod progress;
pub mod staging;
pub mod staleness;

pub use error::PipelineError;
