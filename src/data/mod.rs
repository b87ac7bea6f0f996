//! Dataset formats, loading and validation (SPEC §2).

pub mod model;
