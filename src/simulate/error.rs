//! Errors of the testbed simulator: bad testbed files, unreachable sites, bad peg inputs
//! and failures to write a dataset. Every message is one line naming what was wrong and
//! what was expected.

use std::path::PathBuf;

use super::ur5::Unreachable;
use crate::data::DataError;
use crate::pipeline::PipelineError;

#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },

    /// The site file, as the data layer reads every `sites.csv`.
    #[error(transparent)]
    Data(#[from] DataError),

    /// Writing the dataset folder failed (the previous one is left as it was).
    #[error(transparent)]
    Staging(#[from] PipelineError),

    #[error("{path}:{line}:{column}: {message}")]
    Toml { path: PathBuf, line: usize, column: usize, message: String },

    #[error("{path}:{line}:{column}: field `{field}`: expected {expected}")]
    Field { path: PathBuf, line: usize, column: usize, field: String, expected: String },

    #[error("{path}: line {line}: field `{field}`: expected {expected}")]
    SiteFile { path: PathBuf, line: usize, field: String, expected: String },

    /// A problem at a site, with the site file and testbed it comes from.
    #[error("{} (site file {}){}: {source}", testbed.display(), sites.display(), robot.as_ref().map_or(String::new(), |r| format!(", robot {r}")))]
    AtSite { testbed: PathBuf, sites: PathBuf, robot: Option<String>, source: Box<SimulateError> },

    #[error("site {site} is unreachable by the {arm} arm: {reason}")]
    Unreachable { site: String, arm: &'static str, reason: Unreachable },

    #[error(
        "inverse kinematics of the true arm did not converge at site {site} \
         (phase {phase}, rep {rep}): residual {residual_mm:.3e} mm after {iterations} iterations, expected below 1e-9 mm"
    )]
    NotConverged { site: String, phase: String, rep: u32, residual_mm: f64, iterations: usize },

    #[error("phase {phase} names site {site}, expected one of the site list")]
    UnknownSite { phase: String, site: String },

    #[error("peg trials: {0}")]
    Peg(String),

    #[error("{what} `{value}` cannot be written to a CSV cell: expected no comma, quote or line break, and no leading `=`, `+`, `-` or `@`")]
    UnsafeText { what: &'static str, value: String },

    #[error("unknown testbed parameter `{name}`, expected one of: {}{}", known.join(", "), crate::suggest::did_you_mean(name, known.iter().copied()))]
    UnknownParameter { name: String, known: Vec<&'static str> },

    #[error("testbed parameter `{name}`: expected {expected}")]
    Parameter { name: String, expected: String },
}

impl SimulateError {
    /// Bad input (exit code 2) unless the machine failed: a file that exists but cannot
    /// be read, or the output folder that cannot be written (exit code 1).
    pub fn is_input_error(&self) -> bool {
        match self {
            SimulateError::Read { source, .. } => source.kind() == std::io::ErrorKind::NotFound,
            SimulateError::Data(e) => e.is_input_error(),
            SimulateError::Staging(_) => false,
            SimulateError::AtSite { source, .. } => source.is_input_error(),
            _ => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::io::{Error, ErrorKind};

    use super::*;

    #[test]
    fn only_failures_of_the_machine_are_not_bad_input() {
        let read = |kind| SimulateError::Read { path: "t.toml".into(), source: Error::from(kind) };
        assert!(read(ErrorKind::NotFound).is_input_error());
        assert!(!read(ErrorKind::PermissionDenied).is_input_error());
        assert!(
            !SimulateError::Staging(PipelineError::Io { path: "out".into(), action: "write", source: Error::from(ErrorKind::StorageFull) }).is_input_error()
        );
        assert!(!SimulateError::Data(DataError::Io { path: "sites.csv".into(), source: Error::from(ErrorKind::PermissionDenied) }).is_input_error());
        assert!(SimulateError::Data(DataError::MissingFile { path: "sites.csv".into() }).is_input_error());
        let nested = |source| SimulateError::AtSite { testbed: "t.toml".into(), sites: "s.csv".into(), robot: None, source: Box::new(source) };
        assert!(nested(SimulateError::UnknownSite { phase: "p".into(), site: "X".into() }).is_input_error());
        assert!(!nested(read(ErrorKind::PermissionDenied)).is_input_error());
    }
}
