//! What each subcommand does; `main.rs` only parses arguments and calls these.

pub mod check;
pub mod dag;
pub mod export;
pub mod ensemble;
pub mod run;

pub use check::check;
pub use dag::{DagFormat, dag};
pub use export::export;
pub use ensemble::{ensemble, merge};
pub use run::run;
