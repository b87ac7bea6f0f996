//! `regpipe simulate <testbed.toml> --out DIR`: simulate a testbed and write its dataset
//! folder.

use std::path::Path;

use crate::error::Error;
use crate::study::simulate::simulate;

pub fn run(testbed: &Path, out: &Path) -> Result<String, Error> {
    Ok(simulate(testbed, out)?)
}
