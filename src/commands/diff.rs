//! `regpipe diff OLD NEW` and `regpipe verify EXPERIMENT`: compare two report folders, or a
//! fresh run with the committed report, exit codes as diff(1) (SPEC §16).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::diff::{Comparison, DiffError, Tolerances, diff_folders, html, json, md, text};
use crate::error::Error;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DiffFormat {
    #[default]
    Text,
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

/// What a diff printed, and whether it found differences (exit code 1).
pub struct DiffOutcome {
    pub output: String,
    pub differences: bool,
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

pub fn diff(old: &Path, new: &Path, options: &DiffOptions) -> Result<DiffOutcome, Error> {
    let tol = tolerances(options.experiment.as_deref())?.with_flags(options.atol, options.rtol);
    let comparison = diff_folders(old, new, &tol)?;
    let output = emit(render(&comparison, options.format), options.out.as_deref())?;
    Ok(DiffOutcome { output, differences: !comparison.differences.is_empty() })
}

/// A temporary folder removed when dropped, so that a failed run leaves nothing behind.
struct TempFolder(PathBuf);

impl Drop for TempFolder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn verify(experiment: &Path, against: Option<&Path>, jobs: Option<usize>) -> Result<DiffOutcome, Error> {
    let plan = crate::experiment::load_plan(experiment)?;
    let committed = against.map_or_else(|| PathBuf::from("reports").join(&plan.id), Path::to_path_buf);
    // Refuse a missing committed report before spending the run on it.
    crate::diff::load(&committed)?;
    let temp = TempFolder(std::env::temp_dir().join(format!("regpipe-verify-{}-{}", plan.id, std::process::id())));
    let options = crate::study::RunOptions { force: false, out: Some(temp.0.clone()), pdf: false, jobs, quiet: true, no_wait: false, lock_wait: None };
    crate::study::run(experiment, &options)?;
    let comparison = diff_folders(&committed, &temp.0, &plan.check)?;
    let mut output = text::render(&comparison);
    if let Some(summary) = std::env::var_os("GITHUB_STEP_SUMMARY").filter(|s| !s.is_empty()) {
        let path = PathBuf::from(summary);
        let appended = std::fs::OpenOptions::new().create(true).append(true).open(&path).and_then(|mut f| f.write_all(md::render(&comparison).as_bytes()));
        appended.map_err(|source| DiffError::Write { path, source })?;
    }
    if std::env::var("GITHUB_ACTIONS").is_ok_and(|v| v == "true") {
        let report = crate::diff::load(&committed)?;
        for d in &comparison.differences {
            output.push_str(&format!(
                "::error file={},title={}::{} -> {}\n",
                report.table_file(&d.table).display(),
                annotation(&d.location()),
                message(&crate::diff::show(d.old.as_ref())),
                message(&crate::diff::show(d.new.as_ref()))
            ));
        }
    }
    Ok(DiffOutcome { output, differences: !comparison.differences.is_empty() })
}

/// A workflow command ends at a newline: GitHub's escapes for its message.
fn message(s: &str) -> String {
    s.replace('%', "%25").replace('\r', "%0D").replace('\n', "%0A")
}

/// A property (`title=`) also ends at `,` and `:`.
fn annotation(s: &str) -> String {
    message(s).replace(':', "%3A").replace(',', "%2C")
}
