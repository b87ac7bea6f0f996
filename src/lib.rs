//! regpipe: reproducible robot registration studies (Van Wyk & Marvel, IEEE T-ASE 2018).
//!
//! The crate is organised by area: `data` (dataset formats and validation), `experiment`
//! (the experiment file and its resolved plan), `geometry`, `registration` (one file per
//! method), `stats` (pure statistical tests), `tables` (the paper's tables), `simulate`
//! (the testbed simulator), `pipeline` (DAG, cache, executor) and `report` (HTML, figures).

pub mod data;
pub mod random;
pub mod simulate;
