//! `peg_trials.csv`: `variant,site,rotation_deg,rep,success` and optionally `model_success`
//! and `peak_force_n`. Whether `variant` names a variant of the experiment is checked when
//! the experiment is resolved; here every row is checked on its own and against the sites.
//!
//! `model_success` is the testbed model's own outcome, kept beside a reconstructed
//! `success`: when the column is there, every row has it or none does.

use std::collections::HashSet;
use std::path::Path;

use super::error::DataError;
use super::model::{PegTrial, Site};
use super::sites::warn_extra;
use super::table::TextTable;
use super::unique::UniqueKeys;

pub const COLUMNS: [&str; 5] = ["variant", "site", "rotation_deg", "rep", "success"];
pub const OPTIONAL_COLUMNS: [&str; 2] = ["model_success", "peak_force_n"];

/// The trials with the file line each came from (for messages that name it later).
pub fn parse_peg_trials(file: &Path, bytes: &[u8], sites: &[Site], warnings: &mut Vec<String>) -> Result<Vec<(PegTrial, usize)>, DataError> {
    let table = TextTable::parse(file, bytes)?;
    table.require_columns(&COLUMNS)?;
    let known: Vec<&str> = COLUMNS.iter().chain(OPTIONAL_COLUMNS.iter()).copied().collect();
    warn_extra(&table, &known, warnings);
    let has_force = table.has_column("peak_force_n");
    let model_rows = model_success_rows(&table)?;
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
        let model_success = if model_rows { Some(table.boolean("model_success", row)?) } else { None };
        let peak_force_n = if has_force { table.optional_finite("peak_force_n", row)? } else { None };
        keys.insert(format!("({variant}, {site}, {rotation_deg}, {rep})"), line)?;
        trials.push((PegTrial { variant: variant.into(), site: site.into(), rotation_deg, rep, success, model_success, peak_force_n }, line));
    }
    Ok(trials)
}

/// Whether the rows carry `model_success`: the column is there and some cell is filled.
/// Then every row must have it (the first empty cell is the error).
fn model_success_rows(table: &TextTable) -> Result<bool, DataError> {
    const COLUMN: &str = "model_success";
    if !table.has_column(COLUMN) || (0..table.rows()).all(|row| table.text(COLUMN, row).is_empty()) {
        return Ok(false);
    }
    match (0..table.rows()).find(|&row| table.text(COLUMN, row).is_empty()) {
        Some(row) => Err(DataError::BadValue {
            file: table.file.clone(),
            line: table.line(row),
            column: COLUMN.into(),
            expected: "0, 1, true or false on every row, as on the other rows".into(),
            found: String::new(),
        }),
        None => Ok(true),
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;

    fn parse(text: &str) -> Result<Vec<(PegTrial, usize)>, DataError> {
        let sites = vec![Site { id: "A".into(), position: Vector3::zeros() }];
        parse_peg_trials(Path::new("peg_trials.csv"), text.as_bytes(), &sites, &mut Vec::new())
    }

    #[test]
    fn model_success_is_read_beside_success() {
        let trials = parse("variant,site,rotation_deg,rep,success,model_success\nv,A,0,1,1,0\nv,A,90,1,false,TRUE\n").unwrap();
        let outcomes: Vec<(bool, Option<bool>, usize)> = trials.iter().map(|(t, line)| (t.success, t.model_success, *line)).collect();
        assert_eq!(outcomes, [(true, Some(false), 2), (false, Some(true), 3)]);
    }

    #[test]
    fn without_the_column_or_with_it_empty_there_is_no_model_outcome() {
        for text in [
            "variant,site,rotation_deg,rep,success\nv,A,0,1,1\n",
            "variant,site,rotation_deg,rep,success,model_success,peak_force_n\nv,A,0,1,1,,\nv,A,90,1,0,,2.5\n",
        ] {
            let trials = parse(text).unwrap();
            assert!(trials.iter().all(|(t, _)| t.model_success.is_none()), "{text}");
        }
    }

    #[test]
    fn a_bad_model_success_names_line_and_column() {
        let message = parse("variant,site,rotation_deg,rep,success,model_success\nv,A,0,1,1,1\nv,A,90,1,1,2\n").unwrap_err().to_string();
        assert_eq!(message, "peg_trials.csv: line 3, column `model_success`: expected 0, 1, true or false, found `2`");
    }

    #[test]
    fn model_success_on_some_rows_must_be_on_all() {
        let message = parse("variant,site,rotation_deg,rep,success,model_success\nv,A,0,1,1,1\nv,A,90,1,1,\nv,A,0,2,1,0\n").unwrap_err().to_string();
        assert_eq!(message, "peg_trials.csv: line 3, column `model_success`: expected 0, 1, true or false on every row, as on the other rows, found ``");
    }
}
