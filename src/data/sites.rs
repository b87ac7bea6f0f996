//! `sites.csv`: `site,x_mm,y_mm,z_mm`, one row per site, position in N.

use std::path::Path;

use nalgebra::Vector3;

use super::error::DataError;
use super::model::Site;
use super::table::TextTable;
use super::unique::UniqueKeys;

pub const COLUMNS: [&str; 4] = ["site", "x_mm", "y_mm", "z_mm"];

pub fn parse_sites(file: &Path, bytes: &[u8], warnings: &mut Vec<String>) -> Result<Vec<Site>, DataError> {
    let table = TextTable::parse(file, bytes)?;
    table.require_columns(&COLUMNS)?;
    warn_extra(&table, &COLUMNS, warnings);
    if table.rows() == 0 {
        return Err(DataError::Empty { file: file.to_path_buf(), what: "site".into() });
    }
    let mut keys = UniqueKeys::new(file, "site");
    let mut sites = Vec::with_capacity(table.rows());
    for row in 0..table.rows() {
        let id = table.id("site", row)?;
        let position = Vector3::new(table.finite("x_mm", row)?, table.finite("y_mm", row)?, table.finite("z_mm", row)?);
        keys.insert(id.clone(), table.line(row))?;
        sites.push(Site { id, position });
    }
    Ok(sites)
}

/// Extra columns are ignored, with a warning naming them.
pub(super) fn warn_extra(table: &TextTable, known: &[&str], warnings: &mut Vec<String>) {
    let extra = table.extra_columns(known);
    if !extra.is_empty() {
        warnings.push(format!("{}: ignoring unknown column(s) {}", table.file.display(), extra.join(", ")));
    }
}
