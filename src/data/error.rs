//! Everything that can be wrong with a dataset folder, each naming the file, the row or
//! line, the field and what was expected (`docs/outputs.md`).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error("{}: dataset folder not found", path.display())]
    MissingDir { path: PathBuf },

    #[error("{}: required file not found", path.display())]
    MissingFile { path: PathBuf },

    #[error("{}: is a folder (expected a file)", path.display())]
    NotAFile { path: PathBuf },

    #[error("{}: cannot read: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },

    #[error("{}: not a readable CSV table: {message}", file.display())]
    Csv { file: PathBuf, message: String },

    #[error("{}: line {line}, column {column}: not valid UTF-8 text (expected UTF-8; re-save the file as UTF-8)", file.display())]
    InvalidUtf8 { file: PathBuf, line: usize, column: usize },

    #[error("{}: line 1 (header): column `{column}` appears more than once (expected each column once)", file.display())]
    DuplicateColumn { file: PathBuf, column: String },

    #[error("{}: line 1 (header): missing column `{column}` (expected columns: {expected})", file.display())]
    MissingColumn { file: PathBuf, column: String, expected: String },

    #[error("{}: line {line}, column `{column}`: expected {expected}, found `{found}`", file.display())]
    BadValue { file: PathBuf, line: usize, column: String, expected: String, found: String },

    #[error("{}: line {line}: duplicate {key_name} {key} (first on line {first_line})", file.display())]
    Duplicate { file: PathBuf, line: usize, key_name: String, key: String, first_line: usize },

    #[error("{}: line {line}, column `{column}`: unknown {what} `{value}`", file.display())]
    UnknownReference { file: PathBuf, line: usize, column: String, what: String, value: String },

    #[error("{}: no data rows (expected at least one {what})", file.display())]
    Empty { file: PathBuf, what: String },

    #[error("{}: line {line}, column {column}: {message}", file.display())]
    Toml { file: PathBuf, line: usize, column: usize, message: String },
}

impl DataError {
    /// Every dataset problem is bad input (exit code 2) except failing to read a file
    /// that exists, which is the machine's (exit code 1).
    pub fn is_input_error(&self) -> bool {
        !matches!(self, DataError::Io { .. })
    }
}
