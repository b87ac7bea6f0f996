//! What each subcommand does, one file per verb, each with a `run`; `main.rs` only parses
//! the arguments, calls it and turns the result into the exit code.

pub mod check;
pub mod completions;
pub mod dag;
pub mod diff;
pub mod ensemble;
pub mod export;
pub mod init;
pub mod run;
pub mod simulate;
pub mod verify;
