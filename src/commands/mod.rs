//! What each subcommand does; `main.rs` only parses arguments and calls these.

pub mod check;
pub mod completions;
pub mod dag;
pub mod diff;
pub mod ensemble;
pub mod export;
pub mod init;
pub mod run;

pub use check::check;
pub use completions::{Shell, completions};
pub use dag::{DagFormat, dag};
pub use diff::{DiffFormat, DiffOptions, DiffOutcome, diff, verify};
pub use ensemble::{ensemble, merge};
pub use export::export;
pub use init::{InitOptions, init};
pub use run::run;
