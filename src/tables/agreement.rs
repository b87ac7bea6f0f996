//! This run against the paper: how many of the paper's stars and printed values the
//! run's own tables reproduce. Kept apart from the paper's self-consistency
//! (`paper_check`), which reads the published numbers alone.
//!
//! Rows are matched by label. One agreement rule serves here and in the paper's
//! self-consistency check (`printed_tolerance`): a value agrees when it equals the
//! paper's to the printed digits (3 decimals: |x − paper| ≤ 0.0005), widened by how far
//! the rounding of printed inputs can move it — nothing here, where the run's inputs are
//! its own. Fields that came from the paper
//! rather than from the run (reconstructed peg outcomes: Table III's successes, PS and
//! stars) are listed in `inputs` and left out of the counts.

use serde::{Deserialize, Serialize};

use super::published::Published;
use super::section5::Section5;
use super::table1::Table1;
use super::table2::Table2;
use super::table3::Table3;

/// Half a unit in the third decimal, the paper's printed precision.
pub const PRINTED_HALF_UNIT: f64 = 0.0005;

/// The one agreement rule: half a unit of the printed digits, plus `from_inputs` (how far
/// rounding the printed inputs a value is computed from can move it), plus slack for the
/// binary representation.
pub fn printed_tolerance(from_inputs: f64) -> f64 {
    PRINTED_HALF_UNIT + from_inputs + 1e-9
}

/// The rule for values computed from the run's own inputs.
pub const PRINTED_TOLERANCE: f64 = PRINTED_HALF_UNIT + 1e-9;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TableAgreement {
    pub stars_agree: usize,
    pub stars_total: usize,
    pub values_agree: usize,
    pub values_total: usize,
    /// What `stars_agree` would be if every compared row were starred (the paper's stars)
    /// and if none were (its blanks): the baselines a star count is read against.
    #[serde(default)]
    pub stars_if_all_starred: usize,
    #[serde(default)]
    pub stars_if_none_starred: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ValueAgreement {
    pub values_agree: usize,
    pub values_total: usize,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct AgreementTables {
    pub table1: TableAgreement,
    pub table2: TableAgreement,
    pub table3: TableAgreement,
    pub section5: ValueAgreement,
    /// Table III and Section V on the capture model's own outcomes, where the dataset
    /// has them (what the simulated physics predicts).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table3_model: Option<TableAgreement>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub section5_model: Option<ValueAgreement>,
}

/// Is a compared cell a star (significance) or a printed value?
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CellKind {
    Star,
    Value,
}

/// One compared cell, so a reader can check every count against the tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellAgreement {
    /// `table1`, `table2`, `table3`, `section5`, `table3_model`, `section5_model`.
    pub table: String,
    /// The row's label (`""` for Section V).
    pub row: String,
    pub field: String,
    pub kind: CellKind,
    /// The run's value (a star as 1 or 0); `None` when the run has no such row or value.
    pub run: Option<f64>,
    pub paper: f64,
    pub agree: bool,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Agreement {
    pub tables: AgreementTables,
    /// Fields that came from the paper rather than from the run, as `table.field`.
    pub inputs: Vec<String>,
    pub cells: Vec<CellAgreement>,
}

/// The run's Table III and Section V: on the dataset's outcomes, and (where it has them)
/// on the capture model's own outcomes.
pub struct ValidationTables<'a> {
    pub table3: &'a Table3,
    pub section5: &'a Section5,
    /// True when the dataset's outcomes were reconstructed from the paper's counts.
    pub reconstructed: bool,
    pub model: Option<(&'a Table3, &'a Section5)>,
}

/// The fields of Table III that reconstructed outcomes take from the paper.
pub const RECONSTRUCTED_INPUTS: [&str; 3] = ["table3.successes", "table3.ps", "table3.significant"];

struct Tally<'a> {
    cells: &'a mut Vec<CellAgreement>,
    table: &'static str,
    counts: TableAgreement,
}

impl Tally<'_> {
    fn star(&mut self, row: &str, field: &str, run: Option<bool>, paper: bool) {
        let agree = run == Some(paper);
        self.counts.stars_total += 1;
        self.counts.stars_agree += usize::from(agree);
        self.counts.stars_if_all_starred += usize::from(paper);
        self.counts.stars_if_none_starred += usize::from(!paper);
        self.push(row, field, CellKind::Star, run.map(|b| f64::from(u8::from(b))), f64::from(u8::from(paper)), agree);
    }

    fn value(&mut self, row: &str, field: &str, run: Option<f64>, paper: f64) {
        let agree = run.is_some_and(|v| (v - paper).abs() <= PRINTED_TOLERANCE);
        self.counts.values_total += 1;
        self.counts.values_agree += usize::from(agree);
        self.push(row, field, CellKind::Value, run, paper, agree);
    }

    fn push(&mut self, row: &str, field: &str, kind: CellKind, run: Option<f64>, paper: f64, agree: bool) {
        self.cells.push(CellAgreement { table: self.table.into(), row: row.into(), field: field.into(), kind, run, paper, agree });
    }
}

pub fn agreement(published: &Published, table1: &Table1, table2: &Table2, validation: Option<&ValidationTables>) -> Agreement {
    let mut cells = Vec::new();

    let mut t = Tally { cells: &mut cells, table: "table1", counts: TableAgreement::default() };
    let p1 = &published.table1;
    for (i, label) in p1.order.iter().enumerate() {
        let row = table1.rows.iter().find(|r| &r.label == label);
        t.star(label, "significant", row.map(|r| r.significant), p1.significant[i]);
    }
    for (i, label) in p1.order.iter().enumerate() {
        let row = table1.rows.iter().find(|r| &r.label == label);
        t.value(label, "r", row.and_then(|r| r.r), p1.r[i]);
    }
    let table1_counts = t.counts;

    let mut t = Tally { cells: &mut cells, table: "table2", counts: TableAgreement::default() };
    let p2 = &published.table2;
    // The paper's first row is tested against nothing: it has no stars.
    for (i, label) in p2.order.iter().enumerate().skip(1) {
        let row = table2.rows.iter().find(|r| &r.label == label);
        t.star(label, "ks_significant", row.and_then(|r| r.ks_significant), p2.ks_significant[i]);
        t.star(label, "variance_significant", row.and_then(|r| r.variance_significant), p2.variance_significant[i]);
        t.star(label, "mean_significant", row.and_then(|r| r.mean_significant), p2.mean_significant[i]);
    }
    for (i, label) in p2.order.iter().enumerate() {
        let row = table2.rows.iter().find(|r| &r.label == label);
        t.value(label, "mean_mm", row.map(|r| r.mean_mm), p2.mean_mm[i]);
        t.value(label, "variance_mm2", row.and_then(|r| r.variance_mm2), p2.variance_mm2[i]);
    }
    let table2_counts = t.counts;

    let mut tables = AgreementTables { table1: table1_counts, table2: table2_counts, ..AgreementTables::default() };
    let mut inputs = Vec::new();
    if let Some(v) = validation {
        tables.table3 = table3_agreement(&mut cells, "table3", published, v.table3, !v.reconstructed);
        tables.section5 = section5_agreement(&mut cells, "section5", published, v.section5);
        if v.reconstructed {
            inputs.extend(RECONSTRUCTED_INPUTS.iter().map(|s| s.to_string()));
        }
        if let Some((t3, s5)) = v.model {
            tables.table3_model = Some(table3_agreement(&mut cells, "table3_model", published, t3, true));
            tables.section5_model = Some(section5_agreement(&mut cells, "section5_model", published, s5));
        }
    }
    Agreement { tables, inputs, cells }
}

/// Table III: stars per variant (an untested first row counts as no star), mean and max,
/// and PS as displayed; stars and PS only when the outcomes are the run's own.
fn table3_agreement(
    cells: &mut Vec<CellAgreement>,
    table: &'static str,
    published: &Published,
    table3: &Table3,
    outcomes_are_computed: bool,
) -> TableAgreement {
    let mut t = Tally { cells, table, counts: TableAgreement::default() };
    let p3 = &published.table3;
    let row_of = |label: &String| table3.rows.iter().find(|r| &r.label == label);
    if outcomes_are_computed {
        for (i, label) in p3.order.iter().enumerate() {
            t.star(label, "significant", row_of(label).map(|r| r.significant.unwrap_or(false)), p3.ps_significant[i]);
        }
    }
    for (i, label) in p3.order.iter().enumerate() {
        let row = row_of(label);
        t.value(label, "mean_mm", row.map(|r| r.mean_mm), p3.mean_mm[i]);
        t.value(label, "max_mm", row.map(|r| r.max_mm), p3.max_mm[i]);
        if outcomes_are_computed {
            t.value(label, "ps_display", row.and_then(|r| r.ps_display.parse::<f64>().ok()), p3.ps[i]);
        }
    }
    t.counts
}

fn section5_agreement(cells: &mut Vec<CellAgreement>, table: &'static str, published: &Published, section5: &Section5) -> ValueAgreement {
    let mut t = Tally { cells, table, counts: TableAgreement::default() };
    t.value("", "r_max_error", section5.r_max_error, published.section5.r_max_error);
    t.value("", "r_mean_error", section5.r_mean_error, published.section5.r_mean_error);
    ValueAgreement { values_agree: t.counts.values_agree, values_total: t.counts.values_total }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::{Table1Row, Table2Row, Table3Row};

    fn counts(stars_agree: usize, stars_total: usize, values_agree: usize, values_total: usize, (all, none): (usize, usize)) -> TableAgreement {
        TableAgreement { stars_agree, stars_total, values_agree, values_total, stars_if_all_starred: all, stars_if_none_starred: none }
    }

    fn published() -> Published {
        crate::tables::read_published(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("paper/published.toml")).unwrap()
    }

    /// Tables whose every compared cell equals the paper's.
    fn paper_tables(p: &Published) -> (Table1, Table2, Table3, Section5) {
        let t1 = Table1 {
            rows: p
                .table1
                .order
                .iter()
                .enumerate()
                .map(|(i, label)| Table1Row {
                    variant: label.clone(),
                    label: label.clone(),
                    n: 80,
                    r: Some(p.table1.r[i]),
                    p: Some(p.table1.p[i]),
                    significant: p.table1.significant[i],
                    reason: None,
                })
                .collect(),
        };
        let t2 = Table2 {
            rows: p
                .table2
                .order
                .iter()
                .enumerate()
                .map(|(i, label)| {
                    let tested = i > 0;
                    Table2Row {
                        variant: label.clone(),
                        label: label.clone(),
                        n: 80,
                        mean_mm: p.table2.mean_mm[i],
                        variance_mm2: Some(p.table2.variance_mm2[i]),
                        ks_statistic: None,
                        ks_p: None,
                        ks_significant: tested.then_some(p.table2.ks_significant[i]),
                        ks_method: None,
                        levene_statistic: None,
                        levene_p: None,
                        variance_significant: tested.then_some(p.table2.variance_significant[i]),
                        t_test: None,
                        t_statistic: None,
                        t_p: None,
                        t_df: None,
                        mean_significant: tested.then_some(p.table2.mean_significant[i]),
                        reason: None,
                    }
                })
                .collect(),
        };
        let t3 = Table3 {
            rows: p
                .table3
                .order
                .iter()
                .enumerate()
                .map(|(i, label)| Table3Row {
                    variant: label.clone(),
                    label: label.clone(),
                    trials: p.table3.trials,
                    successes: p.table3.successes[i],
                    success_fraction: p.table3.successes[i] as f64 / p.table3.trials as f64,
                    mean_mm: p.table3.mean_mm[i],
                    max_mm: p.table3.max_mm[i],
                    ps: p.table3.ps[i],
                    ps_display: format!("{:.3}", p.table3.ps[i]),
                    conover_statistic: None,
                    conover_p: None,
                    significant: (i > 0).then_some(p.table3.ps_significant[i]),
                })
                .collect(),
            inputs: Vec::new(),
        };
        let s5 = Section5 {
            r_max_error: Some(p.section5.r_max_error),
            p_max_error: Some(p.section5.p_max_error),
            r_mean_error: Some(p.section5.r_mean_error),
            p_mean_error: Some(p.section5.p_mean_error),
            n: 7,
            reason: None,
            power_at_paper_r: None,
            dependent_correlations: None,
        };
        (t1, t2, t3, s5)
    }

    #[test]
    fn tables_equal_to_the_paper_agree_fully_and_a_flipped_star_is_counted() {
        let p = published();
        let (t1, mut t2, t3, s5) = paper_tables(&p);
        let v = ValidationTables { table3: &t3, section5: &s5, reconstructed: false, model: None };
        let a = agreement(&p, &t1, &t2, Some(&v));
        assert_eq!(a.tables.table1, counts(7, 7, 7, 7, (5, 2)));
        assert_eq!(a.tables.table2, counts(18, 18, 14, 14, (8, 10)));
        assert_eq!(a.tables.table3, counts(7, 7, 21, 21, (4, 3)));
        assert_eq!(a.tables.section5, ValueAgreement { values_agree: 2, values_total: 2 });
        assert!(a.inputs.is_empty());
        assert!(a.cells.iter().all(|c| c.agree));

        let flip = &mut t2.rows[3].mean_significant;
        *flip = flip.map(|b| !b);
        let a = agreement(&p, &t1, &t2, Some(&v));
        assert_eq!(a.tables.table2.stars_agree, 17);
        // The baselines read the paper's stars alone: a flipped star of the run moves neither.
        assert_eq!((a.tables.table2.stars_if_all_starred, a.tables.table2.stars_if_none_starred), (8, 10));
        let off = a.cells.iter().filter(|c| !c.agree).collect::<Vec<_>>();
        assert_eq!(off.len(), 1);
        assert_eq!((off[0].table.as_str(), off[0].field.as_str(), off[0].row.as_str()), ("table2", "mean_significant", p.table2.order[3].as_str()));
    }

    #[test]
    fn a_value_agrees_to_the_printed_digits_only() {
        let p = published();
        let (mut t1, t2, _, _) = paper_tables(&p);
        t1.rows[0].r = Some(p.table1.r[0] + 0.0004);
        t1.rows[1].r = Some(p.table1.r[1] + 0.0006);
        let a = agreement(&p, &t1, &t2, None);
        assert_eq!(a.tables.table1.values_agree, 6);
    }

    #[test]
    fn reconstructed_outcomes_are_inputs_and_left_out_of_the_counts() {
        let p = published();
        let (t1, t2, t3, s5) = paper_tables(&p);
        let v = ValidationTables { table3: &t3, section5: &s5, reconstructed: true, model: Some((&t3, &s5)) };
        let a = agreement(&p, &t1, &t2, Some(&v));
        assert_eq!(a.inputs, RECONSTRUCTED_INPUTS.map(String::from).to_vec());
        assert_eq!(a.tables.table3, counts(0, 0, 14, 14, (0, 0)));
        assert_eq!(a.tables.table3_model, Some(counts(7, 7, 21, 21, (4, 3))));
        assert!(!a.cells.iter().any(|c| c.table == "table3" && (c.field == "significant" || c.field == "ps_display")));
        let json = serde_json::to_value(&a).unwrap();
        for key in ["stars_agree", "stars_total", "values_agree", "values_total"] {
            assert!(json["tables"]["table2"].get(key).is_some(), "{key}");
        }
        assert!(json["tables"]["section5"].get("stars_total").is_none());
    }

    #[test]
    fn a_missing_row_disagrees() {
        let p = published();
        let (mut t1, t2, _, _) = paper_tables(&p);
        t1.rows.remove(2);
        let a = agreement(&p, &t1, &t2, None);
        assert_eq!((a.tables.table1.stars_agree, a.tables.table1.values_agree), (6, 6));
    }
}
