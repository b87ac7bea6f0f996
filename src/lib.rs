//! regpipe: reproducible robot registration studies (Van Wyk & Marvel, IEEE T-ASE 2018).
//!
//! The crate is organised by area: `data` (dataset formats and validation), `experiment`
//! (the experiment file and its resolved plan), `geometry`, `registration` (one file per
//! method), `stats` (pure statistical tests), `tables` (the paper's tables), `simulate`
//! (the testbed simulator), `pipeline` (DAG, cache, executor) and `report` (HTML, figures).

pub mod commands;
pub mod data;
pub mod diff;
pub mod ensemble;
pub mod error;
pub mod exit;
pub mod experiment;
pub mod format;
pub mod formats;
pub mod geometry;
pub mod html;
pub mod pipeline;
pub mod random;
pub mod registration;
pub mod report;
pub mod simulate;
pub mod source_location;
pub mod stats;
pub mod study;
pub mod suggest;
pub mod tables;
pub mod toml_text;
