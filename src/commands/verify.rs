//! `regpipe verify <experiment.toml> [--against DIR]`: run the experiment into a temporary
//! folder and diff it (numbers, poses, input hashes) with the committed report, exit codes
//! as `diff`'s; on GitHub Actions also a step summary and annotations: the first
//! `MAX_ANNOTATIONS` changes and one with the count, since a flood of them buries the
//! cause and GitHub shows only the first few anyway.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::commands::diff::DiffOutcome;
use crate::diff::{Change, DiffError, Report, diff_folders, md, text};
use crate::error::Error;

/// How many changes become an `::error` annotation of their own.
pub const MAX_ANNOTATIONS: usize = 10;

/// A temporary folder removed when dropped, so that a failed run leaves nothing behind.
struct TempFolder(PathBuf);

impl Drop for TempFolder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn run(experiment: &Path, against: Option<&Path>, jobs: Option<usize>) -> Result<DiffOutcome, Error> {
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
        for change in comparison.changes().take(MAX_ANNOTATIONS) {
            let (title, what) = text::parts(change);
            output.push_str(&format!("::error file={},title={}::{}\n", file_of(&report, change).display(), annotation(&title), message(&what)));
        }
        if !comparison.is_empty() {
            let shown = comparison.len().min(MAX_ANNOTATIONS);
            output.push_str(&format!(
                "::error title={}::{}; {shown} of {} annotated, `regpipe diff --format json` lists all\n",
                annotation(&format!("regpipe verify {}", plan.id)),
                message(&comparison.count_line()),
                comparison.len()
            ));
        }
    }
    Ok(DiffOutcome { output, differences: !comparison.is_empty() })
}

/// The committed file a change is in, for the annotation to point at.
fn file_of(report: &Report, change: Change) -> PathBuf {
    match change {
        Change::Input(_) => report.dir.join("manifest.json"),
        Change::Pose(_) => report.dir.join("registrations.json"),
        Change::Value(d) => report.table_file(&d.table),
    }
}

/// A workflow command ends at a newline: GitHub's escapes for its message.
fn message(s: &str) -> String {
    s.replace('%', "%25").replace('\r', "%0D").replace('\n', "%0A")
}

/// A property (`title=`) also ends at `,` and `:`.
fn annotation(s: &str) -> String {
    message(s).replace(':', "%3A").replace(',', "%2C")
}
