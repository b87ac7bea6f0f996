//! Detects duplicate keys in a table, remembering where each key first appeared.

use std::collections::HashMap;
use std::path::Path;

use super::error::DataError;

pub struct UniqueKeys<'a> {
    file: &'a Path,
    key_name: &'a str,
    first_line: HashMap<String, usize>,
}

impl<'a> UniqueKeys<'a> {
    pub fn new(file: &'a Path, key_name: &'a str) -> Self {
        UniqueKeys { file, key_name, first_line: HashMap::new() }
    }

    /// Records `key` as seen on `line`, or fails naming both lines.
    pub fn insert(&mut self, key: String, line: usize) -> Result<(), DataError> {
        if let Some(&first_line) = self.first_line.get(&key) {
            return Err(DataError::Duplicate { file: self.file.to_path_buf(), line, key_name: self.key_name.to_string(), key, first_line });
        }
        self.first_line.insert(key, line);
        Ok(())
    }
}
