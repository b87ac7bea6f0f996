//! `dataset.toml`: where the numbers of a dataset come from.

use std::path::Path;

use super::error::DataError;
use super::model::Provenance;
use crate::source_location::toml_error_location;

pub fn parse_provenance(file: &Path, bytes: &[u8]) -> Result<Provenance, DataError> {
    let text = std::str::from_utf8(bytes).map_err(|_| DataError::Toml {
        file: file.to_path_buf(),
        line: 1,
        column: 1,
        message: "the file is not valid UTF-8".into(),
    })?;
    toml::from_str(text).map_err(|e| {
        let (line, column, message) = toml_error_location(text, &e);
        DataError::Toml { file: file.to_path_buf(), line, column, message }
    })
}
