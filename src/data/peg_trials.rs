//! `peg_trials.csv`: `variant,site,rotation_deg,rep,success` and optionally `peak_force_n`.
//! Whether `variant` names a variant of the experiment is checked when the experiment is
//! resolved; here every row is checked on its own and against the sites.

use std::collections::HashSet;
use std::path::Path;

use super::error::DataError;
use super::model::{PegTrial, Site};
use super::sites::warn_extra;
use super::table::TextTable;
use super::unique::UniqueKeys;

pub const COLUMNS: [&str; 5] = ["variant", "site", "rotation_deg", "rep", "success"];
pub const OPTIONAL_COLUMNS: [&str; 1] = ["peak_force_n"];

/// The trials with the file line each came from (for messages that name it later).
pub fn parse_peg_trials(
    file: &Path,
    bytes: &[u8],
    sites: &[Site],
    warnings: &mut Vec<String>,
) -> Result<Vec<(PegTrial, usize)>, DataError> {
    let table = TextTable::parse(file, bytes)?;
    table.require_columns(&COLUMNS)?;
    let known: Vec<&str> = COLUMNS.iter().chain(OPTIONAL_COLUMNS.iter()).copied().collect();
    warn_extra(&table, &known, warnings);
    let has_force = table.has_column("peak_force_n");
    let site_ids: HashSet<&str> = sites.iter().map(|s| s.id.as_str()).collect();
    let mut keys = UniqueKeys::new(file, "trial (variant, site, rotation_deg, rep)");
    let mut trials = Vec::with_capacity(table.rows());
    for row in 0..table.rows() {
        let line = table.line(row);
        let variant = table.id("variant", row)?;
        let site = table.site_ref("site", row, &site_ids)?;
        let rotation_deg = table.finite("rotation_deg", row)?;
        let rep = table.positive_int("rep", row)?;
        let success = table.boolean("success", row)?;
        let peak_force_n = if has_force { table.optional_finite("peak_force_n", row)? } else { None };
        keys.insert(format!("({variant}, {site}, {rotation_deg}, {rep})"), line)?;
        trials.push((PegTrial { variant, site, rotation_deg, rep, success, peak_force_n }, line));
    }
    Ok(trials)
}
