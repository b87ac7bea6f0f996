//! `regpipe ensemble <ensemble.toml> [--out DIR] [--shard K/N]` and
//! `regpipe ensemble merge <DIR>... --out DIR`.

use std::path::{Path, PathBuf};

use crate::ensemble::{self, EnsembleOptions, Shard};
use crate::error::Error;

pub fn run(file: &Path, out: Option<PathBuf>, shard: Option<&str>, jobs: Option<usize>, quiet: bool) -> Result<String, Error> {
    let shard = shard.map(Shard::parse).transpose()?;
    Ok(ensemble::run(file, &EnsembleOptions { out, shard, jobs, quiet })?)
}

pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<String, Error> {
    Ok(ensemble::merge(dirs, out)?)
}
