//! Why `regpipe init` could not draft an experiment from a dataset: each a problem of the
//! input (exit code 2), naming the file or flag and what was expected.

use std::path::PathBuf;

use crate::registration::scale::ScaleMismatch;

#[derive(Debug, thiserror::Error)]
pub enum DraftError {
    #[error(
        "{}: cannot tell which phase trains and which is scored: {found}. Name them with --train-phase PHASE and --eval-phase PHASE (the same phase for both trains on its first rep and scores the others)",
        file.display()
    )]
    AmbiguousPhases { file: PathBuf, found: String },

    #[error("{flag} `{phase}`: no seating in {} has this phase (phases there: {found})", file.display())]
    UnknownPhase { flag: &'static str, phase: String, file: PathBuf, found: String },

    #[error("{flag} is needed too: {}: {found}", file.display())]
    MissingPhase { flag: &'static str, file: PathBuf, found: String },

    #[error(
        "{}: phase `{phase}` trains and is scored, but it has only rep {rep}: give a different --eval-phase, or seat each site at least twice",
        file.display()
    )]
    OneRep { file: PathBuf, phase: String, rep: u32 },

    #[error("{}: the training seatings (phase `{phase}`, reps {reps}) reach {count} site(s){sites}: expected at least 3", file.display())]
    TooFewSites { file: PathBuf, phase: String, reps: String, count: usize, sites: String },

    #[error(
        "{}: every triangle of the training sites is degenerate (its smallest altitude is below {min_altitude_mm} mm): the sites lie on a line, and no registration can be fitted",
        file.display()
    )]
    Collinear { file: PathBuf, min_altitude_mm: f64 },

    #[error("--id `{id}`: expected a non-empty folder name of letters, digits, '-', '_' or '.', not starting with '.'")]
    InvalidId { id: String },

    #[error("{}: not valid UTF-8 (an experiment file names its dataset as text)", path.display())]
    NonUtf8Path { path: PathBuf },

    #[error("{}: already exists (pass --force to overwrite it)", path.display())]
    Exists { path: PathBuf },

    #[error("{}: is a folder (expected the experiment file to write)", path.display())]
    OutputIsFolder { path: PathBuf },

    #[error("the experiment drafted from {} does not pass check, so nothing was written: {message}", dataset.display())]
    FailsCheck { dataset: PathBuf, message: String },

    /// The training seatings and the sites look like different units (the unit check).
    #[error(transparent)]
    Scale(Box<ScaleMismatch>),
}

impl From<ScaleMismatch> for DraftError {
    fn from(mismatch: ScaleMismatch) -> DraftError {
        DraftError::Scale(Box::new(mismatch))
    }
}

impl DraftError {
    /// Always bad input (exit 2): every reason `init` cannot draft is in the dataset or the
    /// flags.
    pub fn is_input_error(&self) -> bool {
        true
    }
}
