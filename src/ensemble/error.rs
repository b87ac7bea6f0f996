//! Problems with an ensemble file, a shard request or a set of shards to merge. Every
//! message is one line naming the file (and line, column, field where there is one) and
//! what was expected.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("{}: ensemble file not found", path.display())]
    MissingFile { path: PathBuf },

    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },

    #[error("{}: line {line}, column {column}: {message}", file.display())]
    Toml { file: PathBuf, line: usize, column: usize, message: String },

    #[error("{}: line {line}, column {column}: `{field}`: {message}", file.display())]
    Invalid { file: PathBuf, line: usize, column: usize, field: String, message: String },

    #[error("--shard {given}: expected K/N with whole numbers 1 <= K <= N")]
    BadShard { given: String },

    #[error("{}: {message}", dir.display())]
    BadShardDir { dir: PathBuf, message: String },

    #[error("cannot merge: {message}")]
    Merge { message: String },

    /// A member whose simulation or study failed, with what it was.
    #[error("member {member} (seed {seed}{parameters}): {source}")]
    Member { member: u64, seed: u64, parameters: String, source: Box<crate::error::Error> },

    #[error("{context}: {message}")]
    Table { context: String, message: String },

    #[error("{}: cannot {action}: {source}", path.display())]
    Io { path: PathBuf, action: &'static str, source: std::io::Error },
}

impl EnsembleError {
    /// Bad input (exit 2) rather than a failure of the machine (exit 1).
    pub fn is_input_error(&self) -> bool {
        match self {
            EnsembleError::Read { source, .. } => source.kind() == std::io::ErrorKind::NotFound,
            EnsembleError::Member { source, .. } => source.exit_code() == crate::exit::BAD_INPUT,
            EnsembleError::Table { .. } | EnsembleError::Io { .. } => false,
            _ => true,
        }
    }

    pub(crate) fn table(context: impl Into<String>) -> impl FnOnce(polars::error::PolarsError) -> EnsembleError {
        let context = context.into();
        move |e| EnsembleError::Table { context, message: e.to_string().replace('\n', " ") }
    }

    pub(crate) fn io(path: &std::path::Path, action: &'static str) -> impl FnOnce(std::io::Error) -> EnsembleError {
        let path = path.to_path_buf();
        move |source| EnsembleError::Io { path, action, source }
    }
}
