//! The testbed simulator (SPEC §6).

pub mod error;
pub mod ur5;

pub use error::SimulateError;
