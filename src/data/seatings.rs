//! `seatings.csv`: `phase,site,rep,x_mm,y_mm,z_mm`, optionally `rx_rad,ry_rad,rz_rad`, and
//! optionally `robot` (several robots touching one plate; every rule holds per robot).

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
pub const ROBOT_COLUMN: &str = "robot";
/// The robot of a one-robot dataset whose `dataset.toml` names none.
pub const DEFAULT_ROBOT: &str = "robot";

/// The seatings in file order, the line each came from, and the robots in order of first
/// appearance (one, `default_robot`, without a `robot` column).
pub struct ParsedSeatings {
    pub seatings: Vec<Seating>,
    pub lines: Vec<usize>,
    pub robots: Vec<String>,
}

pub fn parse_seatings(file: &Path, bytes: &[u8], sites: &[Site], default_robot: &str, warnings: &mut Vec<String>) -> Result<ParsedSeatings, DataError> {
    let table = TextTable::parse(file, bytes)?;
    table.require_columns(&COLUMNS)?;
    let has_orientation = ORIENTATION_COLUMNS.iter().any(|c| table.has_column(c));
    if has_orientation {
        table.require_columns(&[COLUMNS.as_slice(), ORIENTATION_COLUMNS.as_slice()].concat())?;
    }
    let has_robot = table.has_column(ROBOT_COLUMN);
    let known: Vec<&str> = COLUMNS.iter().chain(ORIENTATION_COLUMNS.iter()).chain([ROBOT_COLUMN].iter()).copied().collect();
    warn_extra(&table, &known, warnings);
    if table.rows() == 0 {
        return Err(DataError::Empty { file: file.to_path_buf(), what: "seating".into() });
    }
    let site_ids: HashSet<&str> = sites.iter().map(|s| s.id.as_str()).collect();
    let mut keys = UniqueKeys::new(file, if has_robot { "seating (robot, phase, site, rep)" } else { "seating (phase, site, rep)" });
    let mut robots: Vec<String> = if has_robot { Vec::new() } else { vec![default_robot.to_string()] };
    let mut seatings = Vec::with_capacity(table.rows());
    let mut lines = Vec::with_capacity(table.rows());
    for row in 0..table.rows() {
        let line = table.line(row);
        let robot = if has_robot {
            let name = table.id(ROBOT_COLUMN, row)?;
            let index = robots.iter().position(|r| *r == name).unwrap_or_else(|| {
                robots.push(name);
                robots.len() - 1
            });
            u16::try_from(index).map_err(|_| DataError::BadValue {
                file: file.to_path_buf(),
                line,
                column: ROBOT_COLUMN.into(),
                expected: "at most 65536 robots".into(),
                found: robots[index].clone(),
            })?
        } else {
            0
        };
        let phase = table.id("phase", row)?;
        let site = table.site_ref("site", row, &site_ids)?;
        let rep = table.positive_int("rep", row)?;
        let position = Vector3::new(table.finite("x_mm", row)?, table.finite("y_mm", row)?, table.finite("z_mm", row)?);
        let orientation =
            if has_orientation { Some(Vector3::new(table.finite("rx_rad", row)?, table.finite("ry_rad", row)?, table.finite("rz_rad", row)?)) } else { None };
        let key = if has_robot { format!("({}, {phase}, {site}, {rep})", robots[robot as usize]) } else { format!("({phase}, {site}, {rep})") };
        keys.insert(key, line)?;
        seatings.push(Seating { robot, phase: phase.into(), site: site.into(), rep, position, orientation });
        lines.push(line);
    }
    Ok(ParsedSeatings { seatings, lines, robots })
}
