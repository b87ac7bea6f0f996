//! A CSV file read by polars into text columns, with typed, checked accessors that
//! report the file, line and column of anything that does not parse.
//!
//! Every column is read as text (no schema inference) so that the parsing and its error
//! messages are regpipe's own: polars tokenises, this module validates.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use polars::prelude::{CsvReadOptions, DataFrame, SerReader};

use super::error::DataError;

/// A CSV table as text columns. Row `i` (0-based) is on line `i + 2` of the file.
pub struct TextTable {
    pub file: PathBuf,
    pub header: Vec<String>,
    columns: Vec<Vec<Option<String>>>,
    rows: usize,
}

impl TextTable {
    /// Reads `bytes` (the contents of `file`) as a headed, comma-separated table.
    pub fn parse(file: &Path, bytes: &[u8]) -> Result<Self, DataError> {
        let csv_error = |e: polars::prelude::PolarsError| DataError::Csv {
            file: file.to_path_buf(),
            message: first_line(&e.to_string()),
        };
        if bytes.iter().all(|b| b.is_ascii_whitespace()) {
            return Err(DataError::Csv { file: file.to_path_buf(), message: "the file is empty (expected a header row)".into() });
        }
        if std::str::from_utf8(bytes).is_err() {
            return Err(DataError::Csv { file: file.to_path_buf(), message: "the file is not valid UTF-8".into() });
        }
        let frame: DataFrame = CsvReadOptions::default()
            .with_has_header(true)
            .with_infer_schema_length(Some(0))
            .with_raise_if_empty(false)
            .into_reader_with_file_handle(Cursor::new(bytes.to_vec()))
            .finish()
            .map_err(csv_error)?;
        let header: Vec<String> = frame.get_column_names().iter().map(|n| n.trim().to_string()).collect();
        let mut columns = Vec::with_capacity(header.len());
        for column in frame.columns() {
            let text = column.str().map_err(csv_error)?;
            columns.push(text.iter().map(|v| v.map(|s| s.trim().to_string())).collect::<Vec<_>>());
        }
        Ok(TextTable { file: file.to_path_buf(), header, columns, rows: frame.height() })
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The file line of row `row` (the header is line 1).
    pub fn line(row: usize) -> usize {
        row + 2
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Fails with a message naming the first of `required` that the header lacks.
    pub fn require_columns(&self, required: &[&str]) -> Result<(), DataError> {
        for name in required {
            if self.index(name).is_none() {
                return Err(DataError::MissingColumn {
                    file: self.file.clone(),
                    column: name.to_string(),
                    expected: required.join(","),
                });
            }
        }
        Ok(())
    }

    /// Columns present in the file that no reader asked for.
    pub fn extra_columns(&self, known: &[&str]) -> Vec<String> {
        self.header.iter().filter(|h| !known.contains(&h.as_str())).cloned().collect()
    }

    pub fn has_column(&self, name: &str) -> bool {
        self.index(name).is_some()
    }

    /// The raw text of a cell; empty for a missing value.
    pub fn text(&self, column: &str, row: usize) -> &str {
        self.index(column)
            .and_then(|c| self.columns[c].get(row))
            .and_then(|v| v.as_deref())
            .unwrap_or("")
    }

    fn bad(&self, column: &str, row: usize, expected: &str) -> DataError {
        DataError::BadValue {
            file: self.file.clone(),
            line: Self::line(row),
            column: column.to_string(),
            expected: expected.to_string(),
            found: self.text(column, row).to_string(),
        }
    }

    /// A non-empty identifier.
    pub fn id(&self, column: &str, row: usize) -> Result<String, DataError> {
        let v = self.text(column, row);
        if v.is_empty() { Err(self.bad(column, row, "a non-empty id")) } else { Ok(v.to_string()) }
    }

    /// An id that must name one of `known` (e.g. a site of sites.csv).
    pub fn site_ref(&self, column: &str, row: usize, known: &std::collections::HashSet<&str>) -> Result<String, DataError> {
        let id = self.id(column, row)?;
        if known.contains(id.as_str()) {
            Ok(id)
        } else {
            Err(DataError::UnknownReference {
                file: self.file.clone(),
                line: Self::line(row),
                column: column.to_string(),
                what: "site (not in sites.csv)".into(),
                value: id,
            })
        }
    }

    /// A finite decimal number (NaN and infinities are refused).
    pub fn finite(&self, column: &str, row: usize) -> Result<f64, DataError> {
        match self.text(column, row).parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.bad(column, row, "a finite number")),
        }
    }

    /// A finite number, or `None` when the cell is empty.
    pub fn optional_finite(&self, column: &str, row: usize) -> Result<Option<f64>, DataError> {
        if self.text(column, row).is_empty() { Ok(None) } else { self.finite(column, row).map(Some) }
    }

    /// A positive integer (1, 2, ...).
    pub fn positive_int(&self, column: &str, row: usize) -> Result<u32, DataError> {
        match self.text(column, row).parse::<u32>() {
            Ok(v) if v > 0 => Ok(v),
            _ => Err(self.bad(column, row, "a positive integer")),
        }
    }

    /// `0`/`1`/`true`/`false` (case-insensitive).
    pub fn boolean(&self, column: &str, row: usize) -> Result<bool, DataError> {
        match self.text(column, row).to_ascii_lowercase().as_str() {
            "1" | "true" => Ok(true),
            "0" | "false" => Ok(false),
            _ => Err(self.bad(column, row, "0, 1, true or false")),
        }
    }
}

fn first_line(message: &str) -> String {
    message.lines().next().unwrap_or("").trim().to_string()
}
