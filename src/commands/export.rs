//! `regpipe export <experiment.toml> --variant ID --format json|urscript|ros`: one
//! registration, ready to paste into a robot program or a ROS launch.

use std::path::Path;

use crate::error::Error;
use crate::study::export::{ExportOptions, export as export_study};

pub fn export(experiment: &Path, options: &ExportOptions) -> Result<String, Error> {
    let exported = export_study(experiment, options)?;
    for warning in &exported.warnings {
        eprintln!("warning: {warning}");
    }
    Ok(exported.text)
}
