//! Errors of the testbed simulator: bad testbed files, unreachable sites, bad peg inputs
//! and failures to write a dataset. Every message is one line naming what was wrong and
//! what was expected.

use std::path::PathBuf;

use super::ur5::Unreachable;

#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("{path}:{line}:{column}: {message}")]
    Toml {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },

    #[error("{path}:{line}:{column}: field `{field}`: expected {expected}")]
    Field {
        path: PathBuf,
        line: usize,
        column: usize,
        field: String,
        expected: String,
    },

    #[error("{path}: line {line}: field `{field}`: expected {expected}")]
    SiteFile {
        path: PathBuf,
        line: usize,
        field: String,
        expected: String,
    },

    /// A problem at a site, with the site file and testbed it comes from.
    #[error("{} (site file {}): {source}", testbed.display(), sites.display())]
    AtSite {
        testbed: PathBuf,
        sites: PathBuf,
        source: Box<SimulateError>,
    },

    #[error("site {site} is unreachable by the {arm} arm: {reason}")]
    Unreachable {
        site: String,
        arm: &'static str,
        reason: Unreachable,
    },

    #[error(
        "inverse kinematics of the true arm did not converge at site {site} \
         (phase {phase}, rep {rep}): residual {residual_mm:.3e} mm after {iterations} iterations, expected below 1e-9 mm"
    )]
    NotConverged {
        site: String,
        phase: String,
        rep: u32,
        residual_mm: f64,
        iterations: usize,
    },

    #[error("phase {phase} names site {site}, expected one of the site list")]
    UnknownSite { phase: String, site: String },

    #[error("peg trials: {0}")]
    Peg(String),

    #[error(
        "{what} `{value}` cannot be written to a CSV cell: expected no comma, quote or line break, and no leading `=`, `+`, `-` or `@`"
    )]
    UnsafeText { what: &'static str, value: String },
}
