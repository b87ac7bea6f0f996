//! `regpipe diff OLD NEW`: compare the numbers, poses and input hashes of two report
//! folders, exit codes as diff(1) (SPEC §16).

use std::path::{Path, PathBuf};

use crate::diff::{Comparison, DiffError, Tolerances, diff_folders, html, json, md, text};
use crate::error::Error;
use crate::exit;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum DiffFormat {
    #[default]
    Text,
    #[value(name = "md")]
    Markdown,
    Json,
    Html,
}

pub struct DiffOptions {
    pub format: DiffFormat,
    pub out: Option<PathBuf>,
    pub atol: Option<f64>,
    pub rtol: Option<f64>,
    /// Read `[check]` tolerances from this experiment file.
    pub experiment: Option<PathBuf>,
}

/// What a diff (or `verify`) printed, and whether it found differences.
pub struct DiffOutcome {
    pub output: String,
    pub differences: bool,
}

impl DiffOutcome {
    /// diff(1)'s code: differences are the answer, not a failure.
    pub fn exit_code(&self) -> i32 {
        if self.differences { exit::DIFFERENCES } else { exit::SUCCESS }
    }
}

fn render(c: &Comparison, format: DiffFormat) -> String {
    match format {
        DiffFormat::Text => text::render(c),
        DiffFormat::Markdown => md::render(c),
        DiffFormat::Json => json::render(c),
        DiffFormat::Html => html::render(c),
    }
}

/// The tolerances of an experiment file, or the defaults.
fn tolerances(experiment: Option<&Path>) -> Result<Tolerances, Error> {
    match experiment {
        Some(file) => Ok(crate::experiment::load_plan(file)?.check),
        None => Ok(Tolerances::default()),
    }
}

/// With `--out`, the rendering goes to the file and stdout stays empty.
fn emit(rendered: String, out: Option<&Path>) -> Result<String, Error> {
    match out {
        Some(path) => {
            std::fs::write(path, rendered).map_err(|source| DiffError::Write { path: path.to_path_buf(), source })?;
            Ok(String::new())
        }
        None => Ok(rendered),
    }
}

pub fn run(old: &Path, new: &Path, options: &DiffOptions) -> Result<DiffOutcome, Error> {
    let tol = tolerances(options.experiment.as_deref())?.with_flags(options.atol, options.rtol);
    let comparison = diff_folders(old, new, &tol)?;
    let output = emit(render(&comparison, options.format), options.out.as_deref())?;
    Ok(DiffOutcome { output, differences: !comparison.is_empty() })
}
