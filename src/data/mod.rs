//! Dataset formats, loading and validation (`docs/formats.md`). polars reads the CSV files;
//! nothing of it leaves this module: the rest of regpipe sees the records of `model`.

pub mod dataset;
pub mod error;
pub mod model;
pub mod outliers;
pub mod peg_trials;
pub mod provenance;
pub mod seatings;
pub mod sites;
pub(crate) mod table;
mod unique;

pub use dataset::{Dataset, InputFile, sha256_hex};
pub use error::DataError;
pub use table::{InvalidUtf8At, decode_utf8};
