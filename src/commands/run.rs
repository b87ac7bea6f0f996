//! `regpipe run <experiment.toml>`: the main job.

use std::path::Path;

use crate::error::Error;
use crate::study::{RunOptions, run as run_study};

pub fn run(experiment: &Path, options: &RunOptions) -> Result<String, Error> {
    let summary = run_study(experiment, options)?;
    let mut out = String::new();
    for (node, reason) in &summary.recovered {
        eprintln!("warning: cache entry of {node} was invalid ({reason}); recomputed");
    }
    out.push_str(&summary.line());
    out.push('\n');
    if summary.paper_check_ok == Some(false) {
        print!("{out}");
        return Err(Error::PaperCheckFailed(format!(
            "the paper check failed: regpipe's formulas no longer reproduce the published numbers (see {})",
            summary.out_dir.join("tables/paper_check.json").display()
        )));
    }
    Ok(out)
}
