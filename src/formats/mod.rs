//! The types of the files regpipe writes and reads back, one set per file for its writer
//! and its reader alike, so that what is written is what is read. A leaf: the types
//! depend on serde alone, never on the modules that compute or read them.

pub mod ensemble_summary;
