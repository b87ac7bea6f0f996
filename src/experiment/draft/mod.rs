//! `regpipe init`'s draft of an experiment file from a dataset (SPEC §17): which phases
//! train and are scored (`phases`), which sites each variant trains on (`layout`), the
//! choices together (`build`) and the commented TOML text (`render`).

pub mod build;
pub mod error;
pub mod layout;
pub mod phases;
pub mod render;

pub use build::{Draft, DraftOptions, sanitize_id};
pub use error::DraftError;
pub use render::render;
