//! `seatings.csv`: `phase,site,rep,x_mm,y_mm,z_mm` and optionally `rx_rad,ry_rad,rz_rad`.

use std::collections::HashSet;
use std::path::Path;

use nalgebra::Vector3;

use super::error::DataError;
use super::model::{Seating, Site};
use super::sites::warn_extra;
use super::table::TextTable;
use super::unique::UniqueKeys;

pub const COLUMNS: [&str; 6] = ["phase", "site", "rep", "x_mm", "y_mm", "z_mm"];
pub const ORIENTATION_COLUMNS: [&str; 3] = ["rx_rad", "ry_rad", "rz_rad"];

/// The seatings in file order, with the line each came from.
pub fn parse_seatings(file: &Path, bytes: &[u8], sites: &[Site], warnings: &mut Vec<String>) -> Result<(Vec<Seating>, Vec<usize>), DataError> {
    let table = TextTable::parse(file, bytes)?;
    table.require_columns(&COLUMNS)?;
    let has_orientation = ORIENTATION_COLUMNS.iter().any(|c| table.has_column(c));
    if has_orientation {
        table.require_columns(&[COLUMNS.as_slice(), ORIENTATION_COLUMNS.as_slice()].concat())?;
    }
    let known: Vec<&str> = COLUMNS.iter().chain(ORIENTATION_COLUMNS.iter()).copied().collect();
    warn_extra(&table, &known, warnings);
    if table.rows() == 0 {
        return Err(DataError::Empty { file: file.to_path_buf(), what: "seating".into() });
    }
    let site_ids: HashSet<&str> = sites.iter().map(|s| s.id.as_str()).collect();
    let mut keys = UniqueKeys::new(file, "seating (phase, site, rep)");
    let mut seatings = Vec::with_capacity(table.rows());
    let mut lines = Vec::with_capacity(table.rows());
    for row in 0..table.rows() {
        let line = table.line(row);
        let phase = table.id("phase", row)?;
        let site = table.site_ref("site", row, &site_ids)?;
        let rep = table.positive_int("rep", row)?;
        let position = Vector3::new(table.finite("x_mm", row)?, table.finite("y_mm", row)?, table.finite("z_mm", row)?);
        let orientation =
            if has_orientation { Some(Vector3::new(table.finite("rx_rad", row)?, table.finite("ry_rad", row)?, table.finite("rz_rad", row)?)) } else { None };
        keys.insert(format!("({phase}, {site}, {rep})"), line)?;
        seatings.push(Seating { phase, site, rep, position, orientation });
        lines.push(line);
    }
    Ok((seatings, lines))
}
