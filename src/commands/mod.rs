//! What each subcommand does; `main.rs` only parses arguments and calls these.

pub mod check;

pub use check::check;
