//! `dataset.toml`: where the numbers of a dataset come from.

use std::path::Path;

use super::error::DataError;
use super::model::Provenance;
use super::table::decode_utf8;
use crate::source_location::toml_error_location;

pub fn parse_provenance(file: &Path, bytes: &[u8]) -> Result<Provenance, DataError> {
    let text = decode_utf8(bytes).map_err(|at| DataError::InvalidUtf8 { file: file.to_path_buf(), line: at.line, column: at.column })?;
    toml::from_str(text).map_err(|e| {
        let (line, column, message) = toml_error_location(text, &e);
        DataError::Toml { file: file.to_path_buf(), line, column, message }
    })
}
