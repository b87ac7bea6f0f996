//! `regpipe export <experiment.toml> --variant ID --format json|urscript|ros`: one
//! registration, ready to paste into a robot program or a ROS launch.

use std::path::Path;

use crate::error::Error;
use crate::registration::export::ExportFormat;
use crate::study::export::{ExportOptions, ExportTarget, export, parse_frames};

/// What the user accepted with `--accept-flipped` and `--accept-scale`: a warning instead
/// of a refusal.
#[derive(Debug, Clone, Copy, Default)]
pub struct Accepted {
    pub flipped: bool,
    pub scale: bool,
}

/// A variant's (or a link's) transform as `format`, with `frames` ("breadboard,base", or
/// "from,to" for a link) overriding the experiment file's; warnings (a flipped fit
/// accepted) go to standard error.
pub fn run(
    experiment: &Path,
    target: ExportTarget,
    format: ExportFormat,
    frames: Option<&str>,
    accepted: Accepted,
    jobs: Option<usize>,
) -> Result<String, Error> {
    let frames = frames.map(parse_frames).transpose()?;
    let options = ExportOptions { target, format, frames, jobs, accept_flipped: accepted.flipped, accept_scale: accepted.scale };
    let exported = export(experiment, &options)?;
    for warning in &exported.warnings {
        eprintln!("warning: {warning}");
    }
    Ok(exported.text)
}
